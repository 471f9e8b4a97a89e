//! One small plot description and its SVG (plotters' SVG backend), for the report's figures.
//!
//! Every series is drawn inside the SVG as a polyline, polygon or circles; legends are written
//! as HTML beside the plot (so no legend box hides a curve, and the SVG holds only data, grid
//! and axes: the browser test counts its data elements). Long series are reduced to the
//! minimum and maximum of each of ~1000 bins of x, so a spike survives the reduction.

use anyhow::{Result, anyhow};
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

/// Most points of a series drawn (beyond: min/max per bin).
const MAX_POINTS: usize = 2000;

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

pub const WIDTH: u32 = 1100;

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
        let mut svg = String::new();
        {
            let root = SVGBackend::with_string(&mut svg, (WIDTH, self.height)).into_drawing_area();
            root.fill(&WHITE).map_err(|e| err(&e))?;
            let mut chart = ChartBuilder::on(&root)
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
                    num(sig2(10f64.powf(*v)))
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
            root.present().map_err(|e| err(&e))?;
        }
        Ok(svg)
    }

    /// The item in plot coordinates (log y), reduced to at most [`MAX_POINTS`].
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
            chart.draw_series(
                spans
                    .iter()
                    .map(|&(a, b)| Rectangle::new([(a, y0), (b, y1)], color.mix(0.35).filled())),
            )?;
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

/// The bin of `x` among `bins` over `[x0, x1]`.
fn bin_of(x: f64, x0: f64, x1: f64, bins: usize) -> usize {
    (((x - x0) / (x1 - x0) * bins as f64) as usize).min(bins - 1)
}

fn x_range<T>(pts: &[T], x: impl Fn(&T) -> f64) -> (f64, f64) {
    pts.iter()
        .map(&x)
        .filter(|v| v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
            (a.min(v), b.max(v))
        })
}

/// A line reduced to the min and max of each bin (in x order within the bin); NaN gaps kept.
fn reduce(pts: Vec<(f64, f64)>) -> Vec<(f64, f64)> {
    if pts.len() <= MAX_POINTS {
        return pts;
    }
    let bins = MAX_POINTS / 2;
    let (x0, x1) = x_range(&pts, |p| p.0);
    if x1 <= x0 {
        return thin(pts);
    }
    let mut out = Vec::with_capacity(MAX_POINTS + 16);
    // The open bin: its index, its lowest and highest point, and whether a gap fell in it.
    type Bin = (usize, (f64, f64), (f64, f64), bool);
    let mut cur: Option<Bin> = None;
    let flush = |out: &mut Vec<(f64, f64)>, c: Option<Bin>| {
        if let Some((_, lo, hi, gap)) = c {
            let (a, b) = if lo.0 <= hi.0 { (lo, hi) } else { (hi, lo) };
            out.push(a);
            if b != a {
                out.push(b);
            }
            if gap {
                out.push((b.0, f64::NAN));
            }
        }
    };
    for p in pts {
        if !p.0.is_finite() {
            continue;
        }
        let b = bin_of(p.0, x0, x1, bins);
        if cur.is_some_and(|c| c.0 != b) {
            flush(&mut out, cur.take());
        }
        if !p.1.is_finite() {
            match cur.as_mut() {
                Some(c) => c.3 = true,
                // A gap that opens a bin breaks the line before the bin's points.
                None => out.push((p.0, f64::NAN)),
            }
            continue;
        }
        match cur.as_mut() {
            None => cur = Some((b, p, p, false)),
            Some(c) => {
                if p.1 < c.1.1 {
                    c.1 = p;
                }
                if p.1 > c.2.1 {
                    c.2 = p;
                }
            }
        }
    }
    flush(&mut out, cur);
    out
}

/// A band reduced to the lowest low and highest high of each bin.
fn reduce_band(pts: Vec<(f64, f64, f64)>) -> Vec<(f64, f64, f64)> {
    if pts.len() <= MAX_POINTS {
        return pts;
    }
    let bins = MAX_POINTS / 2;
    let (x0, x1) = x_range(&pts, |p| p.0);
    if x1 <= x0 {
        return thin(pts);
    }
    let mut out: Vec<(f64, f64, f64)> = Vec::with_capacity(bins);
    let mut last_bin = usize::MAX;
    for p in pts {
        let b = bin_of(p.0, x0, x1, bins);
        if b == last_bin
            && let Some(o) = out.last_mut()
        {
            o.1 = o.1.min(p.1);
            o.2 = o.2.max(p.2);
        } else {
            out.push(p);
            last_bin = b;
        }
    }
    out
}

/// Every k-th point, so at most [`MAX_POINTS`] are drawn (markers, steps).
fn thin<T: Copy>(pts: Vec<T>) -> Vec<T> {
    if pts.len() <= MAX_POINTS {
        return pts;
    }
    let k = pts.len().div_ceil(MAX_POINTS);
    pts.into_iter().step_by(k).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reduction_keeps_spikes_and_gaps() {
        let mut pts: Vec<(f64, f64)> = (0..100_000).map(|i| (i as f64, 0.0)).collect();
        pts[54_321].1 = 7.0;
        pts[70_000].1 = f64::NAN;
        let r = reduce(pts);
        assert!(r.len() <= MAX_POINTS + 16, "{}", r.len());
        assert!(r.iter().any(|p| p.1 == 7.0));
        assert!(r.iter().any(|p| p.1.is_nan()));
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
