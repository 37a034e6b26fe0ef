//! Runs a scenario: builds the plants, runs each in its own closed loop (in parallel threads;
//! the results do not depend on the thread count), compares them and records them. Samples are
//! streamed ([`stream`]): the recording and the summary grow while the run goes.

pub mod batch;
mod stream;

pub use batch::{run_kept, run_kept_setup, PlantOrder};

use std::path::{Path, PathBuf};

use crate::error::{Error, Result};
use crate::metrics::{PlantSummary, SeriesDiff};
use crate::plant::analytic::AnalyticPlant;
use crate::plant::physics::PhysicsSettings;
use crate::plant::{Plant, PlantKind};
use crate::record::Recorder;
use crate::scenario::{Scenario, Setup};
use crate::sensing::Sensing;
use crate::sim::{run_loop, LoopOptions, Trace};

pub use crate::metrics::SLIP_M_S;

/// What a run produced; its JSON form (`loopsim run --format json`) holds the numbers
/// [`RunReport::summary`] prints, and the settling times.
#[derive(Clone, Debug, serde::Serialize)]
pub struct RunReport {
    #[serde(rename = "scenario")]
    pub name: String,
    pub controller: String,
    pub dt_s: f64,
    /// RK4 substeps of the analytic plant per physics step (1: RK4 at `dt_s`).
    pub analytic_substeps: usize,
    /// Per plant, what its summary says (always there).
    pub plants: Vec<PlantSummary>,
    /// Per plant, the whole trace, when the run was asked to keep it
    /// ([`RunOutputs::keep_traces`]; empty otherwise).
    #[serde(skip)]
    pub traces: Vec<Trace>,
    /// Physics − analytic per state, when both ran.
    #[serde(rename = "physics_minus_analytic")]
    pub diffs: Option<Vec<SeriesDiff>>,
    pub recording: Option<PathBuf>,
    /// The live viewer streamed to, if any.
    #[serde(rename = "streamed")]
    pub viewer: Option<String>,
    /// Problems that did not stop the run (for example a viewer that did not answer).
    pub warnings: Vec<String>,
}

/// The band of a run's settling times: the scenario's `[expect] settling_band`, else
/// [`crate::metrics::DEFAULT_SETTLING_BAND`].
pub fn settling_band(scenario: &Scenario) -> f64 {
    scenario
        .file
        .expect
        .as_ref()
        .map_or(crate::metrics::DEFAULT_SETTLING_BAND, |e| e.settling_band)
}

impl RunReport {
    /// The first divergence, as an error (the recording is already saved).
    pub fn divergence(&self) -> Option<Error> {
        self.divergences().into_iter().next()
    }

    /// Every plant's divergence, in plant order, each with its own time, step and reason.
    pub fn divergences(&self) -> Vec<Error> {
        self.plants
            .iter()
            .filter_map(|p| {
                p.divergence.as_ref().map(|d| Error::Diverged {
                    plant: p.plant.name().into(),
                    time_s: d.time_s,
                    step: d.step,
                    reason: d.reason.clone(),
                })
            })
            .collect()
    }

    pub fn trace(&self, kind: PlantKind) -> Option<&Trace> {
        self.traces.iter().find(|t| t.plant == kind)
    }

    /// A short human-readable summary.
    pub fn summary(&self) -> String {
        let mut s = format!("scenario   {}\ncontroller {}\n", self.name, self.controller);
        for p in &self.plants {
            let substeps = match p.plant {
                PlantKind::Analytic if self.analytic_substeps > 1 => format!(
                    " (RK4 in {} substeps of {:e} s)",
                    self.analytic_substeps,
                    self.dt_s / self.analytic_substeps as f64
                ),
                _ => String::new(),
            };
            s += &format!(
                "{:<10} {} steps of {} s{substeps} to t = {:.3} s\n",
                p.plant.name(),
                p.steps,
                self.dt_s,
                p.end_s
            );
            s += &p.text();
        }
        if let Some(diffs) = &self.diffs {
            s += &diff_metrics(diffs);
        }
        for p in &self.plants {
            if let Some(a) = p.attenuation() {
                s += &format!(
                    "attenuation ∫xᵀx dt / ∫d² dt on {}: {a:.4e}\n",
                    p.plant.name()
                );
            }
        }
        match (&self.recording, &self.viewer) {
            (None, None) => s += "recording  none (set [recording] path or pass --out FILE.rrd)\n",
            (file, viewer) => {
                if let Some(p) = file {
                    s += &format!("recording  {}\n", p.display());
                }
                if let Some(url) = viewer {
                    s += &format!("streamed   {url}\n");
                }
            }
        }
        s
    }
}

/// The final state and peak input of one trace, as `run` and `inspect` print them.
pub fn plant_metrics(t: &Trace) -> String {
    PlantSummary::of(t).text()
}

/// The physics − analytic differences, as `run` and `inspect` print them.
pub fn diff_metrics(diffs: &[SeriesDiff]) -> String {
    let mut s = String::from("physics − analytic, max |Δ| per state:\n");
    for d in diffs {
        s += &format!(
            "           {:<10} {:.3e} (at t = {:.3} s)\n",
            d.name, d.max_abs, d.at_s
        );
    }
    s
}

/// What a run writes and keeps besides its summary.
#[derive(Clone, Debug, Default)]
pub struct RunOutputs<'a> {
    /// Save the recording here.
    pub recording: Option<&'a Path>,
    /// Stream the recording to a viewer at this gRPC proxy URL.
    pub viewer: Option<&'a str>,
    /// Keep every plant's whole trace in the report (for expectations and analyses; memory then
    /// grows with the run).
    pub keep_traces: bool,
    /// Pace the run at this many simulated seconds per wall-clock second.
    pub realtime: Option<f64>,
}

/// Runs the scenario and saves the recording at `recording` (none if `None`), keeping the traces.
pub fn run_recording_to(scenario: &Scenario, recording: Option<&Path>) -> Result<RunReport> {
    run_with_outputs(scenario, recording, None)
}

/// Runs the scenario, saving to `recording` and streaming to the viewer at `viewer` (either,
/// both or neither), keeping the traces.
pub fn run_with_outputs(
    scenario: &Scenario,
    recording: Option<&Path>,
    viewer: Option<&str>,
) -> Result<RunReport> {
    // Without a viewer to stream to, the plants run as tasks of the current thread pool.
    if viewer.is_none() {
        return run_kept(scenario, recording);
    }
    run(
        scenario,
        &RunOutputs {
            recording,
            viewer,
            keep_traces: true,
            realtime: None,
        },
    )
}

/// Runs the scenario with the given outputs: the plants' samples stream to the recording and the
/// summary while the run goes.
pub fn run(scenario: &Scenario, outputs: &RunOutputs) -> Result<RunReport> {
    let setup = scenario.build()?;
    if outputs.keep_traces {
        scenario.check_kept_traces(&setup)?;
    }
    if let Some(p) = outputs.recording {
        check_output_path(scenario, p)?;
    }
    // A plant that cannot be built is refused before the recording is opened: no partial file.
    let plant_warnings = check_plants(scenario, &setup)?;
    let mut recorder = Recorder::default();
    if let Some(p) = outputs.recording {
        recorder.add_file(p, &scenario.name())?;
    }
    if let Some(url) = outputs.viewer {
        recorder.add_viewer(url, &scenario.name())?;
    }
    let f = &scenario.file;
    let mut opts = setup.loop_options(f);
    opts.realtime = outputs.realtime;
    let streamed = stream::run_streaming(
        &stream::StreamRun {
            scenario,
            setup: &setup,
            settings: &f.physics_settings(),
            opts: &opts,
            keep_traces: outputs.keep_traces,
        },
        &mut recorder,
    )?;
    let (recorder_warnings, reached_viewer) = recorder.finish()?;
    let mut warnings = setup.robot.warnings.clone();
    warnings.extend(plant_warnings);
    warnings.extend(recorder_warnings);
    Ok(RunReport {
        name: scenario.name(),
        controller: setup.controller.describe(),
        dt_s: f.physics.dt_s,
        analytic_substeps: setup.analytic_substeps,
        plants: streamed.summaries,
        traces: streamed.traces,
        diffs: streamed.diffs,
        recording: outputs.recording.map(Path::to_path_buf),
        viewer: outputs
            .viewer
            .filter(|_| reached_viewer)
            .map(str::to_string),
        warnings,
    })
}

/// Builds every plant of the setup once (and drops it): what a run would refuse at its start,
/// refused before anything is written. Returns what the plants had to say.
pub fn check_plants(scenario: &Scenario, setup: &Setup) -> Result<Vec<String>> {
    let settings = scenario.file.physics_settings();
    let mut warnings = Vec::new();
    for &kind in &setup.plants {
        let plant = build_plant(kind, setup, &settings).map_err(|e| physics_fault(scenario, e))?;
        warnings.extend(plant.warnings());
    }
    Ok(warnings)
}

/// A recording path must name a file (checked before the run, so that no run is lost to it;
/// the recorder reports a folder that does not exist). Located at `[recording] path` when the
/// path is the scenario's.
fn check_output_path(scenario: &Scenario, p: &Path) -> Result<()> {
    let text = p.to_string_lossy();
    let why = if text.trim().is_empty() {
        "is empty"
    } else if p.is_dir() || text.ends_with('/') {
        "is a directory"
    } else {
        return Ok(());
    };
    let location = if scenario.file.recording.path.as_deref() == Some(p) {
        scenario.locate(&["recording", "path"])
    } else {
        crate::error::Location::file(p)
    };
    Err(Error::input(
        location,
        format!("the recording path {text:?} {why}, not a file"),
        "give a file name such as run.rrd (--out or [recording] path)",
    ))
}

/// Runs the plants of a built scenario; a plant that cannot be built from a valid setup (closed
/// chains or a motor on impulse joints) is a fault of the scenario's `[physics]` section.
pub fn run_scenario_plants(
    scenario: &Scenario,
    setup: &Setup,
    opts: &LoopOptions,
) -> Result<Vec<Trace>> {
    scenario.check_kept_traces(setup)?;
    let settings = scenario.file.physics_settings();
    run_plants(setup, &settings, opts).map_err(|e| physics_fault(scenario, e))
}

/// A plant that cannot be built from a valid setup is a fault of the scenario's `[physics]`.
fn physics_fault(scenario: &Scenario, e: Error) -> Error {
    match e {
        Error::Design { message, help } => Error::Input {
            location: scenario.locate(&["physics", "joints"]),
            message,
            help,
        },
        other => other,
    }
}

/// Builds each plant and runs its closed loop, the plants as tasks of the current thread pool.
pub fn run_plants(
    setup: &Setup,
    settings: &PhysicsSettings,
    opts: &LoopOptions,
) -> Result<Vec<Trace>> {
    use rayon::prelude::*;
    setup
        .plants
        .par_iter()
        .map(|&kind| -> Result<Trace> {
            let mut controller = setup.controller.clone_box();
            let mut plant = build_plant(kind, setup, settings)?;
            Ok(run_loop(
                plant.as_mut(),
                controller.as_mut(),
                opts,
                setup.disturbance.as_ref(),
                setup.sensing.clone().map(Sensing::new),
            ))
        })
        .collect()
}

/// A plant of the given kind at the setup's initial state.
pub fn build_plant(
    kind: PlantKind,
    setup: &Setup,
    settings: &PhysicsSettings,
) -> Result<Box<dyn Plant>> {
    Ok(match kind {
        PlantKind::Physics => setup.physics.build(&setup.robot, settings, &setup.x0)?,
        PlantKind::Analytic => Box::new(
            AnalyticPlant::new(
                setup.model.clone(),
                setup.robot.clone(),
                setup.x0.clone(),
                settings.dt_s,
            )
            .with_substeps(setup.analytic_substeps)
            .with_perturbation(setup.perturbation.clone()),
        ),
    })
}
