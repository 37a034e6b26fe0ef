//! Steps per second of the cart-pendulum plants: rapier physics against the analytic RK4 model.
//! Each iteration advances a freshly built plant by 1000 steps of 1 ms under a constant input.

use std::path::Path;

use criterion::{criterion_group, criterion_main, BatchSize, Criterion, Throughput};
use loopsim::runner::build_plant;
use loopsim::scenario::Scenario;
use nalgebra::DVector;

const STEPS: u64 = 1000;

fn plants(c: &mut Criterion) {
    let scenario = Scenario::load(
        &Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/cart_pendulum_release.toml"),
    )
    .unwrap();
    let setup = scenario.build().unwrap();
    let f = &scenario.file;
    let settings = f.physics_settings();
    let u = DVector::from_element(1, 1.0);
    let mut group = c.benchmark_group("cart_pendulum_1000_steps");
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

criterion_group!(benches, plants);
criterion_main!(benches);
