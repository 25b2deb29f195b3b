//! Physical laws on the shipped TZ1 scenario, under both contact models:
//! conservation, the energy ledger, mirror symmetry, convergence under a
//! tighter tolerance. The zone pairs run on `tz1-zone-pairs.toml` with the
//! bounds they always had; the crush profiles on `tz1.toml`, with their own
//! bounds where the model differs (each says why).

use crate::common::{metrics, model, rel, run};
use broadside_core::Sample;

fn momentum(m: &broadside_core::Model, s: &Sample) -> ([f64; 2], f64) {
    let mut p = [0.0; 2];
    let mut l = 0.0;
    for (k, body) in [&m.a, &m.b].into_iter().enumerate() {
        let c = &s.car[k];
        let (mb, md) = (body.mass, body.dummy.mass);
        p[0] += mb * c.vx + md * c.dummy_vx;
        p[1] += mb * c.vy + md * c.dummy_vy;
        l += mb * (c.x * c.vy - c.y * c.vx) + body.inertia * c.yaw_rate;
        l += md * (c.dummy_x * c.dummy_vy - c.dummy_y * c.dummy_vx);
    }
    (p, l)
}

/// Worst relative drift of the linear and the angular momentum (about the
/// origin) over the output grid of a frictionless TZ1 run.
fn momentum_drift(scenario: &str, sets: &[&str]) -> (f64, f64) {
    let mut all = vec!["road.mu=0"];
    all.extend_from_slice(sets);
    let m = model(scenario, &all);
    let out = run(&m, true);
    assert!(
        out.metrics.peak_contact_force_n > 1e5,
        "the cars did collide"
    );
    let (p0, l0) = momentum(&m, &out.history[0]);
    let pn = p0[0].hypot(p0[1]);
    let mut worst_p: f64 = 0.0;
    let mut worst_l: f64 = 0.0;
    for s in &out.history {
        let (p, l) = momentum(&m, s);
        worst_p = worst_p.max((p[0] - p0[0]).hypot(p[1] - p0[1]) / pn);
        worst_l = worst_l.max((l - l0).abs() / l0.abs());
    }
    (worst_p, worst_l)
}

fn momentum_is_conserved_without_road_friction(scenario: &str) {
    // A relative tolerance of 1e-6; the absolute one (on metres and metres
    // per second, where the states are of order 1 to 10) is set below it so
    // that the relative one governs. The grid samples lie inside steps, on
    // the dense output, so they carry its error as well as the steps'.
    let (p, l) = momentum_drift(scenario, &["solver.rtol=1e-6", "solver.atol=1e-8"]);
    assert!(
        p < 1e-9,
        "linear momentum drift {p:e} (relative), expected < 1e-9"
    );
    assert!(
        l < 1e-6,
        "angular momentum drift {l:e} (relative), expected < 1e-6"
    );
    // The angular drift is the integrator's error: it shrinks with the tolerance.
    let (p2, l2) = momentum_drift(scenario, &["solver.rtol=1e-8", "solver.atol=1e-10"]);
    assert!(p2 < 1e-9, "linear momentum drift {p2:e} at rtol 1e-8");
    assert!(
        l2 < 0.2 * l,
        "angular drift {l2:e} at rtol 1e-8 is not well below {l:e} at rtol 1e-6"
    );
    eprintln!("angular momentum drift: {l:.2e} at rtol 1e-6, {l2:.2e} at rtol 1e-8");
}

/// The ledger closes within `bound` of the kinetic energy lost, with the
/// solver settings `solver` added to each case.
fn energy_ledger_closes(scenario: &str, solver: &[&str], bound: f64) {
    for mut sets in [
        vec![],
        vec![
            "car_a.speed_kmh=60",
            "contact.restitution_rule=global_min_distance",
        ],
    ] {
        sets.extend_from_slice(solver);
        let m = metrics(scenario, &sets);
        let e = &m.energy;
        let terms = e.zone_work_j + e.friction_work_j + e.tyre_work_j + e.seat_damper_work_j;
        assert!(
            e.zone_work_j > 0.3 * e.kinetic_energy_lost_j,
            "zones absorb the bulk: {e:?}"
        );
        assert!(
            terms > 0.0
                && e.tyre_work_j >= 0.0
                && e.friction_work_j >= 0.0
                && e.seat_damper_work_j >= 0.0
        );
        let imbalance = e.imbalance_j.abs() / e.kinetic_energy_lost_j;
        assert!(
            imbalance < bound,
            "{scenario} {sets:?}: ledger off by {:.3} % of the kinetic energy lost: {e:?}",
            imbalance * 100.0
        );
        assert!(
            e.door_work_on_occupant_j > 0.0,
            "the door pushes the occupant: {e:?}"
        );
    }
}

/// The mirrored impact (B struck on its right side) gives the same metrics
/// within `bound`, both at the solver settings `tight`.
fn mirrored_impact_gives_the_same_metrics(scenario: &str, tight: [&str; 3], bound: f64) {
    let base = metrics(scenario, &tight);
    let mirror = metrics(
        scenario,
        &[
            tight[0],
            tight[1],
            tight[2],
            "car_b.zones.face=right",
            "car_a.heading_deg=90",
            "car_a.dummy.v_m=-0.37",
            "car_b.dummy.v_m=-0.40",
        ],
    );
    let pairs = [
        (
            "hip impact velocity",
            base.hip_impact_velocity_mps.unwrap(),
            mirror.hip_impact_velocity_mps.unwrap(),
        ),
        (
            "hip impact time",
            base.hip_impact_time_s.unwrap(),
            mirror.hip_impact_time_s.unwrap(),
        ),
        (
            "time to 0.2 m",
            base.time_to_200mm_s.unwrap(),
            mirror.time_to_200mm_s.unwrap(),
        ),
        ("delta-V A", base.delta_v_a_mps, mirror.delta_v_a_mps),
        ("delta-V B", base.delta_v_b_mps, mirror.delta_v_b_mps),
        (
            "peak force",
            base.peak_contact_force_n,
            mirror.peak_contact_force_n,
        ),
        (
            "energy absorbed",
            base.energy_absorbed_j,
            mirror.energy_absorbed_j,
        ),
        (
            "kinetic energy lost",
            base.kinetic_energy_lost_j,
            mirror.kinetic_energy_lost_j,
        ),
        (
            "contact duration",
            base.contact_duration_s.unwrap(),
            mirror.contact_duration_s.unwrap(),
        ),
        (
            "station intrusion",
            base.peak_station_intrusion_m,
            mirror.peak_station_intrusion_m,
        ),
    ];
    for (what, a, b) in pairs {
        assert!(
            rel(a, b) < bound,
            "{scenario} {what}: {a} vs mirrored {b} (relative {:.2e})",
            rel(a, b)
        );
    }
    assert_eq!(base.zones.len(), mirror.zones.len());
    for (za, zb) in base.zones.iter().zip(&mirror.zones) {
        for (what, a, b) in [
            ("peak intrusion", za.peak_intrusion_m, zb.peak_intrusion_m),
            (
                "residual intrusion",
                za.residual_intrusion_m,
                zb.residual_intrusion_m,
            ),
            ("energy", za.energy_j, zb.energy_j),
        ] {
            let r = rel(a, b);
            // A zone the cars barely touch (a few mm): its crush differs
            // by the bound of the largest one.
            let floor = base
                .zones
                .iter()
                .map(|z| z.peak_intrusion_m)
                .fold(0.0, f64::max);
            assert!(
                r < bound || (a - b).abs() < bound * floor,
                "{scenario} {} {what}: {a} vs {b} (relative {r:.2e})",
                za.zone
            );
        }
    }
    for (ca, cb) in base
        .contour_end_of_compression_m
        .iter()
        .zip(&mirror.contour_end_of_compression_m)
    {
        let floor = base
            .contour_end_of_compression_m
            .iter()
            .fold(0.0f64, |m, v| m.max(*v));
        assert!(
            rel(*ca, *cb) < bound || (ca - cb).abs() < bound * floor,
            "{scenario} contour: {ca} vs {cb}"
        );
    }
}

/// A tenfold tighter tolerance moves the hip impact velocity by less than
/// 1 % and every zone's peak intrusion crushed by at least `floor_m` by
/// less than `zone_bound`.
fn tighter_tolerance_changes_results_by_less_than_one_percent(
    scenario: &str,
    floor_m: f64,
    zone_bound: f64,
) {
    let base = metrics(scenario, &[]);
    let tight = metrics(scenario, &["solver.rtol=1e-5", "solver.atol=1e-7"]);
    let (h0, h1) = (
        base.hip_impact_velocity_mps.unwrap(),
        tight.hip_impact_velocity_mps.unwrap(),
    );
    assert!(
        rel(h0, h1) < 0.01,
        "hip impact velocity {h0} vs {h1} at rtol/10"
    );
    for (a, b) in base.zones.iter().zip(&tight.zones) {
        if a.peak_intrusion_m.max(b.peak_intrusion_m) < floor_m {
            continue;
        }
        assert!(
            rel(a.peak_intrusion_m, b.peak_intrusion_m) < zone_bound,
            "{}: peak {} vs {}",
            a.zone,
            a.peak_intrusion_m,
            b.peak_intrusion_m
        );
    }
}

fn reaching_a_zone_depth_is_reported(scenario: &str) {
    let m = metrics(scenario, &["car_b.zones.zone.2.depth_m=0.15"]);
    assert!(
        m.zones[2].depth_reached,
        "B3 crushed past 0.15 m: {:?}",
        m.zones[2]
    );
    assert!(
        m.warnings
            .iter()
            .any(|w| w.contains("zone depth reached") && w.contains("B3")),
        "warnings: {:?}",
        m.warnings
    );
}

/// A front zone made shallow (5 cm) is crushed past its depth, and the run
/// says which zone of car A.
fn reaching_a_front_zone_depth_is_reported(scenario: &str) {
    let m = metrics(scenario, &["car_a.zones.zone.2.depth_m=0.05"]);
    let hits: Vec<&String> = m
        .warnings
        .iter()
        .filter(|w| w.starts_with("zone depth reached: car A"))
        .collect();
    assert!(
        hits.len() == 1 && hits[0].contains("car A zone 3 (A3 engine block)"),
        "warnings: {:?}",
        m.warnings
    );
}

/// Every shipped scenario, at its shipped speeds, stays within its zones'
/// depths (B's side short of the occupant's seat centreline, A's front
/// short of its firewall; the zone files say how they were estimated).
fn no_shipped_scenario_reaches_a_zone_depth(scenarios: &[&str]) {
    for sc in scenarios {
        let m = metrics(sc, &[]);
        assert!(
            m.zones.iter().all(|z| !z.depth_reached)
                && !m.warnings.iter().any(|w| w.contains("zone depth reached")),
            "{sc}: {:?}",
            m.warnings
        );
    }
}

fn the_papers_global_switching_rule_runs_and_keeps_the_findings_close(scenario: &str) {
    // The paper's rule: one instant (the minimum of the COG distance) at which every spring turns.
    let paper = metrics(scenario, &["contact.restitution_rule=global_min_distance"]);
    let ours = metrics(scenario, &[]);
    assert!(paper.end_of_compression_s.is_some());
    // Before that instant both rules load the springs alike: the hip impact (at ~18 ms) is the same.
    let (a, b) = (
        paper.hip_impact_velocity_mps.unwrap(),
        ours.hip_impact_velocity_mps.unwrap(),
    );
    assert!(rel(a, b) < 1e-3, "hip impact {a} (paper's rule) vs {b}");
}

fn the_parted_step_limit_leaves_the_collision_alone(names: [&str; 2]) {
    // The longer steps come only after the first contact phase: everything
    // the collision decides is the same to the bit, and what happens after
    // (the dummies and tyres until the end of the run) within the tolerance.
    for name in names {
        let long = metrics(name, &[]);
        let short = metrics(name, &["solver.max_step_parted_s=0.005"]);
        assert!(
            long.steps < short.steps,
            "{name}: {} vs {} steps",
            long.steps,
            short.steps
        );
        assert_eq!(long.hip_impact_velocity_mps, short.hip_impact_velocity_mps);
        assert_eq!(long.contact_duration_s, short.contact_duration_s);
        assert_eq!(long.delta_v_a_mps, short.delta_v_a_mps);
        assert_eq!(long.peak_contact_force_n, short.peak_contact_force_n);
        let end = long.contact_end_s.unwrap();
        for (a, b) in long.zones.iter().zip(&short.zones) {
            if a.peak_time_s <= end {
                assert_eq!(a.peak_intrusion_m, b.peak_intrusion_m, "{name}: {}", a.zone);
            } else {
                // A peak in the secondary contact both runs have (TZ1 and
                // FMVSS 214: the cars touch again near 0.2 s).
                let (pa, pb) = (a.peak_intrusion_m, b.peak_intrusion_m);
                assert!(rel(pa, pb) < 1e-3, "{name}: {} {pa} vs {pb} m", a.zone);
            }
        }
        let (el, es) = (&long.energy, &short.energy);
        for (what, a, b) in [
            (
                "kinetic energy lost",
                el.kinetic_energy_lost_j,
                es.kinetic_energy_lost_j,
            ),
            ("tyre work", el.tyre_work_j, es.tyre_work_j),
            (
                "seat damper work",
                el.seat_damper_work_j,
                es.seat_damper_work_j,
            ),
            (
                "door contact work",
                el.door_contact_work_j,
                es.door_contact_work_j,
            ),
        ] {
            assert!(rel(a, b) < 1e-3, "{name}: {what} {a} vs {b} J");
        }
    }
}

mod zone_pairs {
    const TZ1: &str = "tz1-zone-pairs.toml";

    #[test]
    fn momentum_is_conserved_without_road_friction() {
        super::momentum_is_conserved_without_road_friction(TZ1);
    }

    #[test]
    fn energy_ledger_closes() {
        super::energy_ledger_closes(TZ1, &[], 0.01);
    }

    #[test]
    fn mirrored_impact_gives_the_same_metrics() {
        // Mirrored, the floating-point operations run in another order, so
        // the adaptive steps differ; at a tight tolerance that difference is
        // far below the 1e-6 asked of the law. The run ends with the first
        // contact phase (the grazing secondary contact would take most of
        // the steps).
        super::mirrored_impact_gives_the_same_metrics(
            TZ1,
            [
                "solver.rtol=1e-10",
                "solver.atol=1e-12",
                "solver.end_after_contact_s=0",
            ],
            1e-6,
        );
    }

    #[test]
    fn tighter_tolerance_changes_results_by_less_than_one_percent() {
        super::tighter_tolerance_changes_results_by_less_than_one_percent(TZ1, 0.0, 0.01);
    }

    #[test]
    fn reaching_a_zone_depth_is_reported() {
        super::reaching_a_zone_depth_is_reported(TZ1);
    }

    #[test]
    fn reaching_a_front_zone_depth_is_reported() {
        super::reaching_a_front_zone_depth_is_reported(TZ1);
    }

    #[test]
    fn no_shipped_scenario_reaches_a_zone_depth() {
        super::no_shipped_scenario_reaches_a_zone_depth(&[TZ1, "fmvss214-zone-pairs.toml"]);
    }

    #[test]
    fn the_papers_global_switching_rule_runs_and_keeps_the_findings_close() {
        super::the_papers_global_switching_rule_runs_and_keeps_the_findings_close(TZ1);
    }

    #[test]
    fn the_parted_step_limit_leaves_the_collision_alone() {
        super::the_parted_step_limit_leaves_the_collision_alone([TZ1, "fmvss214-zone-pairs.toml"]);
    }
}

mod profile {
    const TZ1: &str = "tz1.toml";

    #[test]
    fn momentum_is_conserved_without_road_friction() {
        super::momentum_is_conserved_without_road_friction(TZ1);
    }

    #[test]
    fn energy_ledger_closes_within_two_tenths_of_a_percent_at_rtol_1e_6() {
        super::energy_ledger_closes(TZ1, &["solver.rtol=1e-6", "solver.atol=1e-8"], 0.002);
    }

    #[test]
    fn mirrored_impact_gives_the_same_metrics() {
        // The stations' memory is committed at step ends, and the mirrored
        // run's steps end elsewhere (its floating-point operations run in
        // another order): its results differ by the memory's step
        // dependence, which the tolerance sets (see the tolerance test
        // below), not by the 1e-6 of a model whose memory changes only at
        // events. At rtol 1e-6 the largest difference measured is 9.9e-4
        // (B7's energy, whose split from A's follows the stations' crush
        // rates); the motion's metrics agree to 3.6e-4 (the kinetic energy
        // lost), the hip impact to 2e-14 (`broadside run
        // data/scenarios/tz1.toml` with and without the mirror's --set
        // below, at these tolerances).
        super::mirrored_impact_gives_the_same_metrics(
            TZ1,
            [
                "solver.rtol=1e-6",
                "solver.atol=1e-8",
                "solver.end_after_contact_s=0",
            ],
            2e-3,
        );
    }

    #[test]
    fn tighter_tolerance_changes_results_by_less_than_one_percent() {
        // The metrics of the collision to 1 % (the list).
        let base = crate::common::metrics(TZ1, &[]);
        let tight = crate::common::metrics(TZ1, &["solver.rtol=1e-5", "solver.atol=1e-7"]);
        for (what, a, b) in [
            ("delta-V A", base.delta_v_a_mps, tight.delta_v_a_mps),
            ("delta-V B", base.delta_v_b_mps, tight.delta_v_b_mps),
            (
                "contact duration",
                base.contact_duration_s.unwrap(),
                tight.contact_duration_s.unwrap(),
            ),
            (
                "peak force",
                base.peak_contact_force_n,
                tight.peak_contact_force_n,
            ),
            (
                "energy absorbed",
                base.energy_absorbed_j,
                tight.energy_absorbed_j,
            ),
            (
                "hip impact time",
                base.hip_impact_time_s.unwrap(),
                tight.hip_impact_time_s.unwrap(),
            ),
            (
                "station intrusion",
                base.peak_station_intrusion_m,
                tight.peak_station_intrusion_m,
            ),
        ] {
            assert!(super::rel(a, b) < 0.01, "{what}: {a} vs {b} at rtol/10");
        }
        // The zones A's front stays on (B3-B6, crushed by 15 cm and more) to
        // 1 %. The zones A's corners slide over (B1 by 2 mm as A's corner
        // leaves it in the first 15 ms, the A-pillar B2 by 13 cm and the
        // rear wheel B7 by 4.5 cm as A's corners sweep them) are crushed by
        // stations loaded for about a step each, whose peaks a memory
        // committed at step ends follows less closely. Measured between
        // rtol 1e-4 and 1e-5 (`broadside run data/scenarios/tz1.toml [--set
        // solver.rtol=1e-5 --set solver.atol=1e-7]`, zones' peak_intrusion_m):
        // B1 7 % of its 1.8 mm, B2 2.2 %, B7 1.5e-4. The floor leaves out
        // B1, B2 and B7 together (B7 lies below B2's crush).
        super::tighter_tolerance_changes_results_by_less_than_one_percent(TZ1, 0.15, 0.01);
    }

    #[test]
    fn reaching_a_zone_depth_is_reported() {
        super::reaching_a_zone_depth_is_reported(TZ1);
    }

    #[test]
    fn reaching_a_front_zone_depth_is_reported() {
        super::reaching_a_front_zone_depth_is_reported(TZ1);
    }

    #[test]
    fn no_shipped_scenario_reaches_a_zone_depth() {
        super::no_shipped_scenario_reaches_a_zone_depth(&[
            TZ1,
            "tz2.toml",
            "fmvss214.toml",
            "camry-10146-accord.toml",
        ]);
    }

    #[test]
    fn the_papers_global_switching_rule_runs_and_keeps_the_findings_close() {
        super::the_papers_global_switching_rule_runs_and_keeps_the_findings_close(TZ1);
    }

    #[test]
    fn the_parted_step_limit_leaves_the_collision_alone() {
        super::the_parted_step_limit_leaves_the_collision_alone([TZ1, "fmvss214.toml"]);
    }
}
