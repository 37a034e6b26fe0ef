//! `kind = "constant"`: a constant input, zeros for a passive release
//! (`src/control/open_loop.rs`).

use nalgebra::DVector;
use serde::Deserialize;

use super::ControllerSpec;
use crate::context::ControllerContext;
use crate::control::open_loop::ConstantInput;
use crate::control::Controller;
use crate::error::Result;

#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ConstantSection {
    pub period_s: f64,
    /// One value per input, in the input's unit; zero on every input when omitted (a passive
    /// release).
    pub u: Option<Vec<f64>>,
}

impl ControllerSpec for ConstantSection {
    fn period_s(&self) -> f64 {
        self.period_s
    }

    fn build(&self, cx: &ControllerContext) -> Result<Box<dyn Controller>> {
        let m = cx.model.input_dim();
        let u = self.u.clone().unwrap_or_else(|| vec![0.0; m]);
        if u.len() != m {
            return Err(cx.error(
                "u",
                format!(
                    "controller.u has {} entries; the model has {m} input(s) ({})",
                    u.len(),
                    cx.model.layout().input_names().join(", ")
                ),
                "give one value per input",
            ));
        }
        if u.iter().any(|v| !v.is_finite()) {
            return Err(cx.error(
                "u",
                "controller.u holds a non-finite value",
                "give finite inputs",
            ));
        }
        Ok(Box::new(ConstantInput {
            u: DVector::from_vec(u),
            period_s: self.period_s,
        }))
    }
}
