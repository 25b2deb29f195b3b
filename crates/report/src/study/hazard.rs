//! Chart 8, the occupant-hazard map: the median hip impact velocity in
//! bins of two factors, and the rule that chose the two
//! ([`hazard_axes`]).

use super::{OBJ, SPEED, factor_label};
use crate::chart::{Figure, Panel, Series, Shape, colormap};
use crate::tables::{f64s, median, pick, strs};
use broadside_frames::DataFrame;
use plotters::prelude::{RGBColor, SeriesLabelPosition};

/// Which rule chose the hazard map's axes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum HazardRule {
    /// The study file's `[report] hazard_axes`.
    Named,
    /// The two largest total Sobol indices of the map's output.
    SobolTotal,
    /// The two largest |PRCC| of the map's output.
    Prcc,
    /// No sensitivity for the output: impact speed and the stiffness of the zone at the hip.
    SpeedAndHipZone,
}

impl HazardRule {
    /// How the chart names the rule.
    pub fn describe(&self) -> &'static str {
        match self {
            HazardRule::Named => "named in the study file ([report] hazard_axes)",
            HazardRule::SobolTotal => "the two largest total Sobol indices",
            HazardRule::Prcc => "the two largest |PRCC|",
            HazardRule::SpeedAndHipZone => "impact speed and hip-zone stiffness (no sensitivity)",
        }
    }
}

/// The hazard map's two factors and the rule that chose them.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct HazardAxes {
    /// The x axis' factor key.
    pub x: String,
    /// The y axis' factor key.
    pub y: String,
    /// What chose them.
    pub rule: HazardRule,
}

/// The two factors of `factors` with the largest `measure` index of
/// `output` in a sensitivity table (by absolute value), largest first.
fn top_two(
    sens: &DataFrame,
    output: &str,
    measure: &str,
    factors: &[String],
) -> Option<(String, String)> {
    let (o, f, m, v) = (
        strs(sens, "output")?,
        strs(sens, "factor")?,
        strs(sens, "measure")?,
        f64s(sens, "value")?,
    );
    let mut rows: Vec<(String, f64)> = (0..v.len())
        .filter(|&i| o[i] == output && m[i] == measure && v[i].is_finite())
        .filter(|&i| factors.contains(&f[i]))
        .map(|i| (f[i].clone(), v[i].abs()))
        .collect();
    rows.sort_by(|a, b| b.1.total_cmp(&a.1));
    rows.dedup_by(|a, b| a.0 == b.0);
    match rows.as_slice() {
        [a, b, ..] => Some((a.0.clone(), b.0.clone())),
        _ => None,
    }
}

/// The hazard map's axes among the numeric factor columns `factors`: the
/// pair `named` in the study file if both are factors; else the two
/// factors with the largest total Sobol index of `output` in the
/// sensitivity table, else the largest |PRCC|; else impact speed against
/// the stiffness scale of the zone at the hip (`hip_zone`, from 0).
pub fn hazard_axes(
    factors: &[String],
    sensitivity: Option<&DataFrame>,
    named: Option<&[String]>,
    output: &str,
    hip_zone: Option<usize>,
) -> Option<HazardAxes> {
    if let Some([x, y]) = named
        && factors.contains(x)
        && factors.contains(y)
    {
        return Some(HazardAxes {
            x: x.clone(),
            y: y.clone(),
            rule: HazardRule::Named,
        });
    }
    for (measure, rule) in [
        ("sobol_total", HazardRule::SobolTotal),
        ("prcc", HazardRule::Prcc),
    ] {
        if let Some((x, y)) = sensitivity.and_then(|s| top_two(s, output, measure, factors)) {
            return Some(HazardAxes { x, y, rule });
        }
    }
    let x = factors
        .iter()
        .find(|f| *f == SPEED)
        .or(factors.first())?
        .clone();
    let hip = format!("car_b.zones.zone.{}.stiffness_scale", hip_zone.unwrap_or(2));
    let y = factors
        .iter()
        .find(|f| **f == hip)
        .or_else(|| factors.iter().find(|f| f.contains("stiffness") && **f != x))
        .or_else(|| factors.iter().find(|f| **f != x))?
        .clone();
    Some(HazardAxes {
        x,
        y,
        rule: HazardRule::SpeedAndHipZone,
    })
}

/// The finite values' range (infinite when there are none).
fn finite_range(a: &[f64]) -> (f64, f64) {
    a.iter()
        .filter(|v| v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |r, v| {
            (r.0.min(*v), r.1.max(*v))
        })
}

/// `nb` × `nb` equal bins over the samples' ranges of two factors, and the
/// median hip impact velocity of the samples in each.
struct Bins {
    nb: usize,
    /// The lower ends of the x and y ranges.
    x0: f64,
    y0: f64,
    /// The upper ends.
    x1: f64,
    y1: f64,
    /// A bin's width and height.
    wx: f64,
    wy: f64,
    /// The median per bin, row by row from the bottom (NaN: empty).
    medians: Vec<f64>,
    /// The colour scale's range of the medians.
    vmin: f64,
    vmax: f64,
}

impl Bins {
    /// Bins for `n` samples at (`x`, `y`) with values `v`: about four a bin,
    /// 2 to 10 a side.
    fn of(x: &[f64], y: &[f64], v: &[f64]) -> Bins {
        let n = x.len();
        let nb = ((n as f64 / 4.0).sqrt().floor() as usize).clamp(2, 10);
        let (x0, x1) = finite_range(x);
        let (y0, y1) = finite_range(y);
        let (x1, y1) = (
            if x1 > x0 { x1 } else { x0 + 1.0 },
            if y1 > y0 { y1 } else { y0 + 1.0 },
        );
        let (wx, wy) = ((x1 - x0) / nb as f64, (y1 - y0) / nb as f64);
        let bin = |v: f64, lo: f64, w: f64| (((v - lo) / w).floor().max(0.0) as usize).min(nb - 1);
        let mut cells: Vec<Vec<f64>> = vec![vec![]; nb * nb];
        for i in 0..n {
            if x[i].is_finite() && y[i].is_finite() && v[i].is_finite() {
                cells[bin(y[i], y0, wy) * nb + bin(x[i], x0, wx)].push(v[i]);
            }
        }
        let medians: Vec<f64> = cells.iter_mut().map(|c| median(c)).collect();
        let (vmin, vmax) = finite_range(&medians);
        let (vmin, vmax) = if vmin.is_finite() {
            (vmin, if vmax > vmin { vmax } else { vmin + 1.0 })
        } else {
            (0.0, 1.0)
        };
        Bins {
            nb,
            x0,
            y0,
            x1,
            y1,
            wx,
            wy,
            medians,
            vmin,
            vmax,
        }
    }

    /// Each bin with samples as a cell coloured by its median.
    fn cells(&self) -> Vec<Shape> {
        let nb = self.nb;
        let mut cells = vec![];
        for by in 0..nb {
            for bx in 0..nb {
                let m = self.medians[by * nb + bx];
                if m.is_finite() {
                    let c = colormap((m - self.vmin) / (self.vmax - self.vmin));
                    let (cx0, cy0) = (self.x0 + self.wx * bx as f64, self.y0 + self.wy * by as f64);
                    cells.push(Shape::Rect {
                        x0: cx0,
                        y0: cy0,
                        x1: cx0 + self.wx,
                        y1: cy0 + self.wy,
                        fill: c,
                        stroke: Some(RGBColor(255, 255, 255)),
                    });
                }
            }
        }
        cells
    }
}

/// The samples over the map: black dots with a white halo where the hip
/// was hit (`v` finite), hollow red circles where it was not.
fn samples(x: &[f64], y: &[f64], v: &[f64]) -> Vec<Series> {
    let hit: Vec<bool> = v.iter().map(|v| v.is_finite()).collect();
    // Black dots with a white halo: visible on dark and light cells alike.
    let mut series = vec![
        Series::points("", RGBColor(0xff, 0xff, 0xff), pick(x, &hit), pick(y, &hit)).marker(4),
        Series::points(
            "sample (hip impact)",
            RGBColor(0, 0, 0),
            pick(x, &hit),
            pick(y, &hit),
        )
        .marker(2),
    ];
    let miss: Vec<bool> = hit.iter().map(|h| !h).collect();
    if miss.iter().any(|m| *m) {
        series.push(
            Series::points(
                "sample (no hip impact)",
                RGBColor(0xc0, 0, 0),
                pick(x, &miss),
                pick(y, &miss),
            )
            .marker(4)
            .hollow(),
        );
    }
    series
}

/// The rule in the map's title.
fn rule_short(rule: HazardRule) -> &'static str {
    match rule {
        HazardRule::Named => "named in the study file",
        HazardRule::SobolTotal => "largest total Sobol index",
        HazardRule::Prcc => "largest |PRCC|",
        HazardRule::SpeedAndHipZone => "speed, hip-zone stiffness",
    }
}

/// Chart 8: the occupant-hazard map, binned medians of the hip impact velocity.
pub(super) fn figure(df: &DataFrame, ok: &[bool], axes: &HazardAxes, name: &str) -> Option<Figure> {
    let (fx, fy) = (&axes.x, &axes.y);
    let x = pick(&f64s(df, fx)?, ok);
    let y = pick(&f64s(df, fy)?, ok);
    let v = pick(&f64s(df, OBJ)?, ok);
    let b = Bins::of(&x, &y, &v);
    let nb = b.nb;
    let mut p = Panel::new(
        format!(
            "Median per bin ({nb} × {nb}); axes: {}",
            rule_short(axes.rule)
        ),
        factor_label(fx),
        factor_label(fy),
    );
    p.shapes = b.cells();
    let (dx, dy) = (b.x1 - b.x0, b.y1 - b.y0);
    p.x_range = Some((b.x0 - 0.02 * dx, b.x1 + 0.02 * dx));
    p.y_range = Some((b.y0 - 0.02 * dy, b.y1 + 0.02 * dy));
    p.series = samples(&x, &y, &v);
    p.legend = Some(SeriesLabelPosition::LowerRight);
    p.weight = 7;
    let bar = Panel::colour_bar(b.vmin, b.vmax, "hip impact velocity [m/s]");
    let empty = b.medians.iter().filter(|m| !m.is_finite()).count();
    Some(Figure {
        stem: "hazard".into(),
        title: format!("Occupant hazard: hip impact velocity{name}"),
        caption: format!(
            "Median hip impact velocity of the samples in each of {nb}×{nb} bins of {} and {} ({} runs; {empty} empty bins left blank; points: samples); axes: {} of {OBJ}.",
            factor_label(fx),
            factor_label(fy),
            x.len(),
            axes.rule.describe()
        ),
        panels: vec![p, bar],
        cols: 2,
        panel_w: 520,
        panel_h: 560,
    })
}
