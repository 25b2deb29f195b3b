//! The charts of one run (issue 3, charts 1-6; the paper's Figs. 9-17):
//! which tables a run folder holds and which chart each feeds. The charts
//! of the histories, the contour and the characteristics each have their
//! own file.

mod characteristics;
mod contour;
mod histories;
mod zones;

pub(crate) use contour::contour_panel;
pub(crate) use zones::{ZoneInfo, b_zones, hip_s, hip_zone, zones_of};

use crate::tables::{self, f64s};
use crate::{ChartError, Report, ReportError};
use broadside_core::Spec;
use broadside_frames::DataFrame;
use broadside_frames::RunFolder;
use characteristics::characteristics;
use contour::contour;
use histories::{deformation, forces, kinematics, occupant};
use std::path::Path;
use zones::{history_zones, zone_names};

/// `history.parquet` with its time column, else a problem of `r`'s.
fn read_history(r: &mut Report, path: &Path) -> Option<DataFrame> {
    const NEEDS: [&str; 6] = [
        "deformation",
        "forces",
        "occupant",
        "kinematics",
        "replay",
        "filmstrip",
    ];
    match tables::parquet(path) {
        Ok(df) if f64s(&df, "t_s").is_some() => Some(df),
        Ok(_) => {
            r.problem(path, "has no numeric column `t_s`", &NEEDS);
            None
        }
        Err(e) => {
            let mut needs = NEEDS.to_vec();
            needs.insert(4, "characteristics (peaks reached)");
            r.problem(path, e, &needs);
            None
        }
    }
}

/// `metrics.json`, else a problem of `r`'s.
fn read_metrics(r: &mut Report, path: &Path) -> Option<serde_json::Value> {
    match tables::json(path) {
        Ok(v) => Some(v),
        Err(e) => {
            r.problem(
                path,
                e,
                &[
                    "occupant (hip impact mark)",
                    "contour",
                    "crush profile",
                    "replay and filmstrip (events)",
                ],
            );
            None
        }
    }
}

/// `scenario.json` as a resolved scenario, else a problem of `r`'s.
fn read_spec(r: &mut Report, path: &Path) -> Option<Spec> {
    let spec = tables::json(path).and_then(|v| {
        serde_json::from_value::<Spec>(v).map_err(|source| ChartError::NotScenario {
            file: path.to_path_buf(),
            source,
        })
    });
    match spec {
        Ok(s) => Some(s),
        Err(e) => {
            r.problem(
                path,
                e,
                &[
                    "characteristics",
                    "zone names",
                    "contour (zone positions)",
                    "replay",
                    "filmstrip",
                ],
            );
            None
        }
    }
}

/// Draws every chart of a run folder the tables allow into `r`.
pub(crate) fn draw(r: &mut Report, opts: &crate::Options) -> Result<(), ReportError> {
    let dir = r.dir.clone();
    let met_path = dir.join(RunFolder::METRICS);
    let sc_path = dir.join(RunFolder::SCENARIO);
    let history = read_history(r, &dir.join(RunFolder::HISTORY));
    let metrics = read_metrics(r, &met_path);
    let spec = read_spec(r, &sc_path);
    let hip = spec.as_ref().and_then(hip_zone);
    if let Some(df) = &history {
        let n = history_zones(df);
        let names = zone_names(spec.as_ref(), n);
        r.write(&deformation(df, &names, hip))?;
        r.write(&forces(df, &names, hip))?;
        r.write(&occupant(df, metrics.as_ref(), hip))?;
        r.write(&kinematics(df))?;
    }
    if let Some(m) = &metrics
        && let Some(fig) = contour(m, spec.as_ref())
    {
        r.write(&fig)?;
    }
    if let Some(m) = &metrics {
        crush_profile(r, m, spec.as_ref(), &met_path)?;
    }
    if let Some(s) = &spec {
        match characteristics(s, history.as_ref(), &sc_path) {
            Ok(fig) => r.write(&fig)?,
            Err(e) => r.problem(&sc_path, e, &["characteristics"]),
        }
    }
    if let (Some(s), Some(df)) = (&spec, &history) {
        crate::topview::draw(r, s, df, metrics.as_ref(), &opts.filmstrip)?;
    }
    Ok(())
}

/// Chart 7, B's crush profile, for a run of the profile model; a note
/// says why it is absent for one of the zone pairs.
fn crush_profile(
    r: &mut Report,
    m: &serde_json::Value,
    spec: Option<&Spec>,
    met_path: &Path,
) -> Result<(), ReportError> {
    match crate::crush_profile::BProfile::of(m, met_path) {
        Ok(Some(p)) => r.write(&crate::crush_profile::figure(&p, spec)),
        Ok(None) => {
            r.notes.push(
                "Crush profile of car B's side: not drawn, the run has no crush profile (metrics.json's b_profile_s_m is empty: the zone-pair contact model); the contour chart shows B's intrusion at the zone middles.".into(),
            );
            Ok(())
        }
        Err(e) => {
            r.problem(met_path, e, &["crush profile"]);
            Ok(())
        }
    }
}
