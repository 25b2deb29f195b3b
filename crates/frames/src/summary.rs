//! The summary `broadside run` prints: every scalar metric of
//! [`SCALARS`], a table of the [`ZONE_SCALARS`] of car B's zones, the
//! warnings. It comes from the same definitions as `metrics.json` and the
//! metric columns of `runs.parquet`. A run against a rigid barrier has no
//! car B: its summary leaves out what only car B has.

use std::fmt::Write as _;

use broadside_core::Metrics;

use crate::metrics::{Get, SCALARS, Scalar, Show, ZONE_SCALARS, ZoneGet};

/// Width of the label column.
const LABEL: usize = 40;
/// Width of a zone's column.
const ZONE: usize = 9;

fn number(v: f64, show: Show) -> String {
    format!("{:.*}", show.decimals, v * show.scale)
}

fn with_unit(text: String, show: Show) -> String {
    if show.unit.is_empty() {
        text
    } else {
        format!("{text} {}", show.unit)
    }
}

fn flag(b: bool) -> String {
    if b { "yes" } else { "no" }.to_string()
}

/// What the summary prints for a missing value of `d`: a run in which the
/// cars never touched says so instead of naming a missed hip.
fn absent(d: &Scalar, m: &Metrics) -> &'static str {
    if m.contact_start_s.is_none() && d.name == "hip_impact_velocity_mps" {
        "none (the cars did not touch)"
    } else {
        d.absent
    }
}

/// What car A struck.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Struck {
    /// Car B.
    Car,
    /// A rigid barrier (`[barrier]` in the scenario).
    Barrier,
}

impl Struck {
    /// What car A strikes in `model`.
    pub fn of(model: &broadside_core::Model) -> Self {
        if model.barrier.is_some() {
            Struck::Barrier
        } else {
            Struck::Car
        }
    }
}

/// The metrics only a struck car has (its occupant, its zones, its
/// delta-V), left out of a barrier run's summary.
pub const CAR_B_ONLY: &[&str] = &[
    "hip_impact_velocity_mps",
    "hip_impact_time_s",
    "time_to_200mm_s",
    "max_zone_time_to_200mm_s",
    "delta_v_b_mps",
    "peak_station_intrusion_m",
    "depth_reached",
    "hip_impact_v_def_mps",
    "hip_impact_v_dum_mps",
];

/// The summary of a run's metrics; `struck`: what car A struck.
pub fn run_summary(m: &Metrics, struck: Struck) -> String {
    let mut s = String::new();
    for d in SCALARS {
        if struck == Struck::Barrier && CAR_B_ONLY.contains(&d.name) {
            continue;
        }
        let value = match d.get {
            Get::F64(g) => g(m).map_or_else(
                || absent(d, m).to_string(),
                |v| with_unit(number(v, d.show), d.show),
            ),
            Get::Bool(g) => flag(g(m)),
            Get::U32(g) => g(m).to_string(),
            Get::U64(g) => g(m).to_string(),
        };
        let _ = writeln!(s, "{:<LABEL$}{value}", d.label);
    }
    match struck {
        Struck::Car => zone_table(&mut s, m),
        Struck::Barrier => {
            let _ = writeln!(
                s,
                "{:<LABEL$}a rigid barrier (its load-cell columns' forces: barrier_column<j>_force_n in history.parquet)",
                "struck"
            );
        }
    }
    for w in &m.warnings {
        let _ = writeln!(s, "warning: {w}");
    }
    s
}

/// The table of car B's zones: a column per zone, a row per [`ZONE_SCALARS`].
fn zone_table(s: &mut String, m: &Metrics) {
    let _ = writeln!(s, "zones of car B:");
    for (j, z) in m.zones.iter().enumerate() {
        let _ = writeln!(s, "  {}  {}", j + 1, z.zone);
    }
    let _ = write!(s, "{:<LABEL$}", "");
    for j in 0..m.zones.len() {
        let _ = write!(s, "{:>ZONE$}", j + 1);
    }
    let _ = writeln!(s);
    for d in ZONE_SCALARS {
        let label = if d.show.unit.is_empty() {
            d.label.to_string()
        } else {
            format!("{} [{}]", d.label, d.show.unit)
        };
        let _ = write!(s, "{label:<LABEL$}");
        for j in 0..m.zones.len() {
            let cell = match d.get {
                ZoneGet::F64(g) => g(m, j).map_or_else(|| "-".to_string(), |v| number(v, d.show)),
                ZoneGet::Bool(g) => g(m, j).map_or_else(|| "-".to_string(), flag),
            };
            let _ = write!(s, "{cell:>ZONE$}");
        }
        let _ = writeln!(s);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use broadside_core::{Model, RunOptions, simulate, test_models};

    #[test]
    fn every_metric_has_its_line_and_every_zone_its_column() {
        let model =
            Model::from_spec(&test_models::linear_central(1000.0, 1200.0, 2.0e6, 10.0)).unwrap();
        let m = simulate(&model, RunOptions::default()).unwrap().metrics;
        let text = run_summary(&m, Struck::Car);
        for d in SCALARS {
            assert!(
                text.lines().any(|l| l.starts_with(d.label)),
                "no line for {}:\n{text}",
                d.name
            );
        }
        let peak = text
            .lines()
            .find(|l| l.starts_with("peak intrusion [m]"))
            .unwrap();
        let cells: Vec<&str> = peak["peak intrusion [m]".len()..]
            .split_whitespace()
            .collect();
        assert_eq!(cells.len(), m.zones.len(), "{peak}");
        assert_eq!(cells[0], format!("{:.3}", m.zones[0].peak_intrusion_m));
        let dv = format!("{:.2} km/h", m.delta_v_a_mps * 3.6);
        assert!(text.contains(&dv), "{dv} not in\n{text}");
    }

    #[test]
    fn a_barrier_runs_summary_leaves_out_what_only_car_b_has() {
        for name in CAR_B_ONLY {
            assert!(
                SCALARS.iter().any(|d| d.name == *name),
                "{name} is no metric"
            );
        }
        let spec = test_models::linear_barrier(
            1200.0,
            2.0e6,
            10.0,
            broadside_core::spec::ContactModelKind::Profile,
        );
        let model = Model::from_spec(&spec).unwrap();
        assert_eq!(Struck::of(&model), Struck::Barrier);
        let m = simulate(&model, RunOptions::default()).unwrap().metrics;
        let text = run_summary(&m, Struck::of(&model));
        for d in SCALARS {
            let listed = text.lines().any(|l| l.starts_with(d.label));
            assert_eq!(
                listed,
                !CAR_B_ONLY.contains(&d.name),
                "{}: listed {listed}:\n{text}",
                d.name
            );
        }
        assert!(!text.contains("zones of car B"), "{text}");
        assert!(text.contains("a rigid barrier"), "{text}");
    }
}
