//! The `adins` subcommands, each a thin shell over the library.

pub mod check;
mod choices;
pub mod decode;
pub mod docs;
pub mod exit;
pub mod export;
mod files;
mod logging;
pub mod replay;
pub mod report;
pub mod rig;
pub mod run;
pub mod sim;
pub mod top;

pub use logging::{LogFormat, Logging, init_logging};
