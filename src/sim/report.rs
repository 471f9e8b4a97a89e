//! The paper's figures from simulated flights: position error rates, Tables 2 and 3, and the
//! summary of a run (with the Monte Carlo, observability and smoother reports beside them).

use super::flight::{FlightResult, Record};
// The tables and helpers live in leaves (monte_carlo and smoothing take them without importing
// the summariser back); the CLI's are re-exported here, where it has always found them.
pub use super::paper::{PAPER_RATES, PAPER_TABLE2, PAPER_TABLE3};
pub use super::stats::chi2_quantile;
use super::stats::{AtEnds, rate};
use crate::nav::aid::air_data::AirAngles;
use crate::nav::navigator::{ErrorModel, Mode};
use crate::nav::params::{WindModelId, si};
use crate::nav::state::*;
use serde::Serialize;
use std::collections::BTreeMap;

#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct Attitude {
    pub phi_x_arcmin: f64,
    pub phi_y_arcmin: f64,
    pub phi_z_arcmin: f64,
}

#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct Drift {
    pub eps_x_deg_per_h: f64,
    pub eps_y_deg_per_h: f64,
    pub eps_z_deg_per_h: f64,
}

/// Fused and rejected counts of one aid.
#[derive(Debug, Clone, Copy, Serialize, PartialEq)]
pub struct AidCounts {
    pub fused: u64,
    pub rejected: u64,
}

#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct Summary {
    pub adins_version: String,
    /// FNV-1a (64 bit) of the scenario, error-source and gateway configuration files and the
    /// options that change the flight: two summaries with the same hash come from the same
    /// inputs.
    pub config_hash: String,
    pub scenario: String,
    pub mode: Mode,
    pub model: ErrorModel,
    pub wind_model: WindModelId,
    pub air_angles: AirAngles,
    /// Resets fed back to the INS (the loop closed).
    pub feedback: bool,
    /// "closed" (pulse resets) or "open".
    #[serde(rename = "loop")]
    pub loop_kind: String,
    /// "framed" (rig → CAN frames → engine) or "direct".
    pub path: String,
    pub seed: u64,
    pub end_of_cruise_s: f64,
    pub landing_s: f64,
    pub pure_ins_nmi_per_h: AtEnds,
    pub integrated_nmi_per_h: AtEnds,
    pub improvement_ratio: AtEnds,
    /// Keyed by time (s), in numeric order.
    pub table2_attitude_sigma: BTreeMap<u32, Attitude>,
    pub table3_drift_sigma: BTreeMap<u32, Drift>,
    pub integrated_true_horizontal_error_m: AtEnds,
    pub pure_ins_true_horizontal_error_m: AtEnds,
    pub covariance_health: crate::nav::filter::CovarianceHealth,
    pub fusion: BTreeMap<&'static str, AidCounts>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub observability: Option<super::observability::Observability>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub smoother: Option<super::smoothing::SmootherSummary>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub monte_carlo: Option<super::monte_carlo::MonteCarlo>,
}

/// The record nearest to time `t`.
pub fn at(records: &[Record], t: f64) -> &Record {
    let i = records.partition_point(|r| r.t < t);
    let cand = [i.saturating_sub(1), i.min(records.len() - 1)];
    let best = cand.into_iter().min_by(|&a, &b| {
        (records[a].t - t)
            .abs()
            .total_cmp(&(records[b].t - t).abs())
    });
    &records[best.unwrap_or(0)]
}

pub struct PureCovariance<'a>(pub &'a [(f64, StateVec, f64)]);

impl PureCovariance<'_> {
    fn sigma_h(&self, t: f64) -> f64 {
        let i = self.0.partition_point(|r| r.0 < t).min(self.0.len() - 1);
        self.0[i].2
    }
}

/// The 1σ of three consecutive states (from `base`, converted by `conv`) at each of a paper
/// table's times that the flight reached.
fn table_at(
    records: &[Record],
    table: &[(u32, [f64; 3])],
    base: usize,
    conv: fn(f64) -> f64,
) -> Vec<(u32, [f64; 3])> {
    let end = records.last().map_or(0.0, |r| r.t);
    table
        .iter()
        .filter(|(t, _)| f64::from(*t) <= end)
        .map(|(t, _)| {
            let s = at(records, f64::from(*t)).sigma;
            (*t, [0, 1, 2].map(|i| conv(s[base + i])))
        })
        .collect()
}

pub fn tables(records: &[Record]) -> (BTreeMap<u32, Attitude>, BTreeMap<u32, Drift>) {
    let t2 = table_at(records, &PAPER_TABLE2, PHI_ID, si::to_arcmin)
        .into_iter()
        .map(|(t, [x, y, z])| {
            (
                t,
                Attitude {
                    phi_x_arcmin: x,
                    phi_y_arcmin: y,
                    phi_z_arcmin: z,
                },
            )
        })
        .collect();
    let t3 = table_at(records, &PAPER_TABLE3, EPS_ID, si::to_deg_h)
        .into_iter()
        .map(|(t, [x, y, z])| {
            (
                t,
                Drift {
                    eps_x_deg_per_h: x,
                    eps_y_deg_per_h: y,
                    eps_z_deg_per_h: z,
                },
            )
        })
        .collect();
    (t2, t3)
}

/// Rates, ratio and true errors of one flight at the end of cruise and at landing.
pub fn rates(
    flight: &FlightResult,
    pure: &PureCovariance,
    end_of_cruise: f64,
) -> (AtEnds, AtEnds, AtEnds, AtEnds, AtEnds) {
    let land = flight.records.last().map_or(flight.duration_s, |r| r.t);
    let ends = |f: &dyn Fn(f64) -> f64| AtEnds {
        end_of_cruise: f(end_of_cruise),
        landing: f(land),
    };
    let pure_rate = ends(&|t| rate(pure.sigma_h(t), t));
    let int_rate = ends(&|t| rate(at(&flight.records, t).sigma_horizontal_m, t));
    let ratio = AtEnds {
        end_of_cruise: pure_rate.end_of_cruise / int_rate.end_of_cruise,
        landing: pure_rate.landing / int_rate.landing,
    };
    let closed = ends(&|t| at(&flight.records, t).true_horizontal_m);
    let pure_true = ends(&|t| at(&flight.records, t).pure_true_horizontal_m);
    (pure_rate, int_rate, ratio, closed, pure_true)
}

/// What a summary says about how it was run.
#[derive(Debug, Clone)]
pub struct Meta {
    pub scenario: String,
    pub mode: Mode,
    pub model: ErrorModel,
    pub wind_model: WindModelId,
    pub air_angles: AirAngles,
    pub feedback: bool,
    pub framed: bool,
    pub seed: u64,
    pub config_hash: String,
}

pub fn summarise(meta: Meta, exp: &super::experiment::Experiment) -> Summary {
    let eoc = exp.end_of_cruise_s;
    let (pure_rate, int_rate, ratio, closed, pure_true) =
        rates(&exp.main, &PureCovariance(&exp.pure), eoc);
    let (table2, table3) = tables(&exp.main.records);
    let landing = exp.main.records.last().map_or(0.0, |r| r.t);
    let fusion = crate::nav::navigator::Aid::ALL
        .iter()
        .zip(exp.main.aid_status.iter())
        .map(|(a, st)| {
            (
                a.name(),
                AidCounts {
                    fused: st.fused_count,
                    rejected: st.rejected_count,
                },
            )
        })
        .collect();
    Summary {
        adins_version: env!("CARGO_PKG_VERSION").to_string(),
        config_hash: meta.config_hash,
        scenario: meta.scenario,
        mode: meta.mode,
        model: meta.model,
        wind_model: meta.wind_model,
        air_angles: meta.air_angles,
        feedback: meta.feedback,
        loop_kind: if meta.feedback { "closed" } else { "open" }.into(),
        path: if meta.framed { "framed" } else { "direct" }.into(),
        seed: meta.seed,
        end_of_cruise_s: eoc,
        landing_s: landing,
        pure_ins_nmi_per_h: pure_rate,
        integrated_nmi_per_h: int_rate,
        improvement_ratio: ratio,
        table2_attitude_sigma: table2,
        table3_drift_sigma: table3,
        integrated_true_horizontal_error_m: closed,
        pure_ins_true_horizontal_error_m: pure_true,
        covariance_health: exp.main.health,
        fusion,
        observability: super::observability::report(&exp.main),
        smoother: super::smoothing::summary(&exp.main),
        monte_carlo: exp.monte_carlo.as_ref().map(|m| m.stats(eoc, landing)),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sim::flight::NeesRecord;

    /// Table keys serialise as times in numeric order (440 before 2240), units in the names.
    #[test]
    fn tables_are_keyed_by_time_in_numeric_order() {
        let records: Vec<Record> = (0..=5500)
            .step_by(10)
            .map(|t| Record {
                t: f64::from(t),
                truth: StateVec::zeros(),
                estimate: StateVec::zeros(),
                sigma: StateVec::from_element(1e-4),
                true_horizontal_m: 0.0,
                sigma_horizontal_m: 0.0,
                pure_true_horizontal_m: 0.0,
                nees: NeesRecord {
                    all: 0.0,
                    groups: [0.0; Group::ALL.len()],
                },
                turning: false,
                aligned: true,
            })
            .collect();
        let (t2, t3) = tables(&records);
        let json = serde_json::to_string(&t2).unwrap();
        let pos = |k: &str| json.find(&format!("\"{k}\"")).unwrap();
        assert!(
            pos("440") < pos("2240") && pos("2240") < pos("5228"),
            "{json}"
        );
        assert!(json.contains("phi_z_arcmin"));
        assert!(
            serde_json::to_string(&t3)
                .unwrap()
                .contains("eps_z_deg_per_h")
        );
    }
}
