//! The cart-pendulum LQR: its gain checked against the Riccati equation (recomputed here, not the
//! solver's own number) and against the cost it promises.

use crate::common;

use loopsim::control::lqr::{Lqr, LqrDesign};
use loopsim::models::cart_pendulum::CartPendulum;
use loopsim::robot::RobotDescription;
use nalgebra::{DMatrix, DVector};

fn design(kind: LqrDesign, period: f64) -> Lqr {
    let desc = RobotDescription::load(&common::repo().join("urdf/cart_pendulum.urdf")).unwrap();
    let model = CartPendulum::from_urdf(&desc, 9.8).unwrap();
    let q = DMatrix::from_diagonal(&DVector::from_vec(vec![1.0, 1.0, 10.0, 1.0]));
    Lqr::design(
        &model,
        DVector::zeros(4),
        DVector::zeros(1),
        &q,
        &DMatrix::identity(1, 1),
        kind,
        period,
    )
    .unwrap()
}

/// AᵀX + XA − XBR⁻¹BᵀX + Q = 0 and K = R⁻¹BᵀX, recomputed from the returned X: the residual is
/// at rounding level (measured 3e-14 relative to the terms).
#[test]
fn continuous_gain_solves_the_riccati_equation() {
    let lqr = design(LqrDesign::Continuous, 1e-3);
    let (a, b, x) = (&lqr.a, &lqr.b, &lqr.riccati.x);
    let q = DMatrix::from_diagonal(&DVector::from_vec(vec![1.0, 1.0, 10.0, 1.0]));
    let res = a.transpose() * x + x * a - x * b * b.transpose() * x + &q;
    let scale = (a.transpose() * x).norm() + q.norm();
    // 1e-12: 30× the measured 3e-14, rounding level for a 4×4 Riccati solve on any kernel.
    assert!(
        res.norm() / scale < 1e-12,
        "relative residual {:e}",
        res.norm() / scale
    );
    assert!((&lqr.k - b.transpose() * x).amax() < 1e-9 * lqr.k.amax());
    assert!(
        x.clone().symmetric_eigenvalues().min() > 0.0,
        "X must be positive definite"
    );
    // The pole-balancing sign: push the cart the way the pole leans (u = −Kx, K_θ < 0).
    assert!(lqr.k[(0, 2)] < 0.0);
}

/// x₀ᵀ X x₀ is the cost ∫ xᵀQx + uᵀRu of the linear closed loop from x₀: integrate it by RK4
/// (step 0.05/|fastest pole|, horizon 20/|slowest pole| so the tail is e⁻⁴⁰) and compare.
#[test]
fn continuous_gain_achieves_its_promised_cost() {
    let lqr = design(LqrDesign::Continuous, 1e-3);
    let (a, b, k) = (&lqr.a, &lqr.b, &lqr.k);
    let q = DMatrix::from_diagonal(&DVector::from_vec(vec![1.0, 1.0, 10.0, 1.0]));
    let acl = a - b * k;
    let x0 = DVector::from_vec(vec![0.0, 0.0, 0.3, 0.0]);
    let promised = (x0.transpose() * &lqr.riccati.x * &x0)[(0, 0)];
    let stage = |x: &DVector<f64>| (x.transpose() * &q * x)[(0, 0)] + (k * x).norm_squared();
    let slowest = lqr
        .riccati
        .closed_loop_poles
        .iter()
        .map(|p| -p.0)
        .fold(f64::INFINITY, f64::min);
    let fastest = lqr
        .riccati
        .closed_loop_poles
        .iter()
        .map(|p| p.0.hypot(p.1))
        .fold(0.0, f64::max);
    println!("closed-loop poles {:?}", lqr.riccati.closed_loop_poles);
    let h = 0.05 / fastest;
    let horizon = 20.0 / slowest;
    let mut x = x0.clone();
    let mut cost = 0.0;
    for _ in 0..(horizon / h) as usize {
        let f = |x: &DVector<f64>| &acl * x;
        let k1 = f(&x);
        let x2 = &x + &k1 * (h / 2.0);
        let k2 = f(&x2);
        let x3 = &x + &k2 * (h / 2.0);
        let k3 = f(&x3);
        let x4 = &x + &k3 * h;
        let k4 = f(&x4);
        cost += h / 6.0 * (stage(&x) + 2.0 * stage(&x2) + 2.0 * stage(&x3) + stage(&x4));
        x += (k1 + k2 * 2.0 + k3 * 2.0 + k4) * (h / 6.0);
    }
    assert!(
        (cost - promised).abs() < 1e-6 * promised,
        "integrated {cost} vs x₀ᵀXx₀ = {promised}"
    );
}

/// The discrete design at a short period approaches the continuous one (ZOH at 1 ms differs by
/// well under 1 % per entry: measured 0.3 %), and its closed loop is Schur stable.
#[test]
fn discrete_design_converges_to_the_continuous_one() {
    let c = design(LqrDesign::Continuous, 1e-3);
    let d = design(LqrDesign::DiscreteZoh, 1e-3);
    let rel = (&d.k - &c.k).amax() / c.k.amax();
    assert!(rel < 1e-2, "K_c = {}, K_d = {}", c.k, d.k);
    assert!(d
        .riccati
        .closed_loop_poles
        .iter()
        .all(|p| p.0.hypot(p.1) < 1.0));
    // At T = 0.1 s (the paper's period) the discrete gain is clearly different: ZOH matters there.
    let slow = design(LqrDesign::DiscreteZoh, 0.1);
    assert!((&slow.k - &c.k).amax() / c.k.amax() > 0.05);
}

/// The discrete design against its own equations, rebuilt here: the zero-order hold
/// [Ad Bd] = exp([[A, B], [0, 0]] T) (Franklin, Powell and Workman 1998, §4.3) from the design's
/// continuous A, B by nalgebra's matrix exponential, then the DARE
/// X = AdᵀXAd − AdᵀXBd (R + BdᵀXBd)⁻¹ BdᵀXAd + Q at the returned X, and
/// K = (R + BdᵀXBd)⁻¹ BdᵀXAd. At T = 0.1 s the residual is at rounding level (measured 1.2e-15
/// relative) and K matches to 1e-12 (measured 1.2e-16). With Euler's [Ad Bd] = I + [A B] T in
/// place of the hold the same check gives a residual of 0.15 and K 7 % off.
#[test]
fn discrete_gain_solves_the_dare_of_the_zero_order_hold() {
    let t = 0.1;
    let d = design(LqrDesign::DiscreteZoh, t);
    let (ad, bd) = common::zoh(&d.a, &d.b, t);
    let q = DMatrix::from_diagonal(&DVector::from_vec(vec![1.0, 1.0, 10.0, 1.0]));
    let r = DMatrix::identity(1, 1);
    let x = &d.riccati.x;
    let s = (&r + bd.transpose() * x * &bd).try_inverse().unwrap();
    let k = &s * bd.transpose() * x * &ad;
    let res = ad.transpose() * x * &ad - ad.transpose() * x * &bd * &k + &q - x;
    let rel = res.norm() / (x.norm() + q.norm());
    eprintln!(
        "DARE residual {rel:e}, K against (R + BdᵀXBd)⁻¹BdᵀXAd {:e}",
        (&d.k - &k).amax() / k.amax()
    );
    assert!(rel < 1e-12, "DARE residual {rel:e}");
    assert!((&d.k - &k).amax() < 1e-12 * k.amax(), "{} against {k}", d.k);
}
