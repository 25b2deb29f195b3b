//! The charts of a run's time histories (issue 3, charts 1-4; the paper's
//! Figs. 11-15, 17): B's zones' deformation and forces, the occupant and
//! the hip impact, both cars' kinematics.

use crate::chart::{CAR_A, CAR_B, Figure, GREY, HIP, Panel, Series, Shape, zone_colour};
use crate::tables::f64s;
use broadside_frames::DataFrame;
use plotters::prelude::{RGBColor, SeriesLabelPosition};

const V_DUM: RGBColor = RGBColor(0x22, 0x22, 0x22);
const V_RES: RGBColor = RGBColor(0xb8, 0x86, 0x0b);

fn scaled(v: Vec<f64>, k: f64) -> Vec<f64> {
    v.into_iter().map(|x| x * k).collect()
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
pub(super) fn deformation(df: &DataFrame, names: &[String], hip: Option<usize>) -> Figure {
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
pub(super) fn forces(df: &DataFrame, names: &[String], hip: Option<usize>) -> Figure {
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
pub(super) fn occupant(
    df: &DataFrame,
    metrics: Option<&serde_json::Value>,
    hip: Option<usize>,
) -> Figure {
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
pub(super) fn kinematics(df: &DataFrame) -> Figure {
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
