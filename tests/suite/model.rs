//! The analytic cart-pendulum checked against independent facts: the energy balance, the paper's
//! closed-form upright linearisation and its printed Euler matrix A2, and the URDF's numbers.

use std::path::Path;

use loopsim::models::cart_pendulum::CartPendulum;
use loopsim::models::{discretize_euler, discretize_zoh, euler_step, linearize, rk4_step, Model};
use loopsim::robot::RobotDescription;
use nalgebra::{DMatrix, DVector};

fn bundled() -> CartPendulum {
    let desc = RobotDescription::load(
        &Path::new(env!("CARGO_MANIFEST_DIR")).join("urdf/cart_pendulum.urdf"),
    )
    .unwrap();
    CartPendulum::from_urdf(&desc, 9.8).unwrap()
}

/// A fixed pseudo-random sequence in [-1, 1) (no dependency, reproducible).
fn lcg(seed: &mut u64) -> f64 {
    *seed = seed
        .wrapping_mul(6364136223846793005)
        .wrapping_add(1442695040888963407);
    ((*seed >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
}

#[test]
fn parameters_come_from_the_urdf() {
    let p = bundled().params;
    assert_eq!(p.cart_mass, 1.378);
    assert_eq!(p.pole_mass, 0.051);
    assert!((p.pole_com - 0.325).abs() < 1e-15);
    assert_eq!(p.pole_inertia, 8.16e-6);
    assert_eq!(p.cart_damping, 12.98);
    assert_eq!(p.pole_damping, 0.0);
    assert_eq!(p.force_limit, 100.0);
}

/// dE/dt along the vector field must equal the power of the non-conservative forces.
/// E and the power are written independently of the equations of motion; a sign or factor error
/// in f breaks the identity at O(1). The finite-difference gradient (h = 1e-6) leaves ~1e-8.
#[test]
fn energy_balance_holds_at_random_states() {
    let mut model = bundled();
    model.params.pole_damping = 0.003; // exercise the hinge damping term too
    let mut seed = 7;
    for _ in 0..200 {
        let x = DVector::from_fn(4, |i, _| lcg(&mut seed) * [1.0, 2.0, 3.2, 8.0][i]);
        let u = 20.0 * lcg(&mut seed);
        let f = model.derivative(&x, &DVector::from_element(1, u));
        let h = 1e-6;
        let de_dt: f64 = (0..4)
            .map(|i| {
                let (mut xp, mut xm) = (x.clone(), x.clone());
                xp[i] += h;
                xm[i] -= h;
                (model.energy(&xp) - model.energy(&xm)) / (2.0 * h) * f[i]
            })
            .sum();
        let power = model.power(&x, u);
        assert!(
            (de_dt - power).abs() < 1e-6 * (1.0 + power.abs()),
            "dE/dt {de_dt} vs power {power} at {x}"
        );
    }
}

/// Without friction or input, RK4 at 1 ms keeps the energy of a full swing to ~1e-10 J over 5 s;
/// the bound 1e-8 J is two orders above that measurement and far below any modelling error.
#[test]
fn rk4_conserves_energy_without_damping() {
    let mut model = bundled();
    model.params.cart_damping = 0.0;
    let mut x = DVector::from_vec(vec![0.0, 0.0, 0.2, 0.0]);
    let u = DVector::zeros(1);
    let e0 = model.energy(&x);
    let mut worst = 0.0_f64;
    for _ in 0..5000 {
        x = rk4_step(&model, &x, &u, 1e-3);
        worst = worst.max((model.energy(&x) - e0).abs());
    }
    assert!(worst < 1e-8, "energy drift {worst:e} J");
}

/// With J = 0 the upright Jacobian has a closed form (linearise eq. (1) by hand).
#[test]
fn upright_linearisation_matches_closed_form() {
    let model = CartPendulum::paper();
    let (a, b) = linearize(&model, &DVector::zeros(4), &DVector::zeros(1));
    let (mm, m, l, bb, g) = (1.378, 0.051, 0.325, 12.98, 9.8);
    let a_ref = DMatrix::from_row_slice(
        4,
        4,
        &[
            0.0,
            1.0,
            0.0,
            0.0,
            0.0,
            -bb / mm,
            -m * g / mm,
            0.0,
            0.0,
            0.0,
            0.0,
            1.0,
            0.0,
            bb / (mm * l),
            (mm + m) * g / (mm * l),
            0.0,
        ],
    );
    let b_ref = DMatrix::from_column_slice(4, 1, &[0.0, 1.0 / mm, 0.0, -1.0 / (mm * l)]);
    // Central differences with h = 1e-6 are accurate to ~1e-9 here.
    assert!((&a - &a_ref).amax() < 1e-7, "A = {a}, expected {a_ref}");
    assert!((&b - &b_ref).amax() < 1e-7, "B = {b}, expected {b_ref}");
}

/// The affine T-S pendulum paper's printed A2 (eq. (18), rule 2) is the Jacobian of the
/// forward-Euler map at T = 0.1 s. The printed A2(1,1) = 0.998 is the delay split ρ of 1.0 (the
/// delayed part carries 0.002).
#[test]
fn euler_model_reproduces_the_papers_a2() {
    let model = CartPendulum::paper();
    let (a, b) = linearize(&model, &DVector::zeros(4), &DVector::zeros(1));
    let (ad, _) = discretize_euler(&a, &b, 0.1);
    let printed = [
        [1.0, 0.1, 0.0, 0.0],
        [0.0, 0.0581, -0.0363, 0.0],
        [0.0, 0.0, 1.0, 0.1],
        [0.0, 2.8983, 3.127, 1.0],
    ];
    for i in 0..4 {
        for j in 0..4 {
            // The paper prints 4 to 5 significant digits.
            assert!(
                (ad[(i, j)] - printed[i][j]).abs() < 6e-4,
                "A2({},{}) = {} vs printed {}",
                i + 1,
                j + 1,
                ad[(i, j)],
                printed[i][j]
            );
        }
    }
    // And the Euler step of the nonlinear model agrees with the linear map near upright, up to the
    // second-order remainder (largest: T·b ẋ (cosθ − 1)/(M l) ≈ 3e-8 at this state).
    let x = DVector::from_vec(vec![0.01, -0.02, 0.001, 0.003]);
    let step = euler_step(&model, &x, &DVector::zeros(1), 0.1);
    let err = (&step - &ad * &x).amax();
    assert!(
        err < 1e-7,
        "nonlinear Euler step differs from the linear map by {err:e}"
    );
}

/// The exact ZOH discretisation tends to the Euler one as T → 0 and agrees with integrating the
/// linear model by RK4 at a fine step.
#[test]
fn zoh_discretisation_matches_integration() {
    let model = bundled();
    let (a, b) = linearize(&model, &DVector::zeros(4), &DVector::zeros(1));
    let (ad, bd) = discretize_zoh(&a, &b, 0.05);
    let x0 = DVector::from_vec(vec![0.1, 0.0, 0.05, -0.1]);
    let u = 2.0;
    let mut x = x0.clone();
    for _ in 0..500 {
        let f = |x: &DVector<f64>| &a * x + &b * u;
        let h = 1e-4;
        let k1 = f(&x);
        let k2 = f(&(&x + &k1 * (h / 2.0)));
        let k3 = f(&(&x + &k2 * (h / 2.0)));
        let k4 = f(&(&x + &k3 * h));
        x += (k1 + k2 * 2.0 + k3 * 2.0 + k4) * (h / 6.0);
    }
    let zoh = &ad * &x0 + &bd * u;
    assert!((zoh - x).amax() < 1e-10);
}

/// The model refuses a URDF whose geometry or dynamics it cannot represent, naming the line.
#[test]
fn urdf_the_model_cannot_represent_is_rejected() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("urdf/cart_pendulum.urdf");
    let source = std::fs::read_to_string(&path).unwrap();
    let cases = [
        (
            "<axis xyz=\"0 1 0\"/>",
            "<axis xyz=\"1 0 0\"/>",
            "hinge axis",
        ),
        (
            "<origin xyz=\"0 0 0.325\" rpy=\"0 0 0\"/>\n      <mass",
            "<origin xyz=\"0.1 0 0.325\" rpy=\"0 0 0\"/>\n      <mass",
            "centre of mass",
        ),
        (
            "<dynamics damping=\"0\" friction=\"0\"/>",
            "<dynamics damping=\"0\" friction=\"0.1\"/>",
            "Coulomb friction",
        ),
        ("effort=\"100\"", "effort=\"0\"", "effort limit 0"),
        (
            "<axis xyz=\"1 0 0\"/>",
            "<axis xyz=\"1 0 1\"/>",
            "not horizontal",
        ),
    ];
    for (from, to, expect) in cases {
        assert!(source.contains(from), "{from}");
        let desc = RobotDescription::from_source(&path, source.replacen(from, to, 1)).unwrap();
        let err = CartPendulum::from_urdf(&desc, 9.8).unwrap_err().to_string();
        assert!(
            err.contains(expect) && err.contains("cart_pendulum.urdf:"),
            "{to}: {err}"
        );
    }
}
