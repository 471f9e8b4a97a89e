//! Error-source parameters of the paper's model (Table 1 and §2.3), in the units the paper uses,
//! with conversion to SI. Values live in `config/nav.toml`; every value the paper does not give is
//! stated there with its reasoning.

use crate::config::{ConfigError, ConfigSource, Invalid, positive};
use serde::Deserialize;

const ARCMIN: f64 = std::f64::consts::PI / (180.0 * 60.0);
const DEG_PER_H: f64 = std::f64::consts::PI / 180.0 / 3600.0;
const KMH: f64 = 1.0 / 3.6;

/// One wind model (the paper's models I and II): mean wind (random constant), low-frequency wind
/// (first-order Markov), per axis.
#[derive(Debug, Clone, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct WindModel {
    /// σ of the mean wind, E and N (km/h).
    pub mean_sigma_kmh: [f64; 2],
    /// Stationary σ of the low-frequency wind, E and N (km/h).
    pub lf_sigma_kmh: [f64; 2],
    /// Correlation time of the low-frequency wind (s).
    pub lf_tau_s: f64,
}

#[derive(Debug, Clone, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct InitialSigma {
    pub velocity_mps: [f64; 3],
    pub attitude_arcmin: [f64; 3],
    pub lat_arcmin: f64,
    pub lon_arcmin: f64,
    pub inertial_height_m: f64,
}

#[derive(Debug, Clone, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Gyro {
    /// σ of the constant bias per axis (°/h).
    pub bias_sigma_deg_h: [f64; 3],
    /// Stationary σ of the Markov part per axis (°/h).
    pub markov_sigma_deg_h: [f64; 3],
    /// Correlation time of the Markov part (s).
    pub markov_tau_s: f64,
}

#[derive(Debug, Clone, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Accelerometer {
    /// White-noise intensity (km/h/√h).
    pub white_noise_kmh_per_sqrt_h: f64,
}

#[derive(Debug, Clone, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Baro {
    /// σ of the barometric altitude bias (m).
    pub bias_sigma_m: f64,
    /// Random-walk intensity driven by vertical gusts (m/√s).
    pub random_walk_m_per_sqrt_s: f64,
}

#[derive(Debug, Clone, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct AirData {
    /// Horizontal gust RMS per axis (km/h), white at `reference_interval_s`.
    pub gust_rms_kmh: f64,
    /// σ of the TAS scale-factor error (random constant per flight), percent.
    pub tas_scale_sigma_pct: f64,
    /// σ of the TAS bias (random constant per flight), m/s.
    pub tas_bias_sigma_mps: f64,
    /// White noise σ of the angle-of-attack and sideslip vanes per ADC sample (deg).
    pub vane_noise_deg: f64,
    /// Altitude measurement noise: σ (m) at `reference_interval_s`.
    pub altitude_noise_m: f64,
    /// The sampling interval at which the white-noise σ above hold (s). Their spectral density is
    /// σ²·interval, so a faster ADC gets proportionally larger per-sample σ and no free information.
    pub reference_interval_s: f64,
    /// Correlation time of the horizontal gust process (s).
    pub gust_tau_s: f64,
}

#[derive(Debug, Clone, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct FluxValve {
    /// White noise σ per sample (deg).
    pub noise_deg: f64,
    /// Residual deviation after the compass swing, `A + B sin ψ_m + C cos ψ_m + D sin 2ψ_m +
    /// E cos 2ψ_m` of the magnetic heading ψ_m, each coefficient a random constant per flight:
    /// σ of the index error A (deg) …
    pub index_sigma_deg: f64,
    /// … of each one-cycle coefficient B, C (deg) …
    pub one_cycle_sigma_deg: f64,
    /// … and of each two-cycle coefficient D, E (deg).
    pub two_cycle_sigma_deg: f64,
    /// Magnetic declination (deg, east positive), known to the system.
    pub declination_deg: f64,
}

impl FluxValve {
    /// σ of the deviation at any one heading (rad): √(σ_A² + σ_1² + σ_2²), the same at every
    /// heading since sin² + cos² = 1.
    pub fn deviation_sigma(&self) -> f64 {
        (self.index_sigma_deg.powi(2)
            + self.one_cycle_sigma_deg.powi(2)
            + self.two_cycle_sigma_deg.powi(2))
        .sqrt()
        .to_radians()
    }

    /// σ of each harmonic coefficient A, B, C, D, E (rad), in [`crate::nav::state::FV_ID`] order.
    pub fn harmonic_sigmas(&self) -> [f64; 5] {
        [
            self.index_sigma_deg,
            self.one_cycle_sigma_deg,
            self.one_cycle_sigma_deg,
            self.two_cycle_sigma_deg,
            self.two_cycle_sigma_deg,
        ]
        .map(f64::to_radians)
    }
}

/// The aircraft's lift, for the angle of attack the simulator flies with and the filter's
/// stand-in when the ADC sends none: `α = n·(m/S)·g / (q·C_Lα)` for load factor n and dynamic
/// pressure q.
#[derive(Debug, Clone, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Aircraft {
    /// Wing loading m/S (kg/m²).
    pub wing_loading_kg_m2: f64,
    /// Lift-curve slope C_Lα (1/rad).
    pub lift_slope_per_rad: f64,
    /// σ of the relative error of the lift model (mass and lift slope unknown to the filter;
    /// a random constant per flight in the simulator), percent.
    pub lift_model_sigma_pct: f64,
}

impl Aircraft {
    /// `(m/S)·g/C_Lα` (Pa·rad): α = this × n / q.
    pub fn alpha_coefficient(&self) -> f64 {
        self.wing_loading_kg_m2 * 9.806_65 / self.lift_slope_per_rad
    }
}

#[derive(Debug, Clone, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct VerticalDamping {
    /// Natural period-setting time constant of the pure INS's baro-damped vertical loop (s).
    pub time_constant_s: f64,
}

/// All error sources of the model.
#[derive(Debug, Clone, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct ErrorSources {
    pub initial_sigma: InitialSigma,
    pub gyro: Gyro,
    pub accelerometer: Accelerometer,
    pub baro: Baro,
    pub air_data: AirData,
    pub flux_valve: FluxValve,
    pub aircraft: Aircraft,
    pub wind_model_i: WindModel,
    pub wind_model_ii: WindModel,
    pub vertical_damping: VerticalDamping,
}

/// Which of the paper's wind models (`"I"`, `"II"` in files and on the command line).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, serde::Serialize)]
pub enum WindModelId {
    I,
    II,
}

impl WindModelId {
    pub const ALL: [WindModelId; 2] = [WindModelId::I, WindModelId::II];

    /// The name files and the command line use (serde's variant name).
    pub fn name(self) -> &'static str {
        match self {
            WindModelId::I => "I",
            WindModelId::II => "II",
        }
    }
}

impl std::fmt::Display for WindModelId {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

impl ErrorSources {
    pub fn wind(&self, id: WindModelId) -> &WindModel {
        match id {
            WindModelId::I => &self.wind_model_i,
            WindModelId::II => &self.wind_model_ii,
        }
    }
}

/// Conversions to SI.
pub mod si {
    use super::*;
    pub fn arcmin(x: f64) -> f64 {
        x * ARCMIN
    }
    pub fn to_arcmin(rad: f64) -> f64 {
        rad / ARCMIN
    }
    pub fn deg_h(x: f64) -> f64 {
        x * DEG_PER_H
    }
    pub fn to_deg_h(rad_s: f64) -> f64 {
        rad_s / DEG_PER_H
    }
    pub fn kmh(x: f64) -> f64 {
        x * KMH
    }
    /// km/h/√h → m/s/√s.
    pub fn kmh_per_sqrt_h(x: f64) -> f64 {
        x * KMH / 60.0
    }
}

impl ErrorSources {
    /// Reads and validates a `config/nav.toml`-style file.
    pub fn load(path: &std::path::Path) -> Result<Self, ConfigError> {
        Self::from_source(&ConfigSource::read(path)?)
    }

    /// Parses and validates `config/nav.toml`-style text; errors name the origin, key, line and
    /// reason.
    pub fn from_source(src: &ConfigSource) -> Result<Self, ConfigError> {
        let sources: ErrorSources = src.parse()?;
        sources.validate().map_err(|e| src.invalid(e))?;
        Ok(sources)
    }

    fn validate(&self) -> Result<(), Invalid> {
        let checks = [
            ("gyro.markov_tau_s", self.gyro.markov_tau_s),
            (
                "air_data.reference_interval_s",
                self.air_data.reference_interval_s,
            ),
            ("air_data.gust_tau_s", self.air_data.gust_tau_s),
            ("wind_model_i.lf_tau_s", self.wind_model_i.lf_tau_s),
            ("wind_model_ii.lf_tau_s", self.wind_model_ii.lf_tau_s),
            (
                "vertical_damping.time_constant_s",
                self.vertical_damping.time_constant_s,
            ),
            (
                "aircraft.wing_loading_kg_m2",
                self.aircraft.wing_loading_kg_m2,
            ),
            (
                "aircraft.lift_slope_per_rad",
                self.aircraft.lift_slope_per_rad,
            ),
        ];
        for (k, v) in checks {
            positive(k, v)?;
        }
        let s = &self.initial_sigma;
        let sigmas = [
            ("initial_sigma.velocity_mps", &s.velocity_mps[..]),
            ("initial_sigma.attitude_arcmin", &s.attitude_arcmin[..]),
            (
                "initial_sigma.lat_arcmin",
                std::slice::from_ref(&s.lat_arcmin),
            ),
            (
                "initial_sigma.lon_arcmin",
                std::slice::from_ref(&s.lon_arcmin),
            ),
            (
                "initial_sigma.inertial_height_m",
                std::slice::from_ref(&s.inertial_height_m),
            ),
            ("gyro.bias_sigma_deg_h", &self.gyro.bias_sigma_deg_h[..]),
            ("gyro.markov_sigma_deg_h", &self.gyro.markov_sigma_deg_h[..]),
            (
                "accelerometer.white_noise_kmh_per_sqrt_h",
                std::slice::from_ref(&self.accelerometer.white_noise_kmh_per_sqrt_h),
            ),
            (
                "baro.bias_sigma_m",
                std::slice::from_ref(&self.baro.bias_sigma_m),
            ),
            (
                "baro.random_walk_m_per_sqrt_s",
                std::slice::from_ref(&self.baro.random_walk_m_per_sqrt_s),
            ),
            (
                "air_data.gust_rms_kmh",
                std::slice::from_ref(&self.air_data.gust_rms_kmh),
            ),
            (
                "air_data.altitude_noise_m",
                std::slice::from_ref(&self.air_data.altitude_noise_m),
            ),
            (
                "flux_valve.noise_deg",
                std::slice::from_ref(&self.flux_valve.noise_deg),
            ),
            (
                "flux_valve.index_sigma_deg",
                std::slice::from_ref(&self.flux_valve.index_sigma_deg),
            ),
            (
                "flux_valve.one_cycle_sigma_deg",
                std::slice::from_ref(&self.flux_valve.one_cycle_sigma_deg),
            ),
            (
                "flux_valve.two_cycle_sigma_deg",
                std::slice::from_ref(&self.flux_valve.two_cycle_sigma_deg),
            ),
            (
                "air_data.tas_scale_sigma_pct",
                std::slice::from_ref(&self.air_data.tas_scale_sigma_pct),
            ),
            (
                "air_data.tas_bias_sigma_mps",
                std::slice::from_ref(&self.air_data.tas_bias_sigma_mps),
            ),
            (
                "air_data.vane_noise_deg",
                std::slice::from_ref(&self.air_data.vane_noise_deg),
            ),
            (
                "aircraft.lift_model_sigma_pct",
                std::slice::from_ref(&self.aircraft.lift_model_sigma_pct),
            ),
            (
                "wind_model_i.mean_sigma_kmh",
                &self.wind_model_i.mean_sigma_kmh[..],
            ),
            (
                "wind_model_i.lf_sigma_kmh",
                &self.wind_model_i.lf_sigma_kmh[..],
            ),
            (
                "wind_model_ii.mean_sigma_kmh",
                &self.wind_model_ii.mean_sigma_kmh[..],
            ),
            (
                "wind_model_ii.lf_sigma_kmh",
                &self.wind_model_ii.lf_sigma_kmh[..],
            ),
        ];
        for (k, vs) in sigmas {
            if let Some(i) = vs.iter().position(|v| !(v.is_finite() && *v >= 0.0)) {
                // An array's element by its index, so the line is the element's.
                let key = if vs.len() > 1 {
                    format!("{k}[{i}]")
                } else {
                    k.to_string()
                };
                return Err(Invalid::new(
                    key,
                    format!("a standard deviation must be finite and ≥ 0, got {}", vs[i]),
                ));
            }
        }
        let v = self.flux_valve.declination_deg;
        if !v.is_finite() {
            return Err(Invalid::new(
                "flux_valve.declination_deg",
                format!("must be finite, got {v}"),
            ));
        }
        Ok(())
    }
}
