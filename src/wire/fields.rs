//! The vocabulary of the wire: every quantity the gateway reads or sends, grouped as the
//! configuration maps them (`[ins.fields]`, `[outputs.nav]`, `[commands.reset]`, …), each with
//! its physical quantity (checked against the DBC signal's unit at load) and whether it must be
//! mapped. Rust names these fields, never a CAN signal.

use crate::codec::units::Quantity;
use Quantity::*;

/// Whether a field must be mapped.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Need {
    /// Always.
    Always,
    /// When the gateway closes the loop (`filter.feedback = true`).
    Feedback,
    /// Never: read or sent when mapped.
    Optional,
}

/// How a field's signals make its value.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Combine {
    /// The signals add up to the value (a coarse standard word and a fine residual).
    Sum,
    /// Every signal carries the whole value (a reset set's sequence number, once per frame).
    Each,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct FieldSpec {
    pub name: &'static str,
    pub quantity: Quantity,
    pub need: Need,
    pub combine: Combine,
    pub doc: &'static str,
}

const fn f(name: &'static str, quantity: Quantity, need: Need, doc: &'static str) -> FieldSpec {
    FieldSpec {
        name,
        quantity,
        need,
        combine: Combine::Sum,
        doc,
    }
}

use Need::{Always, Feedback, Optional};

/// Positions of the INS fields in [`INS`].
pub mod ins {
    pub const LAT: usize = 0;
    pub const LON: usize = 1;
    pub const ALT: usize = 2;
    pub const VEL_N: usize = 3;
    pub const VEL_E: usize = 4;
    pub const VEL_U: usize = 5;
    pub const PITCH: usize = 6;
    pub const ROLL: usize = 7;
    pub const HEADING: usize = 8;
    pub const F_FORWARD: usize = 9;
    pub const F_RIGHT: usize = 10;
    pub const F_UP: usize = 11;
    pub const ACK_SEQ: usize = 12;
    pub const RATE_PITCH: usize = 13;
    pub const RATE_ROLL: usize = 14;
    pub const RATE_YAW: usize = 15;
    pub const MODE: usize = 16;
    pub const VALID: usize = 17;
    pub const RESET_PENDING: usize = 18;
    pub const RESET_COUNT: usize = 19;
    /// The fields a navigation sample needs.
    pub const NAV_FIELDS: u32 = (1 << ACK_SEQ) - 1;
}

pub const INS: &[FieldSpec] = &[
    f("lat", Angle, Always, "latitude"),
    f("lon", Angle, Always, "longitude"),
    f("alt", Length, Always, "inertial altitude"),
    f(
        "vel_n",
        Speed,
        Always,
        "north velocity, north positive (as ARINC 429 label 366)",
    ),
    f(
        "vel_e",
        Speed,
        Always,
        "east velocity, east positive (as ARINC 429 label 367)",
    ),
    f(
        "vel_u",
        Speed,
        Always,
        "vertical velocity, up positive (as ARINC 429 label 365)",
    ),
    f(
        "pitch",
        Angle,
        Always,
        "pitch, nose up positive (as ARINC 429 label 324)",
    ),
    f(
        "roll",
        Angle,
        Always,
        "roll, right wing down positive (as ARINC 429 label 325)",
    ),
    f(
        "heading",
        Angle,
        Always,
        "true (platform) heading, clockwise from north (as ARINC 429 label 314)",
    ),
    f(
        "f_forward",
        Acceleration,
        Always,
        "body specific force along the nose, forward positive (as ARINC 429 label 331)",
    ),
    f(
        "f_right",
        Acceleration,
        Always,
        "body specific force to the right, right positive (as ARINC 429 label 332)",
    ),
    f(
        "f_up",
        Acceleration,
        Always,
        "body specific force up (normal), up positive: +1 g in level flight (as ARINC 429 label 333)",
    ),
    f(
        "ack_seq",
        Dimensionless,
        Feedback,
        "sequence number of the last reset set applied",
    ),
    f(
        "rate_pitch",
        AngularRate,
        Optional,
        "body pitch rate, nose up positive (as ARINC 429 label 326)",
    ),
    f(
        "rate_roll",
        AngularRate,
        Optional,
        "body roll rate, right wing down positive (as ARINC 429 label 327)",
    ),
    f(
        "rate_yaw",
        AngularRate,
        Optional,
        "body yaw rate, nose right positive (as ARINC 429 label 330)",
    ),
    f("mode", Dimensionless, Optional, "INS mode word"),
    f("valid", Dimensionless, Optional, "INS valid flag"),
    f(
        "reset_pending",
        Dimensionless,
        Optional,
        "a reset set partly received",
    ),
    f(
        "reset_count",
        Dimensionless,
        Optional,
        "reset sets applied (wrapping)",
    ),
];

/// Positions of the air-data fields in [`ADC`].
pub mod adc {
    pub const TAS: usize = 0;
    pub const BARO_ALT: usize = 1;
    pub const CAS: usize = 2;
    pub const MACH: usize = 3;
    pub const SAT: usize = 4;
    pub const ALT_RATE: usize = 5;
    pub const ALPHA: usize = 6;
    pub const BETA: usize = 7;
    /// The fields a sample needs.
    pub const NEEDED: u32 = (1 << TAS) | (1 << BARO_ALT);
}

pub const ADC: &[FieldSpec] = &[
    f("tas", Speed, Always, "true airspeed"),
    f("baro_alt", Length, Always, "barometric (pressure) altitude"),
    f("cas", Speed, Optional, "computed airspeed"),
    f("mach", Dimensionless, Optional, "Mach number"),
    f("sat", Temperature, Optional, "static air temperature"),
    f("alt_rate", Speed, Optional, "barometric altitude rate"),
    f(
        "alpha",
        Angle,
        Optional,
        "angle of attack, nose above the air velocity (the fusion resolves TAS through it; \
         without it, through its lift model)",
    ),
    f(
        "beta",
        Angle,
        Optional,
        "sideslip, air velocity to the right of the nose (0 without it)",
    ),
];

/// Positions of the flux-valve fields in [`FLUX_VALVE`].
pub mod flux_valve {
    pub const MAGNETIC_HEADING: usize = 0;
}

pub const FLUX_VALVE: &[FieldSpec] = &[f(
    "magnetic_heading",
    Angle,
    Always,
    "magnetic heading, clockwise from magnetic north (as ARINC 429 label 320)",
)];

/// Positions in [`NAV`].
pub mod nav {
    pub const LAT: usize = 0;
    pub const LON: usize = 1;
    pub const ALT: usize = 2;
    pub const VEL_N: usize = 3;
    pub const VEL_E: usize = 4;
    pub const VEL_U: usize = 5;
}

pub const NAV: &[FieldSpec] = &[
    f("lat", Angle, Optional, "corrected latitude"),
    f("lon", Angle, Optional, "corrected longitude"),
    f("alt", Length, Optional, "stabilised altitude"),
    f("vel_n", Speed, Optional, "corrected north velocity"),
    f("vel_e", Speed, Optional, "corrected east velocity"),
    f("vel_u", Speed, Optional, "stabilised vertical velocity"),
];

/// Positions in [`WIND`].
pub mod wind {
    pub const SPEED: usize = 0;
    pub const DIRECTION: usize = 1;
    pub const EAST: usize = 2;
    pub const NORTH: usize = 3;
}

pub const WIND: &[FieldSpec] = &[
    f("speed", Speed, Optional, "wind speed"),
    f(
        "direction",
        Angle,
        Optional,
        "direction the wind blows from, true",
    ),
    f("east", Speed, Optional, "wind east component"),
    f("north", Speed, Optional, "wind north component"),
];

/// Positions in [`SIGMA`].
pub mod sigma {
    pub const POSITION: usize = 0;
    pub const VELOCITY: usize = 1;
    pub const ATTITUDE: usize = 2;
    pub const ALTITUDE: usize = 3;
}

pub const SIGMA: &[FieldSpec] = &[
    f("position", Length, Optional, "horizontal position error 1σ"),
    f("velocity", Speed, Optional, "horizontal velocity error 1σ"),
    f(
        "attitude",
        Angle,
        Optional,
        "attitude error 1σ, largest axis",
    ),
    f("altitude", Length, Optional, "altitude error 1σ"),
];

/// Positions in [`STATUS`].
pub mod status {
    pub const PHASE: usize = 0;
    // 1–3: each sensor's `<short>_ok` ([`crate::wire::sensor::SensorInfo::ok`]).
    pub const HEARTBEAT: usize = 4;
    pub const FUSED: usize = 5;
    pub const REJECTED: usize = 6;
}

pub const STATUS: &[FieldSpec] = &[
    f(
        "phase",
        Dimensionless,
        Optional,
        "engine phase (0 INIT … 5 FAULT)",
    ),
    f("adc_ok", Dimensionless, Optional, "air data alive"),
    f("ins_ok", Dimensionless, Optional, "INS alive"),
    f("fv_ok", Dimensionless, Optional, "flux valve alive"),
    f(
        "heartbeat",
        Dimensionless,
        Optional,
        "status counter (wrapping)",
    ),
    f(
        "fused",
        Dimensionless,
        Optional,
        "measurements fused (wrapping)",
    ),
    f(
        "rejected",
        Dimensionless,
        Optional,
        "measurements rejected (wrapping)",
    ),
];

/// Positions in [`RESET`]: the nine components in send order, then the sequence number.
pub mod reset {
    pub const DLON: usize = 7;
    pub const COMPONENTS: usize = 9;
    pub const SEQUENCE: usize = 9;
}

pub const RESET: &[FieldSpec] = &[
    f("dv_e", Speed, Feedback, "east velocity reset"),
    f("dv_n", Speed, Feedback, "north velocity reset"),
    f("dv_u", Speed, Feedback, "up velocity reset"),
    f("phi_e", Angle, Feedback, "platform tilt reset about east"),
    f("phi_n", Angle, Feedback, "platform tilt reset about north"),
    f("phi_u", Angle, Feedback, "platform azimuth reset"),
    f("dlat", Angle, Feedback, "latitude reset"),
    f("dlon", Angle, Feedback, "longitude reset"),
    f("dh", Length, Feedback, "altitude reset"),
    FieldSpec {
        name: "sequence",
        quantity: Dimensionless,
        need: Feedback,
        combine: Combine::Each,
        doc: "the set's sequence number, in every frame of the set",
    },
];

pub const DRIFT: &[FieldSpec] = &[
    f(
        "x",
        AngularRate,
        Feedback,
        "gyro drift compensation x (absolute)",
    ),
    f(
        "y",
        AngularRate,
        Feedback,
        "gyro drift compensation y (absolute)",
    ),
    f(
        "z",
        AngularRate,
        Feedback,
        "gyro drift compensation z (absolute)",
    ),
];
