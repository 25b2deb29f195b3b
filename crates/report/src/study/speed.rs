//! Chart 7 of a study that varies car A's speed: the deformation at
//! P1..P7 against the impact speed at 20-80 ms (the paper's Fig. 18) and
//! the contour at the end of compression per speed (Fig. 16).

use super::SPEED;
use crate::chart::{Figure, Panel, Series, colormap, zone_colour};
use crate::run::{ZoneInfo, contour_panel};
use crate::tables::{f64s, median, pick};
use broadside_frames::DataFrame;
use plotters::prelude::SeriesLabelPosition;

/// A sweep has at most this many distinct speeds: its panels draw lines
/// through the medians; otherwise every run as a point.
const FEW_SPEEDS: usize = 15;

/// Groups x values: each unique value (when few) or equal-width bins; returns (centre, member rows).
fn groups(x: &[f64], max_unique: usize, bins: usize) -> Vec<(f64, Vec<usize>)> {
    let mut u: Vec<f64> = x.iter().copied().filter(|v| v.is_finite()).collect();
    u.sort_by(|a, b| a.total_cmp(b));
    u.dedup_by(|a, b| (*a - *b).abs() <= 1e-9 * (1.0 + b.abs()));
    if u.len() <= max_unique {
        return u
            .iter()
            .map(|c| {
                (
                    *c,
                    (0..x.len())
                        .filter(|&i| (x[i] - c).abs() <= 1e-9 * (1.0 + c.abs()))
                        .collect(),
                )
            })
            .collect();
    }
    let (lo, hi) = (u[0], u[u.len() - 1]);
    let w = (hi - lo) / bins as f64;
    (0..bins)
        .map(|b| {
            let members = (0..x.len())
                .filter(|&i| {
                    x[i].is_finite() && (((x[i] - lo) / w).floor() as usize).min(bins - 1) == b
                })
                .collect();
            (lo + w * (b as f64 + 0.5), members)
        })
        .filter(|(_, m): &(f64, Vec<usize>)| !m.is_empty())
        .collect()
}

fn zone_count(df: &DataFrame) -> usize {
    (1..=32)
        .take_while(|j| {
            df.column(&format!("b_zone{j}_intrusion_eoc_m")).is_ok()
                || df.column(&format!("b_zone{j}_intrusion_20ms_m")).is_ok()
        })
        .count()
}

/// The runs that ran, by their speed: what every panel of the chart reads.
struct Sweep<'a> {
    df: &'a DataFrame,
    ok: &'a [bool],
    /// Car A's speed of each run that ran [km/h].
    speed: Vec<f64>,
    /// B's zones in runs.parquet.
    nz: usize,
    /// Lines through the medians per speed (few distinct speeds), else points.
    few: bool,
}

impl Sweep<'_> {
    /// Column `b_zone{j+1}_{what}` at the runs that ran.
    fn zone_column(&self, j: usize, what: &str) -> Option<Vec<f64>> {
        Some(pick(
            &f64s(self.df, &format!("b_zone{}_{what}", j + 1))?,
            self.ok,
        ))
    }

    /// The intrusion at each P_j `ms` after the first contact against the speed.
    fn intrusion_panel(&self, ms: u32, zones: Option<&[ZoneInfo]>) -> Panel {
        let zone_name = |j: usize| {
            zones
                .and_then(|z| z.get(j))
                .map(|z| z.short())
                .unwrap_or_else(|| format!("B{}", j + 1))
        };
        let g = groups(&self.speed, FEW_SPEEDS, 8);
        let mut p = Panel::new(
            format!("Intrusion at {} s", ms as f64 / 1e3),
            "impact speed of car A [km/h]",
            "intrusion at P_j [m]",
        );
        for j in 0..self.nz {
            let Some(v) = self.zone_column(j, &format!("intrusion_{ms}ms_m")) else {
                continue;
            };
            let label = format!("P{} ({})", j + 1, zone_name(j));
            if self.few {
                let xs: Vec<f64> = g.iter().map(|(c, _)| *c).collect();
                let ys: Vec<f64> = g
                    .iter()
                    .map(|(_, m)| median(&mut m.iter().map(|&i| v[i]).collect::<Vec<_>>()))
                    .collect();
                p.series
                    .push(Series::line(label, zone_colour(j), xs, ys).marker(3));
            } else {
                p.series
                    .push(Series::points(label, zone_colour(j), self.speed.clone(), v).marker(2));
            }
        }
        p.y_zero = true;
        p.legend = Some(SeriesLabelPosition::UpperLeft);
        p
    }

    /// One contour at the end of compression per speed (group medians), coloured by speed.
    fn contour_panel(&self, zones: Option<&[ZoneInfo]>, hip_u: Option<f64>) -> Panel {
        let gc = groups(&self.speed, 12, 6);
        let (s_lo, s_hi) = gc.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |a, g| {
            (a.0.min(g.0), a.1.max(g.0))
        });
        let cols: Vec<Vec<f64>> = (0..self.nz)
            .map(|j| self.zone_column(j, "intrusion_eoc_m").unwrap_or_default())
            .collect();
        let mut contours = vec![];
        for (c, m) in &gc {
            let ys: Vec<f64> = cols
                .iter()
                .map(|v| {
                    median(
                        &mut m
                            .iter()
                            .filter_map(|&i| v.get(i).copied())
                            .collect::<Vec<_>>(),
                    )
                })
                .collect();
            let t = if s_hi > s_lo {
                (c - s_lo) / (s_hi - s_lo)
            } else {
                0.5
            };
            contours.push((format!("{c:.0} km/h"), colormap(t * 0.9), ys, 2, false));
        }
        let mut cp = contour_panel(&contours, zones, hip_u);
        cp.title = "Contour at the end of compression, per impact speed".into();
        cp.series.retain(|s| !s.name.is_empty());
        cp
    }
}

/// Chart 7: deformation at P1..P7 against impact speed at 20-80 ms (Fig. 18) and the contour per speed (Fig. 16).
pub(super) fn figure(
    df: &DataFrame,
    ok: &[bool],
    zones: Option<&[ZoneInfo]>,
    hip_u: Option<f64>,
    name: &str,
) -> Figure {
    let speed = pick(&f64s(df, SPEED).unwrap_or_default(), ok);
    let mut distinct: Vec<f64> = speed.iter().copied().filter(|v| v.is_finite()).collect();
    distinct.sort_by(|a, b| a.total_cmp(b));
    distinct.dedup();
    let sweep = Sweep {
        df,
        ok,
        nz: zone_count(df),
        few: distinct.len() <= FEW_SPEEDS,
        speed,
    };
    let mut panels: Vec<Panel> = [20, 40, 60, 80]
        .into_iter()
        .map(|ms| sweep.intrusion_panel(ms, zones))
        .collect();
    panels.push(sweep.contour_panel(zones, hip_u));
    let how = if sweep.few {
        "median over the runs at each speed"
    } else {
        "every run"
    };
    Figure {
        stem: "speed".into(),
        title: format!("Deformation of car B against the impact speed{name}"),
        caption: format!(
            "Intrusion at P1..P7 at 0.02-0.08 s against car A's speed ({how}; paper Fig. 18) and the contour per speed (Fig. 16)."
        ),
        panels,
        cols: 3,
        panel_w: 560,
        panel_h: 430,
    }
}
