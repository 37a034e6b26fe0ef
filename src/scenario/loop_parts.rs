//! The parts of the loop around plant and controller, resolved from their sections to state
//! indices and physics steps: loop delays, measurement noise, a disturbance, model
//! perturbations, simulated sensors, a disturbance observer around the controller — and the
//! memory the run will hold, checked before it runs.

use nalgebra::{DMatrix, DVector};

use super::{limits, ObserverSection, Scenario};
use crate::control::dob::Compensation;
use crate::control::Controller;
use crate::disturbance::{Channel, Target};
use crate::error::{Error, Result};
use crate::models::Model;
use crate::perturbation::{Perturbation, PerturbationSection};
use crate::plant::PlantKind;
use crate::robot::RobotDescription;
use crate::robots::BuiltRobot;

/// The loop's parts of a scenario, resolved.
pub(super) struct LoopParts {
    pub sensor_delay_steps: usize,
    pub actuator_delay_steps: usize,
    pub disturbance: Option<crate::disturbance::Disturbance>,
    pub perturbation: Option<Perturbation>,
    pub sensing: Option<crate::sensing::SensingSpec>,
    pub noise: Vec<(usize, f64)>,
    pub memory: limits::MemoryEstimate,
}

impl Scenario {
    /// Resolves the loop's sections for the robot and controller built from this scenario.
    pub(super) fn loop_parts(
        &self,
        built: &BuiltRobot,
        controller: &dyn Controller,
        plants: &[PlantKind],
    ) -> Result<LoopParts> {
        let f = &self.file;
        let model = built.model.as_ref();
        let period = self.controller_period();
        let steps = self.steps();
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
        let memory = limits::MemoryEstimate {
            samples: (steps / f.recording.every_steps(f.physics.dt_s)) as f64 + 2.0, // the first and last always
            series: self.series_per_plant(model, &built.robot, controller),
            plants: plants.len() as f64,
            per_step_values: f.disturbance.is_some() as u8 as f64,
            steps: steps as f64,
            buffer_values: ((sensor_delay_steps + 2) * model.state_dim()
                + (actuator_delay_steps + 1) * model.input_dim()
                + self.state_delay_steps() * model.state_dim()) as f64,
        };
        // What any run holds (a streamed run keeps no samples; one that keeps its traces is
        // checked with them by `check_kept_traces`).
        self.check_memory(&limits::MemoryEstimate {
            samples: 0.0,
            ..memory
        })?;
        let disturbance = f
            .disturbance
            .as_ref()
            .map(|signal| self.disturbance(signal, model, plants))
            .transpose()?;
        let perturbation = f
            .perturbation
            .as_ref()
            .map(|p| self.perturbation(p, model, plants))
            .transpose()?;
        let sensing = f
            .sensors
            .as_ref()
            .map(|s| self.sensing(s, model))
            .transpose()?;
        Ok(LoopParts {
            sensor_delay_steps,
            actuator_delay_steps,
            disturbance,
            perturbation,
            sensing,
            noise: self.noise(model)?,
            memory,
        })
    }

    /// A run that keeps its whole traces must fit them in the memory budget.
    pub fn check_kept_traces(&self, setup: &super::Setup) -> Result<()> {
        self.check_memory(&setup.memory)
    }

    /// `[disturbance]` on the model's joint (both plants) or as a state jump (analytic only),
    /// sampled over the run.
    fn disturbance(
        &self,
        signal: &crate::disturbance::Signal,
        model: &dyn Model,
        plants: &[PlantKind],
    ) -> Result<crate::disturbance::Disturbance> {
        let f = &self.file;
        let target = signal.target().map_err(|why| {
            Error::input(
                self.locate(&["disturbance"]),
                why,
                "see docs/scenarios.md, section \"Disturbances, perturbations and the disturbance observer\"",
            )
        })?;
        let base_axis = ["base_x", "base_y", "base_z"];
        let floating = model.layout().base_chart().is_some();
        let channel = match target {
            Target::Joint(joint) if floating && base_axis.contains(&joint) => {
                Channel::Base(base_axis.iter().position(|a| *a == joint).unwrap_or(0))
            }
            Target::Joint(joint) => {
                let joints = model.layout().joints();
                let Some(j) = joints.iter().position(|n| n == joint) else {
                    return Err(Error::input(
                        self.locate(&["disturbance", "joint"]),
                        format!("the model has no joint `{joint}`"),
                        format!(
                            "disturbances act on the model's joints: {}{}",
                            joints.join(", "),
                            if floating {
                                "; or push the floating base along the world's axes: base_x, base_y, base_z (N)"
                            } else {
                                ""
                            }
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
                        format!("`state` has {} entries; the model has {n} states", e.len()),
                        "give the jump direction E with one finite number per state",
                    ));
                }
                self.analytic_only(
                    plants,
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
                "see docs/scenarios.md, section \"Disturbances, perturbations and the disturbance observer\"",
            )
        })?;
        Ok(crate::disturbance::Disturbance::sample(
            signal,
            channel,
            self.steps(),
            f.physics.dt_s,
        ))
    }

    /// `[noise] std` as (state index, standard deviation) pairs.
    fn noise(&self, model: &dyn Model) -> Result<Vec<(usize, f64)>> {
        let mut noise = Vec::new();
        if let Some(n) = &self.file.noise {
            for (name, std) in &n.std {
                let i = self.state_index(model, name, &["noise", "std"])?;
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
        Ok(noise)
    }

    /// Wraps `inner` in the disturbance observer of `[disturbance_observer]`, designed on the
    /// model's linearisation at the origin.
    pub(super) fn observer(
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
        if model.layout().base_chart().is_some() {
            return Err(Error::input(
                at,
                "the disturbance observer is designed at the origin of the state, which a floating base's quaternion does not have",
                "remove [disturbance_observer] for a floating base; it is not supported there yet",
            ));
        }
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
        let spec = crate::control::dob::ObserverDesign {
            a: &a,
            b: &b,
            w: &w,
            v: &v1,
            compensation: &compensation,
            w0_hat: w0,
            qw: &qw,
            rv: &rv,
        };
        crate::control::dob::DisturbanceObserver::design(inner, spec)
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
            format!(
                "{every}shorten [run] duration_s or lengthen [physics] dt_s{}",
                if m.samples > 0.0 {
                    " (`loopsim run` streams its samples and holds none of them)"
                } else {
                    ""
                }
            ),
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
        crate::context::analytic_only(&self.file_context(), plants, keys, what)
    }

    /// The index of the state `name`, or an error at `keys` listing the model's states.
    fn state_index(&self, model: &dyn Model, name: &str, keys: &[&str]) -> Result<usize> {
        crate::context::state_index(&self.file_context(), model, name, keys)
    }
}
