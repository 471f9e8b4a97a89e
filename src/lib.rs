//! adins — air data–inertial integrated navigation (Zheng & Qin, 1986) as a hardware-in-the-loop
//! SocketCAN gateway.
//!
//! # Layout
//!
//! The folders follow the data path:
//!
//! - [`can`]: CAN frames, error frames and candump `-L` logs: data only, no OS I/O.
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
//! - [`replay`]: a candump log through the engine, driven as the daemon drives it (the loop
//!   behind `adins replay` and `adins report`).
//! - [`cli`]: the `adins` subcommands, thin shells over the library.
//! - [`config`]: reading configuration files (gateway, error sources, scenarios, DBC) one way:
//!   serde derives, then the owner's validation, every error with file, key path and line;
//!   found through one search path that ends with the defaults built into the binary.
//!
//! No module imports one above it in the order `can`, `codec`, `config`, `wire`, `nav`, `sim`,
//! `engine`, `rig`, `replay`, `driver`, `cli`; `nav` imports only `config`, `sim` only `config`
//! and `nav`, and neither names tokio or socketcan. `tests/layering.rs` holds this, and that no
//! files import each other round a circle.
//!
//! Outside `src/`: `dbc/` the frame catalog, `config/` the gateway configurations, error sources
//! and scenarios (both built into the binary by `build.rs`), `packaging/` the systemd unit,
//! logrotate snippet and Grafana dashboard, `vcan-scripts/` the vcan setup, the prerequisite
//! check and the QEMU runner; `tests/`, `benches/`, and `docs/` (the README says where to start).

pub mod can;
pub mod cli;
pub mod codec;
pub mod config;
pub mod driver;
pub mod engine;
pub mod nav;
pub mod replay;
pub mod rig;
pub mod sim;
pub mod wire;
