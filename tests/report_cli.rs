//! `adins report`: a report of the short scenario's sim log (`adins sim --log`) with the rig's
//! truth, rendered in headless Chromium (no console message, every plot drawn, a
//! screenshot); its CSV files and summary; thresholds that fail with exit 3 and name the
//! check; and the exit codes of `replay` and `report` for logs with nothing decodable or an
//! engine that never navigated.
//!
//! Needs Debian's `chromium` (vcan-scripts/check-prereqs installs it when run as root, as CI
//! does); without it the browser tests fail and say so, they never pass silently
//! (`ADINS_SKIP_MISSING_TOOLS=1` skips the browser's checks instead, saying so).

mod common;

use adins::can::candump::{LogReader, LogRecord, LogWriter, Timestamp};
use adins::engine::Engine;
use adins::engine::config::GatewayConfig;
use adins::rig::closed_loop::{self, Sender};
use adins::rig::truth::TruthWriter;
use adins::rig::{Rig, RigOptions};
use adins::sim::scenario_file;
use common::tools::find_tool;
use common::{TempDir, adins, repo, require_tool, text};
use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::sync::OnceLock;

struct Fixture {
    dir: PathBuf,
    log: PathBuf,
    truth: PathBuf,
}

/// Every record of a candump log: time (µs), interface, frame.
fn records(path: &Path) -> Vec<(u64, String, adins::can::frame::Frame)> {
    let f = std::fs::File::open(path).unwrap();
    let mut r = LogReader::new(std::io::BufReader::new(f));
    let mut v = Vec::new();
    while let Some(rec) = r.next_record().unwrap() {
        v.push((
            (rec.time.as_secs_f64() * 1e6).round() as u64,
            rec.iface.as_str().to_string(),
            rec.frame,
        ));
    }
    v
}

/// The short scenario's sim log, written by `adins sim --log`, and its truth, from the same
/// flight flown in process with a truth writer on the rig; the in-process flight's bus is
/// checked to be the sim log's, frame for frame, so the truth is that log's.
fn fixture() -> &'static Fixture {
    static F: OnceLock<Fixture> = OnceLock::new();
    F.get_or_init(|| {
        // Under target/ (cargo's scratch space for integration tests), emptied on every run.
        let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("report-cli");
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        let log = dir.join("short.log");
        let scenario = repo("config/scenarios/short.toml");
        let out = adins(&[
            "sim",
            "--scenario",
            scenario.to_str().unwrap(),
            "--log",
            log.to_str().unwrap(),
            "--out",
            dir.join("sim").to_str().unwrap(),
        ]);
        assert!(out.status.success(), "adins sim: {}", text(&out.stderr));

        let gw = GatewayConfig::load(&repo("config/gateway.toml")).unwrap();
        let sc = scenario_file::load(&scenario).unwrap();
        let truth = dir.join("truth.csv");
        let mut rig = Rig::new(&gw, &sc, RigOptions::default());
        rig.write_truth(TruthWriter::create(&truth, 1.0).unwrap());
        let mut engine = Engine::new(gw.clone());
        let mine = dir.join("in-process.log");
        let mut w = LogWriter::new(std::io::BufWriter::new(
            std::fs::File::create(&mine).unwrap(),
        ));
        let (rig_if, gw_if) = (gw.file.bus.ins.clone(), gw.file.bus.tx.clone());
        closed_loop::fly_through(
            &mut engine,
            &mut rig,
            1.0,
            &mut |t, who, f| {
                let iface = if who == Sender::Rig { &rig_if } else { &gw_if };
                let us = (t.max(0.0) * 1e6).round() as u64;
                w.write(&LogRecord::new(Timestamp::from_micros(us), iface, *f).unwrap())
                    .unwrap();
            },
            &mut |_| {},
        );
        w.flush().unwrap();
        drop(w);
        let rows = rig.take_truth().unwrap().finish().unwrap();
        assert!(rows >= 360, "truth rows {rows}");
        let (a, b) = (records(&log), records(&mine));
        assert!(
            a == b,
            "the in-process flight is not the sim log's: {} vs {} frames, first difference at {:?}",
            a.len(),
            b.len(),
            a.iter().zip(&b).position(|(x, y)| x != y)
        );
        Fixture { dir, log, truth }
    })
}

fn report(out: &Path, extra: &[&str]) -> Output {
    let f = fixture();
    let mut args = vec![
        "report",
        f.log.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ];
    args.extend_from_slice(extra);
    adins(&args)
}

fn summary(dir: &Path) -> Value {
    serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap()).unwrap()
}

/// Chromium on `page` with `mode` (`--dump-dom` or `--screenshot=FILE`): stdout, and the
/// console messages it logged. Without Chromium the test fails here, unless
/// `ADINS_SKIP_MISSING_TOOLS` is set: then `None`, and the caller skips the browser's checks.
fn browse(page: &Path, mode: &str) -> Option<(String, Vec<String>)> {
    if !require_tool("chromium") {
        return None;
    }
    // One browser at a time: two headless Chromiums started together on this loaded 2-core
    // machine failed to fork their GPU process (seen once, "Zygote could not fork").
    static ONE: std::sync::Mutex<()> = std::sync::Mutex::new(());
    let _one = ONE.lock().unwrap_or_else(|e| e.into_inner());
    let profile = TempDir::new(&format!(
        "chromium-{}",
        page.file_name().unwrap().to_string_lossy()
    ));
    let out = Command::new(find_tool("chromium").unwrap())
        .args([
            "--headless",
            "--no-sandbox",
            "--disable-gpu",
            "--disable-quic",
            "--no-first-run",
            "--disable-background-networking",
            "--disable-component-update",
            "--disable-sync",
            "--enable-logging=stderr",
            "--v=0",
            "--window-size=1400,3000",
            // No name resolves: anything the page tried to fetch would fail and be logged.
            "--host-resolver-rules=MAP * ~NOTFOUND",
        ])
        .arg(format!("--user-data-dir={}", profile.path().display()))
        .arg(mode)
        .arg(format!("file://{}", page.display()))
        .output()
        .expect("run chromium");
    drop(profile);
    assert!(out.status.success(), "chromium: {}", text(&out.stderr));
    let console = text(&out.stderr)
        .lines()
        .filter(|l| l.contains(":CONSOLE") || l.contains("Uncaught"))
        .map(str::to_string)
        .collect();
    Some((text(&out.stdout), console))
}

/// `(data-plot, data-series, data-drawn)` of every plot in a DOM dump.
fn plots(dom: &str) -> Vec<(String, usize, Option<usize>)> {
    let attr = |tag: &str, name: &str| -> Option<String> {
        let k = tag.find(&format!("{name}=\""))? + name.len() + 2;
        Some(tag[k..k + tag[k..].find('"')?].to_string())
    };
    dom.match_indices("<div class=\"plot\"")
        .map(|(i, _)| {
            let tag = &dom[i..i + dom[i..].find('>').unwrap()];
            (
                attr(tag, "data-plot").unwrap(),
                attr(tag, "data-series").unwrap().parse().unwrap(),
                attr(tag, "data-drawn").map(|d| d.parse().unwrap()),
            )
        })
        .collect()
}

#[test]
fn a_report_of_the_short_sim_log_with_truth_renders_in_chromium() {
    let f = fixture();
    let out = f.dir.join("report");
    let r = report(&out, &["--truth", f.truth.to_str().unwrap()]);
    assert!(r.status.success(), "adins report: {}", text(&r.stderr));
    let s = summary(&out);
    assert_eq!(s["verdict"]["pass"], true, "{}", s["checks"]);
    // Every truth row but the last instant (the flight's end, after the last INS cycle's
    // sample) belongs to an INS cycle of the log.
    let t = &s["truth"];
    let (rows, matched) = (t["rows"].as_u64().unwrap(), t["matched"].as_u64().unwrap());
    assert!(matched + 1 >= rows && matched > 300, "{t}");
    let nees = t["nees_horizontal"]["mean"].as_f64().unwrap();
    let err = t["horizontal_error_m"]["max"].as_f64().unwrap();
    eprintln!("short flight: NEES mean {nees:.2} (4 dof), max true horizontal error {err:.0} m");
    assert!(nees.is_finite() && nees > 0.0, "{t}");
    assert!(s["nis"]["velocity_east"]["samples"].as_u64().unwrap() > 7000);

    // The CSV files: one per source and per gateway group, SI units in the headers.
    let ins = std::fs::read_to_string(out.join("ins.csv")).unwrap();
    let header = ins.lines().next().unwrap();
    assert!(
        header.starts_with("time,source,t[s],ins.lat[rad],ins.lon[rad],ins.alt[m]"),
        "{header}"
    );
    assert_eq!(
        ins.lines().count() as u64 - 1,
        s["final_status"]["counters"]["ins_cycles"]
            .as_u64()
            .unwrap()
    );
    let reset = std::fs::read_to_string(out.join("gateway_reset.csv")).unwrap();
    assert!(reset.starts_with("time[s],reset.dv_e[m/s],"), "{reset:.80}");
    assert!(reset.lines().next().unwrap().ends_with(",reset.sequence"));
    let sets =
        s["resets"]["sets_sent"].as_u64().unwrap() + s["resets"]["resends"].as_u64().unwrap();
    assert_eq!(reset.lines().count() as u64 - 1, sets);
    // Row k is set k: the sequence read once, not summed over the set's frames.
    let seq: Vec<String> = reset
        .lines()
        .skip(1)
        .take(3)
        .map(|l| l.rsplit(',').next().unwrap().to_string())
        .collect();
    assert_eq!(seq, ["1", "2", "3"]);
    for name in [
        "adc.csv",
        "flux_valve.csv",
        "gateway_nav.csv",
        "gateway_status.csv",
    ] {
        assert!(out.join(name).is_file(), "{name}");
    }

    // Rendered by a real browser: no console message, every plot drawn.
    let page = out.join("report.html");
    let html = std::fs::read_to_string(&page).unwrap();
    // The SVG namespace is a name, not a fetch; nothing else may point outside the page.
    let own = html.replace("xmlns=\"http://www.w3.org/2000/svg\"", "");
    for forbidden in ["http://", "https://", "<script src", "<link", "url("] {
        assert!(
            !own.contains(forbidden),
            "the page fetches something: {forbidden}"
        );
    }
    let Some((dom, console)) = browse(&page, "--dump-dom") else {
        return;
    };
    assert!(console.is_empty(), "console messages: {console:?}");
    let p = plots(&dom);
    assert!(p.len() >= 25, "{} plots", p.len());
    for (id, series, drawn) in &p {
        let drawn = drawn.unwrap_or_else(|| panic!("{id}: the page's check did not run"));
        assert!(*series >= 1, "{id}: no data series");
        assert!(
            drawn >= *series,
            "{id}: {drawn} drawn elements for {series} series"
        );
    }
    for id in [
        "track",
        "innovation_velocity_east",
        "nis",
        "reset_attitude",
        "reset_events",
        "phase",
        "frame_rates",
        "wind",
        "true_horizontal_error",
        "nees",
    ] {
        assert!(p.iter().any(|x| x.0 == id), "no plot {id}");
    }
    assert!(dom.contains(&format!("data-plots-drawn=\"{}\"", p.len())));
    let png = out.join("screenshot.png");
    let (_, console) = browse(&page, &format!("--screenshot={}", png.display())).unwrap();
    assert!(console.is_empty(), "console messages: {console:?}");
    let shot = std::fs::read(&png).unwrap();
    assert!(
        shot.starts_with(b"\x89PNG") && shot.len() > 50_000,
        "{} bytes",
        shot.len()
    );
}

#[test]
fn the_browser_check_sees_a_broken_page() {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("report-cli-broken");
    std::fs::create_dir_all(&dir).unwrap();
    let page = dir.join("broken.html");
    std::fs::write(
        &page,
        "<html><body><script>nosuch();</script></body></html>",
    )
    .unwrap();
    let Some((_, console)) = browse(&page, "--dump-dom") else {
        return;
    };
    assert!(
        console
            .iter()
            .any(|l| l.contains("Uncaught ReferenceError")),
        "{console:?}"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn thresholds_fail_with_exit_3_and_name_the_check() {
    let f = fixture();
    let out = f.dir.join("strict");
    let r = report(
        &out,
        &[
            "--truth",
            f.truth.to_str().unwrap(),
            "--max-nis",
            "0.01",
            "--max-error-m",
            "1",
        ],
    );
    assert_eq!(r.status.code(), Some(3), "{}", text(&r.stderr));
    let s = summary(&out);
    let failed: Vec<&str> = s["verdict"]["failed"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_str().unwrap())
        .collect();
    assert!(failed.contains(&"nis_mean.velocity_east"), "{failed:?}");
    assert!(failed.contains(&"true_horizontal_error_max"), "{failed:?}");
    assert!(!failed.contains(&"navigated"), "{failed:?}");
    assert!(
        text(&r.stderr).contains("true_horizontal_error_max"),
        "{}",
        text(&r.stderr)
    );
    assert!(
        out.join("report.html").is_file(),
        "the report is written all the same"
    );

    // Generous limits pass; the limits are in the summary.
    let out = f.dir.join("lenient");
    let r = report(
        &out,
        &[
            "--truth",
            f.truth.to_str().unwrap(),
            "--max-nis",
            "1000",
            "--max-nees",
            "1000",
            "--max-error-m",
            "1e7",
        ],
    );
    assert!(r.status.success(), "{}", text(&r.stderr));
    assert_eq!(summary(&out)["limits"]["max_nees"], 1000.0);

    // A truth file of another flight matches nothing.
    let other = f.dir.join("other-truth.csv");
    let shifted: String = std::fs::read_to_string(&f.truth)
        .unwrap()
        .lines()
        .enumerate()
        .map(|(i, l)| {
            if i == 0 {
                return format!("{l}\n");
            }
            let mut c: Vec<String> = l.split(',').map(str::to_string).collect();
            c[1] = (c[1].parse::<f64>().unwrap() + 1e5).to_string();
            c.join(",") + "\n"
        })
        .collect();
    std::fs::write(&other, shifted).unwrap();
    let out = f.dir.join("other");
    let r = report(&out, &["--truth", other.to_str().unwrap()]);
    assert_eq!(r.status.code(), Some(3), "{}", text(&r.stderr));
    assert_eq!(summary(&out)["verdict"]["failed"][0], "truth_matched");
}

#[test]
fn usage_errors_exit_2() {
    let f = fixture();
    let out = f.dir.join("usage");
    for extra in [
        &["--max-nees", "5"][..],
        &["--max-error-m", "100"],
        &["--max-nis", "-1"],
        &["--max-nis", "nan"],
    ] {
        let r = report(&out, extra);
        assert_eq!(r.status.code(), Some(2), "{extra:?}: {}", text(&r.stderr));
    }
    let bad = f.dir.join("bad-truth.csv");
    std::fs::write(&bad, "t,x\n1,2\n").unwrap();
    let r = report(&out, &["--truth", bad.to_str().unwrap()]);
    assert_eq!(r.status.code(), Some(1), "{}", text(&r.stderr));
    assert!(
        text(&r.stderr).contains("not an adins truth file"),
        "{}",
        text(&r.stderr)
    );
    let r = adins(&["rig", "--max-error-m", "0"]);
    assert_eq!(r.status.code(), Some(2), "{}", text(&r.stderr));
}

/// Lines of the sim log whose frames are messages named with one of `prefixes` (the
/// catalog's names: `INS_`, `ADC_`, `FV_`), so the test follows the wire's configuration.
fn only(prefixes: &[&str], name: &str) -> PathBuf {
    let f = fixture();
    let gw = GatewayConfig::load(&repo("config/gateway.toml")).unwrap();
    let ids: Vec<String> = gw
        .catalog
        .messages()
        .iter()
        .filter(|m| prefixes.iter().any(|p| m.name.starts_with(p)))
        .map(|m| m.id.to_string())
        .collect();
    assert!(!ids.is_empty(), "no message named {prefixes:?}");
    let path = f.dir.join(name);
    let log = std::fs::read_to_string(&f.log).unwrap();
    let keep: String = log
        .lines()
        .filter(|l| {
            let id = l
                .split_whitespace()
                .nth(2)
                .and_then(|x| x.split('#').next());
            id.is_some_and(|id| ids.iter().any(|x| x == id))
        })
        .map(|l| format!("{l}\n"))
        .collect();
    assert!(!keep.is_empty());
    std::fs::write(&path, keep).unwrap();
    path
}

#[test]
fn replay_and_report_exit_3_without_a_decodable_frame_or_navigation() {
    let f = fixture();
    let empty = f.dir.join("empty.log");
    std::fs::write(&empty, "").unwrap();
    let junk = f.dir.join("junk.log");
    std::fs::write(&junk, "not a candump line\n(1.0) vcan0 7FF#00\n").unwrap();
    let adc_only = only(&["ADC_"], "adc-only.log");
    let no_flux = only(&["ADC_", "INS_"], "no-flux-valve.log");
    for (log, why) in [
        (&empty, "no decodable frame"),
        (&junk, "no decodable frame"),
        (&adc_only, "no INS cycle was accepted"),
        (&no_flux, "the coarse alignment never completed"),
    ] {
        for verb in ["replay", "report"] {
            let out = f.dir.join(format!(
                "{verb}-{}",
                log.file_name().unwrap().to_string_lossy()
            ));
            let r = adins(&[verb, log.to_str().unwrap(), "--out", out.to_str().unwrap()]);
            let err = text(&r.stderr);
            assert_eq!(r.status.code(), Some(3), "{verb} {}: {err}", log.display());
            assert!(err.contains(why), "{verb} {}: {err}", log.display());
            // The outputs are written all the same.
            let file = if verb == "replay" {
                "status.json"
            } else {
                "summary.json"
            };
            assert!(out.join(file).is_file(), "{verb}: {file}");
            let allowed = adins(&[
                verb,
                log.to_str().unwrap(),
                "--out",
                out.to_str().unwrap(),
                "--allow-no-nav",
            ]);
            let expect = if why == "no decodable frame" { 3 } else { 0 };
            assert_eq!(
                allowed.status.code(),
                Some(expect),
                "{verb} --allow-no-nav {}: {}",
                log.display(),
                text(&allowed.stderr)
            );
        }
    }
}

/// A log whose gateway frames are stamped 700 µs after their causes (as `candump -L` beside a
/// daemon stamps them, when the kernel saw them): every one is matched with the replay's, and
/// the latency is 700 µs; the sim log itself (stamps of the causes) shows 0 and says why.
#[test]
fn latency_is_the_log_stamp_of_gateway_frames_minus_their_cause() {
    let f = fixture();
    let gw = GatewayConfig::load(&repo("config/gateway.toml")).unwrap();
    let own: Vec<_> = gw.own_messages();
    let mut recs = records(&f.log);
    let mut shifted = 0;
    for (us, _, frame) in recs.iter_mut() {
        if gw
            .catalog
            .lookup(frame.id())
            .is_some_and(|m| own.contains(&m))
        {
            *us += 700;
            shifted += 1;
        }
    }
    recs.sort_by_key(|r| r.0);
    let log = f.dir.join("late-gateway.log");
    let mut w = LogWriter::new(std::io::BufWriter::new(
        std::fs::File::create(&log).unwrap(),
    ));
    for (us, iface, frame) in &recs {
        w.write(&LogRecord::new(Timestamp::from_micros(*us), iface, *frame).unwrap())
            .unwrap();
    }
    w.flush().unwrap();
    drop(w);

    let out = f.dir.join("late");
    let r = adins(&[
        "report",
        log.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(r.status.success(), "{}", text(&r.stderr));
    let l = &summary(&out)["latency"];
    assert_eq!(l["gateway_frames_in_log"], shifted, "{l}");
    assert_eq!(l["matched_with_replay"], shifted, "{l}");
    assert!(l["diverged_at"].is_null(), "{l}");
    for k in ["p50_s", "p99_s"] {
        let v = l[k].as_f64().unwrap();
        assert!((v - 700e-6).abs() < 1e-9, "{k} {v}");
    }
    assert_eq!(l["measured"], true, "{l}");
    assert!(l["note"].as_str().unwrap().contains("kernel"), "{l}");
    let html = std::fs::read_to_string(out.join("report.html")).unwrap();
    assert!(html.contains("data-plot=\"latency\""));

    let plain = f.dir.join("report-plain");
    let r = report(&plain, &[]);
    assert!(r.status.success(), "{}", text(&r.stderr));
    let l = &summary(&plain)["latency"];
    assert_eq!(l["measured"], false, "{l}");
    assert!(l["p99_s"].is_null(), "{l}");
    assert!(
        l["note"].as_str().unwrap().contains("0 by construction"),
        "{l}"
    );
    let html = std::fs::read_to_string(plain.join("report.html")).unwrap();
    assert!(!html.contains("data-plot=\"latency\""));
}

/// A daemon's `--record` stamps its frames with their cause's stamp, in epoch time: the sim log
/// moved to 2026 is such a record. f64 seconds at that scale leave a residue of a few ns on the
/// difference; the report still says 0 by construction and claims no measured latency.
#[test]
fn a_record_with_epoch_stamps_has_no_measured_latency() {
    let f = fixture();
    const EPOCH_US: u64 = 1_797_724_800_000_000; // 2026-12-20
    let log = f.dir.join("epoch-record.log");
    let mut w = LogWriter::new(std::io::BufWriter::new(
        std::fs::File::create(&log).unwrap(),
    ));
    for (us, iface, frame) in &records(&f.log) {
        w.write(&LogRecord::new(Timestamp::from_micros(EPOCH_US + us), iface, *frame).unwrap())
            .unwrap();
    }
    w.flush().unwrap();
    drop(w);
    let out = f.dir.join("epoch-record");
    let r = adins(&[
        "report",
        log.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(r.status.success(), "{}", text(&r.stderr));
    let l = &summary(&out)["latency"];
    assert!(l["matched_with_replay"].as_u64().unwrap() > 0, "{l}");
    assert_eq!(l["measured"], false, "{l}");
    for k in ["p50_s", "p99_s"] {
        assert!(l[k].is_null(), "{k}: {l}");
    }
    assert!(l["outputs"]["max"].is_null(), "{l}");
    assert!(
        l["note"].as_str().unwrap().contains("0 by construction"),
        "{l}"
    );
    let html = std::fs::read_to_string(out.join("report.html")).unwrap();
    assert!(!html.contains("data-plot=\"latency\""));
}

/// One figure of a report page: its SVG and its legend, (series name, `rgb(r,g,b)`).
fn figure<'a>(html: &'a str, plot: &str) -> (&'a str, Vec<(String, String)>) {
    let at = html
        .find(&format!("data-plot=\"{plot}\""))
        .unwrap_or_else(|| panic!("no plot {plot}"));
    let fig = &html[at..at + html[at..].find("</figure>").unwrap()];
    let (svg, legend) = fig.split_at(fig.find("<div class=\"legend\">").unwrap());
    let series = legend
        .split("<span><i style=\"background:")
        .skip(1)
        .map(|s| {
            let (color, rest) = s.split_once("\"></i>").unwrap();
            let name = rest.split_once("</span>").unwrap().0;
            (name.to_string(), color.to_string())
        })
        .collect();
    (svg, series)
}

/// North and east have one colour each on every plot of the page that has both, and the
/// alignment's innovation (an azimuth) is in arcmin.
#[test]
fn axes_keep_their_colours_and_angles_their_unit() {
    let out = fixture().dir.join("report-colours");
    let r = report(&out, &[]);
    assert!(r.status.success(), "{}", text(&r.stderr));
    let html = std::fs::read_to_string(out.join("report.html")).unwrap();
    let colour = |plot: &str, name: &str| -> String {
        let (_, legend) = figure(&html, plot);
        legend
            .iter()
            .find(|(n, _)| n == name)
            .unwrap_or_else(|| panic!("{plot} has no {name}: {legend:?}"))
            .1
            .clone()
    };
    for name in ["north", "east"] {
        let want = colour("ins_minus_corrected_position", name);
        for plot in [
            "sigma_position",
            "sigma_velocity",
            "ins_minus_corrected_velocity",
        ] {
            assert_eq!(colour(plot, name), want, "{name} on {plot}");
        }
    }
    assert_ne!(
        colour("sigma_position", "north"),
        colour("sigma_position", "east")
    );
    let (svg, _) = figure(&html, "innovation_alignment");
    // plotters writes each label as `<text …>\nLABEL\n</text>`.
    let labels: Vec<&str> = svg
        .split("<text")
        .skip(1)
        .filter_map(|t| Some(t.split_once('>')?.1.split_once("</text>")?.0.trim()))
        .collect();
    assert!(labels.contains(&"arcmin"), "{labels:?}");
    assert!(!labels.contains(&"m/s"), "{labels:?}");
}

/// The short sim log with faults: the ADC silent from 100 s to 110 s of log time and one
/// ARINC word in fifty of the INS frames with a flipped bit (a parity error). The timeline
/// shows them: the rejection counters are plotted and drawn in the browser, the ADC's health
/// goes down and comes back. (A replay of an altered closed-loop log diverges from the
/// session: the INS in the log acknowledges the session's reset sets, not the replay's, so the
/// replay's engine ends in FAULT for want of acknowledgements — the phase plot shows that too,
/// and the latency section says where the frames diverged.)
#[test]
fn a_faulty_log_shows_its_rejections_and_health_on_the_timeline() {
    let f = fixture();
    let gw = GatewayConfig::load(&repo("config/gateway.toml")).unwrap();
    let name_of = |fr: &adins::can::frame::Frame| {
        gw.catalog
            .lookup(fr.id())
            .map(|m| gw.catalog.messages()[m.0 as usize].name.clone())
            .unwrap_or_default()
    };
    let t0 = records(&f.log)[0].0;
    let mut k = 0u64;
    let mut recs = Vec::new();
    for (us, iface, fr) in records(&f.log) {
        let name = name_of(&fr);
        let rx = (us - t0) as f64 * 1e-6;
        if name.starts_with("ADC_") && (100.0..110.0).contains(&rx) {
            continue;
        }
        let mut fr = fr;
        if name.starts_with("INS_") && name != "INS_TIME" {
            k += 1;
            if k.is_multiple_of(50) {
                let mut d = fr.data().to_vec();
                d[1] ^= 0x10;
                fr = adins::can::frame::Frame::classic(fr.id(), &d).unwrap();
            }
        }
        recs.push((us, iface, fr));
    }
    let log = f.dir.join("faulty.log");
    let mut w = LogWriter::new(std::io::BufWriter::new(
        std::fs::File::create(&log).unwrap(),
    ));
    for (us, iface, fr) in &recs {
        w.write(&LogRecord::new(Timestamp::from_micros(*us), iface, *fr).unwrap())
            .unwrap();
    }
    w.flush().unwrap();
    drop(w);

    let out = f.dir.join("faulty");
    let r = adins(&[
        "report",
        log.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(r.status.success(), "{}", text(&r.stderr));
    let s = summary(&out);
    let c = &s["final_status"]["counters"];
    assert!(c["parity_words"].as_u64().unwrap() > 100, "{c}");
    assert!(
        s["sources"]["adc"]["missed_cycles"].as_u64().unwrap() >= 190,
        "{}",
        s["sources"]
    );
    let page = out.join("report.html");
    if let Some((dom, console)) = browse(&page, "--dump-dom") {
        assert!(console.is_empty(), "console messages: {console:?}");
        let p = plots(&dom);
        let rej = p
            .iter()
            .find(|x| x.0 == "rejections")
            .expect("a rejections plot");
        assert!(rej.1 >= 1 && rej.2.unwrap() >= rej.1, "{rej:?}");
        for (id, series, drawn) in &p {
            assert!(
                drawn.unwrap() >= *series,
                "{id}: {drawn:?} drawn for {series} series"
            );
        }
        assert!(dom.contains("parity errors (words)"));
        assert!(!dom.contains("No rejection or fault counter moved"));
    }
    // The ADC's health went down in the hole, and came back: the gateway's status says so.
    let st = std::fs::read_to_string(out.join("gateway_status.csv")).unwrap();
    let col = st
        .lines()
        .next()
        .unwrap()
        .split(',')
        .position(|c| c == "status.adc_ok")
        .unwrap();
    let adc_ok = |from: f64, to: f64| -> Vec<bool> {
        st.lines()
            .skip(1)
            .map(|l| l.split(',').collect::<Vec<_>>())
            .filter(|c| (from..to).contains(&c[0].parse::<f64>().unwrap()))
            .map(|c| c[col] == "1")
            .collect()
    };
    let (before, hole, after) = (
        adc_ok(90.0, 100.0),
        adc_ok(102.0, 110.0),
        adc_ok(112.0, 120.0),
    );
    assert!(!hole.is_empty() && hole.iter().all(|ok| !ok), "{hole:?}");
    assert!(
        before.iter().chain(&after).all(|ok| *ok),
        "{before:?} {after:?}"
    );
    let png = out.join("screenshot.png");
    if let Some((_, console)) = browse(&page, &format!("--screenshot={}", png.display())) {
        assert!(console.is_empty(), "console messages: {console:?}");
    }
}

/// The report of a daemon–rig session on vcan, exported by the guest
/// (`tests/vcan_loop.rs::report_of_a_vcan_loop_session_with_the_rigs_truth`), rendered here:
/// the guest has no browser. Run by `vcan-scripts/test-all` after the vcan suite.
#[test]
#[ignore = "needs the vcan suite's export: run by vcan-scripts/test-all"]
fn the_vcan_loop_sessions_report_renders_in_chromium() {
    let page = repo(".cache/vcan/export/report-vcan-loop.html");
    assert!(
        page.is_file(),
        "{}: not there (the vcan suite exports it)",
        page.display()
    );
    let Some((dom, console)) = browse(&page, "--dump-dom") else {
        return;
    };
    assert!(console.is_empty(), "console messages: {console:?}");
    let p = plots(&dom);
    assert!(p.len() >= 20, "{} plots", p.len());
    for (id, series, drawn) in &p {
        let drawn = drawn.unwrap_or_else(|| panic!("{id}: the page's check did not run"));
        assert!(
            *series >= 1 && drawn >= *series,
            "{id}: {drawn} drawn for {series} series"
        );
    }
    for id in [
        "true_horizontal_error",
        "nees",
        "reset_events",
        "frame_rates",
    ] {
        assert!(p.iter().any(|x| x.0 == id), "no plot {id}");
    }
    let png = page.with_file_name("report-vcan-loop.png");
    let (_, console) = browse(&page, &format!("--screenshot={}", png.display())).unwrap();
    assert!(console.is_empty(), "console messages: {console:?}");
    assert!(std::fs::read(&png).unwrap().starts_with(b"\x89PNG"));
}
