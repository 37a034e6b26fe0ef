//! The generic rigid-body model (`[model] kind = "urdf"`, src/models/rigid/) against the
//! hand-derived models of the same URDFs, against itself (energy, exact Jacobians), and on URDFs
//! it must refuse.

use crate::common;

use std::path::{Path, PathBuf};

use loopsim::models::cart_pendulum::CartPendulum;
use loopsim::models::rigid::scalar::Dual;
use loopsim::models::rigid::RigidModel;
use loopsim::models::rotor::{Load, Rotor};
use loopsim::models::{rk4_step, Model};
use loopsim::robot::RobotDescription;
use nalgebra::{DMatrix, DVector};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

const G: f64 = 9.81;

fn urdf(name: &str) -> PathBuf {
    common::repo().join("urdf").join(name)
}

fn load(name: &str) -> RobotDescription {
    RobotDescription::load(&urdf(name)).unwrap()
}

/// The same URDF with every `<dynamics damping>` set to zero.
fn undamped(name: &str) -> RobotDescription {
    let path = urdf(name);
    let text = std::fs::read_to_string(&path).unwrap();
    // Every `key="…"` value set to 0.
    let zero = |s: &str, key: &str| -> String {
        let mut out = String::new();
        let mut rest = s;
        while let Some(i) = rest.find(key) {
            out.push_str(&rest[..i + key.len()]);
            rest = &rest[i + key.len()..];
            let end = rest.find('"').unwrap();
            out.push('0');
            rest = &rest[end..];
        }
        out.push_str(rest);
        out
    };
    let text = zero(&zero(&text, "damping=\""), "friction=\"");
    RobotDescription::from_source(&path, text).unwrap()
}

/// A seeded random state: positions in ±π (±1 m for prismatic), rates in ±4.
fn random_state(model: &RigidModel, rng: &mut ChaCha8Rng) -> DVector<f64> {
    let n = model.state_dim();
    DVector::from_iterator(
        n,
        model
            .layout()
            .states
            .iter()
            .map(|s| match (s.unit, s.name.ends_with("_dot")) {
                ("m", _) => rng.random_range(-1.0..1.0),
                (_, false) => rng.random_range(-std::f64::consts::PI..std::f64::consts::PI),
                (_, true) => rng.random_range(-4.0..4.0),
            }),
    )
}

fn random_input(model: &dyn Model, rng: &mut ChaCha8Rng) -> DVector<f64> {
    DVector::from_iterator(
        model.input_dim(),
        model
            .layout()
            .inputs
            .iter()
            .map(|i| rng.random_range(-i.limit..i.limit)),
    )
}

/// Largest |a − b| / max(1, |a|) over the entries.
fn rel_diff(a: &DVector<f64>, b: &DVector<f64>) -> f64 {
    a.iter()
        .zip(b.iter())
        .map(|(x, y)| (x - y).abs() / x.abs().max(1.0))
        .fold(0.0, f64::max)
}

/// The generic model and a hand-derived one agree on ẋ (with inputs and external joint forces)
/// at 1,000 seeded random states.
fn agree_at_random_states(name: &str, hand: &dyn Model, generic: &RigidModel) -> f64 {
    assert_eq!(
        hand.layout().state_names().len(),
        generic.state_dim(),
        "{name}"
    );
    let mut rng = ChaCha8Rng::seed_from_u64(17);
    let mut worst = 0.0_f64;
    for _ in 0..1000 {
        let x = random_state(generic, &mut rng);
        let u = random_input(hand, &mut rng);
        let ext: Vec<f64> = (0..generic.dof())
            .map(|_| rng.random_range(-1.0..1.0))
            .collect();
        let a = hand.derivative_forced(&x, &u, &ext);
        let b = generic.derivative_forced(&x, &u, &ext);
        worst = worst.max(rel_diff(&a, &b));
    }
    worst
}

#[test]
fn the_generic_model_matches_the_hand_derived_cart_pendulum() {
    let d = load("cart_pendulum.urdf");
    let hand = CartPendulum::from_urdf(&d, G).unwrap();
    let generic = RigidModel::from_urdf(&d, G).unwrap();
    assert_eq!(
        generic.layout().state_names(),
        [
            "cart_slider",
            "cart_slider_dot",
            "pole_hinge",
            "pole_hinge_dot"
        ]
    );
    assert_eq!(generic.layout().inputs[0].limit, 100.0);
    let worst = agree_at_random_states("cart", &hand, &generic);
    // The issue's bound: 1e-9 relative (two different orderings of O(10) operations).
    assert!(
        worst < 1e-9,
        "cart-pendulum: worst relative difference {worst:e}"
    );
    eprintln!("cart-pendulum: worst relative difference {worst:e}");
}

#[test]
fn the_generic_model_matches_the_hand_derived_rotors() {
    for name in ["motor_arm.urdf", "motor_inertia.urdf"] {
        let d = load(name);
        let hand = Rotor::from_urdf(&d, G, Load::Gravity).unwrap();
        let generic = RigidModel::from_urdf(&d, G).unwrap();
        let worst = agree_at_random_states(name, &hand, &generic);
        assert!(worst < 1e-9, "{name}: worst relative difference {worst:e}");
        eprintln!("{name}: worst relative difference {worst:e}");
    }
}

/// The bundled URDFs the generic model represents (trees and closed chains; the two-wheel robot
/// rolls on the floor through contacts, which is not a fixed-base tree).
fn bundled_trees() -> Vec<String> {
    let mut names: Vec<String> = std::fs::read_dir(common::repo().join("urdf"))
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.ends_with(".urdf") && n != "two_wheel_pendulum.urdf" && n != "three_rrr.urdf")
        .collect();
    names.sort();
    names
}

/// The largest |E(t) − E₀| / scale over 10 s of RK4 at step `dt` from `x0`, no input.
fn energy_drift(model: &RigidModel, x0: &DVector<f64>, dt: f64) -> f64 {
    let u = DVector::zeros(model.input_dim());
    let e0 = model.energy(x0.as_slice());
    // The energy scale: the largest of |E₀|, the kinetic and the potential energy.
    let scale = e0
        .abs()
        .max(model.kinetic_energy(x0.as_slice()))
        .max(model.potential_energy(x0.as_slice()).abs());
    let mut x = x0.clone();
    let mut drift = 0.0_f64;
    for _ in 0..(10.0 / dt).round() as usize {
        x = rk4_step(model, &x, &u, dt);
        drift = drift.max((model.energy(x.as_slice()) - e0).abs() / scale);
    }
    drift
}

/// Without damping the model conserves energy: what RK4 loses is its own truncation error, which
/// shrinks as dt⁴ (a wrong Coriolis or gravity term would leave a drift that does not).
#[test]
fn without_damping_rk4_conserves_energy_over_ten_seconds() {
    for name in bundled_trees() {
        let model = RigidModel::from_urdf(&undamped(&name), G).unwrap();
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        let x0 = random_state(&model, &mut rng) * 0.5;
        let (coarse, fine) = (
            energy_drift(&model, &x0, 1e-3),
            energy_drift(&model, &x0, 5e-4),
        );
        eprintln!("{name}: energy drift over 10 s of RK4: {coarse:e} at 1 ms, {fine:e} at 0.5 ms");
        // Measured at 1 ms / 0.5 ms: double cart-pendulum 1.3e-7 / 8.5e-9, acrobot 6.7e-8 /
        // 4.5e-9 (both chaotic here), Furuta 7.7e-9 / 5.0e-10, cart-pendulum 7.4e-12 / 4.6e-13;
        // example-robot-data's double pendulum 3.7e-6 / 1.5e-7 (inverted, 0.27 and 0.33 kg links
        // of 1e-3 kg·m²: its motion is ten times faster, and the drift goes as dt⁴ as it should).
        let bound = if name == "double_pendulum.urdf" {
            3e-7
        } else {
            2e-8
        };
        assert!(
            fine < bound,
            "{name}: relative energy drift {fine:e} at 0.5 ms"
        );
        // Fourth order: halving the step divides the drift by about 16 (unless it is at rounding).
        assert!(
            fine < coarse / 8.0 || fine < 1e-12,
            "{name}: {coarse:e} → {fine:e}"
        );
    }
}

#[test]
fn the_energy_rate_is_input_power_minus_dissipation() {
    for name in bundled_trees() {
        let model = RigidModel::from_urdf(&load(&name), G).unwrap();
        let mut rng = ChaCha8Rng::seed_from_u64(5);
        let bodies = &model.tree.bodies;
        let v_s = model.friction_velocity;
        let mut worst = 0.0_f64;
        for _ in 0..1000 {
            let x = random_state(&model, &mut rng);
            let u = random_input(&model, &mut rng);
            let ext: Vec<f64> = (0..model.dof())
                .map(|_| rng.random_range(-1.0..1.0))
                .collect();
            let dx = model.derivative_forced(&x, &u, &ext);
            // dE/dt = ∇E · ẋ, exactly: E at x + ε ẋ.
            let xe: Vec<Dual<f64>> = x
                .iter()
                .zip(dx.iter())
                .map(|(a, b)| Dual::new(*a, *b))
                .collect();
            let rate = model.energy(&xe).eps;
            let qd = |j: usize| x[2 * j + 1];
            // Every tree joint's rate (mimic joints' from the joints they follow) loses power to
            // its damping (and its Coulomb friction when it is the regularised −F tanh(q̇ / v_s)).
            let q_r: Vec<f64> = (0..model.dof()).map(|j| x[2 * j]).collect();
            let qd_r: Vec<f64> = (0..model.dof()).map(qd).collect();
            let (_, qd_tree) = model.expand(&q_r, &qd_r);
            let mut power: f64 = bodies
                .iter()
                .zip(&qd_tree)
                .map(|(b, v)| {
                    // The regularised law is in the vector field; stick–slip friction is an
                    // impulse after each substep, not in it.
                    let friction = v_s.map_or(0.0, |v_s| b.friction * (v / v_s).tanh());
                    -(b.damping * v + friction) * v
                })
                .sum();
            power += (0..model.dof()).map(|j| ext[j] * qd(j)).sum::<f64>();
            for (k, input) in model.layout().inputs.iter().enumerate() {
                let j = model
                    .joint_names()
                    .iter()
                    .position(|n| *n == input.joints[0])
                    .unwrap();
                power += u[k] * qd(j);
            }
            let scale = power.abs().max(1.0);
            worst = worst.max((rate - power).abs() / scale);
        }
        eprintln!("{name}: dE/dt against input power − dissipation, worst {worst:e}");
        assert!(worst < 1e-9, "{name}: {worst:e}");
    }
}

#[test]
fn exact_jacobians_agree_with_central_differences() {
    for name in bundled_trees() {
        let model = RigidModel::from_urdf(&load(&name), G).unwrap();
        let mut rng = ChaCha8Rng::seed_from_u64(9);
        for _ in 0..20 {
            let x = random_state(&model, &mut rng);
            let u = random_input(&model, &mut rng);
            let (a, b) = model.jacobians(&x, &u);
            let n = x.len();
            for j in 0..n {
                let h = 1e-6;
                let (mut xp, mut xm) = (x.clone(), x.clone());
                xp[j] += h;
                xm[j] -= h;
                let fd = (model.derivative(&xp, &u) - model.derivative(&xm, &u)) / (2.0 * h);
                // Central differences at h = 1e-6 are good to about 1e-7 relative here.
                let d = rel_diff(&fd, &a.column(j).into_owned());
                assert!(d < 1e-6, "{name}: ∂f/∂x{j} differs by {d:e}");
            }
            for k in 0..u.len() {
                let (mut up, mut um) = (u.clone(), u.clone());
                up[k] += 1e-3;
                um[k] -= 1e-3;
                // f is affine in u: the difference is exact up to rounding.
                let fd = (model.derivative(&x, &up) - model.derivative(&x, &um)) / 2e-3;
                let d = rel_diff(&fd, &b.column(k).into_owned());
                assert!(d < 1e-9, "{name}: ∂f/∂u{k} differs by {d:e}");
            }
        }
    }
}

/// A URDF that the generic model must refuse, and what its message must name.
fn refused(body: &str) -> String {
    let text = format!(
        "<?xml version=\"1.0\"?>\n<robot name=\"bad\">\n  <link name=\"world\"/>\n{body}</robot>\n"
    );
    let path = Path::new("bad.urdf");
    match RobotDescription::from_source(path, text).and_then(|d| RigidModel::from_urdf(&d, G)) {
        Ok(_) => panic!("accepted:\n{body}"),
        Err(e) => e.to_string(),
    }
}

const POLE: &str = r#"  <link name="pole">
    <inertial><mass value="1"/><inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.01"/></inertial>
  </link>
"#;

fn joint(kind: &str, extra: &str) -> String {
    format!(
        "  <joint name=\"hinge\" type=\"{kind}\">\n    <parent link=\"world\"/>\n    <child link=\"pole\"/>\n    <axis xyz=\"0 1 0\"/>\n{extra}  </joint>\n"
    )
}

#[test]
fn urdfs_the_generic_model_cannot_represent_are_refused_at_their_element() {
    let floating = refused(&format!("{POLE}{}", joint("floating", "")));
    assert!(
        floating.contains("bad.urdf:7")
            && floating.contains("`hinge`")
            && floating.contains("is floating"),
        "{floating}"
    );
    let planar = refused(&format!("{POLE}{}", joint("planar", "")));
    assert!(
        planar.contains("bad.urdf:7") && planar.contains("is planar"),
        "{planar}"
    );
    // A moving link without <inertial> is massless, as Pinocchio reads it: one carrying a
    // massive link is a model (a virtual link); the loader refuses one that moves no mass.
    let bob = "  <link name=\"bob\">\n    <inertial><mass value=\"1\"/><inertia ixx=\"0.1\" ixy=\"0\" ixz=\"0\" iyy=\"0.1\" iyz=\"0\" izz=\"0.1\"/></inertial>\n  </link>\n  <joint name=\"weld\" type=\"fixed\">\n    <parent link=\"pole\"/>\n    <child link=\"bob\"/>\n  </joint>\n";
    let virtual_link = format!(
        "<?xml version=\"1.0\"?>\n<robot name=\"v\">\n  <link name=\"world\"/>\n  <link name=\"pole\"/>\n{bob}{}</robot>\n",
        joint("continuous", "")
    );
    let d = RobotDescription::from_source(Path::new("v.urdf"), virtual_link).unwrap();
    assert!(RigidModel::from_urdf(&d, G).is_ok());
    let empty = refused(&format!(
        "  <link name=\"pole\"/>\n{}",
        joint("continuous", "")
    ));
    assert!(
        empty.contains("bad.urdf:") && empty.contains("zero mass"),
        "{empty}"
    );
    // Every moment non-negative, but ixy makes an eigenvalue 0.1 − 0.5 < 0: not a body.
    let skew = POLE.replace("ixy=\"0\"", "ixy=\"0.5\"");
    let not_psd = refused(&format!("{skew}{}", joint("continuous", "")));
    assert!(
        not_psd.contains("bad.urdf:4") && not_psd.contains("not positive semi-definite"),
        "{not_psd}"
    );
    // Two joints each mimicking the other: no independent joint to end at.
    let two = format!(
        "{POLE}  <link name=\"arm\">\n    <inertial><mass value=\"1\"/><inertia ixx=\"0.1\" ixy=\"0\" ixz=\"0\" iyy=\"0.1\" iyz=\"0\" izz=\"0.1\"/></inertial>\n  </link>\n{}  <joint name=\"follower\" type=\"continuous\">\n    <parent link=\"world\"/>\n    <child link=\"arm\"/>\n    <mimic joint=\"hinge\"/>\n  </joint>\n",
        joint("continuous", "    <mimic joint=\"follower\"/>\n")
    );
    // A cycle is refused when the file is read, before any model is built.
    let cycle = format!(
        "{POLE}{}  <joint name=\"back\" type=\"continuous\">\n    <parent link=\"pole\"/>\n    <child link=\"world\"/>\n  </joint>\n",
        joint("continuous", "")
    );
    let cycle = refused(&cycle);
    assert!(
        cycle.contains("bad.urdf:") && (cycle.contains("cycle") || cycle.contains("root")),
        "{cycle}"
    );
    let mimic = refused(&two);
    assert!(
        mimic.contains("bad.urdf:") && mimic.contains("cycle of mimics"),
        "{mimic}"
    );
}

/// The hand-derived 3-RRR (absolute angles and the platform pose, 9 coordinates, 6 closure
/// equations) against the generic model of the same URDF (the tree's 7 joint coordinates, two
/// `<loop_closure>` joints), at 1,000 seeded random consistent states: platform poses around the
/// paper's home and random actuated rates, mapped to the tree's relative joint angles
/// (elbow = β − q, platform_1 = φ − β₁). No Baumgarte term acts on the constraint manifold.
#[test]
fn the_generic_closed_chain_matches_the_hand_derived_three_rrr() {
    use loopsim::models::three_rrr::ThreeRrr;
    let d = load("three_rrr.urdf");
    let home = [0.31, 0.1789, 1.4811];
    let hand = ThreeRrr::from_urdf(&d, home, 0.0).unwrap();
    let generic = RigidModel::from_urdf(&d, G).unwrap();
    let order = [
        "base_1",
        "elbow_1",
        "platform_1",
        "base_2",
        "elbow_2",
        "base_3",
        "elbow_3",
    ];
    assert_eq!(generic.joint_names(), order);
    assert_eq!(
        generic.layout().input_names(),
        ["base_1", "base_2", "base_3"]
    );
    let mut rng = ChaCha8Rng::seed_from_u64(23);
    let (mut worst, mut tested) = (0.0_f64, 0);
    while tested < 1000 {
        let pose = [
            home[0] + rng.random_range(-0.05..0.05),
            home[1] + rng.random_range(-0.05..0.05),
            home[2] + rng.random_range(-0.2..0.2),
        ];
        let qd = [0, 1, 2].map(|_| rng.random_range(-2.0..2.0));
        let Some(z) = hand.state_at(pose, qd) else {
            continue;
        };
        tested += 1;
        let u = DVector::from_iterator(3, (0..3).map(|_| rng.random_range(-4.0..4.0)));
        let zd = hand.derivative(&z, &u);
        // Absolute (q, β, φ) to the tree's relative coordinates, for positions and rates.
        let tree = ThreeRrr::tree_coordinates;
        let (q, v) = (tree(&z.as_slice()[..9]), tree(&z.as_slice()[9..]));
        let tau = [u[0], 0.0, 0.0, u[1], 0.0, u[2], 0.0];
        let a = generic.acceleration(&q, &v, &tau).expect("regular");
        let expected = tree(&zd.as_slice()[9..]);
        for (x, y) in a.iter().zip(expected) {
            worst = worst.max((x - y).abs() / y.abs().max(1.0));
        }
    }
    eprintln!("3-RRR: worst relative difference in the joint accelerations {worst:e}");
    assert!(worst < 1e-9, "3-RRR: worst relative difference {worst:e}");
}

/// `loopsim synth` designs an LQR from a URDF alone (`[system] urdf = …`, the generic model
/// linearised exactly at the upright zero state) for every bundled tree robot with an input; the
/// closed loop A − B K is stable, which is what an LQR promises. For the cart-pendulum the gain
/// equals the one designed from the hand-derived model of the bundled scenario.
#[test]
fn synth_designs_an_lqr_for_every_bundled_urdf_robot_from_its_file() {
    let dir = tempfile::tempdir().unwrap();
    for name in bundled_trees() {
        let model = RigidModel::from_urdf(&load(&name), G).unwrap();
        let (n, m) = (model.state_dim(), model.input_dim());
        if m == 0 {
            continue;
        }
        let ones = |k: usize| vec!["1.0"; k].join(", ");
        let spec = dir.path().join(format!("{name}.toml"));
        let text = format!(
            "[system]\ntime = \"continuous\"\nurdf = {:?}\n\n[design]\nmethod = \"lqr\"\nq_diag = [{}]\nr_diag = [{}]\n",
            urdf(&name).display().to_string(),
            ones(n),
            ones(m)
        );
        std::fs::write(&spec, text).unwrap();
        let report = loopsim::design::Spec::load(&spec).unwrap().solve().unwrap();
        let k = &report.gains[0];
        let (a, b) = model.jacobians(&DVector::zeros(n), &DVector::zeros(m));
        let poles = (&a - &b * k).complex_eigenvalues();
        let slowest = poles.iter().map(|p| p.re).fold(f64::NEG_INFINITY, f64::max);
        eprintln!("{name}: LQR from the URDF, slowest closed-loop pole {slowest:.4} 1/s");
        assert!(
            slowest < 0.0,
            "{name}: closed loop not stable, poles {poles:?}"
        );
        if name == "cart_pendulum.urdf" {
            // The bundled scenario's world has the paper's g = 9.8 m/s².
            let model = RigidModel::from_urdf(&load(&name), 9.8).unwrap();
            let spec = loopsim::design::Spec::load(
                &common::repo().join("scenarios/designs/cart_pendulum_lqr.toml"),
            )
            .unwrap();
            let from_scenario = spec.solve().unwrap().gains[0].clone();
            let q = DMatrix::from_diagonal(&DVector::from_vec(vec![1.0, 1.0, 10.0, 1.0]));
            let generic = loopsim::control::lqr::Lqr::design(
                &model,
                DVector::zeros(4),
                DVector::zeros(1),
                &q,
                &DMatrix::identity(1, 1),
                loopsim::control::lqr::LqrDesign::Continuous,
                1e-3,
            )
            .unwrap();
            // The scenario's hand-derived model is linearised by central differences (about
            // 1e-9 relative), the generic one exactly.
            let rel = (&generic.k - &from_scenario).amax() / from_scenario.amax();
            eprintln!("cart-pendulum LQR gain, generic exact vs hand-derived: {rel:e} relative");
            assert!(rel < 1e-7, "{} vs {from_scenario}: {rel:e}", generic.k);
        }
    }
}

/// The 3-RRR open-loop run on the generic model (scenarios/three_rrr_urdf_open_loop.toml) and on
/// the hand-derived model (three_rrr_open_loop.toml): the same torques from the same pose give
/// the same analytic trajectory in their two sets of coordinates.
#[test]
fn the_three_rrr_runs_alike_on_the_generic_and_the_hand_derived_model() {
    let final_of = |name: &str, state: &str| {
        let report = common::run_quiet(&common::scenario(
            name,
            &[(
                "duration_s = 8.0",
                "duration_s = 8.0\nplants = [\"analytic\"]",
            )],
        ));
        let p = &report.plants[0];
        let i = p.state_names.iter().position(|s| s == state).unwrap();
        p.final_state[i]
    };
    let hand = final_of("three_rrr_open_loop.toml", "q1");
    let generic = final_of("three_rrr_urdf_open_loop.toml", "base_1");
    eprintln!("3-RRR q1 after 8 s: hand-derived {hand}, generic {generic}");
    // Measured 1.2e-14 apart (RK4 in two coordinate sets, the generic run with a Baumgarte term
    // α = 10 1/s, the hand-derived one without): 1e-9 leaves room for other rounding only.
    assert!((hand - generic).abs() < 1e-9, "{hand} vs {generic}");
}

/// Both plants hold a position limit and say which joint reached it and when. The cart is
/// pushed at 5 N against a rail shortened to ±0.2 m: both stop at the limit at the same step,
/// and the twin's cart never passes it (an inelastic stop).
#[test]
fn a_position_limit_is_held_and_reported_with_its_time_on_both_plants() {
    let dir = common::repo_copy();
    let urdf = dir.path().join("urdf/cart_pendulum.urdf");
    let text = std::fs::read_to_string(&urdf).unwrap();
    std::fs::write(
        &urdf,
        text.replace(
            "lower=\"-1000\" upper=\"1000\"",
            "lower=\"-0.2\" upper=\"0.2\"",
        ),
    )
    .unwrap();
    let path = dir.path().join("scenarios/pushed.toml");
    let scenario = "[model]\nurdf = \"../urdf/cart_pendulum.urdf\"\n[run]\nduration_s = 2.0\n[controller]\nkind = \"constant\"\nperiod_s = 0.001\nu = [5.0]\n";
    std::fs::write(&path, scenario).unwrap();
    let report = common::run_quiet(&loopsim::scenario::Scenario::load(&path).unwrap());
    let physics = report
        .plants
        .iter()
        .find(|p| p.plant.name() == "physics")
        .unwrap();
    let analytic = report
        .plants
        .iter()
        .find(|p| p.plant.name() == "analytic")
        .unwrap();
    let [event] = &physics.limit_events[..] else {
        panic!("events: {:?}", physics.limit_events);
    };
    let [twin_event] = &analytic.limit_events[..] else {
        panic!("events: {:?}", analytic.limit_events);
    };
    for e in [event, twin_event] {
        assert_eq!(
            (e.joint.as_str(), e.upper, e.limit),
            ("cart_slider", true, 0.2)
        );
    }
    let trace = report
        .traces
        .iter()
        .find(|t| t.plant.name() == "analytic")
        .unwrap();
    let x = &trace.states[0];
    // The stop puts the cart back on the limit after every step that would pass it.
    assert!(
        x.iter().all(|v| *v <= 0.2),
        "max x = {}",
        x.iter().cloned().fold(f64::MIN, f64::max)
    );
    assert!(
        (x.last().unwrap() - 0.2).abs() < 1e-12,
        "the pushed cart rests on the stop"
    );
    let crossing = twin_event.time_s;
    eprintln!(
        "physics at the limit at {} s, the twin at {crossing} s",
        event.time_s
    );
    // Before the limit the plants agree to about 1e-5 m; at 0.39 m/s that is well inside a step.
    assert!(
        (event.time_s - crossing).abs() <= 2e-3,
        "{} vs {crossing}",
        event.time_s
    );
    for p in [physics, analytic] {
        assert!(p
            .text()
            .contains("joint `cart_slider` reached its upper limit 0.2 at t ="));
    }
}

/// A `<mimic>` joint in the twin against the equation written by hand: two pendulums on the
/// world's y axis, the second following the first as q₂ = k q₁ + c. One coordinate; the
/// generalised inertia is I₁ + k² I₂ about the axis and the gravity torque
/// −m₁ g l₁ sin q − k m₂ g l₂ sin(k q + c) (the equations of a single body, by hand).
#[test]
fn a_mimic_joint_is_a_reduced_coordinate_with_the_hand_written_dynamics() {
    let (m1, l1, i1) = (1.0, 0.3, 0.01);
    let (m2, l2, i2) = (0.5, 0.2, 0.004);
    let (k, c) = (-1.5, 0.2);
    let body = format!(
        "  <link name=\"a\"><inertial><origin xyz=\"0 0 -{l1}\"/><mass value=\"{m1}\"/><inertia ixx=\"{i1}\" ixy=\"0\" ixz=\"0\" iyy=\"{i1}\" iyz=\"0\" izz=\"{i1}\"/></inertial></link>\n\
         <link name=\"b\"><inertial><origin xyz=\"0 0 -{l2}\"/><mass value=\"{m2}\"/><inertia ixx=\"{i2}\" ixy=\"0\" ixz=\"0\" iyy=\"{i2}\" iyz=\"0\" izz=\"{i2}\"/></inertial></link>\n\
         <joint name=\"lead\" type=\"continuous\"><parent link=\"world\"/><child link=\"a\"/><axis xyz=\"0 1 0\"/><dynamics damping=\"0.05\"/></joint>\n\
         <joint name=\"follow\" type=\"continuous\"><parent link=\"world\"/><child link=\"b\"/><axis xyz=\"0 1 0\"/><dynamics damping=\"0.02\"/><mimic joint=\"lead\" multiplier=\"{k}\" offset=\"{c}\"/></joint>\n"
    );
    let text = format!(
        "<?xml version=\"1.0\"?>\n<robot name=\"m\">\n  <link name=\"world\"/>\n{body}</robot>\n"
    );
    let d = RobotDescription::from_source(Path::new("m.urdf"), text).unwrap();
    let model = RigidModel::from_urdf(&d, G).unwrap();
    assert_eq!(model.layout().state_names(), ["lead", "lead_dot"]);
    assert!(model.layout().inputs.is_empty());
    let inertia = i1 + m1 * l1 * l1 + k * k * (i2 + m2 * l2 * l2);
    for (q, qd) in [(0.0, 0.0), (0.7, -1.3), (-2.0, 3.0)] {
        let x = nalgebra::DVector::from_vec(vec![q, qd]);
        let f = model.derivative(&x, &nalgebra::DVector::zeros(0));
        let torque = -m1 * G * l1 * f64::sin(q)
            - k * m2 * G * l2 * f64::sin(k * q + c)
            - 0.05 * qd
            - k * k * 0.02 * qd;
        let want = torque / inertia;
        // Recursions against one line of algebra: rounding only (measured ≤ 2e-15 relative).
        assert!(
            (f[1] - want).abs() <= 1e-12 * want.abs().max(1.0),
            "q = {q}: {} vs {want}",
            f[1]
        );
        assert_eq!(f[0], qd);
        let signals = model.signals(&x);
        assert_eq!(signals.len(), 1);
        assert_eq!(signals[0].0, "follow");
        assert!((signals[0].1 - (k * q + c)).abs() < 1e-15);
    }
}
