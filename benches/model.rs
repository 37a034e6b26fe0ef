//! The cost of one analytic derivative ẋ = f(x, u): the hand-derived cart-pendulum beside the
//! generic rigid-body model (src/models/rigid/) of the same URDF, of the 3-DoF double pendulum on
//! a cart, and of the 3-RRR closed chain (generic: 7 tree joints and two loop closures; hand: a
//! 15 × 15 KKT solve). Also the exact Jacobians (A, B) by dual numbers.
//!
//! `cargo bench --bench model`

use std::path::Path;

use criterion::{black_box, criterion_group, criterion_main, Criterion};
use loopsim::models::cart_pendulum::CartPendulum;
use loopsim::models::rigid::RigidModel;
use loopsim::models::three_rrr::ThreeRrr;
use loopsim::models::Model;
use loopsim::robot::RobotDescription;
use nalgebra::DVector;

fn robot(name: &str) -> RobotDescription {
    RobotDescription::load(
        &Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("urdf")
            .join(name),
    )
    .unwrap()
}

/// ns per `derivative_into` of `model` at `x` (a state away from symmetric zeros).
fn derivative(c: &mut Criterion, name: &str, model: &dyn Model, x: &DVector<f64>) {
    let u = DVector::from_element(model.input_dim(), 0.3);
    let q = vec![0.0; model.layout().joint_count()];
    let mut dx = DVector::zeros(x.len());
    c.bench_function(name, |b| {
        b.iter(|| {
            model.derivative_into(black_box(x), black_box(&u), &q, &mut dx);
            black_box(dx[1])
        })
    });
}

fn models(c: &mut Criterion) {
    let cart = robot("cart_pendulum.urdf");
    let x = DVector::from_vec(vec![0.1, -0.2, 0.3, 0.4]);
    derivative(
        c,
        "derivative/cart_pendulum_hand",
        &CartPendulum::from_urdf(&cart, 9.81).unwrap(),
        &x,
    );
    let generic = RigidModel::from_urdf(&cart, 9.81).unwrap();
    derivative(c, "derivative/cart_pendulum_generic", &generic, &x);
    let double = RigidModel::from_urdf(&robot("double_cart_pendulum.urdf"), 9.81).unwrap();
    let x3 = DVector::from_vec(vec![0.1, -0.2, 0.3, 0.4, -0.2, 0.5]);
    derivative(c, "derivative/double_cart_pendulum_generic", &double, &x3);
    let u = DVector::from_element(1, 0.3);
    c.bench_function("jacobians/double_cart_pendulum_generic", |b| {
        b.iter(|| black_box(double.jacobians(black_box(&x3), &u)))
    });
    let rrr = robot("three_rrr.urdf");
    let hand = ThreeRrr::from_urdf(&rrr, [0.31, 0.1789, 1.4811], 0.0).unwrap();
    let z = hand
        .state_at([0.31, 0.1789, 1.4811], [0.5, -0.3, 0.2])
        .unwrap();
    derivative(c, "derivative/three_rrr_hand", &hand, &z);
    let (q, v) = (
        ThreeRrr::tree_coordinates(&z.as_slice()[..9]),
        ThreeRrr::tree_coordinates(&z.as_slice()[9..]),
    );
    let xg = DVector::from_iterator(14, q.iter().zip(&v).flat_map(|(a, b)| [*a, *b]));
    let generic = RigidModel::from_urdf(&rrr, 9.81).unwrap();
    derivative(c, "derivative/three_rrr_generic", &generic, &xg);
}

/// A planar chain of `n` links (0.1 m, 0.1 kg, full inertia tensors) as URDF text.
fn chain_urdf(n: usize) -> String {
    let mut s = String::from("<robot name=\"chain\"><link name=\"l0\"/>");
    for i in 1..=n {
        s += &format!(
            "<link name=\"l{i}\"><inertial><origin xyz=\"0 0 -0.05\" rpy=\"0.1 0.2 0.3\"/>\
             <mass value=\"0.1\"/><inertia ixx=\"1e-4\" ixy=\"1e-6\" ixz=\"2e-6\" \
             iyy=\"1.2e-4\" iyz=\"3e-6\" izz=\"2e-5\"/></inertial></link>\
             <joint name=\"j{i}\" type=\"continuous\"><parent link=\"l{p}\"/>\
             <child link=\"l{i}\"/><origin xyz=\"0 0 {z}\"/><axis xyz=\"0 1 0\"/>\
             <limit effort=\"1\" velocity=\"10\"/></joint>",
            p = i - 1,
            z = if i == 1 { 0.0 } else { -0.1 },
        );
    }
    s + "</robot>"
}

/// The generic twin's derivative (the articulated-body algorithm) beside the composite-rigid-
/// body path (CRBA + LDLᵀ, what the twin used before) on chains of 2…64 links.
fn chains(c: &mut Criterion) {
    use loopsim::models::rigid::dynamics::{forward_dynamics, transforms};
    for n in [2, 8, 16, 32, 64] {
        let desc = RobotDescription::from_source(Path::new("chain.urdf"), chain_urdf(n)).unwrap();
        let model = RigidModel::from_urdf(&desc, 9.81).unwrap();
        let x = DVector::from_fn(2 * n, |i, _| 0.1 + 0.01 * i as f64);
        derivative(c, &format!("chain/aba/{n}"), &model, &x);
        let q: Vec<f64> = (0..n).map(|i| x[2 * i]).collect();
        let qd: Vec<f64> = (0..n).map(|i| x[2 * i + 1]).collect();
        let tau = vec![0.3; n];
        c.bench_function(&format!("chain/crba/{n}"), |b| {
            b.iter(|| {
                let xs = transforms(&model.tree, black_box(&q));
                black_box(forward_dynamics(&model.tree, &xs, &qd, &tau, 9.81).map(|r| r.0[0]))
            })
        });
    }
}

criterion_group!(benches, models, chains);
criterion_main!(benches);
