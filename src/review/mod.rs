//! What a run leaves behind, reviewed: library code, no arguments and no exit codes (the
//! `adins` verbs in [`crate::cli`] parse, locate files, call this and print).
//!
//! - [`replay`]: a candump log through the engine, driven as the daemon drives it (the loop
//!   behind `adins replay` and `adins report`).

pub mod replay;
