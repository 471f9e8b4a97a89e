//! Fuzz: arbitrary frames (any ID, standard or extended, classic/FD/remote/error, any payload
//! and length), mutated rig frames, valid rig traffic replayed out of order, and `tick` at
//! arbitrary times, into a fresh engine. It never panics, every frame is accounted for, and
//! every frame the engine sends decodes with the catalog with every ARINC word intact.

mod common_engine;

use adins::can::frame::{CANFD_FDF, CanId, Frame};
use adins::codec::catalog::Catalog;
use adins::engine::config::GatewayConfig;
use adins::engine::{Engine, RxTime};
use adins::rig::RigOptions;
use common_engine::*;
use proptest::prelude::*;
use proptest::test_runner::FileFailurePersistence;
use std::sync::OnceLock;

/// The first 40 s of a clean flight's rig traffic, and the configuration.
fn recorded() -> &'static (GatewayConfig, Vec<(f64, Frame)>) {
    static R: OnceLock<(GatewayConfig, Vec<(f64, Frame)>)> = OnceLock::new();
    R.get_or_init(|| {
        let mut l = Loop::new(RigOptions::default());
        let mut frames = Vec::new();
        let mut tap = |t: f64, d: Dir, f: Frame, out: &mut Out| {
            if d == Dir::ToEngine {
                frames.push((t, f));
            }
            out.at(t, f);
        };
        l.run_until(40.0, &mut tap, &mut |_| {});
        (config(), frames)
    })
}

#[derive(Debug, Clone)]
enum Op {
    /// Rig frames `start..start + n` of the recording, at their own times (+ offset).
    Valid {
        start: usize,
        n: usize,
        offset: f64,
    },
    /// A rig frame with bytes XOR-ed.
    Mutated {
        i: usize,
        flips: Vec<(usize, u8)>,
    },
    /// A rig frame's ID with another payload length and content.
    Resized {
        i: usize,
        data: Vec<u8>,
        fd: bool,
    },
    /// A rig frame with one signal set to an arbitrary value, re-encoded with good parity
    /// (labels, SSM and parity valid: the value reaches assembly and the plausibility checks).
    Reencoded {
        i: usize,
        signal: usize,
        value: f64,
    },
    Junk(Frame),
    Tick(f64),
}

const FD_LENS: [usize; 16] = [0, 1, 2, 3, 4, 5, 6, 7, 8, 12, 16, 20, 24, 32, 48, 64];

fn any_id(catalog_ids: Vec<CanId>) -> BoxedStrategy<CanId> {
    prop_oneof![
        3 => proptest::sample::select(catalog_ids),
        2 => (0u32..=0x7FF).prop_map(|i| CanId::Standard(i as u16)),
        1 => (0u32..=0x1FFF_FFFF).prop_map(CanId::Extended),
        1 => (0x080u32..0x310).prop_map(CanId::Extended),
    ]
    .boxed()
}

fn any_frame(ids: Vec<CanId>) -> impl Strategy<Value = Frame> {
    let id = any_id(ids);
    prop_oneof![
        4 => (id.clone(), proptest::collection::vec(any::<u8>(), 0..=8))
            .prop_map(|(id, d)| Frame::classic(id, &d).unwrap()),
        2 => (id.clone(), 0..FD_LENS.len(), any::<u8>(), proptest::collection::vec(any::<u8>(), 64))
            .prop_map(|(id, l, flags, d)| Frame::fd(id, flags, &d[..FD_LENS[l]]).unwrap()),
        1 => (id.clone(), 0u8..=8).prop_map(|(id, n)| Frame::remote(id, n).unwrap()),
        1 => (0u32..=0x1FFF_FFFF, proptest::collection::vec(any::<u8>(), 0..=8))
            .prop_map(|(c, d)| Frame::error(c, &d).unwrap()),
        1 => (id, proptest::collection::vec(any::<u8>(), 8), 9u8..=15)
            .prop_map(|(id, d, dlc)| Frame::classic(id, &d).unwrap().with_len8_dlc(dlc).unwrap()),
    ]
}

fn any_time() -> impl Strategy<Value = f64> {
    prop_oneof![
        4 => 0.0f64..60.0,
        1 => -1.0e3f64..1.0e7,
        1 => Just(0.0),
        1 => Just(1.0e9),
        1 => Just(1.0e300),
        1 => Just(f64::NAN),
        1 => Just(f64::INFINITY),
    ]
}

fn ops(n_rec: usize, ids: Vec<CanId>) -> impl Strategy<Value = Vec<Op>> {
    let op = prop_oneof![
        4 => (0..n_rec, 1usize..400, prop_oneof![3 => Just(0.0), 1 => -5.0f64..5.0])
            .prop_map(|(start, n, offset)| Op::Valid { start, n, offset }),
        2 => (0..n_rec, proptest::collection::vec((0usize..64, 1u8..=255), 1..4))
            .prop_map(|(i, flips)| Op::Mutated { i, flips }),
        1 => (0..n_rec, proptest::collection::vec(any::<u8>(), 0..=64), any::<bool>())
            .prop_map(|(i, data, fd)| Op::Resized { i, data, fd }),
        3 => (0..n_rec, 0usize..16, prop_oneof![
                2 => -1.0e6f64..1.0e6,
                1 => -10.0f64..10.0,
                1 => proptest::num::f64::ANY,
            ])
            .prop_map(|(i, signal, value)| Op::Reencoded { i, signal, value }),
        3 => any_frame(ids).prop_map(Op::Junk),
        1 => any_time().prop_map(Op::Tick),
    ];
    proptest::collection::vec(op, 1..80)
}

fn check_out(engine: &mut Engine, c: &Catalog, slots: &mut [f64], sent: &mut u64) {
    while let Some((t, f)) = engine.poll_transmit() {
        *sent += 1;
        let report = c
            .decode(&f, slots)
            .unwrap_or_else(|e| panic!("engine sent {f:?} at {t}: {e}"));
        assert_eq!(report.parity_bad, 0, "{f:?}");
        assert!(report.all_usable(), "{f:?} {report:?}");
    }
}

fn run(ops: &[Op]) {
    let (cfg, rec) = recorded();
    let c = &cfg.catalog;
    let mut engine = Engine::new(cfg.clone());
    let mut slots = vec![0.0; c.max_signals()];
    let (mut given, mut sent) = (0u64, 0u64);
    let mut now = 0.0;
    let give = |engine: &mut Engine, t: f64, f: &Frame, given: &mut u64| {
        engine.on_frame(RxTime(t), f);
        *given += 1;
    };
    for op in ops {
        match op {
            Op::Valid { start, n, offset } => {
                for (t, f) in rec.iter().skip(*start).take(*n) {
                    now = t + offset;
                    give(&mut engine, now, f, &mut given);
                    check_out(&mut engine, c, &mut slots, &mut sent);
                }
            }
            Op::Mutated { i, flips } => {
                let (t, f) = rec[*i];
                let mut d = f.data().to_vec();
                for (pos, x) in flips {
                    if !d.is_empty() {
                        let k = pos % d.len();
                        d[k] ^= x;
                    }
                }
                let g = Frame::classic(f.id(), &d).unwrap();
                now = t;
                give(&mut engine, t, &g, &mut given);
            }
            Op::Resized { i, data, fd } => {
                let id = rec[*i].1.id();
                let g = if *fd || data.len() > 8 {
                    Frame::fd(id, CANFD_FDF, &data[..data.len().min(64)]).unwrap()
                } else {
                    Frame::classic(id, data).unwrap()
                };
                give(&mut engine, now, &g, &mut given);
            }
            Op::Reencoded { i, signal, value } => {
                let (t, f) = rec[*i];
                let mut v = vec![0.0; c.max_signals()];
                let mi = adins::codec::catalog::MsgIndex(c.decode(&f, &mut v).unwrap().message);
                let def = c.get(mi).unwrap();
                // Data signals only: labels, SSM and SDI stay right.
                let data: Vec<usize> = def
                    .signals
                    .iter()
                    .enumerate()
                    .filter(|(_, s)| {
                        !["_LABEL", "_SSM", "_SDI", "_PAR"]
                            .iter()
                            .any(|x| s.name.ends_with(x))
                    })
                    .map(|(k, _)| k)
                    .collect();
                if !data.is_empty() {
                    v[data[signal % data.len()]] = *value;
                }
                let g = c.encode(mi, &v).unwrap().0;
                now = t;
                give(&mut engine, t, &g, &mut given);
            }
            Op::Junk(f) => give(&mut engine, now, f, &mut given),
            Op::Tick(t) => engine.handle_timeout(RxTime(*t)),
        }
        check_out(&mut engine, c, &mut slots, &mut sent);
        let k = engine.counters();
        assert_eq!(k.frames_in, given);
        assert_eq!(k.frames_accounted(), k.frames_in, "{k:#?}");
        assert_eq!(k.frames_out, sent, "{k:#?}");
    }
    // The engine is still usable: status encodes, counters are sane.
    let st = engine.status();
    assert!(st.counters.frames_used <= st.counters.frames_in);
}

proptest! {
    #![proptest_config(ProptestConfig {
        cases: 300,
        failure_persistence: Some(Box::new(FileFailurePersistence::Direct(
            "proptest-regressions/engine_fuzz.txt",
        ))),
        ..ProptestConfig::default()
    })]

    #[test]
    fn arbitrary_frames_never_break_the_engine(
        ops in ops(recorded().1.len(), recorded().0.catalog.messages().iter().map(|m| m.id).collect())
    ) {
        run(&ops);
    }
}

/// A long valid flight segment with junk sprinkled in deterministically, as a smoke test that
/// the fuzz harness itself passes valid traffic through (resets go out and are well formed).
#[test]
fn valid_traffic_through_the_fuzz_harness_produces_resets() {
    let (cfg, rec) = recorded();
    let ops = vec![
        Op::Valid {
            start: 0,
            n: rec.len(),
            offset: 0.0,
        },
        Op::Junk(Frame::classic(CanId::Standard(0x101), &[0xFF; 8]).unwrap()),
        Op::Tick(1.0e6),
    ];
    run(&ops);
    let mut engine = Engine::new(cfg.clone());
    for (t, f) in rec {
        engine.on_frame(RxTime(*t), f);
        while engine.poll_transmit().is_some() {}
    }
    assert!(engine.resets().counters.sets_sent > 30);
}
