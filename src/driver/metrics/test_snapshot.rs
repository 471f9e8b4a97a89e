//! A snapshot whose every value is distinct, for the renderer's and the server's tests.

use crate::can::error_frame::BusState;
use crate::driver::histogram::Latency;
use crate::driver::link::LinkStats;
use crate::driver::metrics::Snapshot;
use crate::driver::status::{DriverStatus, StatusFile};
use crate::engine::Phase;
use crate::engine::resets::ResetCounters;
use crate::engine::status::{Counters, Health, Solution, Status};
use crate::nav::filter::FusionStatus;
use crate::wire::PerSensor;
use serde_json::Value;
use std::collections::BTreeMap;

/// Fills every u64 field of a serializable counter struct with distinct values, through its
/// JSON (so a field added later is filled too), and reads it back by the table.
fn distinct<T: serde::Serialize>(t: &T, base: u64) -> Value {
    let mut v = serde_json::to_value(t).unwrap();
    for (i, (_, x)) in v.as_object_mut().unwrap().iter_mut().enumerate() {
        if x.is_u64() {
            *x = Value::from(base + i as u64);
        }
    }
    v
}

fn counters() -> Counters {
    // Every field distinct: 1000 + its index in declaration order.
    let v = distinct(&Counters::default(), 1000);
    let n = |k: &str| v[k].as_u64().unwrap();
    Counters {
        frames_in: n("frames_in"),
        frames_used: n("frames_used"),
        frames_unknown_id: n("frames_unknown_id"),
        frames_error: n("frames_error"),
        frames_remote: n("frames_remote"),
        frames_malformed: n("frames_malformed"),
        frames_id_conflict: n("frames_id_conflict"),
        frames_fd_mismatch: n("frames_fd_mismatch"),
        frames_unmapped: n("frames_unmapped"),
        frames_orphan: n("frames_orphan"),
        frames_duplicate: n("frames_duplicate"),
        parity_words: n("parity_words"),
        unusable_words: n("unusable_words"),
        samples: PerSensor::from_fn(|s| n(s.info().samples)),
        rejected: PerSensor::from_fn(|s| n(s.info().rejected)),
        out_of_order: n("out_of_order"),
        range_rejected: n("range_rejected"),
        incomplete_cycles: n("incomplete_cycles"),
        frames_out: n("frames_out"),
        outbox_overflow: n("outbox_overflow"),
        outputs_saturated: n("outputs_saturated"),
        tag_wraps: n("tag_wraps"),
        restarts: n("restarts"),
    }
}

fn link(name: &str, base: u64) -> LinkStats {
    let mut l = LinkStats {
        name: name.into(),
        rx: true,
        tx: base == 0,
        open: true,
        up: base != 0,
        rcvbuf_bytes: Some(2 << 20),
        last_gap_seconds: Some(0.25),
        ..LinkStats::default()
    };
    let c = &mut l.counters;
    c.frames_received = base + 1;
    c.error_frames = base + 2;
    c.fd_frames = base + 3;
    c.bad_reads = base + 4;
    c.frames_sent = base + 5;
    c.send_errors = base + 6;
    c.send_busy = base + 7;
    c.send_dropped = base + 8;
    c.socket_overflow_drops = base + 9;
    c.rx_dropped = base + 10;
    c.timestamp_fallbacks = base + 11;
    c.outages = base + 12;
    c.recoveries = base + 13;
    c.reopens = base + 14;
    c.gaps = base + 15;
    c.gap_seconds = 1.5;
    c.silences = base + 16;
    let b = &mut l.bus;
    b.state = BusState::ErrorPassive;
    b.tx_error_counter = Some(130);
    b.rx_error_counter = Some(7);
    b.tx_timeouts = base + 21;
    b.lost_arbitration = base + 22;
    b.controller_problems = base + 23;
    b.rx_overflows = base + 24;
    b.tx_overflows = base + 25;
    b.error_warnings = base + 26;
    b.error_passives = base + 27;
    b.back_to_active = base + 28;
    b.bus_offs = base + 29;
    b.restarts = base + 30;
    b.protocol_errors = base + 31;
    b.transceiver_errors = base + 32;
    b.no_acks = base + 33;
    b.bus_errors = base + 34;
    l
}

pub fn snapshot() -> Snapshot {
    let mut fusion = BTreeMap::new();
    fusion.insert(
        "velocity_east",
        FusionStatus {
            observation: 1.25,
            variance: 0.5,
            innovation: -0.75,
            innovation_variance: 2.5,
            test_ratio: 0.125,
            rejected: false,
            fused: true,
            time_last_fuse: 1234.5,
            ..FusionStatus::default()
        },
    );
    fusion.insert(
        "altitude",
        FusionStatus {
            test_ratio: 3.5,
            rejected: true,
            ..FusionStatus::default()
        },
    );
    let engine = Status {
        t: 1234.5,
        rx_t: 1_700_000_000.25,
        phase: Phase::NavFine,
        counters: counters(),
        health: Health {
            ok: PerSensor([true, false, true]),
            last_t: PerSensor([Some(1234.5), Some(1200.0), None]),
            last_ins_rx: Some(1_700_000_000.125),
        },
        resets: ResetCounters {
            sets_sent: 51,
            sets_acked: 52,
            resends: 53,
            ack_timeouts: 54,
            probes: 55,
            withheld_by_limit: 56,
        },
        ins_not_acking: true,
        last_ack: Some(77),
        updates: 61,
        rejected_innovations: 62,
        fusion,
        solution: Some(Solution {
            lat_deg: 35.5,
            lon_deg: 109.25,
            alt_m: 18000.5,
            vel_enu_mps: [300.5, -20.25, 1.5],
            heading_deg: 75.5,
            wind_en_mps: [10.5, -3.25],
            sigma_horizontal_m: 812.5,
            sigma_vertical_m: 14.5,
            sigma_velocity_mps: 0.625,
            sigma_attitude_arcmin: [0.5, 0.75, 19.5],
            sigma_drift_deg_h: [0.077, 0.043, 0.196],
        }),
    };
    let mut lat = Latency::new();
    for us in [5.0, 15.0, 15.0, 700.0, 3000.0, 2e7] {
        lat.record(us * 1e-6);
    }
    let driver = DriverStatus {
        status_seq: 42,
        taken_at: 1_700_000_001.5,
        uptime_s: 99.5,
        final_status: false,
        totals: Default::default(),
        record_errors: 71,
        record_reopens: 72,
        late_frames: 73,
        latency: lat.summary(),
        command_latency: Latency::new().summary(),
        rx_delay: Latency::new().summary(),
        engine_time: Latency::new().summary(),
        sources: crate::driver::status::source_ages(
            1_700_000_001.5,
            PerSensor([Some(1_700_000_001.0), None, Some(1_700_000_000.5)]),
        ),
        interfaces: vec![link("vcan0", 0), link("can1", 100)],
    };
    Snapshot {
        histograms: crate::driver::metrics::histograms([
            &lat,
            &Latency::new(),
            &Latency::new(),
            &Latency::new(),
        ]),
        status: StatusFile { engine, driver },
    }
}
