//! The trajectory generator's tests (beside it, so that loading their scenarios through
//! `scenario_file` does not make the generator import its own caller).

use super::*;
use nalgebra::Rotation3;
use std::f64::consts::PI;
use std::path::Path;

fn load(name: &str) -> Scenario {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("config/scenarios")
        .join(name);
    crate::sim::scenario_file::load(&path).unwrap_or_else(|e| panic!("{e}"))
}

/// All samples, t = 0 included.
fn fly(scn: &Scenario) -> Vec<TruthSample> {
    let mut tr = Trajectory::new(scn);
    let mut out = vec![tr.sample()];
    while let Some(s) = tr.step() {
        out.push(s);
    }
    out
}

fn euler(s: &TruthSample) -> Vector3<f64> {
    Vector3::new(s.roll, s.pitch, s.heading)
}

/// Euler-angle difference b − a with the heading difference wrapped.
fn euler_diff(a: &TruthSample, b: &TruthSample) -> Vector3<f64> {
    let d = euler(b) - euler(a);
    Vector3::new(d.x, d.y, wrap_pi(d.z))
}

#[test]
fn dcm_follows_the_lead_conventions() {
    let nose = Vector3::new(0.0, 1.0, 0.0);
    let right = Vector3::new(1.0, 0.0, 0.0);
    let east = c_b_n(90f64.to_radians(), 0.0, 0.0) * nose;
    assert!(
        (east - Vector3::new(1.0, 0.0, 0.0)).norm() < 1e-15,
        "{east}"
    );
    let north = c_b_n(0.0, 0.0, 0.0) * nose;
    assert!((north - Vector3::new(0.0, 1.0, 0.0)).norm() < 1e-15);
    let up = c_b_n(30f64.to_radians(), 10f64.to_radians(), 0.0) * nose;
    assert!((up.z - 10f64.to_radians().sin()).abs() < 1e-15, "{up}");
    let wing = c_b_n(30f64.to_radians(), 0.0, 20f64.to_radians()) * right;
    assert!((wing.z + 20f64.to_radians().sin()).abs() < 1e-15, "{wing}");
    // Heading 45°: the nose points north-east.
    let ne = c_b_n(45f64.to_radians(), 0.0, 0.0) * nose;
    assert!(ne.x > 0.7 && ne.y > 0.7);
    let c = c_b_n(1.0, -0.4, 2.5);
    assert!((c * c.transpose() - Matrix3::identity()).norm() < 1e-14);
    assert!((c.determinant() - 1.0).abs() < 1e-14);
}

#[test]
fn wrap_pi_range() {
    assert_eq!(wrap_pi(PI), PI);
    assert!((wrap_pi(-PI) - PI).abs() < 1e-15);
    assert!((wrap_pi(3.0 * PI / 2.0) + PI / 2.0).abs() < 1e-15);
    assert!((wrap_pi(-7.0) - (-7.0 + 2.0 * PI)).abs() < 1e-15);
    assert_eq!(wrap_pi(0.3), 0.3);
}

#[test]
fn pulse_value_slope_and_integral_agree() {
    let p = Pulse {
        start: 1.5,
        ramp: 2.0,
        hold: 3.0,
        amp: -0.7,
    };
    assert!((p.area() - (-0.7 * 5.0)).abs() < 1e-15);
    assert_eq!(p.end(), 8.5);
    let h = 1e-5;
    for i in 0..=1000 {
        let t = i as f64 * 0.01;
        let dv = (p.value(t + h) - p.value(t - h)) / (2.0 * h);
        let di = (p.integral(t + h) - p.integral(t - h)) / (2.0 * h);
        assert!((dv - p.deriv(t)).abs() < 1e-5, "slope at {t}");
        assert!((di - p.value(t)).abs() < 1e-8, "integral at {t}");
    }
    assert_eq!(p.integral(100.0), p.area());
    // Reduced amplitude when the change is too small for the limit.
    let q = Pulse::for_change(1.0, 10.0, 3.0);
    assert!((q.area() - 1.0).abs() < 1e-15 && q.amp < 10.0 && q.hold == 0.0);
    let r = Pulse::spanning(-600.0, 100.0, 3.0);
    assert!((r.area() + 600.0).abs() < 1e-12 && (r.end() - 100.0).abs() < 1e-12);
}

#[test]
fn straight_level_specific_force_is_gravity_plus_small_terms() {
    let scn = load("short.toml");
    let tr = Trajectory::new(&scn);
    let s = tr.sample();
    assert_eq!(s.acc, Vector3::zeros());
    let f = s.specific_force_nav();
    let g = earth::gravity(s.lat, s.h);
    // Coriolis + transport at 200 m/s: 2Ω·V ≈ 0.03 m/s², V²/R ≈ 0.006 m/s².
    let small = f - Vector3::new(0.0, 0.0, g);
    assert!(small.norm() < 0.04, "{small}");
    assert!(small.norm() > 1e-4, "Coriolis and transport terms missing");
    let fb = s.specific_force_body();
    assert!((fb.z - g).abs() < 0.04 && fb.x.abs() < 0.04 && fb.y.abs() < 0.04);
    assert!((s.load_factor() - 1.0).abs() < 0.005);
    // Level and wings-level at the start heading.
    assert!((s.heading - 75f64.to_radians()).abs() < 1e-15);
    assert_eq!((s.pitch, s.roll), (0.0, 0.0));
    // Inertial rate in straight level flight is earth rate plus transport rate.
    let w_in = earth::omega_ie(s.lat) + earth::omega_en(s.lat, s.h, &s.vel);
    assert!((s.omega_ib_body().norm() - w_in.norm()).abs() < 1e-15);
    assert_eq!(s.omega_nb_body(), Vector3::zeros());
}

/// Largest central-difference mismatch of acc and euler_rate, and of the DCM rate.
fn derivative_errors(scn: &Scenario) -> (f64, f64, f64) {
    let xs = fly(scn);
    let dt = 1.0 / scn.ins_rate_hz;
    let (mut e_acc, mut e_eul, mut e_omega) = (0.0f64, 0.0f64, 0.0f64);
    for w in xs.windows(3) {
        let fd = (w[2].vel - w[0].vel) / (2.0 * dt);
        e_acc = e_acc.max((fd - w[1].acc).norm());
        let fd = euler_diff(&w[0], &w[2]) / (2.0 * dt);
        e_eul = e_eul.max((fd - w[1].euler_rate).norm());
        // C(t+dt) = C(t)·exp([φ×]); φ ≈ dt·(ω(t) + ω(t+dt))/2 to O(dt³).
        let r = w[0].c_b_n().transpose() * w[1].c_b_n();
        let phi = Rotation3::from_matrix_unchecked(r).scaled_axis();
        let mean = (w[0].omega_nb_body() + w[1].omega_nb_body()) * (dt / 2.0);
        e_omega = e_omega.max((phi - mean).norm() / dt);
    }
    (e_acc, e_eul, e_omega)
}

#[test]
fn acc_euler_rate_and_body_rate_match_finite_differences_to_second_order() {
    let mut scn = load("short.toml");
    let (a50, e50, w50) = derivative_errors(&scn);
    scn.ins_rate_hz = 100.0;
    let (a100, e100, w100) = derivative_errors(&scn);
    // Absolute sizes at 50 Hz (against peak values of ~30 m/s² and ~0.7 rad/s).
    assert!(a50 < 0.01, "acc vs finite difference: {a50}");
    assert!(e50 < 2e-4, "euler_rate vs finite difference: {e50}");
    assert!(w50 < 2e-4, "omega_nb vs DCM difference: {w50}");
    // Second order: halving dt divides the error by ≈ 4 (first order would give 2).
    assert!(a100 < 0.3 * a50, "{a50} → {a100}");
    assert!(e100 < 0.3 * e50, "{e50} → {e100}");
    assert!(w100 < 0.3 * w50, "{w50} → {w100}");
}

/// Largest step-to-step change of acc, Euler angles and Euler rates.
fn max_steps(xs: &[TruthSample]) -> (f64, f64, f64) {
    let (mut da, mut de, mut dr) = (0.0f64, 0.0f64, 0.0f64);
    for w in xs.windows(2) {
        da = da.max((w[1].acc - w[0].acc).norm());
        de = de.max(euler_diff(&w[0], &w[1]).norm());
        dr = dr.max((w[1].euler_rate - w[0].euler_rate).norm());
    }
    (da, de, dr)
}

#[test]
fn smooth_everywhere_including_joints() {
    let mut scn = load("short.toml");
    let xs = fly(&scn);
    let (da, de, dr) = max_steps(&xs);
    // Bounds at 50 Hz, each a peak rate times dt. Rolling into 3.2 g (μ = 71.8°) over 3 s
    // with the cycloidal edge peaks at 2μ/T = 0.84 rad/s of roll rate and 2πμ/T² =
    // 0.87 rad/s² of roll acceleration; the jerk stays below 37 m/s³.
    assert!(da < 0.75, "Δacc per step {da}");
    assert!(de < 0.018, "Δeuler per step {de}");
    assert!(dr < 0.019, "Δeuler_rate per step {dr}");
    // Continuity, not just boundedness: a jump anywhere would not shrink with dt.
    scn.ins_rate_hz = 200.0;
    let (da4, de4, dr4) = max_steps(&fly(&scn));
    assert!(da4 < 0.3 * da && de4 < 0.3 * de && dr4 < 0.3 * dr);
    // At every joint the aircraft is in straight level unaccelerated flight.
    let tr = Trajectory::new(&scn);
    let joints: Vec<f64> = tr.segment_intervals().iter().map(|s| s.1).collect();
    let xs = fly(&scn);
    for tj in joints {
        let s = xs
            .iter()
            .min_by(|a, b| (a.t - tj).abs().total_cmp(&(b.t - tj).abs()))
            .unwrap();
        assert!(s.acc.norm() < 0.05, "acc {} at joint {tj}", s.acc);
        assert!(
            s.pitch.abs() < 1e-3 && s.roll.abs() < 1e-3,
            "attitude at joint {tj}"
        );
        assert!(s.euler_rate.norm() < 1e-3, "rates at joint {tj}");
    }
}

#[test]
fn short_scenario_hits_its_targets() {
    let scn = load("short.toml");
    let tr = Trajectory::new(&scn);
    let seg = tr.segment_intervals();
    let xs = fly(&scn);
    let at = |t: f64| {
        *xs.iter()
            .min_by(|a, b| (a.t - t).abs().total_cmp(&(b.t - t).abs()))
            .unwrap()
    };
    // Climb: 6000 m and 250 m/s at its end, and level again.
    let end_climb = at(seg[1].1);
    assert!((end_climb.h - 6000.0).abs() < 1e-3, "{}", end_climb.h);
    assert!(
        (end_climb.speed() - 250.0).abs() < 1e-6,
        "{}",
        end_climb.speed()
    );
    // 180° right turn: heading from 75° to −105°, crossing ±180°.
    let (t0, t1) = (seg[2].0, seg[2].1);
    let turn: Vec<_> = xs.iter().filter(|s| s.t >= t0 && s.t <= t1).collect();
    let dpsi = wrap_pi(at(t1).heading - at(t0).heading);
    assert!(
        (dpsi.abs() - PI).abs() < 1e-5,
        "heading change {}",
        dpsi.to_degrees()
    );
    assert!(turn.iter().any(|s| s.heading > 3.0) && turn.iter().any(|s| s.heading < -3.0));
    assert!(turn.iter().all(|s| s.heading > -PI && s.heading <= PI));
    assert!(turn.iter().all(|s| s.roll >= 0.0 && s.euler_rate.z >= 0.0));
    let mid = at((t0 + t1) / 2.0);
    assert!(mid.turning && mid.segment == 2);
    assert!(
        (mid.load_factor() - 3.2).abs() < 0.01,
        "{}",
        mid.load_factor()
    );
    assert!((mid.roll - (1.0f64 / 3.2).acos()).abs() < 1e-12);
    // Coordinated: the specific force lies along body z.
    let fb = mid.specific_force_body();
    assert!(fb.x.abs() < 0.05 && fb.y.abs() < 0.05, "{fb}");
    assert!((mid.h - 6000.0).abs() < 1e-3);
    // Steady turn: the body turns about the local vertical at −ψ̇ (ENU z is up, heading is
    // clockwise), whatever the bank.
    let w_n = mid.c_b_n() * mid.omega_nb_body();
    let expect = Vector3::new(0.0, 0.0, -mid.euler_rate.z);
    assert!(mid.euler_rate.x.abs() < 1e-12, "steady bank at mid-turn");
    assert!((w_n - expect).norm() < 1e-12, "{w_n} vs {expect}");
    assert!((mid.euler_rate.z - 9.8 * 3.04 / 250.0).abs() < 2e-3);
    // Left turn, 2 g, 30 s.
    assert!((seg[3].1 - seg[3].0 - 30.0).abs() < 1e-12);
    let left = at((seg[3].0 + seg[3].1) / 2.0);
    assert!(left.roll < 0.0 && left.euler_rate.z < 0.0);
    assert!((left.load_factor() - 2.0).abs() < 0.01);
    assert_eq!(tr.turn_intervals(), vec![seg[2], seg[3]]);
    // Pull-up peaks at 4 g, the dive's pull-out at 5.5 g; both end level.
    let peak = |i: usize| {
        xs.iter()
            .filter(|s| s.segment == i)
            .map(|s| s.load_factor())
            .fold(0.0, f64::max)
    };
    assert!((peak(4) - 4.0).abs() < 0.02, "{}", peak(4));
    assert!((peak(5) - 5.5).abs() < 0.02, "{}", peak(5));
    assert!(xs.iter().filter(|s| s.segment == 4).any(|s| s.pitch > 0.4));
    assert!(xs.iter().filter(|s| s.segment == 5).any(|s| s.pitch < -0.6));
    assert!(at(seg[5].1).pitch.abs() < 1e-4);
    // Land ends at its until_s, level, at the target altitude and speed.
    let last = xs.last().unwrap();
    assert_eq!(last.t, 360.0);
    assert!((last.h - 3500.0).abs() < 1e-3 && (last.speed() - 150.0).abs() < 1e-9);
    assert!(last.acc.norm() < 1e-9 && last.pitch.abs() < 1e-12);
}

#[test]
fn stepping_is_deterministic_and_ends() {
    let scn = load("short.toml");
    let a = fly(&scn);
    let b = fly(&scn);
    assert_eq!(a.len(), 18_001);
    for (x, y) in a.iter().zip(&b) {
        assert_eq!(
            (x.lat, x.lon, x.h, x.vel, x.heading),
            (y.lat, y.lon, y.h, y.vel, y.heading)
        );
    }
    let mut tr = Trajectory::new(&scn);
    assert_eq!(tr.dt(), 0.02);
    assert_eq!(tr.duration(), 360.0);
    while tr.step().is_some() {}
    assert!(tr.step().is_none());
    assert_eq!(tr.sample().t, 360.0);
}

#[test]
fn fighter_flies_the_paper_profile() {
    let scn = load("fighter.toml");
    let tr = Trajectory::new(&scn);
    assert_eq!(tr.duration(), 5500.0);
    assert_eq!(
        tr.turn_intervals(),
        vec![(2365.0, 2411.0), (2613.0, 2680.0)]
    );
    let xs = fly(&scn);
    let s0 = xs[0];
    assert!((s0.lat - 35f64.to_radians()).abs() < 1e-15);
    assert!((s0.lon - 109f64.to_radians()).abs() < 1e-15);
    assert!((s0.heading - 75f64.to_radians()).abs() < 1e-15);
    // Top of climb: 18 000 m and 256 m/s, on heading 75°, before the 440 s cruise point.
    let toc = tr.segment_intervals()[0].1;
    assert!(toc < 440.0);
    let c = xs.iter().find(|s| s.t >= toc).unwrap();
    assert!((c.h - 18_000.0).abs() < 0.01 && (c.speed() - 256.0).abs() < 1e-6);
    assert!((c.heading - 75f64.to_radians()).abs() < 1e-12);
    // Turns: exactly inside the windows, 3.2 g at mid-turn, straight outside.
    for &(a, b) in &tr.turn_intervals() {
        let mid = xs.iter().find(|s| s.t >= (a + b) / 2.0).unwrap();
        assert!(mid.turning);
        assert!(
            (mid.load_factor() - 3.2).abs() < 0.05,
            "{}",
            mid.load_factor()
        );
    }
    for s in &xs {
        let inside = tr
            .turn_intervals()
            .iter()
            .any(|&(a, b)| s.t >= a && s.t <= b);
        if !inside {
            assert!(s.roll == 0.0 && !s.turning, "roll at {}", s.t);
        }
    }
    // The 5.5 g manoeuvre.
    let peak = xs.iter().map(|s| s.load_factor()).fold(0.0, f64::max);
    assert!((peak - 5.5).abs() < 0.05, "peak {peak}");
    let peak_t = xs
        .iter()
        .max_by(|a, b| a.load_factor().total_cmp(&b.load_factor()))
        .unwrap()
        .t;
    assert!(
        peak_t > 2680.0,
        "5.5 g must not overlap the turns ({peak_t})"
    );
    // Mean speed, altitude, landing.
    let mean = xs.iter().map(|s| s.speed()).sum::<f64>() / xs.len() as f64;
    assert!((mean - 300.0).abs() < 15.0, "mean speed {mean}");
    assert!(xs.iter().all(|s| s.h > 0.0 && s.h <= 18_000.01));
    let end = xs.last().unwrap();
    assert_eq!(end.t, 5500.0);
    assert!(
        end.h < 500.0 && end.speed() < 100.0,
        "{} m, {} m/s",
        end.h,
        end.speed()
    );
    let (da, de, dr) = max_steps(&xs);
    assert!(da < 0.75 && de < 0.018 && dr < 0.019, "{da} {de} {dr}");
}

mod random_flights {
    use super::*;
    use crate::sim::scenario::{Start, TurnDirection};
    use proptest::prelude::*;

    /// One segment drawn from ranges every kind can fly from 160–300 m/s at 15 km (the
    /// deepest dive, a −0.5 g push to 45° and a 2 g pull-out at 300 m/s, loses ≈ 8 km).
    fn segment() -> impl Strategy<Value = Segment> {
        prop_oneof![
            (150.0..300.0f64, 0.5..5.0f64).prop_map(|(v, a)| Segment::Accelerate {
                to_speed_mps: v,
                accel_mps2: a,
            }),
            (
                100.0..1500.0f64,
                5.0..40.0f64,
                proptest::option::of(150.0..300.0f64)
            )
                .prop_map(|(dh, r, v)| Segment::Climb {
                    to_alt_m: 15_000.0 + dh,
                    rate_mps: r,
                    to_speed_mps: v,
                    accel_mps2: v.map(|_| 1.0),
                }),
            (1.2..6.0f64, any::<bool>(), 0.0..1.0f64, any::<bool>()).prop_map(
                |(n, right, x, by_heading)| Segment::LevelTurn {
                    load_factor: n,
                    direction: if right {
                        TurnDirection::Right
                    } else {
                        TurnDirection::Left
                    },
                    duration_s: (!by_heading).then_some(6.5 + 40.0 * x),
                    heading_change_deg: by_heading.then_some(60.0 + 400.0 * x),
                    until_s: None,
                }
            ),
            (
                2.0..3.0f64,
                30.0..45.0f64,
                0.0..5.0f64,
                -0.5..0.3f64,
                any::<bool>()
            )
                .prop_map(|(n, p, hold, push, up)| if up {
                    Segment::PullUp {
                        normal_accel_g: n,
                        pitch_change_deg: p,
                        hold_s: Some(hold),
                        push_g: Some(push),
                    }
                } else {
                    Segment::Dive {
                        normal_accel_g: n,
                        pitch_change_deg: p,
                        hold_s: Some(hold),
                        push_g: Some(push),
                    }
                }),
            (0.1..20.0f64).prop_map(|d| Segment::Cruise {
                duration_s: Some(d),
                until_s: None,
            }),
        ]
    }

    /// A flight that starts at 15 km and returns to it after every segment that changes
    /// the altitude, so that climbs and dives always have room.
    fn scenario() -> impl Strategy<Value = Scenario> {
        (
            prop::collection::vec(segment(), 1..5),
            -180.0..180.0f64,
            -60.0..60.0f64,
            160.0..300.0f64,
        )
            .prop_map(|(segs, heading, lat, v)| {
                let mut segments = Vec::new();
                for s in segs {
                    // Back to 15 km after anything that changed the altitude.
                    let back = match s {
                        Segment::Climb { .. } | Segment::PullUp { .. } => Some(Segment::Descend {
                            to_alt_m: 15_000.0,
                            rate_mps: 30.0,
                            to_speed_mps: None,
                            accel_mps2: None,
                        }),
                        Segment::Dive { .. } => Some(Segment::Climb {
                            to_alt_m: 15_000.0,
                            rate_mps: 30.0,
                            to_speed_mps: None,
                            accel_mps2: None,
                        }),
                        _ => None,
                    };
                    segments.push(s);
                    segments.extend(back);
                }
                Scenario {
                    name: "random".to_string(),
                    start: Start {
                        lat_deg: lat,
                        lon_deg: 100.0,
                        alt_m: 15_000.0,
                        heading_deg: heading,
                        speed_mps: v,
                    },
                    ins_rate_hz: 50.0,
                    transition_s: 3.0,
                    vertical_accel_g: 0.5,
                    segments,
                }
            })
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(24))]

        #[test]
        fn random_flights_are_smooth_consistent_and_hit_targets(scn in scenario()) {
            let tr = match Trajectory::try_new(&scn) {
                Ok(tr) => tr,
                // A pull-up or dive may be too small for its g at low speed: skip those;
                // anything else is a failure.
                Err(e) => {
                    let msg = e.to_string();
                    prop_assert!(msg.contains("too small"), "{}", msg);
                    prop_assume!(false);
                    unreachable!()
                }
            };
            let intervals = tr.segment_intervals();
            let xs = fly(&scn);
            let dt = tr.dt();
            for w in xs.windows(3) {
                prop_assert!(w[1].heading > -PI && w[1].heading <= PI);
                prop_assert!(w[1].h >= 0.0 && w[1].speed() > 100.0);
                let fd = (w[2].vel - w[0].vel) / (2.0 * dt);
                prop_assert!((fd - w[1].acc).norm() < 0.05, "acc at {}", w[1].t);
                let fd = euler_diff(&w[0], &w[2]) / (2.0 * dt);
                prop_assert!((fd - w[1].euler_rate).norm() < 2e-3, "rates at {}", w[1].t);
                // Per-step changes bounded by 6 g of acceleration change per second and
                // by the fastest roll-in (μ ≤ 80.4° at 6 g → 2μ/3 s = 0.94 rad/s).
                prop_assert!((w[2].acc - w[1].acc).norm() < 60.0 * dt, "jerk at {}", w[1].t);
                prop_assert!(euler_diff(&w[1], &w[2]).norm() < 0.95 * dt);
            }
            // Targets at the end of each segment, and trim at every joint.
            for (i, seg) in scn.segments.iter().enumerate() {
                let t1 = intervals[i].1;
                let p = &tr.plans[i];
                let k = p.kin(t1);
                prop_assert!(k.v_dot.abs() < 1e-9 && k.gam.abs() < 1e-9 && k.mu.abs() < 1e-9);
                prop_assert!(k.gam_dot.abs() < 1e-9 && k.mu_dot.abs() < 1e-9 && k.psi_dot.abs() < 1e-9);
                match seg {
                    Segment::Accelerate { to_speed_mps, .. } => {
                        prop_assert!((k.v - to_speed_mps).abs() < 1e-6);
                    }
                    Segment::Climb { to_alt_m, to_speed_mps, .. } => {
                        let end = xs.iter().rev().find(|s| s.t <= t1).unwrap();
                        // Within a step of the end the altitude has settled to O(dt³).
                        prop_assert!((end.h - to_alt_m).abs() < 1e-2, "{} vs {}", end.h, to_alt_m);
                        if let Some(v) = to_speed_mps {
                            prop_assert!((k.v - v).abs() < 1e-6);
                        }
                    }
                    Segment::LevelTurn { load_factor, .. } => {
                        let t0 = intervals[i].0;
                        let mid = xs.iter().find(|s| s.t >= (t0 + t1) / 2.0).unwrap();
                        prop_assert!(mid.turning);
                        prop_assert!((mid.load_factor() - load_factor).abs() < 0.01 * load_factor);
                    }
                    Segment::PullUp { normal_accel_g, .. } | Segment::Dive { normal_accel_g, .. } => {
                        let peak = xs.iter().filter(|s| s.segment == i)
                            .map(|s| s.load_factor()).fold(0.0, f64::max);
                        prop_assert!((peak - normal_accel_g).abs() < 0.02, "{} vs {}", peak, normal_accel_g);
                    }
                    _ => {}
                }
            }
        }
    }
}
