//! Chart 7: car B's crush profile along its side (the paper's Fig. 16,
//! drawn continuously from the stations of the crush-profile model):
//! `metrics.json`'s `b_profile_s_m`, `b_profile_contours_m` (at
//! `contour_times_s`) and `b_profile_end_of_compression_m`.

use crate::ChartError;
use crate::chart::{Figure, GREY, HIP, Panel, Series, Shape, zone_colour};
use crate::run::{ZoneInfo, hip_s, zones_of};
use broadside_core::Spec;
use plotters::prelude::{RGBColor, SeriesLabelPosition};
use plotters::style::text_anchor::{HPos, VPos};
use std::path::Path;

/// The chart's file stem (`charts/crush-profile.svg`).
pub(crate) const STEM: &str = "crush-profile";

/// What the chart needs of `metrics.json`: the stations and B's crush at
/// each of them per time.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct BProfile {
    /// Station centres along B's side, u of its footprint frame [m].
    pub u_m: Vec<f64>,
    /// `(time after first contact [s], crush per station [m])`.
    pub contours: Vec<(f64, Vec<f64>)>,
    /// The end of compression (simulation time [s]) and the crush then [m].
    pub end_of_compression: Option<(Option<f64>, Vec<f64>)>,
}

impl BProfile {
    /// The profile in `metrics.json`; `Ok(None)` when the run had none
    /// (the zone-pair model writes empty lists); an error names `file` and
    /// the key whose lengths disagree.
    pub fn of(m: &serde_json::Value, file: &Path) -> Result<Option<BProfile>, ChartError> {
        let mismatch =
            |key: String, len: usize, what, other_key, other_len, other_what| ChartError::Lengths {
                file: file.to_path_buf(),
                key,
                len,
                what,
                other_key,
                other_len,
                other_what,
            };
        let list = |v: Option<&serde_json::Value>| -> Option<Vec<f64>> {
            v?.as_array()?.iter().map(|x| x.as_f64()).collect()
        };
        let u_m = list(m.get("b_profile_s_m")).unwrap_or_default();
        if u_m.is_empty() {
            return Ok(None);
        }
        let n = u_m.len();
        let times = list(m.get("contour_times_s")).unwrap_or_default();
        let rows: Vec<Vec<f64>> = m
            .get("b_profile_contours_m")
            .and_then(|v| v.as_array())
            .map(|a| {
                a.iter()
                    .map(|r| list(Some(r)).unwrap_or_default())
                    .collect()
            })
            .unwrap_or_default();
        if rows.len() > times.len() {
            return Err(mismatch(
                "b_profile_contours_m".into(),
                rows.len(),
                "rows",
                "contour_times_s",
                times.len(),
                "times",
            ));
        }
        let mut contours = vec![];
        for (i, (t, r)) in times.iter().zip(rows).enumerate() {
            if r.len() != n {
                return Err(mismatch(
                    format!("b_profile_contours_m[{i}]"),
                    r.len(),
                    "values",
                    "b_profile_s_m",
                    n,
                    "stations",
                ));
            }
            contours.push((*t, r));
        }
        let eoc = list(m.get("b_profile_end_of_compression_m")).unwrap_or_default();
        let end_of_compression = match eoc.len() {
            0 => None,
            k if k == n => Some((m.get("end_of_compression_s").and_then(|v| v.as_f64()), eoc)),
            k => {
                return Err(mismatch(
                    "b_profile_end_of_compression_m".into(),
                    k,
                    "values",
                    "b_profile_s_m",
                    n,
                    "stations",
                ));
            }
        };
        Ok(Some(BProfile {
            u_m,
            contours,
            end_of_compression,
        }))
    }
}

/// A light tint of `c` (towards white), for the zones' bands.
fn tint(c: RGBColor) -> RGBColor {
    let t = |v: u8| (v as f64 + (255.0 - v as f64) * 0.82).round() as u8;
    RGBColor(t(c.0), t(c.1), t(c.2))
}

/// The chart's x axis: where each station lies, the axis' label, and car
/// B's zones and hip on it (none without the scenario).
struct Axis {
    xs: Vec<f64>,
    label: &'static str,
    zones: Vec<ZoneInfo>,
    hip: Option<f64>,
}

impl Axis {
    /// The distance rearward from B1's front edge [m] (as in the contour
    /// chart) when the scenario gives the zones, else u of B's footprint
    /// frame [m].
    fn of(p: &BProfile, spec: Option<&Spec>) -> Axis {
        match spec.and_then(|s| s.car_b.as_ref().map(|b| (s, b))) {
            Some((s, b)) => {
                let start = b.zones.first_zone_start_m;
                Axis {
                    xs: p.u_m.iter().map(|u| start - u).collect(),
                    label: "distance rearward from B1's front edge s [m]",
                    zones: zones_of(s),
                    hip: Some(hip_s(s)),
                }
            }
            None => Axis {
                xs: p.u_m.clone(),
                label: "along B's side, u of its footprint frame [m]",
                zones: vec![],
                hip: None,
            },
        }
    }
}

/// Each zone as a band in its colour up to `top`, named at the top.
fn zone_bands(zones: &[ZoneInfo], top: f64) -> Vec<Shape> {
    let mut shapes = vec![];
    for (j, z) in zones.iter().enumerate() {
        shapes.push(Shape::Rect {
            x0: z.start_m,
            y0: 0.0,
            x1: z.start_m + z.width_m,
            y1: top,
            fill: tint(zone_colour(j)),
            stroke: None,
        });
        shapes.push(Shape::Text {
            x: z.mid(),
            y: top * 0.97,
            text: z.short(),
            colour: zone_colour(j),
            size: 15,
            h: HPos::Center,
            v: VPos::Top,
        });
    }
    shapes
}

/// The crush at each contour time (thin, dashed, darker with time) and at
/// the end of compression (heavy, black), over `xs`.
fn crush_series(p: &BProfile, xs: &[f64]) -> Vec<Series> {
    let shades = [
        RGBColor(0xbb, 0xbb, 0xbb),
        RGBColor(0x99, 0x99, 0x99),
        RGBColor(0x77, 0x77, 0x77),
        RGBColor(0x55, 0x55, 0x55),
    ];
    let mut series = vec![];
    for (i, (t, c)) in p.contours.iter().enumerate() {
        series.push(
            Series::line(
                format!("at {:.0} ms", t * 1e3),
                shades[i % shades.len()],
                xs.to_vec(),
                c.clone(),
            )
            .width(1)
            .dashed(),
        );
    }
    if let Some((t, c)) = &p.end_of_compression {
        let name = match t {
            Some(t) => format!("end of compression ({:.1} ms)", t * 1e3),
            None => "end of compression".into(),
        };
        series.push(Series::line(name, RGBColor(0, 0, 0), xs.to_vec(), c.clone()).width(3));
    }
    series
}

/// The chart: x as [`Axis::of`]; each zone a band in its colour, the hip
/// marked.
pub(crate) fn figure(p: &BProfile, spec: Option<&Spec>) -> Figure {
    let axis = Axis::of(p, spec);
    let all = p
        .contours
        .iter()
        .map(|c| &c.1)
        .chain(p.end_of_compression.iter().map(|e| &e.1));
    let top = all
        .flatten()
        .copied()
        .filter(|v| v.is_finite())
        .fold(0.05f64, f64::max)
        * 1.3;
    let mut panel = Panel::new(
        "Crush profile of car B's side",
        axis.label,
        "crush (inward) [m]",
    );
    panel.y_range = Some((0.0, top));
    if let (Some(first), Some(last)) = (axis.zones.first(), axis.zones.last()) {
        panel.x_range = Some((first.start_m - 0.05, last.start_m + last.width_m + 0.05));
    }
    panel.shapes = zone_bands(&axis.zones, top);
    if let Some(h) = axis.hip {
        panel.shapes.push(Shape::VLine {
            x: h,
            colour: HIP,
            label: "hip".into(),
            dashed: false,
        });
    }
    panel.series = crush_series(p, &axis.xs);
    panel.legend = Some(SeriesLabelPosition::MiddleLeft);
    if axis.zones.is_empty() {
        panel.shapes.push(Shape::HLine {
            y: 0.0,
            colour: GREY,
        });
    }
    Figure {
        stem: STEM.into(),
        title: "Crush profile of car B's side".into(),
        caption: "B's crush at every station of its side at 20, 40, 60 and 80 ms after the first contact and at the end of compression (crush-profile model; paper Fig. 16, continuous); each zone a band in its colour, the hip marked.".into(),
        panels: vec![panel],
        cols: 1,
        panel_w: 960,
        panel_h: 520,
    }
}
