//! The loop: a plant stepped at its own rate, a controller sampled every `period / dt` steps with
//! its output held in between (zero-order hold), and its samples sent to a [`SampleSink`].
//!
//! Every buffer the loop needs is allocated before the first step: a step allocates nothing in
//! the loop itself (plants and controllers may, through their default trait methods).

pub mod chunks;
pub mod sink;
pub mod trace;

use std::collections::VecDeque;
use std::time::{Duration, Instant};

use nalgebra::{DVector, Isometry3};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal};

pub use sink::{Sample, SampleSink, SignalNames};
pub use trace::Trace;

use crate::control::Controller;
use crate::disturbance::Disturbance;
use crate::plant::Plant;
use crate::sensing::Sensing;

/// Why a run ended early.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Divergence {
    pub time_s: f64,
    pub step: usize,
    pub reason: String,
}

/// Options of one closed-loop run.
#[derive(Clone, Debug)]
pub struct LoopOptions {
    /// Physics steps to take.
    pub steps: usize,
    /// Record every n-th step (the first and last sample are always recorded).
    pub record_every: usize,
    /// Stop when any |state| exceeds this.
    pub state_bound: f64,
    /// The controller sees the state of this many physics steps ago (the initial state before).
    pub sensor_delay_steps: usize,
    /// A controller output reaches the plant this many physics steps after it was computed (zero
    /// input before the first arrives).
    pub actuator_delay_steps: usize,
    /// Measurement noise: white Gaussian noise of this standard deviation on these state entries
    /// of what the controller sees (after any `[sensors]`), drawn from a generator seeded with
    /// `noise_seed` at the start of every run.
    pub noise: Vec<(usize, f64)>,
    pub noise_seed: u64,
    /// Pace the run at this many simulated seconds per wall-clock second (1 = real time); `None`
    /// runs as fast as it can. Pacing never changes a number.
    pub realtime: Option<f64>,
}

/// Why the state ends the run: the first entry that is not finite or beyond `bound`.
fn state_fault(x: &DVector<f64>, names: &[String], bound: f64) -> Option<String> {
    let i = x.iter().position(|v| !v.is_finite() || v.abs() > bound)?;
    Some(if x[i].is_finite() {
        format!(
            "|{}| = {:.3e} exceeds the bound {:.1e}",
            names[i],
            x[i].abs(),
            bound
        )
    } else {
        format!("{} became {}", names[i], x[i])
    })
}

/// Why the controller's command ends the run: its first non-finite entry.
fn input_fault(cmd: &DVector<f64>, names: &[String]) -> Option<String> {
    let i = cmd.iter().position(|v| !v.is_finite())?;
    Some(format!(
        "the controller produced a non-finite input {} = {}",
        names[i], cmd[i]
    ))
}

/// A FIFO of equally sized vectors that reuses the storage of the ones it drops.
struct Fifo {
    queue: VecDeque<DVector<f64>>,
    spare: Vec<DVector<f64>>,
}

impl Fifo {
    fn new(capacity: usize) -> Self {
        Self {
            queue: VecDeque::with_capacity(capacity),
            spare: Vec::with_capacity(capacity),
        }
    }

    fn push(&mut self, v: &DVector<f64>) {
        let mut slot = self.spare.pop().unwrap_or_else(|| DVector::zeros(v.len()));
        slot.copy_from(v);
        self.queue.push_back(slot);
    }

    fn drop_front(&mut self) {
        if let Some(v) = self.queue.pop_front() {
            self.spare.push(v);
        }
    }
}

/// Wall-clock pacing of a run at `factor` × real time.
struct Pacer {
    start: Instant,
    factor: f64,
}

impl Pacer {
    /// Sleeps until simulated time `t_s` is due on the wall clock.
    fn wait_for(&self, t_s: f64) {
        let due = Duration::from_secs_f64(t_s / self.factor);
        if let Some(ahead) = due.checked_sub(self.start.elapsed()) {
            std::thread::sleep(ahead);
        }
    }
}

/// Everything one run carries from step to step, allocated once.
struct LoopState<'a> {
    plant: &'a mut dyn Plant,
    controller: &'a mut dyn Controller,
    opts: &'a LoopOptions,
    disturbance: Option<&'a Disturbance>,
    sensing: Option<Sensing>,
    noise_rng: ChaCha8Rng,
    state_names: Vec<String>,
    input_names: Vec<String>,
    dt_s: f64,
    /// Physics steps per controller sample.
    hold: usize,
    x: DVector<f64>,
    measured: DVector<f64>,
    cmd: DVector<f64>,
    applied: DVector<f64>,
    /// What reaches the plant (the command, delayed).
    acting: DVector<f64>,
    /// Commands on their way to the plant (actuator delay), with the step they arrive at.
    in_flight: Fifo,
    in_flight_at: VecDeque<usize>,
    /// The states not yet seen (sensor delay), and the one before them.
    seen: Fifo,
    forces: Vec<f64>,
    poses: Vec<Isometry3<f64>>,
    contacts: Vec<crate::plant::ContactArrow>,
    /// The signal values of the sample being recorded, and their names.
    controller_signals: Vec<f64>,
    plant_signals: Vec<f64>,
    sensor_signals: Vec<f64>,
    names: SignalNames,
    pacer: Option<Pacer>,
}

impl<'a> LoopState<'a> {
    fn new(
        plant: &'a mut dyn Plant,
        controller: &'a mut dyn Controller,
        opts: &'a LoopOptions,
        disturbance: Option<&'a Disturbance>,
        sensing: Option<Sensing>,
    ) -> Self {
        let dt_s = plant.dt_s();
        let layout = plant.layout();
        let (n, m) = (layout.states.len(), layout.inputs.len());
        let n_joints = layout.force_count();
        let hold = (controller.period_s() / dt_s).round().max(1.0) as usize;
        Self {
            noise_rng: ChaCha8Rng::seed_from_u64(opts.noise_seed),
            state_names: layout.state_names(),
            input_names: layout.input_names(),
            x: DVector::zeros(n),
            measured: DVector::zeros(n),
            cmd: DVector::zeros(m),
            applied: DVector::zeros(m),
            acting: DVector::zeros(m),
            in_flight: Fifo::new(opts.actuator_delay_steps / hold + 2),
            in_flight_at: VecDeque::with_capacity(opts.actuator_delay_steps / hold + 2),
            seen: Fifo::new(opts.sensor_delay_steps + 3),
            forces: vec![0.0; n_joints],
            poses: Vec::new(),
            contacts: Vec::new(),
            controller_signals: Vec::new(),
            plant_signals: Vec::new(),
            sensor_signals: Vec::new(),
            names: SignalNames::default(),
            pacer: opts.realtime.map(|factor| Pacer {
                start: Instant::now(),
                factor,
            }),
            plant,
            controller,
            opts,
            disturbance,
            sensing,
            dt_s,
            hold,
        }
    }

    /// What the controller sees at a sample: the state of `sensor_delay_steps` ago (through the
    /// sensors, which difference it with the one a step before), plus the measurement noise.
    fn measure(&mut self) {
        if self.sees_now() {
            self.measured.copy_from(&self.x);
            self.add_noise();
            return;
        }
        let seen = &self.seen.queue;
        let at = seen.len().saturating_sub(self.opts.sensor_delay_steps + 1);
        match self.sensing.as_mut() {
            Some(s) => {
                let period_s = self.controller.period_s();
                let before = &seen[at.saturating_sub(1)];
                self.measured = s.measure(&seen[at], before, self.dt_s, period_s);
            }
            None => self.measured.copy_from(&seen[at]),
        }
        self.add_noise();
    }

    /// Without sensors or a sensor delay the controller sees the state itself (no FIFO).
    fn sees_now(&self) -> bool {
        self.opts.sensor_delay_steps == 0 && self.sensing.is_none()
    }

    fn add_noise(&mut self) {
        for &(i, std) in &self.opts.noise {
            let z: f64 = StandardNormal.sample(&mut self.noise_rng);
            self.measured[i] += std * z;
        }
    }

    /// Keeps the state of `sensor_delay_steps` ago and the one a step before it.
    fn remember(&mut self) {
        if self.sees_now() {
            return;
        }
        self.seen.push(&self.x);
        if self.seen.queue.len() > self.opts.sensor_delay_steps + 2 {
            self.seen.drop_front();
        }
    }

    /// The command that acts over step `k`: the newest one whose actuator delay has passed.
    fn deliver(&mut self, k: usize) {
        if self.opts.actuator_delay_steps == 0 {
            // What is computed at a sample acts at once.
            if k.is_multiple_of(self.hold) {
                self.acting.copy_from(&self.cmd);
            }
            return;
        }
        if k.is_multiple_of(self.hold) {
            self.in_flight.push(&self.cmd);
            self.in_flight_at
                .push_back(k + self.opts.actuator_delay_steps);
        }
        while self.in_flight_at.front().is_some_and(|at| *at <= k) {
            self.in_flight_at.pop_front();
            let arrived = self
                .in_flight
                .queue
                .pop_front()
                .expect("paired with its step");
            self.acting.copy_from(&arrived);
            self.in_flight.spare.push(arrived);
        }
    }

    /// Records the sample at `t` (the plant's own signals and poses taken before its step).
    fn emit(&mut self, sink: &mut dyn SampleSink, t: f64, disturbance: Option<f64>) {
        self.controller.signal_values(&mut self.controller_signals);
        match &self.sensing {
            Some(s) => s.signal_values(&mut self.sensor_signals),
            None => self.sensor_signals.clear(),
        }
        self.name_signals();
        sink.sample(&Sample {
            t_s: t,
            x: &self.x,
            cmd: &self.cmd,
            applied: &self.applied,
            disturbance,
            poses: &self.poses,
            contacts: &self.contacts,
            names: &self.names,
            controller: &self.controller_signals,
            plant: &self.plant_signals,
            sensors: &self.sensor_signals,
        });
    }

    /// Asks for the signals' names when a group's length does not match its names (the first
    /// sample, and a controller whose signals appear later): no string work otherwise.
    fn name_signals(&mut self) {
        if self.names.controller.len() != self.controller_signals.len() {
            self.names.controller = self.controller.signal_names();
        }
        if self.names.plant.len() != self.plant_signals.len() {
            self.names.plant = self.plant.signal_names();
        }
        if self.names.sensors.len() != self.sensor_signals.len() {
            self.names.sensors = self
                .sensing
                .as_ref()
                .map(Sensing::signal_names)
                .unwrap_or_default();
        }
    }

    /// Takes the plant's poses and signals at the current state, for a sample.
    fn observe_plant(&mut self, sink: &dyn SampleSink) {
        if sink.wants_poses() {
            self.plant.link_poses_into(&mut self.poses);
            self.plant.contact_arrows_into(&mut self.contacts);
        }
        self.plant.signal_values(&mut self.plant_signals);
    }

    /// Records the last sample and ends the run, early when `why` says why.
    fn stop(
        &mut self,
        sink: &mut dyn SampleSink,
        k: usize,
        why: Option<String>,
        disturbance: Option<f64>,
    ) {
        let t = k as f64 * self.dt_s;
        self.observe_plant(sink);
        self.emit(sink, t, disturbance);
        let divergence = why.map(|reason| Divergence {
            time_s: t,
            step: k,
            reason,
        });
        sink.limit_events(&self.plant.limit_events());
        sink.finish(k, divergence);
    }

    /// Step `k`: checks the state, samples the controller, applies any jump, steps the plant and
    /// records. Returns false when the run ended.
    fn step(&mut self, sink: &mut dyn SampleSink, k: usize) -> bool {
        let t = k as f64 * self.dt_s;
        let dk = self
            .disturbance
            .map(|d| d.values.get(k).copied().unwrap_or(0.0));
        self.plant.state_into(&mut self.x);
        if let Some(why) = state_fault(&self.x, &self.state_names, self.opts.state_bound) {
            self.stop(sink, k, Some(why), dk);
            return false;
        }
        if k == self.opts.steps {
            self.stop(sink, k, None, dk);
            return false;
        }
        self.remember();
        if k.is_multiple_of(self.hold) {
            self.measure();
            self.controller
                .update_into(t, &self.measured, &mut self.cmd);
            if let Some(why) = input_fault(&self.cmd, &self.input_names) {
                self.stop(sink, k, Some(why), dk);
                return false;
            }
        }
        if let Some(dx) = self.disturbance.and_then(|d| d.jump(k)) {
            if let Err(why) = self.plant.jump_state(&dx) {
                self.stop(sink, k, Some(why), dk);
                return false;
            }
        }
        let recorded = k.is_multiple_of(self.opts.record_every);
        if recorded {
            self.observe_plant(sink);
        }
        self.deliver(k);
        let forces = self.disturbance.map(|d| {
            d.forces_into(k, &mut self.forces);
            self.forces.as_slice()
        });
        self.plant
            .step_into(&self.acting, forces, &mut self.applied);
        if recorded {
            self.emit(sink, t, dk);
        }
        if let Some(p) = &self.pacer {
            p.wait_for(t + self.dt_s);
        }
        true
    }
}

/// Runs `controller` on `plant` and returns the whole trace; a divergence ends the run early and
/// is reported in the trace, which keeps everything up to it.
pub fn run_loop(
    plant: &mut dyn Plant,
    controller: &mut dyn Controller,
    opts: &LoopOptions,
    disturbance: Option<&Disturbance>,
    sensing: Option<Sensing>,
) -> Trace {
    let mut trace = Trace::new(plant);
    run_loop_into(plant, controller, opts, disturbance, sensing, &mut trace);
    trace
}

/// Runs `controller` on `plant`, sending every recorded sample to `sink` as it is taken and
/// ending with [`SampleSink::finish`].
pub fn run_loop_into(
    plant: &mut dyn Plant,
    controller: &mut dyn Controller,
    opts: &LoopOptions,
    disturbance: Option<&Disturbance>,
    sensing: Option<Sensing>,
    sink: &mut dyn SampleSink,
) {
    let mut state = LoopState::new(plant, controller, opts, disturbance, sensing);
    for k in 0..=opts.steps {
        if !state.step(sink, k) {
            break;
        }
    }
}
