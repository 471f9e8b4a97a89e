//! The one writer of the state tables: `states.csv` of `adins sim` and of `adins replay`, and
//! `smoothed.csv` of both. A table is a few leading columns, then the N states of each kind
//! (`{kind}_{state}_{unit}`, a `/` in the unit written `per`), then trailing columns; state
//! values are written as `{:e}`, which reads back to the same f64.

use crate::nav::state::{N, NAMES, UNITS};
use std::io::Write;

/// The header of the N state columns of `kind`: `est_phi_x_rad`, `sigma_v_e_mpers`, ….
pub fn state_columns(kind: &str) -> impl Iterator<Item = String> + '_ {
    (0..N).map(move |i| format!("{kind}_{}_{}", NAMES[i], UNITS[i].replace('/', "per")))
}

/// A CSV table of state columns, written row by row.
pub struct StateTable<W: Write> {
    w: csv::Writer<W>,
    row: Vec<String>,
}

impl<W: Write> StateTable<W> {
    /// Writes the header: `lead`, the state columns of every kind in `kinds`, then `tail`.
    pub fn new(
        out: W,
        lead: &[&str],
        kinds: &[&str],
        tail: impl IntoIterator<Item = String>,
    ) -> csv::Result<Self> {
        let mut w = csv::Writer::from_writer(out);
        let mut header: Vec<String> = lead.iter().map(|s| s.to_string()).collect();
        for kind in kinds {
            header.extend(state_columns(kind));
        }
        header.extend(tail);
        w.write_record(&header)?;
        Ok(Self {
            row: Vec::with_capacity(header.len()),
            w,
        })
    }

    /// Appends a cell, already formatted, to the row being written.
    pub fn cell(&mut self, s: String) {
        self.row.push(s);
    }

    /// Appends values (states, or any vector of them) as `{:e}`.
    pub fn values(&mut self, v: impl IntoIterator<Item = f64>) {
        self.row.extend(v.into_iter().map(|x| format!("{x:e}")));
    }

    /// Writes the row and starts the next one.
    pub fn end_row(&mut self) -> csv::Result<()> {
        self.w.write_record(&self.row)?;
        self.row.clear();
        Ok(())
    }

    /// The output, flushed of the table's buffer.
    pub fn into_inner(self) -> std::io::Result<W> {
        self.w.into_inner().map_err(|e| e.into_error())
    }
}
