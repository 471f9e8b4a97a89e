//! The engine's timers: every deadline has a name and a place in one of two small tables, one
//! per clock (see [`super::time`]).
//!
//! - [`RxTimer`]s are what a driver must wake up for: [`Engine::poll_timeout`] gives the
//!   earliest, [`Engine::handle_timeout`] handles the expired ones, each at its own deadline, so
//!   the result does not depend on how late the driver woke.
//! - [`SourceTimer`]s expire as INS cycles move the source clock on; they are handled inside
//!   [`Engine::on_frame`], after the cycle's navigation and health, in a fixed order (reset
//!   acknowledgement, then outputs). The aiding sources' health is not a timer: it is judged
//!   at each INS cycle from the age of their last sample.
//!
//! [`Engine::poll_timeout`]: super::Engine::poll_timeout
//! [`Engine::handle_timeout`]: super::Engine::handle_timeout
//! [`Engine::on_frame`]: super::Engine::on_frame

use crate::wire::Output;
use std::marker::PhantomData;

/// Deadlines on the receive clock.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum RxTimer {
    /// No INS cycle for the INS source's `timeout_s`: the INS is reported silent.
    InsSilence = 0,
    /// The status heartbeat while no INS cycle moves the source clock (before the first one,
    /// and while the INS is silent).
    SilentStatus = 1,
}

/// Deadlines on the source clock.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SourceTimer {
    /// The reset set in flight is not acknowledged: send it again.
    AckTimeout,
    /// The INS is reported not acknowledging: probe it with the set in flight.
    Probe,
    /// Each output's rate.
    Output(Output),
}

pub trait TimerName: Copy + 'static {
    const ALL: &'static [Self];
    fn index(self) -> usize;
}

impl TimerName for RxTimer {
    const ALL: &'static [Self] = &[RxTimer::InsSilence, RxTimer::SilentStatus];
    fn index(self) -> usize {
        self as usize
    }
}

impl TimerName for SourceTimer {
    const ALL: &'static [Self] = &{
        let mut all = [SourceTimer::AckTimeout; 2 + Output::N];
        all[1] = SourceTimer::Probe;
        let mut i = 0;
        while i < Output::N {
            all[2 + i] = SourceTimer::Output(Output::ALL[i]);
            i += 1;
        }
        all
    };
    fn index(self) -> usize {
        match self {
            SourceTimer::AckTimeout => 0,
            SourceTimer::Probe => 1,
            SourceTimer::Output(o) => 2 + o as usize,
        }
    }
}

/// One deadline (or none) per timer of `K`, on the clock `T`.
#[derive(Debug, Clone)]
pub struct Timers<K, T, const N: usize> {
    at: [Option<T>; N],
    _names: PhantomData<K>,
}

pub type RxTimers = Timers<RxTimer, super::time::RxTime, 2>;
pub type SourceTimers = Timers<SourceTimer, super::time::SourceTime, { 2 + Output::N }>;

impl<K: TimerName, T: Copy + PartialOrd + std::ops::Add<f64, Output = T>, const N: usize>
    Timers<K, T, N>
{
    pub fn new() -> Self {
        debug_assert_eq!(K::ALL.len(), N);
        Self {
            at: [None; N],
            _names: PhantomData,
        }
    }

    pub fn set(&mut self, k: K, at: T) {
        self.at[k.index()] = Some(at);
    }

    pub fn stop(&mut self, k: K) {
        self.at[k.index()] = None;
    }

    pub fn get(&self, k: K) -> Option<T> {
        self.at[k.index()]
    }

    /// Armed and due at `now`.
    pub fn expired(&self, k: K, now: T) -> bool {
        self.get(k).is_some_and(|d| d <= now)
    }

    /// The earliest armed timer and its deadline (the first in table order among equals).
    pub fn next(&self) -> Option<(K, T)> {
        let mut best: Option<(K, T)> = None;
        for &k in K::ALL {
            if let Some(d) = self.get(k)
                && best.is_none_or(|(_, b)| d < b)
            {
                best = Some((k, d));
            }
        }
        best
    }

    /// A periodic timer: true if due at `now`, and then re-armed one `period` after its
    /// deadline — or one period after `now` if it fell more than a period behind (an unarmed
    /// timer counts as infinitely far behind), so a stalled clock gives one late firing, not a
    /// burst.
    pub fn periodic(&mut self, k: K, now: T, period: f64) -> bool
    where
        T: std::ops::Sub<Output = f64>,
    {
        match self.get(k) {
            Some(d) if d > now => false,
            Some(d) if now - d <= period => {
                self.set(k, d + period);
                true
            }
            _ => {
                self.set(k, now + period);
                true
            }
        }
    }
}

impl<K: TimerName, T: Copy + PartialOrd + std::ops::Add<f64, Output = T>, const N: usize> Default
    for Timers<K, T, N>
{
    fn default() -> Self {
        Self::new()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::engine::time::{RxTime, SourceTime};

    #[test]
    fn next_is_the_earliest_and_ties_go_to_table_order() {
        let mut t = RxTimers::new();
        assert_eq!(t.next(), None);
        t.set(RxTimer::SilentStatus, RxTime(2.0));
        t.set(RxTimer::InsSilence, RxTime(3.0));
        assert_eq!(t.next(), Some((RxTimer::SilentStatus, RxTime(2.0))));
        t.set(RxTimer::InsSilence, RxTime(2.0));
        assert_eq!(t.next(), Some((RxTimer::InsSilence, RxTime(2.0))));
        t.stop(RxTimer::InsSilence);
        t.stop(RxTimer::SilentStatus);
        assert_eq!(t.next(), None);
    }

    #[test]
    fn periodic_keeps_its_phase_and_does_not_burst_after_a_stall() {
        let mut t = SourceTimers::new();
        let k = SourceTimer::Output(Output::Status);
        // Unarmed: fires at once, next one period later.
        assert!(t.periodic(k, SourceTime(10.02), 1.0));
        assert_eq!(t.get(k), Some(SourceTime(11.02)));
        assert!(!t.periodic(k, SourceTime(11.0), 1.0));
        // A little late: the phase is kept.
        assert!(t.periodic(k, SourceTime(11.04), 1.0));
        assert_eq!(t.get(k), Some(SourceTime(12.02)));
        // Five periods late: one firing, then one period from now.
        assert!(t.periodic(k, SourceTime(17.5), 1.0));
        assert_eq!(t.get(k), Some(SourceTime(18.5)));
        assert!(t.expired(k, SourceTime(18.5)) && !t.expired(k, SourceTime(18.4)));
    }
}
