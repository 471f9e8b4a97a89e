//! Whether a wire can carry a flight: before the rig flies a scenario through a gateway
//! configuration, the flight's extremes (speed, altitude, attitude, latitude, specific force,
//! body rates) are held against the range of every mapped signal. A flight the wire cannot
//! carry for navigation (a velocity, airspeed, altitude or position word, a corrected output, a
//! reset) is refused with the reason; one that only clips an acceleration, a rate, the vertical
//! velocity or an informational field is flown with a warning (and its saturations counted).

use crate::codec::catalog::Catalog;
use crate::engine::config::GatewayConfig;
use crate::nav::earth;
use crate::sim::scenario::Scenario;
use crate::sim::trajectory::Trajectory;
use crate::wire::Group;
use crate::wire::fields::Need;
use crate::wire::output::reset;
use crate::wire::{Command, CompiledGroup, Output, Term};

/// The extremes of a flight.
#[derive(Debug, Clone, Copy, Default)]
pub struct Extremes {
    pub speed: f64,
    /// Largest |component| of the ground velocity east, north, up.
    pub vel: [f64; 3],
    pub alt_min: f64,
    pub alt_max: f64,
    pub lat_abs: f64,
    pub pitch_abs: f64,
    pub roll_abs: f64,
    /// Largest |body specific force| along right, forward, up (m/s²).
    pub f_body: [f64; 3],
    /// Largest |body rate| about right, forward, up (rad/s).
    pub w_body: [f64; 3],
}

impl Extremes {
    pub fn of(scenario: &Scenario) -> Self {
        let mut traj = Trajectory::new(scenario);
        let mut e = Extremes {
            alt_min: f64::INFINITY,
            alt_max: f64::NEG_INFINITY,
            ..Extremes::default()
        };
        let mut s = Some(traj.sample());
        while let Some(p) = s {
            e.speed = e.speed.max(p.speed());
            for i in 0..3 {
                e.vel[i] = e.vel[i].max(p.vel[i].abs());
            }
            e.alt_min = e.alt_min.min(p.h);
            e.alt_max = e.alt_max.max(p.h);
            e.lat_abs = e.lat_abs.max(p.lat.abs());
            e.pitch_abs = e.pitch_abs.max(p.pitch.abs());
            e.roll_abs = e.roll_abs.max(p.roll.abs());
            let f = p.specific_force_body();
            let w = p.omega_ib_body();
            for i in 0..3 {
                e.f_body[i] = e.f_body[i].max(f[i].abs());
                e.w_body[i] = e.w_body[i].max(w[i].abs());
            }
            s = traj.step();
        }
        e
    }
}

/// Why a flight does not fit, or what it clips.
#[derive(Debug, Clone, PartialEq)]
pub struct Finding {
    /// Config key of the field (`ins.fields.vel_n`).
    pub key: String,
    pub signal: String,
    pub reason: String,
    /// Refused (navigation would be wrong), rather than flown with a warning.
    pub fatal: bool,
}

impl std::fmt::Display for Finding {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "`{}` ({}): {}", self.key, self.signal, self.reason)
    }
}

/// The SI range a term's signal carries.
fn term_range(c: &Catalog, t: &Term) -> (f64, f64, String) {
    let Some(m) = c.get(t.message) else {
        return (f64::NEG_INFINITY, f64::INFINITY, String::new());
    };
    let s = &m.signals[t.slot];
    let (lo, hi) = s.codec.raw_limits();
    let a = t.conv.to_si(lo * s.codec.factor + s.codec.offset);
    let b = t.conv.to_si(hi * s.codec.factor + s.codec.offset);
    (a.min(b), a.max(b), format!("{}.{}", m.name, s.name))
}

/// Headroom over the flight's values: INS errors and noise, wind (m/s), and a margin.
const SPEED_MARGIN: f64 = 50.0;
const ALT_MARGIN: f64 = 2000.0;

/// Every finding for `scenario` on `gw`'s wire, fatal ones first.
pub fn check(gw: &GatewayConfig, scenario: &Scenario) -> Vec<Finding> {
    let e = Extremes::of(scenario);
    let c = &gw.catalog;
    let mut out = Vec::new();
    let wind = {
        let w = gw.sources.wind(crate::nav::params::WindModelId::II);
        let kmh = |x: f64| x / 3.6;
        3.0 * (kmh(w.mean_sigma_kmh[0]).hypot(kmh(w.mean_sigma_kmh[1]))
            + kmh(w.lf_sigma_kmh[0]).hypot(kmh(w.lf_sigma_kmh[1])))
    };
    let mut need = |g: &CompiledGroup,
                    key: &str,
                    field: &str,
                    peak: f64,
                    what: &str,
                    fatal: bool| {
        let Some(i) = g.group.index(field) else {
            return;
        };
        let Some(t) = g.fields[i].first() else {
            return;
        };
        let (lo, hi, name) = term_range(c, t);
        if peak > hi || -peak < lo {
            let unit = t.conv.quantity.si_unit();
            out.push(Finding {
                key: format!("{key}.{field}"),
                signal: name,
                reason: format!(
                    "the flight needs {what} up to {peak:.4} {unit}, the signal carries [{lo:.4}, {hi:.4}] {unit}"
                ),
                fatal,
            });
        }
    };
    let vmax = |i: usize| e.vel[i] + SPEED_MARGIN;
    let alt = e.alt_max.max(-e.alt_min) + ALT_MARGIN;
    // Copies (standard words beside the fine ones a source maps) clip as standard equipment
    // does, e.g. 365 and 333 in a fighter's pull-out: not checked here; the rig counts their
    // saturations.
    let groups = gw
        .compiled
        .values()
        .map(|s| &s.fields)
        .chain(&gw.outputs[Output::Nav.index()..=Output::Nav.index()])
        .map(|g| (g, g.group.key().to_string(), true));
    for (g, key, can_fail) in groups {
        let mut need = |field: &str, peak: f64, what: &str, fatal: bool| {
            need(g, &key, field, peak, what, fatal && can_fail)
        };
        need("vel_e", vmax(0), "an east velocity", true);
        need("vel_n", vmax(1), "a north velocity", true);
        // The vertical velocity enters the error model's coefficients and the corrected output,
        // not a measurement: clipping it in a dive costs little, and warns.
        need("vel_u", vmax(2), "a vertical velocity", false);
        need("alt", alt, "an altitude", true);
        need("lat", e.lat_abs, "a latitude", true);
        need("pitch", e.pitch_abs, "a pitch", true);
        need("roll", e.roll_abs, "a roll", true);
        need(
            "f_right",
            e.f_body[0] * 1.05,
            "a lateral specific force",
            false,
        );
        need(
            "f_forward",
            e.f_body[1] * 1.05,
            "a longitudinal specific force",
            false,
        );
        need("f_up", e.f_body[2] * 1.05, "a normal specific force", false);
        need("rate_pitch", e.w_body[0] * 1.05, "a pitch rate", false);
        need("rate_roll", e.w_body[1] * 1.05, "a roll rate", false);
        need("rate_yaw", e.w_body[2] * 1.05, "a yaw rate", false);
        need(
            "tas",
            e.speed + wind + SPEED_MARGIN,
            "a true airspeed",
            true,
        );
        need(
            "cas",
            e.speed + wind + SPEED_MARGIN,
            "a computed airspeed",
            false,
        );
        need("baro_alt", alt, "a pressure altitude", true);
        need("alt_rate", vmax(2), "an altitude rate", false);
    }
    // A longitude reset must carry the position limit at the flight's highest latitude.
    let r = &gw.commands[Command::Reset.index()];
    if let Some(t) = r.fields.get(reset::DLON).and_then(|f| f.first()) {
        let (_, hi, name) = term_range(c, t);
        let limit = gw.file.limits.position_m;
        let need_rad = limit / (earth::r_prime_vertical(e.lat_abs) * e.lat_abs.cos());
        if need_rad > hi {
            out.push(Finding {
                key: format!("{}.dlon", Group::Command(Command::Reset).key()),
                signal: name,
                reason: format!(
                    "at the flight's {:.2}° latitude a {limit} m position reset (limits.position_m) is {need_rad:.4} rad of longitude, the signal carries ±{hi:.4} rad: fly further from the pole",
                    e.lat_abs.to_degrees()
                ),
                fatal: true,
            });
        }
    }
    // Optional fields only warn.
    for f in &mut out {
        if let Some((g, field)) = f.key.rsplit_once('.') {
            let opt = Group::all()
                .filter(|x| !matches!(x, Group::Command(_)))
                .find(|x| x.key() == g)
                .and_then(|x| x.index(field).map(|i| x.specs()[i].need))
                == Some(Need::Optional);
            if opt && g != Group::Output(Output::Nav).key() {
                f.fatal = false;
            }
        }
    }
    out.sort_by_key(|f| !f.fatal);
    out
}

/// [`check`], as a verb that flies the scenario wants it: an error naming every fatal finding,
/// else the warnings (to print).
pub fn enforce(gw: &GatewayConfig, scenario: &Scenario) -> Result<Vec<Finding>, String> {
    let all = check(gw, scenario);
    let fatal: Vec<String> = all
        .iter()
        .filter(|f| f.fatal)
        .map(|f| f.to_string())
        .collect();
    if fatal.is_empty() {
        Ok(all)
    } else {
        Err(format!(
            "{}: this wire cannot carry scenario `{}`:\n  {}",
            gw.origin(),
            scenario.name,
            fatal.join("\n  ")
        ))
    }
}
