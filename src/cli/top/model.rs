//! What `adins top` shows, read from the daemon's status JSON (`adins run --status-json`) or
//! its metrics (`--metrics`, read back into the JSON's shape): the latest snapshot, the one
//! before it (for rates), and what went wrong reading it. The JSON is
//! read loosely (`serde_json::Value`): a field a newer daemon adds is ignored, one an older daemon
//! lacks shows as `–`, so `top` keeps working across versions.

use crate::driver::metrics::parse::Scrape;
use crate::driver::metrics::scrape as from_metrics;
use serde_json::Value;
use std::net::SocketAddr;
use std::path::Path;
use std::time::Duration;

/// The snapshots read so far and the last reading problem.
#[derive(Debug, Default)]
pub struct Model {
    pub cur: Option<Value>,
    prev: Option<Value>,
    /// Why the last read failed (missing file, not JSON …); `None` after a good read.
    pub problem: Option<String>,
}

impl Model {
    /// Reads `path` again: a new snapshot (new `status_seq`) becomes current; an unreadable or
    /// half-written file keeps what was shown and says why.
    pub fn refresh(&mut self, path: &Path) {
        match std::fs::read_to_string(path) {
            Err(e) => self.problem = Some(format!("cannot read {}: {e}", path.display())),
            Ok(text) => self.accept(&text, path),
        }
    }

    /// Scrapes `addr` again (waiting at most `timeout`), as [`Model::refresh`] reads a file.
    pub fn scrape(&mut self, addr: SocketAddr, timeout: Duration) {
        let body = match from_metrics::fetch(addr, timeout) {
            Ok(b) => b,
            Err(e) => {
                self.problem = Some(e);
                return;
            }
        };
        match Scrape::parse(&body) {
            Err(e) => {
                self.problem = Some(format!("http://{addr}/metrics: not Prometheus text: {e}"))
            }
            Ok(s) if s.get("adins_status_seq", &[]).is_none() => {
                self.problem = Some(format!("http://{addr}/metrics: no adins metrics there"));
            }
            Ok(s) => self.take(from_metrics::status_of(&s)),
        }
    }

    /// Takes `text` as the file's content.
    pub fn accept(&mut self, text: &str, path: &Path) {
        let v: Value = match serde_json::from_str(text) {
            Ok(v) => v,
            Err(e) => {
                self.problem = Some(format!("{}: not a status JSON: {e}", path.display()));
                return;
            }
        };
        if !v["engine"].is_object() || !v["driver"].is_object() {
            self.problem = Some(format!(
                "{}: not an adins status JSON (no engine and driver objects)",
                path.display()
            ));
            return;
        }
        self.take(v);
    }

    /// Makes the status `v` current.
    fn take(&mut self, v: Value) {
        self.problem = None;
        let seq = |v: &Value| v["driver"]["status_seq"].as_u64();
        if let Some(cur) = &self.cur {
            if seq(cur) == seq(&v) && seq(&v).is_some() {
                return;
            }
            // A restarted daemon counts from 1 again: no rate across that.
            self.prev = match (seq(cur), seq(&v)) {
                (Some(a), Some(b)) if b > a => self.cur.take(),
                _ => None,
            };
        }
        self.cur = Some(v);
    }

    /// Per-second growth of the counter at `path` between the last two snapshots (their
    /// `taken_at`), if both have it.
    pub fn rate(&self, path: &[&str]) -> Option<f64> {
        let (cur, prev) = (self.cur.as_ref()?, self.prev.as_ref()?);
        let dt = num(cur, &["driver", "taken_at"])? - num(prev, &["driver", "taken_at"])?;
        let dn = num(cur, path)? - num(prev, path)?;
        (dt > 0.0 && dn >= 0.0).then(|| dn / dt)
    }
}

/// The value at `path` (object keys), if there.
pub fn at<'a>(v: &'a Value, path: &[&str]) -> Option<&'a Value> {
    path.iter().try_fold(v, |v, k| v.get(k))
}

/// The number at `path`.
pub fn num(v: &Value, path: &[&str]) -> Option<f64> {
    at(v, path)?.as_f64()
}

/// The number at `path` as text with `decimals`, `–` when unknown.
pub fn fmt_num(v: Option<f64>, decimals: usize) -> String {
    match v {
        Some(x) if x.is_finite() => format!("{x:.decimals$}"),
        _ => "–".into(),
    }
}

/// A counter as text, `–` when unknown.
pub fn fmt_count(v: &Value, path: &[&str]) -> String {
    at(v, path)
        .and_then(Value::as_u64)
        .map_or_else(|| "–".into(), |n| n.to_string())
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    fn snap(seq: u64, t: f64, ins: u64) -> String {
        json!({"engine": {"counters": {"ins_cycles": ins}}, "driver": {"status_seq": seq, "taken_at": t}})
            .to_string()
    }

    #[test]
    fn rates_between_snapshots_and_reading_problems() {
        let p = Path::new("s.json");
        let mut m = Model::default();
        m.accept(&snap(1, 100.0, 10), p);
        assert_eq!(m.rate(&["engine", "counters", "ins_cycles"]), None);
        m.accept(&snap(1, 100.0, 10), p);
        m.accept(&snap(2, 102.0, 110), p);
        assert_eq!(m.rate(&["engine", "counters", "ins_cycles"]), Some(50.0));
        // The same snapshot read again changes nothing.
        m.accept(&snap(2, 102.0, 110), p);
        assert_eq!(m.rate(&["engine", "counters", "ins_cycles"]), Some(50.0));
        // A half-written or foreign file: the last good snapshot stays, with the problem.
        m.accept("{\"engine\": ", p);
        assert!(m.problem.as_deref().unwrap().contains("not a status JSON"));
        assert!(m.cur.is_some());
        m.accept("{\"x\": 1}", p);
        assert!(
            m.problem
                .as_deref()
                .unwrap()
                .contains("not an adins status")
        );
        m.accept(&snap(3, 103.0, 160), p);
        assert_eq!(m.problem, None);
        assert_eq!(m.rate(&["engine", "counters", "ins_cycles"]), Some(50.0));
        // A restarted daemon: no rate across the restart.
        m.accept(&snap(1, 200.0, 5), p);
        assert_eq!(m.rate(&["engine", "counters", "ins_cycles"]), None);
        m.refresh(Path::new("/nonexistent/adins/status.json"));
        assert!(m.problem.as_deref().unwrap().starts_with("cannot read"));
        assert_eq!(fmt_num(Some(1.26), 1), "1.3");
        assert_eq!(fmt_num(None, 1), "–");
        assert_eq!(fmt_num(Some(f64::NAN), 1), "–");
    }
}
