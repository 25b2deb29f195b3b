//! A layout drawn as a row of car B's zones: each zone a cell of its width
//! (to scale along the side), coloured by its stiffness on [`colormap`],
//! named when wide enough. The ranking and the optimiser's front draw
//! their layouts this way.

use crate::chart::{Panel, Shape, colormap};
use plotters::prelude::RGBColor;
use plotters::style::text_anchor::{HPos, VPos};

/// One zone of a layout's row.
pub(crate) struct Cell {
    /// The zone's width along the side \[m\].
    pub width_m: f64,
    /// Its place on the colour map (0-1; outside is clamped by it).
    pub t: f64,
    /// Its name in the cell.
    pub label: String,
}

/// How a row's cells are named.
#[derive(Clone, Copy)]
pub(crate) struct Labels {
    /// Cells narrower than this are left unnamed \[m\].
    pub min_width_m: f64,
    /// Font size \[px\].
    pub size: u32,
}

/// Draws `cells` side by side into `strip` at category row `y` from `start`
/// along the side; returns where the last cell ends.
pub(crate) fn row(
    strip: &mut Panel,
    y: f64,
    start: f64,
    cells: impl IntoIterator<Item = Cell>,
    labels: Labels,
) -> f64 {
    let mut u = start;
    for c in cells {
        let w = c.width_m;
        strip.shapes.push(Shape::Rect {
            x0: u,
            y0: y - 0.38,
            x1: u + w,
            y1: y + 0.38,
            fill: colormap(c.t),
            stroke: Some(RGBColor(255, 255, 255)),
        });
        if w >= labels.min_width_m {
            // Dark text on the light end of the map, light on the dark.
            let colour = if c.t > 0.6 {
                RGBColor(0, 0, 0)
            } else {
                RGBColor(255, 255, 255)
            };
            strip.shapes.push(Shape::Text {
                x: u + w / 2.0,
                y,
                text: c.label,
                colour,
                size: labels.size,
                h: HPos::Center,
                v: VPos::Center,
            });
        }
        u += w;
    }
    u
}
