//! Chart 10: the factors' sensitivity indices of `sensitivity.parquet` as
//! tornado charts, one panel per measure (PRCC, SRC, Sobol indices).

use super::{OBJ, factor_label};
use crate::ChartError;
use crate::chart::{Figure, Panel, Shape};
use crate::tables::{bools, f64s, strs};
use broadside_frames::DataFrame;
use plotters::prelude::RGBColor;
use std::path::Path;

fn measure_label(m: &str) -> String {
    match m {
        "prcc" => "partial rank correlation PRCC [-]".into(),
        "src" => "standardised regression coefficient SRC [-]".into(),
        "sobol_first" => "first-order Sobol index S_i [-]".into(),
        "sobol_total" => "total Sobol index S_Ti [-]".into(),
        other => format!("{other} [-]"),
    }
}

/// The sensitivity table's columns, one entry per row.
struct Indices {
    output: Vec<String>,
    factor: Vec<String>,
    measure: Vec<String>,
    value: Vec<f64>,
    /// The confidence interval (NaN where the table has none).
    low: Vec<f64>,
    high: Vec<f64>,
    /// Whether the interval contains zero.
    contains_zero: Vec<bool>,
}

impl Indices {
    /// The columns of `df` (`file`'s, named in the error).
    fn of(df: &DataFrame, file: &Path) -> Result<Indices, ChartError> {
        let text = |n: &str| strs(df, n).ok_or_else(|| ChartError::no_column(file, n));
        let (output, factor, measure) = (text("output")?, text("factor")?, text("measure")?);
        let value = f64s(df, "value").ok_or_else(|| ChartError::no_numeric(file, "value"))?;
        let n = value.len();
        Ok(Indices {
            output,
            factor,
            measure,
            low: f64s(df, "low").unwrap_or_else(|| vec![f64::NAN; n]),
            high: f64s(df, "high").unwrap_or_else(|| vec![f64::NAN; n]),
            contains_zero: bools(df, "contains_zero").unwrap_or_else(|| vec![false; n]),
            value,
        })
    }

    /// The measures of `target`, in the table's order.
    fn measures(&self, target: &str) -> Vec<String> {
        let mut measures: Vec<String> = vec![];
        for (o, m) in self.output.iter().zip(&self.measure) {
            if *o == target && !measures.contains(m) {
                measures.push(m.clone());
            }
        }
        measures
    }

    /// The tornado of measure `m` of `target`: one bar per factor, the
    /// largest |index| at the top, whiskers the confidence interval.
    fn panel(&self, target: &str, m: &str) -> Panel {
        let mut rows: Vec<usize> = (0..self.value.len())
            .filter(|&i| {
                self.output[i] == target && self.measure[i] == m && self.value[i].is_finite()
            })
            .collect();
        rows.sort_by(|a, b| self.value[*a].abs().total_cmp(&self.value[*b].abs()));
        let cats: Vec<String> = rows
            .iter()
            .map(|&i| factor_label(&self.factor[i]))
            .collect();
        let mut p = Panel::new(
            format!("{} of {}", m.to_uppercase().replace('_', " "), target),
            measure_label(m),
            "",
        );
        p.y_label_area = 230;
        p.y_range = Some((-0.6, rows.len() as f64 - 0.4));
        p.y_categories = Some(cats);
        p.legend = None;
        let (mut lo, mut hi) = (0.0f64, 0.0f64);
        for (y, &i) in rows.iter().enumerate() {
            let (y, v) = (y as f64, self.value[i]);
            p.shapes.push(Shape::Rect {
                x0: v.min(0.0),
                y0: y - 0.32,
                x1: v.max(0.0),
                y1: y + 0.32,
                fill: bar_fill(v, self.contains_zero[i]),
                stroke: None,
            });
            let (l, h) = (self.low[i], self.high[i]);
            if l.is_finite() && h.is_finite() {
                p.shapes.push(Shape::Segment {
                    x0: l,
                    y0: y,
                    x1: h,
                    y1: y,
                    colour: RGBColor(0, 0, 0),
                    width: 1,
                });
                lo = lo.min(l);
                hi = hi.max(h);
            }
            lo = lo.min(v);
            hi = hi.max(v);
        }
        let pad = 0.08 * (hi - lo).max(0.1);
        p.x_range = Some((lo - pad, hi + pad));
        p.shapes.push(Shape::VLine {
            x: 0.0,
            colour: RGBColor(0, 0, 0),
            label: String::new(),
            dashed: false,
        });
        p
    }
}

/// Red for a positive index, blue for a negative, pale when its interval
/// contains zero.
fn bar_fill(v: f64, contains_zero: bool) -> RGBColor {
    let base = if v >= 0.0 {
        RGBColor(0xd6, 0x27, 0x28)
    } else {
        RGBColor(0x1f, 0x77, 0xb4)
    };
    if !contains_zero {
        return base;
    }
    let pale = |c: u8| ((c as u16 + 2 * 255) / 3) as u8;
    RGBColor(pale(base.0), pale(base.1), pale(base.2))
}

/// Chart 10: the factors' sensitivity indices as tornado charts, one panel per measure.
/// `file` is the table's (named in the error).
pub(super) fn figure(df: &DataFrame, file: &Path, name: &str) -> Result<Figure, ChartError> {
    let ix = Indices::of(df, file)?;
    let target = if ix.output.iter().any(|o| o == OBJ) {
        OBJ.to_string()
    } else {
        ix.output
            .first()
            .cloned()
            .ok_or_else(|| ChartError::Empty {
                file: file.to_path_buf(),
            })?
    };
    let measures = ix.measures(&target);
    let panels: Vec<Panel> = measures.iter().map(|m| ix.panel(&target, m)).collect();
    if panels.is_empty() {
        return Err(ChartError::NoFiniteValues {
            file: file.to_path_buf(),
            output: target,
        });
    }
    let rows = panels
        .iter()
        .map(|p| p.y_categories.as_ref().map(|c| c.len()).unwrap_or(0))
        .max()
        .unwrap_or(1) as u32;
    Ok(Figure {
        stem: "sensitivity".into(),
        title: format!("Sensitivity of the hip impact velocity to the factors{name}"),
        caption: format!(
            "Sensitivity indices of {target} ({}), largest at the top; whiskers: confidence interval, pale bars: interval contains zero.",
            measures.join(", ")
        ),
        cols: panels.len().min(2),
        panels,
        panel_w: 640,
        panel_h: 110 + 34 * rows.max(3),
    })
}
