//! `adins check`: validates a gateway configuration against its DBC files — every mapped
//! signal found, every unit of its field's quantity, roles consistent — and prints the resolved
//! wire: for each field, the message, signal, CAN ID, ARINC label, unit, scale to SI and rate.
//! Before it, where every file came from: the search path, the layer the configuration was
//! found in and the places passed over, the files the configuration names, and what the other
//! verbs would find by default (scenario names, `adins decode`'s DBC set).
//! Exits 1 (with the located error) if anything is wrong.

use crate::codec::catalog::Catalog;
use crate::codec::catalog::MsgIndex;
use crate::config::ConfigSource;
use crate::config::search::{FileArg, Found, Kind, Layer, SearchPath};
use crate::engine::config::{ClockSource, GatewayConfig};
use crate::wire::{CompiledGroup, CompiledSource, Group, Term};
use anyhow::Result;
use std::fmt::Write as _;
use std::process::ExitCode;

#[derive(Debug, clap::Args)]
pub struct CheckArgs {
    /// Gateway configuration to check: a file, or a name on the search path (config/NAME.toml).
    #[arg(long, value_name = "FILE|NAME", default_value = "gateway")]
    pub config: FileArg,
}

pub fn run(args: CheckArgs) -> Result<ExitCode> {
    let search = SearchPath::from_env();
    let found = search.find(&args.config, Kind::Config)?;
    let cfg = GatewayConfig::from_source(ConfigSource::load(&found.origin)?)?;
    let text = report(&cfg) + &files(&args.config, &found, &cfg, &search)?;
    super::exit::write_stdout(text.as_bytes())?;
    Ok(ExitCode::SUCCESS)
}

/// How a file was reached: the layer, and the candidates before it that were not there.
fn how_found(f: &Found) -> String {
    let passed: Vec<String> = f.passed.iter().map(|o| o.to_string()).collect();
    let mut s = match f.layer {
        Layer::Flag => "the path given".to_string(),
        l => l.to_string(),
    };
    if !passed.is_empty() {
        let _ = write!(s, "; not in {}", passed.join(", "));
    }
    s
}

/// Where each file came from, and what the search path holds for the other verbs.
pub fn files(
    arg: &FileArg,
    found: &Found,
    cfg: &GatewayConfig,
    search: &SearchPath,
) -> Result<String> {
    let mut out = String::new();
    let roots: Vec<String> = search.roots().iter().map(|r| r.to_string()).collect();
    let _ = writeln!(
        out,
        "\nFiles (search path, first found wins: {}; a value with a `/` or .toml is a path, used as given)",
        roots.join(", ")
    );
    let _ = writeln!(
        out,
        "  gateway config   {} (--config {arg}: {})",
        cfg.origin(),
        how_found(found)
    );
    let nav = cfg.source.resolve(&cfg.file.nav_config);
    let _ = writeln!(
        out,
        "  nav config       {nav} (named by the gateway config)"
    );
    for p in cfg.catalog.files() {
        let _ = writeln!(
            out,
            "  dbc              {} (named by the gateway config)",
            p.display()
        );
    }
    match search.find_rel(std::path::Path::new("dbc"), true)? {
        Some(d) => {
            let _ = writeln!(
                out,
                "  decode's DBC set {}: {} files ({})",
                d.origin,
                d.origin.files_in("dbc").map_or(0, |v| v.len()),
                how_found(&d)
            );
        }
        None => {
            let _ = writeln!(
                out,
                "  decode's DBC set none: no dbc/ directory on the search path"
            );
        }
    }
    let mut by_layer: Vec<(Layer, Vec<String>)> = Vec::new();
    for (name, layer) in search.names(Kind::Scenario)? {
        match by_layer.iter_mut().find(|(l, _)| *l == layer) {
            Some((_, v)) => v.push(name),
            None => by_layer.push((layer, vec![name])),
        }
    }
    by_layer.sort();
    let groups: Vec<String> = by_layer
        .iter()
        .map(|(l, names)| format!("{l}: {}", names.join(", ")))
        .collect();
    let _ = writeln!(out, "  scenarios        {}", groups.join("; "));
    Ok(out)
}

/// One signal term as a table row.
fn row(out: &mut String, c: &Catalog, field: &str, t: &Term, rate: &str) {
    let Some(m) = c.get(t.message) else { return };
    let s = &m.signals[t.slot];
    let label = t
        .word
        .and_then(|w| m.words.get(w))
        .and_then(|w| w.label)
        .map_or("–".to_string(), |l| format!("{l:03o}"));
    let unit = if s.unit.is_empty() { "–" } else { &s.unit };
    let lsb_si = s.codec.factor * t.conv.scale;
    let si = t.conv.quantity.si_unit();
    let _ = writeln!(
        out,
        "  {field:<18} {:<16} {:<14} 0x{:03X}  {label:>5}  {unit:<7} LSB {lsb_si:<12.6e} {si:<6} {rate}",
        m.name,
        s.name,
        m.id.raw()
    );
}

fn rate_of(c: &Catalog, t: &Term, default: &str) -> String {
    c.get(t.message)
        .and_then(|m| m.cycle_time_ms)
        .map_or(default.to_string(), |ms| {
            format!("{:.4} Hz", 1000.0 / ms as f64)
        })
}

/// A source's message rate: the device's period (`cycle_ms` or the DBC's).
fn source_rate(c: &Catalog, src: &CompiledSource, t: &Term, default: &str) -> String {
    src.period_of(c, t.message)
        .map_or(default.to_string(), |p| format!("{:.4} Hz", 1.0 / p))
}

fn group_rows(out: &mut String, c: &Catalog, g: &CompiledGroup, rate: &str) {
    for (spec, terms) in g.group.specs().iter().zip(&g.fields) {
        for (k, t) in terms.iter().enumerate() {
            let name = if k == 0 { spec.name } else { "  +" };
            row(out, c, name, t, &rate_of(c, t, rate));
        }
    }
}

const HEADER: &str = "  field              message          signal         ID     label  unit    scale to SI              rate\n";

/// The resolved mapping, as `adins check` prints it.
pub fn report(cfg: &GatewayConfig) -> String {
    let c = &cfg.catalog;
    let f = &cfg.file;
    let mut out = String::new();
    let _ = writeln!(out, "{}: OK", cfg.origin());
    let _ = writeln!(
        out,
        "  clock {}, mode {}, {} model, wind model {}, {}",
        match f.clock.source {
            ClockSource::TimeTag => "time_tag",
            ClockSource::Receive => "receive",
        },
        f.filter.mode,
        f.filter.model,
        f.filter.wind_model,
        if f.filter.feedback {
            "closed loop (resets)"
        } else {
            "open loop"
        }
    );
    for (s, src) in cfg.compiled.iter() {
        let how = if let Some(e) = src.end {
            format!(
                "a cycle ends at {}{} (slower fields held)",
                c.messages()[src.messages[e].0 as usize].name,
                if src.end_implied {
                    ", its fastest mandatory message"
                } else {
                    ""
                }
            )
        } else {
            format!(
                "a cycle is complete when its {} messages have arrived",
                src.messages.len()
            )
        };
        let time = if src.time.is_empty() {
            "no time tag".to_string()
        } else {
            let names: Vec<String> = src
                .time
                .iter()
                .filter_map(|t| {
                    let m = c.get(t.message)?;
                    Some(format!("{}.{}", m.name, m.signals[t.slot].name))
                })
                .collect();
            let wrap = src
                .time_wrap_s
                .map_or(String::new(), |w| format!(", wraps at {w} s"));
            format!(
                "time tag {}{wrap}{}",
                names.join(" + "),
                if src.use_tag {
                    ""
                } else {
                    " (not used: clock = receive)"
                }
            )
        };
        let period = src
            .period_s
            .map_or(String::new(), |p| format!("; or after {p} s"));
        let _ = writeln!(
            out,
            "\n[{}] timeout {} s; {time}; {how}{period}",
            s.key(),
            src.timeout_s
        );
        if let Some(w) = timing_warning(c, s.key(), src) {
            let _ = writeln!(out, "  warning: {w}");
        }
        out.push_str(HEADER);
        for (spec, terms) in src.fields.group.specs().iter().zip(&src.fields.fields) {
            for (k, t) in terms.iter().enumerate() {
                let name = if k == 0 { spec.name } else { "  +" };
                row(&mut out, c, name, t, &source_rate(c, src, t, "every cycle"));
            }
        }
        if src.copies.iter().any(|t| !t.is_empty()) {
            let _ = writeln!(
                out,
                "  copies (sent by the device, not needed by the gateway):"
            );
            for (spec, terms) in s.specs().iter().zip(&src.copies) {
                for t in terms {
                    row(
                        &mut out,
                        c,
                        spec.name,
                        t,
                        &source_rate(c, src, t, "every cycle"),
                    );
                }
            }
        }
    }
    let o = &f.outputs;
    let rates = [
        o.nav_rate_hz,
        o.wind_rate_hz,
        o.sigma_rate_hz,
        o.status_rate_hz,
    ];
    for (g, rate) in cfg.outputs.iter().zip(rates) {
        let _ = writeln!(
            out,
            "\n[{}] {}",
            g.group.key(),
            sent(g, &format!("{rate} Hz"))
        );
        if !g.is_empty() {
            out.push_str(HEADER);
            group_rows(&mut out, c, g, &format!("{rate} Hz"));
        }
    }
    for g in &cfg.commands {
        let _ = writeln!(out, "\n[{}] {}", g.group.key(), sent(g, "on change"));
        if !g.is_empty() {
            out.push_str(HEADER);
            group_rows(&mut out, c, g, "per set");
        }
    }
    let own: Vec<String> = cfg
        .own_messages()
        .iter()
        .filter_map(|m| c.get(*m))
        .map(|m| format!("0x{:03X}", m.id.raw()))
        .collect();
    let _ = writeln!(
        out,
        "\nThe gateway sends {} IDs ({}); a frame received on one of them is counted as an ID conflict.",
        own.len(),
        own.join(" ")
    );
    out
}

/// Why a source's cycles may not come as its device sends them: messages at different periods
/// and no `end` to say how a cycle ends (then the fastest mandatory message ends it, or, if
/// one has no period, a cycle needs every message and completes only as often as the slowest
/// comes), or a time message slower than the cycle's end (cycles without it are dropped).
pub fn timing_warning(c: &Catalog, key: &str, src: &CompiledSource) -> Option<String> {
    let name = |m: MsgIndex| c.get(m).map_or("?", |d| d.name.as_str()).to_string();
    let rates = || {
        src.messages
            .iter()
            .map(|&m| match src.period_of(c, m) {
                Some(p) => format!("{} {} ms", name(m), (p * 1000.0).round()),
                None => format!("{} (no period)", name(m)),
            })
            .collect::<Vec<_>>()
            .join(", ")
    };
    if src.end_implied {
        let e = src.messages[src.end?];
        return Some(format!(
            "its messages come at different periods ({}) and no `{key}.end` says how a cycle \
             ends: it ends at {}, the fastest mandatory message; set `{key}.end` to say so",
            rates(),
            name(e)
        ));
    }
    if src.end.is_none() && src.mixed_rates(c) {
        return Some(format!(
            "its messages come at different periods ({}) and no `{key}.end` says how a cycle \
             ends: a cycle completes only when every message has come, as often as the \
             slowest; set `{key}.end` (or each message's period, `{key}.cycle_ms`)",
            rates()
        ));
    }
    let (t, e) = (src.time.first()?, src.messages[src.end?]);
    match (src.period_of(c, t.message), src.period_of(c, e)) {
        (Some(pt), Some(pe)) if pt > pe + 1e-9 => Some(format!(
            "its time message {} ({} ms) is slower than the cycle's end {} ({} ms): cycles \
             without it are dropped",
            name(t.message),
            (pt * 1000.0).round(),
            name(e),
            (pe * 1000.0).round()
        )),
        _ => None,
    }
}

fn sent(g: &CompiledGroup, rate: &str) -> String {
    if g.is_empty() {
        match g.group {
            Group::Command(_) => "not mapped: open loop".to_string(),
            _ => "not mapped: not sent".to_string(),
        }
    } else {
        format!("{} messages, {rate}", g.messages.len())
    }
}
