//! What a run leaves behind, reviewed: library code, no arguments and no exit codes (the
//! `adins` verbs in [`crate::cli`] parse, locate files, call this and print).
//!
//! - [`replay`]: a candump log through the engine, driven as the daemon drives it (the loop
//!   behind `adins replay` and `adins report`); [`replay_files`]: what `adins replay` writes.
//! - [`cycles`]: a log's frames assembled into source cycles as the engine assembles them, one
//!   row per cycle in SI (`adins decode --wide`, the report's source CSV files).
//! - [`format`]: numbers, times and hex appended to an output buffer, fast (decode and CSVs).
//! - [`session`]: a recorded session reviewed (`adins report`): the page, the CSV files and
//!   the summary with its verdict.
//! - [`flight`]: what `adins sim` leaves behind (`states.csv`, `smoothed.csv`, the plots, the
//!   bus log), and the one writer of state tables that `adins replay`'s `states.csv` uses too.
//! - [`plot`]: the SVG surface every plot is drawn on, and a plot described as data (the
//!   report's figures).

pub mod cycles;
pub mod flight;
pub mod format;
pub mod plot;
pub mod replay;
pub mod replay_files;
pub mod session;
