//! The report's CSV files: one per source the gateway reads (`ins.csv`, `adc.csv`,
//! `flux_valve.csv`: `adins decode --format csv --wide --source NAME`'s rows, the engine's own
//! assembler summing coarse and fine words into SI fields) and one per output and command
//! group the gateway sent in the replay (`gateway_nav.csv`, `gateway_wind.csv`,
//! `gateway_sigma.csv`, `gateway_status.csv`, `gateway_reset.csv`, `gateway_drift.csv`):
//! `time[s]` (the receive time of the frame's cause, as the replay stamps it) then one column
//! per mapped field, `GROUP.FIELD[unit]`, the sum of its signals in SI (a field carried whole
//! in every frame, like a reset set's sequence number, is read once).

use crate::can::candump::LogRecord;
use crate::can::frame::Frame;
use crate::codec::Catalog;
use crate::engine::RxTime;
use crate::engine::config::GatewayConfig;
use crate::review::cycles::Wide;
use crate::review::format::{push_csv_field, push_f64};
use crate::wire::Sensor;
use crate::wire::{Combine, CompiledGroup, Group};
use anyhow::{Context, Result};
use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

/// A CSV file written through a buffer, moved into place at the end.
pub struct Out {
    pub name: String,
    tmp: PathBuf,
    path: PathBuf,
    w: BufWriter<File>,
    pub rows: u64,
}

impl Out {
    pub fn create(dir: &Path, name: &str) -> Result<Self> {
        let tmp = dir.join(format!(".{name}.tmp"));
        let f = File::create(&tmp).with_context(|| format!("creating {}", tmp.display()))?;
        Ok(Out {
            name: name.into(),
            path: dir.join(name),
            tmp,
            w: BufWriter::with_capacity(1 << 16, f),
            rows: 0,
        })
    }

    fn write(&mut self, b: &[u8]) -> Result<()> {
        self.w
            .write_all(b)
            .with_context(|| format!("writing {}", self.tmp.display()))
    }

    pub fn finish(mut self) -> Result<()> {
        self.w
            .flush()
            .with_context(|| format!("writing {}", self.tmp.display()))?;
        std::fs::rename(&self.tmp, &self.path)
            .with_context(|| format!("moving {} into place", self.path.display()))
    }
}

/// The three source files, by the decode `--wide` code.
pub struct SourceCsvs {
    pub wide: Vec<Wide>,
    pub outs: Vec<Out>,
    buf: Vec<u8>,
}

impl SourceCsvs {
    pub fn create(cfg: &GatewayConfig, dir: &Path) -> Result<Self> {
        let mut wide = Vec::new();
        let mut outs = Vec::new();
        let mut buf = Vec::new();
        for s in Sensor::ALL {
            let w = Wide::new(cfg.clone(), &[s.key().to_string()])?;
            let mut o = Out::create(dir, &format!("{}.csv", s.key()))?;
            buf.clear();
            w.header(&mut buf);
            o.write(&buf)?;
            wide.push(w);
            outs.push(o);
        }
        Ok(SourceCsvs {
            wide,
            outs,
            buf: Vec::with_capacity(1 << 12),
        })
    }

    /// A decoded frame of source `si`; true when it completed a cycle (a row).
    pub fn on_frame(
        &mut self,
        si: usize,
        rec: &LogRecord,
        report: &crate::codec::DecodeReport,
        slots: &[f64],
    ) -> Result<bool> {
        self.buf.clear();
        let row = self.wide[si].on_frame(rec, report, slots, &mut self.buf);
        if row {
            let o = &mut self.outs[si];
            o.rows += 1;
            o.write(&self.buf)?;
        }
        Ok(row)
    }
}

/// One output or command group's rows.
struct GroupCsv {
    group: CompiledGroup,
    out: Out,
    /// Value (SI) of each term of each field, NaN until its frame came.
    vals: Vec<Vec<f64>>,
    seen: u32,
    stamp: f64,
}

/// The gateway's sent frames, one file per output and command group.
pub struct GatewayCsvs {
    catalog: Catalog,
    groups: Vec<GroupCsv>,
    /// Catalog message index → the group holding it.
    route: Vec<Option<usize>>,
    slots: Vec<f64>,
    buf: Vec<u8>,
}

fn group_name(g: Group) -> &'static str {
    match g {
        Group::Sensor(_) => "source",
        _ => g.name(),
    }
}

impl GatewayCsvs {
    pub fn create(cfg: &GatewayConfig, dir: &Path) -> Result<Self> {
        let mut route = vec![None; cfg.catalog.messages().len()];
        let mut groups = Vec::new();
        for g in cfg.outputs.iter().chain(&cfg.commands) {
            if g.is_empty() {
                continue;
            }
            let key = group_name(g.group);
            let mut out = Out::create(dir, &format!("gateway_{key}.csv"))?;
            let mut h = b"time[s]".to_vec();
            let specs = g.group.specs();
            for (i, s) in specs.iter().enumerate() {
                if !g.mapped(i) {
                    continue;
                }
                let unit = s.quantity.si_unit();
                h.push(b',');
                let col = if unit.is_empty() {
                    format!("{key}.{}", s.name)
                } else {
                    format!("{key}.{}[{unit}]", s.name)
                };
                push_csv_field(&mut h, &col);
            }
            h.push(b'\n');
            out.write(&h)?;
            for m in &g.messages {
                if let Some(r) = route.get_mut(m.0 as usize) {
                    r.get_or_insert(groups.len());
                }
            }
            groups.push(GroupCsv {
                vals: g.fields.iter().map(|t| vec![f64::NAN; t.len()]).collect(),
                group: g.clone(),
                out,
                seen: 0,
                stamp: f64::NAN,
            });
        }
        Ok(GatewayCsvs {
            catalog: cfg.catalog.clone(),
            groups,
            route,
            slots: vec![0.0; cfg.catalog.max_signals()],
            buf: Vec::with_capacity(1 << 10),
        })
    }

    /// A frame the gateway sent at `t`.
    pub fn on_sent(&mut self, t: RxTime, f: &Frame) -> Result<()> {
        let Ok(report) = self.catalog.decode(f, &mut self.slots) else {
            return Ok(());
        };
        let m = report.message as usize;
        let Some(Some(gi)) = self.route.get(m).copied() else {
            return Ok(());
        };
        let pos = self.groups[gi]
            .group
            .messages
            .iter()
            .position(|x| x.0 as usize == m)
            .unwrap_or(0);
        let bit = 1u32 << pos;
        let g = &self.groups[gi];
        if g.seen != 0 && (g.seen & bit != 0 || g.stamp != t.secs()) {
            self.flush(gi)?;
        }
        let g = &mut self.groups[gi];
        g.stamp = t.secs();
        g.seen |= bit;
        for (fi, terms) in g.group.fields.iter().enumerate() {
            for (k, term) in terms.iter().enumerate() {
                if term.message.0 as usize == m {
                    g.vals[fi][k] = term.si(self.slots[term.slot]);
                }
            }
        }
        if g.seen.count_ones() as usize == g.group.messages.len() {
            self.flush(gi)?;
        }
        Ok(())
    }

    fn flush(&mut self, gi: usize) -> Result<()> {
        let g = &mut self.groups[gi];
        if g.seen == 0 {
            return Ok(());
        }
        let b = &mut self.buf;
        b.clear();
        b.extend_from_slice(format!("{:.6}", g.stamp).as_bytes());
        let specs = g.group.group.specs();
        for (fi, vals) in g.vals.iter_mut().enumerate() {
            if vals.is_empty() {
                continue;
            }
            b.push(b',');
            let v = match specs[fi].combine {
                Combine::Sum => vals.iter().sum::<f64>(),
                Combine::Each => vals
                    .iter()
                    .copied()
                    .find(|v| v.is_finite())
                    .unwrap_or(f64::NAN),
            };
            if v.is_finite() {
                push_f64(b, v);
            }
            vals.fill(f64::NAN);
        }
        b.push(b'\n');
        g.seen = 0;
        g.out.rows += 1;
        g.out.write(b)
    }

    /// Flushes the groups and moves the files into place; their names and rows.
    pub fn finish(mut self) -> Result<Vec<(String, u64)>> {
        for gi in 0..self.groups.len() {
            self.flush(gi)?;
        }
        let mut names = Vec::new();
        for g in self.groups {
            names.push((g.out.name.clone(), g.out.rows));
            g.out.finish()?;
        }
        Ok(names)
    }
}
