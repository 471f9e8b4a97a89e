//! The gateway's frames as the configuration maps them: corrected navigation, wind, σ and
//! status (`[outputs.*]`), and the commands to the INS — the reset set with its sequence and
//! the drift compensation (`[commands.*]`). Every value is set by field; which signals and
//! frames carry it is the configuration's business.

use super::config::GatewayConfig;
use super::resets::InFlight;
use super::time::RxTime;
use crate::can::frame::Frame;
use crate::codec::catalog::{Catalog, MsgIndex};
use crate::nav::feedback::Reset;
use crate::nav::navigator::Navigator;
use crate::nav::sensors::{InsSample, wrap_pi};
use crate::nav::state::*;
use crate::wire::output::{self as fields, nav, reset, sigma, status, wind};
use crate::wire::{Command, GroupWriter, Output, PerSensor};
use std::collections::VecDeque;

/// Frames waiting for the driver, stamped with the receive time of what caused them.
#[derive(Debug, Clone)]
pub struct Outbox {
    q: VecDeque<(RxTime, Frame)>,
    pub frames_out: u64,
    pub overflow: u64,
}

/// Most frames the engine holds for the driver; beyond it frames are dropped and counted.
pub const OUTBOX: usize = 64;

impl Outbox {
    pub fn new() -> Self {
        Self {
            q: VecDeque::with_capacity(OUTBOX),
            frames_out: 0,
            overflow: 0,
        }
    }

    pub fn push(&mut self, t: RxTime, f: Option<Frame>) {
        let Some(f) = f else { return };
        if self.q.len() >= OUTBOX {
            self.overflow += 1;
            return;
        }
        self.frames_out += 1;
        self.q.push_back((t, f));
    }

    pub fn pop(&mut self) -> Option<(RxTime, Frame)> {
        self.q.pop_front()
    }
}

impl Default for Outbox {
    fn default() -> Self {
        Self::new()
    }
}

/// Component `i` of a reset, in `[commands.reset]` order (dv_e, dv_n, dv_u, phi_e, phi_n,
/// phi_u, dlat, dlon, dh).
pub fn reset_component(r: &Reset, i: usize) -> f64 {
    match i {
        0..=2 => r.dv[i],
        3..=5 => r.dphi[i - 3],
        6 => r.dlat,
        7 => r.dlon,
        _ => r.dh,
    }
}

/// What the status output reports.
#[derive(Debug, Clone, Copy)]
pub struct StatusValues {
    pub phase: u8,
    /// Each sensor alive (`outputs.status.<short>_ok`).
    pub ok: PerSensor<bool>,
    pub heartbeat: u64,
    pub fused: u64,
    pub rejected: u64,
}

/// One writer per output and per command, indexed by [`Output`] and [`Command`].
#[derive(Debug, Clone)]
pub struct Writers {
    outputs: [GroupWriter; Output::N],
    commands: [GroupWriter; Command::N],
    /// Each sensor's alive flag's position in the status output.
    status_ok: PerSensor<Option<usize>>,
}

/// Every frame of `w`, into `out`.
fn all(w: &mut GroupWriter, c: &Catalog, t: RxTime, out: &mut Outbox) {
    for k in 0..w.len() {
        let f = w.frame(c, k);
        out.push(t, f);
    }
}

impl Writers {
    pub fn new(cfg: &GatewayConfig) -> Self {
        let c = &cfg.catalog;
        Self {
            outputs: std::array::from_fn(|i| GroupWriter::new(c, &cfg.outputs[i], None)),
            commands: std::array::from_fn(|i| GroupWriter::new(c, &cfg.commands[i], None)),
            status_ok: PerSensor::from_fn(|s| {
                fields::STATUS.iter().position(|f| f.name == s.info().ok)
            }),
        }
    }

    fn writer(&mut self, o: Output) -> &mut GroupWriter {
        &mut self.outputs[o.index()]
    }

    /// The frames of output `o` from the navigator's state now (the status output is written
    /// by [`Self::status`], with the engine's own values).
    pub fn output(&mut self, o: Output, c: &Catalog, nav: &Navigator, t: RxTime, out: &mut Outbox) {
        match o {
            Output::Nav => {
                if let Some(s) = nav.last_ins() {
                    self.nav(c, &nav.corrected(s), t, out);
                }
            }
            Output::Wind => self.wind(c, nav.estimate(), t, out),
            Output::Sigma => {
                let lat = nav.last_ins().map_or(0.0, |s| s.lat);
                let h = nav.last_ins().map_or(0.0, |s| s.h);
                self.sigma(c, nav.covariance(), lat, h, t, out);
            }
            Output::Status => {}
        }
    }

    fn cmd(&mut self, c: Command) -> &mut GroupWriter {
        &mut self.commands[c.index()]
    }

    /// The messages of the reset set and drift compensation: the commands to the INS.
    pub fn command_messages(&self) -> Vec<MsgIndex> {
        self.commands.iter().flat_map(|w| w.messages()).collect()
    }

    /// Values clamped to their signal's range in every frame written so far.
    pub fn saturated(&self) -> u64 {
        self.outputs
            .iter()
            .chain(&self.commands)
            .map(|w| w.saturated)
            .sum()
    }

    /// The reset set (every component, with the set's sequence) and the drift compensation.
    pub fn command(&mut self, c: &Catalog, set: &InFlight, t: RxTime, out: &mut Outbox) {
        let r = self.cmd(Command::Reset);
        if !r.is_empty() {
            for i in 0..reset::COMPONENTS {
                r.set(i, reset_component(&set.reset, i));
            }
            r.set_count(reset::SEQUENCE, u64::from(set.seq));
            all(r, c, t, out);
        }
        let d = self.cmd(Command::Drift);
        if !d.is_empty() {
            for i in 0..3 {
                d.set(i, set.drift[i]);
            }
            all(d, c, t, out);
        }
    }

    pub fn nav(&mut self, c: &Catalog, s: &InsSample, t: RxTime, out: &mut Outbox) {
        let w = self.writer(Output::Nav);
        if w.is_empty() {
            return;
        }
        for (i, v) in [
            (nav::LAT, s.lat),
            (nav::LON, s.lon),
            (nav::ALT, s.h),
            (nav::VEL_N, s.vel.y),
            (nav::VEL_E, s.vel.x),
            (nav::VEL_U, s.vel.z),
        ] {
            if w.has(i) {
                w.set(i, v);
            }
        }
        all(w, c, t, out);
    }

    pub fn wind(&mut self, c: &Catalog, x: &StateVec, t: RxTime, out: &mut Outbox) {
        let w = self.writer(Output::Wind);
        if w.is_empty() {
            return;
        }
        let (we, wn) = (x[WIND_ID], x[WIND_ID + 1]);
        // Direction the wind blows from, true, as ARINC reports it.
        for (i, v) in [
            (wind::SPEED, we.hypot(wn)),
            (wind::DIRECTION, wrap_pi((-we).atan2(-wn))),
            (wind::EAST, we),
            (wind::NORTH, wn),
        ] {
            if w.has(i) {
                w.set(i, v);
            }
        }
        all(w, c, t, out);
    }

    pub fn sigma(
        &mut self,
        c: &Catalog,
        p: &StateMat,
        lat: f64,
        h: f64,
        t: RxTime,
        out: &mut Outbox,
    ) {
        let w = self.writer(Output::Sigma);
        if w.is_empty() {
            return;
        }
        let att = (0..3)
            .map(|i| p[(PHI_ID + i, PHI_ID + i)])
            .fold(0.0, f64::max)
            .sqrt();
        for (i, v) in [
            (sigma::POSITION, sigma_horizontal_m(p, lat, h)),
            (
                sigma::VELOCITY,
                (p[(V_ID, V_ID)] + p[(V_ID + 1, V_ID + 1)]).sqrt(),
            ),
            (sigma::ATTITUDE, att),
            (sigma::ALTITUDE, p[(H_ID, H_ID)].sqrt()),
        ] {
            if w.has(i) {
                w.set(i, v);
            }
        }
        all(w, c, t, out);
    }

    pub fn status(&mut self, c: &Catalog, v: &StatusValues, t: RxTime, out: &mut Outbox) {
        let ok = self.status_ok;
        let w = self.writer(Output::Status);
        if w.is_empty() {
            return;
        }
        for (s, i) in ok.iter() {
            if let Some(i) = *i
                && w.has(i)
            {
                w.set_count(i, u64::from(v.ok[s]));
            }
        }
        for (i, n) in [
            (status::PHASE, u64::from(v.phase)),
            (status::HEARTBEAT, v.heartbeat),
            (status::FUSED, v.fused),
            (status::REJECTED, v.rejected),
        ] {
            if w.has(i) {
                w.set_count(i, n);
            }
        }
        all(w, c, t, out);
    }
}
