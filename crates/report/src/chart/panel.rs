//! One panel drawn into its cell: the axes' extent, the mesh with its tick
//! labels, the shapes, the series with their legend entries, and the
//! [`PanelMeta`] that maps the drawing back to data.

use super::{FONT, Panel, PanelMeta, Series, Shape, de};
use crate::ChartError;
use plotters::coord::Shift;
use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

/// Decimals that show the ticks of a span without noise.
fn decimals(span: f64) -> usize {
    if !(span.is_finite() && span > 0.0) {
        return 2;
    }
    let step = span / 8.0;
    (-(step.log10().floor()) as i64).clamp(0, 6) as usize
}

fn fmt_num(v: f64, dec: usize) -> String {
    let s = format!("{v:.dec$}");
    if s.starts_with('-') && s[1..].chars().all(|c| c == '0' || c == '.') {
        s[1..].to_string()
    } else {
        s
    }
}

fn auto_range(vals: impl Iterator<Item = f64>, zero: bool, pad: f64) -> (f64, f64) {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for v in vals.filter(|v| v.is_finite()) {
        lo = lo.min(v);
        hi = hi.max(v);
    }
    if !lo.is_finite() {
        return (0.0, 1.0);
    }
    if zero {
        lo = lo.min(0.0);
        hi = hi.max(0.0);
    }
    if hi - lo < 1e-12 * (1.0 + hi.abs()) {
        let d = if hi.abs() > 0.0 { hi.abs() * 0.1 } else { 1.0 };
        return (lo - d, hi + d);
    }
    let d = (hi - lo) * pad;
    (lo - d, hi + d)
}

fn shape_xy(s: &Shape) -> Vec<(f64, f64)> {
    match s {
        Shape::Rect { x0, y0, x1, y1, .. } | Shape::Segment { x0, y0, x1, y1, .. } => {
            vec![(*x0, *y0), (*x1, *y1)]
        }
        Shape::Text { x, y, .. } => vec![(*x, *y)],
        Shape::VLine { x, .. } => vec![(*x, f64::NAN)],
        Shape::HLine { y, .. } => vec![(f64::NAN, *y)],
    }
}

/// The data ranges a panel's axes span.
#[derive(Clone, Copy)]
struct Extent {
    x0: f64,
    x1: f64,
    y0: f64,
    y1: f64,
}

impl Extent {
    /// The panel's own ranges, else its series' and shapes' (x padded 2 %,
    /// y 6 %, with 0 when the panel asks for it).
    fn of(p: &Panel) -> Self {
        let xs = p.series.iter().flat_map(|s| s.xs.iter().copied()).chain(
            p.shapes
                .iter()
                .flat_map(|s| shape_xy(s).into_iter().map(|v| v.0)),
        );
        let (x0, x1) = p.x_range.unwrap_or_else(|| auto_range(xs, false, 0.02));
        let ys = p.series.iter().flat_map(|s| s.ys.iter().copied()).chain(
            p.shapes
                .iter()
                .flat_map(|s| shape_xy(s).into_iter().map(|v| v.1)),
        );
        let (y0, y1) = p.y_range.unwrap_or_else(|| auto_range(ys, p.y_zero, 0.06));
        Extent { x0, x1, y0, y1 }
    }
}

/// The axes plotters draws a panel on.
type Axes<'a, 'b> = ChartContext<'a, SVGBackend<'b>, Cartesian2d<RangedCoordf64, RangedCoordf64>>;

/// A marker's style: an outline or filled.
fn marker_style(c: RGBColor, hollow: bool) -> ShapeStyle {
    if hollow {
        c.stroke_width(1)
    } else {
        c.filled()
    }
}

/// One panel being drawn: its cell, its axes, their extent, and the
/// chart's name for the errors.
struct PanelDraw<'a, 'b> {
    area: &'a DrawingArea<SVGBackend<'b>, Shift>,
    chart: Axes<'a, 'b>,
    ext: Extent,
    name: &'a str,
}

impl<'a, 'b> PanelDraw<'a, 'b> {
    /// The panel's title, label areas and axes in `area`.
    fn new(
        area: &'a DrawingArea<SVGBackend<'b>, Shift>,
        p: &Panel,
        name: &'a str,
    ) -> Result<Self, ChartError> {
        let ext = Extent::of(p);
        let chart = ChartBuilder::on(area)
            .caption(&p.title, (FONT, 18))
            .margin(8)
            .margin_right(16)
            .x_label_area_size(if p.x_label.is_empty() && !p.x_ticks {
                8
            } else {
                48
            })
            .y_label_area_size(p.y_label_area)
            .build_cartesian_2d(ext.x0..ext.x1, ext.y0..ext.y1)
            .map_err(de(name))?;
        Ok(PanelDraw {
            area,
            chart,
            ext,
            name,
        })
    }

    /// The grid, the tick labels (numbers, or the y categories' names) and
    /// the axis labels.
    fn mesh(&mut self, p: &Panel) -> Result<(), ChartError> {
        let e = self.ext;
        let (dx, dy) = (decimals(e.x1 - e.x0), decimals(e.y1 - e.y0));
        let fx = |v: &f64| fmt_num(*v, dx);
        let cats = p.y_categories.clone();
        let fy = move |v: &f64| match &cats {
            Some(c) => {
                let r = v.round();
                if (v - r).abs() < 1e-6 && r >= 0.0 && (r as usize) < c.len() {
                    c[r as usize].clone()
                } else {
                    String::new()
                }
            }
            None => fmt_num(*v, dy),
        };
        let mut mesh = self.chart.configure_mesh();
        mesh.x_desc(&p.x_label)
            .y_desc(&p.y_label)
            .x_label_formatter(&fx)
            .y_label_formatter(&fy)
            .label_style((FONT, 15))
            .axis_desc_style((FONT, 16))
            .bold_line_style(RGBColor(225, 225, 225))
            .light_line_style(RGBColor(245, 245, 245))
            .x_labels(7)
            .y_labels(match &p.y_categories {
                Some(c) => 2 * c.len() + 2,
                None => 7,
            });
        if !p.x_ticks {
            mesh.disable_x_mesh().x_labels(0);
        }
        if p.y_categories.is_some() {
            mesh.disable_y_mesh();
        }
        mesh.draw().map_err(de(self.name))
    }

    fn shape(&mut self, s: &Shape) -> Result<(), ChartError> {
        let name = self.name;
        let c = &mut self.chart;
        match s {
            Shape::Rect {
                x0,
                y0,
                x1,
                y1,
                fill,
                stroke,
            } => {
                let corners = [(*x0, *y0), (*x1, *y1)];
                c.draw_series(std::iter::once(Rectangle::new(corners, fill.filled())))
                    .map_err(de(name))?;
                if let Some(s) = stroke {
                    c.draw_series(std::iter::once(Rectangle::new(corners, s.stroke_width(1))))
                        .map_err(de(name))?;
                }
            }
            Shape::HLine { y, colour } => {
                let pts = [(self.ext.x0, *y), (self.ext.x1, *y)];
                c.draw_series(LineSeries::new(pts, colour.stroke_width(1)))
                    .map_err(de(name))?;
            }
            Shape::VLine {
                x,
                colour,
                label,
                dashed,
            } => self.vline(*x, *colour, label, *dashed)?,
            Shape::Segment {
                x0,
                y0,
                x1,
                y1,
                colour,
                width,
            } => {
                let pts = [(*x0, *y0), (*x1, *y1)];
                c.draw_series(LineSeries::new(pts, colour.stroke_width(*width)))
                    .map_err(de(name))?;
            }
            Shape::Text {
                x,
                y,
                text,
                colour,
                size,
                h,
                v,
            } => {
                let style = TextStyle::from((FONT, *size).into_font())
                    .color(colour)
                    .pos(Pos::new(*h, *v));
                c.draw_series(std::iter::once(Text::new(text.clone(), (*x, *y), style)))
                    .map_err(de(name))?;
            }
        }
        Ok(())
    }

    /// A vertical line over the y range, its label (if any) at the top.
    fn vline(
        &mut self,
        x: f64,
        colour: RGBColor,
        label: &str,
        dashed: bool,
    ) -> Result<(), ChartError> {
        let pts = [(x, self.ext.y0), (x, self.ext.y1)];
        let style = colour.stroke_width(1);
        if dashed {
            self.chart
                .draw_series(DashedLineSeries::new(pts, 5, 4, style))
                .map_err(de(self.name))?;
        } else {
            self.chart
                .draw_series(LineSeries::new(pts, style))
                .map_err(de(self.name))?;
        }
        if label.is_empty() {
            return Ok(());
        }
        let style = TextStyle::from((FONT, 15).into_font()).color(&colour);
        // Keep the label inside the plot: put it left of the line near the right edge.
        let px = self.chart.backend_coord(&(x, self.ext.y1)).0;
        let right = self.chart.backend_coord(&(self.ext.x1, self.ext.y1)).0;
        let w = self
            .area
            .estimate_text_size(label, &style)
            .map(|s| s.0 as i32)
            .unwrap_or(100);
        let (anchor, off) = if px + 6 + w > right {
            (HPos::Right, -4)
        } else {
            (HPos::Left, 4)
        };
        let style = style.pos(Pos::new(anchor, VPos::Top));
        self.chart
            .draw_series(std::iter::once(
                EmptyElement::at((x, self.ext.y1)) + Text::new(label.to_string(), (off, 4), style),
            ))
            .map_err(de(self.name))?;
        Ok(())
    }

    /// A series' line and markers; whether it went into the legend.
    fn series(&mut self, s: &Series) -> Result<bool, ChartError> {
        let pts: Vec<(f64, f64)> =
            s.xs.iter()
                .copied()
                .zip(s.ys.iter().copied())
                .filter(|(x, y)| x.is_finite() && y.is_finite())
                .collect();
        let mut labelled = false;
        if s.line && pts.len() > 1 {
            labelled = self.line(s, &pts)?;
        }
        if s.marker > 0 {
            labelled |= self.markers(s, &pts, !labelled)?;
        }
        Ok(labelled)
    }

    /// The data units per pixel of the x and the y axis.
    fn per_px(&self) -> (f64, f64) {
        let (xr, yr) = self.chart.plotting_area().get_pixel_range();
        let e = &self.ext;
        (
            (e.x1 - e.x0) / f64::from((xr.end - xr.start).max(1)),
            (e.y1 - e.y0) / f64::from((yr.end - yr.start).max(1)),
        )
    }

    /// The line through `pts`, in the legend as a short line if named.
    fn line(&mut self, s: &Series, pts: &[(f64, f64)]) -> Result<bool, ChartError> {
        let (c, w) = (s.colour, s.width);
        let style = c.stroke_width(w);
        let ann = if s.dashed {
            let dashes = super::dash::dashes(pts, self.per_px(), 6.0, 4.0);
            self.chart
                .draw_series(dashes.into_iter().map(|d| PathElement::new(d, style)))
                .map_err(de(self.name))?
        } else {
            self.chart
                .draw_series(LineSeries::new(pts.to_vec(), style))
                .map_err(de(self.name))?
        };
        if s.name.is_empty() {
            return Ok(false);
        }
        ann.label(&s.name)
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], c.stroke_width(w)));
        Ok(true)
    }

    /// The markers at `pts`, in the legend as one marker if named and `label`.
    fn markers(&mut self, s: &Series, pts: &[(f64, f64)], label: bool) -> Result<bool, ChartError> {
        let (c, r, hollow) = (s.colour, s.marker, s.hollow);
        let ann = self
            .chart
            .draw_series(
                pts.iter()
                    .map(|p| Circle::new(*p, r, marker_style(c, hollow))),
            )
            .map_err(de(self.name))?;
        if s.name.is_empty() || !label {
            return Ok(false);
        }
        ann.label(&s.name)
            .legend(move |(x, y)| Circle::new((x + 9, y), r, marker_style(c, hollow)));
        Ok(true)
    }

    /// The legend box, where the panel wants it.
    fn legend(&mut self, pos: SeriesLabelPosition) -> Result<(), ChartError> {
        self.chart
            .configure_series_labels()
            .position(pos)
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK.mix(0.3))
            .label_font((FONT, 15))
            .draw()
            .map_err(de(self.name))
    }

    /// What the tests read back of the panel drawn.
    fn meta(&self, p: &Panel, named: Vec<String>) -> PanelMeta {
        let e = self.ext;
        let a = self.chart.backend_coord(&(e.x0, e.y0));
        let b = self.chart.backend_coord(&(e.x1, e.y1));
        PanelMeta {
            title: p.title.clone(),
            x_label: p.x_label.clone(),
            y_label: p.y_label.clone(),
            x_range: [e.x0, e.x1],
            y_range: [e.y0, e.y1],
            px: [a.0, b.0],
            py: [a.1, b.1],
            series: if p.legend.is_some() { named } else { vec![] },
        }
    }
}

/// Draws panel `p` of the chart `chart_name` into `area`: the mesh, then
/// the shapes, then the series and the legend.
pub(super) fn draw_panel(
    area: &DrawingArea<SVGBackend, Shift>,
    p: &Panel,
    chart_name: &str,
) -> Result<PanelMeta, ChartError> {
    let mut d = PanelDraw::new(area, p, chart_name)?;
    d.mesh(p)?;
    for s in &p.shapes {
        d.shape(s)?;
    }
    let mut named = vec![];
    for s in &p.series {
        if d.series(s)? {
            named.push(s.name.clone());
        }
    }
    if let (Some(pos), false) = (p.legend.clone(), named.is_empty()) {
        d.legend(pos)?;
    }
    Ok(d.meta(p, named))
}
