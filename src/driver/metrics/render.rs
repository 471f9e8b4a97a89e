//! The Prometheus text (version 0.0.4) of one daemon snapshot, written with `prometheus-client`'s
//! encoder through a [`Collector`] over the snapshot (the values are the snapshot's, not live
//! metric objects: what the endpoint serves is exactly what the status JSON of the same
//! `status_seq` says).
//!
//! Names: `adins_engine_<counter>_total` for the engine's frame and sample counters,
//! `adins_resets_<counter>_total`, `adins_link_<counter>_total{iface}` and
//! `adins_bus_<counter>_total{iface}` for the interfaces' traffic and error frames, each named
//! after its status JSON field; gauges carry their unit in the name. The driver's `totals` are
//! not repeated: they are `sum(adins_link_…_total)`.

use super::{HistogramSnapshot, Snapshot};
use crate::can::error_frame::BusState;
use crate::driver::bus_health::BusHealth;
use crate::driver::histogram::LatencySummary;
use crate::driver::link::LinkCounters;
use crate::engine::Phase;
use crate::engine::resets::ResetCounters;
use crate::engine::status::Counters;
use crate::wire::Sensor;
use prometheus_client::collector::Collector;
use prometheus_client::encoding::{DescriptorEncoder, EncodeMetric, MetricEncoder};
use prometheus_client::metrics::MetricType;
use prometheus_client::metrics::counter::ConstCounter;
use prometheus_client::metrics::gauge::ConstGauge;
use prometheus_client::registry::{Registry, Unit};
use std::fmt;
use std::sync::Arc;

/// What the endpoint answers with.
pub const CONTENT_TYPE: &str = prometheus_client::encoding::prometheus_text::CONTENT_TYPE;

/// A counter of a status struct: its JSON field name (the metric is `PREFIX_<field>_total`),
/// help text and value.
pub type Field<T> = (&'static str, &'static str, fn(&T) -> u64);

/// The engine's counters (`engine.counters` of the status JSON).
pub const ENGINE_COUNTERS: &[Field<Counters>] = &[
    ("frames_in", "Frames the engine received.", |c| c.frames_in),
    (
        "frames_used",
        "Frames that went into a source's sample.",
        |c| c.frames_used,
    ),
    (
        "frames_unknown_id",
        "Frames on an ID the DBC catalog does not know.",
        |c| c.frames_unknown_id,
    ),
    (
        "frames_error",
        "CAN error frames handed to the engine.",
        |c| c.frames_error,
    ),
    ("frames_remote", "Remote request frames.", |c| {
        c.frames_remote
    }),
    (
        "frames_malformed",
        "Frames of a known ID that did not decode (length).",
        |c| c.frames_malformed,
    ),
    (
        "frames_id_conflict",
        "Frames on an ID the gateway itself sends.",
        |c| c.frames_id_conflict,
    ),
    (
        "frames_fd_mismatch",
        "CAN FD frames on a classic message's ID.",
        |c| c.frames_fd_mismatch,
    ),
    (
        "frames_unmapped",
        "Frames of messages no source of the gateway config uses.",
        |c| c.frames_unmapped,
    ),
    (
        "frames_orphan",
        "Frames outside an open source cycle (no time tag before them).",
        |c| c.frames_orphan,
    ),
    (
        "frames_duplicate",
        "Messages repeated within their source's open cycle.",
        |c| c.frames_duplicate,
    ),
    (
        "parity_words",
        "ARINC 429 words with a parity error.",
        |c| c.parity_words,
    ),
    (
        "unusable_words",
        "ARINC 429 words with a wrong label or a non-normal SSM.",
        |c| c.unusable_words,
    ),
];

/// The engine's counters after the per-sensor ones ([`Writer::sensor_counters`]).
pub const ENGINE_COUNTERS_AFTER_SENSORS: &[Field<Counters>] = &[
    (
        "out_of_order",
        "Samples older than the source's previous one.",
        |c| c.out_of_order,
    ),
    ("range_rejected", "Samples with implausible values.", |c| {
        c.range_rejected
    }),
    (
        "incomplete_cycles",
        "Source cycles closed before all their messages came.",
        |c| c.incomplete_cycles,
    ),
    ("frames_out", "Frames the engine emitted.", |c| c.frames_out),
    (
        "outbox_overflow",
        "Frames the engine dropped because its outbox was full.",
        |c| c.outbox_overflow,
    ),
    (
        "outputs_saturated",
        "Values clamped to their signal's range in sent frames.",
        |c| c.outputs_saturated,
    ),
    ("tag_wraps", "Time-tag rollovers unwrapped.", |c| {
        c.tag_wraps
    }),
    (
        "restarts",
        "Engine restarts (the INS time base went back).",
        |c| c.restarts,
    ),
];

/// Reset bookkeeping (`engine.resets`).
pub const RESET_COUNTERS: &[Field<ResetCounters>] = &[
    (
        "sets_sent",
        "Reset sets sent to the INS (first sends).",
        |c| c.sets_sent,
    ),
    ("sets_acked", "Reset sets the INS acknowledged.", |c| {
        c.sets_acked
    }),
    (
        "resends",
        "Reset sets sent again after an acknowledgement timeout.",
        |c| c.resends,
    ),
    ("ack_timeouts", "Acknowledgement timeouts.", |c| {
        c.ack_timeouts
    }),
    (
        "probes",
        "Sends of the set in flight while the INS was not acknowledging.",
        |c| c.probes,
    ),
    (
        "withheld_by_limit",
        "Resets withheld by the safety limits on commands.",
        |c| c.withheld_by_limit,
    ),
];

/// Per-interface traffic (`driver.interfaces[]`); `gap_seconds` is a float, below.
pub const LINK_COUNTERS: &[Field<LinkCounters>] = &[
    (
        "frames_received",
        "Frames read from the interface's socket.",
        |c| c.frames_received,
    ),
    ("error_frames", "CAN error frames received.", |c| {
        c.error_frames
    }),
    ("fd_frames", "CAN FD frames received.", |c| c.fd_frames),
    ("bad_reads", "Reads that were not a frame.", |c| c.bad_reads),
    ("frames_sent", "Frames sent.", |c| c.frames_sent),
    (
        "send_errors",
        "Sends that failed; the frame is lost.",
        |c| c.send_errors,
    ),
    (
        "send_busy",
        "Sends that found the tx queue full and were retried.",
        |c| c.send_busy,
    ),
    (
        "send_dropped",
        "Frames dropped: retry queue full or no socket.",
        |c| c.send_dropped,
    ),
    (
        "socket_overflow_drops",
        "Frames the kernel dropped at the daemon's full socket queue (SO_RXQ_OVFL).",
        |c| c.socket_overflow_drops,
    ),
    (
        "rx_dropped",
        "Growth of the interface's rx_dropped since the daemon started.",
        |c| c.rx_dropped,
    ),
    (
        "timestamp_fallbacks",
        "Frames without a kernel receive stamp.",
        |c| c.timestamp_fallbacks,
    ),
    (
        "outages",
        "Times the interface failed (down or gone).",
        |c| c.outages,
    ),
    ("recoveries", "Outages that ended.", |c| c.recoveries),
    (
        "reopens",
        "New sockets opened after the interface was re-created.",
        |c| c.reopens,
    ),
    (
        "gaps",
        "Outages ended, with their time without data in gap_seconds.",
        |c| c.gaps,
    ),
    (
        "silences",
        "Silences over 1 s without a failure, ended by traffic.",
        |c| c.silences,
    ),
];

/// Error frames by what they report (`driver.interfaces[].bus`).
pub const BUS_COUNTERS: &[Field<BusHealth>] = &[
    (
        "tx_timeouts",
        "Error frames: TX timeout (CAN_ERR_TX_TIMEOUT).",
        |b| b.tx_timeouts,
    ),
    (
        "lost_arbitration",
        "Error frames: arbitration lost (CAN_ERR_LOSTARB).",
        |b| b.lost_arbitration,
    ),
    (
        "controller_problems",
        "Error frames of the controller class (CAN_ERR_CRTL).",
        |b| b.controller_problems,
    ),
    ("rx_overflows", "Controller RX buffer overflows.", |b| {
        b.rx_overflows
    }),
    ("tx_overflows", "Controller TX buffer overflows.", |b| {
        b.tx_overflows
    }),
    (
        "error_warnings",
        "Controller reports of reaching the error warning level.",
        |b| b.error_warnings,
    ),
    (
        "error_passives",
        "Controller reports of reaching error-passive.",
        |b| b.error_passives,
    ),
    (
        "back_to_active",
        "Controller reports of being error-active again.",
        |b| b.back_to_active,
    ),
    ("bus_offs", "Bus-off reports (CAN_ERR_BUSOFF).", |b| {
        b.bus_offs
    }),
    (
        "restarts",
        "Controller restarts (CAN_ERR_RESTARTED).",
        |b| b.restarts,
    ),
    (
        "protocol_errors",
        "Protocol violations (CAN_ERR_PROT).",
        |b| b.protocol_errors,
    ),
    (
        "transceiver_errors",
        "Transceiver problems (CAN_ERR_TRX).",
        |b| b.transceiver_errors,
    ),
    (
        "no_acks",
        "Transmissions nobody acknowledged (CAN_ERR_ACK).",
        |b| b.no_acks,
    ),
    ("bus_errors", "Bus errors (CAN_ERR_BUSERROR).", |b| {
        b.bus_errors
    }),
];

/// The Prometheus text of `snap`.
pub fn render(snap: Arc<Snapshot>) -> String {
    let mut registry = Registry::default();
    registry.register_collector(Box::new(SnapshotCollector(snap)));
    let mut out = String::with_capacity(32 * 1024);
    // Writing into a String cannot fail; an encoder error would be a bug in a name.
    prometheus_client::encoding::prometheus_text::encode(&mut out, &registry)
        .expect("metrics encode into a String");
    out
}

#[derive(Debug)]
struct SnapshotCollector(Arc<Snapshot>);

impl Collector for SnapshotCollector {
    fn encode(&self, mut enc: DescriptorEncoder) -> fmt::Result {
        let w = &mut Writer(&mut enc);
        let s = &self.0.status;
        let (e, d) = (&s.engine, &s.driver);
        w.gauge(
            "adins_status_seq",
            "Number of the status snapshot these values are from (status_seq of the status JSON).",
            None,
            d.status_seq as f64,
        )?;
        w.gauge(
            "adins_status_time",
            "Realtime clock when the snapshot was taken (since the epoch).",
            Some(Unit::Seconds),
            d.taken_at,
        )?;
        w.gauge(
            "adins_uptime",
            "Time since the daemon started.",
            Some(Unit::Seconds),
            d.uptime_s,
        )?;
        w.gauge(
            "adins_final_status",
            "1 in the snapshot taken at shutdown.",
            None,
            b(d.final_status),
        )?;

        // The engine.
        w.gauge(
            "adins_phase",
            "Engine phase as the status frame reports it: 0 INIT, 1 ALIGN, 2 NAV_COARSE, 3 NAV_FINE, 4 NO_AIR_DATA, 5 FAULT.",
            None,
            e.phase as u8 as f64,
        )?;
        let phases = ALL_PHASES.map(|p| ([("phase", p.name())], b(p == e.phase)));
        w.gauges(
            "adins_phase_state",
            "1 for the engine's current phase, 0 for the others.",
            None,
            &phases,
        )?;
        w.gauge(
            "adins_source_time",
            "Source time of the last INS cycle.",
            Some(Unit::Seconds),
            e.t,
        )?;
        w.gauge(
            "adins_receive_time",
            "Receive time of the last event the engine handled.",
            Some(Unit::Seconds),
            e.rx_t,
        )?;
        w.counters("adins_engine", ENGINE_COUNTERS, &[((), &e.counters)])?;
        w.sensor_counters("adins_engine", &e.counters)?;
        w.counters(
            "adins_engine",
            ENGINE_COUNTERS_AFTER_SENSORS,
            &[((), &e.counters)],
        )?;
        let h = &e.health;
        w.gauges(
            "adins_source_ok",
            "1 while the source is alive (the engine's health).",
            None,
            &h.ok
                .iter()
                .map(|(s, &ok)| ([("source", s.key())], b(ok)))
                .collect::<Vec<_>>(),
        )?;
        let last_t: Vec<_> = h
            .last_t
            .iter()
            .filter_map(|(s, t)| Some(([("source", s.key())], (*t)?)))
            .collect();
        w.gauges(
            "adins_source_last_sample_time",
            "Source time of the source's last sample.",
            Some(Unit::Seconds),
            &last_t,
        )?;
        if let Some(t) = h.last_ins_rx {
            w.gauge(
                "adins_engine_last_ins_receive_time",
                "Receive time of the last INS cycle, as the engine saw it.",
                Some(Unit::Seconds),
                t,
            )?;
        }
        let named: Vec<_> = d.sources.iter().map(|(s, a)| (s.key(), a)).collect();
        let ages: Vec<_> = named
            .iter()
            .filter_map(|(n, a)| Some(([("source", *n)], a.age_s?)))
            .collect();
        w.gauges(
            "adins_source_age",
            "Time from the source's last accepted sample (its receive stamp) to the snapshot.",
            Some(Unit::Seconds),
            &ages,
        )?;
        let last_rx: Vec<_> = named
            .iter()
            .filter_map(|(n, a)| Some(([("source", *n)], a.last_rx?)))
            .collect();
        w.gauges(
            "adins_source_last_receive_time",
            "Receive stamp of the source's last accepted sample.",
            Some(Unit::Seconds),
            &last_rx,
        )?;
        w.counters("adins_resets", RESET_COUNTERS, &[((), &e.resets)])?;
        w.gauge(
            "adins_ins_not_acking",
            "1 while the INS is reported not acknowledging resets.",
            None,
            b(e.ins_not_acking),
        )?;
        if let Some(a) = e.last_ack {
            w.gauge(
                "adins_resets_last_ack",
                "Sequence number the INS last acknowledged.",
                None,
                f64::from(a),
            )?;
        }
        w.counter(
            "adins_filter_updates",
            "Measurement updates of the filter.",
            e.updates,
        )?;
        w.counter(
            "adins_filter_rejected_innovations",
            "Measurements rejected by their innovation gate.",
            e.rejected_innovations,
        )?;
        let fusion: Vec<_> = e
            .fusion
            .iter()
            .map(|(k, f)| ([("measurement", *k)], f))
            .collect();
        type FusionGetter = fn(&crate::nav::filter::FusionStatus) -> f64;
        let fusion_fields: [(&str, &str, FusionGetter); 8] = [
            (
                "observation",
                "Last observation of the measurement (its own unit, SI).",
                |f| f.observation,
            ),
            ("variance", "Its variance.", |f| f.variance),
            ("innovation", "Last innovation.", |f| f.innovation),
            ("innovation_variance", "Last innovation's variance.", |f| {
                f.innovation_variance
            }),
            (
                "test_ratio",
                "Last innovation test ratio (> 1: rejected).",
                |f| f.test_ratio,
            ),
            ("rejected", "1 if the last one was rejected.", |f| {
                b(f.rejected)
            }),
            ("fused", "1 if the last one was fused.", |f| b(f.fused)),
            (
                "last_fuse_time_seconds",
                "Source time of the last fusion.",
                |f| f.time_last_fuse,
            ),
        ];
        for (name, help, get) in fusion_fields {
            let items: Vec<_> = fusion.iter().map(|(l, f)| (*l, get(f))).collect();
            w.gauges(&format!("adins_fusion_{name}"), help, None, &items)?;
        }
        if let Some(sol) = &e.solution {
            w.gauge(
                "adins_latitude_degrees",
                "Corrected latitude.",
                None,
                sol.lat_deg,
            )?;
            w.gauge(
                "adins_longitude_degrees",
                "Corrected longitude.",
                None,
                sol.lon_deg,
            )?;
            w.gauge(
                "adins_altitude",
                "Corrected altitude.",
                Some(Unit::Meters),
                sol.alt_m,
            )?;
            w.gauges(
                "adins_velocity_meters_per_second",
                "Corrected velocity.",
                None,
                &axes(&["east", "north", "up"], &sol.vel_enu_mps),
            )?;
            w.gauge(
                "adins_heading_degrees",
                "Corrected true heading.",
                None,
                sol.heading_deg,
            )?;
            w.gauges(
                "adins_wind_meters_per_second",
                "Estimated wind (the direction it blows towards).",
                None,
                &axes(&["east", "north"], &sol.wind_en_mps),
            )?;
            w.gauges(
                "adins_sigma_position",
                "1 sigma of the position error.",
                Some(Unit::Meters),
                &axes(
                    &["horizontal", "vertical"],
                    &[sol.sigma_horizontal_m, sol.sigma_vertical_m],
                ),
            )?;
            w.gauge(
                "adins_sigma_velocity_meters_per_second",
                "1 sigma of the horizontal velocity error.",
                None,
                sol.sigma_velocity_mps,
            )?;
            w.gauges(
                "adins_sigma_attitude_arcminutes",
                "1 sigma of the platform misalignment.",
                None,
                &axes(&["east", "north", "up"], &sol.sigma_attitude_arcmin),
            )?;
            w.gauges(
                "adins_sigma_drift_degrees_per_hour",
                "1 sigma of the residual gyro drift.",
                None,
                &axes(&["x", "y", "z"], &sol.sigma_drift_deg_h),
            )?;
        }

        // The driver.
        w.counter(
            "adins_record_errors",
            "Record file writes that failed.",
            d.record_errors,
        )?;
        w.counter(
            "adins_record_reopens",
            "Times the record file was reopened (SIGHUP).",
            d.record_reopens,
        )?;
        w.counter(
            "adins_late_frames",
            "Frames read after a timer they were stamped before had been handled.",
            d.late_frames,
        )?;
        for hs in &self.0.histograms {
            w.histogram(hs)?;
        }
        let sums = [
            ("reaction", &d.latency),
            ("command", &d.command_latency),
            ("rx_delay", &d.rx_delay),
            ("engine_time", &d.engine_time),
        ];
        let mut q = Vec::new();
        for (n, l) in sums {
            let LatencySummary {
                p50_us,
                p99_us,
                max_us,
                ..
            } = *l;
            for (stat, v) in [("p50", p50_us), ("p99", p99_us), ("max", max_us)] {
                if let Some(v) = v {
                    q.push(([("histogram", n), ("stat", stat)], v / 1e6));
                }
            }
        }
        w.gauges(
            "adins_latency",
            "Exact p50, p99 and max of each latency histogram (as the status JSON gives them).",
            Some(Unit::Seconds),
            &q,
        )?;

        // Interfaces.
        let ifs = &d.interfaces;
        let label = |i: &crate::driver::link::LinkStats| [("iface", i.name.clone())];
        let links: Vec<_> = ifs.iter().map(|i| (label(i), &i.counters)).collect();
        w.counters("adins_link", LINK_COUNTERS, &links)?;
        let gap: Vec<_> = ifs
            .iter()
            .map(|i| (label(i), i.counters.gap_seconds))
            .collect();
        w.counter_family_f64(
            "adins_link_gap",
            "Total time without data over the outages that ended.",
            Some(Unit::Seconds),
            &gap,
        )?;
        let flag = |f: fn(&crate::driver::link::LinkStats) -> bool| -> Vec<_> {
            ifs.iter().map(|i| (label(i), b(f(i)))).collect()
        };
        w.gauges(
            "adins_link_up",
            "1 unless the interface failed.",
            None,
            &flag(|i| i.up),
        )?;
        w.gauges(
            "adins_link_open",
            "1 while a socket is open on the interface.",
            None,
            &flag(|i| i.open),
        )?;
        w.gauges(
            "adins_link_receive",
            "1 if the daemon receives on the interface.",
            None,
            &flag(|i| i.rx),
        )?;
        w.gauges(
            "adins_link_transmit",
            "1 if the daemon sends on the interface.",
            None,
            &flag(|i| i.tx),
        )?;
        let rcvbuf: Vec<_> = ifs
            .iter()
            .filter_map(|i| Some((label(i), i.rcvbuf_bytes? as f64)))
            .collect();
        w.gauges(
            "adins_link_rcvbuf",
            "Receive buffer the kernel granted.",
            Some(Unit::Bytes),
            &rcvbuf,
        )?;
        let last_gap: Vec<_> = ifs
            .iter()
            .filter_map(|i| Some((label(i), i.last_gap_seconds?)))
            .collect();
        w.gauges(
            "adins_link_last_gap",
            "Time without data of the last outage that ended.",
            Some(Unit::Seconds),
            &last_gap,
        )?;
        let bus: Vec<_> = ifs.iter().map(|i| (label(i), &i.bus)).collect();
        w.counters("adins_bus", BUS_COUNTERS, &bus)?;
        let state: Vec<_> = ifs
            .iter()
            .map(|i| (label(i), i.bus.state as u8 as f64))
            .collect();
        w.gauges(
            "adins_bus_state",
            "CAN controller error state as the last error frame announced it: 0 error-active, 1 error-warning, 2 error-passive, 3 bus-off.",
            None,
            &state,
        )?;
        let mut states = Vec::new();
        for i in ifs {
            for s in BusState::ALL {
                states.push((
                    [("iface", i.name.clone()), ("state", s.name().to_string())],
                    b(i.bus.state == s),
                ));
            }
        }
        w.gauges(
            "adins_bus_controller_state",
            "1 for the interface's current controller error state, 0 for the others.",
            None,
            &states,
        )?;
        for (name, help, get) in [
            (
                "adins_bus_tx_error_counter",
                "TX error counter of the last error frame that carried it.",
                (|b: &BusHealth| b.tx_error_counter) as fn(&BusHealth) -> Option<u8>,
            ),
            (
                "adins_bus_rx_error_counter",
                "RX error counter of the last error frame that carried it.",
                |b: &BusHealth| b.rx_error_counter,
            ),
        ] {
            let v: Vec<_> = ifs
                .iter()
                .filter_map(|i| Some((label(i), f64::from(get(&i.bus)?))))
                .collect();
            w.gauges(name, help, None, &v)?;
        }
        Ok(())
    }
}

/// Every phase, in the order of their values.
const ALL_PHASES: [Phase; 6] = [
    Phase::Init,
    Phase::Align,
    Phase::NavCoarse,
    Phase::NavFine,
    Phase::NoAirData,
    Phase::Fault,
];

fn b(x: bool) -> f64 {
    if x { 1.0 } else { 0.0 }
}

fn axes(names: &[&'static str], v: &[f64]) -> Vec<([(&'static str, &'static str); 1], f64)> {
    names
        .iter()
        .zip(v)
        .map(|(n, x)| ([("axis", *n)], *x))
        .collect()
}

/// Descriptors and samples, skipping families with no sample (nothing known yet).
struct Writer<'a, 'b>(&'a mut DescriptorEncoder<'b>);

impl Writer<'_, '_> {
    fn desc(
        &mut self,
        name: &str,
        help: &str,
        unit: Option<&Unit>,
        t: MetricType,
        f: impl FnOnce(MetricEncoder<'_>) -> fmt::Result,
    ) -> fmt::Result {
        let m = self.0.encode_descriptor(name, help, unit, t)?;
        f(m)
    }

    fn gauge(&mut self, name: &str, help: &str, unit: Option<Unit>, v: f64) -> fmt::Result {
        self.desc(name, help, unit.as_ref(), MetricType::Gauge, |m| {
            ConstGauge::new(v).encode(m)
        })
    }

    fn gauges<L: prometheus_client::encoding::EncodeLabelSet>(
        &mut self,
        name: &str,
        help: &str,
        unit: Option<Unit>,
        items: &[(L, f64)],
    ) -> fmt::Result {
        if items.is_empty() {
            return Ok(());
        }
        self.desc(name, help, unit.as_ref(), MetricType::Gauge, |mut m| {
            for (l, v) in items {
                ConstGauge::new(*v).encode(m.encode_family(l)?)?;
            }
            Ok(())
        })
    }

    fn counter(&mut self, name: &str, help: &str, v: u64) -> fmt::Result {
        self.desc(name, help, None, MetricType::Counter, |m| {
            ConstCounter::new(v).encode(m)
        })
    }

    fn counter_family_f64<L: prometheus_client::encoding::EncodeLabelSet>(
        &mut self,
        name: &str,
        help: &str,
        unit: Option<Unit>,
        items: &[(L, f64)],
    ) -> fmt::Result {
        if items.is_empty() {
            return Ok(());
        }
        self.desc(name, help, unit.as_ref(), MetricType::Counter, |mut m| {
            for (l, v) in items {
                ConstCounter::new(*v).encode(m.encode_family(l)?)?;
            }
            Ok(())
        })
    }

    /// One counter per field of `T`, with one sample per label set (`()`: no labels).
    /// Each sensor's sample counters (`ins_cycles`, `adc_rejected` …), named and explained by
    /// the sensor list.
    fn sensor_counters(&mut self, prefix: &str, c: &Counters) -> fmt::Result {
        for s in Sensor::ALL {
            let i = s.info();
            for (field, help, v) in [
                (i.samples, format!("{} accepted.", i.noun), c.samples[s]),
                (
                    i.rejected,
                    format!("{} rejected (unusable words).", i.noun),
                    c.rejected[s],
                ),
            ] {
                let name = format!("{prefix}_{field}");
                self.desc(&name, &help, None, MetricType::Counter, |mut m| {
                    ConstCounter::new(v).encode(m.encode_family(&NO_LABELS)?)
                })?;
            }
        }
        Ok(())
    }

    fn counters<T, L: LabelsOrNone>(
        &mut self,
        prefix: &str,
        fields: &[Field<T>],
        items: &[(L, &T)],
    ) -> fmt::Result {
        if items.is_empty() {
            return Ok(());
        }
        for (field, help, get) in fields {
            let name = format!("{prefix}_{field}");
            self.desc(&name, help, None, MetricType::Counter, |mut m| {
                for (l, t) in items {
                    let c = ConstCounter::new(get(t));
                    match l.labels() {
                        Some(l) => c.encode(m.encode_family(l)?)?,
                        None => c.encode(m.encode_family(&NO_LABELS)?)?,
                    }
                }
                Ok(())
            })?;
        }
        Ok(())
    }

    fn histogram(&mut self, h: &HistogramSnapshot) -> fmt::Result {
        self.desc(
            h.name,
            h.help,
            Some(&Unit::Seconds),
            MetricType::Histogram,
            |mut m| m.encode_histogram::<NoLabels>(h.sum_s, h.count, &h.buckets, None),
        )
    }
}

type NoLabels = prometheus_client::encoding::NoLabelSet;
const NO_LABELS: [(&str, &str); 0] = [];

/// Label sets for [`Writer::counters`]: `()` for a metric without labels.
trait LabelsOrNone {
    type L: prometheus_client::encoding::EncodeLabelSet;
    fn labels(&self) -> Option<&Self::L>;
}

impl LabelsOrNone for () {
    type L = [(&'static str, &'static str); 0];
    fn labels(&self) -> Option<&Self::L> {
        None
    }
}

impl LabelsOrNone for [(&'static str, String); 1] {
    type L = Self;
    fn labels(&self) -> Option<&Self> {
        Some(self)
    }
}

#[cfg(test)]
#[path = "render_tests.rs"]
mod tests;
