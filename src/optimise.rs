//! `broadside optimise FILE`: NSGA-II over a study file's factors.

use anyhow::{Result, bail};
use broadside_optimise::{OptimiseConfig, OptimiseFile};
use std::path::PathBuf;

#[derive(clap::Args)]
pub struct OptimiseArgs {
    /// Optimise file (TOML), e.g. studies/side-layout-optimise.toml.
    pub file: PathBuf,
    #[command(flatten)]
    pub folder: crate::study::OutputFolderArgs,
    /// A study output folder (its ranking.parquet) to compare with: the
    /// hypervolume of its non-dominated feasible layouts at the same reference point.
    #[arg(long, value_name = "STUDY_DIR")]
    pub compare: Option<PathBuf>,
    /// Do not draw the charts (DIR/charts/*.svg and DIR/index.html).
    #[arg(long)]
    pub no_charts: bool,
    #[command(flatten)]
    pub charts: crate::report_cmd::ChartArgs,
    /// End after this many generations were run, as if killed (testing aid).
    #[arg(long, hide = true, value_name = "K")]
    pub interrupt_after: Option<usize>,
}

pub fn run(a: &OptimiseArgs) -> Result<()> {
    broadside_study::tune_allocator();
    let chart_options = (!a.no_charts).then(|| a.charts.options()).transpose()?;
    let file = OptimiseFile::load(&a.file)?;
    let out = a.folder.out_dir(&file.study.file.name);
    let cfg = OptimiseConfig {
        out: out.clone(),
        threads: a.folder.threads,
        fresh: a.folder.fresh,
        progress: a.folder.progress(),
        interrupt_after: a.interrupt_after,
    };
    let r = broadside_optimise::optimise(&file, &cfg)?;
    let Some(stop) = r.stop else {
        bail!(
            "interrupted after {} generations ({} layouts); rerun the same command to resume",
            r.generations,
            r.evaluations
        );
    };
    println!(
        "optimise {}: {} layouts in {} generations ({} from checkpoints), stopped by {:?}; {} failed; {:.1} s on {} threads",
        file.study.file.name,
        r.evaluations,
        r.generations,
        r.replayed,
        stop,
        r.failed,
        r.wall_s,
        r.threads
    );
    let reference = r.reference.clone().unwrap_or_default();
    println!(
        "front: {} layouts, hypervolume {} at reference {:?} ({})",
        r.front_size,
        r.hypervolume.map_or("-".into(), |h| format!("{h:.6e}")),
        reference,
        file.spec.objectives.join(", ")
    );
    if let Some(dir) = &a.compare {
        let c = broadside_optimise::compare_study(&file, dir, &reference, &out)?;
        println!(
            "study {}: {} layouts, {} feasible, front {} layouts, hypervolume {:.6e} at the same reference",
            dir.display(),
            c.layouts,
            c.feasible,
            c.front_size,
            c.hypervolume
        );
    }
    if let Some(o) = chart_options {
        crate::report_cmd::print(&broadside_report::draw_optimise_with(&out, &o)?);
    }
    println!("wrote {}", out.display());
    Ok(())
}
