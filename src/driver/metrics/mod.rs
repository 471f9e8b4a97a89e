//! `adins run --metrics ADDR`: the daemon's status as a Prometheus endpoint.
//!
//! The daemon's loop never serves anything: once a second (and at shutdown) it takes the
//! status snapshot it also writes as JSON, adds its latency histograms as Prometheus buckets,
//! and publishes it ([`MetricsServer::publish`]: an `Arc` swapped into a `watch` channel, no
//! waiting). A thread of its own, with its own single-threaded tokio runtime, accepts
//! connections and answers `GET /metrics` from the latest snapshot, rendering it once per
//! snapshot however many clients ask. So a slow, stuck or hostile client can cost that thread
//! time, never the CAN path; the server itself bounds what a client can hold
//! ([`http::Limits`]: connections, request size, time).

pub mod http;
pub mod parse;
pub mod render;
pub mod scrape;
#[cfg(test)]
mod server_tests;
#[cfg(test)]
pub(crate) mod test_snapshot;

use super::histogram::Latency;
use super::status::StatusFile;
use anyhow::{Context as _, Result, bail};
use std::net::{SocketAddr, ToSocketAddrs};
use std::sync::Arc;
use tokio::sync::watch;
use tracing::{info, warn};

/// The default of `--metrics` without a value: loopback only, Prometheus' port range.
pub const DEFAULT_ADDR: &str = "127.0.0.1:9464";

/// Upper bounds of the latency buckets (µs), then +Inf.
pub use super::histogram::BUCKET_BOUNDS_US as LATENCY_BOUNDS_US;

/// The daemon's latency histograms (metric name without the unit, help), in the order of
/// [`DaemonLatencies`]: what each measures is in `DriverStatus`.
pub const HISTOGRAMS: [(&str, &str); 4] = [
    (
        "adins_reaction_latency",
        "Kernel receive stamp of a frame to the send of each frame the engine emitted for it.",
    ),
    (
        "adins_command_latency",
        "As adins_reaction_latency, reset and drift-compensation commands only.",
    ),
    (
        "adins_rx_delay",
        "Kernel receive stamp to the start of the frame's handling (wake-up, queueing).",
    ),
    (
        "adins_engine_time",
        "Time inside the engine for frames that made it emit something.",
    ),
];

/// The daemon's histograms in the order of [`HISTOGRAMS`]: reaction, command, rx delay,
/// engine time.
pub type DaemonLatencies<'a> = [&'a Latency; 4];

/// The Prometheus form of the daemon's histograms.
pub fn histograms(h: DaemonLatencies<'_>) -> Vec<HistogramSnapshot> {
    HISTOGRAMS
        .iter()
        .zip(h)
        .map(|(&(name, help), l)| HistogramSnapshot::of(name, help, l))
        .collect()
}

/// One latency histogram as the endpoint serves it.
#[derive(Debug, Clone)]
pub struct HistogramSnapshot {
    /// Metric name without the unit (`adins_reaction_latency` → `…_seconds_bucket`).
    pub name: &'static str,
    pub help: &'static str,
    pub count: u64,
    pub sum_s: f64,
    /// (upper bound in s, count in this bucket alone), the last bound +Inf; the encoder
    /// writes them cumulative.
    pub buckets: Vec<(f64, u64)>,
}

impl HistogramSnapshot {
    pub fn of(name: &'static str, help: &'static str, h: &Latency) -> Self {
        let per = h.buckets();
        let bounds = LATENCY_BOUNDS_US
            .iter()
            .map(|&b| b as f64 / 1e6)
            .chain(std::iter::once(f64::INFINITY));
        HistogramSnapshot {
            name,
            help,
            count: h.count(),
            sum_s: h.sum_us() / 1e6,
            buckets: bounds.zip(per).collect(),
        }
    }
}

/// What the daemon publishes: its status (as in the status JSON) and its histograms.
#[derive(Debug, Clone)]
pub struct Snapshot {
    pub status: StatusFile,
    pub histograms: Vec<HistogramSnapshot>,
}

/// Parses `--metrics ADDR`: `HOST:PORT` (`127.0.0.1:9464`, `[::1]:9464`, `0.0.0.0:9464`,
/// `localhost:9464`) or a bare `PORT` (on 127.0.0.1).
pub fn parse_addr(s: &str) -> Result<SocketAddr, String> {
    if let Ok(port) = s.parse::<u16>() {
        return Ok(SocketAddr::from(([127, 0, 0, 1], port)));
    }
    if let Ok(a) = s.parse::<SocketAddr>() {
        return Ok(a);
    }
    if !s.contains(':') {
        return Err(format!(
            "{s:?}: not HOST:PORT or PORT (e.g. {DEFAULT_ADDR})"
        ));
    }
    let mut addrs = s
        .to_socket_addrs()
        .map_err(|e| format!("{s:?}: not an address to listen on: {e}"))?;
    addrs
        .next()
        .ok_or_else(|| format!("{s:?}: resolves to no address"))
}

/// The running endpoint: publish snapshots to it; dropping it stops the server.
pub struct MetricsServer {
    pub addr: SocketAddr,
    tx: watch::Sender<Option<Arc<Snapshot>>>,
    stop: Option<tokio::sync::oneshot::Sender<()>>,
}

impl MetricsServer {
    /// Binds `addr` now (so a port in use fails the start) and serves from a thread.
    pub fn start(addr: SocketAddr, limits: http::Limits) -> Result<Self> {
        let listener = std::net::TcpListener::bind(addr)
            .with_context(|| format!("--metrics {addr}: cannot listen"))?;
        listener
            .set_nonblocking(true)
            .context("metrics listener: O_NONBLOCK")?;
        let addr = listener.local_addr().context("metrics listener address")?;
        if limits.max_connections == 0 {
            bail!("metrics server: max_connections must be at least 1");
        }
        let (tx, rx) = watch::channel(None);
        let (stop_tx, stop_rx) = tokio::sync::oneshot::channel();
        std::thread::Builder::new()
            .name("adins-metrics".into())
            .spawn(move || {
                let rt = match tokio::runtime::Builder::new_current_thread()
                    .enable_all()
                    .build()
                {
                    Ok(rt) => rt,
                    Err(e) => {
                        warn!("metrics server: no runtime: {e}");
                        return;
                    }
                };
                rt.block_on(async move {
                    match tokio::net::TcpListener::from_std(listener) {
                        Ok(l) => http::serve(l, rx, limits, stop_rx).await,
                        Err(e) => warn!("metrics server: {e}"),
                    }
                });
            })
            .context("metrics server thread")?;
        info!(%addr, "metrics endpoint: http://{addr}/metrics");
        Ok(MetricsServer {
            addr,
            tx,
            stop: Some(stop_tx),
        })
    }

    /// Makes `snap` what the endpoint serves from now on. Never waits.
    pub fn publish(&self, snap: Snapshot) {
        self.tx.send_replace(Some(Arc::new(snap)));
    }
}

impl Drop for MetricsServer {
    fn drop(&mut self) {
        if let Some(s) = self.stop.take() {
            let _ = s.send(());
        }
    }
}
