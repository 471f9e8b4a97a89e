//! Rig and engine in one process, the loop closed through encoded frames: every frame the
//! devices publish is decoded by the engine, every frame the engine sends is decoded by the rig.
//! Virtual time, as fast as the CPU goes; the same seed gives the same frames, bit for bit.
//!
//! The engine is driven as the daemon drives it: the virtual clock is its receive clock (rounded
//! to the microsecond, as a candump log of the flight records it, so a replay of that log sees
//! the same times), its timers are handled as the clock passes them, and the flight ends with
//! its final status.

use super::{Rig, RigOptions};
use crate::can::frame::Frame;
use crate::engine::config::GatewayConfig;
use crate::engine::drive::{self, OwnFrames, Sink, rx_time};
use crate::engine::{Engine, RxTime};
use crate::sim::flight::{FlightConfig, FlightResult, Recorder};
use crate::sim::scenario::Scenario;
use std::convert::Infallible;

/// Who put a frame on the bus.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Sender {
    Rig,
    Gateway,
}

/// What one framed flight leaves besides its records.
pub struct Framed {
    pub flight: FlightResult,
    pub rig: super::RigSummary,
    pub engine: crate::engine::Status,
}

/// One framed flight, the one `adins sim` flies and the tests fly: the rig and a fresh engine
/// for `seed`, the rig's devices as `cfg` sets them (wind model, ADC and flux-valve rates, the
/// INS azimuth σ before alignment), the engine's navigator recording for the smoother if `cfg`
/// asks for it, and the loop closed through frames ([`fly_through`]), a record every
/// `cfg.record_interval_s`. `tap` sees every frame with its time; `progress` the fraction done.
pub fn fly(
    gw: &GatewayConfig,
    scenario: &Scenario,
    cfg: &FlightConfig,
    seed: u64,
    tap: &mut dyn FnMut(f64, Sender, &Frame),
    progress: &mut dyn FnMut(f64),
) -> Framed {
    let opts = RigOptions {
        seed,
        wind_model: cfg.nav.wind_model,
        adc_rate_hz: cfg.adc_rate_hz,
        flux_valve_rate_hz: cfg.flux_valve_rate_hz,
        initial_azimuth_sigma_deg: cfg.initial_azimuth_sigma_deg,
        ..RigOptions::default()
    };
    let mut rig = Rig::new(gw, scenario, opts);
    let mut engine = Engine::new(gw.clone());
    if let Some(iv) = cfg.smoother_interval_s {
        engine.navigator_mut().record_for_smoothing(iv);
    }
    let flight = fly_through(&mut engine, &mut rig, cfg.record_interval_s, tap, progress);
    Framed {
        flight,
        rig: rig.summary(),
        engine: engine.status(),
    }
}

/// Flies the rig's scenario through the engine. `tap` sees every frame with its time;
/// `progress` the fraction done.
pub fn fly_through(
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
