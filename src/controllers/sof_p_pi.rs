//! `kind = "sof_p_pi"`: P–PI tracking of the 3-RRR's platform ellipse, the P outer loop's gains
//! Φ tuned online by self-organizing fuzzy rules, a PI inner velocity loop
//! (`src/control/sof_p_pi.rs`).

use serde::Deserialize;

use super::ellipse::ellipse_tracking;
use super::ControllerSpec;
use crate::context::ControllerContext;
use crate::control::joint_pid::JointChannels;
use crate::control::sof_p_pi::{SofPPi, Tuner, VelocityPi};
use crate::control::Controller;
use crate::error::Result;
use crate::models::three_rrr::Ellipse;

#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SofPPiSection {
    pub period_s: f64,
    pub states: Vec<String>,
    pub kvp: Vec<f64>,
    pub kvi: Vec<f64>,
    /// Initial Φ (1/s), its bounds [min, max], the tuner's scales (rad, rad/s) and k_r (1/s).
    pub phi0: Vec<f64>,
    pub phi_range: [f64; 2],
    pub error_scale_rad: f64,
    pub rate_scale_rad_s: f64,
    pub k_r: f64,
    pub ellipse: Ellipse,
}

impl ControllerSpec for SofPPiSection {
    fn period_s(&self) -> f64 {
        self.period_s
    }

    fn build(&self, cx: &ControllerContext) -> Result<Box<dyn Controller>> {
        let m = cx.model.input_dim();
        self.check(m, cx)?;
        let tracking = ellipse_tracking(cx, &self.states, &self.ellipse)?;
        let channels = JointChannels {
            positions: tracking.positions,
            rates: tracking.rates,
            inputs: (0..m).collect(),
            n_inputs: m,
        };
        let inner = VelocityPi {
            kvp: self.kvp.clone(),
            kvi: self.kvi.clone(),
        };
        let tuner = Tuner {
            error_scale_rad: self.error_scale_rad,
            rate_scale_rad_s: self.rate_scale_rad_s,
            k_r: self.k_r,
            phi_min: self.phi_range[0],
            phi_max: self.phi_range[1],
        };
        Ok(Box::new(SofPPi::new(
            self.period_s,
            channels,
            inner,
            self.phi0.clone(),
            tuner,
            tracking.trajectory,
        )))
    }
}

impl SofPPiSection {
    /// `m` non-negative kvp, kvi and phi0 inside phi_range, positive scales, min ≤ max: an error
    /// at the first key that breaks it.
    fn check(&self, m: usize, cx: &ControllerContext) -> Result<()> {
        for (key, gains) in [("kvp", &self.kvp), ("kvi", &self.kvi), ("phi0", &self.phi0)] {
            if gains.len() != m || !gains.iter().all(|v| v.is_finite() && *v >= 0.0) {
                return Err(cx.error(
                    key,
                    format!("{key} = {gains:?}: sof_p_pi needs {m} non-negative numbers, one per input"),
                    "see scenarios/three_rrr_sof_p_pi.toml",
                ));
            }
        }
        for (key, v) in [
            ("error_scale_rad", self.error_scale_rad),
            ("rate_scale_rad_s", self.rate_scale_rad_s),
        ] {
            if !(v.is_finite() && v > 0.0) {
                return Err(cx.error(key, format!("{key} = {v} must be positive"), "the tuner's input scale, rad or rad/s"));
            }
        }
        if !(self.k_r.is_finite() && self.k_r >= 0.0) {
            return Err(cx.error("k_r", format!("k_r = {} must be non-negative", self.k_r), "the tuner's learning rate, 1/s"));
        }
        let [lo, hi] = self.phi_range;
        if !(lo.is_finite() && hi.is_finite() && lo > 0.0 && lo <= hi) {
            return Err(cx.error(
                "phi_range",
                format!("phi_range = [{lo}, {hi}] must be a range [min, max] of positive gains with min ≤ max"),
                "Φ's bounds, 1/s",
            ));
        }
        if let Some(p) = self.phi0.iter().find(|p| !(lo..=hi).contains(*p)) {
            return Err(cx.error(
                "phi0",
                format!("phi0 holds {p}, outside phi_range [{lo}, {hi}]"),
                "start Φ inside its bounds",
            ));
        }
        Ok(())
    }
}
