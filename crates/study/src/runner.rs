//! Running a study: rayon over the samples, results streamed to Parquet
//! chunk files, resume, shards and merge.
//!
//! Output folder layout:
//!
//! ```text
//! manifest.json                    the study's hash, file text and size (refuses a changed study)
//! design.parquet                   every sample's factor values (written first)
//! chunks/part-0000000000.parquet   finished runs, one file per block of `chunk_size`
//!                                  consecutive samples (named by its first sample id),
//!                                  written atomically
//! shards/K-of-N/chunks/...         the same, for shard K of N (`--shard K/N`)
//! shards/shard-K-of-N.parquet      a finished shard's runs (a rerun skips it)
//! runs.parquet, ranking.parquet, ranking.csv, sensitivity.parquet, study.json
//! ```

use std::collections::BTreeSet;
use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::sync::mpsc;
use std::time::{Duration, Instant};

use broadside_core::{Metrics, RunOptions, simulate};
use broadside_frames::study::{Frame, MetricColumns, Table, Values};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use crate::{AnalysisRuns, RunError, Study};

/// How progress is shown.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Progress {
    /// A bar when stderr is a terminal, plain log lines otherwise.
    #[default]
    Auto,
    /// Nothing.
    Quiet,
}

/// How to run a study.
#[derive(Clone, Debug, Default)]
pub struct RunConfig {
    /// Output folder.
    pub out: PathBuf,
    /// Worker threads (`None`: all cores).
    pub threads: Option<usize>,
    /// Discard earlier results in `out` (also those of a changed study file).
    pub fresh: bool,
    /// Run only block `K` of `N` (`K` from 0).
    pub shard: Option<(usize, usize)>,
    pub progress: Progress,
    /// Override of the study file's `chunk_size`.
    pub chunk_size: Option<usize>,
    /// Sleep per run [ms] (a testing aid: makes a study slow enough to kill part-way).
    pub delay_ms: u64,
}

/// What a call to [`run`] did.
#[derive(Clone, Debug, Serialize)]
pub struct RunReport {
    /// Samples of the whole study.
    pub total: usize,
    /// Samples of this shard (all of them without `--shard`).
    pub in_scope: usize,
    /// Runs done by this call.
    pub ran: usize,
    /// Runs already finished before this call.
    pub skipped: usize,
    /// Failed runs among those done by this call.
    pub failed_now: usize,
    pub wall_s: f64,
    /// Runs per second of this call.
    pub throughput: f64,
    pub threads: usize,
    /// What the ranking and the sensitivity analysis read of the finished
    /// runs (sorted by sample id); every column is in the runs file on disk.
    #[serde(skip)]
    pub runs: Option<AnalysisRuns>,
}

#[derive(Clone, Debug, Serialize, Deserialize)]
struct Manifest {
    hash: String,
    study_path: PathBuf,
    study_text: String,
    n_samples: usize,
}

fn io(path: &Path) -> impl FnOnce(std::io::Error) -> RunError + '_ {
    move |source| RunError::Io {
        path: path.to_path_buf(),
        source,
    }
}

/// `design.parquet` rows `ids`: `sample_id`, one column per factor, `layout_id`.
pub fn design_table(study: &Study, ids: &[usize]) -> Table {
    let mut t = Table::new();
    t.push(
        "sample_id",
        Values::U64(ids.iter().map(|&i| Some(i as u64)).collect()),
    );
    for (c, f) in study.columns.iter().enumerate() {
        t.push(
            f.key.clone(),
            Values::F64(ids.iter().map(|&i| Some(study.row(i)[c])).collect()),
        );
    }
    t.push(
        "layout_id",
        Values::U64(ids.iter().map(|&i| Some(study.layout_id(i))).collect()),
    );
    t
}

/// `design.parquet`: [`design_table`] of every sample, built as compact
/// columns (the same bytes).
fn write_design(study: &Study, path: &Path) -> Result<(), RunError> {
    let n = study.n_samples;
    let mut f = Frame::new();
    f.u64("sample_id", (0..n as u64).collect());
    for (c, col) in study.columns.iter().enumerate() {
        f.f64(&col.key, (0..n).map(|i| study.row(i)[c]).collect());
    }
    f.u64("layout_id", (0..n).map(|i| study.layout_id(i)).collect());
    Ok(f.write_parquet(path)?)
}

/// One run of sample `i`: its metrics, or why it failed.
pub fn run_sample(study: &Study, i: usize) -> Result<Metrics, String> {
    let model = study.sample_model(i)?;
    simulate(&model, RunOptions { history: false })
        .map(|o| o.metrics)
        .map_err(|e| e.to_string())
}

/// The runs table (design columns, then metrics) of finished samples.
fn runs_table(
    study: &Study,
    mut results: Vec<(usize, Result<Metrics, String>)>,
) -> Result<Table, RunError> {
    results.sort_by_key(|r| r.0);
    let ids: Vec<usize> = results.iter().map(|r| r.0).collect();
    let mut t = design_table(study, &ids);
    let mut m = MetricColumns::new(study.b_zones);
    for (_, r) in &results {
        m.push(r.as_ref().map_err(String::as_str));
    }
    let m = m.finish();
    for (n, v) in m.names.into_iter().zip(m.columns) {
        t.push(n, v);
    }
    Ok(t)
}

fn shard_range(n: usize, shard: Option<(usize, usize)>) -> std::ops::Range<usize> {
    match shard {
        None => 0..n,
        Some((k, count)) => (k * n / count)..((k + 1) * n / count),
    }
}

fn shard_name(k: usize, n: usize) -> String {
    format!("shard-{k:05}-of-{n:05}")
}

/// Chunk files `part-*.parquet` of a folder, in name order.
fn chunk_files(dir: &Path) -> Result<Vec<PathBuf>, RunError> {
    let mut v = Vec::new();
    if !dir.exists() {
        return Ok(v);
    }
    for e in std::fs::read_dir(dir).map_err(io(dir))? {
        let p = e.map_err(io(dir))?.path();
        let name = p.file_name().and_then(|s| s.to_str()).unwrap_or("");
        if name.starts_with("part-") && name.ends_with(".parquet") {
            v.push(p);
        }
    }
    v.sort();
    Ok(v)
}

/// The first sample id of a chunk file, from its name (`part-ID.parquet`).
fn chunk_first_id(p: &Path) -> Option<u64> {
    p.file_stem()?.to_str()?.strip_prefix("part-")?.parse().ok()
}

/// Streams tables of rows sorted by sample id into one Parquet file, and
/// keeps what the analysis reads of every row ([`AnalysisRuns`], a few
/// values per row): besides those, memory holds one input table and one
/// row group.
struct SortedSink {
    writer: broadside_frames::study::TableWriter,
    kept: AnalysisRuns,
    /// False once a row's id did not follow the previous one.
    contiguous: bool,
    template: Option<Table>,
    last_id: Option<u64>,
}

impl SortedSink {
    /// `kept` holds no rows yet; `expected_rows` are to come.
    fn new(path: &Path, mut kept: AnalysisRuns, expected_rows: usize) -> Self {
        kept.reserve(expected_rows);
        SortedSink {
            writer: broadside_frames::study::TableWriter::create(path),
            kept,
            contiguous: true,
            template: None,
            last_id: None,
        }
    }

    /// Adds a table sorted by sample id; rows at or below the last id
    /// written are dropped (a duplicate). Returns false (adding nothing)
    /// when the table starts below the last id, i.e. the inputs interleave.
    fn push(&mut self, t: Table) -> Result<bool, RunError> {
        let ids = t.u64s("sample_id").unwrap_or_default();
        if let (Some(last), Some(&first)) = (self.last_id, ids.first())
            && first < last
        {
            return Ok(false);
        }
        let rows: Vec<usize> = (0..ids.len())
            .filter(|&i| self.last_id.is_none_or(|l| ids[i] > l) && (i == 0 || ids[i] > ids[i - 1]))
            .collect();
        let t = if rows.len() == ids.len() {
            t
        } else {
            t.take(&rows)
        };
        if self.template.is_none() {
            self.template = Some(t.empty_like());
        }
        self.writer.write(&t)?;
        if self.contiguous && !self.kept.append(&t) {
            // A run is missing: `finish` counts the rows and refuses.
            self.contiguous = false;
        }
        if let Some(&l) = ids.last() {
            self.last_id = Some(self.last_id.map_or(l, |x| x.max(l)));
        }
        Ok(true)
    }

    /// Finishes the file; returns its row count and the kept columns (none
    /// unless the rows were consecutive samples from the first one expected).
    fn finish(self, empty: &Table) -> Result<(usize, Option<AnalysisRuns>), RunError> {
        let template = self.template.unwrap_or_else(|| empty.clone());
        let n = self.writer.finish(&template)?;
        Ok((n, self.contiguous.then_some(self.kept)))
    }
}

/// The rows sorted by sample id, duplicates dropped.
fn sorted_unique(t: &Table) -> Table {
    let Some(ids) = t.u64s("sample_id") else {
        return t.clone();
    };
    let mut idx: Vec<usize> = (0..ids.len()).collect();
    idx.sort_by_key(|&i| (ids[i], i));
    idx.dedup_by_key(|i| ids[*i]);
    t.take(&idx)
}

/// Writes the rows of `files` (each sorted by sample id) to `path` in
/// sample order, one file in memory at a time when their id ranges follow
/// each other (the runner's chunks and a study's shards do); otherwise
/// (files from runs with different block layouts) by a sort in memory.
/// The rows must be samples `range`: returns what the analysis reads of
/// them, or (the file removed) why not.
fn write_sorted(
    files: &[PathBuf],
    path: &Path,
    study: &Study,
    range: std::ops::Range<usize>,
    (dir, what): (&Path, &str),
) -> Result<AnalysisRuns, RunError> {
    let empty = runs_table(study, Vec::new())?;
    let kept = AnalysisRuns::new(study, range.start);
    let (rows, runs) = sink_sorted(files, path, kept, &empty, range.len())?;
    match runs {
        Some(runs) if rows == range.len() && runs.len() == rows => Ok(runs),
        _ => {
            let _ = std::fs::remove_file(path);
            Err(RunError::Refused {
                dir: dir.to_path_buf(),
                message: if rows == range.len() {
                    format!(
                        "the {what} hold runs other than samples {}..{}",
                        range.start, range.end
                    )
                } else {
                    format!("the {what} hold {rows} runs, expected {}", range.len())
                },
            })
        }
    }
}

/// [`write_sorted`] before its checks: the rows written, and `kept` (empty)
/// with those rows appended if their ids follow on from its `first_id`.
fn sink_sorted(
    files: &[PathBuf],
    path: &Path,
    kept: AnalysisRuns,
    empty: &Table,
    expected_rows: usize,
) -> Result<(usize, Option<AnalysisRuns>), RunError> {
    let mut sink = SortedSink::new(path, kept.clone(), expected_rows);
    for f in files {
        if !sink.push(Table::read_parquet(f)?)? {
            drop(sink);
            let mut all = Table::new();
            for f in files {
                all.append(&Table::read_parquet(f)?)?;
            }
            let mut sink = SortedSink::new(path, kept, expected_rows);
            sink.push(sorted_unique(&all))?;
            return sink.finish(empty);
        }
    }
    sink.finish(empty)
}

fn check_manifest(
    study: &Study,
    out: &Path,
    fresh: bool,
    shard: Option<(usize, usize)>,
) -> Result<(), RunError> {
    let mpath = out.join("manifest.json");
    if mpath.exists() {
        let text = std::fs::read_to_string(&mpath).map_err(io(&mpath))?;
        let old: Option<Manifest> = serde_json::from_str(&text).ok();
        let same = old.as_ref().is_some_and(|m| m.hash == study.hash);
        if !same && !fresh {
            return Err(RunError::Refused {
                dir: out.to_path_buf(),
                message: format!(
                    "holds results of a different study file (hash {} here, {} for {}): rerun with --fresh to discard them, or choose another --out",
                    old.map_or("unreadable".into(), |m| m.hash[..12].to_string()),
                    &study.hash[..12],
                    study.path.display()
                ),
            });
        }
    }
    if fresh {
        match shard {
            // A shard discards only its own results (the others may be running).
            Some((k, n)) => {
                remove(&out.join("shards").join(format!("{k}-of-{n}")))?;
                remove(
                    &out.join("shards")
                        .join(format!("{}.parquet", shard_name(k, n))),
                )?;
            }
            None => {
                for name in [
                    "chunks",
                    "shards",
                    "runs.parquet",
                    "ranking.parquet",
                    "ranking.csv",
                    "sensitivity.parquet",
                    "study.json",
                    "design.parquet",
                ] {
                    remove(&out.join(name))?;
                }
            }
        }
    }
    let m = Manifest {
        hash: study.hash.clone(),
        study_path: std::fs::canonicalize(&study.path).unwrap_or_else(|_| study.path.clone()),
        study_text: study.text.clone(),
        n_samples: study.n_samples,
    };
    let json = serde_json::to_string_pretty(&m).expect("manifest serialises");
    broadside_frames::write_atomic(&mpath, json.as_bytes())?;
    Ok(())
}

fn remove(p: &Path) -> Result<(), RunError> {
    if p.is_dir() {
        std::fs::remove_dir_all(p).map_err(io(p))
    } else if p.exists() {
        std::fs::remove_file(p).map_err(io(p))
    } else {
        Ok(())
    }
}

/// Run (or resume) a study, or one shard of it, into `cfg.out`.
pub fn run(study: &Study, cfg: &RunConfig) -> Result<RunReport, RunError> {
    let t0 = Instant::now();
    let out = &cfg.out;
    std::fs::create_dir_all(out).map_err(io(out))?;
    if let Some((k, n)) = cfg.shard
        && (n == 0 || k >= n)
    {
        return Err(RunError::Refused {
            dir: out.clone(),
            message: format!("--shard {k}/{n}: expected K/N with 0 <= K < N"),
        });
    }
    check_manifest(study, out, cfg.fresh, cfg.shard)?;
    write_design(study, &out.join("design.parquet"))?;

    let range = shard_range(study.n_samples, cfg.shard);
    let (chunk_dir, shard_file) = match cfg.shard {
        None => (out.join("chunks"), None),
        Some((k, n)) => (
            out.join("shards")
                .join(format!("{k}-of-{n}"))
                .join("chunks"),
            Some(
                out.join("shards")
                    .join(format!("{}.parquet", shard_name(k, n))),
            ),
        ),
    };
    let threads = cfg
        .threads
        .unwrap_or_else(rayon::current_num_threads)
        .max(1);
    let mut report = RunReport {
        total: study.n_samples,
        in_scope: range.len(),
        ran: 0,
        skipped: 0,
        failed_now: 0,
        wall_s: 0.0,
        throughput: 0.0,
        threads,
        runs: None,
    };
    if let Some(f) = &shard_file
        && f.exists()
    {
        report.skipped = range.len();
        let mut runs = AnalysisRuns::new(study, range.start);
        let t = Table::read_parquet_columns(f, &crate::analysis_columns(study))?;
        if !runs.append(&t) {
            return Err(RunError::Refused {
                dir: out.clone(),
                message: format!(
                    "{} does not hold the runs {}..{} in order",
                    f.display(),
                    range.start,
                    range.end
                ),
            });
        }
        report.runs = Some(runs);
        report.wall_s = t0.elapsed().as_secs_f64();
        return Ok(report);
    }
    std::fs::create_dir_all(&chunk_dir).map_err(io(&chunk_dir))?;
    let files = chunk_files(&chunk_dir)?;
    let done: BTreeSet<u64> = {
        let mut s = BTreeSet::new();
        for f in &files {
            let t = Table::read_parquet_columns(f, &["sample_id".to_string()])?;
            s.extend(t.u64s("sample_id").unwrap_or_default());
        }
        s
    };
    let pending: Vec<usize> = range
        .clone()
        .filter(|&i| !done.contains(&(i as u64)))
        .collect();
    report.skipped = range.len() - pending.len();
    let chunk = cfg.chunk_size.unwrap_or_else(|| study.chunk_size()).max(1);

    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .map_err(|e| RunError::Refused {
            dir: out.clone(),
            message: format!("cannot start {threads} threads: {e}"),
        })?;
    let mut progress = Reporter::new(
        cfg.progress,
        pending.len(),
        report.skipped,
        &study.file.name,
    );
    let (tx, rx) = mpsc::channel::<(usize, Result<Metrics, String>)>();
    let delay = cfg.delay_ms;
    let mut first_error: Option<RunError> = None;
    let t_run = Instant::now();
    // The pending samples run in blocks of `chunk` consecutive ids: the
    // threads share a block, and a block's runs go to one chunk file (named
    // by its first id) once all are in. So the chunks hold consecutive id
    // ranges and the final table streams from them in order; a killed study
    // loses at most one block (the chunk is written atomically). The last
    // runs of a block wait for its slowest, a fraction of a run per thread
    // per block.
    let blocks: Vec<&[usize]> = pending.chunks(chunk).collect();
    std::thread::scope(|s| {
        let blocks = &blocks;
        s.spawn(move || {
            pool.install(|| {
                for block in blocks {
                    block
                        .par_iter()
                        .with_max_len(1)
                        .for_each_with(tx.clone(), |tx, &i| {
                            if delay > 0 {
                                std::thread::sleep(Duration::from_millis(delay));
                            }
                            let r = run_sample(study, i);
                            let _ = tx.send((i, r));
                        });
                }
            })
        });
        let mut block = 0;
        let mut buffer: Vec<(usize, Result<Metrics, String>)> = Vec::with_capacity(chunk);
        for (i, r) in rx {
            let failed = r.is_err();
            report.ran += 1;
            report.failed_now += usize::from(failed);
            progress.tick(failed);
            if first_error.is_some() {
                continue;
            }
            buffer.push((i, r));
            if buffer.len() == blocks[block].len() {
                let first = blocks[block][0];
                block += 1;
                let path = chunk_dir.join(format!("part-{first:010}.parquet"));
                if let Err(e) = runs_table(study, std::mem::take(&mut buffer))
                    .and_then(|t| Ok(t.write_parquet(&path)?))
                {
                    first_error = Some(e);
                }
            }
        }
    });
    let run_secs = t_run.elapsed().as_secs_f64();
    progress.finish();
    if let Some(e) = first_error {
        return Err(e);
    }
    let mut files = chunk_files(&chunk_dir)?;
    files.sort_by_key(|p| chunk_first_id(p));
    let target = shard_file.unwrap_or_else(|| out.join("runs.parquet"));
    let runs = write_sorted(&files, &target, study, range, (&chunk_dir, "chunks"))?;
    report.runs = Some(runs);
    report.wall_s = t0.elapsed().as_secs_f64();
    report.throughput = if run_secs > 0.0 {
        report.ran as f64 / run_secs
    } else {
        0.0
    };
    Ok(report)
}

/// Join the shards found in `dirs` (each a study output folder holding
/// `shards/shard-K-of-N.parquet` files) into `out`'s `runs.parquet`: the
/// same table one machine writes. Returns the study (from the manifest) and
/// the runs.
pub fn merge(dirs: &[PathBuf], out: &Path) -> Result<(Study, AnalysisRuns), RunError> {
    let first = dirs.first().ok_or_else(|| RunError::Refused {
        dir: out.to_path_buf(),
        message: "merge needs at least one folder".into(),
    })?;
    let mpath = first.join("manifest.json");
    let text = std::fs::read_to_string(&mpath).map_err(io(&mpath))?;
    let manifest: Manifest = serde_json::from_str(&text).map_err(|e| RunError::Refused {
        dir: first.clone(),
        message: format!("manifest.json: {e}"),
    })?;
    let study = Study::from_text(&manifest.study_path, &manifest.study_text)?;
    let mut shards: Vec<(usize, usize, PathBuf)> = Vec::new();
    for d in dirs {
        let mp = d.join("manifest.json");
        let t = std::fs::read_to_string(&mp).map_err(io(&mp))?;
        let m: Manifest = serde_json::from_str(&t).map_err(|e| RunError::Refused {
            dir: d.clone(),
            message: format!("manifest.json: {e}"),
        })?;
        if m.hash != manifest.hash {
            return Err(RunError::Refused {
                dir: d.clone(),
                message: format!(
                    "holds another study (hash {}, {} in {})",
                    &m.hash[..12],
                    &manifest.hash[..12],
                    first.display()
                ),
            });
        }
        let sd = d.join("shards");
        if !sd.exists() {
            continue;
        }
        for e in std::fs::read_dir(&sd).map_err(io(&sd))? {
            let p = e.map_err(io(&sd))?.path();
            let name = p
                .file_name()
                .and_then(|s| s.to_str())
                .unwrap_or("")
                .to_string();
            let Some(rest) = name
                .strip_prefix("shard-")
                .and_then(|r| r.strip_suffix(".parquet"))
            else {
                continue;
            };
            let Some((k, n)) = rest.split_once("-of-") else {
                continue;
            };
            if let (Ok(k), Ok(n)) = (k.parse::<usize>(), n.parse::<usize>()) {
                shards.push((k, n, p));
            }
        }
    }
    let Some(&(_, n, _)) = shards.first() else {
        return Err(RunError::Refused {
            dir: first.clone(),
            message: "no finished shards (shards/shard-K-of-N.parquet) found".into(),
        });
    };
    if let Some(s) = shards.iter().find(|s| s.1 != n) {
        return Err(RunError::Refused {
            dir: s.2.clone(),
            message: format!("a shard of {} where others are of {n}", s.1),
        });
    }
    let have: BTreeSet<usize> = shards.iter().map(|s| s.0).collect();
    let missing: Vec<usize> = (0..n).filter(|k| !have.contains(k)).collect();
    if !missing.is_empty() {
        return Err(RunError::Refused {
            dir: first.clone(),
            message: format!("shards {missing:?} of {n} are missing"),
        });
    }
    shards.sort_by_key(|s| s.0);
    shards.dedup_by_key(|s| s.0);
    std::fs::create_dir_all(out).map_err(io(out))?;
    let files: Vec<PathBuf> = shards.iter().map(|s| s.2.clone()).collect();
    let target = out.join("runs.parquet");
    let runs = write_sorted(
        &files,
        &target,
        &study,
        0..study.n_samples,
        (first, "shards"),
    )?;
    if out != first.as_path() {
        std::fs::copy(&mpath, out.join("manifest.json")).map_err(io(out))?;
    }
    write_design(&study, &out.join("design.parquet"))?;
    Ok((study, runs))
}

/// Progress: an indicatif bar on a terminal, log lines otherwise.
struct Reporter {
    bar: Option<indicatif::ProgressBar>,
    log: bool,
    total: usize,
    done: usize,
    failed: usize,
    start: Instant,
    last: Instant,
    name: String,
}

impl Reporter {
    fn new(mode: Progress, total: usize, skipped: usize, name: &str) -> Self {
        let quiet = mode == Progress::Quiet;
        let tty = std::io::stderr().is_terminal();
        let bar = (!quiet && tty).then(|| {
            let b = indicatif::ProgressBar::new(total as u64);
            b.set_style(
                indicatif::ProgressStyle::with_template("{prefix} [{elapsed_precise}] {wide_bar} {pos}/{len} runs, {per_sec}, ETA {eta} {msg}")
                    .expect("valid template"),
            );
            b.set_prefix(name.to_string());
            b.set_message("0 failed");
            b
        });
        if !quiet && skipped > 0 {
            eprintln!("study {name}: resuming, {skipped} runs already finished, {total} to go");
        }
        Self {
            bar,
            log: !quiet && !tty,
            total,
            done: 0,
            failed: 0,
            start: Instant::now(),
            last: Instant::now(),
            name: name.into(),
        }
    }

    fn tick(&mut self, failed: bool) {
        self.done += 1;
        self.failed += usize::from(failed);
        if let Some(b) = &self.bar {
            b.inc(1);
            if failed {
                b.set_message(format!("{} failed", self.failed));
            }
        } else if self.log
            && (self.last.elapsed() >= Duration::from_secs(2) || self.done == self.total)
        {
            self.last = Instant::now();
            let secs = self.start.elapsed().as_secs_f64();
            let rate = self.done as f64 / secs.max(1e-9);
            let eta = (self.total - self.done) as f64 / rate.max(1e-9);
            eprintln!(
                "study {}: {}/{} runs ({:.0} %), {:.1} runs/s, ETA {:.0} s, {} failed",
                self.name,
                self.done,
                self.total,
                100.0 * self.done as f64 / self.total.max(1) as f64,
                rate,
                eta,
                self.failed
            );
        }
    }

    fn finish(&mut self) {
        if let Some(b) = &self.bar {
            b.finish_with_message(format!("{} failed", self.failed));
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rows(ids: &[u64]) -> Table {
        let mut t = Table::new();
        t.push(
            "sample_id",
            Values::U64(ids.iter().map(|&i| Some(i)).collect()),
        );
        t.push(
            "x_m",
            Values::F64(ids.iter().map(|&i| Some(i as f64 / 8.0)).collect()),
        );
        t.push(
            "extra",
            Values::Str(ids.iter().map(|i| format!("r{i}")).collect()),
        );
        t
    }

    #[test]
    fn chunks_stream_in_order_and_interleaved_ones_are_sorted() {
        let dir =
            std::env::temp_dir().join(format!("broadside-runner-sink-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let file = |name: &str, ids: &[u64]| {
            let p = dir.join(name);
            rows(ids).write_parquet(&p).unwrap();
            p
        };
        let kept = AnalysisRuns::with_outputs(vec!["x_m".to_string()], 0);
        let empty = rows(&[]);
        let x_m: Vec<f64> = (0..9).map(|i| i as f64 / 8.0).collect();
        let all: Vec<u64> = (0..9).collect();
        // Consecutive ranges (the runner's blocks), one with a duplicate row.
        let ordered = [
            file("a.parquet", &[0, 1, 2]),
            file("b.parquet", &[2, 3, 4, 5]),
            file("c.parquet", &[6, 7, 8]),
        ];
        let out = dir.join("ordered.parquet");
        let (n, got) = sink_sorted(&ordered, &out, kept.clone(), &empty, 9).unwrap();
        assert_eq!(n, 9);
        assert_eq!(Table::read_parquet(&out).unwrap(), rows(&all));
        let got = got.expect("consecutive ids");
        assert_eq!(got.values, vec![x_m.clone()]);
        assert_eq!(got.ok, vec![false; 9], "no status column: not ok");
        // Interleaved ranges (chunks of another block layout): sorted in memory.
        let interleaved = [
            file("d.parquet", &[0, 4, 8]),
            file("e.parquet", &[1, 2, 3]),
            file("f.parquet", &[5, 6, 7, 8]),
        ];
        let out2 = dir.join("interleaved.parquet");
        let (n, got) = sink_sorted(&interleaved, &out2, kept.clone(), &empty, 9).unwrap();
        assert_eq!(n, 9);
        assert_eq!(Table::read_parquet(&out2).unwrap(), rows(&all));
        assert_eq!(got.expect("consecutive ids").values, vec![x_m]);
        // A missing id: the rows are written, but nothing is kept.
        let gap = [file("g.parquet", &[0, 1, 2]), file("h.parquet", &[4, 5])];
        let (n, got) = sink_sorted(&gap, &dir.join("gap.parquet"), kept, &empty, 5).unwrap();
        assert_eq!((n, got), (5, None));
        let _ = std::fs::remove_dir_all(&dir);
    }
}
