//! The surface every SVG plot of adins is drawn on, the report's [`Plot`](super::Plot)s and the
//! sim's figures (`review::flight::plots`) alike: plotters' SVG backend into a string, a white
//! area [`WIDTH`] wide; and the shaded x intervals (turns, faults) behind a chart's data.

use anyhow::{Result, anyhow};
use plotters::coord::Shift;
use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;

/// Width of every plot (px): the report's page and the sim's files show them at one size.
pub const WIDTH: u32 = 1100;

/// The whole SVG, to draw on.
pub type Area<'a> = DrawingArea<SVGBackend<'a>, Shift>;

/// A plotting error, as the plots report it.
pub fn err<E: std::fmt::Display>(e: E) -> anyhow::Error {
    anyhow!("plot: {e}")
}

/// An SVG [`WIDTH`] × `height`: `draw` draws on the white area, then the document is closed.
pub fn svg(height: u32, draw: impl FnOnce(&Area<'_>) -> Result<()>) -> Result<String> {
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (WIDTH, height)).into_drawing_area();
        root.fill(&WHITE).map_err(err)?;
        draw(&root)?;
        root.present().map_err(err)?;
    }
    Ok(svg)
}

/// Shades the x intervals `spans` over the y range `y0..y1` of a chart (linear or log y),
/// in `style`: drawn first, they lie behind the data.
pub fn shade<DB, Y>(
    chart: &mut ChartContext<'_, DB, Cartesian2d<RangedCoordf64, Y>>,
    spans: &[(f64, f64)],
    (y0, y1): (f64, f64),
    style: ShapeStyle,
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>>
where
    DB: DrawingBackend,
    Y: Ranged<ValueType = f64>,
{
    chart.draw_series(
        spans
            .iter()
            .map(|&(a, b)| Rectangle::new([(a, y0), (b, y1)], style)),
    )?;
    Ok(())
}
