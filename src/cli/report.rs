//! `adins report LOG --out DIR`: a recorded session reviewed ([`crate::review::session`]:
//! `report.html`, `summary.json` and the CSV files). With `--truth FILE` (the rig's truth,
//! `adins rig --truth`) the page shows the gateway's true errors against its 3σ.
//!
//! Exit status 3 (everything written all the same) when a check fails: no decodable frame; the
//! engine never navigated (unless `--allow-no-nav`); a mean NIS beyond `--max-nis`; with
//! truth, a mean NEES beyond `--max-nees`, a true horizontal error beyond `--max-error-m`, or
//! no truth row matching the log. `docs/report.md` describes the page and the files.

use super::exit;
use super::files;
use crate::config::search::{FileArg, Kind};
use crate::engine::config::GatewayConfig;
use crate::review::session::{self, Limits, Names};
use anyhow::Result;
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
    let input = files::open_log(&args.log)?;
    let limits = Limits {
        max_nis: args.max_nis,
        max_nees: args.max_nees,
        max_error_m: args.max_error_m,
        allow_no_nav: args.allow_no_nav,
    };
    let log_name = args.log.display().to_string();
    let cfg_name = found.origin.to_string();
    let truth_name = args.truth.as_ref().map(|p| p.display().to_string());
    let names = Names {
        log: &log_name,
        config: &cfg_name,
        truth: truth_name.as_deref(),
    };
    let s = session::report(cfg, input, truth, limits, names, &args.out)?;
    eprintln!(
        "report: {} frames, {} INS cycles, {} reset sets; {}; wrote {}",
        s.replay.frames,
        s.final_status.counters.samples[crate::wire::Sensor::Ins],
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
