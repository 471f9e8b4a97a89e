//! A scrape of the daemon's endpoint read back into the shape of the status JSON (what
//! `adins top --metrics ADDR` shows), so one screen serves both sources. The renderer names every metric after
//! its status field (`adins_engine_<field>_total`, `adins_link_<field>_total{iface}` …), so
//! the mapping back is by name, not a list to keep in step.

use super::parse::Scrape;
use crate::wire::Sensor;
use serde_json::{Map, Value, json};
use std::io::{Read as _, Write as _};
use std::net::{SocketAddr, TcpStream};
use std::time::Duration;

/// `GET /metrics` from `addr`: the body of a 200 response, or what went wrong.
pub fn fetch(addr: SocketAddr, timeout: Duration) -> Result<String, String> {
    let fail = |e: std::io::Error| format!("http://{addr}/metrics: {e}");
    let mut s = TcpStream::connect_timeout(&addr, timeout).map_err(fail)?;
    s.set_read_timeout(Some(timeout)).map_err(fail)?;
    s.set_write_timeout(Some(timeout)).map_err(fail)?;
    write!(
        s,
        "GET /metrics HTTP/1.1\r\nHost: {addr}\r\nConnection: close\r\n\r\n"
    )
    .map_err(fail)?;
    let mut raw = Vec::new();
    // A response over 16 MiB is not ours.
    s.take(16 << 20).read_to_end(&mut raw).map_err(fail)?;
    let text = String::from_utf8_lossy(&raw);
    let (head, body) = text
        .split_once("\r\n\r\n")
        .ok_or_else(|| format!("http://{addr}/metrics: not an HTTP response"))?;
    let status = head.lines().next().unwrap_or("");
    if status.split(' ').nth(1) != Some("200") {
        return Err(format!("http://{addr}/metrics: {status}: {}", body.trim()));
    }
    Ok(body.to_string())
}

/// The fields of the status JSON that the scrape carries.
pub fn status_of(s: &Scrape) -> Value {
    let one = |name: &str| s.get(name, &[]);
    let count = |v: f64| Value::from(v as u64);
    let flag = |v: Option<f64>| v.map(|x| Value::Bool(x == 1.0));
    // `PREFIX<field>_total` samples with exactly `labels`, as {field: value}.
    let fields = |prefix: &str, labels: &[(&str, &str)]| {
        let mut m = Map::new();
        for name in s.names() {
            let Some(field) = name
                .strip_prefix(prefix)
                .and_then(|f| f.strip_suffix("_total"))
            else {
                continue;
            };
            if let Some(v) = s.get(name, labels) {
                m.insert(field.to_string(), count(v));
            }
        }
        Value::Object(m)
    };
    let phase = s
        .all("adins_phase_state")
        .iter()
        .find(|x| x.value == 1.0)
        .and_then(|x| x.label("phase"))
        .map(str::to_string);
    let ok = |src| flag(s.get("adins_source_ok", &[("source", src)]));
    let mut fusion = Map::new();
    for x in s.all("adins_fusion_innovation") {
        let Some(m) = x.label("measurement") else {
            continue;
        };
        let l = [("measurement", m)];
        fusion.insert(
            m.to_string(),
            json!({
                "innovation": x.value,
                "test_ratio": s.get("adins_fusion_test_ratio", &l),
                "rejected": flag(s.get("adins_fusion_rejected", &l)),
                "fused": flag(s.get("adins_fusion_fused", &l)),
            }),
        );
    }
    let axes = |name: &str, names: &[&str]| -> Value {
        names
            .iter()
            .map(|a| s.get(name, &[("axis", a)]))
            .collect::<Vec<_>>()
            .into()
    };
    let solution = s
        .get("adins_sigma_position_meters", &[("axis", "horizontal")])
        .map(|h| {
            json!({
                "lat_deg": one("adins_latitude_degrees"),
                "lon_deg": one("adins_longitude_degrees"),
                "alt_m": one("adins_altitude_meters"),
                "heading_deg": one("adins_heading_degrees"),
                "sigma_horizontal_m": h,
                "sigma_vertical_m": s.get("adins_sigma_position_meters", &[("axis", "vertical")]),
                "sigma_velocity_mps": one("adins_sigma_velocity_meters_per_second"),
                "sigma_attitude_arcmin": axes("adins_sigma_attitude_arcminutes", &["east", "north", "up"]),
                "sigma_drift_deg_h": axes("adins_sigma_drift_degrees_per_hour", &["x", "y", "z"]),
            })
        });
    let engine = json!({
        "phase": phase,
        "counters": fields("adins_engine_", &[]),
        "health": Sensor::ALL
            .iter()
            .map(|s| (s.info().ok.to_string(), json!(ok(s.key()))))
            .collect::<Map<_, _>>(),
        "resets": fields("adins_resets_", &[]),
        "last_ack": one("adins_resets_last_ack").map(count),
        "ins_not_acking": flag(one("adins_ins_not_acking")),
        "updates": one("adins_filter_updates_total").map(count),
        "rejected_innovations": one("adins_filter_rejected_innovations_total").map(count),
        "fusion": fusion,
        "solution": solution,
    });
    let latency = |h: &str, metric: &str| {
        let q = |stat| {
            s.get("adins_latency_seconds", &[("histogram", h), ("stat", stat)])
                .map(|v| v * 1e6)
        };
        json!({
            "count": s.get(&format!("{metric}_seconds_count"), &[]).map(count),
            "p50_us": q("p50"), "p99_us": q("p99"), "max_us": q("max"),
        })
    };
    let mut sources = Map::new();
    for src in Sensor::ALL.map(Sensor::key) {
        let age = s.get("adins_source_age_seconds", &[("source", src)]);
        sources.insert(src.into(), json!({ "age_s": age }));
    }
    let interfaces: Vec<Value> = s
        .all("adins_link_up")
        .iter()
        .filter_map(|x| x.label("iface"))
        .map(|name| {
            let l = [("iface", name)];
            let mut i = match fields("adins_link_", &l) {
                Value::Object(m) => m,
                _ => Map::new(),
            };
            let mut bus = match fields("adins_bus_", &l) {
                Value::Object(m) => m,
                _ => Map::new(),
            };
            let state = s
                .all("adins_bus_controller_state")
                .iter()
                .find(|x| x.label("iface") == Some(name) && x.value == 1.0)
                .and_then(|x| x.label("state"));
            bus.insert("state".into(), state.into());
            i.insert("name".into(), name.into());
            i.insert("up".into(), flag(s.get("adins_link_up", &l)).into());
            i.insert("bus".into(), Value::Object(bus));
            Value::Object(i)
        })
        .collect();
    json!({
        "engine": engine,
        "driver": {
            "status_seq": one("adins_status_seq").map(count),
            "taken_at": one("adins_status_time_seconds"),
            "uptime_s": one("adins_uptime_seconds"),
            "final_status": flag(one("adins_final_status")),
            "late_frames": one("adins_late_frames_total").map(count),
            "record_errors": one("adins_record_errors_total").map(count),
            "latency": latency("reaction", "adins_reaction_latency"),
            "command_latency": latency("command", "adins_command_latency"),
            "rx_delay": latency("rx_delay", "adins_rx_delay"),
            "sources": sources,
            "interfaces": interfaces,
        },
    })
}
