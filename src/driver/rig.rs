//! The rig's real-time loop: the simulated devices' frames onto their buses, paced to wall time
//! (N× faster with time tags carrying virtual time), and the gateway's commands from its
//! transmit bus back into the simulated INS. Stopped by the end of the scenario, a duration,
//! or a [`Control::Stop`]; then it listens a little longer (`linger`) for the last commands.

use super::control::{Control, ControlRx};
use super::socket::{CanLink, LinkOptions, RawFrameError, Received};
use crate::rig::{Device, Rig};
use anyhow::{Context as _, Result};
use std::collections::BTreeMap;
use std::time::{Duration, Instant};

/// Where each device sends and where the gateway's commands come from.
#[derive(Debug, Clone)]
pub struct RigBuses {
    pub ins: String,
    pub adc: String,
    pub flux_valve: String,
    /// The gateway's transmit bus.
    pub commands: String,
}

#[derive(Debug, Clone)]
pub struct RigDrive {
    /// Speed-up over real time (1 = real time); 0 = as fast as the bus takes it.
    pub speed: f64,
    /// Stop after this much virtual time (s).
    pub duration: Option<f64>,
    /// Seconds to keep listening after the last frame.
    pub linger: f64,
}

#[derive(Debug, Default, Clone, serde::Serialize)]
pub struct RigDriverCounts {
    pub frames_sent: BTreeMap<String, u64>,
    pub send_errors: u64,
    pub frames_received: u64,
    pub receive_errors: u64,
    pub wall_s: f64,
    pub virtual_s: f64,
    /// Stopped by a control message (signal) before the end.
    pub stopped: bool,
}

type Recv = std::io::Result<Result<Received, RawFrameError>>;

fn take(rig: &mut Rig, n: &mut RigDriverCounts, r: Recv) {
    match r {
        Ok(Ok(rx)) => {
            n.frames_received += 1;
            rig.on_frame(&rx.frame);
        }
        _ => n.receive_errors += 1,
    }
}

/// Flies the rig on the buses until the end, `drive.duration`, or a stop from `control`.
pub async fn serve(
    rig: &mut Rig,
    buses: &RigBuses,
    drive: &RigDrive,
    mut control: ControlRx,
) -> Result<RigDriverCounts> {
    let mut links: BTreeMap<String, CanLink> = BTreeMap::new();
    for name in [&buses.ins, &buses.adc, &buses.flux_valve] {
        if !links.contains_key(name.as_str()) {
            let opts = LinkOptions {
                receive: false,
                rcvbuf: None,
            };
            let l = CanLink::open(name, opts).with_context(|| format!("opening {name}"))?;
            links.insert(name.clone(), l);
        }
    }
    let rx = CanLink::open(&buses.commands, LinkOptions::default())
        .with_context(|| format!("opening {}", buses.commands))?;
    let device_bus = |d: Device| match d {
        Device::Ins => buses.ins.as_str(),
        Device::Adc => buses.adc.as_str(),
        Device::FluxValve => buses.flux_valve.as_str(),
    };
    let mut n = RigDriverCounts::default();
    let start = Instant::now();
    let end_t = drive.duration.unwrap_or(f64::INFINITY);
    let mut stop = false;
    while !stop {
        // Publish everything due, paced to wall time.
        while let Some((t, dev, frame)) = rig.poll_transmit_device() {
            if drive.speed > 0.0 {
                let due = start + Duration::from_secs_f64(t / drive.speed);
                // Commands keep arriving while the devices wait for their next instant.
                while due > Instant::now() && !stop {
                    tokio::select! {
                        _ = tokio::time::sleep_until(due.into()) => break,
                        r = rx.recv() => take(rig, &mut n, r),
                        c = control.recv() => stop = is_stop(c),
                    }
                }
            }
            let name = device_bus(dev);
            match links[name].send(&frame).await {
                Ok(()) => *n.frames_sent.entry(name.to_string()).or_default() += 1,
                Err(e) => {
                    n.send_errors += 1;
                    if n.send_errors < 10 || n.send_errors.is_power_of_two() {
                        tracing::warn!(iface = name, error = %e, count = n.send_errors, "send failed");
                    }
                }
            }
        }
        // Take the commands already queued before stepping the physics on.
        while let Ok(r) = rx.try_recv() {
            take(rig, &mut n, Ok(r));
        }
        match control.try_recv() {
            Ok(c) => stop |= is_stop(Some(c)),
            Err(tokio::sync::mpsc::error::TryRecvError::Disconnected) => stop = true,
            Err(tokio::sync::mpsc::error::TryRecvError::Empty) => {}
        }
        if stop {
            n.stopped = true;
            tracing::info!(t = rig.t(), "stopping");
        }
        if drive.speed == 0.0 {
            // Flat out: nothing else would let the signal task run.
            tokio::task::yield_now().await;
        }
        if !stop && (rig.t() >= end_t || !rig.step()) {
            stop = true;
        }
    }
    let linger = tokio::time::sleep(Duration::from_secs_f64(drive.linger.max(0.0)));
    tokio::pin!(linger);
    loop {
        tokio::select! {
            _ = &mut linger => break,
            r = rx.recv() => take(rig, &mut n, r),
        }
    }
    n.wall_s = start.elapsed().as_secs_f64();
    n.virtual_s = rig.t();
    Ok(n)
}

/// Any message but a reopen stops the rig (it has no files to reopen).
fn is_stop(c: Option<Control>) -> bool {
    !matches!(c, Some(Control::Reopen))
}
