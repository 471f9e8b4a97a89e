//! The engine's phase (what the status frame reports) and the coarse azimuth alignment that
//! ends the `Align` phase.

/// Engine phase, as the status frame reports it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "SCREAMING_SNAKE_CASE")]
pub enum Phase {
    /// Nothing heard from the INS yet.
    Init = 0,
    /// INS alive, averaging the flux valve for the coarse azimuth alignment.
    Align = 1,
    /// Navigating, level attitude σ above 1′.
    NavCoarse = 2,
    /// Navigating, level attitude σ below 1′.
    NavFine = 3,
    /// Navigating without air data (timed out): the covariance grows.
    NoAirData = 4,
    /// The INS is silent, or not acknowledging resets.
    Fault = 5,
}

impl Phase {
    /// The name the status frame's value table and the logs use (`NAV_COARSE`).
    pub fn name(self) -> &'static str {
        match self {
            Phase::Init => "INIT",
            Phase::Align => "ALIGN",
            Phase::NavCoarse => "NAV_COARSE",
            Phase::NavFine => "NAV_FINE",
            Phase::NoAirData => "NO_AIR_DATA",
            Phase::Fault => "FAULT",
        }
    }

    /// The phase after an accepted INS cycle.
    pub fn after_ins_cycle(self, s: &Situation) -> Phase {
        if !s.aligned {
            // Before alignment, an INS that is (back) alive means aligning, whatever came before.
            return match self {
                Phase::Init | Phase::Fault => Phase::Align,
                p => p,
            };
        }
        if s.ins_not_acking {
            Phase::Fault
        } else if !s.adc_ok {
            Phase::NoAirData
        } else if s.level_sigma_below_1_arcmin {
            Phase::NavFine
        } else {
            Phase::NavCoarse
        }
    }
}

impl std::fmt::Display for Phase {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// What the phase machine looks at.
#[derive(Debug, Clone, Copy)]
pub struct Situation {
    pub aligned: bool,
    pub ins_not_acking: bool,
    pub adc_ok: bool,
    pub level_sigma_below_1_arcmin: bool,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn phases_follow_the_situation() {
        let s = |aligned, ins_not_acking, adc_ok, fine| Situation {
            aligned,
            ins_not_acking,
            adc_ok,
            level_sigma_below_1_arcmin: fine,
        };
        assert_eq!(
            Phase::Fault.after_ins_cycle(&s(false, false, true, false)),
            Phase::Align
        );
        assert_eq!(
            Phase::Align.after_ins_cycle(&s(true, true, true, true)),
            Phase::Fault
        );
        assert_eq!(
            Phase::NavFine.after_ins_cycle(&s(true, false, false, true)),
            Phase::NoAirData
        );
        assert_eq!(
            Phase::Fault.after_ins_cycle(&s(true, false, true, true)),
            Phase::NavFine
        );
        assert_eq!(Phase::NavCoarse.name(), "NAV_COARSE");
    }
}
