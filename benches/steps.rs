//! Steps per second of the cart-pendulum, two-wheel, motor-drive and 3-RRR plants: rapier physics
//! against the analytic RK4 model.
//! Each iteration advances a freshly built plant by 1000 steps of 1 ms under a constant input.

use std::path::Path;

use criterion::{criterion_group, criterion_main, BatchSize, Criterion, Throughput};
use loopsim::runner::build_plant;
use loopsim::scenario::Scenario;
use nalgebra::DVector;

const STEPS: u64 = 1000;

/// Both plants of `file` (a bundled scenario) under the constant input `u` (every input).
fn plants_of(c: &mut Criterion, file: &str, group_name: &str, u: f64) {
    let scenario = Scenario::load(
        &Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("scenarios")
            .join(file),
    )
    .unwrap();
    let setup = scenario.build().unwrap();
    let settings = scenario.file.physics_settings();
    let u = DVector::from_element(setup.model.input_dim(), u);
    let mut group = c.benchmark_group(group_name);
    group.throughput(Throughput::Elements(STEPS));
    for kind in &setup.plants {
        group.bench_function(kind.name(), |b| {
            b.iter_batched(
                || build_plant(*kind, &setup, &settings).unwrap(),
                |mut plant| {
                    for _ in 0..STEPS {
                        plant.step(&u);
                    }
                    plant
                },
                BatchSize::SmallInput,
            )
        });
    }
    group.finish();
}

fn plants(c: &mut Criterion) {
    plants_of(
        c,
        "cart_pendulum_release.toml",
        "cart_pendulum_1000_steps",
        1.0,
    );
    // Impulse joints, floor contacts, 16 solver iterations.
    plants_of(c, "two_wheel_lqr.toml", "two_wheel_1000_steps", 0.01);
    // The IPMSM on the lever rig: currents and inverter beside the multibody step (0.5 ms).
    plants_of(c, "motor_arm_open_loop.toml", "motor_arm_1000_steps", 12.0);
    // Closed chains: the multibody legs with two loop-closure impulse joints (16 iterations)
    // against the 9-coordinate constrained model (a 15 × 15 KKT solve per RK4 stage).
    plants_of(c, "three_rrr_open_loop.toml", "three_rrr_1000_steps", 0.01);
}

criterion_group!(benches, plants);
criterion_main!(benches);
