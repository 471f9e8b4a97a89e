//! The one list of what the gateway sends: its periodic outputs ([`Output`]) and its commands to
//! the INS ([`Command`]). The configuration tables, rates, timers, writers and the report's CSV
//! names are indexed by them; a new output frame is a row here, a function that fills it in
//! `engine/outputs.rs`, and its DBC and configuration (`docs/engine.md`, "Adding an output").

use super::fields::{Combine, FieldSpec, Need, f};
use crate::codec::units::Quantity::*;
use Need::{Feedback, Optional};

/// A periodic output frame group.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Output {
    Nav = 0,
    Wind = 1,
    Sigma = 2,
    Status = 3,
}

/// A command group to the INS.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Command {
    Reset = 0,
    Drift = 1,
}

/// What names an output or a command.
#[derive(Debug)]
pub struct GroupInfo {
    /// Short name: the report's CSV file, the timer's name.
    pub name: &'static str,
    /// The configuration table that maps its fields.
    pub table: &'static str,
    pub specs: &'static [FieldSpec],
}

/// The outputs, in [`Output`] order; each is sent at `outputs.<name>_rate_hz`.
pub const OUTPUTS: [GroupInfo; Output::N] = [
    GroupInfo {
        name: "nav",
        table: "outputs.nav",
        specs: NAV,
    },
    GroupInfo {
        name: "wind",
        table: "outputs.wind",
        specs: WIND,
    },
    GroupInfo {
        name: "sigma",
        table: "outputs.sigma",
        specs: SIGMA,
    },
    GroupInfo {
        name: "status",
        table: "outputs.status",
        specs: STATUS,
    },
];

/// The commands, in [`Command`] order.
pub const COMMANDS: [GroupInfo; Command::N] = [
    GroupInfo {
        name: "reset",
        table: "commands.reset",
        specs: RESET,
    },
    GroupInfo {
        name: "drift",
        table: "commands.drift",
        specs: DRIFT,
    },
];

impl Output {
    pub const N: usize = 4;
    pub const ALL: [Output; Output::N] = [Output::Nav, Output::Wind, Output::Sigma, Output::Status];

    pub fn index(self) -> usize {
        self as usize
    }
    pub fn info(self) -> &'static GroupInfo {
        &OUTPUTS[self as usize]
    }
    pub fn name(self) -> &'static str {
        self.info().name
    }
}

impl Command {
    pub const N: usize = 2;
    pub const ALL: [Command; Command::N] = [Command::Reset, Command::Drift];

    pub fn index(self) -> usize {
        self as usize
    }
    pub fn info(self) -> &'static GroupInfo {
        &COMMANDS[self as usize]
    }
    pub fn name(self) -> &'static str {
        self.info().name
    }
}

// The fields of each output and command, with the positions the engine writes them at.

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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tables_are_in_enum_order_and_named_after_their_keys() {
        for (i, o) in Output::ALL.iter().enumerate() {
            assert_eq!(o.index(), i);
            assert_eq!(o.info().table, format!("outputs.{}", o.name()));
        }
        for (i, c) in Command::ALL.iter().enumerate() {
            assert_eq!(c.index(), i);
            assert_eq!(c.info().table, format!("commands.{}", c.name()));
        }
    }
}
