//! `adins sim`: the paper's flight end to end in virtual time.

mod table;

use super::exit;
use super::files;
use crate::config::search::{FileArg, Kind};
use crate::engine::config::GatewayConfig;
use crate::nav::aid::air_data::AirAngles;
use crate::nav::model::VerticalLoop;
use crate::nav::navigator::{ErrorModel, Mode, NavigatorConfig};
use crate::nav::params::{ErrorSources, WindModelId};
use crate::review::flight::bus_log::BusLog;
use crate::rig::closed_loop::{self, Sender};
use crate::sim::experiment::{self, Progress};
use crate::sim::flight::FlightConfig;
use crate::sim::scenario::Scenario;
use crate::sim::scenario_file;
use anyhow::{Result, bail};
use std::path::PathBuf;

/// Most Monte Carlo flights one run takes: 10 000 fighter flights are ≈ 3 h on two cores.
pub const MAX_MONTE_CARLO: usize = 10_000;

#[derive(Debug, clap::Args)]
pub struct SimArgs {
    /// Scenario: a file, or a name on the search path (config/scenarios/NAME.toml).
    #[arg(long, value_name = "FILE|NAME", default_value = "fighter")]
    pub scenario: FileArg,
    /// Error-source parameters: a file, or a name on the search path (config/NAME.toml).
    #[arg(long, value_name = "FILE|NAME", default_value = "nav")]
    pub nav_config: FileArg,
    /// Mode of operation.
    #[arg(long, value_enum, default_value_t = Mode::Two)]
    pub mode: Mode,
    /// Wind model of the filter and the simulated wind.
    #[arg(long, value_enum, default_value_t = WindModelId::II)]
    pub wind_model: WindModelId,
    /// Error model of the filter (`paper` is inconsistent in manoeuvres).
    #[arg(long, value_enum, default_value_t = ErrorModel::Complete)]
    pub model: ErrorModel,
    /// Angle of attack and sideslip that resolve TAS. Through frames, the vanes reach the
    /// filter when the gateway configuration maps `adc.fields.alpha`/`beta` (the shipped ones
    /// do not, so there `measured` falls back to the lift model).
    #[arg(long, value_enum, default_value_t = AirAngles::Measured)]
    pub air_angles: AirAngles,
    /// Open loop: no resets; the filter outputs a corrected solution instead.
    #[arg(long)]
    pub open_loop: bool,
    /// Number of Monte Carlo flights (seeds S, S+1, …) for consistency statistics.
    #[arg(long, default_value_t = 0)]
    pub monte_carlo: usize,
    /// Seed of every random draw (sensor errors, wind, initial errors): the same seed flies the
    /// same flight, bit for bit; Monte Carlo flights use seeds S, S+1, ….
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Output directory.
    #[arg(long, default_value = "out/sim")]
    pub out: PathBuf,
    /// Exit 3 if the integrated solution's true horizontal error (the main flight, against
    /// the simulated truth) exceeded this at any recorded instant (m).
    #[arg(long, value_name = "M")]
    pub max_error_m: Option<f64>,
    /// Interval of states.csv rows (s): from the scenario's INS interval up.
    #[arg(long, default_value_t = 1.0)]
    pub record_interval: f64,
    /// Epoch interval of the post-flight smoother (s; 0: no smoothing).
    #[arg(long, default_value_t = 10.0)]
    pub smoother_interval: f64,
    /// Fly the navigator directly on the simulated sensors instead of through the rig, the CAN
    /// frames of the DBC catalog and the gateway engine.
    #[arg(long)]
    pub direct: bool,
    /// Gateway configuration (DBC files, signal map, tuning) for the framed flight: a file, or
    /// a name on the search path (config/NAME.toml).
    #[arg(long, value_name = "FILE|NAME", default_value = "gateway")]
    pub gateway_config: FileArg,
    /// Write the main flight's bus traffic (rig and gateway frames) as a candump -L log.
    #[arg(long)]
    pub log: Option<PathBuf>,
    /// No progress, no printed table.
    #[arg(long, short)]
    pub quiet: bool,
}

/// The gateway configuration with this run's filter choices.
fn gateway_config(args: &SimArgs, cfg: &FlightConfig, src: &ErrorSources) -> Result<GatewayConfig> {
    let mut gw = files::gateway(&args.gateway_config)?;
    let f = &mut gw.file.filter;
    f.mode = cfg.nav.mode;
    f.model = cfg.nav.model;
    f.wind_model = cfg.nav.wind_model;
    f.feedback = cfg.nav.feedback;
    f.air_angles = cfg.nav.air_angles;
    gw.file.ins.baro_damped |= cfg.nav.ins_vertical_loop.is_some();
    gw.sources = src.clone();
    Ok(gw)
}

/// FNV-1a, 64 bit: a stable hash of the run's inputs (no dependency for one checksum).
fn fnv1a(parts: &[&[u8]]) -> String {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for p in parts {
        for &b in p.iter().chain(&[0xff]) {
            h ^= u64::from(b);
            h = h.wrapping_mul(0x0000_0100_0000_01b3);
        }
    }
    format!("fnv1a64:{h:016x}")
}

fn check_limits(args: &SimArgs, scenario: &Scenario) -> Result<()> {
    let ins_dt = 1.0 / scenario.ins_rate_hz;
    if !(args.record_interval.is_finite() && args.record_interval >= ins_dt - 1e-12) {
        return Err(exit::usage(format!(
            "--record-interval {} s: must be at least the scenario's INS interval ({ins_dt} s at \
             {} Hz); nothing happens between INS cycles",
            args.record_interval, scenario.ins_rate_hz
        )));
    }
    if args.monte_carlo > MAX_MONTE_CARLO {
        return Err(exit::usage(format!(
            "--monte-carlo {}: at most {MAX_MONTE_CARLO} flights in one run (the consistency \
             bounds are already tight at 30; {} flights would fly for days)",
            args.monte_carlo, args.monte_carlo
        )));
    }
    if !(args.smoother_interval.is_finite() && args.smoother_interval >= 0.0) {
        return Err(exit::usage(
            "--smoother-interval must be a number of seconds ≥ 0 (0: no smoothing)",
        ));
    }
    if args.smoother_interval > 0.0 && args.smoother_interval < ins_dt - 1e-12 {
        return Err(exit::usage(format!(
            "--smoother-interval {} s: must be 0 (off) or at least the INS interval ({ins_dt} s)",
            args.smoother_interval
        )));
    }
    if let Some(m) = args.max_error_m
        && !(m > 0.0 && m.is_finite())
    {
        return Err(exit::usage(format!(
            "--max-error-m must be a positive number of metres, got {m}"
        )));
    }
    Ok(())
}

pub fn run(args: SimArgs) -> Result<()> {
    let (scenario_src, _) = files::read(&args.scenario, Kind::Scenario)?;
    let scenario = scenario_file::parse(&scenario_src)?;
    let src = files::nav(&args.nav_config)?;
    // Its text, for the hash of the inputs.
    let (nav_src, _) = files::read(&args.nav_config, Kind::Config)?;
    check_limits(&args, &scenario)?;
    // The framed flight closes the loop only if its wire can carry resets: a gateway
    // configuration without reset commands (standard equipment) flies open loop.
    let gw_open_loop = !args.direct && !files::gateway(&args.gateway_config)?.file.filter.feedback;
    let open_loop = args.open_loop || gw_open_loop;
    // An INS that takes no resets damps its vertical channel with baro altitude, as a standalone
    // INS does. Undamped, its altitude error grows e-fold every ~13 min with nothing to stop it,
    // and the linear error model fails within the fighter flight (7 of 8 seeds diverged).
    let ins_vertical_loop =
        open_loop.then(|| VerticalLoop::critically_damped(src.vertical_damping.time_constant_s));
    let mut cfg = FlightConfig {
        nav: NavigatorConfig {
            mode: args.mode,
            wind_model: args.wind_model,
            model: args.model,
            air_angles: args.air_angles,
            feedback: !open_loop,
            ins_vertical_loop,
            ..NavigatorConfig::default()
        },
        record_interval_s: args.record_interval,
        smoother_interval_s: (args.smoother_interval > 0.0).then_some(args.smoother_interval),
        ..FlightConfig::default()
    };
    let mut inputs = vec![scenario_src.text.into_bytes(), nav_src.text.into_bytes()];
    let options = format!(
        "mode={} model={} wind={} angles={} open={} direct={} seed={} record={} smoother={}",
        args.mode,
        args.model,
        args.wind_model,
        args.air_angles,
        args.open_loop,
        args.direct,
        args.seed,
        args.record_interval,
        args.smoother_interval
    );
    let progress = Reporter::new(args.quiet, args.monte_carlo);
    let on_progress = |p: Progress| progress.update(p);
    let exp = if args.direct {
        if args.log.is_some() {
            bail!("--log needs the framed flight (drop --direct): the direct loop has no bus");
        }
        experiment::run(
            &scenario,
            &src,
            &cfg,
            args.seed,
            args.monte_carlo,
            &on_progress,
        )
    } else {
        let gw = gateway_config(&args, &cfg, &src)?;
        for w in crate::rig::capacity::enforce(&gw, &scenario).map_err(anyhow::Error::msg)? {
            eprintln!("adins sim: warning: {w} (values beyond it saturate, counted)");
        }
        // The pure-INS analysis aligns as the gateway does.
        cfg.coarse_alignment_samples = gw.file.filter.coarse_alignment_samples;
        let cfg = &cfg;
        let (gw_src, _) = files::read(&args.gateway_config, Kind::Config)?;
        // Every file the gateway configuration reads (DBC files) changes the flight too.
        for d in &gw.file.dbc {
            inputs.push(gw_src.resolve(d).read()?.into_owned());
        }
        inputs.push(gw_src.text.into_bytes());
        let log = match &args.log {
            Some(p) => Some(std::sync::Mutex::new(BusLog::create(p, &gw)?)),
            None => None,
        };
        let mc_cfg = FlightConfig {
            smoother_interval_s: None,
            ..cfg.clone()
        };
        let flyer = |seed: u64, main: bool, p: &mut dyn FnMut(f64)| {
            let mut tap = |t: f64, who: Sender, f: &crate::can::frame::Frame| {
                if main
                    && let Some(l) = &log
                    && let Ok(mut l) = l.lock()
                {
                    l.write(t, who, f);
                }
            };
            closed_loop::fly(
                &gw,
                &scenario,
                if main { cfg } else { &mc_cfg },
                seed,
                &mut tap,
                p,
            )
            // Checked above: the engine takes this configuration.
            .flight
        };
        let exp = experiment::run_with(
            &scenario,
            &src,
            cfg,
            args.seed,
            args.monte_carlo,
            &on_progress,
            &flyer,
        );
        if let Some(l) = log {
            l.into_inner()
                .map_err(|_| anyhow::anyhow!("bus log lock poisoned"))?
                .finish()?;
        }
        exp
    };
    progress.finish();
    let mut parts: Vec<&[u8]> = inputs.iter().map(Vec::as_slice).collect();
    parts.push(options.as_bytes());
    let meta = crate::sim::report::Meta {
        scenario: scenario.name.clone(),
        mode: args.mode,
        model: args.model,
        wind_model: args.wind_model,
        air_angles: args.air_angles,
        feedback: cfg.nav.feedback,
        framed: !args.direct,
        seed: args.seed,
        config_hash: fnv1a(&parts),
    };
    let summary = crate::sim::report::summarise(meta, &exp);
    crate::review::flight::write(&args.out, &summary, &exp)?;
    if !args.quiet {
        table::print_table(&summary);
        eprintln!("wrote {}", args.out.display());
    }
    if let Some(m) = args.max_error_m {
        let worst = exp
            .main
            .records
            .iter()
            .map(|r| r.true_horizontal_m)
            .fold(0.0, |w: f64, e| {
                if w.is_nan() || e.is_nan() {
                    f64::NAN
                } else {
                    w.max(e)
                }
            });
        if worst.is_nan() || worst > m {
            return Err(exit::checks_failed(format!(
                "true horizontal error {worst:.0} m (max over the flight) is beyond \
                 --max-error-m {m} m"
            )));
        }
    }
    Ok(())
}

/// Progress on stderr: a bar on a terminal; elsewhere (CI logs) a line every few seconds with
/// the Monte Carlo run k/N and an estimate of the time left.
struct Reporter {
    bar: Option<indicatif::ProgressBar>,
    lines: bool,
    start: std::time::Instant,
    last_line: std::sync::Mutex<std::time::Instant>,
}

/// Seconds between progress lines when stderr is not a terminal.
const LINE_INTERVAL_S: f64 = 5.0;

impl Reporter {
    fn new(quiet: bool, runs: usize) -> Self {
        use std::io::IsTerminal;
        let tty = std::io::stderr().is_terminal();
        let bar = (!quiet && tty).then(|| {
            let bar = indicatif::ProgressBar::new(1000 * (1 + runs as u64));
            bar.set_style(
                indicatif::ProgressStyle::with_template(
                    "{msg} [{bar:40}] {percent}% {elapsed} (ETA {eta})",
                )
                .expect("static template"),
            );
            bar.set_message("flying");
            bar
        });
        let now = std::time::Instant::now();
        Self {
            bar,
            lines: !quiet && !tty,
            start: now,
            last_line: std::sync::Mutex::new(now),
        }
    }

    fn update(&self, p: Progress) {
        // The main flight and the Monte Carlo flights run side by side: count the main one as
        // one more flight.
        let done = p.main + p.done as f64;
        let total = 1.0 + p.runs as f64;
        if let Some(bar) = &self.bar {
            bar.set_position((done * 1000.0) as u64);
            if p.runs > 0 {
                bar.set_message(format!("Monte Carlo run {}/{}", p.done, p.runs));
            }
        }
        if !self.lines {
            return;
        }
        let Ok(mut last) = self.last_line.lock() else {
            return;
        };
        let finished = p.done == p.runs && p.main >= 1.0;
        if last.elapsed().as_secs_f64() < LINE_INTERVAL_S && !finished {
            return;
        }
        *last = std::time::Instant::now();
        let elapsed = self.start.elapsed().as_secs_f64();
        let eta = if done > 0.0 {
            elapsed * (total - done) / done
        } else {
            f64::NAN
        };
        eprintln!(
            "adins sim: main flight {:.0} %, Monte Carlo run {}/{}, {:.0} s elapsed, ETA {:.0} s",
            100.0 * p.main,
            p.done,
            p.runs,
            elapsed,
            eta
        );
    }

    fn finish(&self) {
        if let Some(bar) = &self.bar {
            bar.finish_and_clear();
        }
    }
}
