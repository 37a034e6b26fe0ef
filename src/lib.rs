//! loopsim: URDF robots simulated in rapier3d beside their analytic models, with controllers in
//! the loop, described by scenario files and recorded for rerun.
//!
//! Flow: scenario → plant (physics | analytic) ↔ controller → metrics → recording.

pub mod actuator;
pub mod context;
pub mod control;
pub mod controllers;
pub mod design;
pub mod disturbance;
pub mod error;
pub mod expect;
pub mod fuzzy;
pub mod gains;
pub mod inspect;
pub mod kinematics;
pub mod metrics;
pub mod models;
pub mod papers;
pub mod perturbation;
pub mod plant;
pub mod record;
pub mod region;
pub mod report;
pub mod robot;
pub mod robots;
pub mod runner;
pub mod scenario;
pub mod sensing;
pub mod sim;
pub mod sweep;
pub mod table;
/// Controller synthesis (the `loopsim-synth` crate of this workspace).
pub use loopsim_synth as synth;
pub mod tomlfile;
pub mod urdf_check;
pub mod validate;

pub use error::{Error, Result};
