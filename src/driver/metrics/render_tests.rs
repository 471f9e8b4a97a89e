//! The renderer against a snapshot whose every value is distinct: each status field appears
//! under its name with its value, and the histograms are cumulative.

use super::*;
use crate::driver::metrics::Snapshot;
use crate::driver::metrics::parse::Scrape;
use crate::driver::metrics::test_snapshot::snapshot;

fn scrape() -> (Snapshot, Scrape, String) {
    let snap = snapshot();
    let text = render(Arc::new(snap.clone()));
    let s = Scrape::parse(&text).unwrap_or_else(|e| panic!("{e}\n{text}"));
    (snap, s, text)
}

fn keys<T: serde::Serialize>(t: &T) -> Vec<String> {
    let mut k: Vec<String> = serde_json::to_value(t)
        .unwrap()
        .as_object()
        .unwrap()
        .keys()
        .cloned()
        .collect();
    k.sort();
    k
}

fn table_keys<T>(t: &[Field<T>]) -> Vec<String> {
    let mut k: Vec<String> = t.iter().map(|f| f.0.to_string()).collect();
    k.sort();
    k
}

/// The engine's counter names: the two tables and every sensor's own.
fn engine_counter_names() -> Vec<String> {
    let mut k: Vec<String> = ENGINE_COUNTERS
        .iter()
        .chain(ENGINE_COUNTERS_AFTER_SENSORS)
        .map(|f| f.0.to_string())
        .chain(
            crate::wire::Sensor::ALL
                .iter()
                .flat_map(|s| [s.info().samples, s.info().rejected].map(String::from)),
        )
        .collect();
    k.sort();
    k
}

#[test]
fn every_counter_field_of_the_status_has_a_metric() {
    // A counter added to a status struct fails here until it is given a name and help.
    assert_eq!(engine_counter_names(), keys(&Counters::default()));
    assert_eq!(table_keys(RESET_COUNTERS), keys(&ResetCounters::default()));
    let mut link = keys(&LinkCounters::default());
    link.retain(|k| k != "gap_seconds"); // a float: adins_link_gap_seconds_total
    assert_eq!(table_keys(LINK_COUNTERS), link);
    let mut bus = keys(&BusHealth::default());
    bus.retain(|k| !["state", "tx_error_counter", "rx_error_counter"].contains(&k.as_str()));
    assert_eq!(table_keys(BUS_COUNTERS), bus);
}

#[test]
fn every_counter_has_its_fields_value() {
    let (snap, s, _) = scrape();
    let st = &snap.status;
    let json = serde_json::to_value(st).unwrap();
    for f in engine_counter_names() {
        let f = f.as_str();
        let want = json["engine"]["counters"][f].as_u64().unwrap();
        assert_eq!(
            s.get(&format!("adins_engine_{f}_total"), &[]),
            Some(want as f64),
            "{f}"
        );
    }
    for (f, _, _) in RESET_COUNTERS {
        let want = json["engine"]["resets"][f].as_u64().unwrap();
        assert_eq!(
            s.get(&format!("adins_resets_{f}_total"), &[]),
            Some(want as f64),
            "{f}"
        );
    }
    for iface in json["driver"]["interfaces"].as_array().unwrap() {
        let name = iface["name"].as_str().unwrap();
        let l = [("iface", name)];
        for (f, _, _) in LINK_COUNTERS {
            let want = iface[f].as_u64().unwrap();
            assert_eq!(
                s.get(&format!("adins_link_{f}_total"), &l),
                Some(want as f64),
                "{f}"
            );
        }
        for (f, _, _) in BUS_COUNTERS {
            let want = iface["bus"][f].as_u64().unwrap();
            assert_eq!(
                s.get(&format!("adins_bus_{f}_total"), &l),
                Some(want as f64),
                "{f}"
            );
        }
        assert_eq!(s.get("adins_link_gap_seconds_total", &l), Some(1.5));
        assert_eq!(s.get("adins_bus_state", &l), Some(2.0));
        assert_eq!(
            s.get(
                "adins_bus_controller_state",
                &[("iface", name), ("state", "error_passive")]
            ),
            Some(1.0)
        );
        assert_eq!(
            s.get(
                "adins_bus_controller_state",
                &[("iface", name), ("state", "bus_off")]
            ),
            Some(0.0)
        );
        assert_eq!(s.get("adins_bus_tx_error_counter", &l), Some(130.0));
        assert_eq!(s.get("adins_bus_rx_error_counter", &l), Some(7.0));
        assert_eq!(s.get("adins_link_rcvbuf_bytes", &l), Some(2097152.0));
        assert_eq!(s.get("adins_link_last_gap_seconds", &l), Some(0.25));
        assert_eq!(s.get("adins_link_open", &l), Some(1.0));
        assert_eq!(s.get("adins_link_receive", &l), Some(1.0));
    }
    assert_eq!(s.get("adins_link_up", &[("iface", "vcan0")]), Some(0.0));
    assert_eq!(s.get("adins_link_up", &[("iface", "can1")]), Some(1.0));
    assert_eq!(
        s.get("adins_link_transmit", &[("iface", "vcan0")]),
        Some(1.0)
    );
    assert_eq!(
        s.get("adins_link_transmit", &[("iface", "can1")]),
        Some(0.0)
    );
}

#[test]
fn phase_health_ages_sigma_and_fusion() {
    let (_, s, _) = scrape();
    assert_eq!(s.get("adins_status_seq", &[]), Some(42.0));
    assert_eq!(
        s.get("adins_status_time_seconds", &[]),
        Some(1_700_000_001.5)
    );
    assert_eq!(s.get("adins_uptime_seconds", &[]), Some(99.5));
    assert_eq!(s.get("adins_final_status", &[]), Some(0.0));
    assert_eq!(s.get("adins_phase", &[]), Some(3.0));
    assert_eq!(s.all("adins_phase_state").len(), 6);
    assert_eq!(
        s.get("adins_phase_state", &[("phase", "NAV_FINE")]),
        Some(1.0)
    );
    assert_eq!(s.get("adins_phase_state", &[("phase", "FAULT")]), Some(0.0));
    assert_eq!(s.get("adins_source_time_seconds", &[]), Some(1234.5));
    assert_eq!(
        s.get("adins_receive_time_seconds", &[]),
        Some(1_700_000_000.25)
    );
    assert_eq!(s.get("adins_source_ok", &[("source", "ins")]), Some(1.0));
    assert_eq!(s.get("adins_source_ok", &[("source", "adc")]), Some(0.0));
    assert_eq!(
        s.get("adins_source_ok", &[("source", "flux_valve")]),
        Some(1.0)
    );
    assert_eq!(
        s.get(
            "adins_source_last_sample_time_seconds",
            &[("source", "adc")]
        ),
        Some(1200.0)
    );
    // Unknown values are left out, not written as 0.
    assert_eq!(
        s.get(
            "adins_source_last_sample_time_seconds",
            &[("source", "flux_valve")]
        ),
        None
    );
    assert_eq!(
        s.get("adins_engine_last_ins_receive_time_seconds", &[]),
        Some(1_700_000_000.125)
    );
    assert_eq!(
        s.get("adins_source_age_seconds", &[("source", "ins")]),
        Some(0.5)
    );
    assert_eq!(
        s.get("adins_source_age_seconds", &[("source", "adc")]),
        None
    );
    assert_eq!(
        s.get("adins_source_age_seconds", &[("source", "flux_valve")]),
        Some(1.0)
    );
    assert_eq!(
        s.get(
            "adins_source_last_receive_time_seconds",
            &[("source", "ins")]
        ),
        Some(1_700_000_001.0)
    );
    assert_eq!(s.get("adins_ins_not_acking", &[]), Some(1.0));
    assert_eq!(s.get("adins_resets_last_ack", &[]), Some(77.0));
    assert_eq!(s.get("adins_filter_updates_total", &[]), Some(61.0));
    assert_eq!(
        s.get("adins_filter_rejected_innovations_total", &[]),
        Some(62.0)
    );
    let m = |k| [("measurement", k)];
    assert_eq!(
        s.get("adins_fusion_innovation", &m("velocity_east")),
        Some(-0.75)
    );
    assert_eq!(
        s.get("adins_fusion_observation", &m("velocity_east")),
        Some(1.25)
    );
    assert_eq!(
        s.get("adins_fusion_variance", &m("velocity_east")),
        Some(0.5)
    );
    assert_eq!(
        s.get("adins_fusion_innovation_variance", &m("velocity_east")),
        Some(2.5)
    );
    assert_eq!(
        s.get("adins_fusion_test_ratio", &m("velocity_east")),
        Some(0.125)
    );
    assert_eq!(s.get("adins_fusion_fused", &m("velocity_east")), Some(1.0));
    assert_eq!(
        s.get("adins_fusion_last_fuse_time_seconds", &m("velocity_east")),
        Some(1234.5)
    );
    assert_eq!(s.get("adins_fusion_rejected", &m("altitude")), Some(1.0));
    assert_eq!(s.get("adins_fusion_test_ratio", &m("altitude")), Some(3.5));
    let a = |k| [("axis", k)];
    assert_eq!(s.get("adins_latitude_degrees", &[]), Some(35.5));
    assert_eq!(s.get("adins_longitude_degrees", &[]), Some(109.25));
    assert_eq!(s.get("adins_altitude_meters", &[]), Some(18000.5));
    assert_eq!(s.get("adins_heading_degrees", &[]), Some(75.5));
    assert_eq!(
        s.get("adins_velocity_meters_per_second", &a("north")),
        Some(-20.25)
    );
    assert_eq!(
        s.get("adins_wind_meters_per_second", &a("north")),
        Some(-3.25)
    );
    assert_eq!(
        s.get("adins_sigma_position_meters", &a("horizontal")),
        Some(812.5)
    );
    assert_eq!(
        s.get("adins_sigma_position_meters", &a("vertical")),
        Some(14.5)
    );
    assert_eq!(
        s.get("adins_sigma_velocity_meters_per_second", &[]),
        Some(0.625)
    );
    assert_eq!(
        s.get("adins_sigma_attitude_arcminutes", &a("up")),
        Some(19.5)
    );
    assert_eq!(
        s.get("adins_sigma_drift_degrees_per_hour", &a("x")),
        Some(0.077)
    );
    assert_eq!(s.get("adins_record_errors_total", &[]), Some(71.0));
    assert_eq!(s.get("adins_record_reopens_total", &[]), Some(72.0));
    assert_eq!(s.get("adins_late_frames_total", &[]), Some(73.0));
}

#[test]
fn histograms_are_cumulative_with_sum_and_count() {
    let (snap, s, text) = scrape();
    assert!(
        text.contains("# TYPE adins_reaction_latency_seconds histogram"),
        "{text}"
    );
    let b = s.all("adins_reaction_latency_seconds_bucket");
    assert_eq!(b.len(), LATENCY_BOUNDS_LEN + 1);
    let mut last = 0.0;
    for x in b {
        assert!(x.value >= last, "not cumulative: {b:?}");
        last = x.value;
    }
    assert_eq!(
        s.get("adins_reaction_latency_seconds_bucket", &[("le", "+Inf")]),
        Some(6.0)
    );
    assert_eq!(
        s.get("adins_reaction_latency_seconds_count", &[]),
        Some(6.0)
    );
    // 5 µs at or below 10 µs; 15 µs twice at or below 20 µs; 700 µs ≤ 1 ms; 3 ms ≤ 5 ms;
    // 20 s only in +Inf.
    let le = |v: &str| s.get("adins_reaction_latency_seconds_bucket", &[("le", v)]);
    assert_eq!(le("1e-05"), Some(1.0), "{text}");
    assert_eq!(le("2e-05"), Some(3.0));
    assert_eq!(le("0.001"), Some(4.0));
    assert_eq!(le("0.005"), Some(5.0));
    assert_eq!(le("10"), Some(5.0));
    let sum = s.get("adins_reaction_latency_seconds_sum", &[]).unwrap();
    assert!((sum - 20.003735).abs() / 20.0 < 1e-3, "{sum}");
    // The exact quantiles of the status JSON, in seconds.
    let p99 = snap.status.driver.latency.p99_us.unwrap() / 1e6;
    assert_eq!(
        s.get(
            "adins_latency_seconds",
            &[("histogram", "reaction"), ("stat", "p99")]
        ),
        Some(p99)
    );
    assert_eq!(
        s.get(
            "adins_latency_seconds",
            &[("histogram", "command"), ("stat", "p99")]
        ),
        None,
        "an empty histogram has no quantiles"
    );
}

#[test]
fn names_follow_the_conventions() {
    let (_, s, text) = scrape();
    for name in s.names() {
        assert!(name.starts_with("adins_"), "{name}");
        assert!(
            name.chars()
                .all(|c| c.is_ascii_lowercase() || c.is_ascii_digit() || c == '_'),
            "{name}"
        );
    }
    // Every counter ends in _total, and only counters do.
    for line in text.lines().filter(|l| l.starts_with("# TYPE ")) {
        let mut w = line.split(' ').skip(2);
        let (name, kind) = (w.next().unwrap(), w.next().unwrap());
        assert_eq!(name.ends_with("_total"), kind == "counter", "{line}");
        assert!(
            text.contains(&format!("# HELP {name} ")),
            "{name} has no help"
        );
    }
}

const LATENCY_BOUNDS_LEN: usize = crate::driver::metrics::LATENCY_BOUNDS_US.len();

#[test]
fn the_grafana_dashboard_uses_only_metrics_the_endpoint_serves() {
    let (_, s, _) = scrape();
    let served: std::collections::BTreeSet<&str> = s.names().collect();
    let text = include_str!("../../../packaging/grafana-dashboard.json");
    let dash: serde_json::Value = serde_json::from_str(text).expect("dashboard JSON");
    let mut used = 0;
    for p in dash["panels"].as_array().expect("panels") {
        for t in p["targets"].as_array().expect("targets") {
            let expr = t["expr"].as_str().expect("expr");
            let mut rest = expr;
            while let Some(i) = rest.find("adins_") {
                let name: String = rest[i..]
                    .chars()
                    .take_while(|c| c.is_ascii_alphanumeric() || *c == '_')
                    .collect();
                rest = &rest[i + name.len()..];
                assert!(
                    served.contains(name.as_str()),
                    "panel {:?} uses {name}, which the endpoint does not serve",
                    p["title"]
                );
                used += 1;
            }
        }
    }
    assert!(used >= 30, "{used} metric references");
    // The panels the brief names: phase, source health and age, σ, resets, drops, latency p99.
    for want in [
        "adins_phase",
        "adins_source_ok",
        "adins_source_age_seconds",
        "adins_sigma_position_meters",
        "adins_resets_sets_sent_total",
        "adins_link_socket_overflow_drops_total",
        "histogram_quantile(0.99",
        "adins_bus_state",
    ] {
        assert!(text.contains(want), "{want}");
    }
}

/// The per-sensor metrics keep the names dashboards query (packaging's Grafana board among
/// them), written out here rather than taken from the sensor list.
#[test]
fn per_sensor_metrics_keep_their_names() {
    let (_, s, _) = scrape();
    for name in [
        "adins_engine_ins_cycles_total",
        "adins_engine_ins_rejected_total",
        "adins_engine_adc_samples_total",
        "adins_engine_adc_rejected_total",
        "adins_engine_fv_samples_total",
        "adins_engine_fv_rejected_total",
    ] {
        assert!(s.get(name, &[]).is_some(), "{name}");
    }
    for source in ["ins", "adc", "flux_valve"] {
        assert!(
            s.get("adins_source_ok", &[("source", source)]).is_some(),
            "{source}"
        );
    }
}
