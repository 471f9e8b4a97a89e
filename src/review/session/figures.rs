//! The report's figures, from what the collector kept. Navigation, measurement, reset and
//! truth plots are on the INS time (the engine's source clock: the time tags); the phase,
//! counter, frame-rate and latency plots are on the log's clock (its receive times, from the
//! first record), which also runs while the INS is silent.

use super::collect::{CATEGORIES, Collector, ResetKind};
use crate::nav::navigator::Aid;
use crate::nav::state::*;
use crate::review::plot::{Item, Mark, Plot};
use crate::wire::Sensor;
use plotters::style::RGBColor;

pub const BLUE: RGBColor = RGBColor(31, 119, 180);
pub const ORANGE: RGBColor = RGBColor(255, 127, 14);
pub const GREEN: RGBColor = RGBColor(44, 160, 44);
pub const RED: RGBColor = RGBColor(214, 39, 40);
pub const PURPLE: RGBColor = RGBColor(148, 103, 189);
pub const BROWN: RGBColor = RGBColor(140, 86, 75);
pub const PINK: RGBColor = RGBColor(227, 119, 194);
pub const GREY: RGBColor = RGBColor(127, 127, 127);
pub const OLIVE: RGBColor = RGBColor(188, 189, 34);
pub const CYAN: RGBColor = RGBColor(23, 190, 207);
/// The health plot's colour of each sensor, in [`Sensor`] order.
const HEALTH_COLOURS: [RGBColor; 3] = [BLUE, ORANGE, PURPLE];
pub const BLACK: RGBColor = RGBColor(20, 20, 20);
const TURN: RGBColor = RGBColor(255, 214, 140);
const PALETTE: [RGBColor; 10] = [
    BLUE, ORANGE, GREEN, RED, PURPLE, BROWN, PINK, GREY, OLIVE, CYAN,
];

const INS_T: &str = "INS time (s)";
const LOG_T: &str = "log time (s)";

/// Colours of the first, second and third state of a triple, unless [`axis_color`] knows it.
const ENU_COLORS: [RGBColor; 3] = [RED, BLUE, GREEN];

/// North is blue and east red in every plot, as in the INS − corrected ones.
fn axis_color(name: &str, otherwise: RGBColor) -> RGBColor {
    match name {
        "north" => BLUE,
        "east" => RED,
        _ => otherwise,
    }
}

fn arcmin(rad: f64) -> f64 {
    rad.to_degrees() * 60.0
}

/// A figure: its plot and what it shows.
pub struct Figure {
    pub plot: Plot,
    pub caption: String,
}

pub struct Section {
    pub id: &'static str,
    pub title: &'static str,
    pub intro: String,
    pub figures: Vec<Figure>,
    /// Extra HTML (tables) after the figures, already escaped.
    pub html: String,
}

fn fig(plot: Plot, caption: impl Into<String>) -> Figure {
    Figure {
        plot,
        caption: caption.into(),
    }
}

/// Turns (from the truth) as shaded spans of INS time.
fn turns(c: &Collector) -> Option<Item> {
    let mut spans = Vec::new();
    let mut start: Option<f64> = None;
    for e in &c.truth_errors {
        match (e.turning, start) {
            (true, None) => start = Some(e.t),
            (false, Some(s)) => {
                spans.push((s, e.t));
                start = None;
            }
            _ => {}
        }
    }
    if let (Some(s), Some(l)) = (start, c.truth_errors.last()) {
        spans.push((s, l.t));
    }
    (!spans.is_empty()).then(|| Item::Spans {
        name: "level turn (truth)".into(),
        color: TURN,
        spans,
    })
}

fn with_turns(p: Plot, t: &Option<Item>) -> Plot {
    match t {
        Some(t) => {
            let mut p = p;
            p.items.insert(0, t.clone());
            p
        }
        None => p,
    }
}

pub fn navigation(c: &Collector) -> Section {
    let n = &c.nav;
    let turns = turns(c);
    let mut figures = Vec::new();
    // Track, km east/north of the first corrected point.
    if let Some(first) = n.first() {
        let (lat0, lon0) = (
            first.sol.lat_deg.to_radians(),
            first.sol.lon_deg.to_radians(),
        );
        let rn = crate::nav::earth::r_meridian(lat0) + first.h;
        let re = (crate::nav::earth::r_prime_vertical(lat0) + first.h) * lat0.cos();
        let en = |lat: f64, lon: f64| {
            (
                crate::nav::sensors::wrap_pi(lon - lon0) * re / 1000.0,
                (lat - lat0) * rn / 1000.0,
            )
        };
        let mut p = Plot::new("track", "Track", "east (km)", "north (km)")
            .item(Item::line(
                "INS",
                ORANGE,
                n.iter().map(|s| en(s.ins[0], s.ins[1])).collect(),
            ))
            .item(Item::line(
                "corrected (gateway)",
                BLUE,
                n.iter()
                    .map(|s| en(s.sol.lat_deg.to_radians(), s.sol.lon_deg.to_radians()))
                    .collect(),
            ));
        p.height = 420;
        figures.push(fig(
            p,
            "The INS's own position and the gateway's corrected one, km from the first \
             corrected fix. In closed loop the INS is reset every second, so the two lie on \
             top of each other; the next plots show the difference.",
        ));
    }
    let pos_m = |s: &super::collect::NavSample| {
        let rn = crate::nav::earth::r_meridian(s.lat) + s.h;
        let re = (crate::nav::earth::r_prime_vertical(s.lat) + s.h) * s.lat.cos();
        let dn = (s.ins[0] - s.sol.lat_deg.to_radians()) * rn;
        let de = crate::nav::sensors::wrap_pi(s.ins[1] - s.sol.lon_deg.to_radians()) * re;
        (dn, de, s.sigma[LAT_ID] * rn, s.sigma[LON_ID] * re)
    };
    let p = Plot::new(
        "ins_minus_corrected_position",
        "Position: INS − corrected",
        INS_T,
        "m",
    )
    .items([
        Item::band(
            "±1σ north",
            BLUE,
            n.iter()
                .map(|s| {
                    let q = pos_m(s);
                    (s.t, -q.2, q.2)
                })
                .collect(),
        ),
        Item::band(
            "±1σ east",
            RED,
            n.iter()
                .map(|s| {
                    let q = pos_m(s);
                    (s.t, -q.3, q.3)
                })
                .collect(),
        ),
        Item::line("north", BLUE, n.iter().map(|s| (s.t, pos_m(s).0)).collect()),
        Item::line("east", RED, n.iter().map(|s| (s.t, pos_m(s).1)).collect()),
    ]);
    figures.push(fig(
        with_turns(p, &turns),
        "What the gateway subtracts from the INS position (the filter's estimate of the INS \
         error), against the filter's 1σ: a correction well outside its σ band is one the \
         filter is sure of.",
    ));
    let p = Plot::new(
        "ins_minus_corrected_velocity",
        "Velocity: INS − corrected",
        INS_T,
        "m/s",
    )
    .items([
        Item::band(
            "±1σ east",
            RED,
            n.iter()
                .map(|s| (s.t, -s.sigma[V_ID], s.sigma[V_ID]))
                .collect(),
        ),
        Item::band(
            "±1σ north",
            BLUE,
            n.iter()
                .map(|s| (s.t, -s.sigma[V_ID + 1], s.sigma[V_ID + 1]))
                .collect(),
        ),
        Item::line(
            "east",
            RED,
            n.iter()
                .map(|s| (s.t, s.ins[3] - s.sol.vel_enu_mps[0]))
                .collect(),
        ),
        Item::line(
            "north",
            BLUE,
            n.iter()
                .map(|s| (s.t, s.ins[4] - s.sol.vel_enu_mps[1]))
                .collect(),
        ),
    ]);
    figures.push(fig(
        with_turns(p, &turns),
        "The same for the ground velocity.",
    ));
    let p = Plot::new(
        "ins_minus_corrected_heading",
        "Heading: INS − corrected",
        INS_T,
        "arcmin",
    )
    .items([
        Item::band(
            "±1σ azimuth φU",
            GREEN,
            n.iter()
                .map(|s| {
                    (
                        s.t,
                        -arcmin(s.sigma[PHI_ID + 2]),
                        arcmin(s.sigma[PHI_ID + 2]),
                    )
                })
                .collect(),
        ),
        Item::line(
            "heading",
            GREEN,
            n.iter()
                .map(|s| {
                    let d = crate::nav::sensors::wrap_pi(s.ins[6] - s.sol.heading_deg.to_radians());
                    (s.t, arcmin(d))
                })
                .collect(),
        ),
    ]);
    figures.push(fig(
        with_turns(p, &turns),
        "The heading correction (the platform azimuth estimate) against its 1σ.",
    ));
    let p = Plot::new("altitude", "Altitude: INS and corrected", INS_T, "m").items([
        Item::band(
            "corrected ±1σ",
            BLUE,
            n.iter()
                .map(|s| {
                    (
                        s.t,
                        s.sol.alt_m - s.sigma[H_ID],
                        s.sol.alt_m + s.sigma[H_ID],
                    )
                })
                .collect(),
        ),
        Item::line("INS", ORANGE, n.iter().map(|s| (s.t, s.ins[2])).collect()),
        Item::line(
            "corrected",
            BLUE,
            n.iter().map(|s| (s.t, s.sol.alt_m)).collect(),
        ),
    ]);
    figures.push(fig(
        with_turns(p, &turns),
        "Inertial altitude as sent and as corrected.",
    ));
    let sig = |id: &str,
               title: &str,
               unit: &str,
               base: usize,
               names: [&str; 3],
               conv: &dyn Fn(f64, &super::collect::NavSample, usize) -> f64| {
        let mut p = Plot::new(id, title, INS_T, unit);
        // North and east in the colours the INS − corrected plots give them, whatever their
        // order in the state vector (position is north first, velocity east first).
        for (k, color) in names
            .iter()
            .zip(ENU_COLORS)
            .map(|(n, c)| axis_color(n, c))
            .enumerate()
        {
            p.items.push(Item::line(
                names[k],
                color,
                n.iter()
                    .map(|s| (s.t, conv(s.sigma[base + k], s, k)))
                    .collect(),
            ));
        }
        p.height = 240;
        p.y_log = true;
        p
    };
    let metres = |v: f64, s: &super::collect::NavSample, k: usize| match k {
        0 => v * (crate::nav::earth::r_meridian(s.lat) + s.h),
        1 => v * (crate::nav::earth::r_prime_vertical(s.lat) + s.h) * s.lat.cos(),
        _ => v,
    };
    figures.push(fig(
        sig(
            "sigma_position",
            "1σ position",
            "m",
            LAT_ID,
            ["north", "east", "height"],
            &metres,
        ),
        "The filter's position uncertainty (log scale).",
    ));
    figures.push(fig(
        sig(
            "sigma_velocity",
            "1σ velocity",
            "m/s",
            V_ID,
            ["east", "north", "up"],
            &|v, _, _| v,
        ),
        "Velocity uncertainty.",
    ));
    figures.push(fig(
        sig(
            "sigma_attitude",
            "1σ platform misalignment",
            "arcmin",
            PHI_ID,
            ["φE", "φN", "φU (azimuth)"],
            &|v, _, _| arcmin(v),
        ),
        "Attitude uncertainty (the paper's Table 2 quantity).",
    ));
    figures.push(fig(
        sig(
            "sigma_drift",
            "1σ residual gyro drift",
            "°/h",
            EPS_ID,
            ["εx", "εy", "εz"],
            &|v, _, _| v.to_degrees() * 3600.0,
        ),
        "Gyro drift uncertainty (Table 3).",
    ));
    Section {
        id: "navigation",
        title: "Navigation: INS and corrected",
        intro: format!(
            "{} samples, one per {} s of INS time, {} engine session(s).",
            n.len(),
            super::collect::NAV_INTERVAL_S,
            c.sessions
        ),
        figures,
        html: String::new(),
    }
}

pub fn resets(c: &Collector) -> Section {
    let sends: Vec<_> = c
        .resets
        .iter()
        .filter(|e| e.kind == ResetKind::Send)
        .collect();
    let mut figures = Vec::new();
    let comp = |id: &str,
                title: &str,
                unit: &str,
                idx: [usize; 3],
                names: [&str; 3],
                conv: &dyn Fn(f64, usize, &super::collect::ResetEvent) -> f64| {
        let mut p = Plot::new(id, title, INS_T, unit);
        for (k, color) in [RED, BLUE, GREEN].into_iter().enumerate() {
            p.items.push(Item::points(
                names[k],
                color,
                Mark::Dot,
                sends
                    .iter()
                    .map(|e| (e.t, conv(e.comps[idx[k]], k, e)))
                    .collect(),
            ));
        }
        p.height = 260;
        p
    };
    figures.push(fig(
        comp(
            "reset_velocity",
            "Reset sets: velocity components",
            "m/s",
            [0, 1, 2],
            ["δV east", "δV north", "δV up"],
            &|v, _, _| v,
        ),
        "Each set the gateway sent (one dot per component at its first send).",
    ));
    figures.push(fig(
        comp(
            "reset_attitude",
            "Reset sets: platform torquing",
            "arcmin",
            [3, 4, 5],
            ["φE", "φN", "φU"],
            &|v, _, _| arcmin(v),
        ),
        "The first set is the coarse azimuth alignment from the flux valve.",
    ));
    figures.push(fig(
        comp(
            "reset_position",
            "Reset sets: position",
            "m",
            [6, 7, 8],
            ["δL (north)", "δλ (east)", "δh"],
            &|v, k, e| match k {
                0 => v * (crate::nav::earth::r_meridian(e.lat) + e.h),
                1 => v * (crate::nav::earth::r_prime_vertical(e.lat) + e.h) * e.lat.cos(),
                _ => v,
            },
        ),
        "Position components in metres.",
    ));
    let kinds = [
        (ResetKind::Send, "send", BLUE, Mark::Triangle),
        (ResetKind::Ack, "ack", GREEN, Mark::Dot),
        (ResetKind::Resend, "resend", ORANGE, Mark::Cross),
        (ResetKind::Probe, "probe", PURPLE, Mark::Cross),
        (
            ResetKind::GaveUp,
            "gave up (INS not acknowledging)",
            RED,
            Mark::Cross,
        ),
        (
            ResetKind::Withheld,
            "withheld by a limit",
            BROWN,
            Mark::Cross,
        ),
    ];
    let mut p = Plot::new("reset_events", "Reset events", INS_T, "");
    for (k, (kind, name, color, mark)) in kinds.iter().enumerate() {
        p.items.push(Item::points(
            *name,
            *color,
            *mark,
            c.resets
                .iter()
                .filter(|e| e.kind == *kind)
                .map(|e| (e.t, k as f64))
                .collect(),
        ));
    }
    p.y_labels = Some(
        ["send", "ack", "resend", "probe", "gave up", "withheld"]
            .iter()
            .map(|s| s.to_string())
            .collect(),
    );
    p.y_range = Some((-0.5, kinds.len() as f64 - 0.5));
    p.height = 240;
    figures.push(fig(
        p,
        "Every send, acknowledgement, resend and probe, by kind.",
    ));
    let mut first: std::collections::BTreeMap<u16, f64> = Default::default();
    let mut delay = Vec::new();
    for e in &c.resets {
        match e.kind {
            ResetKind::Send => {
                first.insert(e.seq, e.rx);
            }
            ResetKind::Ack => {
                if let Some(t0) = first.remove(&e.seq) {
                    delay.push((e.t, (e.rx - t0) * 1000.0));
                }
            }
            _ => {}
        }
    }
    let mut p = Plot::new("ack_delay", "Acknowledgement delay per set", INS_T, "ms").item(
        Item::points("first send → ack (log clock)", BLUE, Mark::Dot, delay),
    );
    p.height = 240;
    figures.push(fig(
        p,
        "Log time from a set's first send to the INS cycle that acknowledged it: the INS \
         acknowledges in its next status word, so this is at least one INS cycle.",
    ));
    let r = c.resets.iter().fold([0u64; 6], |mut a, e| {
        a[kinds.iter().position(|k| k.0 == e.kind).unwrap_or(0)] += 1;
        a
    });
    Section {
        id: "resets",
        title: "Reset sets",
        intro: format!(
            "{} sets sent, {} acknowledged, {} resends, {} probes, {} give-ups, {} withheld.",
            r[0], r[1], r[2], r[3], r[4], r[5]
        ),
        figures,
        html: String::new(),
    }
}

pub fn measurements(c: &Collector) -> Section {
    let gate_sigma = c.gate().sqrt();
    let mut figures = Vec::new();
    let turns = turns(c);
    for a in Aid::ALL {
        let f = &c.fusions[a as usize];
        if f.is_empty() {
            continue;
        }
        let (unit, k) = match a {
            // The alignment's innovation is an azimuth, as the heading's.
            Aid::Heading | Aid::Alignment => ("arcmin", arcmin(1.0)),
            Aid::Altitude => ("m", 1.0),
            _ => ("m/s", 1.0),
        };
        let p = Plot::new(
            &format!("innovation_{}", a.name()),
            &format!("Innovation: {}", a.name().replace('_', " ")),
            INS_T,
            unit,
        )
        .items([
            Item::band(
                "±1σ (√S)",
                BLUE,
                f.iter()
                    .map(|x| {
                        let s = x.variance.sqrt() * k;
                        (x.t, -s, s)
                    })
                    .collect(),
            ),
            Item::line(
                format!("+gate ({gate_sigma}√S)"),
                ORANGE,
                f.iter()
                    .map(|x| (x.t, gate_sigma * x.variance.sqrt() * k))
                    .collect(),
            ),
            Item::line(
                "−gate",
                ORANGE,
                f.iter()
                    .map(|x| (x.t, -gate_sigma * x.variance.sqrt() * k))
                    .collect(),
            ),
            Item::line(
                "innovation ν",
                BLACK,
                f.iter().map(|x| (x.t, x.innovation * k)).collect(),
            ),
            Item::points(
                "rejected",
                RED,
                Mark::Cross,
                f.iter()
                    .filter(|x| x.rejected)
                    .map(|x| (x.t, x.innovation * k))
                    .collect(),
            ),
        ]);
        let mut p = with_turns(p, &turns);
        // The gate band can dwarf the innovations: the plot shows ±1.2 gates at most.
        let gmax = f
            .iter()
            .map(|x| gate_sigma * x.variance.sqrt() * k)
            .fold(0.0, f64::max);
        let imax = f
            .iter()
            .map(|x| (x.innovation * k).abs())
            .filter(|v| v.is_finite())
            .fold(0.0, f64::max);
        let lim = imax.max(gmax).min(1.2 * gmax).max(1e-12);
        p.y_range = Some((-lim * 1.05, lim * 1.05));
        figures.push(fig(
            p,
            format!(
                "Every fusion of {}: the innovation, its 1σ (√S) and the gate (±{gate_sigma}√S, \
                 beyond which the measurement is rejected; rejected ones as red crosses, \
                 clipped to the plot).",
                a.name()
            ),
        ));
    }
    let mut p = Plot::new(
        "nis",
        "Normalised innovation squared (NIS = ν²/S)",
        INS_T,
        "NIS",
    );
    for (k, a) in Aid::ALL.iter().enumerate() {
        let f = &c.fusions[*a as usize];
        if f.is_empty() {
            continue;
        }
        p.items.push(Item::points(
            a.name(),
            PALETTE[k],
            Mark::Dot,
            f.iter().map(|x| (x.t, x.nis())).collect(),
        ));
    }
    if let (Some(t0), Some(t1)) = (c.nav.first(), c.nav.last()) {
        p.items.push(Item::line(
            "gate",
            RED,
            vec![(t0.t, c.gate()), (t1.t, c.gate())],
        ));
        p.items.push(Item::line(
            "1 (mean of a consistent filter)",
            GREY,
            vec![(t0.t, 1.0), (t1.t, 1.0)],
        ));
    }
    p.y_log = true;
    figures.push(fig(
        p,
        "NIS of every fusion (log scale; at most 2000 drawn per measurement, evenly spaced) \
         with the gate. Its mean over the run should be 1.",
    ));
    Section {
        id: "measurements",
        title: "Measurements: innovations, gates, NIS",
        intro: String::new(),
        figures,
        html: String::new(),
    }
}

/// One engine counter, read from the counters.
type CounterOf = fn(&crate::engine::Counters) -> u64;

/// A counter plotted over time, with its name.
type Named = (String, Box<dyn Fn(&crate::engine::Counters) -> u64>);

/// Counters plotted over time after the per-sensor rejections.
const COUNTERS_AFTER_SENSORS: [(&str, CounterOf); 12] = [
    ("range rejections", |c| c.range_rejected),
    ("out of order", |c| c.out_of_order),
    ("incomplete cycles", |c| c.incomplete_cycles),
    ("orphan frames", |c| c.frames_orphan),
    ("duplicate frames", |c| c.frames_duplicate),
    ("unknown IDs", |c| c.frames_unknown_id),
    ("ID conflicts", |c| c.frames_id_conflict),
    ("restarts", |c| c.restarts),
    ("malformed frames", |c| c.frames_malformed),
    ("error frames", |c| c.frames_error),
    ("outputs saturated", |c| c.outputs_saturated),
    ("outbox overflows", |c| c.outbox_overflow),
];

/// Every counter plotted over time: word faults, each sensor's rejected samples, the rest.
fn counters() -> Vec<Named> {
    let mut v: Vec<Named> = vec![
        ("parity errors (words)".into(), Box::new(|c| c.parity_words)),
        (
            "unusable words (SSM, label)".into(),
            Box::new(|c| c.unusable_words),
        ),
    ];
    for s in Sensor::ALL {
        v.push((
            format!("{} samples rejected", s.label()),
            Box::new(move |c| c.rejected[s]),
        ));
    }
    for (name, get) in COUNTERS_AFTER_SENSORS {
        v.push((name.to_string(), Box::new(get)));
    }
    v
}

pub fn timeline(c: &Collector) -> Section {
    let tl = &c.timeline;
    let mut figures = Vec::new();
    let names = [
        "INIT",
        "ALIGN",
        "NAV_COARSE",
        "NAV_FINE",
        "NO_AIR_DATA",
        "FAULT",
    ];
    let mut p = Plot::new("phase", "Engine phase", LOG_T, "").item(Item::steps(
        "phase",
        BLUE,
        tl.iter().map(|s| (s.rx, s.phase as u8 as f64)).collect(),
    ));
    p.y_labels = Some(names.iter().map(|s| s.to_string()).collect());
    p.y_range = Some((-0.5, 5.5));
    p.height = 240;
    figures.push(fig(
        p,
        "The phase the status frame reports, over the log's clock.",
    ));
    let mut p = Plot::new("health", "Source health", LOG_T, "");
    // One band per sensor, the first at the top.
    for (k, sensor) in Sensor::ALL.iter().rev().enumerate() {
        p.items.push(Item::steps(
            sensor.label(),
            HEALTH_COLOURS[sensor.index() % HEALTH_COLOURS.len()],
            tl.iter()
                .map(|s| {
                    (
                        s.rx,
                        2.0 * k as f64 + if s.health.ok[*sensor] { 1.0 } else { 0.0 },
                    )
                })
                .collect(),
        ));
    }
    p.y_labels = Some(
        Sensor::ALL
            .iter()
            .rev()
            .flat_map(|s| [format!("{} lost", s.label()), format!("{} ok", s.label())])
            .collect(),
    );
    p.y_range = Some((-0.5, 2.0 * Sensor::N as f64 - 0.5));
    p.height = 240;
    figures.push(fig(
        p,
        "Whether each source is alive, as the engine judges it.",
    ));
    let last = tl.last().map(|s| s.counters).unwrap_or_default();
    let mut p = Plot::new(
        "rejections",
        "Rejections and faults (cumulative)",
        LOG_T,
        "count",
    );
    let mut zero: Vec<String> = Vec::new();
    let all = counters();
    for (k, (name, get)) in all.iter().enumerate() {
        if get(&last) == 0 {
            zero.push(name.clone());
            continue;
        }
        p.items.push(Item::steps(
            name.as_str(),
            PALETTE[k % PALETTE.len()],
            tl.iter().map(|s| (s.rx, get(&s.counters) as f64)).collect(),
        ));
    }
    let rej = tl.last().map_or(0, |s| s.rejected_innovations);
    if rej > 0 {
        p.items.push(Item::steps(
            "innovations rejected by the gate",
            BLACK,
            tl.iter()
                .map(|s| (s.rx, s.rejected_innovations as f64))
                .collect(),
        ));
    } else {
        zero.push("innovations rejected by the gate".into());
    }
    let caption = if zero.is_empty() {
        "Every counter of a rejection or fault, cumulative.".to_string()
    } else {
        format!(
            "Every counter of a rejection or fault that counted anything, cumulative; zero \
             throughout: {}.",
            zero.join(", ")
        )
    };
    if p.data_series() > 0 {
        figures.push(fig(p, caption));
    }
    Section {
        id: "timeline",
        title: "Phase and fault timeline",
        intro: if p_zero_note(&zero) {
            "No rejection or fault counter moved in this log.".into()
        } else {
            String::new()
        },
        figures,
        html: String::new(),
    }
}

fn p_zero_note(zero: &[String]) -> bool {
    zero.len() == counters().len() + 1
}

pub fn frames(c: &Collector, table: String) -> Section {
    let mut p = Plot::new(
        "frame_rates",
        "Frames received per second",
        LOG_T,
        "frames/s",
    );
    let lo = *c.rates.keys().next().unwrap_or(&0);
    let mut hi = *c.rates.keys().last().unwrap_or(&0);
    // The last second of the log is cut short where the log ends: its count is no rate.
    let end = c.t0.map_or(0.0, |t0| c.t_last - t0);
    if hi > lo && end < hi as f64 + 1.0 {
        hi -= 1;
    }
    let mut caption =
        "Frames per 1 s bin of the log's clock (the last, partial second left out).".to_string();
    for (k, name) in CATEGORIES.iter().enumerate() {
        if c.rates.values().all(|r| r[k] == 0) {
            continue;
        }
        if *name == "other" {
            caption += " \"other\": frames of no source and not the gateway's (unknown IDs \
                         among them).";
        }
        let pts = (lo..=hi)
            .map(|b| (b as f64 + 0.5, c.rates.get(&b).map_or(0, |r| r[k]) as f64))
            .collect();
        p.items.push(Item::line(*name, PALETTE[k], pts));
    }
    Section {
        id: "frames",
        title: "Frames: rates and drops per source",
        intro: "Frames per second of log time, by sender (the gateway's own frames as the log \
                holds them); the table gives each source's cycles and the cycles missing by \
                their sample times."
            .into(),
        figures: vec![fig(p, caption)],
        html: table,
    }
}

pub fn wind(c: &Collector) -> Section {
    let n = &c.nav;
    let mut p = Plot::new("wind", "Wind estimate", INS_T, "m/s").items([
        Item::band(
            "east ±1σ",
            RED,
            n.iter()
                .map(|s| {
                    let w = s.sol.wind_en_mps[0];
                    (s.t, w - s.sigma[WIND_ID], w + s.sigma[WIND_ID])
                })
                .collect(),
        ),
        Item::band(
            "north ±1σ",
            BLUE,
            n.iter()
                .map(|s| {
                    let w = s.sol.wind_en_mps[1];
                    (s.t, w - s.sigma[WIND_ID + 1], w + s.sigma[WIND_ID + 1])
                })
                .collect(),
        ),
        Item::line(
            "east",
            RED,
            n.iter().map(|s| (s.t, s.sol.wind_en_mps[0])).collect(),
        ),
        Item::line(
            "north",
            BLUE,
            n.iter().map(|s| (s.t, s.sol.wind_en_mps[1])).collect(),
        ),
    ]);
    if !c.truth_errors.is_empty() {
        p.items.push(Item::line(
            "east, truth (steady)",
            ORANGE,
            c.truth_errors
                .iter()
                .map(|e| (e.t, e.wind_truth[0]))
                .collect(),
        ));
        p.items.push(Item::line(
            "north, truth (steady)",
            CYAN,
            c.truth_errors
                .iter()
                .map(|e| (e.t, e.wind_truth[1]))
                .collect(),
        ));
    }
    p.height = 320;
    Section {
        id: "wind",
        title: "Wind",
        intro: String::new(),
        figures: vec![fig(
            p,
            "The filter's wind states (the steady wind; gusts are white to the filter) with 1σ.",
        )],
        html: String::new(),
    }
}

pub fn latency(c: &Collector, note: &str) -> Section {
    let mut figures = Vec::new();
    if c.latency_measured() {
        let mut p = Plot::new("latency", "Gateway frame latency", LOG_T, "ms");
        for (cmd, name, color) in [
            (true, "commands (resets, drift)", RED),
            (false, "outputs", BLUE),
        ] {
            p.items.push(Item::points(
                name,
                color,
                Mark::Dot,
                c.latency
                    .iter()
                    .filter(|l| l.command == cmd)
                    .map(|l| (l.rx, l.latency_s * 1000.0))
                    .collect(),
            ));
        }
        figures.push(fig(
            p,
            "Log stamp of each gateway frame minus the receive time of the frame that caused it \
             (the replay's stamp of the same frame).",
        ));
    }
    Section {
        id: "latency",
        title: "Latency",
        intro: note.to_string(),
        figures,
        html: String::new(),
    }
}

pub fn truth(c: &Collector) -> Option<Section> {
    let e = &c.truth_errors;
    if e.is_empty() {
        return None;
    }
    let turns = turns(c);
    let mut figures = Vec::new();
    let p = Plot::new(
        "true_horizontal_error",
        "True horizontal position error",
        INS_T,
        "m",
    )
    .items([
        Item::line(
            "3σ (filter)",
            ORANGE,
            e.iter()
                .map(|x| (x.t, 3.0 * x.sig_pos[0].hypot(x.sig_pos[1])))
                .collect(),
        ),
        Item::line(
            "true error",
            BLUE,
            e.iter().map(|x| (x.t, x.horizontal())).collect(),
        ),
    ]);
    figures.push(fig(
        with_turns(p, &turns),
        "The corrected solution against the truth, with the filter's 3σ (horizontal).",
    ));
    let pair = |id: &str,
                title: &str,
                unit: &str,
                names: [&str; 2],
                err: &dyn Fn(&super::collect::TruthError, usize) -> f64,
                sig: &dyn Fn(&super::collect::TruthError, usize) -> f64| {
        let mut p = Plot::new(id, title, INS_T, unit);
        for (k, color) in [BLUE, RED].into_iter().enumerate() {
            p.items.push(Item::band(
                format!("±3σ {}", names[k]),
                color,
                e.iter()
                    .map(|x| (x.t, -3.0 * sig(x, k), 3.0 * sig(x, k)))
                    .collect(),
            ));
        }
        for (k, color) in [BLUE, RED].into_iter().enumerate() {
            p.items.push(Item::line(
                names[k],
                color,
                e.iter().map(|x| (x.t, err(x, k))).collect(),
            ));
        }
        with_turns(p, &turns)
    };
    figures.push(fig(
        pair(
            "true_position_error",
            "True position error",
            "m",
            ["north", "east"],
            &|x, k| x.pos[k],
            &|x, k| x.sig_pos[k],
        ),
        "North and east errors against ±3σ.",
    ));
    figures.push(fig(
        pair(
            "true_velocity_error",
            "True velocity error",
            "m/s",
            ["north", "east"],
            &|x, k| x.vel[1 - k],
            &|x, k| x.sig_vel[1 - k],
        ),
        "Ground velocity errors against ±3σ.",
    ));
    let p = Plot::new("true_altitude_error", "True altitude error", INS_T, "m").items([
        Item::band(
            "±3σ",
            PURPLE,
            e.iter()
                .map(|x| (x.t, -3.0 * x.sig_pos[2], 3.0 * x.sig_pos[2]))
                .collect(),
        ),
        Item::line(
            "altitude",
            PURPLE,
            e.iter().map(|x| (x.t, x.pos[2])).collect(),
        ),
    ]);
    figures.push(fig(with_turns(p, &turns), "Altitude error against ±3σ."));
    let p = Plot::new("true_heading_error", "True heading error", INS_T, "arcmin").items([
        Item::band(
            "±3σ φU",
            GREEN,
            e.iter()
                .map(|x| {
                    (
                        x.t,
                        -3.0 * arcmin(x.sig_heading),
                        3.0 * arcmin(x.sig_heading),
                    )
                })
                .collect(),
        ),
        Item::line(
            "heading",
            GREEN,
            e.iter().map(|x| (x.t, arcmin(x.heading))).collect(),
        ),
    ]);
    figures.push(fig(
        with_turns(p, &turns),
        "Corrected heading against the true air-relative heading, with 3σ of the azimuth φU (the \
         heading error equals φU only in level flight; pitch mixes in the tilts).",
    ));
    let mut p = Plot::new(
        "nees",
        "NEES, horizontal velocity and position (4 dof)",
        INS_T,
        "NEES",
    )
    .item(Item::line(
        "NEES",
        BLUE,
        e.iter().map(|x| (x.t, x.nees)).collect(),
    ));
    if let (Some(a), Some(b)) = (e.first(), e.last()) {
        p.items.push(Item::line(
            "4 (its mean if consistent)",
            GREY,
            vec![(a.t, 4.0), (b.t, 4.0)],
        ));
        p.items.push(Item::line(
            "9.49 (95 % of χ²₄)",
            RED,
            vec![(a.t, 9.49), (b.t, 9.49)],
        ));
    }
    p.y_log = true;
    figures.push(fig(
        with_turns(p, &turns),
        "Normalised estimation error squared at each truth instant.",
    ));
    Some(Section {
        id: "truth",
        title: "True errors (rig truth)",
        intro: format!(
            "{} of {} truth rows matched to INS cycles by source time.",
            e.len(),
            c.truth_rows
        ),
        figures,
        html: String::new(),
    })
}
