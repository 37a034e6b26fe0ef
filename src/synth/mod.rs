//! Controller synthesis that depends only on nalgebra: Riccati equations for LQR.

pub mod riccati;
