//! The validation chart of a run folder: each channel simulated against
//! measured, with its r (`validation.parquet`, `validation.json`, written
//! by `broadside validate`).

use crate::chart::{Figure, Panel, Series};
use crate::tables::{self, f64s, pearson, pick, strs};
use crate::{Report, ReportError};
use broadside_frames::RunFolder;
use plotters::prelude::RGBColor;

const MEASURED: RGBColor = RGBColor(0x22, 0x22, 0x22);
const SIMULATED: RGBColor = RGBColor(0xd6, 0x27, 0x28);

/// The unit of a channel from its name's suffix.
fn unit(channel: &str) -> &'static str {
    match channel.rsplit('_').next() {
        Some("mps") => "m/s",
        Some("m") => "m",
        Some("n") => "N",
        Some("mps2") => "m/s²",
        Some("rad") => "rad",
        Some("radps") => "rad/s",
        _ => "-",
    }
}

/// Channel `c`'s panel: measured `m` and simulated `s` at times `ts` [s],
/// titled with its r (from validation.json `rs`, else computed) or, for a
/// like-for-like validation, with its ratings.
fn channel_panel(
    c: &str,
    ts: &[f64],
    s: Vec<f64>,
    m: Vec<f64>,
    rs: Option<&serde_json::Value>,
) -> Panel {
    let rv = rs
        .and_then(|v| v.get(c))
        .and_then(|v| v.as_f64())
        .unwrap_or_else(|| pearson(&s, &m));
    // A like-for-like validation titles each channel with its ratings.
    let title = rs
        .and_then(|v| v.get("channels")?.get(c)?.get("title")?.as_str())
        .map_or_else(|| format!("{c} (r = {rv:.3})"), str::to_string);
    let mut p = Panel::new(title, "time t [ms]", format!("{c} [{}]", unit(c)));
    let tms: Vec<f64> = ts.iter().map(|t| t * 1e3).collect();
    p.series
        .push(Series::line("measured", MEASURED, tms.clone(), m));
    p.series
        .push(Series::line("simulated", SIMULATED, tms, s).dashed());
    p
}

/// Simulated against measured per channel, with r (validation.parquet, validation.json).
pub(crate) fn draw_validation(r: &mut Report) -> Result<(), ReportError> {
    let path = r.dir.join(RunFolder::VALIDATION);
    if !path.exists() {
        return Ok(());
    }
    let df = match tables::parquet(&path) {
        Ok(df) => df,
        Err(e) => {
            r.problem(&path, e, &["validation"]);
            return Ok(());
        }
    };
    let jpath = r.dir.join(RunFolder::VALIDATION_JSON);
    let rs = tables::json(&jpath).ok();
    let (Some(ch), Some(t), Some(sim), Some(mea)) = (
        strs(&df, "channel"),
        f64s(&df, "t_s"),
        f64s(&df, "simulated"),
        f64s(&df, "measured"),
    ) else {
        r.problem(
            &path,
            "needs columns channel, t_s, simulated, measured",
            &["validation"],
        );
        return Ok(());
    };
    let mut chans: Vec<String> = vec![];
    for c in &ch {
        if !chans.contains(c) {
            chans.push(c.clone());
        }
    }
    let panels: Vec<Panel> = chans
        .iter()
        .map(|c| {
            let rows: Vec<bool> = ch.iter().map(|x| x == c).collect();
            let (ts, s, m) = (pick(&t, &rows), pick(&sim, &rows), pick(&mea, &rows));
            channel_panel(c, &ts, s, m, rs.as_ref())
        })
        .collect();
    if panels.is_empty() {
        r.problem(&path, "has no rows", &["validation"]);
        return Ok(());
    }
    r.write(&Figure {
        stem: "validation".into(),
        title: "Simulated against measured".into(),
        caption:
            "Each measured channel with the simulation over it and the correlation coefficient r."
                .into(),
        cols: panels.len().min(3),
        panels,
        panel_w: 520,
        panel_h: 380,
    })
}
