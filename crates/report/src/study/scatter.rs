//! Chart 11: each factor of `runs.parquet` against the hip impact velocity
//! (a scatter-matrix row), with Pearson's r.

use super::{GOOD, OBJ, factor_columns, factor_label};
use crate::chart::{Figure, GREY, Panel, Series};
use crate::tables::{f64s, pearson, pick};
use broadside_frames::DataFrame;
use plotters::prelude::SeriesLabelPosition;

/// Chart 11: each factor against the hip impact velocity (a scatter-matrix row).
pub(super) fn figure(df: &DataFrame, ok: &[bool], failed: usize, name: &str) -> Figure {
    let v = pick(&f64s(df, OBJ).unwrap_or_default(), ok);
    let hit: Vec<bool> = v.iter().map(|x| x.is_finite()).collect();
    let miss: Vec<bool> = hit.iter().map(|h| !h).collect();
    let n_miss = miss.iter().filter(|m| **m).count();
    let mut panels = vec![];
    for f in factor_columns(df) {
        let x = pick(&f64s(df, &f).unwrap_or_default(), ok);
        let r = pearson(&x, &v);
        let mut p = Panel::new(
            format!("{} (r = {r:.2})", factor_label(&f)),
            factor_label(&f),
            "hip impact velocity [m/s]",
        );
        p.series
            .push(Series::points("run", GOOD, pick(&x, &hit), pick(&v, &hit)).marker(2));
        if n_miss > 0 {
            p.series.push(
                Series::points(
                    "no hip impact (drawn at 0)",
                    GREY,
                    pick(&x, &miss),
                    vec![0.0; n_miss],
                )
                .marker(3)
                .hollow(),
            );
        }
        p.y_zero = true;
        p.legend = if panels.is_empty() {
            Some(SeriesLabelPosition::LowerRight)
        } else {
            None
        };
        panels.push(p);
    }
    Figure {
        stem: "scatter".into(),
        title: format!("Each factor against the hip impact velocity{name}"),
        caption: format!(
            "Hip impact velocity of every run against each factor, with Pearson's r ({} runs; {failed} failed runs left out; {n_miss} without hip impact drawn at 0).",
            hit.len()
        ),
        cols: panels.len().clamp(1, 4),
        panels,
        panel_w: 400,
        panel_h: 360,
    }
}
