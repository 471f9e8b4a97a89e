//! `config/gateway.toml`: parsing, validation, and compilation against the DBC catalog. Every
//! error names the file, the key, its line and the reason ([`ConfigError`]); a mapped signal
//! missing from the DBC is refused here, at start-up.

use crate::codec::catalog::{Catalog, MsgIndex};
use crate::codec::units::Quantity;
use crate::config::{ConfigSource, Invalid, Origin, positive};
use crate::nav::aid::air_data::AirAngles;
use crate::nav::navigator::{ErrorModel, Mode};
use crate::nav::params::{ErrorSources, WindModelId};
use crate::wire::compile::Required;
use crate::wire::{self, Command, CompiledGroup, CompiledSource, Group, Output, PerSensor, Sensor};
use serde::Deserialize;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

pub use crate::config::ConfigError;

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GatewayFile {
    pub dbc: Vec<PathBuf>,
    pub nav_config: PathBuf,
    pub bus: Bus,
    pub clock: Clock,
    pub filter: Filter,
    pub resets: Resets,
    pub limits: Limits,
    pub outputs: Outputs,
    /// What the gateway sends the INS (needed when `filter.feedback = true`).
    #[serde(default)]
    pub commands: Commands,
    pub ins: SourceFile,
    pub adc: SourceFile,
    pub flux_valve: SourceFile,
}

impl GatewayFile {
    /// The table of sensor `s` (`[ins]`, `[adc]`, `[flux_valve]`).
    pub fn sensor(&self, s: Sensor) -> &SourceFile {
        match s {
            Sensor::Ins => &self.ins,
            Sensor::Adc => &self.adc,
            Sensor::FluxValve => &self.flux_valve,
        }
    }
}

/// Where the daemon and the rig meet the CAN buses (drivers only; the engine never reads it).
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Bus {
    /// Interfaces the gateway listens on (e.g. air data on vcan0, INS on vcan1).
    pub rx: Vec<String>,
    /// Interface the gateway's frames go out on (the INS's bus: resets must reach it).
    pub tx: String,
    /// Interface of each rig source: INS, ADC and flux valve frames.
    pub ins: String,
    pub adc: String,
    pub flux_valve: String,
}

impl Bus {
    /// The interface the rig's device for sensor `s` sends on (`bus.<sensor>`).
    pub fn sensor(&self, s: Sensor) -> &str {
        match s {
            Sensor::Ins => &self.ins,
            Sensor::Adc => &self.adc,
            Sensor::FluxValve => &self.flux_valve,
        }
    }
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Clock {
    pub source: ClockSource,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ClockSource {
    TimeTag,
    Receive,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Filter {
    /// `1` or `2` (an integer, as the paper numbers them).
    pub mode: Mode,
    pub model: ErrorModel,
    pub wind_model: WindModelId,
    pub feedback: bool,
    pub reset_interval_s: f64,
    pub gate_sigma: f64,
    pub adc_interval_s: f64,
    pub flux_valve_interval_s: f64,
    pub coarse_alignment_samples: u32,
    /// What resolves TAS: the ADC's vanes when `adc.fields.alpha`/`beta` are mapped and their
    /// words usable, else the lift model (`measured`); the lift model always (`lift-model`);
    /// neither, the nose along the air velocity (`ignored`, the paper's resolution).
    #[serde(default = "measured")]
    pub air_angles: AirAngles,
}

fn measured() -> AirAngles {
    AirAngles::Measured
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Resets {
    pub ack_timeout_s: f64,
    pub max_retries: u32,
    pub probe_interval_s: f64,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Limits {
    pub velocity_mps: f64,
    pub attitude_deg: f64,
    pub position_m: f64,
    pub altitude_m: f64,
    pub drift_deg_h: f64,
}

/// A group's `field = ["MESSAGE.SIGNAL", …]` table.
pub type FieldMap = BTreeMap<String, Vec<String>>;

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Outputs {
    pub nav_rate_hz: f64,
    pub wind_rate_hz: f64,
    pub sigma_rate_hz: f64,
    pub status_rate_hz: f64,
    /// Each output's fields; an output not mapped is not sent.
    #[serde(default)]
    pub nav: FieldMap,
    #[serde(default)]
    pub wind: FieldMap,
    #[serde(default)]
    pub sigma: FieldMap,
    #[serde(default)]
    pub status: FieldMap,
}

impl Outputs {
    /// How often output `o` is sent (`outputs.<name>_rate_hz`).
    pub fn rate_hz(&self, o: Output) -> f64 {
        match o {
            Output::Nav => self.nav_rate_hz,
            Output::Wind => self.wind_rate_hz,
            Output::Sigma => self.sigma_rate_hz,
            Output::Status => self.status_rate_hz,
        }
    }

    /// The fields of output `o` (`[outputs.<name>]`).
    pub fn map(&self, o: Output) -> &FieldMap {
        match o {
            Output::Nav => &self.nav,
            Output::Wind => &self.wind,
            Output::Sigma => &self.sigma,
            Output::Status => &self.status,
        }
    }
}

#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Commands {
    /// The reset set: nine components and the sequence number every frame of the set carries.
    #[serde(default)]
    pub reset: FieldMap,
    /// Gyro drift compensation (absolute).
    #[serde(default)]
    pub drift: FieldMap,
}

impl Commands {
    /// The fields of command `c` (`[commands.<name>]`).
    pub fn map(&self, c: Command) -> &FieldMap {
        match c {
            Command::Reset => &self.reset,
            Command::Drift => &self.drift,
        }
    }
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SourceFile {
    pub timeout_s: f64,
    /// Signals whose sum is the sample time (needed with `clock.source = "time_tag"`).
    #[serde(default)]
    pub time: Vec<String>,
    pub fields: FieldMap,
    /// Signals that repeat a field at another resolution (a standard word beside a fine one):
    /// devices send them; the gateway does not need them.
    #[serde(default)]
    pub copies: FieldMap,
    /// The message that ends a cycle (for sources without a time tag whose messages come at
    /// different rates: fields of slower messages are held).
    pub end: Option<String>,
    /// A cycle also ends at the first frame this long after it began (s).
    pub period_s: Option<f64>,
    /// The device's transmit period (ms) per message, where it is not the DBC's
    /// `GenMsgCycleTime`.
    #[serde(default)]
    pub cycle_ms: BTreeMap<String, u64>,
    /// INS only: it damps its own vertical channel with baro altitude, as a standalone IRS
    /// does (`nav.toml` [vertical_damping]): the gateway's error model carries that loop, and
    /// the simulated INS does it too.
    #[serde(default)]
    pub baro_damped: bool,
}

/// The validated configuration, resolved against the catalog.
#[derive(Debug, Clone)]
pub struct GatewayConfig {
    /// The file's text and origin, kept to locate errors found later (e.g. by the engine).
    pub source: ConfigSource,
    pub file: GatewayFile,
    pub sources: ErrorSources,
    pub catalog: Catalog,
    pub compiled: PerSensor<CompiledSource>,
    /// Outputs in [`Output::ALL`] order (empty groups are not sent).
    pub outputs: [CompiledGroup; Output::N],
    /// Commands in [`Command::ALL`] order: the reset set and the drift compensation (empty in
    /// open loop).
    pub commands: [CompiledGroup; Command::N],
}

impl GatewayConfig {
    /// Reads, validates and compiles a gateway configuration file.
    pub fn load(path: &Path) -> Result<Self, ConfigError> {
        Self::from_source(ConfigSource::read(path)?)
    }

    /// Validates and compiles a gateway configuration; the DBC files and `nav_config` it names
    /// are read relative to its origin's directory.
    pub fn from_source(source: ConfigSource) -> Result<Self, ConfigError> {
        let src = &source;
        let file: GatewayFile = src.parse()?;
        validate(&file).map_err(|e| src.invalid(e))?;
        // The DBC files and the nav config are in this file's tree (on disk, or built in).
        let dbcs: Vec<Origin> = file.dbc.iter().map(|p| src.resolve(p)).collect();
        let catalog = crate::config::catalog(&dbcs).map_err(|e| src.error("dbc", e.to_string()))?;
        // A nav config that cannot be read is this file's error (its `nav_config` key); one
        // that is wrong inside is that file's, with its own key and line.
        let nav = ConfigSource::load(&src.resolve(&file.nav_config))
            .map_err(|e| src.error("nav_config", format!("{}: {}", e.file, e.reason)))?;
        let sources = ErrorSources::from_source(&nav)?;
        let fb = file.filter.feedback;
        let compiled = try_per_sensor(|s| {
            compile_source(&catalog, s, file.sensor(s), &file.clock, fb).map_err(|e| src.invalid(e))
        })?;
        let out = |g: Group, m: &FieldMap| {
            wire::compile::group(&catalog, g, g.key(), m, Required::ByNeed { feedback: fb })
                .map_err(|e| src.invalid(e))
        };
        let outputs = try_array(Output::ALL, |o| out(Group::Output(o), file.outputs.map(o)))?;
        let commands = try_array(Command::ALL, |c| {
            out(Group::Command(c), file.commands.map(c))
        })?;
        let cfg = Self {
            source,
            file,
            sources,
            catalog,
            compiled,
            outputs,
            commands,
        };
        cfg.check_roles()?;
        Ok(cfg)
    }

    /// The INS's own baro damping of its vertical channel, if the configuration says it has one.
    pub fn ins_vertical_loop(&self) -> Option<crate::nav::model::VerticalLoop> {
        self.file.ins.baro_damped.then(|| {
            crate::nav::model::VerticalLoop::critically_damped(
                self.sources.vertical_damping.time_constant_s,
            )
        })
    }

    /// Where the configuration was read from (a file, or the built-in tree).
    pub fn origin(&self) -> &Origin {
        &self.source.origin
    }

    /// Every message the gateway sends: its outputs and commands. A frame received on one of
    /// their IDs is another node's (an ID conflict).
    pub fn own_messages(&self) -> Vec<MsgIndex> {
        let mut v: Vec<MsgIndex> = Vec::new();
        for g in self.outputs.iter().chain(&self.commands) {
            for m in &g.messages {
                if !v.contains(m) {
                    v.push(*m);
                }
            }
        }
        v
    }

    /// A message is read from one source or sent by the gateway, never both.
    fn check_roles(&self) -> Result<(), ConfigError> {
        let own = self.own_messages();
        for (s, c) in self.compiled.iter() {
            for m in &c.messages {
                let name = &self.catalog.messages()[m.0 as usize].name;
                if own.contains(m) {
                    return Err(self.error(
                        s.fields_key(),
                        format!("message {name} is also one the gateway sends (outputs/commands)"),
                    ));
                }
                for (t, d) in self.compiled.iter().skip(s.index() + 1) {
                    if d.messages.contains(m) {
                        return Err(self.error(
                            t.fields_key(),
                            format!("message {name} is already mapped to {}", s.key()),
                        ));
                    }
                }
            }
        }
        // The INS collects a reset set component by component: each must travel in one frame.
        let reset = &self.commands[Command::Reset.index()];
        for (spec, terms) in reset.group.specs().iter().zip(&reset.fields) {
            if spec.combine == wire::Combine::Sum
                && terms.iter().any(|t| t.message != terms[0].message)
            {
                return Err(self.error(
                    &format!("{}.{}", reset.group.key(), spec.name),
                    "a reset component's signals must be in one message",
                ));
            }
        }
        let groups: Vec<&CompiledGroup> = self.outputs.iter().chain(&self.commands).collect();
        for (i, g) in groups.iter().enumerate() {
            for h in &groups[i + 1..] {
                if let Some(m) = g.messages.iter().find(|m| h.messages.contains(m)) {
                    let name = &self.catalog.messages()[m.0 as usize].name;
                    return Err(self.error(
                        h.group.key(),
                        format!("message {name} is already sent as {}", g.group.key()),
                    ));
                }
            }
        }
        Ok(())
    }

    /// An error about `key` of this configuration found after loading, with the key's line.
    pub fn error(&self, key: &str, reason: impl Into<String>) -> ConfigError {
        self.source.error(key, reason)
    }
}

fn validate(f: &GatewayFile) -> Result<(), Invalid> {
    for (k, v) in [
        ("filter.reset_interval_s", f.filter.reset_interval_s),
        ("filter.gate_sigma", f.filter.gate_sigma),
        ("filter.adc_interval_s", f.filter.adc_interval_s),
        (
            "filter.flux_valve_interval_s",
            f.filter.flux_valve_interval_s,
        ),
        ("resets.ack_timeout_s", f.resets.ack_timeout_s),
        ("resets.probe_interval_s", f.resets.probe_interval_s),
        ("limits.velocity_mps", f.limits.velocity_mps),
        ("limits.attitude_deg", f.limits.attitude_deg),
        ("limits.position_m", f.limits.position_m),
        ("limits.altitude_m", f.limits.altitude_m),
        ("limits.drift_deg_h", f.limits.drift_deg_h),
        ("outputs.nav_rate_hz", f.outputs.nav_rate_hz),
        ("outputs.wind_rate_hz", f.outputs.wind_rate_hz),
        ("outputs.sigma_rate_hz", f.outputs.sigma_rate_hz),
        ("outputs.status_rate_hz", f.outputs.status_rate_hz),
    ] {
        positive(k, v)?;
    }
    for s in Sensor::ALL {
        positive(&format!("{}.timeout_s", s.key()), f.sensor(s).timeout_s)?;
    }
    if f.bus.rx.is_empty() {
        return Err(Invalid::new("bus.rx", "needs at least one interface"));
    }
    for (k, name) in std::iter::once(("bus.tx".to_string(), f.bus.tx.as_str()))
        .chain(
            Sensor::ALL
                .into_iter()
                .map(|s| (format!("bus.{}", s.key()), f.bus.sensor(s))),
        )
        .chain(
            f.bus
                .rx
                .iter()
                .enumerate()
                .map(|(i, n)| (format!("bus.rx[{i}]"), n.as_str())),
        )
    {
        if name.is_empty() || name.len() > 15 || name.contains(['/', ' ']) {
            return Err(Invalid::new(
                k,
                format!(
                    "{name:?} is not a network interface name (1–15 characters, no '/' or space)"
                ),
            ));
        }
    }
    if f.filter.coarse_alignment_samples == 0 {
        return Err(Invalid::new(
            "filter.coarse_alignment_samples",
            "must be at least 1",
        ));
    }
    Ok(())
}

fn compile_source(
    catalog: &Catalog,
    s: Sensor,
    sf: &SourceFile,
    clock: &Clock,
    feedback: bool,
) -> Result<CompiledSource, Invalid> {
    let key = s.key();
    let g = Group::Sensor(s);
    if sf.baro_damped && s != Sensor::Ins {
        return Err(Invalid::new(
            format!("{key}.baro_damped"),
            "only the INS has a vertical channel to damp",
        ));
    }
    let fields = wire::compile::group(
        catalog,
        g,
        g.key(),
        &sf.fields,
        Required::ByNeed { feedback },
    )?;
    let copies = wire::compile::group(
        catalog,
        g,
        &format!("{key}.copies"),
        &sf.copies,
        Required::Nothing,
    )?;
    let time_spec = wire::FieldSpec {
        name: "time",
        quantity: Quantity::Time,
        need: wire::Need::Optional,
        combine: wire::Combine::Sum,
        doc: "the sample time tag",
    };
    let tkey = format!("{key}.time");
    let time = sf
        .time
        .iter()
        .map(|n| wire::compile::term(catalog, &tkey, &time_spec, n))
        .collect::<Result<Vec<_>, _>>()?;
    if time.iter().any(|t| t.message != time[0].message) {
        return Err(Invalid::new(
            tkey,
            "time signals must come from one message",
        ));
    }
    let use_time = clock.source == ClockSource::TimeTag;
    if use_time && time.is_empty() {
        return Err(Invalid::new(
            tkey,
            "clock.source = \"time_tag\" needs the signals of the source's time tag \
             (or use clock.source = \"receive\")",
        ));
    }
    let mut messages: Vec<MsgIndex> = Vec::new();
    if let Some(t) = time.first() {
        messages.push(t.message);
    }
    for m in &fields.messages {
        if !messages.contains(m) {
            messages.push(*m);
        }
    }
    if messages.len() > 32 {
        return Err(Invalid::new(
            g.key(),
            format!("{} messages in one cycle: at most 32", messages.len()),
        ));
    }
    let end = match &sf.end {
        None => None,
        Some(name) => {
            let ekey = format!("{key}.end");
            let mi = catalog
                .message(name)
                .map_err(|e| Invalid::new(&ekey, e.to_string()))?;
            let pos = messages.iter().position(|m| *m == mi).ok_or_else(|| {
                Invalid::new(
                    &ekey,
                    format!("message {name} carries none of the source's fields"),
                )
            })?;
            Some(pos)
        }
    };
    let mut cycle_overrides = Vec::new();
    for (name, &ms) in &sf.cycle_ms {
        let ckey = format!("{key}.cycle_ms.{name}");
        let mi = catalog
            .message(name)
            .map_err(|e| Invalid::new(&ckey, e.to_string()))?;
        if ms == 0 {
            return Err(Invalid::new(ckey, "a period must be at least 1 ms"));
        }
        cycle_overrides.push((mi, ms as f64 / 1000.0));
    }
    if let Some(p) = sf.period_s
        && !(p.is_finite() && p > 0.0)
    {
        return Err(Invalid::new(
            format!("{key}.period_s"),
            format!("must be a positive number of seconds, got {p}"),
        ));
    }
    let mut src = CompiledSource {
        time_wrap_s: use_time
            .then(|| wire::compile::time_wrap(catalog, &time))
            .flatten(),
        time,
        use_tag: use_time,
        fields,
        timeout_s: sf.timeout_s,
        messages,
        end,
        period_s: sf.period_s,
        copies: copies.fields,
        cycle_overrides,
        end_implied: false,
    };
    // Messages at different periods and nothing saying how a cycle ends: waiting for every
    // message would complete a cycle only as often as the slowest comes, so the fastest
    // mandatory message ends it (`adins check` warns).
    if src.end.is_none() && src.mixed_rates(catalog) {
        src.end = src.fastest_mandatory(catalog);
        src.end_implied = src.end.is_some();
    }
    Ok(src)
}

/// Builds one value per sensor, stopping at the first error.
fn try_per_sensor<T, E>(mut f: impl FnMut(Sensor) -> Result<T, E>) -> Result<PerSensor<T>, E> {
    Ok(PerSensor(try_array(Sensor::ALL, &mut f)?))
}

/// `f` of every item, in order, stopping at the first error.
fn try_array<K: Copy, T, E, const N: usize>(
    keys: [K; N],
    mut f: impl FnMut(K) -> Result<T, E>,
) -> Result<[T; N], E> {
    let mut out: Vec<T> = Vec::with_capacity(N);
    for k in keys {
        out.push(f(k)?);
    }
    Ok(out
        .try_into()
        .unwrap_or_else(|_| unreachable!("one value per key")))
}
