//! What `adins report` keeps of a replay, step by step: the source cycles (CSV rows), the
//! navigation every 0.1 s of source time, every fusion of every measurement, every reset event,
//! the phase, health and counters over the log's clock, frame rates, the gateway frames of the
//! log matched with the replay's (latency), and the truth matched to INS cycles by source time.

use super::csvs::{GatewayCsvs, SourceCsvs};
use crate::can::candump::{LogRecord, ReadError};
use crate::can::frame::{CanId, Frame};
use crate::codec::Catalog;
use crate::engine::config::GatewayConfig;
use crate::engine::resets::ResetCounters;
use crate::engine::{Counters, Engine, Health, Phase, RxTime, Solution};
use crate::nav::earth;
use crate::nav::filter::FusionStatus;
use crate::nav::navigator::{AID_COUNT, Aid};
use crate::nav::sensors::wrap_pi;
use crate::nav::state::*;
use crate::review::replay::Observer;
use crate::rig::truth::TruthRow;
use crate::wire::Sensor;
use crate::wire::fields::ins;
use nalgebra::{Matrix4, Vector4};
use std::collections::{BTreeMap, VecDeque};

/// Interval of the navigation samples (s of source time).
pub const NAV_INTERVAL_S: f64 = 0.1;
/// Interval of the timeline samples (s of log time); changes are sampled when they happen.
pub const TIMELINE_INTERVAL_S: f64 = 0.5;
/// A truth row belongs to the INS cycle whose source time is this close (tags are 10 µs).
pub const TRUTH_TOLERANCE_S: f64 = 1e-3;
/// A latency below this is none: candump logs stamp in µs, and a frame stamped with its
/// cause's stamp differs from it by f64 rounding only (ns at epoch-scale stamps).
pub const LATENCY_RESOLUTION_S: f64 = 1e-6;

/// Frame categories of the rate plot: the three sources, the gateway's own, the rest.
pub const CATEGORIES: [&str; 5] = ["ins", "adc", "flux_valve", "gateway", "other"];

/// The navigation at one INS cycle.
#[derive(Debug, Clone, Copy)]
pub struct NavSample {
    /// Source time (s).
    pub t: f64,
    /// What the INS sent: lat, lon (rad), alt (m), vel E, N, U (m/s), heading (rad).
    pub ins: [f64; 7],
    pub sol: Solution,
    /// √diag P.
    pub sigma: [f64; N],
    /// Latitude and height of the corrected solution (rad, m), for σ in metres.
    pub lat: f64,
    pub h: f64,
}

/// One fusion of one measurement.
#[derive(Debug, Clone, Copy)]
pub struct Fusion {
    /// Source time of the INS cycle the engine was at (s).
    pub t: f64,
    pub innovation: f64,
    pub variance: f64,
    pub rejected: bool,
}

impl Fusion {
    pub fn nis(&self) -> f64 {
        self.innovation * self.innovation / self.variance
    }
}

/// Running NIS figures of one measurement.
#[derive(Debug, Clone, Copy, Default, serde::Serialize)]
pub struct NisStats {
    pub samples: u64,
    pub rejected: u64,
    pub sum: f64,
    pub max: f64,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum ResetKind {
    Send,
    Resend,
    Probe,
    Ack,
    GaveUp,
    Withheld,
}

#[derive(Debug, Clone, Copy)]
pub struct ResetEvent {
    pub t: f64,
    /// Log time (s since the first record).
    pub rx: f64,
    pub kind: ResetKind,
    pub seq: u16,
    /// The set's components (send): δV E, N, U (m/s), φ E, N, U (rad), δL, δλ (rad), δh (m).
    pub comps: [f64; 9],
    /// Latitude and height then, for δL, δλ in metres.
    pub lat: f64,
    pub h: f64,
}

/// Phase, health and counters at one instant of the log's clock.
#[derive(Debug, Clone, Copy)]
pub struct TimelineSample {
    pub rx: f64,
    pub phase: Phase,
    pub health: Health,
    pub counters: Counters,
    pub rejected_innovations: u64,
}

/// One gateway frame of the log matched with the replay's: how long after its cause it was
/// stamped in the log.
#[derive(Debug, Clone, Copy)]
pub struct Latency {
    pub rx: f64,
    pub latency_s: f64,
    pub command: bool,
}

/// The gateway's true errors at one truth instant (corrected solution − truth) and the
/// filter's σ then.
#[derive(Debug, Clone, Copy)]
pub struct TruthError {
    pub t: f64,
    /// North, east, up position error (m).
    pub pos: [f64; 3],
    pub vel: [f64; 3],
    /// Heading error (rad).
    pub heading: f64,
    /// Wind error east, north (m/s).
    pub wind: [f64; 2],
    /// The true steady wind east, north (m/s).
    pub wind_truth: [f64; 2],
    pub sig_pos: [f64; 3],
    pub sig_vel: [f64; 3],
    pub sig_heading: f64,
    /// NEES of horizontal velocity and position (4 degrees of freedom).
    pub nees: f64,
    pub turning: bool,
}

impl TruthError {
    pub fn horizontal(&self) -> f64 {
        self.pos[0].hypot(self.pos[1])
    }
}

pub struct Collector {
    catalog: Catalog,
    /// Catalog message index → category (0–2 a source, 3 the gateway's own).
    category: Vec<u8>,
    command: Vec<bool>,
    gate: f64,
    pub csv: SourceCsvs,
    /// Taken at the end to finish the files.
    pub gw: Option<GatewayCsvs>,
    slots: Vec<f64>,
    pub t0: Option<f64>,
    pub t_last: f64,
    last_ins_raw: [f64; 7],
    prev_counters: Counters,
    prev_resets: ResetCounters,
    prev_fusion: [FusionStatus; AID_COUNT],
    pub nav: Vec<NavSample>,
    next_nav: f64,
    restarts: u64,
    pub sessions: u64,
    pub timeline: Vec<TimelineSample>,
    next_timeline: f64,
    last_state: Option<(Phase, crate::wire::PerSensor<bool>)>,
    pub fusions: [Vec<Fusion>; AID_COUNT],
    pub nis: [NisStats; AID_COUNT],
    pub resets: Vec<ResetEvent>,
    /// Frames per second of log time, per category.
    pub rates: BTreeMap<u64, [u64; 5]>,
    /// Sample times of each source's cycles (source clock).
    pub cycle_times: [Vec<f64>; 3],
    /// Gateway frames of the log and of the replay not yet matched: (time, id, data).
    log_own: VecDeque<(f64, CanId, [u8; 8], u8)>,
    sent_q: VecDeque<(f64, CanId, [u8; 8], u8)>,
    pub latency: Vec<Latency>,
    pub own_in_log: u64,
    pub matched: u64,
    /// Index of the first gateway frame of the log that differs from the replay's.
    pub diverged_at: Option<u64>,
    truth: Vec<TruthRow>,
    next_truth: usize,
    pub truth_rows: usize,
    pub truth_errors: Vec<TruthError>,
}

fn frame_key(f: &Frame) -> (CanId, [u8; 8], u8) {
    let mut d = [0u8; 8];
    let data = f.data();
    let n = data.len().min(8);
    d[..n].copy_from_slice(&data[..n]);
    (f.id(), d, data.len() as u8)
}

impl Collector {
    pub fn new(
        cfg: &GatewayConfig,
        dir: &std::path::Path,
        mut truth: Vec<TruthRow>,
    ) -> anyhow::Result<Self> {
        let n = cfg.catalog.messages().len();
        let mut category = vec![4u8; n];
        for (si, src) in cfg.compiled.values().enumerate() {
            // Messages that only carry copies (standard words the gateway does not need) are
            // still the source's frames: they count in its rate, not as "other".
            let copies = src.copies.iter().flatten().map(|t| &t.message);
            for m in src.messages.iter().chain(copies) {
                category[m.0 as usize] = si as u8;
            }
        }
        for m in cfg.own_messages() {
            category[m.0 as usize] = 3;
        }
        let mut command = vec![false; n];
        for g in &cfg.commands {
            for m in &g.messages {
                command[m.0 as usize] = true;
            }
        }
        truth.sort_by(|a, b| a.source_t.total_cmp(&b.source_t));
        let gate = cfg.file.filter.gate_sigma.powi(2);
        Ok(Collector {
            catalog: cfg.catalog.clone(),
            category,
            command,
            gate,
            csv: SourceCsvs::create(cfg, dir)?,
            gw: Some(GatewayCsvs::create(cfg, dir)?),
            slots: vec![0.0; cfg.catalog.max_signals()],
            t0: None,
            t_last: 0.0,
            last_ins_raw: [f64::NAN; 7],
            prev_counters: Counters::default(),
            prev_resets: ResetCounters::default(),
            prev_fusion: [FusionStatus::default(); AID_COUNT],
            nav: Vec::new(),
            next_nav: f64::NEG_INFINITY,
            restarts: 0,
            sessions: 0,
            timeline: Vec::new(),
            next_timeline: 0.0,
            last_state: None,
            fusions: Default::default(),
            nis: [NisStats::default(); AID_COUNT],
            resets: Vec::new(),
            rates: BTreeMap::new(),
            cycle_times: Default::default(),
            log_own: VecDeque::new(),
            sent_q: VecDeque::new(),
            latency: Vec::new(),
            own_in_log: 0,
            matched: 0,
            diverged_at: None,
            truth_rows: truth.len(),
            truth,
            next_truth: 0,
            truth_errors: Vec::new(),
        })
    }

    pub fn gate(&self) -> f64 {
        self.gate
    }

    /// Whether the log stamps its gateway frames later than their causes. A daemon's
    /// `--record` stamps them with their cause's stamp, but epoch-scale stamps in f64 seconds
    /// leave a residue of a few ns: below 1 µs (the log's resolution) is no latency.
    pub fn latency_measured(&self) -> bool {
        self.latency
            .iter()
            .any(|l| l.latency_s.abs() >= LATENCY_RESOLUTION_S)
    }

    fn rel(&self, t: f64) -> f64 {
        t - self.t0.unwrap_or(t)
    }

    /// Pairs the gateway frames of the log with the replay's, in order, while they agree.
    fn match_own(&mut self) {
        while self.diverged_at.is_none()
            && let (Some(a), Some(b)) = (self.log_own.front(), self.sent_q.front())
        {
            if (a.1, a.2, a.3) != (b.1, b.2, b.3) {
                self.diverged_at = Some(self.matched);
                self.log_own.clear();
                self.sent_q.clear();
                return;
            }
            let cmd = self
                .catalog
                .lookup(a.1)
                .is_some_and(|m| self.command[m.0 as usize]);
            self.latency.push(Latency {
                rx: self.rel(a.0),
                latency_s: a.0 - b.0,
                command: cmd,
            });
            self.matched += 1;
            self.log_own.pop_front();
            self.sent_q.pop_front();
        }
    }

    fn on_source_frame(&mut self, si: usize, rec: &LogRecord) -> anyhow::Result<()> {
        let Ok(report) = self.catalog.decode(&rec.frame, &mut self.slots) else {
            return Ok(());
        };
        if self.csv.on_frame(si, rec, &report, &self.slots)? {
            let w = &self.csv.wide[si];
            self.cycle_times[si].push(w.last_t(si));
            if si == 0 {
                let v = w.values(0);
                self.last_ins_raw = [
                    v[ins::LAT],
                    v[ins::LON],
                    v[ins::ALT],
                    v[ins::VEL_E],
                    v[ins::VEL_N],
                    v[ins::VEL_U],
                    v[ins::HEADING],
                ];
            }
        }
        Ok(())
    }

    fn on_ins_cycle(&mut self, e: &Engine) {
        let c = e.counters();
        if c.restarts != self.restarts {
            self.restarts = c.restarts;
            self.next_nav = f64::NEG_INFINITY;
            self.next_truth = 0;
        }
        let now = e.now().secs();
        let nav = e.navigator();
        let p = nav.covariance();
        self.match_truth(e, now, p);
        if now < self.next_nav {
            return;
        }
        if !self.next_nav.is_finite() {
            self.sessions += 1;
        }
        self.next_nav = if self.next_nav.is_finite() {
            self.next_nav + NAV_INTERVAL_S
        } else {
            now + NAV_INTERVAL_S
        };
        let Some(sol) = e.solution() else { return };
        self.nav.push(NavSample {
            t: now,
            ins: self.last_ins_raw,
            sol,
            sigma: std::array::from_fn(|i| p[(i, i)].max(0.0).sqrt()),
            lat: sol.lat_deg.to_radians(),
            h: sol.alt_m,
        });
    }

    fn match_truth(&mut self, e: &Engine, now: f64, p: &StateMat) {
        while self.next_truth < self.truth.len()
            && self.truth[self.next_truth].source_t < now - TRUTH_TOLERANCE_S
        {
            self.next_truth += 1;
        }
        let Some(tr) = self.truth.get(self.next_truth).copied() else {
            return;
        };
        if (tr.source_t - now).abs() > TRUTH_TOLERANCE_S {
            return;
        }
        self.next_truth += 1;
        let Some(sol) = e.solution() else { return };
        let x = e.navigator().estimate();
        let (lat, h) = (tr.lat, tr.h);
        let rn = earth::r_meridian(lat) + h;
        let re = (earth::r_prime_vertical(lat) + h) * lat.cos();
        let dlat = sol.lat_deg.to_radians() - tr.lat;
        let dlon = wrap_pi(sol.lon_deg.to_radians() - tr.lon);
        let sd = |i: usize| p[(i, i)].max(0.0).sqrt();
        let idx = [V_ID, V_ID + 1, LAT_ID, LON_ID];
        let ev = Vector4::new(
            sol.vel_enu_mps[0] - tr.vel[0],
            sol.vel_enu_mps[1] - tr.vel[1],
            dlat,
            dlon,
        );
        let pm = Matrix4::from_fn(|r, c| p[(idx[r], idx[c])]);
        let nees = pm
            .try_inverse()
            .map_or(f64::NAN, |inv| (ev.transpose() * inv * ev)[(0, 0)]);
        self.truth_errors.push(TruthError {
            t: now,
            pos: [dlat * rn, dlon * re, sol.alt_m - tr.h],
            vel: [
                sol.vel_enu_mps[0] - tr.vel[0],
                sol.vel_enu_mps[1] - tr.vel[1],
                sol.vel_enu_mps[2] - tr.vel[2],
            ],
            heading: wrap_pi(sol.heading_deg.to_radians() - tr.heading),
            wind: [x[WIND_ID] - tr.wind[0], x[WIND_ID + 1] - tr.wind[1]],
            wind_truth: tr.wind,
            sig_pos: [sd(LAT_ID) * rn, sd(LON_ID) * re, sd(H_ID)],
            sig_vel: [sd(V_ID), sd(V_ID + 1), sd(V_ID + 2)],
            sig_heading: sd(PHI_ID + 2),
            nees,
            turning: tr.turning,
        });
    }

    fn on_fusions(&mut self, e: &Engine) {
        let nav = e.navigator();
        let now = e.now().secs();
        for a in Aid::ALL {
            let s = *nav.status(a);
            let i = a as usize;
            if s == self.prev_fusion[i] {
                continue;
            }
            self.prev_fusion[i] = s;
            // A new navigator (engine restart) starts from an empty status.
            if s.innovation_variance.is_nan() || s.innovation_variance <= 0.0 {
                continue;
            }
            let f = Fusion {
                t: now,
                innovation: s.innovation,
                variance: s.innovation_variance,
                rejected: s.rejected,
            };
            let st = &mut self.nis[i];
            let nis = f.nis();
            st.samples += 1;
            st.rejected += u64::from(f.rejected);
            if nis.is_finite() {
                st.sum += nis;
                st.max = st.max.max(nis);
            }
            self.fusions[i].push(f);
        }
    }

    fn on_resets(&mut self, e: &Engine, rx: f64) {
        let rc = e.resets().counters;
        let p = self.prev_resets;
        if rc == p {
            return;
        }
        self.prev_resets = rc;
        let t = e.now().secs();
        let (lat, h) = e
            .solution()
            .map_or((0.0, 0.0), |s| (s.lat_deg.to_radians(), s.alt_m));
        let fl = e.resets().in_flight;
        let seq = fl.map_or(0, |f| f.seq);
        let ev = |kind, seq, comps| ResetEvent {
            t,
            rx,
            kind,
            seq,
            comps,
            lat,
            h,
        };
        if rc.sets_acked > p.sets_acked {
            let s = e.resets().last_ack.unwrap_or(0);
            self.resets.push(ev(ResetKind::Ack, s, [0.0; 9]));
        }
        if rc.ack_timeouts > p.ack_timeouts {
            self.resets.push(ev(ResetKind::GaveUp, seq, [0.0; 9]));
        }
        if rc.withheld_by_limit > p.withheld_by_limit {
            self.resets.push(ev(ResetKind::Withheld, seq, [0.0; 9]));
        }
        for _ in p.resends..rc.resends {
            self.resets.push(ev(ResetKind::Resend, seq, [0.0; 9]));
        }
        for _ in p.probes..rc.probes {
            self.resets.push(ev(ResetKind::Probe, seq, [0.0; 9]));
        }
        if rc.sets_sent > p.sets_sent
            && let Some(f) = fl
        {
            let r = &f.reset;
            let comps = [
                r.dv.x, r.dv.y, r.dv.z, r.dphi.x, r.dphi.y, r.dphi.z, r.dlat, r.dlon, r.dh,
            ];
            self.resets.push(ev(ResetKind::Send, f.seq, comps));
        }
    }

    fn on_timeline(&mut self, e: &Engine, rx: f64, force: bool) {
        let h = e.health();
        let state = (e.phase(), h.ok);
        if !force && rx < self.next_timeline && self.last_state == Some(state) {
            return;
        }
        if rx >= self.next_timeline {
            self.next_timeline =
                (rx / TIMELINE_INTERVAL_S).floor() * TIMELINE_INTERVAL_S + TIMELINE_INTERVAL_S;
        }
        self.last_state = Some(state);
        self.timeline.push(TimelineSample {
            rx,
            phase: e.phase(),
            health: h,
            counters: e.counters(),
            rejected_innovations: e.navigator().counters().rejections,
        });
    }
}

impl Observer for Collector {
    fn malformed(&mut self, _line: u64, _e: &ReadError) -> anyhow::Result<()> {
        Ok(())
    }

    fn sent(&mut self, t: RxTime, f: &Frame) -> anyhow::Result<()> {
        if let Some(g) = &mut self.gw {
            g.on_sent(t, f)?;
        }
        if self.diverged_at.is_none() {
            let (id, d, n) = frame_key(f);
            self.sent_q.push_back((t.secs(), id, d, n));
            self.match_own();
        }
        Ok(())
    }

    fn step(&mut self, rec: &LogRecord, fed: bool, e: &Engine) -> anyhow::Result<()> {
        let t = rec.time.as_secs_f64();
        if self.t0.is_none() {
            self.t0 = Some(t);
        }
        self.t_last = self.t_last.max(t);
        let rx = self.rel(t);
        let cat = if rec.frame.is_data() {
            self.catalog
                .lookup(rec.frame.id())
                .map_or(4, |m| self.category[m.0 as usize])
        } else {
            4
        };
        if rx.is_finite() && rx >= 0.0 {
            self.rates.entry(rx as u64).or_default()[cat as usize] += 1;
        }
        if !fed {
            self.own_in_log += 1;
            if self.diverged_at.is_none() {
                let (id, d, n) = frame_key(&rec.frame);
                self.log_own.push_back((t, id, d, n));
                self.match_own();
            }
        } else if (cat as usize) < Sensor::N {
            self.on_source_frame(cat as usize, rec)?;
        }
        let c = e.counters();
        if c.samples[Sensor::Ins] != self.prev_counters.samples[Sensor::Ins] {
            self.on_ins_cycle(e);
        }
        self.on_fusions(e);
        self.on_resets(e, rx);
        self.on_timeline(e, rx, false);
        self.prev_counters = c;
        Ok(())
    }

    fn end(&mut self, e: &Engine) -> anyhow::Result<()> {
        let rx = self.rel(self.t_last);
        self.on_resets(e, rx);
        self.on_timeline(e, rx, true);
        Ok(())
    }
}
