//! `broadside study FILE` and `broadside study merge DIR...`.

use anyhow::{Context, Result};
use broadside_study::{Progress, RunConfig, Study, parse_shard};
use std::path::PathBuf;
use std::time::Instant;

#[derive(clap::Args)]
#[command(args_conflicts_with_subcommands = true)]
pub struct StudyArgs {
    #[command(subcommand)]
    pub cmd: Option<StudyCmd>,
    #[command(flatten)]
    pub run: StudyRunArgs,
}

#[derive(clap::Subcommand)]
pub enum StudyCmd {
    /// Join the shards of a study (from one or more output folders) into the
    /// single-machine tables: runs, ranking, sensitivity, study.json.
    Merge {
        /// Output folders holding shards/shard-K-of-N.parquet.
        #[arg(required = true)]
        dirs: Vec<PathBuf>,
        /// Where to write the merged tables (default: the first folder).
        #[arg(long)]
        out: Option<PathBuf>,
        /// Do not draw the study's charts.
        #[arg(long)]
        no_charts: bool,
        #[command(flatten)]
        charts: crate::report_cmd::ChartArgs,
    },
}

// The field docs are clap's --help text, printed as written: units stay `[m]`
// there, so rustdoc's link lint is off for them alone.
#[allow(rustdoc::broken_intra_doc_links)]
#[derive(clap::Args)]
pub struct StudyRunArgs {
    /// Study file (TOML), e.g. studies/side-layout.toml.
    pub file: Option<PathBuf>,
    #[command(flatten)]
    pub folder: OutputFolderArgs,
    /// Run block K of N of the samples (K from 0), e.g. --shard $SLURM_ARRAY_TASK_ID/1000.
    #[arg(long, value_name = "K/N")]
    pub shard: Option<String>,
    /// Finished runs per Parquet chunk file (default: the study's chunk_size, else 200).
    #[arg(long)]
    pub chunk_size: Option<usize>,
    /// Do not draw the study's charts (DIR/charts/*.svg and DIR/index.html).
    #[arg(long)]
    pub no_charts: bool,
    #[command(flatten)]
    pub charts: crate::report_cmd::ChartArgs,
    /// Sleep this long before each run [ms] (testing aid: a study slow enough to interrupt).
    #[arg(long, hide = true, default_value_t = 0)]
    pub delay_ms: u64,
    /// The K-th chunk file this call writes (from 1) fails as on a full disk (testing aid).
    #[arg(long, hide = true, value_name = "K")]
    pub fail_chunk: Option<usize>,
}

/// The output folder, threads, restart and quiet options that `broadside
/// study` and `broadside optimise` share.
#[derive(clap::Args)]
pub struct OutputFolderArgs {
    /// Output folder (default: output/NAME, NAME the `name` in the file).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Worker threads (default: all cores).
    #[arg(long, short = 'j')]
    pub threads: Option<usize>,
    /// Discard earlier results in the output folder, also those of a changed file.
    #[arg(long)]
    pub fresh: bool,
    /// No progress bar or log lines.
    #[arg(long, short = 'q')]
    pub quiet: bool,
}

impl OutputFolderArgs {
    /// `--out`, else output/NAME.
    pub fn out_dir(&self, name: &str) -> PathBuf {
        self.out
            .clone()
            .unwrap_or_else(|| PathBuf::from("output").join(name))
    }

    /// No progress with `--quiet`, else a bar on a terminal and log lines otherwise.
    pub fn progress(&self) -> Progress {
        if self.quiet {
            Progress::Quiet
        } else {
            Progress::Auto
        }
    }
}

pub fn run(a: &StudyArgs) -> Result<()> {
    match &a.cmd {
        Some(StudyCmd::Merge {
            dirs,
            out,
            no_charts,
            charts,
        }) => merge(dirs, out.as_ref(), (!*no_charts).then_some(charts)),
        None => run_study(&a.run),
    }
}

fn run_study(a: &StudyRunArgs) -> Result<()> {
    let file = a.file.as_ref().context(
        "a study file is needed: broadside study FILE (or broadside study merge DIR...)",
    )?;
    let t0 = Instant::now();
    if !a.no_charts {
        // A bad --filmstrip is refused before the runs, not after.
        a.charts.options()?;
    }
    let study = Study::load(file)?;
    let out = a.folder.out_dir(&study.file.name);
    let shard = a.shard.as_deref().map(parse_shard).transpose()?;
    let cfg = RunConfig {
        out: out.clone(),
        threads: a.folder.threads,
        fresh: a.folder.fresh,
        shard,
        progress: a.folder.progress(),
        chunk_size: a.chunk_size,
        delay_ms: a.delay_ms,
        fail_chunk: a.fail_chunk,
    };
    let report = broadside_study::run(&study, &cfg)?;
    if let Some((k, n)) = shard {
        println!(
            "study {}: shard {k}/{n} done, {} samples ({} run now, {} failed, {} already finished) in {:.2} s, {:.1} runs/s; merge with `broadside study merge {}`",
            study.file.name,
            report.in_scope,
            report.ran,
            report.failed_now,
            report.skipped,
            t0.elapsed().as_secs_f64(),
            report.throughput,
            out.display()
        );
        return Ok(());
    }
    let runs = report
        .runs
        .as_ref()
        .context("the study finished without a runs table")?;
    if !a.folder.quiet {
        eprintln!(
            "study {}: ranking and sensitivity of {} runs",
            study.file.name, study.n_samples
        );
    }
    let text = broadside_study::write_outputs(
        &study,
        runs,
        &out,
        Some(&report),
        t0.elapsed().as_secs_f64(),
    )?;
    print!("{text}");
    println!(
        "wrote {}/{{design,runs,ranking,sensitivity}}.parquet, ranking.csv, study.json",
        out.display()
    );
    charts(&study, &out, (!a.no_charts).then_some(&a.charts));
    Ok(())
}

fn merge(
    dirs: &[PathBuf],
    out: Option<&PathBuf>,
    chart_args: Option<&crate::report_cmd::ChartArgs>,
) -> Result<()> {
    let t0 = Instant::now();
    let out = out.cloned().unwrap_or_else(|| dirs[0].clone());
    let (study, runs) = broadside_study::merge(dirs, &out)?;
    let text =
        broadside_study::write_outputs(&study, &runs, &out, None, t0.elapsed().as_secs_f64())?;
    print!("{text}");
    println!(
        "wrote {}/{{design,runs,ranking,sensitivity}}.parquet, ranking.csv, study.json",
        out.display()
    );
    charts(&study, &out, chart_args);
    Ok(())
}

/// The single call site for the study charts (the report crate), unless
/// `--no-charts` (`None`). A chart that cannot be drawn is a warning: the
/// tables are already written.
fn charts(study: &Study, out: &std::path::Path, args: Option<&crate::report_cmd::ChartArgs>) {
    let Some(args) = args else {
        return;
    };
    let options = match args.options() {
        Ok(o) => o,
        Err(e) => {
            eprintln!("warning: study charts not drawn: {e:#}");
            return;
        }
    };
    match broadside_report::draw_study_with(out, Some(study), &options) {
        Ok(r) => crate::report_cmd::print(&r),
        Err(e) => eprintln!(
            "warning: study charts not drawn: {}",
            broadside_frames::error_text(&e)
        ),
    }
}
