//! Solve times of LMI designs: (a) the 3-rule discrete PDC H∞ design of the cart-pendulum
//! (scenarios/designs/cart_pendulum_pdc_hinf.toml), (b) a 4-rule, 6-state, 2-input mixed H2/H∞
//! PDC design with the pole region Re s < −0.2 ∩ a 60° sector.

use std::path::Path;

use criterion::{criterion_group, criterion_main, Criterion};
use loopsim::design::Spec;
use loopsim::synth::feedback::{state_feedback, FeedbackSpec, Scheme, StateSpace, Time};
use loopsim::synth::regions::Region;
use nalgebra::DMatrix;

/// Four rules: a lightly damped 6-state chain with rule-dependent stiffness and input gain.
fn six_state_rules() -> Vec<StateSpace> {
    (0..4)
        .map(|r| {
            let k = 1.0 + 0.5 * r as f64;
            let mut a = DMatrix::zeros(6, 6);
            for i in 0..3 {
                a[(2 * i, 2 * i + 1)] = 1.0;
                a[(2 * i + 1, 2 * i)] = -k * (i + 1) as f64;
                a[(2 * i + 1, 2 * i + 1)] = -0.05;
                if i > 0 {
                    a[(2 * i + 1, 2 * i - 2)] = 0.3 * k;
                }
            }
            let mut b2 = DMatrix::zeros(6, 2);
            b2[(1, 0)] = 1.0 + 0.1 * r as f64;
            b2[(3, 0)] = 0.5;
            b2[(3, 1)] = 0.5;
            b2[(5, 1)] = 1.0;
            let mut b1 = DMatrix::zeros(6, 1);
            b1[(3, 0)] = 1.0;
            let mut c1 = DMatrix::zeros(8, 6);
            for i in 0..6 {
                c1[(i, i)] = 1.0;
            }
            let mut d12 = DMatrix::zeros(8, 2);
            d12[(6, 0)] = 0.5;
            d12[(7, 1)] = 0.5;
            StateSpace::new(a, b2).with_performance(b1, c1, DMatrix::zeros(8, 1), d12)
        })
        .collect()
}

fn designs(c: &mut Criterion) {
    let mut group = c.benchmark_group("lmi_design");
    group.sample_size(10);
    let spec = Spec::load(
        &Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("scenarios/designs/cart_pendulum_pdc_hinf.toml"),
    )
    .unwrap();
    group.bench_function("cart_pendulum_pdc_hinf_3_rules", |b| {
        b.iter(|| spec.solve().unwrap())
    });
    let ilmi = Spec::load(
        &Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("scenarios/designs/cart_pendulum_pdc_ilmi.toml"),
    )
    .unwrap();
    group.bench_function("cart_pendulum_pdc_ilmi_3_rules_delay_affine", |b| {
        b.iter(|| ilmi.solve().unwrap())
    });
    let rules = six_state_rules();
    let mixed = FeedbackSpec {
        scheme: Scheme::Pdc,
        regions: vec![
            Region::HalfPlane { max_real: -0.2 },
            Region::Sector {
                half_angle_rad: 60f64.to_radians(),
            },
        ],
        hinf_weight: Some(1.0),
        h2_weight: Some(1.0),
        ..FeedbackSpec::stabilize(Time::Continuous)
    };
    group.bench_function("pdc_h2_hinf_region_4_rules_6_states", |b| {
        b.iter(|| state_feedback(&rules, &mixed).unwrap_or_else(|e| panic!("{e}")))
    });
    group.finish();
}

criterion_group!(benches, designs);
criterion_main!(benches);
