//! `adins replay LOG`: a candump -L log through the engine, as fast as the CPU goes, driven
//! exactly as the daemon drives it: every line moves the receive clock (timers fire at their
//! deadlines between frames), frames the gateway itself sent (its configured outputs and
//! commands) are not fed back in, and the end
//! of the log is where the daemon stopped (its timers run up to it, then the final status).
//! The frames the engine would have sent go to `DIR/sent.log` (stamped with the receive time
//! of what caused them), its state history to `DIR/states.csv`, its final status to
//! `DIR/status.json` ([`crate::review::replay_files`]). Deterministic: the same log gives
//! bit-identical output. The loop is [`crate::review::replay::replay`], which `adins report`
//! drives too.
//!
//! Exit status 3 (the outputs are written all the same) when the log held no decodable frame,
//! or when the engine never navigated (no INS cycle accepted, or never aligned) unless
//! `--allow-no-nav`.

use super::exit;
use super::files;
use crate::config::search::FileArg;
use crate::review;
use anyhow::{Result, bail};
use std::path::PathBuf;

#[derive(Debug, clap::Args)]
pub struct ReplayArgs {
    /// candump -L log (`-` for stdin).
    pub log: PathBuf,
    /// Gateway configuration: a file, or a name on the search path (config/NAME.toml).
    #[arg(long, value_name = "FILE|NAME", default_value = "gateway")]
    pub config: FileArg,
    /// Output directory.
    #[arg(long, default_value = "out/replay")]
    pub out: PathBuf,
    /// Interval of states.csv rows, in source time (s).
    #[arg(long, default_value_t = 1.0)]
    pub record_interval: f64,
    /// Exit 0 even if the engine never navigated (no INS cycle accepted, or the coarse
    /// alignment never completed); a log without a decodable frame still exits 3.
    #[arg(long)]
    pub allow_no_nav: bool,
    /// Post-flight smoothing: a fixed-interval (RTS) smoother over the log's engine session,
    /// an epoch every this many seconds of INS time, written as `smoothed.csv` (every state with
    /// its σ beside the filter's, as `adins sim` writes it); 0: off. Memory: one epoch record per
    /// interval.
    #[arg(long, value_name = "S", default_value_t = 0.0)]
    pub smoother_interval: f64,
}

pub use crate::review::replay::ReplayCounts;

pub fn run(args: ReplayArgs) -> Result<std::process::ExitCode> {
    if !(args.record_interval > 0.0 && args.record_interval.is_finite()) {
        bail!("--record-interval must be a positive number of seconds");
    }
    if !(args.smoother_interval >= 0.0 && args.smoother_interval.is_finite()) {
        return Err(exit::usage(
            "--smoother-interval must be a number of seconds ≥ 0 (0: no smoothing)",
        ));
    }
    let cfg = files::gateway(&args.config)?;
    let input = files::open_log(&args.log)?;
    let log = args.log.display().to_string();
    let replayed = review::replay_files::write(
        cfg,
        input,
        &log,
        &args.out,
        args.record_interval,
        (args.smoother_interval > 0.0).then_some(args.smoother_interval),
        &mut |e| eprintln!("{log}: {e}"),
    )?;
    if let Some(why) = replayed.no_smoothing {
        eprintln!("replay: no smoothing: {why}");
    }
    let (n, outcome) = (replayed.counts, replayed.outcome);
    eprintln!(
        "replay: {} lines, {} frames ({} fed, {} sent by the gateway skipped), {} malformed lines; {} frames sent; wrote {}",
        n.lines,
        n.frames,
        n.fed,
        n.own_skipped,
        n.malformed_lines,
        n.sent,
        args.out.display()
    );
    if let Some(why) = outcome.failed_check(args.allow_no_nav) {
        return Err(exit::checks_failed(format!(
            "{}: {why} ({} lines, {} frames, {} malformed lines)",
            args.log.display(),
            n.lines,
            n.frames,
            n.malformed_lines
        )));
    }
    Ok(std::process::ExitCode::SUCCESS)
}
