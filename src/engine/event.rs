//! What the engine tells its driver happened, so a driver reacts to the engine's own account
//! instead of diffing its counters: a sample taken (the daemon stamps each sensor's last sample
//! from it), a phase change (logged), a reset set sent. Drained with
//! [`Engine::poll_event`](super::Engine::poll_event), as frames are with `poll_transmit`.

use super::phase::Phase;
use super::time::RxTime;
use crate::wire::Sensor;
use std::collections::VecDeque;

#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Event {
    /// A sensor's sample was accepted (an INS cycle, an air-data or a flux-valve sample), in
    /// the frame received at `rx`.
    Sample { sensor: Sensor, rx: RxTime },
    /// The engine's phase changed.
    Phase { from: Phase, to: Phase },
    /// A reset set went out (first send, resend or probe) with sequence `seq`.
    Command { seq: u16 },
}

/// Events one input may cause, at most, with room to spare: a driver that drains after every
/// input never loses one.
pub const CAPACITY: usize = 64;

/// A bounded queue: allocated once, the oldest event dropped (and counted) when full.
#[derive(Debug, Clone)]
pub struct Events {
    q: VecDeque<Event>,
    pub dropped: u64,
}

impl Events {
    pub fn new() -> Self {
        Self {
            q: VecDeque::with_capacity(CAPACITY),
            dropped: 0,
        }
    }

    pub fn push(&mut self, e: Event) {
        if self.q.len() >= CAPACITY {
            self.q.pop_front();
            self.dropped += 1;
        }
        self.q.push_back(e);
    }

    pub fn pop(&mut self) -> Option<Event> {
        self.q.pop_front()
    }
}

impl Default for Events {
    fn default() -> Self {
        Self::new()
    }
}
