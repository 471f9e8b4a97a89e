//! What the daemon tells the world: the status snapshot (status JSON, metrics endpoint) and the
//! systemd status every second with the drop checks and record flush, the status log lines,
//! and the final status at shutdown.

use super::Daemon;
use crate::driver::link::LinkCounters;
use crate::driver::metrics::{self, Snapshot};
use crate::driver::notify;
use crate::driver::status::{DriverStatus, StatusFile, source_ages, write_json_atomically};
use crate::engine::RxTime;
use crate::engine::drive;
use crate::wire::Sensor;
use tracing::{debug, info, warn};

/// Status log lines: at debug this often, at info every `INFO_EVERY`.
const DEBUG_EVERY: u64 = 2;
const INFO_EVERY: u64 = 10;

impl Daemon {
    /// Reads every socket's and interface's drop counters, and warns about new drops (at most
    /// once per call, which is once a second).
    fn refresh_drops(&mut self) {
        for l in &mut self.links {
            let new_rx = l.refresh_drops();
            if new_rx > 0 {
                warn!(iface = %l.name, rx_dropped = new_rx, total = l.stats.counters.rx_dropped, "frames dropped by the kernel before any socket (interface rx_dropped)");
            }
        }
        let ovfl: u64 = self
            .links
            .iter()
            .map(|l| l.stats.counters.socket_overflow_drops)
            .sum();
        if ovfl > self.ovfl_logged {
            warn!(
                dropped = ovfl - self.ovfl_logged,
                total = ovfl,
                "frames dropped at the daemon's full socket queue (SO_RXQ_OVFL)"
            );
            self.ovfl_logged = ovfl;
        }
    }

    /// Once a second: drop counters, record flush, status JSON, logs.
    pub(super) fn status_tick(&mut self, n: u64) {
        let now = self.now();
        self.refresh_drops();
        if let Some(rec) = self.record.as_mut() {
            rec.flush();
        }
        self.publish(false);
        let c = self.engine.counters();
        let totals = self.totals();
        let line = || {
            format!(
                "frames in {} (used {}, unknown {}, malformed {}, error {}), out {}, {}, socket drops {}, rx_dropped {}, phase {}",
                c.frames_in,
                c.frames_used,
                c.frames_unknown_id,
                c.frames_malformed,
                c.frames_error,
                c.frames_out,
                Sensor::ALL
                    .map(|s| format!("{} {}", s.info().samples, c.samples[s]))
                    .join(", "),
                totals.socket_overflow_drops,
                totals.rx_dropped,
                self.engine.phase()
            )
        };
        let health = self.engine.health();
        let summary = format!(
            "{}; {}; {} frames in, {} out",
            self.engine.phase(),
            health
                .ok
                .iter()
                .map(|(s, &ok)| format!("{} {}", s.label(), if ok { "ok" } else { "silent" }))
                .collect::<Vec<_>>()
                .join(", "),
            c.frames_in,
            c.frames_out
        );
        if let Err(e) = notify::status(&summary) {
            debug!("status notification failed: {e}");
        }
        if n.is_multiple_of(INFO_EVERY) {
            info!(t = format_args!("{now:.3}"), "status: {}", line());
        } else if n.is_multiple_of(DEBUG_EVERY) {
            debug!(t = format_args!("{now:.3}"), "status: {}", line());
        }
    }

    fn totals(&self) -> LinkCounters {
        let mut t = LinkCounters::default();
        for l in &self.links {
            t += &l.stats.counters;
        }
        t
    }

    fn driver_status(&self, final_status: bool) -> DriverStatus {
        let now = self.now();
        DriverStatus {
            status_seq: self.status_seq,
            taken_at: now,
            uptime_s: now - self.started,
            final_status,
            totals: self.totals(),
            record_errors: self.record.as_ref().map_or(0, |r| r.errors),
            record_reopens: self.record.as_ref().map_or(0, |r| r.reopens),
            late_frames: self.late_frames,
            latency: self.latency.summary(),
            command_latency: self.command_latency.summary(),
            rx_delay: self.rx_delay.summary(),
            engine_time: self.engine_time.summary(),
            sources: source_ages(now, self.last_sample_rx),
            interfaces: self.links.iter().map(|l| l.stats.clone()).collect(),
        }
    }

    /// The next status snapshot (one more `status_seq`).
    pub fn take_status(&mut self, final_status: bool) -> StatusFile {
        self.status_seq += 1;
        StatusFile {
            engine: self.engine.status(),
            driver: self.driver_status(final_status),
        }
    }

    /// Takes a status snapshot and hands it out: the status JSON, the metrics endpoint.
    pub(super) fn publish(&mut self, final_status: bool) -> StatusFile {
        let st = self.take_status(final_status);
        self.write_status(&st);
        if let Some(m) = &self.metrics {
            m.publish(Snapshot {
                status: st.clone(),
                histograms: metrics::histograms([
                    &self.latency,
                    &self.command_latency,
                    &self.rx_delay,
                    &self.engine_time,
                ]),
            });
        }
        st
    }

    fn write_status(&mut self, st: &StatusFile) {
        let final_status = st.driver.final_status;
        let Some(path) = self.status_json.clone() else {
            return;
        };
        if let Err(e) = write_json_atomically(&path, st) {
            self.status_json_errors += 1;
            // Once, and at shutdown: a full disk must not flood the log every second.
            if self.status_json_errors == 1 || final_status {
                warn!(path = %path.display(), "cannot write status JSON: {e:#}");
            }
        }
    }

    pub(super) fn shutdown(&mut self) -> StatusFile {
        // Time up to now first (a silent INS is flagged), then the status frame as the last word.
        self.read_queued();
        let now = RxTime(self.now());
        let Ok(()) = drive::finish(&mut self.engine, now, &mut self.emitted);
        self.dispatch(None);
        self.refresh_drops();
        if let Some(rec) = self.record.as_mut() {
            rec.flush();
        }
        let st = self.publish(true);
        let (c, d) = (&st.engine.counters, &st.driver);
        info!(
            frames_in = c.frames_in,
            frames_accounted = c.frames_accounted(),
            frames_out = c.frames_out,
            received = d.totals.frames_received,
            sent = d.totals.frames_sent,
            send_errors = d.totals.send_errors,
            socket_overflow_drops = d.totals.socket_overflow_drops,
            rx_dropped = d.totals.rx_dropped,
            timestamp_fallbacks = d.totals.timestamp_fallbacks,
            reopens = d.totals.reopens,
            gaps = d.totals.gaps,
            latency_p50_us = ?d.latency.p50_us,
            latency_p99_us = ?d.latency.p99_us,
            "final counters"
        );
        st
    }
}
