//! The daemon's status JSON: the engine's status and the driver's counters, written atomically
//! (a reader never sees half a file) every second and at shutdown.

use super::histogram::LatencySummary;
use super::link::{LinkCounters, LinkStats};
use crate::engine::Status;
use crate::wire::PerSensor;
use anyhow::{Context as _, Result};
use serde::Serialize;
use std::path::{Path, PathBuf};

/// When the daemon last received an accepted sample of each source, on the receive clock
/// (kernel stamps), and how long ago that was when the status was taken.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize)]
pub struct SourceAge {
    /// Receive stamp of the frame that completed the source's last accepted sample (s).
    pub last_rx: Option<f64>,
    /// Seconds from then to the status.
    pub age_s: Option<f64>,
}

/// Each sensor's age, under its configuration key (`ins`, `adc`, `flux_valve`).
pub type SourceAges = PerSensor<SourceAge>;

/// Ages at `now` from each sensor's last receive stamp.
pub fn source_ages(now: f64, last_rx: PerSensor<Option<f64>>) -> SourceAges {
    last_rx.map(|_, &t| SourceAge {
        last_rx: t,
        age_s: t.map(|t| (now - t).max(0.0)),
    })
}

/// The driver's half of the status JSON.
#[derive(Debug, Clone, Serialize)]
pub struct DriverStatus {
    /// Number of this status: 1 for the first the daemon took, one more each time (every
    /// second). The metrics endpoint serves the same snapshots: equal numbers, equal values.
    pub status_seq: u64,
    /// Realtime clock when it was taken (s since the epoch).
    pub taken_at: f64,
    pub uptime_s: f64,
    /// True in the file written at shutdown.
    pub final_status: bool,
    /// Every interface's counters summed.
    #[serde(flatten)]
    pub totals: LinkCounters,
    pub record_errors: u64,
    /// Times the record file was reopened (SIGHUP, e.g. from logrotate).
    pub record_reopens: u64,
    /// Frames read after a timer they were stamped before had been handled (the kernel's
    /// delivery lagged more than `--rx-grace`): a replay may order them differently.
    pub late_frames: u64,
    /// Every frame sent in reaction to a received frame.
    pub latency: LatencySummary,
    /// Reset and drift-compensation commands only.
    pub command_latency: LatencySummary,
    /// Kernel receive stamp to the start of handling, every stamped frame: wake-up and queueing.
    pub rx_delay: LatencySummary,
    /// Time inside `Engine::on_frame` for frames that made the engine emit something.
    pub engine_time: LatencySummary,
    /// Age of each source's last sample on the receive clock.
    pub sources: SourceAges,
    pub interfaces: Vec<LinkStats>,
}

#[derive(Debug, Clone, Serialize)]
pub struct StatusFile {
    pub engine: Status,
    pub driver: DriverStatus,
}

/// Writes `value` as pretty JSON beside `path`, then renames it into place.
pub fn write_json_atomically(path: &Path, value: &impl Serialize) -> Result<()> {
    let mut tmp = path.as_os_str().to_owned();
    tmp.push(".tmp");
    let tmp = PathBuf::from(tmp);
    let text = serde_json::to_vec_pretty(value)?;
    std::fs::write(&tmp, text).with_context(|| format!("{}", tmp.display()))?;
    std::fs::rename(&tmp, path).with_context(|| format!("{}", path.display()))?;
    Ok(())
}
