//! `report.html`: one self-contained page (inline CSS, inline SVG, one small inline script; no
//! network, nothing fetched at view time).
//!
//! The script checks, in the browser that renders the page, that every plot was laid out and
//! holds at least as many drawn data elements (polylines, polygons, circles with a non-empty
//! box) as the plot has data series; it writes the count on each plot (`data-drawn`) and the
//! number of plots that passed on `<body>` (`data-plots-drawn`), which the browser test reads
//! from the DOM.

use super::figures::Section;
use super::summary::Summary;
use crate::wire::Sensor;
use anyhow::Result;
use std::fmt::Write;

pub fn esc(s: &str) -> String {
    let mut o = String::with_capacity(s.len());
    for ch in s.chars() {
        match ch {
            '&' => o.push_str("&amp;"),
            '<' => o.push_str("&lt;"),
            '>' => o.push_str("&gt;"),
            '"' => o.push_str("&quot;"),
            c => o.push(c),
        }
    }
    o
}

const STYLE: &str = "
body{font-family:sans-serif;margin:0 auto;max-width:1160px;padding:0 16px 40px;color:#222}
h1{margin:18px 0 4px}h2{margin:28px 0 6px;border-bottom:1px solid #ccc}
.meta{color:#555;font-size:14px}
.verdict{padding:8px 14px;border-radius:6px;margin:12px 0}
.pass{background:#e3f4e1;border:1px solid #6b6}.fail{background:#fbe4e2;border:1px solid #d66}
table{border-collapse:collapse;font-size:13px;margin:6px 0}
td,th{border:1px solid #ddd;padding:3px 8px;text-align:right}th{background:#f4f4f4}
td:first-child,th:first-child{text-align:left}
figure{margin:14px 0}figcaption{font-size:13px;color:#444;max-width:1100px}
.legend{font-size:12px;margin:2px 0 2px 80px}.legend span{margin-right:14px;white-space:nowrap}
.legend i{display:inline-block;width:14px;height:10px;margin-right:4px;vertical-align:middle}
nav a{margin-right:12px;font-size:14px}.note{font-size:13px;color:#444;max-width:1100px}
";

const SCRIPT: &str = "
(function () {
  var plots = document.querySelectorAll('div.plot');
  var ok = 0;
  plots.forEach(function (d) {
    var svg = d.querySelector('svg');
    var drawn = 0;
    if (svg) {
      var r = svg.getBoundingClientRect();
      if (r.width > 0 && r.height > 0) {
        svg.querySelectorAll('polyline, polygon, circle').forEach(function (el) {
          var b = el.getBBox();
          if (b.width > 0 || b.height > 0) { drawn++; }
        });
      }
    }
    d.setAttribute('data-drawn', String(drawn));
    if (drawn >= Number(d.getAttribute('data-series'))) { ok++; }
  });
  document.body.setAttribute('data-plots-drawn', String(ok));
})();
";

fn opt(v: Option<f64>, digits: usize) -> String {
    v.map_or("–".into(), |x| format!("{x:.digits$}"))
}

fn summary_table(s: &Summary) -> String {
    let st = &s.final_status;
    let c = &st.counters;
    let mut rows: Vec<(String, String)> = vec![
        (
            "log lines / frames".into(),
            format!("{} / {}", s.replay.lines, s.replay.frames),
        ),
        (
            "malformed lines".into(),
            s.replay.malformed_lines.to_string(),
        ),
        (
            "frames fed / gateway frames in the log".into(),
            format!("{} / {}", s.replay.fed, s.replay.own_skipped),
        ),
        (
            "log duration (s)".into(),
            format!("{:.1}", s.log_duration_s),
        ),
        (
            format!(
                "{} samples accepted",
                Sensor::ALL.map(Sensor::label).join(" / ")
            ),
            Sensor::ALL.map(|s| c.samples[s].to_string()).join(" / "),
        ),
        (
            "fusions / rejected by the gate".into(),
            format!("{} / {}", st.updates, st.rejected_innovations),
        ),
        (
            "reset sets sent / acknowledged / resends".into(),
            format!(
                "{} / {} / {}",
                s.resets.sets_sent, s.resets.sets_acked, s.resets.resends
            ),
        ),
        ("final phase".into(), st.phase.name().to_string()),
        ("engine sessions".into(), s.engine_sessions.to_string()),
    ];
    if let Some(sol) = &st.solution {
        rows.push((
            "final 1σ horizontal / vertical (m)".into(),
            format!(
                "{:.1} / {:.1}",
                sol.sigma_horizontal_m, sol.sigma_vertical_m
            ),
        ));
        rows.push((
            "final 1σ velocity (m/s), azimuth (arcmin)".into(),
            format!(
                "{:.3}, {:.2}",
                sol.sigma_velocity_mps, sol.sigma_attitude_arcmin[2]
            ),
        ));
    }
    for (aid, n) in &s.nis {
        if n.samples > 0 {
            rows.push((
                format!("NIS {aid}: mean / max ({} fusions)", n.samples),
                format!("{} / {}", opt(n.mean, 2), opt(n.max, 1)),
            ));
        }
    }
    if let Some(t) = &s.truth {
        rows.push((
            "true horizontal error max / rms / final (m)".into(),
            format!(
                "{} / {} / {}",
                opt(t.horizontal_error_m.max, 1),
                opt(t.horizontal_error_m.rms, 1),
                opt(t.horizontal_error_m.last, 1)
            ),
        ));
        rows.push((
            "NEES horizontal (4 dof) mean / max".into(),
            format!(
                "{} / {}",
                opt(t.nees_horizontal.mean, 2),
                opt(t.nees_horizontal.max, 1)
            ),
        ));
    }
    let mut h = String::from("<table>");
    for (k, v) in rows {
        let _ = write!(h, "<tr><td>{}</td><td>{}</td></tr>", esc(&k), esc(&v));
    }
    h.push_str("</table>");
    h
}

pub fn sources_table(s: &Summary) -> String {
    let mut h = String::from(
        "<table><tr><th>source</th><th>cycles</th><th>rate (Hz)</th><th>max gap (s)</th>\
         <th>missed cycles</th><th>incomplete cycles</th></tr>",
    );
    for (k, f) in &s.sources {
        let _ = write!(
            h,
            "<tr><td>{k}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td></tr>",
            f.cycles,
            opt(f.rate_hz, 2),
            opt(f.max_gap_s, 3),
            f.missed_cycles,
            f.incomplete_cycles
        );
    }
    h.push_str("</table>");
    h
}

pub fn page(s: &Summary, sections: &[Section]) -> Result<String> {
    let mut h = String::with_capacity(1 << 20);
    let _ = write!(
        h,
        "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">\
         <meta name=\"viewport\" content=\"width=device-width\">\
         <title>adins report: {}</title><style>{STYLE}</style></head>\n<body>\n",
        esc(&s.log)
    );
    let _ = writeln!(
        h,
        "<h1>adins report</h1><p class=\"meta\">log <b>{}</b> · configuration {} · truth {} · \
         adins {}</p>",
        esc(&s.log),
        esc(&s.config),
        esc(s.truth.as_ref().map_or("none", |t| t.file.as_str())),
        s.adins_version
    );
    let (cls, word) = if s.verdict.pass {
        ("pass", "PASS")
    } else {
        ("fail", "FAIL")
    };
    let _ = write!(
        h,
        "<div class=\"verdict {cls}\" id=\"verdict\"><b>{word}</b><ul>"
    );
    for c in &s.checks {
        let v = match (c.value, c.limit) {
            (Some(v), Some(l)) => {
                format!(
                    " ({}, must be {} {})",
                    crate::review::plot::num(v),
                    c.sense,
                    crate::review::plot::num(l)
                )
            }
            (Some(v), None) => format!(" ({})", crate::review::plot::num(v)),
            _ => String::new(),
        };
        let _ = write!(
            h,
            "<li>{} <b>{}</b>: {}{}</li>",
            if c.passed { "✔" } else { "✘" },
            esc(&c.name),
            esc(&c.detail),
            esc(&v)
        );
    }
    h.push_str("</ul></div>\n<nav>");
    for sec in sections {
        let _ = write!(h, "<a href=\"#{}\">{}</a>", sec.id, esc(sec.title));
    }
    h.push_str("</nav>\n<h2 id=\"summary\">Summary</h2>");
    h.push_str(&summary_table(s));
    for sec in sections {
        let _ = write!(h, "\n<h2 id=\"{}\">{}</h2>", sec.id, esc(sec.title));
        if !sec.intro.is_empty() {
            let _ = write!(h, "<p class=\"note\">{}</p>", esc(&sec.intro));
        }
        for f in &sec.figures {
            let svg = f.plot.svg()?;
            let _ = write!(
                h,
                "\n<figure><div class=\"plot\" data-plot=\"{}\" data-series=\"{}\">{svg}</div>\
                 <div class=\"legend\">",
                esc(&f.plot.id),
                f.plot.data_series()
            );
            for it in &f.plot.items {
                if it.name().is_empty() || !it.has_data() {
                    continue;
                }
                let c = it.color();
                let _ = write!(
                    h,
                    "<span><i style=\"background:rgb({},{},{})\"></i>{}</span>",
                    c.0,
                    c.1,
                    c.2,
                    esc(it.name())
                );
            }
            let _ = write!(
                h,
                "</div><figcaption>{}</figcaption></figure>",
                esc(&f.caption)
            );
        }
        h.push_str(&sec.html);
    }
    let _ = write!(h, "\n<script>{SCRIPT}</script>\n</body></html>\n");
    Ok(h)
}
