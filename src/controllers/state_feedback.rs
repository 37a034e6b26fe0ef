//! `kind = "state_feedback"`: u = −K (x − x₀), K from a gains file written by `loopsim synth`
//! or given inline (`src/control/state_feedback.rs`).

use std::collections::BTreeMap;
use std::path::PathBuf;

use nalgebra::{DMatrix, DVector};
use serde::Deserialize;

use super::ControllerSpec;
use crate::context::ControllerContext;
use crate::control::state_feedback::StateFeedback;
use crate::control::Controller;
use crate::error::Result;

#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StateFeedbackSection {
    pub period_s: f64,
    /// The gains file, relative to the scenario.
    pub gains: Option<PathBuf>,
    /// Or the gain itself, one row per input.
    pub k: Option<Vec<Vec<f64>>>,
    #[serde(default)]
    pub operating_point: BTreeMap<String, f64>,
}

impl ControllerSpec for StateFeedbackSection {
    fn period_s(&self) -> f64 {
        self.period_s
    }

    fn build(&self, cx: &ControllerContext) -> Result<Box<dyn Controller>> {
        let layout = cx.model.layout();
        let (n, m) = (layout.tangent_dim(), cx.model.input_dim());
        let k = self.gain(cx)?;
        if k.shape() != (m, n) {
            return Err(cx.error(
                "",
                format!(
                    "the gain is {}×{}; the model needs {m}×{n} (inputs × states)",
                    k.nrows(),
                    k.ncols()
                ),
                format!(
                    "design the gain for this model's state and input (columns: {})",
                    layout.tangent_names().join(", ")
                ),
            ));
        }
        let op_keys = ["controller", "operating_point"];
        let x0 = cx.state_from_names(&self.operating_point, &op_keys)?;
        // A floating base: the gain acts on the reduced error about the trim, as `synth`
        // designed it (crate::models::tangent).
        let chart = layout.base_chart();
        let u0 = match chart {
            None => DVector::zeros(m),
            Some(_) => crate::models::tangent::trim(cx.model.as_ref(), &x0).map_err(|residual| {
                cx.file.error(
                    &op_keys,
                    format!("the inputs cannot hold the floating base at rest at the operating point: the best of them leave accelerations of {residual:.3e} (SI units /s)"),
                    "give the operating point the gain was designed at, where the inputs can carry the robot's weight",
                )
            })?,
        };
        Ok(Box::new(StateFeedback {
            k,
            x0,
            u0,
            period_s: self.period_s,
            chart,
            scratch: Default::default(),
        }))
    }
}

impl StateFeedbackSection {
    /// The gain from the file or inline (exactly one of them).
    fn gain(&self, cx: &ControllerContext) -> Result<DMatrix<f64>> {
        match (&self.gains, &self.k) {
            (Some(file), None) => {
                let (path, mats) = cx.file.gains(&["controller", "gains"], file)?;
                if mats.len() != 1 {
                    return Err(cx.error(
                        "gains",
                        format!("{} holds {} gains (one per T-S rule)", path.display(), mats.len()),
                        "state_feedback applies one gain; PDC gains need a T-S controller with memberships",
                    ));
                }
                Ok(mats.into_iter().next().expect("one gain"))
            }
            (None, Some(rows)) => crate::gains::rows_to_matrix(rows).ok_or_else(|| {
                cx.error(
                    "k",
                    "controller.k has rows of different lengths",
                    "one row per input, one column per state",
                )
            }),
            _ => Err(cx.error(
                "",
                "state_feedback needs exactly one of `gains` (a file) and `k` (inline)",
                "write the gains with `loopsim synth SPEC.toml` and name the file here",
            )),
        }
    }
}
