//! Running a study: rayon over the samples, results streamed to Parquet
//! chunk files, resume, shards; every file checked before it is trusted
//! ([`crate::integrity`]) and the folder locked against a second process
//! ([`crate::lock`]).
//!
//! Output folder layout (every table with a checksum sidecar `NAME.xxh3`):
//!
//! ```text
//! manifest.json                    the study's hash, file text and size (refuses a changed study)
//! study.lock                       held while a process runs the study (or merges into the folder)
//! design.parquet                   every sample's factor values (written first)
//! chunks/part-0000000000.parquet   finished runs, one file per block of `chunk_size`
//!                                  consecutive samples (named by its first sample id),
//!                                  written atomically
//! chunks/part-*.parquet.bad-REASON a chunk that failed its check, set aside (its block ran again)
//! shards/K-of-N.lock, shards/K-of-N/chunks/...   the same, for shard K of N (`--shard K/N`)
//! shards/shard-K-of-N.parquet      a finished shard's runs (a rerun skips it)
//! runs.parquet, ranking.parquet, ranking.csv, sensitivity.parquet, study.json
//! ```

use broadside_frames::StudyFolder;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::mpsc;
use std::time::{Duration, Instant};

use broadside_core::{Metrics, RunOptions, simulate};
use broadside_frames::plausible::RunsCheck;
use broadside_frames::study::{
    ColumnSource, Kind, MERGE_GROUP_ROWS, Merge, MetricColumns, Table, Values, write_columns,
    write_merged,
};
use broadside_frames::{FrameError, WriteOptions};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use crate::integrity::{Chunks, Warn, scan_chunks, sweep_tmp, trust};
use crate::progress::Reporter;
use crate::{AnalysisRuns, RunError, SampleError, Study, lock};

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
    /// How progress is shown (warnings are printed either way).
    pub progress: Progress,
    /// Override of the study file's `chunk_size`.
    pub chunk_size: Option<usize>,
    /// Sleep per run \[ms\] (a testing aid: makes a study slow enough to kill part-way).
    pub delay_ms: u64,
    /// A testing aid: the `K`-th chunk file this call writes (from 1)
    /// fails after [`FAULT_AFTER_BYTES`] as on a full disk.
    pub fail_chunk: Option<usize>,
}

/// Bytes a chunk write injected with [`RunConfig::fail_chunk`] gets out.
pub const FAULT_AFTER_BYTES: u64 = 1024;

/// Rounds of runs a call makes at most: the first runs what no trusted
/// chunk holds; each further one what went missing meanwhile (a chunk
/// removed or damaged while the study ran).
const MAX_ROUNDS: usize = 3;

/// What a call to [`run`] did.
#[derive(Debug, Serialize)]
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
    /// Wall-clock time of the call \[s\].
    pub wall_s: f64,
    /// Runs per second of this call.
    pub throughput: f64,
    /// Worker threads.
    pub threads: usize,
    /// What the checks found and did (a file set aside, a stale lock
    /// replaced, samples run again), as printed.
    pub warnings: Vec<String>,
    /// What the ranking and the sensitivity analysis read of the finished
    /// runs (sorted by sample id), in scratch files of the output folder;
    /// every column is in the runs file. It holds the folder's lock until
    /// dropped. `None` for a shard.
    #[serde(skip)]
    pub runs: Option<AnalysisRuns>,
}

/// `manifest.json`: which study a folder holds.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub(crate) struct Manifest {
    pub(crate) hash: String,
    pub(crate) study_path: PathBuf,
    pub(crate) study_text: String,
    pub(crate) n_samples: usize,
}

/// An I/O error on `path` as a [`RunError`].
pub(crate) fn io(path: &Path) -> impl Fn(std::io::Error) -> RunError + '_ {
    move |source| RunError::Io {
        path: path.to_path_buf(),
        source,
    }
}

/// `design.parquet` rows `ids`: `sample_id`, one column per factor, `layout_id`.
pub fn design_table(study: &Study, ids: &[usize]) -> Table {
    let nc = study.columns.len();
    let mut cols: Vec<Vec<Option<f64>>> = vec![Vec::with_capacity(ids.len()); nc];
    let mut row = Vec::with_capacity(nc);
    for &i in ids {
        study.row_into(i, &mut row);
        cols.iter_mut()
            .zip(&row)
            .for_each(|(c, &v)| c.push(Some(v)));
    }
    let mut t = Table::new();
    t.push(
        "sample_id",
        Values::U64(ids.iter().map(|&i| Some(i as u64)).collect()),
    );
    for (f, c) in study.columns.iter().zip(cols) {
        t.push(f.key.clone(), Values::F64(c));
    }
    t.push(
        "layout_id",
        Values::U64(ids.iter().map(|&i| Some(study.layout_id(i))).collect()),
    );
    t
}

/// The columns of `design.parquet`, computed a row group at a time.
struct DesignColumns(std::sync::Arc<Study>);

impl ColumnSource for DesignColumns {
    fn column(&self, c: usize, rows: std::ops::Range<u64>) -> Result<Values, FrameError> {
        let study = &self.0;
        let nc = study.columns.len();
        let ids = rows.start as usize..rows.end as usize;
        Ok(if c == 0 {
            Values::U64(ids.map(|i| Some(i as u64)).collect())
        } else if c <= nc {
            let mut row = Vec::with_capacity(nc);
            Values::F64(
                ids.map(|i| {
                    study.row_into(i, &mut row);
                    Some(row[c - 1])
                })
                .collect(),
            )
        } else {
            Values::U64(ids.map(|i| Some(study.layout_id(i))).collect())
        })
    }
}

/// `design.parquet`: [`design_table`] of every sample, written a column of
/// a row group at a time (memory does not grow with the samples), with its
/// checksum.
pub(crate) fn write_design(study: &Study, path: &Path) -> Result<(), RunError> {
    let mut schema = vec![("sample_id".to_string(), Kind::U64)];
    for col in &study.columns {
        schema.push((col.key.clone(), Kind::F64));
    }
    schema.push(("layout_id".to_string(), Kind::U64));
    let source = DesignColumns(std::sync::Arc::new(study.clone()));
    Ok(write_columns(
        path,
        &schema,
        study.n_samples as u64,
        MERGE_GROUP_ROWS,
        std::sync::Arc::new(source),
        WriteOptions::CHECKED,
    )?)
}

/// glibc's allocator, set for a study (a process-wide policy: call it once,
/// before the study; elsewhere it does nothing). Large buffers come from and
/// go back to the system: glibc otherwise raises its mmap threshold to the
/// largest buffer freed so far, and the merge's and the analysis'
/// column-sized buffers then come from the heap, whose holes kept the peak
/// growing with the row groups (measured: 0.7 MB more at 30,000 samples
/// than with the fixed threshold).
pub fn tune_allocator() {
    #[cfg(all(target_os = "linux", target_env = "gnu"))]
    {
        const M_MMAP_THRESHOLD: i32 = -3;
        // SAFETY: mallopt only changes the allocator's policy for later allocations.
        unsafe {
            glibc::mallopt(M_MMAP_THRESHOLD, 64 * 1024);
        }
    }
}

/// Hands the memory the runs freed back to the system (glibc keeps it in
/// per-thread arenas otherwise, where the merge on the main thread cannot
/// reuse it, so the peak would carry the runs' fragmentation into the
/// merge).
fn release_free_memory() {
    #[cfg(all(target_os = "linux", target_env = "gnu"))]
    // SAFETY: malloc_trim only returns free memory to the system.
    unsafe {
        glibc::malloc_trim(0);
    }
}

#[cfg(all(target_os = "linux", target_env = "gnu"))]
mod glibc {
    unsafe extern "C" {
        pub fn mallopt(param: i32, value: i32) -> i32;
        pub fn malloc_trim(pad: usize) -> i32;
    }
}

/// Checks `design.parquet` and keeps it when it passes; writes it when it
/// is missing or (set aside, with a warning) damaged. It depends on the
/// study file only, so rewriting it restores it.
fn ensure_design(study: &Study, path: &Path, warn: &mut Warn<'_>) -> Result<(), RunError> {
    if path.exists() && trust(path, "written again from the study file", warn)? {
        return Ok(());
    }
    write_design(study, path)
}

/// One run of sample `i`: its metrics, or why it failed.
pub fn run_sample(study: &Study, i: usize) -> Result<Metrics, SampleError> {
    let model = study.sample_model(i)?;
    Ok(simulate(&model, RunOptions { history: false })?.metrics)
}

/// The runs table (design columns, then metrics) of finished samples.
fn runs_table(study: &Study, mut results: Vec<(usize, Result<Metrics, SampleError>)>) -> Table {
    results.sort_by_key(|r| r.0);
    let ids: Vec<usize> = results.iter().map(|r| r.0).collect();
    let mut t = design_table(study, &ids);
    let mut m = MetricColumns::new(study.b_zones);
    for (_, r) in &results {
        match r {
            Ok(metrics) => m.push_ok(metrics),
            Err(e) => m.push_failed(e.kind(), &broadside_frames::error_text(e)),
        }
    }
    let m = m.finish();
    for (n, v) in m.names.into_iter().zip(m.columns) {
        t.push(n, v);
    }
    t
}

fn shard_range(n: usize, shard: Option<(usize, usize)>) -> std::ops::Range<usize> {
    match shard {
        None => 0..n,
        Some((k, count)) => (k * n / count)..((k + 1) * n / count),
    }
}

/// The file name stem of shard `k` of `n`'s table.
pub(crate) fn shard_name(k: usize, n: usize) -> String {
    format!("shard-{k:05}-of-{n:05}")
}

/// Writes the rows of `files` (Parquet tables of runs, each id once or
/// more) to `path` in sample order, each sample once, with its checksum,
/// without holding more than a column of a row group in memory
/// ([`write_merged`]). The rows must be exactly samples `range`. Every row
/// is checked against its sample's [`Study::limits`] on the way: one
/// outside is written as a failed run (`implausible`). With `analysis`
/// (the folder for its scratch files), returns what the analysis reads of
/// the rows, taken on the way.
pub(crate) fn write_sorted(
    files: &[PathBuf],
    path: &Path,
    study: &Study,
    range: std::ops::Range<usize>,
    analysis: Option<&Path>,
) -> Result<Option<AnalysisRuns>, RunError> {
    let empty = runs_table(study, Vec::new());
    let tap = match analysis {
        Some(d) => Some(AnalysisRuns::tap(study, d, range.start).map_err(io(d))?),
        None => None,
    };
    let shared = std::sync::Arc::new(study.clone());
    let check = RunsCheck::new(study.b_zones, move |id| shared.limits(id as usize));
    let merge = Merge {
        parts: files,
        ids: range.start as u64..range.end as u64,
        empty: &empty,
        group_rows: MERGE_GROUP_ROWS,
        tap: tap
            .clone()
            .map(|t| t as std::sync::Arc<dyn broadside_frames::study::ColumnTap>),
        check: Some(std::sync::Arc::new(check)),
        write: WriteOptions::CHECKED,
    };
    write_merged(merge, path).map_err(|source| RunError::Merge {
        file: path.to_path_buf(),
        source,
    })?;
    tap.map(|t| t.finish()).transpose()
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
                remove(
                    &out.join("shards")
                        .join(format!("{}.parquet.xxh3", shard_name(k, n))),
                )?;
            }
            None => {
                lock::refuse_if_held(&out.join("shards"))?;
                for name in [
                    "chunks",
                    "shards",
                    StudyFolder::RUNS,
                    StudyFolder::RANKING,
                    StudyFolder::RANKING_CSV,
                    StudyFolder::SENSITIVITY,
                    StudyFolder::STUDY_JSON,
                    StudyFolder::DESIGN,
                ] {
                    remove(&out.join(name))?;
                    remove(&broadside_frames::checksum::sidecar_path(&out.join(name)))?;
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

/// Where one call works: its chunk folder, its shard table (a shard only)
/// and its lock.
struct Scope {
    chunk_dir: PathBuf,
    shard_file: Option<PathBuf>,
    lock: PathBuf,
}

impl Scope {
    fn of(out: &Path, shard: Option<(usize, usize)>) -> Scope {
        match shard {
            None => Scope {
                chunk_dir: out.join("chunks"),
                shard_file: None,
                lock: out.join("study.lock"),
            },
            Some((k, n)) => {
                let shards = out.join("shards");
                Scope {
                    chunk_dir: shards.join(format!("{k}-of-{n}")).join("chunks"),
                    shard_file: Some(shards.join(format!("{}.parquet", shard_name(k, n)))),
                    lock: shards.join(format!("{k}-of-{n}.lock")),
                }
            }
        }
    }
}

/// The design's quality first, while the memory is otherwise empty
/// (computed after the runs, its blocks add to the analysis' peak). It is
/// O(n^2), about 16 s at 100,000 points, and only the summary needs it: a
/// shard leaves it to the merge.
fn quality_first(study: &Study, cfg: &RunConfig) {
    if cfg.shard.is_some() {
        return;
    }
    if cfg.progress != Progress::Quiet && study.n_samples >= 20_000 && study.quality_pending() {
        eprintln!(
            "study {}: design quality of {} points (O(n^2), a while)",
            study.file.name, study.n_samples
        );
    }
    study.quality();
}

/// A `--shard K/N` argument: block K (from 0) of N.
pub fn parse_shard(s: &str) -> Result<(usize, usize), RunError> {
    let refused = |expected| RunError::Shard {
        arg: s.to_string(),
        expected,
    };
    let (k, n) = s
        .split_once('/')
        .ok_or_else(|| refused("expected K/N, e.g. 3/100"))?;
    let k: usize = k.trim().parse().map_err(|_| refused("K is not a number"))?;
    let n: usize = n.trim().parse().map_err(|_| refused("N is not a number"))?;
    if n == 0 || k >= n {
        return Err(refused("expected 0 <= K < N"));
    }
    Ok((k, n))
}

/// Run (or resume) a study, or one shard of it, into `cfg.out`.
///
/// The folder (or the shard) is locked first. Every chunk is checked
/// before it is trusted: one that fails is set aside and its samples run
/// again; so are samples whose chunk went missing while the study ran. The
/// runs table is written from the trusted chunks, each row checked for
/// plausibility on the way.
pub fn run(study: &Study, cfg: &RunConfig) -> Result<RunReport, RunError> {
    tune_allocator();
    let t0 = Instant::now();
    let out = &cfg.out;
    quality_first(study, cfg);
    std::fs::create_dir_all(out).map_err(io(out))?;
    if let Some((k, n)) = cfg.shard
        && (n == 0 || k >= n)
    {
        return Err(RunError::Refused {
            dir: out.clone(),
            message: format!("--shard {k}/{n}: expected K/N with 0 <= K < N"),
        });
    }
    let mut warnings: Vec<String> = Vec::new();
    let mut warn = |w: String| {
        eprintln!("warning: {w}");
        warnings.push(w);
    };
    let scope = Scope::of(out, cfg.shard);
    let lock = open_folder(study, cfg, &scope, &mut warn)?;
    let range = shard_range(study.n_samples, cfg.shard);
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
        warnings: Vec::new(),
        runs: None,
    };
    if let Some(f) = &scope.shard_file
        && f.exists()
        && trust(f, "the shard's table is written again", &mut warn)?
    {
        report.skipped = range.len();
        report.wall_s = t0.elapsed().as_secs_f64();
        report.warnings = warnings;
        return Ok(report);
    }
    std::fs::create_dir_all(&scope.chunk_dir).map_err(io(&scope.chunk_dir))?;
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .map_err(|e| RunError::Refused {
            dir: out.clone(),
            message: format!("cannot start {threads} threads: {e}"),
        })?;
    let mut runs = Runs {
        study,
        cfg,
        dir: &scope.chunk_dir,
        pool: &pool,
        written: 0,
        secs: 0.0,
    };
    let files = runs.until_done(range.clone(), &mut report, &mut warn)?;
    let target = scope
        .shard_file
        .clone()
        .unwrap_or_else(|| out.join(StudyFolder::RUNS));
    let analysis = cfg.shard.is_none().then_some(out.as_path());
    report.runs = write_sorted(&files, &target, study, range, analysis)?;
    report.warnings = warnings;
    match &mut report.runs {
        Some(r) => r.hold(lock),
        None => drop(lock),
    }
    report.wall_s = t0.elapsed().as_secs_f64();
    report.throughput = if runs.secs > 0.0 {
        report.ran as f64 / runs.secs
    } else {
        0.0
    };
    Ok(report)
}

/// Locks the folder (or the shard) of `scope`, removes the temporary files
/// of dead processes, checks the manifest and writes or checks
/// `design.parquet`. Returns the lock.
fn open_folder(
    study: &Study,
    cfg: &RunConfig,
    scope: &Scope,
    warn: &mut Warn<'_>,
) -> Result<lock::FolderLock, RunError> {
    let out = &cfg.out;
    if let Some(parent) = scope.lock.parent() {
        std::fs::create_dir_all(parent).map_err(io(parent))?;
    }
    let lock = lock::acquire(&scope.lock, warn)?;
    // Temporary files of dead processes. The whole study's lock holder
    // sweeps the folder itself; a shard run of another host writing
    // `design.parquet` into the same folder at that moment would lose its
    // temporary file (running shards and the whole study into one folder
    // at once is not a supported layout).
    sweep_tmp(&scope.chunk_dir, |_| true)?;
    match cfg.shard {
        None => sweep_tmp(out, |_| true)?,
        Some((k, n)) => {
            let name = shard_name(k, n);
            sweep_tmp(&out.join("shards"), |b| b.starts_with(&name))?;
        }
    }
    check_manifest(study, out, cfg.fresh, cfg.shard)?;
    ensure_design(study, &out.join(StudyFolder::DESIGN), warn)?;
    Ok(lock)
}

/// Runs pending samples into chunk files.
struct Runs<'a> {
    study: &'a Study,
    cfg: &'a RunConfig,
    /// The chunk folder.
    dir: &'a Path,
    pool: &'a rayon::ThreadPool,
    /// Chunk files written so far by this call.
    written: usize,
    /// Time spent running \[s\].
    secs: f64,
}

/// A block of pending samples, run together into one chunk file: the ids
/// it scans (its pending ones are the block) and its first pending id.
struct Block {
    scan: std::ops::Range<usize>,
    first: usize,
}

/// Runs finished and failed, counted by the workers; the main thread reads
/// them for the progress a few times a second, instead of being woken for
/// every run (on 2 cores each wake-up takes a worker's core).
#[derive(Default)]
struct Counts {
    finished: AtomicUsize,
    failed: AtomicUsize,
}

/// The results of one block's runs, by sample id.
type BlockResults = Vec<(usize, Result<Metrics, SampleError>)>;

/// The pending samples of `range` (those no chunk of `chunks` holds) in
/// blocks of `chunk` consecutive pending ids (the last may be shorter): a
/// few words a block.
fn blocks_of(chunks: &Chunks, range: std::ops::Range<usize>, chunk: usize) -> Vec<Block> {
    let mut blocks = Vec::new();
    // The open block's first scanned id, first pending id and count.
    let mut open: Option<(usize, usize, usize)> = None;
    for i in range.clone() {
        if chunks.is_done(i) {
            continue;
        }
        let b = open.get_or_insert((i, i, 0));
        b.2 += 1;
        if b.2 == chunk {
            blocks.push(Block {
                scan: b.0..i + 1,
                first: b.1,
            });
            open = None;
        }
    }
    if let Some(b) = open {
        blocks.push(Block {
            scan: b.0..range.end,
            first: b.1,
        });
    }
    blocks
}

/// Runs the pending samples of `blocks` on `pool`, block after block (the
/// threads share a block), sending each block's results to `tx`; stops
/// when the receiver is gone.
fn run_blocks(
    study: &Study,
    cfg: &RunConfig,
    pool: &rayon::ThreadPool,
    blocks: &[Block],
    chunks: &Chunks,
    counts: &Counts,
    tx: mpsc::Sender<BlockResults>,
) {
    let delay = cfg.delay_ms;
    pool.install(|| {
        for block in blocks {
            let ids: Vec<usize> = block.scan.clone().filter(|&i| !chunks.is_done(i)).collect();
            let results: BlockResults = ids
                .par_iter()
                .with_max_len(1)
                .map(|&i| {
                    if delay > 0 {
                        std::thread::sleep(Duration::from_millis(delay));
                    }
                    let r = run_sample(study, i);
                    counts
                        .failed
                        .fetch_add(usize::from(r.is_err()), Ordering::Relaxed);
                    counts.finished.fetch_add(1, Ordering::Relaxed);
                    (i, r)
                })
                .collect();
            // The main thread has stopped (a chunk could not be written):
            // no more blocks.
            if tx.send(results).is_err() {
                break;
            }
        }
    })
}

impl Runs<'_> {
    /// Runs what no trusted chunk of the folder holds, in rounds (at most
    /// [`MAX_ROUNDS`]: a chunk removed or damaged while the study ran is
    /// run again), adding to `report`'s counts. Returns the trusted chunk
    /// files, which then hold every sample of `range`.
    fn until_done(
        &mut self,
        range: std::ops::Range<usize>,
        report: &mut RunReport,
        warn: &mut Warn<'_>,
    ) -> Result<Vec<PathBuf>, RunError> {
        let mut round = 0;
        loop {
            let chunks = scan_chunks(self.dir, range.clone(), warn)?;
            let missing = range.len() - chunks.n_done;
            if round == 0 {
                report.skipped = chunks.n_done;
            }
            if missing == 0 {
                return Ok(chunks.files);
            }
            if round == MAX_ROUNDS {
                return Err(RunError::ChunksLost {
                    dir: self.dir.to_path_buf(),
                    missing,
                    rounds: round,
                });
            }
            if round > 0 {
                warn(format!(
                    "{}: {missing} samples have no trusted chunk after the runs (a chunk was removed or damaged while the study ran); running them again",
                    self.dir.display()
                ));
            }
            let skipped = if round == 0 { chunks.n_done } else { 0 };
            let (ran, failed) = self.pending(&chunks, range.clone(), skipped)?;
            report.ran += ran;
            report.failed_now += failed;
            round += 1;
        }
    }

    /// Runs the samples of `range` that no chunk of `chunks` holds, in
    /// blocks of `chunk_size` consecutive pending ids, each block's results
    /// written to one chunk file named by its first id; `skipped` runs were
    /// finished before. Returns the runs done and how many failed. A chunk
    /// that cannot be written stops the runs after the block in flight.
    ///
    /// The threads share a block, and a block's runs go to one chunk file
    /// once all are in. So the chunks hold consecutive id ranges and the
    /// final table streams from them in order; a killed study loses at
    /// most one block (the chunk is written atomically). The last runs of
    /// a block wait for its slowest, a fraction of a run per thread per
    /// block.
    fn pending(
        &mut self,
        chunks: &Chunks,
        range: std::ops::Range<usize>,
        skipped: usize,
    ) -> Result<(usize, usize), RunError> {
        let (study, cfg, pool) = (self.study, self.cfg, self.pool);
        let n_pending = range.len() - chunks.n_done;
        let chunk = cfg.chunk_size.unwrap_or_else(|| study.chunk_size()).max(1);
        let mut progress = Reporter::new(cfg.progress, n_pending, skipped, &study.file.name);
        let blocks = blocks_of(chunks, range, chunk);
        let counts = Counts::default();
        let t_run = Instant::now();
        let first_error = std::thread::scope(|s| {
            let (tx, rx) = mpsc::channel::<BlockResults>();
            let (blocks, counts) = (&blocks, &counts);
            s.spawn(move || run_blocks(study, cfg, pool, blocks, chunks, counts, tx));
            let first_error = self.write_chunks(blocks, &rx, counts, &mut progress);
            // Dropping the receiver stops the workers after their block.
            drop(rx);
            first_error
        });
        let (ran, n_failed) = (counts.finished.into_inner(), counts.failed.into_inner());
        progress.set(ran, n_failed);
        self.secs += t_run.elapsed().as_secs_f64();
        release_free_memory();
        progress.finish();
        match first_error {
            Some(e) => Err(e),
            None => Ok((ran, n_failed)),
        }
    }

    /// Writes each block's results from `rx` to its chunk file as they
    /// come, showing the progress meanwhile, until the workers are done or
    /// a chunk cannot be written (that error is returned).
    fn write_chunks(
        &mut self,
        blocks: &[Block],
        rx: &mpsc::Receiver<BlockResults>,
        counts: &Counts,
        progress: &mut Reporter,
    ) -> Option<RunError> {
        let mut block = 0;
        loop {
            let got = rx.recv_timeout(Duration::from_millis(100));
            progress.set(
                counts.finished.load(Ordering::Relaxed),
                counts.failed.load(Ordering::Relaxed),
            );
            let results = match got {
                Ok(r) => r,
                Err(mpsc::RecvTimeoutError::Timeout) => continue,
                Err(mpsc::RecvTimeoutError::Disconnected) => return None,
            };
            let first = blocks[block].first;
            block += 1;
            let path = self.dir.join(format!("part-{first:010}.parquet"));
            self.written += 1;
            let opts = WriteOptions {
                fail_after_bytes: (self.cfg.fail_chunk == Some(self.written))
                    .then_some(FAULT_AFTER_BYTES),
                ..WriteOptions::CHECKED
            };
            if let Err(e) = runs_table(self.study, results).write_parquet_with(&path, opts) {
                return Some(e.into());
            }
        }
    }
}
