//! The gateway engine, sans-IO: time-stamped CAN frames in, CAN frames out.
//!
//! It decodes by the DBC catalog, assembles sensor samples (an INS cycle from its labels, air
//! data, flux valve), hands each to its source ([`source`]) for plausibility and time checks,
//! predicts at INS rate, fuses air data with time-aligned INS data, and emits platform resets
//! (sequenced, acknowledged), drift compensation, corrected navigation, wind, σ and a status
//! heartbeat. It reads no clock and touches no socket. The same frames at the same times give
//! the same frames out, bit for bit.
//!
//! # Driving it
//!
//! Time enters in two ways only, both on the driver's receive clock ([`RxTime`]):
//!
//! - [`Engine::on_frame`]`(t, frame)` for every received frame. Timers that expired before `t`
//!   are handled first, so a driver cannot get the order of a frame and a deadline wrong.
//! - [`Engine::handle_timeout`]`(now)` when the driver's clock reaches
//!   [`Engine::poll_timeout`] with no frame in between (the daemon sleeps until then; replay
//!   and the in-process sim call it at the times of their log or virtual clock).
//!
//! After either, call [`Engine::poll_transmit`] until it returns `None`. Optionally call
//! [`Engine::start`] when the driver starts (the first frame does it otherwise) and
//! [`Engine::finish`] when it stops: both emit a status frame. The timers themselves are in
//! [`timers`]; see `docs/engine.md` for the full contract.

pub mod assembly;
pub mod config;
pub mod drive;
pub mod event;
pub mod limits;
pub mod outputs;
pub mod phase;
pub mod resets;
pub mod source;
pub mod status;
pub mod time;
pub mod timers;

pub use event::Event;
pub use phase::Phase;
pub use status::{Counters, Health, Solution, Status};
pub use time::{RxTime, SourceTime};

use assembly::{Assembler, Step};
use config::GatewayConfig;
use outputs::{Outbox, StatusValues};
use phase::Situation;
use resets::{InFlight, ResetTracker, Timeout};
use source::Rejection;
use source::air_data::AirDataSource;
use source::flux_valve::FluxValveSource;
use source::ins::{InsSource, Placed};
use timers::{RxTimer, RxTimers, SourceTimer, SourceTimers};

use crate::can::frame::Frame;
use crate::codec::message::DecodeError;
use crate::nav::aid::flux_valve::Alignment;
use crate::nav::feedback::Reset;
use crate::nav::navigator::{self, Aid, Navigator, NavigatorConfig};
use crate::nav::params::si;
use crate::nav::sensors::FluxValveSample;
use crate::nav::state::*;
use crate::wire::{Command, Output, PerSensor, Sensor};
use nalgebra::Vector3;

/// Status periods a receive-clock jump may span before the heartbeat skips instead of catching
/// up period by period.
pub const MAX_CATCH_UP: f64 = 10.0;

pub struct Engine {
    cfg: GatewayConfig,
    nav: Navigator,
    asm: PerSensor<Assembler>,
    /// Sensor and position of each catalog message (by index), or none.
    routes: Vec<Option<(Sensor, u8)>>,
    /// Messages the gateway itself sends: received, they are another node's (ID conflict).
    own: Vec<bool>,
    slots: Vec<f64>,
    ins: InsSource,
    adc: AirDataSource,
    fv: FluxValveSource,
    /// Whether each sensor is alive (the INS's is its source's own, [`InsSource::ok`]).
    ok: PerSensor<bool>,
    /// Source time of each sensor's last accepted sample.
    last_t: PerSensor<Option<SourceTime>>,
    /// Receive time of each sensor's last accepted sample: the aiding sensors' health while
    /// the INS is silent (its cycles move the source clock, which then stands still).
    last_rx: PerSensor<Option<RxTime>>,
    /// The coarse azimuth alignment's averaging, the direct flight's own (`nav::aid`).
    align: Alignment,
    phase: Phase,
    resets: ResetTracker,
    /// Source time of the last send of the reset set in flight.
    last_send: SourceTime,
    rx_timers: RxTimers,
    timers: SourceTimers,
    outbox: Outbox,
    writers: outputs::Writers,
    counters: Counters,
    heartbeat: u64,
    started: bool,
    /// Source time of the last INS cycle.
    now: SourceTime,
    /// Receive time of the event being handled: frames emitted now are stamped with it.
    rx_now: RxTime,
    /// The coarse alignment's offset and sample count, until the INS acknowledges its set: only
    /// then does the filter take the flux valve's azimuth covariance (an INS that has not
    /// torqued its platform still has its pre-alignment azimuth in its dynamics).
    align_pending: Option<(f64, u32)>,
    /// What happened, for the driver ([`Engine::poll_event`]).
    events: event::Events,
}

impl Engine {
    pub fn new(cfg: GatewayConfig) -> Self {
        let f = &cfg.file.filter;
        let nav_cfg = NavigatorConfig {
            mode: f.mode,
            model: f.model,
            wind_model: f.wind_model,
            feedback: f.feedback,
            reset_interval_s: f.reset_interval_s,
            gate: f.gate_sigma * f.gate_sigma,
            adc_interval_s: f.adc_interval_s,
            flux_valve_interval_s: f.flux_valve_interval_s,
            air_angles: f.air_angles,
            ins_vertical_loop: cfg.ins_vertical_loop(),
        };
        let mut nav = Navigator::new(&cfg.sources, nav_cfg);
        nav.set_aiding(false);
        let asm = PerSensor::from_fn(|s| Assembler::new(&cfg.compiled[s]));
        let n = cfg.catalog.messages().len();
        let mut routes = vec![None; n];
        // The configuration maps each message to at most one source and none to both a
        // source and the gateway's own frames (GatewayConfig::check_roles).
        for (s, c) in cfg.compiled.iter() {
            for (pos, m) in c.messages.iter().enumerate() {
                routes[m.0 as usize] = Some((s, pos as u8));
            }
        }
        let mut own = vec![false; n];
        for m in cfg.own_messages() {
            own[m.0 as usize] = true;
        }
        let writers = outputs::Writers::new(&cfg);
        let slots = vec![0.0; cfg.catalog.max_signals()];
        Self {
            nav,
            asm,
            routes,
            own,
            slots,
            ins: InsSource::default(),
            adc: AirDataSource::new(cfg.compiled[Sensor::Adc].fields.mapped_bits()),
            fv: FluxValveSource::default(),
            ok: PerSensor::default(),
            last_t: PerSensor::default(),
            last_rx: PerSensor::default(),
            align: Alignment::default(),
            phase: Phase::Init,
            resets: ResetTracker::new(),
            last_send: SourceTime::NEVER,
            rx_timers: RxTimers::new(),
            timers: SourceTimers::new(),
            outbox: Outbox::new(),
            writers,
            counters: Counters::default(),
            align_pending: None,
            heartbeat: 0,
            started: false,
            now: SourceTime::default(),
            rx_now: RxTime::default(),
            events: event::Events::new(),
            cfg,
        }
    }

    pub fn config(&self) -> &GatewayConfig {
        &self.cfg
    }
    pub fn navigator(&self) -> &Navigator {
        &self.nav
    }
    /// The navigator, to switch on what a driver records beside the engine (the smoother).
    pub fn navigator_mut(&mut self) -> &mut Navigator {
        &mut self.nav
    }
    pub fn counters(&self) -> Counters {
        Counters {
            frames_out: self.outbox.frames_out,
            outbox_overflow: self.outbox.overflow,
            outputs_saturated: self.writers.saturated(),
            ..self.counters
        }
    }
    pub fn resets(&self) -> &ResetTracker {
        &self.resets
    }
    pub fn phase(&self) -> Phase {
        self.phase
    }
    /// Source time of the last INS cycle.
    pub fn now(&self) -> SourceTime {
        self.now
    }
    /// Receive time of the last event handled.
    pub fn rx_now(&self) -> RxTime {
        self.rx_now
    }

    /// Whether `frame` is on one of the IDs the gateway itself sends (its outputs and commands).
    pub fn is_own(&self, frame: &Frame) -> bool {
        frame.is_data()
            && self
                .cfg
                .catalog
                .lookup(frame.id())
                .is_some_and(|m| self.own[m.0 as usize])
    }

    /// CAN IDs of the commands to the INS (reset set, drift compensation).
    pub fn command_ids(&self) -> Vec<crate::can::frame::CanId> {
        self.writers
            .command_messages()
            .into_iter()
            .filter_map(|m| self.cfg.catalog.get(m).map(|d| d.id))
            .collect()
    }

    pub fn health(&self) -> Health {
        let mut ok = self.ok;
        ok[Sensor::Ins] = self.ins.ok;
        Health {
            ok,
            last_t: self.last_t.map(|_, t| t.map(SourceTime::secs)),
            last_ins_rx: self.ins.last_rx.map(RxTime::secs),
        }
    }

    pub fn status(&self) -> Status {
        let nc = self.nav.counters();
        Status {
            t: self.now.secs(),
            rx_t: self.rx_now.secs(),
            phase: self.phase,
            counters: self.counters(),
            health: self.health(),
            resets: self.resets.counters,
            ins_not_acking: self.resets.ins_not_acking,
            last_ack: self.resets.last_ack,
            updates: nc.updates,
            rejected_innovations: nc.rejections,
            fusion: Aid::ALL
                .iter()
                .map(|&a| (a.name(), *self.nav.status(a)))
                .collect(),
            solution: self.solution(),
        }
    }

    /// The corrected solution and its σ, once an INS cycle has been seen.
    pub fn solution(&self) -> Option<Solution> {
        let s = self.nav.corrected(self.nav.last_ins()?);
        let (x, p) = (self.nav.estimate(), self.nav.covariance());
        let sd = |i: usize| p[(i, i)].sqrt();
        Some(Solution {
            lat_deg: s.lat.to_degrees(),
            lon_deg: s.lon.to_degrees(),
            alt_m: s.h,
            vel_enu_mps: [s.vel.x, s.vel.y, s.vel.z],
            heading_deg: s.heading.to_degrees(),
            wind_en_mps: [x[WIND_ID], x[WIND_ID + 1]],
            sigma_horizontal_m: sigma_horizontal_m(p, s.lat, s.h),
            sigma_vertical_m: sd(H_ID),
            sigma_velocity_mps: (p[(V_ID, V_ID)] + p[(V_ID + 1, V_ID + 1)]).sqrt(),
            sigma_attitude_arcmin: std::array::from_fn(|i| si::to_arcmin(sd(PHI_ID + i))),
            sigma_drift_deg_h: std::array::from_fn(|i| si::to_deg_h(sd(EPS_ID + i))),
        })
    }

    /// The next frame to send, stamped with the receive time of the event that produced it.
    /// Call until `None` after every [`on_frame`](Self::on_frame),
    /// [`handle_timeout`](Self::handle_timeout), [`start`](Self::start) and
    /// [`finish`](Self::finish).
    #[must_use]
    pub fn poll_transmit(&mut self) -> Option<(RxTime, Frame)> {
        self.outbox.pop()
    }

    /// What the engine did since the last call (a sample taken, a phase change, a reset set
    /// sent), oldest first. Call until `None` after every input, as for
    /// [`poll_transmit`](Self::poll_transmit); the [`drive`] functions do both. Events not
    /// drained are dropped beyond [`event::CAPACITY`] and counted ([`Self::events_dropped`]).
    #[must_use]
    pub fn poll_event(&mut self) -> Option<Event> {
        self.events.pop()
    }

    /// Events dropped because the driver did not drain them.
    pub fn events_dropped(&self) -> u64 {
        self.events.dropped
    }

    /// The earliest receive-clock deadline: the driver calls
    /// [`handle_timeout`](Self::handle_timeout) when its clock reaches it, if no frame came
    /// first. `None` before [`start`](Self::start) (or the first frame).
    #[must_use]
    pub fn poll_timeout(&self) -> Option<RxTime> {
        self.rx_timers.next().map(|(_, t)| t)
    }

    /// The driver starts at `now`: a status frame announces the gateway, and the heartbeat runs
    /// on the receive clock until the INS is heard. Implied by the first
    /// [`on_frame`](Self::on_frame) or [`handle_timeout`](Self::handle_timeout).
    pub fn start(&mut self, now: RxTime) {
        if self.started || !now.secs().is_finite() {
            return;
        }
        self.started = true;
        self.rx_now = now;
        self.emit_status();
        self.rx_timers
            .set(RxTimer::SilentStatus, now + self.status_period());
    }

    /// The driver's clock is at `now`: every receive-clock timer that expired by then is
    /// handled, in deadline order, each as at its own deadline (so the outcome does not depend
    /// on how late the driver woke).
    ///
    /// A receive clock that jumps more than [`MAX_CATCH_UP`] status periods (a host that was
    /// suspended, a log with a hole in it) gets one status for the jump, not one per period
    /// missed. A non-finite `now` is ignored.
    pub fn handle_timeout(&mut self, now: RxTime) {
        if !now.secs().is_finite() {
            return;
        }
        self.start(now);
        while let Some((k, d)) = self.rx_timers.next() {
            if d > now {
                break;
            }
            self.rx_now = d;
            self.rx_timers.stop(k);
            match k {
                RxTimer::InsSilence => {
                    self.ins.ok = false;
                    self.set_phase(Phase::Fault);
                }
                RxTimer::SilentStatus => {}
            }
            self.aiding_health_on_receive_clock(d);
            self.emit_status();
            let period = self.status_period();
            let behind = now - d;
            let next = if behind > MAX_CATCH_UP * period {
                d + ((behind / period).floor() + 1.0) * period
            } else {
                d + period
            };
            // At absurd clock values a period no longer adds anything: no heartbeat then,
            // rather than a loop that never ends.
            if next > d {
                self.rx_timers.set(RxTimer::SilentStatus, next);
            }
        }
        if now > self.rx_now {
            self.rx_now = now;
        }
    }

    /// The driver stops at `now`: timers up to then, and a status frame as the last word.
    pub fn finish(&mut self, now: RxTime) {
        self.handle_timeout(now);
        self.rx_now = now;
        self.emit_status();
    }

    fn status_period(&self) -> f64 {
        1.0 / self.cfg.file.outputs.status_rate_hz
    }

    /// One received frame at receive time `t_rx`.
    ///
    /// A non-finite `t_rx` is taken as "no time passed" (the last receive time).
    pub fn on_frame(&mut self, t_rx: RxTime, frame: &Frame) {
        let t_rx = if t_rx.secs().is_finite() {
            t_rx
        } else {
            self.rx_now
        };
        self.handle_timeout(t_rx);
        self.rx_now = t_rx;
        self.counters.frames_in += 1;
        if frame.is_error() {
            self.counters.frames_error += 1;
            return;
        }
        if frame.is_remote() {
            self.counters.frames_remote += 1;
            return;
        }
        let report = match self.cfg.catalog.decode(frame, &mut self.slots) {
            Ok(r) => r,
            Err(DecodeError::UnknownId(_)) => {
                self.counters.frames_unknown_id += 1;
                return;
            }
            Err(_) => {
                self.counters.frames_malformed += 1;
                return;
            }
        };
        self.counters.parity_words += u64::from(report.parity_bad.count_ones());
        self.counters.unusable_words +=
            u64::from((report.unusable & !report.parity_bad).count_ones());
        let i = report.message as usize;
        if self.own.get(i).copied().unwrap_or(false) {
            self.counters.frames_id_conflict += 1;
            return;
        }
        if frame.is_fd() && self.cfg.catalog.messages()[i].size <= 8 {
            // A CAN FD frame on a classic message's ID is not that message.
            self.counters.frames_fd_mismatch += 1;
            return;
        }
        let Some(Some((src, pos))) = self.routes.get(i).copied() else {
            self.counters.frames_unmapped += 1;
            return;
        };
        let step = self.asm[src].on_message(usize::from(pos), &self.slots, &report, t_rx.secs());
        match step {
            Step::Orphan => self.counters.frames_orphan += 1,
            Step::Duplicate => self.counters.frames_duplicate += 1,
            Step::Stored => self.counters.frames_used += 1,
            Step::Complete { t, unusable, .. } => {
                let values = *self.asm[src].values();
                self.counters.frames_used += 1;
                self.counters.incomplete_cycles = self
                    .asm
                    .values()
                    .map(|a| a.counters.incomplete_cycles)
                    .sum();
                self.counters.tag_wraps = self.asm.values().map(|a| a.counters.tag_wraps).sum();
                let t = SourceTime(t);
                match src {
                    Sensor::Ins => self.on_ins(t, t_rx, &values, unusable),
                    Sensor::Adc => self.on_adc(t, &values, unusable),
                    Sensor::FluxValve => self.on_flux_valve(t, &values, unusable),
                }
            }
        }
    }

    /// Sensor `s`'s sample was taken: counted, and told to the driver.
    fn accepted(&mut self, s: Sensor, t: SourceTime) {
        self.counters.samples[s] += 1;
        self.last_t[s] = Some(t);
        self.last_rx[s] = Some(self.rx_now);
        self.events.push(Event::Sample {
            sensor: s,
            rx: self.rx_now,
        });
    }

    fn set_phase(&mut self, to: Phase) {
        if to != self.phase {
            self.events.push(Event::Phase {
                from: self.phase,
                to,
            });
            self.phase = to;
        }
    }

    fn reject(&mut self, src: Sensor, r: Rejection) {
        let c = &mut self.counters;
        match r {
            Rejection::Unusable => c.rejected[src] += 1,
            Rejection::Range => c.range_rejected += 1,
            Rejection::OutOfOrder => c.out_of_order += 1,
        }
    }

    fn on_ins(
        &mut self,
        t: SourceTime,
        t_rx: RxTime,
        v: &[f64; assembly::MAX_FIELDS],
        unusable: u32,
    ) {
        let cycle = match self.ins.cycle(t, t_rx, v, unusable) {
            Ok(c) => c,
            Err(r) => return self.reject(Sensor::Ins, r),
        };
        if cycle.placed == Placed::Restart {
            self.restart();
        }
        self.now = t;
        let timeout = self.cfg.compiled[Sensor::Ins].timeout_s;
        self.rx_timers.set(RxTimer::InsSilence, t_rx + timeout);
        self.rx_timers.stop(RxTimer::SilentStatus);
        if let Some(seq) = cycle.ack
            && self.resets.on_ack(seq)
        {
            self.timers.stop(SourceTimer::AckTimeout);
            self.timers.stop(SourceTimer::Probe);
            if let Some((offset, n)) = self.align_pending.take() {
                self.nav.coarse_alignment_covariance(offset, n);
            }
        }
        let mut s = cycle.sample;
        if let Some(f) = self.resets.in_flight {
            // Computed before the INS applied the reset in flight: read it as if applied.
            navigator::apply_reset_to_sample(&mut s, &f.reset);
        }
        self.nav.on_ins(s);
        self.accepted(Sensor::Ins, t);
        self.update_health(t);
        self.command(t);
        self.emit_outputs(t);
    }

    fn update_health(&mut self, t: SourceTime) {
        // The INS's health is its silence timer's (receive clock); the aiding sensors' is the
        // age of their last sample at this cycle.
        for s in Sensor::ALL.into_iter().filter(|&s| s != Sensor::Ins) {
            let timeout = self.cfg.compiled[s].timeout_s;
            self.ok[s] = self.last_t[s].is_some_and(|l| t - l <= timeout);
        }
        let p = self.nav.covariance();
        let tilt = p[(PHI_ID, PHI_ID)].max(p[(PHI_ID + 1, PHI_ID + 1)]).sqrt();
        let next = self.phase.after_ins_cycle(&Situation {
            aligned: self.aligned(),
            ins_not_acking: self.resets.ins_not_acking,
            adc_ok: self.ok[Sensor::Adc],
            level_sigma_below_1_arcmin: tilt < si::arcmin(1.0),
        });
        self.set_phase(next);
    }

    /// While no INS cycle moves the source clock, each aiding sensor is judged by the receive
    /// time of its last sample at `now`: one that stops with the INS is reported lost after its
    /// timeout instead of staying as the last INS cycle left it.
    fn aiding_health_on_receive_clock(&mut self, now: RxTime) {
        for s in Sensor::ALL.into_iter().filter(|&s| s != Sensor::Ins) {
            let timeout = self.cfg.compiled[s].timeout_s;
            self.ok[s] = self.last_rx[s].is_some_and(|r| now - r <= timeout);
        }
    }

    fn aligned(&self) -> bool {
        self.align.samples >= self.cfg.file.filter.coarse_alignment_samples
    }

    fn on_adc(&mut self, t: SourceTime, v: &[f64; assembly::MAX_FIELDS], unusable: u32) {
        match self.adc.sample(t, v, unusable, self.ins.alive_t()) {
            Ok(a) => {
                self.accepted(Sensor::Adc, t);
                self.nav.on_air_data(a);
            }
            Err(r) => self.reject(Sensor::Adc, r),
        }
    }

    /// The INS time base went back (restart, tag wrap): start over as at power-up — navigator,
    /// alignment, aiding sources, output schedule — keeping only the reset sequence, so the
    /// INS never mistakes a new set for one it already applied.
    fn restart(&mut self) {
        self.counters.restarts += 1;
        self.nav = Navigator::new(&self.cfg.sources, self.nav.config().clone());
        self.nav.set_aiding(false);
        self.resets.restart();
        self.set_phase(Phase::Init);
        self.align = Alignment::default();
        self.align_pending = None;
        self.timers = SourceTimers::new();
        self.adc = AirDataSource::new(self.cfg.compiled[Sensor::Adc].fields.mapped_bits());
        self.fv = FluxValveSource::default();
        self.ok = PerSensor::default();
        self.last_t = PerSensor::default();
        self.last_rx = PerSensor::default();
    }

    fn on_flux_valve(&mut self, t: SourceTime, v: &[f64; assembly::MAX_FIELDS], unusable: u32) {
        let f = match self.fv.sample(t, v, unusable, self.ins.alive_t()) {
            Ok(f) => f,
            Err(r) => return self.reject(Sensor::FluxValve, r),
        };
        self.accepted(Sensor::FluxValve, t);
        if self.aligned() {
            self.nav.on_flux_valve(f);
        } else {
            self.align_azimuth(&f);
        }
    }

    /// Coarse azimuth alignment: average the platform-minus-magnetic heading, then torque the
    /// platform by it (or, for an INS that takes no commands, start the estimate from it) and
    /// start aiding.
    fn align_azimuth(&mut self, f: &FluxValveSample) {
        let Some(&ins) = self.nav.last_ins() else {
            return;
        };
        let decl = self.cfg.sources.flux_valve.declination_deg.to_radians();
        let needed = self.cfg.file.filter.coarse_alignment_samples;
        self.align.push(ins.heading, f.magnetic_heading, decl);
        if self.align.samples != needed {
            return;
        }
        let mean = self.align.offset();
        let reset = Reset {
            dphi: Vector3::new(0.0, 0.0, mean),
            ..Reset::default()
        };
        if self.cfg.commands[Command::Reset.index()].is_empty() {
            // An INS that takes no commands keeps its azimuth error: the filter starts from it,
            // with the covariance the flux valve's error model leaves (set first: it rewrites
            // φ_U's estimate as the alignment's own error).
            self.nav
                .coarse_alignment_covariance(mean, self.align.samples);
            self.nav.add_to_estimate(&reset);
        } else {
            self.nav.apply_external_reset(&reset);
            if self.resets.idle() {
                let set = self.resets.start(reset, Vector3::zeros());
                self.send_set(&set, SourceTimer::AckTimeout);
                self.align_pending = Some((mean, self.align.samples));
            }
        }
        self.nav.set_aiding(true);
        self.set_phase(Phase::NavCoarse);
    }

    /// The reset set in flight: resent on acknowledgement timeout, probed once the INS is
    /// reported not acknowledging; then a new set if one is due.
    fn command(&mut self, now: SourceTime) {
        let rc = &self.cfg.file.resets;
        let (max_retries, probe_interval) = (rc.max_retries, rc.probe_interval_s);
        if self.timers.expired(SourceTimer::AckTimeout, now) {
            self.timers.stop(SourceTimer::AckTimeout);
            match self.resets.ack_timed_out(max_retries) {
                Some(Timeout::Resend(f)) => self.send_set(&f, SourceTimer::AckTimeout),
                Some(Timeout::GaveUp) => self
                    .timers
                    .set(SourceTimer::Probe, self.last_send + probe_interval),
                None => {}
            }
        } else if self.timers.expired(SourceTimer::Probe, now)
            && let Some(f) = self.resets.probe()
        {
            self.send_set(&f, SourceTimer::Probe);
        }
        if !self.aligned() || !self.resets.idle() {
            return;
        }
        let Some(cmd) = self.nav.command_due(now.secs()) else {
            return;
        };
        let lat = self.nav.last_ins().map_or(0.0, |s| s.lat);
        if !limits::within(&self.cfg.file.limits, &cmd, lat, &self.resets.drift) {
            self.resets.counters.withheld_by_limit += 1;
            self.nav.defer_command(now.secs());
            return;
        }
        self.nav.commit(&cmd);
        let set = self.resets.start(cmd.reset, cmd.drift_compensation);
        self.send_set(&set, SourceTimer::AckTimeout);
    }

    /// Sends a reset set with its drift compensation at the current source time, and arms
    /// `wait` (the ack timeout, or the next probe) from it.
    fn send_set(&mut self, set: &InFlight, wait: SourceTimer) {
        self.writers
            .command(&self.cfg.catalog, set, self.rx_now, &mut self.outbox);
        self.events.push(Event::Command { seq: set.seq });
        self.last_send = self.now;
        let rc = &self.cfg.file.resets;
        let after = match wait {
            SourceTimer::Probe => rc.probe_interval_s,
            _ => rc.ack_timeout_s,
        };
        self.timers.set(wait, self.now + after);
    }

    fn emit_outputs(&mut self, now: SourceTime) {
        for o in Output::ALL {
            let period = 1.0 / self.cfg.file.outputs.rate_hz(o);
            if self.timers.periodic(SourceTimer::Output(o), now, period) {
                self.emit(o);
            }
        }
    }

    /// The frames of output `o`, now. The status is the engine's own (its heartbeat counts,
    /// and the receive-clock timers send it too); every other output is its writer's.
    fn emit(&mut self, o: Output) {
        if o == Output::Status {
            return self.emit_status();
        }
        self.writers.output(
            o,
            &self.cfg.catalog,
            &self.nav,
            self.rx_now,
            &mut self.outbox,
        );
    }

    fn emit_status(&mut self) {
        self.heartbeat += 1;
        let nc = self.nav.counters();
        let v = StatusValues {
            phase: self.phase as u8,
            ok: self.health().ok,
            heartbeat: self.heartbeat,
            fused: nc.updates,
            rejected: nc.rejections,
        };
        self.writers
            .status(&self.cfg.catalog, &v, self.rx_now, &mut self.outbox);
    }
}
