//! The crush-profile contact model's own laws (docs/model.md, "Crush
//! profiles"): a result does not depend on where the zone boundaries of a
//! uniform face are drawn; the paper's zone model is the special case of a
//! face crushed uniformly over a zone's whole width; no station crushes
//! faster than the material points there approach; halving the station
//! spacing moves nothing that matters.

use crate::common::{model, rel, run, scenario};
use broadside_core::spec::ZoneSpec;
use broadside_core::{Metrics, Model, RunOptions, RunOutput, Spec, simulate};
use broadside_zones::{CharacteristicSpec, ElasticShare, Hysteresis};

/// The shipped TZ1 spec with overrides.
fn tz1_spec(sets: &[&str]) -> Spec {
    let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
    broadside_scenario::load(&scenario("tz1.toml"), &sets)
        .unwrap_or_else(|e| panic!("{e}"))
        .spec
}

/// One material cut into zones of `widths` [m]: per unit width `a1 c^3 + a3 c`
/// [N/m] (eq. 7 per zone with `k1 = a1 / w^2`, `k3 = a3`), 10 % elastic.
fn uniform(widths: &[f64], a1: f64, a3: f64, name: &str) -> Vec<ZoneSpec> {
    widths
        .iter()
        .enumerate()
        .map(|(i, &w)| ZoneSpec {
            name: format!("{name}{}", i + 1),
            width_m: w,
            depth_m: 1.0,
            start_m: None,
            stiffness_scale: 1.0,
            characteristic: CharacteristicSpec::paper(
                a1 / (w * w),
                0.0,
                a3,
                ElasticShare::Ratio(0.1),
            ),
        })
        .collect()
}

/// Partitions of a face of length `total` [m]: one zone, seven equal ones,
/// `default` and the same reversed, and an uneven one.
fn partitions(total: f64, default: &[f64]) -> Vec<Vec<f64>> {
    let mut reversed = default.to_vec();
    reversed.reverse();
    let uneven = {
        let n = default.len().max(3);
        let first = 0.35 * total;
        let rest = (total - first) / (n - 1) as f64;
        std::iter::once(first)
            .chain(std::iter::repeat_n(rest, n - 1))
            .collect()
    };
    vec![
        vec![total],
        vec![total / 7.0; 7],
        default.to_vec(),
        reversed,
        uneven,
    ]
}

/// The metrics the partition must not move, with their names.
fn invariants(m: &Metrics) -> Vec<(&'static str, f64)> {
    vec![
        ("delta-V A", m.delta_v_a_mps),
        ("delta-V B", m.delta_v_b_mps),
        ("contact duration", m.contact_duration_s.unwrap_or(f64::NAN)),
        ("peak force", m.peak_contact_force_n),
        ("energy absorbed", m.energy_absorbed_j),
        (
            "hip impact velocity",
            m.hip_impact_velocity_mps.unwrap_or(f64::NAN),
        ),
        ("hip impact time", m.hip_impact_time_s.unwrap_or(f64::NAN)),
    ]
}

/// Runs `spec` with history.
fn history(spec: &Spec) -> RunOutput {
    let model = Model::from_spec(spec).unwrap_or_else(|e| panic!("{e}"));
    simulate(&model, RunOptions { history: true }).unwrap_or_else(|e| panic!("{e}"))
}

/// Every partition of B's side (A's front when `front`) gives the metrics
/// of the first within 0.5 %, and the same intrusion at the occupant
/// station throughout, for a linear (`a1 = 0`) and a cubic material.
fn partition_invariance(front: bool) {
    let base = tz1_spec(&[]);
    let set = if front {
        &base.car_a.zones
    } else {
        &base.car_b.as_ref().unwrap().zones
    };
    let default: Vec<f64> = set.zones.iter().map(|z| z.width_m).collect();
    let total: f64 = default.iter().sum();
    // Per unit width: the side's door and the front's engine block.
    let (a1, a3) = if front {
        (1.5e6, 1.5e5)
    } else {
        (2.0e6, 2.0e5)
    };
    for (material, a1) in [("linear", 0.0), ("cubic", a1)] {
        let runs: Vec<(Vec<f64>, RunOutput)> = partitions(total, &default)
            .into_iter()
            .map(|widths| {
                let mut spec = base.clone();
                let zones = uniform(&widths, a1, a3, if front { "A" } else { "B" });
                if front {
                    spec.car_a.zones.zones = zones;
                } else {
                    spec.car_b.as_mut().unwrap().zones.zones = zones;
                }
                let out = history(&spec);
                (widths, out)
            })
            .collect();
        let (w0, first) = &runs[0];
        assert!(
            first.metrics.hip_impact_velocity_mps.is_some(),
            "{material}: the door reaches the hip"
        );
        let peak = first.metrics.peak_station_intrusion_m;
        for (w, out) in &runs[1..] {
            for ((what, a), (_, b)) in invariants(&first.metrics)
                .into_iter()
                .zip(invariants(&out.metrics))
            {
                assert!(
                    rel(a, b) < 5e-3,
                    "{material} {}: {what} {a} with zones {w0:?}, {b} with {w:?}",
                    if front { "front" } else { "side" }
                );
            }
            let worst = first
                .history
                .iter()
                .zip(&out.history)
                .map(|(x, y)| (x.delta - y.delta).abs())
                .fold(0.0, f64::max);
            assert!(
                worst < 5e-3 * peak,
                "{material}: the station intrusion differs by {worst:e} m (peak {peak} m) with zones {w:?}"
            );
        }
    }
}

#[test]
fn a_uniform_side_gives_the_same_answer_however_it_is_cut_into_zones() {
    partition_invariance(false);
}

#[test]
fn a_uniform_front_gives_the_same_answer_however_it_is_cut_into_zones() {
    partition_invariance(true);
}

#[test]
fn a_widths_only_study_of_a_uniform_side_moves_the_hip_impact_by_less_than_half_a_percent() {
    // 40 layouts of the 3.507 m side, each width within 70-130 % of the
    // default's (a widths-only hypercube's range), uniform cubic material.
    let base = tz1_spec(&["solver.end_after_contact_s=0"]);
    let default: Vec<f64> = base
        .car_b
        .as_ref()
        .unwrap()
        .zones
        .zones
        .iter()
        .map(|z| z.width_m)
        .collect();
    let total: f64 = default.iter().sum();
    let mut seed = 0x9e37_79b9_7f4a_7c15u64;
    let mut u = || {
        seed ^= seed << 13;
        seed ^= seed >> 7;
        seed ^= seed << 17;
        (seed >> 11) as f64 / (1u64 << 53) as f64
    };
    let mut hips = Vec::new();
    for _ in 0..40 {
        let raw: Vec<f64> = default.iter().map(|w| w * (0.7 + 0.6 * u())).collect();
        let sum: f64 = raw.iter().sum();
        let widths: Vec<f64> = raw.iter().map(|w| w * total / sum).collect();
        let mut spec = base.clone();
        spec.car_b.as_mut().unwrap().zones.zones = uniform(&widths, 2.0e6, 2.0e5, "B");
        let model = Model::from_spec(&spec).unwrap_or_else(|e| panic!("{e}"));
        let m = run(&model, false).metrics;
        hips.push(m.hip_impact_velocity_mps.expect("a hip impact"));
    }
    let mean = hips.iter().sum::<f64>() / hips.len() as f64;
    let sd =
        (hips.iter().map(|h| (h - mean).powi(2)).sum::<f64>() / (hips.len() - 1) as f64).sqrt();
    assert!(
        sd / mean < 5e-3,
        "hip impact velocity {mean:.4} m/s, cv {:.2e} over 40 layouts",
        sd / mean
    );
}

#[test]
fn a_rigid_face_pushed_into_one_zone_over_its_whole_width_is_the_papers_zone() {
    // B's side is one zone of eq. 7, 1.0 m wide, all under car A's rigid
    // front (2.0 m wide): its force is eq. 7 with p = c w on loading, eq.
    // 8-9 on unloading, and it keeps the zone model's permanent set.
    let (k1, k3, ratio) = (4.0e6, 3.0e5, 0.1);
    let mut spec = broadside_core::test_models::linear_central(1200.0, 1500.0, 1.0, 8.0);
    spec.car_b.as_mut().unwrap().zones.first_zone_start_m = 0.5;
    spec.car_b.as_mut().unwrap().zones.zones[0].width_m = 1.0;
    spec.car_b.as_mut().unwrap().zones.zones[0].characteristic =
        CharacteristicSpec::paper(k1, 0.0, k3, ElasticShare::Ratio(ratio));
    spec.car_a.zones.first_zone_start_m = 0.9;
    spec.car_a.zones.zones[0].width_m = 1.8;
    // Rigid: per unit width 1e17 N/m^2 against the zone's 1e5-1e6 N/m.
    spec.car_a.zones.zones[0].characteristic = broadside_core::test_models::linear_elastic(1e17);
    let zone = CharacteristicSpec::paper(k1, 0.0, k3, ElasticShare::Ratio(ratio))
        .build("B")
        .unwrap()
        .model;
    let out = history(&spec);
    let (mut loading, mut unloading) = (0, 0);
    // The zone's peak area from its stations' memory (the face translates
    // without turning, so every station holds the same largest crush); the
    // largest sampled area falls short of it by the peak's place between
    // two samples.
    let c_k = out
        .metrics
        .b_profile_peak_m
        .iter()
        .copied()
        .fold(0.0, f64::max);
    let p_k = c_k * 1.0;
    let mem = zone.memory_at(p_k);
    for s in &out.history {
        let p = s.b_area[0];
        if p <= 0.0 || s.contact_force <= 0.0 {
            continue;
        }
        let unloads = s.b_rate[0] < 0.0;
        let expected = if unloads {
            unloading += 1;
            zone.force(p, &mem)
        } else {
            loading += 1;
            zone.loading(p)
        };
        assert!(
            (s.contact_force - expected).abs() <= 1e-9 * zone.loading(p_k),
            "t {:.5} s, p {p} m^2: force {} N, eq. {} gives {expected} N",
            s.t,
            s.contact_force,
            if unloads { "8-9" } else { "7" }
        );
    }
    assert!(
        loading > 20 && unloading > 5,
        "{loading} loading and {unloading} unloading samples"
    );
    // The permanent set the zone keeps, against the zone model's.
    let residual = out.history.last().unwrap().b_area[0];
    assert!(
        (residual - mem.p_r).abs() <= 1e-9 * p_k,
        "residual area {residual} m^2, the zone model's permanent set {} m^2",
        mem.p_r
    );
    let mut zp = spec.clone();
    zp.contact.model = broadside_core::spec::ContactModelKind::ZonePairs;
    let zp = history(&zp);
    let residual_zp = zp.history.last().unwrap().b_area[0];
    assert!(
        rel(residual, residual_zp) < 1e-3,
        "residual area {residual} m^2 (profile) vs {residual_zp} m^2 (zone pairs)"
    );
}

#[test]
fn no_zone_crushes_faster_than_its_material_points_approach() {
    // A zone's crush rate (the mean over its width) against the fastest
    // approach of the material points of the two cars over it. Measured per
    // station the bound does not hold where a boundary between two of A's
    // materials slides across a station: the station then faces A's stiffer
    // material within the time A slides by a station's width, and its crush
    // follows (TZ1 at 6.5 ms: 15.2 m/s against 14.2 m/s, as A's rail passes
    // B's station at u = -0.56 m); over a zone that step is one station's.
    for name in ["tz1.toml", "tz2.toml", "fmvss214.toml"] {
        let m = model(name, &[]);
        let out = run(&m, true);
        let broadside_core::Contact::Profile(p) = &m.contact else {
            panic!("{name}: the profile model");
        };
        let b = &m.b;
        let mut checked = 0;
        for s in &out.history {
            let (ca, cb) = (&s.car[0], &s.car[1]);
            for (j, z) in b.zones.iter().enumerate() {
                let rate = s.b_rate[j];
                if rate <= 0.0 {
                    continue;
                }
                // The fastest approach over the zone's stations (B's face
                // points, both cars' material velocities there, global).
                let (k0, k1) = p.b.zone_stations[j];
                let closing = (k0..k1)
                    .map(|k| {
                        let u = p.b.centre_m(k) - b.cog.x;
                        let v = b.face_normal.y * b.width / 2.0 - b.cog.y;
                        let (sn, cs) = cb.yaw.sin_cos();
                        let (x, y) = (cb.x + cs * u - sn * v, cb.y + sn * u + cs * v);
                        let vb = (
                            cb.vx - cb.yaw_rate * (y - cb.y),
                            cb.vy + cb.yaw_rate * (x - cb.x),
                        );
                        let va = (
                            ca.vx - ca.yaw_rate * (y - ca.y),
                            ca.vy + ca.yaw_rate * (x - ca.x),
                        );
                        ((va.0 - vb.0).powi(2) + (va.1 - vb.1).powi(2)).sqrt()
                    })
                    .fold(0.0, f64::max);
                assert!(
                    rate <= closing,
                    "{name} t {:.4} s {}: crush rate {rate} m/s, its material points approach at {closing} m/s at most",
                    s.t,
                    z.name
                );
                checked += 1;
            }
        }
        assert!(checked > 200, "{name}: {checked} zone samples");
    }
}

#[test]
fn halving_the_station_spacing_moves_no_metric_by_half_a_percent() {
    for name in [
        "tz1.toml",
        "tz2.toml",
        "fmvss214.toml",
        "camry-10146-accord.toml",
    ] {
        let h = broadside_scenario::load(&scenario(name), &[])
            .unwrap()
            .spec
            .contact
            .station_spacing_m;
        let half = format!("contact.station_spacing_m={}", h / 2.0);
        let (a, b) = (
            run(&model(name, &[]), true),
            run(&model(name, &[&half]), true),
        );
        for ((what, x), (_, y)) in invariants(&a.metrics)
            .into_iter()
            .zip(invariants(&b.metrics))
        {
            assert!(
                rel(x, y) < 5e-3,
                "{name}: {what} {x} at {h} m, {y} at {} m",
                h / 2.0
            );
        }
        let peak = a.metrics.peak_station_intrusion_m;
        assert!(
            rel(peak, b.metrics.peak_station_intrusion_m) < 5e-3,
            "{name}: peak station intrusion {peak} vs {}",
            b.metrics.peak_station_intrusion_m
        );
        // The intrusion history, sample by sample, within 0.5 % of its peak
        // as well, and still within it two halvings further on (refining
        // does not take it away). Measured, the largest gap between
        // consecutive halvings from 4 cm to 2.5 mm, in % of the peak
        // (`broadside run SCENARIO --set contact.station_spacing_m=H`,
        // column occupant_intrusion_m):
        //   tz1      0.35 0.01 0.06 0.02
        //   tz2      0.81 0.35 0.10 0.15
        //   fmvss214 1.33 0.22 0.34 0.18
        //   camry    0.14 0.22 0.23 0.11
        // No rate is asserted: past 1 cm the gaps are about what the step
        // sequence itself moves (FMVSS 214 at rtol 1e-6: 0.44 % at 2/1 cm,
        // 0.09 % at 0.5/0.25 cm), docs/model.md section 3b.
        let fine = |k: f64| {
            run(
                &model(name, &[&format!("contact.station_spacing_m={}", h / k)]),
                true,
            )
        };
        let (quarter, eighth) = (fine(4.0), fine(8.0));
        let (d_h, d_fine) = (history_gap(&a, &b), history_gap(&quarter, &eighth));
        assert!(
            d_h < 5e-3 * peak && d_fine < 5e-3 * peak,
            "{name}: the station intrusion history differs by {d_h:e} m at {h} m against {} m, by {d_fine:e} m at {} m against {} m (peak {peak} m)",
            h / 2.0,
            h / 4.0,
            h / 8.0
        );
    }
}

/// The largest difference between two runs' station intrusion histories [m].
fn history_gap(a: &RunOutput, b: &RunOutput) -> f64 {
    a.history
        .iter()
        .zip(&b.history)
        .map(|(x, y)| (x.delta - y.delta).abs())
        .fold(0.0, f64::max)
}

/// No station commits a largest crush its neighbours are far from: A's
/// front is straight, so at a spacing finer than anything in the scenario
/// (0.2 mm) B's committed crush varies smoothly along the face, with steps
/// only where A's materials change, never a single station far above both
/// neighbours; and no zone reaches its depth. Before the commit bounded
/// the stations' observers by what their memories followed within the
/// step (`contact::profile::Scratch::seen`), TZ1 at 0.2 mm committed
/// 3.58 m at station 14223 between 0.07 m and 0.16 m (an observer carried
/// by a rate pulse narrower than the step), and flagged B7's depth. Now
/// (`broadside run data/scenarios/tz1.toml --set
/// contact.station_spacing_m=0.0002`, `b_profile_peak_m` in metrics.json):
/// at most 11 mm above the higher neighbour, at station 8091 (0.225 m
/// between 0.214 m and 0.214 m), an effect of its own (docs/model.md,
/// section 10), below the 20 mm asserted.
#[test]
fn a_fine_spacing_commits_no_single_station_spike() {
    let out = run(
        &model("tz1.toml", &["contact.station_spacing_m=0.0002"]),
        false,
    );
    let peak = &out.metrics.b_profile_peak_m;
    assert!(peak.len() > 10_000, "{} stations", peak.len());
    let (k, spike) = (1..peak.len() - 1)
        .map(|k| (k, peak[k] - peak[k - 1].max(peak[k + 1])))
        .fold((0, f64::MIN), |a, b| if b.1 > a.1 { b } else { a });
    assert!(
        spike < 0.02,
        "station {k} committed {} m between {} m and {} m",
        peak[k],
        peak[k - 1],
        peak[k + 1]
    );
    let deep: Vec<&str> = out
        .metrics
        .zones
        .iter()
        .filter(|z| z.depth_reached)
        .map(|z| z.zone.as_str())
        .collect();
    assert!(deep.is_empty(), "{deep:?} reached their depths at 0.2 mm");
}
