//! Chart 6 of a run: car B's zone characteristics as used, loading and
//! unloading branches (the paper's Figs. 9, 10).

use super::b_zones;
use crate::ChartError;
use crate::chart::{Figure, Panel, Series, zone_colour};
use crate::tables::f64s;
use broadside_core::Spec;
use broadside_core::spec::ZoneSpec;
use broadside_frames::DataFrame;
use broadside_zones::{Hysteresis, ZoneModel};
use plotters::prelude::{RGBColor, SeriesLabelPosition};
use std::path::Path;

/// The area each zone's curves span: 1.4 times its peak in the run, else
/// the largest peak of any zone, else its own depth times width.
fn area_span(z: &ZoneSpec, peak: f64, any_peak: f64) -> f64 {
    if peak > 0.0 {
        peak * 1.4
    } else if any_peak > 0.0 {
        any_peak * 1.4
    } else {
        (z.depth_m * z.width_m).max(0.05)
    }
}

/// One zone's panel: its loading branch over areas `ps` [kN] (returned
/// with the panel) and unloading parabolas from half of and the run's
/// `peak` (from the span's when the run did not reach it).
fn zone_panel(
    z: &ZoneSpec,
    model: &ZoneModel,
    c: RGBColor,
    peak: f64,
    pmax: f64,
) -> (Panel, Vec<f64>, Vec<f64>) {
    let k = z.stiffness_scale * 1e-3;
    let n = 120;
    let ps: Vec<f64> = (0..=n).map(|i| pmax * i as f64 / n as f64).collect();
    let load: Vec<f64> = ps.iter().map(|p| model.loading(*p) * k).collect();
    let mut p = Panel::new(z.name.clone(), "area p [m²]", "force R_N [kN]");
    p.series
        .push(Series::line("loading", c, ps.clone(), load.clone()));
    let mut pks = vec![pmax * 0.5, pmax / 1.4];
    if peak > 0.0 {
        pks = vec![peak * 0.5, peak];
    }
    for (i, pk) in pks.iter().enumerate() {
        let mem = model.memory_at(*pk);
        let lo = mem.p_r.max(0.0);
        let us: Vec<f64> = (0..=60).map(|i| lo + (pk - lo) * i as f64 / 60.0).collect();
        let f: Vec<f64> = us.iter().map(|p| model.force(*p, &mem) * k).collect();
        let name = if peak > 0.0 && i == 1 {
            format!("unloading from peak of run, p_k = {pk:.3} m²")
        } else {
            format!("unloading from p_k = {pk:.3} m²")
        };
        p.series
            .push(Series::line(name, c, us, f).dashed().width(1));
    }
    p.y_zero = true;
    p.legend = Some(SeriesLabelPosition::UpperLeft);
    (p, ps, load)
}

/// Chart 6: the zone characteristics used, loading and unloading (Figs. 9, 10).
/// `file` is the scenario's (named in the error).
pub(super) fn characteristics(
    spec: &Spec,
    history: Option<&DataFrame>,
    file: &Path,
) -> Result<Figure, ChartError> {
    let mut panels = vec![];
    let mut all = Panel::new(
        "All zones: force over depth c = p / w",
        "depth c [m]",
        "force R_N [kN]",
    );
    let peaks: Vec<f64> = (0..b_zones(spec).len())
        .map(|j| {
            history
                .and_then(|df| f64s(df, &format!("b_zone{}_area_m2", j + 1)))
                .map(|v| v.into_iter().filter(|x| x.is_finite()).fold(0.0, f64::max))
                .unwrap_or(0.0)
        })
        .collect();
    let any_peak = peaks.iter().copied().fold(0.0, f64::max);
    for (j, z) in b_zones(spec).iter().enumerate() {
        let zone = z
            .characteristic
            .build(&z.name)
            .map_err(|source| ChartError::Zone {
                file: file.to_path_buf(),
                zone: z.name.clone(),
                source: Box::new(source),
            })?;
        let c = zone_colour(j);
        let pmax = area_span(z, peaks[j], any_peak);
        let (p, ps, load) = zone_panel(z, &zone.model, c, peaks[j], pmax);
        panels.push(p);
        if z.width_m > 0.0 {
            all.series.push(Series::line(
                z.name.clone(),
                c,
                ps.iter().map(|p| p / z.width_m).collect(),
                load,
            ));
        }
    }
    all.legend = Some(SeriesLabelPosition::UpperLeft);
    all.y_zero = true;
    panels.push(all);
    Ok(Figure {
        stem: "characteristics".into(),
        title: "Zone characteristics of car B (loading and unloading branches)".into(),
        caption: "Force over interpenetration area for each B zone (stiffness scale applied), with unloading parabolas; last panel over depth c (paper Figs. 9, 10).".into(),
        panels,
        cols: 4,
        panel_w: 480,
        panel_h: 380,
    })
}
