//! Rolling contact against a closed form (issue 33): a solid ball set down spinning on the floor
//! slides, Coulomb friction μ m g at its contact accelerating it and slowing its spin, until it
//! rolls (Routh, Dynamics of a System of Rigid Bodies, 1905, vol. 2 §§ 236–239; the billiard
//! ball's "natural roll"):
//!
//!   v(t) = μ g t,  ω(t) = ω₀ − (5 μ g / 2r) t   while v < ω r,
//!   t* = 2 ω₀ r / (7 μ g),  v* = (2/7) ω₀ r = ω* r,  then rolling at v*, ω* for ever,
//!
//! on both plants (rapier's contact and the twin's compliant floor with Coulomb impulses), at
//! two frictions, so that the slip phase's acceleration is the friction limit μ g itself.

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
