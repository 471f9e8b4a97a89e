//! The bus traffic of a framed `adins sim` flight as a candump -L log: rig frames on the
//! interfaces of their devices, gateway frames on the gateway's transmit interface, stamped with
//! the virtual time they were sent at.

use crate::can::candump::{LogRecord, LogWriter, Timestamp};
use crate::can::frame::Frame;
use crate::engine::config::GatewayConfig;
use crate::rig::closed_loop::Sender;
use anyhow::{Context, Result};
use std::fs::File;
use std::io::BufWriter;
use std::path::{Path, PathBuf};

pub struct BusLog {
    path: PathBuf,
    tmp: PathBuf,
    w: LogWriter<BufWriter<File>>,
    rig_iface: String,
    gw_iface: String,
    error: Option<std::io::Error>,
}

impl BusLog {
    pub fn create(path: &Path, gw: &GatewayConfig) -> Result<Self> {
        let tmp = path.with_extension("log.tmp");
        let f = File::create(&tmp).with_context(|| format!("creating {}", tmp.display()))?;
        Ok(Self {
            path: path.to_path_buf(),
            tmp,
            w: LogWriter::new(BufWriter::new(f)),
            rig_iface: gw.file.bus.ins.clone(),
            gw_iface: gw.file.bus.tx.clone(),
            error: None,
        })
    }

    pub fn write(&mut self, t: f64, who: Sender, f: &Frame) {
        if self.error.is_some() {
            return;
        }
        let iface = if who == Sender::Rig {
            &self.rig_iface
        } else {
            &self.gw_iface
        };
        let us = (t.max(0.0) * 1e6).round() as u64;
        match LogRecord::new(Timestamp::from_micros(us), iface, *f) {
            Ok(rec) => {
                if let Err(e) = self.w.write(&rec) {
                    self.error = Some(e);
                }
            }
            Err(e) => self.error = Some(std::io::Error::other(e.to_string())),
        }
    }

    /// Flushes and moves the log into place (a reader never sees half a log).
    pub fn finish(mut self) -> Result<()> {
        if let Some(e) = self.error.take() {
            return Err(e).with_context(|| format!("writing {}", self.tmp.display()));
        }
        self.w
            .flush()
            .with_context(|| format!("writing {}", self.tmp.display()))?;
        std::fs::rename(&self.tmp, &self.path)
            .with_context(|| format!("moving the log to {}", self.path.display()))
    }
}
