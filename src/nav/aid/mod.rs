//! Aiding sources, one module each (as PX4 EKF2's `aid_sources/`): its measurement model (the
//! rows of H, the observation, its noise) and its fusion into the filter, every scalar
//! measurement leaving one [`FusionStatus`] record under its [`Aid`] slot.
//!
//! - [`air_data`]: TAS resolved into an air-velocity vector (E, N) and barometric altitude.
//! - [`flux_valve`]: the magnetic heading, fused through the valve's deviation model (modes 1
//!   and 3), and the coarse azimuth alignment at start-up (every mode).

pub mod air_data;
pub mod flux_valve;

use super::filter::{FusionStatus, Kalman, ScalarMeasurement};

/// Measurement slots, each with its own fusion-status record.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[repr(usize)]
pub enum Aid {
    VelocityEast = 0,
    VelocityNorth = 1,
    Altitude = 2,
    Heading = 3,
    /// The coarse azimuth alignment from the flux valve (one record, when it completes).
    Alignment = 4,
}

pub const AID_COUNT: usize = 5;

impl Aid {
    pub const ALL: [Aid; AID_COUNT] = [
        Aid::VelocityEast,
        Aid::VelocityNorth,
        Aid::Altitude,
        Aid::Heading,
        Aid::Alignment,
    ];

    pub fn name(self) -> &'static str {
        match self {
            Aid::VelocityEast => "velocity_east",
            Aid::VelocityNorth => "velocity_north",
            Aid::Altitude => "altitude",
            Aid::Heading => "heading",
            Aid::Alignment => "alignment",
        }
    }
}

/// The fusion-status records of every aid.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct AidStatus([FusionStatus; AID_COUNT]);

impl AidStatus {
    pub fn get(&self, aid: Aid) -> &FusionStatus {
        &self.0[aid as usize]
    }

    /// Fuses `m` into `kf` under `aid`'s record; true if fused.
    pub fn fuse(
        &mut self,
        kf: &mut Kalman,
        t: f64,
        aid: Aid,
        m: &ScalarMeasurement,
        gate: f64,
    ) -> bool {
        let st = &mut self.0[aid as usize];
        kf.update(t, m, gate, st);
        st.fused
    }

    /// Gates `m` with [`Kalman::gate`], as [`fuse`](Self::fuse) does, recording the outcome
    /// under `aid`, without updating the filter (a measurement used another way: mode 1's valve
    /// heading).
    pub fn check(
        &mut self,
        kf: &Kalman,
        t: f64,
        aid: Aid,
        m: &ScalarMeasurement,
        gate: f64,
    ) -> bool {
        kf.gate(t, m, gate, &mut self.0[aid as usize]).is_some()
    }

    pub(crate) fn set(&mut self, aid: Aid, st: FusionStatus) {
        self.0[aid as usize] = st;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::nav::state::{Active, StateMat, StateVec};

    fn measurement(z: f64, r: f64) -> ScalarMeasurement {
        let mut h = StateVec::zeros();
        h[1] = 1.0;
        ScalarMeasurement { z, h, r }
    }

    /// S = P₁₁ + r ≤ 0 is no variance: rejected, not divided by (ν²/S < 0 would pass the gate).
    #[test]
    fn check_rejects_a_non_positive_innovation_variance() {
        let kf = Kalman::new(StateMat::identity(), Active::all());
        let mut status = AidStatus::default();
        for (r, s) in [(-1.0, 0.0), (-3.0, -2.0)] {
            assert!(!status.check(&kf, 1.0, Aid::Heading, &measurement(0.5, r), 9.0));
            let st = status.get(Aid::Heading);
            assert_eq!(st.innovation_variance, s);
            assert_eq!(st.test_ratio, f64::INFINITY);
            assert!(st.rejected && !st.fused);
        }
        assert_eq!(status.get(Aid::Heading).rejected_count, 2);
    }

    /// `check` records exactly what `fuse` records; only `fuse` changes the filter.
    #[test]
    fn check_records_what_fuse_records() {
        let kf = Kalman::new(StateMat::identity(), Active::all());
        let (mut checked, mut fused) = (AidStatus::default(), AidStatus::default());
        for (t, z) in [(1.0, 0.5), (2.0, 10.0)] {
            let m = measurement(z, 1.0);
            let ok = checked.check(&kf, t, Aid::Altitude, &m, 9.0);
            let mut fusing = kf.clone();
            assert_eq!(fused.fuse(&mut fusing, t, Aid::Altitude, &m, 9.0), ok);
            assert_eq!(checked.get(Aid::Altitude), fused.get(Aid::Altitude));
        }
        assert_eq!(checked.get(Aid::Altitude).fused_count, 1);
        assert_eq!(checked.get(Aid::Altitude).rejected_count, 1);
    }
}
