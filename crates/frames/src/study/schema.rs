//! The column types and the column lists of the study tables (the runs
//! table's metric columns are defined in [`crate::metrics`]).

/// The type of a column of the runs table.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Kind {
    /// Floats.
    F64,
    /// Unsigned 64-bit integers.
    U64,
    /// Unsigned 32-bit integers.
    U32,
    /// Flags.
    Bool,
    /// Text.
    Str,
}

/// Columns of `sensitivity.parquet`.
pub const SENSITIVITY_COLUMNS: [&str; 7] = [
    "output",
    "factor",
    "measure",
    "value",
    "low",
    "high",
    "contains_zero",
];

/// Leading columns of `ranking.parquet` (the layout's factor columns follow).
pub const RANKING_COLUMNS: [&str; 5] = [
    "rank",
    "layout_id",
    "objective_mps",
    "constraints_met",
    "cost",
];

#[cfg(test)]
mod tests {
    use crate::metrics::{MetricColumns, metric_columns};

    #[test]
    fn metric_schema_names_the_zone_columns() {
        let c = metric_columns(7);
        let names: Vec<&str> = c.iter().map(|c| c.0.as_str()).collect();
        for n in [
            "status",
            "failure_kind",
            "hip_impact_velocity_mps",
            "depth_reached",
            "b_zone7_intrusion_80ms_m",
            "b_zone1_intrusion_eoc_m",
        ] {
            assert!(names.contains(&n), "{n} missing from {names:?}");
        }
        let mut m = MetricColumns::new(7);
        m.push_failed(
            crate::metrics::FailureKind::StepCollapse,
            "step size collapsed",
        );
        let t = m.finish();
        assert_eq!(t.height(), 1);
        assert_eq!(t.names.len(), c.len());
    }
}
