//! `loopsim validate`: a scenario built without running it (its URDF loaded, its controller
//! designed, its `[expect]` bounds checked), and what it holds.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use crate::error::Result;
use crate::plant::PlantKind;
use crate::scenario::Scenario;

/// What `validate` found: the text it prints ([`Validated::text`]) and its JSON form.
#[derive(Clone, Debug, serde::Serialize)]
pub struct Validated {
    pub scenario: PathBuf,
    /// What was checked, in order; every step passed (a failed one is an error instead).
    pub checked: Vec<&'static str>,
    pub model: &'static str,
    /// The robot description the model was built from.
    pub robot: PathBuf,
    pub states: Vec<State>,
    pub inputs: Vec<Input>,
    pub controller: String,
    pub steps: usize,
    pub dt_s: f64,
    pub plants: Vec<PlantKind>,
    /// The liberties taken in reading the URDF as ROS reads it, `file:line:col: message`.
    pub warnings: Vec<String>,
}

/// One state of the model.
#[derive(Clone, Debug, serde::Serialize)]
pub struct State {
    pub name: String,
    pub unit: &'static str,
}

/// One input of the model.
#[derive(Clone, Debug, serde::Serialize)]
pub struct Input {
    pub name: String,
    pub unit: &'static str,
    /// The actuator bound |u| ≤ limit, in `unit`.
    pub limit: f64,
}

/// Loads and builds the scenario at `path` and checks its `[expect]` bounds.
pub fn validate(path: &Path) -> Result<Validated> {
    let s = Scenario::load(path)?;
    let setup = s.build()?;
    // What `run` builds before its first step, so that validate refuses what run refuses.
    let plant_warnings = crate::runner::check_plants(&s, &setup)?;
    let mut checked = vec![
        "scenario file",
        "robot description",
        "model, controller and plants built",
    ];
    if let Some(expect) = &s.file.expect {
        crate::expect::validate(&s, expect)?;
        checked.push("[expect] bounds");
    }
    let layout = setup.model.layout();
    Ok(Validated {
        scenario: path.to_path_buf(),
        checked,
        model: s.file.model.kind(),
        robot: setup.robot.path.clone(),
        states: layout
            .states
            .iter()
            .map(|v| State {
                name: v.name.clone(),
                unit: v.unit,
            })
            .collect(),
        inputs: layout
            .inputs
            .iter()
            .map(|v| Input {
                name: v.name.clone(),
                unit: v.unit,
                limit: v.limit,
            })
            .collect(),
        controller: setup.controller.describe(),
        steps: setup.steps,
        dt_s: s.file.physics.dt_s,
        plants: setup.plants.clone(),
        warnings: [setup.robot.warnings.clone(), plant_warnings].concat(),
    })
}

impl Validated {
    /// The text `validate` prints.
    pub fn text(&self) -> String {
        let mut s = String::new();
        let _ = writeln!(s, "{}: ok", self.scenario.display());
        let _ = writeln!(
            s,
            "  model      {} from {}",
            self.model,
            self.robot.display()
        );
        let states: Vec<String> = self
            .states
            .iter()
            .map(|v| format!("{} [{}]", v.name, v.unit))
            .collect();
        let inputs: Vec<String> = self
            .inputs
            .iter()
            .map(|v| format!("{} [{}], |u| ≤ {}", v.name, v.unit, v.limit))
            .collect();
        let _ = writeln!(s, "  states     {}", states.join(", "));
        let _ = writeln!(s, "  inputs     {}", inputs.join(", "));
        let _ = writeln!(s, "  controller {}", self.controller);
        let _ = writeln!(
            s,
            "  run        {} steps of {} s on {:?}",
            self.steps, self.dt_s, self.plants
        );
        s
    }
}
