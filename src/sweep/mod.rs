//! Sweeps: many runs of a scenario, one row of results per run.
pub mod table;
