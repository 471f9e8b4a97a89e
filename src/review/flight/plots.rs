//! SVG plots of `adins sim`, the paper's figures drawn over ours so the comparison is seen:
//! the position error (Fig. 3, with the paper's 10 and 2.79 nmi/h as rate lines), the attitude
//! and drift σ histories (one panel per axis on its own scale, Tables 2 and 3 as points), and
//! the Monte Carlo NEES of each state group against its bounds. The position error and the NEES
//! span decades, so their y axes are logarithmic; legends sit beside the plot area, never over
//! a curve.
//!
//! They are drawn on the canvas the report's plots are drawn on ([`canvas`]: the SVG surface,
//! its width, the shaded turns), with panels, log axes and legends of their own: a file here
//! stands alone, where the report's page writes its legends in HTML.

use crate::nav::params::si;
use crate::nav::state::{EPS_ID, PHI_ID, StateVec};
use crate::review::plot::canvas::{self, WIDTH as W, err};
use crate::sim::flight::FlightResult;
use crate::sim::monte_carlo::Accumulator;
use crate::sim::report::{PAPER_RATES, PAPER_TABLE2, PAPER_TABLE3, chi2_quantile};
use anyhow::Result;
use plotters::coord::Shift;
use plotters::prelude::*;

pub enum Kind {
    Attitude,
    Drift,
}

const LEGEND_W: u32 = 260;
const TURN: RGBColor = RGBColor(255, 220, 150);

/// A named series: legend text, how it is drawn, its points.
type Series = (String, Mark, Vec<(f64, f64)>);

/// What a σ-history plot shows: title, unit, first state, conversion from SI, the paper's
/// table, axis names.
type HistorySpec = (
    &'static str,
    &'static str,
    usize,
    fn(f64) -> f64,
    &'static [(u32, [f64; 3])],
    [&'static str; 3],
);

/// How a legend entry is drawn.
#[derive(Clone, Copy)]
enum Mark {
    Line(RGBColor),
    Dashed(RGBColor),
    Point(RGBColor),
    Band(RGBColor),
}

/// A legend in its own area beside the chart.
fn side_legend<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    entries: &[(String, Mark)],
) -> Result<()> {
    let font = ("sans-serif", 14).into_font();
    for (i, (name, mark)) in entries.iter().enumerate() {
        let y = 30 + 20 * i as i32;
        match *mark {
            Mark::Line(c) => area
                .draw(&PathElement::new([(5, y), (30, y)], c.stroke_width(2)))
                .map_err(err)?,
            Mark::Dashed(c) => {
                for x in [5, 15, 25] {
                    area.draw(&PathElement::new([(x, y), (x + 6, y)], c.stroke_width(2)))
                        .map_err(err)?;
                }
            }
            Mark::Point(c) => area
                .draw(&Circle::new((17, y), 4, c.filled()))
                .map_err(err)?,
            Mark::Band(c) => area
                .draw(&Rectangle::new([(5, y - 6), (30, y + 6)], c.filled()))
                .map_err(err)?,
        }
        area.draw(&Text::new(name.clone(), (38, y - 7), font.clone()))
            .map_err(err)?;
    }
    Ok(())
}

/// The range of a log axis that holds every positive value, padded.
fn log_range(values: impl Iterator<Item = f64>, floor: f64) -> std::ops::Range<f64> {
    let (lo, hi) = values
        .filter(|v| v.is_finite() && *v > 0.0)
        .fold((f64::INFINITY, 0.0f64), |(a, b), v| (a.min(v), b.max(v)));
    if !hi.is_finite() || hi <= 0.0 {
        return floor..1.0;
    }
    (lo.max(floor) * 0.7)..(hi * 1.5)
}

pub fn position_error(
    f: &FlightResult,
    pure: &[(f64, StateVec, f64)],
    turns: &[(f64, f64)],
) -> Result<String> {
    let nmi = 1852.0;
    let t_end = f.duration_s;
    let paper_pure: Vec<(f64, f64)> = (1..=200)
        .map(|i| t_end * i as f64 / 200.0)
        .map(|t| (t, PAPER_RATES.0 * t / 3600.0))
        .collect();
    let paper_int: Vec<(f64, f64)> = paper_pure
        .iter()
        .map(|&(t, _)| (t, PAPER_RATES.1 * t / 3600.0))
        .collect();
    let series: Vec<Series> = vec![
        (
            "pure INS 1σ (covariance)".into(),
            Mark::Line(RED),
            pure.iter().map(|p| (p.0, p.2 / nmi)).collect(),
        ),
        (
            "pure INS, this flight".into(),
            Mark::Line(RGBColor(255, 150, 150)),
            f.records
                .iter()
                .map(|r| (r.t, r.pure_true_horizontal_m / nmi))
                .collect(),
        ),
        (
            "integrated 1σ (filter)".into(),
            Mark::Line(BLUE),
            f.records
                .iter()
                .map(|r| (r.t, r.sigma_horizontal_m / nmi))
                .collect(),
        ),
        (
            "integrated, this flight".into(),
            Mark::Line(RGBColor(110, 170, 255)),
            f.records
                .iter()
                .map(|r| (r.t, r.true_horizontal_m / nmi))
                .collect(),
        ),
        (
            format!("paper Fig. 3: pure INS {} nmi/h", PAPER_RATES.0),
            Mark::Dashed(RGBColor(120, 0, 0)),
            paper_pure,
        ),
        (
            format!("paper Fig. 3: integrated {} nmi/h", PAPER_RATES.1),
            Mark::Dashed(RGBColor(0, 0, 120)),
            paper_int,
        ),
    ];
    let y = log_range(series.iter().flat_map(|s| s.2.iter().map(|p| p.1)), 1e-3);
    canvas::svg(600, |root| {
        let (plot, side) = root.split_horizontally(W - LEGEND_W);
        let mut chart = ChartBuilder::on(&plot)
            .caption(
                "Horizontal position error: pure INS vs integrated, over the paper's Fig. 3 rates",
                ("sans-serif", 18),
            )
            .margin(15)
            .x_label_area_size(40)
            .y_label_area_size(70)
            .build_cartesian_2d(0.0..t_end, y.clone().log_scale())
            .map_err(err)?;
        chart
            .configure_mesh()
            .x_desc("time (s)")
            .y_desc("error (nmi, log)")
            .y_label_formatter(&|v| format!("{v}"))
            .draw()
            .map_err(err)?;
        canvas::shade(&mut chart, turns, (y.start, y.end), TURN.mix(0.5).filled()).map_err(err)?;
        let mut legend = vec![("level turn".to_string(), Mark::Band(TURN))];
        for (name, mark, pts) in series {
            let pts: Vec<(f64, f64)> = pts.into_iter().filter(|p| p.1 > 0.0).collect();
            match mark {
                Mark::Dashed(c) => chart
                    .draw_series(DashedLineSeries::new(pts, 8, 6, c.stroke_width(2)))
                    .map(|_| ())
                    .map_err(err)?,
                Mark::Line(c) => chart
                    .draw_series(LineSeries::new(pts, c.stroke_width(2)))
                    .map(|_| ())
                    .map_err(err)?,
                _ => {}
            }
            legend.push((name, mark));
        }
        side_legend(&side, &legend)
    })
}

pub fn sigma_history(f: &FlightResult, turns: &[(f64, f64)], kind: Kind) -> Result<String> {
    let (title, unit, base, conv, paper, names): HistorySpec = match kind {
        Kind::Attitude => (
            "Attitude error 1σ, ours (line) and the paper's Table 2 (points)",
            "arcmin",
            PHI_ID,
            si::to_arcmin,
            &PAPER_TABLE2,
            ["φx (E)", "φy (N)", "φz (U)"],
        ),
        Kind::Drift => (
            "Gyro drift 1σ, ours (line) and the paper's Table 3 (points)",
            "°/h",
            EPS_ID,
            si::to_deg_h,
            &PAPER_TABLE3,
            ["εx", "εy", "εz"],
        ),
    };
    let colors = [RED, RGBColor(0, 150, 0), BLUE];
    canvas::svg(900, |root| {
        let root = root.titled(title, ("sans-serif", 18)).map_err(err)?;
        let (plots, side) = root.split_horizontally(W - LEGEND_W);
        let panels = plots.split_evenly((3, 1));
        for (i, panel) in panels.iter().enumerate() {
            let ours: Vec<(f64, f64)> = f
                .records
                .iter()
                .map(|r| (r.t, conv(r.sigma[base + i])))
                .collect();
            let pts: Vec<(f64, f64)> = paper.iter().map(|(t, v)| (f64::from(*t), v[i])).collect();
            // One panel per axis, each on its own linear scale: the small tilt σ are not
            // squashed under the azimuth's.
            let top = ours
                .iter()
                .chain(pts.iter())
                .map(|p| p.1)
                .filter(|v| v.is_finite())
                .fold(0.0, f64::max)
                * 1.08;
            let y = 0.0..top.max(1e-9);
            let mut chart = ChartBuilder::on(panel)
                .margin(8)
                .x_label_area_size(30)
                .y_label_area_size(70)
                .build_cartesian_2d(0.0..f.duration_s, y.clone())
                .map_err(err)?;
            chart
                .configure_mesh()
                .x_desc(if i == 2 { "time (s)" } else { "" })
                .y_desc(format!("{} ({unit})", names[i]))
                .draw()
                .map_err(err)?;
            canvas::shade(&mut chart, turns, (y.start, y.end), TURN.mix(0.5).filled())
                .map_err(err)?;
            chart
                .draw_series(LineSeries::new(ours, colors[i].stroke_width(2)))
                .map_err(err)?;
            chart
                .draw_series(
                    pts.iter()
                        .map(|&p| Circle::new(p, 5, colors[i].mix(0.6).filled())),
                )
                .map_err(err)?;
            chart
                .draw_series(
                    pts.iter()
                        .map(|&p| Circle::new(p, 5, BLACK.stroke_width(1))),
                )
                .map_err(err)?;
        }
        let mut legend = vec![("level turn".to_string(), Mark::Band(TURN))];
        for (i, n) in names.iter().enumerate() {
            legend.push((format!("{n} ours"), Mark::Line(colors[i])));
            legend.push((format!("{n} paper"), Mark::Point(colors[i])));
        }
        side_legend(&side, &legend)
    })
}

/// The Monte Carlo NEES of every carried state and of each group, as NEES/dof over time, with
/// the per-epoch 95 % bounds.
pub fn nees(mc: &Accumulator, turns: &[(f64, f64)], t_end: f64) -> Result<String> {
    let series = mc.nees_series();
    let runs = mc.runs();
    let cols = 3;
    let rows = series.len().div_ceil(cols);
    canvas::svg(260 * rows as u32 + 40, |root| {
        let root = root
            .titled(
                &format!(
                    "Monte Carlo NEES / dof over {runs} flights per epoch (blue), its two-sided 95 % bounds (dashed), turns shaded"
                ),
                ("sans-serif", 18),
            )
            .map_err(err)?;
        let panels = root.split_evenly((rows, cols));
        for ((name, dof, s), panel) in series.iter().zip(panels.iter()) {
            let k = (runs * dof) as f64;
            let lo = chi2_quantile(k, -1.959_964) / k;
            let hi = chi2_quantile(k, 1.959_964) / k;
            let pts: Vec<(f64, f64)> = s.iter().map(|&(t, v)| (t, v / *dof as f64)).collect();
            let y = log_range(pts.iter().map(|p| p.1).chain([lo, hi, 1.0]), 1e-3);
            let mut chart = ChartBuilder::on(panel)
                .caption(format!("{name} ({dof} dof)"), ("sans-serif", 14))
                .margin(6)
                .x_label_area_size(25)
                .y_label_area_size(50)
                .build_cartesian_2d(0.0..t_end, y.clone().log_scale())
                .map_err(err)?;
            chart
                .configure_mesh()
                .y_label_formatter(&|v| format!("{v:.2}"))
                .draw()
                .map_err(err)?;
            canvas::shade(&mut chart, turns, (y.start, y.end), TURN.mix(0.5).filled())
                .map_err(err)?;
            for b in [lo, hi] {
                chart
                    .draw_series(DashedLineSeries::new(
                        [(0.0, b), (t_end, b)],
                        6,
                        4,
                        BLACK.stroke_width(1),
                    ))
                    .map_err(err)?;
            }
            chart
                .draw_series(LineSeries::new(
                    pts.into_iter().filter(|p| p.1 > 0.0),
                    BLUE.stroke_width(1),
                ))
                .map_err(err)?;
        }
        Ok(())
    })
}
