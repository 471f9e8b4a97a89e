//! Monte Carlo statistics that can fail: the filter's covariance against the errors it really
//! makes, epoch by epoch, over N flights of the same scenario with different error draws.
//!
//! At each recorded epoch the NEES `eᵀP⁻¹e` of a consistent filter is χ² with d degrees of
//! freedom (d states), so its mean over N independent runs, times N, is χ² with N·d: the
//! two-sided 95 % bounds at each epoch are `χ²_{N·d}(0.025)/N` and `χ²_{N·d}(0.975)/N`. The
//! statistic is checked per epoch — over every carried state and per state group — and the
//! fraction of epochs inside the bounds reported: 95 % for a consistent filter, less for one
//! that is over- or under-confident anywhere in the flight. Epochs before the coarse alignment
//! are left out (the filter's azimuth is Table 1's guess there, not a model of the INS).
//!
//! Flights are folded in one at a time ([`Accumulator::add`]), so memory does not grow with N.

use super::flight::{FlightResult, nees_dof};
use super::stats::{AtEnds, chi2_quantile, rate};
use crate::nav::state::{Active, Group};
use serde::Serialize;

/// Fraction of epochs inside the 95 % bounds above which a NEES series is called consistent.
/// Epochs are correlated over minutes (a filter's error changes slowly), so even a consistent
/// filter's fraction scatters well below the nominal 95 % from one set of N flights to another:
/// 80 % leaves room for that and still fails a filter off its bounds for a fifth of the flight.
pub const CONSISTENT_FRACTION: f64 = 0.8;
/// Fraction of epochs above (below) the bounds beyond which a series is called overconfident
/// (conservative): the complement of [`CONSISTENT_FRACTION`].
pub const OFF_FRACTION: f64 = 1.0 - CONSISTENT_FRACTION;

/// A mean NEES series: which states, degrees of freedom, (t, mean NEES) per epoch.
pub type NeesSeries = (&'static str, usize, Vec<(f64, f64)>);

/// Sums over runs at each epoch.
#[derive(Debug, Clone)]
pub struct Accumulator {
    active: Option<Active>,
    runs: usize,
    times: Vec<f64>,
    aligned: Vec<bool>,
    nees_all: Vec<f64>,
    nees_groups: Vec<[f64; Group::ALL.len()]>,
    err2: Vec<f64>,
    pure_err2: Vec<f64>,
}

impl Default for Accumulator {
    fn default() -> Self {
        Self::new()
    }
}

impl Accumulator {
    pub fn new() -> Self {
        Self {
            active: None,
            runs: 0,
            times: Vec::new(),
            aligned: Vec::new(),
            nees_all: Vec::new(),
            nees_groups: Vec::new(),
            err2: Vec::new(),
            pure_err2: Vec::new(),
        }
    }

    pub fn runs(&self) -> usize {
        self.runs
    }

    /// Folds one flight in (every flight of a set has the same record times).
    pub fn add(&mut self, f: &FlightResult) {
        let n = f.records.len();
        if self.runs == 0 {
            self.active = Some(f.active);
            self.times = f.records.iter().map(|r| r.t).collect();
            self.aligned = vec![true; n];
            self.nees_all = vec![0.0; n];
            self.nees_groups = vec![[0.0; Group::ALL.len()]; n];
            self.err2 = vec![0.0; n];
            self.pure_err2 = vec![0.0; n];
        }
        self.runs += 1;
        for (i, r) in f.records.iter().enumerate().take(self.times.len()) {
            self.aligned[i] &= r.aligned;
            self.nees_all[i] += r.nees.all;
            for (s, v) in self.nees_groups[i].iter_mut().zip(r.nees.groups) {
                *s += v;
            }
            self.err2[i] += r.true_horizontal_m.powi(2);
            self.pure_err2[i] += r.pure_true_horizontal_m.powi(2);
        }
    }

    /// Merges another accumulator of the same flights (parallel runs).
    pub fn merge(&mut self, o: Accumulator) {
        if o.runs == 0 {
            return;
        }
        if self.runs == 0 {
            *self = o;
            return;
        }
        self.runs += o.runs;
        let add = |a: &mut Vec<f64>, b: &[f64]| a.iter_mut().zip(b).for_each(|(x, y)| *x += y);
        add(&mut self.nees_all, &o.nees_all);
        add(&mut self.err2, &o.err2);
        add(&mut self.pure_err2, &o.pure_err2);
        for (a, b) in self.nees_groups.iter_mut().zip(&o.nees_groups) {
            a.iter_mut().zip(b).for_each(|(x, y)| *x += y);
        }
        for (a, b) in self.aligned.iter_mut().zip(&o.aligned) {
            *a &= b;
        }
    }

    /// The mean NEES series of every carried state and of each carried group: (name, dof,
    /// (t, mean) per aligned epoch).
    pub fn nees_series(&self) -> Vec<NeesSeries> {
        let Some(active) = self.active else {
            return Vec::new();
        };
        let (dof_all, dof_g) = nees_dof(&active);
        let n = self.runs as f64;
        let series = |f: &dyn Fn(usize) -> f64| -> Vec<(f64, f64)> {
            (0..self.times.len())
                .filter(|&i| self.aligned[i])
                .map(|i| (self.times[i], f(i) / n))
                .collect()
        };
        let mut out = vec![("all", dof_all, series(&|i| self.nees_all[i]))];
        for (g, (gi, d)) in Group::ALL.iter().zip(dof_g.iter().enumerate()) {
            if *d > 0 {
                out.push((g.name(), *d, series(&|i| self.nees_groups[i][gi])));
            }
        }
        out
    }

    /// The statistics of the set; `end_of_cruise` and `landing` are the times of the rate and
    /// RMS figures.
    pub fn stats(&self, end_of_cruise: f64, landing: f64) -> MonteCarlo {
        let n = self.runs;
        let at = |v: &[f64], t: f64| -> f64 {
            let i = self
                .times
                .partition_point(|&x| x < t - 1e-6)
                .min(self.times.len().saturating_sub(1));
            (v.get(i).copied().unwrap_or(f64::NAN) / n.max(1) as f64).sqrt()
        };
        let ends = |v: &[f64]| AtEnds {
            end_of_cruise: at(v, end_of_cruise),
            landing: at(v, landing),
        };
        let rms = ends(&self.err2);
        let pure = ends(&self.pure_err2);
        let rate_ends = |a: &AtEnds| AtEnds {
            end_of_cruise: rate(a.end_of_cruise, end_of_cruise),
            landing: rate(a.landing, landing),
        };
        let nees: Vec<Consistency> = self
            .nees_series()
            .into_iter()
            .map(|(name, dof, s)| Consistency::of(name, dof, n, &s))
            .collect();
        let consistent = nees.iter().all(|c| c.consistent);
        let over: Vec<&'static str> = nees
            .iter()
            .filter(|c| c.overconfident)
            .map(|c| c.states)
            .collect();
        let cons: Vec<&'static str> = nees
            .iter()
            .filter(|c| c.conservative)
            .map(|c| c.states)
            .collect();
        MonteCarlo {
            runs: n,
            consistent,
            overconfident_in: over,
            conservative_in: cons,
            nees,
            rms_horizontal_error_m: rms,
            pure_ins_rms_horizontal_error_m: pure,
            rms_integrated_nmi_per_h: rate_ends(&rms),
            rms_pure_ins_nmi_per_h: rate_ends(&pure),
            true_improvement_ratio: AtEnds {
                end_of_cruise: pure.end_of_cruise / rms.end_of_cruise,
                landing: pure.landing / rms.landing,
            },
        }
    }
}

/// One NEES series against its per-epoch bounds.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct Consistency {
    /// "all" or a state group.
    pub states: &'static str,
    pub dof: usize,
    pub epochs: usize,
    /// Mean NEES over epochs and runs.
    pub mean: f64,
    /// The two-sided 95 % bounds of an epoch's mean over the runs.
    pub lower: f64,
    pub upper: f64,
    pub fraction_inside: f64,
    pub fraction_above: f64,
    pub fraction_below: f64,
    /// Inside the bounds for at least [`CONSISTENT_FRACTION`] of the epochs.
    pub consistent: bool,
    /// Above the upper bound for more than [`OFF_FRACTION`] of the epochs: the filter claims
    /// more than it knows.
    pub overconfident: bool,
    /// Below the lower bound for more than [`OFF_FRACTION`] of the epochs: the filter claims less.
    pub conservative: bool,
}

impl Consistency {
    pub fn of(states: &'static str, dof: usize, runs: usize, series: &[(f64, f64)]) -> Self {
        let k = (runs * dof) as f64;
        let z = 1.959_964;
        let (lower, upper) = (
            chi2_quantile(k, -z) / runs as f64,
            chi2_quantile(k, z) / runs as f64,
        );
        let valid: Vec<f64> = series
            .iter()
            .map(|p| p.1)
            .filter(|v| v.is_finite())
            .collect();
        let m = valid.len().max(1) as f64;
        let above = valid.iter().filter(|&&v| v > upper).count() as f64 / m;
        let below = valid.iter().filter(|&&v| v < lower).count() as f64 / m;
        let inside = 1.0 - above - below;
        Self {
            states,
            dof,
            epochs: series.len(),
            mean: valid.iter().sum::<f64>() / m,
            lower,
            upper,
            fraction_inside: inside,
            fraction_above: above,
            fraction_below: below,
            // Every epoch's statistic must be finite (a NaN is a broken covariance).
            consistent: inside >= CONSISTENT_FRACTION && valid.len() == series.len(),
            overconfident: above > OFF_FRACTION || valid.len() != series.len(),
            conservative: below > OFF_FRACTION,
        }
    }
}

#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct MonteCarlo {
    pub runs: usize,
    /// Every NEES series inside its bounds for at least [`CONSISTENT_FRACTION`] of the epochs.
    pub consistent: bool,
    /// The series above their bounds for more than [`OFF_FRACTION`] of the epochs.
    pub overconfident_in: Vec<&'static str>,
    /// The series below their bounds for more than [`OFF_FRACTION`] of the epochs.
    pub conservative_in: Vec<&'static str>,
    /// Over every carried state first, then per group.
    pub nees: Vec<Consistency>,
    pub rms_horizontal_error_m: AtEnds,
    pub pure_ins_rms_horizontal_error_m: AtEnds,
    /// The RMS true errors as rates (nmi per hour of flight), beside the covariance's.
    pub rms_integrated_nmi_per_h: AtEnds,
    pub rms_pure_ins_nmi_per_h: AtEnds,
    /// RMS true pure-INS error over RMS true integrated error.
    pub true_improvement_ratio: AtEnds,
}

impl MonteCarlo {
    pub fn series(&self, states: &str) -> Option<&Consistency> {
        self.nees.iter().find(|c| c.states == states)
    }
}
