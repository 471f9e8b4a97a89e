//! `adins replay LOG`: a candump -L log through the engine, as fast as the CPU goes, driven
//! exactly as the daemon drives it: every line moves the receive clock (timers fire at their
//! deadlines between frames), frames the gateway itself sent (its configured outputs and
//! commands) are not fed back in, and the end
//! of the log is where the daemon stopped (its timers run up to it, then the final status).
//! The frames the engine would have sent go to `DIR/sent.log` (stamped with the receive time
//! of what caused them), its state history to `DIR/states.csv`, its final status to
//! `DIR/status.json`. Deterministic: the same log gives bit-identical output. The loop is
//! [`crate::review::replay::replay`], which `adins report` drives too.
//!
//! Exit status 3 (the outputs are written all the same) when the log held no decodable frame,
//! or when the engine never navigated (no INS cycle accepted, or never aligned) unless
//! `--allow-no-nav`.

use super::exit;
use super::files;
use crate::can::candump::{LogRecord, LogWriter, ReadError, Timestamp};
use crate::can::frame::Frame;
use crate::config::search::FileArg;
use crate::engine::{Engine, RxTime};
use crate::review::flight::engine_states::EngineStates;
use crate::review::flight::states::smoothed_csv;
use crate::review::replay::Observer;
use anyhow::{Context, Result, bail};
use std::io::BufWriter;
use std::path::{Path, PathBuf};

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

/// What `adins replay` keeps: the frames the engine sent, and its states every interval.
struct Keep<'a> {
    log: &'a Path,
    tx_iface: String,
    sent: LogWriter<BufWriter<std::fs::File>>,
    states: EngineStates,
    smoother_interval: Option<f64>,
}

impl Observer for Keep<'_> {
    fn start(&mut self, engine: &mut Engine) {
        if let Some(iv) = self.smoother_interval {
            engine.navigator_mut().record_for_smoothing(iv);
        }
    }
    fn malformed(&mut self, _line: u64, e: &ReadError) -> Result<()> {
        eprintln!("{}: {e}", self.log.display());
        Ok(())
    }
    fn sent(&mut self, t: RxTime, f: &Frame) -> Result<()> {
        let rec = LogRecord::new(Timestamp::from_secs_f64(t.secs()), &self.tx_iface, *f)?;
        self.sent.write(&rec)?;
        Ok(())
    }
    fn step(&mut self, _rec: &LogRecord, _fed: bool, engine: &Engine) -> Result<()> {
        self.states.row(engine)
    }
}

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
    std::fs::create_dir_all(&args.out)
        .with_context(|| format!("creating {}", args.out.display()))?;
    let tmp = |n: &str| args.out.join(format!(".{n}.tmp"));
    let mut keep = Keep {
        log: &args.log,
        tx_iface: cfg.file.bus.tx.clone(),
        sent: LogWriter::new(BufWriter::new(std::fs::File::create(tmp("sent.log"))?)),
        states: EngineStates::create(&tmp("states.csv"), args.record_interval)?,
        smoother_interval: (args.smoother_interval > 0.0).then_some(args.smoother_interval),
    };
    let (mut n, outcome, engine) = crate::review::replay::replay(cfg, input, &mut keep)
        .with_context(|| format!("reading {}", args.log.display()))?;
    n.sessions = keep.states.sessions;
    keep.sent.flush()?;
    keep.states.finish()?;
    let status = serde_json::json!({ "replay": &n, "engine": engine.status() });
    std::fs::write(tmp("status.json"), serde_json::to_string_pretty(&status)?)?;
    let mut names = vec!["sent.log", "states.csv", "status.json"];
    if keep.smoother_interval.is_some() {
        match engine.navigator().smoothed() {
            Some(epochs) if !epochs.is_empty() => {
                let csv = smoothed_csv(epochs.iter().map(|e| (e, None)))?;
                std::fs::write(tmp("smoothed.csv"), csv)?;
                names.push("smoothed.csv");
            }
            // A restart starts a new navigator: its history is gone.
            _ => eprintln!(
                "replay: no smoothing: {}",
                if n.sessions > 1 {
                    "the engine restarted during the log (the smoother covers one session)"
                } else {
                    "no epoch was recorded (the engine never navigated)"
                }
            ),
        }
    }
    for name in names {
        std::fs::rename(tmp(name), args.out.join(name))?;
    }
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
