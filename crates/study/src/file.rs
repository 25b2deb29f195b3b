//! The study file (`studies/*.toml`): what it says, as written, and its
//! validation into a [`Study`] (factors resolved to scenario keys, the design
//! drawn). Every error names the file, the key and the value.

use std::path::{Path, PathBuf};

use broadside_core::CheckedCharacteristic;
use broadside_scenario::{
    Origins, ScenarioError, apply_set, lookup, model_from_spec_checked, spec_from_tree,
};
use serde::{Deserialize, Serialize};
use toml::{Table, Value};

use crate::limits::LimitBase;
use crate::{
    Design, EseOptions, LatinHypercube, PointSource, Quality, RunError, SampleError,
    WidthComposition, quality_of,
};

mod base;
mod constraints;
mod draw;
mod factors;
mod outputs;
mod parse;
mod widths;

use base::Base;
use factors::Columns;

/// The study file as written.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StudyFile {
    /// Short name: the output folder is `output/<name>`.
    pub name: String,
    /// One line saying what the study asks.
    #[serde(default)]
    pub description: String,
    /// Base scenario, relative to the study file.
    pub scenario: PathBuf,
    /// Overrides of the base scenario (`--set` syntax), applied before the factors.
    #[serde(default)]
    pub set: Vec<String>,
    /// Number of samples (layouts for a crossed design, base points for Saltelli).
    #[serde(default)]
    pub samples: Option<usize>,
    /// Seed of the design's random draws (the same seed, the same design).
    #[serde(default)]
    pub seed: u64,
    /// How the samples are drawn.
    #[serde(default)]
    pub design: DesignKind,
    /// Options of the space-filling optimiser.
    #[serde(default)]
    pub ese: Option<EseOptions>,
    /// Finished runs per Parquet chunk file.
    #[serde(default)]
    pub chunk_size: Option<usize>,
    /// The `[[factor]]` tables: scenario keys varied over a range or levels.
    #[serde(default, rename = "factor")]
    pub factors: Vec<FactorSpec>,
    /// Car B's zone widths varied as a composition.
    #[serde(default)]
    pub widths: Option<WidthsSpec>,
    /// Every layout run at each level of one key.
    #[serde(default)]
    pub cross: Option<CrossSpec>,
    /// What the ranking minimises.
    #[serde(default)]
    pub objective: ObjectiveSpec,
    /// Limits a layout must meet to rank first.
    #[serde(default)]
    pub constraints: ConstraintsSpec,
    /// The tie-breaking cost of a layout.
    #[serde(default)]
    pub cost: CostSpec,
    /// Which outputs the sensitivity analysis covers, and its bootstrap.
    #[serde(default)]
    pub sensitivity: SensitivitySpec,
    /// What the study's report draws (`[report]`: the hazard map's axes).
    #[serde(default)]
    pub report: ReportSpec,
}

/// `[report]`: choices for the study's charts.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ReportSpec {
    /// The hazard map's x and y factor (two distinct factor keys); default:
    /// the two with the largest sensitivity of the hip impact velocity.
    #[serde(default)]
    pub hazard_axes: Option<Vec<String>>,
}

/// How the samples are drawn.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum DesignKind {
    /// Plain Latin hypercube.
    #[default]
    Lhs,
    /// Latin hypercube optimised by ESE (maximin plus discrepancy).
    SpaceFilling,
    /// Every combination of the factors' `levels`.
    FullFactorial,
    /// Saltelli scheme for Sobol indices: `samples * (d + 2)` runs.
    Saltelli,
}

/// Linear or log-uniform range.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Scale {
    /// Uniform over the range.
    #[default]
    Linear,
    /// Uniform in the logarithm over a positive range.
    Log,
}

/// One `[[factor]]`: a scenario key (or car B's zone stiffness scales) over a
/// range, or over levels for a full-factorial design.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FactorSpec {
    /// Scenario key path, as for `--set` (e.g. `car_a.speed_kmh`).
    #[serde(default)]
    pub key: Option<String>,
    /// Shorthand: one factor `car_b.zones.zone.{j}.stiffness_scale` per zone index j (from 0).
    #[serde(default)]
    pub stiffness_zones: Option<Vec<usize>>,
    /// `[low, high]` in the key's unit, low < high (not with a full-factorial design).
    #[serde(default)]
    pub range: Option<Vec<f64>>,
    /// The values a full-factorial design takes, in the key's unit.
    #[serde(default)]
    pub levels: Option<Vec<f64>>,
    /// How the range is sampled.
    #[serde(default)]
    pub scale: Scale,
}

/// A bound given once for every zone or per zone.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum Bound {
    /// The same bound for every varied zone.
    One(f64),
    /// One bound per varied zone, in the order of `zones`.
    Each(Vec<f64>),
}

/// `[widths]`: car B's zone widths as a compositional factor (their sum stays
/// the base layout's).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WidthsSpec {
    /// Zone indices (from 0) that vary; default all. The others keep their width.
    #[serde(default)]
    pub zones: Option<Vec<usize>>,
    /// Lower bounds of the widths \[m\].
    #[serde(default)]
    pub lower_m: Option<Bound>,
    /// Upper bounds of the widths \[m\].
    #[serde(default)]
    pub upper_m: Option<Bound>,
    /// Lower bounds as a fraction of the varied zones' total width [-].
    #[serde(default)]
    pub lower_fraction: Option<Bound>,
    /// Upper bounds as a fraction of the varied zones' total width [-].
    #[serde(default)]
    pub upper_fraction: Option<Bound>,
    /// Lower bounds as a multiple of each zone's base width [-].
    #[serde(default)]
    pub lower_ratio: Option<Bound>,
    /// Upper bounds as a multiple of each zone's base width [-].
    #[serde(default)]
    pub upper_ratio: Option<Bound>,
}

/// Worst case or mean over the crossed speeds.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum RankBy {
    /// The largest objective over the layout's runs.
    #[default]
    Worst,
    /// The mean objective over the layout's runs.
    Mean,
}

/// `[cross]`: each layout run at every level of one key.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CrossSpec {
    /// Scenario key path crossed with every layout (default `car_a.speed_kmh`).
    #[serde(default = "d_speed_key")]
    pub key: String,
    /// Its values, in the key's unit.
    pub levels: Vec<f64>,
    /// How a layout's runs over the levels make its objective.
    #[serde(default)]
    pub rank_by: RankBy,
}

fn d_speed_key() -> String {
    "car_a.speed_kmh".into()
}

/// `[objective]`: minimised.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ObjectiveSpec {
    /// A metric column of `runs.parquet`.
    #[serde(default = "d_objective")]
    pub output: String,
    /// Value counted for an ok run where the output is null (the door never
    /// reached the hip: 0 m/s).
    #[serde(default)]
    pub missing_value: f64,
}

impl Default for ObjectiveSpec {
    fn default() -> Self {
        Self {
            output: d_objective(),
            missing_value: 0.0,
        }
    }
}

fn d_objective() -> String {
    "hip_impact_velocity_mps".into()
}

/// `[constraints]`: limits every run of a layout must meet.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ConstraintsSpec {
    /// Largest peak intrusion at the occupant station \[m\].
    #[serde(default)]
    pub max_peak_station_intrusion_m: Option<f64>,
    /// Largest peak contact force \[N\].
    #[serde(default)]
    pub max_peak_contact_force_n: Option<f64>,
    /// Refuse layouts where a zone was crushed to its depth.
    #[serde(default)]
    pub forbid_depth_reached: bool,
}

/// `[cost]`: a figure computed from the layout's values.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CostSpec {
    /// `sum_j w_j s_j / sum_j w_j` over car B's zones (width-weighted mean
    /// stiffness scale, a stand-in for added mass).
    #[serde(default = "d_true")]
    pub width_weighted_stiffness: bool,
    /// Added terms `coef * prod(values of keys)`.
    #[serde(default, rename = "term")]
    pub terms: Vec<CostTerm>,
}

impl Default for CostSpec {
    fn default() -> Self {
        Self {
            width_weighted_stiffness: true,
            terms: Vec::new(),
        }
    }
}

fn d_true() -> bool {
    true
}

/// One `[[cost.term]]`: `coef` times the product of the layout's values of `keys`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CostTerm {
    /// The coefficient.
    pub coef: f64,
    /// Scenario key paths whose values multiply (each a design column).
    pub keys: Vec<String>,
}

/// `[sensitivity]`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SensitivitySpec {
    /// Metric columns of `runs.parquet` to explain by the factors.
    #[serde(default = "d_outputs")]
    pub outputs: Vec<String>,
    /// Bootstrap resamples behind each interval.
    #[serde(default = "d_resamples")]
    pub resamples: usize,
    /// Confidence level of the bootstrap intervals [-] (e.g. 0.95).
    #[serde(default = "d_confidence")]
    pub confidence: f64,
}

impl Default for SensitivitySpec {
    fn default() -> Self {
        Self {
            outputs: d_outputs(),
            resamples: d_resamples(),
            confidence: d_confidence(),
        }
    }
}

fn d_outputs() -> Vec<String> {
    vec![
        "hip_impact_velocity_mps".into(),
        "peak_station_intrusion_m".into(),
    ]
}
fn d_resamples() -> usize {
    300
}
fn d_confidence() -> f64 {
    0.95
}

/// How a design column gets its value.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub enum ColumnRole {
    /// From hypercube column `col` over `[lo, hi]`.
    Range {
        /// Hypercube column.
        col: usize,
        /// Low end of the range, in the key's unit.
        lo: f64,
        /// High end of the range, in the key's unit.
        hi: f64,
        /// Log-uniform rather than uniform.
        log: bool,
    },
    /// A full-factorial level (grid column `col`).
    Level {
        /// Grid column.
        col: usize,
    },
    /// Width `index` of the composition.
    Width {
        /// Index among the varied zones.
        index: usize,
    },
    /// The crossed key.
    Cross,
}

/// A column of `design.parquet`: a scenario key and where its value comes from.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct FactorColumn {
    /// Scenario key path the column sets.
    pub key: String,
    /// Where its value comes from.
    pub role: ColumnRole,
}

/// A validated study: the file, the base scenario tree, the factor columns
/// and the drawn design in factor units.
#[derive(Clone, Debug)]
pub struct Study {
    /// The study file.
    pub path: PathBuf,
    /// The study file's text.
    pub text: String,
    /// The study file as parsed.
    pub file: StudyFile,
    /// The base scenario after the study's `set`.
    pub tree: Table,
    /// Which file each key of `tree` came from.
    pub origins: Origins,
    /// Number of zones of car B.
    pub b_zones: usize,
    /// The columns of `design.parquet`, one per varied key.
    pub columns: Vec<FactorColumn>,
    /// Number of samples (runs) of the whole study, crossed levels included.
    pub n_samples: usize,
    /// The hypercube behind the design (unit cube): its points are computed
    /// when a sample needs them (a plain hypercube) or stored (an optimised
    /// or Saltelli design), so a study never holds its samples' values.
    pub unit: Option<Points>,
    /// The full-factorial grid's levels, one list per level factor.
    pub grid: Option<Vec<Vec<f64>>>,
    /// The width composition and its first hypercube column.
    pub composition: Option<(WidthComposition, usize)>,
    /// The crossed levels (empty unless crossed).
    pub cross_levels: Vec<f64>,
    /// The hypercube's quality, computed when first asked for
    /// ([`Study::quality`]): it costs `O(n^2)`, about 16 s at 100,000
    /// points, which loading a study (e.g. to merge shards) need not pay.
    quality: std::sync::OnceLock<Quality>,
    /// Saltelli base points and hypercube columns, when the design is one.
    pub saltelli: Option<(usize, usize)>,
    /// Names of the hypercube columns (for Sobol indices).
    pub unit_names: Vec<String>,
    /// Hash of the study file's text and the resolved base scenario.
    pub hash: String,
    /// Base values of car B's zone widths \[m\].
    pub base_widths: Vec<f64>,
    /// Base values of car B's zone stiffness scales [-].
    pub base_scales: Vec<f64>,
    /// The base scenario's zone characteristics (both cars), checked once:
    /// a sample that keeps a characteristic and varies its stiffness scale
    /// is built without repeating the passivity check.
    checked: Vec<CheckedCharacteristic>,
    /// The base scenario's values behind each sample's [`Study::limits`].
    pub(crate) limit_base: LimitBase,
}

fn invalid(
    file: &Path,
    key: impl Into<String>,
    value: impl ToString,
    expected: impl Into<String>,
) -> RunError {
    RunError::Invalid {
        file: file.to_path_buf(),
        key: key.into(),
        value: value.to_string(),
        expected: expected.into(),
    }
}

fn list(v: &[f64]) -> String {
    format!(
        "[{}]",
        v.iter()
            .map(|x| x.to_string())
            .collect::<Vec<_>>()
            .join(", ")
    )
}

fn number(v: &Value) -> Option<f64> {
    v.as_float().or_else(|| v.as_integer().map(|i| i as f64))
}

/// A `KEY=VALUE` set argument that reads back as exactly `v`.
pub fn set_arg(key: &str, v: f64) -> String {
    format!("{key}={v:?}")
}

/// Sha-256 of the parts, hex.
fn hash_of(parts: &[&[u8]]) -> String {
    use sha2::{Digest, Sha256};
    let mut h = Sha256::new();
    for p in parts {
        h.update((p.len() as u64).to_le_bytes());
        h.update(p);
    }
    h.finalize().iter().map(|b| format!("{b:02x}")).collect()
}

impl Study {
    /// The space-filling quality of a hypercube design (plain or
    /// optimised; `None` for a grid or a Saltelli design), computed on the
    /// first call.
    pub fn quality(&self) -> Option<Quality> {
        let unit = self.hypercube()?;
        Some(*self.quality.get_or_init(|| quality_of(unit)))
    }

    /// Whether [`Study::quality`] has a quality still to compute.
    pub fn quality_pending(&self) -> bool {
        self.hypercube().is_some() && self.quality.get().is_none()
    }

    /// The design's points when they are a hypercube (plain or optimised).
    fn hypercube(&self) -> Option<&Points> {
        self.unit.as_ref().filter(|_| self.saltelli.is_none())
    }

    /// Read and validate a study file.
    pub fn load(path: &Path) -> Result<Study, RunError> {
        let text = std::fs::read_to_string(path).map_err(|source| RunError::Io {
            path: path.to_path_buf(),
            source,
        })?;
        Study::from_text(path, &text)
    }

    /// Validate the text of a study file read from `path` (relative paths
    /// inside resolve against its folder), section by section in this
    /// order, so a file with several faults is told of the first: the
    /// fields, the base scenario and `set`, `[[factor]]`, `[widths]`,
    /// `[cross]`, `chunk_size`, `[report]`, `[objective]` and
    /// `[sensitivity]`, `[constraints]`, `[cost]`, then the design drawn.
    pub fn from_text(path: &Path, text: &str) -> Result<Study, RunError> {
        let file = parse::parse(path, text)?;
        let base = Base::check(path, &file)?;
        let mut cols = Columns::default();
        factors::check_factors(path, &file, &base, &mut cols)?;
        let composition = widths::check_widths(path, &file, &base, &mut cols)?;
        factors::check_cross(path, &file, &base, &mut cols)?;
        factors::check_any(path, &cols)?;
        outputs::check_chunk_size(path, file.chunk_size)?;
        outputs::check_report(path, &file.report, &cols.columns)?;
        outputs::check_outputs(path, &file, base.b_zones)?;
        constraints::check_constraints(path, &file.constraints)?;
        outputs::check_cost(path, &file.cost, &cols.columns, &base.tree)?;
        let drawn = draw::check_design(path, &file, cols.hyper, cols.grid)?;
        let cross_levels: Vec<f64> = file
            .cross
            .as_ref()
            .map(|c| c.levels.clone())
            .unwrap_or_default();
        let n_samples = drawn
            .layouts()
            .checked_mul(cross_levels.len().max(1))
            .ok_or(crate::StudyError::TooManyRows {
                what: "crossed design",
            })?;
        let tree_text = toml::to_string(&base.tree).unwrap_or_default();
        let hash = hash_of(&[text.as_bytes(), tree_text.as_bytes()]);
        Ok(Study {
            path: path.to_path_buf(),
            text: text.to_string(),
            file,
            tree: base.tree,
            origins: base.origins,
            b_zones: base.b_zones,
            columns: cols.columns,
            n_samples,
            unit: drawn.unit,
            grid: drawn.grid.map(|g| g.0),
            composition,
            cross_levels,
            quality: std::sync::OnceLock::new(),
            saltelli: drawn.saltelli,
            unit_names: cols.unit_names,
            hash,
            base_widths: base.base_widths,
            base_scales: base.base_scales,
            checked: base.checked,
            limit_base: base.limit_base,
        })
    }

    /// The values of sample `i`, one per [`Study::columns`] ([`Study::row_into`]).
    pub fn row(&self, i: usize) -> Vec<f64> {
        let mut v = Vec::new();
        self.row_into(i, &mut v);
        v
    }

    /// The values of sample `i` into `out` (cleared first), one per
    /// [`Study::columns`], computed from the design: the hypercube's point
    /// mapped onto the ranges and the width composition, the grid's levels,
    /// the crossed level. Panics if `i >= n_samples`.
    pub fn row_into(&self, i: usize, out: &mut Vec<f64>) {
        assert!(
            i < self.n_samples,
            "sample {i} out of 0..{}",
            self.n_samples
        );
        let per = self.cross_levels.len().max(1);
        let (l, s) = (i / per, i % per);
        let mut u = vec![0.0; self.unit.as_ref().map_or(0, |p| p.d())];
        if let Some(p) = &self.unit {
            p.point_into(l, &mut u);
        }
        let mut w = Vec::new();
        if let Some((comp, first)) = &self.composition {
            w.resize(comp.len(), 0.0);
            comp.widths_into(&u[*first..*first + comp.columns()], &mut w);
        }
        out.clear();
        out.extend(self.columns.iter().map(|f| match f.role {
            ColumnRole::Range { col, lo, hi, log } => {
                if log {
                    lo * (hi / lo).powf(u[col])
                } else {
                    lo + u[col] * (hi - lo)
                }
            }
            ColumnRole::Level { col } => {
                let g = self.grid.as_ref().expect("levels need a grid");
                // Mixed radix, the last level factor fastest.
                let inner: usize = g[col + 1..].iter().map(Vec::len).product();
                g[col][(l / inner) % g[col].len()]
            }
            ColumnRole::Width { index } => w[index],
            ColumnRole::Cross => self.cross_levels[s],
        }));
    }

    /// The scenario tree of sample `i` (the base plus its factor values).
    pub fn sample_tree(&self, i: usize) -> Result<(Table, Origins), ScenarioError> {
        let mut t = self.tree.clone();
        let mut o = self.origins.clone();
        for (f, &v) in self.columns.iter().zip(&self.row(i)) {
            apply_set(&mut t, &mut o, &set_arg(&f.key, v))?;
        }
        Ok((t, o))
    }

    /// The model of sample `i`; the error is recorded in the run's row.
    pub fn sample_model(&self, i: usize) -> Result<broadside_core::Model, SampleError> {
        let (t, o) = self.sample_tree(i).map_err(SampleError::Invalid)?;
        let spec = spec_from_tree(&t, &o).map_err(SampleError::Invalid)?;
        model_from_spec_checked(&spec, &o, &self.checked).map_err(SampleError::Invalid)
    }

    /// The value of `key` for sample values `row`: the factor's, else the base scenario's.
    pub fn value_of(&self, key: &str, row: &[f64]) -> Option<f64> {
        if let Some(c) = self.columns.iter().position(|c| c.key == key) {
            return Some(row[c]);
        }
        lookup(&self.tree, key).and_then(number)
    }

    /// The cost of a layout with sample values `row`.
    pub fn cost(&self, row: &[f64]) -> f64 {
        let mut cost = 0.0;
        if self.file.cost.width_weighted_stiffness {
            let (mut num, mut den) = (0.0, 0.0);
            for j in 0..self.b_zones {
                let w = self
                    .value_of(&format!("car_b.zones.zone.{j}.width_m"), row)
                    .unwrap_or(self.base_widths[j]);
                let s = self
                    .value_of(&format!("car_b.zones.zone.{j}.stiffness_scale"), row)
                    .unwrap_or(self.base_scales[j]);
                num += w * s;
                den += w;
            }
            cost += num / den;
        }
        for t in &self.file.cost.terms {
            cost += t.coef
                * t.keys
                    .iter()
                    .map(|k| self.value_of(k, row).unwrap_or(f64::NAN))
                    .product::<f64>();
        }
        cost
    }

    /// Finished runs per chunk file.
    pub fn chunk_size(&self) -> usize {
        self.file.chunk_size.unwrap_or(200)
    }

    /// Number of speeds each layout is run at (1 unless crossed).
    pub fn per_layout(&self) -> usize {
        self.file.cross.as_ref().map_or(1, |c| c.levels.len())
    }

    /// Layout of sample `i` (= `i` unless crossed: the crossed levels of a
    /// layout are consecutive samples).
    pub fn layout_id(&self, i: usize) -> u64 {
        (i / self.per_layout().max(1)) as u64
    }
}

/// The hypercube points of a study's design.
#[derive(Clone, Debug, PartialEq)]
pub enum Points {
    /// A plain Latin hypercube, each point computed when it is needed.
    Computed(LatinHypercube),
    /// Stored points (an optimised hypercube, whose size the optimiser
    /// bounds, or a Saltelli design).
    Stored(Design),
}

impl Points {
    /// Coordinate `j` of point `i`.
    pub fn get(&self, i: usize, j: usize) -> f64 {
        match self {
            Points::Computed(h) => h.get(i, j),
            Points::Stored(d) => d.get(i, j),
        }
    }
}

impl PointSource for Points {
    fn n(&self) -> usize {
        match self {
            Points::Computed(h) => h.n(),
            Points::Stored(d) => d.n,
        }
    }
    fn d(&self) -> usize {
        match self {
            Points::Computed(h) => h.d(),
            Points::Stored(d) => d.d,
        }
    }
    fn point_into(&self, i: usize, out: &mut [f64]) {
        match self {
            Points::Computed(h) => h.point_into(i, out),
            Points::Stored(d) => d.point_into(i, out),
        }
    }
}

fn list_s(v: &[String]) -> String {
    format!("[{}]", v.join(", "))
}
