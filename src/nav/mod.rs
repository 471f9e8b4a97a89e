//! Navigation core: the paper's air data–inertial Kalman filter.
//!
//! Conventions:
//! - navigation frame ENU (x = East, y = North, z = Up); the INS is a north-slaved local-level
//!   platform, so its gyro drifts act directly along navigation axes;
//! - φ is the small rotation of the platform frame p from the true navigation frame n:
//!   `C_n^p ≈ I − [φ×]`;
//! - every error is computed minus true: `δV = V_c − V`, `δL = L_c − L`, and so on;
//! - ε is the platform's actual inertial rate minus the commanded one (gyro drift).
//!
//! Steps, as named functions: [`model::system_matrix`] → [`discretize::discretize`] →
//! [`filter::Kalman::predict`] → [`aid`] measurement rows → [`filter::Kalman::update`] (Joseph form,
//! gated by [`filter::Kalman::gate`]) → [`feedback::peek`] (the reset and drift compensation
//! due, [`navigator::Navigator::command_due`]) → [`feedback::clear`] once the command is on its
//! way ([`navigator::Navigator::commit`]).

pub mod aid;
pub mod atmosphere;
pub mod attitude;
pub mod discretize;
pub mod earth;
pub mod feedback;
pub mod filter;
pub mod linalg;
pub mod model;
pub mod navigator;
pub mod params;
pub mod sensors;
pub mod smoother;
pub mod state;
