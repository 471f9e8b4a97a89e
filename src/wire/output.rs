//! The one list of what the gateway sends: its periodic outputs ([`Output`]) and its commands to
//! the INS ([`Command`]). The configuration tables, rates, timers, writers and the report's CSV
//! names are indexed by them; a new output frame is a row here, a function that fills it in
//! `engine/outputs.rs`, and its DBC and configuration (`docs/engine.md`, "Adding an output").

use super::fields::{self, FieldSpec};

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
        specs: fields::NAV,
    },
    GroupInfo {
        name: "wind",
        table: "outputs.wind",
        specs: fields::WIND,
    },
    GroupInfo {
        name: "sigma",
        table: "outputs.sigma",
        specs: fields::SIGMA,
    },
    GroupInfo {
        name: "status",
        table: "outputs.status",
        specs: fields::STATUS,
    },
];

/// The commands, in [`Command`] order.
pub const COMMANDS: [GroupInfo; Command::N] = [
    GroupInfo {
        name: "reset",
        table: "commands.reset",
        specs: fields::RESET,
    },
    GroupInfo {
        name: "drift",
        table: "commands.drift",
        specs: fields::DRIFT,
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
