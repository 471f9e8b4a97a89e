//! The coarse alignment's covariance, the pure-INS baseline from the same start, the
//! post-flight smoother and the covariance health check, on the short scenario.

mod common;

use adins::nav::navigator::{Mode, Navigator, NavigatorConfig};
use adins::nav::params::{ErrorSources, si};
use adins::nav::sensors::InsSample;
use adins::nav::state::*;
use adins::sim::experiment;
use adins::sim::flight::{self, FlightConfig, SnapshotKind};
use adins::sim::scenario::Scenario;
use adins::sim::scenario_file;
use common::root;
use nalgebra::Vector3;

fn sources() -> ErrorSources {
    ErrorSources::load(&root().join("config/nav.toml")).unwrap()
}

fn short() -> Scenario {
    scenario_file::load(&root().join("config/scenarios/short.toml")).unwrap()
}

/// After the coarse alignment φ_U's σ is what the flux valve leaves — its deviation at that
/// heading and its noise averaged over the samples — not Table 1's 30′; in mode 3 the new
/// azimuth error is tied to the deviation states (the alignment took the deviation in).
#[test]
fn coarse_alignment_sets_the_azimuth_covariance_from_the_valve() {
    let src = sources();
    let fv = &src.flux_valve;
    let expected = (fv.deviation_sigma().powi(2) + fv.noise_deg.to_radians().powi(2) / 20.0).sqrt();
    let level = InsSample {
        t: 0.0,
        lat: 0.61,
        lon: 1.9,
        h: 5_000.0,
        vel: Vector3::new(190.0, 50.0, 0.0),
        heading: 1.31,
        specific_force: Vector3::new(0.0, 0.0, 9.8),
        ..InsSample::default()
    };
    for mode in [Mode::One, Mode::Two, Mode::Three] {
        let mut nav = Navigator::new(
            &src,
            NavigatorConfig {
                mode,
                ..NavigatorConfig::default()
            },
        );
        nav.on_ins(level);
        assert!((nav.sigma(PHI_ID + 2) - si::arcmin(30.0)).abs() < 1e-9);
        nav.coarse_alignment(0.03, 20);
        let s = nav.sigma(PHI_ID + 2);
        assert!(
            (s - expected).abs() < 1e-3 * expected,
            "mode {mode:?}: φU σ {}′, expected {}′",
            si::to_arcmin(s),
            si::to_arcmin(expected)
        );
        // The history was torqued too: the last INS sample reads 0.03 rad less heading.
        assert!((nav.last_ins().unwrap().heading - (1.31 - 0.03)).abs() < 1e-12);
        let p = nav.covariance();
        let corr =
            p[(PHI_ID + 2, FV_ID)] / (p[(PHI_ID + 2, PHI_ID + 2)] * p[(FV_ID, FV_ID)]).sqrt();
        if mode == Mode::Two {
            assert_eq!(p[(PHI_ID + 2, FV_ID)], 0.0);
        } else {
            // φ_U,new = d + …: positively correlated with the index error A, by σ_A/σ_φU.
            let want = fv.index_sigma_deg.to_radians() / s;
            assert!(
                (corr - want).abs() < 1e-6,
                "mode {mode:?}: corr {corr} want {want}"
            );
        }
        let st = nav.status(adins::nav::navigator::Aid::Alignment);
        assert!(st.fused && st.observation == 0.03);
    }
}

/// The pure-INS covariance baseline starts from the same alignment as the integrated flight:
/// right after it both have the same azimuth σ, so their ratio compares like with like.
#[test]
fn pure_ins_baseline_starts_from_the_same_alignment() {
    let sc = short();
    let src = sources();
    let cfg = FlightConfig::default();
    let f = flight::fly(&sc, &src, &cfg, 3, &mut |_| {});
    let aligned = f
        .snapshots
        .iter()
        .find(|s| s.kind == SnapshotKind::Aligned)
        .expect("alignment snapshot");
    let pure = flight::pure_ins_covariance(&sc, &src, &cfg);
    let at = pure.iter().find(|p| p.0 >= aligned.t).unwrap();
    let filter = aligned.p[(PHI_ID + 2, PHI_ID + 2)].sqrt();
    let rel = (at.1[PHI_ID + 2] - filter).abs() / filter;
    assert!(
        rel < 0.02,
        "pure INS φU σ {}′ vs filter {}′",
        si::to_arcmin(at.1[PHI_ID + 2]),
        si::to_arcmin(filter)
    );
    assert!(si::to_arcmin(filter) < 20.0);
}

/// The post-flight smoother: at every epoch its drift and wind σ are no larger than the
/// filter's, clearly smaller early in the flight (later data speak for earlier states), and its
/// estimates are within their σ of the truth.
#[test]
fn smoother_sharpens_drifts_and_wind() {
    let sc = short();
    let src = sources();
    let cfg = FlightConfig {
        smoother_interval_s: Some(10.0),
        ..FlightConfig::default()
    };
    let f = flight::fly(&sc, &src, &cfg, 5, &mut |_| {});
    let sm = f.smoothed.as_ref().expect("smoothed");
    assert!(sm.len() > 30, "{} epochs", sm.len());
    let states = [
        EPS_ID,
        EPS_ID + 1,
        EPS_ID + 2,
        WIND_ID,
        WIND_ID + 1,
        TAS_SCALE_ID,
    ];
    let mut worst: f64 = 0.0;
    for (s, truth) in sm {
        for &i in &states {
            assert!(
                s.sigma[i] <= s.filter_sigma[i] * (1.0 + 1e-9),
                "t {} {}: smoothed σ {} > filter σ {}",
                s.t,
                NAMES[i],
                s.sigma[i],
                s.filter_sigma[i]
            );
            worst = worst.max(((s.x[i] - truth[i]) / s.sigma[i]).abs());
        }
    }
    assert!(worst < 4.5, "a smoothed error at {worst}σ");
    // Early on the smoother knows the wind (and the drifts) from what came later.
    let early = &sm[2].0;
    assert!(
        early.sigma[WIND_ID] < 0.8 * early.filter_sigma[WIND_ID],
        "{early:?}"
    );
    // The smoothed total drift is the compensation plus the residual state.
    let s = crate_summary(&f);
    assert!(s.drift_calibration.contains_key(&440) || sm.last().unwrap().0.t < 440.0);
}

fn crate_summary(f: &flight::FlightResult) -> adins::sim::smoothing::SmootherSummary {
    adins::sim::smoothing::summary(f).expect("smoother summary")
}

/// The covariance is checked at every prediction and what was found is reported with the flight.
#[test]
fn covariance_health_is_counted_every_step() {
    let sc = short();
    let exp = experiment::run(&sc, &sources(), &FlightConfig::default(), 9, 0, &|_| {});
    let h = exp.main.health;
    // One check per prediction: 360 s at 50 Hz.
    assert_eq!(h.checks, exp.main.counters.predictions);
    assert!(h.checks >= 17_999, "{h:?}");
    assert!(h.ok() && h.max_asymmetry < 1e-12, "{h:?}");
}
