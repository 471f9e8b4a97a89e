//! Pulse feedback control: the estimated INS errors become reset commands and the drift estimate
//! a torquer compensation; the filter then zeroes what was fed back. Wind and baro error are not
//! INS states: they stay in the filter and are output, not reset.

use super::state::*;
use nalgebra::Vector3;

/// Corrections for the platform INS to subtract from its solution (all computed − true
/// estimates): velocity, platform tilt/azimuth (the platform is torqued by −φ), position.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Reset {
    pub dv: Vector3<f64>,
    pub dphi: Vector3<f64>,
    pub dlat: f64,
    pub dlon: f64,
    pub dh: f64,
}

/// The reset and drift-compensation increment the estimate `x` calls for.
pub fn peek(x: &StateVec) -> (Reset, Vector3<f64>) {
    let r = Reset {
        dv: x.fixed_rows::<3>(V_ID).into(),
        dphi: x.fixed_rows::<3>(PHI_ID).into(),
        dlat: x[LAT_ID],
        dlon: x[LON_ID],
        dh: x[H_ID],
    };
    (r, x.fixed_rows::<3>(EPS_ID).into())
}

/// Zeroes what a reset and compensation fed back: the INS error and drift states.
pub fn clear(x: &mut StateVec) {
    for i in V_ID..=H_ID {
        x[i] = 0.0;
    }
    x.fixed_rows_mut::<3>(EPS_ID).fill(0.0);
}
