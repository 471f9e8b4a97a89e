//! Every body-axis and sign convention of the INS fields against ARINC 429 / 704, written out
//! here as the standard gives them: each field is carried by the standard's label in the
//! standard configuration's DBC, whose comment on the signal and the field spec (and so
//! `docs/equipment.md`) state the positive sense, and the rig's output on the wire has that sign in the short scenario's
//! manoeuvres (its climb and its right turn).

use adins::codec::catalog::Catalog;
use adins::engine::config::GatewayConfig;
use adins::rig::{Rig, RigOptions};
use adins::sim::scenario_file;
use adins::wire::fields::{INS, ins};
use adins::wire::{CompiledGroup, Sensor};
use std::path::{Path, PathBuf};

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// ARINC 429 label (octal), quantity, positive sense as the standard states it, the field,
/// and the words its field spec must use for that sense.
const STANDARD: &[(u8, &str, &str, usize, &str)] = &[
    (
        0o324,
        "pitch angle",
        "nose up",
        ins::PITCH,
        "nose up positive",
    ),
    (
        0o325,
        "roll angle",
        "right wing down",
        ins::ROLL,
        "right wing down positive",
    ),
    (
        0o326,
        "body pitch rate",
        "nose up",
        ins::RATE_PITCH,
        "nose up positive",
    ),
    (
        0o327,
        "body roll rate",
        "right wing down",
        ins::RATE_ROLL,
        "right wing down positive",
    ),
    (
        0o330,
        "body yaw rate",
        "nose right",
        ins::RATE_YAW,
        "nose right positive",
    ),
    (
        0o331,
        "body longitudinal acceleration",
        "forward",
        ins::F_FORWARD,
        "forward positive",
    ),
    (
        0o332,
        "body lateral acceleration",
        "right",
        ins::F_RIGHT,
        "right positive",
    ),
    (
        0o333,
        "body normal acceleration",
        "up",
        ins::F_UP,
        "up positive",
    ),
    (
        0o365,
        "inertial vertical velocity",
        "up",
        ins::VEL_U,
        "up positive",
    ),
    (0o366, "N-S velocity", "north", ins::VEL_N, "north positive"),
    (0o367, "E-W velocity", "east", ins::VEL_E, "east positive"),
];

fn load(name: &str) -> GatewayConfig {
    GatewayConfig::load(&root().join("config").join(name)).unwrap()
}

fn label_of(c: &Catalog, g: &CompiledGroup, field: usize) -> Option<u8> {
    let t = g.fields[field].first()?;
    let m = c.get(t.message)?;
    m.words.get(t.word?)?.label
}

#[test]
fn each_field_is_the_standards_label_and_its_spec_states_the_standards_sign() {
    // The private wire (config/gateway.toml) carries some of these on private labels, with the
    // same signs: the rig's test below flies both.
    for name in ["standard-429.toml"] {
        let gw = load(name);
        let g = &gw.compiled[Sensor::Ins].fields;
        for &(label, what, sense, field, words) in STANDARD {
            let spec = &INS[field];
            assert_eq!(
                label_of(&gw.catalog, g, field),
                Some(label),
                "{name}: ins.fields.{} ({what}, positive {sense}) is not label {label:03o}",
                spec.name
            );
            // The DBC's comment on the signal says it too.
            let t = g.fields[field][0];
            let m = gw.catalog.get(t.message).unwrap();
            let cm = format!("CM_ SG_ {} {} \"", m.id.raw(), m.signals[t.slot].name);
            let said = gw.catalog.files().iter().any(|f| {
                let text = std::fs::read_to_string(f).unwrap();
                text.lines()
                    .any(|l| l.starts_with(&cm) && l.contains(&format!(", {words}.")))
            });
            assert!(said, "{name}: no DBC comment {cm}… says {words:?}");
            assert!(
                spec.doc.contains(words)
                    && spec
                        .doc
                        .contains(&format!("(as ARINC 429 label {label:o})")),
                "ins.fields.{}'s doc {:?} does not say {words:?} ({label:03o})",
                spec.name,
                spec.doc
            );
        }
    }
}

/// The INS fields as the wire carries them, decoded from the rig's frames.
struct Wire {
    slots: Vec<Vec<f64>>,
}

impl Wire {
    fn take(&mut self, c: &Catalog, f: &adins::can::frame::Frame) {
        let Some(m) = c.lookup(f.id()) else { return };
        let mut out = vec![0.0; c.max_signals()];
        if c.decode(f, &mut out).is_ok() {
            self.slots[m.0 as usize] = out;
        }
    }
    fn field(&self, g: &CompiledGroup, i: usize) -> f64 {
        g.fields[i]
            .iter()
            .map(|t| t.si(self.slots[t.message.0 as usize][t.slot]))
            .sum()
    }
}

/// Flies the short scenario through `config`'s wire, calling `each` with the truth and the
/// decoded INS fields after every INS step.
fn fly(config: &Path, mut each: impl FnMut(&adins::sim::aircraft::AircraftTruth, &[f64])) {
    let gw = GatewayConfig::load(config).unwrap();
    let scenario = scenario_file::load(&root().join("config/scenarios/short.toml")).unwrap();
    let mut rig = Rig::new(&gw, &scenario, RigOptions::default());
    let c = &gw.catalog;
    let g = &gw.compiled[Sensor::Ins].fields;
    let mut wire = Wire {
        slots: vec![vec![0.0; c.max_signals()]; c.messages().len()],
    };
    loop {
        while let Some((_, s, f)) = rig.poll_transmit_device() {
            if s == Sensor::Ins {
                wire.take(c, &f);
            }
        }
        let v: Vec<f64> = (0..INS.len())
            .map(|i| {
                if g.mapped(i) {
                    wire.field(g, i)
                } else {
                    f64::NAN
                }
            })
            .collect();
        each(rig.world().truth(), &v);
        if !rig.step() {
            break;
        }
    }
}

fn wrap_pi(a: f64) -> f64 {
    (a + std::f64::consts::PI).rem_euclid(2.0 * std::f64::consts::PI) - std::f64::consts::PI
}

#[test]
fn the_rigs_output_has_the_standards_sign_in_a_climb_and_a_right_turn() {
    for name in ["standard-429.toml", "gateway.toml"] {
        let mut last: Option<(f64, f64, f64)> = None;
        // Steps checked per convention, so that a manoeuvre the scenario lacks fails loudly.
        let mut seen = [0u32; 6];
        fly(&root().join("config").join(name), |truth, v| {
            let m = &truth.motion;
            if let Some((t0, psi0, phi0)) = last {
                let dt = m.t - t0;
                let psi_dot = wrap_pi(m.heading - psi0) / dt;
                let phi_dot = (m.roll - phi0) / dt;
                // 330: in a turn the nose swings the way the heading turns (right: heading up).
                if psi_dot.abs() > 2f64.to_radians() {
                    assert_eq!(
                        v[ins::RATE_YAW].signum(),
                        psi_dot.signum(),
                        "{name}: 330 at t = {:.2} s is {} rad/s, heading rate {psi_dot}",
                        m.t,
                        v[ins::RATE_YAW]
                    );
                    // 325: the turn is banked its way (right wing down in a right turn); 326: a
                    // banked turn pitches the nose up in body axes, whichever way it turns.
                    assert_eq!(v[ins::ROLL].signum(), psi_dot.signum(), "{name}: 325");
                    assert!(v[ins::RATE_PITCH] > 0.0, "{name}: 326 in a turn");
                    seen[0] += 1;
                }
                // 327: rolling into the right turn is right wing down.
                if phi_dot.abs() > 5f64.to_radians() {
                    assert_eq!(v[ins::RATE_ROLL].signum(), phi_dot.signum(), "{name}: 327");
                    seen[1] += 1;
                }
            }
            last = Some((m.t, m.heading, m.roll));
            // 333: level flight holds the aircraft up against gravity; 332 near zero in a
            // coordinated turn, so only its magnitude is bounded.
            if m.t < 15.0 {
                assert!(v[ins::F_UP] > 9.0, "{name}: 333 is {}", v[ins::F_UP]);
            }
            assert!(
                v[ins::F_RIGHT].abs() < 3.0,
                "{name}: 332 is {}",
                v[ins::F_RIGHT]
            );
            // 324 and 365: the climb is nose up and its vertical velocity up.
            if m.vel.z > 5.0 {
                assert!(v[ins::VEL_U] > 0.0, "{name}: 365 in the climb");
                assert!(v[ins::PITCH] > 0.0, "{name}: 324 in the climb");
                seen[2] += 1;
            }
            // 331: accelerating along the flight path pushes forward.
            if m.acc.dot(&m.vel) / m.vel.norm() > 1.0 {
                assert!(v[ins::F_FORWARD] > 0.0, "{name}: 331 accelerating");
                seen[3] += 1;
            }
            // 366/367: heading 75° flies north-east at the start.
            for (i, k, what) in [(ins::VEL_N, 1, "366"), (ins::VEL_E, 0, "367")] {
                if m.vel[k].abs() > 20.0 {
                    assert_eq!(v[i].signum(), m.vel[k].signum(), "{name}: {what}");
                    seen[4 + usize::from(k == 0)] += 1;
                }
            }
        });
        assert!(
            seen.iter().all(|&n| n > 10),
            "{name}: the short scenario did not exercise every convention: {seen:?}"
        );
    }
}
