//! End-to-end cost of `loopsim run` on the bundled cart-pendulum LQR scenario stretched to 100 s
//! (100 000 steps of 1 ms), per plant, against the bare plant step:
//! - `bare_step`: the plant alone, stepped 100 000 times under a constant input;
//! - `run_no_recording`: the whole run (scenario build, LQR design, loop, controller, running
//!   summary) with no recording, as `loopsim run --no-save`;
//! - `run_recorded`: the same, recording every sample to a `.rrd` file.
//!
//! The targets: `run_no_recording` within 1.3× of `bare_step`, the analytic run at
//! ≥ 2 M steps/s, and the recording at < 25 % extra (ratios from one `cargo bench --bench run`).

use std::path::Path;

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use loopsim::plant::PlantKind;
use loopsim::runner::{build_plant, run, RunOutputs};
use loopsim::scenario::Scenario;
use nalgebra::DVector;

const STEPS: u64 = 100_000;

/// The bundled LQR scenario, 100 s, on one plant.
fn scenario(plant: PlantKind) -> Scenario {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/cart_pendulum_lqr.toml");
    let text = std::fs::read_to_string(&path)
        .unwrap()
        .replace("duration_s = 5.0", "duration_s = 100.0")
        .replace(
            "plants = [\"physics\", \"analytic\"]",
            &format!("plants = [\"{}\"]", plant.name()),
        );
    Scenario::parse(&path, text).unwrap()
}

fn bench_plant(c: &mut Criterion, plant: PlantKind) {
    let s = scenario(plant);
    let setup = s.build().unwrap();
    let settings = s.file.physics_settings();
    let mut group = c.benchmark_group(format!("cart_100s_{}", plant.name()));
    group.throughput(Throughput::Elements(STEPS));
    group.sample_size(10);
    group.bench_function("bare_step", |b| {
        b.iter(|| {
            let mut p = build_plant(plant, &setup, &settings).unwrap();
            let u = DVector::from_element(1, 1.0);
            let mut applied = DVector::zeros(1);
            for _ in 0..STEPS {
                p.step_into(&u, None, &mut applied);
            }
            p.state()
        })
    });
    group.bench_function("run_no_recording", |b| {
        b.iter(|| run(&s, &RunOutputs::default()).unwrap())
    });
    let dir = tempfile::tempdir().unwrap();
    let rrd = dir.path().join("run.rrd");
    group.bench_function("run_recorded", |b| {
        b.iter(|| {
            let outputs = RunOutputs {
                recording: Some(&rrd),
                ..RunOutputs::default()
            };
            run(&s, &outputs).unwrap()
        })
    });
    group.finish();
}

fn runs(c: &mut Criterion) {
    bench_plant(c, PlantKind::Analytic);
    bench_plant(c, PlantKind::Physics);
}

criterion_group!(benches, runs);
criterion_main!(benches);
