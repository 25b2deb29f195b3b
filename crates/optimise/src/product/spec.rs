//! The optimise file: a study file's `[[factor]]`, `[widths]`, `[cross]`,
//! `[objective]`, `[constraints]` and `[cost]` sections, validated by the
//! study crate as a study's are, plus an `[optimise]` section saying what
//! to minimise and how long. Every error names the file, the key and the
//! value.

use std::path::{Path, PathBuf};

use broadside_study::{ColumnRole, ConstraintsSpec, RankBy, Study};
use serde::{Deserialize, Serialize};
use toml::Table;

use crate::error::OptimiseError;
use crate::nsga2::Stall;
use crate::operators::Variation;

/// `[optimise]`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OptimiseSpec {
    /// Two or more outputs minimised: float metric columns of `runs.parquet`
    /// (e.g. `hip_impact_velocity_mps`) or `cost`.
    pub objectives: Vec<String>,
    /// Layouts per generation; the initial design is a space-filling Latin
    /// hypercube of this many points.
    #[serde(default = "d_population")]
    pub population: usize,
    /// At most this many layouts evaluated (whole generations; a crossed
    /// layout is one evaluation of as many runs as levels).
    pub max_evaluations: usize,
    /// Stop when the front's hypervolume gained less than `tolerance`
    /// (relative) over `generations` generations.
    #[serde(default)]
    pub stall: Option<Stall>,
    /// The hypervolume's reference point, one value per objective
    /// (default: from the first generation's front, see `optimise.json`).
    #[serde(default)]
    pub reference: Option<Vec<f64>>,
    /// Crossover and mutation (pymoo's NSGA-II defaults).
    #[serde(default)]
    pub variation: Variation,
}

fn d_population() -> usize {
    100
}

/// The study's constraints as the optimiser sees them: an output and its
/// limit (`None`: a flag, any zone crushed to its depth).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Constraint {
    /// The output (`peak_station_intrusion_m`, `peak_contact_force_n`, `depth_reached`).
    pub output: String,
    /// Its largest allowed value, in its unit.
    pub limit: Option<f64>,
}

/// A validated optimise file.
#[derive(Clone, Debug)]
pub struct OptimiseFile {
    /// The file.
    pub path: PathBuf,
    /// The study its sections make (its design is unused: the optimiser
    /// draws the layouts).
    pub study: Study,
    /// `[optimise]`.
    pub spec: OptimiseSpec,
    /// The active constraints.
    pub constraints: Vec<Constraint>,
    /// Layout factor columns of the study (indices into `study.columns`; the crossed key is not one).
    pub layout_columns: Vec<usize>,
    /// Hypercube columns the optimiser varies.
    pub dimensions: usize,
    /// Hash of the study sections and the resolved scenario (the manifest
    /// also keeps the whole text).
    pub hash: String,
}

/// Keys of a study file that an optimise file does not take.
const NOT_IN_OPTIMISE: [(&str, &str); 4] = [
    (
        "samples",
        "the initial design is [optimise].population layouts",
    ),
    (
        "design",
        "the initial design is a space-filling Latin hypercube",
    ),
    (
        "chunk_size",
        "an optimisation keeps one checkpoint per generation",
    ),
    (
        "ese",
        "the initial design uses the default space-filling options",
    ),
];

fn invalid(
    file: &Path,
    key: &str,
    value: impl ToString,
    expected: impl Into<String>,
) -> OptimiseError {
    OptimiseError::Invalid {
        file: file.to_path_buf(),
        key: key.to_string(),
        value: value.to_string(),
        expected: expected.into(),
    }
}

impl OptimiseFile {
    /// Read and validate an optimise file.
    pub fn load(path: &Path) -> Result<OptimiseFile, OptimiseError> {
        let text = std::fs::read_to_string(path).map_err(|source| OptimiseError::Io {
            path: path.to_path_buf(),
            source,
        })?;
        OptimiseFile::from_text(path, &text)
    }

    /// Validate the text of an optimise file read from `path`, in this
    /// order, so a file with several faults is told of the first:
    /// `[optimise]` as written, the study keys it does not take,
    /// `population`, the study sections (as [`Study::from_text`] checks
    /// them, `[constraints]` among them), the objectives, the budget, the
    /// reference point and the stall, then the factors.
    pub fn from_text(path: &Path, text: &str) -> Result<OptimiseFile, OptimiseError> {
        let (raw, spec) = split_sections(path, text)?;
        let study = study_of(path, raw, &spec)?;
        check_objectives(path, &spec, &study)?;
        check_budget(path, &spec)?;
        let constraints = constraints_of(&study.file.constraints);
        let layout_columns = (0..study.columns.len())
            .filter(|&c| study.columns[c].role != ColumnRole::Cross)
            .collect();
        let dimensions = study
            .unit
            .as_ref()
            .map_or(0, broadside_study::PointSource::d);
        if dimensions == 0 {
            return Err(invalid(
                path,
                "factor",
                "[]",
                "at least one factor with a range, or [widths]",
            ));
        }
        let hash = study.hash.clone();
        Ok(OptimiseFile {
            path: path.to_path_buf(),
            study,
            spec,
            constraints,
            layout_columns,
            dimensions,
            hash,
        })
    }

    /// Whether an objective over crossed levels is their mean (else the worst).
    pub fn mean_over_levels(&self) -> bool {
        self.study
            .file
            .cross
            .as_ref()
            .is_some_and(|c| c.rank_by == RankBy::Mean)
    }

    /// The layout factors' scenario keys.
    pub fn factor_keys(&self) -> Vec<String> {
        self.layout_columns
            .iter()
            .map(|&c| self.study.columns[c].key.clone())
            .collect()
    }
}

/// Two or more objectives, each `cost` or a float metric column, once each.
fn check_objectives(path: &Path, spec: &OptimiseSpec, study: &Study) -> Result<(), OptimiseError> {
    let list = format!("[{}]", spec.objectives.join(", "));
    if spec.objectives.len() < 2 {
        return Err(invalid(
            path,
            "optimise.objectives",
            list,
            "two or more objectives (for one, rank a study)",
        ));
    }
    let known = broadside_frames::metrics::metric_columns(study.b_zones);
    for o in &spec.objectives {
        let ok = o == "cost"
            || known
                .iter()
                .any(|(k, kind)| k == o && *kind == broadside_frames::study::Kind::F64);
        if !ok {
            return Err(invalid(
                path,
                "optimise.objectives",
                o,
                "`cost` or a float metric column of runs.parquet (e.g. hip_impact_velocity_mps, peak_station_intrusion_m)",
            ));
        }
    }
    for (i, o) in spec.objectives.iter().enumerate() {
        if spec.objectives[..i].contains(o) {
            return Err(invalid(
                path,
                "optimise.objectives",
                o,
                "each objective once",
            ));
        }
    }
    Ok(())
}

/// The text parsed: the study sections, and `[optimise]` as written.
fn split_sections(path: &Path, text: &str) -> Result<(Table, OptimiseSpec), OptimiseError> {
    let mut raw: Table = text
        .parse()
        .map_err(|e: toml::de::Error| OptimiseError::File {
            file: path.to_path_buf(),
            message: e.to_string().trim_end().to_string(),
        })?;
    let Some(section) = raw.remove("optimise") else {
        return Err(invalid(
            path,
            "optimise",
            "(missing)",
            "an [optimise] section with objectives and max_evaluations",
        ));
    };
    let spec: OptimiseSpec =
        section
            .try_into()
            .map_err(|e: toml::de::Error| OptimiseError::File {
                file: path.to_path_buf(),
                message: format!("optimise: {}", e.message().trim()),
            })?;
    Ok((raw, spec))
}

/// The study the sections `raw` make: none of the study keys an optimise
/// file does not take, at least 4 layouts a generation, which are the
/// study's samples (a plain Latin hypercube; the optimiser draws its own).
fn study_of(path: &Path, mut raw: Table, spec: &OptimiseSpec) -> Result<Study, OptimiseError> {
    for (key, why) in NOT_IN_OPTIMISE {
        if let Some(v) = raw.get(key) {
            return Err(invalid(
                path,
                key,
                v,
                format!("no `{key}` in an optimise file ({why})"),
            ));
        }
    }
    if spec.population < 4 {
        return Err(invalid(
            path,
            "optimise.population",
            spec.population,
            "at least 4 layouts per generation",
        ));
    }
    raw.insert(
        "samples".into(),
        toml::Value::Integer(spec.population as i64),
    );
    raw.insert("design".into(), toml::Value::String("lhs".into()));
    let study_text = toml::to_string(&raw).map_err(|e| OptimiseError::File {
        file: path.to_path_buf(),
        message: e.to_string(),
    })?;
    Ok(Study::from_text(path, &study_text)?)
}

/// The budget and the stopping: at least one generation of evaluations, a
/// finite reference value per objective, a stall of at least one
/// generation and a tolerance `>= 0`.
fn check_budget(path: &Path, spec: &OptimiseSpec) -> Result<(), OptimiseError> {
    if spec.max_evaluations < spec.population {
        return Err(invalid(
            path,
            "optimise.max_evaluations",
            spec.max_evaluations,
            format!(
                "at least one generation ({} layouts, optimise.population)",
                spec.population
            ),
        ));
    }
    if let Some(r) = &spec.reference
        && (r.len() != spec.objectives.len() || r.iter().any(|v| !v.is_finite()))
    {
        return Err(invalid(
            path,
            "optimise.reference",
            format!("{r:?}"),
            format!("one finite value per objective ({})", spec.objectives.len()),
        ));
    }
    if let Some(s) = spec.stall
        && (s.generations == 0 || s.tolerance.is_nan() || s.tolerance < 0.0)
    {
        return Err(invalid(
            path,
            "optimise.stall",
            format!("{s:?}"),
            "generations >= 1 and tolerance >= 0",
        ));
    }
    Ok(())
}

/// The active constraints of `[constraints]` (its limits the study file
/// checked: positive and finite).
fn constraints_of(c: &ConstraintsSpec) -> Vec<Constraint> {
    let mut constraints = Vec::new();
    if let Some(m) = c.max_peak_station_intrusion_m {
        constraints.push(Constraint {
            output: "peak_station_intrusion_m".into(),
            limit: Some(m),
        });
    }
    if let Some(m) = c.max_peak_contact_force_n {
        constraints.push(Constraint {
            output: "peak_contact_force_n".into(),
            limit: Some(m),
        });
    }
    if c.forbid_depth_reached {
        constraints.push(Constraint {
            output: "depth_reached".into(),
            limit: None,
        });
    }
    constraints
}
