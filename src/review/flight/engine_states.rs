//! `states.csv` of `adins replay`: estimate, 1σ and the last fusion of every measurement, every
//! `interval` s of source time, through every engine session of the log (a restart starts the
//! rows over on its own time base).

use super::table::StateTable;
use crate::engine::Engine;
use crate::nav::navigator::Aid;
use anyhow::{Context, Result};
use std::io::{BufWriter, Write};
use std::path::Path;

pub struct EngineStates {
    w: StateTable<BufWriter<std::fs::File>>,
    interval: f64,
    next_row: f64,
    /// Restart count the rows were scheduled for.
    restarts: u64,
    /// Engine sessions the rows covered so far.
    pub sessions: u64,
}

impl EngineStates {
    pub fn create(path: &Path, interval: f64) -> Result<Self> {
        let f = std::fs::File::create(path).with_context(|| format!("{}", path.display()))?;
        let mut tail = Vec::new();
        for a in Aid::ALL {
            for col in [
                "innovation",
                "innovation_variance",
                "test_ratio",
                "rejected",
            ] {
                tail.push(format!("{}_{col}", a.name()));
            }
        }
        tail.push("phase".into());
        let w = StateTable::new(
            BufWriter::new(f),
            &["t_s", "session"],
            &["est", "sigma"],
            tail,
        )?;
        Ok(Self {
            w,
            interval,
            next_row: f64::NEG_INFINITY,
            restarts: 0,
            sessions: 0,
        })
    }

    /// A row, if the engine navigates and the interval since the last row has passed.
    pub fn row(&mut self, e: &Engine) -> Result<()> {
        let c = e.counters();
        if c.samples[crate::wire::Sensor::Ins] == 0 {
            return Ok(());
        }
        if c.restarts != self.restarts {
            self.restarts = c.restarts;
            self.next_row = f64::NEG_INFINITY;
        }
        let now = e.now().secs();
        if now < self.next_row {
            return Ok(());
        }
        if !self.next_row.is_finite() {
            self.sessions += 1;
        }
        self.next_row = if self.next_row.is_finite() {
            self.next_row + self.interval
        } else {
            now + self.interval
        };
        let nav = e.navigator();
        self.w.cell(format!("{now:.6}"));
        self.w.cell(self.sessions.to_string());
        self.w.values(nav.estimate().iter().copied());
        self.w
            .values(nav.covariance().diagonal().iter().map(|v| v.sqrt()));
        for a in Aid::ALL {
            let s = nav.status(a);
            self.w
                .values([s.innovation, s.innovation_variance, s.test_ratio]);
            self.w.cell(u8::from(s.rejected).to_string());
        }
        self.w.cell(e.phase().name().to_string());
        self.w.end_row()?;
        Ok(())
    }

    pub fn finish(self) -> Result<()> {
        let mut inner = self
            .w
            .into_inner()
            .map_err(|e| anyhow::anyhow!("states.csv: {e}"))?;
        inner.flush()?;
        Ok(())
    }
}
