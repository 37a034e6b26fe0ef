//! Scenario files (TOML): which model, which plants, which controller, for how long, recorded where.
//!
//! Keys carry their unit as a suffix (`_s` seconds, `_m_s2` metres per second squared). Unknown
//! keys and impossible values are rejected with the file, the line and a hint. Paths inside a
//! scenario are relative to the scenario file.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use nalgebra::DVector;
use serde::Deserialize;

use crate::context::{state_from_names, ControllerContext, FileContext, Parts, RobotContext};
use crate::control::Controller;
use crate::error::{Error, Location, Result};
use crate::models::Model;
use crate::perturbation::Perturbation;
use crate::plant::PlantKind;
use crate::robot::edit::UrdfEdits;
use crate::robot::RobotDescription;
use crate::robots::{BuiltRobot, PhysicsSide};

pub use crate::controllers::ControllerSection;
pub use crate::robots::ModelSection;

mod check;
pub use check::whole_steps;
pub mod limits;
mod loop_parts;

/// The file as written.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ScenarioFile {
    /// A short name for summaries and the recording's application id.
    pub name: Option<String>,
    pub description: Option<String>,
    /// `[model]`; `kind` defaults to the generic model of the URDF.
    #[serde(deserialize_with = "crate::robots::deserialize_model")]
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
    /// A disturbance observer around the controller (the anti-disturbance T-S chapter's composite
    /// observer, eq. (17.11)): u = κ(x) − V ŵ.
    pub disturbance_observer: Option<ObserverSection>,
    /// A simulated IMU and tilt filter between the plant and the controller.
    pub sensors: Option<crate::sensing::SensorsSection>,
    /// Delays in the loop, for any plant and controller.
    #[serde(default, rename = "loop")]
    pub loop_delays: LoopSection,
    /// An IPMSM driving one joint (Azimi et al. 2012): its input becomes the voltages v_d, v_q.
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

/// `tracking_error_max = { STATE = { reference = "SIGNAL", max = E, after_s = T } }`: from time T
/// on, |state − the controller's signal| stays ≤ E (for example `q1` against `q_d1`, `theta`
/// against `reference`).
#[derive(Clone, Debug, serde::Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct TrackingBound {
    /// The controller signal (`series/{plant}/controller/{name}`) the state must follow.
    pub reference: String,
    /// Largest |state − reference| allowed (state units).
    pub max: f64,
    /// Start of the checked window, s (default 0).
    #[serde(default)]
    pub after_s: f64,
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
            self_collision: self.physics.self_collision,
            mesh_collision: self.physics.mesh_collision,
            boxes: self.world.boxes.clone(),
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
    pub tracking_error_max: BTreeMap<String, TrackingBound>,
    /// Whether the run may stop early (default: a divergence fails the test).
    #[serde(default)]
    pub allow_divergence: bool,
}

fn default_band() -> f64 {
    0.01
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
    /// Fixed boxes (tables, steps, walls) in the physics plant's world, `[[world.boxes]]`.
    #[serde(default)]
    pub boxes: Vec<crate::plant::physics::WorldBox>,
    /// The twin's floor contact (a floating base's): normal stiffness k, N/m. The physics'
    /// contact is rapier's own (rigid, with its solver's small penetration).
    #[serde(default = "default_contact_stiffness")]
    pub contact_stiffness_n_m: f64,
    /// The twin's floor contact: normal damping c, N·s/m.
    #[serde(default = "default_contact_damping")]
    pub contact_damping_n_s_m: f64,
}

/// 1e5 N/m: a 2.5 kg quadruped rests 0.06 mm deep on four feet (rapier's resting penetration
/// is of the order of its allowed error, below a millimetre), and the contact's period
/// 2π √(m/k) stays above a few RK4 substeps for the lightest foot.
fn default_contact_stiffness() -> f64 {
    1e5
}

/// 500 N·s/m: about critical, 2 √(k m), for the ~0.6 kg a quadruped's foot carries at
/// k = 1e5 N/m, so that a landing does not bounce (rapier's contacts are inelastic).
fn default_contact_damping() -> f64 {
    500.0
}

fn default_gravity() -> f64 {
    9.81
}

impl Default for WorldSection {
    fn default() -> Self {
        Self {
            gravity_m_s2: default_gravity(),
            floor_friction: None,
            boxes: Vec::new(),
            contact_stiffness_n_m: default_contact_stiffness(),
            contact_damping_n_s_m: default_contact_damping(),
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
    /// Whether the robot's links collide with each other (off, as in MuJoCo, PyBullet and
    /// Gazebo; then the links of a joint and links overlapping at the start never touch).
    #[serde(default)]
    pub self_collision: bool,
    /// What a `<collision>` mesh becomes: `hull` (default), `decomposition` or `trimesh`.
    #[serde(default)]
    pub mesh_collision: crate::plant::physics::MeshCollision,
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
            self_collision: false,
            mesh_collision: Default::default(),
        }
    }
}

#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RecordingSection {
    /// Where to save the `.rrd` (relative to the working directory); `--out` overrides it.
    pub path: Option<PathBuf>,
    /// Record every n-th physics step.
    #[serde(default = "default_every")]
    pub every: usize,
    /// Record a sample every this many seconds (a whole number of physics steps; instead of
    /// `every`). Decimates what is recorded, not what is simulated.
    pub every_s: Option<f64>,
}

impl RecordingSection {
    /// The physics steps between recorded samples (`every_s` over the step, or `every`).
    pub fn every_steps(&self, dt_s: f64) -> usize {
        match self.every_s {
            Some(s) => (s / dt_s).round().max(1.0) as usize,
            None => self.every,
        }
    }
}

fn default_every() -> usize {
    1
}

impl Default for RecordingSection {
    fn default() -> Self {
        Self {
            path: None,
            every: default_every(),
            every_s: None,
        }
    }
}

/// A scenario read from disk, with its text kept for error locations and the recording.
#[derive(Clone, Debug)]
pub struct Scenario {
    pub path: PathBuf,
    pub source: String,
    pub file: ScenarioFile,
    /// Changes to the numbers of the robot's URDF (a sweep's `urdf.…` axes; none for a file).
    pub urdf_edits: UrdfEdits,
}

/// Everything a run needs, built and checked from a scenario.
pub struct Setup {
    pub robot: Arc<RobotDescription>,
    pub model: Arc<dyn Model>,
    /// How the physics plant is built (the robot's body tree, wrapped where it needs it).
    pub physics: Arc<dyn PhysicsSide>,
    /// Typed parts of the model (the 3-RRR's kinematics, the actuated model of an `[actuator]`).
    pub parts: Parts,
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
    /// What the run holds in memory if it keeps its traces (checked by
    /// [`Scenario::check_kept_traces`]).
    pub memory: limits::MemoryEstimate,
    /// RK4 substeps of the analytic plant per physics step
    /// ([`crate::plant::analytic::stable_substeps`]).
    pub analytic_substeps: usize,
}

impl Setup {
    /// The loop options of a scenario run with this setup.
    pub fn loop_options(&self, f: &ScenarioFile) -> crate::sim::LoopOptions {
        crate::sim::LoopOptions {
            steps: self.steps,
            record_every: f.recording.every_steps(f.physics.dt_s),
            state_bound: f.run.state_bound,
            sensor_delay_steps: self.sensor_delay_steps,
            actuator_delay_steps: self.actuator_delay_steps,
            noise: self.noise.clone(),
            noise_seed: self.noise_seed,
            realtime: None,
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
            urdf_edits: Default::default(),
        };
        s.check()?;
        Ok(s)
    }

    /// The scenario file as the specs see it (to locate keys and resolve files).
    pub fn file_context(&self) -> FileContext<'_> {
        FileContext {
            path: &self.path,
            source: &self.source,
        }
    }

    /// The location of the value at exactly `keys`, if the file writes that key.
    pub fn find(&self, keys: &[&str]) -> Option<Location> {
        self.file_context().find(keys)
    }

    /// The location of the value at a dotted key path, e.g. `["physics", "dt_s"]`.
    pub fn locate(&self, keys: &[&str]) -> Location {
        self.file_context().locate(keys)
    }

    /// The controller's sample period, s.
    pub fn controller_period(&self) -> f64 {
        self.file.controller.spec().period_s()
    }

    /// The URDF path, resolved relative to the scenario file.
    pub fn urdf_path(&self) -> Option<PathBuf> {
        self.file
            .model
            .spec()
            .urdf()
            .map(|u| self.file_context().resolve(u))
    }

    /// The display name of the scenario.
    pub fn name(&self) -> String {
        self.file.name.clone().unwrap_or_else(|| {
            self.path
                .file_stem()
                .map_or("scenario".into(), |s| s.to_string_lossy().into_owned())
        })
    }

    /// The plants the run steps.
    pub fn plants(&self) -> Vec<PlantKind> {
        self.file.run.plants.iter().map(|p| p.kind()).collect()
    }

    /// Builds the robot (its spec, then an `[actuator]` on it), the initial state and the
    /// controller (its spec, then a disturbance observer around it), and resolves the loop's
    /// other sections to indices and steps.
    pub fn build(&self) -> Result<Setup> {
        let plants = self.plants();
        let built = self.robot(&plants, &self.urdf_edits)?;
        let x0 = self.initial_state(built.model.as_ref())?;
        // Changes to the URDF are the plants' truth; unless they say otherwise, the controller
        // is designed on the robot as its file describes it (a robustness study).
        let nominal = match self.urdf_edits.is_empty() || self.urdf_edits.redesign {
            true => None,
            false => Some(self.robot(&plants, &Default::default())?),
        };
        let designed_on = nominal.as_ref().unwrap_or(&built);
        let cx = ControllerContext {
            file: self.file_context(),
            robot: &designed_on.robot,
            model: &designed_on.model,
            parts: &designed_on.parts,
            state_bound: self.file.run.state_bound,
        };
        let controller = self
            .file
            .controller
            .spec()
            .build(&cx)
            .map_err(|e| self.at_controller(e))?;
        let parts = self.loop_parts(&built, controller.as_ref(), &plants)?;
        let model = designed_on.model.as_ref();
        let controller = match &self.file.disturbance_observer {
            None => controller,
            Some(o) => self.observer(o, model, controller)?,
        };
        let analytic_substeps = crate::plant::analytic::stable_substeps(
            built.model.as_ref(),
            &x0,
            self.file.physics.dt_s,
            built.max_step_s,
        );
        Ok(Setup {
            analytic_substeps,
            noise: parts.noise,
            memory: parts.memory,
            noise_seed: self.file.noise.as_ref().map_or(0, |n| n.seed),
            x0,
            controller,
            steps: self.steps(),
            disturbance: parts.disturbance,
            perturbation: parts.perturbation,
            sensing: parts.sensing,
            sensor_delay_steps: parts.sensor_delay_steps,
            actuator_delay_steps: parts.actuator_delay_steps,
            plants,
            robot: built.robot,
            model: built.model,
            physics: built.physics,
            parts: built.parts,
        })
    }

    /// The robot of `[model]`, with the motor of `[actuator]` on it if there is one.
    fn robot(&self, plants: &[PlantKind], urdf_edits: &UrdfEdits) -> Result<BuiltRobot> {
        let cx = RobotContext {
            file: self.file_context(),
            gravity_m_s2: self.file.world.gravity_m_s2,
            plants,
            urdf_edits,
            floor: self.floor_contact()?,
        };
        let built = self.file.model.spec().build(&cx)?;
        match &self.file.actuator {
            None => Ok(built),
            Some(a) => crate::robots::actuator::apply(a, &cx.file, built),
        }
    }

    /// `[world]`'s floor and the twin's contact law on it (checked: positive stiffness,
    /// non-negative damping).
    fn floor_contact(&self) -> Result<Option<crate::models::rigid::contact::ContactLaw>> {
        let w = &self.file.world;
        for (key, v, zero_ok) in [
            ("contact_stiffness_n_m", w.contact_stiffness_n_m, false),
            ("contact_damping_n_s_m", w.contact_damping_n_s_m, true),
        ] {
            if !(v.is_finite() && (v > 0.0 || zero_ok && v == 0.0)) {
                return Err(self.file_context().error(
                    &["world", key],
                    format!("{key} = {v} must be a positive number (N/m, N·s/m)"),
                    "remove it for the default (1e5 N/m and 500 N·s/m)",
                ));
            }
        }
        Ok(w.floor_friction
            .map(|mu| crate::models::rigid::contact::ContactLaw {
                stiffness_n_m: w.contact_stiffness_n_m,
                damping_n_s_m: w.contact_damping_n_s_m,
                friction: mu,
            }))
    }

    /// The initial state: `[initial]` by state name, the model's default for the others (each
    /// within `[run] state_bound`).
    fn initial_state(&self, model: &dyn Model) -> Result<DVector<f64>> {
        let f = self.file_context();
        let bound = self.file.run.state_bound;
        let names = model.layout().state_names();
        // A floating base's orientation may be given as roll, pitch and yaw (rad).
        let floating = names.iter().any(|n| n == "base_qw");
        let mut given = self.file.initial.clone();
        let rpy: Vec<f64> = ["base_roll", "base_pitch", "base_yaw"]
            .iter()
            .map(|k| {
                if floating {
                    given.remove(*k).unwrap_or(0.0)
                } else {
                    0.0
                }
            })
            .collect();
        let mut x0 = state_from_names(&f, model, &given, &["initial"], bound)?;
        let defaults = model.default_state();
        for (i, name) in names.iter().enumerate() {
            if !given.contains_key(name) {
                x0[i] = defaults[i];
                self.default_within_bound(name, defaults[i])?;
            }
        }
        if rpy.iter().any(|a| *a != 0.0) {
            if let Some(k) = ["base_qw", "base_qx", "base_qy", "base_qz"]
                .iter()
                .find(|k| given.contains_key(**k))
            {
                return Err(f.error(
                    &["initial", k],
                    "[initial] gives the base's orientation twice: as a quaternion and as roll, pitch, yaw",
                    "give one of the two",
                ));
            }
            let q = nalgebra::UnitQuaternion::from_euler_angles(rpy[0], rpy[1], rpy[2]);
            let at = names.iter().position(|n| n == "base_qw").unwrap_or(0);
            let (w, v) = (q.w, q.imag());
            let sign = if w < 0.0 { -1.0 } else { 1.0 };
            for (k, c) in [w, v.x, v.y, v.z].into_iter().enumerate() {
                x0[at + k] = sign * c;
            }
        } else if floating {
            // A quaternion given by hand: unit, or an error at its keys.
            let at = names.iter().position(|n| n == "base_qw").unwrap_or(0);
            let norm = (0..4).map(|k| x0[at + k] * x0[at + k]).sum::<f64>().sqrt();
            if (norm - 1.0).abs() > 1e-6 {
                return Err(f.error(
                    &["initial", "base_qw"],
                    format!("the base's quaternion (base_qw, base_qx, base_qy, base_qz) has norm {norm}, not 1"),
                    "give a unit quaternion, or base_roll, base_pitch, base_yaw (rad) instead",
                ));
            }
        }
        for (i, lo, hi) in model.position_limits() {
            let v = x0[i];
            if self.file.initial.contains_key(&names[i]) && !(lo..=hi).contains(&v) {
                return Err(self.file_context().error(
                    &["initial", &names[i]],
                    format!(
                        "{} = {v} is outside the joint's position limits [{lo}, {hi}] (the URDF's <limit>): the physics would push it back at once and the plants would start apart",
                        names[i]
                    ),
                    "start the joint inside its limits (leave it out to start at the limit nearest 0)",
                ));
            }
        }
        self.closures_shut(model, &x0)?;
        Ok(x0)
    }

    /// A closed chain must start assembled: rapier's loop joint would snap an open loop shut in
    /// the first steps (the 3-RRR from all zeros: 2e19 rad at step 3) while the twin holds the
    /// gap, so the plants could never agree. An error at `[initial]` naming the loop and its
    /// gap, with a nearby assembled start to copy.
    fn closures_shut(&self, model: &dyn Model, x0: &DVector<f64>) -> Result<()> {
        let Some(gap) = model.closure_gap(x0) else {
            return Ok(());
        };
        if gap.gap_m <= CLOSURE_GAP_M {
            return Ok(());
        }
        let names = model.layout().state_names();
        let help = match &gap.assembled {
            Some(x) => format!(
                "start from an assembled configuration; one near this start: [initial] {}",
                names
                    .iter()
                    .zip(x.iter())
                    .zip(x0.iter())
                    .filter(|((n, _), _)| !n.ends_with("_dot"))
                    .map(|((n, v), _)| format!("{n} = {v:.15}"))
                    .collect::<Vec<_>>()
                    .join(", ")
            ),
            None => "start from an assembled configuration (no assembly was found near this start)"
                .to_string(),
        };
        let key: &[&str] = if self.file.initial.is_empty() {
            &["model", "urdf"]
        } else {
            &["initial"]
        };
        Err(self.file_context().error(
            key,
            format!(
                "the starting coordinates leave loop closure `{}` open by {:.3e} m (the URDF's \
                 <loop_closure>): the physics would snap it shut in its first steps and the plants \
                 would start apart",
                gap.name, gap.gap_m
            ),
            help,
        ))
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

    /// The run's physics steps (duration over step, rounded; bounded by the work budget).
    pub fn steps(&self) -> usize {
        (self.file.run.duration_s / self.file.physics.dt_s).round() as usize
    }
}

/// The largest loop-closure gap a start may leave, m. Measured on the bundled 3-RRR release
/// (8 s): started assembled (gap 5e-16 m) the plants end 3.6e-6 rad apart on base_1; from its
/// angles rounded to four decimals (gap 3.6e-5 m) 7.4e-5 rad apart, twenty times more. A gap of
/// 1e-6 m, scaled alike, adds about 2e-6 rad: below the physics' own first-order error.
const CLOSURE_GAP_M: f64 = 1e-6;

/// Removes `.` and `dir/..` pairs without touching the file system (for readable messages).
pub(crate) fn normalize(path: &Path) -> PathBuf {
    crate::context::normalize(path)
}
