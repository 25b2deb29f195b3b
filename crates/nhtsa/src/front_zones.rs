//! Car A's five front zones derived from a rigid-barrier test.
//!
//! The car's front width (the header's VEHWID, else
//! [`FrontZoneOptions::width_m`]) is split 15/15/40/15/15 % as in the paper's
//! table 4; the car's centre line sits on the wall at
//! [`FrontZoneOptions::center_m`] (default: the header's damage offset, 0 for
//! a full frontal test; the force centroid is reported as a check), and each
//! zone takes the load-cell columns in front of it (a column split by a zone
//! edge is shared by width, [`group_columns`]). Which side of the car faced
//! column 1 the EV5 header cannot tell: column 1 (the wall's negative y) is
//! taken as the car's LEFT, so A1 "left corner" takes the low column
//! numbers; the other way round mirrors A1<->A5 and A2<->A4.
//!
//! Each zone's `F(c)` (loading branch, `p = c w`) becomes a characteristic
//! in one of two forms ([`ZoneForm`]): eq. 7 fitted so that it increases
//! ([`fit_cubic_monotone_c`]), or a table of the measured curve smoothed
//! and made monotone ([`monotone_table`]). The elastic share is
//! `1 - static / dynamic crush`, the zone's static crush read from the
//! profile C1..C6 (C1 taken at the car's left, the same assumption), capped
//! at the largest share the zone's loading curve allows
//! ([`max_passive_ratio`]).

use serde::Serialize;

use broadside_zones::{
    CharacteristicSpec, ElasticShare, Hysteresis, MonotoneFit, PassiveRatio, fit_cubic_monotone_c,
    max_passive_ratio, monotone_table,
};

use crate::barrier::{BandCurve, group_columns};
use crate::checks::BarrierAnalysis;
use crate::error::NhtsaError;
use crate::record::TestRecord;
use broadside_rating::pearson;

/// Zone fractions of the front width (the paper's table 4).
pub const FRONT_ZONE_SHARES: [f64; 5] = [0.15, 0.15, 0.40, 0.15, 0.15];

/// Zone names, left to right (A1 at the car's left edge).
pub const FRONT_ZONE_NAMES: [&str; 5] = [
    "A1 left corner",
    "A2 left rail",
    "A3 engine block",
    "A4 right rail",
    "A5 right corner",
];

/// Elastic share used when the header has no crush profile.
pub const DEFAULT_ELASTIC_RATIO: f64 = 0.15;

/// Bounds of the measured elastic share `1 - static / dynamic`.
pub const ELASTIC_RATIO_RANGE: (f64, f64) = (0.02, 0.9);

/// Significant digits kept in a derived characteristic's numbers (what the
/// zone file shows is what was checked).
pub const SIGNIFICANT_DIGITS: usize = 7;

/// The form of a derived zone characteristic.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum ZoneForm {
    /// Eq. 7, `k1 p^3 + k2 p^2 + k3 p` (`model = "paper"`).
    Eq7,
    /// The measured curve as table points (`model = "table"`).
    Table,
}

/// Options of [`derive_front_zones`].
#[derive(Debug, Clone, PartialEq)]
pub struct FrontZoneOptions {
    /// Car front width \[m\] split into the zones (default: the header's
    /// vehicle width).
    pub width_m: Option<f64>,
    /// Lateral position \[m\] of the car's centre line on the wall, from the
    /// wall's centre toward its last column (default: the header's damage
    /// offset, else 0).
    pub center_m: Option<f64>,
    /// Which form the characteristics take.
    pub form: ZoneForm,
    /// Bins of crush the measured curve is averaged in for [`ZoneForm::Table`].
    pub table_bins: usize,
    /// Depth of every zone \[m\]: the most it can be crushed, bumper to
    /// firewall (a barrier test does not measure it: an estimate from the
    /// vehicle's dimensions, said so in the vehicle file).
    pub depth_m: f64,
}

impl Default for FrontZoneOptions {
    fn default() -> Self {
        FrontZoneOptions {
            width_m: None,
            center_m: None,
            form: ZoneForm::Eq7,
            table_bins: 24,
            depth_m: 1.5,
        }
    }
}

/// The wall bands `(y_min, y_max)` \[m\] in front of the five zones of a
/// front `width_m` wide whose centre line is at `center_m` on the wall
/// ([`FRONT_ZONE_SHARES`]; zone 1 at the car's left = the wall's low y,
/// the column 1 side). The one mapping of zones to load-cell columns that
/// the derivation and the validation share.
pub fn front_bands_m(width_m: f64, center_m: f64) -> Vec<(f64, f64)> {
    let mut edges = vec![center_m - 0.5 * width_m];
    for s in FRONT_ZONE_SHARES {
        edges.push(edges[edges.len() - 1] + s * width_m);
    }
    edges.windows(2).map(|e| (e[0], e[1])).collect()
}

/// One derived zone.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct DerivedZone {
    /// Zone name.
    pub name: String,
    /// Zone width along the front \[m\].
    pub width_m: f64,
    /// Its fraction of the front width.
    pub share_of_width: f64,
    /// The wall band in front of it, its columns and force.
    #[serde(skip)]
    pub band: BandCurve,
    /// Wall band edges \[m\].
    pub wall_y_m: (f64, f64),
    /// Load-cell columns and the share of each in the band.
    pub columns: Vec<(u32, f64)>,
    /// Peak force of the band on the loading branch \[N\].
    pub peak_force_n: f64,
    /// Eq. 7 fitted to the band's F(p) (always computed; the
    /// characteristic with [`ZoneForm::Eq7`]).
    #[serde(serialize_with = "serialize_fit")]
    pub fit: MonotoneFit,
    /// Static crush of the zone from the profile C1..C6 \[m\].
    pub static_crush_m: Option<f64>,
    /// `1 - static / dynamic crush`, clamped to [`ELASTIC_RATIO_RANGE`]
    /// (`None` without a crush profile).
    pub measured_elastic_ratio: Option<f64>,
    /// The largest elastic share the characteristic's loading curve allows.
    pub passive_bound: PassiveRatio,
    /// The elastic share written: the measured one (or
    /// [`DEFAULT_ELASTIC_RATIO`]) to 3 decimals, lowered to the passive
    /// bound (rounded down) when it is above it.
    pub elastic_ratio: f64,
    /// Whether the elastic share was lowered to the bound.
    pub capped: bool,
    /// The characteristic, checked by the zones crate.
    pub characteristic: CharacteristicSpec,
    /// Pearson's r of the characteristic's loading curve against the
    /// measured band force, over the loading branch's points.
    pub characteristic_r: f64,
}

/// Car A's front derived from a barrier test.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FrontZones {
    /// Front width \[m\].
    pub width_m: f64,
    /// Car centre line on the wall \[m\].
    pub center_m: f64,
    /// Impulse centroid of the wall force up to the peak crush \[m\] (a
    /// check of `center_m`).
    pub force_centroid_m: f64,
    /// The characteristics' form.
    pub form: ZoneForm,
    /// Depth of every zone \[m\].
    pub depth_m: f64,
    /// Table bins (with [`ZoneForm::Table`]).
    pub table_bins: usize,
    /// The zones, left to right.
    pub zones: Vec<DerivedZone>,
    /// Eq. 7 fitted to the whole front (`p = c x width`), for comparison.
    #[serde(serialize_with = "serialize_fit")]
    pub whole_front: MonotoneFit,
}

fn serialize_fit<S: serde::Serializer>(f: &MonotoneFit, s: S) -> Result<S::Ok, S::Error> {
    use serde::ser::SerializeStruct;
    let mut st = s.serialize_struct("MonotoneFit", 6)?;
    st.serialize_field("k1_npm6", &f.fit.k1_npm6)?;
    st.serialize_field("k2_npm4", &f.fit.k2_npm4)?;
    st.serialize_field("k3_npm2", &f.fit.k3_npm2)?;
    st.serialize_field("r", &f.fit.r)?;
    st.serialize_field("form", &f.form)?;
    st.serialize_field(
        "free_cubic_rejected",
        &f.free_rejected.as_ref().map(ToString::to_string),
    )?;
    st.end()
}

/// `x` to [`SIGNIFICANT_DIGITS`] significant digits.
fn round_sig(x: f64) -> f64 {
    format!("{x:.*e}", SIGNIFICANT_DIGITS - 1)
        .parse()
        .unwrap_or(x)
}

/// Static crush at lateral position `v` \[m\] (car frame, left positive) from
/// the profile C1..C6 over `width` \[m\] centred at `offset`, C1 at the left;
/// held at the end values outside the crush width.
fn profile_at(profile: &[f64; 6], width: f64, offset: f64, v: f64) -> f64 {
    let s = ((0.5 * width + offset - v) / (width / 5.0)).clamp(0.0, 5.0);
    let i = (s.floor() as usize).min(4);
    let f = s - i as f64;
    profile[i] * (1.0 - f) + profile[i + 1] * f
}

/// Mean static crush of each zone (widths from the car's left edge at
/// `+width / 2`), averaged over 50 points per zone.
fn zone_static_crush(record: &TestRecord, width_m: f64, zone_width_m: &[f64]) -> Option<Vec<f64>> {
    let v = record.vehicle()?;
    let (profile, crush_width) = v.crush_profile_m.zip(v.crush_width_m)?;
    let offset = v.damage_offset_m.unwrap_or(0.0);
    let mut left = 0.5 * width_m;
    let mut out = Vec::with_capacity(zone_width_m.len());
    for w in zone_width_m {
        const N: usize = 50;
        let avg = (0..N)
            .map(|k| {
                profile_at(
                    &profile,
                    crush_width,
                    offset,
                    left - (k as f64 + 0.5) / N as f64 * w,
                )
            })
            .sum::<f64>()
            / N as f64;
        out.push(avg);
        left -= w;
    }
    Some(out)
}

/// The characteristic's loading curve of a zone in the chosen form, its
/// numbers rounded to [`SIGNIFICANT_DIGITS`], with a placeholder share.
fn loading_spec(
    form: ZoneForm,
    fit: &MonotoneFit,
    points_c: &[(f64, f64)],
    width_m: f64,
    bins: usize,
    zone: &str,
) -> Result<CharacteristicSpec, NhtsaError> {
    let share = ElasticShare::Ratio(DEFAULT_ELASTIC_RATIO);
    Ok(match form {
        ZoneForm::Eq7 => CharacteristicSpec::paper(
            round_sig(fit.fit.k1_npm6),
            round_sig(fit.fit.k2_npm4),
            round_sig(fit.fit.k3_npm2),
            share,
        ),
        ZoneForm::Table => {
            let p: Vec<(f64, f64)> = points_c.iter().map(|&(c, f)| (c * width_m, f)).collect();
            let table = monotone_table(&p, bins).map_err(|source| NhtsaError::Fit {
                zone: zone.to_owned(),
                source,
            })?;
            let table = table
                .into_iter()
                .map(|[p, f]| [round_sig(p), round_sig(f)])
                .collect();
            CharacteristicSpec::table(table, share)
        }
    })
}

/// The same characteristic with elastic share `ratio`.
fn with_ratio(spec: CharacteristicSpec, ratio: f64) -> CharacteristicSpec {
    use broadside_zones::ModelSpec;
    let share = ElasticShare::Ratio(ratio);
    let model = match spec.model {
        ModelSpec::Paper {
            k1_npm6,
            k2_npm4,
            k3_npm2,
            ..
        } => ModelSpec::Paper {
            k1_npm6,
            k2_npm4,
            k3_npm2,
            elastic_share: share,
        },
        ModelSpec::Table { points, .. } => ModelSpec::Table {
            points,
            elastic_share: share,
        },
        m @ ModelSpec::Bilinear { .. } => m,
    };
    CharacteristicSpec { model, ..spec }
}

/// The elastic share written and whether it was capped: the measured share
/// to 3 decimals, or the bound rounded down to 3 decimals when that is lower.
fn elastic_ratio(measured: f64, bound: f64) -> (f64, bool) {
    let measured = (measured * 1e3).round() / 1e3;
    let bound = (bound * 1e3).floor() / 1e3;
    if measured > bound {
        (bound, true)
    } else {
        (measured, false)
    }
}

/// Derives car A's five front zones from a barrier test (see the module
/// page). Every characteristic is built by the zones crate before it is
/// returned. Errors: no vehicle width (header or option), a band without
/// load, a curve no increasing characteristic fits, or a characteristic the
/// zones crate refuses.
pub fn derive_front_zones(
    record: &TestRecord,
    analysis: &BarrierAnalysis,
    options: &FrontZoneOptions,
) -> Result<FrontZones, NhtsaError> {
    let (width_m, center_m) = front_on_wall(record, options)?;
    let zone_width_m: Vec<f64> = FRONT_ZONE_SHARES.iter().map(|s| s * width_m).collect();
    let fd = &analysis.force_deformation;
    let bands = group_columns(fd, &front_bands_m(width_m, center_m))?;
    let static_crush = zone_static_crush(record, width_m, &zone_width_m);
    let zones = bands
        .into_iter()
        .enumerate()
        .map(|(i, band)| {
            let measured = MeasuredZone {
                index: i,
                width_m: zone_width_m[i],
                crush_m: &fd.crush_m,
                band,
                static_crush_m: static_crush.as_ref().map(|s| s[i]),
                peak_crush_m: analysis.crush.peak_crush_m,
            };
            derive_zone(measured, options)
        })
        .collect::<Result<Vec<_>, _>>()?;
    let total: Vec<(f64, f64)> = fd
        .crush_m
        .iter()
        .copied()
        .zip(fd.force_n.iter().copied())
        .collect();
    let whole_front = fit_cubic_monotone_c(&total, width_m).map_err(|source| NhtsaError::Fit {
        zone: "whole front".into(),
        source,
    })?;
    Ok(FrontZones {
        width_m,
        center_m,
        force_centroid_m: analysis
            .force
            .lateral_centroid_m(0.0, analysis.crush.time_of_peak_s),
        form: options.form,
        depth_m: options.depth_m,
        table_bins: options.table_bins,
        zones,
        whole_front,
    })
}

/// The front's width \[m\] and its centre line's position on the wall
/// \[m\]: each from the options, else the header; the width and the
/// options' zone depth checked.
fn front_on_wall(
    record: &TestRecord,
    options: &FrontZoneOptions,
) -> Result<(f64, f64), NhtsaError> {
    let vehicle = record.vehicle();
    let width_m = options
        .width_m
        .or_else(|| vehicle.and_then(|v| v.width_m))
        .ok_or_else(|| NhtsaError::MissingMetadata {
            what: "vehicle width (VEHWID in the VEHICLE row): give it as an option".into(),
        })?;
    if !(width_m.is_finite() && width_m > 0.0) {
        return Err(NhtsaError::invalid(
            "front width",
            format!("{width_m} m"),
            "a positive width in metres",
        ));
    }
    if !(options.depth_m.is_finite() && options.depth_m > 0.0) {
        return Err(NhtsaError::invalid(
            "zone depth (--depth-m)",
            format!("{} m", options.depth_m),
            "the zones' depth, bumper to firewall, a finite number > 0 in metres",
        ));
    }
    let center_m = options
        .center_m
        .or_else(|| vehicle.and_then(|v| v.damage_offset_m))
        .unwrap_or(0.0);
    Ok((width_m, center_m))
}

/// What the test measured of one zone.
struct MeasuredZone<'a> {
    /// Its place, 0 (A1) to 4 (A5).
    index: usize,
    /// Its width along the front \[m\].
    width_m: f64,
    /// The crush of the loading branch \[m\].
    crush_m: &'a [f64],
    /// The wall band in front of it and its force at each crush.
    band: BandCurve,
    /// Its static crush from the profile \[m\], if the header has one.
    static_crush_m: Option<f64>,
    /// The test's peak (dynamic) crush \[m\].
    peak_crush_m: f64,
}

/// One zone's characteristic: eq. 7 fitted to its band's F(c), the loading
/// curve in the options' form, the elastic share measured and capped, the
/// characteristic built and correlated with the band's force.
fn derive_zone(m: MeasuredZone, options: &FrontZoneOptions) -> Result<DerivedZone, NhtsaError> {
    let i = m.index;
    let name = FRONT_ZONE_NAMES[i];
    let w = m.width_m;
    let points: Vec<(f64, f64)> = m
        .crush_m
        .iter()
        .copied()
        .zip(m.band.force_n.iter().copied())
        .collect();
    let fit = fit_cubic_monotone_c(&points, w).map_err(|source| NhtsaError::Fit {
        zone: name.to_owned(),
        source,
    })?;
    let loading = loading_spec(options.form, &fit, &points, w, options.table_bins, name)?;
    let zone_err = |source| NhtsaError::Characteristic {
        zone: name.to_owned(),
        source,
    };
    let passive_bound = max_passive_ratio(name, &loading.model)
        .map_err(zone_err)?
        .expect("eq. 7 and table characteristics have an elastic share");
    let measured_elastic_ratio = m
        .static_crush_m
        .map(|s| (1.0 - s / m.peak_crush_m).clamp(ELASTIC_RATIO_RANGE.0, ELASTIC_RATIO_RANGE.1));
    let (ratio, capped) = elastic_ratio(
        measured_elastic_ratio.unwrap_or(DEFAULT_ELASTIC_RATIO),
        passive_bound.ratio,
    );
    let characteristic = with_ratio(loading, ratio);
    let built = characteristic.build(name).map_err(zone_err)?;
    let loading_n: Vec<f64> = points
        .iter()
        .map(|&(c, _)| built.model.loading(c * w))
        .collect();
    let characteristic_r = pearson(&loading_n, &m.band.force_n).unwrap_or(f64::NAN);
    Ok(DerivedZone {
        name: name.to_owned(),
        width_m: w,
        share_of_width: FRONT_ZONE_SHARES[i],
        wall_y_m: (m.band.lateral_min_m, m.band.lateral_max_m),
        columns: m.band.columns.clone(),
        peak_force_n: m.band.force_n.iter().copied().fold(0.0, f64::max),
        band: m.band,
        fit,
        static_crush_m: m.static_crush_m,
        measured_elastic_ratio,
        passive_bound,
        elastic_ratio: ratio,
        capped,
        characteristic,
        characteristic_r,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_profile_is_read_from_the_left_and_held_outside() {
        let profile = [0.38, 0.466, 0.511, 0.518, 0.489, 0.37];
        // C1 at the left end of a 1.26 m crush width centred on the car.
        assert!((profile_at(&profile, 1.26, 0.0, 0.63) - 0.38).abs() < 1e-12);
        assert!((profile_at(&profile, 1.26, 0.0, -0.63) - 0.37).abs() < 1e-12);
        assert!((profile_at(&profile, 1.26, 0.0, 0.9) - 0.38).abs() < 1e-12);
        // Halfway between C1 and C2.
        let mid = 0.63 - 0.5 * 1.26 / 5.0;
        assert!((profile_at(&profile, 1.26, 0.0, mid) - 0.423).abs() < 1e-12);
    }

    #[test]
    fn the_share_is_capped_at_the_rounded_down_bound() {
        assert_eq!(elastic_ratio(0.4337, 0.6), (0.434, false));
        assert_eq!(elastic_ratio(0.491, 0.42549), (0.425, true));
        // Rounding the measured share up must not push it above the bound.
        assert_eq!(elastic_ratio(0.42549, 0.4255), (0.425, false));
        assert_eq!(elastic_ratio(0.4258, 0.42552), (0.425, true));
    }

    #[test]
    fn numbers_keep_seven_significant_digits() {
        assert_eq!(round_sig(1_844_366.318), 1_844_366.0);
        assert_eq!(round_sig(0.000_123_456_789), 0.000_123_456_8);
        assert_eq!(round_sig(0.0), 0.0);
    }
}
