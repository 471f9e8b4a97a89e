//! The in-process rig ⇄ engine loop with a fault injector on the bus, shared by the engine's
//! fault, fuzz, allocation and benchmark-style tests.
//!
//! Every frame either way passes through the injector, which may pass it on (now or later),
//! drop it, change it, or add frames. Delivery is in time order (ties in injection order); a
//! frame the engine receives is stamped with its delivery time as `t_rx`.

#![allow(dead_code)]

use adins::can::frame::{CanId, Frame};
use adins::codec::arinc429::Word;
use adins::codec::catalog::{Catalog, MsgIndex};
use adins::codec::units;
use adins::engine::config::GatewayConfig;
use adins::engine::drive::{self, OwnFrames, Sink};
use adins::engine::{Engine, RxTime};
use adins::nav::state::{LAT_ID, LON_ID};
use adins::rig::commands::CommandReader;
use adins::rig::{Rig, RigOptions};
use adins::sim::flight::sigma_horizontal_m;
use adins::sim::scenario::Scenario;
use adins::sim::scenario_file;
use adins::wire::output::reset;
use std::collections::BTreeMap;
use std::convert::Infallible;
use std::path::Path;

pub fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

pub fn config() -> GatewayConfig {
    GatewayConfig::load(&root().join("config/gateway.toml")).expect("gateway.toml")
}

pub fn short() -> Scenario {
    scenario_file::load(&root().join("config/scenarios/short.toml")).expect("short.toml")
}

/// Which way a frame goes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Dir {
    /// Rig devices → engine.
    ToEngine,
    /// Engine → rig INS.
    ToRig,
}

/// What the injector does with a frame: entries of (delivery time, frame).
#[derive(Default)]
pub struct Out {
    items: Vec<(f64, Frame)>,
}

impl Out {
    /// Deliver at time `t` (not before the frame's own time).
    pub fn at(&mut self, t: f64, f: Frame) {
        self.items.push((t, f));
    }
}

/// The fault injector: `(t, dir, frame, out)`; pass the frame on with `out.at(t, frame)`.
pub type Injector<'a> = dyn FnMut(f64, Dir, Frame, &mut Out) + 'a;

/// A pass-through injector.
pub fn clean(t: f64, _d: Dir, f: Frame, out: &mut Out) {
    out.at(t, f);
}

pub struct Loop {
    pub engine: Engine,
    pub rig: Rig,
    pub catalog: Catalog,
    queue: BTreeMap<(i64, u64), (Dir, Frame)>,
    seq: u64,
    out: Out,
    /// Gateway frames the engine produced during the last step, with the engine's time stamp.
    pub gw_step: Vec<(f64, Frame)>,
    /// What the engine sent during the engine call being made (reused: no allocation).
    sent: Sent,
    /// Frames the engine was given (after the injector).
    pub delivered: u64,
    /// Called with `true` before and `false` after each engine call (allocation counting).
    pub gate: fn(bool),
    /// When set, every frame on the bus as a candump log beside the engine records it: rig
    /// frames at their delivery time, gateway frames at the engine's stamp.
    pub bus: Option<Vec<(f64, Frame)>>,
}

fn key_t(t: f64) -> i64 {
    (t * 1e9).round() as i64
}

/// A receive time as a candump log keeps it (µs), so a replay of the recorded bus sees the times
/// the engine saw (the engine's own [`drive::rx_time`]).
pub fn rx_time(t: f64) -> f64 {
    drive::rx_time(t).secs()
}

/// The engine's frames, as it sends them during one call.
struct Sent(Vec<(RxTime, Frame)>);

impl Sink for Sent {
    type Error = Infallible;
    fn transmit(&mut self, t: RxTime, f: &Frame) -> Result<(), Infallible> {
        self.0.push((t, *f));
        Ok(())
    }
}

impl Loop {
    pub fn new(opts: RigOptions) -> Self {
        Self::with(config(), &short(), opts)
    }

    pub fn with(cfg: GatewayConfig, sc: &Scenario, opts: RigOptions) -> Self {
        let catalog = cfg.catalog.clone();
        let rig = Rig::new(&cfg, sc, opts);
        let engine = Engine::new(cfg);
        Self {
            engine,
            rig,
            catalog,
            queue: BTreeMap::new(),
            seq: 0,
            out: Out::default(),
            gw_step: Vec::with_capacity(256),
            sent: Sent(Vec::with_capacity(256)),
            delivered: 0,
            gate: |_| {},
            bus: None,
        }
    }

    fn inject(&mut self, inj: &mut Injector, t: f64, d: Dir, f: Frame) {
        inj(t, d, f, &mut self.out);
        for (at, g) in self.out.items.drain(..) {
            self.queue.insert((key_t(at.max(t)), self.seq), (d, g));
            self.seq += 1;
        }
    }

    /// Delivers every queued frame due by `until`, with what the deliveries cause.
    fn pump(&mut self, inj: &mut Injector, until: f64) {
        let lim = key_t(until);
        while let Some(entry) = self.queue.first_entry() {
            if entry.key().0 > lim {
                break;
            }
            let ((kt, _), (d, f)) = entry.remove_entry();
            let at = rx_time(kt as f64 * 1e-9);
            match d {
                Dir::ToRig => self.rig.on_frame(&f),
                Dir::ToEngine => {
                    self.delivered += 1;
                    if let Some(b) = self.bus.as_mut() {
                        b.push((at, f));
                    }
                    (self.gate)(true);
                    let Ok(_) = drive::frame(
                        &mut self.engine,
                        RxTime(at),
                        &f,
                        OwnFrames::Feed,
                        &mut self.sent,
                    );
                    (self.gate)(false);
                    // Sent when the engine handled the frame.
                    self.forward(inj, at);
                }
            }
        }
    }

    /// Everything the engine has to send, onto the bus at time `at`: the engine's stamp is its
    /// own (tag) time, which a shifted time base moves away from the bus's time.
    fn forward(&mut self, inj: &mut Injector, at: f64) {
        let sent = std::mem::take(&mut self.sent.0);
        for &(te, g) in &sent {
            self.gw_step.push((te.secs(), g));
            if let Some(b) = self.bus.as_mut() {
                b.push((te.secs(), g));
            }
            self.inject(inj, at, Dir::ToRig, g);
        }
        // The buffer goes back, emptied, keeping its capacity.
        self.sent.0 = sent;
        self.sent.0.clear();
    }

    /// One rig step: its frames through the injector and the engine; false at the end.
    pub fn step(&mut self, inj: &mut Injector) -> bool {
        self.gw_step.clear();
        while let Some((t, f)) = self.rig.poll_transmit() {
            self.inject(inj, t, Dir::ToEngine, f);
            self.pump(inj, t);
        }
        let now = self.rig.t();
        self.pump(inj, now);
        (self.gate)(true);
        let Ok(()) = drive::timeout(&mut self.engine, drive::rx_time(now), &mut self.sent);
        (self.gate)(false);
        self.forward(inj, now);
        self.pump(inj, now);
        self.rig.step()
    }

    /// Runs until the rig's time reaches `t_end` (or the scenario ends); `each` sees the loop
    /// after every step. Returns false if the scenario ended.
    pub fn run_until(
        &mut self,
        t_end: f64,
        inj: &mut Injector,
        each: &mut dyn FnMut(&Loop),
    ) -> bool {
        while self.rig.t() < t_end {
            let more = self.step(inj);
            each(self);
            if !more {
                return false;
            }
        }
        true
    }

    /// Runs the whole scenario.
    pub fn run(&mut self, inj: &mut Injector, each: &mut dyn FnMut(&Loop)) {
        while self.run_until(f64::INFINITY, inj, each) {}
    }

    /// The driver stops at time `t`: the engine's timers up to then and its final status.
    pub fn finish(&mut self, inj: &mut Injector, t: f64) {
        self.pump(inj, t);
        let Ok(()) = drive::finish(&mut self.engine, drive::rx_time(t), &mut self.sent);
        self.forward(inj, t);
    }

    /// The rig INS's true horizontal error now (m).
    pub fn true_horizontal_error_m(&self) -> f64 {
        let m = &self.rig.world().truth().motion;
        let x = self.rig.world().true_state();
        horizontal_m(m.lat, m.h, x[LAT_ID], x[LON_ID])
    }

    /// The filter's horizontal 1σ now (m).
    pub fn sigma_horizontal_m(&self) -> f64 {
        let m = &self.rig.world().truth().motion;
        sigma_horizontal_m(self.engine.navigator().covariance(), m.lat, m.h)
    }

    /// Horizontal distance (m) of the engine's corrected INS position from the truth.
    pub fn corrected_error_m(&self) -> f64 {
        let nav = self.engine.navigator();
        let Some(s) = nav.last_ins() else {
            return f64::NAN;
        };
        let c = nav.corrected(s);
        let m = &self.rig.world().truth().motion;
        horizontal_m(m.lat, m.h, c.lat - m.lat, c.lon - m.lon)
    }
}

impl Loop {
    /// Horizontal velocity error (m/s) of the engine's corrected INS solution against the truth
    /// at the same time, and the filter's 1σ of it.
    pub fn corrected_velocity_error(&self) -> (f64, f64) {
        use adins::nav::state::V_ID;
        let nav = self.engine.navigator();
        let Some(s) = nav.last_ins() else {
            return (f64::NAN, f64::NAN);
        };
        let c = nav.corrected(s);
        let m = &self.rig.world().truth().motion;
        let truth = m.vel - m.acc * (m.t - s.t);
        let d = c.vel - truth;
        let p = nav.covariance();
        (
            d.x.hypot(d.y),
            (p[(V_ID, V_ID)] + p[(V_ID + 1, V_ID + 1)]).sqrt(),
        )
    }
}

pub fn horizontal_m(lat: f64, h: f64, dlat: f64, dlon: f64) -> f64 {
    use adins::nav::earth;
    ((earth::r_meridian(lat) + h) * dlat)
        .hypot((earth::r_prime_vertical(lat) + h) * lat.cos() * dlon)
}

/// A signal's slot and its DBC → SI factor.
pub fn signal(c: &Catalog, m: &str, s: &str) -> (MsgIndex, usize, f64) {
    let r = c.signal(m, s).unwrap();
    let unit = c.get(r.message).unwrap().signals[r.slot].unit.clone();
    (r.message, r.slot, units::to_si(&unit).unwrap())
}

/// Re-encodes `f` with signal `m.s` moved by `delta_si`; parity regenerated.
pub fn nudge(c: &Catalog, f: &Frame, m: &str, s: &str, delta_si: f64) -> Frame {
    let (mi, slot, k) = signal(c, m, s);
    let mut v = vec![0.0; c.max_signals()];
    let got = c.decode(f, &mut v).unwrap();
    assert_eq!(MsgIndex(got.message), mi);
    v[slot] += delta_si / k;
    c.encode(mi, &v).unwrap().0
}

/// A reset set as decoded from the gateway's frames: its sequence and its nine components (SI).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ResetSet {
    pub t: f64,
    pub seq: u16,
    pub v: [f64; 9],
}

impl ResetSet {
    pub fn dv_max(&self) -> f64 {
        self.v[..3].iter().fold(0.0, |a, x| a.max(x.abs()))
    }
    pub fn dh(&self) -> f64 {
        self.v[8]
    }
}

/// Collects the reset set's frames (as the config maps `[commands.reset]`) into sets: a set is
/// complete when all nine components of one sequence have been seen.
pub struct ResetDecoder {
    reader: CommandReader,
    cur: Option<(u16, u16, [f64; 9], f64)>,
    pub sets: Vec<ResetSet>,
}

impl ResetDecoder {
    pub fn new(cfg: &GatewayConfig) -> Self {
        Self {
            reader: CommandReader::new(&cfg.catalog, &cfg.commands),
            cur: None,
            sets: Vec::new(),
        }
    }

    pub fn on_frame(&mut self, c: &Catalog, t: f64, f: &Frame) {
        let Some(cmd) = self.reader.read(c, f) else {
            return;
        };
        let (Some(seq), true) = (cmd.seq, cmd.reset_bits != 0) else {
            return;
        };
        let cur = self.cur.get_or_insert((seq, 0, [0.0; 9], t));
        if cur.0 != seq {
            *cur = (seq, 0, [0.0; 9], t);
        }
        cur.1 |= cmd.reset_bits;
        for i in 0..reset::COMPONENTS {
            if cmd.reset_bits & (1 << i) != 0 {
                cur.2[i] = cmd.reset[i];
            }
        }
        if cur.1 == (1 << reset::COMPONENTS) - 1 {
            self.sets.push(ResetSet {
                t: cur.3,
                seq,
                v: cur.2,
            });
            self.cur = None;
        }
    }
}

/// CAN IDs of the rig's sources.
pub fn raw_id(f: &Frame) -> u32 {
    f.id().raw()
}

pub fn is_adc(f: &Frame) -> bool {
    matches!(f.id(), CanId::Standard(0x200..=0x204))
}

pub fn is_ins(f: &Frame) -> bool {
    matches!(f.id(), CanId::Standard(0x100..=0x10E))
}

/// A deterministic xorshift generator (tests need no external randomness).
pub struct Xs(pub u64);

impl Xs {
    pub fn next(&mut self) -> u64 {
        let mut x = self.0;
        x ^= x << 13;
        x ^= x >> 7;
        x ^= x << 17;
        self.0 = x;
        x
    }
    /// Uniform in [0, 1).
    pub fn unit(&mut self) -> f64 {
        (self.next() >> 11) as f64 / (1u64 << 53) as f64
    }
    pub fn below(&mut self, n: u64) -> u64 {
        self.next() % n
    }
}

/// Flips bit `bit` of the payload of `f`.
pub fn flip_bit(f: &Frame, bit: usize) -> Frame {
    let mut d = f.data().to_vec();
    let n = d.len() * 8;
    let b = bit % n;
    d[b / 8] ^= 1 << (b % 8);
    if d.len() <= 8 {
        Frame::classic(f.id(), &d).unwrap()
    } else {
        Frame::fd(f.id(), adins::can::frame::CANFD_FDF, &d).unwrap()
    }
}

/// Sets the SSM bits of the ARINC word carrying signal `sig` of message `msg` (the word whose
/// name prefixes the signal name), regenerating parity so that only the SSM is off.
pub fn with_ssm(c: &Catalog, f: &Frame, msg: &str, sig: &str, ssm: u8) -> Frame {
    let mi = c.message(msg).unwrap();
    let def = c.get(mi).unwrap();
    let w = def
        .words
        .iter()
        .find(|w| sig.starts_with(&format!("{}_", w.name)))
        .unwrap_or_else(|| panic!("no word for {msg}.{sig}"));
    let mut d = f.data().to_vec();
    let o = usize::from(w.byte_offset);
    let word = Word::from_le_bytes([d[o], d[o + 1], d[o + 2], d[o + 3]])
        .with_ssm_bits(ssm)
        .with_parity();
    d[o..o + 4].copy_from_slice(&word.to_le_bytes());
    Frame::classic(f.id(), &d).unwrap()
}

pub fn id_of(c: &Catalog, msg: &str) -> CanId {
    c.get(c.message(msg).unwrap()).unwrap().id
}
