//! After the runs: the ranking of the layouts, the sensitivity table,
//! `study.json` and the printed summary.

use std::fmt::Write as _;
use std::path::Path;

use broadside_frames::study::{Frame, Table, Values};
use serde_json::json;

use crate::file::{ColumnRole, RankBy};
use crate::sensitivity::correlation_sensitivity_columns;
use crate::{Bootstrap, RunError, RunReport, Study, sobol_indices};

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

/// The metric columns of the runs table that [`rank`] and the sensitivity
/// analysis read besides the status flags: the objective, the constraints'
/// quantities and the sensitivity outputs (sorted, once each).
pub fn analysis_outputs(study: &Study) -> Vec<String> {
    let mut v = vec![
        study.file.objective.output.clone(),
        "peak_station_intrusion_m".into(),
        "peak_contact_force_n".into(),
    ];
    v.extend(study.file.sensitivity.outputs.iter().cloned());
    v.sort();
    v.dedup();
    v
}

/// What the ranking and the sensitivity analysis read of the finished runs,
/// a row per sample in id order: the flags and [`analysis_outputs`] as
/// plain vectors (a byte a flag, 8 bytes a value; the factor values are
/// the study's design). Everything else stays in `runs.parquet`.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct AnalysisRuns {
    /// Sample id of the first row: row `r` is sample `first_id + r`.
    pub first_id: usize,
    /// `status == "ok"`, one per row.
    pub ok: Vec<bool>,
    /// `depth_reached` (a null as false), one per row.
    pub depth_reached: Vec<bool>,
    /// Names of [`AnalysisRuns::values`].
    pub names: Vec<String>,
    /// One column per name, one value per row (a null or a missing column as NaN).
    pub values: Vec<Vec<f64>>,
}

impl AnalysisRuns {
    /// No rows yet; the first row will be sample `first_id`.
    pub fn new(study: &Study, first_id: usize) -> Self {
        Self::with_outputs(analysis_outputs(study), first_id)
    }

    /// No rows yet, keeping the columns `names` besides the flags.
    pub fn with_outputs(names: Vec<String>, first_id: usize) -> Self {
        AnalysisRuns {
            first_id,
            ok: Vec::new(),
            depth_reached: Vec::new(),
            values: vec![Vec::new(); names.len()],
            names,
        }
    }

    /// Number of rows.
    pub fn len(&self) -> usize {
        self.ok.len()
    }

    pub fn is_empty(&self) -> bool {
        self.ok.is_empty()
    }

    /// Sample id of row `r`.
    pub fn id(&self, r: usize) -> usize {
        self.first_id + r
    }

    /// Room for `additional` more rows (no reallocation while they are appended).
    pub fn reserve(&mut self, additional: usize) {
        self.ok.reserve_exact(additional);
        self.depth_reached.reserve_exact(additional);
        self.values
            .iter_mut()
            .for_each(|v| v.reserve_exact(additional));
    }

    /// The column `name` (NaN for every row if it is not one of [`AnalysisRuns::names`]).
    pub fn column(&self, name: &str) -> std::borrow::Cow<'_, [f64]> {
        match self.names.iter().position(|n| n == name) {
            Some(k) => std::borrow::Cow::Borrowed(&self.values[k]),
            None => std::borrow::Cow::Owned(vec![f64::NAN; self.len()]),
        }
    }

    /// Appends the rows of a runs table whose sample ids follow on from
    /// the rows held (`first_id + len`, `+ 1`, ...); returns false, adding
    /// nothing, if they do not (a run is missing or out of order).
    pub fn append(&mut self, t: &Table) -> bool {
        let h = t.height();
        let ids = t.u64s("sample_id").unwrap_or_default();
        let next = self.id(self.len()) as u64;
        if ids.len() != h || ids.iter().enumerate().any(|(k, &i)| i != next + k as u64) {
            return false;
        }
        match t.get("status") {
            Some(Values::Str(s)) => self.ok.extend(s.iter().map(|s| s == "ok")),
            _ => self.ok.extend(std::iter::repeat_n(false, h)),
        }
        match t.get("depth_reached") {
            Some(Values::Bool(b)) => self
                .depth_reached
                .extend(b.iter().map(|b| b.unwrap_or(false))),
            _ => self.depth_reached.extend(std::iter::repeat_n(false, h)),
        }
        for (n, v) in self.names.iter().zip(self.values.iter_mut()) {
            match t.f64s(n) {
                Some(c) => v.extend_from_slice(&c),
                None => v.extend(std::iter::repeat_n(f64::NAN, h)),
            }
        }
        true
    }
}

/// The columns of the runs table that [`AnalysisRuns::append`] reads.
pub fn analysis_columns(study: &Study) -> Vec<String> {
    let mut v: Vec<String> = ["sample_id", "status", "depth_reached"]
        .into_iter()
        .map(String::from)
        .collect();
    v.extend(analysis_outputs(study));
    v
}

/// Layouts best first: constraints met, then smallest objective, then
/// smallest cost, then layout id.
// One index runs over several parallel columns of the runs table.
#[allow(clippy::needless_range_loop)]
pub fn rank(study: &Study, runs: &AnalysisRuns) -> Vec<Ranked> {
    let n = runs.len();
    let layout = |r: usize| study.layout_id(runs.id(r));
    let ok = &runs.ok;
    let obj = runs.column(&study.file.objective.output);
    let intr = runs.column("peak_station_intrusion_m");
    let force = runs.column("peak_contact_force_n");
    let depth = &runs.depth_reached;
    let c = &study.file.constraints;
    let mean = study
        .file
        .cross
        .as_ref()
        .is_some_and(|c| c.rank_by == RankBy::Mean);
    let mut out: Vec<Ranked> = Vec::new();
    let mut r = 0;
    while r < n {
        let l = layout(r);
        let mut e = r;
        while e < n && layout(e) == l {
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
        let sample = runs.id(r);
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
pub fn ranking_table(study: &Study, ranked: &[Ranked]) -> Frame {
    let mut t = Frame::new();
    t.u64("rank", (1..=ranked.len() as u64).collect());
    t.u64("layout_id", ranked.iter().map(|r| r.layout_id).collect());
    t.opt_f64(
        "objective_mps",
        ranked
            .iter()
            .map(|r| r.objective.is_finite().then_some(r.objective)),
    );
    t.bool(
        "constraints_met",
        ranked.iter().map(|r| r.constraints_met).collect(),
    );
    t.f64("cost", ranked.iter().map(|r| r.cost).collect());
    for c in layout_columns(study) {
        t.f64(
            &study.columns[c].key,
            ranked.iter().map(|r| study.row(r.sample)[c]).collect(),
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
pub fn sensitivity(study: &Study, runs: &AnalysisRuns) -> (Vec<SensRow>, Vec<String>) {
    let mut rows = Vec::new();
    let mut notes = Vec::new();
    let s = &study.file.sensitivity;
    let boot = Bootstrap {
        resamples: s.resamples.max(1),
        confidence: s.confidence,
        seed: study.file.seed,
    };
    let n = runs.len();
    // The factor values of row `r` are the design's (the runs table holds copies).
    let x = |r: usize, c: usize| study.row(runs.id(r))[c];
    let last_width = study
        .columns
        .iter()
        .rposition(|c| matches!(c.role, ColumnRole::Width { .. }));
    let factor_cols: Vec<usize> = (0..study.columns.len())
        .filter(|&c| Some(c) != last_width)
        .filter(|&c| (0..n).any(|r| x(r, c) != x(0, c)))
        .collect();
    for out in &s.outputs {
        let y = runs.column(out);
        if !factor_cols.is_empty() {
            // Column-major, usable rows only: what the analysis works on,
            // without a row-major copy of the design first.
            let usable: Vec<usize> = (0..n)
                .filter(|&r| y[r].is_finite() && factor_cols.iter().all(|&c| x(r, c).is_finite()))
                .collect();
            let mut cols: Vec<Vec<f64>> = factor_cols
                .iter()
                .map(|&c| usable.iter().map(|&r| x(r, c)).collect())
                .collect();
            cols.push(usable.iter().map(|&r| y[r]).collect());
            drop(usable);
            match correlation_sensitivity_columns(cols, n, &boot) {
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
    runs: &AnalysisRuns,
    out: &Path,
    report: Option<&RunReport>,
    wall_s: f64,
) -> Result<String, RunError> {
    let mut ranked = rank(study, runs);
    let n_layouts = ranked.len();
    let mut rt = ranking_table(study, &ranked).finish()?;
    broadside_frames::write_parquet(&mut rt, &out.join("ranking.parquet"))?;
    broadside_frames::write_csv(&mut rt, &out.join("ranking.csv"))?;
    drop(rt);
    // The summary prints the best five; the rest is in the files.
    ranked.truncate(5);
    ranked.shrink_to_fit();
    let (sens, notes) = sensitivity(study, runs);
    sensitivity_table(&sens).write_parquet(&out.join("sensitivity.parquet"))?;
    let ok = runs.ok.iter().filter(|&&o| o).count();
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
