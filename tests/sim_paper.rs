//! The paper's flight, reproduced: covariance figures against the paper's bands, the paper's own
//! (level-flight) error model against the complete one, and what modes 1 and 3 make of the
//! flux valve in the turns.

mod common;

use adins::nav::navigator::{ErrorModel, Mode, NavigatorConfig};
use adins::nav::params::{ErrorSources, WindModelId};
use adins::sim::experiment::{self, Experiment};
use adins::sim::flight::FlightConfig;
use adins::sim::report::{self, Meta, Summary};
use adins::sim::scenario::Scenario;
use adins::sim::scenario_file;
use common::root;
use std::sync::OnceLock;

fn sources() -> ErrorSources {
    ErrorSources::load(&root().join("config/nav.toml")).expect("config/nav.toml")
}

fn scenario(name: &str) -> Scenario {
    scenario_file::load(&root().join("config/scenarios").join(name)).expect("scenario")
}

fn run(name: &str, nav: NavigatorConfig, seed: u64) -> (Summary, Experiment) {
    let cfg = FlightConfig {
        nav: nav.clone(),
        ..FlightConfig::default()
    };
    let sc = scenario(name);
    let exp = experiment::run(&sc, &sources(), &cfg, seed, 0, &|_| {});
    let meta = Meta {
        scenario: sc.name.clone(),
        mode: cfg.nav.mode,
        model: cfg.nav.model,
        wind_model: cfg.nav.wind_model,
        air_angles: cfg.nav.air_angles,
        feedback: cfg.nav.feedback,
        framed: false,
        seed,
        config_hash: String::new(),
    };
    (report::summarise(meta, &exp), exp)
}

fn nav(mode: Mode, model: ErrorModel) -> NavigatorConfig {
    NavigatorConfig {
        mode,
        model,
        ..NavigatorConfig::default()
    }
}

fn fighter(mode: Mode, model: ErrorModel) -> &'static Summary {
    static S: [[OnceLock<Summary>; 2]; 3] = [
        [OnceLock::new(), OnceLock::new()],
        [OnceLock::new(), OnceLock::new()],
        [OnceLock::new(), OnceLock::new()],
    ];
    let m = usize::from(mode.number() - 1);
    let k = usize::from(model == ErrorModel::Paper);
    S[m][k].get_or_init(|| run("fighter.toml", nav(mode, model), 1).0)
}

fn phi_z(s: &Summary, t: u32) -> f64 {
    s.table2_attitude_sigma[&t].phi_z_arcmin
}

fn eps(s: &Summary, t: u32) -> [f64; 3] {
    let d = &s.table3_drift_sigma[&t];
    [d.eps_x_deg_per_h, d.eps_y_deg_per_h, d.eps_z_deg_per_h]
}

/// The bands of the paper's results that hold whichever model the filter uses.
fn assert_paper_bands(s: &Summary) {
    let pure = s.pure_ins_nmi_per_h.end_of_cruise;
    let int = s.integrated_nmi_per_h.end_of_cruise;
    assert!((7.0..=16.0).contains(&pure), "pure INS {pure} nmi/h");
    assert!((2.0..=4.0).contains(&int), "integrated {int} nmi/h");
    // Well over 2 with the pure INS flown from the same alignment (the paper's 3.58 compares
    // with a pure INS started at Table 1's 30′).
    assert!(
        s.improvement_ratio.end_of_cruise > 2.0,
        "improvement {}",
        s.improvement_ratio.end_of_cruise
    );
    let t2 = &s.table2_attitude_sigma;
    assert!(t2[&5228].phi_x_arcmin < 0.8, "φx at 5228 s {:?}", t2[&5228]);
    // Level errors fall through the flight (Table 2's "decrease" row).
    assert!(
        t2[&2680].phi_x_arcmin < t2[&440].phi_x_arcmin
            && t2[&2680].phi_y_arcmin < t2[&440].phi_y_arcmin
    );
    assert_eq!(s.covariance_health.negative_variance, 0);
    assert_eq!(s.covariance_health.asymmetric, 0);
}

#[test]
fn complete_model_meets_the_paper_bands() {
    let s = fighter(Mode::Two, ErrorModel::Complete);
    assert_paper_bands(s);
    let ez = eps(s, 3600)[2];
    assert!((0.12..=0.22).contains(&ez), "εz at 3600 s {ez}");
}

/// With every term of the error equations the azimuth is not revealed by turns in mode 2: the
/// platform's own heading resolves the airspeed, so the `f_h × φ_U` velocity error a turn builds
/// cancels the `φ_U × V` resolution error in the observation. Table 2's sharp drop across the
/// turns therefore cannot come from a faithful mode-2 model.
#[test]
fn mode_2_azimuth_is_not_observable_in_turns() {
    let s = fighter(Mode::Two, ErrorModel::Complete);
    let drop = phi_z(s, 2365) / phi_z(s, 2411);
    assert!(drop < 1.2, "φz fell {drop}× across the first turn");
    // East drift hides behind the azimuth error (ω_N·φ_U acts as an east drift).
    assert!(eps(s, 3600)[0] > 0.06, "εx {:?}", eps(s, 3600));
    // The observability report names that combination among the least observable.
    let o = s.observability.as_ref().expect("observability");
    let names: Vec<&str> = o
        .least_observable
        .iter()
        .flat_map(|d| d.components.iter().map(|c| c.0))
        .collect();
    assert!(
        names.contains(&"phiU") && names.contains(&"epsX"),
        "{:?}",
        o.least_observable
    );
}

/// The paper's model (specific force as gravity alone in F) reproduces Table 2's azimuth
/// pattern and Table 3's east drift.
#[test]
fn paper_model_reproduces_table2_and_table3() {
    let s = fighter(Mode::Two, ErrorModel::Paper);
    assert_paper_bands(s);
    let drop = phi_z(s, 2365) / phi_z(s, 2411);
    assert!(drop >= 3.0, "φz fell only {drop}× across the first turn");
    assert!(
        phi_z(s, 5228) > 2.0 * phi_z(s, 2680),
        "φz must grow again in the final cruise"
    );
    assert!(eps(s, 3600)[0] <= 0.07, "εx at 3600 s {:?}", eps(s, 3600));
}

/// Mode 3 fuses the flux valve through its deviation harmonics: in a turn the valve is read at
/// every heading, which separates the one- and two-cycle terms from φ_U, and φ_U drops for
/// that physical reason; the azimuth drift then shows too.
#[test]
fn mode_3_turns_calibrate_the_flux_valve() {
    let s = fighter(Mode::Three, ErrorModel::Complete);
    assert_paper_bands(s);
    let drop = phi_z(s, 2365) / phi_z(s, 2411);
    assert!(drop > 1.8, "φz fell only {drop}× across the first turn");
    let o = s.observability.as_ref().expect("observability");
    let turn = &o.turns[0];
    let ratio = |n: &str| turn.states.iter().find(|x| x.state == n).unwrap().ratio;
    // The one-cycle terms are what the turn calibrates; the index error stays (it is one sum
    // with φ_U to the valve).
    assert!(ratio("fvB") < 0.5 && ratio("fvC") < 0.5, "{turn:?}");
    assert!(ratio("fvA") > 0.95, "{turn:?}");
    assert!(
        turn.most_informed
            .components
            .iter()
            .any(|c| c.0.starts_with("fv")),
        "{:?}",
        turn.most_informed
    );
    // With the azimuth held by the valve, εz becomes observable (Table 3's fall).
    assert!(eps(s, 3600)[2] < 0.1, "εz {:?}", eps(s, 3600));
    // Better than mode 2 in position.
    let m2 = fighter(Mode::Two, ErrorModel::Complete);
    assert!(s.integrated_nmi_per_h.end_of_cruise < m2.integrated_nmi_per_h.end_of_cruise);
}

/// Mode 1 (the paper's, S2 closed) resolves TAS by the valve's heading: φ_U leaves the
/// observation, so the velocity error a turn builds from it (`f_h × φ_U`) is seen; φ_z drops in
/// the turns and grows again in straight flight — the paper's Table 2 pattern, physically.
#[test]
fn mode_1_sees_the_azimuth_in_turns() {
    let s = fighter(Mode::One, ErrorModel::Complete);
    assert_paper_bands(s);
    let drop = phi_z(s, 2365) / phi_z(s, 2411);
    assert!(drop > 1.5, "φz fell only {drop}× across the first turn");
    assert!(phi_z(s, 5228) > phi_z(s, 2680), "φz grows again in cruise");
}

#[test]
fn wind_model_i_is_calmer_than_ii() {
    let (w1, e1) = run(
        "short.toml",
        NavigatorConfig {
            wind_model: WindModelId::I,
            ..NavigatorConfig::default()
        },
        1,
    );
    let (w2, _) = run("short.toml", NavigatorConfig::default(), 1);
    // Model I's smaller mean-wind σ starts the filter's wind states lower …
    let s0 = &e1.main.records[0].sigma;
    assert!(s0[adins::nav::state::WIND_ID + 1] < 0.6 * adins::nav::params::si::kmh(80.4));
    // … and the integrated error rate differs from model II's.
    assert!(
        (w1.integrated_nmi_per_h.landing - w2.integrated_nmi_per_h.landing).abs() > 1e-3,
        "{} {}",
        w1.integrated_nmi_per_h.landing,
        w2.integrated_nmi_per_h.landing
    );
}

#[test]
fn same_seed_same_flight_bit_for_bit() {
    let a = run("short.toml", NavigatorConfig::default(), 42).1;
    let b = run("short.toml", NavigatorConfig::default(), 42).1;
    let c = run("short.toml", NavigatorConfig::default(), 43).1;
    let bits = |e: &Experiment| -> Vec<u64> {
        e.main
            .records
            .iter()
            .flat_map(|r| {
                r.truth
                    .iter()
                    .chain(r.estimate.iter())
                    .chain(r.sigma.iter())
                    .map(|v| v.to_bits())
                    .collect::<Vec<_>>()
            })
            .collect()
    };
    assert_eq!(bits(&a), bits(&b));
    assert_ne!(bits(&a), bits(&c));
}
