//! The loop closed through encoded frames, in process: rig devices → DBC frames → engine →
//! reset frames → rig INS.

mod common;

use adins::engine::config::GatewayConfig;
use adins::rig::closed_loop::{self, Sender};
use adins::sim::flight::FlightConfig;
use adins::sim::scenario_file;
use common::{TempDir, adins_cmd, root};

#[test]
fn short_flight_closes_the_loop_through_frames() {
    let cfg = GatewayConfig::load(&root().join("config/gateway.toml")).unwrap();
    let sc = scenario_file::load(&root().join("config/scenarios/short.toml")).unwrap();
    let (mut rig_frames, mut gw_frames) = (0u64, 0u64);
    let framed = closed_loop::fly(
        &cfg,
        &sc,
        &FlightConfig::default(),
        1,
        &mut |_, s, _| {
            if s == Sender::Rig {
                rig_frames += 1
            } else {
                gw_frames += 1
            }
        },
        &mut |_| {},
    );
    let (r, st, rs) = (framed.flight, framed.engine, framed.rig);
    let c = st.counters;
    eprintln!(
        "{c:#?}\n{:#?}\nphase {:?} updates {} rej {}",
        st.resets, st.phase, st.updates, st.rejected_innovations
    );
    eprintln!(
        "rig: applied {} last seq {} final err {:.0} m pure {:.0} m",
        rs.resets_applied,
        rs.last_applied_seq,
        rs.final_true_horizontal_error_m,
        rs.final_pure_ins_true_horizontal_error_m
    );
    let last = r.records.last().unwrap();
    eprintln!(
        "nees last {:.2} sigma_h {:.0}",
        last.nees.all, last.sigma_horizontal_m
    );
    assert_eq!(c.frames_in, rig_frames);
    assert_eq!(c.frames_accounted(), c.frames_in);
    assert_eq!(c.frames_out, gw_frames);
    assert!(st.resets.sets_acked > 100, "{:?}", st.resets);
    assert_eq!(rs.resets_applied, st.resets.sets_acked);
}

/// `adins replay` of the log `adins sim --log` wrote gives back the gateway's frames bit for bit.
#[test]
fn replay_of_a_sim_log_reproduces_the_gateway_frames() {
    let dir = TempDir::new("replay");
    let log = dir.join("bus.log");
    let st = adins_cmd()
        .args([
            "sim",
            "-q",
            "--scenario",
            "config/scenarios/short.toml",
            "--out",
        ])
        .arg(dir.join("sim"))
        .arg("--log")
        .arg(&log)
        .status()
        .unwrap();
    assert!(st.success());
    let out = dir.join("replay");
    let st = adins_cmd()
        .arg("replay")
        .arg(&log)
        .arg("--out")
        .arg(&out)
        .status()
        .unwrap();
    assert!(st.success());
    let cfg = GatewayConfig::load(&root().join("config/gateway.toml")).unwrap();
    let is_gw = |line: &str| {
        let id = line
            .split_whitespace()
            .nth(2)
            .and_then(|f| f.split('#').next())
            .and_then(|h| u32::from_str_radix(h, 16).ok())
            .unwrap();
        let m = cfg
            .catalog
            .lookup(adins::can::frame::CanId::standard(id).unwrap())
            .unwrap();
        cfg.catalog.messages()[m.0 as usize].transmitter.as_deref() == Some("GW")
    };
    let text = std::fs::read_to_string(&log).unwrap();
    let gw: Vec<&str> = text.lines().filter(|l| is_gw(l)).collect();
    let sent = std::fs::read_to_string(out.join("sent.log")).unwrap();
    let sent: Vec<&str> = sent.lines().collect();
    assert!(gw.len() > 10_000, "{}", gw.len());
    assert_eq!(gw.len(), sent.len());
    assert!(
        gw == sent,
        "first difference at {:?}",
        gw.iter().zip(&sent).position(|(a, b)| a != b)
    );
    // A second replay is bit-identical too, states included.
    let out2 = dir.join("replay2");
    let st = adins_cmd()
        .arg("replay")
        .arg(&log)
        .arg("--out")
        .arg(&out2)
        .status()
        .unwrap();
    assert!(st.success());
    for f in ["sent.log", "states.csv", "status.json"] {
        assert_eq!(
            std::fs::read(out.join(f)).unwrap(),
            std::fs::read(out2.join(f)).unwrap(),
            "{f}"
        );
    }
}

/// The paper's flight through frames: the same navigation result as the direct simulation
/// within the paper's bands, and the true INS error kept bounded by resets that really reach
/// the INS.
#[test]
fn fighter_through_frames_meets_the_paper_bands() {
    use adins::sim::{experiment, report};
    let cfg = GatewayConfig::load(&root().join("config/gateway.toml")).unwrap();
    let sc = scenario_file::load(&root().join("config/scenarios/fighter.toml")).unwrap();
    let fc = FlightConfig::default();
    let flyer = |seed: u64, _main: bool, p: &mut dyn FnMut(f64)| {
        closed_loop::fly(&cfg, &sc, &fc, seed, &mut |_, _, _| {}, p).flight
    };
    let exp = experiment::run_with(&sc, &cfg.sources, &fc, 1, 0, &|_| {}, &flyer);
    let meta = report::Meta {
        scenario: sc.name.clone(),
        mode: fc.nav.mode,
        model: fc.nav.model,
        wind_model: fc.nav.wind_model,
        air_angles: fc.nav.air_angles,
        feedback: fc.nav.feedback,
        framed: true,
        seed: 1,
        config_hash: String::new(),
    };
    let s = report::summarise(meta, &exp);
    let int = s.integrated_nmi_per_h.end_of_cruise;
    assert!((7.0..=16.0).contains(&s.pure_ins_nmi_per_h.end_of_cruise));
    assert!((2.0..=4.0).contains(&int), "integrated {int}");
    assert!(s.improvement_ratio.end_of_cruise >= 2.5);
    assert!(s.table2_attitude_sigma[&5228].phi_x_arcmin < 0.8);
    assert!((0.12..=0.20).contains(&s.table3_drift_sigma[&3600].eps_z_deg_per_h));
    // The true error of the INS under resets stays within 3σ of the filter all flight, and well
    // below the pure INS's at landing.
    for r in &exp.main.records {
        assert!(
            r.true_horizontal_m < 3.0 * r.sigma_horizontal_m + 500.0,
            "t {} true {} σ {}",
            r.t,
            r.true_horizontal_m,
            r.sigma_horizontal_m
        );
    }
    let last = exp.main.records.last().unwrap();
    assert!(
        last.true_horizontal_m < last.pure_true_horizontal_m,
        "{} vs {}",
        last.true_horizontal_m,
        last.pure_true_horizontal_m
    );
}
