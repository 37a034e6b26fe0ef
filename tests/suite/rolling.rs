//! Rolling contact against a closed form (issue 33): a solid ball set down spinning on the floor
//! slides, Coulomb friction μ m g at its contact accelerating it and slowing its spin, until it
//! rolls (Routh, Dynamics of a System of Rigid Bodies, 1905, vol. 2 §§ 236–239; the billiard
//! ball's "natural roll"):
//!
//!   v(t) = μ g t,  ω(t) = ω₀ − (5 μ g / 2r) t   while v < ω r,
//!   t* = 2 ω₀ r / (7 μ g),  v* = (2/7) ω₀ r = ω* r,  then rolling at v*, ω* for ever,
//!
//! on both plants (rapier's contact and the twin's compliant floor with Coulomb impulses), at
//! two frictions, so that the slip phase's acceleration is the friction limit μ g itself; and a
//! ball on an incline either side of the friction that rolling needs (the physics plant).

use crate::common;

use loopsim::plant::PlantKind;
use loopsim::scenario::Scenario;

const G: f64 = 9.81;
const RADIUS: f64 = 0.1;
const SPIN: f64 = 20.0;

const URDF: &str = r#"<?xml version="1.0"?>
<robot name="ball">
  <link name="ball">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="1.0"/>
      <!-- a solid ball: 2/5 m r² -->
      <inertia ixx="0.004" ixy="0" ixz="0" iyy="0.004" iyz="0" izz="0.004"/>
    </inertial>
    <collision><geometry><sphere radius="0.1"/></geometry></collision>
    <visual><geometry><sphere radius="0.1"/></geometry></visual>
  </link>
</robot>
"#;

/// The closed form's forward position at `t`, m.
fn x_closed(mu: f64, t: f64) -> f64 {
    let t_roll = 2.0 * SPIN * RADIUS / (7.0 * mu * G);
    if t <= t_roll {
        0.5 * mu * G * t * t
    } else {
        0.5 * mu * G * t_roll * t_roll + 2.0 / 7.0 * SPIN * RADIUS * (t - t_roll)
    }
}

/// A ball at rest on the floor spun at 20 rad/s about y (+x is its rolling direction), friction
/// 0.5 and 0.25: t* = 0.117 and 0.233 s, v* = 0.571 m/s. Measured at 1 ms (physics, twin):
/// - the forward position within 7.6e-5 and 1.8e-4 m of the closed form over 0.6 s at μ = 0.5
///   (8.5e-5, 2.1e-4 at 0.25): bound 5e-4 m;
/// - the slide's acceleration 0.43 % and 0.57 % below μ g (0.43 %, 0.50 % at 0.25): the step's
///   error, which vanishes with the step (at 0.25 ms: 7e-6 and 4.5e-4); bound 1 %;
/// - the final spin 3.9e-4 and 7e-6 off ω* (4.3e-4, 3e-6): bound 1e-3.
#[test]
fn a_spinning_ball_slides_then_rolls_as_rouths_closed_form() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("ball.urdf"), URDF).unwrap();
    for mu in [0.5, 0.25] {
        let path = dir.path().join("roll.toml");
        let text = format!(
            "name = \"roll\"\n[model]\nurdf = \"ball.urdf\"\nbase = \"floating\"\n[world]\n\
             floor_friction = {mu}\n[run]\nduration_s = 0.6\n[initial]\nbase_z = {RADIUS}\n\
             base_wy = {SPIN}\n[controller]\nkind = \"constant\"\nperiod_s = 0.001\n"
        );
        let run = common::run_quiet(&Scenario::parse(&path, text).unwrap());
        let kinds: Vec<PlantKind> = run.traces.iter().map(|t| t.plant).collect();
        assert_eq!(kinds, [PlantKind::Physics, PlantKind::Analytic]);
        let t_roll = 2.0 * SPIN * RADIUS / (7.0 * mu * G);
        for t in &run.traces {
            assert!(t.divergence.is_none(), "{:?}", t.divergence);
            let series =
                |name: &str| &t.states[t.state_names.iter().position(|n| n == name).unwrap()];
            let (x, wy) = (series("base_x"), series("base_wy"));
            let worst_x = t
                .t_s
                .iter()
                .zip(x)
                .map(|(s, v)| (v - x_closed(mu, *s)).abs())
                .fold(0.0, f64::max);
            // The slide's acceleration between a quarter and three quarters of t*, from
            // central differences of the position: the friction limit μ g.
            let speed = |at: f64| {
                let k = t.t_s.iter().position(|s| *s >= at).unwrap();
                (x[k + 1] - x[k - 1]) / (t.t_s[k + 1] - t.t_s[k - 1])
            };
            let accel = (speed(0.75 * t_roll) - speed(0.25 * t_roll)) / (0.5 * t_roll);
            let spin_end = *wy.last().unwrap();
            let spin_roll = 2.0 / 7.0 * SPIN;
            eprintln!(
                "μ = {mu}, {}: |x − closed form| ≤ {worst_x:.3e} m, sliding at {accel:.5} m/s² \
                 (μ g {:.5}), final spin {spin_end:.5} rad/s (ω* {spin_roll:.5})",
                t.plant.name(),
                mu * G
            );
            assert!(worst_x < 5e-4, "{}: x off by {worst_x} m", t.plant.name());
            assert!(
                (accel / (mu * G) - 1.0).abs() < 0.01,
                "{}: sliding at {accel} m/s²",
                t.plant.name()
            );
            assert!(
                (spin_end / spin_roll - 1.0).abs() < 1e-3,
                "{}: final spin {spin_end}",
                t.plant.name()
            );
        }
    }
}

/// The same ball released at rest on a 20° incline (a fixed `[[world.boxes]]` box, which only
/// the physics plant holds: the twin's floor is the plane z = 0), on either side of the friction
/// that rolling needs, μ ≥ (2/7) tan θ = 0.104 (a solid ball: the contact force that rolls it is
/// (2/7) m g sin θ):
///
///   rolling (μ = 0.12):  a = (5/7) g sin θ = 2.397 m/s², spin ω = v / r;
///   sliding (μ = 0.09):  a = g (sin θ − μ cos θ) = 2.525 m/s², ω = (5 μ g cos θ / 2r) t < v / r.
///
/// Measured at 1 ms (the acceleration along the slope from the position's second difference over
/// 0.1–0.5 s; the spin against v / r at 0.5 s): rolling 2.39607 m/s² (2e-4 below the closed form),
/// ω r / v = 1.00012; sliding 2.52556 m/s² (the closed form to six digits), ω r / v = 0.8208
/// against the closed form's 5 μ g cos θ / (2 a) = 0.8213. Bounds: 0.5 %, 1e-3 and 1 %.
#[test]
fn a_ball_on_an_incline_rolls_above_the_friction_limit_and_slides_below_it() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("ball.urdf"), URDF).unwrap();
    let theta = 20f64.to_radians();
    let (s, c) = theta.sin_cos();
    // The box (0.2 m thick) about (0, 0, 0.5), its top face's normal (sin θ, 0, cos θ); the
    // ball touching that face.
    let (cx, cz) = (0.0, 0.5);
    let (bx, bz) = (cx + (0.1 + RADIUS) * s, cz + (0.1 + RADIUS) * c);
    for (mu, rolls) in [(0.12, true), (0.09, false)] {
        let path = dir.path().join("incline.toml");
        let text = format!(
            "name = \"incline\"\n[model]\nurdf = \"ball.urdf\"\nbase = \"floating\"\n[world]\n\
             floor_friction = {mu}\n[[world.boxes]]\nsize_m = [4.0, 1.0, 0.2]\n\
             center_m = [{cx}, 0.0, {cz}]\nrpy_rad = [0.0, {theta}, 0.0]\n[run]\n\
             duration_s = 0.6\nplants = [\"physics\"]\n[initial]\nbase_x = {bx}\nbase_z = {bz}\n\
             [controller]\nkind = \"constant\"\nperiod_s = 0.001\n"
        );
        let run = common::run_quiet(&Scenario::parse(&path, text).unwrap());
        let t = &run.traces[0];
        assert_eq!(t.plant, PlantKind::Physics);
        assert!(t.divergence.is_none(), "{:?}", t.divergence);
        let series = |name: &str| &t.states[t.state_names.iter().position(|n| n == name).unwrap()];
        let (x, z, wy) = (series("base_x"), series("base_z"), series("base_wy"));
        // Distance travelled down the slope, (cos θ, 0, −sin θ).
        let along = |k: usize| (x[k] - bx) * c - (z[k] - bz) * s;
        let at = |time: f64| t.t_s.iter().position(|v| *v >= time - 1e-9).unwrap();
        let (k1, k2, k3) = (at(0.1), at(0.3), at(0.5));
        let h = t.t_s[k2] - t.t_s[k1];
        let accel = (along(k3) - 2.0 * along(k2) + along(k1)) / (h * h);
        let v_end = (along(k3 + 1) - along(k3 - 1)) / (t.t_s[k3 + 1] - t.t_s[k3 - 1]);
        // The base frame spins with the ball about the world's y (the slope's axis is y too).
        let spin_ratio = wy[k3] * RADIUS / v_end;
        let want = if rolls {
            5.0 / 7.0 * G * s
        } else {
            G * (s - mu * c)
        };
        eprintln!(
            "μ = {mu}: a = {accel:.5} m/s² (closed form {want:.5}), ω r / v = {spin_ratio:.5}"
        );
        assert!(
            (accel / want - 1.0).abs() < 5e-3,
            "μ = {mu}: a = {accel}, want {want}"
        );
        if rolls {
            assert!(
                (spin_ratio - 1.0).abs() < 1e-3,
                "μ = {mu}: ω r / v = {spin_ratio}"
            );
        } else {
            let sliding = 5.0 * mu * G * c / (2.0 * want);
            assert!(
                (spin_ratio / sliding - 1.0).abs() < 0.01,
                "μ = {mu}: ω r / v = {spin_ratio}, sliding gives {sliding}"
            );
        }
    }
}
