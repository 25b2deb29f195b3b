//! The filmstrip (`charts/filmstrip.svg`): the top view at fixed times after
//! the first contact, in one row per run, for print: to scale (one scale for
//! every panel, with a scale bar), times in ms.

use crate::scene::Scene;
use crate::view::{View, esc, legend_lines, scale_bar, top_view};
use serde::Serialize;
use std::fmt::Write;
use thiserror::Error;

/// One panel's time.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum StripTime {
    /// This long after the first contact \[ms\].
    AfterContactMs(f64),
    /// The end of contact (`end`).
    EndOfContact,
}

/// The default panels: 0, 10, 20, 40, 80 ms after the first contact and the end of contact.
pub fn default_times() -> Vec<StripTime> {
    let mut v: Vec<StripTime> = [0.0, 10.0, 20.0, 40.0, 80.0]
        .map(StripTime::AfterContactMs)
        .to_vec();
    v.push(StripTime::EndOfContact);
    v
}

/// A filmstrip time list that could not be read.
#[derive(Debug, Error, PartialEq)]
pub enum TimesError {
    /// An item that is neither a time nor `end`.
    #[error(
        "filmstrip times `{text}`: `{item}` is not a time in ms after the first contact (a number >= 0) nor `end`"
    )]
    Item {
        /// The whole list as given.
        text: String,
        /// The item that is not a time.
        item: String,
    },
    /// No item at all.
    #[error("filmstrip times `{text}`: no time given (expected e.g. `0,10,20,40,80,end`)")]
    Empty {
        /// The list as given.
        text: String,
    },
}

/// Parses `0,10,20,40,80,end`: ms after the first contact, `end` for the end of contact.
pub fn parse_times(text: &str) -> Result<Vec<StripTime>, TimesError> {
    let mut v = vec![];
    for item in text.split(',').map(str::trim).filter(|s| !s.is_empty()) {
        if item.eq_ignore_ascii_case("end") {
            v.push(StripTime::EndOfContact);
            continue;
        }
        match item.parse::<f64>() {
            Ok(ms) if ms.is_finite() && ms >= 0.0 => v.push(StripTime::AfterContactMs(ms)),
            _ => {
                return Err(TimesError::Item {
                    text: text.to_string(),
                    item: item.to_string(),
                });
            }
        }
    }
    if v.is_empty() {
        return Err(TimesError::Empty {
            text: text.to_string(),
        });
    }
    Ok(v)
}

/// The history rows of the panels (nearest to each time) and their labels;
/// the end of contact is left out when the contact did not end.
pub fn rows_of(scene: &Scene, times: &[StripTime]) -> Vec<(usize, String)> {
    let t0 = scene.first_contact_s();
    let mut out = vec![];
    for t in times {
        let (target, what) = match t {
            StripTime::AfterContactMs(ms) => (t0 + ms * 1e-3, None),
            StripTime::EndOfContact => match scene.end_of_contact_s() {
                Some(e) => (e, Some("end of contact")),
                None => continue,
            },
        };
        let i = scene.nearest(target);
        // Rounded to whole ms, without a "-0".
        let after = ((scene.frames[i].t_s - t0) * 1e3).round() + 0.0;
        let mut label = match what {
            Some(w) => format!("{w}, +{after:.0} ms"),
            None => format!("+{after:.0} ms"),
        };
        // Past the history's end: the last row, said so.
        if target > scene.frames[i].t_s + 1e-9 && i + 1 == scene.frames.len() {
            label.push_str(" (end of run)");
        }
        out.push((i, label));
    }
    out
}

/// One drawn panel, as the SVG's metadata lists it.
#[derive(Debug, Serialize)]
pub struct PanelInfo {
    /// Row label (`"TZ1"`, `"best layout 17"`).
    pub row: String,
    /// History row.
    pub index: usize,
    /// Its time \[s\].
    pub t_s: f64,
    /// The panel's heading (`"+10 ms"`).
    pub label: String,
    /// Global frame to the panel's pixels.
    pub view: View,
}

const PANEL_W: f64 = 280.0;
const ROW_LABEL_H: f64 = 26.0;
const TITLE_H: f64 = 44.0;
const FOOT_H: f64 = 64.0;

/// The lines under the panels (what the view shows, and the legend of
/// `scene`'s marks), ending at the figure's `height`.
fn footer(scene: Option<&Scene>, height: f64) -> String {
    let mut foot = vec![
        "Top view to scale, global frame (x to the right, y up); times after the first contact [ms].".to_string(),
    ];
    foot.extend(scene.map(legend_lines).unwrap_or_default());
    foot.iter()
        .enumerate()
        .map(|(k, line)| {
            format!(
                "<text x=\"8\" y=\"{:.1}\" font-size=\"11.5\" fill=\"#333\">{}</text>\n",
                height - FOOT_H + 16.0 + 16.0 * k as f64,
                esc(line)
            )
        })
        .collect()
}

/// The filmstrip SVG of one or more runs (one row each, labelled), with
/// its panels' views in `<desc id="broadside-topview">` (JSON).
pub fn render(title: &str, rows: &[(String, &Scene)], times: &[StripTime]) -> String {
    let picked: Vec<Vec<(usize, String)>> = rows.iter().map(|(_, s)| rows_of(s, times)).collect();
    // One scale for all panels: the largest box any panel needs.
    let boxes: Vec<(f64, f64, f64, f64)> = rows
        .iter()
        .zip(&picked)
        .map(|((_, s), p)| s.bounds(&p.iter().map(|x| x.0).collect::<Vec<_>>()))
        .collect();
    let (bw, bh) = boxes.iter().fold((0.5f64, 0.5f64), |a, b| {
        (a.0.max(b.2 - b.0), a.1.max(b.3 - b.1))
    });
    let margin = 0.25; // [m] around the cars
    let scale = (PANEL_W - 16.0) / (bw + 2.0 * margin);
    let panel_h = (scale * (bh + 2.0 * margin) + 40.0).ceil();
    let n_cols = picked.iter().map(Vec::len).max().unwrap_or(1).max(1);
    // Wide enough for the legend's lines with few panels.
    let width = (PANEL_W * n_cols as f64).max(1120.0);
    let row_h = ROW_LABEL_H + panel_h;
    let height = TITLE_H + row_h * rows.len().max(1) as f64 + FOOT_H;
    let mut body = String::new();
    let mut infos = vec![];
    for (r, ((name, scene), picks)) in rows.iter().zip(&picked).enumerate() {
        let top = TITLE_H + r as f64 * row_h;
        let _ = writeln!(
            body,
            "<text x=\"8\" y=\"{:.1}\" font-size=\"15\" font-weight=\"bold\">{}</text>",
            top + 18.0,
            esc(name)
        );
        let arrow_m = 0.35 * bh.min(bw);
        for (k, (i, label)) in picks.iter().enumerate() {
            let left = k as f64 * PANEL_W;
            let ptop = top + ROW_LABEL_H;
            let v = View::centred(boxes[r], scale, left, ptop + 20.0, PANEL_W, panel_h - 40.0);
            let _ = writeln!(
                body,
                "<g class=\"panel\" data-row=\"{r}\" data-index=\"{i}\" data-t-s=\"{:.6}\">\n<rect x=\"{left:.1}\" y=\"{ptop:.1}\" width=\"{PANEL_W:.1}\" height=\"{panel_h:.1}\" fill=\"#ffffff\" stroke=\"#dddddd\"/>\n<text x=\"{:.1}\" y=\"{:.1}\" font-size=\"14\" text-anchor=\"middle\">{}</text>",
                scene.frames[*i].t_s,
                left + 0.5 * PANEL_W,
                ptop + 16.0,
                esc(label)
            );
            // Clip each panel to its frame so a car leaving the box stays in its own panel.
            let _ = writeln!(
                body,
                "<clipPath id=\"clip-{r}-{k}\"><rect x=\"{left:.1}\" y=\"{ptop:.1}\" width=\"{PANEL_W:.1}\" height=\"{panel_h:.1}\"/></clipPath>\n<g clip-path=\"url(#clip-{r}-{k})\">"
            );
            body.push_str(&top_view(scene, *i, &v, arrow_m));
            body.push_str("</g>\n");
            body.push_str(&scale_bar(
                &v,
                left + 12.0,
                ptop + panel_h - 12.0,
                0.4 * PANEL_W,
            ));
            body.push_str("</g>\n");
            infos.push(PanelInfo {
                row: name.clone(),
                index: *i,
                t_s: scene.frames[*i].t_s,
                label: label.clone(),
                view: v,
            });
        }
    }
    let foot = footer(rows.first().map(|(_, s)| *s), height);
    let meta = serde_json::to_string(&infos).unwrap_or_default();
    format!(
        "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{width:.0}\" height=\"{height:.0}\" viewBox=\"0 0 {width:.0} {height:.0}\" font-family=\"sans-serif\">\n<title>{t}</title><desc id=\"broadside-topview\">{}</desc>\n<rect width=\"100%\" height=\"100%\" fill=\"#ffffff\"/>\n<text x=\"{:.1}\" y=\"28\" font-size=\"22\" font-weight=\"bold\" text-anchor=\"middle\">{t}</text>\n{body}{foot}</svg>\n",
        esc(&meta),
        width / 2.0,
        t = esc(title),
    )
}
