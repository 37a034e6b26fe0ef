//! Controller synthesis, depending on nothing but nalgebra and clarabel (and sha2 for the design
//! cache): Riccati equations, LMIs and the designs built on them.

pub mod cache;
pub mod dob_pi;
pub mod estimation;
pub mod feedback;
pub mod ilmi;
pub mod lmi;
pub mod memo;
pub mod norms;
pub mod regions;
pub mod regulator;
pub mod riccati;
