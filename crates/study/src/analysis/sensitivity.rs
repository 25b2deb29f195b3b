//! The sensitivity table: PRCC and SRC of each output on the factors,
//! Sobol indices for a Saltelli design, each with its bootstrap interval.

use std::path::Path;

use broadside_frames::study::{Table, Values};

use super::{AnalysisRuns, RunRow, RunsReader};
use crate::file::ColumnRole;
use crate::runner::io;
use crate::sensitivity::{Estimate, correlation_streamed};
use crate::stream::{ColumnFile, ColumnReader, ranks_into};
use crate::{Bootstrap, RunError, Study, StudyError, sobol_indices};

/// One row of the sensitivity table.
#[derive(Clone, Debug)]
pub struct SensRow {
    /// The metric column explained.
    pub output: String,
    /// The factor: a design column's key, or a hypercube column's name (Sobol).
    pub factor: String,
    /// `prcc`, `src`, `sobol_first` or `sobol_total`.
    pub measure: &'static str,
    /// The index [-].
    pub value: f64,
    /// Low end of its bootstrap interval [-].
    pub low: f64,
    /// High end of its bootstrap interval [-].
    pub high: f64,
    /// The interval contains 0 (or is unknown): not distinguishable from 0.
    pub contains_zero: bool,
}

/// Called for each usable row of a pass: its index among them, its factor
/// values and its output.
type RowVisitor<'a> = dyn FnMut(usize, &[f64], f64) -> std::io::Result<()> + 'a;

/// PRCC and SRC of each output on the factor columns (less the last width
/// of the composition, which the others fix, and constant columns); Sobol
/// indices on the hypercube columns of a Saltelli design. Analyses that
/// cannot be done (too few ok runs, a constant output) are noted.
///
/// Out of core: the factor values are computed from the design row by row,
/// the outputs read from `runs`' files, the ranks of each column sorted
/// through scratch files in `dir` (an external merge sort); the correlation
/// analysis then passes over the rows in order, with a Poisson bootstrap
/// (see [`correlation_sensitivity`](crate::correlation_sensitivity)).
/// Only Sobol indices hold their output column in memory (a Saltelli
/// design is stored anyway).
pub fn sensitivity(
    study: &Study,
    runs: &AnalysisRuns,
    dir: &Path,
) -> Result<(Vec<SensRow>, Vec<String>), RunError> {
    let mut rows = Vec::new();
    let mut notes = Vec::new();
    let s = &study.file.sensitivity;
    let boot = Bootstrap {
        resamples: s.resamples.max(1),
        confidence: s.confidence,
        seed: study.file.seed,
    };
    let factor_cols = varying_factors(study, runs);
    for out in &s.outputs {
        let Some(k) = runs.output(out) else {
            notes.push(format!("{out}: not a metric of the runs"));
            continue;
        };
        let output = Output {
            study,
            runs,
            dir,
            name: out,
            k,
        };
        if !factor_cols.is_empty() {
            output.correlations(&factor_cols, &boot, &mut rows, &mut notes)?;
        }
        if let Some((n_base, d)) = study.saltelli {
            output.sobol(n_base, d, &boot, &mut rows, &mut notes)?;
        }
    }
    Ok((rows, notes))
}

/// The design columns the correlation analysis explains an output by: those
/// that vary over the runs, less the last width of the composition (the
/// others fix it).
fn varying_factors(study: &Study, runs: &AnalysisRuns) -> Vec<usize> {
    let last_width = study
        .columns
        .iter()
        .rposition(|c| matches!(c.role, ColumnRole::Width { .. }));
    let mut first = Vec::new();
    let mut row = Vec::new();
    let mut varies = vec![false; study.columns.len()];
    for r in 0..runs.len() {
        study.row_into(runs.id(r), &mut row);
        if r == 0 {
            first.clone_from(&row);
        }
        varies
            .iter_mut()
            .zip(row.iter().zip(&first))
            .for_each(|(v, (a, b))| *v |= a != b);
    }
    (0..study.columns.len())
        .filter(|&c| Some(c) != last_width && varies[c])
        .collect()
}

/// One output explained: its name and its index among the runs' outputs.
struct Output<'a> {
    study: &'a Study,
    runs: &'a AnalysisRuns,
    /// The folder of the scratch files.
    dir: &'a Path,
    name: &'a str,
    k: usize,
}

impl Output<'_> {
    /// A row of the table for this output.
    fn row(&self, factor: String, measure: &'static str, e: &Estimate) -> SensRow {
        SensRow {
            output: self.name.to_string(),
            factor,
            measure,
            value: e.value,
            low: e.low,
            high: e.high,
            contains_zero: e.interval_contains_zero,
        }
    }

    /// Pass over the usable rows in order (a finite output and finite
    /// factor values): `f` gets each one's index among them, its factor
    /// values and its output; returns how many there were.
    fn usable_rows(&self, factor_cols: &[usize], f: &mut RowVisitor<'_>) -> std::io::Result<usize> {
        let mut reader = self.runs.reader()?;
        let mut rr = RunRow::default();
        let mut row = Vec::new();
        let mut x = vec![0.0; factor_cols.len()];
        let mut used = 0;
        for r in 0..self.runs.len() {
            reader.next_into(&mut rr)?;
            let y = rr.values[self.k];
            if !y.is_finite() {
                continue;
            }
            self.study.row_into(self.runs.id(r), &mut row);
            x.iter_mut()
                .zip(factor_cols)
                .for_each(|(v, &c)| *v = row[c]);
            if x.iter().all(|v| v.is_finite()) {
                f(used, &x, y)?;
                used += 1;
            }
        }
        Ok(used)
    }

    /// The ranks of every column (the factors, then the output) among the
    /// usable rows, one scratch file each, after one pass that writes the
    /// columns themselves to scratch files; and the number of usable rows.
    fn ranked_columns(&self, factor_cols: &[usize]) -> Result<(usize, Vec<ColumnFile>), RunError> {
        let (dir, e) = (self.dir, io(self.dir));
        let pid = std::process::id();
        let m = factor_cols.len() + 1;
        let mut cols = (0..m)
            .map(|j| ColumnFile::create(dir.join(format!(".column-{j}.f64.tmp{pid}"))))
            .collect::<std::io::Result<Vec<_>>>()
            .map_err(&e)?;
        let used = self
            .usable_rows(factor_cols, &mut |_, x, y| {
                for (j, c) in cols.iter_mut().enumerate() {
                    c.push(if j + 1 < m { x[j] } else { y })?;
                }
                Ok(())
            })
            .map_err(&e)?;
        let mut rank_files = Vec::with_capacity(m);
        for (j, mut col) in cols.into_iter().enumerate() {
            col.finish().map_err(&e)?;
            let mut values = col.reader().map_err(&e)?;
            let mut file =
                ColumnFile::create(dir.join(format!(".rank-{j}.f64.tmp{pid}"))).map_err(&e)?;
            ranks_into(dir, used, |_| values.next_value(), &mut file).map_err(&e)?;
            rank_files.push(file);
        }
        Ok((used, rank_files))
    }

    /// PRCC and SRC of this output on `factor_cols` into `rows`, or a note
    /// of why they cannot be had.
    fn correlations(
        &self,
        factor_cols: &[usize],
        boot: &Bootstrap,
        rows: &mut Vec<SensRow>,
        notes: &mut Vec<String>,
    ) -> Result<(), RunError> {
        let (used, rank_files) = self.ranked_columns(factor_cols)?;
        let m = factor_cols.len() + 1;
        let pass = OrderedRows {
            output: self,
            factor_cols,
            rank_files: &rank_files,
            state: std::sync::Mutex::new(Pass::default()),
        };
        let row_at =
            |r: usize, values: &mut [f64], ranks: &mut [f64]| pass.row_at(r, values, ranks);
        match correlation_streamed(m, used, self.runs.len(), &row_at, boot) {
            Ok(rep) => {
                for f in &rep.factors {
                    let name = &self.study.columns[factor_cols[f.factor]].key;
                    for (m, e) in [("prcc", f.prcc), ("src", f.src)] {
                        rows.push(self.row(name.clone(), m, &e));
                    }
                }
            }
            Err(StudyError::Io(m)) => {
                return Err(RunError::Io {
                    path: self.dir.to_path_buf(),
                    source: std::io::Error::other(m),
                });
            }
            Err(e) => notes.push(format!("{}: no PRCC/SRC: {e}", self.name)),
        }
        Ok(())
    }

    /// Sobol indices of this output on the `d` hypercube columns of a
    /// Saltelli design of `n_base` base points into `rows`, or a note of
    /// why they cannot be had.
    fn sobol(
        &self,
        n_base: usize,
        d: usize,
        boot: &Bootstrap,
        rows: &mut Vec<SensRow>,
        notes: &mut Vec<String>,
    ) -> Result<(), RunError> {
        let e = io(self.dir);
        let n = self.runs.len();
        let mut y = Vec::with_capacity(n);
        let mut reader = self.runs.reader().map_err(&e)?;
        let mut rr = RunRow::default();
        for _ in 0..n {
            reader.next_into(&mut rr).map_err(&e)?;
            y.push(rr.values[self.k]);
        }
        match sobol_indices(n_base, d, &y, boot) {
            Ok(rep) => {
                for f in &rep.factors {
                    let name = &self.study.unit_names[f.factor];
                    for (m, e) in [("sobol_first", f.first_order), ("sobol_total", f.total)] {
                        rows.push(self.row(name.clone(), m, &e));
                    }
                }
            }
            Err(e) => notes.push(format!("{}: no Sobol indices: {e}", self.name)),
        }
        Ok(())
    }
}

/// Where a pass of [`OrderedRows`] is.
#[derive(Default)]
struct Pass {
    next: usize,
    reader: Option<RunsReader>,
    sample: usize,
    ranks: Vec<ColumnReader>,
}

/// The usable rows of an output with their ranks, handed out in order,
/// pass after pass (row 0 starts a pass).
struct OrderedRows<'a> {
    output: &'a Output<'a>,
    factor_cols: &'a [usize],
    rank_files: &'a [ColumnFile],
    state: std::sync::Mutex<Pass>,
}

impl OrderedRows<'_> {
    /// Usable row `r`: its factor values then its output into `values`,
    /// their ranks into `ranks`.
    fn row_at(&self, r: usize, values: &mut [f64], ranks: &mut [f64]) -> Result<(), StudyError> {
        let Output { study, runs, k, .. } = *self.output;
        let m = self.factor_cols.len() + 1;
        let io = |e: std::io::Error| StudyError::Io(e.to_string());
        let mut st = self.state.lock().expect("not poisoned");
        if r == 0 {
            st.reader = Some(runs.reader().map_err(io)?);
            st.sample = 0;
            st.ranks = self
                .rank_files
                .iter()
                .map(ColumnFile::reader)
                .collect::<std::io::Result<_>>()
                .map_err(io)?;
            st.next = 0;
        }
        assert_eq!(r, st.next, "rows are read in order");
        st.next += 1;
        let mut rr = RunRow::default();
        let mut row = Vec::new();
        loop {
            let i = st.sample;
            st.sample += 1;
            st.reader
                .as_mut()
                .expect("started")
                .next_into(&mut rr)
                .map_err(io)?;
            let y = rr.values[k];
            if !y.is_finite() {
                continue;
            }
            study.row_into(runs.id(i), &mut row);
            if self.factor_cols.iter().all(|&c| row[c].is_finite()) {
                for (v, &c) in values.iter_mut().zip(self.factor_cols) {
                    *v = row[c];
                }
                values[m - 1] = y;
                break;
            }
        }
        for (q, f) in ranks.iter_mut().zip(st.ranks.iter_mut()) {
            *q = f.next_value().map_err(io)?;
        }
        Ok(())
    }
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
