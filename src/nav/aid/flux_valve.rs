//! Flux valve: the magnetic heading against the platform heading, through the valve's deviation
//! model, and the coarse azimuth alignment it gives at start-up.
//!
//! The valve reads `ψ_m = ψ − D + d(ψ − D) + n` (declination D known, white noise n), with
//! the residual deviation after the compass swing `d(ψ_m) = A + B sin ψ_m + C cos ψ_m +
//! D₂ sin 2ψ_m + E cos 2ψ_m`. The platform heading is `ψ_p = ψ + φ_U − tan θ (sin ψ φ_E +
//! cos ψ φ_N)`, so
//!
//! `z_ψ = ψ_p − (ψ_m + D) = φ_U − tan θ (sin ψ φ_E + cos ψ φ_N) − d − n`.
//!
//! How each mode uses it:
//! - mode 3 fuses z_ψ, the five coefficients states (random constants): a turn sweeps ψ_m and
//!   separates the heading-dependent part from φ_U + A. φ_U and the index error A stay one sum
//!   to the valve (only the dynamics can part them);
//! - mode 1 (the paper's, S2 closed) resolves TAS by the valve's heading instead of the
//!   platform's ([`MagneticHeading`], used by [`super::air_data::velocity`]): the same z_ψ
//!   enters the velocity measurement, where φ_U cancels and the deviation states remain;
//! - mode 2 uses the valve for the coarse alignment only, its deviation then part of that
//!   alignment's error.

use super::{Aid, AidStatus};
use crate::nav::filter::{FusionStatus, Kalman, ScalarMeasurement};
use crate::nav::params::ErrorSources;
use crate::nav::sensors::{InsSample, wrap_pi};
use crate::nav::state::*;

/// How the filter carries the valve's deviation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Deviation {
    /// Not a state: its variance σ_d² (rad²) is part of the measurement noise (the coarse
    /// alignment of mode 2).
    Noise(f64),
    /// The five compass-swing harmonics as states (modes 1 and 3).
    Harmonics,
}

/// The flux valve's measurement model.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FluxValveModel {
    pub deviation: Deviation,
    /// Per-sample noise variance (rad²).
    pub noise_r: f64,
    /// Magnetic declination (rad, east positive).
    pub declination: f64,
}

impl FluxValveModel {
    pub fn new(src: &ErrorSources, deviation: Deviation) -> Self {
        let fv = &src.flux_valve;
        Self {
            deviation,
            noise_r: fv.noise_deg.to_radians().powi(2),
            declination: fv.declination_deg.to_radians(),
        }
    }
}

/// The row of H of the heading difference at the INS attitude, and the variance of the part of
/// the valve's error that is not a state (per sample: noise, plus the deviation in
/// [`Deviation::Noise`]).
pub fn heading_row(ins: &InsSample, m: &FluxValveModel) -> (StateVec, f64) {
    let mut h = StateVec::zeros();
    let t = ins.pitch.tan();
    let (s, c) = ins.heading.sin_cos();
    h[PHI_ID] = -t * s;
    h[PHI_ID + 1] = -t * c;
    h[PHI_ID + 2] = 1.0;
    let mut r = m.noise_r;
    match m.deviation {
        Deviation::Noise(var) => r += var,
        Deviation::Harmonics => {
            let basis = deviation_basis(ins.heading - m.declination);
            for (i, b) in basis.into_iter().enumerate() {
                h[FV_ID + i] = -b;
            }
        }
    }
    (h, r)
}

/// Platform heading minus flux-valve heading corrected for declination.
pub fn heading(ins: &InsSample, magnetic_heading: f64, m: &FluxValveModel) -> ScalarMeasurement {
    let (h, r) = heading_row(ins, m);
    ScalarMeasurement {
        z: wrap_pi(ins.heading - (magnetic_heading + m.declination)),
        h,
        r,
    }
}

/// A flux-valve reading as mode 1 uses it: the heading difference `z_ψ` at the valve's sample,
/// its row of H, and the variance of its noise referred to the air-data rate (each valve sample
/// serves the air-data samples until the next one). The valve's heading at a later instant is
/// the platform's then minus `z`: the platform carries the short-term heading change.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MagneticHeading {
    pub t: f64,
    pub z: f64,
    pub h: StateVec,
    pub r: f64,
}

/// The [`MagneticHeading`] of one valve sample paired with the INS at its time; `rate_factor` is
/// the valve's sample interval over the air data's (its noise density spread over the air-data
/// samples it serves).
pub fn magnetic_heading(
    ins: &InsSample,
    magnetic_heading: f64,
    m: &FluxValveModel,
    rate_factor: f64,
) -> MagneticHeading {
    let z = heading(ins, magnetic_heading, m);
    MagneticHeading {
        t: ins.t,
        z: z.z,
        h: z.h,
        r: z.r * rate_factor.max(1.0),
    }
}

/// Fuses one flux-valve sample paired with the INS solution at its time.
pub fn fuse(
    kf: &mut Kalman,
    status: &mut AidStatus,
    t: f64,
    ins: &InsSample,
    magnetic_heading: f64,
    m: &FluxValveModel,
    gate: f64,
) -> bool {
    status.fuse(
        kf,
        t,
        Aid::Heading,
        &heading(ins, magnetic_heading, m),
        gate,
    )
}

/// The covariance the coarse alignment leaves. The platform was torqued in azimuth by the mean
/// `z̄` of `samples` heading differences, so its new azimuth error is what that mean got wrong:
/// `φ_U ← φ_U − z̄ = −(h_rest·x_rest + d̄ + n̄)`, whatever φ_U was before (the alignment's prior
/// is uninformative). Its variance is `h_rest P h_restᵀ + R/samples` (plus σ_d² where the
/// deviation is not a state) and its covariance with every other state `−P h_rest`: in modes 1
/// and 3 the new azimuth error is tied to the deviation states at the alignment heading.
/// Returns the record of the alignment as a measurement.
pub fn coarse_alignment(
    kf: &mut Kalman,
    ins: &InsSample,
    m: &FluxValveModel,
    offset: f64,
    samples: u32,
) -> FusionStatus {
    let (mut h, _) = heading_row(ins, m);
    h[PHI_ID + 2] = 0.0;
    let noise = m.noise_r / f64::from(samples.max(1));
    let dev = match m.deviation {
        Deviation::Noise(var) => var,
        _ => 0.0,
    };
    let u = PHI_ID + 2;
    kf.p.row_mut(u).fill(0.0);
    kf.p.column_mut(u).fill(0.0);
    let g = kf.p * h;
    let var = h.dot(&g) + noise + dev;
    for j in 0..N {
        kf.p[(u, j)] = -g[j];
        kf.p[(j, u)] = -g[j];
    }
    kf.p[(u, u)] = var;
    kf.x[u] = -h.dot(&kf.x);
    kf.touched();
    FusionStatus {
        observation: offset,
        variance: noise + dev,
        innovation: offset,
        innovation_variance: var,
        test_ratio: 0.0,
        rejected: false,
        fused: true,
        time_last_fuse: ins.t,
        fused_count: 1,
        rejected_count: 0,
    }
}

/// Coarse alignment as an aid: the record goes under [`Aid::Alignment`].
pub fn align(
    kf: &mut Kalman,
    status: &mut AidStatus,
    ins: &InsSample,
    m: &FluxValveModel,
    offset: f64,
    samples: u32,
) {
    let st = coarse_alignment(kf, ins, m, offset, samples);
    status.set(Aid::Alignment, st);
}

/// The coarse alignment's averaging: the platform-minus-magnetic heading differences of the
/// first samples, averaged as unit vectors (so that ±180° averages right).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Alignment {
    sin: f64,
    cos: f64,
    pub samples: u32,
}

impl Alignment {
    /// Adds the heading difference of one sample (platform heading `ins_heading`, valve reading
    /// `magnetic_heading`, declination `declination`).
    pub fn push(&mut self, ins_heading: f64, magnetic_heading: f64, declination: f64) {
        let z = wrap_pi(ins_heading - (magnetic_heading + declination));
        self.sin += z.sin();
        self.cos += z.cos();
        self.samples += 1;
    }

    /// The mean heading difference: the azimuth offset to torque out.
    pub fn offset(&self) -> f64 {
        self.sin.atan2(self.cos)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn alignment_averages_across_the_wrap() {
        let mut a = Alignment::default();
        let d = std::f64::consts::PI - 0.01;
        a.push(d, 0.0, 0.0);
        a.push(-d, 0.0, 0.0);
        let m = a.offset();
        assert!((m.abs() - std::f64::consts::PI).abs() < 1e-9, "{m}");
        assert_eq!(a.samples, 2);
    }
}
