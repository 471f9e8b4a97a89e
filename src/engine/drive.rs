//! The one way to drive the engine. The daemon, replay, the in-process flight and the test
//! harness all feed it through these functions, so "a replay does what the daemon did" rests on
//! one loop, not on copies kept alike:
//!
//! - every input — a received frame, one of the gateway's own frames seen in a log, a timeout,
//!   the start and the end — is followed by draining the engine's frames and events into the
//!   driver's [`Sink`], in the order the engine produced them;
//! - a driver's clock becomes the engine's receive clock through [`rx_time`] (truncated to the
//!   microsecond, as candump and the daemon's record keep it);
//! - a frame on one of the gateway's own IDs in a log ([`Fed::Own`]) is its output, not its
//!   input: its time moves the clock, the frame is not fed back.

use super::time::RxTime;
use super::{Engine, Event};
use crate::can::candump::Timestamp;
use crate::can::frame::Frame;

/// Where the engine's frames and events go.
pub trait Sink {
    /// Why the driver stops (a write error); `Infallible` for drivers that never do.
    type Error;
    /// A frame the engine sends, stamped with the receive time of the input that caused it.
    fn transmit(&mut self, t: RxTime, frame: &Frame) -> Result<(), Self::Error>;
    /// Something the engine did; after the frames of the same input.
    fn event(&mut self, _e: Event) -> Result<(), Self::Error> {
        Ok(())
    }
}

/// What became of a frame given to [`frame`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Fed {
    /// Handed to the engine as received.
    Received,
    /// One of the gateway's own frames (a log's record of what it sent): only its time was
    /// used.
    Own,
}

/// Whether [`frame`] holds back the gateway's own frames.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum OwnFrames {
    /// A log of the bus holds what the gateway sent: those frames are its output.
    Skip,
    /// A live bus: a frame on the gateway's IDs is another node's, for the engine to count.
    Feed,
}

/// A driver's clock reading (s) as the engine's receive time: truncated to the microsecond,
/// the resolution of candump `-L` and of the daemon's record, so a replay of either log gives
/// the engine the times the live engine saw.
pub fn rx_time(t: f64) -> RxTime {
    RxTime(Timestamp::from_secs_f64(t).as_secs_f64())
}

/// Everything the engine has to send and to tell, into `sink`.
pub fn drain<S: Sink>(engine: &mut Engine, sink: &mut S) -> Result<(), S::Error> {
    while let Some((t, f)) = engine.poll_transmit() {
        sink.transmit(t, &f)?;
    }
    while let Some(e) = engine.poll_event() {
        sink.event(e)?;
    }
    Ok(())
}

/// The driver starts at `now`.
pub fn start<S: Sink>(engine: &mut Engine, now: RxTime, sink: &mut S) -> Result<(), S::Error> {
    engine.start(now);
    drain(engine, sink)
}

/// A frame read at `t`.
pub fn frame<S: Sink>(
    engine: &mut Engine,
    t: RxTime,
    frame: &Frame,
    own: OwnFrames,
    sink: &mut S,
) -> Result<Fed, S::Error> {
    let fed = if own == OwnFrames::Skip && engine.is_own(frame) {
        engine.handle_timeout(t);
        Fed::Own
    } else {
        engine.on_frame(t, frame);
        Fed::Received
    };
    drain(engine, sink)?;
    Ok(fed)
}

/// The driver's clock reached `now` with no frame.
pub fn timeout<S: Sink>(engine: &mut Engine, now: RxTime, sink: &mut S) -> Result<(), S::Error> {
    engine.handle_timeout(now);
    drain(engine, sink)
}

/// The driver stops at `now`: the engine's last frames.
pub fn finish<S: Sink>(engine: &mut Engine, now: RxTime, sink: &mut S) -> Result<(), S::Error> {
    engine.finish(now);
    drain(engine, sink)
}
