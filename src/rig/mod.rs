//! The simulated rig: the aircraft's devices (platform INS, air data computer, flux valve) as
//! they appear on CAN. A pure simulator stepped by virtual time: each step queues the frames
//! the devices publish, and the gateway's reset commands fed back are applied to the INS as a
//! real platform would — a set of components sharing one sequence number, applied once, then
//! acknowledged in the INS status. What each device publishes and how commands are read comes
//! from the gateway configuration's mapping ([`crate::wire`]), so the rig always speaks the
//! wire the gateway is configured for. Bus drivers put its frames on SocketCAN; `adins sim`
//! feeds them straight to the engine.

pub mod capacity;
pub mod closed_loop;
pub mod commands;
pub mod devices;
pub mod truth;

use crate::can::frame::Frame;
use crate::codec::catalog::Catalog;
use crate::engine::config::GatewayConfig;
use crate::nav::attitude::c_b_n;
use crate::nav::earth::horizontal_m;
use crate::nav::feedback::Reset;
use crate::nav::params::WindModelId;
use crate::nav::sensors::InsSample;
use crate::nav::state::*;
use crate::sim::air_data::AdcOutput;
use crate::sim::ins::InitialErrors;
use crate::sim::scenario::Scenario;
use crate::sim::world::{Due, World};
use crate::wire::fields::{adc, flux_valve, ins};
use crate::wire::output::reset;
use crate::wire::{PerSensor, Sensor};
use commands::CommandReader;
use devices::DeviceFrames;
use nalgebra::Vector3;
use std::collections::VecDeque;

#[derive(Debug, Clone, PartialEq)]
pub struct RigOptions {
    pub seed: u64,
    pub wind_model: WindModelId,
    pub adc_rate_hz: f64,
    pub flux_valve_rate_hz: f64,
    /// σ of the INS azimuth error before the gateway's coarse alignment (deg).
    pub initial_azimuth_sigma_deg: f64,
    /// Fault injection: the INS ignores reset commands and never acknowledges.
    pub acknowledge: bool,
    /// Fault injection: windows `[start, end)` of virtual time (s) in which the INS publishes
    /// nothing (its platform runs on); `end` may be infinite.
    pub ins_silent: Vec<(f64, f64)>,
    /// The devices' time tags start here (s), as if powered up that long before the flight
    /// (a tag near its rollover, for tests).
    pub tag_start_s: f64,
    /// Interval of the truth history (s).
    pub record_interval_s: f64,
}

impl Default for RigOptions {
    fn default() -> Self {
        Self {
            seed: 1,
            wind_model: WindModelId::II,
            adc_rate_hz: 20.0,
            flux_valve_rate_hz: 10.0,
            initial_azimuth_sigma_deg: 2.0,
            acknowledge: true,
            ins_silent: Vec::new(),
            tag_start_s: 0.0,
            record_interval_s: 1.0,
        }
    }
}

/// The truth at one instant, as the rig's summary keeps it.
#[derive(Debug, Clone, Copy, serde::Serialize)]
pub struct TruthPoint {
    pub t: f64,
    pub true_horizontal_error_m: f64,
    pub pure_ins_true_horizontal_error_m: f64,
    pub true_vertical_error_m: f64,
    pub turning: bool,
}

#[derive(Debug, Clone, serde::Serialize)]
pub struct RigSummary {
    pub duration_s: f64,
    pub resets_applied: u64,
    /// Reset components received again for a set already applied (resends), ignored.
    pub duplicate_components_ignored: u64,
    pub last_applied_seq: u16,
    pub frames_sent: u64,
    pub commands_received: u64,
    /// Values the devices could not carry (clamped to their signal's range): a flight beyond
    /// what the wire carries.
    pub values_saturated: u64,
    pub final_true_horizontal_error_m: f64,
    pub final_pure_ins_true_horizontal_error_m: f64,
    pub max_true_horizontal_error_m: f64,
    pub history: Vec<TruthPoint>,
}

#[derive(Debug, Clone, Copy, Default)]
struct RigCounters {
    resets_applied: u64,
    /// Reset components of a set already applied (resends), ignored.
    duplicates: u64,
    frames_sent: u64,
    /// Gateway command frames (reset components and drift compensation) received.
    commands: u64,
}

/// A reset set being collected: components seen (bit i) and their values.
#[derive(Debug, Clone, Copy, Default)]
struct Collecting {
    seq: u16,
    seen: u16,
    values: [f64; reset::COMPONENTS],
}

pub struct Rig {
    catalog: Catalog,
    world: World,
    opts: RigOptions,
    /// Each sensor's device.
    devices: PerSensor<DeviceFrames>,
    commands: CommandReader,
    collecting: Collecting,
    last_applied: u16,
    drift_applied: Vector3<f64>,
    outbox: VecDeque<(f64, Sensor, Frame)>,
    due: Due,
    counters: RigCounters,
    history: Vec<TruthPoint>,
    next_record: f64,
    /// Where the truth goes as the flight goes on (`adins rig --truth`).
    truth: Option<truth::TruthWriter>,
}

impl Rig {
    /// The rig for the wire `gw` maps, flying `scenario`.
    pub fn new(gw: &GatewayConfig, scenario: &Scenario, opts: RigOptions) -> Self {
        let src = &gw.sources;
        // The azimuth before coarse alignment: the INS levels itself but only knows north
        // roughly; the gateway's flux-valve alignment then leaves the valve's own error (its
        // deviation at the alignment heading and the averaged noise, ≈ 16′ with
        // config/nav.toml's valve), which the navigator takes as φ_U's covariance.
        let init = InitialErrors::draw_before_alignment(
            &src.initial_sigma,
            opts.initial_azimuth_sigma_deg.to_radians(),
            opts.seed,
        );
        let world = World::new(
            scenario,
            src,
            opts.wind_model,
            opts.seed,
            (opts.adc_rate_hz, opts.flux_valve_rate_hz),
            &init,
            gw.ins_vertical_loop(),
        );
        let c = &gw.catalog;
        let mut rig = Self {
            devices: PerSensor::from_fn(|s| {
                DeviceFrames::new(c, &gw.compiled[s], opts.tag_start_s)
            }),
            commands: CommandReader::new(c, &gw.commands),
            catalog: c.clone(),
            world,
            opts,
            collecting: Collecting::default(),
            last_applied: 0,
            drift_applied: Vector3::zeros(),
            outbox: VecDeque::with_capacity(64),
            due: Due::with_capacity(),
            counters: RigCounters::default(),
            history: Vec::new(),
            next_record: 0.0,
            truth: None,
        };
        rig.publish_ins();
        rig.record();
        rig
    }

    pub fn world(&self) -> &World {
        &self.world
    }
    pub fn t(&self) -> f64 {
        self.world.truth().motion.t
    }
    pub fn duration(&self) -> f64 {
        self.world.duration()
    }

    /// The next frame the devices put on the bus, with its virtual send time.
    #[must_use]
    pub fn poll_transmit(&mut self) -> Option<(f64, Frame)> {
        self.poll_transmit_device().map(|(t, _, f)| (t, f))
    }

    /// [`poll_transmit`](Self::poll_transmit) with the sensor whose device sent the frame.
    #[must_use]
    pub fn poll_transmit_device(&mut self) -> Option<(f64, Sensor, Frame)> {
        let f = self.outbox.pop_front();
        if f.is_some() {
            self.counters.frames_sent += 1;
        }
        f
    }

    /// Advances one INS step and queues the frames of the samples that fell due, in time order.
    /// False at the end of the scenario.
    pub fn step(&mut self) -> bool {
        let mut due = std::mem::take(&mut self.due);
        if !self.world.step(&mut due) {
            self.due = due;
            return false;
        }
        for a in &due.adc {
            self.publish_adc(a);
        }
        for f in &due.flux_valve {
            let d = &mut self.devices[Sensor::FluxValve];
            d.set(flux_valve::MAGNETIC_HEADING, f.magnetic_heading);
            self.publish(Sensor::FluxValve, f.t);
        }
        self.due = due;
        self.publish_ins();
        self.record();
        if let Some(w) = &mut self.truth {
            w.offer(&self.world, self.opts.tag_start_s);
        }
        true
    }

    /// Writes the truth into `w` from now on, at its interval (the current instant first).
    pub fn write_truth(&mut self, mut w: truth::TruthWriter) {
        w.offer(&self.world, self.opts.tag_start_s);
        self.truth = Some(w);
    }

    /// The truth writer given to [`write_truth`](Self::write_truth), to finish it.
    pub fn take_truth(&mut self) -> Option<truth::TruthWriter> {
        self.truth.take()
    }

    fn publish(&mut self, device: Sensor, t: f64) {
        let outbox = &mut self.outbox;
        self.devices[device].publish(&self.catalog, t, &mut |f| {
            outbox.push_back((t, device, f));
        });
    }

    fn publish_adc(&mut self, a: &AdcOutput) {
        let d = &mut self.devices[Sensor::Adc];
        for (i, v) in [
            (adc::TAS, a.sample.tas),
            (adc::BARO_ALT, a.pressure_altitude),
            (adc::CAS, a.cas),
            (adc::MACH, a.mach),
            (adc::SAT, a.sat),
            (adc::ALT_RATE, a.altitude_rate),
            (adc::ALPHA, a.alpha),
            (adc::BETA, a.beta),
        ] {
            d.set(i, v);
        }
        self.publish(Sensor::Adc, a.sample.t);
    }

    fn publish_ins(&mut self) {
        let s: InsSample = self.world.ins_output();
        let t = self.world.truth().motion.t;
        if self.opts.ins_silent.iter().any(|&(a, b)| t >= a && t < b) {
            return;
        }
        let c_bp = c_b_n(s.heading, s.pitch, s.roll);
        let f_b = c_bp.transpose() * s.specific_force;
        let w_b = self.world.truth().motion.omega_ib_body();
        let ack = if self.opts.acknowledge {
            self.last_applied
        } else {
            0
        };
        let d = &mut self.devices[Sensor::Ins];
        // The navigation body axes are right, forward, up; the wire's signs are ARINC 429/704's
        // (docs/equipment.md): rates about the right axis (326, nose up) and the forward axis
        // (327, right wing down) are right-handed about those axes, but 330 is positive nose
        // RIGHT, i.e. about body down: minus the rate about up.
        for (i, v) in [
            (ins::LAT, s.lat),
            (ins::LON, s.lon),
            (ins::ALT, s.h),
            (ins::VEL_N, s.vel.y),
            (ins::VEL_E, s.vel.x),
            (ins::VEL_U, s.vel.z),
            (ins::PITCH, s.pitch),
            (ins::ROLL, s.roll),
            (ins::HEADING, s.heading),
            (ins::F_FORWARD, f_b.y),
            (ins::F_RIGHT, f_b.x),
            (ins::F_UP, f_b.z),
            (ins::RATE_PITCH, w_b.x),
            (ins::RATE_ROLL, w_b.y),
            (ins::RATE_YAW, -w_b.z),
        ] {
            d.set(i, v);
        }
        for (i, n) in [
            (ins::ACK_SEQ, u64::from(ack)),
            // Navigating, valid.
            (ins::MODE, 2),
            (ins::VALID, 1),
            (ins::RESET_PENDING, u64::from(self.collecting.seen != 0)),
            (ins::RESET_COUNT, self.counters.resets_applied),
        ] {
            d.set_count(i, n);
        }
        self.publish(Sensor::Ins, t);
    }

    /// A frame from the bus: the gateway's reset components and drift compensation, as the
    /// configuration maps them, are taken; anything else is not the INS's business.
    pub fn on_frame(&mut self, frame: &Frame) {
        let Some(c) = self.commands.read(&self.catalog, frame) else {
            return;
        };
        self.counters.commands += 1;
        if !self.opts.acknowledge {
            return;
        }
        if c.reset_bits != 0
            && let Some(seq) = c.seq
        {
            self.take_reset(seq, &c);
        }
        // Compensation is absolute on the wire; the platform takes the change.
        for j in 0..3 {
            if c.drift_bits & (1 << j) != 0 {
                let mut d = Vector3::zeros();
                d[j] = c.drift[j] - self.drift_applied[j];
                self.world.compensate_drift(&d);
                self.drift_applied[j] = c.drift[j];
            }
        }
    }

    fn take_reset(&mut self, seq: u16, c: &commands::CommandFrame) {
        if seq == self.last_applied {
            // A resend of a set already applied: never apply twice.
            self.counters.duplicates += 1;
            return;
        }
        if self.collecting.seq != seq {
            self.collecting = Collecting {
                seq,
                ..Collecting::default()
            };
        }
        for i in 0..reset::COMPONENTS {
            if c.reset_bits & (1 << i) != 0 {
                self.collecting.values[i] = c.reset[i];
            }
        }
        self.collecting.seen |= c.reset_bits;
        if self.collecting.seen != (1 << reset::COMPONENTS) - 1 {
            return;
        }
        let v = self.collecting.values;
        let r = Reset {
            dv: Vector3::new(v[0], v[1], v[2]),
            dphi: Vector3::new(v[3], v[4], v[5]),
            dlat: v[6],
            dlon: v[7],
            dh: v[8],
        };
        self.world.apply_reset(&r);
        if self.counters.resets_applied == 0 {
            // The first set is the gateway's coarse azimuth alignment from the flux valve; a
            // standalone INS aligns the same way, so the pure INS beside the loop gets it too
            // and stays a fair comparison.
            self.world.pure.apply_reset(&r);
        }
        self.last_applied = seq;
        self.collecting = Collecting::default();
        self.counters.resets_applied += 1;
    }

    fn record(&mut self) {
        let m = &self.world.truth().motion;
        if m.t + 1e-9 < self.next_record {
            return;
        }
        self.next_record += self.opts.record_interval_s;
        let x = self.world.true_state();
        let p = self.world.pure_true_errors();
        self.history.push(TruthPoint {
            t: m.t,
            true_horizontal_error_m: horizontal_m(m.lat, m.h, x[LAT_ID], x[LON_ID]),
            pure_ins_true_horizontal_error_m: horizontal_m(m.lat, m.h, p[LAT_ID], p[LON_ID]),
            true_vertical_error_m: x[H_ID],
            turning: m.turning,
        });
    }

    /// Values the devices could not carry so far.
    pub fn values_saturated(&self) -> u64 {
        self.devices.values().map(DeviceFrames::saturated).sum()
    }

    pub fn summary(&self) -> RigSummary {
        let last = self.history.last().copied();
        RigSummary {
            duration_s: self.t(),
            resets_applied: self.counters.resets_applied,
            duplicate_components_ignored: self.counters.duplicates,
            last_applied_seq: self.last_applied,
            frames_sent: self.counters.frames_sent,
            commands_received: self.counters.commands,
            values_saturated: self.values_saturated(),
            final_true_horizontal_error_m: last.map_or(0.0, |p| p.true_horizontal_error_m),
            final_pure_ins_true_horizontal_error_m: last
                .map_or(0.0, |p| p.pure_ins_true_horizontal_error_m),
            max_true_horizontal_error_m: self
                .history
                .iter()
                .map(|p| p.true_horizontal_error_m)
                .fold(0.0, f64::max),
            history: self.history.clone(),
        }
    }
}
