//! The checks of a scenario file that need no other file: positive durations and steps, a
//! controller period on physics steps, a recording path that names a file, a run within the
//! work budget.

use super::{limits, PlantName, Scenario};
use crate::error::{Error, Result};

impl Scenario {
    pub(super) fn check(&self) -> Result<()> {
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
        self.check_boxes()?;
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
        self.check_every_s()?;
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
        if whole_steps(period, f.physics.dt_s).is_none() {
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
}

impl Scenario {
    /// `[recording] every_s`: alone (not with `every`), at least one step, and a whole number of
    /// physics steps (to 1e-9 relative, so that 0.01 s over 0.001 s counts as 10).
    fn check_every_s(&self) -> Result<()> {
        let f = &self.file;
        let Some(every_s) = f.recording.every_s else {
            return Ok(());
        };
        let at = self.locate(&["recording", "every_s"]);
        if self.find(&["recording", "every"]).is_some() {
            return Err(Error::input(
                at,
                "both recording.every and recording.every_s are set",
                "give one: every (physics steps) or every_s (seconds)",
            ));
        }
        let dt = f.physics.dt_s;
        let ratio = every_s / dt;
        if ratio < 1.0 - 1e-9 {
            return Err(Error::input(
                at,
                format!(
                    "recording.every_s = {every_s} is shorter than the physics step (dt_s = {dt})"
                ),
                format!("a run records at most once per step: every_s ≥ {dt}"),
            ));
        }
        if (ratio - ratio.round()).abs() > 1e-9 * ratio {
            let near = (ratio.round().max(1.0)) * dt;
            return Err(Error::input(
                at,
                format!(
                    "recording.every_s = {every_s} is not a whole number of physics steps (dt_s = {dt})"
                ),
                format!("use a multiple of the step, e.g. every_s = {near}"),
            ));
        }
        Ok(())
    }
}

/// The number of physics steps of `dt_s` in `period_s`, if it is a whole number ≥ 1 (to 1e-9
/// relative): the controller samples on physics steps.
pub fn whole_steps(period_s: f64, dt_s: f64) -> Option<usize> {
    let ratio = period_s / dt_s;
    let whole = ratio.is_finite() && (ratio - ratio.round()).abs() <= 1e-9 * ratio.max(1.0);
    (whole && ratio.round() >= 1.0).then(|| ratio.round() as usize)
}

impl Scenario {
    /// `[[world.boxes]]`: positive sizes, finite centres and angles, a friction coefficient that
    /// is finite and non-negative.
    fn check_boxes(&self) -> Result<()> {
        for (i, b) in self.file.world.boxes.iter().enumerate() {
            let index = i.to_string();
            let at = |key: &str| self.locate(&["world", "boxes", &index, key]);
            let label = b.label(i);
            if !b.size_m.iter().all(|v| v.is_finite() && *v > 0.0) {
                return Err(Error::input(
                    at("size_m"),
                    format!(
                        "box `{label}`: size_m = {:?} must be three positive lengths (m)",
                        b.size_m
                    ),
                    "give the edge lengths along the box's x, y and z, e.g. [0.8, 0.6, 0.05]",
                ));
            }
            for (key, v) in [("center_m", b.center_m), ("rpy_rad", b.rpy_rad)] {
                if !v.iter().all(|x| x.is_finite()) {
                    return Err(Error::input(
                        at(key),
                        format!("box `{label}`: {key} = {v:?} is not finite"),
                        "give three finite numbers",
                    ));
                }
            }
            if let Some(mu) = b.friction {
                if !(mu.is_finite() && mu >= 0.0) {
                    return Err(Error::input(
                        at("friction"),
                        format!("box `{label}`: friction = {mu}: a friction coefficient must be finite and non-negative"),
                        "wood on rubber is about 0.8; leave it out to take the floor's",
                    ));
                }
            }
        }
        Ok(())
    }
}
