//! The sensor sources, each in its own place: which fields its cycle carries, what makes a
//! sample plausible, how its times are checked, and its health. The engine assembles a cycle
//! ([`super::assembly`]) and hands the field values to the source, which either gives a sample
//! for the navigator or a reason to reject it.

pub mod air_data;
pub mod flux_valve;
pub mod ins;

use super::time::SourceTime;

/// Plausibility bounds shared by the sources: outside them a sample is rejected, not fused.
pub const MAX_SPEED: f64 = 1_500.0;
pub const ALT_RANGE: (f64, f64) = (-1_000.0, 40_000.0);
pub const MAX_SPECIFIC_FORCE: f64 = 200.0;

/// Why a source did not take a completed cycle. The engine counts each reason.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Rejection {
    /// A field it needs came in a word with bad parity, a wrong label or a non-normal SSM.
    Unusable,
    /// A value outside its plausible range, or a time tag too far ahead.
    Range,
    /// A sample time not after the last one.
    OutOfOrder,
}

/// The aiding sources' common time check: in order, and not far ahead of the INS.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct SampleClock {
    pub last: Option<SourceTime>,
}

/// How far an air-data or flux-valve tag may run ahead of the last INS cycle (s of source time):
/// further is a corrupted tag, which taken as is would make every later sample of that source
/// "out of order". The margin allows for buses read unevenly by a rig faster than real time.
pub const MAX_AIDING_AHEAD: f64 = 10.0;

impl SampleClock {
    /// Checks a sample time against the last one and the INS's (`ins_last` while the INS is
    /// alive); takes it as the new last time if good.
    pub fn take(&mut self, t: SourceTime, ins_last: Option<SourceTime>) -> Result<(), Rejection> {
        if ins_last.is_some_and(|l| t > l + MAX_AIDING_AHEAD) {
            return Err(Rejection::Range);
        }
        if self.last.is_some_and(|l| t <= l) {
            return Err(Rejection::OutOfOrder);
        }
        self.last = Some(t);
        Ok(())
    }
}
