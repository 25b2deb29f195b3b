//! The charts of one run (issue 3, charts 1-6; the paper's Figs. 9-17).

use crate::chart::{CAR_A, CAR_B, Figure, GREY, HIP, Panel, Series, Shape, zone_colour};
use crate::tables::{self, f64s};
use crate::{ChartError, Report, ReportError};
use broadside_core::Spec;
use broadside_frames::DataFrame;
use broadside_frames::RunFolder;
use broadside_zones::Hysteresis;
use plotters::prelude::{RGBColor, SeriesLabelPosition};
use plotters::style::text_anchor::{HPos, VPos};
use std::path::Path;

const V_DUM: RGBColor = RGBColor(0x22, 0x22, 0x22);
const V_RES: RGBColor = RGBColor(0xb8, 0x86, 0x0b);

/// One zone of car B as the charts need it.
pub(crate) struct ZoneInfo {
    pub name: String,
    pub start_m: f64,
    pub width_m: f64,
}

impl ZoneInfo {
    pub fn mid(&self) -> f64 {
        self.start_m + 0.5 * self.width_m
    }
    /// `"B3"` of `"B3 front door"`.
    pub fn short(&self) -> String {
        self.name
            .split_whitespace()
            .next()
            .unwrap_or(&self.name)
            .to_string()
    }
}

/// Car B's zones from a resolved scenario, laid along `s`, the distance
/// rearward from the front edge of the first zone [m] (zones run from
/// `first_zone_start_m` toward decreasing u, front to rear).
pub(crate) fn zones_of(spec: &Spec) -> Vec<ZoneInfo> {
    let mut s = 0.0;
    b_zones(spec)
        .iter()
        .map(|z| {
            let start = s;
            s += z.width_m;
            ZoneInfo {
                name: z.name.clone(),
                start_m: start,
                width_m: z.width_m,
            }
        })
        .collect()
}

/// Car B's zones (none against a barrier).
pub(crate) fn b_zones(spec: &Spec) -> &[broadside_core::spec::ZoneSpec] {
    spec.car_b
        .as_ref()
        .map_or(&[], |b| b.zones.zones.as_slice())
}

/// The hip station on the same `s` axis as [`zones_of`] [m] (NaN against
/// a barrier: no occupant).
pub(crate) fn hip_s(spec: &Spec) -> f64 {
    match (&spec.car_b, &spec.occupant) {
        (Some(b), Some(o)) => b.zones.first_zone_start_m - o.hip_u_m,
        _ => f64::NAN,
    }
}

/// The zone at the hip (index from 0), if the hip lies on one.
pub(crate) fn hip_zone(spec: &Spec) -> Option<usize> {
    let h = hip_s(spec);
    zones_of(spec)
        .iter()
        .position(|z| h >= z.start_m && h <= z.start_m + z.width_m)
}

fn zone_names(spec: Option<&Spec>, n: usize) -> Vec<String> {
    (0..n)
        .map(|j| {
            spec.and_then(|s| b_zones(s).get(j))
                .map(|z| z.name.clone())
                .unwrap_or_else(|| format!("B{}", j + 1))
        })
        .collect()
}

/// Number of B zones in the history (b_zone1.. columns).
fn history_zones(df: &DataFrame) -> usize {
    (1..=32)
        .take_while(|j| df.column(&format!("b_zone{j}_intrusion_m")).is_ok())
        .count()
}

fn scaled(v: Vec<f64>, k: f64) -> Vec<f64> {
    v.into_iter().map(|x| x * k).collect()
}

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

fn time_ms(df: &DataFrame) -> Vec<f64> {
    scaled(f64s(df, "t_s").unwrap_or_default(), 1e3)
}

fn zone_series(
    df: &DataFrame,
    names: &[String],
    hip: Option<usize>,
    col: &str,
    k: f64,
) -> Vec<Series> {
    let t = time_ms(df);
    names
        .iter()
        .enumerate()
        .filter_map(|(j, name)| {
            let v = f64s(df, &format!("b_zone{}_{col}", j + 1))?;
            Some(
                Series::line(name.clone(), zone_colour(j), t.clone(), scaled(v, k))
                    .width(if Some(j) == hip { 3 } else { 2 }),
            )
        })
        .collect()
}

/// Chart 1: area, intrusion and rate of each B zone over time (Figs. 13, 14, 17).
fn deformation(df: &DataFrame, names: &[String], hip: Option<usize>) -> Figure {
    let mut panels = vec![];
    for (col, title, y, legend) in [
        (
            "area_m2",
            "Interpenetration area p",
            "area p [m²]",
            SeriesLabelPosition::UpperLeft,
        ),
        (
            "intrusion_m",
            "Intrusion depth c = p / w",
            "intrusion c [m]",
            SeriesLabelPosition::UpperLeft,
        ),
        (
            "rate_mps",
            "Intrusion rate dc/dt",
            "rate dc/dt [m/s]",
            SeriesLabelPosition::UpperRight,
        ),
    ] {
        let mut p = Panel::new(title, "time t [ms]", y);
        p.series = zone_series(df, names, hip, col, 1.0);
        // One legend (the rate panel's, where the upper right is free): the colours are the same in all three.
        p.legend = if col == "rate_mps" {
            Some(legend)
        } else {
            None
        };
        p.y_zero = true;
        if !p.series.is_empty() {
            panels.push(p);
        }
    }
    Figure {
        stem: "deformation".into(),
        title: "Deformation of car B's side zones".into(),
        caption: "Area p, depth c and rate dc/dt of each B zone over time (paper Figs. 13, 14, 17); the hip zone drawn heavier.".into(),
        panels,
        cols: 3,
        panel_w: 560,
        panel_h: 430,
    }
}

/// Chart 2: contact force per B zone (Fig. 12).
fn forces(df: &DataFrame, names: &[String], hip: Option<usize>) -> Figure {
    let mut p = Panel::new(
        "Zone forces R_N and the resultant",
        "time t [ms]",
        "force [kN]",
    );
    p.series = zone_series(df, names, hip, "force_n", 1e-3);
    if let Some(f) = f64s(df, "contact_force_n") {
        p.series.push(
            Series::line(
                "resultant contact force",
                GREY,
                time_ms(df),
                scaled(f, 1e-3),
            )
            .dashed(),
        );
    }
    p.y_zero = true;
    Figure {
        stem: "forces".into(),
        title: "Contact force per zone of car B".into(),
        caption: "Normal force carried by each B zone and the resultant contact force over time (paper Fig. 12).".into(),
        panels: vec![p],
        cols: 1,
        panel_w: 900,
        panel_h: 520,
    }
}

fn metric(m: Option<&serde_json::Value>, key: &str) -> Option<f64> {
    m?.get(key)?.as_f64()
}

/// Chart 3: the occupant (Fig. 15).
fn occupant(df: &DataFrame, metrics: Option<&serde_json::Value>, hip: Option<usize>) -> Figure {
    let t = time_ms(df);
    let door = hip.map(zone_colour).unwrap_or(zone_colour(2));
    let mut v = Panel::new(
        "Door, dummy and closing velocities",
        "time t [ms]",
        "velocity [m/s]",
    );
    for (col, name, c) in [
        ("occupant_v_def_mps", "v_def door intrusion rate", door),
        ("occupant_v_dum_mps", "v_dum dummy toward door", V_DUM),
        ("occupant_v_res_mps", "v_res closing velocity", V_RES),
    ] {
        if let Some(y) = f64s(df, col) {
            v.series.push(Series::line(name, c, t.clone(), y));
        }
    }
    v.y_zero = true;
    let mut g = Panel::new("Gap between hip and door", "time t [ms]", "length [m]");
    if let Some(y) = f64s(df, "occupant_gap_m") {
        g.series
            .push(Series::line("gap hip-door", V_RES, t.clone(), y));
    }
    if let Some(y) = f64s(df, "occupant_intrusion_m") {
        g.series.push(Series::line(
            "door intrusion at the hip",
            door,
            t.clone(),
            y,
        ));
    }
    g.y_zero = true;
    let mut caption = "Door intrusion rate v_def, dummy velocity v_dum, closing velocity v_res and the hip-door gap (paper Fig. 15)".to_string();
    match (
        metric(metrics, "hip_impact_velocity_mps"),
        metric(metrics, "hip_impact_time_s"),
    ) {
        (Some(vh), Some(th)) => {
            let label = format!("hip impact {vh:.2} m/s at {:.1} ms", th * 1e3);
            for p in [&mut v, &mut g] {
                p.shapes.push(Shape::VLine {
                    x: th * 1e3,
                    colour: HIP,
                    label: label.clone(),
                    dashed: true,
                });
            }
            v.series
                .push(Series::points("", HIP, vec![th * 1e3], vec![vh]).marker(5));
            caption.push_str(&format!("; {label}."));
        }
        _ if metrics.is_some() => {
            caption.push_str("; no hip impact (the door did not reach the hip).")
        }
        _ => caption.push_str("; hip impact not marked (metrics.json unreadable)."),
    }
    v.legend = Some(SeriesLabelPosition::UpperRight);
    g.legend = Some(SeriesLabelPosition::UpperRight);
    Figure {
        stem: "occupant".into(),
        title: "The occupant: door, dummy and hip impact".into(),
        caption,
        panels: vec![v, g],
        cols: 2,
        panel_w: 720,
        panel_h: 500,
    }
}

/// Chart 4: both cars' kinematics (Fig. 11).
fn kinematics(df: &DataFrame) -> Figure {
    let t = time_ms(df);
    let deg = 180.0 / std::f64::consts::PI;
    let mut panels = vec![];
    for (col, title, y, k) in [
        ("vx_mps", "COG velocity v_x", "v_x [m/s]", 1.0),
        ("vy_mps", "COG velocity v_y", "v_y [m/s]", 1.0),
        ("yaw_rad", "Yaw angle", "yaw ψ [°]", deg),
        ("yaw_rate_radps", "Yaw rate", "yaw rate [°/s]", deg),
        ("ax_mps2", "COG acceleration a_x", "a_x [m/s²]", 1.0),
        ("ay_mps2", "COG acceleration a_y", "a_y [m/s²]", 1.0),
        ("yaw_acc_radps2", "Yaw acceleration", "yaw acc. [°/s²]", deg),
    ] {
        let mut p = Panel::new(title, "time t [ms]", y);
        for (car, c) in [("a", CAR_A), ("b", CAR_B)] {
            if let Some(v) = f64s(df, &format!("{car}_{col}")) {
                p.series.push(Series::line(
                    format!("car {}", car.to_uppercase()),
                    c,
                    t.clone(),
                    scaled(v, k),
                ));
            }
        }
        p.y_label_area = 72;
        panels.push(p);
    }
    let mut p = Panel::new("COG paths (global frame)", "x [m]", "y [m]");
    for (car, c) in [("a", CAR_A), ("b", CAR_B)] {
        if let (Some(x), Some(y)) = (
            f64s(df, &format!("{car}_x_m")),
            f64s(df, &format!("{car}_y_m")),
        ) {
            p.series
                .push(Series::line(format!("car {}", car.to_uppercase()), c, x, y));
        }
    }
    panels.push(p);
    Figure {
        stem: "kinematics".into(),
        title: "Kinematics of cars A and B in the contact phase".into(),
        caption: "Velocities, yaw, yaw rate and accelerations of both cars' centres of gravity, global frame (paper Fig. 11).".into(),
        panels,
        cols: 4,
        panel_w: 440,
        panel_h: 360,
    }
}

fn f64_list(v: Option<&serde_json::Value>) -> Vec<f64> {
    v.and_then(|v| v.as_array())
        .map(|a| a.iter().map(|x| x.as_f64().unwrap_or(f64::NAN)).collect())
        .unwrap_or_default()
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
    if let Some(z) = zones.filter(|z| z.len() >= n) {
        let (lo, hi) = z.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |a, z| {
            (a.0.min(z.start_m), a.1.max(z.start_m + z.width_m))
        });
        p.x_range = Some((lo.min(hi) - 0.05, hi.max(lo) + 0.05));
        for (j, zi) in z.iter().enumerate() {
            p.shapes.push(Shape::VLine {
                x: zi.start_m,
                colour: GREY,
                label: String::new(),
                dashed: true,
            });
            if j + 1 == z.len() {
                p.shapes.push(Shape::VLine {
                    x: zi.start_m + zi.width_m,
                    colour: GREY,
                    label: String::new(),
                    dashed: true,
                });
            }
            p.shapes.push(Shape::Text {
                x: zi.mid(),
                y: top * 0.97,
                text: zi.short(),
                colour: zone_colour(j),
                size: 15,
                h: HPos::Center,
                v: VPos::Top,
            });
        }
        if let Some(h) = hip_u {
            p.shapes.push(Shape::VLine {
                x: h,
                colour: HIP,
                label: "hip".into(),
                dashed: false,
            });
        }
    } else {
        p.x_range = Some((0.5, n as f64 + 0.5));
        for j in 0..n {
            p.shapes.push(Shape::Text {
                x: (j + 1) as f64,
                y: top * 0.97,
                text: format!("B{}", j + 1),
                colour: zone_colour(j),
                size: 15,
                h: HPos::Center,
                v: VPos::Top,
            });
        }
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
fn contour(m: &serde_json::Value, spec: Option<&Spec>) -> Option<Figure> {
    let eoc = f64_list(m.get("contour_end_of_compression_m"));
    if eoc.is_empty() {
        return None;
    }
    let t_eoc = metric(Some(m), "end_of_compression_s");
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

/// Chart 6: the zone characteristics used, loading and unloading (Figs. 9, 10).
/// `file` is the scenario's (named in the error).
fn characteristics(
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
        let model = &zone.model;
        let k = z.stiffness_scale * 1e-3;
        let peak = peaks[j];
        let pmax = if peak > 0.0 {
            peak * 1.4
        } else if any_peak > 0.0 {
            any_peak * 1.4
        } else {
            (z.depth_m * z.width_m).max(0.05)
        };
        let n = 120;
        let ps: Vec<f64> = (0..=n).map(|i| pmax * i as f64 / n as f64).collect();
        let load: Vec<f64> = ps.iter().map(|p| model.loading(*p) * k).collect();
        let c = zone_colour(j);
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
