//! The simulated plants' frequency response under the `chirp` controller against the
//! linearisation's Bode plot (issue 33): a damped pendulum hanging from a hinge, driven by a slow
//! small chirp of hinge torque on both plants, its gain and phase read off the run at a few
//! frequencies and compared with
//!
//! - G(jω) = e_θᵀ (jωI − A)⁻¹ B from the twin's exact linearisation (A, B), checked first against
//!   the closed form 1 / (J s² + b s + k) of the URDF's numbers;
//! - the same read-off of the linear system itself, simulated exactly (zero-order hold:
//!   [Ad Bd] from the matrix exponential of [[A, B], [0, 0]] dt) under the same chirp, which
//!   carries the read-off's own bias (the sweep is not infinitely slow), so that the plants are
//!   held to what the linear model does, not to the method's error.

use crate::common;

use loopsim::models::rigid::RigidModel;
use loopsim::robot::RobotDescription;
use loopsim::scenario::Scenario;
use nalgebra::{Complex, DMatrix, DVector};

const G: f64 = 9.81;
/// The rod: 1 kg, centre of mass 0.5 m below the hinge, 1/12 kg·m² about it; damping 1 N·m·s/rad
/// (ζ = 0.40: the response settles in about 0.65 s, so a slow sweep reads it quasi-statically).
const MASS: f64 = 1.0;
const LC: f64 = 0.5;
const I_C: f64 = 1.0 / 12.0;
const DAMPING: f64 = 1.0;
/// The sweep: 0.05 N·m (|θ| ≤ 0.016 rad, where sin θ = θ to 4e-5), 0.1 → 2 Hz over 100 s.
const AMPLITUDE: f64 = 0.05;
const F0: f64 = 0.1;
const F1: f64 = 2.0;
const SWEEP_S: f64 = 100.0;
const DT: f64 = 0.001;

const URDF: &str = r#"<?xml version="1.0"?>
<robot name="hanging_pendulum">
  <link name="base"/>
  <link name="rod">
    <inertial>
      <origin xyz="0 0 -0.5" rpy="0 0 0"/>
      <mass value="1.0"/>
      <inertia ixx="0.08333333333333333" ixy="0" ixz="0" iyy="0.08333333333333333" iyz="0" izz="2e-4"/>
    </inertial>
  </link>
  <joint name="hinge" type="continuous">
    <parent link="base"/>
    <child link="rod"/>
    <axis xyz="0 1 0"/>
    <limit effort="1" velocity="100"/>
    <dynamics damping="1.0" friction="0"/>
  </joint>
</robot>
"#;

/// The chirp's phase φ(t), written here from its definition (docs: controllers.md).
fn phase(t: f64) -> f64 {
    std::f64::consts::TAU * (F0 * t + 0.5 * (F1 - F0) / SWEEP_S * t * t)
}

/// The frequencies read (Hz): across the band, three near the resonance (0.55 Hz).
const READ_HZ: [f64; 7] = [0.2, 0.35, 0.5, 0.55, 0.65, 1.0, 1.6];

/// Gain and phase of `y` against the chirp at `f_hz`: least squares of
/// y ≈ a sin φ + b cos φ + c + d (t − t_f) over the three periods about the time t_f at which the
/// sweep passes f_hz; then G ≈ (a + j b) / amplitude (u = A sin φ, y = |G| A sin(φ + ∠G)).
fn read_off(t_s: &[f64], y: &[f64], f_hz: f64) -> Complex<f64> {
    let t_f = (f_hz - F0) * SWEEP_S / (F1 - F0);
    let half = 1.5 / f_hz;
    let rows: Vec<usize> = (0..t_s.len())
        .filter(|&k| (t_s[k] - t_f).abs() <= half)
        .collect();
    let m = DMatrix::from_fn(rows.len(), 4, |r, c| {
        let t = t_s[rows[r]];
        match c {
            0 => phase(t).sin(),
            1 => phase(t).cos(),
            2 => 1.0,
            _ => t - t_f,
        }
    });
    let rhs = DVector::from_iterator(rows.len(), rows.iter().map(|&k| y[k]));
    let x = m.svd(true, true).solve(&rhs, 1e-12).unwrap();
    Complex::new(x[0], x[1]) / AMPLITUDE
}

/// G(jω) = cᵀ (jωI − A)⁻¹ B for the hinge angle (state 0).
fn transfer(a: &DMatrix<f64>, b: &DMatrix<f64>, f_hz: f64) -> Complex<f64> {
    let n = a.nrows();
    let jw = Complex::new(0.0, std::f64::consts::TAU * f_hz);
    let m = DMatrix::from_fn(n, n, |i, j| {
        let d = if i == j { jw } else { Complex::new(0.0, 0.0) };
        d - Complex::new(a[(i, j)], 0.0)
    });
    let bc = DMatrix::from_fn(n, 1, |i, _| Complex::new(b[(i, 0)], 0.0));
    m.lu().solve(&bc).unwrap()[(0, 0)]
}

/// The linear system under the same sampled chirp, exactly: ZOH [Ad Bd] = exp([[A, B], [0, 0]] dt).
fn linear_run(a: &DMatrix<f64>, b: &DMatrix<f64>, u: &[f64]) -> Vec<f64> {
    let (ad, bd) = common::zoh(a, b, DT);
    let mut x = DVector::zeros(a.nrows());
    let mut out = Vec::with_capacity(u.len());
    for &uk in u {
        out.push(x[0]);
        x = &ad * &x + &bd * uk;
    }
    out
}

#[test]
fn the_plants_frequency_response_follows_the_linearisations_bode_plot() {
    let dir = tempfile::tempdir().unwrap();
    let urdf = dir.path().join("pendulum.urdf");
    std::fs::write(&urdf, URDF).unwrap();
    let path = dir.path().join("chirp.toml");
    let text = format!(
        "name = \"chirp\"\n[model]\nurdf = \"{}\"\n[run]\nduration_s = {SWEEP_S}\n\
         [physics]\ndt_s = {DT}\n[controller]\nkind = \"chirp\"\nperiod_s = {DT}\n\
         amplitude = {AMPLITUDE}\nstart_hz = {F0}\nend_hz = {F1}\nsweep_s = {SWEEP_S}\n",
        urdf.display()
    );
    let run = common::run_quiet(&Scenario::parse(&path, text).unwrap());

    // The linearisation at rest, hanging: against the closed form first.
    let model = RigidModel::from_urdf(&RobotDescription::load(&urdf).unwrap(), G).unwrap();
    let (a, b) = model.jacobians(&DVector::zeros(2), &DVector::zeros(1));
    let (j, k) = (I_C + MASS * LC * LC, MASS * G * LC);
    for f in READ_HZ {
        let s = Complex::new(0.0, std::f64::consts::TAU * f);
        let closed = Complex::new(1.0, 0.0) / (s * s * j + s * DAMPING + k);
        let g = transfer(&a, &b, f);
        assert!(
            (g - closed).norm() < 1e-12 * closed.norm(),
            "{f} Hz: {g} against {closed}"
        );
    }

    assert_eq!(run.traces.len(), 2, "both plants ran");
    for t in &run.traces {
        assert!(t.divergence.is_none());
        assert_eq!(
            t.t_s.len(),
            (SWEEP_S / DT) as usize + 1,
            "every sample kept"
        );
        // The applied input is the chirp sampled at the controller's instants, held.
        let u = &t.inputs[0];
        for kk in [0, 1234, 56_789] {
            let want = AMPLITUDE * phase(t.t_s[kk]).sin();
            assert!(
                (u[kk] - want).abs() < 1e-12,
                "u at {} s: {} against {want}",
                t.t_s[kk],
                u[kk]
            );
        }
        let linear = linear_run(&a, &b, u);
        let theta = &t.states[t.state_names.iter().position(|n| n == "hinge").unwrap()];
        for f in READ_HZ {
            let g = transfer(&a, &b, f);
            let lin = read_off(&t.t_s, &linear, f);
            let sim = read_off(&t.t_s, theta, f);
            // Gain (dB) and phase (deg) of h relative to r.
            let relative = |h: Complex<f64>, r: Complex<f64>| {
                (
                    20.0 * (h.norm() / r.norm()).log10(),
                    (h / r).arg().to_degrees(),
                )
            };
            let (lin_db, lin_deg) = relative(lin, g);
            let (sim_db, sim_deg) = relative(sim, lin);
            eprintln!(
                "{:>8} {f:>5} Hz: |G| {:.4e}, ∠G {:>7.2}°; read-off of the exact linear run {lin_db:+.3} dB {lin_deg:+.3}°; plant against it {sim_db:+.4} dB {sim_deg:+.4}°",
                t.plant.name(),
                g.norm(),
                g.arg().to_degrees()
            );
            // The read-off's own bias on the exact linear run: the sweep's finite rate (measured
            // at most 0.36 dB and 2.8°, at 0.5 and 0.2 Hz).
            assert!(
                lin_db.abs() < 0.5 && lin_deg.abs() < 4.0,
                "{f} Hz: read-off bias {lin_db} dB {lin_deg}°"
            );
            // The plant against the linear system read the same way. Measured: the twin (RK4)
            // 2e-4 dB and 0.002°; the physics (rapier's first-order step) 0.0034 dB and 0.064°,
            // growing with frequency (its phase error ∝ ω dt). A 10 % damping error would move
            // the phase by 2.1° at 0.5 Hz (from G's closed form).
            let (db, deg) = match t.plant {
                loopsim::plant::PlantKind::Analytic => (2e-3, 0.02),
                _ => (0.01, 0.2),
            };
            assert!(
                sim_db.abs() < db && sim_deg.abs() < deg,
                "{}: {f} Hz: {sim_db} dB {sim_deg}° from the linear system",
                t.plant.name()
            );
        }
    }
}
