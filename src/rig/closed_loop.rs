//! Rig and engine in one process, the loop closed through encoded frames: every frame the
//! devices publish is decoded by the engine, every frame the engine sends is decoded by the rig.
//! Virtual time, as fast as the CPU goes; the same seed gives the same frames, bit for bit.
//!
//! The engine is driven as the daemon drives it: the virtual clock is its receive clock (rounded
//! to the microsecond, as a candump log of the flight records it, so a replay of that log sees
//! the same times), its timers are handled as the clock passes them, and the flight ends with
//! its final status.

use super::Rig;
use crate::can::frame::Frame;
use crate::engine::drive::{self, OwnFrames, Sink, rx_time};
use crate::engine::{Engine, RxTime};
use crate::sim::flight::{FlightResult, Recorder};
use std::convert::Infallible;

/// Who put a frame on the bus.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Sender {
    Rig,
    Gateway,
}

/// Flies the rig's scenario through the engine. `tap` sees every frame with its time;
/// `progress` the fraction done.
pub fn fly(
    engine: &mut Engine,
    rig: &mut Rig,
    record_interval_s: f64,
    tap: &mut dyn FnMut(f64, Sender, &Frame),
    progress: &mut dyn FnMut(f64),
) -> FlightResult {
    let duration = rig.duration();
    let mut recorder = Recorder::new(duration, record_interval_s);
    let mut next_progress = 0.0;
    // The engine's frames go to the rig's INS, through the tap.
    struct ToRig<'a> {
        rig: &'a mut Rig,
        tap: &'a mut dyn FnMut(f64, Sender, &Frame),
    }
    impl Sink for ToRig<'_> {
        type Error = Infallible;
        fn transmit(&mut self, t: RxTime, f: &Frame) -> Result<(), Infallible> {
            (self.tap)(t.secs(), Sender::Gateway, f);
            self.rig.on_frame(f);
            Ok(())
        }
    }
    let Ok(_) = drive::start(engine, rx_time(rig.t()), &mut ToRig { rig, tap });
    loop {
        while let Some((t, f)) = rig.poll_transmit() {
            tap(t, Sender::Rig, &f);
            let mut sink = ToRig { rig, tap };
            let Ok(_) = drive::frame(engine, rx_time(t), &f, OwnFrames::Feed, &mut sink);
        }
        let Ok(_) = drive::timeout(engine, rx_time(rig.t()), &mut ToRig { rig, tap });
        recorder.record(rig.world(), engine.navigator());
        let t = rig.t();
        if t >= next_progress {
            progress(t / duration);
            next_progress += duration / 200.0;
        }
        if !rig.step() {
            break;
        }
    }
    let Ok(_) = drive::finish(engine, rx_time(rig.t()), &mut ToRig { rig, tap });
    progress(1.0);
    recorder.finish(rig.world(), engine.navigator(), duration)
}

/// What one framed flight leaves besides its records.
pub struct Framed {
    pub flight: FlightResult,
    pub rig: super::RigSummary,
    pub engine: crate::engine::Status,
}

/// Builds the engine and the rig for `seed` and flies the scenario through them.
pub fn fly_seed(
    gw: &crate::engine::config::GatewayConfig,
    scenario: &crate::sim::scenario::Scenario,
    opts: super::RigOptions,
    record_interval_s: f64,
    tap: &mut dyn FnMut(f64, Sender, &Frame),
    progress: &mut dyn FnMut(f64),
) -> Result<Framed, String> {
    let mut rig = Rig::new(gw, scenario, opts);
    let mut engine = Engine::new(gw.clone());
    let flight = fly(&mut engine, &mut rig, record_interval_s, tap, progress);
    Ok(Framed {
        flight,
        rig: rig.summary(),
        engine: engine.status(),
    })
}
