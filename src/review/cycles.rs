//! `adins decode --format csv --wide` and the report's source CSV files: one row per source
//! cycle, the gateway's own view of the sensors.
//! Columns are the fields each source maps (unmapped optional fields are left out), in SI.
//!
//! The gateway config (`config/gateway.toml`) maps each source's fields to sums of DBC
//! signals (`lat = ["INS_LAT.LAT_DATA", "INS_LAT.LATF_DATA"]`: coarse standard word plus fine
//! residual). The engine's assembler collects a source's frames into cycles; each complete
//! cycle becomes one row with every field summed and converted to SI, the unit in the column
//! header:
//!
//! `time,source,t[s],ins.lat[rad],…,adc.tas[m/s],…,flux_valve.magnetic_heading[rad],unusable`
//!
//! `time` is the log time of the frame that completed the cycle (the log's own digits), `t`
//! the cycle's sample time as the engine takes it (the time tag, or the receive time with
//! `[clock] source = "receive"`), `unusable` the fields whose words had bad parity, a wrong
//! label or a non-normal SSM (`|`-separated; `time` when the time tag itself was unusable).
//! A row fills only its own source's columns; `--source` keeps one or more sources.
//!
//! This file is the only place `adins decode` touches the engine: `GatewayConfig`, its
//! `compiled` sources, `Assembler::new`/`on_message`/`values` and `Step`.

use super::format::{push_csv_field, push_f64, push_time};
use crate::can::candump::LogRecord;
use crate::codec::{Catalog, DecodeReport};
use crate::engine::assembly::{Assembler, Step};
use crate::engine::config::GatewayConfig;
use crate::wire::Sensor;

struct SourceCols {
    key: &'static str,
    /// The mapped fields: position in the source's field list, and name.
    fields: Vec<(usize, &'static str)>,
    selected: bool,
    /// First value column of this source, after `time,source,t`.
    first: usize,
}

pub struct Wide {
    catalog: Catalog,
    header: Vec<u8>,
    sources: Vec<SourceCols>,
    asm: Vec<Assembler>,
    /// Catalog message index → (source, position in the source's message list).
    routes: Vec<Option<(usize, usize)>>,
    width: usize,
    /// Sample time of each source's last complete cycle.
    last_t: Vec<f64>,
}

impl Wide {
    /// `sources`: the `--source` keys to keep (all when empty).
    pub fn new(cfg: GatewayConfig, sources: &[String]) -> anyhow::Result<Self> {
        let mut routes = vec![None; cfg.catalog.messages().len()];
        let mut cols = Vec::new();
        let mut asm = Vec::new();
        let mut header = b"time,source,t[s]".to_vec();
        let mut width = 0;
        for (si, (sensor, src)) in cfg.compiled.iter().enumerate() {
            for (pos, m) in src.messages.iter().enumerate() {
                if let Some(r) = routes.get_mut(m.0 as usize) {
                    r.get_or_insert((si, pos));
                }
            }
            let key = sensor.key();
            let selected = sources.is_empty() || sources.iter().any(|s| s == key);
            let specs = sensor.specs();
            let fields: Vec<(usize, &'static str)> = (0..specs.len())
                .filter(|&i| src.fields.mapped(i))
                .map(|i| (i, specs[i].name))
                .collect();
            if selected {
                for &(i, name) in &fields {
                    let unit = specs[i].quantity.si_unit();
                    header.push(b',');
                    let col = if unit.is_empty() {
                        format!("{key}.{name}")
                    } else {
                        format!("{key}.{name}[{unit}]")
                    };
                    push_csv_field(&mut header, &col);
                }
            }
            let first = width;
            if selected {
                width += fields.len();
            }
            cols.push(SourceCols {
                key,
                fields,
                selected,
                first,
            });
            asm.push(Assembler::new(src));
        }
        header.extend_from_slice(b",unusable\n");
        Ok(Wide {
            catalog: cfg.catalog.clone(),
            header,
            sources: cols,
            asm,
            routes,
            width,
            last_t: vec![f64::NAN; Sensor::N],
        })
    }

    /// The field values (SI, in the source's field order) of source `si`'s last complete
    /// cycle.
    pub fn values(&self, si: usize) -> &[f64; crate::engine::assembly::MAX_FIELDS] {
        self.asm[si].values()
    }

    /// The sample time of source `si`'s last complete cycle (NaN before the first).
    pub fn last_t(&self, si: usize) -> f64 {
        self.last_t[si]
    }

    /// Source `si`'s assembly counters (incomplete cycles, orphans, repeats, tag wraps).
    pub fn counters(&self, si: usize) -> crate::engine::assembly::AssemblyCounters {
        self.asm[si].counters
    }

    pub fn catalog(&self) -> &Catalog {
        &self.catalog
    }

    pub fn header(&self, out: &mut Vec<u8>) {
        out.extend_from_slice(&self.header);
    }

    /// Feeds one decoded frame to its source's cycle; writes a row and returns true when the
    /// frame completed a cycle of a selected source.
    pub fn on_frame(
        &mut self,
        rec: &LogRecord,
        report: &DecodeReport,
        slots: &[f64],
        out: &mut Vec<u8>,
    ) -> bool {
        let Some(&Some((si, pos))) = self.routes.get(report.message as usize) else {
            return false;
        };
        let step = self.asm[si].on_message(pos, slots, report, rec.time.as_secs_f64());
        let Step::Complete { t, unusable, .. } = step else {
            return false;
        };
        self.last_t[si] = t;
        let values = self.asm[si].values();
        let src = &self.sources[si];
        if !src.selected {
            return false;
        }
        push_time(out, rec.time, false);
        out.push(b',');
        out.extend_from_slice(src.key.as_bytes());
        out.push(b',');
        if t.is_finite() {
            push_f64(out, t);
        }
        for _ in 0..src.first {
            out.push(b',');
        }
        for &(i, _) in &src.fields {
            out.push(b',');
            if values[i].is_finite() {
                push_f64(out, values[i]);
            }
        }
        for _ in src.first + src.fields.len()..self.width {
            out.push(b',');
        }
        out.push(b',');
        if unusable == u32::MAX {
            out.extend_from_slice(b"time");
        } else {
            let mut first = true;
            for &(i, name) in &src.fields {
                if unusable & (1 << i) != 0 {
                    if !first {
                        out.push(b'|');
                    }
                    first = false;
                    out.extend_from_slice(name.as_bytes());
                }
            }
        }
        out.push(b'\n');
        true
    }
}
