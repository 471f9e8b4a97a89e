//! The sensor and output lists reach everything a person sees: every entry of
//! `adins::wire::Sensor::ALL`, `Output::ALL` and `Command::ALL` is published by the rig, carried in
//! the gateway's status frame, sent by the engine, and in the session report (its summary, its
//! CSV files, its health plot). A list entry some part forgets fails here. (The status JSON,
//! the metrics and `adins top` are held to the same lists by a unit test beside `top`:
//! `cli::top::tests::every_sensor_reaches_the_status_json_the_metrics_and_the_screen`.)

mod common;

use adins::engine::config::GatewayConfig;
use adins::rig::closed_loop::{self, Sender};
use adins::rig::{Rig, RigOptions};
use adins::sim::flight::FlightConfig;
use adins::sim::scenario_file;
use adins::wire::{Command, Group, Output, PerSensor, Sensor};
use common::{TempDir, adins, root};
use std::collections::BTreeSet;

fn config() -> GatewayConfig {
    GatewayConfig::load(&root().join("config/gateway.toml")).unwrap()
}

#[test]
fn the_rig_publishes_a_frame_of_every_sensor() {
    let cfg = config();
    let sc = scenario_file::load(&root().join("config/scenarios/short.toml")).unwrap();
    let mut rig = Rig::new(&cfg, &sc, RigOptions::default());
    let mut seen = PerSensor::<u64>::default();
    for _ in 0..100 {
        while let Some((_, s, f)) = rig.poll_transmit_device() {
            seen[s] += 1;
            // Each frame is on one of its sensor's configured messages.
            let m = cfg.catalog.lookup(f.id()).expect("a catalog message");
            let c = &cfg.compiled[s];
            let copies = c.copies.iter().flatten().map(|t| t.message);
            assert!(
                c.messages.iter().copied().chain(copies).any(|x| x == m),
                "{s:?} sent a frame of another source"
            );
        }
        assert!(rig.step());
    }
    for (s, n) in seen.iter() {
        assert!(*n > 0, "the rig sent no {} frame in 2 s", s.label());
    }
}

#[test]
fn the_engine_sends_every_output_and_command_and_reports_every_sensor() {
    let cfg = config();
    // The status frame carries each sensor's alive flag.
    for s in Sensor::ALL {
        assert!(
            Group::Output(Output::Status).index(s.info().ok).is_some(),
            "the status output has no {} field",
            s.info().ok
        );
    }
    let sc = scenario_file::load(&root().join("config/scenarios/short.toml")).unwrap();
    let mut ids = BTreeSet::new();
    let framed = closed_loop::fly(
        &cfg,
        &sc,
        &FlightConfig::default(),
        1,
        &mut |_, who, f| {
            if who == Sender::Gateway {
                ids.insert(f.id());
            }
        },
        &mut |_| {},
    );
    let groups = Output::ALL
        .iter()
        .map(|&o| (Group::Output(o), &cfg.outputs[o.index()]))
        .chain(
            Command::ALL
                .iter()
                .map(|&c| (Group::Command(c), &cfg.commands[c.index()])),
        );
    for (g, compiled) in groups {
        assert!(
            !compiled.is_empty(),
            "{} is not mapped in gateway.toml",
            g.key()
        );
        for m in &compiled.messages {
            let id = cfg.catalog.messages()[m.0 as usize].id;
            assert!(ids.contains(&id), "no frame of {} was sent", g.key());
        }
    }
    for s in Sensor::ALL {
        assert!(
            framed.engine.counters.samples[s] > 0,
            "no {} sample",
            s.label()
        );
        assert!(framed.engine.health.last_t[s].is_some());
    }
}

#[test]
fn the_report_covers_every_sensor_output_and_command() {
    let dir = TempDir::new("lists-cover");
    let log = dir.join("short.log");
    let out = adins(&[
        "sim",
        "--scenario",
        "short",
        "--seed",
        "2",
        "--log",
        log.to_str().unwrap(),
        "--out",
        dir.join("sim").to_str().unwrap(),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let rep = dir.join("report");
    let out = adins(&[
        "report",
        log.to_str().unwrap(),
        "--out",
        rep.to_str().unwrap(),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(rep.join("summary.json")).unwrap()).unwrap();
    let html = std::fs::read_to_string(rep.join("report.html")).unwrap();
    for s in Sensor::ALL {
        assert!(
            summary["sources"][s.key()].is_object(),
            "summary.json has no source {}",
            s.key()
        );
        assert!(
            rep.join(format!("{}.csv", s.key())).is_file(),
            "no {}.csv",
            s.key()
        );
        for state in ["ok", "lost"] {
            let label = format!("{} {state}", s.label());
            assert!(html.contains(&label), "the health plot has no '{label}'");
        }
    }
    for name in Output::ALL
        .map(Output::name)
        .into_iter()
        .chain(Command::ALL.map(Command::name))
    {
        assert!(
            rep.join(format!("gateway_{name}.csv")).is_file(),
            "no gateway_{name}.csv"
        );
    }
}
