//! Fuzzy modelling: membership functions and Takagi–Sugeno models built from analytic models.

pub mod inference;
pub mod membership;
pub mod ts;
