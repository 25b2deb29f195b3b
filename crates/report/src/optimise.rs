//! An optimisation's charts (`broadside optimise`, `broadside report DIR`),
//! drawn from its tables alone: `pareto.parquet`, `evaluations.parquet`,
//! `optimise.json`, `compare.json` (a study's front, when one was given)
//! and the front's scenario files.
//!
//! - `front.svg`: the front in each pair of objectives, over every
//!   evaluated layout (feasible and not), with the study's front and its
//!   best layout when `compare.json` is there;
//! - `hypervolume.svg`: the front's hypervolume against the evaluations,
//!   with the study's at the same reference point;
//! - `front_layouts.svg`: layouts along the front drawn as B's side, zones
//!   to scale and coloured by stiffness scale;
//! - `filmstrip.svg`: the run of the front's layout with the lowest first
//!   objective, replayed from its scenario file.

use std::path::Path;

use broadside_frames::OptimiseFolder;
use plotters::prelude::RGBColor;

use crate::chart::{COLOUR_BAR_STEPS, Figure, GREY, Panel, Series};
use crate::scene::{Events, Scene};
use crate::strip::{self, Cell, Labels};
use crate::tables::{self, bools, f64s};
use crate::topview::times_text;
use crate::{Report, ReportError, filmstrip};

const FRONT: RGBColor = RGBColor(0xd6, 0x27, 0x28);
const STUDY: RGBColor = RGBColor(0x33, 0x55, 0x99);
const INFEASIBLE: RGBColor = RGBColor(0xe0, 0xb0, 0xb0);

/// An objective's axis label with its unit.
pub fn objective_label(name: &str) -> String {
    if name == "cost" {
        return "cost (width-weighted stiffness scale) [-]".into();
    }
    let (stem, unit) = [
        ("_mps", "m/s"),
        ("_n", "N"),
        ("_m", "m"),
        ("_s", "s"),
        ("_j", "J"),
        ("_kmh", "km/h"),
    ]
    .iter()
    .find_map(|(s, u)| name.strip_suffix(s).map(|st| (st, *u)))
    .unwrap_or((name, "-"));
    format!("{} [{unit}]", stem.replace('_', " "))
}

fn strs(j: &serde_json::Value, key: &str) -> Vec<String> {
    j.get(key)
        .and_then(|v| v.as_array())
        .map(|a| {
            a.iter()
                .filter_map(|s| s.as_str().map(String::from))
                .collect()
        })
        .unwrap_or_default()
}

fn nums(j: &serde_json::Value, key: &str) -> Vec<f64> {
    j.get(key)
        .and_then(|v| v.as_array())
        .map(|a| a.iter().filter_map(serde_json::Value::as_f64).collect())
        .unwrap_or_default()
}

/// Draws every chart of an optimisation folder into `r`.
pub(crate) fn draw(r: &mut Report, opts: &crate::Options) -> Result<(), ReportError> {
    let jpath = OptimiseFolder::new(&r.dir).optimise_json();
    let j = match tables::json(&jpath) {
        Ok(j) => j,
        Err(e) => {
            r.problem(
                &jpath,
                e,
                &["front", "hypervolume", "front_layouts", "filmstrip"],
            );
            return Ok(());
        }
    };
    let name = j
        .get("name")
        .and_then(|v| v.as_str())
        .unwrap_or("")
        .to_string();
    let objectives = strs(&j, "objectives");
    let compare = tables::json(&OptimiseFolder::new(&r.dir).compare_json()).ok();
    let (ppath, epath) = (
        OptimiseFolder::new(&r.dir).pareto(),
        OptimiseFolder::new(&r.dir).evaluations(),
    );
    match (tables::parquet(&ppath), tables::parquet(&epath)) {
        (Ok(p), Ok(e)) => {
            let fig = front(&p, &e, &objectives, compare.as_ref(), &name);
            r.write(&fig)?;
            let fig = layouts(&p, &objectives, &j, &name);
            r.write(&fig)?;
        }
        (Err(err), _) => r.problem(&ppath, err, &["front", "front_layouts"]),
        (_, Err(err)) => r.problem(&epath, err, &["front"]),
    }
    r.write(&hypervolume(&j, compare.as_ref(), &name))?;
    film(r, &objectives, opts)
}

/// Chart: the front in each pair of objectives.
fn front(
    p: &polars::prelude::DataFrame,
    e: &polars::prelude::DataFrame,
    obj: &[String],
    compare: Option<&serde_json::Value>,
    name: &str,
) -> Figure {
    let feasible = bools(e, "feasible").unwrap_or_default();
    let mut panels = Vec::new();
    for a in 0..obj.len() {
        for b in a + 1..obj.len() {
            let col = |df, k: usize| f64s(df, &obj[k]).unwrap_or_default();
            let (ex, ey) = (col(e, a), col(e, b));
            let pick = |want: bool| -> (Vec<f64>, Vec<f64>) {
                (0..ex.len())
                    .filter(|&i| {
                        feasible.get(i).copied().unwrap_or(false) == want
                            && ex[i].is_finite()
                            && ey[i].is_finite()
                    })
                    .map(|i| (ex[i], ey[i]))
                    .unzip()
            };
            let mut panel = Panel::new(
                format!(
                    "{} against {}",
                    objective_label(&obj[b]),
                    objective_label(&obj[a])
                ),
                objective_label(&obj[a]),
                objective_label(&obj[b]),
            );
            let (ix, iy) = pick(false);
            panel
                .series
                .push(Series::points("infeasible layouts", INFEASIBLE, ix, iy).marker(2));
            let (fx, fy) = pick(true);
            panel
                .series
                .push(Series::points("feasible layouts", GREY, fx, fy).marker(2));
            let mut front: Vec<(f64, f64)> = col(p, a).into_iter().zip(col(p, b)).collect();
            front.sort_by(|u, v| u.0.total_cmp(&v.0));
            let (px, py): (Vec<f64>, Vec<f64>) = front.into_iter().unzip();
            panel
                .series
                .push(Series::line("front (non-dominated feasible)", FRONT, px, py).marker(4));
            if let (Some(c), 2) = (compare, obj.len()) {
                let pts: Vec<Vec<f64>> = c
                    .get("front")
                    .and_then(|v| serde_json::from_value(v.clone()).ok())
                    .unwrap_or_default();
                let (sx, sy): (Vec<f64>, Vec<f64>) = pts.iter().map(|q| (q[0], q[1])).unzip();
                panel.series.push(
                    Series::points("sampled study's front", STUDY, sx, sy)
                        .marker(4)
                        .hollow(),
                );
                let best = nums(c, "best");
                if best.len() == 2 {
                    panel.series.push(
                        Series::points("study's best sample", STUDY, vec![best[0]], vec![best[1]])
                            .marker(8),
                    );
                }
            }
            panels.push(panel);
        }
    }
    let cols = panels.len().min(2);
    Figure {
        stem: "front".into(),
        title: format!("Front of {name}"),
        caption: "The non-dominated feasible layouts of every evaluation (red), over every evaluated layout (grey feasible, pink infeasible); blue: a sampled study's front and its best sample, when given.".into(),
        panels,
        cols,
        panel_w: 700,
        panel_h: 520,
    }
}

/// Chart: hypervolume against evaluations.
fn hypervolume(j: &serde_json::Value, compare: Option<&serde_json::Value>, name: &str) -> Figure {
    let rows = j
        .get("hypervolume")
        .and_then(|v| v.as_array())
        .cloned()
        .unwrap_or_default();
    let (xs, ys): (Vec<f64>, Vec<f64>) = rows
        .iter()
        .filter_map(|r| {
            Some((
                r.get("evaluations")?.as_f64()?,
                r.get("hypervolume")?.as_f64()?,
            ))
        })
        .unzip();
    let reference = nums(j, "reference");
    let units: Vec<String> = strs(j, "objectives")
        .iter()
        .map(|o| {
            let l = objective_label(o);
            l[l.rfind('[').map_or(0, |i| i + 1)..]
                .trim_end_matches(']')
                .to_string()
        })
        .collect();
    let mut panel = Panel::new(
        format!("Hypervolume of the front, reference point {reference:?}"),
        "layouts evaluated [-]",
        format!("hypervolume [{}]", units.join(" x ")),
    );
    let (x0, x1) = (
        xs.first().copied().unwrap_or(0.0),
        xs.last().copied().unwrap_or(1.0),
    );
    panel
        .series
        .push(Series::line("optimiser's front", FRONT, xs, ys).marker(3));
    if let Some(hv) = compare
        .and_then(|c| c.get("hypervolume"))
        .and_then(|v| v.as_f64())
    {
        let n = compare
            .and_then(|c| c.get("layouts"))
            .and_then(|v| v.as_u64())
            .unwrap_or(0);
        let label = format!("sampled study's front ({n} layouts)");
        panel
            .series
            .push(Series::line(label, STUDY, vec![x0, x1], vec![hv, hv]).dashed());
    }
    panel.legend = Some(plotters::prelude::SeriesLabelPosition::LowerRight);
    Figure {
        stem: "hypervolume".into(),
        title: format!("Hypervolume against evaluations ({name})"),
        caption: "The hypervolume of the non-dominated feasible layouts found so far, after each generation, at the reference point of optimise.json; the blue line: a sampled study's front at the same point.".into(),
        panels: vec![panel],
        cols: 1,
        panel_w: 900,
        panel_h: 520,
    }
}

/// The stiffness scales the front's colour map spans (log scale), as the
/// optimiser's factor range of `side-layout-optimise.toml`.
const SCALE_RANGE: (f64, f64) = (0.5, 2.0);

/// At most 12 rows of `n_rows`, evenly along the front (sorted by the first objective).
fn rows_along(n_rows: usize) -> Vec<usize> {
    if n_rows <= 12 {
        (0..n_rows).collect()
    } else {
        (0..12).map(|k| k * (n_rows - 1) / 11).collect()
    }
}

/// Each row's name: its row number and objective values, bottom to top.
fn row_labels(p: &polars::prelude::DataFrame, obj: &[String], rows: &[usize]) -> Vec<String> {
    let values: Vec<Vec<f64>> = obj.iter().map(|o| f64s(p, o).unwrap_or_default()).collect();
    rows.iter()
        .rev()
        .map(|&i| {
            let v: Vec<String> = values
                .iter()
                .map(|c| c.get(i).map_or("-".into(), |x| format!("{x:.3}")))
                .collect();
            format!("row {i}: {}", v.join(" / "))
        })
        .collect()
}

/// Chart: layouts along the front as B's side, zones to scale, coloured by stiffness.
fn layouts(
    p: &polars::prelude::DataFrame,
    obj: &[String],
    j: &serde_json::Value,
    name: &str,
) -> Figure {
    let base_w = nums(j, "base_widths_m");
    let base_s = nums(j, "base_scales");
    let n_rows = p.height();
    let pick = rows_along(n_rows);
    let col = |k: usize, what: &str, base: &[f64]| {
        f64s(p, &format!("car_b.zones.zone.{k}.{what}"))
            .unwrap_or_else(|| vec![base.get(k).copied().unwrap_or(f64::NAN); n_rows])
    };
    let nz = base_w.len();
    let widths: Vec<Vec<f64>> = (0..nz).map(|k| col(k, "width_m", &base_w)).collect();
    let scales: Vec<Vec<f64>> = (0..nz)
        .map(|k| col(k, "stiffness_scale", &base_s))
        .collect();
    let (lo, hi) = (SCALE_RANGE.0.ln(), SCALE_RANGE.1.ln());
    let mut strip = Panel::new(
        format!(
            "Layouts along the front ({})",
            obj.iter()
                .map(|o| objective_label(o))
                .collect::<Vec<_>>()
                .join(" / ")
        ),
        "distance rearward from B1's front edge s [m]",
        "",
    );
    strip.y_categories = Some(row_labels(p, obj, &pick));
    strip.y_range = Some((-0.6, pick.len() as f64 - 0.4));
    strip.y_label_area = 260;
    strip.legend = None;
    let labels = Labels {
        min_width_m: 0.3,
        size: 13,
    };
    for (row, &i) in pick.iter().rev().enumerate() {
        let cells = (0..nz).map(|k| Cell {
            width_m: widths[k][i],
            t: ((scales[k][i].ln() - lo) / (hi - lo)).clamp(0.0, 1.0),
            label: format!("B{} {:.2}", k + 1, scales[k][i]),
        });
        strip::row(&mut strip, row as f64, 0.0, cells, labels);
    }
    strip.weight = 10;
    let (s0, s1) = SCALE_RANGE;
    let mut bar = Panel::colour_bar_at(SCALE_RANGE, "stiffness scale (log) [-]", |s| {
        s0 * (s1 / s0).powf(s as f64 / COLOUR_BAR_STEPS as f64)
    });
    bar.weight = 1;
    Figure {
        stem: "front_layouts".into(),
        title: format!("The front's layouts as B's side ({name})"),
        caption: "Layouts along the front (by the first objective, row numbers of pareto.parquet, objective values in the label): car B's zones to scale, coloured by stiffness scale on a log scale from 0.5 to 2.".into(),
        panels: vec![strip, bar],
        cols: 2,
        panel_w: 700,
        panel_h: 80 + 44 * pick.len().max(3) as u32,
    }
}

/// Chart: the filmstrip of the front's first row, replayed from its scenario file.
fn film(r: &mut Report, obj: &[String], opts: &crate::Options) -> Result<(), ReportError> {
    let dir = OptimiseFolder::new(&r.dir).pareto_scenarios();
    let path = [dir.join("row-0.toml"), dir.join("row-0-level-0.toml")]
        .into_iter()
        .find(|p| p.exists());
    let Some(path) = path else {
        r.notes.push(
            "filmstrip: not drawn, the front has no scenario file (pareto-scenarios/row-0.toml)"
                .into(),
        );
        return Ok(());
    };
    let scene = match replay(&path) {
        Ok(s) => s,
        Err(e) => {
            r.notes.push(format!("filmstrip: {}: {e}", path.display()));
            return Ok(());
        }
    };
    let first = obj
        .first()
        .map_or("the first objective".into(), |o| objective_label(o));
    let label = format!("front row 0 (lowest {first})");
    let title = "Filmstrip of the front's layout with the lowest first objective".to_string();
    let svg = filmstrip::render(&title, &[(label, &scene)], &opts.filmstrip);
    r.write_file(
        "filmstrip.svg",
        svg.as_bytes(),
        &title,
        &format!(
            "Row 0 of pareto.parquet (the lowest {first}), run again from {} with its history, in top view at {} after the first contact, to scale.",
            path.file_name().and_then(|s| s.to_str()).unwrap_or(""),
            times_text(&opts.filmstrip)
        ),
    )
}

/// Runs a scenario file with its history and makes its scene.
fn replay(path: &Path) -> Result<Scene, String> {
    let sc = broadside_scenario::load(path, &[]).map_err(|e| e.to_string())?;
    let model = sc.model().map_err(|e| e.to_string())?;
    let run = broadside_core::simulate(&model, broadside_core::RunOptions { history: true })
        .map_err(|e| e.to_string())?;
    let history =
        broadside_frames::history_frame(&model, &run.history).map_err(|e| e.to_string())?;
    let profile =
        broadside_frames::profile_frame(&model, &run.history).map_err(|e| e.to_string())?;
    let metrics = serde_json::to_value(broadside_frames::metrics::metrics_json(&run.metrics))
        .map_err(|e| e.to_string())?;
    let times = f64s(&history, "t_s").unwrap_or_default();
    let profile = profile
        .as_ref()
        .and_then(|p| crate::topview::read_profile(p, &times, Path::new("profile.parquet")).ok());
    Scene::new(&sc.spec, &history, profile, Events::of(&metrics)).map_err(|e| e.to_string())
}
