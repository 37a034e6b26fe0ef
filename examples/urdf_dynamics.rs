//! Samples the generic rigid-body model of a URDF at seeded random states and prints, as one JSON
//! object, each state with its joint accelerations: the loopsim side of `bench/rbd/` (which
//! computes the same accelerations with Pinocchio).
//!
//! `cargo run --release --example urdf_dynamics -- URDF [--samples N] [--seed S]`
//!
//! Joints are in the model's order (depth-first from the root); q is uniform in ±π rad (revolute)
//! or ±1 m (prismatic), q̇ in ±3, τ in ±2 (SI units); q̈ includes the viscous damping −b q̇.

use std::path::PathBuf;
use std::process::ExitCode;

use clap::Parser;
use loopsim::models::rigid::tree::Joint;
use loopsim::models::rigid::RigidModel;
use loopsim::robot::RobotDescription;
use rand::{Rng, SeedableRng};
use serde_json::json;

#[derive(Parser)]
struct Args {
    urdf: PathBuf,
    #[arg(long, default_value_t = 100)]
    samples: usize,
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Gravitational acceleration along −z, m/s².
    #[arg(long, default_value_t = 9.81)]
    gravity_m_s2: f64,
}

/// The width of the regularised friction law in the printed q̈, rad/s or m/s.
const FRICTION_VELOCITY: f64 = 1e-3;

fn main() -> ExitCode {
    let args = Args::parse();
    let model = match RobotDescription::load(&args.urdf)
        .and_then(|d| RigidModel::from_urdf(&d, args.gravity_m_s2))
    {
        // The Coulomb friction as the regularised law in q̈, so that Pinocchio's F can be
        // compared (the twin's default applies it as an impulse after each step instead).
        Ok(m) => m.with_friction_velocity(Some(FRICTION_VELOCITY)),
        Err(e) => {
            eprintln!("error: {e}");
            return ExitCode::from(2);
        }
    };
    let bodies = &model.tree.bodies;
    let joints: Vec<_> = bodies
        .iter()
        .map(|b| {
            let kind = match b.joint {
                Joint::Revolute => "revolute",
                Joint::Prismatic => "prismatic",
            };
            json!({ "name": b.name, "kind": kind, "damping": b.damping })
        })
        .collect();
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(args.seed);
    let mut samples = Vec::new();
    for _ in 0..args.samples {
        let q: Vec<f64> = bodies
            .iter()
            .map(|b| match b.joint {
                Joint::Revolute => rng.random_range(-std::f64::consts::PI..std::f64::consts::PI),
                Joint::Prismatic => rng.random_range(-1.0..1.0),
            })
            .collect();
        let qd: Vec<f64> = bodies.iter().map(|_| rng.random_range(-3.0..3.0)).collect();
        let tau: Vec<f64> = bodies.iter().map(|_| rng.random_range(-2.0..2.0)).collect();
        let Some(qdd) = model.acceleration(&q, &qd, &tau) else {
            eprintln!("error: singular mass matrix at q = {q:?}");
            return ExitCode::from(1);
        };
        samples.push(json!({ "q": q, "qd": qd, "tau": tau, "qdd": qdd.to_vec() }));
    }
    let out = json!({
        "urdf": args.urdf.display().to_string(),
        "gravity_m_s2": args.gravity_m_s2,
        "friction_velocity": FRICTION_VELOCITY,
        "joints": joints,
        "samples": samples,
    });
    println!("{out}");
    ExitCode::SUCCESS
}
