//! The screen of `adins top`: a header (snapshot, phase, freshness), the sources (health, rate,
//! age, rejections), the solution's σ, resets and acknowledgements, the last fusion of each
//! measurement, the interfaces (traffic, drops, bus health) and the latencies.

use super::model::{Model, at, fmt_count, fmt_num, num};
use ratatui::Frame;
use ratatui::layout::{Constraint, Layout, Rect};
use ratatui::style::{Color, Modifier, Style};
use ratatui::text::{Line, Span};
use ratatui::widgets::{Block, Paragraph, Row, Table, Wrap};
use serde_json::Value;

/// A snapshot older than this (s, by its `taken_at`) is flagged: the daemon writes one a second.
pub const STALE_AFTER_S: f64 = 3.0;

fn bold() -> Style {
    Style::new().add_modifier(Modifier::BOLD)
}

fn bad() -> Style {
    Style::new().fg(Color::Red).add_modifier(Modifier::BOLD)
}

fn good() -> Style {
    Style::new().fg(Color::Green)
}

/// Draws the whole screen; `now` is the realtime clock (s since the epoch).
pub fn draw(f: &mut Frame, m: &Model, source: &str, now: f64) {
    let [head, body, foot] = Layout::vertical([
        Constraint::Length(3),
        Constraint::Min(0),
        Constraint::Length(1),
    ])
    .areas(f.area());
    f.render_widget(
        Paragraph::new(Line::from(vec![
            Span::styled("q", bold()),
            Span::raw(" quit   reading "),
            Span::raw(source.to_string()),
        ])),
        foot,
    );
    let Some(s) = &m.cur else {
        let msg = m.problem.clone().unwrap_or_else(|| "no status yet".into());
        let text = vec![
            Line::styled("adins top: waiting for the gateway's status", bold()),
            Line::styled(msg, bad()),
            Line::raw(
                "retrying every interval (the daemon: `adins run --status-json FILE` or `--metrics ADDR`)",
            ),
        ];
        f.render_widget(
            Paragraph::new(text).wrap(Wrap { trim: false }),
            head.union(body),
        );
        return;
    };
    header(f, head, m, s, now);
    let nav_rows = 7;
    let fusion_rows = at(s, &["engine", "fusion"])
        .and_then(Value::as_object)
        .map_or(0, |o| o.len() as u16);
    let ifaces = at(s, &["driver", "interfaces"])
        .and_then(Value::as_array)
        .map_or(0, |a| a.len() as u16);
    let [sources, mid, fusion, links, lat, _] = Layout::vertical([
        Constraint::Length(5 + 1),
        Constraint::Length(nav_rows + 2),
        Constraint::Length(fusion_rows.max(1) + 3),
        Constraint::Length(ifaces.max(1) + 3),
        Constraint::Length(6),
        Constraint::Min(0),
    ])
    .areas(body);
    sources_table(f, sources, m, s);
    let [nav, resets] =
        Layout::horizontal([Constraint::Percentage(55), Constraint::Percentage(45)]).areas(mid);
    sigma(f, nav, s);
    reset_box(f, resets, s);
    fusion_table(f, fusion, s);
    link_table(f, links, s);
    latency(f, lat, s);
}

fn header(f: &mut Frame, area: Rect, m: &Model, s: &Value, now: f64) {
    let d = &s["driver"];
    let phase = s["engine"]["phase"].as_str().unwrap_or("?").to_string();
    let phase_style = match phase.as_str() {
        "NAV_FINE" | "NAV_COARSE" => good(),
        "FAULT" | "NO_AIR_DATA" => bad(),
        _ => bold(),
    };
    let age = num(d, &["taken_at"]).map(|t| (now - t).max(0.0));
    let mut l1 = vec![
        Span::styled("adins top", bold()),
        Span::raw("  phase "),
        Span::styled(phase, phase_style),
        Span::raw(format!(
            "  status #{}  uptime {} s  updated {} s ago",
            fmt_count(d, &["status_seq"]),
            fmt_num(num(d, &["uptime_s"]), 0),
            fmt_num(age, 1)
        )),
    ];
    if d["final_status"].as_bool() == Some(true) {
        l1.push(Span::styled("  daemon stopped (final status)", bad()));
    }
    let l2 = if let Some(p) = &m.problem {
        Line::styled(format!("showing the last good status: {p}"), bad())
    } else if age.is_some_and(|a| a > STALE_AFTER_S) && d["final_status"] != true {
        Line::styled(
            format!(
                "status is {} s old: is the daemon running?",
                fmt_num(age, 0)
            ),
            bad(),
        )
    } else {
        Line::raw("")
    };
    f.render_widget(
        Paragraph::new(vec![Line::from(l1), l2]).wrap(Wrap { trim: false }),
        area,
    );
}

fn sources_table(f: &mut Frame, area: Rect, m: &Model, s: &Value) {
    let e = &s["engine"];
    let rows = crate::wire::sensor::TABLE.iter().map(|i| {
        let (label, key, ok, accepted, rejected) = (i.label, i.key, i.ok, i.samples, i.rejected);
        let ok = e["health"][ok].as_bool();
        let (text, style) = match ok {
            Some(true) => ("ok", good()),
            Some(false) => ("SILENT", bad()),
            None => ("–", Style::new()),
        };
        Row::new(vec![
            Span::raw(label),
            Span::styled(text, style),
            Span::raw(fmt_num(m.rate(&["engine", "counters", accepted]), 1)),
            Span::raw(fmt_num(num(s, &["driver", "sources", key, "age_s"]), 3)),
            Span::raw(fmt_count(e, &["counters", accepted])),
            Span::raw(fmt_count(e, &["counters", rejected])),
        ])
    });
    let c = &e["counters"];
    let title = format!(
        " sources   out of order {}  implausible {}  incomplete {}  parity {}  unusable words {} ",
        fmt_count(c, &["out_of_order"]),
        fmt_count(c, &["range_rejected"]),
        fmt_count(c, &["incomplete_cycles"]),
        fmt_count(c, &["parity_words"]),
        fmt_count(c, &["unusable_words"]),
    );
    let t = Table::new(
        rows,
        [
            Constraint::Length(11),
            Constraint::Length(7),
            Constraint::Length(10),
            Constraint::Length(10),
            Constraint::Length(10),
            Constraint::Length(10),
        ],
    )
    .header(
        Row::new([
            "source", "health", "rate /s", "age s", "accepted", "rejected",
        ])
        .style(bold()),
    )
    .block(Block::bordered().title(title));
    f.render_widget(t, area);
}

fn sigma(f: &mut Frame, area: Rect, s: &Value) {
    let sol = &s["engine"]["solution"];
    let lines = if sol.is_object() {
        let n = |k: &str| num(sol, &[k]);
        let v3 = |k: &str, d: usize| {
            (0..3)
                .map(|i| fmt_num(sol[k][i].as_f64(), d))
                .collect::<Vec<_>>()
                .join(" ")
        };
        vec![
            Line::raw(format!(
                "lat {}°  lon {}°  alt {} m  hdg {}°",
                fmt_num(n("lat_deg"), 5),
                fmt_num(n("lon_deg"), 5),
                fmt_num(n("alt_m"), 0),
                fmt_num(n("heading_deg"), 1)
            )),
            Line::raw(format!(
                "σ position  {} m horizontal, {} m vertical",
                fmt_num(n("sigma_horizontal_m"), 1),
                fmt_num(n("sigma_vertical_m"), 1)
            )),
            Line::raw(format!(
                "σ velocity  {} m/s",
                fmt_num(n("sigma_velocity_mps"), 3)
            )),
            Line::raw(format!(
                "σ attitude  {} arcmin (E N U)",
                v3("sigma_attitude_arcmin", 2)
            )),
            Line::raw(format!(
                "σ drift     {} °/h (x y z)",
                v3("sigma_drift_deg_h", 4)
            )),
            Line::raw(format!(
                "filter updates {}, innovations rejected {}",
                fmt_count(&s["engine"], &["updates"]),
                fmt_count(&s["engine"], &["rejected_innovations"])
            )),
        ]
    } else {
        vec![Line::raw("no solution yet (not aligned)")]
    };
    f.render_widget(
        Paragraph::new(lines).block(Block::bordered().title(" navigation ")),
        area,
    );
}

fn reset_box(f: &mut Frame, area: Rect, s: &Value) {
    let e = &s["engine"];
    let r = &e["resets"];
    let c = |k: &str| fmt_count(r, &[k]);
    let mut lines = vec![
        Line::raw(format!(
            "sets sent {}  acked {}",
            c("sets_sent"),
            c("sets_acked")
        )),
        Line::raw(format!(
            "resent {}  ack timeouts {}",
            c("resends"),
            c("ack_timeouts")
        )),
        Line::raw(format!(
            "probes {}  withheld {}",
            c("probes"),
            c("withheld_by_limit")
        )),
        Line::raw(format!("last ack #{}", fmt_count(e, &["last_ack"]))),
    ];
    if e["ins_not_acking"] == true {
        lines.push(Line::styled("INS NOT ACKNOWLEDGING", bad()));
    }
    f.render_widget(
        Paragraph::new(lines).block(Block::bordered().title(" resets ")),
        area,
    );
}

fn fusion_table(f: &mut Frame, area: Rect, s: &Value) {
    let rows: Vec<Row> = at(s, &["engine", "fusion"])
        .and_then(Value::as_object)
        .into_iter()
        .flatten()
        .map(|(name, x)| {
            let (state, style) = if x["rejected"] == true {
                ("REJECTED", bad())
            } else if x["fused"] == true {
                ("fused", good())
            } else {
                ("–", Style::new())
            };
            Row::new(vec![
                Span::raw(name.clone()),
                Span::raw(fmt_num(x["innovation"].as_f64(), 3)),
                Span::raw(fmt_num(x["test_ratio"].as_f64(), 3)),
                Span::styled(state, style),
            ])
        })
        .collect();
    let t = Table::new(
        rows,
        [
            Constraint::Length(22),
            Constraint::Length(12),
            Constraint::Length(11),
            Constraint::Length(9),
        ],
    )
    .header(Row::new(["measurement", "innovation", "test ratio", "last"]).style(bold()))
    .block(Block::bordered().title(" fusion (last of each measurement) "));
    f.render_widget(t, area);
}

fn link_table(f: &mut Frame, area: Rect, s: &Value) {
    let rows: Vec<Row> = at(s, &["driver", "interfaces"])
        .and_then(Value::as_array)
        .into_iter()
        .flatten()
        .map(|i| {
            let c = |k: &str| fmt_count(i, &[k]);
            let up = if i["up"] == true {
                Span::styled("up", good())
            } else {
                Span::styled("DOWN", bad())
            };
            let state = i["bus"]["state"].as_str().unwrap_or("–").to_string();
            let state = if state == "error_active" {
                Span::styled(state, good())
            } else {
                Span::styled(state, bad())
            };
            Row::new(vec![
                Span::raw(i["name"].as_str().unwrap_or("?").to_string()),
                up,
                Span::raw(c("frames_received")),
                Span::raw(c("frames_sent")),
                Span::raw(format!(
                    "{}/{}/{}",
                    c("socket_overflow_drops"),
                    c("rx_dropped"),
                    c("send_dropped")
                )),
                state,
                Span::raw(c("error_frames")),
                Span::raw(format!(
                    "{}/{}/{}",
                    fmt_count(&i["bus"], &["bus_offs"]),
                    fmt_count(&i["bus"], &["error_passives"]),
                    fmt_count(&i["bus"], &["error_warnings"])
                )),
                Span::raw(fmt_count(&i["bus"], &["protocol_errors"])),
            ])
        })
        .collect();
    let t = Table::new(
        rows,
        [
            Constraint::Length(10),
            Constraint::Length(5),
            Constraint::Length(9),
            Constraint::Length(8),
            Constraint::Length(11),
            Constraint::Length(14),
            Constraint::Length(7),
            Constraint::Length(10),
            Constraint::Length(6),
        ],
    )
    .header(
        Row::new([
            "iface",
            "link",
            "rx",
            "tx",
            "drop o/r/s",
            "bus state",
            "errfr",
            "off/pas/wr",
            "prot",
        ])
        .style(bold()),
    )
    .block(Block::bordered().title(
        " interfaces (drops: socket overflow / rx_dropped / send dropped; bus-off / passive / warning) ",
    ));
    f.render_widget(t, area);
}

fn latency(f: &mut Frame, area: Rect, s: &Value) {
    let d = &s["driver"];
    let us = |k: &str, q: &str| fmt_num(num(d, &[k, q]), 0);
    let line = |label: &str, k: &str| {
        Line::raw(format!(
            "{label:<16} p50 {:>7} µs  p99 {:>7} µs  max {:>7} µs  ({})",
            us(k, "p50_us"),
            us(k, "p99_us"),
            us(k, "max_us"),
            fmt_count(d, &[k, "count"])
        ))
    };
    let lines = vec![
        line("reaction", "latency"),
        line("reset commands", "command_latency"),
        line("rx delay", "rx_delay"),
        Line::raw(format!(
            "late frames {}  outbox overflow {}  record errors {}",
            fmt_count(d, &["late_frames"]),
            fmt_count(&s["engine"], &["counters", "outbox_overflow"]),
            fmt_count(d, &["record_errors"])
        )),
    ];
    f.render_widget(
        Paragraph::new(lines).block(Block::bordered().title(" latency ")),
        area,
    );
}
