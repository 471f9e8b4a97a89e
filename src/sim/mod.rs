//! The simulated aircraft: trajectory, platform INS, air data computer, flux valve and wind.

pub mod air_data;
pub mod aircraft;
/// The standard atmosphere lives in the navigation core (the filter's lift model needs it).
pub use crate::nav::atmosphere;
pub mod experiment;
pub mod flight;
pub mod flux_valve;
pub mod ins;
pub mod monte_carlo;
pub mod observability;
pub mod paper;
pub mod random;
pub mod report;
pub mod scenario;
pub mod scenario_file;
pub mod smoothing;
pub mod stats;
pub mod trajectory;
pub mod wind;
pub mod world;
