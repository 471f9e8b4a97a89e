//! What the engine reports: frame and sample counters, source health, and the status snapshot
//! that drivers write as JSON (and that metrics and `adins top` read).

use super::phase::Phase;
use super::resets::ResetCounters;
use crate::nav::filter::FusionStatus;
use crate::wire::{PerSensor, Sensor};
use serde::ser::{SerializeStruct, Serializer};
use std::collections::BTreeMap;

/// Why frames were not used, and what was done with the rest. Every received frame lands in
/// exactly one of the `frames_*` counters.
///
/// Serialised with each sensor's counters under its own names (`ins_cycles`, `adc_rejected`,
/// `fv_samples` …, [`crate::wire::sensor::SensorInfo`]), where the status JSON has always had
/// them.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Counters {
    pub frames_in: u64,
    pub frames_used: u64,
    pub frames_unknown_id: u64,
    pub frames_error: u64,
    pub frames_remote: u64,
    pub frames_malformed: u64,
    /// Frames on an ID the gateway itself sends: another node on the gateway's IDs.
    pub frames_id_conflict: u64,
    /// CAN FD frames on a classic message's ID.
    pub frames_fd_mismatch: u64,
    pub frames_unmapped: u64,
    pub frames_orphan: u64,
    /// A message repeated within its source's open cycle (the first copy is kept).
    pub frames_duplicate: u64,
    pub parity_words: u64,
    pub unusable_words: u64,
    /// Samples accepted per sensor (an INS sample is a cycle).
    pub samples: PerSensor<u64>,
    /// Completed cycles refused for an unusable word a sample needs, per sensor.
    pub rejected: PerSensor<u64>,
    pub out_of_order: u64,
    pub range_rejected: u64,
    pub incomplete_cycles: u64,
    pub frames_out: u64,
    pub outbox_overflow: u64,
    /// Values clamped to their signal's range in the frames the gateway sent.
    pub outputs_saturated: u64,
    /// Time-tag rollovers unwrapped.
    pub tag_wraps: u64,
    /// INS time base went back and the engine started over (INS restart, tag wrap).
    pub restarts: u64,
}

impl Counters {
    /// The sum of the per-reason frame counters; equals `frames_in`.
    pub fn frames_accounted(&self) -> u64 {
        self.frames_used
            + self.frames_unknown_id
            + self.frames_error
            + self.frames_remote
            + self.frames_malformed
            + self.frames_id_conflict
            + self.frames_fd_mismatch
            + self.frames_unmapped
            + self.frames_orphan
            + self.frames_duplicate
    }
}

impl serde::Serialize for Counters {
    fn serialize<S: Serializer>(&self, ser: S) -> Result<S::Ok, S::Error> {
        let mut st = ser.serialize_struct("Counters", 20 + 2 * Sensor::N)?;
        for (k, v) in [
            ("frames_in", self.frames_in),
            ("frames_used", self.frames_used),
            ("frames_unknown_id", self.frames_unknown_id),
            ("frames_error", self.frames_error),
            ("frames_remote", self.frames_remote),
            ("frames_malformed", self.frames_malformed),
            ("frames_id_conflict", self.frames_id_conflict),
            ("frames_fd_mismatch", self.frames_fd_mismatch),
            ("frames_unmapped", self.frames_unmapped),
            ("frames_orphan", self.frames_orphan),
            ("frames_duplicate", self.frames_duplicate),
            ("parity_words", self.parity_words),
            ("unusable_words", self.unusable_words),
        ] {
            st.serialize_field(k, &v)?;
        }
        for s in Sensor::ALL {
            st.serialize_field(s.info().samples, &self.samples[s])?;
            st.serialize_field(s.info().rejected, &self.rejected[s])?;
        }
        for (k, v) in [
            ("out_of_order", self.out_of_order),
            ("range_rejected", self.range_rejected),
            ("incomplete_cycles", self.incomplete_cycles),
            ("frames_out", self.frames_out),
            ("outbox_overflow", self.outbox_overflow),
            ("outputs_saturated", self.outputs_saturated),
            ("tag_wraps", self.tag_wraps),
            ("restarts", self.restarts),
        ] {
            st.serialize_field(k, &v)?;
        }
        st.end()
    }
}

/// Source health: whether each sensor is alive, and the time of its last sample (source clock)
/// and of the last INS cycle's reception (receive clock).
///
/// Serialised as `<short>_ok` per sensor, then `last_<short>_t`, then `last_ins_rx`, the names
/// the status JSON has always had.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Health {
    pub ok: PerSensor<bool>,
    pub last_t: PerSensor<Option<f64>>,
    pub last_ins_rx: Option<f64>,
}

impl serde::Serialize for Health {
    fn serialize<S: Serializer>(&self, ser: S) -> Result<S::Ok, S::Error> {
        let mut st = ser.serialize_struct("Health", 2 * Sensor::N + 1)?;
        for s in Sensor::ALL {
            st.serialize_field(s.info().ok, &self.ok[s])?;
        }
        for s in Sensor::ALL {
            st.serialize_field(s.info().last_t, &self.last_t[s])?;
        }
        st.serialize_field("last_ins_rx", &self.last_ins_rx)?;
        st.end()
    }
}

/// The corrected navigation solution and its uncertainty, for status JSON and metrics.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Solution {
    pub lat_deg: f64,
    pub lon_deg: f64,
    pub alt_m: f64,
    /// Velocity east, north, up (m/s).
    pub vel_enu_mps: [f64; 3],
    pub heading_deg: f64,
    /// Estimated wind east, north (m/s).
    pub wind_en_mps: [f64; 2],
    pub sigma_horizontal_m: f64,
    pub sigma_vertical_m: f64,
    pub sigma_velocity_mps: f64,
    /// 1σ of the platform misalignment east, north, up (arcmin).
    pub sigma_attitude_arcmin: [f64; 3],
    /// 1σ of the residual gyro drift x, y, z (°/h).
    pub sigma_drift_deg_h: [f64; 3],
}

/// A snapshot for logs, status JSON and metrics.
#[derive(Debug, Clone, serde::Serialize)]
pub struct Status {
    /// Source time of the last INS cycle (s).
    pub t: f64,
    /// Receive time of the last event the engine handled (s).
    pub rx_t: f64,
    pub phase: Phase,
    pub counters: Counters,
    pub health: Health,
    pub resets: ResetCounters,
    pub ins_not_acking: bool,
    pub last_ack: Option<u16>,
    pub updates: u64,
    pub rejected_innovations: u64,
    /// The last fusion of each measurement (innovation, its variance, test ratio, rejected).
    pub fusion: BTreeMap<&'static str, FusionStatus>,
    /// None before the first INS cycle.
    pub solution: Option<Solution>,
}

#[cfg(test)]
mod tests {
    use super::*;

    fn keys<T: serde::Serialize>(t: &T) -> Vec<String> {
        match serde_json::to_value(t).unwrap() {
            serde_json::Value::Object(m) => m.keys().cloned().collect(),
            v => panic!("not an object: {v}"),
        }
    }

    /// The status JSON's names, written out as dashboards, `top`, the report and scripts
    /// read them: the sensor list must keep giving these, in this order.
    #[test]
    fn the_status_json_keeps_its_names_and_their_order() {
        let mut c = keys(&Counters::default());
        let mut want: Vec<&str> = vec![
            "frames_in",
            "frames_used",
            "frames_unknown_id",
            "frames_error",
            "frames_remote",
            "frames_malformed",
            "frames_id_conflict",
            "frames_fd_mismatch",
            "frames_unmapped",
            "frames_orphan",
            "frames_duplicate",
            "parity_words",
            "unusable_words",
            "ins_cycles",
            "ins_rejected",
            "adc_samples",
            "adc_rejected",
            "fv_samples",
            "fv_rejected",
            "out_of_order",
            "range_rejected",
            "incomplete_cycles",
            "frames_out",
            "outbox_overflow",
            "outputs_saturated",
            "tag_wraps",
            "restarts",
        ];
        // serde_json's map is sorted: compare as sets, and the order through the text.
        let text = serde_json::to_string(&Counters::default()).unwrap();
        let at: Vec<usize> = want
            .iter()
            .map(|k| text.find(&format!("\"{k}\"")).expect(k))
            .collect();
        assert!(at.windows(2).all(|w| w[0] < w[1]), "order changed: {text}");
        c.sort();
        want.sort();
        assert_eq!(c, want);
        let h = serde_json::to_string(&Health::default()).unwrap();
        assert_eq!(
            h,
            "{\"ins_ok\":false,\"adc_ok\":false,\"fv_ok\":false,\"last_ins_t\":null,\
             \"last_adc_t\":null,\"last_fv_t\":null,\"last_ins_rx\":null}"
        );
    }
}
