//! The loopsim side of the peer benchmark in `bench/peers/` (run both sides with
//! `bash bench/peers/run.sh`; this example alone: `cargo run --release --example peer_cartpole`).
//!
//! For the bundled passive release (`scenarios/cart_pendulum_release.toml`) and LQR balance
//! (`scenarios/cart_pendulum_lqr.toml`) of the cart-pendulum it runs, through the library API:
//! - the RK4 reference: the analytic model of the same URDF at a 1e-5 s step;
//! - the rapier physics plant at physics steps of 1, 0.5, 0.25, 0.1 and 0.05 ms;
//! - the analytic plant (RK4) at 1 ms;
//!
//! all with the scenario's controller sampled every 1 ms and held in between (zero-order hold),
//! each timed in-process over the whole run (the best of at least `--repeats` runs). It writes θ
//! at every control sample of every run, the timings, and the controller as an affine law
//! u = u₀ − K x (probed from the controller the scenario builds, so that MuJoCo applies exactly
//! loopsim's K) to a TOML file that `bench/peers/peers.py` reads.

use std::path::{Path, PathBuf};
use std::time::Instant;

use clap::Parser;
use loopsim::control::Controller;
use loopsim::plant::physics::PhysicsSettings;
use loopsim::plant::{Plant, PlantKind};
use loopsim::scenario::{Scenario, Setup};
use loopsim::Error;
use nalgebra::DVector;
use serde::Serialize;

/// The physics rows: (step s, rapier solver iterations). rapier splits each step into that many
/// substeps (`IntegrationParameters::num_solver_iterations`, 4 by default and in the bundled
/// scenarios); the 1-iteration rows integrate at the step itself, as MuJoCo does.
const PHYSICS_ROWS: [(f64, usize); 7] = [
    (1e-3, 4),
    (5e-4, 4),
    (2.5e-4, 4),
    (1e-4, 4),
    (5e-5, 4),
    (1e-3, 1),
    (2.5e-4, 1),
];
/// The analytic row's step, s (the bundled scenarios' step).
const ANALYTIC_DT_S: f64 = 1e-3;
/// The RK4 reference's step, s: RK4's error at it is ~1e-14 rad, far below every row's.
const REFERENCE_DT_S: f64 = 1e-5;
/// Short rows are repeated until this much wall time was timed (at most [`MAX_REPEATS`] times),
/// so that the best run of a 5 ms row is not one that the scheduler happened to interrupt.
const MIN_TIMED_S: f64 = 0.3;
const MAX_REPEATS: u32 = 200;
/// The two runs: (label, bundled scenario).
const RUNS: [(&str, &str); 2] = [
    ("release", "scenarios/cart_pendulum_release.toml"),
    ("lqr", "scenarios/cart_pendulum_lqr.toml"),
];

#[derive(Parser)]
#[command(about = "loopsim side of the MuJoCo peer benchmark (bench/peers/)")]
struct Args {
    /// Where to write the results (TOML).
    #[arg(long, default_value = "bench/peers/out/loopsim.toml")]
    out: PathBuf,
    /// Timed repeats per row (at least; short rows repeat until 0.3 s were timed); the best
    /// (shortest) wall time is kept.
    #[arg(long, default_value_t = 5, value_parser = clap::value_parser!(u32).range(1..=100))]
    repeats: u32,
}

/// Everything `peers.py` needs from the loopsim side.
#[derive(Serialize)]
struct Output {
    repeats: u32,
    runs: Vec<RunOut>,
}

#[derive(Serialize)]
struct RunOut {
    name: String,
    scenario: String,
    urdf: String,
    gravity_m_s2: f64,
    duration_s: f64,
    control_period_s: f64,
    state_names: Vec<String>,
    x0: Vec<f64>,
    /// The physics plant's initial state as it reads it back (f32 rapier rounds x0).
    physics_x0: Vec<f64>,
    /// The controller as u = u0 − K x (one row of K per input).
    u0: Vec<f64>,
    k: Vec<Vec<f64>>,
    controller: String,
    reference_dt_s: f64,
    /// θ of the reference at every control sample t = j·period, j = 0 ..= duration/period.
    reference_theta: Vec<f64>,
    rows: Vec<RowOut>,
}

#[derive(Serialize)]
struct RowOut {
    plant: String,
    integrator: String,
    dt_s: f64,
    /// rapier's solver iterations (= substeps per step; physics rows only).
    solver_iterations: usize,
    steps: usize,
    best_wall_s: f64,
    steps_per_s: f64,
    /// θ at every control sample, as `reference_theta`.
    theta: Vec<f64>,
}

fn main() -> std::process::ExitCode {
    // One OpenBLAS thread and no spinning pool: the timings must not share a core with it.
    loopsim::synth::lmi::single_threaded_blas();
    let args = Args::parse();
    match run(&args) {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e}");
            std::process::ExitCode::from(e.exit_code() as u8)
        }
    }
}

fn run(args: &Args) -> Result<(), Error> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut runs = Vec::new();
    for (name, file) in RUNS {
        let scenario = Scenario::load(&root.join(file))?;
        eprintln!("loopsim: {name} ({file})");
        runs.push(run_out(name, file, &scenario, args.repeats)?);
    }
    let out = Output {
        repeats: args.repeats,
        runs,
    };
    let text = toml::to_string(&out).expect("the output is plain numbers and strings");
    if let Some(dir) = args.out.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).map_err(|e| Error::io("cannot create", dir, e))?;
    }
    std::fs::write(&args.out, text).map_err(|e| Error::io("cannot write", &args.out, e))?;
    eprintln!("loopsim: wrote {}", args.out.display());
    Ok(())
}

/// The reference and every row of one scenario.
fn run_out(name: &str, file: &str, scenario: &Scenario, repeats: u32) -> Result<RunOut, Error> {
    let f = &scenario.file;
    let period_s = scenario.controller_period();
    let base = scenario.build()?;
    let (u0, k) = affine_law(base.controller.as_ref(), base.x0.len());
    let iterations = f.physics.solver_iterations;
    let reference = timed_rows(
        scenario,
        PlantKind::Analytic,
        &[(REFERENCE_DT_S, iterations)],
        1,
    )?;
    let mut rows = timed_rows(scenario, PlantKind::Physics, &PHYSICS_ROWS, repeats)?;
    rows.extend(timed_rows(
        scenario,
        PlantKind::Analytic,
        &[(ANALYTIC_DT_S, iterations)],
        repeats,
    )?);
    let urdf = scenario.urdf_path().expect("the cart-pendulum has a URDF");
    Ok(RunOut {
        name: name.into(),
        scenario: file.into(),
        urdf: urdf.canonicalize().unwrap_or(urdf).display().to_string(),
        gravity_m_s2: f.world.gravity_m_s2,
        duration_s: f.run.duration_s,
        control_period_s: period_s,
        state_names: base.model.layout().state_names(),
        x0: base.x0.iter().copied().collect(),
        physics_x0: plant_of(PlantKind::Physics, &base, &f.physics_settings())?
            .state()
            .iter()
            .copied()
            .collect(),
        u0,
        k,
        controller: base.controller.describe(),
        reference_dt_s: REFERENCE_DT_S,
        reference_theta: reference.into_iter().next().expect("one row").theta,
        rows,
    })
}

/// The controller as an affine law u = u₀ − K x, read by probing it at zero and at each unit
/// state, and checked at a generic state (a controller that is not affine is refused: MuJoCo
/// would apply something else).
fn affine_law(controller: &dyn Controller, n: usize) -> (Vec<f64>, Vec<Vec<f64>>) {
    let mut c = controller.clone_box();
    let u0 = c.update(0.0, &DVector::zeros(n));
    let unit = |j: usize| DVector::from_fn(n, |i, _| if i == j { 1.0 } else { 0.0 });
    let columns: Vec<DVector<f64>> = (0..n).map(|j| &u0 - c.update(0.0, &unit(j))).collect();
    let k = nalgebra::DMatrix::from_columns(&columns);
    let probe = DVector::from_fn(n, |i, _| 0.1 * (i as f64 + 1.0));
    let predicted = &u0 - &k * &probe;
    let got = c.update(0.0, &probe);
    // Affine laws agree to rounding (|K| ~ 1e2 times |x| ~ 0.4, so ~1e-13 absolute).
    assert!(
        (predicted - &got).amax() <= 1e-9 * (1.0 + got.amax()),
        "the controller {} is not an affine state feedback",
        c.describe()
    );
    let rows = (0..k.nrows())
        .map(|r| k.row(r).iter().copied().collect())
        .collect();
    (u0.iter().copied().collect(), rows)
}

/// One row per (step, solver iterations) in `settings` for the plant `kind`, each the best of
/// `repeats` timed runs.
fn timed_rows(
    scenario: &Scenario,
    kind: PlantKind,
    settings: &[(f64, usize)],
    repeats: u32,
) -> Result<Vec<RowOut>, Error> {
    let period_s = scenario.controller_period();
    let duration_s = scenario.file.run.duration_s;
    let mut rows = Vec::new();
    for &(dt, iterations) in settings {
        let mut s = scenario.clone();
        s.file.physics.dt_s = dt;
        s.file.physics.solver_iterations = iterations;
        let setup = s.build()?;
        let settings = s.file.physics_settings();
        let mut best: Option<(f64, Vec<f64>, usize)> = None;
        let (mut runs, mut total_s) = (0, 0.0);
        while runs < repeats || (total_s < MIN_TIMED_S && runs < MAX_REPEATS) {
            let mut plant = plant_of(kind, &setup, &settings)?;
            let mut controller = setup.controller.clone_box();
            let start = Instant::now();
            let (theta, steps) =
                closed_loop(plant.as_mut(), controller.as_mut(), duration_s, period_s);
            let wall = start.elapsed().as_secs_f64();
            (runs, total_s) = (runs + 1, total_s + wall);
            if let Some((_, first, _)) = &best {
                assert_eq!(first, &theta, "a repeat gave other numbers");
            }
            if best.as_ref().is_none_or(|(w, _, _)| wall < *w) {
                best = Some((wall, theta, steps));
            }
        }
        let (wall, theta, steps) = best.expect("at least one repeat");
        if let Some(bad) = theta.iter().find(|v| !v.is_finite()) {
            panic!(
                "the {} plant at dt = {dt} s diverged (θ = {bad})",
                kind.name()
            );
        }
        eprintln!(
            "  {:<8} dt = {:.2} ms, {iterations} it.: {steps} steps in {wall:.3} s ({:.0} steps/s)",
            kind.name(),
            dt * 1e3,
            steps as f64 / wall
        );
        rows.push(RowOut {
            plant: kind.name().into(),
            integrator: integrator(kind, &settings),
            dt_s: dt,
            solver_iterations: iterations,
            steps,
            best_wall_s: wall,
            steps_per_s: steps as f64 / wall,
            theta,
        });
    }
    Ok(rows)
}

/// How a plant integrates, for the table.
fn integrator(kind: PlantKind, settings: &PhysicsSettings) -> String {
    match kind {
        PlantKind::Physics => format!(
            "rapier multibody, {} substep{}",
            settings.solver_iterations,
            if settings.solver_iterations == 1 {
                ""
            } else {
                "s"
            }
        ),
        PlantKind::Analytic => "RK4".into(),
    }
}

/// The one place that builds a plant through loopsim's runner (kept here so that a change of
/// the runner's API touches one line).
fn plant_of(
    kind: PlantKind,
    setup: &Setup,
    settings: &PhysicsSettings,
) -> Result<Box<dyn Plant>, Error> {
    loopsim::runner::build_plant(kind, setup, settings)
}

/// Runs the closed loop for `duration_s`: at each control sample t = j·period the controller
/// reads the state and its output is held over `period / dt` plant steps. Returns θ at every
/// sample (the last one at t = duration) and the plant steps taken.
fn closed_loop(
    plant: &mut dyn Plant,
    controller: &mut dyn Controller,
    duration_s: f64,
    period_s: f64,
) -> (Vec<f64>, usize) {
    let hold = (period_s / plant.dt_s()).round() as usize;
    let samples = (duration_s / period_s).round() as usize;
    let theta_at = plant
        .layout()
        .state_names()
        .iter()
        .position(|n| n == "theta")
        .expect("the cart-pendulum has θ");
    let mut theta = Vec::with_capacity(samples + 1);
    for j in 0..samples {
        let x = plant.state();
        theta.push(x[theta_at]);
        let u = controller.update(j as f64 * period_s, &x);
        for _ in 0..hold {
            plant.step(&u);
        }
    }
    theta.push(plant.state()[theta_at]);
    (theta, samples * hold)
}
