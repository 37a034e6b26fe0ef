//! A run as tasks of the current thread pool: each plant's closed loop is a rayon task and the
//! whole traces are kept, then summarised, compared and (if asked) recorded.
//!
//! This is how sweeps, `loopsim test` and the region search run: they fill one pool of `--jobs`
//! threads with runs and plants alike, so one thread means one thread and the pool, not the run,
//! decides how many run at once. The numbers are those of a streamed run ([`super::run`]), bit for
//! bit: the same loop, only buffered.

use std::path::Path;

use rayon::prelude::*;

use super::{build_plant, check_output_path, physics_fault, RunReport};
use crate::error::Result;
use crate::metrics::{max_state_differences, PlantSummary};
use crate::plant::PlantKind;
use crate::record::{Layout, PathTracker, Recorder};
use crate::scenario::{Scenario, Setup};
use crate::sensing::Sensing;
use crate::sim::{run_loop_into, Trace};

/// Runs the scenario with its plants as tasks of the current rayon pool, keeping the traces; the
/// recording, if any, is written from them after the run.
pub fn run_kept(scenario: &Scenario, recording: Option<&Path>) -> Result<RunReport> {
    let setup = scenario.build()?;
    run_kept_setup(scenario, &setup, recording, PlantOrder::Parallel)
}

/// How the plants of one run are run.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PlantOrder {
    /// Each plant a task of the current rayon pool.
    Parallel,
    /// One after another in plant order, on the calling thread: for a controller that must not
    /// be called from two loops at once (a Python object, whose `clone_box` shares it).
    Sequential,
}

/// [`run_kept`] with a setup built (and perhaps changed, for example another controller put in
/// the loop) by the caller.
pub fn run_kept_setup(
    scenario: &Scenario,
    setup: &Setup,
    recording: Option<&Path>,
    order: PlantOrder,
) -> Result<RunReport> {
    scenario.check_kept_traces(setup)?;
    if let Some(p) = recording {
        check_output_path(scenario, p)?;
    }
    // What the plants say when built (a build costs little beside a run's steps).
    let plant_warnings = super::check_plants(scenario, setup)?;
    let traces = run_plant_tasks(scenario, setup, recording.is_some(), order)?;
    let band = super::settling_band(scenario);
    let summaries: Vec<PlantSummary> = traces
        .iter()
        .map(|t| PlantSummary::of_with_band(t, band))
        .collect();
    let diffs = physics_and_analytic(&traces).map(|(p, a)| max_state_differences(p, a));
    let mut warnings = setup.robot.warnings.clone();
    warnings.extend(plant_warnings);
    if let Some(path) = recording {
        warnings.extend(record(scenario, setup, &traces, &summaries, path)?);
    }
    Ok(RunReport {
        name: scenario.name(),
        controller: setup.controller.describe(),
        dt_s: scenario.file.physics.dt_s,
        analytic_substeps: setup.analytic_substeps,
        plants: summaries,
        traces,
        diffs,
        recording: recording.map(Path::to_path_buf),
        viewer: None,
        warnings,
    })
}

/// Each plant of the setup built and run (in its own task, or in turn), in plant order.
fn run_plant_tasks(
    scenario: &Scenario,
    setup: &Setup,
    poses: bool,
    order: PlantOrder,
) -> Result<Vec<Trace>> {
    let f = &scenario.file;
    let opts = setup.loop_options(f);
    let settings = f.physics_settings();
    let run_one = |&kind: &PlantKind| -> Result<Trace> {
        let mut plant = build_plant(kind, setup, &settings)?;
        let mut controller = setup.controller.clone_box();
        let mut trace = Trace::new(plant.as_ref()).with_poses(poses);
        let sensing = setup.sensing.clone().map(Sensing::new);
        run_loop_into(
            plant.as_mut(),
            controller.as_mut(),
            &opts,
            setup.disturbance.as_ref(),
            sensing,
            &mut trace,
        );
        Ok(trace)
    };
    let traces: Result<Vec<Trace>> = match order {
        PlantOrder::Parallel => setup.plants.par_iter().map(run_one).collect(),
        PlantOrder::Sequential => setup.plants.iter().map(run_one).collect(),
    };
    traces.map_err(|e| physics_fault(scenario, e))
}

/// The physics and the analytic trace, when both ran.
fn physics_and_analytic(traces: &[Trace]) -> Option<(&Trace, &Trace)> {
    let of = |k: PlantKind| traces.iter().find(|t| t.plant == k);
    Some((of(PlantKind::Physics)?, of(PlantKind::Analytic)?))
}

/// Writes the finished traces to a recording at `path`; returns the recorder's warnings.
fn record(
    scenario: &Scenario,
    setup: &Setup,
    traces: &[Trace],
    summaries: &[PlantSummary],
    path: &Path,
) -> Result<Vec<String>> {
    let mut recorder = Recorder::default();
    recorder.add_file(path, &scenario.name())?;
    let layout = setup.model.layout();
    recorder.set_world_boxes(&scenario.file.world.boxes);
    recorder.set_mesh_collision(scenario.file.physics.mesh_collision);
    recorder.set_scenario_path(&scenario.path);
    recorder.begin(
        &scenario.source,
        &setup.robot,
        &Layout::of(layout),
        &setup.plants,
    );
    let mut paths = Vec::new();
    for t in traces {
        recorder.chunk(t);
        let mut tracker = PathTracker::new(t.plant);
        tracker.feed(t);
        paths.push(tracker);
    }
    if let Some((p, a)) = physics_and_analytic(traces) {
        recorder.diff_chunk(p, a);
    }
    recorder.end(&paths, summaries);
    Ok(recorder.finish()?.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The plants in turn give the numbers of the plants as tasks, bit for bit (each plant's loop
    /// is the same code on its own plant and controller copy).
    #[test]
    fn sequential_plants_give_the_parallel_numbers() {
        let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/cart_pendulum_lqr.toml");
        let scenario = Scenario::load(&path).expect("the bundled scenario loads");
        let setup = scenario.build().expect("it builds");
        let par = run_kept_setup(&scenario, &setup, None, PlantOrder::Parallel).expect("runs");
        let seq = run_kept_setup(&scenario, &setup, None, PlantOrder::Sequential).expect("runs");
        assert_eq!(par.traces.len(), 2);
        for (p, s) in par.traces.iter().zip(&seq.traces) {
            assert_eq!(p.plant, s.plant);
            assert_eq!(p.states, s.states);
            assert_eq!(p.inputs, s.inputs);
        }
    }
}
