//! adins — air data–inertial integrated navigation (Zheng & Qin, 1986) as a hardware-in-the-loop
//! SocketCAN gateway.
//!
//! # Layout
//!
//! The folders follow the data path:
//!
//! - [`can`]: CAN frames and candump `-L` logs (and, at the edge, SocketCAN transports).
//! - [`codec`]: ARINC 429 words, the DBC-driven frame codec and the units it knows.
//! - [`wire`]: the wire as configuration — every field the gateway reads or sends, its physical
//!   quantity, compiled against the DBC signals a gateway configuration maps it to; the writers
//!   that put fields into frames (the gateway's outputs and commands, the rig's devices).
//! - [`nav`]: the navigation core — earth model, the paper's 15-state error model, the Kalman
//!   filter, measurement models and pulse feedback. Pure math: no I/O, no clock.
//! - [`sim`]: the simulated aircraft — trajectory generator, platform INS, air data computer,
//!   flux valve, wind. Pure and seeded: the same seed gives the same run, bit for bit.
//! - [`engine`]: the sans-IO gateway: frames in, frames out, time through its timers
//!   (`poll_timeout`/`handle_timeout`); each source (INS, air data, flux valve) in its own part,
//!   phase, limits, resets, outputs and status.
//! - [`rig`]: the simulated aircraft's devices as CAN frames (the `sim` world behind a DBC).
//! - [`driver`]: the engine and the rig on real buses — the gateway daemon and the rig's
//!   real-time loop, SocketCAN sockets, links and their outages, record file, status JSON,
//!   control, systemd notify.
//! - [`review`]: what a run leaves behind, as library code (no arguments, no exit codes): a
//!   candump log replayed through the engine (the loop behind `adins replay` and `adins
//!   report`), a session's report, the sim's files and plots, with one state-table writer and
//!   one plot canvas.
//! - [`cli`]: the `adins` subcommands, thin shells over the library: arguments, file lookup,
//!   printing and exit codes.
//! - [`config`]: reading configuration files (gateway, error sources, scenarios, DBC) one way:
//!   serde derives, then the owner's validation, every error with file, key path and line;
//!   found through one search path that ends with the defaults built into the binary.
//!
//! `nav` and `sim` import nothing from `can`, `codec` or tokio.

pub mod can;
pub mod cli;
pub mod codec;
pub mod config;
pub mod driver;
pub mod engine;
pub mod nav;
pub mod review;
pub mod rig;
pub mod sim;
pub mod wire;
