//! The post-flight smoother's figures against the filter's: for the states a maintenance
//! engineer calibrates (gyro drifts, and beside them wind and the sensor errors), the RMS true
//! error and the mean σ of the forward filter and of the smoother over the flight, and the
//! total drift (compensation commanded + residual state) at the paper's Table 3 times.

use super::flight::FlightResult;
use super::paper::PAPER_TABLE3;
use crate::nav::params::si;
use crate::nav::state::*;
use serde::Serialize;
use std::collections::BTreeMap;

/// One state over the smoother's epochs.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct StateFigures {
    pub filter_rms_error: f64,
    pub filter_mean_sigma: f64,
    pub smoothed_rms_error: f64,
    pub smoothed_mean_sigma: f64,
}

/// The total gyro drift at one time: truth, smoothed estimate and σ, filter estimate and σ.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct DriftCalibration {
    pub true_deg_per_h: [f64; 3],
    pub smoothed_deg_per_h: [f64; 3],
    pub smoothed_sigma_deg_per_h: [f64; 3],
    pub filter_deg_per_h: [f64; 3],
    pub filter_sigma_deg_per_h: [f64; 3],
}

#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct SmootherSummary {
    pub epochs: usize,
    pub epoch_interval_s: f64,
    /// Keyed by state name and unit.
    pub states: BTreeMap<String, StateFigures>,
    /// Keyed by time (s).
    pub drift_calibration: BTreeMap<u32, DriftCalibration>,
}

/// A state reported: its index, display unit and conversion from SI.
type Reported = (usize, &'static str, fn(f64) -> f64);

/// The states reported.
fn reported(active: &Active) -> Vec<Reported> {
    let mut v: Vec<Reported> = vec![
        (EPS_ID, "deg_per_h", si::to_deg_h),
        (EPS_ID + 1, "deg_per_h", si::to_deg_h),
        (EPS_ID + 2, "deg_per_h", si::to_deg_h),
        (WIND_ID, "m_per_s", |x| x),
        (WIND_ID + 1, "m_per_s", |x| x),
        (BARO_ID, "m", |x| x),
        (TAS_SCALE_ID, "pct", |x| 100.0 * x),
        (TAS_BIAS_ID, "m_per_s", |x| x),
        (ALPHA_SCALE_ID, "pct", |x| 100.0 * x),
        (PHI_ID + 2, "arcmin", si::to_arcmin),
    ];
    for i in FV_ID..N {
        v.push((i, "arcmin", si::to_arcmin));
    }
    v.retain(|(i, _, _)| active.contains(*i));
    v
}

/// The smoother's summary of a flight that recorded for it.
pub fn summary(f: &FlightResult) -> Option<SmootherSummary> {
    let sm = f.smoothed.as_ref()?;
    if sm.is_empty() {
        return None;
    }
    let mut states = BTreeMap::new();
    let n = sm.len() as f64;
    for (i, unit, conv) in reported(&f.active) {
        let (mut fe, mut fs, mut se, mut ss) = (0.0, 0.0, 0.0, 0.0);
        for (s, truth) in sm {
            fe += conv(s.filter_x[i] - truth[i]).powi(2);
            fs += conv(s.filter_sigma[i]);
            se += conv(s.x[i] - truth[i]).powi(2);
            ss += conv(s.sigma[i]);
        }
        states.insert(
            format!("{}_{unit}", NAMES[i]),
            StateFigures {
                filter_rms_error: (fe / n).sqrt(),
                filter_mean_sigma: fs / n,
                smoothed_rms_error: (se / n).sqrt(),
                smoothed_mean_sigma: ss / n,
            },
        );
    }
    let mut drift_calibration = BTreeMap::new();
    for (t, _) in PAPER_TABLE3 {
        let k = sm.partition_point(|(s, _)| s.t < f64::from(t) - 1e-6);
        let Some((s, truth)) = sm.get(k) else {
            continue;
        };
        let ax = |v: &StateVec, add: bool| {
            [0, 1, 2].map(|a| {
                si::to_deg_h(v[EPS_ID + a] + if add { s.drift_compensation[a] } else { 0.0 })
            })
        };
        drift_calibration.insert(
            t,
            DriftCalibration {
                true_deg_per_h: ax(truth, true),
                smoothed_deg_per_h: ax(&s.x, true),
                smoothed_sigma_deg_per_h: ax(&s.sigma, false),
                filter_deg_per_h: ax(&s.filter_x, true),
                filter_sigma_deg_per_h: ax(&s.filter_sigma, false),
            },
        );
    }
    Some(SmootherSummary {
        epochs: sm.len(),
        // The first epoch is the alignment's; the others fall on multiples of the interval.
        epoch_interval_s: sm.windows(2).last().map_or(0.0, |w| w[1].0.t - w[0].0.t),
        states,
        drift_calibration,
    })
}
