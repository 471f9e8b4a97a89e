//! `adins top`: a live terminal view of a running gateway, read from the status JSON the
//! daemon replaces every second (`adins run --status-json FILE`) or from its metrics endpoint
//! (`adins run --metrics ADDR`: another machine's gateway). Reading a file needs no network
//! and no port, works on the rig itself or over a shared directory, and cannot disturb the
//! daemon (it writes the file atomically; `top` only reads it). The metrics carry the same
//! snapshot, read back into the JSON's shape ([`crate::driver::metrics::scrape`]).
//!
//! A missing, unreadable or half-written file, or an endpoint that does not answer, is shown
//! as such and read again next interval; the terminal is restored on exit, on error and on
//! panic (ratatui's panic hook).

mod draw;
mod model;

use crate::cli::exit::usage;
use anyhow::{Context as _, Result};
use model::Model;
use ratatui::crossterm::event::{self, Event, KeyCode, KeyEventKind, KeyModifiers};
use std::io::IsTerminal as _;
use std::path::PathBuf;
use std::process::ExitCode;
use std::time::{Duration, Instant};

#[derive(Debug, clap::Args)]
pub struct TopArgs {
    /// The status JSON of the daemon to watch (`adins run --status-json FILE`).
    #[arg(
        long,
        value_name = "FILE",
        required_unless_present = "metrics",
        conflicts_with = "metrics"
    )]
    pub status_json: Option<PathBuf>,
    /// The metrics endpoint of the daemon to watch (`adins run --metrics ADDR`): HOST:PORT or
    /// a bare PORT on 127.0.0.1.
    #[arg(long, value_name = "ADDR",
          value_parser = crate::driver::metrics::parse_addr)]
    pub metrics: Option<std::net::SocketAddr>,
    /// Seconds between reads of the file (the daemon writes it every second).
    #[arg(long, value_name = "SECONDS", default_value_t = 1.0, value_parser = parse_interval)]
    pub interval: f64,
}

fn parse_interval(s: &str) -> Result<f64, String> {
    match s.parse::<f64>() {
        Ok(v) if (0.05..=60.0).contains(&v) => Ok(v),
        Ok(v) => Err(format!("{v}: must be between 0.05 and 60 s")),
        Err(e) => Err(e.to_string()),
    }
}

pub fn run(args: TopArgs) -> Result<ExitCode> {
    if !std::io::stdout().is_terminal() {
        return Err(usage(
            "adins top draws on a terminal and stdout is not one (the status JSON itself is \
             readable with jq)",
        ));
    }
    let mut terminal = ratatui::try_init().context("cannot set up the terminal")?;
    let r = watch(&mut terminal, &args);
    ratatui::restore();
    r.map(|()| ExitCode::SUCCESS)
}

fn watch(terminal: &mut ratatui::DefaultTerminal, args: &TopArgs) -> Result<()> {
    let interval = Duration::from_secs_f64(args.interval);
    let mut m = Model::default();
    let source = match (&args.status_json, args.metrics) {
        (Some(p), _) => p.display().to_string(),
        (None, Some(a)) => format!("http://{a}/metrics"),
        (None, None) => unreachable!("clap requires one source"),
    };
    let mut next_read = Instant::now();
    loop {
        if Instant::now() >= next_read {
            match (&args.status_json, args.metrics) {
                (Some(p), _) => m.refresh(p),
                // At most one interval (and 2 s) for an endpoint that does not answer.
                (None, Some(a)) => m.scrape(a, interval.min(Duration::from_secs(2))),
                (None, None) => {}
            }
            next_read = Instant::now() + interval;
        }
        let now = crate::driver::socket::realtime_now();
        terminal
            .draw(|f| draw::draw(f, &m, &source, now))
            .context("drawing")?;
        // Redraw at least every 250 ms so the "updated … ago" age moves between reads.
        let wait = next_read
            .saturating_duration_since(Instant::now())
            .min(Duration::from_millis(250));
        if event::poll(wait).context("terminal input")?
            && let Event::Key(k) = event::read().context("terminal input")?
            && k.kind == KeyEventKind::Press
        {
            let ctrl_c =
                k.code == KeyCode::Char('c') && k.modifiers.contains(KeyModifiers::CONTROL);
            if matches!(k.code, KeyCode::Char('q' | 'Q') | KeyCode::Esc) || ctrl_c {
                return Ok(());
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::driver::metrics::scrape as from_metrics;
    use ratatui::Terminal;
    use ratatui::backend::TestBackend;
    use std::path::Path;

    fn screen(m: &Model, now: f64) -> String {
        let mut t = Terminal::new(TestBackend::new(120, 45)).unwrap();
        t.draw(|f| draw::draw(f, m, "/run/adins/status.json", now))
            .unwrap();
        let buf = t.backend().buffer();
        let mut out = String::new();
        for y in 0..buf.area.height {
            for x in 0..buf.area.width {
                out.push_str(buf[(x, y)].symbol());
            }
            out.push('\n');
        }
        out
    }

    #[test]
    fn waiting_then_a_status_then_a_stale_one() {
        let mut m = Model::default();
        m.refresh(Path::new("/nonexistent/status.json"));
        let s = screen(&m, 0.0);
        assert!(s.contains("waiting for the gateway's status"), "{s}");
        assert!(s.contains("cannot read /nonexistent/status.json"), "{s}");
        let snap = |seq: u64, t: f64, ins: u64| {
            serde_json::json!({
                "engine": {"phase": "NAV_FINE", "counters": {"ins_cycles": ins, "ins_rejected": 2},
                           "health": {"ins_ok": true, "adc_ok": false},
                           "resets": {"sets_sent": 7, "sets_acked": 6}, "last_ack": 6,
                           "ins_not_acking": true,
                           "fusion": {"altitude": {"innovation": 1.5, "test_ratio": 4.25, "rejected": true}},
                           "solution": {"sigma_horizontal_m": 812.5, "sigma_drift_deg_h": [0.1, 0.2, 0.3]}},
                "driver": {"status_seq": seq, "taken_at": t, "uptime_s": 12.0,
                           "sources": {"ins": {"age_s": 0.018}},
                           "latency": {"count": 9, "p99_us": 240.0},
                           "interfaces": [{"name": "vcan0", "up": true, "frames_received": 500,
                                           "bus": {"state": "bus_off", "bus_offs": 1}}]}
            })
            .to_string()
        };
        let p = Path::new("s.json");
        m.accept(&snap(4, 1000.0, 100), p);
        m.accept(&snap(5, 1002.0, 200), p);
        let s = screen(&m, 1002.5);
        for want in [
            "NAV_FINE",
            "status #5",
            "updated 0.5 s ago",
            "50.0",
            "0.018",
            "SILENT",
            "REJECTED",
            "4.250",
            "812.5",
            "0.3000",
            "INS NOT ACKNOWLEDGING",
            "last ack #6",
            "vcan0",
            "bus_off",
            "240",
        ] {
            assert!(s.contains(want), "{want} not on the screen:\n{s}");
        }
        assert!(!s.contains("old: is the daemon running"), "{s}");
        let s = screen(&m, 1010.0);
        assert!(
            s.contains("status is 8 s old: is the daemon running?"),
            "{s}"
        );
        m.accept("garbage", p);
        let s = screen(&m, 1002.5);
        assert!(s.contains("not a status JSON"), "{s}");
        assert!(s.contains("NAV_FINE"), "the last good status stays: {s}");
    }

    #[test]
    fn every_sensor_reaches_the_status_json_the_metrics_and_the_screen() {
        use crate::driver::metrics::parse::Scrape;
        use crate::driver::metrics::render::render;
        use crate::wire::Sensor;
        let snap = crate::driver::metrics::test_snapshot::snapshot();
        let json = serde_json::to_value(&snap.status).unwrap();
        let text = render(std::sync::Arc::new(snap.clone()));
        let scrape = Scrape::parse(&text).unwrap();
        let from_metrics = from_metrics::status_of(&scrape);
        let mut m = Model::default();
        m.accept(&json.to_string(), Path::new("s.json"));
        let screen = screen(&m, snap.status.driver.taken_at + 0.5);
        for s in Sensor::ALL {
            let i = s.info();
            let (e, d) = (&json["engine"], &json["driver"]);
            for c in [i.samples, i.rejected] {
                assert!(e["counters"][c].is_u64(), "status JSON: no counter {c}");
                let metric = format!("adins_engine_{c}_total");
                assert!(scrape.get(&metric, &[]).is_some(), "metrics: no {metric}");
            }
            assert!(e["health"][i.ok].is_boolean(), "status JSON: no {}", i.ok);
            assert!(
                e["health"].get(i.last_t).is_some(),
                "status JSON: no {}",
                i.last_t
            );
            assert!(
                d["sources"][i.key].is_object(),
                "status JSON: no source {}",
                i.key
            );
            let l = [("source", i.key)];
            assert!(
                scrape.get("adins_source_ok", &l).is_some(),
                "metrics: no {}",
                i.key
            );
            assert_eq!(
                from_metrics["engine"]["health"][i.ok], e["health"][i.ok],
                "top from metrics: {}",
                i.ok
            );
            assert!(
                screen.lines().any(|line| line.contains(i.label)),
                "top shows no {} row:\n{screen}",
                i.label
            );
        }
    }

    #[test]
    fn the_metrics_of_a_snapshot_show_as_its_status_json_does() {
        use crate::driver::metrics::parse::Scrape;
        use crate::driver::metrics::render::render;
        let snap = crate::driver::metrics::test_snapshot::snapshot();
        let text = render(std::sync::Arc::new(snap.clone()));
        let from_metrics = from_metrics::status_of(&Scrape::parse(&text).unwrap());
        let from_json = serde_json::to_string(&snap.status).unwrap();
        let (mut a, mut b) = (Model::default(), Model::default());
        a.accept(&from_json, Path::new("s.json"));
        b.accept(&from_metrics.to_string(), Path::new("s.json"));
        let now = snap.status.driver.taken_at + 0.5;
        let (sa, sb) = (screen(&a, now), screen(&b, now));
        assert_eq!(sa, sb, "from JSON:\n{sa}\nfrom metrics:\n{sb}");
        for want in [
            "NAV_FINE",
            "vcan0",
            "can1",
            "error_passive",
            "812.5",
            "REJECTED",
        ] {
            assert!(sa.contains(want), "{want}: {sa}");
        }
    }
}
