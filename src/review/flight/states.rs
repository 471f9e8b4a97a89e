//! `states.csv` of `adins sim`: truth, estimate and 1σ of every state per recorded instant, and
//! `smoothed.csv`: the post-flight smoother's epochs beside the filter's.

use super::table::StateTable;
use crate::nav::smoother::Smoothed;
use crate::nav::state::{Group, StateVec};
use crate::sim::flight::FlightResult;
use anyhow::{Context, Result};

pub fn states_csv(f: &FlightResult, pure: &[(f64, StateVec, f64)]) -> Result<Vec<u8>> {
    let tail = [
        "true_horizontal_m",
        "sigma_horizontal_m",
        "pure_sigma_horizontal_m",
        "pure_true_horizontal_m",
        "nees_all",
    ]
    .map(String::from)
    .into_iter()
    .chain(Group::ALL.iter().map(|g| format!("nees_{}", g.name())))
    .chain(["turning".to_string()]);
    let mut w = StateTable::new(Vec::new(), &["t_s"], &["true", "est", "sigma"], tail)?;
    let mut j = 0;
    for r in &f.records {
        while j + 1 < pure.len() && pure[j].0 < r.t - 1e-9 {
            j += 1;
        }
        w.cell(format!("{:.3}", r.t));
        for v in [&r.truth, &r.estimate, &r.sigma] {
            w.values(v.iter().copied());
        }
        w.cell(format!("{:.3}", r.true_horizontal_m));
        w.cell(format!("{:.3}", r.sigma_horizontal_m));
        w.cell(format!("{:.3}", pure.get(j).map_or(f64::NAN, |p| p.2)));
        w.cell(format!("{:.3}", r.pure_true_horizontal_m));
        w.cell(format!("{:.4}", r.nees.all));
        for v in &r.nees.groups {
            w.cell(format!("{v:.4}"));
        }
        w.cell(u8::from(r.turning).to_string());
        w.end_row()?;
    }
    w.into_inner().context("finishing states.csv")
}

/// The smoother's epochs (each with the truth at it, in a simulation) beside the filter's, every
/// state in SI units, and the drift compensation commanded up to each epoch (the total drift is
/// it plus the drift states). `adins sim` and `adins replay` write this one format.
pub fn smoothed_csv<'a>(
    sm: impl IntoIterator<Item = (&'a Smoothed, Option<&'a StateVec>)>,
) -> Result<Vec<u8>> {
    let mut sm = sm.into_iter().peekable();
    let with_truth = sm.peek().is_some_and(|(_, t)| t.is_some());
    let kinds = [
        "true",
        "smoothed",
        "smoothed_sigma",
        "filter",
        "filter_sigma",
    ];
    let tail = ["x", "y", "z"].map(|a| format!("drift_compensation_{a}_radpers"));
    let mut w = StateTable::new(
        Vec::new(),
        &["t_s"],
        &kinds[usize::from(!with_truth)..],
        tail,
    )?;
    for (s, truth) in sm {
        if truth.is_some() != with_truth {
            anyhow::bail!("smoothed.csv: the truth is given for some epochs only");
        }
        w.cell(format!("{:.3}", s.t));
        for v in truth
            .into_iter()
            .chain([&s.x, &s.sigma, &s.filter_x, &s.filter_sigma])
        {
            w.values(v.iter().copied());
        }
        w.values(s.drift_compensation.iter().copied());
        w.end_row()?;
    }
    w.into_inner().map_err(|e| anyhow::anyhow!("{e}"))
}
