//! What a run leaves behind, reviewed: library code, no arguments and no exit codes (the
//! `adins` verbs in [`crate::cli`] parse, locate files, call this and print).
//!
//! - [`replay`]: a candump log through the engine, driven as the daemon drives it (the loop
//!   behind `adins replay` and `adins report`).
//! - [`cycles`]: a log's frames assembled into source cycles as the engine assembles them, one
//!   row per cycle in SI (`adins decode --wide`, the report's source CSV files).
//! - [`format`]: numbers, times and hex appended to an output buffer, fast (decode and CSVs).
//! - [`session`]: a recorded session reviewed (`adins report`): the page, the CSV files and
//!   the summary with its verdict.
//! - [`plot`]: a plot described as data and drawn as SVG.

pub mod cycles;
pub mod format;
pub mod plot;
pub mod replay;
pub mod session;
