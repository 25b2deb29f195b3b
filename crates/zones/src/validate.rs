//! Checks shared by the models' constructors.

use crate::error::ZoneError;
use crate::hysteresis::Hysteresis;
use crate::paper::P_MAX_M2;

pub(crate) fn check_finite(zone: &str, key: &str, value: f64) -> Result<(), ZoneError> {
    if value.is_finite() {
        Ok(())
    } else {
        Err(ZoneError::NonFinite {
            zone: zone.into(),
            key: key.into(),
            value,
        })
    }
}

pub(crate) fn check_non_negative(zone: &str, key: &str, value: f64) -> Result<(), ZoneError> {
    check_finite(zone, key, value)?;
    if value < 0.0 {
        return Err(ZoneError::Negative {
            zone: zone.into(),
            key: key.into(),
            value,
        });
    }
    Ok(())
}

pub(crate) fn check_positive(zone: &str, key: &str, value: f64) -> Result<(), ZoneError> {
    check_finite(zone, key, value)?;
    if value <= 0.0 {
        return Err(ZoneError::NotPositive {
            zone: zone.into(),
            key: key.into(),
            value,
        });
    }
    Ok(())
}

/// Whether a constructor runs [`check_passive`]: `Known` only for a
/// characteristic scaled from one that passed it (both laws compare one
/// characteristic's forces and areas with each other, which all scale alike).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Passivity {
    Check,
    Known,
}

/// Points of the unloading branch checked against the envelope, as fractions
/// of the way from `p_r` to `p_k` (dense near `p_k`, where a too-soft branch
/// first rises above the envelope).
const BRANCH_SAMPLES: [f64; 10] = [0.05, 0.2, 0.4, 0.6, 0.8, 0.9, 0.97, 0.99, 0.997, 0.9995];

/// Number of `p_k` values, log-spaced over `[P_MAX_M2 * 1e-6, P_MAX_M2]`.
const P_K_SAMPLES: usize = 240;

/// The log-spaced `p_k` values, computed once: every model a study builds
/// is checked on them (each value a `powf`).
static P_K_GRID: std::sync::LazyLock<[f64; P_K_SAMPLES]> = std::sync::LazyLock::new(|| {
    std::array::from_fn(|i| P_MAX_M2 * 1e-6_f64.powf(1.0 - i as f64 / (P_K_SAMPLES - 1) as f64))
});

/// The two passivity laws every characteristic must obey, checked on a grid
/// of `p_k` over `(0, P_MAX_M2]` (plus the model's own knots):
///
/// 1. the unloading branch from any `p_k` stays under the loading envelope
///    (STYLE.md: "the force stays inside the loading envelope"), checked at
///    sample points and by comparing slopes at `p_k`;
/// 2. growing the memory never makes more force-area recoverable than the
///    loading puts in: `ΔU(p_k) <= ΔW(p_k)`, where `U` is the area under the
///    unloading branch and `W` the envelope's integral. Together with 1 this
///    is what keeps any path from creating energy.
///
/// A sampled check, not a proof: a feature narrower than the grid can slip
/// through.
///
/// With [`Passivity::Known`] nothing is checked.
pub(crate) fn check_passive(
    passivity: Passivity,
    zone: &str,
    model: &impl Hysteresis,
    knots: &[f64],
) -> Result<(), ZoneError> {
    if passivity == Passivity::Known {
        return Ok(());
    }
    let mut grid: Vec<f64> = Vec::with_capacity(P_K_SAMPLES + 4 * knots.len());
    grid.extend_from_slice(&*P_K_GRID);
    for &k in knots {
        if k > 0.0 && k <= P_MAX_M2 {
            // Each knot and points just either side of it.
            grid.extend([k * (1.0 - 1e-6), k, k * (1.0 + 1e-6)]);
        }
    }
    for w in knots.windows(2) {
        let mid = 0.5 * (w[0] + w[1]);
        if mid > 0.0 && mid <= P_MAX_M2 {
            grid.push(mid);
        }
    }
    grid.sort_by(f64::total_cmp);
    grid.dedup();

    let (mut prev_p_k, mut prev_u, mut prev_w) = (0.0, 0.0, 0.0);
    for &p_k in &grid {
        let m = model.memory_at(p_k);
        let r_k = m.r_k;
        let tol = 1e-9 * r_k.abs() + 1e-300;
        if m.p_r < p_k {
            for t in BRANCH_SAMPLES {
                let p = m.p_r + t * (p_k - m.p_r);
                let branch = model.force(p, &m);
                let envelope = model.loading(p);
                if branch > envelope + tol {
                    return Err(ZoneError::UnloadingAboveEnvelope {
                        zone: zone.into(),
                        p_k_m2: p_k,
                        p_m2: p,
                        branch_n: branch,
                        envelope_n: envelope,
                    });
                }
            }
            // Just below p_k the branch is under the envelope only if it is at
            // least as steep there.
            let (_, branch_slope) = model.force_slope(p_k - 1e-9 * (p_k - m.p_r), &m);
            let envelope_slope = model.loading_slope(p_k);
            if branch_slope < envelope_slope * (1.0 - 1e-7) {
                let p = p_k - 1e-3 * (p_k - m.p_r);
                return Err(ZoneError::UnloadingAboveEnvelope {
                    zone: zone.into(),
                    p_k_m2: p_k,
                    p_m2: p,
                    branch_n: model.force(p, &m),
                    envelope_n: model.loading(p),
                });
            }
        }
        let u = model.force_integral(p_k, &m);
        let w = model.loading_integral(p_k);
        let (du, dw) = (u - prev_u, w - prev_w);
        if du > dw + 1e-9 * w.abs() + 1e-300 {
            return Err(ZoneError::CreatesEnergy {
                zone: zone.into(),
                p_k_from_m2: prev_p_k,
                p_k_m2: p_k,
                work: dw,
                recoverable: du,
            });
        }
        (prev_p_k, prev_u, prev_w) = (p_k, u, w);
    }
    Ok(())
}
