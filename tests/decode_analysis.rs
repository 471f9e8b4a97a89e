//! `adins decode` for analysis: CSV per frame and per source cycle, filters, single-line text,
//! candump screen output, JSON direction and timestamps, 20-bit words, exit codes.

mod common;

use std::io::Read;
use std::process::{Output, Stdio};

use adins::can::candump::{Direction, Iface, LogRecord, LogWriter, Timestamp};
use adins::codec::Catalog;
use serde_json::Value;

use common::{ROOT, TempDir, adins, adins_cmd, adins_stdin, text};

fn decode(args: &[&str], stdin: &[u8]) -> Output {
    let mut a = vec!["decode"];
    a.extend_from_slice(args);
    adins_stdin(&a, stdin)
}

fn catalog() -> Catalog {
    Catalog::load_dir(format!("{ROOT}/dbc")).unwrap()
}

/// A candump -L line of message `name` with the given signal values (labels and SSM normal
/// unless set), at `t_us`.
fn line(cat: &Catalog, name: &str, values: &[(&str, f64)], t_us: u64) -> String {
    let mi = cat.message(name).unwrap();
    let m = cat.get(mi).unwrap();
    let mut v = vec![0.0; m.signals.len()];
    m.defaults(&mut v);
    for (s, x) in values {
        v[m.slot(s).unwrap_or_else(|| panic!("{name}.{s}"))] = *x;
    }
    let (frame, _) = cat.encode(mi, &v).unwrap();
    let mut w = LogWriter::new(Vec::new());
    w.write(&LogRecord {
        time: Timestamp::from_micros(t_us),
        iface: Iface::new("vcan0").unwrap(),
        frame,
        direction: None,
    })
    .unwrap();
    text(&w.into_inner())
}

fn jsonl(b: &[u8]) -> Vec<Value> {
    text(b)
        .lines()
        .map(|l| serde_json::from_str(l).unwrap_or_else(|e| panic!("{e}: {l}")))
        .collect()
}

fn csv_rows(b: &[u8]) -> Vec<Vec<String>> {
    text(b)
        .lines()
        .map(|l| l.split(',').map(str::to_string).collect())
        .collect()
}

const T0: u64 = 1_765_584_000_000_000;

#[test]
fn csv_has_one_row_per_frame_and_units_in_the_header() {
    let cat = catalog();
    let log = line(
        &cat,
        "ADC_TAS",
        &[("TAS_DATA", 500.0), ("TASF_DATA", 257.25)],
        T0,
    ) + &line(&cat, "FV_HDG", &[("MHDG_DATA", -11.25)], T0 + 10)
        + "(1765584000.000020) vcan0 7FF#01\n";
    let out = decode(&["--format", "csv"], log.as_bytes());
    assert!(out.status.success(), "{}", text(&out.stderr));
    let rows = csv_rows(&out.stdout);
    let h = &rows[0];
    assert_eq!(
        &h[..6],
        ["time", "iface", "direction", "id", "message", "errors"]
    );
    let col = |name: &str| {
        h.iter()
            .position(|c| c == name)
            .unwrap_or_else(|| panic!("{name}: {h:?}"))
    };
    assert!(rows.iter().all(|r| r.len() == h.len()), "ragged rows");
    // ARINC bookkeeping (label, SDI, SSM, parity) is not a column.
    assert!(
        !h.iter().any(|c| c.contains("_LABEL") || c.contains("_SSM")),
        "{h:?}"
    );
    assert_eq!(rows.len(), 4);
    let tas = &rows[1];
    assert_eq!(
        &tas[..6],
        ["1765584000.000000", "vcan0", "", "0x201", "ADC_TAS", ""]
    );
    assert_eq!(tas[col("ADC_TAS.TAS_DATA[kt]")], "500");
    assert_eq!(tas[col("ADC_TAS.TASF_DATA[m/s]")], "257.25");
    assert_eq!(tas[col("FV_HDG.MHDG_DATA[deg]")], "");
    assert_eq!(rows[2][col("FV_HDG.MHDG_DATA[deg]")], "-11.25");
    assert_eq!(rows[3][3..6], ["0x7FF", "", "unknown ID 7FF"]);
}

#[test]
fn id_and_message_filters_select_frames_and_columns() {
    let cat = catalog();
    let log = line(&cat, "INS_LAT", &[("LAT_DATA", 35.0)], T0)
        + &line(&cat, "INS_LON", &[("LON_DATA", 109.0)], T0 + 1)
        + &line(&cat, "ADC_TAS", &[("TAS_DATA", 300.0)], T0 + 2)
        + &line(&cat, "GW_NAV_LAT", &[("LAT_DATA", 35.0)], T0 + 3)
        + "(1765584000.000004) vcan0 17F#01\n";
    let names = |args: &[&str]| -> Vec<Value> {
        let mut a = vec!["--format", "json"];
        a.extend_from_slice(args);
        let out = decode(&a, log.as_bytes());
        assert!(out.status.success(), "{args:?}: {}", text(&out.stderr));
        jsonl(&out.stdout)
            .iter()
            .map(|l| l["message"].clone())
            .collect()
    };
    let n = Value::Null;
    assert_eq!(
        names(&["--id", "100-17F"]),
        ["INS_LAT".into(), "INS_LON".into(), n]
    );
    assert_eq!(names(&["--id", "201,0x300"]), ["ADC_TAS", "GW_NAV_LAT"]);
    assert_eq!(names(&["--message", "*_LAT"]), ["INS_LAT", "GW_NAV_LAT"]);
    assert_eq!(
        names(&["--message", "INS_L?T", "--message", "ADC_*"]),
        ["INS_LAT", "ADC_TAS"]
    );
    // Both kinds given: a frame must pass both.
    assert_eq!(
        names(&["--message", "*_LAT", "--id", "100-1FF"]),
        ["INS_LAT"]
    );
    // CSV columns follow the selection.
    let out = decode(&["--format", "csv", "--message", "INS_LAT"], log.as_bytes());
    let rows = csv_rows(&out.stdout);
    assert_eq!(
        rows[0][6..],
        ["INS_LAT.LAT_DATA[deg]", "INS_LAT.LATF_DATA[deg]"]
    );
    assert_eq!(rows.len(), 2);
    let err = text(&out.stderr);
    assert!(err.contains("1 selected by --id/--message"), "{err}");
    // A pattern that names nothing is a usage error, not an empty result.
    let out = decode(&["--message", "INS_LATT"], log.as_bytes());
    assert_eq!(out.status.code(), Some(2));
    assert!(text(&out.stderr).contains("matches no message"));
    let out = decode(&["--id", "800-7FF"], log.as_bytes());
    assert_eq!(out.status.code(), Some(2), "{}", text(&out.stderr));
}

#[test]
fn single_line_text_is_one_line_per_frame() {
    let cat = catalog();
    let log = line(&cat, "FV_HDG", &[("MHDG_DATA", -11.25)], T0)
        + &line(
            &cat,
            "INS_STATUS",
            &[("INSST_MODE", 2.0), ("ACK_SEQ", 7.0)],
            T0 + 1,
        )
        + &line(
            &cat,
            "ADC_TAS",
            &[("TAS_DATA", 300.0), ("TAS_SSM", 1.0)],
            T0 + 2,
        );
    let out = decode(&["--single-line"], log.as_bytes());
    assert!(out.status.success(), "{}", text(&out.stderr));
    let t = text(&out.stdout);
    let lines: Vec<&str> = t.lines().collect();
    assert_eq!(lines.len(), 3, "{t}");
    assert!(
        lines[0].starts_with("(1765584000.000000) vcan0 280#")
            && lines[0].ends_with(" FV_HDG(MHDG_DATA: -11.25 deg, MHDGF_DATA: 0 deg)"),
        "{}",
        lines[0]
    );
    assert!(
        lines[1].contains("INSST_MODE: NAV") && lines[1].contains("ACK_SEQ: 7"),
        "{}",
        lines[1]
    );
    assert!(!lines[1].contains("_LABEL"), "{}", lines[1]);
    assert!(
        lines[2].ends_with("[word A (label 210): SSM no computed data]"),
        "{}",
        lines[2]
    );
    let out = decode(&["--single-line", "--format", "json"], log.as_bytes());
    assert_eq!(out.status.code(), Some(2));
}

#[test]
fn json_keeps_direction_and_the_full_timestamp() {
    let out = decode(&["--format", "json", "tests/fixtures/candump-LNx.log"], b"");
    assert!(out.status.success(), "{}", text(&out.stderr));
    let raw = text(&out.stdout);
    // The log's own digits, not an f64 rounded to microseconds.
    assert!(raw.contains("\"t\":1765584001.000100123,"), "{raw}");
    assert!(raw.contains("\"t\":1765584001.000550001,"), "{raw}");
    let lines = jsonl(&out.stdout);
    let dirs: Vec<&str> = lines
        .iter()
        .map(|l| l["direction"].as_str().unwrap())
        .collect();
    assert_eq!(dirs, ["rx", "tx", "rx", "rx"]);
    let out = decode(
        &["--format", "json", "tests/fixtures/candump_real.log"],
        b"",
    );
    let raw = text(&out.stdout);
    assert!(raw.contains("\"t\":1797123054.973249,"), "{raw}");
    assert!(jsonl(&out.stdout).iter().all(|l| l["direction"].is_null()));
    // CSV keeps both as well.
    let out = decode(&["--format", "csv", "tests/fixtures/candump-LNx.log"], b"");
    let rows = csv_rows(&out.stdout);
    assert_eq!(rows[1][..3], ["1765584001.000100123", "vcan0", "R"]);
    assert_eq!(rows[2][2], "T");
}

#[test]
fn words_with_20_significant_bits_have_no_sdi() {
    let cat = catalog();
    let log = line(
        &cat,
        "INS_LAT",
        &[("LAT_DATA", 35.0), ("LATF_DATA", 1e-5)],
        T0,
    ) + &line(&cat, "GW_NAV_LON", &[("LON_DATA", 109.0)], T0 + 1);
    let out = decode(&["--format", "json"], log.as_bytes());
    let lines = jsonl(&out.stdout);
    for l in &lines {
        let w = l["words"].as_array().unwrap();
        assert!(
            ["310", "311"].contains(&w[0]["label"].as_str().unwrap()),
            "{l}"
        );
        assert!(w[0]["sdi"].is_null(), "{l}");
        assert_eq!(w[1]["sdi"], 0, "{l}");
        let sigs = l["signals"].as_object().unwrap();
        assert!(
            !sigs.keys().any(|k| k == "LAT_SDI" || k == "LON_SDI"),
            "{l}"
        );
    }
    let out = decode(&[], log.as_bytes());
    let t = text(&out.stdout);
    assert!(
        t.contains("word A LAT: label 310 SSM normal parity ok"),
        "{t}"
    );
    assert!(
        t.contains("word B LATF: label 120 SDI 0 SSM normal parity ok"),
        "{t}"
    );
    assert!(t.contains("word A LON: label 311 SSM normal"), "{t}");
}

#[test]
fn candump_screen_output_is_read() {
    let cat = catalog();
    let l = line(&cat, "ADC_TAS", &[("TAS_DATA", 500.0)], T0);
    let data = l.trim_end().rsplit('#').next().unwrap().to_string();
    let bytes: Vec<String> = (0..data.len() / 2)
        .map(|i| data[2 * i..2 * i + 2].to_string())
        .collect();
    let screen = format!(
        "  vcan0  201   [8]  {b}\n \
         (1765584000.123456)  vcan0  201   [8]  {b}\n  \
         vcan0  RX - -  201   [8]  {b}\n",
        b = bytes.join(" ")
    );
    let out = decode(&["--format", "json"], screen.as_bytes());
    assert!(out.status.success(), "{}", text(&out.stderr));
    let lines = jsonl(&out.stdout);
    assert_eq!(lines.len(), 3);
    assert!(
        lines.iter().all(|l| l["signals"]["TAS_DATA"] == 500.0),
        "{lines:?}"
    );
    assert!(lines[0]["t"].is_null());
    assert!(text(&out.stdout).contains("\"t\":1765584000.123456,"));
    assert_eq!(lines[2]["direction"], "rx");
}

#[test]
fn a_candump_view_without_bytes_is_refused_once() {
    let mut screen = String::new();
    for i in 0..500 {
        screen += &format!(
            " (2026-12-15 02:25:{:02}.000000)  vcan0  201   [1]  00\n",
            i % 60
        );
    }
    let out = decode(&["--format", "json"], screen.as_bytes());
    assert_eq!(out.status.code(), Some(1));
    let err = text(&out.stderr);
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(
        err.contains("line 1") && err.contains("-tA") && err.contains("candump -L"),
        "{err}"
    );
    // Plain garbage is counted, shown a few times, and is status 3 (nothing decoded).
    let junk = "this is not candump\n".repeat(500);
    let out = decode(&[], junk.as_bytes());
    assert_eq!(out.status.code(), Some(3));
    let err = text(&out.stderr);
    assert!(err.lines().count() < 30, "{err}");
    assert!(err.contains("500 malformed lines"), "{err}");
}

#[test]
fn no_decodable_frame_is_status_3() {
    let cat = catalog();
    let good = line(&cat, "ADC_TAS", &[("TAS_DATA", 500.0)], T0);
    for (input, why) in [
        ("", "no frame in the input"),
        ("\n# only a comment\n", "no frame in the input"),
        (
            "garbage\n(1.0000\n",
            "no line of the input is a candump frame",
        ),
        (
            "(1.000000) vcan0 7FF#01\n(1.000000) vcan0 12345678#\n",
            "no frame of the input decodes",
        ),
    ] {
        for format in ["text", "json", "csv"] {
            let out = decode(&["--format", format], input.as_bytes());
            assert_eq!(out.status.code(), Some(3), "{input:?} {format}");
            assert!(
                text(&out.stderr).contains(why),
                "{input:?}: {}",
                text(&out.stderr)
            );
        }
    }
    let out = decode(&["--id", "300"], good.as_bytes());
    assert_eq!(out.status.code(), Some(3));
    assert!(text(&out.stderr).contains("no decoded frame matches --id/--message"));
    let out = decode(&[], good.as_bytes());
    assert_eq!(out.status.code(), Some(0));
}

#[test]
fn a_full_disk_is_an_error() {
    let full = std::fs::OpenOptions::new()
        .write(true)
        .open("/dev/full")
        .unwrap();
    let out = adins_cmd()
        .args(["decode", "tests/fixtures/candump-L.log"])
        .stdout(full)
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(1));
    let err = text(&out.stderr);
    assert!(
        err.contains("cannot write the output") && err.contains("No space left"),
        "{err}"
    );
    assert!(!err.contains("frames decoded"), "{err}");
}

#[test]
fn a_closed_pipe_ends_the_run_quietly() {
    let cat = catalog();
    let one = line(&cat, "INS_LAT", &[("LAT_DATA", 35.0)], T0);
    let dir = TempDir::new("epipe");
    let log = dir.join("epipe.log");
    std::fs::write(&log, one.repeat(200_000)).unwrap();
    let mut child = adins_cmd()
        .args(["decode", "--format", "json"])
        .arg(&log)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    // Like `| head -c 100`: read a little, then close the pipe.
    let mut first = [0u8; 100];
    child.stdout.take().unwrap().read_exact(&mut first).unwrap();
    let out = child.wait_with_output().unwrap();
    assert!(first.starts_with(b"{\"t\":"));
    assert_eq!(out.status.code(), Some(0), "{}", text(&out.stderr));
    assert_eq!(text(&out.stderr), "");
}

#[test]
fn the_merged_dbc_decodes_like_the_device_files() {
    let cat = catalog();
    let mut log = String::new();
    for (i, m) in cat.messages().iter().enumerate() {
        log += &line(&cat, &m.name, &[], T0 + i as u64);
    }
    let four = decode(&["--format", "json"], log.as_bytes());
    let one = decode(
        &["--format", "json", "--dbc", "dbc/merged/adins.dbc"],
        log.as_bytes(),
    );
    assert!(one.status.success(), "{}", text(&one.stderr));
    assert_eq!(text(&one.stdout), text(&four.stdout));
    assert_eq!(jsonl(&one.stdout).len(), cat.messages().len());
}

#[test]
fn help_lists_the_exit_codes() {
    let out = adins(&["--help"]);
    let t = text(&out.stdout);
    for want in [
        "Exit status",
        "0  ok",
        "1  error",
        "2  usage",
        "3  ran, but",
    ] {
        assert!(t.contains(want), "{t}");
    }
    assert_eq!(adins(&["decode", "--no-such-flag"]).status.code(), Some(2));
    assert_eq!(decode(&["--wide"], b"").status.code(), Some(2));
}

fn col_of(h: &[String], name: &str) -> usize {
    h.iter()
        .position(|c| c == name)
        .unwrap_or_else(|| panic!("{name}: {h:?}"))
}

/// Frames of one INS, ADC and flux-valve cycle each, time tags `tag` s, into `log`.
fn cycles(cat: &Catalog, log: &mut String, t_us: u64, tag: f64, tas_ssm: f64) {
    let time = [("TTC_SEC", tag.floor()), ("TTF_FRAC", tag - tag.floor())];
    let ins: &[(&str, &[(&str, f64)])] = &[
        ("INS_TIME", &time),
        ("INS_LAT", &[("LAT_DATA", 35.0), ("LATF_DATA", 1e-4)]),
        ("INS_LON", &[("LON_DATA", 109.0), ("LONF_DATA", -1e-4)]),
        ("INS_ALT", &[("HI_DATA", 1000.0), ("VZ_DATA", 600.0)]),
        ("INS_VN", &[("VNF_DATA", 100.0)]),
        ("INS_VE", &[("VEF_DATA", -50.0)]),
        (
            "INS_ATT_FINE",
            &[("PITCHF_DATA", 2.0), ("ROLLF_DATA", -1.0)],
        ),
        ("INS_HDG", &[("HDGF_DATA", 75.0)]),
        ("INS_RATE_PQ", &[("P_DATA", 1.0)]),
        ("INS_RATE_R", &[("R_DATA", -2.0)]),
        ("INS_VZ", &[("VZF_DATA", 3.048)]),
        ("INS_ACC_Z", &[("AXW_DATA", 1.5)]),
        ("INS_ACC_WIDE", &[("AYW_DATA", 0.25), ("AZW_DATA", 9.75)]),
        ("INS_STATUS", &[("ACK_SEQ", 3.0)]),
        ("ADC_TIME", &time),
        (
            "ADC_TAS",
            &[
                ("TASF_DATA", 250.5),
                ("TAS_SSM", tas_ssm),
                ("TASF_SSM", tas_ssm),
            ],
        ),
        ("ADC_ALT", &[("PALT_DATA", 3281.0)]),
        ("ADC_CAS", &[("CAS_DATA", 300.0), ("MACH_DATA", 0.8)]),
        ("ADC_SAT", &[("SAT_DATA", -20.0), ("HDOTF_DATA", 1.5)]),
        ("FV_TIME", &time),
        ("FV_HDG", &[("MHDGF_DATA", 70.0)]),
    ];
    for (i, (m, v)) in ins.iter().enumerate() {
        *log += &line(cat, m, v, t_us + i as u64 * 10);
    }
}

#[test]
fn wide_csv_has_one_row_per_source_cycle_in_si_units() {
    let cat = catalog();
    let mut log = String::new();
    cycles(&cat, &mut log, T0, 12.5, 3.0);
    cycles(&cat, &mut log, T0 + 20_000, 12.52, 1.0);
    let out = decode(&["--format", "csv", "--wide"], log.as_bytes());
    assert!(out.status.success(), "{}", text(&out.stderr));
    let rows = csv_rows(&out.stdout);
    let h = &rows[0];
    let col = |name: &str| {
        h.iter()
            .position(|c| c == name)
            .unwrap_or_else(|| panic!("{name}: {h:?}"))
    };
    assert_eq!(&h[..3], ["time", "source", "t[s]"]);
    assert_eq!(h.last().unwrap(), "unusable");
    assert!(rows.iter().all(|r| r.len() == h.len()), "ragged rows");
    let sources: Vec<&str> = rows[1..].iter().map(|r| r[1].as_str()).collect();
    assert_eq!(
        sources,
        ["ins", "adc", "flux_valve", "ins", "adc", "flux_valve"]
    );
    let ins = &rows[1];
    let num = |r: &Vec<String>, c: &str| {
        r[col(c)]
            .parse::<f64>()
            .unwrap_or_else(|e| panic!("{c}: {e}"))
    };
    assert_eq!(num(ins, "t[s]"), 12.5);
    // Coarse 310 (20 bits, LSB 180/2^20 deg) + fine 120 (LSB 6.5e-10 deg), in radians.
    let coarse = |deg: f64| (deg / (180.0 / 1048576.0)).round() * (180.0 / 1048576.0);
    let lat = (coarse(35.0) + 1e-4).to_radians();
    assert!(
        (num(ins, "ins.lat[rad]") - lat).abs() < 2e-11,
        "{}",
        ins[col("ins.lat[rad]")]
    );
    let lon = (coarse(109.0) - 1e-4).to_radians();
    assert!((num(ins, "ins.lon[rad]") - lon).abs() < 2e-11);
    assert!((num(ins, "ins.alt[m]") - 304.8).abs() < 0.31); // 1 ft LSB
    assert!((num(ins, "ins.vel_u[m/s]") - 3.048).abs() < 0.01); // 600 ft/min
    assert_eq!(num(ins, "ins.ack_seq"), 3.0);
    assert_eq!(ins[col("adc.tas[m/s]")], "", "another source's column");
    let adc = &rows[2];
    assert!((num(adc, "adc.tas[m/s]") - 250.5).abs() < 0.004);
    assert!((num(adc, "adc.baro_alt[m]") - 3281.0 * 0.3048).abs() < 0.31);
    assert_eq!(adc.last().unwrap(), "");
    assert!((num(&rows[3], "flux_valve.magnetic_heading[rad]") - 70f64.to_radians()).abs() < 1e-4);
    // The second ADC sample's TAS words say "no computed data": flagged, still printed.
    assert_eq!(rows[5].last().unwrap(), "tas");
    assert!((num(&rows[5], "adc.tas[m/s]") - 250.5).abs() < 0.004);
    assert!((num(&rows[5], "t[s]") - 12.52).abs() < 1e-9);
    assert_eq!(rows[5][0], "1765584000.020180");
    // One source only.
    let out = decode(
        &["--format", "csv", "--wide", "--source", "adc"],
        log.as_bytes(),
    );
    let rows = csv_rows(&out.stdout);
    assert_eq!(rows.len(), 3);
    assert_eq!(
        rows[0][3..],
        [
            "adc.tas[m/s]",
            "adc.baro_alt[m]",
            "adc.cas[m/s]",
            "adc.mach",
            "adc.sat[K]",
            "adc.alt_rate[m/s]",
            "unusable"
        ]
    );
    assert!(
        (rows[1][col_of(&rows[0], "adc.sat[K]")]
            .parse::<f64>()
            .unwrap()
            - 253.15)
            .abs()
            < 0.13
    );
    // Frames but no complete cycle: status 3.
    let first: String = log.lines().take(5).map(|l| format!("{l}\n")).collect();
    let out = decode(&["--format", "csv", "--wide"], first.as_bytes());
    assert_eq!(out.status.code(), Some(3));
    assert!(text(&out.stderr).contains("no complete source cycle"));
}

#[test]
fn direction_survives_into_text() {
    let rec = LogRecord {
        time: Timestamp {
            secs: 1,
            nanos: 5,
            digits: 9,
        },
        iface: Iface::new("can1").unwrap(),
        frame: adins::can::frame::Frame::classic(adins::can::frame::CanId::Standard(0x7FF), &[1])
            .unwrap(),
        direction: Some(Direction::Tx),
    };
    let mut w = LogWriter::new(Vec::new());
    w.write(&rec).unwrap();
    let out = decode(&["--id", "7FF"], &w.into_inner());
    assert_eq!(out.status.code(), Some(3)); // unknown ID only
    assert_eq!(
        text(&out.stdout),
        "(0000000001.000000005) can1 7FF#01 T ?  [unknown ID 7FF]\n"
    );
}

#[test]
fn threads_give_the_output_of_one_thread_in_input_order() {
    let cat = catalog();
    let mut log = String::new();
    let mut bad_lines = Vec::new();
    for i in 0..60_000u64 {
        if i % 20_011 == 7 {
            log += "(1.000000) vcan0 201#123\n";
            bad_lines.push(i + 1);
        } else {
            let m = &cat.messages()[(i % 42) as usize];
            log += &line(&cat, &m.name, &[], T0 + i);
        }
    }
    let dir = TempDir::new("threads");
    let path = dir.join("threads.log");
    std::fs::write(&path, &log).unwrap();
    let run = |threads: &str, format: &str| {
        let out = decode(
            &[
                "--threads",
                threads,
                "--format",
                format,
                path.to_str().unwrap(),
            ],
            b"",
        );
        assert!(out.status.success(), "{}", text(&out.stderr));
        out
    };
    for format in ["json", "text", "csv"] {
        let one = run("1", format);
        let four = run("4", format);
        assert!(one.stdout == four.stdout, "{format}: outputs differ");
        assert_eq!(text(&one.stderr), text(&four.stderr));
        let err = text(&four.stderr);
        for l in &bad_lines {
            assert!(
                err.contains(&format!("line {l}: data: odd number")),
                "{l}: {err}"
            );
        }
        assert!(err.contains("59997 frames, 59997 decoded"), "{err}");
    }
    // Through a pipe (stdin) as well.
    let piped = decode(&["--format", "json", "--threads", "3"], log.as_bytes());
    assert!(piped.stdout == run("1", "json").stdout);
}
