//! Small statistics shared by the summary and the Monte Carlo report: a value at the two
//! times the paper reads (end of cruise, landing), σ as a drift rate, chi-square bounds.

use serde::Serialize;

/// A figure at the two times the paper reads it.
#[derive(Debug, Clone, Copy, Serialize, PartialEq)]
pub struct AtEnds {
    pub end_of_cruise: f64,
    pub landing: f64,
}

/// σ (m) → nmi per hour of flight at time `t`.
pub fn rate(sigma_m: f64, t: f64) -> f64 {
    sigma_m / 1852.0 / (t / 3600.0)
}

/// Chi-square quantile by the Wilson–Hilferty approximation (accurate to < 0.5 % for k ≥ 10).
pub fn chi2_quantile(k: f64, z: f64) -> f64 {
    let a = 2.0 / (9.0 * k);
    k * (1.0 - a + z * a.sqrt()).powi(3)
}
