//! The daemon on `adins::driver::fake`'s in-memory bus: the setup the in-process daemon tests
//! share.
#![allow(dead_code)] // Each test binary uses its own subset of these helpers.

use adins::driver::daemon::ServeOptions;
use adins::driver::fake::FakeBus;
use adins::driver::link::Link;
use std::time::Duration;

/// `adins run`'s defaults: no files, 50 ms of receive grace.
pub fn serve_options() -> ServeOptions {
    ServeOptions {
        record: None,
        status_json: None,
        rx_grace: Duration::from_millis(50),
        metrics: None,
    }
}

/// The daemon's usual pair on `bus`: it receives on `can0` and sends on `can1`.
pub fn rx_and_tx(bus: &FakeBus) -> Vec<Link> {
    bus.add("can0");
    bus.add("can1");
    vec![
        bus.link("can0", true, false).unwrap(),
        bus.link("can1", false, true).unwrap(),
    ]
}
