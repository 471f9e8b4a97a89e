//! Engine throughput and latency, sans IO: a flight's rig traffic is recorded in memory with the
//! engine closing the loop, then replayed into a fresh engine (decode + assembly + filter +
//! encode). The engine is deterministic, so the replayed run sends the same resets and the
//! recorded INS frames acknowledge them as in the recording.
//!
//! `cargo bench --bench engine` (fighter scenario, 5500 s); `ADINS_BENCH_SCENARIO=short` for a
//! quick run. Prints frames/s, ns/frame, and per-event latencies (p50/p99/max in µs).

use adins::can::frame::{CanId, Frame};
use adins::engine::config::GatewayConfig;
use adins::engine::{Engine, RxTime};
use adins::rig::closed_loop::{self, Sender};
use adins::rig::{Rig, RigOptions};
use adins::sim::scenario_file;
use adins::wire::Sensor;
use std::hint::black_box;
use std::path::Path;
use std::time::Instant;

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

fn machine() -> String {
    let cpu = std::fs::read_to_string("/proc/cpuinfo")
        .ok()
        .and_then(|s| {
            s.lines()
                .find(|l| l.starts_with("model name"))
                .and_then(|l| l.split(':').nth(1))
                .map(|m| m.trim().to_string())
        })
        .unwrap_or_else(|| "unknown CPU".into());
    let cores = std::thread::available_parallelism().map_or(0, |n| n.get());
    format!("{cpu}, {cores} cores available (shared 2-core VM)")
}

fn pct(v: &mut [f64], p: f64) -> f64 {
    if v.is_empty() {
        return f64::NAN;
    }
    v.sort_by(|a, b| a.total_cmp(b));
    v[((v.len() - 1) as f64 * p).round() as usize]
}

fn line(name: &str, v: &mut [f64]) {
    let n = v.len();
    let (p50, p99, max) = (pct(v, 0.5), pct(v, 0.99), pct(v, 1.0));
    let mean = v.iter().sum::<f64>() / n.max(1) as f64;
    println!(
        "  {name:<48} n {n:>8}  p50 {p50:>7.2} µs  p99 {p99:>7.2} µs  max {max:>8.2} µs  mean {mean:>6.2} µs"
    );
}

fn main() {
    // `cargo bench` passes --bench; `cargo test --benches` runs us with no such flag: be quick.
    let quick = !std::env::args().any(|a| a == "--bench");
    let name = std::env::var("ADINS_BENCH_SCENARIO")
        .unwrap_or_else(|_| if quick { "short" } else { "fighter" }.into());
    let cfg = GatewayConfig::load(&root().join("config/gateway.toml")).expect("gateway.toml");
    let sc = scenario_file::load(&root().join(format!("config/scenarios/{name}.toml")))
        .expect("scenario");

    // 1. Record the rig's frames of a closed-loop flight.
    let t0 = Instant::now();
    let mut rig = Rig::new(&cfg, &sc, RigOptions::default());
    let mut engine = Engine::new(cfg.clone());
    let mut rec: Vec<(f64, Frame)> = Vec::with_capacity(5_000_000);
    let mut gw = 0u64;
    closed_loop::fly_through(
        &mut engine,
        &mut rig,
        10.0,
        &mut |t, s, f| match s {
            Sender::Rig => rec.push((t, *f)),
            Sender::Gateway => gw += 1,
        },
        &mut |_| {},
    );
    let sets = engine.resets().counters.sets_acked;
    println!("adins engine benchmark — {}", machine());
    println!(
        "recorded scenario {name:?}: {:.0} s of flight, {} rig frames, {gw} gateway frames, {sets} reset sets acked ({:.1} s to record, closed loop)",
        rig.duration(),
        rec.len(),
        t0.elapsed().as_secs_f64()
    );
    drop(engine);

    // 2. Throughput: the whole list into a fresh engine, outputs drained.
    let passes = if quick { 1 } else { 3 };
    let mut best = f64::INFINITY;
    for _ in 0..passes {
        let mut e = Engine::new(cfg.clone());
        let t = Instant::now();
        let mut out = 0u64;
        for (tf, f) in &rec {
            e.on_frame(RxTime(*tf), black_box(f));
            while let Some(g) = e.poll_transmit() {
                black_box(g);
                out += 1;
            }
        }
        e.finish(RxTime(rig.t()));
        while e.poll_transmit().is_some() {
            out += 1;
        }
        let s = t.elapsed().as_secs_f64();
        assert_eq!(out, gw, "the replay sends what the recorded flight sent");
        assert_eq!(e.resets().counters.sets_acked, sets);
        best = best.min(s);
    }
    let n = rec.len() as f64;
    println!(
        "throughput (best of {passes}): {:.2} M frames/s, {:.0} ns/frame ({:.3} s for {} frames, {:.0}× real time)",
        n / best / 1e6,
        best / n * 1e9,
        best,
        rec.len(),
        rig.duration() / best
    );

    // 3. Latencies, frame by frame: time from on_frame to the last output frame drained.
    // Which frame completes a cycle depends on the wire's mapping: an INS cycle is the frame
    // after which the navigator predicted, an air-data sample the one the engine counted.
    let rst_first = CanId::Standard(0x080);
    let mut e = Engine::new(cfg.clone());
    let (mut cyc_air, mut cyc_plain, mut cyc_reset, mut adc_done, mut other) =
        (Vec::new(), Vec::new(), Vec::new(), Vec::new(), Vec::new());
    let mut reset_events = 0u64;
    let mut outbuf: Vec<Frame> = Vec::with_capacity(64);
    for (tf, f) in &rec {
        let (aid0, pred0, adc0) = {
            let c = e.navigator().counters();
            (
                c.updates + c.rejections,
                c.predictions,
                e.counters().samples[Sensor::Adc],
            )
        };
        let t = Instant::now();
        e.on_frame(RxTime(*tf), f);
        while let Some((_, g)) = e.poll_transmit() {
            outbuf.push(g);
        }
        let us = t.elapsed().as_secs_f64() * 1e6;
        let aid = {
            let c = e.navigator().counters();
            c.updates + c.rejections
        } != aid0;
        let reset = outbuf.iter().any(|g| g.id() == rst_first);
        outbuf.clear();
        if e.navigator().counters().predictions != pred0 {
            if reset {
                reset_events += 1;
                cyc_reset.push(us);
            } else if aid {
                cyc_air.push(us);
            } else {
                cyc_plain.push(us);
            }
        } else if e.counters().samples[Sensor::Adc] != adc0 {
            adc_done.push(us);
        } else {
            other.push(us);
        }
    }
    println!("latency, on_frame → outputs drained from poll_transmit (one frame at a time):");
    line(
        "INS cycle completion → reset set out (9+2 frames)",
        &mut cyc_reset,
    );
    line(
        "INS cycle completion, with an air-data update",
        &mut cyc_air,
    );
    line("INS cycle completion, prediction only", &mut cyc_plain);
    line("air-data sample completion", &mut adc_done);
    line("any other frame (stored / unmapped)", &mut other);
    println!(
        "  ({reset_events} reset events; the air-data sample is fused on the INS cycle that brackets it, so the\n   air-data → reset latency inside the engine is the INS-completion → reset figure)"
    );
}
