//! Truth trajectory: a kinematic point mass with coordinated attitude, stepped at the INS rate.
//!
//! # Model
//!
//! The aircraft is described by its speed V (ground speed; wind is the air data computer's
//! business), flight-path angle γ_fp, track ψ and position (L, λ, h). Attitude is coordinated:
//! heading = track, pitch = flight-path angle (angle of attack and sideslip taken as 0, so the
//! nose points along the velocity), roll = bank angle μ.
//!
//! Every segment of a [`Scenario`] is planned when it starts (from the exact state there) as a
//! sum of *pulses*: trapezoids with smooth (cycloidal) edges of length `transition_s`, in
//!
//! - tangential acceleration V̇ and vertical rate ḣ (accelerate, climb, descend, land, cruise):
//!   γ_fp = asin(ḣ/V); the vertical-rate ramps are stretched beyond `transition_s` where
//!   needed to keep the vertical acceleration within `vertical_accel_g`;
//! - bank μ (level turn): cos μ = 1/n, ψ̇ = g₀ tan μ / V, V and h constant;
//! - normal load-factor excess Δn = n − cos γ_fp (pull-up, dive): V γ̇_fp = g₀ Δn.
//!
//! g₀ is the normal gravity at the segment's start point: the trajectory is a prescribed path,
//! and freezing g₀ per segment lets a segment's end (speed, altitude, heading change, pitch
//! back to level) be computed in closed form. The specific force reported by [`TruthSample`]
//! uses the local gravity, so the load factor seen by the INS differs from the commanded one by
//! the gravity change along the segment (< 1e-5 relative in the paper's turns).
//!
//! Because each pulse starts and ends at zero with zero slope and curvature, the controls are
//! C² in time and every joint is straight, level, unaccelerated flight: velocity and attitude
//! are C², the acceleration and Euler rates C¹ (jerk and angular acceleration continuous).
//!
//! V, γ_fp, μ and their rates are analytic functions of time within a segment; heading and
//! position are integrated with RK4 at the INS rate (steps are split at segment joints, so every
//! segment starts from an exactly integrated state). `acc` and `euler_rate` in a sample are the
//! analytic derivatives at the sample time.

use std::f64::consts::TAU;

use nalgebra::{Matrix3, Vector3};

use crate::config::Invalid;
use crate::nav::earth;
use crate::sim::scenario::{MAX_ALT_M, MAX_FLIGHT_PATH_RAD, Scenario, Segment};

/// One instant of the truth.
#[derive(Debug, Clone, Copy)]
pub struct TruthSample {
    /// Time since the scenario start (s).
    pub t: f64,
    /// Geodetic latitude and longitude (rad), height above the WGS-84 ellipsoid (m).
    pub lat: f64,
    pub lon: f64,
    pub h: f64,
    /// Ground velocity, ENU (m/s).
    pub vel: Vector3<f64>,
    /// d(vel)/dt of the ENU components (m/s²), analytic.
    pub acc: Vector3<f64>,
    /// True heading ψ in (−π, π], clockwise from north (rad).
    pub heading: f64,
    /// Pitch θ, nose up positive (rad).
    pub pitch: f64,
    /// Roll γ, right wing down positive (rad).
    pub roll: f64,
    /// Euler angle rates in the order (dγ/dt roll, dθ/dt pitch, dψ/dt heading), rad/s.
    pub euler_rate: Vector3<f64>,
    /// Index of the active segment in the scenario (at a joint, the segment that begins).
    pub segment: usize,
    /// True inside a level-turn segment (roll-in and roll-out included).
    pub turning: bool,
}

pub use crate::nav::attitude::{c_b_n, rot_x, rot_y};
pub use crate::nav::sensors::wrap_pi;

impl TruthSample {
    /// Body → ENU direction cosine matrix.
    pub fn c_b_n(&self) -> Matrix3<f64> {
        c_b_n(self.heading, self.pitch, self.roll)
    }

    /// Ground speed |vel| (m/s).
    pub fn speed(&self) -> f64 {
        self.vel.norm()
    }

    /// Local normal gravity magnitude (m/s²).
    pub fn gravity(&self) -> f64 {
        earth::gravity(self.lat, self.h)
    }

    /// Specific force in ENU: f^n = acc + (2ω_ie + ω_en) × vel − g^n with g^n = (0, 0, −g).
    pub fn specific_force_nav(&self) -> Vector3<f64> {
        let w = 2.0 * earth::omega_ie(self.lat) + earth::omega_en(self.lat, self.h, &self.vel);
        self.acc + w.cross(&self.vel) + Vector3::new(0.0, 0.0, self.gravity())
    }

    /// Specific force in body axes, C_n^b f^n (what ideal accelerometers strapped down would
    /// read).
    pub fn specific_force_body(&self) -> Vector3<f64> {
        self.c_b_n().transpose() * self.specific_force_nav()
    }

    /// Body rate relative to the navigation frame, body axes (rad/s), from the Euler angles and
    /// rates: with C_b^n = A·B·D (A = R_z(−ψ), B = R_x(θ), D = R_y(γ)),
    /// ω_nb^b = Dᵀ Bᵀ (0, 0, −ψ̇) + Dᵀ (θ̇, 0, 0) + (0, γ̇, 0).
    pub fn omega_nb_body(&self) -> Vector3<f64> {
        let d_t = rot_y(self.roll).transpose();
        let b_t = rot_x(self.pitch).transpose();
        let (roll_rate, pitch_rate, heading_rate) =
            (self.euler_rate.x, self.euler_rate.y, self.euler_rate.z);
        d_t * (b_t * Vector3::new(0.0, 0.0, -heading_rate) + Vector3::new(pitch_rate, 0.0, 0.0))
            + Vector3::new(0.0, roll_rate, 0.0)
    }

    /// Body rate relative to inertial space, body axes: ω_nb^b + C_n^b (ω_ie + ω_en).
    pub fn omega_ib_body(&self) -> Vector3<f64> {
        let w_in = earth::omega_ie(self.lat) + earth::omega_en(self.lat, self.h, &self.vel);
        self.omega_nb_body() + self.c_b_n().transpose() * w_in
    }

    /// |f| / g: the load factor (1 in straight level flight, 1/cos μ in a level turn).
    pub fn load_factor(&self) -> f64 {
        self.specific_force_nav().norm() / self.gravity()
    }
}

/// A trapezoid with smooth edges ([`rise`]), in time relative to the segment start: zero
/// before `start`, rising over `ramp` to `amp`, holding for `hold`, falling over `ramp`.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
struct Pulse {
    start: f64,
    ramp: f64,
    hold: f64,
    amp: f64,
}

impl Pulse {
    /// A pulse whose integral is `delta`, with |amplitude| ≤ `limit`, starting at 0. When
    /// `delta` is too small to reach `limit` within two ramps the amplitude is lowered (the
    /// hold is then empty).
    fn for_change(delta: f64, limit: f64, ramp: f64) -> Pulse {
        if delta == 0.0 {
            return Pulse::default();
        }
        let hold = delta.abs() / limit - ramp;
        if hold >= 0.0 {
            Pulse {
                start: 0.0,
                ramp,
                hold,
                amp: limit.copysign(delta),
            }
        } else {
            Pulse {
                start: 0.0,
                ramp,
                hold: 0.0,
                amp: delta / ramp,
            }
        }
    }

    /// A pulse with integral `delta` lasting exactly `total` (ramps shortened to total/2 if
    /// needed).
    fn spanning(delta: f64, total: f64, ramp: f64) -> Pulse {
        if delta == 0.0 {
            return Pulse::default();
        }
        let ramp = ramp.min(total / 2.0);
        Pulse {
            start: 0.0,
            ramp,
            hold: total - 2.0 * ramp,
            amp: delta / (total - ramp),
        }
    }

    fn end(&self) -> f64 {
        if self.amp == 0.0 {
            self.start
        } else {
            self.start + 2.0 * self.ramp + self.hold
        }
    }

    /// Integral over the whole pulse.
    fn area(&self) -> f64 {
        self.amp * (self.ramp + self.hold)
    }

    fn value(&self, tau: f64) -> f64 {
        let u = tau - self.start;
        if self.amp == 0.0 || u <= 0.0 {
            return 0.0;
        }
        let end = 2.0 * self.ramp + self.hold;
        if u < self.ramp {
            self.amp * rise(u / self.ramp)
        } else if u <= self.ramp + self.hold {
            self.amp
        } else if u < end {
            self.amp * rise((end - u) / self.ramp)
        } else {
            0.0
        }
    }

    fn deriv(&self, tau: f64) -> f64 {
        let u = tau - self.start;
        if self.amp == 0.0 || u <= 0.0 {
            return 0.0;
        }
        let end = 2.0 * self.ramp + self.hold;
        let k = self.amp / self.ramp;
        if u < self.ramp {
            k * rise_slope(u / self.ramp)
        } else if u <= self.ramp + self.hold {
            0.0
        } else if u < end {
            -k * rise_slope((end - u) / self.ramp)
        } else {
            0.0
        }
    }

    fn integral(&self, tau: f64) -> f64 {
        let u = tau - self.start;
        if self.amp == 0.0 || u <= 0.0 {
            return 0.0;
        }
        let end = 2.0 * self.ramp + self.hold;
        let edge = |w: f64| self.ramp * rise_integral(w / self.ramp);
        if u < self.ramp {
            self.amp * edge(u)
        } else if u <= self.ramp + self.hold {
            self.amp * (self.ramp / 2.0 + (u - self.ramp))
        } else if u < end {
            self.area() - self.amp * edge(end - u)
        } else {
            self.area()
        }
    }
}

/// Pulse edge 0 → 1 on [0, 1]: the cycloidal ramp s − sin(2πs)/(2π). Its slope and its
/// curvature are zero at both ends, so pulses are C² in time: the acceleration and Euler rates
/// built from them are C¹ (jerk and angular acceleration continuous), and finite differences of
/// the samples converge at second order everywhere, corners included.
fn rise(s: f64) -> f64 {
    s - (TAU * s).sin() / TAU
}

/// d rise / ds = 1 − cos 2πs (peak 2 at s = ½).
fn rise_slope(s: f64) -> f64 {
    1.0 - (TAU * s).cos()
}

/// ∫₀ˢ rise = s²/2 + (cos 2πs − 1)/(2π)²; ½ at s = 1 (an edge covers half its box).
fn rise_integral(s: f64) -> f64 {
    s * s / 2.0 + ((TAU * s).cos() - 1.0) / (TAU * TAU)
}

/// How a segment moves, as pulses in the segment's local time.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Motion {
    /// Straight flight: tangential acceleration (m/s²) and vertical rate (m/s).
    Straight { accel: Pulse, vrate: Pulse },
    /// Level coordinated turn: bank angle (rad).
    Turn { bank: Pulse },
    /// Vertical-plane manoeuvre at constant speed: two load-factor-excess pulses (push and
    /// pull, in the order flown).
    Vertical { first: Pulse, second: Pulse },
}

/// A planned segment.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Plan {
    t0: f64,
    t1: f64,
    /// Speed at t0 (m/s).
    v0: f64,
    /// Normal gravity at the segment's start point (m/s²).
    g0: f64,
    motion: Motion,
}

/// Speed, flight-path angle, bank and their rates at one instant.
#[derive(Debug, Clone, Copy)]
struct Kin {
    v: f64,
    v_dot: f64,
    gam: f64,
    gam_dot: f64,
    mu: f64,
    mu_dot: f64,
    psi_dot: f64,
}

impl Plan {
    fn kin(&self, t: f64) -> Kin {
        let tau = t - self.t0;
        match self.motion {
            Motion::Straight { accel, vrate } => {
                let v = self.v0 + accel.integral(tau);
                let v_dot = accel.value(tau);
                let r = vrate.value(tau);
                let r_dot = vrate.deriv(tau);
                let gam = (r / v).asin();
                // d/dt asin(r/V) = (ṙV − rV̇) / (V² cos γ)
                let gam_dot = (r_dot * v - r * v_dot) / (v * v * gam.cos());
                Kin {
                    v,
                    v_dot,
                    gam,
                    gam_dot,
                    mu: 0.0,
                    mu_dot: 0.0,
                    psi_dot: 0.0,
                }
            }
            Motion::Turn { bank } => {
                let mu = bank.value(tau);
                Kin {
                    v: self.v0,
                    v_dot: 0.0,
                    gam: 0.0,
                    gam_dot: 0.0,
                    mu,
                    mu_dot: bank.deriv(tau),
                    psi_dot: self.g0 * mu.tan() / self.v0,
                }
            }
            Motion::Vertical { first, second } => {
                let k = self.g0 / self.v0;
                Kin {
                    v: self.v0,
                    v_dot: 0.0,
                    gam: k * (first.integral(tau) + second.integral(tau)),
                    gam_dot: k * (first.value(tau) + second.value(tau)),
                    mu: 0.0,
                    mu_dot: 0.0,
                    psi_dot: 0.0,
                }
            }
        }
    }
}

impl Kin {
    fn velocity(&self, psi: f64) -> Vector3<f64> {
        let (sp, cp) = psi.sin_cos();
        let (sg, cg) = self.gam.sin_cos();
        self.v * Vector3::new(cg * sp, cg * cp, sg)
    }

    /// d/dt of the ENU velocity components: V̇·u + V·(∂u/∂γ·γ̇ + ∂u/∂ψ·ψ̇).
    fn acceleration(&self, psi: f64) -> Vector3<f64> {
        let (sp, cp) = psi.sin_cos();
        let (sg, cg) = self.gam.sin_cos();
        let u = Vector3::new(cg * sp, cg * cp, sg);
        let du_dgam = Vector3::new(-sg * sp, -sg * cp, cg);
        let du_dpsi = Vector3::new(cg * cp, -cg * sp, 0.0);
        self.v_dot * u + self.v * (du_dgam * self.gam_dot + du_dpsi * self.psi_dot)
    }
}

/// The integrated part of the state: heading (unwrapped) and position.
#[derive(Debug, Clone, Copy, PartialEq)]
struct State {
    psi: f64,
    lat: f64,
    lon: f64,
    h: f64,
}

impl State {
    fn add(&self, d: &[f64; 4], s: f64) -> State {
        State {
            psi: self.psi + s * d[0],
            lat: self.lat + s * d[1],
            lon: self.lon + s * d[2],
            h: self.h + s * d[3],
        }
    }
}

fn derivative(plan: &Plan, t: f64, s: &State) -> [f64; 4] {
    let k = plan.kin(t);
    let rate = earth::position_rate(s.lat, s.h, &k.velocity(s.psi));
    [k.psi_dot, rate.x, rate.y, rate.z]
}

/// One classical RK4 step of the state from `ta` to `tb` under `plan`.
fn rk4(plan: &Plan, ta: f64, tb: f64, s: &State) -> State {
    let h = tb - ta;
    let k1 = derivative(plan, ta, s);
    let k2 = derivative(plan, ta + h / 2.0, &s.add(&k1, h / 2.0));
    let k3 = derivative(plan, ta + h / 2.0, &s.add(&k2, h / 2.0));
    let k4 = derivative(plan, tb, &s.add(&k3, h));
    let mut d = [0.0; 4];
    for i in 0..4 {
        d[i] = (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]) / 6.0;
    }
    s.add(&d, h)
}

/// ∫₀^ramp tan(μ_max · rise(u/ramp)) du, by composite Simpson (the integrand is smooth; 2000
/// intervals leave an error far below the RK4 heading error).
fn bank_ramp_tan_integral(mu_max: f64, ramp: f64) -> f64 {
    const N: usize = 2000;
    let h = ramp / N as f64;
    let f = |u: f64| (mu_max * rise(u / ramp)).tan();
    let mut sum = f(0.0) + f(ramp);
    for i in 1..N {
        let w = if i % 2 == 1 { 4.0 } else { 2.0 };
        sum += w * f(i as f64 * h);
    }
    sum * h / 3.0
}

/// Load-factor excess for a pull at peak load factor `n_g`: at the hold's level end the
/// remaining pitch change is g₀·Δn·ramp/(2V), so Δn = n_g − cos(g₀·Δn·ramp/(2V)) makes the
/// load factor there exactly n_g (fixed point; the map is a strong contraction).
fn pull_excess(n_g: f64, g0: f64, v0: f64, ramp: f64) -> f64 {
    let mut dn = n_g - 1.0;
    for _ in 0..100 {
        dn = n_g - (g0 * dn * ramp / (2.0 * v0)).cos();
    }
    dn
}

/// The aircraft's truth, stepped at the INS rate.
#[derive(Debug, Clone)]
pub struct Trajectory {
    rate_hz: f64,
    plans: Vec<Plan>,
    n_steps: u64,
    k: u64,
    seg: usize,
    state: State,
}

/// The state at the scenario start.
fn initial_state(scn: &Scenario) -> State {
    State {
        psi: scn.start.heading_deg.to_radians(),
        lat: scn.start.lat_deg.to_radians(),
        lon: scn.start.lon_deg.to_radians(),
        h: scn.start.alt_m,
    }
}

/// Segment start conditions used in planning.
struct SegStart {
    t0: f64,
    v0: f64,
    state: State,
}

fn plan_segment(scn: &Scenario, i: usize, at: &SegStart) -> Result<Plan, Invalid> {
    let err = |k: &str, reason: String| Invalid::new(format!("segments[{i}].{k}"), reason);
    let ramp = scn.transition_s;
    let (t0, v0, h0) = (at.t0, at.v0, at.state.h);
    let g0 = earth::gravity(at.state.lat, h0);
    // Ramp length for a vertical-rate pulse of amplitude `rate`: the cycloidal edge's peak
    // slope is 2·rate/ramp, which is the peak vertical acceleration.
    let vertical_ramp = |rate: f64| ramp.max(2.0 * rate.abs() / (scn.vertical_accel_g * g0));
    // Length of a segment given by `duration_s` or `until_s`.
    let timed = |duration: Option<f64>, until: Option<f64>| -> Result<f64, Invalid> {
        match (duration, until) {
            (Some(d), _) => Ok(d),
            (None, Some(u)) if u > t0 => Ok(u - t0),
            (None, Some(u)) => Err(err(
                "until_s",
                format!("{u} s is not after the segment's start at {t0:.3} s"),
            )),
            (None, None) => Err(err("duration_s", "missing field".to_string())),
        }
    };
    let check_path_angle = |key: &str, vrate: &Pulse, accel: &Pulse| {
        let v_min = v0.min(v0 + accel.area());
        let max_rate = v_min * MAX_FLIGHT_PATH_RAD.sin();
        if vrate.amp.abs() > max_rate {
            Err(err(
                key,
                format!(
                    "a vertical rate of {:.2} m/s at {v_min:.1} m/s would need a flight-path \
                     angle above {:.0}°; at most {max_rate:.2} m/s",
                    vrate.amp.abs(),
                    MAX_FLIGHT_PATH_RAD.to_degrees()
                ),
            ))
        } else {
            Ok(())
        }
    };

    let (motion, length) = match &scn.segments[i] {
        Segment::Accelerate {
            to_speed_mps,
            accel_mps2,
        } => {
            let dv = to_speed_mps - v0;
            if dv.abs() < 1e-9 {
                return Err(err(
                    "to_speed_mps",
                    format!("the aircraft is already at {v0:.3} m/s (empty segment)"),
                ));
            }
            let accel = Pulse::for_change(dv, *accel_mps2, ramp);
            (
                Motion::Straight {
                    accel,
                    vrate: Pulse::default(),
                },
                accel.end(),
            )
        }
        seg @ (Segment::Climb {
            to_alt_m,
            rate_mps,
            to_speed_mps,
            accel_mps2,
        }
        | Segment::Descend {
            to_alt_m,
            rate_mps,
            to_speed_mps,
            accel_mps2,
        }) => {
            let dh = to_alt_m - h0;
            let climb = matches!(seg, Segment::Climb { .. });
            if climb && dh <= 0.0 {
                return Err(err(
                    "to_alt_m",
                    format!(
                        "{to_alt_m} m is not above the altitude at the segment's start ({h0:.1} m)"
                    ),
                ));
            }
            if !climb && dh >= 0.0 {
                return Err(err(
                    "to_alt_m",
                    format!(
                        "{to_alt_m} m is not below the altitude at the segment's start ({h0:.1} m)"
                    ),
                ));
            }
            let vrate = Pulse::for_change(dh, *rate_mps, vertical_ramp(*rate_mps));
            let accel = match (to_speed_mps, accel_mps2) {
                (Some(v), Some(a)) => Pulse::for_change(v - v0, *a, ramp),
                _ => Pulse::default(),
            };
            check_path_angle("rate_mps", &vrate, &accel)?;
            (
                Motion::Straight { accel, vrate },
                vrate.end().max(accel.end()),
            )
        }
        Segment::LevelTurn {
            load_factor,
            direction,
            duration_s,
            heading_change_deg,
            until_s,
        } => {
            let mu_max = (1.0 / load_factor).acos();
            let tan_max = mu_max.tan();
            let hold = match heading_change_deg {
                Some(dpsi) => {
                    let need = dpsi.to_radians() * v0 / g0;
                    let ramps = 2.0 * bank_ramp_tan_integral(mu_max, ramp);
                    let hold = (need - ramps) / tan_max;
                    if hold < 0.0 {
                        return Err(err(
                            "heading_change_deg",
                            format!(
                                "rolling in and out at {load_factor} g over {ramp} s already \
                                 turns {:.2}° at {v0:.1} m/s; give a larger change",
                                (ramps * g0 / v0).to_degrees()
                            ),
                        ));
                    }
                    hold
                }
                None => {
                    let total = timed(*duration_s, *until_s)?;
                    if total < 2.0 * ramp {
                        let k = if duration_s.is_some() {
                            "duration_s"
                        } else {
                            "until_s"
                        };
                        return Err(err(
                            k,
                            format!(
                                "the turn lasts {total:.3} s, shorter than roll-in plus \
                                 roll-out (2 × transition_s = {} s)",
                                2.0 * ramp
                            ),
                        ));
                    }
                    total - 2.0 * ramp
                }
            };
            let bank = Pulse {
                start: 0.0,
                ramp,
                hold,
                amp: direction.sign() * mu_max,
            };
            (Motion::Turn { bank }, 2.0 * ramp + hold)
        }
        seg @ (Segment::PullUp {
            normal_accel_g,
            pitch_change_deg,
            hold_s,
            push_g,
        }
        | Segment::Dive {
            normal_accel_g,
            pitch_change_deg,
            hold_s,
            push_g,
        }) => {
            let up = matches!(seg, Segment::PullUp { .. });
            // Pitch change expressed as ∫Δn dt (s), since V γ̇ = g₀ Δn.
            let area = pitch_change_deg.to_radians() * v0 / g0;
            let dn_pull = pull_excess(*normal_accel_g, g0, v0, ramp);
            let pull_hold = area / dn_pull - ramp;
            if pull_hold < 0.0 {
                return Err(err(
                    "pitch_change_deg",
                    format!(
                        "too small to reach {normal_accel_g} g at {v0:.1} m/s with {ramp} s \
                         transitions; at least {:.2}°",
                        (dn_pull * ramp * g0 / v0).to_degrees()
                    ),
                ));
            }
            let pull = Pulse {
                start: 0.0,
                ramp,
                hold: pull_hold,
                amp: dn_pull,
            };
            let push_limit = 1.0 - push_g.unwrap_or(0.0);
            let push = Pulse::for_change(-area, push_limit, ramp);
            let (first, mut second) = if up { (pull, push) } else { (push, pull) };
            second.start = first.end() + hold_s.unwrap_or(0.0);
            (Motion::Vertical { first, second }, second.end())
        }
        Segment::Cruise {
            duration_s,
            until_s,
        } => (
            Motion::Straight {
                accel: Pulse::default(),
                vrate: Pulse::default(),
            },
            timed(*duration_s, *until_s)?,
        ),
        Segment::Land {
            to_alt_m,
            to_speed_mps,
            duration_s,
            until_s,
        } => {
            let total = timed(*duration_s, *until_s)?;
            if *to_alt_m > h0 {
                return Err(err(
                    "to_alt_m",
                    format!(
                        "{to_alt_m} m is above the altitude at the segment's start ({h0:.1} m)"
                    ),
                ));
            }
            // The mean rate over the segment sets the ramp; the pulse then peaks slightly
            // above it, so the vertical acceleration stays close to the limit.
            let mean_rate = (to_alt_m - h0) / total;
            let vrate = Pulse::spanning(to_alt_m - h0, total, vertical_ramp(mean_rate));
            let accel = Pulse::spanning(to_speed_mps - v0, total, ramp);
            let key = if duration_s.is_some() {
                "duration_s"
            } else {
                "until_s"
            };
            check_path_angle(key, &vrate, &accel)?;
            (Motion::Straight { accel, vrate }, total)
        }
    };
    Ok(Plan {
        t0,
        t1: t0 + length,
        v0,
        g0,
        motion,
    })
}

/// Plans every segment by flying the scenario once with the same integrator the stepping uses
/// (so each plan is made from the exact state at its start, bit for bit as stepping reaches it).
fn plan_all(scn: &Scenario) -> Result<Vec<Plan>, Invalid> {
    let rate = scn.ins_rate_hz;
    let grid = |k: u64| k as f64 / rate;
    let mut plans = Vec::with_capacity(scn.segments.len());
    let mut at = SegStart {
        t0: 0.0,
        v0: scn.start.speed_mps,
        state: initial_state(scn),
    };
    for i in 0..scn.segments.len() {
        let plan = plan_segment(scn, i, &at)?;
        let mut s = at.state;
        let mut tc = plan.t0;
        let mut k = (tc * rate).floor() as u64;
        while grid(k) <= tc {
            k += 1;
        }
        let (mut h_min, mut h_max) = (s.h, s.h);
        loop {
            let tn = grid(k);
            let tb = tn.min(plan.t1);
            s = rk4(&plan, tc, tb, &s);
            h_min = h_min.min(s.h);
            h_max = h_max.max(s.h);
            tc = tb;
            if tn >= plan.t1 {
                break;
            }
            k += 1;
        }
        if h_min < 0.0 || h_max > MAX_ALT_M {
            return Err(Invalid::new(
                format!("segments[{i}]"),
                format!(
                    "the {} segment flies from {h_min:.1} m to {h_max:.1} m, outside [0, {MAX_ALT_M}] m",
                    scn.segments[i].kind()
                ),
            ));
        }
        at = SegStart {
            t0: plan.t1,
            v0: plan.kin(plan.t1).v,
            state: s,
        };
        plans.push(plan);
    }
    Ok(plans)
}

impl Trajectory {
    /// Plans the scenario. Panics if it cannot be flown; scenarios read by
    /// [`crate::sim::scenario_file`] have been checked already. Use [`Trajectory::try_new`] for
    /// scenarios built in code.
    pub fn new(scenario: &Scenario) -> Self {
        Trajectory::try_new(scenario)
            .unwrap_or_else(|e| panic!("invalid scenario {}: {e}", scenario.name))
    }

    /// Checks the scenario's values and plans it, or says which key makes it unflyable and why.
    pub fn try_new(scenario: &Scenario) -> Result<Self, Invalid> {
        scenario.check()?;
        let plans = plan_all(scenario)?;
        let duration = plans.last().map_or(0.0, |p| p.t1);
        // Sample times are k / rate; the last one is the last grid point not after the end
        // (the tolerance keeps an end that is a whole number of steps from being lost to
        // rounding).
        let n_steps = (duration * scenario.ins_rate_hz + 1e-9).floor() as u64;
        Ok(Trajectory {
            rate_hz: scenario.ins_rate_hz,
            plans,
            n_steps,
            k: 0,
            seg: 0,
            state: initial_state(scenario),
        })
    }

    /// Step length 1 / ins_rate_hz (s).
    pub fn dt(&self) -> f64 {
        1.0 / self.rate_hz
    }

    /// Total scenario time (s): the end of the last segment.
    pub fn duration(&self) -> f64 {
        self.plans.last().map_or(0.0, |p| p.t1)
    }

    /// Number of steps [`Trajectory::step`] will take.
    pub fn steps(&self) -> u64 {
        self.n_steps
    }

    fn time(&self, k: u64) -> f64 {
        k as f64 / self.rate_hz
    }

    /// The current sample (t = 0 before the first step).
    pub fn sample(&self) -> TruthSample {
        let t = self.time(self.k);
        let plan = &self.plans[self.seg];
        let kin = plan.kin(t);
        let s = &self.state;
        TruthSample {
            t,
            lat: s.lat,
            lon: s.lon,
            h: s.h,
            vel: kin.velocity(s.psi),
            acc: kin.acceleration(s.psi),
            heading: wrap_pi(s.psi),
            pitch: kin.gam,
            roll: kin.mu,
            euler_rate: Vector3::new(kin.mu_dot, kin.gam_dot, kin.psi_dot),
            segment: self.seg,
            turning: matches!(plan.motion, Motion::Turn { .. }),
        }
    }

    /// Advances one step and returns the new sample; `None` once the end is reached.
    pub fn step(&mut self) -> Option<TruthSample> {
        if self.k >= self.n_steps {
            return None;
        }
        let tn = self.time(self.k + 1);
        let mut tc = self.time(self.k);
        let last = self.plans.len() - 1;
        // Split the step at segment joints, exactly as planning did.
        loop {
            let plan = &self.plans[self.seg];
            if plan.t1 < tn && self.seg < last {
                self.state = rk4(plan, tc, plan.t1, &self.state);
                tc = plan.t1;
                self.seg += 1;
            } else {
                self.state = rk4(plan, tc, tn, &self.state);
                if plan.t1 == tn && self.seg < last {
                    self.seg += 1;
                }
                break;
            }
        }
        self.k += 1;
        Some(self.sample())
    }

    /// [start, end] (s) of each level-turn segment, roll-in and roll-out included (the full
    /// load factor holds from start + transition_s to end − transition_s).
    pub fn turn_intervals(&self) -> Vec<(f64, f64)> {
        self.plans
            .iter()
            .filter(|p| matches!(p.motion, Motion::Turn { .. }))
            .map(|p| (p.t0, p.t1))
            .collect()
    }

    /// [start, end] (s) of every segment, in scenario order.
    pub fn segment_intervals(&self) -> Vec<(f64, f64)> {
        self.plans.iter().map(|p| (p.t0, p.t1)).collect()
    }
}

#[cfg(test)]
#[path = "trajectory_tests.rs"]
mod tests;
