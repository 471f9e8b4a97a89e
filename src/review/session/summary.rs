//! `summary.json`: the report's figures and its verdict (the checks, each with its value and
//! limit, and the names of those that failed).

use super::collect::{Collector, ResetKind};
use crate::engine::Status;
use crate::nav::navigator::Aid;
use crate::review::replay::{Outcome, ReplayCounts};
use serde::Serialize;
use std::collections::BTreeMap;

/// The thresholds the command line gave.
#[derive(Debug, Clone, Copy, Default, Serialize)]
pub struct Limits {
    pub max_nis: Option<f64>,
    pub max_nees: Option<f64>,
    pub max_error_m: Option<f64>,
    pub allow_no_nav: bool,
}

#[derive(Debug, Clone, Serialize)]
pub struct Check {
    pub name: String,
    pub passed: bool,
    pub value: Option<f64>,
    pub limit: Option<f64>,
    /// How the value must compare with the limit: "≥" (at least) or "≤" (at most).
    pub sense: &'static str,
    pub detail: String,
}

#[derive(Debug, Clone, Serialize)]
pub struct Verdict {
    pub pass: bool,
    pub failed: Vec<String>,
}

#[derive(Debug, Clone, Serialize)]
pub struct SourceFigures {
    pub cycles: u64,
    pub rate_hz: Option<f64>,
    pub median_period_s: Option<f64>,
    pub max_gap_s: Option<f64>,
    /// Cycles missing by the sample times: gaps over 1.5 periods, in whole periods.
    pub missed_cycles: u64,
    pub incomplete_cycles: u64,
}

#[derive(Debug, Clone, Serialize)]
pub struct NisFigures {
    pub samples: u64,
    pub rejected: u64,
    /// Mean of ν²/S: 1 for a consistent filter.
    pub mean: Option<f64>,
    /// √(mean NIS): the RMS of the normalised innovation ν/√S.
    pub rms_normalized_innovation: Option<f64>,
    pub max: Option<f64>,
}

#[derive(Debug, Clone, Serialize)]
pub struct Stats {
    pub samples: usize,
    pub mean: Option<f64>,
    pub rms: Option<f64>,
    pub max: Option<f64>,
    pub last: Option<f64>,
}

impl Stats {
    pub fn of(v: &[f64]) -> Self {
        let ok: Vec<f64> = v.iter().copied().filter(|x| x.is_finite()).collect();
        let n = ok.len();
        let f = |x: f64| (n > 0).then_some(x);
        Stats {
            samples: n,
            mean: f(ok.iter().sum::<f64>() / n as f64),
            rms: f((ok.iter().map(|x| x * x).sum::<f64>() / n as f64).sqrt()),
            max: f(ok.iter().copied().fold(f64::NEG_INFINITY, f64::max)),
            last: ok.last().copied(),
        }
    }
}

#[derive(Debug, Clone, Serialize)]
pub struct TruthFigures {
    pub file: String,
    pub rows: usize,
    /// Rows matched to an INS cycle of the log by source time.
    pub matched: usize,
    pub horizontal_error_m: Stats,
    pub vertical_error_m: Stats,
    pub velocity_error_mps: Stats,
    pub heading_error_arcmin: Stats,
    /// Error of the steady-wind estimate (m/s).
    pub wind_error_mps: Stats,
    /// NEES of the horizontal velocity and position errors (4 degrees of freedom: mean 4 for a
    /// consistent filter).
    pub nees_horizontal: Stats,
    /// Fraction of instants at which the north or east position error was beyond 3σ.
    pub beyond_3sigma_position: Option<f64>,
}

#[derive(Debug, Clone, Serialize)]
pub struct LatencyFigures {
    pub gateway_frames_in_log: u64,
    pub matched_with_replay: u64,
    /// The first gateway frame of the log (0-based) that differs from the replay's.
    pub diverged_at: Option<u64>,
    /// Whether the log's stamps of gateway frames measure a latency: false when every one is
    /// the stamp of its cause (a daemon `--record`, a sim log), and the figures below are then
    /// empty rather than a measured 0.
    pub measured: bool,
    pub commands: Stats,
    pub outputs: Stats,
    pub p50_s: Option<f64>,
    pub p99_s: Option<f64>,
    pub note: String,
}

#[derive(Debug, Clone, Serialize)]
pub struct Summary {
    pub adins_version: &'static str,
    pub log: String,
    pub config: String,
    pub replay: ReplayCounts,
    pub outcome: Outcome,
    /// Log time from the first to the last record (s).
    pub log_duration_s: f64,
    pub first_time_s: Option<f64>,
    /// Source time of the first and last INS cycle sampled (s).
    pub source_time_s: Option<(f64, f64)>,
    pub engine_sessions: u64,
    pub sources: BTreeMap<&'static str, SourceFigures>,
    pub resets: crate::engine::resets::ResetCounters,
    /// Receive-clock time from each set's first send to its acknowledgement (s).
    pub ack_delay_s: Stats,
    pub final_status: Status,
    pub nis: BTreeMap<&'static str, NisFigures>,
    pub latency: LatencyFigures,
    pub truth: Option<TruthFigures>,
    pub limits: Limits,
    pub checks: Vec<Check>,
    pub verdict: Verdict,
    pub files: Vec<String>,
}

pub fn percentile(sorted: &[f64], q: f64) -> Option<f64> {
    if sorted.is_empty() {
        return None;
    }
    let i = ((sorted.len() - 1) as f64 * q).round() as usize;
    Some(sorted[i])
}

fn source_figures(c: &Collector, si: usize) -> SourceFigures {
    let t = &c.cycle_times[si];
    let mut dts: Vec<f64> = t
        .windows(2)
        .map(|w| w[1] - w[0])
        .filter(|d| d.is_finite() && *d > 0.0)
        .collect();
    dts.sort_by(f64::total_cmp);
    let med = percentile(&dts, 0.5);
    let missed = med.map_or(0, |m| {
        dts.iter()
            .filter(|d| **d > 1.5 * m)
            .map(|d| ((d / m).round() as u64).saturating_sub(1))
            .sum()
    });
    SourceFigures {
        cycles: t.len() as u64,
        rate_hz: med.map(|m| 1.0 / m),
        median_period_s: med,
        max_gap_s: dts.last().copied(),
        missed_cycles: missed,
        incomplete_cycles: c.csv.wide[si].counters(si).incomplete_cycles,
    }
}

pub struct Inputs<'a> {
    pub log: &'a str,
    pub config: &'a str,
    pub truth: Option<&'a str>,
    pub counts: ReplayCounts,
    pub outcome: Outcome,
    pub status: Status,
    pub limits: Limits,
    pub files: Vec<String>,
}

pub fn build(c: &Collector, i: Inputs<'_>) -> Summary {
    let sources = crate::wire::Sensor::ALL
        .iter()
        .map(|s| (s.key(), source_figures(c, s.index())))
        .collect();
    let nis: BTreeMap<&'static str, NisFigures> = Aid::ALL
        .iter()
        .map(|&a| {
            let s = c.nis[a as usize];
            let mean = (s.samples > 0).then(|| s.sum / s.samples as f64);
            (
                a.name(),
                NisFigures {
                    samples: s.samples,
                    rejected: s.rejected,
                    mean,
                    rms_normalized_innovation: mean.map(f64::sqrt),
                    max: (s.samples > 0).then_some(s.max),
                },
            )
        })
        .collect();
    // Ack delay: from the first send of a sequence to its ack.
    let mut first_send: BTreeMap<u16, f64> = BTreeMap::new();
    let mut ack_delay = Vec::new();
    for e in &c.resets {
        match e.kind {
            ResetKind::Send => {
                first_send.insert(e.seq, e.rx);
            }
            ResetKind::Ack => {
                if let Some(t) = first_send.remove(&e.seq) {
                    ack_delay.push(e.rx - t);
                }
            }
            _ => {}
        }
    }
    let measured = c.latency_measured();
    let lat_of = |cmd: bool| -> Vec<f64> {
        c.latency
            .iter()
            .filter(|l| measured && l.command == cmd)
            .map(|l| l.latency_s)
            .collect()
    };
    let mut all: Vec<f64> = c
        .latency
        .iter()
        .filter(|_| measured)
        .map(|l| l.latency_s)
        .collect();
    all.sort_by(f64::total_cmp);
    let note = latency_note(c, measured);
    let latency = LatencyFigures {
        gateway_frames_in_log: c.own_in_log,
        matched_with_replay: c.matched,
        diverged_at: c.diverged_at,
        measured,
        commands: Stats::of(&lat_of(true)),
        outputs: Stats::of(&lat_of(false)),
        p50_s: percentile(&all, 0.5),
        p99_s: percentile(&all, 0.99),
        note,
    };
    let truth = i.truth.map(|file| {
        let e = &c.truth_errors;
        let col = |f: &dyn Fn(&super::collect::TruthError) -> f64| -> Vec<f64> {
            e.iter().map(f).collect()
        };
        let beyond = e
            .iter()
            .filter(|x| x.pos[0].abs() > 3.0 * x.sig_pos[0] || x.pos[1].abs() > 3.0 * x.sig_pos[1])
            .count();
        TruthFigures {
            file: file.to_string(),
            rows: c.truth_rows,
            matched: e.len(),
            horizontal_error_m: Stats::of(&col(&|x| x.horizontal())),
            vertical_error_m: Stats::of(&col(&|x| x.pos[2].abs())),
            velocity_error_mps: Stats::of(&col(&|x| x.vel[0].hypot(x.vel[1]))),
            heading_error_arcmin: Stats::of(&col(&|x| x.heading.abs().to_degrees() * 60.0)),
            wind_error_mps: Stats::of(&col(&|x| x.wind[0].hypot(x.wind[1]))),
            nees_horizontal: Stats::of(&col(&|x| x.nees)),
            beyond_3sigma_position: (!e.is_empty()).then(|| beyond as f64 / e.len() as f64),
        }
    });
    let checks = checks(&i, &nis, truth.as_ref());
    let failed: Vec<String> = checks
        .iter()
        .filter(|c| !c.passed)
        .map(|c| c.name.clone())
        .collect();
    let first = c.nav.first().map(|n| n.t);
    let last = c.nav.last().map(|n| n.t);
    Summary {
        adins_version: env!("CARGO_PKG_VERSION"),
        log: i.log.to_string(),
        config: i.config.to_string(),
        replay: i.counts,
        outcome: i.outcome,
        log_duration_s: c.t0.map_or(0.0, |t0| c.t_last - t0),
        first_time_s: c.t0,
        source_time_s: first.zip(last),
        engine_sessions: c.sessions,
        sources,
        resets: i.status.resets,
        ack_delay_s: Stats::of(&ack_delay),
        final_status: i.status,
        nis,
        latency,
        truth,
        limits: i.limits,
        verdict: Verdict {
            pass: failed.is_empty(),
            failed,
        },
        checks,
        files: i.files,
    }
}

fn latency_note(c: &Collector, measured: bool) -> String {
    if c.own_in_log == 0 {
        return "The log holds no gateway frame (only what the gateway received): it cannot \
                show when the gateway sent anything."
            .into();
    }
    let tail = match c.diverged_at {
        Some(k) => format!(
            " The replay's frames differ from the log's from gateway frame {k} on (another \
             configuration, or a daemon that lost frames): later frames are not matched."
        ),
        None => String::new(),
    };
    if !measured {
        return format!(
            "Every gateway frame of the log carries the receive time of its cause (a daemon \
             --record stamps sent frames with the engine's stamp; a sim log with virtual \
             time): the in-engine latency is 0 by construction, and this log cannot show the \
             send latency. Record with candump beside the daemon to measure it.{tail}"
        );
    }
    format!(
        "Gateway frames in the log are stamped when the kernel saw them (candump beside the \
         daemon): the latency is that stamp minus the receive time of the frame that caused \
         them. It includes the daemon's scheduling and the kernel, not the wire (vcan has \
         none).{tail}"
    )
}

fn checks(
    i: &Inputs<'_>,
    nis: &BTreeMap<&'static str, NisFigures>,
    truth: Option<&TruthFigures>,
) -> Vec<Check> {
    let mut v = Vec::new();
    let o = &i.outcome;
    v.push(Check {
        name: "decodable_frames".into(),
        passed: o.decodable_frames > 0,
        value: Some(o.decodable_frames as f64),
        limit: Some(1.0),
        sense: "≥",
        detail: if o.decodable_frames > 0 {
            format!("{} frames the catalog decodes", o.decodable_frames)
        } else {
            "no decodable frame in the log".into()
        },
    });
    let nav_fail = Outcome {
        decodable_frames: 1,
        ..*o
    }
    .failed_check(i.limits.allow_no_nav);
    v.push(Check {
        name: "navigated".into(),
        passed: nav_fail.is_none(),
        value: Some(o.ins_cycles as f64),
        limit: None,
        sense: "",
        detail: nav_fail.unwrap_or_else(|| {
            if i.limits.allow_no_nav && !o.navigated {
                "never navigated, permitted by --allow-no-nav".into()
            } else {
                "INS cycles accepted and the coarse alignment completed".into()
            }
        }),
    });
    if let Some(m) = i.limits.max_nis {
        for (aid, f) in nis {
            if f.samples == 0 {
                continue;
            }
            v.push(Check {
                name: format!("nis_mean.{aid}"),
                passed: f.mean.is_some_and(|x| x <= m),
                value: f.mean,
                limit: Some(m),
                sense: "≤",
                detail: format!("mean NIS of {aid} over {} fusions ≤ --max-nis", f.samples),
            });
        }
    }
    if let Some(t) = truth {
        v.push(Check {
            name: "truth_matched".into(),
            passed: t.matched > 0,
            value: Some(t.matched as f64),
            limit: Some(1.0),
            sense: "≥",
            detail: format!(
                "truth rows matched to INS cycles by source time ({} of {})",
                t.matched, t.rows
            ),
        });
        if let Some(m) = i.limits.max_nees {
            v.push(Check {
                name: "nees_horizontal_mean".into(),
                passed: t.nees_horizontal.mean.is_some_and(|x| x <= m),
                value: t.nees_horizontal.mean,
                limit: Some(m),
                sense: "≤",
                detail: "mean NEES of horizontal velocity and position (4 dof) ≤ --max-nees".into(),
            });
        }
        if let Some(m) = i.limits.max_error_m {
            v.push(Check {
                name: "true_horizontal_error_max".into(),
                passed: t.horizontal_error_m.max.is_some_and(|x| x <= m),
                value: t.horizontal_error_m.max,
                limit: Some(m),
                sense: "≤",
                detail: "largest true horizontal error of the corrected solution ≤ --max-error-m"
                    .into(),
            });
        }
    }
    v
}
