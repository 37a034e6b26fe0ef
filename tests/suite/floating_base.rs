//! Floating bases (`[model] base = "floating"`): the twin's free-flyer dynamics against
//! Pinocchio's numbers (committed with their provenance in tests/data/pinocchio_free_flyer.json),
//! conservation laws of free flight on both plants, and Solo-12 dropped onto the floor on both
//! plants and against MuJoCo's run of the same URDF (bench/floating/).

use std::path::Path;

use loopsim::models::rigid::floating::FloatingModel;
use loopsim::models::Model;
use loopsim::plant::PlantKind;
use loopsim::robot::RobotDescription;
use loopsim::scenario::Scenario;
use nalgebra::DVector;
use serde_json::Value;

fn reference() -> Value {
    let path = crate::common::repo().join("tests/data/pinocchio_free_flyer.json");
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

fn floats(v: &Value) -> Vec<f64> {
    v.as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect()
}

/// The URDF a reference entry names, without its `<loop_closure>` elements (Pinocchio's model
/// is the tree's: the file says so).
fn tree_of(rel: &str) -> RobotDescription {
    let path = crate::common::repo().join(rel);
    if rel.starts_with("target/published-robots") {
        crate::published_robots::robots_dir();
    }
    let mut text = std::fs::read_to_string(&path).unwrap();
    while let Some(i) = text.find("<loop_closure name") {
        let end = "</loop_closure>";
        let j = text[i..].find(end).unwrap() + i + end.len();
        text.replace_range(i..j, "");
    }
    let mut desc = RobotDescription::from_source(&path, text).unwrap();
    desc.load_meshes(&Default::default()).unwrap();
    desc
}

/// Solo-12 as shipped, with its meshes (the floor's contact acts on their hulls).
fn solo() -> RobotDescription {
    let path = crate::published_robots::robots_dir().join("solo_description/robots/solo12.urdf");
    let mut desc = RobotDescription::load(&path).unwrap();
    desc.load_meshes(&Default::default()).unwrap();
    desc
}

/// loopsim's state from a reference sample (Pinocchio's joint order mapped by name).
fn state_of(model: &FloatingModel, names: &[String], q: &[f64], v: &[f64]) -> Vec<f64> {
    let n = model.joints();
    let mut x = vec![0.0; 13 + 2 * n];
    x[..7].copy_from_slice(&q[..7]);
    x[7 + n..13 + n].copy_from_slice(&v[..6]);
    for (i, b) in model.tree.bodies.iter().enumerate() {
        let k = names.iter().position(|m| *m == b.name).unwrap();
        x[7 + i] = q[7 + k];
        x[13 + n + i] = v[6 + k];
    }
    x
}

#[test]
fn the_free_flyer_twin_matches_pinocchio() {
    let data = reference();
    for robot in data["robots"].as_array().unwrap() {
        let rel = robot["urdf"].as_str().unwrap();
        let desc = tree_of(rel);
        let g = robot["gravity_m_s2"].as_f64().unwrap();
        let model = FloatingModel::from_urdf(&desc, g, None).unwrap();
        let names: Vec<String> = robot["joints"]
            .as_array()
            .unwrap()
            .iter()
            .map(|j| j["name"].as_str().unwrap().to_string())
            .collect();
        let n = model.joints();
        assert_eq!(names.len(), n, "{rel}");
        // Mass: the tree's base and bodies against Pinocchio's total.
        let mass =
            model.tree.base_inertia.m + model.tree.bodies.iter().map(|b| b.inertia.m).sum::<f64>();
        let pin_mass = robot["total_mass_kg"].as_f64().unwrap();
        assert!(
            (mass - pin_mass).abs() < 1e-12 * pin_mass,
            "{rel}: mass {mass} against {pin_mass}"
        );
        let mut worst = 0.0_f64;
        for (k, s) in robot["samples"].as_array().unwrap().iter().enumerate() {
            let (q, v, tau, a) = (
                floats(&s["q"]),
                floats(&s["v"]),
                floats(&s["tau"]),
                floats(&s["a"]),
            );
            let x = state_of(&model, &names, &q, &v);
            let tau_l: Vec<f64> = model
                .tree
                .bodies
                .iter()
                .map(|b| tau[names.iter().position(|m| *m == b.name).unwrap()])
                .collect();
            let ours = model.free_acceleration(&x, &tau_l).unwrap();
            // Pinocchio's a in loopsim's order.
            let mut theirs = a[..6].to_vec();
            for b in &model.tree.bodies {
                theirs.push(a[6 + names.iter().position(|m| *m == b.name).unwrap()]);
            }
            for (i, (o, t)) in ours.iter().zip(&theirs).enumerate() {
                let rel_err = (o - t).abs() / t.abs().max(1.0);
                worst = worst.max(rel_err);
                // bench/rbd's tolerance: two correct codes agree to ~1e-12 (Pinocchio's own ABA
                // against its CRBA + RNEA: 9.8e-13 on Solo-12), a wrong term is off by O(1).
                assert!(
                    rel_err < 1e-9,
                    "{rel} sample {k}, ν̇[{i}]: loopsim {o}, Pinocchio {t}"
                );
            }
        }
        // The base's block of H at sample 0: the composite inertia, free of gravity.
        let block = &robot["crba_base_block"];
        let s0 = &robot["samples"][block["sample"].as_u64().unwrap() as usize];
        let x = state_of(&model, &names, &floats(&s0["q"]), &floats(&s0["v"]));
        let xs = loopsim::models::rigid::dynamics::transforms(&model.tree, &x[7..7 + n]);
        let h = loopsim::models::rigid::floating::floating_mass_matrix(&model.tree, &xs);
        for (r, row) in block["matrix"].as_array().unwrap().iter().enumerate() {
            for (c, want) in floats(row).iter().enumerate() {
                assert!(
                    (h.at(r, c) - want).abs() < 1e-12 * (1.0 + want.abs()),
                    "{rel}: H[{r}][{c}] = {} against {want}",
                    h.at(r, c)
                );
            }
        }
        eprintln!("{rel}: worst relative error against Pinocchio {worst:.1e}");
    }
}

/// A tumbling Solo-12 in free flight: base spinning about all three axes, legs swinging.
fn tumbling(model: &FloatingModel) -> DVector<f64> {
    let n = model.joints();
    let mut x = model.default_state();
    x[2] = 1.0;
    let twist = [0.3, -0.2, 0.1, 2.0, -1.0, 0.5];
    for k in 0..6 {
        x[7 + n + k] = twist[k];
    }
    for i in 0..n {
        x[7 + i] = 0.3 * ((i as f64) * 1.7).sin();
        x[13 + n + i] = 2.0 * ((i as f64) * 0.9).cos();
    }
    x
}

#[test]
fn free_flight_conserves_momentum_and_energy_on_the_twin() {
    let desc = solo();
    let model = FloatingModel::from_urdf(&desc, 0.0, None).unwrap();
    let x0 = tumbling(&model);
    let u = DVector::zeros(model.input_dim());
    let (p0, l0) = model.momentum(x0.as_slice());
    let e0 = model.energy(x0.as_slice());
    let drift = |h: f64| {
        let mut x = x0.clone();
        for _ in 0..(1.0 / h).round() as usize {
            x = loopsim::models::rk4_step(&model, &x, &u, h);
            model.end_substep(&mut x, h);
        }
        let (p, l) = model.momentum(x.as_slice());
        (
            (p - p0).norm(),
            (l - l0).norm() / l0.norm(),
            (model.energy(x.as_slice()) - e0).abs() / e0,
        )
    };
    let (dp, dl, de) = drift(1e-3);
    let (_, dl2, de2) = drift(5e-4);
    eprintln!("free flight 1 s: |Δp| {dp:.1e} kg·m/s, |ΔL|/|L| {dl:.1e} (h/2: {dl2:.1e}), |ΔE|/E {de:.1e} (h/2: {de2:.1e})");
    // Linear momentum is conserved by construction (rounding): the base's equation is its
    // balance. Angular momentum and energy drift at RK4's order: measured 3.1e-12 and 4.0e-12
    // relative at 1 ms, 15× and 16× less at half the step (h⁴), both far above rounding (1e-15).
    assert!(dp < 1e-9, "linear momentum drifts by {dp}");
    assert!(dl < 1e-6 && de < 1e-6, "angular momentum {dl}, energy {de}");
    assert!(
        dl2 < dl / 8.0 && de2 < de / 8.0,
        "not RK4's order: {dl} → {dl2}, {de} → {de2}"
    );
    // Under gravity the centre of mass falls at g: ṗ_z = −m g.
    let falling = FloatingModel::from_urdf(&desc, 9.81, None).unwrap();
    let mut x = x0.clone();
    let (p_start, _) = falling.momentum(x.as_slice());
    for _ in 0..500 {
        x = loopsim::models::rk4_step(&falling, &x, &u, 1e-3);
        falling.end_substep(&mut x, 1e-3);
    }
    let (p_end, _) = falling.momentum(x.as_slice());
    let m =
        falling.tree.base_inertia.m + falling.tree.bodies.iter().map(|b| b.inertia.m).sum::<f64>();
    let want = -m * 9.81 * 0.5;
    assert!(
        ((p_end.z - p_start.z) - want).abs() < 1e-9 * m,
        "Δp_z {} against −m g t = {want}",
        p_end.z - p_start.z
    );
}

fn write_scenario(dir: &Path, name: &str, body: &str) -> Scenario {
    let urdf = crate::published_robots::robots_dir().join("solo_description/robots/solo12.urdf");
    let path = dir.join(format!("{name}.toml"));
    let text = format!(
        "name = \"{name}\"\n[model]\nurdf = \"{}\"\nbase = \"floating\"\n{body}",
        urdf.display()
    );
    std::fs::write(&path, &text).unwrap();
    Scenario::load(&path).unwrap()
}

/// Linear and angular momentum drift (|Δp| / |p|, |ΔL| / |L|) of each plant over 1 s of
/// tumbling free flight at step `dt_s`, computed from each plant's state with the twin's
/// kinematics.
fn tumbling_drift(dir: &Path, dt_s: f64) -> Vec<(PlantKind, f64, f64)> {
    let desc = solo();
    let twin = FloatingModel::from_urdf(&desc, 0.0, None).unwrap();
    let x0 = tumbling(&twin);
    let names = twin.layout().state_names();
    let initial: String = names
        .iter()
        .zip(x0.iter())
        .filter(|(n, v)| **v != 0.0 && n.as_str() != "base_qw")
        .map(|(n, v)| format!("{n} = {v}\n"))
        .collect();
    let s = write_scenario(
        dir,
        "tumble",
        &format!(
            "[world]\ngravity_m_s2 = 0.0\n[physics]\ndt_s = {dt_s}\n[run]\nduration_s = 1.0\n\
             plants = [\"physics\", \"analytic\"]\n[initial]\n{initial}[controller]\n\
             kind = \"constant\"\nperiod_s = {dt_s}\n"
        ),
    );
    let r = loopsim::runner::run_recording_to(&s, None).unwrap();
    assert!(r.divergence().is_none(), "{:?}", r.divergences());
    r.traces
        .iter()
        .map(|t| {
            let at = |k: usize| -> Vec<f64> { t.states.iter().map(|s| s[k]).collect() };
            let (p0, l0) = twin.momentum(&at(0));
            let (p1, l1) = twin.momentum(&at(t.t_s.len() - 1));
            let (dp, dl) = ((p1 - p0).norm() / p0.norm(), (l1 - l0).norm() / l0.norm());
            eprintln!(
                "{:?} at {dt_s} s: 1 s of free flight, |Δp|/|p| {dp:.1e}, |ΔL|/|L| {dl:.1e}",
                t.plant
            );
            (t.plant, dp, dl)
        })
        .collect()
}

#[test]
fn free_flight_on_both_plants_keeps_its_momentum() {
    let d = tempfile::tempdir().unwrap();
    let coarse = tumbling_drift(d.path(), 1e-3);
    let fine = tumbling_drift(d.path(), 2.5e-4);
    for ((plant, dp, dl), (_, dp4, dl4)) in coarse.iter().zip(&fine) {
        match plant {
            // The twin (RK4): rounding for p, RK4's order for L (3e-12 measured).
            PlantKind::Analytic => assert!(*dp < 1e-10 && *dl < 1e-9, "twin: {dp}, {dl}"),
            // rapier's multibody (its semi-implicit Euler on generalised velocities) keeps
            // neither exactly: measured 4.8e-4 and 4.1e-4 at 1 ms, falling 4× at a quarter of the
            // step (its first order). A drift that did not fall with the step would be a wrong
            // root velocity, not an integrator's.
            _ => {
                assert!(
                    *dp < 2e-3 && *dl < 2e-3,
                    "physics: |Δp|/|p| {dp}, |ΔL|/|L| {dl}"
                );
                assert!(
                    dp4 < &(dp / 3.0) && dl4 < &(dl / 3.0),
                    "physics not first order: {dp} → {dp4}, {dl} → {dl4}"
                );
            }
        }
    }
}

/// MuJoCo 4.0.1 on the same URDF with a free joint (bench/floating/, `bash bench/floating/run.sh`,
/// results.md): base height at t = 2 s with its default soft contact (Euler, RK4 and
/// implicitfast within 4.4 µm of each other), and with `noslip_iterations = 10`, whose feet do
/// not creep.
const MUJOCO_BASE_Z_M: f64 = 0.219903;
const MUJOCO_NOSLIP_BASE_Z_M: f64 = 0.224838;

#[test]
fn solo12_dropped_onto_the_floor_stands_on_both_plants() {
    crate::published_robots::robots_dir();
    let s = crate::common::scenario("solo12_drop.toml", &[]);
    let r = loopsim::runner::run_recording_to(&s, None).unwrap();
    assert!(r.divergence().is_none(), "{:?}", r.divergences());
    let mut finals = Vec::new();
    for t in &r.traces {
        let get = |name: &str| -> &Vec<f64> {
            &t.states[t.state_names.iter().position(|n| n == name).unwrap()]
        };
        let z = get("base_z");
        let last = z.len() - 1;
        let (qx, qy) = (get("base_qx")[last], get("base_qy")[last]);
        let lowest = z.iter().copied().fold(f64::INFINITY, f64::min);
        let k = t.t_s.iter().position(|&x| x >= 1.5).unwrap();
        let settled = z[k..]
            .iter()
            .map(|v| (v - z[last]).abs())
            .fold(0.0, f64::max);
        eprintln!(
            "{:?}: base_z {:.5} m at 2 s (lowest {lowest:.4}), tilt qx {qx:.1e} qy {qy:.1e}, moved {settled:.1e} m over the last 0.5 s",
            t.plant, z[last]
        );
        // Landed and standing: measured 0.2255 m on both plants (the SRDF's standing height is
        // 0.235 m with straighter legs); upright to 1e-5; still to 1e-6 m over the last 0.5 s.
        assert!(
            (0.20..0.24).contains(&z[last]),
            "{:?}: base at {} m",
            t.plant,
            z[last]
        );
        assert!(qx.abs() < 1e-3 && qy.abs() < 1e-3, "{:?}: tilted", t.plant);
        assert!(settled < 1e-4, "{:?}: still moving {settled} m", t.plant);
        finals.push((
            t.plant,
            t.state_names.clone(),
            t.states.iter().map(|s| s[last]).collect::<Vec<f64>>(),
        ));
    }
    let (phys, twin) = (&finals[0].2, &finals[1].2);
    let names = &finals[0].1;
    let iz = names.iter().position(|n| n == "base_z").unwrap();
    let dz = (phys[iz] - twin[iz]).abs();
    let dq = names
        .iter()
        .enumerate()
        .filter(|(_, n)| n.ends_with("_HAA") || n.ends_with("_HFE") || n.ends_with("_KFE"))
        .map(|(i, _)| (phys[i] - twin[i]).abs())
        .fold(0.0, f64::max);
    eprintln!("physics − twin at 2 s: base_z {dz:.1e} m, joints {dq:.1e} rad; MuJoCo base_z {MUJOCO_BASE_Z_M} (no-slip {MUJOCO_NOSLIP_BASE_Z_M})");
    // The bounds: 5 mm and 0.02 rad (measured 2.0e-4 m and 1.9e-3 rad).
    assert!(
        dz < 5e-3 && dq < 0.02,
        "plants apart: base_z {dz} m, joints {dq} rad"
    );
    // Within 1 cm of MuJoCo's (measured 5.6 mm from its default contact, whose feet creep
    // outward at 3 mm/s at 2 s; 0.7 mm from its no-slip run).
    for z in [phys[iz], twin[iz]] {
        assert!(
            (z - MUJOCO_BASE_Z_M).abs() < 0.01,
            "base_z {z} against MuJoCo's {MUJOCO_BASE_Z_M}"
        );
    }
}

/// `loopsim validate` on a floating Solo-12 scenario with `body` after `base = "floating"`:
/// (exit code, stderr).
fn validate(body: &str) -> (Option<i32>, String) {
    let urdf = crate::published_robots::robots_dir().join("solo_description/robots/solo12.urdf");
    validate_urdf(&urdf, body)
}

/// `loopsim validate` on a floating-base scenario of `urdf` with `body` after its `[model]`.
fn validate_urdf(urdf: &Path, body: &str) -> (Option<i32>, String) {
    crate::common::validate_model(urdf, &format!("base = \"floating\"\n{body}"))
}

#[test]
fn bad_floating_base_input_is_located_with_help() {
    let tail = "[run]\nduration_s = 0.01\n[controller]\nkind = \"constant\"\nperiod_s = 0.001\n";
    let cases = [
        (
            format!("[physics]\njoints = \"impulse\"\n{tail}"),
            "a floating base needs the multibody backend",
        ),
        (
            format!("{tail}[initial]\nbase_qw = 0.5\n"),
            "has norm 0.5, not 1",
        ),
        (
            format!("{tail}[initial]\nbase_roll = 0.1\nbase_qx = 0.1\n"),
            "as a quaternion and as roll, pitch, yaw",
        ),
        (
            format!("[world]\nfloor_friction = 1.0\ncontact_stiffness_n_m = -5.0\n{tail}"),
            "contact_stiffness_n_m = -5 must be a positive number",
        ),
        (
            format!("[world]\nfloor_friction = 1.0\ncontact_damping_n_s_m = nan\n{tail}"),
            "contact_damping_n_s_m",
        ),
        (
            "[run]\nduration_s = 0.01\n[controller]\nkind = \"joint_pid\"\nperiod_s = 0.001\n\
             kp = 1.0\nkd = 0.1\nfeedforward = \"bias\"\nhold = { FL_HAA = 0.1 }\n"
                .to_string(),
            "a floating base's bias feed-forward",
        ),
    ];
    // Each error at the line of the key that offends (the body starts at s.toml's line 5).
    let keys = [
        "joints",
        "base_qw",
        "base_qx",
        "contact_stiffness_n_m",
        "contact_damping_n_s_m",
        "feedforward",
    ];
    for ((body, what), key) in cases.iter().zip(keys) {
        let (code, err) = validate(body);
        assert_eq!(code, Some(2), "{body}\n{err}");
        assert!(
            err.contains(what) && err.contains("help:"),
            "{body}: expected `{what}` in\n{err}"
        );
        let line = 5 + body
            .lines()
            .position(|l| l.starts_with(&format!("{key} =")))
            .unwrap();
        assert!(
            err.contains(&format!("s.toml:{line}:")),
            "not located at `{key}` (line {line}):\n{err}"
        );
    }
    // A massless root on a moving joint (the bundled cart's `world`): refused at the link.
    let (code, err) = validate_urdf(&crate::common::repo().join("urdf/cart_pendulum.urdf"), tail);
    assert_eq!(code, Some(2), "{err}");
    assert!(
        err.contains("cart_pendulum.urdf:")
            && err.contains("mass matrix is singular")
            && err.contains("help:"),
        "{err}"
    );
    // A valid one: the base's roll given, nothing refused.
    let (code, err) = validate(&format!("{tail}[initial]\nbase_z = 0.5\nbase_roll = 0.2\n"));
    assert_eq!(code, Some(0), "{err}");
}

/// A second robot, of primitives: Unitree A1 (example-robot-data; sphere feet, box legs,
/// cylinder hips, 13.7 kg) dropped from 0.42 m under joint PD to a crouch. Both plants land on the
/// same feet, pitch the same way and agree at 2 s.
#[test]
fn a1_dropped_on_its_sphere_feet_agrees_on_both_plants() {
    let d = tempfile::tempdir().unwrap();
    let urdf = crate::published_robots::robots_dir().join("a1_description/urdf/a1.urdf");
    let legs = ["FR", "FL", "RR", "RL"];
    let posture: String = legs
        .iter()
        .map(|l| format!("{l}_thigh_joint = 0.9, {l}_calf_joint = -1.8"))
        .collect::<Vec<_>>()
        .join(", ");
    let path = d.path().join("a1.toml");
    std::fs::write(
        &path,
        format!(
            "name = \"a1\"\n[model]\nurdf = \"{}\"\nbase = \"floating\"\n[world]\nfloor_friction = 1.0\n\
             [run]\nduration_s = 2.0\n[initial]\nbase_z = 0.42\n{}\n[controller]\nkind = \"joint_pid\"\n\
             period_s = 0.001\nkp = 80.0\nkd = 2.0\nhold = {{ {posture} }}\n",
            urdf.display(),
            posture.replace(", ", "\n")
        ),
    )
    .unwrap();
    let r = loopsim::runner::run_recording_to(&Scenario::load(&path).unwrap(), None).unwrap();
    assert!(r.divergence().is_none(), "{:?}", r.divergences());
    let last = |t: &loopsim::sim::Trace, name: &str| -> f64 {
        *t.states[t.state_names.iter().position(|n| n == name).unwrap()]
            .last()
            .unwrap()
    };
    let (p, a) = (&r.traces[0], &r.traces[1]);
    let dz = (last(p, "base_z") - last(a, "base_z")).abs();
    let dq = p
        .state_names
        .iter()
        .filter(|n| n.ends_with("_joint"))
        .map(|n| (last(p, n) - last(a, n)).abs())
        .fold(0.0, f64::max);
    let pitch = (last(p, "base_qy"), last(a, "base_qy"));
    eprintln!(
        "A1 at 2 s: base_z {:.5} / {:.5} m, qy {:.4} / {:.4}; apart {dz:.1e} m, joints {dq:.1e} rad",
        last(p, "base_z"),
        last(a, "base_z"),
        pitch.0,
        pitch.1
    );
    // Measured: base_z 0.25586 / 0.25670 m (8.4e-4 apart), joints within 2.4e-3 rad, both
    // pitched nose-up alike, qy −0.0195 / −0.0192.
    assert!(
        (0.22..0.29).contains(&last(p, "base_z")),
        "physics base at {}",
        last(p, "base_z")
    );
    assert!(
        dz < 5e-3 && dq < 0.02,
        "plants apart: base_z {dz} m, joints {dq} rad"
    );
    assert!((pitch.0 - pitch.1).abs() < 5e-3, "pitched apart: {pitch:?}");
}

/// The recording draws each plant's contact forces with the floor (`world/PLANT/contacts`,
/// arrows at the touching points) while Solo-12 lands.
#[test]
fn the_landing_is_recorded_with_its_contact_forces() {
    let d = tempfile::tempdir().unwrap();
    let s = crate::common::scenario(
        "solo12_drop.toml",
        &[("duration_s = 2.0", "duration_s = 0.3")],
    );
    let rrd = d.path().join("r.rrd");
    loopsim::runner::run_recording_to(&s, Some(&rrd)).unwrap();
    let contents = loopsim::record::read::read_recording(&rrd).unwrap();
    for plant in ["physics", "analytic"] {
        let rows = contents
            .entity_rows
            .get(&format!("world/{plant}/contacts"))
            .copied()
            .unwrap_or(0);
        // The feet touch at 0.155 s: measured 146 samples of 301 with arrows on each plant.
        assert!(rows > 100, "{plant}: {rows} samples of contact arrows");
    }
}

/// The floor's tangential forces on both plants (`<link>_tangential_n`: the friction impulses
/// over each step, rapier's on the physics and the twin's Coulomb impulses, divided by the step),
/// on the standing Solo-12 of `solo12_push.toml` before and during its push (8 N along the
/// world's y for 0.1 s at 0.5 s), and on the falling one of `solo12_drop.toml` before it lands.
#[test]
fn the_feet_friction_forces_are_signals_on_both_plants() {
    let weight = 2.500_002_79 * 9.81; // the URDF's 17 masses (bench/floating/results.md)
    let feet_sum = |t: &loopsim::sim::trace::Trace, suffix: &str| -> Vec<f64> {
        let feet: Vec<&Vec<f64>> = t
            .plant_signals
            .iter()
            .filter(|(n, _)| n.contains("_FOOT_") && n.ends_with(suffix))
            .map(|(_, v)| v)
            .collect();
        assert_eq!(feet.len(), 4, "{:?}: four feet with {suffix}", t.plant);
        (0..feet[0].len())
            .map(|k| feet.iter().map(|v| v[k]).sum())
            .collect()
    };
    let mean = |v: &[f64], from_s: f64, to_s: f64| {
        let (a, b) = ((from_s / 1e-3) as usize, (to_s / 1e-3) as usize);
        v[a..b].iter().sum::<f64>() / (b - a) as f64
    };
    let push = crate::common::scenario(
        "solo12_push.toml",
        &[("duration_s = 2.0", "duration_s = 0.6")],
    );
    for t in &crate::common::run_quiet(&push).traces {
        let (tangential, normal) = (feet_sum(t, "_tangential_n"), feet_sum(t, "_normal_n"));
        let (before, during) = (mean(&tangential, 0.3, 0.5), mean(&tangential, 0.52, 0.6));
        let carried = mean(&normal, 0.3, 0.5) / weight;
        // Standing, the splayed legs push outward and friction holds the feet: measured
        // Σ|f_t| 14.1 N (physics) and 9.1 N (twin); static friction on four feet is
        // indeterminate (it depends on how each plant came to rest), so only its presence is
        // asserted. The push adds to it: measured 17.9 and 10.5 N while it lasts.
        assert!(
            (2.0..30.0).contains(&before),
            "{:?}: Σ|f_t| {before} N standing",
            t.plant
        );
        assert!(
            during > before,
            "{:?}: Σ|f_t| {during} N pushed, {before} N before",
            t.plant
        );
        // The feet carry the weight: measured 1.089 m g (physics: rapier's impulses include its
        // contact stabilisation) and 1.140 m g (twin: its spring–damper sampled at the end of a
        // substep, after the friction's velocity kick; 1.027 m g at 50 substeps, an O(h)
        // sampling bias, not a force the dynamics apply).
        assert!(
            (0.98..1.2).contains(&carried),
            "{:?}: Σf_n = {carried} m g standing",
            t.plant
        );
    }
    let drop = crate::common::scenario(
        "solo12_drop.toml",
        &[("duration_s = 2.0", "duration_s = 0.14")],
    );
    for t in &crate::common::run_quiet(&drop).traces {
        // Falling from 0.35 m the feet touch at 0.155 s: no friction before.
        let tangential = feet_sum(t, "_tangential_n");
        assert!(
            tangential.iter().all(|f| *f == 0.0),
            "{:?}: friction in the air",
            t.plant
        );
    }
}
