//! The one list of sensors the gateway reads. Everything per sensor — the configuration table
//! that maps its fields, its fields, its names in the status JSON, the metrics and `adins top`,
//! the engine's state and counters, the rig's device — is indexed by [`Sensor`] and iterated
//! over [`Sensor::ALL`], so a new sensor is a row in [`TABLE`] and its own parts (see
//! `docs/engine.md`, "Adding a sensor"), not a hunt through every list.

use super::fields::{self, FieldSpec};

/// A sensor the gateway reads (and the rig simulates).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Sensor {
    Ins = 0,
    Adc = 1,
    FluxValve = 2,
}

/// What names a sensor, everywhere it shows.
#[derive(Debug)]
pub struct SensorInfo {
    /// The configuration table of the source (`[ins]`, `[adc]`, `[flux_valve]`) and its rig
    /// bus key (`bus.ins` …).
    pub key: &'static str,
    /// The table that maps its fields (`ins.fields` …).
    pub fields_key: &'static str,
    /// The prefix of its names in the status JSON and the metrics (`adc_ok`, `last_fv_t`,
    /// `fv_samples`), kept as they were before sensors were a list.
    pub short: &'static str,
    /// For people: log lines, `adins top`, the report.
    pub label: &'static str,
    /// What its samples are called in the metrics' help ("INS cycles accepted.").
    pub noun: &'static str,
    /// Its names in the status JSON and metrics: accepted samples (an INS sample is a cycle),
    /// samples rejected for an unusable word, alive, time of its last sample.
    pub samples: &'static str,
    pub rejected: &'static str,
    pub ok: &'static str,
    pub last_t: &'static str,
    pub specs: &'static [FieldSpec],
}

/// The sensors, in [`Sensor`] order.
pub const TABLE: [SensorInfo; Sensor::N] = [
    SensorInfo {
        key: "ins",
        fields_key: "ins.fields",
        short: "ins",
        label: "INS",
        noun: "INS cycles",
        samples: "ins_cycles",
        rejected: "ins_rejected",
        ok: "ins_ok",
        last_t: "last_ins_t",
        specs: fields::INS,
    },
    SensorInfo {
        key: "adc",
        fields_key: "adc.fields",
        short: "adc",
        label: "ADC",
        noun: "Air data samples",
        samples: "adc_samples",
        rejected: "adc_rejected",
        ok: "adc_ok",
        last_t: "last_adc_t",
        specs: fields::ADC,
    },
    SensorInfo {
        key: "flux_valve",
        fields_key: "flux_valve.fields",
        short: "fv",
        label: "flux valve",
        noun: "Flux valve samples",
        samples: "fv_samples",
        rejected: "fv_rejected",
        ok: "fv_ok",
        last_t: "last_fv_t",
        specs: fields::FLUX_VALVE,
    },
];

impl Sensor {
    pub const N: usize = 3;
    pub const ALL: [Sensor; Sensor::N] = [Sensor::Ins, Sensor::Adc, Sensor::FluxValve];

    pub fn index(self) -> usize {
        self as usize
    }
    pub fn info(self) -> &'static SensorInfo {
        &TABLE[self as usize]
    }
    /// The source's configuration table (`ins`, `adc`, `flux_valve`).
    pub fn key(self) -> &'static str {
        self.info().key
    }
    /// The prefix of its status and metric names (`ins`, `adc`, `fv`).
    pub fn short(self) -> &'static str {
        self.info().short
    }
    pub fn label(self) -> &'static str {
        self.info().label
    }
    /// The table that maps its fields (`ins.fields` …).
    pub fn fields_key(self) -> &'static str {
        self.info().fields_key
    }
    pub fn specs(self) -> &'static [FieldSpec] {
        self.info().specs
    }
    /// The source's field names, in the order the engine reads them.
    pub fn fields(self) -> Vec<&'static str> {
        self.specs().iter().map(|s| s.name).collect()
    }
    /// The sensor whose configuration table is `key`.
    pub fn from_key(key: &str) -> Option<Sensor> {
        Sensor::ALL.into_iter().find(|s| s.key() == key)
    }
}

/// One value per sensor, indexed by [`Sensor`].
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct PerSensor<T>(pub [T; Sensor::N]);

impl<T> PerSensor<T> {
    pub fn from_fn(mut f: impl FnMut(Sensor) -> T) -> Self {
        Self(Sensor::ALL.map(&mut f))
    }
    pub fn map<U>(&self, mut f: impl FnMut(Sensor, &T) -> U) -> PerSensor<U> {
        PerSensor::from_fn(|s| f(s, &self[s]))
    }
    /// Every sensor with its value, in [`Sensor::ALL`] order.
    pub fn iter(&self) -> impl Iterator<Item = (Sensor, &T)> {
        Sensor::ALL.into_iter().zip(self.0.iter())
    }
    pub fn values(&self) -> impl Iterator<Item = &T> {
        self.0.iter()
    }
}

/// A map from each sensor's configuration key (`ins`, `adc`, `flux_valve`) to its value.
impl<T: serde::Serialize> serde::Serialize for PerSensor<T> {
    fn serialize<S: serde::Serializer>(&self, ser: S) -> Result<S::Ok, S::Error> {
        use serde::ser::SerializeMap;
        let mut m = ser.serialize_map(Some(Sensor::N))?;
        for (s, v) in self.iter() {
            m.serialize_entry(s.key(), v)?;
        }
        m.end()
    }
}

impl<T> std::ops::Index<Sensor> for PerSensor<T> {
    type Output = T;
    fn index(&self, s: Sensor) -> &T {
        &self.0[s as usize]
    }
}

impl<T> std::ops::IndexMut<Sensor> for PerSensor<T> {
    fn index_mut(&mut self, s: Sensor) -> &mut T {
        &mut self.0[s as usize]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_table_is_in_enum_order_and_names_are_unique() {
        for (i, s) in Sensor::ALL.iter().enumerate() {
            assert_eq!(s.index(), i);
            assert_eq!(Sensor::from_key(s.key()), Some(*s));
            assert_eq!(s.fields_key(), format!("{}.fields", s.key()));
            assert!(s.specs().len() <= 32, "{s:?}: fields are a u32 bit set");
        }
        for (i, a) in TABLE.iter().enumerate() {
            for b in &TABLE[i + 1..] {
                assert!(a.key != b.key && a.short != b.short && a.samples != b.samples);
            }
        }
        for i in &TABLE {
            assert_eq!(i.rejected, format!("{}_rejected", i.short));
            assert_eq!(i.ok, format!("{}_ok", i.short));
            assert_eq!(i.last_t, format!("last_{}_t", i.short));
            if i.key != "ins" {
                assert_eq!(i.samples, format!("{}_samples", i.short));
            }
        }
    }
}
