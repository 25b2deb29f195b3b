//! What the ranking and the sensitivity analysis read of the finished
//! runs: an [`AnalysisTap`] on the merge that writes `runs.parquet` spills
//! the flags and the analysed outputs to scratch files, read back in order
//! as [`AnalysisRuns`].

use std::path::Path;

use broadside_frames::study::{ColumnTap, Values};
use broadside_frames::{FrameError, StudyFolder};

use crate::runner::io;
use crate::stream::{ColumnFile, ColumnReader};
use crate::{RunError, Study};

/// The metric columns of the runs table that [`rank`](super::rank) and the sensitivity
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
/// a value per sample in id order: the flags and [`analysis_outputs`],
/// spilled to scratch files in the output folder while `runs.parquet` is
/// written (see [`AnalysisRuns::tap`]) and read back in order, so memory
/// does not grow with the runs. The files go when this is dropped. The
/// factor values are the study's design.
pub struct AnalysisRuns {
    /// Sample id of the first row: row `r` is sample `first_id + r`.
    pub first_id: usize,
    /// Names of the output columns kept.
    pub names: Vec<String>,
    /// `status == "ok"` (1 or 0), `depth_reached` (1 or 0, a null 0), then
    /// one column per name (a null as NaN).
    files: Vec<ColumnFile>,
    ok: usize,
    /// Failed runs by `failure_kind`.
    failures: std::collections::BTreeMap<String, usize>,
    /// The lock of the folder the runs were written to, held while they
    /// are analysed.
    lock: Option<crate::lock::FolderLock>,
}

impl std::fmt::Debug for AnalysisRuns {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("AnalysisRuns")
            .field("first_id", &self.first_id)
            .field("names", &self.names)
            .field("len", &self.len())
            .field("ok", &self.ok)
            .field("failures", &self.failures)
            .finish()
    }
}

/// The [`ColumnTap`] that fills an [`AnalysisRuns`] while a merge writes
/// `runs.parquet`.
pub struct AnalysisTap {
    runs: std::sync::Mutex<TapState>,
    /// The folder of the scratch files.
    dir: std::path::PathBuf,
}

impl AnalysisTap {
    /// The runs seen, or the first error met.
    pub fn finish(self: std::sync::Arc<Self>) -> Result<AnalysisRuns, RunError> {
        let tap = std::sync::Arc::try_unwrap(self).map_err(|t| RunError::Refused {
            dir: t.dir.clone(),
            message: "the merge still holds the analysis columns".into(),
        })?;
        let dir = tap.dir;
        let TapState {
            mut runs, error, ..
        } = tap.runs.into_inner().expect("not poisoned");
        if let Some(e) = error {
            return Err(io(&dir)(e));
        }
        for f in &mut runs.files {
            f.finish().map_err(io(&dir))?;
        }
        let n = runs.files[0].len();
        if let Some(f) = runs.files.iter().find(|f| f.len() != n) {
            return Err(RunError::Refused {
                dir: dir.clone(),
                message: format!("the analysis columns hold {} and {n} runs", f.len()),
            });
        }
        Ok(runs)
    }
}

impl ColumnTap for AnalysisTap {
    fn wants(&self, name: &str) -> bool {
        let g = self.runs.lock().expect("not poisoned");
        name == "status"
            || name == "failure_kind"
            || name == "depth_reached"
            || g.runs.names.iter().any(|n| n == name)
    }

    fn column(
        &self,
        name: &str,
        _rows: std::ops::Range<u64>,
        values: &Values,
    ) -> Result<(), FrameError> {
        let mut g = self.runs.lock().expect("not poisoned");
        let TapState {
            runs,
            error,
            group_ok,
        } = &mut *g;
        if error.is_some() {
            return Ok(());
        }
        // A failed run's outputs read as NaN (an implausible one keeps its
        // values in the table, but the analysis never uses them).
        let ok = |r: usize, x: f64| {
            if group_ok.get(r) == Some(&true) {
                x
            } else {
                f64::NAN
            }
        };
        let mut put = |k: usize, v: &mut dyn Iterator<Item = f64>| -> std::io::Result<()> {
            for x in v {
                runs.files[k].push(x)?;
            }
            Ok(())
        };
        let r = match (name, values) {
            ("status", Values::Str(s)) => {
                group_ok.clear();
                group_ok.extend(s.iter().map(|s| s == "ok"));
                runs.ok += s.iter().filter(|s| *s == "ok").count();
                put(0, &mut s.iter().map(|s| f64::from(u8::from(s == "ok"))))
            }
            ("failure_kind", Values::Str(s)) => {
                for k in s.iter().filter(|k| !k.is_empty()) {
                    *runs.failures.entry(k.clone()).or_default() += 1;
                }
                Ok(())
            }
            ("depth_reached", Values::Bool(b)) => put(
                1,
                &mut b.iter().map(|b| f64::from(u8::from(b.unwrap_or(false)))),
            ),
            (n, v) => match runs.names.iter().position(|m| m == n) {
                Some(k) => match v {
                    Values::F64(c) => put(
                        2 + k,
                        &mut c
                            .iter()
                            .enumerate()
                            .map(|(r, x)| ok(r, x.unwrap_or(f64::NAN))),
                    ),
                    Values::U64(c) => put(
                        2 + k,
                        &mut c
                            .iter()
                            .enumerate()
                            .map(|(r, x)| ok(r, x.map_or(f64::NAN, |x| x as f64))),
                    ),
                    Values::U32(c) => put(
                        2 + k,
                        &mut c
                            .iter()
                            .enumerate()
                            .map(|(r, x)| ok(r, x.map_or(f64::NAN, f64::from))),
                    ),
                    _ => {
                        return Err(FrameError::Column {
                            file: self.dir.join(StudyFolder::RUNS),
                            column: n.to_string(),
                            message: "not numeric".into(),
                        });
                    }
                },
                None => Ok(()),
            },
        };
        if let Err(e) = r {
            *error = Some(e);
        }
        Ok(())
    }
}

/// What an [`AnalysisTap`] holds while the merge runs.
struct TapState {
    runs: AnalysisRuns,
    /// The first error of a scratch file.
    error: Option<std::io::Error>,
    /// Whether each run of the row group being written is ok (its `status`
    /// comes before its outputs).
    group_ok: Vec<bool>,
}

impl AnalysisRuns {
    /// A tap for a merge of samples from `first_id` on, spilling into `dir`.
    pub fn tap(
        study: &Study,
        dir: &Path,
        first_id: usize,
    ) -> std::io::Result<std::sync::Arc<AnalysisTap>> {
        let names = analysis_outputs(study);
        let pid = std::process::id();
        let mut files = Vec::with_capacity(names.len() + 2);
        for k in 0..names.len() + 2 {
            files.push(ColumnFile::create(
                dir.join(format!(".analysis-{k}.f64.tmp{pid}")),
            )?);
        }
        Ok(std::sync::Arc::new(AnalysisTap {
            runs: std::sync::Mutex::new(TapState {
                runs: AnalysisRuns {
                    first_id,
                    names,
                    files,
                    ok: 0,
                    failures: Default::default(),
                    lock: None,
                },
                error: None,
                group_ok: Vec::new(),
            }),
            dir: dir.to_path_buf(),
        }))
    }

    /// Keeps `lock` (the runs' folder's) until these runs are dropped.
    pub(crate) fn hold(&mut self, lock: crate::lock::FolderLock) {
        self.lock = Some(lock);
    }

    /// Failed runs by `failure_kind` (`implausible` among them: runs whose
    /// results fell outside what their model implies).
    pub fn failures(&self) -> &std::collections::BTreeMap<String, usize> {
        &self.failures
    }

    /// Number of rows.
    pub fn len(&self) -> usize {
        self.files[0].len()
    }

    /// Whether there are no rows.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Rows whose status is ok.
    pub fn ok_count(&self) -> usize {
        self.ok
    }

    /// Sample id of row `r`.
    pub fn id(&self, r: usize) -> usize {
        self.first_id + r
    }

    /// The rows in order.
    pub fn reader(&self) -> std::io::Result<RunsReader> {
        Ok(RunsReader {
            files: self
                .files
                .iter()
                .map(ColumnFile::reader)
                .collect::<std::io::Result<_>>()?,
        })
    }

    /// Index of output `name` in a [`RunRow`]'s values, if kept.
    pub fn output(&self, name: &str) -> Option<usize> {
        self.names.iter().position(|n| n == name)
    }
}

/// The rows of an [`AnalysisRuns`], one at a time.
pub struct RunsReader {
    files: Vec<ColumnReader>,
}

/// One row of an [`AnalysisRuns`].
#[derive(Clone, Debug, Default)]
pub struct RunRow {
    /// The run finished (status ok).
    pub ok: bool,
    /// A zone of car B was crushed to its depth.
    pub depth_reached: bool,
    /// One value per [`AnalysisRuns::names`].
    pub values: Vec<f64>,
}

impl RunsReader {
    /// The next row into `row`.
    pub fn next_into(&mut self, row: &mut RunRow) -> std::io::Result<()> {
        row.ok = self.files[0].next_value()? == 1.0;
        row.depth_reached = self.files[1].next_value()? == 1.0;
        row.values.clear();
        for f in &mut self.files[2..] {
            row.values.push(f.next_value()?);
        }
        Ok(())
    }
}
