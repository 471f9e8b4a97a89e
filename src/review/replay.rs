//! A candump log through the engine, driven exactly as the daemon drives it: every line moves
//! the receive clock (timers fire at their deadlines between frames), frames the gateway itself
//! sent (its configured outputs and commands) are not fed back in, and the end of the log is
//! where the daemon stopped (its timers run up to it, then the final status).
//!
//! `adins replay` and `adins report` both drive the engine with [`replay`]; what each keeps of
//! the run is its [`Observer`]'s business. The loop itself decides nothing for them, so the two
//! verbs see the same engine, step for step.

use crate::can::candump::{LogReader, LogRecord, ReadError};
use crate::can::frame::Frame;
use crate::engine::config::GatewayConfig;
use crate::engine::drive::{self, Fed, OwnFrames, Sink};
use crate::engine::{Engine, Phase, RxTime};
use std::io::BufRead;

/// What the replay read and did.
#[derive(Debug, Default, Clone, serde::Serialize)]
pub struct ReplayCounts {
    pub lines: u64,
    pub frames: u64,
    pub fed: u64,
    pub own_skipped: u64,
    pub malformed_lines: u64,
    pub sent: u64,
    /// Engine sessions (1 + restarts) that states.csv covers.
    pub sessions: u64,
}

/// What a verb keeps of a replay. Every method may fail (a write error), which stops the
/// replay with that error.
pub trait Observer {
    /// The engine, before the first record: to switch on what the observer records beside it
    /// (e.g. the smoother's epochs).
    fn start(&mut self, _engine: &mut Engine) {}
    /// A malformed line (line number counted from 1), skipped.
    fn malformed(&mut self, _line: u64, _error: &ReadError) -> anyhow::Result<()> {
        Ok(())
    }
    /// A frame the engine sent, stamped with the receive time of its cause.
    fn sent(&mut self, t: RxTime, frame: &Frame) -> anyhow::Result<()>;
    /// One record of the log, after the engine handled it (`fed`: given to the engine as a
    /// received frame; else one of the gateway's own frames, whose time only moved the clock)
    /// and after the frames it caused were [`sent`](Self::sent).
    fn step(&mut self, rec: &LogRecord, fed: bool, engine: &Engine) -> anyhow::Result<()>;
    /// The end of the log: the engine has finished and its last frames were sent.
    fn end(&mut self, _engine: &Engine) -> anyhow::Result<()> {
        Ok(())
    }
}

/// What the checks of `replay` and `report` look at, besides the counts.
#[derive(Debug, Default, Clone, Copy, serde::Serialize)]
pub struct Outcome {
    /// Frames of the log the catalog knows (decoded, or the gateway's own): zero means the
    /// log held nothing to replay.
    pub decodable_frames: u64,
    /// INS cycles the engine accepted.
    pub ins_cycles: u64,
    /// The engine reached a navigating phase (coarse alignment done) at some step.
    pub navigated: bool,
}

impl Outcome {
    /// Why the run fails the checks of `replay`/`report`, if it does (`allow_no_nav`: an engine
    /// that never navigated is accepted).
    pub fn failed_check(&self, allow_no_nav: bool) -> Option<String> {
        if self.decodable_frames == 0 {
            return Some("no decodable frame in the log".into());
        }
        if allow_no_nav {
            return None;
        }
        if self.ins_cycles == 0 {
            Some(
                "the engine never navigated: no INS cycle was accepted (--allow-no-nav to permit)"
                    .into(),
            )
        } else if !self.navigated {
            Some("the engine never navigated: the coarse alignment never completed (--allow-no-nav to permit)".into())
        } else {
            None
        }
    }
}

/// Whether the engine is navigating (aligned) in `phase`.
fn navigating(phase: Phase) -> bool {
    matches!(phase, Phase::NavCoarse | Phase::NavFine | Phase::NoAirData)
}

/// The observer as the engine's sink: every frame sent, counted.
struct Sent<'a> {
    obs: &'a mut dyn Observer,
    sent: &'a mut u64,
}

impl Sink for Sent<'_> {
    type Error = anyhow::Error;
    fn transmit(&mut self, t: RxTime, frame: &Frame) -> anyhow::Result<()> {
        *self.sent += 1;
        self.obs.sent(t, frame)
    }
}

/// Replays `input` (a candump log, screen output too) through a fresh engine on `cfg`. Stops at
/// the first read or observer error; a malformed line is counted and passed to the observer.
pub fn replay<R: BufRead>(
    cfg: GatewayConfig,
    input: R,
    obs: &mut dyn Observer,
) -> anyhow::Result<(ReplayCounts, Outcome, Engine)> {
    let mut engine = Engine::new(cfg);
    obs.start(&mut engine);
    let mut reader = LogReader::new(input);
    let mut n = ReplayCounts::default();
    let mut out = Outcome::default();
    let mut end: Option<RxTime> = None;
    loop {
        let rec = match reader.next_record() {
            Ok(Some(r)) => *r,
            Ok(None) => break,
            Err(e @ ReadError::Line(_)) => {
                n.malformed_lines += 1;
                obs.malformed(reader.stats().lines, &e)?;
                continue;
            }
            Err(e) => return Err(e.into()),
        };
        n.frames += 1;
        let t = RxTime(rec.time.as_secs_f64());
        end = Some(end.map_or(t, |e| if t > e { t } else { e }));
        let mut sink = Sent {
            obs,
            sent: &mut n.sent,
        };
        // What the gateway sent is its output, not its input; its time still tells where the
        // daemon's clock was.
        let fed = drive::frame(&mut engine, t, &rec.frame, OwnFrames::Skip, &mut sink)?;
        match fed {
            Fed::Own => n.own_skipped += 1,
            Fed::Received => n.fed += 1,
        }
        out.navigated |= navigating(engine.phase());
        obs.step(&rec, fed == Fed::Received, &engine)?;
    }
    n.lines = reader.stats().lines;
    if let Some(t) = end {
        let mut sink = Sent {
            obs,
            sent: &mut n.sent,
        };
        drive::finish(&mut engine, t, &mut sink)?;
    }
    let c = engine.counters();
    out.decodable_frames = n.own_skipped + c.frames_in
        - c.frames_unknown_id
        - c.frames_error
        - c.frames_remote
        - c.frames_malformed;
    out.ins_cycles = c.samples[crate::wire::Sensor::Ins];
    obs.end(&engine)?;
    Ok((n, out, engine))
}
