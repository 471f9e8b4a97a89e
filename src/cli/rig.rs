//! `adins rig`: the simulated aircraft on SocketCAN ([`crate::driver::rig`]). The rig's devices
//! publish their frames on their buses at the scenario's rates, in real time or N× faster (the
//! time tags carry virtual time), and the reset commands the gateway sends are applied to the
//! simulated INS, which acknowledges them: the loop closes over CAN. On exit it prints the true
//! navigation error summary, and writes it as JSON with `--summary-json`; `--truth FILE`
//! writes the truth at 1 Hz for `adins report` ([`crate::rig::truth`]). With `--max-error-m M`
//! it exits 3 when the INS's true horizontal error went beyond M at any 1 s instant of the
//! flight (the maximum over the flight: a suite wants the loop bounded throughout, not only
//! where it happens to end).

use super::exit;
use super::files;
use crate::config::search::FileArg;
use crate::driver::control;
use crate::driver::rig::{self, RigBuses, RigDrive};
use crate::nav::params::WindModelId;
use crate::rig::truth::TruthWriter;
use crate::rig::{Rig, RigOptions};
use anyhow::{Context, Result, bail};
use std::path::PathBuf;

#[derive(Debug, clap::Args)]
pub struct RigArgs {
    /// Gateway configuration (DBC files and the buses of each device): a file, or a name on
    /// the search path (config/NAME.toml).
    #[arg(long, value_name = "FILE|NAME", default_value = "gateway")]
    pub config: FileArg,
    /// Scenario to fly: a file, or a name on the search path (config/scenarios/NAME.toml).
    #[arg(long, value_name = "FILE|NAME", default_value = "short")]
    pub scenario: FileArg,
    /// Speed-up over real time (1 = real time); 0 = as fast as the bus takes it.
    #[arg(long, default_value_t = 1.0)]
    pub speed: f64,
    /// Seed of every random draw (sensor errors, wind, initial errors): the same seed flies the
    /// same flight.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Wind model of the simulated wind.
    #[arg(long, value_enum, default_value_t = WindModelId::II)]
    pub wind_model: WindModelId,
    /// Fault injection: the INS ignores reset commands and never acknowledges.
    #[arg(long)]
    pub no_ack: bool,
    /// Fault injection: the INS publishes nothing from START for DURATION s of virtual time
    /// (`inf`: for good). Repeatable.
    #[arg(long, value_name = "START:DURATION", value_parser = parse_gap)]
    pub ins_gap: Vec<(f64, f64)>,
    /// The devices' time tags start at this many seconds (as if powered up that long before
    /// the flight), e.g. just before the tag's rollover at 524288 s.
    #[arg(long, value_name = "SECONDS", default_value_t = 0.0)]
    pub tag_start: f64,
    /// Stop after this much virtual time (s).
    #[arg(long)]
    pub duration: Option<f64>,
    /// Seconds to keep listening after the last frame, for the gateway's last commands.
    #[arg(long, default_value_t = 0.5)]
    pub linger: f64,
    /// Put every device and listen for commands on this one interface (overrides the config's
    /// `[bus]`).
    #[arg(long, value_name = "NAME")]
    pub bus: Option<String>,
    /// Write the summary (and the 1 Hz truth history) as JSON.
    #[arg(long)]
    pub summary_json: Option<PathBuf>,
    /// Write the truth (position, velocity, attitude, misalignment, drifts, wind) as CSV at
    /// 1 Hz of virtual time, for `adins report LOG --truth FILE` (format: docs/report.md).
    #[arg(long, value_name = "FILE")]
    pub truth: Option<PathBuf>,
    /// Exit 3 if the INS's true horizontal error exceeded this at any 1 s instant of the
    /// flight (m).
    #[arg(long, value_name = "M")]
    pub max_error_m: Option<f64>,
}

pub fn run(args: RigArgs) -> Result<std::process::ExitCode> {
    if let Some(m) = args.max_error_m
        && !(m > 0.0 && m.is_finite())
    {
        return Err(exit::usage(format!(
            "--max-error-m must be a positive number of metres, got {m}"
        )));
    }
    if !(args.tag_start >= 0.0 && args.tag_start.is_finite()) {
        bail!(
            "--tag-start must be a number of seconds ≥ 0, got {}",
            args.tag_start
        );
    }
    if !(args.speed >= 0.0 && args.speed.is_finite()) {
        bail!(
            "--speed must be ≥ 0 (0: as fast as possible), got {}",
            args.speed
        );
    }
    let mut cfg = files::gateway(&args.config)?;
    if let Some(b) = &args.bus {
        let bus = &mut cfg.file.bus;
        for name in [&mut bus.ins, &mut bus.adc, &mut bus.flux_valve, &mut bus.tx] {
            name.clone_from(b);
        }
    }
    let scenario = files::scenario(&args.scenario)?;
    let opts = RigOptions {
        seed: args.seed,
        wind_model: args.wind_model,
        acknowledge: !args.no_ack,
        ins_silent: args.ins_gap.clone(),
        tag_start_s: args.tag_start,
        ..RigOptions::default()
    };
    for w in crate::rig::capacity::enforce(&cfg, &scenario).map_err(anyhow::Error::msg)? {
        tracing::warn!("{w} (values beyond it saturate, counted)");
    }
    let mut rig = Rig::new(&cfg, &scenario, opts);
    if let Some(p) = &args.truth {
        let w = TruthWriter::create(p, 1.0).with_context(|| format!("creating {}", p.display()))?;
        rig.write_truth(w);
    }
    let bus = &cfg.file.bus;
    let buses = RigBuses {
        devices: crate::wire::PerSensor::from_fn(|s| bus.sensor(s).to_string()),
        commands: bus.tx.clone(),
    };
    let drive = RigDrive {
        speed: args.speed,
        duration: args.duration,
        linger: args.linger,
    };
    let rt = tokio::runtime::Builder::new_current_thread()
        .enable_all()
        .build()
        .context("tokio runtime")?;
    tracing::info!(scenario = %args.scenario, speed = args.speed, devices = %buses.devices.iter().map(|(s, b)| format!("{}={b}", s.key())).collect::<Vec<_>>().join(" "), commands = %buses.commands, "rig started");
    let n =
        rt.block_on(async { rig::serve(&mut rig, &buses, &drive, control::signals()?).await })?;
    let s = rig.summary();
    println!(
        "rig: {:.1} s flown in {:.1} s; {} frames sent ({} send errors); {} commands received, {} reset sets applied (last sequence {}); true horizontal error {:.0} m at the end (max {:.0} m), pure INS {:.0} m",
        n.virtual_s,
        n.wall_s,
        n.frames_sent.values().sum::<u64>(),
        n.send_errors,
        s.commands_received,
        s.resets_applied,
        s.last_applied_seq,
        s.final_true_horizontal_error_m,
        s.max_true_horizontal_error_m,
        s.final_pure_ins_true_horizontal_error_m
    );
    if let Some(p) = &args.summary_json {
        let json = serde_json::json!({ "rig": s, "driver": n });
        std::fs::write(p, serde_json::to_string_pretty(&json)?)
            .with_context(|| format!("writing {}", p.display()))?;
    }
    if let (Some(w), Some(p)) = (rig.take_truth(), &args.truth) {
        w.finish()
            .with_context(|| format!("writing {}", p.display()))?;
    }
    if let Some(m) = args.max_error_m
        && (s.max_true_horizontal_error_m.is_nan() || s.max_true_horizontal_error_m > m)
    {
        return Err(exit::checks_failed(format!(
            "true horizontal error {:.0} m (max over the flight) is beyond --max-error-m {m} m",
            s.max_true_horizontal_error_m
        )));
    }
    Ok(std::process::ExitCode::SUCCESS)
}

/// `START:DURATION` (s) as the window `[START, START + DURATION)`.
fn parse_gap(s: &str) -> Result<(f64, f64), String> {
    let (a, d) = s
        .split_once(':')
        .ok_or_else(|| format!("{s:?}: expected START:DURATION (seconds)"))?;
    let num = |x: &str| x.trim().parse::<f64>().map_err(|e| format!("{x:?}: {e}"));
    let (a, d) = (num(a)?, num(d)?);
    if !(a.is_finite() && a >= 0.0 && d > 0.0) {
        return Err(format!(
            "{s:?}: START must be ≥ 0 and DURATION > 0 (inf for good)"
        ));
    }
    Ok((a, a + d))
}
