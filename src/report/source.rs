//! The scenario a recording was made from, rebuilt from the text the recording stores
//! (`meta/scenario`): its name, run length, settling band, and — when the robot's files are
//! reachable from where the scenario is looked for — the model's units and actuator limits.

use std::path::{Path, PathBuf};

use crate::scenario::Scenario;

/// The units and limits of the model's states and inputs, from the rebuilt scenario.
#[derive(Clone, Debug, PartialEq)]
pub struct ModelInfo {
    /// (name, unit) per state.
    pub states: Vec<(String, String)>,
    /// (name, unit, limit) per input: |u| ≤ limit, the URDF's `<limit effort>`.
    pub inputs: Vec<(String, String, f64)>,
    /// Where the scenario's relative paths were resolved from.
    pub resolved_from: PathBuf,
}

impl ModelInfo {
    /// The unit of state `name`.
    pub fn state_unit(&self, name: &str) -> Option<&str> {
        self.states
            .iter()
            .find(|(n, _)| n == name)
            .map(|(_, u)| u.as_str())
    }

    /// The unit and limit of input `name`.
    pub fn input(&self, name: &str) -> Option<(&str, f64)> {
        self.inputs
            .iter()
            .find(|(n, _, _)| n == name)
            .map(|(_, u, l)| (u.as_str(), *l))
    }
}

/// What a report knows about a recording's scenario.
#[derive(Clone, Debug)]
pub struct Source {
    /// The scenario as parsed (none when the recording stores no scenario or it no longer
    /// parses).
    pub scenario: Option<Scenario>,
    /// None when no candidate location let the robot be built (its URDF not found from there).
    pub model: Option<ModelInfo>,
}

/// The settling band of a run's summary when the scenario's `[expect]` names none: the same
/// default as `[expect] settling_band` (state units).
pub const DEFAULT_BAND: f64 = 0.01;

/// Where a scenario's relative paths may have pointed: where the recording says the scenario
/// was read from (`meta/scenario_path`, absolute), beside the recording, in `scenarios/` of the
/// working directory (the bundled scenarios, from the repository root), and the working
/// directory itself.
fn candidates(recording: &Path, name: &str, stored: Option<&str>) -> Vec<PathBuf> {
    let file = format!("{name}.toml");
    let beside = recording.parent().unwrap_or(Path::new(".")).join(&file);
    let mut out: Vec<PathBuf> = stored.map(PathBuf::from).into_iter().collect();
    out.extend([
        beside,
        Path::new("scenarios").join(&file),
        PathBuf::from(&file),
    ]);
    out
}

impl Source {
    /// The scenario of the recording at `recording` whose stored text is `text`, read from
    /// `stored_path` when the recording says.
    pub fn of(recording: &Path, text: Option<&str>, stored_path: Option<&str>) -> Self {
        let Some(text) = text else {
            return Self {
                scenario: None,
                model: None,
            };
        };
        let name = toml::from_str::<toml::Table>(text)
            .ok()
            .and_then(|t| t.get("name").and_then(|v| v.as_str().map(str::to_string)))
            .unwrap_or_else(|| "scenario".into());
        let mut first = None;
        for path in candidates(recording, &name, stored_path) {
            let Ok(s) = Scenario::parse(&path, text.to_string()) else {
                continue;
            };
            if let Some(model) = model_info(&s) {
                return Self {
                    scenario: Some(s),
                    model: Some(model),
                };
            }
            first.get_or_insert(s);
        }
        Self {
            scenario: first,
            model: None,
        }
    }

    /// The scenario's name (`name =`, else "unnamed").
    pub fn name(&self) -> String {
        self.scenario
            .as_ref()
            .and_then(|s| s.file.name.clone())
            .unwrap_or_else(|| "unnamed".into())
    }

    /// The settling band and the states it applies to: the scenario's `[expect]` settling band
    /// and the states of its `settling_time_s_max` (all states when it names none).
    pub fn settling(&self, states: &[String]) -> (f64, Vec<String>) {
        let expect = self.scenario.as_ref().and_then(|s| s.file.expect.as_ref());
        let band = expect.map_or(DEFAULT_BAND, |e| e.settling_band);
        let named: Vec<String> = expect
            .map(|e| e.settling_time_s_max.keys().cloned().collect())
            .unwrap_or_default();
        let chosen = if named.is_empty() {
            states.to_vec()
        } else {
            named
        };
        (band, chosen)
    }

    /// The run's simulated duration, s, when the scenario is known.
    pub fn duration_s(&self) -> Option<f64> {
        self.scenario.as_ref().map(|s| s.file.run.duration_s)
    }

    /// The physics step, s, when the scenario is known.
    pub fn dt_s(&self) -> Option<f64> {
        self.scenario.as_ref().map(|s| s.file.physics.dt_s)
    }
}

/// The model's units and limits, if the scenario's robot can be built from where it was put.
fn model_info(s: &Scenario) -> Option<ModelInfo> {
    if s.urdf_path().is_some_and(|p| !p.is_file()) {
        return None;
    }
    let setup = s.build().ok()?;
    let layout = setup.model.layout();
    Some(ModelInfo {
        states: layout
            .states
            .iter()
            .map(|v| (v.name.clone(), v.unit.to_string()))
            .collect(),
        inputs: layout
            .inputs
            .iter()
            .map(|v| (v.name.clone(), v.unit.to_string(), v.limit))
            .collect(),
        resolved_from: s.path.clone(),
    })
}
