//! The rig's real-time loop: the simulated devices' frames onto their buses, paced to wall time
//! (N× faster with time tags carrying virtual time), and the gateway's commands from its
//! transmit bus back into the simulated INS. Stopped by the end of the scenario, a duration,
//! or a [`Control::Stop`]; then it listens a little longer (`linger`) for the last commands.
//!
//! Its interfaces are [`Link`]s, as the daemon's: a bus that goes down or away costs the frames
//! sent meanwhile (counted as send errors), and the link comes back with the interface
//! (checked every 200 ms). [`serve`] opens SocketCAN interfaces; [`serve_links`] takes links
//! its caller made (a test's fake bus, [`super::fake`]).

use super::control::{Control, ControlRx};
use super::link::Link;
use super::link_socket::{KernelSocket, Recv};
use super::socket::{self, LinkOptions};
use crate::rig::Rig;
use crate::wire::{PerSensor, Sensor};
use anyhow::{Context as _, Result};
use std::collections::BTreeMap;
use std::time::Duration;
use tokio::time::Instant;

/// Retry period of a failed interface (the daemon's).
const CHECK: Duration = Duration::from_millis(200);

/// Where each device sends and where the gateway's commands come from.
#[derive(Debug, Clone)]
pub struct RigBuses {
    /// Each sensor's device's bus (`bus.<sensor>`).
    pub devices: PerSensor<String>,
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

/// The rig's interfaces: a send-only link per device bus, and a receiving link of its own on
/// the gateway's transmit bus (which hears the rig's device frames too when they share it, as
/// any other node on the bus would).
pub struct RigLinks {
    pub devices: Vec<Link>,
    pub commands: Link,
}

impl RigLinks {
    /// Opens SocketCAN sockets on `buses`.
    pub fn open(buses: &RigBuses) -> Result<Self> {
        let mut devices: Vec<Link> = Vec::new();
        for name in buses.devices.values() {
            if !devices.iter().any(|l| l.name == *name) {
                let opts = LinkOptions {
                    receive: false,
                    rcvbuf: None,
                };
                let s =
                    KernelSocket::open(name, opts).with_context(|| format!("opening {name}"))?;
                devices.push(Link::new(Box::new(s), false, true)?);
            }
        }
        let s = KernelSocket::open(&buses.commands, LinkOptions::default())
            .with_context(|| format!("opening {}", buses.commands))?;
        Ok(RigLinks {
            devices,
            commands: Link::new(Box::new(s), true, false)?,
        })
    }

    /// Working links are checked for a failure, failed ones for being back (as the daemon
    /// does every 200 ms).
    fn check(&mut self) {
        for l in self.devices.iter_mut().chain([&mut self.commands]) {
            if let Some(e) = l.pending_failure() {
                l.failed(&e, CHECK.as_millis());
            }
            l.try_recover();
        }
    }
}

fn take(rig: &mut Rig, n: &mut RigDriverCounts, link: &mut Link, r: Recv) {
    match r {
        Ok(Ok(rx)) => {
            n.frames_received += 1;
            rig.on_frame(&rx.frame);
        }
        Ok(Err(_)) => n.receive_errors += 1,
        Err(e) => {
            n.receive_errors += 1;
            link.failed(&e, CHECK.as_millis());
        }
    }
}

/// Flies the rig on the buses until the end, `drive.duration`, or a stop from `control`.
pub async fn serve(
    rig: &mut Rig,
    buses: &RigBuses,
    drive: &RigDrive,
    control: ControlRx,
) -> Result<RigDriverCounts> {
    let links = RigLinks::open(buses)?;
    serve_links(rig, links, buses, drive, control).await
}

/// [`serve`] on links already made; `buses` names the link each device sends on.
pub async fn serve_links(
    rig: &mut Rig,
    mut links: RigLinks,
    buses: &RigBuses,
    drive: &RigDrive,
    mut control: ControlRx,
) -> Result<RigDriverCounts> {
    for s in Sensor::ALL {
        let bus = &buses.devices[s];
        if !links.devices.iter().any(|l| l.name == *bus) {
            anyhow::bail!("no link for bus {bus}");
        }
    }
    let mut n = RigDriverCounts::default();
    let start = Instant::now();
    let mut next_check = start + CHECK;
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
                        _ = tokio::time::sleep_until(due) => break,
                        r = links.commands.recv() => take(rig, &mut n, &mut links.commands, r),
                        c = control.recv() => stop = is_stop(c),
                    }
                }
            }
            let name = buses.devices[dev].as_str();
            let Some(link) = links.devices.iter_mut().find(|l| l.name == name) else {
                unreachable!("every device bus has a link (checked above)");
            };
            let error = match link.send(&frame).await {
                Some(Ok(())) => None,
                Some(Err(e)) => {
                    if socket::is_link_down(&e) {
                        link.failed(&e, CHECK.as_millis());
                    }
                    Some(e.to_string())
                }
                None => {
                    link.stats.counters.send_dropped += 1;
                    Some("no socket: the interface went away".to_string())
                }
            };
            match error {
                None => *n.frames_sent.entry(name.to_string()).or_default() += 1,
                Some(e) => {
                    n.send_errors += 1;
                    if n.send_errors < 10 || n.send_errors.is_power_of_two() {
                        tracing::warn!(iface = name, error = %e, count = n.send_errors, "send failed");
                    }
                }
            }
        }
        if Instant::now() >= next_check {
            links.check();
            next_check = Instant::now() + CHECK;
        }
        // Take the commands already queued before stepping the physics on.
        while let Ok(r) = links.commands.socket.try_recv() {
            take(rig, &mut n, &mut links.commands, Ok(r));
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
            r = links.commands.recv() => take(rig, &mut n, &mut links.commands, r),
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
