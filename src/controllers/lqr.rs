//! `kind = "lqr"`: LQR about an operating point of the analytic model (`src/control/lqr.rs`).

use std::collections::BTreeMap;

use nalgebra::{DMatrix, DVector};
use serde::Deserialize;

use super::ControllerSpec;
use crate::context::ControllerContext;
use crate::control::lqr::{Lqr, LqrDesign};
use crate::control::Controller;
use crate::error::{Error, Result};

#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LqrSection {
    /// Sample period, s (a multiple of the physics step).
    pub period_s: f64,
    /// Diagonal of Q, one entry per state.
    pub q_diag: Vec<f64>,
    /// Diagonal of R, one entry per input.
    pub r_diag: Vec<f64>,
    #[serde(default)]
    pub design: LqrDesignName,
    /// Operating point by state name (default: all zero, the upright equilibrium).
    #[serde(default)]
    pub operating_point: BTreeMap<String, f64>,
}

/// How the gain is computed: the continuous Riccati equation, or the discrete one of the model
/// sampled with zero-order hold or forward Euler at the controller period.
#[derive(Clone, Copy, Debug, Deserialize, PartialEq, Eq, Default)]
#[serde(rename_all = "snake_case")]
pub enum LqrDesignName {
    #[default]
    Continuous,
    DiscreteZoh,
    DiscreteEuler,
}

impl ControllerSpec for LqrSection {
    fn period_s(&self) -> f64 {
        self.period_s
    }

    fn build(&self, cx: &ControllerContext) -> Result<Box<dyn Controller>> {
        self.build_at(cx, &["controller"])
    }
}

impl LqrSection {
    /// Builds the LQR of the table at `section` (`["controller"]`, or a controller's nested
    /// table such as `["controller", "catch"]`), its errors located there.
    pub(crate) fn build_at(
        &self,
        cx: &ControllerContext,
        section: &[&str],
    ) -> Result<Box<dyn Controller>> {
        let model = cx.model;
        let layout = model.layout();
        let m = model.input_dim();
        check_weights(cx, section, &self.q_diag, &layout.tangent_names(), "q_diag", true)?;
        check_weights(cx, section, &self.r_diag, &layout.input_names(), "r_diag", false)?;
        let op_keys = ["controller", "operating_point"];
        let xop = cx.state_from_names(&self.operating_point, &op_keys)?;
        // A floating base is held at its operating point by its inputs (a multicopter's
        // thrust against its weight): the design's u₀.
        let u0 = if layout.base_chart().is_some() {
            crate::models::tangent::trim(model.as_ref(), &xop).map_err(|residual| {
                cx.file.error(
                    &op_keys,
                    format!("the inputs cannot hold the floating base at rest at the operating point: the best of them leave accelerations of {residual:.3e} (SI units /s)"),
                    "an LQR of a floating base is designed about an equilibrium: give inputs that can carry the robot's weight (e.g. [model] thrusters), or an operating point where the floor does",
                )
            })?
        } else {
            DVector::zeros(m)
        };
        let design = match self.design {
            LqrDesignName::Continuous => LqrDesign::Continuous,
            LqrDesignName::DiscreteZoh => LqrDesign::DiscreteZoh,
            LqrDesignName::DiscreteEuler => LqrDesign::DiscreteEuler,
        };
        let q = DMatrix::from_diagonal(&DVector::from_column_slice(&self.q_diag));
        let r = DMatrix::from_diagonal(&DVector::from_column_slice(&self.r_diag));
        let lqr = Lqr::design(
            model.as_ref(),
            xop,
            u0,
            &q,
            &r,
            design,
            self.period_s,
        )
        .map_err(|e| match e {
            Error::Design { message, help } => Error::Input {
                location: cx.file.locate(section),
                message: format!("LQR design failed: {message}"),
                help,
            },
            other => other,
        })?;
        Ok(Box::new(lqr))
    }
}

/// `len` weights at `key` of the table `section`, finite and positive (or non-negative with
/// `allow_zero`).
fn check_weights(
    cx: &ControllerContext,
    section: &[&str],
    w: &[f64],
    names: &[String],
    key: &str,
    allow_zero: bool,
) -> Result<()> {
    let len = names.len();
    let table = section.join(".");
    let at = || {
        let keys: Vec<&str> = section.iter().copied().chain([key]).collect();
        cx.file.locate(&keys)
    };
    if w.len() != len {
        return Err(Error::input(
            at(),
            format!(
                "{table}.{key} has {} entries; the model needs {len}",
                w.len()
            ),
            format!("give one weight for each of: {}", names.join(", ")),
        ));
    }
    let ok = |v: &f64| v.is_finite() && if allow_zero { *v >= 0.0 } else { *v > 0.0 };
    if !w.iter().all(ok) {
        let need = if allow_zero {
            "non-negative"
        } else {
            "positive"
        };
        return Err(Error::input(
            at(),
            format!("{table}.{key} = {w:?} has an entry that is not {need}"),
            format!("LQR weights in {key} must be finite and {need}"),
        ));
    }
    Ok(())
}
