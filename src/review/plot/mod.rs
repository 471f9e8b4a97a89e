//! One small plot description and its SVG (plotters' SVG backend, on the [`canvas`] the sim's
//! figures share), for the report's figures.
//!
//! Every series is drawn inside the SVG as a polyline, polygon or circles; legends are written
//! as HTML beside the plot (so no legend box hides a curve, and the SVG holds only data, grid
//! and axes: the browser test counts its data elements). Long series are reduced to the
//! minimum and maximum of each of ~1000 bins of x, so a spike survives the reduction.

use anyhow::{Result, anyhow};
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

pub mod canvas;
mod reduce;

use reduce::{reduce, reduce_band, thin};

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Mark {
    Dot,
    Triangle,
    Cross,
}

#[derive(Debug, Clone)]
pub enum Item {
    /// A polyline; a NaN y breaks it.
    Line {
        name: String,
        color: RGBColor,
        pts: Vec<(f64, f64)>,
    },
    /// A band between two curves (an envelope): `(x, lo, hi)`.
    Band {
        name: String,
        color: RGBColor,
        pts: Vec<(f64, f64, f64)>,
    },
    /// Markers.
    Points {
        name: String,
        color: RGBColor,
        mark: Mark,
        pts: Vec<(f64, f64)>,
    },
    /// A value held until the next one (a state over time).
    Steps {
        name: String,
        color: RGBColor,
        pts: Vec<(f64, f64)>,
    },
    /// Shaded x intervals (turns, faults), behind everything.
    Spans {
        name: String,
        color: RGBColor,
        spans: Vec<(f64, f64)>,
    },
}

impl Item {
    pub fn line(name: impl Into<String>, color: RGBColor, pts: Vec<(f64, f64)>) -> Self {
        Item::Line {
            name: name.into(),
            color,
            pts,
        }
    }
    pub fn band(name: impl Into<String>, color: RGBColor, pts: Vec<(f64, f64, f64)>) -> Self {
        Item::Band {
            name: name.into(),
            color,
            pts,
        }
    }
    pub fn points(
        name: impl Into<String>,
        color: RGBColor,
        mark: Mark,
        pts: Vec<(f64, f64)>,
    ) -> Self {
        Item::Points {
            name: name.into(),
            color,
            mark,
            pts,
        }
    }
    pub fn steps(name: impl Into<String>, color: RGBColor, pts: Vec<(f64, f64)>) -> Self {
        Item::Steps {
            name: name.into(),
            color,
            pts,
        }
    }

    pub fn name(&self) -> &str {
        match self {
            Item::Line { name, .. }
            | Item::Band { name, .. }
            | Item::Points { name, .. }
            | Item::Steps { name, .. }
            | Item::Spans { name, .. } => name,
        }
    }

    pub fn color(&self) -> RGBColor {
        match self {
            Item::Line { color, .. }
            | Item::Band { color, .. }
            | Item::Points { color, .. }
            | Item::Steps { color, .. }
            | Item::Spans { color, .. } => *color,
        }
    }

    /// Whether the item has anything to draw.
    pub fn has_data(&self) -> bool {
        match self {
            Item::Line { pts, .. } | Item::Steps { pts, .. } => {
                pts.iter().filter(|p| p.1.is_finite()).count() >= 1
            }
            Item::Points { pts, .. } => pts.iter().any(|p| p.1.is_finite()),
            Item::Band { pts, .. } => pts.len() >= 2,
            Item::Spans { spans, .. } => !spans.is_empty(),
        }
    }

    /// Whether the item is data (not a shading behind it).
    pub fn is_data(&self) -> bool {
        !matches!(self, Item::Spans { .. })
    }

    fn y_extent(&self) -> (f64, f64) {
        let mut lo = f64::INFINITY;
        let mut hi = f64::NEG_INFINITY;
        let mut take = |v: f64| {
            if v.is_finite() {
                lo = lo.min(v);
                hi = hi.max(v);
            }
        };
        match self {
            Item::Line { pts, .. } | Item::Points { pts, .. } | Item::Steps { pts, .. } => {
                pts.iter().for_each(|p| take(p.1))
            }
            Item::Band { pts, .. } => pts.iter().for_each(|p| {
                take(p.1);
                take(p.2)
            }),
            Item::Spans { .. } => {}
        }
        (lo, hi)
    }

    fn x_extent(&self) -> (f64, f64) {
        let xs: Box<dyn Iterator<Item = f64> + '_> = match self {
            Item::Line { pts, .. } | Item::Points { pts, .. } | Item::Steps { pts, .. } => {
                Box::new(pts.iter().map(|p| p.0))
            }
            Item::Band { pts, .. } => Box::new(pts.iter().map(|p| p.0)),
            Item::Spans { spans, .. } => Box::new(spans.iter().flat_map(|s| [s.0, s.1])),
        };
        xs.filter(|x| x.is_finite())
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), x| {
                (a.min(x), b.max(x))
            })
    }
}

/// A plot: a title, axis names and its items, drawn in order.
#[derive(Debug, Clone)]
pub struct Plot {
    pub id: String,
    pub title: String,
    pub x: String,
    pub y: String,
    pub items: Vec<Item>,
    /// y as log10 (values ≤ 0 are left out), labelled with the values.
    pub y_log: bool,
    /// Fixed y range (else from the data).
    pub y_range: Option<(f64, f64)>,
    /// Labels for integer y values (a state axis: phases), bottom to top.
    pub y_labels: Option<Vec<String>>,
    pub height: u32,
}

pub use canvas::WIDTH;

impl Plot {
    pub fn new(id: &str, title: &str, x: &str, y: &str) -> Self {
        Plot {
            id: id.into(),
            title: title.into(),
            x: x.into(),
            y: y.into(),
            items: Vec::new(),
            y_log: false,
            y_range: None,
            y_labels: None,
            height: 300,
        }
    }

    pub fn item(mut self, i: Item) -> Self {
        self.items.push(i);
        self
    }

    pub fn items(mut self, i: impl IntoIterator<Item = Item>) -> Self {
        self.items.extend(i);
        self
    }

    /// Series with data that the SVG draws as polylines, polygons or circles (crosses are
    /// drawn as plain lines, like the grid, so they are not counted).
    pub fn data_series(&self) -> usize {
        self.items
            .iter()
            .filter(|i| i.is_data() && i.has_data())
            .filter(|i| {
                !matches!(
                    i,
                    Item::Points {
                        mark: Mark::Cross,
                        ..
                    }
                )
            })
            .count()
    }

    fn ty(&self, v: f64) -> f64 {
        if self.y_log {
            if v > 0.0 { v.log10() } else { f64::NAN }
        } else {
            v
        }
    }

    /// The SVG of the plot.
    pub fn svg(&self) -> Result<String> {
        let err = |e: &dyn std::fmt::Display| anyhow!("plot {}: {e}", self.id);
        let items: Vec<Item> = self.items.iter().map(|i| self.prepared(i)).collect();
        let (mut x0, mut x1) = items
            .iter()
            .filter(|i| i.has_data())
            .map(Item::x_extent)
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), (c, d)| {
                (a.min(c), b.max(d))
            });
        if !(x0.is_finite() && x1.is_finite()) {
            (x0, x1) = (0.0, 1.0);
        }
        if x1 <= x0 {
            x1 = x0 + 1.0;
        }
        let (mut y0, mut y1) = match self.y_range {
            Some((a, b)) => (self.ty(a), self.ty(b)),
            None => items
                .iter()
                .filter(|i| i.is_data())
                .map(Item::y_extent)
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), (c, d)| {
                    (a.min(c), b.max(d))
                }),
        };
        if !(y0.is_finite() && y1.is_finite()) {
            (y0, y1) = (0.0, 1.0);
        }
        if y1 - y0 <= 1e-6 * y1.abs().max(y0.abs()).max(1e-300) {
            let d = if y0 == 0.0 { 1.0 } else { y0.abs() * 0.1 };
            (y0, y1) = (y0 - d, y1 + d);
        } else if self.y_range.is_none() {
            let pad = (y1 - y0) * 0.05;
            (y0, y1) = (y0 - pad, y1 + pad);
        }
        canvas::svg(self.height, |root| {
            let mut chart = ChartBuilder::on(root)
                .caption(&self.title, ("sans-serif", 17))
                .margin(8)
                .margin_right(20)
                .x_label_area_size(36)
                .y_label_area_size(78)
                .build_cartesian_2d(x0..x1, y0..y1)
                .map_err(|e| err(&e))?;
            let y_log = self.y_log;
            let labels = self.y_labels.clone();
            let fmt = move |v: &f64| -> String {
                if let Some(l) = &labels {
                    let k = v.round();
                    if (v - k).abs() < 1e-6 && k >= 0.0 && (k as usize) < l.len() {
                        return l[k as usize].clone();
                    }
                    return String::new();
                }
                if y_log {
                    // A decade far below 1 is no 0, which num() makes of it below 1e-12.
                    let x = sig2(10f64.powf(*v));
                    if x < 1e-12 {
                        format!("{x:.1e}")
                    } else {
                        num(x)
                    }
                } else {
                    num(*v)
                }
            };
            let mut mesh = chart.configure_mesh();
            mesh.x_desc(&self.x)
                .y_desc(&self.y)
                .x_label_formatter(&|v| num(*v))
                .y_label_formatter(&fmt)
                .light_line_style(RGBColor(235, 235, 235))
                .bold_line_style(RGBColor(205, 205, 205))
                .label_style(("sans-serif", 12));
            if let Some(l) = &self.y_labels {
                mesh.y_labels(l.len() * 2 + 1);
            }
            mesh.draw().map_err(|e| err(&e))?;
            for it in &items {
                draw(&mut chart, it, (y0, y1)).map_err(|e| err(&e))?;
            }
            if items.iter().all(|i| !i.has_data()) {
                let style = TextStyle::from(("sans-serif", 16).into_font())
                    .pos(Pos::new(HPos::Center, VPos::Center));
                root.draw_text(
                    "no data",
                    &style,
                    ((WIDTH / 2) as i32, (self.height / 2) as i32),
                )
                .map_err(|e| err(&e))?;
            }
            Ok(())
        })
    }

    /// The item in plot coordinates (log y), reduced to at most [`reduce::MAX_POINTS`].
    fn prepared(&self, it: &Item) -> Item {
        let ty = |v: f64| self.ty(v);
        match it.clone() {
            Item::Line { name, color, pts } => Item::Line {
                name,
                color,
                pts: reduce(pts.into_iter().map(|(x, y)| (x, ty(y))).collect()),
            },
            Item::Steps { name, color, pts } => Item::Steps {
                name,
                color,
                pts: thin(pts.into_iter().map(|(x, y)| (x, ty(y))).collect()),
            },
            Item::Points {
                name,
                color,
                mark,
                pts,
            } => Item::Points {
                name,
                color,
                mark,
                pts: thin(pts.into_iter().map(|(x, y)| (x, ty(y))).collect()),
            },
            Item::Band { name, color, pts } => Item::Band {
                name,
                color,
                pts: reduce_band(
                    pts.into_iter()
                        .map(|(x, a, b)| (x, ty(a), ty(b)))
                        .filter(|p| p.1.is_finite() && p.2.is_finite())
                        .collect(),
                ),
            },
            s @ Item::Spans { .. } => s,
        }
    }
}

type Chart<'a, 'b> = ChartContext<
    'a,
    SVGBackend<'b>,
    Cartesian2d<plotters::coord::types::RangedCoordf64, plotters::coord::types::RangedCoordf64>,
>;

fn draw(
    chart: &mut Chart<'_, '_>,
    it: &Item,
    (y0, y1): (f64, f64),
) -> Result<(), DrawingAreaErrorKind<std::io::Error>> {
    let clamp = |y: f64| y.clamp(y0, y1);
    match it {
        Item::Spans { color, spans, .. } => {
            canvas::shade(chart, spans, (y0, y1), color.mix(0.35).filled())?;
        }
        Item::Band { color, pts, .. } => {
            if pts.len() >= 2 {
                let poly: Vec<(f64, f64)> = pts
                    .iter()
                    .map(|p| (p.0, clamp(p.2)))
                    .chain(pts.iter().rev().map(|p| (p.0, clamp(p.1))))
                    .collect();
                chart.draw_series(std::iter::once(Polygon::new(
                    poly,
                    color.mix(0.22).filled(),
                )))?;
            }
        }
        Item::Line { color, pts, .. } => {
            // NaN breaks the line into runs.
            for run in pts.split(|p| !p.1.is_finite()) {
                if run.len() == 1 {
                    chart.draw_series(std::iter::once(Circle::new(
                        (run[0].0, clamp(run[0].1)),
                        2,
                        color.filled(),
                    )))?;
                } else if run.len() > 1 {
                    chart.draw_series(LineSeries::new(
                        run.iter().map(|p| (p.0, clamp(p.1))),
                        color.stroke_width(1),
                    ))?;
                }
            }
        }
        Item::Steps { color, pts, .. } => {
            let mut path = Vec::with_capacity(pts.len() * 2);
            for (i, p) in pts.iter().enumerate() {
                if i > 0 {
                    path.push((p.0, clamp(pts[i - 1].1)));
                }
                path.push((p.0, clamp(p.1)));
            }
            if path.len() == 1 {
                path.push((path[0].0, path[0].1));
            }
            chart.draw_series(LineSeries::new(path, color.stroke_width(2)))?;
        }
        Item::Points {
            color, mark, pts, ..
        } => {
            let c = *color;
            let inside = pts
                .iter()
                .filter(|p| p.1.is_finite())
                .map(|p| (p.0, clamp(p.1)));
            match mark {
                Mark::Dot => {
                    chart.draw_series(inside.map(|p| Circle::new(p, 2, c.filled())))?;
                }
                Mark::Triangle => {
                    chart.draw_series(inside.map(|p| TriangleMarker::new(p, 5, c.filled())))?;
                }
                Mark::Cross => {
                    chart.draw_series(inside.map(|p| Cross::new(p, 4, c.stroke_width(2))))?;
                }
            }
        }
    }
    Ok(())
}

/// A number for an axis label: few digits, no trailing zeros.
pub fn num(v: f64) -> String {
    if v.abs() < 1e-12 {
        return "0".into();
    }
    let a = v.abs();
    if !(1e-3..1e6).contains(&a) {
        return format!("{v:.1e}");
    }
    let s = if a >= 100.0 {
        format!("{v:.0}")
    } else if a >= 1.0 {
        format!("{v:.2}")
    } else {
        format!("{v:.4}")
    };
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        s
    }
}

/// `v` rounded to two significant digits (log-axis labels fall between decades).
fn sig2(v: f64) -> f64 {
    if v == 0.0 || !v.is_finite() {
        return v;
    }
    let e = v.abs().log10().floor() - 1.0;
    let p = 10f64.powf(e);
    (v / p).round() * p
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A log axis down to 1e-15 (a NIS of an innovation near 0) labels its decades as such:
    /// no tick reads 0.
    #[test]
    fn a_log_axis_has_no_zero_tick() {
        let mut p = Plot::new("nis", "NIS", "t (s)", "").item(Item::points(
            "a",
            BLUE,
            Mark::Dot,
            vec![(1.0, 1e-15), (2.0, 10.0)],
        ));
        p.y_log = true;
        let svg = p.svg().unwrap();
        // plotters writes each label as `<text …>\nLABEL\n</text>`; x runs from 1, so a 0
        // can only be a y tick.
        let labels: Vec<&str> = svg
            .split("<text")
            .skip(1)
            .filter_map(|t| Some(t.split_once('>')?.1.split_once("</text>")?.0.trim()))
            .collect();
        assert!(labels.iter().any(|l| l.contains("e-1")), "{labels:?}");
        assert!(!labels.contains(&"0"), "a tick reads 0: {labels:?}");
    }

    #[test]
    fn an_svg_has_its_series_and_no_data_says_so() {
        let p = Plot::new("t", "a plot", "t (s)", "m")
            .item(Item::line("a", BLUE, vec![(0.0, 1.0), (1.0, 2.0)]))
            .item(Item::points("b", RED, Mark::Cross, vec![(0.5, 1.5)]));
        assert_eq!(p.data_series(), 1);
        let svg = p.svg().unwrap();
        assert!(svg.contains("<polyline"), "{svg}");
        let empty = Plot::new("e", "empty", "t", "m").svg().unwrap();
        assert!(empty.contains("no data"));
        assert_eq!(num(0.000_25), "2.5e-4");
        assert_eq!(num(12.5), "12.5");
        assert_eq!(num(1500.0), "1500");
    }
}
