//! What `adins sim` prints: the tables beside the paper's, the observability, the smoother and
//! the Monte Carlo consistency.

use crate::sim::report::{PAPER_RATES, PAPER_TABLE2, PAPER_TABLE3, Summary};

fn print_paper_table(
    title: &str,
    names: [&str; 3],
    paper: &[(u32, [f64; 3])],
    ours: &dyn Fn(u32) -> Option<[f64; 3]>,
) {
    println!("{title}");
    println!("  time s      {:<19}{:<19}{}", names[0], names[1], names[2]);
    for (t, p) in paper {
        if let Some(o) = ours(*t) {
            println!(
                "  {t:6}  {:7.4} ({:7.4})  {:7.4} ({:7.4})  {:7.4} ({:7.4})",
                o[0], p[0], o[1], p[1], o[2], p[2]
            );
        }
    }
    println!();
}

pub fn print_table(s: &Summary) {
    println!(
        "adins sim {} — {} (mode {}, {} model, wind model {}, air angles {}, {} loop, {})",
        s.adins_version,
        s.scenario,
        s.mode,
        s.model,
        s.wind_model,
        s.air_angles,
        s.loop_kind,
        s.path
    );
    println!();
    println!("Position error rate (1σ, nmi/h)   ours: end of cruise / landing        paper");
    println!(
        "  pure INS                         {:8.2} / {:8.2}                {:6.2}",
        s.pure_ins_nmi_per_h.end_of_cruise, s.pure_ins_nmi_per_h.landing, PAPER_RATES.0
    );
    println!(
        "  integrated                       {:8.2} / {:8.2}                {:6.2}",
        s.integrated_nmi_per_h.end_of_cruise, s.integrated_nmi_per_h.landing, PAPER_RATES.1
    );
    println!(
        "  improvement                      {:8.2} / {:8.2}                {:6.2}",
        s.improvement_ratio.end_of_cruise,
        s.improvement_ratio.landing,
        PAPER_RATES.0 / PAPER_RATES.1
    );
    println!();
    let ours2 = |t: u32| {
        s.table2_attitude_sigma
            .get(&t)
            .map(|a| [a.phi_x_arcmin, a.phi_y_arcmin, a.phi_z_arcmin])
    };
    let ours3 = |t: u32| {
        s.table3_drift_sigma
            .get(&t)
            .map(|d| [d.eps_x_deg_per_h, d.eps_y_deg_per_h, d.eps_z_deg_per_h])
    };
    print_paper_table(
        "Table 2 — attitude error 1σ (arcmin), ours (paper)",
        ["φx", "φy", "φz"],
        &PAPER_TABLE2,
        &ours2,
    );
    print_paper_table(
        "Table 3 — gyro drift 1σ (°/h), ours (paper)",
        ["εx", "εy", "εz"],
        &PAPER_TABLE3,
        &ours3,
    );
    println!(
        "True horizontal error (this flight): integrated {:.0} m / {:.0} m, pure INS {:.0} m / {:.0} m",
        s.integrated_true_horizontal_error_m.end_of_cruise,
        s.integrated_true_horizontal_error_m.landing,
        s.pure_ins_true_horizontal_error_m.end_of_cruise,
        s.pure_ins_true_horizontal_error_m.landing
    );
    let h = &s.covariance_health;
    println!(
        "Covariance checks: {} predictions, {} with a negative variance, {} non-finite, {} asymmetric (max {:.1e})",
        h.checks, h.negative_variance, h.non_finite, h.asymmetric, h.max_asymmetry
    );
    if let Some(o) = &s.observability {
        print_observability(o);
    }
    if let Some(sm) = &s.smoother {
        println!();
        println!(
            "Post-flight smoother ({} epochs every {:.0} s): RMS true error / mean σ",
            sm.epochs, sm.epoch_interval_s
        );
        println!("  state                  filter                 smoothed");
        for (k, v) in &sm.states {
            println!(
                "  {k:<20} {:9.4} / {:9.4}    {:9.4} / {:9.4}",
                v.filter_rms_error,
                v.filter_mean_sigma,
                v.smoothed_rms_error,
                v.smoothed_mean_sigma
            );
        }
    }
    if let Some(mc) = &s.monte_carlo {
        println!();
        println!(
            "Monte Carlo ({} runs): RMS true horizontal error integrated {:.0} / {:.0} m ({:.2} nmi/h at the end of cruise), pure INS {:.0} / {:.0} m ({:.2} nmi/h); true improvement {:.2}",
            mc.runs,
            mc.rms_horizontal_error_m.end_of_cruise,
            mc.rms_horizontal_error_m.landing,
            mc.rms_integrated_nmi_per_h.end_of_cruise,
            mc.pure_ins_rms_horizontal_error_m.end_of_cruise,
            mc.pure_ins_rms_horizontal_error_m.landing,
            mc.rms_pure_ins_nmi_per_h.end_of_cruise,
            mc.true_improvement_ratio.end_of_cruise
        );
        println!("  NEES per epoch       dof   mean    95 % bounds      inside  above  below");
        for c in &mc.nees {
            println!(
                "  {:<18} {:4} {:7.2}   [{:6.2}, {:6.2}]   {:5.1} % {:5.1} % {:5.1} %",
                c.states,
                c.dof,
                c.mean,
                c.lower,
                c.upper,
                100.0 * c.fraction_inside,
                100.0 * c.fraction_above,
                100.0 * c.fraction_below
            );
        }
        let verdict = if mc.consistent {
            "consistent".to_string()
        } else {
            let mut v = vec![];
            if !mc.overconfident_in.is_empty() {
                v.push(format!(
                    "OVERCONFIDENT in {}",
                    mc.overconfident_in.join(", ")
                ));
            }
            if !mc.conservative_in.is_empty() {
                v.push(format!("conservative in {}", mc.conservative_in.join(", ")));
            }
            if v.is_empty() {
                v.push("NOT consistent (outside on both sides)".into());
            }
            v.join("; ")
        };
        println!("  verdict: {verdict}");
    }
}

fn print_observability(o: &crate::sim::observability::Observability) {
    println!();
    println!(
        "Observability: σ at the end over σ after the alignment ({:.0} → {:.0} s), and across each turn",
        o.start_s, o.end_s
    );
    print!("  state   flight");
    for t in &o.turns {
        print!("  turn {:.0}–{:.0} s", t.start_s, t.end_s);
    }
    println!();
    for (i, st) in o.flight.iter().enumerate() {
        print!("  {:<7} {:6.3}", st.state, st.ratio);
        for t in &o.turns {
            print!("  {:>15.3}", t.states[i].ratio);
        }
        println!();
    }
    for t in &o.turns {
        println!(
            "  turn {:.0}–{:.0} s informed most: {} (variance × {:.3})",
            t.start_s,
            t.end_s,
            t.most_informed.describe(),
            t.most_informed.variance_ratio
        );
    }
    println!(
        "  least observable over the flight (variance left / at alignment, in start-σ units):"
    );
    for d in &o.least_observable {
        println!("    {:7.3}  {}", d.variance_ratio, d.describe());
    }
}
