//! What `adins sim` leaves in its directory: `summary.json`, `states.csv` and `smoothed.csv`
//! ([`states`], through the one state-table writer [`table`], which `adins replay`'s
//! [`engine_states`] uses too), and the plots ([`plots`]). [`bus_log`] is the flight's bus
//! traffic as a candump log (`--log`).

pub mod bus_log;
pub mod engine_states;
pub mod plots;
pub mod states;
pub mod table;

use crate::sim::experiment::Experiment;
use crate::sim::report::Summary;
use anyhow::{Context, Result};
use plots::Kind;
use std::path::Path;

/// Writes the flight's files into `dir` (each beside, then renamed into place).
pub fn write(dir: &Path, summary: &Summary, exp: &Experiment) -> Result<()> {
    let (main, pure, turns) = (&exp.main, &exp.pure, &exp.turn_intervals);
    std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
    let put = |name: &str, bytes: &[u8]| -> Result<()> {
        // Write beside, then rename: a reader never sees half a file.
        let tmp = dir.join(format!(".{name}.tmp"));
        std::fs::write(&tmp, bytes).with_context(|| format!("writing {}", tmp.display()))?;
        std::fs::rename(&tmp, dir.join(name))
            .with_context(|| format!("renaming into {}", dir.display()))
    };
    put(
        "summary.json",
        serde_json::to_string_pretty(summary)?.as_bytes(),
    )?;
    put("states.csv", &states::states_csv(main, pure)?)?;
    if let Some(sm) = &main.smoothed {
        put(
            "smoothed.csv",
            &states::smoothed_csv(sm.iter().map(|(s, t)| (s, Some(t))))?,
        )?;
    }
    put(
        "position_error.svg",
        plots::position_error(main, pure, turns)?.as_bytes(),
    )?;
    put(
        "attitude_sigma.svg",
        plots::sigma_history(main, turns, Kind::Attitude)?.as_bytes(),
    )?;
    put(
        "drift_sigma.svg",
        plots::sigma_history(main, turns, Kind::Drift)?.as_bytes(),
    )?;
    if let Some(mc) = &exp.monte_carlo {
        put(
            "nees.svg",
            plots::nees(mc, turns, main.duration_s)?.as_bytes(),
        )?;
    }
    Ok(())
}
