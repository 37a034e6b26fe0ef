//! `kind = "pdc"`: parallel distributed compensation over T-S rules, u = −Σ hᵢ(z) Fᵢ x, gains
//! from a `loopsim synth` file (one per rule) or inline, memberships on the state `premise`
//! (`src/control/pdc.rs`).

use std::path::PathBuf;

use nalgebra::{DMatrix, DVector};
use serde::Deserialize;

use super::ControllerSpec;
use crate::context::ControllerContext;
use crate::control::pdc::Pdc;
use crate::control::Controller;
use crate::error::Result;
use crate::fuzzy::membership::Memberships;

#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PdcSection {
    pub period_s: f64,
    pub gains: Option<PathBuf>,
    /// Or the gains inline: one matrix (rows = inputs) per rule.
    pub f: Option<Vec<Vec<Vec<f64>>>>,
    pub premise: String,
    pub memberships: Memberships,
}

impl ControllerSpec for PdcSection {
    fn period_s(&self) -> f64 {
        self.period_s
    }

    fn build(&self, cx: &ControllerContext) -> Result<Box<dyn Controller>> {
        let (n, m) = (cx.model.state_dim(), cx.model.input_dim());
        let mats = self.rule_gains(cx)?;
        if let Some(k) = mats.iter().find(|k| k.shape() != (m, n)) {
            return Err(cx.error(
                "",
                format!(
                    "a PDC gain is {}×{}; the model needs {m}×{n} (inputs × states)",
                    k.nrows(),
                    k.ncols()
                ),
                "design the gains for this model",
            ));
        }
        self.memberships
            .check()
            .map_err(|why| cx.error("memberships", why, "see docs/controllers.md, the `pdc` keys"))?;
        if self.memberships.rules() != mats.len() {
            return Err(cx.error(
                "memberships",
                format!(
                    "{} memberships for {} gains",
                    self.memberships.rules(),
                    mats.len()
                ),
                "give one membership per rule",
            ));
        }
        let premise = cx.state_index(&self.premise, &["controller", "premise"])?;
        Ok(Box::new(Pdc {
            last_weights: Vec::new(),
            gains: mats,
            premise,
            memberships: self.memberships.clone(),
            period_s: self.period_s,
            scratch: DVector::zeros(0),
        }))
    }
}

impl PdcSection {
    /// One gain per rule, from the file or inline (exactly one of them).
    fn rule_gains(&self, cx: &ControllerContext) -> Result<Vec<DMatrix<f64>>> {
        match (&self.gains, &self.f) {
            (Some(file), None) => Ok(cx.file.gains(&["controller", "gains"], file)?.1),
            (None, Some(rules)) => rules
                .iter()
                .map(|rows| {
                    crate::gains::rows_to_matrix(rows).ok_or_else(|| {
                        cx.error(
                            "f",
                            "a gain in controller.f has rows of different lengths",
                            "one row per input, one column per state",
                        )
                    })
                })
                .collect(),
            _ => Err(cx.error(
                "",
                "pdc needs exactly one of `gains` (a file) and `f` (inline)",
                "write PDC gains with `loopsim synth` (scheme = \"pdc\") and name the file here",
            )),
        }
    }
}
