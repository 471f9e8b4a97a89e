//! The metrics endpoint's text passes `promtool check metrics` (Debian's `prometheus`), the
//! linter a Prometheus operator runs on an exporter: names, units, suffixes, help. The status is
//! a real daemon's on a fake bus (`adins::driver::fake`, tokio's clock paused), with every
//! latency histogram and its exact quantiles filled so that every family is rendered.

mod common;

use adins::driver::control::Control;
use adins::driver::daemon::{self, Daemon};
use adins::driver::fake::FakeBus;
use adins::driver::histogram::Latency;
use adins::driver::metrics::render::render;
use adins::driver::metrics::{Snapshot, histograms};
use adins::engine::Engine;
use adins::engine::config::GatewayConfig;
use common::fake::{rx_and_tx, serve_options};
use common::{repo, require_tool};
use std::io::Write;
use std::process::{Command, Stdio};
use std::sync::Arc;
use tokio::sync::mpsc;

/// The rendered metrics of a daemon that ran 2 s on a quiet bus, latencies filled in.
async fn rendered() -> String {
    let bus = &FakeBus::new();
    let links = rx_and_tx(bus);
    let t0 = bus.now();
    let o = serve_options();
    let gw = GatewayConfig::load(&repo("config/gateway.toml")).unwrap();
    let d = Daemon::with_links(Engine::new(gw), links, &o).unwrap();
    let (tx, rx) = mpsc::channel(4);
    let (summary, ()) = tokio::join!(daemon::serve(d, rx), async move {
        bus.sleep_until(t0 + 2.0).await;
        let _ = tx.send(Control::Stop("end of the test")).await;
    });
    let mut status = summary.unwrap().status;
    let mut l = Latency::new();
    for s in [20e-6, 150e-6, 900e-6, 3e-3] {
        l.record(s);
    }
    let d = &mut status.driver;
    for q in [
        &mut d.latency,
        &mut d.command_latency,
        &mut d.rx_delay,
        &mut d.engine_time,
    ] {
        *q = l.summary();
    }
    render(Arc::new(Snapshot {
        status,
        histograms: histograms([&l, &l, &l, &l]),
    }))
}

#[tokio::test(start_paused = true)]
async fn the_metrics_pass_promtool_check_metrics() {
    let text = rendered().await;
    for family in [
        "adins_latency_seconds",
        "adins_reaction_latency_seconds_bucket",
        "adins_link_up",
    ] {
        assert!(text.contains(family), "{family} not rendered:\n{text}");
    }
    if !require_tool("promtool") {
        return;
    }
    let mut child = Command::new("promtool")
        .args(["check", "metrics"])
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    child
        .stdin
        .take()
        .unwrap()
        .write_all(text.as_bytes())
        .unwrap();
    let out = child.wait_with_output().unwrap();
    let said = format!(
        "{}{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    // promtool exits 0 with a lint problem printed; either is a failure here.
    assert!(out.status.success() && said.trim().is_empty(), "{said}");
}
