//! Flight scenarios: a start condition plus a list of manoeuvre segments, read from TOML.
//!
//! Units are part of every key name (`_deg`, `_m`, `_mps`, `_mps2`, `_s`, `_g`); a key with any
//! other suffix is an unknown field and is refused, so `duration_min = 3` cannot silently be
//! read as seconds. Angles are degrees in TOML; [`Start`] keeps them in degrees too (the
//! trajectory converts).
//!
//! This module holds the types (serde derives) and the checks of each value
//! ([`Scenario::check`]); whether the flight can be flown is the trajectory planner's to say
//! ([`crate::sim::trajectory::Trajectory::try_new`]), and reading a file, which asks both, is
//! [`crate::sim::scenario_file`].
//!
//! # Segment kinds (`kind = "..."`)
//!
//! Every segment starts and ends in straight, level, wings-level flight with no tangential
//! acceleration, so joints are always smooth; each segment ramps its own controls in and out
//! over `transition_s` (scenario key, default 3 s) with smooth edges (zero slope and curvature
//! at both ends). The vertical rate of climbs, descents and the landing ramps over at least
//! `transition_s` and long enough that the vertical acceleration stays within
//! `vertical_accel_g` (scenario key, default 0.5 g): a 45 m/s climb rate then takes ≈ 18 s to
//! establish instead of a 3 g pull.
//!
//! | kind | keys | ends when |
//! |---|---|---|
//! | `accelerate` | `to_speed_mps`, `accel_mps2` | speed reached |
//! | `climb`, `descend` | `to_alt_m`, `rate_mps` (vertical), optional `to_speed_mps` + `accel_mps2` | altitude and speed both reached |
//! | `level_turn` | `load_factor` (> 1), `direction` = `"left"`/`"right"`, one of `duration_s`, `heading_change_deg`, `until_s` | time or heading change done |
//! | `pull_up` | `normal_accel_g` (> 1), `pitch_change_deg`, optional `hold_s` (0), `push_g` (0) | back level |
//! | `dive` | `normal_accel_g` (> 1), `pitch_change_deg`, optional `hold_s` (0), `push_g` (0) | back level |
//! | `cruise` | one of `duration_s`, `until_s` | time |
//! | `land` | `to_alt_m`, `to_speed_mps`, one of `duration_s`, `until_s` | time (descent and deceleration stretched over the segment) |
//!
//! `until_s` is an absolute time since the scenario start; it lets the paper's events land at
//! the paper's times whatever the preceding segments took.
//!
//! `pull_up`: pull at a constant excess load factor so that the load factor peaks at
//! `normal_accel_g`, climb straight at `pitch_change_deg` for `hold_s`, then push over back to
//! level. `dive`: push over to a `pitch_change_deg` dive, dive straight for `hold_s`, then pull
//! out at `normal_accel_g` back to level. The push-over flies `n = cos γ + (push_g − 1)`, i.e. a
//! load factor of `push_g` when it starts from level flight. Speed is held constant in both (the
//! model is kinematic; thrust and drag are assumed to balance).
//!
//! The "ground" is the ellipsoid (h = 0): there is no terrain model, so altitudes must stay in
//! [0, 30 000] m.

use std::fmt;

use serde::Deserialize;

use crate::config::{Invalid, positive};

/// Highest altitude a scenario may reach (m); above it the model (and the air data) is out of
/// its range.
pub const MAX_ALT_M: f64 = 30_000.0;
/// Largest flight-path angle a climb or descent may imply (rad): beyond it `asin(ḣ/V)` leaves
/// the regime this kinematic model is meant for.
pub const MAX_FLIGHT_PATH_RAD: f64 = 60.0 * std::f64::consts::PI / 180.0;
/// Largest load factor accepted (turns and pull-ups).
pub const MAX_LOAD_FACTOR: f64 = 15.0;

/// Turn direction. Right = clockwise seen from above = heading increases = right wing down
/// (positive roll).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum TurnDirection {
    Left,
    Right,
}

impl TurnDirection {
    /// +1 for right (heading increases), −1 for left.
    pub fn sign(self) -> f64 {
        match self {
            TurnDirection::Left => -1.0,
            TurnDirection::Right => 1.0,
        }
    }
}

impl fmt::Display for TurnDirection {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            TurnDirection::Left => "left",
            TurnDirection::Right => "right",
        })
    }
}

/// Initial condition: straight, level, unaccelerated flight.
///
/// The trajectory starts airborne; a take-off is modelled as starting just after lift-off at a
/// low altitude and speed (a ground roll has no flight path for the kinematic model).
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Start {
    pub lat_deg: f64,
    pub lon_deg: f64,
    /// Height above the WGS-84 ellipsoid (m).
    pub alt_m: f64,
    /// True heading, clockwise from north (deg).
    pub heading_deg: f64,
    /// Ground speed (m/s), > 0.
    pub speed_mps: f64,
}

/// One manoeuvre. See the module documentation for the meaning of each kind.
///
/// Read through [`SegmentKeys`], every key a segment may have, rather than by serde's
/// internally tagged derive: that one buffers the table before choosing the variant, and an
/// error inside a segment then names only `segments[3]`, at the line of the first segment.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(try_from = "SegmentKeys")]
pub enum Segment {
    Accelerate {
        to_speed_mps: f64,
        accel_mps2: f64,
    },
    Climb {
        to_alt_m: f64,
        rate_mps: f64,
        to_speed_mps: Option<f64>,
        accel_mps2: Option<f64>,
    },
    Descend {
        to_alt_m: f64,
        rate_mps: f64,
        to_speed_mps: Option<f64>,
        accel_mps2: Option<f64>,
    },
    LevelTurn {
        load_factor: f64,
        direction: TurnDirection,
        duration_s: Option<f64>,
        heading_change_deg: Option<f64>,
        until_s: Option<f64>,
    },
    PullUp {
        normal_accel_g: f64,
        pitch_change_deg: f64,
        hold_s: Option<f64>,
        push_g: Option<f64>,
    },
    Dive {
        normal_accel_g: f64,
        pitch_change_deg: f64,
        hold_s: Option<f64>,
        push_g: Option<f64>,
    },
    Cruise {
        duration_s: Option<f64>,
        until_s: Option<f64>,
    },
    Land {
        to_alt_m: f64,
        to_speed_mps: f64,
        duration_s: Option<f64>,
        until_s: Option<f64>,
    },
}

impl Segment {
    /// The segment's kind.
    pub fn segment_kind(&self) -> SegmentKind {
        use SegmentKind as K;
        match self {
            Segment::Accelerate { .. } => K::Accelerate,
            Segment::Climb { .. } => K::Climb,
            Segment::Descend { .. } => K::Descend,
            Segment::LevelTurn { .. } => K::LevelTurn,
            Segment::PullUp { .. } => K::PullUp,
            Segment::Dive { .. } => K::Dive,
            Segment::Cruise { .. } => K::Cruise,
            Segment::Land { .. } => K::Land,
        }
    }

    /// The TOML `kind` string.
    pub fn kind(&self) -> &'static str {
        self.segment_kind().name()
    }
}

/// The `kind` of a segment.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SegmentKind {
    Accelerate,
    Climb,
    Descend,
    LevelTurn,
    PullUp,
    Dive,
    Cruise,
    Land,
}

impl SegmentKind {
    pub const ALL: [SegmentKind; 8] = [
        SegmentKind::Accelerate,
        SegmentKind::Climb,
        SegmentKind::Descend,
        SegmentKind::LevelTurn,
        SegmentKind::PullUp,
        SegmentKind::Dive,
        SegmentKind::Cruise,
        SegmentKind::Land,
    ];

    /// The TOML `kind` string (serde's `snake_case` name).
    pub fn name(self) -> &'static str {
        use SegmentKind::*;
        match self {
            Accelerate => "accelerate",
            Climb => "climb",
            Descend => "descend",
            LevelTurn => "level_turn",
            PullUp => "pull_up",
            Dive => "dive",
            Cruise => "cruise",
            Land => "land",
        }
    }

    /// Why `key` is refused in a segment of this kind, with the keys it takes, worded as serde
    /// words an unknown field (so the loader's key path ends at `key`).
    pub fn unknown_key(self, key: &str) -> String {
        let (required, optional) = self.keys();
        let valid: Vec<&str> = required.iter().chain(optional).copied().collect();
        format!(
            "unknown field `{key}` for a {} segment (units are part of key names), expected \
             one of: kind, {}",
            self.name(),
            valid.join(", ")
        )
    }

    /// The keys a segment of this kind takes besides `kind`: required, then optional.
    fn keys(self) -> (&'static [&'static str], &'static [&'static str]) {
        use SegmentKind::*;
        match self {
            Accelerate => (&["to_speed_mps", "accel_mps2"], &[]),
            Climb | Descend => (&["to_alt_m", "rate_mps"], &["to_speed_mps", "accel_mps2"]),
            LevelTurn => (
                &["load_factor", "direction"],
                &["duration_s", "heading_change_deg", "until_s"],
            ),
            PullUp | Dive => (
                &["normal_accel_g", "pitch_change_deg"],
                &["hold_s", "push_g"],
            ),
            Cruise => (&[], &["duration_s", "until_s"]),
            Land => (&["to_alt_m", "to_speed_mps"], &["duration_s", "until_s"]),
        }
    }
}

/// Every key any segment may have, each typed; [`Segment`]'s conversion keeps those of its
/// kind and refuses the others. Errors name the key as serde does (`missing field `x``,
/// `unknown field `x``), so the loader's key path ends at that key.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SegmentKeys {
    pub kind: SegmentKind,
    pub to_speed_mps: Option<f64>,
    pub accel_mps2: Option<f64>,
    pub to_alt_m: Option<f64>,
    pub rate_mps: Option<f64>,
    pub load_factor: Option<f64>,
    pub direction: Option<TurnDirection>,
    pub duration_s: Option<f64>,
    pub heading_change_deg: Option<f64>,
    pub until_s: Option<f64>,
    pub normal_accel_g: Option<f64>,
    pub pitch_change_deg: Option<f64>,
    pub hold_s: Option<f64>,
    pub push_g: Option<f64>,
}

impl SegmentKeys {
    /// The keys given, besides `kind`.
    fn given(&self) -> Vec<&'static str> {
        let numbers = [
            ("to_speed_mps", self.to_speed_mps),
            ("accel_mps2", self.accel_mps2),
            ("to_alt_m", self.to_alt_m),
            ("rate_mps", self.rate_mps),
            ("load_factor", self.load_factor),
            ("duration_s", self.duration_s),
            ("heading_change_deg", self.heading_change_deg),
            ("until_s", self.until_s),
            ("normal_accel_g", self.normal_accel_g),
            ("pitch_change_deg", self.pitch_change_deg),
            ("hold_s", self.hold_s),
            ("push_g", self.push_g),
        ];
        let mut given: Vec<&'static str> = numbers
            .into_iter()
            .filter(|(_, v)| v.is_some())
            .map(|(k, _)| k)
            .collect();
        if self.direction.is_some() {
            given.push("direction");
        }
        given
    }
}

impl TryFrom<SegmentKeys> for Segment {
    type Error = String;

    fn try_from(k: SegmentKeys) -> Result<Segment, String> {
        let kind = k.kind;
        let (required, optional) = kind.keys();
        let name = kind.name();
        if let Some(extra) = k
            .given()
            .into_iter()
            .find(|g| !required.contains(g) && !optional.contains(g))
        {
            return Err(kind.unknown_key(extra));
        }
        let need = |v: Option<f64>, key: &str| {
            v.ok_or_else(|| format!("missing field `{key}` (required in a {name} segment)"))
        };
        use SegmentKind as K;
        Ok(match kind {
            K::Accelerate => Segment::Accelerate {
                to_speed_mps: need(k.to_speed_mps, "to_speed_mps")?,
                accel_mps2: need(k.accel_mps2, "accel_mps2")?,
            },
            K::Climb => Segment::Climb {
                to_alt_m: need(k.to_alt_m, "to_alt_m")?,
                rate_mps: need(k.rate_mps, "rate_mps")?,
                to_speed_mps: k.to_speed_mps,
                accel_mps2: k.accel_mps2,
            },
            K::Descend => Segment::Descend {
                to_alt_m: need(k.to_alt_m, "to_alt_m")?,
                rate_mps: need(k.rate_mps, "rate_mps")?,
                to_speed_mps: k.to_speed_mps,
                accel_mps2: k.accel_mps2,
            },
            K::LevelTurn => Segment::LevelTurn {
                load_factor: need(k.load_factor, "load_factor")?,
                direction: k.direction.ok_or_else(|| {
                    format!("missing field `direction` (required in a {name} segment)")
                })?,
                duration_s: k.duration_s,
                heading_change_deg: k.heading_change_deg,
                until_s: k.until_s,
            },
            K::PullUp => Segment::PullUp {
                normal_accel_g: need(k.normal_accel_g, "normal_accel_g")?,
                pitch_change_deg: need(k.pitch_change_deg, "pitch_change_deg")?,
                hold_s: k.hold_s,
                push_g: k.push_g,
            },
            K::Dive => Segment::Dive {
                normal_accel_g: need(k.normal_accel_g, "normal_accel_g")?,
                pitch_change_deg: need(k.pitch_change_deg, "pitch_change_deg")?,
                hold_s: k.hold_s,
                push_g: k.push_g,
            },
            K::Cruise => Segment::Cruise {
                duration_s: k.duration_s,
                until_s: k.until_s,
            },
            K::Land => Segment::Land {
                to_alt_m: need(k.to_alt_m, "to_alt_m")?,
                to_speed_mps: need(k.to_speed_mps, "to_speed_mps")?,
                duration_s: k.duration_s,
                until_s: k.until_s,
            },
        })
    }
}

fn default_ins_rate_hz() -> f64 {
    50.0
}

fn default_transition_s() -> f64 {
    3.0
}

fn default_vertical_accel_g() -> f64 {
    0.5
}

/// A flight: where it starts and what it does.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Scenario {
    pub name: String,
    pub start: Start,
    /// Sample rate of the truth (and of the INS that consumes it), Hz. Default 50.
    #[serde(default = "default_ins_rate_hz")]
    pub ins_rate_hz: f64,
    /// Length of each control ramp (roll-in, roll-out, acceleration onset …), s. Default 3.
    #[serde(default = "default_transition_s")]
    pub transition_s: f64,
    /// Peak vertical acceleration (in g) used to enter and leave climbs, descents and the
    /// landing: it sets their vertical-rate ramps, which are longer than `transition_s` when a
    /// fast vertical rate would otherwise need a hard pull. Default 0.5.
    #[serde(default = "default_vertical_accel_g")]
    pub vertical_accel_g: f64,
    pub segments: Vec<Segment>,
}

impl Scenario {
    /// Checks each value (range, finiteness, keys that go together) without flying the
    /// scenario; [`crate::sim::trajectory::Trajectory::try_new`] runs this first and then
    /// plans the flight.
    pub fn check(&self) -> Result<(), Invalid> {
        check_values(self)
    }
}

/// Range checks on a value (`lo`/`hi` inclusive unless `open`).
struct Check {
    path: String,
}

impl Check {
    fn fail(&self, k: &str, reason: String) -> Invalid {
        let key = if self.path.is_empty() {
            k.to_string()
        } else {
            format!("{}.{k}", self.path)
        };
        Invalid::new(key, reason)
    }

    fn finite(&self, k: &str, x: f64) -> Result<(), Invalid> {
        if x.is_finite() {
            Ok(())
        } else {
            Err(self.fail(k, format!("must be a finite number, got {x}")))
        }
    }

    fn range(&self, k: &str, x: f64, lo: f64, hi: f64, unit: &str) -> Result<(), Invalid> {
        self.finite(k, x)?;
        if (lo..=hi).contains(&x) {
            Ok(())
        } else {
            Err(self.fail(
                k,
                format!("must be within [{lo}, {hi}] {unit}, got {x} {unit}"),
            ))
        }
    }

    fn altitude(&self, k: &str, x: f64) -> Result<(), Invalid> {
        self.finite(k, x)?;
        if x < 0.0 {
            Err(self.fail(
                k,
                format!("{x} m is below the ground (h = 0 on the ellipsoid)"),
            ))
        } else if x > MAX_ALT_M {
            Err(self.fail(k, format!("{x} m is above the {MAX_ALT_M} m ceiling")))
        } else {
            Ok(())
        }
    }

    fn speed(&self, k: &str, x: f64) -> Result<(), Invalid> {
        self.finite(k, x)?;
        if x <= 0.0 {
            Err(self.fail(
                k,
                format!("speed must be > 0 (the model needs a flight path), got {x} m/s"),
            ))
        } else if x > 1500.0 {
            Err(self.fail(k, format!("speed {x} m/s exceeds 1500 m/s")))
        } else {
            Ok(())
        }
    }

    fn load_factor(&self, k: &str, n: f64) -> Result<(), Invalid> {
        self.finite(k, n)?;
        if n <= 1.0 {
            Err(self.fail(
                k,
                format!("load factor must be > 1 (1 g is straight flight), got {n}"),
            ))
        } else if n > MAX_LOAD_FACTOR {
            Err(self.fail(k, format!("load factor {n} exceeds {MAX_LOAD_FACTOR}")))
        } else {
            Ok(())
        }
    }

    fn exactly_one(&self, opts: &[(&str, Option<f64>)]) -> Result<(), Invalid> {
        let given: Vec<&str> = opts
            .iter()
            .filter(|(_, v)| v.is_some())
            .map(|(k, _)| *k)
            .collect();
        let names: Vec<&str> = opts.iter().map(|(k, _)| *k).collect();
        match given.len() {
            1 => Ok(()),
            0 => Err(self.fail(
                names[0],
                format!("missing field: give exactly one of {}", names.join(", ")),
            )),
            _ => Err(self.fail(
                given[1],
                format!(
                    "conflicting fields: give exactly one of {}, not {}",
                    names.join(", "),
                    given.join(" and ")
                ),
            )),
        }
    }

    fn duration(&self, k: &str, x: Option<f64>) -> Result<(), Invalid> {
        match x {
            Some(x) => {
                self.finite(k, x)?;
                if x > 0.0 {
                    Ok(())
                } else {
                    Err(self.fail(k, format!("duration must be > 0 s, got {x} s")))
                }
            }
            None => Ok(()),
        }
    }

    fn until(&self, k: &str, x: Option<f64>) -> Result<(), Invalid> {
        match x {
            Some(x) => positive(k, x).map_err(|e| self.fail(k, e.reason)),
            None => Ok(()),
        }
    }
}

/// Value checks that do not depend on the flight so far.
fn check_values(s: &Scenario) -> Result<(), Invalid> {
    let top = Check {
        path: String::new(),
    };
    if s.name.trim().is_empty() {
        return Err(top.fail("name", "must not be empty".to_string()));
    }
    top.range("ins_rate_hz", s.ins_rate_hz, 1.0, 10_000.0, "Hz")?;
    top.range("transition_s", s.transition_s, 0.1, 60.0, "s")?;
    top.range("vertical_accel_g", s.vertical_accel_g, 0.05, 5.0, "g")?;
    if s.segments.is_empty() {
        return Err(top.fail("segments", "at least one segment is required".to_string()));
    }

    let st = Check {
        path: "start".to_string(),
    };
    // The poles are excluded: the ENU frame and the longitude rate are singular there.
    st.range("lat_deg", s.start.lat_deg, -89.0, 89.0, "deg")?;
    st.range("lon_deg", s.start.lon_deg, -180.0, 180.0, "deg")?;
    st.altitude("alt_m", s.start.alt_m)?;
    st.range("heading_deg", s.start.heading_deg, -360.0, 360.0, "deg")?;
    st.speed("speed_mps", s.start.speed_mps)?;

    for (i, seg) in s.segments.iter().enumerate() {
        let c = Check {
            path: format!("segments[{i}]"),
        };
        match seg {
            Segment::Accelerate {
                to_speed_mps,
                accel_mps2,
            } => {
                c.speed("to_speed_mps", *to_speed_mps)?;
                c.range("accel_mps2", *accel_mps2, 1e-3, 100.0, "m/s²")?;
            }
            Segment::Climb {
                to_alt_m,
                rate_mps,
                to_speed_mps,
                accel_mps2,
            }
            | Segment::Descend {
                to_alt_m,
                rate_mps,
                to_speed_mps,
                accel_mps2,
            } => {
                c.altitude("to_alt_m", *to_alt_m)?;
                c.range("rate_mps", *rate_mps, 1e-3, 1000.0, "m/s")?;
                match (to_speed_mps, accel_mps2) {
                    (Some(v), Some(a)) => {
                        c.speed("to_speed_mps", *v)?;
                        c.range("accel_mps2", *a, 1e-3, 100.0, "m/s²")?;
                    }
                    (None, None) => {}
                    (Some(_), None) => {
                        return Err(c.fail(
                            "accel_mps2",
                            "missing field: required with to_speed_mps".to_string(),
                        ));
                    }
                    (None, Some(_)) => {
                        return Err(c.fail(
                            "to_speed_mps",
                            "missing field: required with accel_mps2".to_string(),
                        ));
                    }
                }
            }
            Segment::LevelTurn {
                load_factor,
                duration_s,
                heading_change_deg,
                until_s,
                ..
            } => {
                c.load_factor("load_factor", *load_factor)?;
                c.exactly_one(&[
                    ("duration_s", *duration_s),
                    ("heading_change_deg", *heading_change_deg),
                    ("until_s", *until_s),
                ])?;
                c.duration("duration_s", *duration_s)?;
                c.until("until_s", *until_s)?;
                if let Some(h) = heading_change_deg {
                    c.range("heading_change_deg", *h, 1e-3, 36_000.0, "deg")?;
                }
            }
            Segment::PullUp {
                normal_accel_g,
                pitch_change_deg,
                hold_s,
                push_g,
            }
            | Segment::Dive {
                normal_accel_g,
                pitch_change_deg,
                hold_s,
                push_g,
            } => {
                c.load_factor("normal_accel_g", *normal_accel_g)?;
                c.range("pitch_change_deg", *pitch_change_deg, 0.1, 80.0, "deg")?;
                if let Some(h) = hold_s {
                    c.range("hold_s", *h, 0.0, 1e5, "s")?;
                }
                if let Some(p) = push_g {
                    c.range("push_g", *p, -3.0, 0.9, "g")?;
                }
            }
            Segment::Cruise {
                duration_s,
                until_s,
            } => {
                c.exactly_one(&[("duration_s", *duration_s), ("until_s", *until_s)])?;
                c.duration("duration_s", *duration_s)?;
                c.until("until_s", *until_s)?;
            }
            Segment::Land {
                to_alt_m,
                to_speed_mps,
                duration_s,
                until_s,
            } => {
                c.altitude("to_alt_m", *to_alt_m)?;
                c.speed("to_speed_mps", *to_speed_mps)?;
                c.exactly_one(&[("duration_s", *duration_s), ("until_s", *until_s)])?;
                c.duration("duration_s", *duration_s)?;
                c.until("until_s", *until_s)?;
            }
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `until_s` is refused unless it is a finite time above zero, in the words of
    /// [`crate::config::positive`], under the segment's key.
    #[test]
    fn until_must_be_a_positive_number() {
        for (v, shown) in [("0.0", "0"), ("-5.0", "-5"), ("inf", "inf"), ("nan", "NaN")] {
            let text = format!(
                "name = \"t\"\n[start]\nlat_deg = 35.0\nlon_deg = 109.0\nalt_m = 5000.0\n\
                 heading_deg = 75.0\nspeed_mps = 200.0\n[[segments]]\nkind = \"cruise\"\n\
                 until_s = {v}\n"
            );
            let s: Scenario = toml::from_str(&text).unwrap();
            let e = s.check().unwrap_err();
            assert_eq!(e.key, "segments[0].until_s");
            assert_eq!(e.reason, format!("must be a positive number, got {shown}"));
        }
    }

    /// A segment table with `kind` and `keys` (values of the right type, not necessarily
    /// flyable: the conversion is what is tested).
    fn segment(kind: SegmentKind, keys: &[&str]) -> Result<Segment, String> {
        let mut text = format!("kind = {:?}\n", kind.name());
        for k in keys {
            let v = if *k == "direction" { "\"left\"" } else { "2.0" };
            text.push_str(&format!("{k} = {v}\n"));
        }
        toml::from_str::<Segment>(&text).map_err(|e| e.message().to_string())
    }

    /// The key table, the conversion and serde's names agree for every kind: its keys are
    /// taken, each required one is required, every other segment key is refused.
    #[test]
    fn each_kind_takes_exactly_its_keys() {
        let all: Vec<&str> = SegmentKind::ALL
            .iter()
            .flat_map(|k| {
                let (r, o) = k.keys();
                r.iter().chain(o).copied()
            })
            .collect();
        for kind in SegmentKind::ALL {
            let (required, optional) = kind.keys();
            let mine: Vec<&str> = required.iter().chain(optional).copied().collect();
            let seg = segment(kind, &mine).unwrap_or_else(|e| panic!("{}: {e}", kind.name()));
            assert_eq!(seg.segment_kind(), kind);
            assert_eq!(seg.kind(), kind.name());
            segment(kind, required).unwrap();
            for r in required {
                let without: Vec<&str> = mine.iter().copied().filter(|k| k != r).collect();
                let e = segment(kind, &without).unwrap_err();
                assert!(e.starts_with(&format!("missing field `{r}`")), "{e}");
            }
            for other in all.iter().filter(|k| !mine.contains(k)) {
                let mut with: Vec<&str> = required.to_vec();
                with.push(other);
                let e = segment(kind, &with).unwrap_err();
                assert_eq!(e, kind.unknown_key(other));
            }
        }
    }
}
