//! `adins run`: the gateway daemon ([`crate::driver::daemon`]) on the configured interfaces,
//! until SIGINT/SIGTERM (SIGHUP reopens the record file).

use crate::config::search::FileArg;
use crate::driver::control;
use crate::driver::daemon::{self, Daemon, DaemonOptions, ServeOptions};
use crate::engine::Engine;
use anyhow::{Context as _, Result};
use std::path::PathBuf;
use std::process::ExitCode;
use tracing::info;

#[derive(Debug, clap::Args)]
pub struct RunArgs {
    /// Gateway configuration (DBC files, signal mapping, buses): a file, or a name on the
    /// search path (config/NAME.toml).
    #[arg(long, value_name = "FILE|NAME", default_value = "gateway")]
    pub config: FileArg,
    /// Receive on this interface instead of `bus.rx` (repeat for several).
    #[arg(long = "iface", value_name = "NAME")]
    pub iface: Vec<String>,
    /// Send on this interface instead of `bus.tx`.
    #[arg(long, value_name = "NAME")]
    pub tx: Option<String>,
    /// Record everything received and sent as a candump -L log (sent lines marked ` T`,
    /// received ` R`, as candump -x does). Sent lines carry the engine's stamp — the receive
    /// time of the frame or timer that caused them — so replaying the record drives the engine
    /// exactly as the daemon did. SIGHUP reopens it (logrotate).
    #[arg(long, value_name = "FILE")]
    pub record: Option<PathBuf>,
    /// Write the engine status and the driver counters as JSON to FILE: every second (replaced
    /// atomically) and at shutdown.
    #[arg(long, value_name = "FILE")]
    pub status_json: Option<PathBuf>,
    /// Receive buffer of each socket, in bytes: room for bursts while the daemon is not
    /// scheduled (about 400 bytes per classic frame; the kernel doubles the request). Asked for
    /// with SO_RCVBUFFORCE when the daemon may (CAP_NET_ADMIN), else SO_RCVBUF, which
    /// net.core.rmem_max caps. 0: the system default.
    #[arg(long, value_name = "BYTES", default_value_t = 1 << 20)]
    pub rcvbuf: usize,
    /// Seconds the daemon waits after a timer's deadline (INS silence, heartbeat) for frames
    /// stamped before it that the kernel has not delivered yet. Larger on a loaded host or in
    /// an emulated guest; the timer still takes effect at its deadline, only later on the wall
    /// clock. Frames later than this are counted (`late_frames`).
    #[arg(long, value_name = "SECONDS", default_value_t = 0.05, value_parser = parse_grace)]
    pub rx_grace: f64,
    /// Serve the status as Prometheus metrics at http://ADDR/metrics: HOST:PORT, or a bare
    /// PORT on 127.0.0.1; without a value 127.0.0.1:9464 (loopback only: give 0.0.0.0:9464 or
    /// the rig's address for a lab's Prometheus). Values are those of the status JSON, taken
    /// every second.
    #[arg(long, value_name = "ADDR", num_args = 0..=1,
          default_missing_value = crate::driver::metrics::DEFAULT_ADDR,
          value_parser = crate::driver::metrics::parse_addr)]
    pub metrics: Option<std::net::SocketAddr>,
}

fn parse_grace(s: &str) -> Result<f64, String> {
    match s.parse::<f64>() {
        Ok(v) if (0.0..=10.0).contains(&v) => Ok(v),
        Ok(v) => Err(format!("{v}: must be between 0 and 10 s")),
        Err(e) => Err(e.to_string()),
    }
}

pub fn run(args: RunArgs) -> Result<ExitCode> {
    let cfg = super::files::gateway(&args.config)?;
    let origin = cfg.origin().to_string();
    let opts = DaemonOptions {
        rx: if args.iface.is_empty() {
            cfg.file.bus.rx.clone()
        } else {
            args.iface.clone()
        },
        tx: args.tx.clone().unwrap_or_else(|| cfg.file.bus.tx.clone()),
        rcvbuf: (args.rcvbuf > 0).then_some(args.rcvbuf),
        serve: ServeOptions {
            record: args.record.clone(),
            status_json: args.status_json.clone(),
            rx_grace: std::time::Duration::from_secs_f64(args.rx_grace),
            metrics: args.metrics,
        },
    };
    let clock = cfg.file.clock.source;
    let engine = Engine::new(cfg);
    let rt = tokio::runtime::Builder::new_current_thread()
        .enable_all()
        .build()
        .context("tokio runtime")?;
    rt.block_on(async move {
        let d = Daemon::open(engine, &opts)?;
        info!(
            config = %origin,
            rx = ?opts.rx,
            tx = %opts.tx,
            clock = ?clock,
            record = ?opts.serve.record.as_ref().map(|p| p.display().to_string()),
            status_json = ?opts.serve.status_json.as_ref().map(|p| p.display().to_string()),
            "adins run: gateway started"
        );
        daemon::serve(d, control::signals()?).await
    })?;
    Ok(ExitCode::SUCCESS)
}
