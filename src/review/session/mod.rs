//! A recorded session reviewed (`adins report`). The log is replayed through the engine exactly
//! as `adins replay` does ([`crate::review::replay::replay`]), and what the engine did is
//! written as
//!
//! - `DIR/report.html`: one self-contained page of plots (see [`figures`]);
//! - `DIR/<source>.csv` for the sources and `DIR/gateway_<group>.csv` for what the gateway
//!   sent ([`csvs`]);
//! - `DIR/summary.json`: the figures and the verdict ([`summary`]).
//!
//! With the rig's truth (written by `adins rig --truth`, [`crate::rig::truth`]) the page shows
//! the gateway's true errors against its 3σ, truth rows matched to INS cycles by source time
//! (the INS time tag: the clock a rig's truth and a daemon's log share). `docs/report.md`
//! describes the page and the files.

pub mod collect;
pub mod csvs;
pub mod figures;
pub mod html;
pub mod summary;

pub use summary::{Limits, Summary};

use crate::engine::config::GatewayConfig;
use crate::rig::truth::TruthRow;
use anyhow::{Context, Result};
use std::io::BufRead;
use std::path::Path;

/// How the summary names the review's inputs.
pub struct Names<'a> {
    pub log: &'a str,
    pub config: &'a str,
    pub truth: Option<&'a str>,
}

/// Replays `input` through a fresh engine on `cfg` (the `truth` rows matched to its INS
/// cycles) and writes `report.html`, `summary.json` and the CSV files into `out`. The summary
/// is returned: its verdict says whether the session passed the `limits`.
pub fn report<R: BufRead>(
    cfg: GatewayConfig,
    input: R,
    truth: Vec<TruthRow>,
    limits: Limits,
    names: Names<'_>,
    out: &Path,
) -> Result<Summary> {
    std::fs::create_dir_all(out).with_context(|| format!("creating {}", out.display()))?;
    let mut col = collect::Collector::new(&cfg, out, truth)?;
    let (mut counts, outcome, engine) = crate::review::replay::replay(cfg, input, &mut col)
        .with_context(|| format!("reading {}", names.log))?;
    counts.sessions = col.sessions;
    let mut files = vec!["report.html".to_string(), "summary.json".to_string()];
    for o in std::mem::take(&mut col.csv.outs) {
        files.push(o.name.clone());
        o.finish()?;
    }
    if let Some(gw) = col.gw.take() {
        for (name, _) in gw.finish()? {
            files.push(name);
        }
    }
    let s = summary::build(
        &col,
        summary::Inputs {
            log: names.log,
            config: names.config,
            truth: names.truth,
            counts,
            outcome,
            status: engine.status(),
            limits,
            files,
        },
    );
    let mut sections = vec![
        figures::navigation(&col),
        figures::measurements(&col),
        figures::resets(&col),
        figures::timeline(&col),
        figures::frames(&col, html::sources_table(&s)),
        figures::wind(&col),
        figures::latency(&col, &s.latency.note),
    ];
    if let Some(t) = figures::truth(&col) {
        sections.insert(1, t);
    }
    let page = html::page(&s, &sections)?;
    let write = |name: &str, bytes: &[u8]| -> Result<()> {
        let tmp = out.join(format!(".{name}.tmp"));
        std::fs::write(&tmp, bytes).with_context(|| format!("writing {}", tmp.display()))?;
        std::fs::rename(&tmp, out.join(name)).with_context(|| format!("moving {name} into place"))
    };
    write("report.html", page.as_bytes())?;
    write("summary.json", serde_json::to_string_pretty(&s)?.as_bytes())?;
    Ok(s)
}
