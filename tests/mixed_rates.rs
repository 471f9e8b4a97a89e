//! A device whose messages come at different periods: a lab air data computer sending CAS at
//! 10 Hz and TAS at 20 Hz (`GenMsgCycleTime` 100 / 50 ms, or `[adc] cycle_ms` over the DBC's),
//! with no `end`. `adins check` warns, the rig sends CAS at 10 Hz, and the gateway ends each
//! cycle at the fastest mandatory message, so it takes every TAS sample (waiting for every
//! message, it completed only half the cycles).

mod common;

use adins::cli::check;
use adins::codec::catalog::MsgIndex;
use adins::config::ConfigSource;
use adins::engine::config::GatewayConfig;
use adins::rig::closed_loop::{self, Sender};
use adins::sim::flight::FlightConfig;
use adins::sim::scenario_file;
use adins::wire::Sensor;
use common::{TempDir, repo};

fn gateway_toml() -> String {
    std::fs::read_to_string(repo("config/gateway.toml")).unwrap()
}

/// The private wire with ADC_CAS at 100 ms in the DBC (a copy of the tree).
fn lab_dbc(dir: &TempDir) -> GatewayConfig {
    for d in ["config", "dbc"] {
        std::fs::create_dir_all(dir.join(d)).unwrap();
    }
    std::fs::copy(repo("config/nav.toml"), dir.join("config/nav.toml")).unwrap();
    for e in std::fs::read_dir(repo("dbc")).unwrap() {
        let p = e.unwrap().path();
        if p.extension().is_some_and(|x| x == "dbc") {
            let mut text = std::fs::read_to_string(&p).unwrap();
            if p.file_name().unwrap() == "adc.dbc" {
                let (a, b) = (
                    "BA_ \"GenMsgCycleTime\" BO_ 514 50;",
                    "BA_ \"GenMsgCycleTime\" BO_ 514 100;",
                );
                assert!(text.contains(a), "dbc/adc.dbc: ADC_CAS's cycle time moved");
                text = text.replace(a, b);
            }
            std::fs::write(dir.path().join("dbc").join(p.file_name().unwrap()), text).unwrap();
        }
    }
    let path = dir.join("config/gateway.toml");
    std::fs::write(&path, gateway_toml()).unwrap();
    GatewayConfig::load(&path).unwrap()
}

/// The same through the configuration: the stock DBC, `[adc] cycle_ms = { ADC_CAS = 100 }`.
fn lab_config() -> GatewayConfig {
    let text = gateway_toml().replacen("[adc]\n", "[adc]\ncycle_ms = { ADC_CAS = 100 }\n", 1);
    assert_ne!(text, gateway_toml());
    GatewayConfig::from_source(ConfigSource::new(repo("config/lab.toml"), &text)).unwrap()
}

fn message(cfg: &GatewayConfig, name: &str) -> MsgIndex {
    cfg.catalog.message(name).unwrap()
}

fn fly_and_check(cfg: &GatewayConfig) {
    let report = check::report(cfg);
    let adc = &report[report.find("\n[adc]").unwrap()..report.find("\n[flux_valve]").unwrap()];
    assert!(
        adc.contains("warning: its messages come at different periods")
            && adc.contains("ADC_CAS 100 ms")
            && adc.contains("ADC_TAS 50 ms")
            && adc.contains("a cycle ends at ADC_ALT, its fastest mandatory message"),
        "{adc}"
    );

    let sc = scenario_file::load(&repo("config/scenarios/short.toml")).unwrap();
    let (tas, cas) = (message(cfg, "ADC_TAS"), message(cfg, "ADC_CAS"));
    let (mut n_tas, mut n_cas) = (0u64, 0u64);
    let framed = closed_loop::fly(
        cfg,
        &sc,
        &FlightConfig::default(),
        1,
        &mut |_, s, f| {
            if s == Sender::Rig {
                match cfg.catalog.lookup(f.id()) {
                    Some(m) if m == tas => n_tas += 1,
                    Some(m) if m == cas => n_cas += 1,
                    _ => {}
                }
            }
        },
        &mut |_| {},
    );
    // 360 s at 20 Hz, the first sample at 0.
    assert_eq!(n_tas, 7201);
    assert_eq!(n_cas, 3601, "the rig sends CAS at its 10 Hz");
    let c = framed.engine.counters;
    assert_eq!(c.incomplete_cycles, 0, "{c:#?}");
    assert_eq!(
        c.samples[Sensor::Adc],
        n_tas,
        "every TAS sample taken: {c:#?}"
    );
    assert_eq!(c.rejected[Sensor::Adc], 0, "{c:#?}");
}

#[test]
fn a_lab_adc_with_cas_at_10_hz_in_its_dbc_is_warned_sent_and_fused_at_its_rates() {
    let dir = TempDir::new("mixed-rates");
    fly_and_check(&lab_dbc(&dir));
}

#[test]
fn cycle_ms_overrides_the_dbcs_period_for_the_rig_check_and_gateway() {
    fly_and_check(&lab_config());
}

#[test]
fn the_default_wire_has_one_rate_per_source_and_no_warning() {
    let cfg = GatewayConfig::load(&repo("config/gateway.toml")).unwrap();
    for (s, src) in cfg.compiled.iter() {
        assert!(!src.end_implied, "{s:?}");
        assert_eq!(check::timing_warning(&cfg.catalog, s.key(), src), None);
    }
    assert!(!check::report(&cfg).contains("warning"));
    let std = GatewayConfig::load(&repo("config/standard-429.toml")).unwrap();
    assert!(!check::report(&std).contains("warning"));
}

/// A held field is the latest value of a slower message only while that message is younger
/// than the source's timeout: baro altitude at 1 Hz with a 0.5 s timeout is stale (and its
/// cycles refused, it being needed) in 9 or 10 of every 20 cycles; with a 1.5 s timeout never.
#[test]
fn a_held_field_older_than_the_sources_timeout_is_unusable() {
    let sc = scenario_file::load(&repo("config/scenarios/short.toml")).unwrap();
    for (timeout, lo, hi) in [("0.5", 8 * 360, 10 * 361), ("1.5", 0, 0)] {
        let text = gateway_toml().replacen(
            "[adc]\ntimeout_s = 0.5\n",
            &format!("[adc]\ntimeout_s = {timeout}\ncycle_ms = {{ ADC_ALT = 1000 }}\n"),
            1,
        );
        assert_ne!(text, gateway_toml());
        let cfg =
            GatewayConfig::from_source(ConfigSource::new(repo("config/lab.toml"), &text)).unwrap();
        let framed = closed_loop::fly(
            &cfg,
            &sc,
            &FlightConfig::default(),
            1,
            &mut |_, _, _| {},
            &mut |_| {},
        );
        let c = framed.engine.counters;
        let r = c.rejected[Sensor::Adc];
        assert!((lo..=hi).contains(&r), "timeout {timeout}: {c:#?}");
        assert_eq!(
            c.samples[Sensor::Adc] + r,
            7201,
            "timeout {timeout}: {c:#?}"
        );
        assert_eq!(c.incomplete_cycles, 0);
    }
}

#[test]
fn a_period_for_a_message_the_dbc_lacks_or_of_0_ms_is_refused() {
    for (bad, key) in [
        ("cycle_ms = { NO_SUCH = 100 }", "adc.cycle_ms.NO_SUCH"),
        ("cycle_ms = { ADC_CAS = 0 }", "adc.cycle_ms.ADC_CAS"),
    ] {
        let text = gateway_toml().replacen("[adc]\n", &format!("[adc]\n{bad}\n"), 1);
        let e = GatewayConfig::from_source(ConfigSource::new(repo("config/lab.toml"), &text))
            .unwrap_err();
        assert_eq!(e.key, key, "{e}");
    }
}
