//! What `adins replay` leaves in its directory: the frames the engine would have sent
//! (`sent.log`, stamped with the receive time of what caused them), its state history
//! (`states.csv`, [`EngineStates`]), its final status (`status.json`) and, when asked for, the
//! post-flight smoother's epochs (`smoothed.csv`, the format `adins sim` writes). Every file is
//! written beside and renamed into place at the end.

use crate::can::candump::{LogRecord, LogWriter, ReadError, Timestamp};
use crate::can::frame::Frame;
use crate::engine::config::GatewayConfig;
use crate::engine::{Engine, RxTime};
use crate::review::flight::engine_states::EngineStates;
use crate::review::flight::states::smoothed_csv;
use crate::review::replay::{Observer, Outcome, ReplayCounts};
use anyhow::{Context, Result};
use std::io::{BufRead, BufWriter};
use std::path::Path;

/// What the replay keeps: the frames the engine sent, and its states every interval.
struct Keep<'a> {
    tx_iface: String,
    sent: LogWriter<BufWriter<std::fs::File>>,
    states: EngineStates,
    smoother_interval: Option<f64>,
    malformed: &'a mut dyn FnMut(&ReadError),
}

impl Observer for Keep<'_> {
    fn start(&mut self, engine: &mut Engine) {
        if let Some(iv) = self.smoother_interval {
            engine.navigator_mut().record_for_smoothing(iv);
        }
    }
    fn malformed(&mut self, _line: u64, e: &ReadError) -> Result<()> {
        (self.malformed)(e);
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

/// What the replay read and did, and why `smoothed.csv` is missing if it was asked for.
pub struct Replayed {
    pub counts: ReplayCounts,
    pub outcome: Outcome,
    pub no_smoothing: Option<&'static str>,
}

/// Replays `input` (named `log` in errors) through a fresh engine on `cfg` into the directory
/// `out`: rows of `states.csv` every `record_interval` s of source time, `smoothed.csv` with an
/// epoch every `smoother_interval` s if given. `malformed` sees each malformed line, skipped.
pub fn write<R: BufRead>(
    cfg: GatewayConfig,
    input: R,
    log: &str,
    out: &Path,
    record_interval: f64,
    smoother_interval: Option<f64>,
    malformed: &mut dyn FnMut(&ReadError),
) -> Result<Replayed> {
    std::fs::create_dir_all(out).with_context(|| format!("creating {}", out.display()))?;
    let tmp = |n: &str| out.join(format!(".{n}.tmp"));
    let mut keep = Keep {
        tx_iface: cfg.file.bus.tx.clone(),
        sent: LogWriter::new(BufWriter::new(std::fs::File::create(tmp("sent.log"))?)),
        states: EngineStates::create(&tmp("states.csv"), record_interval)?,
        smoother_interval,
        malformed,
    };
    let (mut n, outcome, engine) = crate::review::replay::replay(cfg, input, &mut keep)
        .with_context(|| format!("reading {log}"))?;
    n.sessions = keep.states.sessions;
    keep.sent.flush()?;
    keep.states.finish()?;
    let status = serde_json::json!({ "replay": &n, "engine": engine.status() });
    std::fs::write(tmp("status.json"), serde_json::to_string_pretty(&status)?)?;
    let mut names = vec!["sent.log", "states.csv", "status.json"];
    let mut no_smoothing = None;
    if keep.smoother_interval.is_some() {
        match engine.navigator().smoothed() {
            Some(epochs) if !epochs.is_empty() => {
                let csv = smoothed_csv(epochs.iter().map(|e| (e, None)))?;
                std::fs::write(tmp("smoothed.csv"), csv)?;
                names.push("smoothed.csv");
            }
            // A restart starts a new navigator: its history is gone.
            _ => {
                no_smoothing = Some(if n.sessions > 1 {
                    "the engine restarted during the log (the smoother covers one session)"
                } else {
                    "no epoch was recorded (the engine never navigated)"
                })
            }
        }
    }
    for name in names {
        std::fs::rename(tmp(name), out.join(name))?;
    }
    Ok(Replayed {
        counts: n,
        outcome,
        no_smoothing,
    })
}
