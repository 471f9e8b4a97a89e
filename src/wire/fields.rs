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

/// A summed field (most are).
pub(super) const fn f(
    name: &'static str,
    quantity: Quantity,
    need: Need,
    doc: &'static str,
) -> FieldSpec {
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
