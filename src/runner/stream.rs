//! A streamed run: each plant runs its loop in its own thread and sends its samples in chunks
//! over a bounded channel; this thread takes one chunk from each plant in turn (lockstep), logs
//! it to the recording and feeds the running summary and the physics − analytic differences.
//! The bounded channels hold back a plant that runs ahead, so memory stays flat however long the
//! run; the numbers are those of a buffered run, bit for bit.

use std::sync::mpsc::{sync_channel, Receiver};

use super::{build_plant, physics_fault};
use crate::error::Result;
use crate::metrics::{PlantSummary, SeriesDiff, StateDiffs};
use crate::plant::physics::PhysicsSettings;
use crate::plant::PlantKind;
use crate::record::{Layout, PathTracker, Recorder};
use crate::scenario::{Scenario, Setup};
use crate::sensing::Sensing;
use crate::sim::chunks::ChunkSink;
use crate::sim::{run_loop_into, LoopOptions, Trace};

/// Samples per chunk of a run at full speed (about 1 MB per plant for the largest robots).
const CHUNK_SAMPLES: usize = 4096;

/// Simulated time per chunk of a paced (`--realtime`) run, s: what a live viewer lags behind.
const PACED_CHUNK_S: f64 = 0.05;

/// Chunks a plant may have in flight before it waits for the consumer.
const CHANNEL_CHUNKS: usize = 2;

/// What a streamed run needs.
pub struct StreamRun<'a> {
    pub scenario: &'a Scenario,
    pub setup: &'a Setup,
    pub settings: &'a PhysicsSettings,
    pub opts: &'a LoopOptions,
    /// Also keep each plant's whole trace.
    pub keep_traces: bool,
}

/// What a streamed run leaves.
pub struct Streamed {
    pub summaries: Vec<PlantSummary>,
    pub diffs: Option<Vec<SeriesDiff>>,
    /// The whole traces, when kept.
    pub traces: Vec<Trace>,
}

/// Samples per chunk: bounded in simulated time when paced, so that a live viewer keeps up.
fn chunk_samples(opts: &LoopOptions, dt_s: f64) -> usize {
    match opts.realtime {
        Some(_) => ((PACED_CHUNK_S / (dt_s * opts.record_every as f64)).round() as usize).max(1),
        None => CHUNK_SAMPLES,
    }
}

/// Runs every plant of the setup, streaming its samples to `recorder`.
pub fn run_streaming(run: &StreamRun, recorder: &mut Recorder) -> Result<Streamed> {
    let setup = run.setup;
    let poses = recorder.is_active();
    let capacity = chunk_samples(run.opts, run.settings.dt_s);
    let layout = setup.model.layout();
    recorder.set_world_boxes(&run.settings.boxes);
    recorder.set_mesh_collision(run.settings.mesh_collision);
    recorder.set_scenario_path(&run.scenario.path);
    recorder.begin(
        &run.scenario.source,
        &setup.robot,
        &Layout::of(layout),
        &setup.plants,
    );
    std::thread::scope(|scope| {
        let mut receivers = Vec::new();
        let mut handles = Vec::new();
        for &kind in &setup.plants {
            let (tx, rx) = sync_channel::<Trace>(CHANNEL_CHUNKS);
            receivers.push(rx);
            let mut controller = setup.controller.clone_box();
            handles.push(scope.spawn(move || -> Result<Option<Trace>> {
                let mut plant = build_plant(kind, setup, run.settings)?;
                let template = Trace::new(plant.as_ref()).with_poses(poses);
                let chunks = ChunkSink::new(&template, capacity, tx);
                let sensing = setup.sensing.clone().map(Sensing::new);
                let disturbance = setup.disturbance.as_ref();
                let (p, c) = (plant.as_mut(), controller.as_mut());
                Ok(if run.keep_traces {
                    let mut both = (chunks, template.with_poses(false));
                    run_loop_into(p, c, run.opts, disturbance, sensing, &mut both);
                    Some(both.1)
                } else {
                    let mut chunks = chunks;
                    run_loop_into(p, c, run.opts, disturbance, sensing, &mut chunks);
                    None
                })
            }));
        }
        let consumed = consume(
            &setup.plants,
            &receivers,
            recorder,
            super::settling_band(run.scenario),
        );
        let mut traces = Vec::new();
        for h in handles {
            let kept = h
                .join()
                .expect("plant thread panicked")
                .map_err(|e| physics_fault(run.scenario, e))?;
            traces.extend(kept);
        }
        Ok(Streamed { traces, ..consumed })
    })
}

/// Takes one chunk from each plant in turn until every plant has finished, logging and
/// summarising each.
/// The summaries' settling times are in `settling_band`.
fn consume(
    plants: &[PlantKind],
    receivers: &[Receiver<Trace>],
    recorder: &mut Recorder,
    settling_band: f64,
) -> Streamed {
    let mut summaries: Vec<Option<PlantSummary>> = vec![None; plants.len()];
    let mut paths: Vec<PathTracker> = plants.iter().map(|&k| PathTracker::new(k)).collect();
    let physics = plants.iter().position(|&k| k == PlantKind::Physics);
    let analytic = plants.iter().position(|&k| k == PlantKind::Analytic);
    let mut diffs: Option<StateDiffs> = None;
    let mut open = vec![true; plants.len()];
    while open.iter().any(|o| *o) {
        let batch: Vec<Option<Trace>> = receivers
            .iter()
            .zip(open.iter_mut())
            .map(|(rx, o)| {
                let chunk = if *o { rx.recv().ok() } else { None };
                *o = chunk.is_some();
                chunk
            })
            .collect();
        for (i, chunk) in batch.iter().enumerate() {
            if let Some(c) = chunk {
                recorder.chunk(c);
                paths[i].feed(c);
                summaries[i]
                    .get_or_insert_with(|| PlantSummary::new(c).with_settling_band(settling_band))
                    .feed(c);
            }
        }
        if let (Some(p), Some(a)) = (physics, analytic) {
            if let (Some(pc), Some(ac)) = (&batch[p], &batch[a]) {
                diffs
                    .get_or_insert_with(|| StateDiffs::new(&pc.state_names))
                    .feed(pc, ac);
                recorder.diff_chunk(pc, ac);
            }
        }
    }
    let summaries: Vec<PlantSummary> = summaries.into_iter().flatten().collect();
    recorder.end(&paths, &summaries);
    Streamed {
        summaries,
        diffs: diffs.map(|d| d.result()),
        traces: Vec::new(),
    }
}
