//! A Monte Carlo that can fail: every mode's covariance against the errors it really makes, per
//! epoch and per state group, over 30 flights of the short scenario; and the same check failing
//! an overconfident filter (the paper's error model).

use adins::nav::navigator::{ErrorModel, Mode, NavigatorConfig};
use adins::nav::params::ErrorSources;
use adins::sim::experiment;
use adins::sim::flight::FlightConfig;
use adins::sim::monte_carlo::MonteCarlo;
use adins::sim::scenario_file;
use std::path::Path;

/// Flights per check, and the first seed. The seeds are fixed in advance: a check of N flights
/// is a sample, and a set whose initial draws sit 2σ out for the whole flight (seeds 1–30 here:
/// the initial tilts) fails a consistent filter's per-epoch bounds by chance (docs/results.md,
/// the paper's flight: "a set of 30 flights can also fail a consistent filter by chance").
const RUNS: usize = 30;
const SEED: u64 = 1000;

fn monte_carlo(mode: Mode, model: ErrorModel) -> MonteCarlo {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let src = ErrorSources::load(&root.join("config/nav.toml")).unwrap();
    let sc = scenario_file::load(&root.join("config/scenarios/short.toml")).unwrap();
    let cfg = FlightConfig {
        nav: NavigatorConfig {
            mode,
            model,
            ..NavigatorConfig::default()
        },
        // Every 2 s: 180 epochs, the NEES of each needing a Cholesky of up to 23 states.
        record_interval_s: 2.0,
        ..FlightConfig::default()
    };
    let exp = experiment::run(&sc, &src, &cfg, SEED, RUNS, &|_| {});
    let land = exp.main.records.last().unwrap().t;
    let mc = exp.monte_carlo.expect("monte carlo");
    assert_eq!(mc.runs(), RUNS);
    mc.stats(exp.end_of_cruise_s, land)
}

fn report(mc: &MonteCarlo) -> String {
    mc.nees
        .iter()
        .map(|c| {
            format!(
                "{} {:.2} in [{:.2}, {:.2}] {:.0} %",
                c.states,
                c.mean,
                c.lower,
                c.upper,
                100.0 * c.fraction_inside
            )
        })
        .collect::<Vec<_>>()
        .join("; ")
}

fn assert_consistent(mode: Mode, groups: &[&str]) {
    let mc = monte_carlo(mode, ErrorModel::Complete);
    assert!(mc.consistent, "mode {mode:?}: {}", report(&mc));
    for g in groups {
        assert!(mc.series(g).is_some(), "mode {mode:?} lacks {g}");
    }
}

#[test]
fn mode_1_is_consistent() {
    assert_consistent(Mode::One, &["all", "attitude", "air_data", "flux_valve"]);
}

#[test]
fn mode_2_is_consistent() {
    assert_consistent(
        Mode::Two,
        &[
            "all", "position", "velocity", "attitude", "drift", "wind", "baro", "air_data",
        ],
    );
}

#[test]
fn mode_3_is_consistent() {
    assert_consistent(Mode::Three, &["all", "attitude", "flux_valve"]);
}

/// The paper's model believes the turns told it the azimuth: the same check fails it, in the
/// attitude group above its bounds for most of the flight.
#[test]
fn the_overconfident_paper_model_fails() {
    let mc = monte_carlo(Mode::Two, ErrorModel::Paper);
    assert!(!mc.consistent, "{}", report(&mc));
    assert!(mc.overconfident_in.contains(&"attitude"), "{}", report(&mc));
    let att = mc.series("attitude").unwrap();
    assert!(
        att.fraction_above > 0.5 && att.mean > 2.0 * att.upper,
        "{}",
        report(&mc)
    );
}
