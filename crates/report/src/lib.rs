//! # broadside-report: charts of runs and studies
//!
//! Reads the tables that `broadside run` and `broadside study` leave in their
//! output folder (never the simulation) and draws SVG charts after the
//! paper's figures into `DIR/charts/`, with an `index.html` that shows them
//! all with a one-line caption each. Every chart has numbers on its axes and
//! units in its axis labels, and zone B*j* has the same colour in every chart
//! ([`ZONE_COLOURS`]).
//!
//! - A run folder (`history.parquet`, `metrics.json`, `scenario.json`):
//!   deformation, zone forces, the occupant and the hip impact, both cars'
//!   kinematics, the contour at the end of compression, B's crush profile
//!   (profile model), the zone characteristics ([`draw_run`]).
//! - A study folder (`runs.parquet`, `ranking.parquet`,
//!   `sensitivity.parquet`, `study.json`; `validation.parquet` if present):
//!   deformation against impact speed and the contours per speed, the
//!   occupant-hazard map, the best layouts' zone strips, the sensitivity
//!   tornado, each factor against the hip impact velocity ([`draw_study`]).
//!
//! A missing or unreadable table is reported (which file, why) in
//! [`Report::problems`] and the charts that do not need it are drawn anyway.
//!
//! ```
//! # fn main() -> Result<(), Box<dyn std::error::Error>> {
//! use broadside_frames::DataFrame;
//! let dir = std::env::temp_dir().join(format!("broadside-report-doc-{}", std::process::id()));
//! std::fs::create_dir_all(&dir)?;
//! // A run folder with a history but no metrics.json nor scenario.json:
//! let t: Vec<f64> = (0..50).map(|i| i as f64 * 1e-3).collect();
//! let c: Vec<f64> = t.iter().map(|t| 4.0 * t).collect();
//! let cols = vec![
//!     polars::prelude::Column::new("t_s".into(), t.clone()),
//!     polars::prelude::Column::new("b_zone1_intrusion_m".into(), c),
//! ];
//! let mut df = DataFrame::new(t.len(), cols)?;
//! broadside_frames::write_parquet(&mut df, &dir.join("history.parquet"))?;
//! let report = broadside_report::draw(&dir)?;
//! assert!(report.charts.iter().any(|c| c.file.ends_with("deformation.svg")));
//! assert!(report.problems.iter().any(|p| p.file.ends_with("metrics.json")));
//! assert!(dir.join("index.html").exists());
//! # std::fs::remove_dir_all(&dir)?;
//! # Ok(()) }
//! ```

#![warn(missing_docs)]

mod chart;
mod crush_profile;
mod error;
mod filmstrip;
mod html;
mod optimise;
mod replay;
mod rerun;
mod run;
pub mod scene;
mod strip;
mod study;
mod tables;
mod topview;
mod validation;
mod view;

pub use chart::{
    CAR_A, CAR_B, FONT_BYTES, Figure, Panel, PanelMeta, Series, Shape, ZONE_COLOURS, colormap, hex,
    render, zone_colour,
};

pub use error::{ChartError, WithoutFile};
pub use filmstrip::{StripTime, TimesError, default_times, parse_times};
pub use rerun::{Rerun, rerun_sample};
pub use study::{HazardAxes, HazardRule, hazard_axes};
pub use topview::read_profile;
pub use view::View;

use std::path::{Path, PathBuf};
use thiserror::Error;

/// What the caller can choose about the charts.
#[derive(Clone, Debug, PartialEq)]
pub struct Options {
    /// The filmstrip's panels ([`default_times`]: 0, 10, 20, 40, 80 ms after
    /// the first contact and the end of contact).
    pub filmstrip: Vec<StripTime>,
}

impl Default for Options {
    fn default() -> Self {
        Options {
            filmstrip: default_times(),
        }
    }
}

/// Why no report could be drawn at all.
#[derive(Debug, Error)]
pub enum ReportError {
    /// The folder holds neither a run's nor a study's tables.
    #[error(
        "{dir}: not a run or study output folder (no history.parquet, metrics.json, runs.parquet nor study.json)"
    )]
    NotAnOutputFolder {
        /// The folder given.
        dir: PathBuf,
    },
    /// A folder for the charts could not be created.
    #[error("{file}")]
    Io {
        /// The folder.
        file: PathBuf,
        /// What the operating system said.
        source: std::io::Error,
    },
    /// A chart could not be rendered.
    #[error("{file}: drawing failed")]
    Render {
        /// The SVG file.
        file: PathBuf,
        /// Why the chart could not be drawn (boxed to keep the error small).
        #[source]
        source: Box<ChartError>,
    },
    /// A chart or the index page could not be written.
    #[error("{file}: drawing failed: {message}")]
    Draw {
        /// The SVG or HTML file.
        file: PathBuf,
        /// What went wrong.
        message: String,
    },
}

/// What kind of output folder a report was drawn for.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FolderKind {
    /// The output of `broadside run` (`history.parquet`, `metrics.json`).
    Run,
    /// The output of `broadside study` (`runs.parquet`, `study.json`).
    Study,
    /// An optimisation's folder (`optimise.json`, `pareto.parquet`).
    Optimise,
}

/// One chart written.
#[derive(Clone, Debug)]
pub struct Chart {
    /// The SVG file (or the replay's HTML page).
    pub file: PathBuf,
    /// The figure's title.
    pub title: String,
    /// One line for the index page.
    pub caption: String,
}

/// A table that could not be used, and what was not drawn because of it.
#[derive(Clone, Debug)]
pub struct Problem {
    /// The table's file.
    pub file: PathBuf,
    /// Why it could not be used (missing, unreadable, a column absent).
    pub reason: String,
    /// Charts left out (or drawn without this table's part).
    pub affects: Vec<String>,
}

/// What a [`Problem`]'s reason is written from: a text, or a chart's
/// error with its causes.
pub(crate) trait Reason {
    /// The reason as one line.
    fn text(self) -> String;
}

impl Reason for &str {
    fn text(self) -> String {
        self.to_string()
    }
}

impl Reason for String {
    fn text(self) -> String {
        self
    }
}

impl Reason for ChartError {
    fn text(self) -> String {
        broadside_frames::error_text(&self)
    }
}

impl std::fmt::Display for Problem {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}: {}", self.file.display(), self.reason)?;
        if !self.affects.is_empty() {
            write!(f, " (affects: {})", self.affects.join(", "))?;
        }
        Ok(())
    }
}

/// The charts drawn for one folder.
#[derive(Clone, Debug)]
pub struct Report {
    /// The output folder.
    pub dir: PathBuf,
    /// Whether it holds a run or a study.
    pub kind: FolderKind,
    /// The charts written, in order.
    pub charts: Vec<Chart>,
    /// Tables that could not be used.
    pub problems: Vec<Problem>,
    /// Charts that do not apply to this folder, and why (e.g. a study that does not vary the speed).
    pub notes: Vec<String>,
    /// The index page.
    pub index: PathBuf,
}

impl Report {
    fn new(dir: &Path, kind: FolderKind) -> Self {
        Report {
            dir: dir.to_path_buf(),
            kind,
            charts: vec![],
            problems: vec![],
            notes: vec![],
            index: dir.join("index.html"),
        }
    }

    /// Lists `file` as a problem; `reason` is rendered as text (a
    /// [`ChartError`]'s message and its causes, without the file).
    pub(crate) fn problem(&mut self, file: &Path, reason: impl Reason, affects: &[&str]) {
        self.problems.push(Problem {
            file: file.to_path_buf(),
            reason: reason.text(),
            affects: affects.iter().map(|s| s.to_string()).collect(),
        });
    }

    /// Renders and writes one figure to `charts/<stem>.svg`.
    pub(crate) fn write(&mut self, fig: &Figure) -> Result<(), ReportError> {
        let file = self.dir.join("charts").join(format!("{}.svg", fig.stem));
        let svg = render(fig).map_err(|source| ReportError::Render {
            file: file.clone(),
            source: Box::new(source),
        })?;
        self.write_file(
            &format!("{}.svg", fig.stem),
            svg.as_bytes(),
            &fig.title,
            &fig.caption,
        )
    }

    /// Writes a drawn file to `charts/<name>` (atomically) and lists it.
    pub(crate) fn write_file(
        &mut self,
        name: &str,
        bytes: &[u8],
        title: &str,
        caption: &str,
    ) -> Result<(), ReportError> {
        let dir = self.dir.join("charts");
        std::fs::create_dir_all(&dir).map_err(|source| ReportError::Io {
            file: dir.clone(),
            source,
        })?;
        let file = dir.join(name);
        broadside_frames::write_atomic(&file, bytes).map_err(|e| ReportError::Draw {
            file: file.clone(),
            message: e.to_string(),
        })?;
        self.charts.push(Chart {
            file,
            title: title.to_string(),
            caption: caption.to_string(),
        });
        Ok(())
    }
}

/// Which kind of output folder `dir` is, if any.
pub fn detect(dir: &Path) -> Option<FolderKind> {
    match broadside_frames::OutputFolder::detect(dir)? {
        broadside_frames::OutputFolder::Optimise(_) => Some(FolderKind::Optimise),
        broadside_frames::OutputFolder::Study(_) => Some(FolderKind::Study),
        broadside_frames::OutputFolder::Run(_) => Some(FolderKind::Run),
        broadside_frames::OutputFolder::Import(_) => None,
    }
}

/// Draws the charts of a run or a study folder (detected from its files)
/// with the default [`Options`].
pub fn draw(dir: &Path) -> Result<Report, ReportError> {
    draw_with(dir, &Options::default())
}

/// Draws the charts of a run or a study folder (detected from its files).
pub fn draw_with(dir: &Path, opts: &Options) -> Result<Report, ReportError> {
    match detect(dir) {
        Some(FolderKind::Run) => draw_run_with(dir, opts),
        Some(FolderKind::Study) => draw_study_with(dir, None, opts),
        Some(FolderKind::Optimise) => draw_optimise_with(dir, opts),
        None => Err(ReportError::NotAnOutputFolder {
            dir: dir.to_path_buf(),
        }),
    }
}

/// Draws an optimisation folder's charts (the front in pairs of
/// objectives, hypervolume against evaluations, the front's layouts as B's
/// side, the filmstrip of its first row) and its index page.
pub fn draw_optimise_with(dir: &Path, opts: &Options) -> Result<Report, ReportError> {
    let mut r = Report::new(dir, FolderKind::Optimise);
    optimise::draw(&mut r, opts)?;
    html::write_index(&r)?;
    Ok(r)
}

/// Draws a run folder's charts with the default [`Options`] ([`draw_run_with`]).
pub fn draw_run(dir: &Path) -> Result<Report, ReportError> {
    draw_run_with(dir, &Options::default())
}

/// Draws a run folder's charts (1-6 of issue 3, the replay and the
/// filmstrip, and simulated against measured when `broadside validate`
/// left a `validation.parquet`) and its index page.
pub fn draw_run_with(dir: &Path, opts: &Options) -> Result<Report, ReportError> {
    let mut r = Report::new(dir, FolderKind::Run);
    run::draw(&mut r, opts)?;
    validation::draw_validation(&mut r)?;
    html::write_index(&r)?;
    Ok(r)
}

/// Draws a study folder's charts with the default [`Options`], the study
/// found from its `study.json` ([`draw_study_with`]).
pub fn draw_study(dir: &Path) -> Result<Report, ReportError> {
    draw_study_with(dir, None, &Options::default())
}

/// Draws a study folder's charts (7-11 of issue 3, the filmstrip of the
/// best and the worst layout, and validation if present) and its index
/// page. The filmstrip reruns two samples of `study`; without one, the
/// study file named in `study.json` is loaded, and used only if its hash is
/// the stored one.
pub fn draw_study_with(
    dir: &Path,
    study: Option<&broadside_study::Study>,
    opts: &Options,
) -> Result<Report, ReportError> {
    let mut r = Report::new(dir, FolderKind::Study);
    study::draw(&mut r)?;
    rerun::draw_filmstrip(&mut r, study, opts)?;
    html::write_index(&r)?;
    Ok(r)
}
