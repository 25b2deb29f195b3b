//! The summary a study prints when it ends: the runs, the design's
//! quality, the best layouts and the most influential factors.

use std::fmt::Write as _;

use super::layout_columns;
use super::{AnalysisRuns, Ranked, SensRow};
use crate::file::RankBy;
use crate::{RunReport, Study};

/// The summary printed when a study ends: the runs, the design's quality,
/// the best layouts, the most influential factors and the notes.
pub(super) fn summary(
    study: &Study,
    ranked: &[Ranked],
    sens: &[SensRow],
    notes: &[String],
    runs: &AnalysisRuns,
    report: Option<&RunReport>,
    wall_s: f64,
) -> String {
    let mut s = String::new();
    counts(&mut s, study, runs, report, wall_s);
    if let Some(q) = study.quality() {
        let _ = writeln!(
            s,
            "design quality: min distance {:.4}, CD2 {:.3e}, max |corr| {:.4}",
            q.min_distance, q.cd2, q.max_abs_correlation
        );
    }
    best_layouts(&mut s, study, ranked);
    influential(&mut s, study, sens);
    for n in notes {
        let _ = writeln!(s, "note: {n}");
    }
    s
}

/// The line of the runs: how many, ok and failed (by kind), and how fast
/// the runs of this call went.
fn counts(
    s: &mut String,
    study: &Study,
    runs: &AnalysisRuns,
    report: Option<&RunReport>,
    wall_s: f64,
) {
    let ok = runs.ok_count();
    let failed = runs.len() - ok;
    let kinds: Vec<String> = runs
        .failures()
        .iter()
        .map(|(k, n)| format!("{n} {k}"))
        .collect();
    let kinds = if kinds.is_empty() {
        String::new()
    } else {
        format!(": {}", kinds.join(", "))
    };
    let _ = write!(
        s,
        "study {}: {} runs ({ok} ok, {failed} failed{kinds})",
        study.file.name,
        ok + failed
    );
    match report {
        Some(r) if r.ran > 0 => {
            let _ = writeln!(
                s,
                "; {} run now in {wall_s:.2} s: {:.1} runs/s on {} thread{}",
                r.ran,
                r.throughput,
                r.threads,
                if r.threads == 1 { "" } else { "s" }
            );
        }
        Some(r) => {
            let _ = writeln!(s, "; all {} already finished", r.skipped);
        }
        None => {
            let _ = writeln!(s, "; merged");
        }
    }
}

/// The best five layouts with their objective, cost, constraints and
/// factor values.
fn best_layouts(s: &mut String, study: &Study, ranked: &[Ranked]) {
    let over = match &study.file.cross {
        Some(c) => format!(
            ", {} over {} levels of {}",
            if c.rank_by == RankBy::Mean {
                "mean"
            } else {
                "worst"
            },
            c.levels.len(),
            c.key
        ),
        None => String::new(),
    };
    let _ = writeln!(
        s,
        "best layouts ({}{over}; minimised):",
        study.file.objective.output
    );
    let cols = layout_columns(study);
    let row_of = |i: usize| study.row(i);
    for (k, r) in ranked.iter().take(5).enumerate() {
        let vals: Vec<String> = cols
            .iter()
            .map(|&c| {
                format!(
                    "{}={:.4}",
                    short(&study.columns[c].key),
                    row_of(r.sample)[c]
                )
            })
            .collect();
        let _ = writeln!(
            s,
            "  {}. layout {:>5}: {:.3} m/s, cost {:.3}, constraints {}  {}",
            k + 1,
            r.layout_id,
            r.objective,
            r.cost,
            if r.constraints_met { "met" } else { "NOT met" },
            vals.join(" ")
        );
    }
}

/// The three factors of largest index (PRCC, or total Sobol index) on the
/// objective, with their intervals.
fn influential(s: &mut String, study: &Study, sens: &[SensRow]) {
    let target = &study.file.objective.output;
    let measure = if study.saltelli.is_some() {
        "sobol_total"
    } else {
        "prcc"
    };
    let mut top: Vec<&SensRow> = sens
        .iter()
        .filter(|r| &r.output == target && r.measure == measure)
        .collect();
    top.sort_by(|a, b| b.value.abs().total_cmp(&a.value.abs()));
    let _ = writeln!(
        s,
        "most influential factors on {target} ({measure}, 95 % bootstrap interval):"
    );
    for r in top.iter().take(3) {
        let zero = if r.contains_zero {
            "  (interval contains 0: not distinguishable from 0)"
        } else {
            ""
        };
        let _ = writeln!(
            s,
            "  {:<40} {:+.3} [{:+.3}, {:+.3}]{zero}",
            r.factor, r.value, r.low, r.high
        );
    }
}

/// A factor key shortened for the summary (`car_b.zones.zone.2.width_m`:
/// `z2.w`).
fn short(key: &str) -> String {
    key.replace("car_b.zones.zone.", "z")
        .replace("stiffness_scale", "k")
        .replace("width_m", "w")
}
