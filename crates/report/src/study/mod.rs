//! The charts of a study or a speed sweep (issue 3, charts 7-11; the paper's
//! Figs. 16 and 18), and validation against measurements when present:
//! which tables a study folder holds and which chart each feeds. Each chart
//! is its own file.

mod hazard;
mod ranking;
mod scatter;
mod sensitivity;
mod speed;

pub use hazard::{HazardAxes, HazardRule, hazard_axes};

use crate::run::{ZoneInfo, hip_s, zones_of};
use crate::tables::{self, f64s, names, strs};
use crate::{Report, ReportError};
use broadside_core::Spec;
use broadside_frames::DataFrame;
use broadside_frames::{RunFolder, StudyFolder};
use plotters::prelude::RGBColor;
use std::path::Path;

const OBJ: &str = "hip_impact_velocity_mps";
const SPEED: &str = "car_a.speed_kmh";
const GOOD: RGBColor = RGBColor(0x33, 0x55, 0x99);

/// A readable axis label with the unit of a factor key path,
/// e.g. `car_b.zones.zone.2.stiffness_scale` -> `B3 stiffness scale [-]`.
pub fn factor_label(key: &str) -> String {
    let parts: Vec<&str> = key.split('.').collect();
    let last = parts.last().copied().unwrap_or(key);
    let (stem, unit) = [
        ("_kmh", "km/h"),
        ("_mps", "m/s"),
        ("_deg", "°"),
        ("_kg", "kg"),
        ("_m", "m"),
        ("_npm", "N/m"),
        ("_nspm", "N s/m"),
    ]
    .iter()
    .find_map(|(s, u)| last.strip_suffix(s).map(|st| (st, *u)))
    .unwrap_or((last, "-"));
    let stem = stem.replace('_', " ");
    let head = if parts.len() >= 5 && parts[0] == "car_b" && parts[2] == "zone" {
        match parts[3].parse::<usize>() {
            Ok(k) => format!("B{}", k + 1),
            Err(_) => parts[3].to_string(),
        }
    } else if parts.len() >= 2 {
        parts[..parts.len() - 1]
            .join(" ")
            .replace("car_a", "car A")
            .replace("car_b", "car B")
            .replace('_', " ")
    } else {
        String::new()
    };
    format!("{} {stem} [{unit}]", head).trim().to_string()
}

fn factor_columns(df: &DataFrame) -> Vec<String> {
    names(df)
        .into_iter()
        .filter(|n| n.contains('.') && f64s(df, n).is_some())
        .collect()
}

/// The rows of runs.parquet that ran ("ok", or no status column).
fn ok_rows(df: &DataFrame) -> Vec<bool> {
    match strs(df, "status") {
        Some(s) => s.iter().map(|v| v == "ok").collect(),
        None => vec![true; df.height()],
    }
}

/// What the charts of a study share: its name for the titles, its base
/// scenario (the zones' geometry, the hip) and the `[report]` choices.
struct Study {
    /// ` (NAME)`, or empty without study.json.
    name: String,
    /// The base scenario, if stored resolved beside the tables.
    spec: Option<Spec>,
    /// Car B's zones of `spec`.
    zones: Option<Vec<ZoneInfo>>,
    /// The study file's `[report] hazard_axes`.
    named_axes: Option<Vec<String>>,
}

impl Study {
    /// study.json's name and `[report]`, and the base scenario; a missing
    /// study.json is a problem of `r`'s.
    fn read(r: &mut Report) -> Study {
        let study_path = r.dir.join(StudyFolder::STUDY_JSON);
        let study = match tables::json(&study_path) {
            Ok(v) => Some(v),
            Err(e) => {
                r.problem(&study_path, e, &["captions (study name)"]);
                None
            }
        };
        let name = study
            .as_ref()
            .and_then(|s| s.get("name"))
            .and_then(|v| v.as_str())
            .map(|s| format!(" ({s})"))
            .unwrap_or_default();
        let spec = load_spec(&r.dir, study.as_ref());
        Study {
            name,
            zones: spec.as_ref().map(zones_of),
            named_axes: named_axes(study.as_ref()),
            spec,
        }
    }
}

pub(crate) fn draw(r: &mut Report) -> Result<(), ReportError> {
    let study = Study::read(r);
    let sens_path = r.dir.join(StudyFolder::SENSITIVITY);
    let sens = tables::parquet(&sens_path);
    draw_runs(r, &study, sens.as_ref().ok())?;
    let rank_path = r.dir.join(StudyFolder::RANKING);
    match tables::parquet(&rank_path) {
        Ok(df) => match ranking::figure(&df, &rank_path, &study) {
            Ok(f) => r.write(&f)?,
            Err(e) => r.problem(&rank_path, e, &["ranking"]),
        },
        Err(e) => r.problem(&rank_path, e, &["ranking"]),
    }
    match sens {
        Ok(df) => match sensitivity::figure(&df, &sens_path, &study.name) {
            Ok(f) => r.write(&f)?,
            Err(e) => r.problem(&sens_path, e, &["sensitivity"]),
        },
        Err(e) => r.problem(&sens_path, e, &["sensitivity"]),
    }
    crate::validation::draw_validation(r)?;
    Ok(())
}

/// The charts of runs.parquet: speed (when the speed is a factor), the
/// hazard map (axes from the sensitivity table `sens`) and the scatter.
fn draw_runs(r: &mut Report, study: &Study, sens: Option<&DataFrame>) -> Result<(), ReportError> {
    let runs_path = r.dir.join(StudyFolder::RUNS);
    let runs = match tables::parquet(&runs_path) {
        Ok(runs) => runs,
        Err(e) => {
            r.problem(&runs_path, e, &["speed", "hazard map", "scatter"]);
            return Ok(());
        }
    };
    if f64s(&runs, OBJ).is_none() {
        r.problem(
            &runs_path,
            format!("has no numeric column `{OBJ}`"),
            &["hazard map", "scatter", "speed"],
        );
        return Ok(());
    }
    let ok = ok_rows(&runs);
    let failed = ok.iter().filter(|k| !**k).count();
    let factors = factor_columns(&runs);
    if factors.iter().any(|f| f == SPEED) {
        let hip_u = study.spec.as_ref().map(hip_s);
        r.write(&speed::figure(
            &runs,
            &ok,
            study.zones.as_deref(),
            hip_u,
            &study.name,
        ))?;
    } else {
        r.notes.push(format!(
            "speed: not drawn, runs.parquet has no factor `{SPEED}`"
        ));
    }
    let hip_zone = study.spec.as_ref().and_then(crate::run::hip_zone);
    let axes = hazard_axes(&factors, sens, study.named_axes.as_deref(), OBJ, hip_zone);
    match axes.and_then(|a| hazard::figure(&runs, &ok, &a, &study.name)) {
        Some(f) => r.write(&f)?,
        None => r
            .notes
            .push("hazard map: not drawn, fewer than two numeric factors in runs.parquet".into()),
    }
    r.write(&scatter::figure(&runs, &ok, failed, &study.name))
}

/// `DIR/scenario.json`, or a resolved scenario inside study.json (`base_scenario` / `scenario`).
fn load_spec(dir: &Path, study: Option<&serde_json::Value>) -> Option<Spec> {
    if let Ok(v) = tables::json(&dir.join(RunFolder::SCENARIO))
        && let Ok(s) = serde_json::from_value::<Spec>(v)
    {
        return Some(s);
    }
    let s = study?;
    for key in ["base_scenario", "scenario", "base"] {
        if let Some(v) = s.get(key)
            && let Ok(spec) = serde_json::from_value::<Spec>(v.clone())
        {
            return Some(spec);
        }
    }
    None
}

/// `[report] hazard_axes` of the study file stored in study.json.
fn named_axes(study: Option<&serde_json::Value>) -> Option<Vec<String>> {
    let v = study?.get("study")?.get("report")?.get("hazard_axes")?;
    v.as_array()?
        .iter()
        .map(|k| k.as_str().map(str::to_string))
        .collect()
}
