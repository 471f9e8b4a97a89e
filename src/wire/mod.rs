//! The wire as configuration: which DBC signals carry which field of each source the gateway
//! reads, each output it sends and each command, compiled against the catalog at start-up with
//! a unit check. The engine assembles and writes frames by it; the simulated rig publishes and
//! reads frames by the same compiled mapping, so a remapped configuration moves both.

pub mod compile;
pub mod fields;
pub mod group;
pub mod output;
pub mod sensor;
pub mod writer;

pub use compile::{CompiledGroup, CompiledSource, Term};
pub use fields::{Combine, FieldSpec, Need};
pub use group::Group;
pub use output::{Command, Output};
pub use sensor::{PerSensor, Sensor};
pub use writer::GroupWriter;
