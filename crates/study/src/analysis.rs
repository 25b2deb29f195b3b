//! After the runs: the ranking of the layouts, the sensitivity table,
//! `study.json` and the printed summary.

use std::fmt::Write as _;
use std::path::Path;

use broadside_frames::study::{Table, Values};
use serde_json::json;

use crate::file::{ColumnRole, RankBy};
use crate::{
    Bootstrap, Design, RunError, RunReport, Study, correlation_sensitivity, sobol_indices,
};

/// One ranked layout.
#[derive(Clone, Debug)]
pub struct Ranked {
    pub layout_id: u64,
    pub objective: f64,
    pub constraints_met: bool,
    pub cost: f64,
    /// First sample of the layout.
    pub sample: usize,
}

/// The columns of the runs table that [`rank`], the sensitivity analysis and
/// [`write_outputs`] read: the ids, the status, the factors, the objective,
/// the constraints' quantities and the sensitivity outputs. A study keeps
/// only these in memory (about 16 bytes per value), the rest stays on disk.
pub fn analysis_columns(study: &Study) -> Vec<String> {
    let mut v: Vec<String> = ["sample_id", "layout_id", "status", "depth_reached"]
        .into_iter()
        .map(String::from)
        .collect();
    v.extend(study.columns.iter().map(|c| c.key.clone()));
    v.push(study.file.objective.output.clone());
    v.push("peak_station_intrusion_m".into());
    v.push("peak_contact_force_n".into());
    v.extend(study.file.sensitivity.outputs.iter().cloned());
    v.sort();
    v.dedup();
    v
}

fn col(runs: &Table, name: &str) -> Vec<f64> {
    runs.f64s(name)
        .unwrap_or_else(|| vec![f64::NAN; runs.height()])
}

/// Layouts best first: constraints met, then smallest objective, then
/// smallest cost, then layout id.
// One index runs over several parallel columns of the runs table.
#[allow(clippy::needless_range_loop)]
pub fn rank(study: &Study, runs: &Table) -> Vec<Ranked> {
    let ids = runs.u64s("sample_id").unwrap_or_default();
    let layout = runs.u64s("layout_id").unwrap_or_default();
    let ok: Vec<bool> = match runs.get("status") {
        Some(Values::Str(s)) => s.iter().map(|s| s == "ok").collect(),
        _ => vec![false; ids.len()],
    };
    let obj = col(runs, &study.file.objective.output);
    let intr = col(runs, "peak_station_intrusion_m");
    let force = col(runs, "peak_contact_force_n");
    let depth: Vec<bool> = match runs.get("depth_reached") {
        Some(Values::Bool(b)) => b.iter().map(|b| b.unwrap_or(false)).collect(),
        _ => vec![false; ids.len()],
    };
    let c = &study.file.constraints;
    let mean = study
        .file
        .cross
        .as_ref()
        .is_some_and(|c| c.rank_by == RankBy::Mean);
    let mut out: Vec<Ranked> = Vec::new();
    let mut r = 0;
    while r < ids.len() {
        let l = layout[r];
        let mut e = r;
        while e < ids.len() && layout[e] == l {
            e += 1;
        }
        let mut values = Vec::new();
        let mut met = true;
        for i in r..e {
            if !ok[i] {
                values.push(f64::NAN);
                met = false;
                continue;
            }
            values.push(if obj[i].is_finite() {
                obj[i]
            } else {
                study.file.objective.missing_value
            });
            let over = |v: f64, m: f64| v.is_nan() || v > m;
            if c.max_peak_station_intrusion_m
                .is_some_and(|m| over(intr[i], m))
                || c.max_peak_contact_force_n
                    .is_some_and(|m| over(force[i], m))
                || (c.forbid_depth_reached && depth[i])
            {
                met = false;
            }
        }
        let objective = if values.iter().any(|v| v.is_nan()) {
            f64::NAN
        } else if mean {
            values.iter().sum::<f64>() / values.len() as f64
        } else {
            values.iter().copied().fold(f64::NEG_INFINITY, f64::max)
        };
        let sample = ids[r] as usize;
        out.push(Ranked {
            layout_id: l,
            objective,
            constraints_met: met,
            cost: study.cost(study.row(sample)),
            sample,
        });
        r = e;
    }
    out.sort_by(|a, b| {
        b.constraints_met
            .cmp(&a.constraints_met)
            .then(a.objective.is_nan().cmp(&b.objective.is_nan()))
            .then(a.objective.total_cmp(&b.objective))
            .then(a.cost.total_cmp(&b.cost))
            .then(a.layout_id.cmp(&b.layout_id))
    });
    out
}

/// The layout's factor columns (the crossed key is not a layout factor).
fn layout_columns(study: &Study) -> Vec<usize> {
    (0..study.columns.len())
        .filter(|&c| study.columns[c].role != ColumnRole::Cross)
        .collect()
}

/// `ranking.parquet` / `ranking.csv`.
pub fn ranking_table(study: &Study, ranked: &[Ranked]) -> Table {
    let mut t = Table::new();
    t.push(
        "rank",
        Values::U64((1..=ranked.len() as u64).map(Some).collect()),
    );
    t.push(
        "layout_id",
        Values::U64(ranked.iter().map(|r| Some(r.layout_id)).collect()),
    );
    t.push(
        "objective_mps",
        Values::F64(
            ranked
                .iter()
                .map(|r| r.objective.is_finite().then_some(r.objective))
                .collect(),
        ),
    );
    t.push(
        "constraints_met",
        Values::Bool(ranked.iter().map(|r| Some(r.constraints_met)).collect()),
    );
    t.push(
        "cost",
        Values::F64(ranked.iter().map(|r| Some(r.cost)).collect()),
    );
    for c in layout_columns(study) {
        t.push(
            study.columns[c].key.clone(),
            Values::F64(
                ranked
                    .iter()
                    .map(|r| Some(study.row(r.sample)[c]))
                    .collect(),
            ),
        );
    }
    t
}

/// One row of the sensitivity table.
#[derive(Clone, Debug)]
pub struct SensRow {
    pub output: String,
    pub factor: String,
    pub measure: &'static str,
    pub value: f64,
    pub low: f64,
    pub high: f64,
    pub contains_zero: bool,
}

/// PRCC and SRC of each output on the factor columns (less the last width
/// of the composition, which the others fix, and constant columns); Sobol
/// indices on the hypercube columns of a Saltelli design. Analyses that
/// cannot be done (too few ok runs, a constant output) are noted.
pub fn sensitivity(study: &Study, runs: &Table) -> (Vec<SensRow>, Vec<String>) {
    let mut rows = Vec::new();
    let mut notes = Vec::new();
    let s = &study.file.sensitivity;
    let boot = Bootstrap {
        resamples: s.resamples.max(1),
        confidence: s.confidence,
        seed: study.file.seed,
    };
    let n = runs.height();
    let last_width = study
        .columns
        .iter()
        .rposition(|c| matches!(c.role, ColumnRole::Width { .. }));
    let factor_cols: Vec<usize> = (0..study.columns.len())
        .filter(|&c| Some(c) != last_width)
        .filter(|&c| {
            let v = col(runs, &study.columns[c].key);
            v.iter().any(|x| *x != v[0])
        })
        .collect();
    for out in &s.outputs {
        let y = col(runs, out);
        if !factor_cols.is_empty() {
            let mut x = Vec::with_capacity(n * factor_cols.len());
            let cols: Vec<Vec<f64>> = factor_cols
                .iter()
                .map(|&c| col(runs, &study.columns[c].key))
                .collect();
            for i in 0..n {
                for c in &cols {
                    x.push(c[i]);
                }
            }
            match Design::new(n, factor_cols.len(), x)
                .map_err(|e| e.to_string())
                .and_then(|d| correlation_sensitivity(&d, &y, &boot).map_err(|e| e.to_string()))
            {
                Ok(rep) => {
                    for f in &rep.factors {
                        let name = study.columns[factor_cols[f.factor]].key.clone();
                        for (m, e) in [("prcc", f.prcc), ("src", f.src)] {
                            rows.push(SensRow {
                                output: out.clone(),
                                factor: name.clone(),
                                measure: m,
                                value: e.value,
                                low: e.low,
                                high: e.high,
                                contains_zero: e.interval_contains_zero,
                            });
                        }
                    }
                }
                Err(e) => notes.push(format!("{out}: no PRCC/SRC: {e}")),
            }
        }
        if let Some((n_base, d)) = study.saltelli {
            match sobol_indices(n_base, d, &y, &boot) {
                Ok(rep) => {
                    for f in &rep.factors {
                        for (m, e) in [("sobol_first", f.first_order), ("sobol_total", f.total)] {
                            rows.push(SensRow {
                                output: out.clone(),
                                factor: study.unit_names[f.factor].clone(),
                                measure: m,
                                value: e.value,
                                low: e.low,
                                high: e.high,
                                contains_zero: e.interval_contains_zero,
                            });
                        }
                    }
                }
                Err(e) => notes.push(format!("{out}: no Sobol indices: {e}")),
            }
        }
    }
    (rows, notes)
}

/// `sensitivity.parquet`.
pub fn sensitivity_table(rows: &[SensRow]) -> Table {
    let f = |g: fn(&SensRow) -> f64| {
        Values::F64(
            rows.iter()
                .map(|r| Some(g(r)).filter(|v| v.is_finite()))
                .collect(),
        )
    };
    let mut t = Table::new();
    t.push(
        "output",
        Values::Str(rows.iter().map(|r| r.output.clone()).collect()),
    );
    t.push(
        "factor",
        Values::Str(rows.iter().map(|r| r.factor.clone()).collect()),
    );
    t.push(
        "measure",
        Values::Str(rows.iter().map(|r| r.measure.to_string()).collect()),
    );
    t.push("value", f(|r| r.value));
    t.push("low", f(|r| r.low));
    t.push("high", f(|r| r.high));
    t.push(
        "contains_zero",
        Values::Bool(rows.iter().map(|r| Some(r.contains_zero)).collect()),
    );
    t
}

/// Write ranking, sensitivity and `study.json` into `out`; returns the summary to print.
pub fn write_outputs(
    study: &Study,
    runs: &Table,
    out: &Path,
    report: Option<&RunReport>,
    wall_s: f64,
) -> Result<String, RunError> {
    let ranked = rank(study, runs);
    let rt = ranking_table(study, &ranked);
    rt.write_parquet(&out.join("ranking.parquet"))?;
    rt.write_csv(&out.join("ranking.csv"))?;
    let (sens, notes) = sensitivity(study, runs);
    sensitivity_table(&sens).write_parquet(&out.join("sensitivity.parquet"))?;
    let ok = match runs.get("status") {
        Some(Values::Str(s)) => s.iter().filter(|s| *s == "ok").count(),
        _ => 0,
    };
    let failed = runs.height() - ok;
    let throughput = report.map_or(0.0, |r| r.throughput);
    let j = json!({
        "name": study.file.name,
        "study_file": study.path.display().to_string(),
        "hash": study.hash,
        "study": study.file,
        "columns": study.columns.iter().map(|c| c.key.clone()).collect::<Vec<_>>(),
        "samples": study.n_samples,
        "layouts": ranked.len(),
        "design_quality": study.quality.map(|q| json!({
            "min_distance": q.min_distance, "cd2": q.cd2, "max_abs_correlation": q.max_abs_correlation,
        })),
        "counts": { "ok": ok, "failed": failed },
        "wall_time_s": wall_s,
        "runs_this_call": report.map_or(0, |r| r.ran),
        "threads": report.map_or(0, |r| r.threads),
        "throughput_runs_per_s": throughput,
        "sensitivity_notes": notes,
    });
    let text = serde_json::to_string_pretty(&j).expect("study.json serialises");
    broadside_frames::write_atomic(&out.join("study.json"), text.as_bytes())?;
    Ok(summary(
        study, &ranked, &sens, &notes, ok, failed, report, wall_s,
    ))
}

#[allow(clippy::too_many_arguments)]
fn summary(
    study: &Study,
    ranked: &[Ranked],
    sens: &[SensRow],
    notes: &[String],
    ok: usize,
    failed: usize,
    report: Option<&RunReport>,
    wall_s: f64,
) -> String {
    let mut s = String::new();
    let _ = write!(
        s,
        "study {}: {} runs ({ok} ok, {failed} failed)",
        study.file.name,
        ok + failed
    );
    match report {
        Some(r) if r.ran > 0 => {
            let _ = writeln!(
                s,
                "; {} run now in {wall_s:.2} s: {:.1} runs/s on {} threads",
                r.ran, r.throughput, r.threads
            );
        }
        Some(r) => {
            let _ = writeln!(s, "; all {} already finished", r.skipped);
        }
        None => {
            let _ = writeln!(s, "; merged");
        }
    }
    if let Some(q) = study.quality {
        let _ = writeln!(
            s,
            "design quality: min distance {:.4}, CD2 {:.3e}, max |corr| {:.4}",
            q.min_distance, q.cd2, q.max_abs_correlation
        );
    }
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
    for (k, r) in ranked.iter().take(5).enumerate() {
        let vals: Vec<String> = cols
            .iter()
            .map(|&c| {
                format!(
                    "{}={:.4}",
                    short(&study.columns[c].key),
                    study.row(r.sample)[c]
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
    for n in notes {
        let _ = writeln!(s, "note: {n}");
    }
    s
}

fn short(key: &str) -> String {
    key.replace("car_b.zones.zone.", "z")
        .replace("stiffness_scale", "k")
        .replace("width_m", "w")
}
