//! Scenario files (TOML): which model, which plants, which controller, for how long, recorded where.
//!
//! Keys carry their unit as a suffix (`_s` seconds, `_m_s2` metres per second squared). Unknown
//! keys and impossible values are rejected with the file, the line and a hint. Paths inside a
//! scenario are relative to the scenario file.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use nalgebra::{DMatrix, DVector};
use serde::Deserialize;

use crate::control::dob::Compensation;
use crate::control::fuzzy_pd::FuzzyPd;
use crate::control::lqr::{Lqr, LqrDesign};
use crate::control::open_loop::ConstantInput;
use crate::control::pid::Pid;
use crate::control::state_feedback::StateFeedback;
use crate::control::Controller;
use crate::disturbance::{Channel, Target};
use crate::error::{Error, Location, Result};
use crate::models::cart_pendulum::CartPendulum;
use crate::models::two_wheel_pendulum::TwoWheelPendulum;
use crate::models::Model;
use crate::perturbation::{Perturbation, PerturbationSection};
use crate::plant::PlantKind;
use crate::robot::RobotDescription;

pub mod limits;

/// The file as written.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ScenarioFile {
    /// A short name for summaries and the recording's application id.
    pub name: Option<String>,
    pub description: Option<String>,
    pub model: ModelSection,
    #[serde(default)]
    pub world: WorldSection,
    pub run: RunSection,
    #[serde(default)]
    pub physics: PhysicsSection,
    /// Initial state by state name (for the cart-pendulum `x`, `x_dot`, `theta`, `theta_dot`);
    /// states not named start at 0.
    #[serde(default)]
    pub initial: BTreeMap<String, f64>,
    pub controller: ControllerSection,
    #[serde(default)]
    pub recording: RecordingSection,
    /// Bounds that `loopsim test` checks after the run.
    pub expect: Option<ExpectSection>,
    /// An exogenous disturbance acting on both plants alike.
    pub disturbance: Option<crate::disturbance::Signal>,
    /// Model perturbations (ΔA(t), a delayed state) of the analytic plant.
    pub perturbation: Option<crate::perturbation::PerturbationSection>,
    /// A disturbance observer around the controller (seed 004): u = κ(x) − V ŵ.
    pub disturbance_observer: Option<ObserverSection>,
    /// A simulated IMU and tilt filter between the plant and the controller.
    pub sensors: Option<crate::sensing::SensorsSection>,
    /// Delays in the loop, for any plant and controller.
    #[serde(default, rename = "loop")]
    pub loop_delays: LoopSection,
    /// An IPMSM driving one joint (seed 002): its input becomes the voltages v_d, v_q.
    pub actuator: Option<crate::actuator::ipmsm::IpmsmSection>,
    /// Measurement noise on what the controller sees.
    pub noise: Option<NoiseSection>,
}

/// `[noise]`: white Gaussian measurement noise per named state (standard deviation in the
/// state's unit), seeded so that runs are bit-identical.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct NoiseSection {
    pub std: BTreeMap<String, f64>,
    pub seed: u64,
}

/// `[disturbance_observer]`: the exosystem ẇ = W w, d₁ = V w that the observer assumes, its
/// initial estimate, and the Kalman weights on [x; w] and on the measured state. Without `joint`
/// the disturbance is taken as matched with the (first) input; with it, d₁ is a generalized force
/// on that joint and the states in `regulated` (one per input) are held at zero.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct ObserverSection {
    pub w: Vec<Vec<f64>>,
    pub v: Vec<f64>,
    pub w0_hat: Vec<f64>,
    pub qw_diag: Vec<f64>,
    pub rv_diag: Vec<f64>,
    pub joint: Option<String>,
    pub regulated: Option<Vec<String>>,
}

/// Theorem 1's scalars (seed 004; the paper gives no values): μ₁, μ₂, μ₃ weigh y_d, d₂ in the
/// observer and d₂ in the controller; α₁, α₂ and β₁, β₂ bound ΔA, ΔB in the controller and the
/// observer.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Theorem1Section {
    pub mu: [f64; 3],
    pub alpha: [f64; 2],
    pub beta: [f64; 2],
}

/// `fuzzy = { error_centers_rad = [S, M, B], kp = [[small, medium, big], …], kd = […] }`: the FPD's
/// triangular sets on |e| and per-joint output singletons.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct FuzzySchedule {
    pub error_centers_rad: [f64; 3],
    pub kp: Vec<[f64; 3]>,
    pub kd: Vec<[f64; 3]>,
}

/// The 3-RRR model of a scenario (for controllers that plan with its kinematics), if it is one.
fn model_three_rrr(
    f: &ScenarioFile,
    robot: &RobotDescription,
) -> Result<Option<crate::models::three_rrr::ThreeRrr>> {
    match (f.model.kind, f.model.platform_pose) {
        (ModelKind::ThreeRrr, Some(pose)) => Ok(Some(crate::models::three_rrr::ThreeRrr::build(
            robot,
            pose,
            f.model.baumgarte_per_s,
        )?)),
        _ => Ok(None),
    }
}

/// `[loop]`: a sensor delay (the controller sees the state measured this long ago) and an
/// actuator delay (its output reaches the plant this much later), in seconds (whole physics
/// steps) or in controller samples.
#[derive(Clone, Debug, Deserialize, Default, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct LoopSection {
    pub sensor_delay_s: Option<f64>,
    pub sensor_delay_samples: Option<usize>,
    pub actuator_delay_s: Option<f64>,
    pub actuator_delay_samples: Option<usize>,
}

impl ScenarioFile {
    /// The physics plant's settings from `[world]` and `[physics]`.
    pub fn physics_settings(&self) -> crate::plant::physics::PhysicsSettings {
        crate::plant::physics::PhysicsSettings {
            dt_s: self.physics.dt_s,
            gravity_m_s2: self.world.gravity_m_s2,
            solver_iterations: self.physics.solver_iterations,
            floor_friction: self.world.floor_friction,
            joints: self.physics.joints,
        }
    }
}

/// Expectations on a run's results, checked by `loopsim test` (all optional; per-plant bounds
/// apply to every plant that ran).
#[derive(Clone, Debug, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct ExpectSection {
    /// max |physics − analytic| per state name (state units).
    #[serde(default)]
    pub max_diff: BTreeMap<String, f64>,
    /// |final value| per state name.
    #[serde(default)]
    pub final_abs_max: BTreeMap<String, f64>,
    /// max |applied input| per input name.
    #[serde(default)]
    pub peak_input_max: BTreeMap<String, f64>,
    /// Latest time (s) at which |state| may still exceed `settling_band`, per state name.
    #[serde(default)]
    pub settling_time_s_max: BTreeMap<String, f64>,
    /// The band for settling times (state units).
    #[serde(default = "default_band")]
    pub settling_band: f64,
    /// A golden recording (relative to the scenario) whose series the run must reproduce.
    pub golden: Option<PathBuf>,
    #[serde(default)]
    pub golden_abs_tol: f64,
    #[serde(default)]
    pub golden_rel_tol: f64,
    /// Upper bound on the measured attenuation ∫xᵀx dt / ∫d² dt (needs a disturbance).
    pub attenuation_max: Option<f64>,
    /// What the run must reach (`src/expect.rs`): final value in [lo, hi], final |state|, peak
    /// |state| and peak |input| at least, |state − controller signal| at most after a time.
    #[serde(default)]
    pub final_range: BTreeMap<String, [f64; 2]>,
    #[serde(default)]
    pub final_abs_min: BTreeMap<String, f64>,
    #[serde(default)]
    pub peak_abs_min: BTreeMap<String, f64>,
    #[serde(default)]
    pub peak_input_min: BTreeMap<String, f64>,
    #[serde(default)]
    pub tracking_error_max: BTreeMap<String, crate::expect::TrackingBound>,
    /// Whether the run may stop early (default: a divergence fails the test).
    #[serde(default)]
    pub allow_divergence: bool,
}

fn default_drive_decay() -> f64 {
    25.0
}

fn default_drive_sector() -> f64 {
    60.0
}

fn default_one() -> f64 {
    1.0
}

fn default_band() -> f64 {
    0.01
}

#[derive(Clone, Copy, Debug, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum ModelKind {
    CartPendulum,
    TwoWheelPendulum,
    TsPlant,
    /// One revolute joint carrying a rigid load (`src/models/rotor.rs`).
    Rotor,
    /// Seed 001's 3-RRR parallel robot, closed chains (`src/models/three_rrr.rs`).
    ThreeRrr,
}

#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ModelSection {
    pub kind: ModelKind,
    /// The URDF, relative to the scenario file (every kind but `ts_plant`).
    pub urdf: Option<PathBuf>,
    /// `ts_plant`: the plant as T-S matrices (no URDF; analytic plant only).
    pub ts: Option<crate::models::ts_plant::TsPlantSection>,
    /// Two-wheel pendulum: how the motor torque enters the analytic model (`reaction`, what a
    /// motor between body and wheel does, or the paper's `paper`).
    pub variant: Option<crate::models::two_wheel_pendulum::Variant>,
    /// Rotor: how the analytic model sees the load's weight (`gravity`, or seed 002's `lumped`
    /// constant load torque).
    pub load: Option<crate::models::rotor::Load>,
    /// 3-RRR: the platform pose [x_p (m), y_p (m), φ (rad)] it starts from, and the Baumgarte
    /// rate of its constraint stabilisation (1/s).
    pub platform_pose: Option<[f64; 3]>,
    #[serde(default)]
    pub baumgarte_per_s: f64,
}

#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WorldSection {
    /// Gravitational acceleration along −z, m/s².
    #[serde(default = "default_gravity")]
    pub gravity_m_s2: f64,
    /// A floor at z = 0 (physics plant) with this Coulomb friction coefficient, also given to
    /// the robot's colliders; none without it.
    pub floor_friction: Option<f64>,
}

fn default_gravity() -> f64 {
    9.81
}

impl Default for WorldSection {
    fn default() -> Self {
        Self {
            gravity_m_s2: default_gravity(),
            floor_friction: None,
        }
    }
}

#[derive(Clone, Copy, Debug, Deserialize, PartialEq, Eq, PartialOrd, Ord)]
#[serde(rename_all = "snake_case")]
pub enum PlantName {
    Physics,
    Analytic,
}

impl PlantName {
    pub fn kind(self) -> PlantKind {
        match self {
            PlantName::Physics => PlantKind::Physics,
            PlantName::Analytic => PlantKind::Analytic,
        }
    }
}

#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RunSection {
    /// Simulated time, s.
    pub duration_s: f64,
    /// Plants to run side by side, each in its own closed loop.
    #[serde(default = "default_plants")]
    pub plants: Vec<PlantName>,
    /// A run stops as diverged when any state's magnitude exceeds this (state units).
    #[serde(default = "default_state_bound")]
    pub state_bound: f64,
}

fn default_plants() -> Vec<PlantName> {
    vec![PlantName::Physics, PlantName::Analytic]
}

fn default_state_bound() -> f64 {
    1e6
}

#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PhysicsSection {
    /// Physics step (also the analytic model's RK4 step), s.
    #[serde(default = "default_dt")]
    pub dt_s: f64,
    /// rapier's solver iterations per step.
    #[serde(default = "default_iterations")]
    pub solver_iterations: usize,
    /// `multibody` (reduced coordinates, exact joints) or `impulse` (rigid bodies and impulse
    /// joints, for robots whose wheels need floor friction).
    #[serde(default)]
    pub joints: crate::plant::physics::JointBackend,
}

fn one() -> f64 {
    1.0
}

fn default_dt() -> f64 {
    1e-3
}

fn default_iterations() -> usize {
    4
}

impl Default for PhysicsSection {
    fn default() -> Self {
        Self {
            dt_s: default_dt(),
            solver_iterations: default_iterations(),
            joints: Default::default(),
        }
    }
}

#[derive(Clone, Copy, Debug, Deserialize, PartialEq, Eq, Default)]
#[serde(rename_all = "snake_case")]
pub enum LqrDesignName {
    #[default]
    Continuous,
    DiscreteZoh,
    DiscreteEuler,
}

#[derive(Clone, Debug, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum ControllerSection {
    /// LQR about an operating point of the analytic model.
    Lqr {
        /// Sample period, s (a multiple of the physics step).
        period_s: f64,
        /// Diagonal of Q, one entry per state.
        q_diag: Vec<f64>,
        /// Diagonal of R, one entry per input.
        r_diag: Vec<f64>,
        #[serde(default)]
        design: LqrDesignName,
        /// Operating point by state name (default: all zero, the upright equilibrium).
        #[serde(default)]
        operating_point: BTreeMap<String, f64>,
    },
    /// u = −K (x − x₀) with K from a gains file written by `loopsim synth`, or given inline.
    StateFeedback {
        period_s: f64,
        /// The gains file, relative to the scenario.
        gains: Option<PathBuf>,
        /// Or the gain itself, one row per input.
        k: Option<Vec<Vec<f64>>>,
        #[serde(default)]
        operating_point: BTreeMap<String, f64>,
    },
    /// PDC over T-S rules: u = −Σ hᵢ(z) Fᵢ x, gains from a `loopsim synth` file (one per rule) or
    /// inline, memberships on the state `premise`.
    Pdc {
        period_s: f64,
        gains: Option<PathBuf>,
        /// Or the gains inline: one matrix (rows = inputs) per rule.
        f: Option<Vec<Vec<Vec<f64>>>>,
        premise: String,
        memberships: crate::fuzzy::membership::Memberships,
    },
    /// PID on one state (seed 003 eq. (5)): u = Kp e + Ki ∫e + Kd ė, e = state − setpoint.
    Pid {
        period_s: f64,
        state: String,
        /// The state that is `state`'s rate (ė from it instead of a difference quotient).
        rate: Option<String>,
        #[serde(default)]
        setpoint: f64,
        kp: f64,
        ki: f64,
        kd: f64,
        /// Input units per unit of the law (the paper's PID is in % of the motor command).
        #[serde(default = "one")]
        output_scale: f64,
    },
    /// Fuzzy PD (seed 003): a 3 × 3 rule table on the scaled error and its rate.
    FuzzyPd {
        period_s: f64,
        state: String,
        rate: String,
        /// Error, rate and output at full scale (state and input units).
        error_scale: f64,
        rate_scale: f64,
        output_scale: f64,
    },
    /// Seed 004's composite DOB-PI for a `ts_plant`: u = −d̂₁ + Σ ĥ_b K_b [x̂; ∫(y − y_d)], gains
    /// from Theorem 1's LMIs with the given decay rates (and its scalars μ, α, β, when given).
    TsDobPi {
        period_s: f64,
        y_d: f64,
        x0_hat: Vec<f64>,
        w0_hat: Vec<f64>,
        controller_decay_per_s: f64,
        observer_decay_per_s: f64,
        theorem1: Option<Theorem1Section>,
    },
    /// Seed 002's T-S PDC H2/H∞ position servo for an IPMSM-driven joint (needs `[actuator]`):
    /// four rules on ω and i_q, per-rule gains from the multi-objective LMIs with poles in
    /// {Re s < −min_decay} ∩ {|arg(−s)| < sector_half_angle_deg}.
    DrivePdc {
        period_s: f64,
        reference: crate::control::reference::Reference,
        /// Premise ranges [lo, hi] of ω (rad/s) and i_q (A).
        omega_range_rad_s: [f64; 2],
        iq_range_a: [f64; 2],
        #[serde(default = "default_drive_decay")]
        min_decay_per_s: f64,
        #[serde(default = "default_drive_sector")]
        sector_half_angle_deg: f64,
        #[serde(default = "default_one")]
        hinf_weight: f64,
        #[serde(default = "default_one")]
        h2_weight: f64,
        /// Relative variations of R_s and B_m the gains must cover (0.5 for ±50 %).
        #[serde(default)]
        rs_variation: f64,
        #[serde(default)]
        bm_variation: f64,
    },
    /// Independent-joint PID tracking of the 3-RRR's platform ellipse mapped to joint space by
    /// the model's inverse kinematics (seed 001's PID).
    JointPid {
        period_s: f64,
        /// The joint position states (their rates are `<name>_dot`), one per input in order.
        states: Vec<String>,
        /// Proportional and derivative gains (none with `fuzzy`), integral gains.
        #[serde(default)]
        kp: Vec<f64>,
        ki: Vec<f64>,
        #[serde(default)]
        kd: Vec<f64>,
        ellipse: crate::models::three_rrr::Ellipse,
        /// Seed 001's FPD: Kp, Kd from fuzzy rules on |e| (replaces kp, kd).
        fuzzy: Option<FuzzySchedule>,
    },
    /// Seed 001's SOF-P-PI on the 3-RRR: P outer loop with self-organizing fuzzy gains Φ, PI inner
    /// velocity loop (`src/control/sof_p_pi.rs`).
    SofPPi {
        period_s: f64,
        states: Vec<String>,
        kvp: Vec<f64>,
        kvi: Vec<f64>,
        /// Initial Φ (1/s), its bounds [min, max], the tuner's scales (rad, rad/s) and k_r (1/s).
        phi0: Vec<f64>,
        phi_range: [f64; 2],
        error_scale_rad: f64,
        rate_scale_rad_s: f64,
        k_r: f64,
        ellipse: crate::models::three_rrr::Ellipse,
    },
    /// The feedback-linearisation baseline for an IPMSM-driven joint (needs `[actuator]`).
    DriveFl {
        period_s: f64,
        reference: crate::control::reference::Reference,
        /// The four position-error poles at −pole (1/s) and the d-current pole at −d_pole.
        pole_per_s: f64,
        d_pole_per_s: f64,
    },
    /// A constant input (zeros for a passive release).
    Constant {
        period_s: f64,
        /// One value per input, in the input's unit.
        u: Vec<f64>,
    },
}

#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RecordingSection {
    /// Where to save the `.rrd` (relative to the working directory); `--out` overrides it.
    pub path: Option<PathBuf>,
    /// Record every n-th physics step.
    #[serde(default = "default_every")]
    pub every: usize,
}

fn default_every() -> usize {
    1
}

impl Default for RecordingSection {
    fn default() -> Self {
        Self {
            path: None,
            every: default_every(),
        }
    }
}

/// A scenario read from disk, with its text kept for error locations and the recording.
#[derive(Clone, Debug)]
pub struct Scenario {
    pub path: PathBuf,
    pub source: String,
    pub file: ScenarioFile,
}

/// Everything a run needs, built and checked from a scenario.
pub struct Setup {
    pub robot: Arc<RobotDescription>,
    pub model: Arc<dyn Model>,
    /// With `[actuator]`: the model with the motor (also in `model`), for the physics plant.
    pub actuated: Option<Arc<crate::models::actuated::ActuatedModel>>,
    /// The 3-RRR model (also in `model`), for its closed-chain physics plant.
    pub three_rrr: Option<Arc<crate::models::three_rrr::ThreeRrr>>,
    pub x0: DVector<f64>,
    pub controller: Box<dyn Controller>,
    pub plants: Vec<PlantKind>,
    pub steps: usize,
    pub disturbance: Option<crate::disturbance::Disturbance>,
    pub perturbation: Option<Perturbation>,
    pub sensing: Option<crate::sensing::SensingSpec>,
    /// Loop delays in physics steps.
    pub sensor_delay_steps: usize,
    pub actuator_delay_steps: usize,
    /// Measurement noise (state index, standard deviation) and its seed.
    pub noise: Vec<(usize, f64)>,
    pub noise_seed: u64,
}

impl Setup {
    /// The loop options of a scenario run with this setup.
    pub fn loop_options(&self, f: &ScenarioFile) -> crate::sim::LoopOptions {
        crate::sim::LoopOptions {
            steps: self.steps,
            record_every: f.recording.every,
            state_bound: f.run.state_bound,
            sensor_delay_steps: self.sensor_delay_steps,
            actuator_delay_steps: self.actuator_delay_steps,
            noise: self.noise.clone(),
            noise_seed: self.noise_seed,
        }
    }
}

impl Scenario {
    /// Reads and parses a scenario, checking everything that needs no other file.
    pub fn load(path: &Path) -> Result<Self> {
        let source = crate::tomlfile::read_source(path, "scenario")?;
        Self::parse(path, source)
    }

    /// Parses scenario text; `path` names it in messages and anchors relative paths.
    pub fn parse(path: &Path, source: String) -> Result<Self> {
        crate::tomlfile::numbers::check(path, &source, limits::scenario_bound)?;
        let file: ScenarioFile = crate::tomlfile::parse(path, &source)?;
        let s = Self {
            path: path.to_path_buf(),
            source,
            file,
        };
        s.check()?;
        Ok(s)
    }

    /// The location of the value at exactly `keys`, if the file writes that key.
    pub fn find(&self, keys: &[&str]) -> Option<Location> {
        crate::tomlfile::find(&self.path, &self.source, keys)
    }

    /// The location of the value at a dotted key path, e.g. `["physics", "dt_s"]`.
    pub fn locate(&self, keys: &[&str]) -> Location {
        crate::tomlfile::locate(&self.path, &self.source, keys)
    }

    fn check(&self) -> Result<()> {
        let f = &self.file;
        let positive = |v: f64, keys: &[&str], what: &str| -> Result<()> {
            if v.is_finite() && v > 0.0 {
                Ok(())
            } else {
                Err(Error::input(
                    self.locate(keys),
                    format!("{} = {v}: {what} must be a positive number", keys.join(".")),
                    "give a finite value greater than zero",
                ))
            }
        };
        positive(f.run.duration_s, &["run", "duration_s"], "the duration (s)")?;
        positive(f.physics.dt_s, &["physics", "dt_s"], "the physics step (s)")?;
        if let Some(mu) = f.world.floor_friction {
            if !(mu.is_finite() && mu >= 0.0) {
                return Err(Error::input(
                    self.locate(&["world", "floor_friction"]),
                    format!("world.floor_friction = {mu}: a friction coefficient must be finite and non-negative"),
                    "rubber on a hard floor is about 1.0",
                ));
            }
        }
        positive(
            f.run.state_bound,
            &["run", "state_bound"],
            "the divergence bound",
        )?;
        if !(f.world.gravity_m_s2.is_finite() && f.world.gravity_m_s2 >= 0.0) {
            return Err(Error::input(
                self.locate(&["world", "gravity_m_s2"]),
                format!(
                    "gravity_m_s2 = {} is not a finite, non-negative acceleration",
                    f.world.gravity_m_s2
                ),
                "gravity acts along −z: give its magnitude, e.g. 9.81",
            ));
        }
        if f.physics.dt_s > 0.1 {
            return Err(Error::input(
                self.locate(&["physics", "dt_s"]),
                format!(
                    "physics.dt_s = {} s is too long a step for rigid-body physics",
                    f.physics.dt_s
                ),
                "use a step of a few milliseconds or less, e.g. 0.001",
            ));
        }
        if f.physics.solver_iterations == 0 {
            return Err(Error::input(
                self.locate(&["physics", "solver_iterations"]),
                "solver_iterations = 0",
                "rapier needs at least one solver iteration; the default is 4",
            ));
        }
        if f.recording.every == 0 {
            return Err(Error::input(
                self.locate(&["recording", "every"]),
                "recording.every = 0",
                "record every n-th step with n ≥ 1",
            ));
        }
        if f.run.plants.is_empty() {
            return Err(Error::input(
                self.locate(&["run", "plants"]),
                "no plant to run",
                "list \"physics\", \"analytic\" or both",
            ));
        }
        let mut plants = f.run.plants.clone();
        plants.sort();
        plants.dedup();
        if plants.len() != f.run.plants.len() {
            return Err(Error::input(
                self.locate(&["run", "plants"]),
                "a plant is listed twice",
                "list each plant once",
            ));
        }
        let period = self.controller_period();
        positive(
            period,
            &["controller", "period_s"],
            "the controller period (s)",
        )?;
        let ratio = period / f.physics.dt_s;
        if (ratio - ratio.round()).abs() > 1e-9 * ratio.max(1.0) || ratio.round() < 1.0 {
            return Err(Error::input(
                self.locate(&["controller", "period_s"]),
                format!("controller.period_s = {period} s is not a whole multiple of physics.dt_s = {} s", f.physics.dt_s),
                "the controller samples on physics steps: choose a period that is n × dt_s",
            ));
        }
        self.check_recording_path()?;
        self.check_work()
    }

    /// `[recording] path` names a file: not empty, not a directory.
    fn check_recording_path(&self) -> Result<()> {
        let Some(p) = &self.file.recording.path else {
            return Ok(());
        };
        let text = p.to_string_lossy();
        if text.trim().is_empty() || text.ends_with('/') || p.is_dir() {
            return Err(Error::input(
                self.locate(&["recording", "path"]),
                format!("recording.path = {text:?} does not name a file"),
                "give a file name such as \"run.rrd\" (relative to the working directory), or remove the key to record nothing",
            ));
        }
        Ok(())
    }

    /// Total steps × solver iterations within [`limits::WORK_BUDGET`], before anything runs.
    fn check_work(&self) -> Result<()> {
        let f = &self.file;
        let steps = f.run.duration_s / f.physics.dt_s;
        let physics = f.run.plants.contains(&PlantName::Physics);
        let iterations = if physics {
            f.physics.solver_iterations as f64
        } else {
            1.0
        };
        let work = steps * iterations;
        if work <= limits::WORK_BUDGET {
            return Ok(());
        }
        // Blame the iterations when the run would fit at rapier's default of 4.
        let at: &[&str] = if physics && steps * 4.0 <= limits::WORK_BUDGET {
            &["physics", "solver_iterations"]
        } else {
            &["run", "duration_s"]
        };
        Err(Error::input(
            self.locate(at),
            format!(
                "the run needs {steps:.3e} steps (duration_s = {} s / dt_s = {} s) × {iterations} \
                 solver iteration(s) = {work:.3e} iteration-steps, more than the budget of {:e}",
                f.run.duration_s,
                f.physics.dt_s,
                limits::WORK_BUDGET
            ),
            format!(
                "shorten [run] duration_s, lengthen [physics] dt_s or lower solver_iterations \
                 (at most {:.3e} steps at {iterations} iteration(s))",
                limits::WORK_BUDGET / iterations
            ),
        ))
    }

    fn controller_period(&self) -> f64 {
        match &self.file.controller {
            ControllerSection::Lqr { period_s, .. }
            | ControllerSection::StateFeedback { period_s, .. }
            | ControllerSection::Pdc { period_s, .. }
            | ControllerSection::Pid { period_s, .. }
            | ControllerSection::FuzzyPd { period_s, .. }
            | ControllerSection::TsDobPi { period_s, .. }
            | ControllerSection::DrivePdc { period_s, .. }
            | ControllerSection::DriveFl { period_s, .. }
            | ControllerSection::JointPid { period_s, .. }
            | ControllerSection::SofPPi { period_s, .. }
            | ControllerSection::Constant { period_s, .. } => *period_s,
        }
    }

    /// The URDF path, resolved relative to the scenario file.
    pub fn urdf_path(&self) -> Option<PathBuf> {
        self.file
            .model
            .urdf
            .as_ref()
            .map(|u| normalize(&self.path.parent().unwrap_or(Path::new(".")).join(u)))
    }

    /// The robot: the URDF, or for a `ts_plant` an empty one (a single `world` link).
    fn robot(&self) -> Result<RobotDescription> {
        let m = &self.file.model;
        match (m.kind, self.urdf_path(), &m.ts) {
            (ModelKind::TsPlant, None, Some(_)) => RobotDescription::from_source(
                &self.path,
                "<robot name=\"ts_plant\"><link name=\"world\"/></robot>".into(),
            ),
            (ModelKind::TsPlant, _, _) => Err(Error::input(
                self.locate(&["model"]),
                "a ts_plant has its matrices in [model.ts] and no URDF",
                "remove `urdf` and give [model.ts] (rules, c, memberships, disturbance)",
            )),
            (_, Some(_), Some(_)) => Err(Error::input(
                self.locate(&["model", "ts"]),
                "[model.ts] applies to kind = \"ts_plant\" only",
                "remove it",
            )),
            (_, None, _) => Err(Error::input(
                self.locate(&["model"]),
                "the model needs its URDF",
                "add urdf = \"../urdf/<robot>.urdf\" (relative to the scenario)",
            )),
            (_, Some(urdf_path), None) => RobotDescription::load(&urdf_path)
                .map_err(|e| named_at(e, self.locate(&["model", "urdf"]))),
        }
    }

    /// The display name of the scenario.
    pub fn name(&self) -> String {
        self.file.name.clone().unwrap_or_else(|| {
            self.path
                .file_stem()
                .map_or("scenario".into(), |s| s.to_string_lossy().into_owned())
        })
    }

    /// Loads the URDF, builds the model and designs the controller.
    pub fn build(&self) -> Result<Setup> {
        let robot = Arc::new(self.robot()?);
        let mut three_rrr = None;
        let model: Arc<dyn Model> = match self.file.model.kind {
            ModelKind::CartPendulum => Arc::new(CartPendulum::from_urdf(
                &robot,
                self.file.world.gravity_m_s2,
            )?),
            ModelKind::TwoWheelPendulum => Arc::new(TwoWheelPendulum::from_urdf(
                &robot,
                self.file.world.gravity_m_s2,
                self.file.model.variant.unwrap_or_default(),
            )?),
            ModelKind::ThreeRrr => {
                let Some(pose) = self.file.model.platform_pose else {
                    return Err(Error::input(
                        self.locate(&["model"]),
                        "the 3-RRR model needs its starting platform pose",
                        "platform_pose = [0.31, 0.1789, 1.4811] (x_p m, y_p m, φ rad: the paper's home)",
                    ));
                };
                let b = self.file.model.baumgarte_per_s;
                if !(b.is_finite() && b >= 0.0) {
                    return Err(Error::input(
                        self.locate(&["model", "baumgarte_per_s"]),
                        format!("baumgarte_per_s = {b} must be a non-negative rate"),
                        "0 for none; about 10 1/s for long runs",
                    ));
                }
                let m = Arc::new(self.three_rrr_at_pose(&robot, pose, b)?);
                three_rrr = Some(m.clone());
                m
            }
            ModelKind::Rotor => Arc::new(crate::models::rotor::Rotor::from_urdf(
                &robot,
                self.file.world.gravity_m_s2,
                self.file.model.load.unwrap_or_default(),
            )?),
            ModelKind::TsPlant => {
                let ts = self.file.model.ts.as_ref().expect("checked by robot()");
                let plant = crate::models::ts_plant::TsPlant::from_section(ts).map_err(|why| {
                    Error::input(
                        self.locate(&["model", "ts"]),
                        why,
                        "see the README's ts_plant section",
                    )
                })?;
                let plants: Vec<PlantKind> =
                    self.file.run.plants.iter().map(|p| p.kind()).collect();
                self.analytic_only(&plants, &["run", "plants"], "a T-S matrix plant")?;
                Arc::new(plant)
            }
        };
        if self.file.model.platform_pose.is_some() && self.file.model.kind != ModelKind::ThreeRrr {
            return Err(Error::input(
                self.locate(&["model", "platform_pose"]),
                "`platform_pose` applies to the 3-RRR model only",
                "remove it",
            ));
        }
        if self.file.model.load.is_some() && self.file.model.kind != ModelKind::Rotor {
            return Err(Error::input(
                self.locate(&["model", "load"]),
                "`load` applies to the rotor model only",
                "remove it",
            ));
        }
        let (model, actuated) = match &self.file.actuator {
            None => (model, None),
            Some(a) => {
                let motor =
                    crate::actuator::ipmsm::Ipmsm::from_section(a).map_err(|(key, why)| {
                        Error::input(
                            self.locate(&["actuator", key]),
                            why,
                            "the motor's parameters in SI units (Ω, H, Wb, kg·m², N·m·s/rad, V, A)",
                        )
                    })?;
                if robot.joint(&a.joint).is_some_and(|j| {
                    crate::robot::joint_kind(j) != crate::robot::JointKind::Revolute
                }) {
                    return Err(Error::input(
                        self.locate(&["actuator", "joint"]),
                        format!(
                            "joint `{}` is not revolute: the IPMSM turns a shaft",
                            a.joint
                        ),
                        "put the motor on a revolute or continuous joint",
                    ));
                }
                let act = crate::models::actuated::ActuatedModel::new(model, motor, &a.joint)
                    .map_err(|why| {
                        Error::input(
                            self.locate(&["actuator", "joint"]),
                            why,
                            "the motor drives a revolute joint that one model input drives alone",
                        )
                    })?;
                let act = Arc::new(act);
                (act.clone() as Arc<dyn Model>, Some(act))
            }
        };
        if self.file.model.variant.is_some() && self.file.model.kind != ModelKind::TwoWheelPendulum
        {
            return Err(Error::input(
                self.locate(&["model", "variant"]),
                "`variant` applies to the two-wheel pendulum only",
                "remove it",
            ));
        }
        let mut x0 = self.state_from_names(model.as_ref(), &self.file.initial, &["initial"])?;
        let defaults = model.default_state();
        for (i, name) in model.layout().state_names().iter().enumerate() {
            if !self.file.initial.contains_key(name) {
                x0[i] = defaults[i];
                self.default_within_bound(name, defaults[i])?;
            }
        }
        let f = &self.file;
        let controller = self
            .controller(&model, &robot, actuated.as_deref())
            .map_err(|e| self.at_controller(e))?;
        let plants: Vec<PlantKind> = f.run.plants.iter().map(|p| p.kind()).collect();
        let steps = self.steps();
        let period = self.controller_period();
        let sensor_delay_steps = self.delay_steps(
            f.loop_delays.sensor_delay_s,
            f.loop_delays.sensor_delay_samples,
            "sensor",
            period,
        )?;
        let actuator_delay_steps = self.delay_steps(
            f.loop_delays.actuator_delay_s,
            f.loop_delays.actuator_delay_samples,
            "actuator",
            period,
        )?;
        self.check_memory(&limits::MemoryEstimate {
            samples: (steps / f.recording.every) as f64 + 2.0, // the first and last always
            series: self.series_per_plant(model.as_ref(), &robot, controller.as_ref()),
            plants: plants.len() as f64,
            per_step_values: f.disturbance.is_some() as u8 as f64,
            steps: steps as f64,
            buffer_values: ((sensor_delay_steps + 2) * model.state_dim()
                + (actuator_delay_steps + 1) * model.input_dim()
                + self.state_delay_steps() * model.state_dim()) as f64,
        })?;
        let disturbance = match &f.disturbance {
            None => None,
            Some(signal) => {
                let target = signal.target().map_err(|why| {
                    Error::input(
                        self.locate(&["disturbance"]),
                        why,
                        "see the README's disturbance section",
                    )
                })?;
                let channel = match target {
                    Target::Joint(joint) => {
                        let joints = model.layout().joints();
                        let Some(j) = joints.iter().position(|n| n == joint) else {
                            return Err(Error::input(
                                self.locate(&["disturbance", "joint"]),
                                format!("the model has no joint `{joint}`"),
                                format!(
                                    "disturbances act on the model's joints: {}",
                                    joints.join(", ")
                                ),
                            ));
                        };
                        Channel::Joint(j)
                    }
                    Target::State(e) => {
                        let n = model.layout().states.len();
                        if e.len() != n || e.iter().any(|v| !v.is_finite()) {
                            return Err(Error::input(
                                self.locate(&["disturbance", "state"]),
                                format!(
                                    "`state` has {} entries; the model has {n} states",
                                    e.len()
                                ),
                                "give the jump direction E with one finite number per state",
                            ));
                        }
                        self.analytic_only(
                            &plants,
                            &["disturbance", "state"],
                            "a state-jump disturbance",
                        )?;
                        Channel::State(DVector::from_column_slice(e))
                    }
                };
                signal.check(f.physics.dt_s).map_err(|why| {
                    Error::input(
                        self.locate(&["disturbance"]),
                        why,
                        "see the README's disturbance section",
                    )
                })?;
                Some(crate::disturbance::Disturbance::sample(
                    signal,
                    channel,
                    steps,
                    f.physics.dt_s,
                ))
            }
        };
        let perturbation = match &f.perturbation {
            None => None,
            Some(p) => Some(self.perturbation(p, model.as_ref(), &plants)?),
        };
        let controller = match &f.disturbance_observer {
            None => controller,
            Some(o) => self.observer(o, model.as_ref(), controller)?,
        };
        let sensing = f
            .sensors
            .as_ref()
            .map(|s| self.sensing(s, model.as_ref()))
            .transpose()?;
        let mut noise = Vec::new();
        if let Some(n) = &f.noise {
            for (name, std) in &n.std {
                let i = self.state_index(model.as_ref(), name, &["noise", "std"])?;
                if !(std.is_finite() && *std >= 0.0) {
                    return Err(Error::input(
                        self.locate(&["noise", "std"]),
                        format!("the noise on `{name}` has standard deviation {std}"),
                        "a finite, non-negative standard deviation in the state's unit",
                    ));
                }
                noise.push((i, *std));
            }
        }
        Ok(Setup {
            noise,
            noise_seed: f.noise.as_ref().map_or(0, |n| n.seed),
            robot,
            model,
            actuated,
            three_rrr,
            x0,
            controller,
            plants,
            steps,
            disturbance,
            perturbation,
            sensing,
            sensor_delay_steps,
            actuator_delay_steps,
        })
    }

    /// The gain matrices of the gains file `file` (relative to the scenario): read as UTF-8
    /// text, every number finite and of sane magnitude (located in the gains file), then parsed.
    fn gains(&self, file: &Path) -> Result<(PathBuf, Vec<DMatrix<f64>>)> {
        let path = normalize(&self.path.parent().unwrap_or(Path::new(".")).join(file));
        let source = crate::tomlfile::read_source(&path, "gains file")
            .map_err(|e| named_at(e, self.locate(&["controller", "gains"])))?;
        crate::tomlfile::numbers::check(&path, &source, limits::gains_bound)?;
        let (_, mats) = crate::design::read_gains(&path)?;
        Ok((path, mats))
    }

    /// A starting state the model derives (the 3-RRR's platform pose, an actuator's currents)
    /// must be inside `[run] state_bound` too, or the run would stop at its first step: an
    /// error at the key it comes from.
    fn default_within_bound(&self, name: &str, value: f64) -> Result<()> {
        let bound = self.file.run.state_bound;
        if value.is_finite() && value.abs() <= bound {
            return Ok(());
        }
        let at = self
            .find(&["model", "platform_pose"])
            .unwrap_or_else(|| self.locate(&["model"]));
        Err(Error::input(
            at,
            format!(
                "the starting state {name} = {value:e} that the model derives is beyond [run] \
                 state_bound = {bound:e}: the run would stop as diverged at its first step"
            ),
            "give a starting pose inside the bound (SI units), or raise [run] state_bound",
        ))
    }

    /// The 3-RRR model starting at `pose`, which must be a reachable platform pose: an error at
    /// `[model] platform_pose` otherwise.
    fn three_rrr_at_pose(
        &self,
        robot: &RobotDescription,
        pose: [f64; 3],
        baumgarte: f64,
    ) -> Result<crate::models::three_rrr::ThreeRrr> {
        let m = crate::models::three_rrr::ThreeRrr::build(robot, pose, baumgarte)?;
        if !m.reaches(pose) {
            return Err(Error::input(
                self.locate(&["model", "platform_pose"]),
                format!(
                    "platform_pose = {pose:?} is out of reach of the legs of {}",
                    robot.path.display()
                ),
                "give a pose [x_p m, y_p m, φ rad] inside the workspace, e.g. the paper's home \
                 [0.31, 0.1789, 1.4811]",
            ));
        }
        Ok(m)
    }

    /// Builds and designs the scenario's controller for `model`.
    fn controller(
        &self,
        model: &Arc<dyn Model>,
        robot: &RobotDescription,
        actuated: Option<&crate::models::actuated::ActuatedModel>,
    ) -> Result<Box<dyn Controller>> {
        let f = &self.file;
        let model = model.clone();
        let controller: Box<dyn Controller> = match &f.controller {
            ControllerSection::Lqr {
                period_s,
                q_diag,
                r_diag,
                design,
                operating_point,
            } => {
                let (n, m) = (model.state_dim(), model.input_dim());
                self.check_weights(q_diag, n, "q_diag", true)?;
                self.check_weights(r_diag, m, "r_diag", false)?;
                let xop = self.state_from_names(
                    model.as_ref(),
                    operating_point,
                    &["controller", "operating_point"],
                )?;
                let design = match design {
                    LqrDesignName::Continuous => LqrDesign::Continuous,
                    LqrDesignName::DiscreteZoh => LqrDesign::DiscreteZoh,
                    LqrDesignName::DiscreteEuler => LqrDesign::DiscreteEuler,
                };
                let q = DMatrix::from_diagonal(&DVector::from_column_slice(q_diag));
                let r = DMatrix::from_diagonal(&DVector::from_column_slice(r_diag));
                let lqr = Lqr::design(
                    model.as_ref(),
                    xop,
                    DVector::zeros(m),
                    &q,
                    &r,
                    design,
                    *period_s,
                )
                .map_err(|e| match e {
                    Error::Design { message, help } => Error::Input {
                        location: self.locate(&["controller"]),
                        message: format!("LQR design failed: {message}"),
                        help,
                    },
                    other => other,
                })?;
                Box::new(lqr)
            }
            ControllerSection::StateFeedback {
                period_s,
                gains,
                k,
                operating_point,
            } => {
                let (n, m) = (model.state_dim(), model.input_dim());
                let k = match (gains, k) {
                    (Some(file), None) => {
                        let (path, mats) = self.gains(file)?;
                        if mats.len() != 1 {
                            return Err(Error::input(self.locate(&["controller", "gains"]), format!("{} holds {} gains (one per T-S rule)", path.display(), mats.len()), "state_feedback applies one gain; PDC gains need a T-S controller with memberships"));
                        }
                        mats.into_iter().next().expect("one gain")
                    }
                    (None, Some(rows)) => crate::design::rows_to_matrix(rows).ok_or_else(|| {
                        Error::input(
                            self.locate(&["controller", "k"]),
                            "controller.k has rows of different lengths",
                            "one row per input, one column per state",
                        )
                    })?,
                    _ => {
                        return Err(Error::input(
                            self.locate(&["controller"]),
                            "state_feedback needs exactly one of `gains` (a file) and `k` (inline)",
                            "write the gains with `loopsim synth SPEC.toml` and name the file here",
                        ))
                    }
                };
                if k.shape() != (m, n) {
                    return Err(Error::input(
                        self.locate(&["controller"]),
                        format!(
                            "the gain is {}×{}; the model needs {m}×{n} (inputs × states)",
                            k.nrows(),
                            k.ncols()
                        ),
                        "design the gain for this model's state and input",
                    ));
                }
                let x0 = self.state_from_names(
                    model.as_ref(),
                    operating_point,
                    &["controller", "operating_point"],
                )?;
                Box::new(StateFeedback {
                    k,
                    x0,
                    u0: DVector::zeros(m),
                    period_s: *period_s,
                })
            }
            ControllerSection::Pdc {
                period_s,
                gains,
                f,
                premise,
                memberships,
            } => {
                let (n, m) = (model.state_dim(), model.input_dim());
                let mats: Vec<DMatrix<f64>> = match (gains, f) {
                    (Some(file), None) => {
                        self.gains(file)?.1
                    }
                    (None, Some(rules)) => rules
                        .iter()
                        .map(|rows| {
                            crate::design::rows_to_matrix(rows).ok_or_else(|| {
                                Error::input(self.locate(&["controller", "f"]), "a gain in controller.f has rows of different lengths", "one row per input, one column per state")
                            })
                        })
                        .collect::<Result<_>>()?,
                    _ => return Err(Error::input(self.locate(&["controller"]), "pdc needs exactly one of `gains` (a file) and `f` (inline)", "write PDC gains with `loopsim synth` (scheme = \"pdc\") and name the file here")),
                };
                if let Some(k) = mats.iter().find(|k| k.shape() != (m, n)) {
                    return Err(Error::input(
                        self.locate(&["controller"]),
                        format!(
                            "a PDC gain is {}×{}; the model needs {m}×{n} (inputs × states)",
                            k.nrows(),
                            k.ncols()
                        ),
                        "design the gains for this model",
                    ));
                }
                memberships.check().map_err(|why| {
                    Error::input(
                        self.locate(&["controller", "memberships"]),
                        why,
                        "see the README's PDC section",
                    )
                })?;
                if memberships.rules() != mats.len() {
                    return Err(Error::input(
                        self.locate(&["controller", "memberships"]),
                        format!(
                            "{} memberships for {} gains",
                            memberships.rules(),
                            mats.len()
                        ),
                        "give one membership per rule",
                    ));
                }
                let names = model.layout().state_names();
                let premise = names.iter().position(|n| n == premise).ok_or_else(|| {
                    Error::input(
                        self.locate(&["controller", "premise"]),
                        format!("unknown state `{premise}`"),
                        format!("the model's states are: {}", names.join(", ")),
                    )
                })?;
                Box::new(crate::control::pdc::Pdc {
                    last_weights: Vec::new(),
                    gains: mats,
                    premise,
                    memberships: memberships.clone(),
                    period_s: *period_s,
                })
            }
            ControllerSection::Pid {
                period_s,
                state,
                rate,
                setpoint,
                kp,
                ki,
                kd,
                output_scale,
            } => {
                let i = self.state_index(model.as_ref(), state, &["controller", "state"])?;
                let r = rate
                    .as_ref()
                    .map(|r| self.state_index(model.as_ref(), r, &["controller", "rate"]))
                    .transpose()?;
                for (v, key) in [
                    (*kp, "kp"),
                    (*ki, "ki"),
                    (*kd, "kd"),
                    (*setpoint, "setpoint"),
                    (*output_scale, "output_scale"),
                ] {
                    if !v.is_finite() {
                        return Err(Error::input(
                            self.locate(&["controller", key]),
                            format!("controller.{key} = {v} is not finite"),
                            "give a finite number",
                        ));
                    }
                }
                Box::new(Pid::new(
                    *period_s,
                    i,
                    r,
                    *setpoint,
                    [*kp, *ki, *kd],
                    *output_scale,
                    0,
                    model.input_dim(),
                ))
            }
            ControllerSection::FuzzyPd {
                period_s,
                state,
                rate,
                error_scale,
                rate_scale,
                output_scale,
            } => {
                let i = self.state_index(model.as_ref(), state, &["controller", "state"])?;
                let r = self.state_index(model.as_ref(), rate, &["controller", "rate"])?;
                for (v, key) in [
                    (*error_scale, "error_scale"),
                    (*rate_scale, "rate_scale"),
                    (*output_scale, "output_scale"),
                ] {
                    if !(v.is_finite() && v > 0.0) {
                        return Err(Error::input(
                            self.locate(&["controller", key]),
                            format!("controller.{key} = {v} must be a positive number"),
                            "the value that maps to full scale (±1) of the rule table",
                        ));
                    }
                }
                Box::new(FuzzyPd::new(
                    *period_s,
                    i,
                    r,
                    [*error_scale, *rate_scale, *output_scale],
                    model.input_dim(),
                ))
            }
            ControllerSection::TsDobPi {
                period_s,
                y_d,
                x0_hat,
                w0_hat,
                controller_decay_per_s,
                observer_decay_per_s,
                theorem1,
            } => {
                let Some(ts) = f
                    .model
                    .ts
                    .as_ref()
                    .filter(|_| f.model.kind == ModelKind::TsPlant)
                else {
                    return Err(Error::input(
                        self.locate(&["controller", "kind"]),
                        "ts_dob_pi needs a ts_plant model (its rules and disturbance model)",
                        "set [model] kind = \"ts_plant\" with [model.ts]",
                    ));
                };
                let plant = crate::models::ts_plant::TsPlant::from_section(ts)
                    .expect("built above as the model");
                let (n, nw) = (plant.n(), plant.nw());
                if x0_hat.len() != n || w0_hat.len() != nw {
                    return Err(Error::input(
                        self.locate(&["controller"]),
                        format!("x0_hat needs {n} entries and w0_hat {nw}"),
                        "the observer's initial estimates of x and w",
                    ));
                }
                for (v, key) in [
                    (*controller_decay_per_s, "controller_decay_per_s"),
                    (*observer_decay_per_s, "observer_decay_per_s"),
                ] {
                    if !(v.is_finite() && v >= 0.0) {
                        return Err(Error::input(
                            self.locate(&["controller", key]),
                            format!("{key} = {v} must be a non-negative decay rate (1/s)"),
                            "closed-loop eigenvalues are placed left of −decay",
                        ));
                    }
                }
                let scalars = match theorem1 {
                    None => None,
                    Some(t) => {
                        if t.mu
                            .iter()
                            .chain(&t.alpha)
                            .chain(&t.beta)
                            .any(|v| !(v.is_finite() && *v > 0.0))
                        {
                            return Err(Error::input(
                                self.locate(&["controller", "theorem1"]),
                                "μ, α and β must be positive and finite",
                                "Theorem 1's scalars are weights: mu = [μ₁, μ₂, μ₃], alpha = [α₁, α₂], beta = [β₁, β₂]",
                            ));
                        }
                        Some(crate::synth::dob_pi::Theorem1Scalars {
                            mu: t.mu,
                            alpha: t.alpha,
                            beta: t.beta,
                        })
                    }
                };
                let z0 =
                    DVector::from_iterator(n + nw, x0_hat.iter().chain(w0_hat.iter()).copied());
                let c = crate::control::ts_dob_pi::TsDobPi::design(
                    plant,
                    *period_s,
                    *y_d,
                    z0,
                    scalars.as_ref(),
                    *controller_decay_per_s,
                    *observer_decay_per_s,
                )
                .map_err(|e| Error::Design {
                    message: format!("the DOB-PI LMIs (Theorem 1) failed: {e}"),
                    help: Some(if scalars.is_some() {
                        "lower the decay rates (near the feasibility boundary the solver may \
                         also fail numerically), or enlarge μ (weaker bounds on y_d and d₂) and \
                         retune α, β"
                            .into()
                    } else {
                        "lower the decay rates (near the feasibility boundary the solver may \
                         also fail numerically)"
                            .into()
                    }),
                })?;
                Box::new(c)
            }
            ControllerSection::DrivePdc {
                period_s,
                reference,
                omega_range_rad_s,
                iq_range_a,
                min_decay_per_s,
                sector_half_angle_deg,
                hinf_weight,
                h2_weight,
                rs_variation,
                bm_variation,
            } => {
                let (act, mech, idx) = self.drive(actuated, reference)?;
                for (v, key) in [
                    (*rs_variation, "rs_variation"),
                    (*bm_variation, "bm_variation"),
                ] {
                    if !(0.0..1.0).contains(&v) {
                        return Err(Error::input(
                            self.locate(&["controller", key]),
                            format!("{key} = {v} is not in [0, 1)"),
                            "a relative variation: 0.5 for ±50 %",
                        ));
                    }
                }
                let premises = crate::models::ipmsm_ts::Premises {
                    omega: *omega_range_rad_s,
                    iq: *iq_range_a,
                };
                for (r, key) in [
                    (omega_range_rad_s, "omega_range_rad_s"),
                    (iq_range_a, "iq_range_a"),
                ] {
                    if !(r[0].is_finite() && r[1].is_finite() && r[0] < r[1]) {
                        return Err(Error::input(
                            self.locate(&["controller", key]),
                            format!("{key} = {r:?} is not an interval"),
                            "give [lo, hi] with lo < hi",
                        ));
                    }
                }
                for (v, key) in [
                    (*min_decay_per_s, "min_decay_per_s"),
                    (*hinf_weight, "hinf_weight"),
                    (*h2_weight, "h2_weight"),
                ] {
                    if !(v.is_finite() && v >= 0.0) {
                        return Err(Error::input(
                            self.locate(&["controller", key]),
                            format!("{key} = {v} must be finite and non-negative"),
                            "a decay rate in 1/s; weights of the H∞ and H2 terms",
                        ));
                    }
                }
                if !(*sector_half_angle_deg > 0.0 && *sector_half_angle_deg < 90.0) {
                    return Err(Error::input(
                        self.locate(&["controller", "sector_half_angle_deg"]),
                        format!("sector_half_angle_deg = {sector_half_angle_deg} is not in (0, 90)"),
                        "the sector |arg(−s)| < angle about the negative real axis (60° for the paper's 2π/3)",
                    ));
                }
                let spec = crate::models::ipmsm_ts::DriveDesignSpec {
                    premises,
                    min_decay_per_s: *min_decay_per_s,
                    sector_half_angle_rad: sector_half_angle_deg.to_radians(),
                    hinf_weight: (*hinf_weight > 0.0).then_some(*hinf_weight),
                    h2_weight: (*h2_weight > 0.0).then_some(*h2_weight),
                    rs_variation: *rs_variation,
                    bm_variation: *bm_variation,
                };
                let design =
                    crate::models::ipmsm_ts::design_pdc(&act.motor, mech, &spec).map_err(|e| {
                        Error::Design {
                        message: format!("the drive's H2/H∞ PDC LMIs failed: {e}"),
                        help: Some(
                            "lower min_decay_per_s, widen the sector or narrow the premise ranges"
                                .into(),
                        ),
                    }
                    })?;
                Box::new(crate::control::drive::DrivePdc::new(
                    *period_s,
                    act.motor.i_max,
                    design.gains,
                    premises,
                    reference.clone(),
                    idx,
                ))
            }
            ControllerSection::DriveFl {
                period_s,
                reference,
                pole_per_s,
                d_pole_per_s,
            } => {
                let (act, mech, idx) = self.drive(actuated, reference)?;
                for (v, key) in [(*pole_per_s, "pole_per_s"), (*d_pole_per_s, "d_pole_per_s")] {
                    if !(v.is_finite() && v > 0.0) {
                        return Err(Error::input(
                            self.locate(&["controller", key]),
                            format!("{key} = {v} must be a positive rate (1/s)"),
                            "the closed-loop pole sits at −rate",
                        ));
                    }
                }
                Box::new(crate::control::drive::DriveFl::new(
                    *period_s,
                    &act.motor,
                    mech,
                    *pole_per_s,
                    *d_pole_per_s,
                    reference.clone(),
                    idx,
                ))
            }
            ControllerSection::JointPid {
                period_s,
                states,
                kp,
                ki,
                kd,
                ellipse,
                fuzzy,
            } => {
                let m = model.input_dim();
                let n_pd = if fuzzy.is_some() { 0 } else { m };
                let sized =
                    |g: &Vec<f64>, n: usize| g.len() == n && g.iter().all(|v| v.is_finite());
                if !sized(ki, m) || !sized(kp, n_pd) || !sized(kd, n_pd) {
                    return Err(Error::input(
                        self.locate(&["controller"]),
                        format!(
                            "joint_pid needs {m} finite ki and {n_pd} finite kp and kd{}",
                            if fuzzy.is_some() {
                                " (the fuzzy schedule gives Kp and Kd)"
                            } else {
                                ""
                            }
                        ),
                        "one entry per input, in input order",
                    ));
                }
                let (positions, rates, traj) =
                    self.ellipse_tracking(model.as_ref(), robot, states, ellipse)?;
                let fuzzy = match fuzzy {
                    None => None,
                    Some(f) => {
                        let sets = crate::fuzzy::membership::Memberships::Triangular {
                            centers: f.error_centers_rad.to_vec(),
                        };
                        let ok = sets.check().is_ok()
                            && f.kp.len() == m
                            && f.kd.len() == m
                            && f.kp.iter().chain(&f.kd).flatten().all(|v| v.is_finite());
                        if !ok {
                            return Err(Error::input(
                                self.locate(&["controller", "fuzzy"]),
                                format!("the FPD schedule needs three increasing error centres and {m} rows of three finite singletons in kp and kd"),
                                "error_centers_rad = [0.0, 0.05, 0.1], kp = [[9.5, 90.0, 200.0], …] (small, medium, big)",
                            ));
                        }
                        Some(crate::control::joint_pid::FuzzyGains {
                            error_sets: sets,
                            kp: f.kp.clone(),
                            kd: f.kd.clone(),
                        })
                    }
                };
                Box::new(crate::control::joint_pid::JointPid::new(
                    *period_s,
                    positions,
                    rates,
                    (0..m).collect(),
                    m,
                    [
                        if kp.is_empty() {
                            vec![0.0; m]
                        } else {
                            kp.clone()
                        },
                        ki.clone(),
                        if kd.is_empty() {
                            vec![0.0; m]
                        } else {
                            kd.clone()
                        },
                    ],
                    traj,
                    fuzzy,
                ))
            }
            ControllerSection::SofPPi {
                period_s,
                states,
                kvp,
                kvi,
                phi0,
                error_scale_rad,
                rate_scale_rad_s,
                k_r,
                phi_range,
                ellipse,
            } => {
                let m = model.input_dim();
                let sized =
                    |g: &Vec<f64>| g.len() == m && g.iter().all(|v| v.is_finite() && *v >= 0.0);
                let scalars = [
                    *error_scale_rad,
                    *rate_scale_rad_s,
                    phi_range[0],
                    phi_range[1],
                ];
                let valid = sized(kvp)
                    && sized(kvi)
                    && sized(phi0)
                    && scalars.iter().all(|v| v.is_finite() && *v > 0.0)
                    && k_r.is_finite()
                    && *k_r >= 0.0
                    && phi_range[0] <= phi_range[1]
                    && phi0
                        .iter()
                        .all(|p| *p >= phi_range[0] && *p <= phi_range[1]);
                if !valid {
                    return Err(Error::input(
                        self.locate(&["controller"]),
                        format!("sof_p_pi needs {m} non-negative kvp, kvi and phi0 (inside phi_range), positive scales and a range [min, max] with min ≤ max"),
                        "see scenarios/three_rrr_sof_p_pi.toml",
                    ));
                }
                let (positions, rates, traj) =
                    self.ellipse_tracking(model.as_ref(), robot, states, ellipse)?;
                Box::new(crate::control::sof_p_pi::SofPPi::new(
                    *period_s,
                    positions,
                    rates,
                    m,
                    [kvp.clone(), kvi.clone()],
                    phi0.clone(),
                    crate::control::sof_p_pi::Tuner {
                        error_scale_rad: *error_scale_rad,
                        rate_scale_rad_s: *rate_scale_rad_s,
                        k_r: *k_r,
                        phi_min: phi_range[0],
                        phi_max: phi_range[1],
                    },
                    traj,
                ))
            }
            ControllerSection::Constant { period_s, u } => {
                let m = model.input_dim();
                if u.len() != m {
                    return Err(Error::input(
                        self.locate(&["controller", "u"]),
                        format!(
                            "controller.u has {} entries; the model has {m} input(s) ({})",
                            u.len(),
                            model.layout().input_names().join(", ")
                        ),
                        "give one value per input",
                    ));
                }
                if u.iter().any(|v| !v.is_finite()) {
                    return Err(Error::input(
                        self.locate(&["controller", "u"]),
                        "controller.u holds a non-finite value",
                        "give finite inputs",
                    ));
                }
                Box::new(ConstantInput {
                    u: DVector::from_column_slice(u),
                    period_s: *period_s,
                })
            }
        };
        Ok(controller)
    }

    /// A design failure (an LMI or Riccati equation without a solution) is a fault of the
    /// `[controller]` section: located there, with the solver's message and hint.
    fn at_controller(&self, e: Error) -> Error {
        match e {
            Error::Design { message, help } => Error::Input {
                location: self.locate(&["controller"]),
                message: format!("controller design failed: {message}"),
                help: help
                    .or_else(|| Some("retune the [controller] section's weights and rates".into())),
            },
            other => other,
        }
    }

    /// The 3-RRR's joint trajectory for the platform ellipse (checked reachable and regular along
    /// a whole period) and the state indices of the tracked joints and their rates.
    fn ellipse_tracking(
        &self,
        model: &dyn Model,
        robot: &RobotDescription,
        states: &[String],
        ellipse: &crate::models::three_rrr::Ellipse,
    ) -> Result<(
        Vec<usize>,
        Vec<usize>,
        crate::control::joint_pid::JointTrajectory,
    )> {
        let Some(robot3) = model_three_rrr(&self.file, robot)? else {
            return Err(Error::input(
                self.locate(&["controller", "kind"]),
                "this controller tracks the 3-RRR's platform ellipse and needs that model",
                "set [model] kind = \"three_rrr\"",
            ));
        };
        if states.len() != model.input_dim() {
            return Err(Error::input(
                self.locate(&["controller", "states"]),
                format!("{} states for {} inputs", states.len(), model.input_dim()),
                "name one joint position state per input, in input order",
            ));
        }
        let at = ["controller", "states"];
        let positions = states
            .iter()
            .map(|n| self.state_index(model, n, &at))
            .collect::<Result<Vec<_>>>()?;
        let rates = states
            .iter()
            .map(|n| self.state_index(model, &format!("{n}_dot"), &at))
            .collect::<Result<Vec<_>>>()?;
        if !(ellipse.period_s > 0.0 && ellipse.period_s.is_finite()) {
            return Err(Error::input(
                self.locate(&["controller", "ellipse"]),
                "the ellipse needs a positive period_s",
                "period_s = 8.0 (the paper's)",
            ));
        }
        for k in 0..=360 {
            let (pose, rate) = ellipse.at(ellipse.period_s * k as f64 / 360.0);
            if robot3.joint_reference(pose, rate).is_none() {
                return Err(Error::input(
                    self.locate(&["controller", "ellipse"]),
                    format!(
                        "the ellipse leaves the workspace (or meets a singularity) at {pose:?}"
                    ),
                    "shrink the amplitudes or move the centre",
                ));
            }
        }
        let e = *ellipse;
        let traj: crate::control::joint_pid::JointTrajectory = Arc::new(move |t| {
            let (pose, rate) = e.at(t);
            let (q, qd) = robot3
                .joint_reference(pose, rate)
                .expect("checked along the whole ellipse");
            crate::control::joint_pid::JointTarget {
                q: q.to_vec(),
                qd: qd.to_vec(),
                point: Some([pose[0], pose[1]]),
            }
        });
        Ok((positions, rates, traj))
    }

    /// What a drive controller needs: the actuated model, the mechanics the design assumes (the
    /// inner model's inertia and friction at rest plus the rotor's) and the state/input indices.
    fn drive<'a>(
        &self,
        act: Option<&'a crate::models::actuated::ActuatedModel>,
        reference: &crate::control::reference::Reference,
    ) -> Result<(
        &'a crate::models::actuated::ActuatedModel,
        crate::models::ipmsm_ts::Mechanics,
        crate::control::drive::DriveIndices,
    )> {
        let Some(act) = act else {
            return Err(Error::input(
                self.locate(&["controller", "kind"]),
                "a drive controller needs a motor: the scenario has no [actuator]",
                "add an [actuator] (an IPMSM on the joint to control)",
            ));
        };
        reference.check().map_err(|why| {
            Error::input(
                self.locate(&["controller", "reference"]),
                why,
                "reference = { kind = \"step\", value = 3.1416, start_s = 0.0 } or { kind = \"square\", value, period_s }",
            )
        })?;
        let l = act.layout();
        let find = |n: &str| l.states.iter().position(|s| s.name == n);
        let theta = l
            .states
            .iter()
            .position(|s| {
                s.joint == l.states[act.velocity].joint
                    && s.quantity == crate::models::Quantity::Position
            })
            .expect("the actuated joint has a position state");
        let idx = crate::control::drive::DriveIndices {
            theta,
            omega: act.velocity,
            id: find("i_d").expect("the actuated model adds i_d"),
            iq: find("i_q").expect("the actuated model adds i_q"),
            vd: act.input,
            inputs: l.inputs.len(),
        };
        Ok((act, crate::models::ipmsm_ts::mechanics_of(act), idx))
    }

    /// Wraps `inner` in the disturbance observer of `[disturbance_observer]`, designed on the
    /// model's linearisation at the origin.
    fn observer(
        &self,
        o: &ObserverSection,
        model: &dyn Model,
        inner: Box<dyn Controller>,
    ) -> Result<Box<dyn Controller>> {
        let at = self.locate(&["disturbance_observer"]);
        let (w, v1, w0) =
            crate::disturbance::exosystem_matrices(&o.w, &o.v, &o.w0_hat).map_err(|why| {
                Error::input(at.clone(), why, "W is n×n; v and w0_hat have n entries")
            })?;
        let (n, m, nw) = (model.state_dim(), model.input_dim(), w.nrows());
        let diag = |d: &[f64], len: usize, key: &str| -> Result<DMatrix<f64>> {
            if d.len() != len || d.iter().any(|x| !(x.is_finite() && *x > 0.0)) {
                return Err(Error::input(
                    self.locate(&["disturbance_observer", key]),
                    format!("{key} needs {len} positive entries"),
                    format!(
                        "{key}: one weight per {}",
                        if key == "qw_diag" {
                            "state of [x; w]"
                        } else {
                            "state"
                        }
                    ),
                ));
            }
            Ok(DMatrix::from_diagonal(&DVector::from_column_slice(d)))
        };
        let qw = diag(&o.qw_diag, n + nw, "qw_diag")?;
        let rv = diag(&o.rv_diag, n, "rv_diag")?;
        let (x0, u0) = (DVector::zeros(n), DVector::zeros(m));
        let (a, b) = crate::models::linearize(model, &x0, &u0);
        let compensation = match (&o.joint, &o.regulated) {
            (None, None) => Compensation::Matched,
            (Some(joint), Some(regulated)) => {
                let joints = model.layout().joints();
                let Some(j) = joints.iter().position(|n| n == joint) else {
                    return Err(Error::input(
                        self.locate(&["disturbance_observer", "joint"]),
                        format!("the model has no joint `{joint}`"),
                        format!(
                            "the observer's disturbance acts on one of: {}",
                            joints.join(", ")
                        ),
                    ));
                };
                // E = ∂f/∂q_j at the origin (the dynamics are affine in the generalized forces).
                let mut q = vec![0.0; joints.len()];
                q[j] = 1.0;
                let e = model.derivative_forced(&x0, &u0, &q) - model.derivative(&x0, &u0);
                if regulated.len() != m {
                    return Err(Error::input(
                        self.locate(&["disturbance_observer", "regulated"]),
                        format!("{} regulated states for {m} inputs", regulated.len()),
                        "name one state per input to hold at zero against the disturbance",
                    ));
                }
                let mut c = DMatrix::zeros(m, n);
                for (row, name) in regulated.iter().enumerate() {
                    let i =
                        self.state_index(model, name, &["disturbance_observer", "regulated"])?;
                    c[(row, i)] = 1.0;
                }
                Compensation::Regulated {
                    e: DMatrix::from_column_slice(n, 1, e.as_slice()),
                    regulated: c,
                }
            }
            _ => {
                return Err(Error::input(
                    at,
                    "`joint` and `regulated` go together",
                    "give both (an unmatched disturbance on that joint, the states to hold at \
                     zero) or neither (a disturbance matched with the first input)",
                ))
            }
        };
        crate::control::dob::DisturbanceObserver::design(
            inner,
            &a,
            &b,
            &w,
            &v1,
            &compensation,
            w0,
            &qw,
            &rv,
        )
        .map(|c| Box::new(c) as Box<dyn Controller>)
        .map_err(|why| {
            Error::input(
                self.locate(&["disturbance_observer"]),
                format!("cannot design the disturbance observer: {why}"),
                "check the exosystem, the weights and the regulated states",
            )
        })
    }

    /// Resolves `[sensors]` to state indices and checks its numbers.
    fn sensing(
        &self,
        s: &crate::sensing::SensorsSection,
        model: &dyn Model,
    ) -> Result<crate::sensing::SensingSpec> {
        let i = &s.imu;
        let at = |k: &'static str| ["sensors", "imu", k];
        let position = self.state_index(model, &i.position, &at("position"))?;
        let angle = self.state_index(model, &i.angle, &at("angle"))?;
        let position_rate =
            self.state_index(model, &format!("{}_dot", i.position), &at("position"))?;
        let angle_rate = self.state_index(model, &format!("{}_dot", i.angle), &at("angle"))?;
        for (v, key) in [
            (i.gyro_noise_std_rad_s, "gyro_noise_std_rad_s"),
            (i.accel_noise_std_m_s2, "accel_noise_std_m_s2"),
        ] {
            if !(v.is_finite() && v >= 0.0) {
                return Err(Error::input(
                    self.locate(&at(key)),
                    format!("{key} = {v} must be finite and non-negative"),
                    "a standard deviation in the key's unit",
                ));
            }
        }
        for (v, key) in [
            (i.height_m, "height_m"),
            (i.gyro_bias_rad_s, "gyro_bias_rad_s"),
        ] {
            if !v.is_finite() {
                return Err(Error::input(
                    self.locate(&at(key)),
                    format!("{key} = {v} is not finite"),
                    "give a finite number",
                ));
            }
        }
        if let Some(k) = &s.kalman {
            if !(k.q_rad2.is_finite()
                && k.q_rad2 >= 0.0
                && k.rho_rad2.is_finite()
                && k.rho_rad2 > 0.0)
            {
                return Err(Error::input(
                    self.locate(&["sensors", "kalman"]),
                    format!(
                        "q_rad2 = {} and rho_rad2 = {} must be variances (q ≥ 0, ρ > 0)",
                        k.q_rad2, k.rho_rad2
                    ),
                    "for example q_rad2 = 1e-6, rho_rad2 = 1e-3",
                ));
            }
        }
        Ok(crate::sensing::SensingSpec {
            position,
            angle,
            position_rate,
            angle_rate,
            imu: i.clone(),
            kalman: s.kalman.clone(),
            gravity: self.file.world.gravity_m_s2,
        })
    }

    /// A `[loop]` delay in physics steps, from seconds or controller samples (not both).
    fn delay_steps(
        &self,
        seconds: Option<f64>,
        samples: Option<usize>,
        which: &str,
        period_s: f64,
    ) -> Result<usize> {
        let dt = self.file.physics.dt_s;
        let key_s = format!("{which}_delay_s");
        let steps = match (seconds, samples) {
            (Some(_), Some(_)) => Err(Error::input(
                self.locate(&["loop", &key_s]),
                format!("both {which}_delay_s and {which}_delay_samples are given"),
                "give the delay one way",
            )),
            (Some(d), None) => {
                let ratio = d / dt;
                if d.is_finite()
                    && d >= 0.0
                    && (ratio - ratio.round()).abs() < 1e-9 * ratio.max(1.0)
                {
                    Ok(ratio.round() as usize)
                } else {
                    Err(Error::input(
                        self.locate(&["loop", &key_s]),
                        format!("{key_s} = {d} must be a non-negative whole multiple of the physics step {dt} s"),
                        format!("or give {which}_delay_samples in controller periods"),
                    ))
                }
            }
            (None, Some(n)) => n
                .checked_mul((period_s / dt).round() as usize)
                .ok_or_else(|| {
                    Error::input(
                        self.locate(&["loop", &format!("{which}_delay_samples")]),
                        format!("{which}_delay_samples = {n} overflows the step count"),
                        "give a delay shorter than the run",
                    )
                }),
            (None, None) => Ok(0),
        };
        steps.and_then(|steps| {
            self.within_run(steps, &["loop", &key_s], &format!("{which}_delay_samples"))
        })
    }

    /// A delay of `steps` physics steps must fit in the run (a longer one never acts and would
    /// only hold a buffer of states); an error at `keys` (or at `alt`, the other spelling).
    fn within_run(&self, steps: usize, keys: &[&str], alt: &str) -> Result<usize> {
        if steps <= self.steps() {
            return Ok(steps);
        }
        let loc = self
            .find(keys)
            .unwrap_or_else(|| self.locate(&[keys[0], alt]));
        Err(Error::input(
            loc,
            format!(
                "a delay of {steps} physics steps is longer than the run ({} steps)",
                self.steps()
            ),
            "give a delay shorter than [run] duration_s",
        ))
    }

    /// The run's physics steps (duration over step, rounded; bounded by the work budget).
    pub fn steps(&self) -> usize {
        (self.file.run.duration_s / self.file.physics.dt_s).round() as usize
    }

    /// `[perturbation] state_delay` in physics steps (0 without one; checked in `perturbation`).
    fn state_delay_steps(&self) -> usize {
        self.file
            .perturbation
            .as_ref()
            .and_then(|p| p.state_delay.as_ref())
            .map_or(0, |d| {
                let r = d.delay_s / self.file.physics.dt_s;
                if r.is_finite() && r >= 0.0 {
                    r.round() as usize
                } else {
                    0
                }
            })
    }

    /// Series recorded per plant: states, commands and applied inputs, 7 numbers per link pose,
    /// the disturbance, the controller's signals (8 more allowed for signals that appear only once
    /// it runs and for an observer around it) and the IMU's four.
    fn series_per_plant(
        &self,
        model: &dyn Model,
        robot: &RobotDescription,
        controller: &dyn Controller,
    ) -> f64 {
        let links = robot.urdf.links.len();
        let sensors = if self.file.sensors.is_some() { 4 } else { 0 };
        (1 + model.state_dim()
            + 2 * model.input_dim()
            + 7 * links
            + 1
            + controller.signals().len()
            + 8
            + sensors) as f64
    }

    /// What the run keeps in memory within [`limits::MEMORY_BUDGET_BYTES`], before it runs.
    fn check_memory(&self, m: &limits::MemoryEstimate) -> Result<()> {
        let bytes = m.bytes();
        if bytes <= limits::MEMORY_BUDGET_BYTES {
            return Ok(());
        }
        let at: &[&str] = if self.find(&["recording", "every"]).is_some() {
            &["recording", "every"]
        } else {
            &["run", "duration_s"]
        };
        let mib = |b: f64| b / (1024.0 * 1024.0);
        let every = match m.every_that_fits() {
            Some(e) => format!("set [recording] every = {e} (or more), or "),
            None => String::new(),
        };
        Err(Error::input(
            self.locate(at),
            format!(
                "the run would hold {:.0} MiB: {:.0} recorded samples × {} series × {} plant(s) \
                 × 8 bytes + {:.0} values per step × {} steps; the budget is {:.0} MiB",
                mib(bytes),
                m.samples,
                m.series,
                m.plants,
                m.per_step_values,
                m.steps,
                mib(limits::MEMORY_BUDGET_BYTES)
            ),
            format!("{every}shorten [run] duration_s or lengthen [physics] dt_s"),
        ))
    }

    /// Resolves `[perturbation]` to state indices and physics steps.
    fn perturbation(
        &self,
        p: &PerturbationSection,
        model: &dyn Model,
        plants: &[PlantKind],
    ) -> Result<Perturbation> {
        self.analytic_only(plants, &["perturbation"], "a model perturbation")?;
        let names = model.layout().state_names();
        let index = |name: &str, keys: &[&str]| -> Result<usize> {
            names.iter().position(|n| n == name).ok_or_else(|| {
                Error::input(
                    self.locate(keys),
                    format!("unknown state `{name}`"),
                    format!("the model's states are: {}", names.join(", ")),
                )
            })
        };
        let finite = |v: f64, keys: &[&str]| -> Result<()> {
            if v.is_finite() {
                Ok(())
            } else {
                Err(Error::input(
                    self.locate(keys),
                    format!("{} = {v} is not finite", keys.join(".")),
                    "give a finite number",
                ))
            }
        };
        let mut delta_a = Vec::new();
        for (k, t) in p.delta_a.iter().enumerate() {
            let ks = k.to_string();
            let at = |key: &'static str| ["perturbation", "delta_a", ks.as_str(), key];
            let r = index(&t.row, &at("row"))?;
            let c = index(&t.col, &at("col"))?;
            finite(t.amplitude_per_s, &at("amplitude_per_s"))?;
            finite(t.omega_rad_s, &at("omega_rad_s"))?;
            finite(t.phase_rad, &at("phase_rad"))?;
            delta_a.push((r, c, t.amplitude_per_s, t.omega_rad_s, t.phase_rad));
        }
        let (mut delay_steps, mut delay_terms) = (0, Vec::new());
        if let Some(d) = &p.state_delay {
            let dt = self.file.physics.dt_s;
            let ratio = d.delay_s / dt;
            if !(d.delay_s.is_finite()
                && d.delay_s > 0.0
                && (ratio - ratio.round()).abs() < 1e-9 * ratio.max(1.0))
            {
                return Err(Error::input(
                    self.locate(&["perturbation", "state_delay", "delay_s"]),
                    format!(
                        "delay_s = {} must be a positive whole multiple of the physics step {dt} s",
                        d.delay_s
                    ),
                    "the paper's τ samples of T = 0.1 s: delay_s = 0.1·τ",
                ));
            }
            delay_steps = self.within_run(
                ratio.round() as usize,
                &["perturbation", "state_delay", "delay_s"],
                "state_delay",
            )?;
            for (k, t) in d.terms.iter().enumerate() {
                let ks = k.to_string();
                let r = index(
                    &t.row,
                    &["perturbation", "state_delay", "terms", &ks, "row"],
                )?;
                let c = index(
                    &t.col,
                    &["perturbation", "state_delay", "terms", &ks, "col"],
                )?;
                finite(
                    t.gain_per_s,
                    &["perturbation", "state_delay", "terms", &ks, "gain_per_s"],
                )?;
                delay_terms.push((r, c, t.gain_per_s));
            }
        }
        Ok(Perturbation {
            delta_a,
            delay_steps,
            delay_terms,
        })
    }

    /// Model-only terms (state jumps, perturbations of A, a delayed state) have no physical
    /// counterpart: they need a run of the analytic plant alone.
    fn analytic_only(&self, plants: &[PlantKind], keys: &[&str], what: &str) -> Result<()> {
        if plants.contains(&PlantKind::Physics) {
            return Err(Error::input(
                self.locate(keys),
                format!("{what} acts on the analytic model only, and this run includes the physics plant"),
                "set [run] plants = [\"analytic\"], or give the physics plant a force: [disturbance] joint = \"...\"",
            ));
        }
        Ok(())
    }

    fn check_weights(&self, w: &[f64], len: usize, key: &str, allow_zero: bool) -> Result<()> {
        if w.len() != len {
            return Err(Error::input(
                self.locate(&["controller", key]),
                format!(
                    "controller.{key} has {} entries; the model needs {len}",
                    w.len()
                ),
                "give one weight per state (q_diag) or input (r_diag)",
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
                self.locate(&["controller", key]),
                format!("controller.{key} = {w:?} has an entry that is not {need}"),
                format!("LQR weights in {key} must be finite and {need}"),
            ));
        }
        Ok(())
    }

    /// The index of the state `name`, or an error at `keys` listing the model's states.
    fn state_index(&self, model: &dyn Model, name: &str, keys: &[&str]) -> Result<usize> {
        let names = model.layout().state_names();
        names.iter().position(|n| n == name).ok_or_else(|| {
            Error::input(
                self.locate(keys),
                format!("unknown state `{name}`"),
                format!("the model's states are: {}", names.join(", ")),
            )
        })
    }

    fn state_from_names(
        &self,
        model: &dyn Model,
        values: &BTreeMap<String, f64>,
        keys: &[&str],
    ) -> Result<DVector<f64>> {
        let names = model.layout().state_names();
        let mut x = DVector::zeros(names.len());
        for (name, value) in values {
            let mut at = keys.to_vec();
            at.push(name);
            let Some(i) = names.iter().position(|n| n == name) else {
                return Err(Error::input(
                    self.locate(&at),
                    format!("unknown state `{name}`"),
                    format!("the model's states are: {}", names.join(", ")),
                ));
            };
            if !value.is_finite() {
                return Err(Error::input(
                    self.locate(&at),
                    format!("{name} = {value} is not finite"),
                    "give a finite number in the state's SI unit",
                ));
            }
            let bound = self.file.run.state_bound;
            if value.abs() > bound {
                return Err(Error::input(
                    self.locate(&at),
                    format!("{name} = {value:e} is beyond [run] state_bound = {bound:e}: the run would stop as diverged at its first step"),
                    "give a state inside the bound (SI units), or raise [run] state_bound",
                ));
            }
            x[i] = *value;
        }
        Ok(x)
    }
}

/// Removes `.` and `dir/..` pairs without touching the file system (for readable messages).
pub(crate) fn normalize(path: &Path) -> PathBuf {
    use std::path::Component;
    let mut out: Vec<Component> = Vec::new();
    for c in path.components() {
        match c {
            Component::CurDir => {}
            Component::ParentDir if matches!(out.last(), Some(Component::Normal(_))) => {
                out.pop();
            }
            other => out.push(other),
        }
    }
    if out.is_empty() {
        PathBuf::from(".")
    } else {
        out.iter().collect()
    }
}

/// A file the scenario names could not be read: the help says where the scenario names it.
fn named_at(e: Error, at: Location) -> Error {
    match e {
        Error::Io {
            action,
            path,
            source,
            ..
        } => Error::Io {
            action,
            path,
            help: Some(format!(
                "the scenario names it at {at}; paths are relative to the scenario file"
            )),
            source,
        },
        other => other,
    }
}
