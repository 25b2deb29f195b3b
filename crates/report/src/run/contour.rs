//! Chart 5 of a run: car B's deformation contour at the zone middles at
//! the end of compression and at 20-80 ms (the paper's Fig. 16); its
//! panel is also the study's contour per speed.

use super::{ZoneInfo, hip_s, zones_of};
use crate::chart::{Figure, GREY, HIP, Panel, Series, Shape, zone_colour};
use broadside_core::Spec;
use plotters::prelude::{RGBColor, SeriesLabelPosition};
use plotters::style::text_anchor::{HPos, VPos};

fn f64_list(v: Option<&serde_json::Value>) -> Vec<f64> {
    v.and_then(|v| v.as_array())
        .map(|a| a.iter().map(|x| x.as_f64().unwrap_or(f64::NAN)).collect())
        .unwrap_or_default()
}

/// The zones' boundaries (dashed), names at `top` and the hip over B's
/// side; the x range their extent.
fn zone_marks(p: &mut Panel, z: &[ZoneInfo], top: f64, hip_u: Option<f64>) {
    let (lo, hi) = z.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |a, z| {
        (a.0.min(z.start_m), a.1.max(z.start_m + z.width_m))
    });
    p.x_range = Some((lo.min(hi) - 0.05, hi.max(lo) + 0.05));
    let boundary = |x: f64| Shape::VLine {
        x,
        colour: GREY,
        label: String::new(),
        dashed: true,
    };
    for (j, zi) in z.iter().enumerate() {
        p.shapes.push(boundary(zi.start_m));
        if j + 1 == z.len() {
            p.shapes.push(boundary(zi.start_m + zi.width_m));
        }
        p.shapes.push(zone_name(zi.mid(), top, zi.short(), j));
    }
    if let Some(h) = hip_u {
        p.shapes.push(Shape::VLine {
            x: h,
            colour: HIP,
            label: "hip".into(),
            dashed: false,
        });
    }
}

/// Without the zones' geometry: P_j at x = j, named `Bj` at `top`.
fn numbered_marks(p: &mut Panel, n: usize, top: f64) {
    p.x_range = Some((0.5, n as f64 + 0.5));
    for j in 0..n {
        p.shapes
            .push(zone_name((j + 1) as f64, top, format!("B{}", j + 1), j));
    }
}

/// Zone `j`'s name in its colour, centred at `x` under `top`.
fn zone_name(x: f64, top: f64, text: String, j: usize) -> Shape {
    Shape::Text {
        x,
        y: top * 0.97,
        text,
        colour: zone_colour(j),
        size: 15,
        h: HPos::Center,
        v: VPos::Top,
    }
}

/// Draws contours (one per entry) over B's side, with the zones marked.
pub(crate) fn contour_panel(
    contours: &[(String, RGBColor, Vec<f64>, u32, bool)],
    zones: Option<&[ZoneInfo]>,
    hip_u: Option<f64>,
) -> Panel {
    let n = contours.iter().map(|c| c.2.len()).max().unwrap_or(0);
    let (xs, x_label): (Vec<f64>, &str) = match zones {
        Some(z) if z.len() >= n => (
            z.iter().take(n).map(|z| z.mid()).collect(),
            "P_j at zone middles: distance rearward from B1's front edge s [m]",
        ),
        _ => (
            (1..=n).map(|j| j as f64).collect(),
            "P_j at zone middles: zone number j [-]",
        ),
    };
    let top = contours
        .iter()
        .flat_map(|c| c.2.iter().copied())
        .filter(|v| v.is_finite())
        .fold(0.05f64, f64::max)
        * 1.3;
    let mut p = Panel::new(
        "Deformation contour of car B's side",
        x_label,
        "intrusion (inward) [m]",
    );
    p.y_range = Some((0.0, top));
    match zones.filter(|z| z.len() >= n) {
        Some(z) => zone_marks(&mut p, z, top, hip_u),
        None => numbered_marks(&mut p, n, top),
    }
    for (name, c, ys, w, dashed) in contours {
        let mut s = Series::line(name.clone(), *c, xs.clone(), ys.clone()).width(*w);
        if *dashed {
            s = s.dashed();
        }
        p.series.push(s);
    }
    // P_j markers in each zone's colour on the first (heaviest) contour.
    if let Some((_, _, ys, _, _)) = contours.first() {
        for (j, (x, y)) in xs.iter().zip(ys).enumerate() {
            p.series
                .push(Series::points("", zone_colour(j), vec![*x], vec![*y]).marker(5));
        }
    }
    // The front zones (left) crush least: the legend goes there, clear of the zone names.
    p.legend = Some(SeriesLabelPosition::MiddleLeft);
    p
}

/// Chart 5: B's contour at the end of compression (Fig. 16).
pub(super) fn contour(m: &serde_json::Value, spec: Option<&Spec>) -> Option<Figure> {
    let eoc = f64_list(m.get("contour_end_of_compression_m"));
    if eoc.is_empty() {
        return None;
    }
    let t_eoc = m.get("end_of_compression_s").and_then(|v| v.as_f64());
    let mut contours = vec![(
        match t_eoc {
            Some(t) => format!("end of compression ({:.1} ms)", t * 1e3),
            None => "end of compression".into(),
        },
        RGBColor(0, 0, 0),
        eoc,
        3,
        false,
    )];
    let times = f64_list(m.get("contour_times_s"));
    let shades = [
        RGBColor(0xbb, 0xbb, 0xbb),
        RGBColor(0x99, 0x99, 0x99),
        RGBColor(0x77, 0x77, 0x77),
        RGBColor(0x55, 0x55, 0x55),
    ];
    if let Some(cs) = m.get("contours_m").and_then(|v| v.as_array()) {
        for (i, (t, c)) in times.iter().zip(cs).enumerate() {
            contours.push((
                format!("at {:.0} ms", t * 1e3),
                shades[i % shades.len()],
                f64_list(Some(c)),
                1,
                true,
            ));
        }
    }
    let zones = spec.map(zones_of);
    let p = contour_panel(&contours, zones.as_deref(), spec.map(hip_s));
    Some(Figure {
        stem: "contour".into(),
        title: "Deformation contour of car B at the end of compression".into(),
        caption: "Intrusion at P1..P7 (zone middles) at the end of compression and at 20-80 ms; zone boundaries dashed, the hip marked (paper Fig. 16).".into(),
        panels: vec![p],
        cols: 1,
        panel_w: 960,
        panel_h: 520,
    })
}
