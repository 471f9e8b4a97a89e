//! `adins report LOG --out DIR`: a recorded session reviewed. The log is replayed through the
//! engine exactly as `adins replay` does ([`crate::review::replay::replay`]), and what the
//! engine did is written as
//!
//! - `DIR/report.html`: one self-contained page of plots (see [`figures`]);
//! - `DIR/<source>.csv` for the sources and `DIR/gateway_<group>.csv` for what the gateway
//!   sent ([`csvs`]);
//! - `DIR/summary.json`: the figures and the verdict ([`summary`]).
//!
//! With `--truth FILE` (written by `adins rig --truth`, [`crate::rig::truth`]) the page shows
//! the gateway's true errors against its 3σ, truth rows matched to INS cycles by source time
//! (the INS time tag: the clock a rig's truth and a daemon's log share).
//!
//! Exit status 3 (everything written all the same) when a check fails: no decodable frame; the
//! engine never navigated (unless `--allow-no-nav`); a mean NIS beyond `--max-nis`; with
//! truth, a mean NEES beyond `--max-nees`, a true horizontal error beyond `--max-error-m`, or
//! no truth row matching the log. `docs/report.md` describes the page and the files.

mod collect;
mod csvs;
mod figures;
mod html;
mod plot;
mod summary;

use super::exit;
use super::files;
use super::replay::open_log;
use crate::config::search::{FileArg, Kind};
use crate::engine::config::GatewayConfig;
use anyhow::{Context, Result};
use std::path::PathBuf;

#[derive(Debug, clap::Args)]
pub struct ReportArgs {
    /// candump -L log (`-` for stdin): a daemon's --record, candump beside it, a sim log.
    pub log: PathBuf,
    /// Gateway configuration (the one the session ran with): a file, or a name on the search
    /// path (config/NAME.toml).
    #[arg(long, value_name = "FILE|NAME", default_value = "gateway")]
    pub config: FileArg,
    /// Output directory (report.html, summary.json, the CSV files).
    #[arg(long, default_value = "out/report")]
    pub out: PathBuf,
    /// The rig's truth (`adins rig --truth FILE`): true errors, NEES.
    #[arg(long, value_name = "FILE")]
    pub truth: Option<PathBuf>,
    /// Exit 3 if the mean NIS of any measurement is beyond X (1 for a consistent filter).
    #[arg(long, value_name = "X")]
    pub max_nis: Option<f64>,
    /// Exit 3 if the mean NEES of horizontal velocity and position (4 dof) is beyond X
    /// (needs --truth).
    #[arg(long, value_name = "X")]
    pub max_nees: Option<f64>,
    /// Exit 3 if the true horizontal error of the corrected solution is beyond M metres at
    /// any truth instant (needs --truth).
    #[arg(long, value_name = "M")]
    pub max_error_m: Option<f64>,
    /// Exit 0 even if the engine never navigated; a log without a decodable frame still
    /// exits 3.
    #[arg(long)]
    pub allow_no_nav: bool,
}

fn positive(flag: &str, v: Option<f64>) -> Result<()> {
    match v {
        Some(x) if !(x > 0.0 && x.is_finite()) => Err(exit::usage(format!(
            "{flag} must be a positive number, got {x}"
        ))),
        _ => Ok(()),
    }
}

pub fn run(args: ReportArgs) -> Result<std::process::ExitCode> {
    positive("--max-nis", args.max_nis)?;
    positive("--max-nees", args.max_nees)?;
    positive("--max-error-m", args.max_error_m)?;
    if args.truth.is_none() {
        for (flag, v) in [
            ("--max-nees", args.max_nees),
            ("--max-error-m", args.max_error_m),
        ] {
            if v.is_some() {
                return Err(exit::usage(format!("{flag} needs --truth FILE")));
            }
        }
    }
    let (source, found) = files::read(&args.config, Kind::Config)?;
    let cfg = GatewayConfig::from_source(source)?;
    let truth = match &args.truth {
        Some(p) => crate::rig::truth::read(p)?,
        None => Vec::new(),
    };
    let input = open_log(&args.log)?;
    std::fs::create_dir_all(&args.out)
        .with_context(|| format!("creating {}", args.out.display()))?;
    let mut col = collect::Collector::new(&cfg, &args.out, truth)?;
    let (mut counts, outcome, engine) = crate::review::replay::replay(cfg, input, &mut col)
        .with_context(|| format!("reading {}", args.log.display()))?;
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
    let limits = summary::Limits {
        max_nis: args.max_nis,
        max_nees: args.max_nees,
        max_error_m: args.max_error_m,
        allow_no_nav: args.allow_no_nav,
    };
    let log_name = args.log.display().to_string();
    let cfg_name = found.origin.to_string();
    let truth_name = args.truth.as_ref().map(|p| p.display().to_string());
    let s = summary::build(
        &col,
        summary::Inputs {
            log: &log_name,
            config: &cfg_name,
            truth: truth_name.as_deref(),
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
        let tmp = args.out.join(format!(".{name}.tmp"));
        std::fs::write(&tmp, bytes).with_context(|| format!("writing {}", tmp.display()))?;
        std::fs::rename(&tmp, args.out.join(name))
            .with_context(|| format!("moving {name} into place"))
    };
    write("report.html", page.as_bytes())?;
    write("summary.json", serde_json::to_string_pretty(&s)?.as_bytes())?;
    eprintln!(
        "report: {} frames, {} INS cycles, {} reset sets; {}; wrote {}",
        s.replay.frames,
        s.final_status.counters.ins_cycles,
        s.resets.sets_sent,
        if s.verdict.pass {
            "PASS".to_string()
        } else {
            format!("FAIL: {}", s.verdict.failed.join(", "))
        },
        args.out.join("report.html").display()
    );
    if !s.verdict.pass {
        let why: Vec<String> = s
            .checks
            .iter()
            .filter(|c| !c.passed)
            .map(|c| format!("{} ({})", c.name, c.detail))
            .collect();
        return Err(exit::checks_failed(format!(
            "{}: failed checks: {}",
            args.log.display(),
            why.join("; ")
        )));
    }
    Ok(std::process::ExitCode::SUCCESS)
}
