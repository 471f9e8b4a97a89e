//! `adins decode` on good, bad and hostile input.

mod common;

use std::process::Output;

use adins::can::candump::{Iface, LogRecord, LogWriter, Timestamp};
use adins::codec::Catalog;
use common::{ROOT, TempDir, adins_stdin};
use serde_json::Value;

fn decode(args: &[&str], stdin: &[u8]) -> Output {
    let mut a = vec!["decode"];
    a.extend_from_slice(args);
    adins_stdin(&a, stdin)
}

fn good_line(name: &str, tweak: impl FnOnce(&adins::codec::MessageDef, &mut Vec<f64>)) -> String {
    let cat = Catalog::load_dir(format!("{ROOT}/dbc")).unwrap();
    let mi = cat.message(name).unwrap();
    let m = cat.get(mi).unwrap();
    let mut v = vec![0.0; m.signals.len()];
    m.defaults(&mut v);
    tweak(m, &mut v);
    let (frame, _) = cat.encode(mi, &v).unwrap();
    let mut w = LogWriter::new(Vec::new());
    w.write(&LogRecord {
        time: Timestamp::from_micros(1_765_584_000_123_456),
        iface: Iface::new("vcan0").unwrap(),
        frame,
        direction: None,
    })
    .unwrap();
    String::from_utf8(w.into_inner()).unwrap()
}

#[test]
fn bad_lines_are_located_and_do_not_stop_the_read() {
    let good = good_line("ADC_TAS", |m, v| v[m.slot("TAS_DATA").unwrap()] = 250.0);
    let input = format!(
        "{good}(1.000000) vcan0 201#11E0\n\
         (1.000000) vcan0 800#00\n\
         (1.000000) vcan0 201#112233445566778899\n\
         (1.000000) vcan0 201#123\n\
         (1.0000\n\
         \x01\x02\x7f garbage\n\
         \n\
         DROPCOUNT: dropped 2 CAN frames on 'vcan0' socket (total drops 2)\n\
         {good}"
    );
    let out = decode(&["--format", "json", "-"], input.as_bytes());
    assert!(out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    for want in [
        "line 3: standard CAN ID 0x800 out of range",
        "line 4: classic frame with more than 8 data bytes",
        "line 5: data: odd number of hex digits",
        "line 6: timestamp",
        "line 7: timestamp",
        "3 frames, 2 decoded, 0 unknown, 0 parity errors, 5 malformed lines, 2 skipped lines",
    ] {
        assert!(err.contains(want), "stderr lacks {want:?}:\n{err}");
    }
    let lines: Vec<Value> = String::from_utf8_lossy(&out.stdout)
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    assert_eq!(lines.len(), 3);
    assert_eq!(lines[2], lines[0]);
    assert_eq!(lines[0]["message"], "ADC_TAS");
    assert_eq!(lines[0]["signals"]["TAS_DATA"], 250.0);
    assert_eq!(lines[0]["errors"].as_array().unwrap().len(), 0);
    // The 2-byte frame is too short: named, listed with the reason, no values.
    assert_eq!(lines[1]["message"], "ADC_TAS");
    assert!(
        lines[1]["errors"][0]
            .as_str()
            .unwrap()
            .contains("frame has 2 bytes")
    );
}

#[test]
fn parity_errors_failure_warnings_and_unknown_ids_are_printed() {
    let fw = good_line("ADC_ALT", |m, v| {
        v[m.slot("PALT_DATA").unwrap()] = 1000.0;
        v[m.slot("PALT_SSM").unwrap()] = 0.0;
    });
    let good = good_line("ADC_ALT", |m, v| v[m.slot("PALT_DATA").unwrap()] = 1000.0);
    // Flip one data bit of word A: parity must catch it; the word is still decoded.
    let hash = good.find('#').unwrap();
    let mut bad = good.clone().into_bytes();
    let c = bad[hash + 3];
    bad[hash + 3] = if c == b'0' { b'1' } else { b'0' };
    let bad = String::from_utf8(bad).unwrap();
    let input =
        format!("{fw}{bad}(1.000000) vcan0 7FF#0102\n(1.000000) vcan0 20000080#0000000000000000\n");
    let out = decode(&["--format", "json"], input.as_bytes());
    assert!(out.status.success());
    let lines: Vec<Value> = String::from_utf8_lossy(&out.stdout)
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    assert_eq!(lines.len(), 4);
    assert_eq!(lines[0]["words"][0]["ssm"], "failure warning");
    assert_eq!(lines[0]["signals"]["PALT_DATA"], 1000.0);
    assert!(
        lines[0]["errors"][0]
            .as_str()
            .unwrap()
            .contains("SSM failure warning")
    );
    assert_eq!(lines[1]["words"][0]["parity"], false);
    assert!(
        lines[1]["errors"][0]
            .as_str()
            .unwrap()
            .contains("parity error")
    );
    assert!(lines[1]["signals"]["PALT_DATA"].is_number());
    assert_eq!(lines[2]["message"], Value::Null);
    assert_eq!(lines[2]["errors"][0], "unknown ID 7FF");
    assert!(
        lines[3]["errors"][0]
            .as_str()
            .unwrap()
            .starts_with("error frame")
    );
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("4 frames, 2 decoded, 1 unknown, 1 parity errors"),
        "{err}"
    );
}

#[test]
fn text_output_names_labels_ssm_and_units() {
    let good = good_line("FV_HDG", |m, v| v[m.slot("MHDG_DATA").unwrap()] = -11.25);
    let out = decode(&[], good.as_bytes());
    assert!(out.status.success());
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(text.contains("FV_HDG"), "{text}");
    assert!(
        text.contains("label 320 SDI 0 SSM normal parity ok"),
        "{text}"
    );
    assert!(text.contains("MHDG_DATA = -11.25 deg"), "{text}");
}

#[test]
fn dbc_errors_and_unreadable_input_fail_with_a_location() {
    let dir = TempDir::new("decode-cli");
    let bad = dir.join("broken.dbc");
    std::fs::write(
        &bad,
        "VERSION \"\"\n\nNS_ :\n\nBS_:\n\nBU_: A\n\nBO_ 100 M: 8 A\n SG_ X : 0|8@1+ (1,0 [0|255] \"\" A\n",
    )
    .unwrap();
    let out = decode(&["--dbc", bad.to_str().unwrap(), "-"], b"");
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("broken.dbc:10"), "{err}");

    let out = decode(&["/nonexistent/log"], b"");
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("cannot open /nonexistent/log"));
}

#[test]
fn random_bytes_never_crash_the_decoder() {
    let mut x = 0x1234_5678_9ABC_DEF0u64;
    let mut input = Vec::new();
    for _ in 0..20_000 {
        x ^= x << 13;
        x ^= x >> 7;
        x ^= x << 17;
        input.push(match x % 7 {
            0 => b'\n',
            1 => b'#',
            2 => b'(',
            _ => (x >> 8) as u8,
        });
    }
    let out = decode(&["--format", "json"], &input);
    let err = String::from_utf8_lossy(&out.stderr);
    // Garbage holds no decodable frame: status 3, and no panic on the way.
    assert_eq!(out.status.code(), Some(3), "{err}");
    assert!(!err.contains("panicked"), "{err}");
}

#[test]
fn every_frame_kind_of_a_can_utils_log_is_printed() {
    let out = decode(
        &["--format", "json", "tests/fixtures/can-utils-asc2log.log"],
        b"",
    );
    assert!(out.status.success());
    let lines: Vec<Value> = String::from_utf8_lossy(&out.stdout)
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    assert_eq!(lines.len(), 10);
    assert_eq!(lines[4]["errors"][0], "remote frame");
    assert!(
        lines[6]["errors"][0]
            .as_str()
            .unwrap()
            .starts_with("error frame")
    );
    assert_eq!(lines[8]["data"].as_str().unwrap().len(), 128);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("10 frames") && err.contains("0 malformed lines"),
        "{err}"
    );
}

#[test]
fn error_frames_are_decoded_by_the_kernels_classes() {
    // As candump -L logs them: a TX warning with counters, bus-off, a stuff error in the data
    // field while transmitting, a restart.
    let input = "(1.000000) can0 20000204#0008000000006100\n\
                 (1.100000) can0 20000040#0000000000000000\n\
                 (1.200000) can0 20000088#0000840A00000000\n\
                 (1.300000) can0 20000100#0000000000000000\n";
    let out = decode(&[], input.as_bytes());
    let err = String::from_utf8_lossy(&out.stderr);
    // Error frames alone are something to analyse: status 0.
    assert!(out.status.success(), "{err}");
    assert!(err.contains("4 error frames"), "{err}");
    let text = String::from_utf8_lossy(&out.stdout);
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(lines.len(), 4, "{text}");
    assert!(
        lines[0].ends_with("[error frame: controller (tx_warning), error_counters (tx 97, rx 0)]"),
        "{text}"
    );
    assert!(lines[1].ends_with("[error frame: bus_off]"), "{text}");
    assert!(
        lines[2].ends_with("[error frame: protocol (stuff, tx; at data), bus_error]"),
        "{text}"
    );
    assert!(lines[3].ends_with("[error frame: restarted]"), "{text}");

    let out = decode(&["--format", "json"], input.as_bytes());
    assert!(out.status.success());
    let v: Vec<Value> = String::from_utf8_lossy(&out.stdout)
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    let e = &v[0]["error_frame"];
    assert_eq!(
        e["classes"],
        serde_json::json!(["controller", "error_counters"])
    );
    assert_eq!(e["controller"], serde_json::json!(["tx_warning"]));
    assert_eq!(e["state"], "error_warning");
    assert_eq!(e["tx_errors"], 97);
    assert_eq!(e["rx_errors"], 0);
    assert_eq!(v[1]["error_frame"]["state"], "bus_off");
    assert_eq!(
        v[2]["error_frame"]["protocol"],
        serde_json::json!(["stuff", "tx"])
    );
    assert_eq!(v[2]["error_frame"]["protocol_location"], "data");
    assert_eq!(v[2]["error_frame"]["tx_errors"], Value::Null);
    assert_eq!(v[3]["error_frame"]["state"], "error_active");
    assert_eq!(
        v[3]["errors"][0], "error frame: restarted",
        "the error list names it too"
    );
    // Data frames carry no error_frame key.
    let out = decode(&["--format", "json"], b"(1.000000) vcan0 7FF#0102\n");
    let line: Value = serde_json::from_slice(&out.stdout).unwrap();
    assert!(line.get("error_frame").is_none(), "{line}");
}
