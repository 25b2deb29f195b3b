//! The drawing layer: a figure is a grid of panels, a panel a set of series
//! and shapes in data coordinates. Every chart of the crate goes through
//! [`render`], so fonts, colours, number formats and the embedded axis
//! metadata (what the tests map the SVG back through) are the same everywhere.

mod dash;
mod panel;

use crate::ChartError;
use panel::draw_panel;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, VPos};
use serde::Serialize;
use std::sync::Once;

/// The font plotters measures labels with (DejaVu Sans, embedded: see fonts/LICENSE).
pub const FONT_BYTES: &[u8] = include_bytes!("../../fonts/DejaVuSans.ttf");
const FONT: &str = "sans-serif";

/// One fixed colour per zone of car B, B1..B7 (index from 0), in every chart.
pub const ZONE_COLOURS: [RGBColor; 7] = [
    RGBColor(0x1f, 0x77, 0xb4),
    RGBColor(0xff, 0x7f, 0x0e),
    RGBColor(0x2c, 0xa0, 0x2c),
    RGBColor(0xd6, 0x27, 0x28),
    RGBColor(0x94, 0x67, 0xbd),
    RGBColor(0x8c, 0x56, 0x4b),
    RGBColor(0xe3, 0x77, 0xc2),
];
/// Car A's colour in the kinematics charts.
pub const CAR_A: RGBColor = RGBColor(0x22, 0x22, 0x22);
/// Car B's colour in the kinematics charts.
pub const CAR_B: RGBColor = RGBColor(0x17, 0xbe, 0xcf);
pub const GREY: RGBColor = RGBColor(0x88, 0x88, 0x88);
pub const HIP: RGBColor = RGBColor(0xc0, 0x00, 0x00);

/// Colour of zone `j` of car B (from 0).
pub fn zone_colour(j: usize) -> RGBColor {
    ZONE_COLOURS[j % ZONE_COLOURS.len()]
}

/// `#rrggbb` of a colour (as plotters writes it into the SVG).
pub fn hex(c: RGBColor) -> String {
    format!("#{:02X}{:02X}{:02X}", c.0, c.1, c.2)
}

/// Viridis, sampled: a perceptually uniform colour map for value fields.
pub fn colormap(t: f64) -> RGBColor {
    const V: [(u8, u8, u8); 9] = [
        (68, 1, 84),
        (71, 44, 122),
        (59, 81, 139),
        (44, 113, 142),
        (33, 144, 141),
        (39, 173, 129),
        (92, 200, 99),
        (170, 220, 50),
        (253, 231, 37),
    ];
    let t = if t.is_finite() {
        t.clamp(0.0, 1.0)
    } else {
        0.0
    };
    let s = t * (V.len() - 1) as f64;
    let i = (s.floor() as usize).min(V.len() - 2);
    let f = s - i as f64;
    let l = |a: u8, b: u8| (a as f64 + (b as f64 - a as f64) * f).round() as u8;
    RGBColor(
        l(V[i].0, V[i + 1].0),
        l(V[i].1, V[i + 1].1),
        l(V[i].2, V[i + 1].2),
    )
}

pub(crate) fn init_font() {
    static ONCE: Once = Once::new();
    ONCE.call_once(|| {
        for style in [FontStyle::Normal, FontStyle::Bold] {
            // The bytes are a valid TrueType file shipped in the crate.
            let _ = plotters::style::register_font(FONT, style, FONT_BYTES);
        }
    });
}

/// A line (and/or markers) in data coordinates.
#[derive(Clone)]
pub struct Series {
    /// Legend label; empty: not in the legend.
    pub name: String,
    /// Line and marker colour.
    pub colour: RGBColor,
    /// x of each point, in data units.
    pub xs: Vec<f64>,
    /// y of each point, in data units.
    pub ys: Vec<f64>,
    /// Line width \[px\].
    pub width: u32,
    /// Dashed rather than solid line.
    pub dashed: bool,
    /// Draw the line through the points (false: markers only).
    pub line: bool,
    /// Marker radius \[px\]; 0: none.
    pub marker: u32,
    /// Markers as outlines rather than filled.
    pub hollow: bool,
}

impl Series {
    /// A solid line 2 px wide, no markers.
    pub fn line(name: impl Into<String>, colour: RGBColor, xs: Vec<f64>, ys: Vec<f64>) -> Self {
        Series {
            name: name.into(),
            colour,
            xs,
            ys,
            width: 2,
            dashed: false,
            line: true,
            marker: 0,
            hollow: false,
        }
    }
    /// Filled markers of radius 3 px, no line.
    pub fn points(name: impl Into<String>, colour: RGBColor, xs: Vec<f64>, ys: Vec<f64>) -> Self {
        Series {
            name: name.into(),
            colour,
            xs,
            ys,
            width: 1,
            dashed: false,
            line: false,
            marker: 3,
            hollow: false,
        }
    }
    /// With line width `w` \[px\].
    pub fn width(mut self, w: u32) -> Self {
        self.width = w;
        self
    }
    /// With a dashed line.
    pub fn dashed(mut self) -> Self {
        self.dashed = true;
        self
    }
    /// With markers of radius `r` \[px\] (0: none).
    pub fn marker(mut self, r: u32) -> Self {
        self.marker = r;
        self
    }
    /// With hollow markers.
    pub fn hollow(mut self) -> Self {
        self.hollow = true;
        self
    }
}

/// Anything else drawn in data coordinates.
#[derive(Clone)]
pub enum Shape {
    /// A filled rectangle between two corners.
    Rect {
        /// x of one corner.
        x0: f64,
        /// y of one corner.
        y0: f64,
        /// x of the opposite corner.
        x1: f64,
        /// y of the opposite corner.
        y1: f64,
        /// Fill colour.
        fill: RGBColor,
        /// Outline colour, 1 px; None: no outline.
        stroke: Option<RGBColor>,
    },
    /// A text anchored at a point.
    Text {
        /// x of the anchor.
        x: f64,
        /// y of the anchor.
        y: f64,
        /// The text.
        text: String,
        /// Text colour.
        colour: RGBColor,
        /// Font size \[px\].
        size: u32,
        /// Which side of the text the anchor is on, horizontally.
        h: HPos,
        /// Which side of the text the anchor is on, vertically.
        v: VPos,
    },
    /// A vertical line over the whole y range, labelled at the top.
    VLine {
        /// Where it crosses the x axis.
        x: f64,
        /// Line and label colour.
        colour: RGBColor,
        /// Label at the top; empty: none.
        label: String,
        /// Dashed rather than solid.
        dashed: bool,
    },
    /// A horizontal line over the whole x range, 1 px.
    HLine {
        /// Where it crosses the y axis.
        y: f64,
        /// Line colour.
        colour: RGBColor,
    },
    /// A straight line between two points.
    Segment {
        /// x of the start.
        x0: f64,
        /// y of the start.
        y0: f64,
        /// x of the end.
        x1: f64,
        /// y of the end.
        y1: f64,
        /// Line colour.
        colour: RGBColor,
        /// Line width \[px\].
        width: u32,
    },
}

/// One set of axes.
#[derive(Clone)]
pub struct Panel {
    /// Title above the axes.
    pub title: String,
    /// x axis label, with its unit.
    pub x_label: String,
    /// y axis label, with its unit.
    pub y_label: String,
    /// Lines and markers, drawn in order after the shapes.
    pub series: Vec<Series>,
    /// Rectangles, texts and lines.
    pub shapes: Vec<Shape>,
    /// x axis range in data units; None: the data's, padded 2 %.
    pub x_range: Option<(f64, f64)>,
    /// y axis range in data units; None: the data's, padded 6 %.
    pub y_range: Option<(f64, f64)>,
    /// The automatic y range includes 0.
    pub y_zero: bool,
    /// Where the legend goes; None: no legend.
    pub legend: Option<SeriesLabelPosition>,
    /// Names for integer y values (categorical axis); other ticks unlabelled.
    pub y_categories: Option<Vec<String>>,
    /// Draw x tick labels and vertical grid lines.
    pub x_ticks: bool,
    /// Relative width within its row.
    pub weight: u32,
    /// Width left of the axes for the y labels \[px\].
    pub y_label_area: u32,
}

impl Panel {
    /// Empty axes with a title and axis labels, the legend upper right.
    pub fn new(
        title: impl Into<String>,
        x_label: impl Into<String>,
        y_label: impl Into<String>,
    ) -> Self {
        Panel {
            title: title.into(),
            x_label: x_label.into(),
            y_label: y_label.into(),
            series: vec![],
            shapes: vec![],
            x_range: None,
            y_range: None,
            y_zero: false,
            legend: Some(SeriesLabelPosition::UpperRight),
            y_categories: None,
            x_ticks: true,
            weight: 1,
            y_label_area: 70,
        }
    }

    /// A vertical colour bar of [`colormap`] over `[lo, hi]` in 48 equal
    /// steps, labelled `label` (with its unit), no legend, weight 2.
    pub(crate) fn colour_bar(lo: f64, hi: f64, label: &str) -> Self {
        let n = COLOUR_BAR_STEPS;
        Panel::colour_bar_at((lo, hi), label, |i| lo + (hi - lo) * i as f64 / n as f64)
    }

    /// A vertical colour bar of [`colormap`] over `range`, step `i` of 48
    /// from `edge(i)` to `edge(i + 1)` (a scale other than linear).
    pub(crate) fn colour_bar_at(
        range: (f64, f64),
        label: &str,
        edge: impl Fn(usize) -> f64,
    ) -> Self {
        let mut b = Panel::new("", "", label);
        b.x_ticks = false;
        b.x_range = Some((0.0, 1.0));
        b.y_range = Some(range);
        let n = COLOUR_BAR_STEPS;
        for i in 0..n {
            b.shapes.push(Shape::Rect {
                x0: 0.0,
                y0: edge(i),
                x1: 1.0,
                y1: edge(i + 1),
                fill: colormap((i as f64 + 0.5) / n as f64),
                stroke: None,
            });
        }
        b.legend = None;
        b.weight = 2;
        b
    }
}

/// The steps of a colour bar.
pub(crate) const COLOUR_BAR_STEPS: usize = 48;

/// A chart file: a title and panels laid out `cols` per row.
#[derive(Clone)]
pub struct Figure {
    /// File stem, e.g. `"deformation"` (written as `charts/deformation.svg`).
    pub stem: String,
    /// Title at the top of the figure (and the SVG's `<title>`).
    pub title: String,
    /// One line for the index page.
    pub caption: String,
    /// The panels, row by row.
    pub panels: Vec<Panel>,
    /// Panels per row.
    pub cols: usize,
    /// Width of one panel \[px\] (panels of a row share `cols * panel_w` by weight).
    pub panel_w: u32,
    /// Height of one panel row \[px\].
    pub panel_h: u32,
}

/// What the tests read back: each panel's axes and how they map to pixels.
#[derive(Debug, Serialize)]
pub struct PanelMeta {
    /// The panel's title.
    pub title: String,
    /// Its x axis label.
    pub x_label: String,
    /// Its y axis label.
    pub y_label: String,
    /// The x range drawn, in data units.
    pub x_range: [f64; 2],
    /// The y range drawn, in data units.
    pub y_range: [f64; 2],
    /// Pixel x of `x_range[0]`, `x_range[1]`.
    pub px: [i32; 2],
    /// Pixel y of `y_range[0]`, `y_range[1]`.
    pub py: [i32; 2],
    /// Legend labels, in order (empty without a legend).
    pub series: Vec<String>,
}

#[derive(Debug, Serialize)]
struct FigureMeta<'a> {
    title: &'a str,
    width: u32,
    height: u32,
    panels: Vec<PanelMeta>,
}

/// Plotters' error as a [`ChartError::Draw`] of the chart `chart`.
fn de<E: std::fmt::Display>(chart: &str) -> impl Fn(E) -> ChartError + '_ {
    move |e| ChartError::Draw {
        chart: chart.to_string(),
        message: e.to_string(),
    }
}

fn xml_escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// Draws a figure into an SVG document (with `<title>` and the axis metadata in `<desc id="broadside-axes">`).
pub fn render(fig: &Figure) -> Result<String, ChartError> {
    init_font();
    let cols = fig.cols.max(1);
    let rows = fig.panels.len().div_ceil(cols).max(1);
    let title_h = 40;
    let (w, h) = (
        fig.panel_w * cols as u32,
        fig.panel_h * rows as u32 + title_h,
    );
    let mut svg = String::new();
    let mut metas = vec![];
    {
        let root = SVGBackend::with_string(&mut svg, (w, h)).into_drawing_area();
        root.fill(&WHITE).map_err(de(&fig.stem))?;
        let body = root
            .titled(&fig.title, (FONT, 24).into_font().style(FontStyle::Bold))
            .map_err(de(&fig.stem))?;
        let row_areas = body.split_evenly((rows, 1));
        for (r, row) in row_areas.iter().enumerate() {
            let panels: Vec<&Panel> = fig.panels.iter().skip(r * cols).take(cols).collect();
            if panels.is_empty() {
                continue;
            }
            let total: u32 =
                panels.iter().map(|p| p.weight.max(1)).sum::<u32>() + (cols - panels.len()) as u32;
            let mut breaks = vec![];
            let mut acc = 0;
            for p in &panels[..panels.len() - 1] {
                acc += p.weight.max(1);
                breaks.push((w as u64 * acc as u64 / total as u64) as i32);
            }
            if panels.len() < cols {
                acc += panels.last().map(|p| p.weight.max(1)).unwrap_or(1);
                breaks.push((w as u64 * acc as u64 / total as u64) as i32);
            }
            let cells = row.split_by_breakpoints(breaks, Vec::<i32>::new());
            for (p, cell) in panels.iter().zip(cells.iter()) {
                metas.push(draw_panel(cell, p, &fig.stem)?);
            }
        }
        root.present().map_err(de(&fig.stem))?;
    }
    let meta = serde_json::to_string(&FigureMeta {
        title: &fig.title,
        width: w,
        height: h,
        panels: metas,
    })
    .map_err(|source| ChartError::Meta {
        chart: fig.stem.clone(),
        source,
    })?;
    let head = format!(
        "<title>{}</title><desc id=\"broadside-axes\">{}</desc>",
        xml_escape(&fig.title),
        xml_escape(&meta)
    );
    if let Some(i) = svg
        .find("<svg")
        .and_then(|i| svg[i..].find('>').map(|j| i + j + 1))
    {
        svg.insert_str(i, &head);
    }
    Ok(svg)
}
