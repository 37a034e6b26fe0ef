//! A multicopter: a floating base with thrusters as inputs (`[[model.thrusters]]`), linearised on
//! the reduced (tangent-space) state about hover, against the near-hover model written here from
//! Newton–Euler by hand (Mahony, Kumar and Corke, "Multirotor Aerial Vehicles", IEEE Robotics &
//! Automation Magazine 19(3), 2012, §"Dynamics": m v̇ = −m g e₃ + R T e₃, I ω̇ = τ − ω × I ω); and
//! its bad input.

use loopsim::models::rigid::floating::FloatingModel;
use loopsim::models::tangent::{linearize_tangent, trim};
use loopsim::models::{Model, Thruster};
use loopsim::robot::RobotDescription;
use nalgebra::DVector;

/// The Hector quadrotor of example-robot-data as `scenarios/hector_hover.toml` flies it: four
/// rotors in a "+" on arms of `ARM` m, drag torque `DRAG` N·m per N.
const ARM: f64 = 0.2;
const DRAG: f64 = 0.016;
const G: f64 = 9.81;

fn hector() -> (RobotDescription, FloatingModel) {
    let path =
        crate::published_robots::robots_dir().join("hector_description/robots/quadrotor_base.urdf");
    let desc = RobotDescription::load(&path).unwrap();
    let rotors: Vec<(Thruster, f64)> = [
        (ARM, 0.0, DRAG),
        (0.0, ARM, -DRAG),
        (-ARM, 0.0, DRAG),
        (0.0, -ARM, -DRAG),
    ]
    .iter()
    .map(|&(x, y, c)| {
        let t = Thruster {
            link: "base_link".into(),
            point_m: [x, y, 0.0],
            axis: [0.0, 0.0, 1.0],
            moment_m: c,
        };
        (t, 10.0)
    })
    .collect();
    let model = FloatingModel::from_urdf(&desc, G, None)
        .unwrap()
        .with_thrusters(&rotors)
        .unwrap();
    (desc, model)
}

/// Hover at 1 m: the trim is the weight shared by the four rotors; the reduced linearisation is
/// the textbook near-hover model, entry by entry: ṗ = v, the tilt δθ turning gravity into
/// horizontal acceleration (v̇_x = g δθ_y, v̇_y = −g δθ_x, in the base frame), δθ̇ = ω, v̇_z = Σu/m,
/// I ω̇ = Σ pₖ × (0, 0, uₖ) + cₖ uₖ e₃ — and nothing else.
#[test]
fn hover_linearisation_is_the_near_hover_model() {
    let (desc, model) = hector();
    let link = &desc.urdf.links[0].inertial;
    let (m, ixx, iyy, izz) = (
        link.mass.value,
        link.inertia.ixx,
        link.inertia.iyy,
        link.inertia.izz,
    );
    let mut x0 = model.default_state();
    x0[2] = 1.0;
    let u0 = trim(&model, &x0).expect("four rotors can hold the hover");
    for u in u0.iter() {
        // Rounding of a 4-input least squares: 1e-12 relative.
        assert!(
            (u - m * G / 4.0).abs() < 1e-12 * m * G,
            "trim {u0:?}, weight/4 = {}",
            m * G / 4.0
        );
    }
    let (a, b) = linearize_tangent(&model, &x0, &u0);
    assert_eq!((a.shape(), b.shape()), ((12, 12), (12, 4)));
    assert_eq!(
        model.layout().tangent_names(),
        [
            "base_x", "base_y", "base_z", "base_rx", "base_ry", "base_rz", "base_vx", "base_vy",
            "base_vz", "base_wx", "base_wy", "base_wz"
        ]
    );
    let mut a_ref = nalgebra::DMatrix::zeros(12, 12);
    for k in 0..6 {
        a_ref[(k, 6 + k)] = 1.0;
    }
    a_ref[(6, 4)] = G;
    a_ref[(7, 3)] = -G;
    let mut b_ref = nalgebra::DMatrix::zeros(12, 4);
    let arms = [
        (ARM, 0.0, DRAG),
        (0.0, ARM, -DRAG),
        (-ARM, 0.0, DRAG),
        (0.0, -ARM, -DRAG),
    ];
    for (k, &(px, py, c)) in arms.iter().enumerate() {
        b_ref[(8, k)] = 1.0 / m;
        // p × (0, 0, 1) = (p_y, −p_x, 0).
        b_ref[(9, k)] = py / ixx;
        b_ref[(10, k)] = -px / iyy;
        b_ref[(11, k)] = c / izz;
    }
    // Exact Jacobians (dual numbers) through the chart's constant projections: rounding only.
    let (ea, eb) = ((&a - &a_ref).amax(), (&b - &b_ref).amax());
    assert!(ea < 1e-12 * G, "A − A_ref = {ea:e}\nA = {a:.4}");
    assert!(eb < 1e-12 * ARM / ixx, "B − B_ref = {eb:e}\nB = {b:.4}");
}

/// Away from hover the reduced linearisation still matches the model: central differences of
/// the flow in the chart (x₀ ⊕ δ by the quaternion product, then x ⊖ x₀) agree with P A R at a
/// tilted, spinning state with unequal thrusts (no equilibrium, so the chart's second-order
/// terms would show).
#[test]
fn reduced_jacobians_match_differences_in_the_chart() {
    let (_, model) = hector();
    let chart = model.layout().base_chart().unwrap();
    let q0 = nalgebra::UnitQuaternion::from_euler_angles(0.3, -0.2, 0.9);
    let mut x0 = model.default_state();
    x0.as_mut_slice()[..7].copy_from_slice(&[0.1, -0.2, 1.0, q0.w, q0.i, q0.j, q0.k]);
    x0.as_mut_slice()[7..].copy_from_slice(&[0.4, -0.3, 0.2, 1.1, -0.7, 0.5]);
    let u0 = DVector::from_vec(vec![3.0, 4.0, 2.5, 3.5]);
    let (a, _) = linearize_tangent(&model, &x0, &u0);
    // The reduced flow g(δ) = (d/dt)(x(δ) ⊖ x₀) = P f(x₀ ⊕ δ): P is constant (the chart is
    // linear in q), x₀ ⊕ δ puts the rotation δθ on q₀ by the exact exponential.
    let (p, _) = chart.projections(&x0);
    let plus = |d: &DVector<f64>| {
        let mut x = x0.clone();
        for i in 0..3 {
            x[i] += d[i];
        }
        let q = q0
            * nalgebra::UnitQuaternion::from_scaled_axis(nalgebra::Vector3::new(d[3], d[4], d[5]));
        x.as_mut_slice()[3..7].copy_from_slice(&[q.w, q.i, q.j, q.k]);
        for i in 6..12 {
            x[i + 1] += d[i];
        }
        x
    };
    let mut worst: f64 = 0.0;
    for j in 0..12 {
        let h = 1e-6;
        let mut d = DVector::zeros(12);
        d[j] = h;
        let fp = &p * model.derivative(&plus(&d), &u0);
        d[j] = -h;
        let fm = &p * model.derivative(&plus(&d), &u0);
        let col = (fp - fm) / (2.0 * h);
        worst = worst.max((col - a.column(j)).amax());
    }
    // Central differences at h = 1e-6 on entries of order 10: truncation ~h² and rounding
    // ~1e-16/h = 1e-10; measured 2e-10.
    assert!(
        worst < 2e-8,
        "P A R against differences in the chart: {worst:e}"
    );
}

fn validate(body: &str) -> (Option<i32>, String) {
    let urdf =
        crate::published_robots::robots_dir().join("hector_description/robots/quadrotor_base.urdf");
    crate::common::validate_model(&urdf, body)
}

/// Thrusters on a fixed base, on a link the URDF lacks, with no bound or a zero axis, and an LQR
/// of a floating base its inputs cannot hold: each a located error (exit 2) with what to do.
#[test]
fn bad_thrusters_are_located_with_help() {
    let run = "[run]\nduration_s = 0.01\n";
    let constant = format!("{run}[controller]\nkind = \"constant\"\nperiod_s = 0.001\n");
    let lqr = format!(
        "{run}[controller]\nkind = \"lqr\"\nperiod_s = 0.01\nq_diag = [1,1,1,1,1,1,1,1,1,1,1,1]\n"
    );
    let cases = [
        (
            format!("thrusters = [{{ link = \"base_link\", max_n = 5.0 }}]\n{constant}"),
            "s.toml:4:",
            "set [model] base = \"floating\"",
        ),
        (
            format!("base = \"floating\"\nthrusters = [{{ link = \"rotor\", max_n = 5.0 }}]\n{constant}"),
            "the robot has no link `rotor`",
            "base_link",
        ),
        (
            format!("base = \"floating\"\nthrusters = [{{ link = \"base_link\", max_n = 0.0 }}]\n{constant}"),
            "max_n = 0",
            "a positive number of newtons",
        ),
        (
            format!("base = \"floating\"\nthrusters = [{{ link = \"base_link\", axis = [0.0, 0.0, 0.0], max_n = 5.0 }}]\n{constant}"),
            "a zero axis",
            "non-zero direction",
        ),
        (
            format!("base = \"floating\"\nthrusters = [{{ link = \"base_link\", max_n = 5.0 }}]\n{run}[controller]\nkind = \"lqr\"\nperiod_s = 0.01\nq_diag = [1,1,1]\nr_diag = [1]\n"),
            "q_diag has 3 entries; the model needs 12",
            "base_rx, base_ry, base_rz",
        ),
        (
            // One rotor off-centre: it can lift the weight or hold the attitude, not both.
            format!("base = \"floating\"\nthrusters = [{{ link = \"base_link\", point_m = [0.2, 0.0, 0.0], max_n = 50.0 }}]\n{lqr}r_diag = [1]\n"),
            "the inputs cannot hold the floating base at rest at the operating point",
            "give inputs that can carry the robot's weight",
        ),
    ];
    for (body, message, help) in cases {
        let (code, err) = validate(&body);
        assert_eq!(code, Some(2), "{body}\n{err}");
        assert!(err.contains(message) && err.contains(help), "{body}\n{err}");
        assert!(err.contains("s.toml:"), "not located: {err}");
    }
}

/// `loopsim synth` designs a floating base on the reduced state about its trim, as the
/// scenario's LQR does: the spec's LQR at the hover of `hector_hover.toml` is the controller's
/// gain (12 columns, `base_rx … base_rz` for the quaternion), and the gains file it writes
/// drives `state_feedback` back to hover on both plants.
#[test]
fn synth_designs_the_hover_on_the_reduced_state() {
    use loopsim::control::lqr::{Lqr, LqrDesign};
    let d = tempfile::tempdir().unwrap();
    let scenario = crate::common::repo().join("scenarios/hector_hover.toml");
    let q_diag = [4.0, 4.0, 10.0, 2.0, 2.0, 10.0, 1.0, 1.0, 1.0, 0.1, 0.1, 0.1];
    let spec = d.path().join("hover.toml");
    std::fs::write(
        &spec,
        format!(
            "[system]\ntime = \"continuous\"\nscenario = \"{}\"\noperating_points = [{{ base_z = 1.0 }}]\n\
             [design]\nmethod = \"lqr\"\nq_diag = {q_diag:?}\nr_diag = [1.0, 1.0, 1.0, 1.0]\n\
             [output]\ngains = \"hover_gains.toml\"\n",
            scenario.display()
        ),
    )
    .unwrap();
    let report = loopsim::design::Spec::load(&spec).unwrap().solve().unwrap();
    let model = loopsim::scenario::Scenario::load(&scenario)
        .unwrap()
        .build()
        .unwrap()
        .model;
    let mut x0 = model.default_state();
    x0[2] = 1.0;
    let u0 = trim(model.as_ref(), &x0).unwrap();
    let q = nalgebra::DMatrix::from_diagonal(&DVector::from_column_slice(&q_diag));
    let r = nalgebra::DMatrix::identity(4, 4);
    let lqr = Lqr::design(model.as_ref(), x0, u0, &q, &r, LqrDesign::Continuous, 2e-3).unwrap();
    assert_eq!(report.gains[0].shape(), (4, 12));
    // The same Riccati solver on the same reduced linearisation: rounding only.
    let gap = (&report.gains[0] - &lqr.k).amax();
    assert!(gap < 1e-10 * lqr.k.amax(), "synth K − lqr K = {gap:e}");

    let out = std::process::Command::new(env!("CARGO_BIN_EXE_loopsim"))
        .args(["synth", spec.to_str().unwrap()])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = std::fs::read_to_string(&scenario).unwrap();
    let model_part = text.split("[run]").next().unwrap().replace(
        "../target/",
        &format!("{}/target/", crate::common::repo().display()),
    );
    let flown = d.path().join("flown.toml");
    std::fs::write(
        &flown,
        format!(
            "{model_part}[run]\nduration_s = 6.0\nplants = [\"physics\", \"analytic\"]\n\
             [initial]\nbase_x = 0.5\nbase_y = -0.3\nbase_z = 1.3\nbase_yaw = 0.4\n\
             [controller]\nkind = \"state_feedback\"\nperiod_s = 0.002\ngains = \"hover_gains.toml\"\n\
             operating_point = {{ base_z = 1.0 }}\n"
        ),
    )
    .unwrap();
    let run = crate::common::run_quiet(&loopsim::scenario::Scenario::load(&flown).unwrap());
    for t in &run.traces {
        let last = t
            .states
            .iter()
            .map(|s| *s.last().unwrap())
            .collect::<Vec<f64>>();
        // As hector_hover.toml's LQR (the same gain): measured within 1.6e-5 of hover at 6 s.
        let off = [last[0], last[1], last[2] - 1.0, last[4], last[5], last[6]];
        assert!(off.iter().all(|v| v.abs() < 1e-3), "{:?}: {off:?}", t.plant);
    }
}
