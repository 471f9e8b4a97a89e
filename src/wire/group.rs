//! A group of fields as the configuration maps them: a sensor's (`[ins.fields]` …), an
//! output's (`[outputs.nav]` …) or a command's (`[commands.reset]` …), over the one sensor and
//! output lists.

use super::fields::{FieldSpec, Need};
use super::output::{Command, Output};
use super::sensor::Sensor;

/// A group of fields: one per sensor the gateway reads, per output it sends, per command.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Group {
    Sensor(Sensor),
    Output(Output),
    Command(Command),
}

impl Group {
    /// Every group: the sensors, the outputs, the commands.
    pub fn all() -> impl Iterator<Item = Group> {
        Sensor::ALL
            .into_iter()
            .map(Group::Sensor)
            .chain(Output::ALL.into_iter().map(Group::Output))
            .chain(Command::ALL.into_iter().map(Group::Command))
    }

    /// The configuration table that maps this group's fields.
    pub fn key(self) -> &'static str {
        match self {
            Group::Sensor(s) => s.fields_key(),
            Group::Output(o) => o.info().table,
            Group::Command(c) => c.info().table,
        }
    }

    /// A short name: the sensor's configuration table, the output's or command's name.
    pub fn name(self) -> &'static str {
        match self {
            Group::Sensor(s) => s.key(),
            Group::Output(o) => o.name(),
            Group::Command(c) => c.name(),
        }
    }

    pub fn specs(self) -> &'static [FieldSpec] {
        match self {
            Group::Sensor(s) => s.specs(),
            Group::Output(o) => o.info().specs,
            Group::Command(c) => c.info().specs,
        }
    }

    pub fn index(self, name: &str) -> Option<usize> {
        self.specs().iter().position(|s| s.name == name)
    }
}

/// Every group's fields as the Markdown table of `docs/equipment.md` (kept equal by a test):
/// the configuration key, what must be mapped, the quantity and the DBC units accepted for it.
pub fn reference_table() -> String {
    let mut t = String::from(
        "| table | field | mapped | quantity | DBC units accepted | what it is |\n|---|---|---|---|---|---|\n",
    );
    for g in Group::all() {
        for s in g.specs() {
            let need = match s.need {
                Need::Always => "always",
                Need::Feedback => "closed loop",
                Need::Optional => "optional",
            };
            t += &format!(
                "| `[{}]` | `{}` | {need} | {} | {} | {} |\n",
                g.key(),
                s.name,
                s.quantity.name(),
                s.quantity.units(),
                s.doc
            );
        }
    }
    t
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::wire::fields::*;
    use crate::wire::output::*;

    #[test]
    fn named_positions_match_the_tables() {
        for (g, i, name) in [
            (Group::Sensor(Sensor::Ins), ins::LAT, "lat"),
            (Group::Sensor(Sensor::Ins), ins::HEADING, "heading"),
            (Group::Sensor(Sensor::Ins), ins::F_UP, "f_up"),
            (Group::Sensor(Sensor::Ins), ins::ACK_SEQ, "ack_seq"),
            (Group::Sensor(Sensor::Ins), ins::RATE_YAW, "rate_yaw"),
            (Group::Sensor(Sensor::Ins), ins::RESET_COUNT, "reset_count"),
            (Group::Sensor(Sensor::Adc), adc::TAS, "tas"),
            (Group::Sensor(Sensor::Adc), adc::BARO_ALT, "baro_alt"),
            (Group::Sensor(Sensor::Adc), adc::ALT_RATE, "alt_rate"),
            (
                Group::Sensor(Sensor::FluxValve),
                flux_valve::MAGNETIC_HEADING,
                "magnetic_heading",
            ),
            (Group::Output(Output::Nav), nav::VEL_U, "vel_u"),
            (Group::Output(Output::Wind), wind::NORTH, "north"),
            (Group::Output(Output::Sigma), sigma::ALTITUDE, "altitude"),
            (Group::Output(Output::Status), status::REJECTED, "rejected"),
            (Group::Command(Command::Reset), reset::SEQUENCE, "sequence"),
            (Group::Command(Command::Reset), reset::DLON, "dlon"),
        ] {
            assert_eq!(g.specs()[i].name, name, "{g:?}");
        }
        assert_eq!(INS.len(), ins::RESET_COUNT + 1);
        assert_eq!(RESET.len(), reset::COMPONENTS + 1);
        // Every field before ack_seq is needed to navigate.
        assert!(INS[..ins::ACK_SEQ].iter().all(|s| s.need == Need::Always));
        for g in Group::all() {
            assert!(g.specs().len() <= 32, "{g:?}: fields are a u32 bit set");
        }
    }
}
