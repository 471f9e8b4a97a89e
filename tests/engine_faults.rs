//! The engine under faults: silent and failing air data, spikes, bit errors, unknown IDs, an
//! INS that does not (or late) acknowledge, late and out-of-order frames. Each test flies the
//! short scenario through the rig with a fault injector between rig and engine.

mod common_engine;

use adins::can::frame::{CanId, Frame};
use adins::engine::Phase;
use adins::nav::navigator::Aid;
use adins::nav::state::V_ID;
use adins::rig::RigOptions;
use adins::wire::Sensor;
use common_engine::*;
use std::cell::Cell;
use std::collections::VecDeque;

fn nav_phase(p: Phase) -> bool {
    matches!(p, Phase::NavCoarse | Phase::NavFine)
}

/// A steady state check at the end of a flight: accounting holds and the rig INS's true error
/// is inside 3σ of the filter.
fn assert_consistent(l: &Loop, what: &str) {
    let c = l.engine.counters();
    assert_eq!(c.frames_in, l.delivered, "{what}: frames_in");
    assert_eq!(c.frames_accounted(), c.frames_in, "{what}: {c:#?}");
    let (e, s) = (l.true_horizontal_error_m(), l.sigma_horizontal_m());
    eprintln!("{what}: true horizontal error {e:.1} m, filter 1σ {s:.1} m");
    assert!(e < 3.0 * s, "{what}: true error {e:.1} m vs 1σ {s:.1} m");
}

#[test]
fn baseline_clean_flight_is_consistent() {
    let mut l = Loop::new(RigOptions::default());
    let mut worst_v = 0.0f64;
    l.run(&mut clean, &mut |l| {
        if l.rig.t() > 10.0 {
            let (ev, sv) = l.corrected_velocity_error();
            worst_v = worst_v.max(ev / sv);
        }
    });
    let st = l.engine.status();
    eprintln!(
        "{:#?}\n{:?}\nworst corrected velocity error/σ {worst_v:.2}",
        st.counters, st.resets
    );
    assert!(worst_v < 4.0);
    assert!(nav_phase(st.phase), "{:?}", st.phase);
    assert_eq!(st.counters.parity_words, 0);
    assert_eq!(st.counters.out_of_order, 0);
    assert_consistent(&l, "clean");
}

/// (1) Air data silent for 30 s mid-flight: reported, the filter coasts, then recovers.
#[test]
fn adc_silent_for_30_s_coasts_and_recovers() {
    let (g0, g1) = (150.0, 180.0);
    let mut l = Loop::new(RigOptions::default());
    let mut inj = |t: f64, d: Dir, f: Frame, out: &mut Out| {
        if d == Dir::ToEngine && is_adc(&f) && (g0..g1).contains(&t) {
            return;
        }
        out.at(t, f);
    };
    let nav = |l: &Loop| {
        let n = l.engine.navigator();
        (
            n.counters().updates,
            n.status(Aid::VelocityEast).time_last_fuse,
            n.covariance()[(V_ID, V_ID)],
            l.sigma_horizontal_m(),
        )
    };
    l.run_until(g0, &mut inj, &mut |_| {});
    let before = nav(&l);
    assert!(l.engine.status().health.ok[Sensor::Adc]);
    assert!(nav_phase(l.engine.phase()), "{:?}", l.engine.phase());
    // The engine notices within its ADC timeout (0.5 s) plus a cycle.
    l.run_until(g0 + 0.6, &mut inj, &mut |_| {});
    let start = nav(&l);
    let mut phases = Vec::new();
    l.run_until(g1, &mut inj, &mut |l| {
        let st = l.engine.status();
        assert!(
            !st.health.ok[Sensor::Adc],
            "t {}: adc_ok during the gap",
            st.t
        );
        assert_eq!(st.phase, Phase::NoAirData, "t {}", st.t);
        phases.push(st.phase);
    });
    let end = nav(&l);
    eprintln!("before gap {before:?}\ngap start {start:?}\ngap end {end:?}");
    assert!(!phases.is_empty());
    // Coasting: no air-data update in the gap, the last fusion stays before it.
    assert_eq!(start.0, end.0, "updates during the gap");
    assert_eq!(start.1, end.1, "time_last_fuse moved during the gap");
    assert!(end.1 < g0, "last fuse {} not before the gap", end.1);
    // Uncertainty grows while coasting.
    assert!(
        end.2 > 1.05 * start.2,
        "velocity variance {} → {}",
        start.2,
        end.2
    );
    assert!(end.3 > start.3, "horizontal σ {} → {}", start.3, end.3);
    // Recovery.
    l.run_until(g1 + 1.0, &mut inj, &mut |_| {});
    let after = nav(&l);
    let st = l.engine.status();
    eprintln!("1 s after gap {after:?} phase {:?}", st.phase);
    assert!(st.health.ok[Sensor::Adc]);
    assert!(nav_phase(st.phase), "{:?}", st.phase);
    assert!(after.0 >= end.0 + 3 * 15, "updates {} → {}", end.0, after.0);
    assert!(after.1 >= g1, "time_last_fuse {}", after.1);
    l.run(&mut inj, &mut |_| {});
    assert_consistent(&l, "adc silent");
}

/// (2) The TAS word reports failure warning (BNR SSM 00, parity regenerated) for 20 s.
#[test]
fn adc_failure_warning_rejects_and_recovers() {
    let (g0, g1) = (120.0, 140.0);
    let mut l = Loop::new(RigOptions::default());
    let c = l.catalog.clone();
    let tas = id_of(&c, "ADC_TAS");
    let bad = Cell::new(0u64);
    let mut inj = |t: f64, d: Dir, f: Frame, out: &mut Out| {
        if d == Dir::ToEngine && f.id() == tas && (g0..g1).contains(&t) {
            bad.set(bad.get() + 1);
            return out.at(t, with_ssm(&c, &f, "ADC_TAS", "TASF_DATA", 0b00));
        }
        out.at(t, f);
    };
    l.run_until(g0, &mut inj, &mut |_| {});
    let c0 = l.engine.counters();
    let u0 = l.engine.navigator().counters().updates;
    assert_eq!(c0.rejected[Sensor::Adc], 0);
    l.run_until(g0 + 0.6, &mut inj, &mut |_| {});
    let u_start = l.engine.navigator().counters().updates;
    l.run_until(g1, &mut inj, &mut |l| {
        let st = l.engine.status();
        assert!(!st.health.ok[Sensor::Adc], "t {}", st.t);
        assert_eq!(st.phase, Phase::NoAirData, "t {}", st.t);
    });
    let c1 = l.engine.counters();
    let bad = bad.get();
    let u1 = l.engine.navigator().counters().updates;
    eprintln!(
        "bad TAS frames {bad}: adc_rejected {} unusable_words {} parity {} adc_samples {} → {}, updates {u0} → {u_start} → {u1}",
        c1.rejected[Sensor::Adc],
        c1.unusable_words,
        c1.parity_words,
        c0.samples[Sensor::Adc],
        c1.samples[Sensor::Adc]
    );
    assert!(bad >= 399, "{bad}");
    assert!(
        c1.rejected[Sensor::Adc] >= bad - 1 && c1.rejected[Sensor::Adc] <= bad,
        "{c1:?}"
    );
    assert_eq!(
        c1.unusable_words - c0.unusable_words,
        c1.rejected[Sensor::Adc]
    );
    assert_eq!(c1.parity_words, 0, "only the SSM is bad");
    assert!(c1.samples[Sensor::Adc] - c0.samples[Sensor::Adc] <= 1);
    assert_eq!(u_start, u1, "no update from a failed sample");
    l.run_until(g1 + 1.0, &mut inj, &mut |_| {});
    let st = l.engine.status();
    assert!(st.health.ok[Sensor::Adc]);
    assert!(nav_phase(st.phase), "{:?}", st.phase);
    assert!(st.updates > u1 + 45, "updates {} after {u1}", st.updates);
    l.run(&mut inj, &mut |_| {});
    assert_consistent(&l, "adc failure warning");
}

/// (3) One TAS sample +150 m/s and one baro-altitude sample +3000 m: gated, and no reset
/// carries them to the INS.
#[test]
fn spikes_are_gated_and_never_reset_the_ins() {
    let (t_tas, t_alt) = (200.0, 230.0);
    let mut l = Loop::new(RigOptions::default());
    let c = l.catalog.clone();
    let (tas, alt) = (id_of(&c, "ADC_TAS"), id_of(&c, "ADC_ALT"));
    // Re-encoding a decoded frame unchanged gives it back bit for bit.
    let done = (Cell::new(false), Cell::new(false));
    let mut inj = |t: f64, d: Dir, f: Frame, out: &mut Out| {
        if d == Dir::ToEngine && f.id() == tas && t >= t_tas && !done.0.get() {
            done.0.set(true);
            assert_eq!(nudge(&c, &f, "ADC_TAS", "TASF_DATA", 0.0), f);
            return out.at(t, nudge(&c, &f, "ADC_TAS", "TASF_DATA", 150.0));
        }
        if d == Dir::ToEngine && f.id() == alt && t >= t_alt && !done.1.get() {
            done.1.set(true);
            assert_eq!(nudge(&c, &f, "ADC_ALT", "PALT_DATA", 0.0), f);
            return out.at(t, nudge(&c, &f, "ADC_ALT", "PALT_DATA", 3000.0));
        }
        out.at(t, f);
    };
    let mut resets = ResetDecoder::new(l.engine.config());
    let collect = |l: &Loop, r: &mut ResetDecoder| {
        for (t, f) in &l.gw_step {
            r.on_frame(&l.catalog, *t, f);
        }
    };
    let rej = |l: &Loop| l.engine.navigator().counters().rejections;
    let window = |l: &mut Loop, t0: f64, inj: &mut Injector, r: &mut ResetDecoder| {
        l.run_until(t0 - 0.01, inj, &mut |l| collect(l, r));
        let r0 = rej(l);
        let n0 = r.sets.len();
        l.run_until(t0 + 0.2, inj, &mut |l| collect(l, r));
        let r1 = rej(l);
        l.run_until(t0 + 10.0, inj, &mut |l| collect(l, r));
        let after = &r.sets[n0..];
        let dv = after.iter().map(|s| s.dv_max()).fold(0.0, f64::max);
        let dh = after.iter().map(|s| s.dh().abs()).fold(0.0, f64::max);
        eprintln!(
            "spike at {t0}: rejections {r0} → {r1}; {} reset sets in 10 s, max |dv| {dv:.3} m/s, max |dh| {dh:.2} m",
            after.len()
        );
        assert!(after.len() >= 9, "resets went on: {}", after.len());
        assert!(dv < 2.0 && dh < 50.0, "{after:?}");
        r1 - r0
    };
    let d_tas = window(&mut l, t_tas, &mut inj, &mut resets);
    let d_alt = window(&mut l, t_alt, &mut inj, &mut resets);
    assert!(done.0.get() && done.1.get());
    assert_eq!(d_tas, 2, "TAS spike: both velocity components gated");
    assert_eq!(d_alt, 1, "altitude spike: the altitude gated");
    l.run(&mut inj, &mut |l| collect(l, &mut resets));
    assert_consistent(&l, "spikes");
}

/// (4) One random bit flipped in 1 % of the rig's frames, and frames with unknown IDs.
#[test]
fn parity_errors_and_unknown_ids_are_counted() {
    let mut l = Loop::new(RigOptions::default());
    let mut rng = Xs(0x9E37_79B9_7F4A_7C15);
    let (mut flips, mut unknown, mut ins_hit, mut adc_hit) = (0u64, 0u64, 0u64, 0u64);
    let strangers = [
        Frame::classic(CanId::Standard(0x555), &[1, 2, 3, 4, 5, 6, 7, 8]).unwrap(),
        Frame::classic(CanId::Standard(0x7FF), &[]).unwrap(),
        Frame::classic(CanId::Extended(0x100), &[0; 8]).unwrap(), // INS_TIME's number, extended
        Frame::fd(CanId::Extended(0x1ABC_DEF0), 0, &[0xAA; 64]).unwrap(),
    ];
    let mut inj = |t: f64, d: Dir, f: Frame, out: &mut Out| {
        if d != Dir::ToEngine {
            return out.at(t, f);
        }
        if rng.below(200) == 0 {
            unknown += 1;
            out.at(t, strangers[rng.below(4) as usize]);
        }
        if rng.below(100) == 0 && !f.is_empty() {
            flips += 1;
            ins_hit += u64::from(is_ins(&f));
            adc_hit += u64::from(is_adc(&f));
            return out.at(t, flip_bit(&f, rng.below(64) as usize));
        }
        out.at(t, f);
    };
    l.run(&mut inj, &mut |l| {
        let c = l.engine.counters();
        assert_eq!(c.frames_accounted(), c.frames_in);
    });
    let c = l.engine.counters();
    eprintln!("flips {flips} (INS {ins_hit}, ADC {adc_hit}), unknown {unknown}\n{c:#?}");
    assert!(flips > 2000 && unknown > 1000);
    assert_eq!(
        c.parity_words, flips,
        "each flipped bit breaks one word's parity"
    );
    assert_eq!(c.frames_unknown_id, unknown);
    assert_eq!(c.unusable_words, 0, "parity errors are not double-counted");
    assert!(
        c.rejected[Sensor::Ins] > 0 && c.rejected[Sensor::Ins] <= ins_hit,
        "{c:?}"
    );
    assert!(
        c.rejected[Sensor::Adc] > 0 && c.rejected[Sensor::Adc] <= adc_hit,
        "{c:?}"
    );
    assert!(nav_phase(l.engine.phase()));
    assert!(l.engine.resets().counters.sets_acked > 300);
    assert_consistent(&l, "bit errors");
}

/// (5a) An INS that never acknowledges: one set, bounded resends, reported, no pile-up, and
/// the navigation still corrected by the set in flight.
#[test]
fn ins_not_acknowledging_does_not_pile_up_resets() {
    let opts = RigOptions {
        acknowledge: false,
        ..RigOptions::default()
    };
    let mut l = Loop::new(opts);
    let max_retries = l.engine.config().file.resets.max_retries;
    let mut worst = (0.0f64, 0.0f64, 0.0f64);
    let mut worst_v = (0.0f64, 0.0f64, 0.0f64);
    let mut samples = Vec::new();
    l.run(&mut clean, &mut |l| {
        let r = l.engine.resets().counters;
        assert!(r.sets_sent <= 1, "{r:?}");
        assert!(r.resends <= u64::from(max_retries), "{r:?}");
        let t = l.rig.t();
        if t > 10.0 {
            let st = l.engine.status();
            assert!(st.ins_not_acking, "t {t}");
            assert_eq!(st.phase, Phase::Fault, "t {t}");
            let (e, s) = (l.corrected_error_m(), l.sigma_horizontal_m());
            if e / s > worst.0 {
                worst = (e / s, e, s);
            }
            let (ev, sv) = l.corrected_velocity_error();
            if ev / sv > worst_v.0 {
                worst_v = (ev / sv, ev, sv);
            }
            if (t % 60.0) < 0.01 {
                samples.push((t, e, s, l.true_horizontal_error_m()));
            }
        }
    });
    let st = l.engine.status();
    let rs = l.rig.summary();
    eprintln!(
        "{:?}\nrig: applied {} commands received {}",
        st.resets, rs.resets_applied, rs.commands_received
    );
    for (t, e, s, raw) in &samples {
        eprintln!("t {t:.0}: corrected error {e:.0} m, 1σ {s:.0} m, raw INS error {raw:.0} m");
    }
    eprintln!(
        "worst corrected/σ {:.2} ({:.0} m vs {:.0} m)",
        worst.0, worst.1, worst.2
    );
    assert_eq!(st.resets.sets_sent, 1, "only the coarse-alignment set");
    assert_eq!(st.resets.resends, u64::from(max_retries));
    assert_eq!(st.resets.sets_acked, 0);
    assert_eq!(st.resets.ack_timeouts, 1);
    assert_eq!(rs.resets_applied, 0);
    // Then one probe every 5 s, no more: the 360 s flight sees about 70.
    assert!(
        (60..=75).contains(&st.resets.probes),
        "probes {}",
        st.resets.probes
    );
    // Every send (first, resends, probes) is 9 reset components + 2 drift frames.
    assert_eq!(
        rs.commands_received,
        11 * (1 + u64::from(max_retries) + st.resets.probes)
    );
    let c = l.engine.counters();
    assert_eq!(c.frames_accounted(), c.frames_in);
    // The estimate stays consistent with the truth although the INS is never reset.
    eprintln!(
        "worst corrected velocity error/σ {:.2} ({:.2} m/s vs {:.2} m/s)",
        worst_v.0, worst_v.1, worst_v.2
    );
    assert!(worst.0 < 3.0, "corrected position off by {:.1}σ", worst.0);
    assert!(
        worst_v.0 < 4.0,
        "corrected velocity off by {:.1}σ",
        worst_v.0
    );
}

/// (5b) The INS acknowledges late (gateway frames reach it `delay` s late): no set applied
/// twice, none lost.
fn late_acks(delay: f64) -> (u64, u64) {
    let mut l = Loop::new(RigOptions::default());
    let mut inj = |t: f64, d: Dir, f: Frame, out: &mut Out| match d {
        Dir::ToRig => out.at(t + delay, f),
        Dir::ToEngine => out.at(t, f),
    };
    l.run(&mut inj, &mut |_| {});
    let st = l.engine.status();
    let rs = l.rig.summary();
    eprintln!(
        "delay {delay} s: {:?} phase {:?}; rig applied {} duplicates {} last seq {}",
        st.resets,
        st.phase,
        rs.resets_applied,
        rs.duplicate_components_ignored,
        rs.last_applied_seq
    );
    assert!(!st.ins_not_acking);
    assert_eq!(st.resets.ack_timeouts, 0);
    assert_eq!(rs.resets_applied, st.resets.sets_acked, "applied once each");
    assert!(st.resets.sets_sent - st.resets.sets_acked <= 1, "none lost");
    assert!(st.resets.sets_acked > 150, "{:?}", st.resets);
    assert_consistent(&l, &format!("late acks {delay} s"));
    (st.resets.resends, rs.duplicate_components_ignored)
}

#[test]
fn late_acknowledgements_apply_each_set_once() {
    let (resends, dups) = late_acks(0.3);
    assert_eq!((resends, dups), (0, 0), "0.3 s is inside the ack timeout");
    // Past the ack timeout: every set is resent once, the INS ignores the copy.
    let (resends, dups) = late_acks(0.7);
    assert!(resends > 100);
    assert_eq!(dups, 9 * resends, "each resend's nine components ignored");
}

/// Air-data samples accepted by the engine vs. what the navigator did with them: fused (three
/// scalar updates or rejections each, mode 2) or unpaired, or held during coarse alignment.
fn adc_fate(l: &Loop) -> (u64, u64, u64) {
    let c = l.engine.counters();
    let n = l.engine.navigator().counters();
    assert_eq!((n.updates + n.rejections) % 3, 0);
    (
        c.samples[Sensor::Adc],
        (n.updates + n.rejections) / 3,
        n.unpaired,
    )
}

/// (6a) Air data late by `lo..hi` s (each sample's frames together).
fn late_adc(lo: f64, hi: f64) -> (u64, u64, u64) {
    let mut l = Loop::new(RigOptions::default());
    let mut rng = Xs(7);
    let mut cycle_delay = 0.0;
    let adc_time = id_of(&l.catalog, "ADC_TIME");
    let mut inj = |t: f64, d: Dir, f: Frame, out: &mut Out| {
        if d == Dir::ToEngine && is_adc(&f) {
            if f.id() == adc_time {
                cycle_delay = lo + (hi - lo) * rng.unit();
            }
            return out.at(t + cycle_delay, f);
        }
        out.at(t, f);
    };
    let mut aligned_at = None;
    l.run(&mut inj, &mut |l| {
        if aligned_at.is_none() && l.engine.phase() != Phase::Align {
            aligned_at = Some(l.engine.counters().samples[Sensor::Adc]);
        }
    });
    let (acc, fused, unpaired) = adc_fate(&l);
    let c = l.engine.counters();
    eprintln!(
        "ADC late {lo}–{hi} s: accepted {acc}, fused {fused}, unpaired {unpaired}, out_of_order {}, incomplete {}, before alignment {aligned_at:?}",
        c.out_of_order, c.incomplete_cycles
    );
    let held = aligned_at.unwrap();
    assert!(acc - fused - unpaired <= held + 1, "samples unaccounted");
    assert_consistent(&l, &format!("ADC late {lo}–{hi} s"));
    (acc - held, fused, unpaired)
}

#[test]
fn late_air_data_is_fused_or_counted() {
    // Inside one INS cycle (20 ms): every sample is still paired.
    let (acc, fused, unpaired) = late_adc(0.0, 0.019);
    assert_eq!(unpaired, 0);
    assert!(fused + 1 >= acc);
    // 30–60 ms late: after one or two later INS cycles.
    let (acc, fused, unpaired) = late_adc(0.030, 0.060);
    assert_eq!(fused + unpaired + 1, acc.max(fused + unpaired + 1));
    eprintln!(
        "30–60 ms late: {:.1} % of the samples fused",
        100.0 * fused as f64 / acc as f64
    );
}

/// (6b) INS cycles with frames swapped, and old frames delivered a second time.
#[test]
fn reordered_and_repeated_ins_frames_are_counted() {
    let mut l = Loop::new(RigOptions::default());
    let mut rng = Xs(11);
    let mut held: Option<(f64, Frame)> = None;
    let mut history: VecDeque<Frame> = VecDeque::new();
    let (mut swaps, mut repeats) = (0u64, 0u64);
    let mut inj = |t: f64, d: Dir, f: Frame, out: &mut Out| {
        if d != Dir::ToEngine || !is_ins(&f) {
            return out.at(t, f);
        }
        history.push_back(f);
        if history.len() > 300 {
            history.pop_front();
        }
        // Swap a frame with the one after it, within the cycle (1 % of frames).
        if let Some((_, h)) = held.take() {
            out.at(t, f);
            out.at(t, h);
            return;
        }
        if raw_id(&f) != 0x10E && rng.below(100) == 0 {
            swaps += 1;
            held = Some((t, f));
            return;
        }
        out.at(t, f);
        // Replay an old frame (0.1 % of frames), 1 to 20 cycles old.
        if rng.below(1000) == 0 && history.len() == 300 {
            repeats += 1;
            let k = 15 * (1 + rng.below(19) as usize);
            out.at(t, history[history.len() - 1 - k]);
        }
    };
    l.run(&mut inj, &mut |l| {
        let c = l.engine.counters();
        assert_eq!(c.frames_accounted(), c.frames_in);
    });
    let c = l.engine.counters();
    let n = l.engine.navigator().counters();
    eprintln!("swaps {swaps} repeats {repeats}\n{c:#?}\n{n:?}");
    assert!(swaps > 1000 && repeats > 100);
    assert!(c.incomplete_cycles > 0 && c.frames_orphan > 0 && c.frames_duplicate > 0);
    assert_eq!(
        c.range_rejected, 0,
        "no cycle assembled from a mix of copies"
    );
    assert_eq!(n.rejections, 0, "nothing odd reached the filter");
    assert!(nav_phase(l.engine.phase()));
    assert_consistent(&l, "reordered INS frames");
}

/// (6c) A frame repeated inside its own cycle (a bus retransmission, a replaying bridge) must
/// not count twice: the assembler sums coarse + fine terms, so a repeat must not add again.
#[test]
fn a_frame_repeated_within_its_cycle_is_not_summed_twice() {
    let mut l = Loop::new(RigOptions::default());
    let c = l.catalog.clone();
    let (vn, alt, tas) = (
        id_of(&c, "INS_VN"),
        id_of(&c, "INS_ALT"),
        id_of(&c, "ADC_TAS"),
    );
    let mut repeats = 0u64;
    let mut inj = |t: f64, d: Dir, f: Frame, out: &mut Out| {
        out.at(t, f);
        if d == Dir::ToEngine && t > 100.0 && (f.id() == vn || f.id() == alt || f.id() == tas) {
            repeats += 1;
            out.at(t, f);
        }
    };
    let mut worst = (0.0f64, 0.0f64);
    l.run(&mut inj, &mut |l| {
        if l.rig.t() <= 100.5 {
            return;
        }
        let (Some(s), truth) = (l.engine.navigator().last_ins(), l.rig.world().ins_output()) else {
            return;
        };
        // The navigator's copy is corrected by the reset in flight: allow a few m/s and m.
        worst.0 = worst.0.max((s.vel.y - truth.vel.y).abs());
        worst.1 = worst.1.max((s.h - truth.h).abs());
    });
    let cn = l.engine.counters();
    let n = l.engine.navigator().counters();
    eprintln!(
        "repeats {repeats}; worst INS-copy error: v_n {:.2} m/s, h {:.1} m\n{cn:#?}\n{n:?}",
        worst.0, worst.1
    );
    assert!(
        worst.0 < 2.0 && worst.1 < 20.0,
        "repeated frame summed twice: {worst:?}"
    );
    assert_eq!(cn.frames_accounted(), cn.frames_in);
    assert_eq!(cn.frames_duplicate + cn.frames_orphan, repeats);
    assert_eq!(n.rejections, 0);
    assert!(n.updates > 15_000, "{n:?}");
    assert_consistent(&l, "repeated frames");
}

/// (6d) One cycle whose time tag is far ahead (a corrupted tag with good parity, +1000 s):
/// it must be refused, not taken as the new time — otherwise every later cycle is "out of
/// order" and the gateway is dead for the rest of the flight. Once for the INS, once for air
/// data.
fn one_future_tag(msg: &'static str, sig: &'static str, at: f64) -> Loop {
    let mut l = Loop::new(RigOptions::default());
    let c = l.catalog.clone();
    let id = id_of(&c, msg);
    let done = Cell::new(false);
    let mut inj = |t: f64, d: Dir, f: Frame, out: &mut Out| {
        if d == Dir::ToEngine && f.id() == id && t >= at && !done.get() {
            done.set(true);
            return out.at(t, nudge(&c, &f, msg, sig, 1000.0));
        }
        out.at(t, f);
    };
    l.run_until(at + 2.0, &mut inj, &mut |_| {});
    let c0 = l.engine.counters();
    let u0 = l.engine.navigator().counters().updates;
    l.run(&mut inj, &mut |_| {});
    let c1 = l.engine.counters();
    let st = l.engine.status();
    eprintln!(
        "{msg} tag +1000 s at {at}: range_rejected {} out_of_order {}, INS cycles {} → {}, ADC samples {} → {}, updates {u0} → {}, phase {:?}, resets {:?}",
        c1.range_rejected,
        c1.out_of_order,
        c0.samples[Sensor::Ins],
        c1.samples[Sensor::Ins],
        c0.samples[Sensor::Adc],
        c1.samples[Sensor::Adc],
        st.updates,
        st.phase,
        st.resets
    );
    assert!(done.get());
    assert!(
        c1.samples[Sensor::Ins] - c0.samples[Sensor::Ins] > 50 * 150,
        "INS cycles stopped"
    );
    assert!(
        c1.samples[Sensor::Adc] - c0.samples[Sensor::Adc] > 20 * 150,
        "air data stopped"
    );
    assert!(st.updates > u0 + 3 * 20 * 150, "fusion stopped");
    assert!(nav_phase(st.phase), "{:?}", st.phase);
    assert!(st.resets.sets_acked > 300);
    assert_eq!(c1.range_rejected, 1, "the bad cycle counted");
    assert_consistent(&l, &format!("{msg} future tag"));
    l
}

#[test]
fn a_far_future_ins_time_tag_is_refused() {
    one_future_tag("INS_TIME", "TTC_SEC", 150.0);
}

#[test]
fn a_far_future_adc_time_tag_is_refused() {
    one_future_tag("ADC_TIME", "TTC_SEC", 150.0);
}

/// (6e) The INS silent for 5 s: reported by `tick` (Fault), then taken back — the first cycle
/// after the 5 s gap in tags waits for the next one to confirm the jump, then navigation goes
/// on.
#[test]
fn a_silent_ins_is_reported_and_taken_back() {
    let (g0, g1) = (100.0, 105.0);
    let mut l = Loop::new(RigOptions::default());
    let mut inj = |t: f64, d: Dir, f: Frame, out: &mut Out| {
        if d == Dir::ToEngine && is_ins(&f) && (g0..g1).contains(&t) {
            return;
        }
        out.at(t, f);
    };
    l.run_until(g0 + 0.5, &mut inj, &mut |_| {});
    let st = l.engine.status();
    assert!(!st.health.ok[Sensor::Ins]);
    assert_eq!(st.phase, Phase::Fault);
    l.run_until(g1 + 1.0, &mut inj, &mut |_| {});
    let st = l.engine.status();
    eprintln!(
        "after INS gap: {:?} {:?} range_rejected {}",
        st.phase, st.resets, st.counters.range_rejected
    );
    assert!(st.health.ok[Sensor::Ins]);
    assert_ne!(st.phase, Phase::Fault);
    assert_eq!(st.counters.range_rejected, 1);
    l.run(&mut inj, &mut |_| {});
    assert!(l.engine.resets().counters.sets_acked > 300);
    assert_consistent(&l, "INS gap");
}

/// (5c) The INS deaf for 3 s (gateway frames lost on the way): the set in flight is resent
/// `max_retries` times, then the engine reports the INS as not acknowledging and only probes
/// with that set every `probe_interval_s`; the first probe after the INS listens again is
/// acknowledged and the loop resumes. The navigation stays consistent throughout because the
/// engine keeps correcting by the set in flight.
#[test]
fn a_transiently_deaf_ins_resumes_after_a_probe() {
    let (g0, g1) = (100.0, 103.0);
    let mut l = Loop::new(RigOptions::default());
    let mut inj = |t: f64, d: Dir, f: Frame, out: &mut Out| {
        if d == Dir::ToRig && (g0..g1).contains(&t) {
            return;
        }
        out.at(t, f);
    };
    l.run_until(g1 + 1.0, &mut inj, &mut |_| {});
    let mid = l.engine.status();
    l.run(&mut inj, &mut |_| {});
    let st = l.engine.status();
    let rs = l.rig.summary();
    eprintln!(
        "after the deaf spell: {:?} {:?}; at the end: {:?} {:?}; rig applied {}",
        mid.phase, mid.resets, st.phase, st.resets, rs.resets_applied
    );
    assert!(mid.ins_not_acking);
    assert_eq!(mid.phase, Phase::Fault);
    // A probe (every 5 s) finds the INS listening again and the loop resumes for good.
    assert!(st.resets.probes >= 1, "{:?}", st.resets);
    assert!(
        st.resets.sets_sent > mid.resets.sets_sent + 200,
        "{:?} then {:?}",
        mid.resets,
        st.resets
    );
    assert!(!st.ins_not_acking);
    assert_ne!(st.phase, Phase::Fault);
    assert_eq!(rs.resets_applied, st.resets.sets_acked);
    let c = l.engine.counters();
    assert_eq!(c.frames_accounted(), c.frames_in);
    let (e, s) = (l.corrected_error_m(), l.sigma_horizontal_m());
    eprintln!("corrected position error {e:.0} m, 1σ {s:.0} m");
    assert!(e < 3.0 * s);
}

/// (5d) Gateway frames reach the INS with random delays (0–2 s each, so reordered within and
/// across sets, and often past the ack timeout): still no set applied twice, none lost.
#[test]
fn reordered_commands_apply_each_set_once() {
    let mut l = Loop::new(RigOptions::default());
    let mut rng = Xs(5);
    let mut inj = |t: f64, d: Dir, f: Frame, out: &mut Out| match d {
        Dir::ToRig => out.at(t + 2.0 * rng.unit(), f),
        Dir::ToEngine => out.at(t, f),
    };
    l.run(&mut inj, &mut |_| {});
    let st = l.engine.status();
    let rs = l.rig.summary();
    eprintln!(
        "jitter: {:?} phase {:?} not acking {}; rig applied {} duplicates {} last seq {}",
        st.resets,
        st.phase,
        st.ins_not_acking,
        rs.resets_applied,
        rs.duplicate_components_ignored,
        rs.last_applied_seq
    );
    assert!(st.resets.ack_timeouts > 0 && st.resets.resends > 100);
    assert_eq!(rs.resets_applied, st.resets.sets_acked, "applied once each");
    assert!(st.resets.sets_sent - st.resets.sets_acked <= 1, "none lost");
    assert!(st.resets.sets_acked > 150);
    assert_consistent(&l, "jittered commands");
}

/// Every source's time tags moved by `shift` s from virtual time `at` on: the time base of the
/// whole rig jumps (a rig paused in tag time, restarted, or running faster than real time
/// across a hiccup).
fn shifted_time_base(at: f64, shift: f64) -> Loop {
    let mut l = Loop::new(RigOptions::default());
    let c = l.catalog.clone();
    let ids = ["INS_TIME", "ADC_TIME", "FV_TIME"].map(|m| (id_of(&c, m), m));
    let mut inj = |t: f64, d: Dir, f: Frame, out: &mut Out| {
        if d == Dir::ToEngine
            && t >= at
            && let Some((_, m)) = ids.iter().find(|(id, _)| *id == f.id())
        {
            return out.at(t, nudge(&c, &f, m, "TTC_SEC", shift));
        }
        out.at(t, f);
    };
    l.run(&mut inj, &mut |_| {});
    l
}

/// The time base jumps 5 s ahead for good: the first cycle after the jump is held back as a
/// possible corrupted tag, the next one confirms it and the engine follows; nothing else lost.
#[test]
fn a_time_base_that_jumps_ahead_is_followed_after_one_cycle() {
    let l = shifted_time_base(150.0, 5.0);
    let st = l.engine.status();
    eprintln!(
        "jump ahead: {:?} range_rejected {} restarts {}",
        st.resets, st.counters.range_rejected, st.counters.restarts
    );
    assert_eq!(st.counters.range_rejected, 1);
    assert_eq!(st.counters.restarts, 0);
    assert!(st.resets.sets_acked > 340, "{:?}", st.resets);
    assert!(nav_phase(st.phase), "{:?}", st.phase);
    assert_consistent(&l, "time base ahead");
}

/// The time base goes back 150 s (an INS restart, the tag's wrap): one cycle is taken for a
/// stale one, the next confirms the new base and the engine starts over — coarse alignment
/// again, resets again with sequence numbers going on (the INS never takes a new set for an old
/// one).
#[test]
fn a_time_base_that_goes_back_restarts_the_engine() {
    let l = shifted_time_base(150.0, -150.0);
    let st = l.engine.status();
    let rs = l.rig.summary();
    eprintln!(
        "jump back: {:?} out_of_order {} restarts {} phase {:?}; rig applied {} last seq {}",
        st.resets,
        st.counters.out_of_order,
        st.counters.restarts,
        st.phase,
        rs.resets_applied,
        rs.last_applied_seq
    );
    assert_eq!(st.counters.restarts, 1);
    // The first INS cycle on the new base, and the air-data and flux-valve samples that came
    // before the second one confirmed it.
    assert!(
        (1..=4).contains(&st.counters.out_of_order),
        "{}",
        st.counters.out_of_order
    );
    assert!(nav_phase(st.phase), "{:?}", st.phase);
    // Before the restart ~150 sets, after it a new alignment and ~205 more.
    assert!(rs.resets_applied > 330, "{}", rs.resets_applied);
    assert_eq!(rs.resets_applied, st.resets.sets_acked);
    assert_eq!(u64::from(rs.last_applied_seq), st.resets.sets_sent);
}

/// The INS silent for 1 s before the coarse alignment is done: the phase reports the fault,
/// and goes back to aligning (then navigating) when the INS returns.
#[test]
fn an_ins_silent_before_alignment_goes_back_to_aligning() {
    let mut l = Loop::new(RigOptions::default());
    let mut inj = |t: f64, d: Dir, f: Frame, out: &mut Out| {
        if d == Dir::ToEngine && is_ins(&f) && (0.5..1.5).contains(&t) {
            return;
        }
        out.at(t, f);
    };
    l.run_until(1.2, &mut inj, &mut |_| {});
    assert_eq!(l.engine.phase(), Phase::Fault);
    l.run_until(1.7, &mut inj, &mut |_| {});
    assert_eq!(l.engine.phase(), Phase::Align);
    l.run_until(10.0, &mut inj, &mut |_| {});
    assert!(nav_phase(l.engine.phase()), "{:?}", l.engine.phase());
}
