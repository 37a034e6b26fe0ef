//! Controllers as specs: each controller kind is one file holding its `[controller]` section,
//! its checks (errors located at its keys) and its build step against a
//! [`ControllerContext`] (the model, the robot, the model's typed parts, the scenario file).
//!
//! Adding a controller: write `src/controllers/<name>.rs` with a section type implementing
//! [`ControllerSpec`] (and, if it is new, the control law implementing
//! [`crate::control::Controller`]), then add one line to the registry below. Nothing else
//! changes: the scenario and the reproductions reach controllers only through
//! [`ControllerSection`]. `examples/custom_controller.rs` shows a controller written outside
//! the crate.

use crate::context::ControllerContext;
use crate::control::Controller;
use crate::error::Result;

mod ellipse;
mod motor_drive;

/// A controller spec: a `[controller]` section that builds its controller.
pub trait ControllerSpec {
    /// Sample period, s (a whole multiple of the physics step).
    fn period_s(&self) -> f64;

    /// Checks the section against the model and designs the controller.
    fn build(&self, cx: &ControllerContext) -> Result<Box<dyn Controller>>;
}

/// The registry: one line per controller kind, `"kind" => Variant(module::Section)`. It declares
/// the modules and generates [`ControllerSection`], the `[controller]` table tagged by `kind`.
macro_rules! controllers {
    ($( $(#[$doc:meta])* $kind:literal => $variant:ident($module:ident::$section:ident), )*) => {
        $( pub mod $module; )*

        /// `[controller]`: the controller, tagged by `kind`, with the options of that kind.
        #[derive(Clone, Debug, serde::Deserialize)]
        #[serde(tag = "kind")]
        pub enum ControllerSection {
            $( $(#[$doc])* #[serde(rename = $kind)] $variant($module::$section), )*
        }

        impl ControllerSection {
            /// The section as a spec.
            pub fn spec(&self) -> &dyn ControllerSpec {
                match self { $( Self::$variant(s) => s, )* }
            }

            /// The `kind` as written in scenarios.
            pub fn kind(&self) -> &'static str {
                match self { $( Self::$variant(_) => $kind, )* }
            }

            /// Every controller kind, as written in scenarios.
            pub const KINDS: &'static [&'static str] = &[$( $kind ),*];
        }
    };
}

controllers! {
    /// LQR about an operating point of the analytic model.
    "lqr" => Lqr(lqr::LqrSection),
    /// u = −K (x − x₀) with K from a gains file written by `loopsim synth`, or given inline.
    "state_feedback" => StateFeedback(state_feedback::StateFeedbackSection),
    /// Parallel distributed compensation over T-S rules: u = −Σ hᵢ(z) Fᵢ x.
    "pdc" => Pdc(pdc::PdcSection),
    /// PID on one state: u = Kp e + Ki ∫e + Kd ė.
    "pid" => Pid(pid::PidSection),
    /// Fuzzy PD: a 3 × 3 rule table on the scaled error and its rate.
    "fuzzy_pd" => FuzzyPd(fuzzy_pd::FuzzyPdSection),
    /// The composite disturbance-observer PI of a `ts_plant`, gains from its LMIs.
    "ts_dob_pi" => TsDobPi(ts_dob_pi::TsDobPiSection),
    /// T-S PDC H2/H∞ position servo for an IPMSM-driven joint (needs `[actuator]`).
    "drive_pdc" => DrivePdc(drive_pdc::DrivePdcSection),
    /// Independent-joint PID tracking of the 3-RRR's platform ellipse.
    "joint_pid" => JointPid(joint_pid::JointPidSection),
    /// Inverse-dynamics control of every joint about a pose, the analytic model inside.
    "computed_torque" => ComputedTorque(computed_torque::ComputedTorqueSection),
    /// P–PI tracking of the 3-RRR's platform ellipse with self-organizing fuzzy gains.
    "sof_p_pi" => SofPPi(sof_p_pi::SofPPiSection),
    /// Feedback linearisation of an IPMSM-driven joint (needs `[actuator]`).
    "drive_fl" => DriveFl(drive_fl::DriveFlSection),
    /// A constant input (zeros for a passive release).
    "constant" => Constant(constant::ConstantSection),
    /// An open-loop linear frequency sweep on one input (identification runs).
    "chirp" => Chirp(chirp::ChirpSection),
    /// Åström–Furuta energy swing-up of a pendulum joint, caught by an LQR near upright.
    "energy_swing_up" => EnergySwingUp(swing_up::SwingUpSection),
}
