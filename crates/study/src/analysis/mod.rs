//! After the runs: the ranking of the layouts, the sensitivity table,
//! `study.json` and the printed summary, one file each; this one writes
//! them.

use broadside_frames::StudyFolder;
use std::path::Path;

use broadside_frames::WriteOptions;
use serde_json::json;

use crate::runner::io;
use crate::{RunError, RunReport, Study};

mod ranking;
mod sensitivity;
mod summary;
mod tap;

pub use ranking::{Ranked, Ranking, rank, ranking_table};
use ranking::{layout_columns, write_ranking};
pub use sensitivity::{SensRow, sensitivity, sensitivity_table};
use summary::summary;
pub use tap::{AnalysisRuns, AnalysisTap, RunRow, RunsReader, analysis_outputs};

/// Write ranking, sensitivity and `study.json` into `out`; returns the summary to print.
pub fn write_outputs(
    study: &Study,
    runs: &AnalysisRuns,
    out: &Path,
    report: Option<&RunReport>,
    wall_s: f64,
) -> Result<String, RunError> {
    let ranking = rank(study, runs, out)?;
    let n_layouts = ranking.len();
    // The summary prints the best five; the rest is in the files.
    let ranked = ranking.get(0, 5).map_err(io(out))?;
    write_ranking(study, ranking, out)?;
    let (sens, notes) = sensitivity(study, runs, out)?;
    sensitivity_table(&sens)
        .write_parquet_with(&out.join(StudyFolder::SENSITIVITY), WriteOptions::CHECKED)?;
    let ok = runs.ok_count();
    let failed = runs.len() - ok;
    let throughput = report.map_or(0.0, |r| r.throughput);
    let j = json!({
        "name": study.file.name,
        "study_file": study.path.display().to_string(),
        "hash": study.hash,
        "study": study.file,
        "columns": study.columns.iter().map(|c| c.key.clone()).collect::<Vec<_>>(),
        "samples": study.n_samples,
        "layouts": n_layouts,
        "design_quality": study.quality().map(|q| json!({
            "min_distance": q.min_distance, "cd2": q.cd2, "max_abs_correlation": q.max_abs_correlation,
        })),
        "counts": { "ok": ok, "failed": failed, "failure_kinds": runs.failures() },
        "wall_time_s": wall_s,
        "runs_this_call": report.map_or(0, |r| r.ran),
        "threads": report.map_or(0, |r| r.threads),
        "throughput_runs_per_s": throughput,
        "sensitivity_notes": notes,
    });
    let text = serde_json::to_string_pretty(&j).expect("study.json serialises");
    broadside_frames::write_atomic_with(
        &out.join(StudyFolder::STUDY_JSON),
        text.as_bytes(),
        WriteOptions::CHECKED,
    )?;
    Ok(summary(study, &ranked, &sens, &notes, runs, report, wall_s))
}
