//! Chart 9: the best layouts of `ranking.parquet`, each as its zone strip
//! (widths to scale, colour by stiffness scale) beside its hip impact
//! velocity.

use super::{GOOD, Study};
use crate::ChartError;
use crate::chart::{Figure, GREY, Panel, Shape};
use crate::strip::{self, Cell, Labels};
use crate::tables::{bools, f64s};
use broadside_frames::DataFrame;
use plotters::prelude::RGBColor;
use plotters::style::text_anchor::{HPos, VPos};
use std::path::Path;

/// The chart shows at most this many layouts.
const BEST: usize = 10;

/// The best layouts of the ranking, with what the chart draws of each.
struct Best {
    /// Rows of the table, best first.
    order: Vec<usize>,
    /// Per row: the objective [m/s], the rank, the layout id (NaN if
    /// absent), whether the constraints are met.
    obj: Vec<f64>,
    rank: Vec<f64>,
    layout: Vec<f64>,
    met: Vec<bool>,
    /// Per zone, per row: the width [m] and the stiffness scale (the base
    /// layout's where the table has no column).
    widths: Vec<Vec<f64>>,
    scales: Vec<Vec<f64>>,
    /// Where B1 starts along the side [m].
    start: f64,
    /// The stiffness scales' colour range.
    smin: f64,
    smax: f64,
}

impl Best {
    /// The best rows of `df` (`file`'s, named in the error), zones the
    /// study's base scenario's where the table has no column.
    fn of(df: &DataFrame, file: &Path, study: &Study) -> Result<Best, ChartError> {
        let obj = f64s(df, "objective_mps")
            .ok_or_else(|| ChartError::no_numeric(file, "objective_mps"))?;
        let n_rows = obj.len();
        let rank = f64s(df, "rank").unwrap_or_else(|| (1..=n_rows).map(|r| r as f64).collect());
        let layout = f64s(df, "layout_id").unwrap_or_else(|| vec![f64::NAN; n_rows]);
        let met = bools(df, "constraints_met").unwrap_or_else(|| vec![true; n_rows]);
        let mut order: Vec<usize> = (0..n_rows).collect();
        order.sort_by(|a, b| rank[*a].total_cmp(&rank[*b]));
        order.truncate(BEST);
        let (widths, scales) = zone_columns(df, study, n_rows);
        let (smin, smax) = scale_range(&order, &scales);
        let start = study
            .zones
            .as_deref()
            .and_then(|z| z.first())
            .map(|z| z.start_m)
            .unwrap_or(0.0);
        Ok(Best {
            order,
            obj,
            rank,
            layout,
            met,
            widths,
            scales,
            start,
            smin,
            smax,
        })
    }

    /// The rows' names, bottom to top (the best at the top).
    fn labels(&self) -> Vec<String> {
        let n = self.order.len();
        (0..n)
            .map(|row| {
                let i = self.order[n - 1 - row];
                if self.layout[i].is_finite() {
                    format!("#{} layout {}", self.rank[i], self.layout[i])
                } else {
                    format!("#{}", self.rank[i])
                }
            })
            .collect()
    }

    /// Row `i`'s zones as strip cells (zones without a positive width left out).
    fn cells(&self, i: usize) -> Vec<Cell> {
        (0..self.widths.len())
            .filter(|&k| {
                let w = self.widths[k][i];
                w.is_finite() && w > 0.0
            })
            .map(|k| Cell {
                width_m: self.widths[k][i],
                t: (self.scales[k][i] - self.smin) / (self.smax - self.smin),
                label: format!("B{}", k + 1),
            })
            .collect()
    }

    /// Row `i`'s objective as a bar at `y` (grey when the constraints are
    /// not met), labelled with its value; `vmax` the largest objective.
    fn bar(&self, bars: &mut Panel, y: f64, i: usize, vmax: f64) {
        let (v, met) = (self.obj[i], self.met[i]);
        bars.shapes.push(Shape::Rect {
            x0: 0.0,
            y0: y - 0.3,
            x1: v.max(0.0),
            y1: y + 0.3,
            fill: if met { GOOD } else { GREY },
            stroke: None,
        });
        let mark = if met { "" } else { " (constraints not met)" };
        bars.shapes.push(Shape::Text {
            x: v.max(0.0) + vmax * 0.02,
            y,
            text: format!("{v:.2} m/s{mark}"),
            colour: RGBColor(0, 0, 0),
            size: 14,
            h: HPos::Left,
            v: VPos::Center,
        });
    }
}

/// Per zone, per row of `df`: the width [m] and the stiffness scale, from
/// the table's factor columns or else the study's base layout.
fn zone_columns(df: &DataFrame, study: &Study, n_rows: usize) -> (Vec<Vec<f64>>, Vec<Vec<f64>>) {
    let zones = study.zones.as_deref();
    let nz_f = (0..32)
        .take_while(|k| {
            df.column(&format!("car_b.zones.zone.{k}.width_m")).is_ok()
                || df
                    .column(&format!("car_b.zones.zone.{k}.stiffness_scale"))
                    .is_ok()
        })
        .count();
    let nz = zones.map(|z| z.len()).unwrap_or(0).max(nz_f).max(1);
    let base_scale = |k: usize| {
        study
            .spec
            .as_ref()
            .and_then(|s| crate::run::b_zones(s).get(k))
            .map(|z| z.stiffness_scale)
            .unwrap_or(1.0)
    };
    let base_width = |k: usize| {
        zones
            .and_then(|z| z.get(k))
            .map(|z| z.width_m)
            .unwrap_or(1.0 / nz as f64)
    };
    let col = |k: usize, what: &str| f64s(df, &format!("car_b.zones.zone.{k}.{what}"));
    let widths = (0..nz)
        .map(|k| col(k, "width_m").unwrap_or_else(|| vec![base_width(k); n_rows]))
        .collect();
    let scales = (0..nz)
        .map(|k| col(k, "stiffness_scale").unwrap_or_else(|| vec![base_scale(k); n_rows]))
        .collect();
    (widths, scales)
}

/// The colour range of the stiffness scales of the rows `order`.
fn scale_range(order: &[usize], scales: &[Vec<f64>]) -> (f64, f64) {
    let (smin, smax) = order
        .iter()
        .flat_map(|&i| scales.iter().map(move |s| s[i]))
        .filter(|v| v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |a, v| {
            (a.0.min(v), a.1.max(v))
        });
    if smin.is_finite() {
        (smin, if smax > smin { smax } else { smin + 0.5 })
    } else {
        (0.5, 1.5)
    }
}

/// A panel of one row per layout, named by `cats`, without a legend.
fn rows_panel(title: &str, x_label: &str, cats: Vec<String>) -> Panel {
    let mut p = Panel::new(title, x_label, "");
    p.y_range = Some((-0.6, cats.len() as f64 - 0.4));
    p.y_categories = Some(cats);
    p.y_label_area = 130;
    p.legend = None;
    p
}

/// Chart 9: the best layouts, each as its zone strip (widths to scale, colour by stiffness).
/// `file` is the table's (named in the error).
pub(super) fn figure(df: &DataFrame, file: &Path, study: &Study) -> Result<Figure, ChartError> {
    let best = Best::of(df, file, study)?;
    let n = best.order.len();
    let cats = best.labels();
    let mut strip = rows_panel(
        "Zone strip of each layout (widths to scale)",
        "distance rearward from B1's front edge s [m]",
        cats.clone(),
    );
    let mut bars = rows_panel("Objective", "hip impact velocity [m/s]", cats);
    let vmax = best
        .order
        .iter()
        .map(|&i| best.obj[i])
        .filter(|v| v.is_finite())
        .fold(0.0, f64::max)
        .max(1e-6);
    bars.x_range = Some((0.0, vmax * 1.45));
    let labels = Labels {
        min_width_m: 0.12,
        size: 14,
    };
    let mut u_max = best.start;
    for (row, &i) in best.order.iter().rev().enumerate() {
        let y = row as f64;
        let end = strip::row(&mut strip, y, best.start, best.cells(i), labels);
        u_max = u_max.max(end);
        best.bar(&mut bars, y, i, vmax);
    }
    let start = best.start;
    strip.x_range = Some((
        start - 0.02 * (u_max - start),
        u_max + 0.02 * (u_max - start),
    ));
    strip.weight = 12;
    bars.weight = 8;
    let bar = Panel::colour_bar(best.smin, best.smax, "stiffness scale [-]");
    Ok(Figure {
        stem: "ranking".into(),
        title: format!("Best layouts by hip impact velocity{}", study.name),
        caption: format!(
            "The best {n} layouts: zone strips with widths to scale and colour by stiffness scale, beside their hip impact velocity (grey: constraints not met)."
        ),
        panels: vec![strip, bars, bar],
        cols: 3,
        panel_w: 500,
        panel_h: 80 + 44 * n.max(3) as u32,
    })
}
