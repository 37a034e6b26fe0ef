//! The generic twin (src/models/rigid/) against equations of motion written here, independently
//! of its spatial algebra, from the literature and from Lagrange's equations: the acrobot by
//! Spong's closed form, the Furuta pendulum (whose full 3-D inertia tensors, one of them rotated,
//! one with a product of inertia, enter the motion) by Lagrange's equations of its geometry.
//!
//! The parameters are read from the URDFs with roxmltree, not with loopsim's reader, so that a
//! value the reader misreads (a swapped moment, an inertial frame rotated the wrong way, a
//! dropped damping) shows here as a disagreement.

use crate::common;

use loopsim::models::rigid::RigidModel;
use loopsim::models::Model;
use loopsim::robot::RobotDescription;
use nalgebra::{DMatrix, DVector, Matrix3, Rotation3, Vector3};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

const G: f64 = 9.81;

/// The URDF as roxmltree reads it.
fn urdf_text(name: &str) -> String {
    std::fs::read_to_string(common::repo().join("urdf").join(name)).unwrap()
}

/// The numbers of attribute `attr` of the first `tag` element under the element named `name`.
fn numbers(doc: &roxmltree::Document, name: &str, tag: &str, attr: &str) -> Vec<f64> {
    let owner = doc
        .descendants()
        .find(|n| {
            n.attribute("name") == Some(name) && matches!(n.tag_name().name(), "link" | "joint")
        })
        .unwrap_or_else(|| panic!("no link or joint `{name}`"));
    let el = owner
        .descendants()
        .find(|n| n.tag_name().name() == tag && n.attribute(attr).is_some())
        .unwrap_or_else(|| panic!("`{name}` has no <{tag} {attr}>"));
    el.attribute(attr)
        .unwrap()
        .split_whitespace()
        .map(|t| t.parse().unwrap())
        .collect()
}

/// A link's mass, centre of mass, inertial rotation and inertia tensor (its inertial frame).
struct Inertial {
    mass: f64,
    com: Vector3<f64>,
    rot: Rotation3<f64>,
    tensor: Matrix3<f64>,
}

fn inertial(doc: &roxmltree::Document, link: &str) -> Inertial {
    let one = |tag: &str, attr: &str| numbers(doc, link, tag, attr)[0];
    let xyz = numbers(doc, link, "origin", "xyz");
    let rpy = numbers(doc, link, "origin", "rpy");
    let (ixx, ixy, ixz) = (
        one("inertia", "ixx"),
        one("inertia", "ixy"),
        one("inertia", "ixz"),
    );
    let (iyy, iyz, izz) = (
        one("inertia", "iyy"),
        one("inertia", "iyz"),
        one("inertia", "izz"),
    );
    Inertial {
        mass: one("mass", "value"),
        com: Vector3::new(xyz[0], xyz[1], xyz[2]),
        // URDF's rpy: fixed-axis roll about x, then pitch about y, then yaw about z.
        rot: Rotation3::from_euler_angles(rpy[0], rpy[1], rpy[2]),
        tensor: Matrix3::new(ixx, ixy, ixz, ixy, iyy, iyz, ixz, iyz, izz),
    }
}

/// q̈ of the twin at (q, q̇, u), in the order of `joints`.
fn twin_qdd(model: &RigidModel, joints: &[&str], q: &[f64], qd: &[f64], u: &[f64]) -> Vec<f64> {
    let names = model.layout().state_names();
    let mut x = DVector::zeros(names.len());
    for (j, name) in joints.iter().enumerate() {
        let at = |n: &str| names.iter().position(|s| s == n).unwrap();
        x[at(name)] = q[j];
        x[at(&format!("{name}_dot"))] = qd[j];
    }
    let dx = model.derivative(&x, &DVector::from_column_slice(u));
    joints
        .iter()
        .map(|name| {
            dx[names
                .iter()
                .position(|s| *s == format!("{name}_dot"))
                .unwrap()]
        })
        .collect()
}

/// The largest |a − b| / max(1, |a|).
fn rel(a: &[f64], b: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs() / x.abs().max(1.0))
        .fold(0.0, f64::max)
}

/// Spong's acrobot (M. W. Spong, "The swing up control problem for the Acrobot", IEEE Control
/// Systems Magazine 15(1), 1995, eqs. (1)–(5); the same two-link arm in Spong, Hutchinson &
/// Vidyasagar, Robot Modeling and Control, 2006, §7.4.1):
///
///   d11 q̈1 + d12 q̈2 + h1 + φ1 = 0,   d12 q̈1 + d22 q̈2 + h2 + φ2 = τ,
///   d11 = m1 lc1² + m2 (l1² + lc2² + 2 l1 lc2 cos q2) + I1 + I2,
///   d12 = m2 (lc2² + l1 lc2 cos q2) + I2,   d22 = m2 lc2² + I2,
///   h1 = −m2 l1 lc2 sin q2 (q̇2² + 2 q̇1 q̇2),   h2 = m2 l1 lc2 sin q2 q̇1²,
///
/// with the angles measured from the upright here (the file's convention: q1 = q2 = 0 both links
/// up, +y axes), so that the potential m1 g lc1 cos q1 + m2 g (l1 cos q1 + lc2 cos(q1 + q2))
/// gives φ1 = −(m1 lc1 + m2 l1) g sin q1 − m2 lc2 g sin(q1 + q2), φ2 = −m2 lc2 g sin(q1 + q2)
/// (Spong's own angles are from the horizontal, hence his cosines). At 1,000 seeded states the
/// twin agrees to 2e-13 relative (measured 4.7e-14: rounding, q̈ reaching hundreds of rad/s²).
/// Measured on the reference instead: the Coriolis terms left out put it 41 (relative) off the
/// twin, the moments about the rods' own axis (izz) taken for iyy 10.
#[test]
fn the_acrobot_follows_spongs_equations() {
    let text = urdf_text("acrobot.urdf");
    let doc = roxmltree::Document::parse(&text).unwrap();
    let (l1_in, l2_in) = (inertial(&doc, "link1"), inertial(&doc, "link2"));
    let elbow = numbers(&doc, "elbow", "origin", "xyz");
    let (m1, m2) = (l1_in.mass, l2_in.mass);
    let (lc1, lc2, l1) = (l1_in.com.z, l2_in.com.z, elbow[2]);
    // The moments about the hinge axis (y) through each centre of mass.
    let (i1, i2) = (l1_in.tensor[(1, 1)], l2_in.tensor[(1, 1)]);
    let path = common::repo().join("urdf/acrobot.urdf");
    let model = RigidModel::from_urdf(&RobotDescription::load(&path).unwrap(), G).unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    let mut worst = 0.0_f64;
    for _ in 0..1000 {
        let q: [f64; 2] = [rng.random_range(-3.2..3.2), rng.random_range(-3.2..3.2)];
        let qd = [rng.random_range(-5.0..5.0), rng.random_range(-5.0..5.0)];
        let tau = rng.random_range(-20.0..20.0);
        let (s2, c2) = q[1].sin_cos();
        let d11 = m1 * lc1 * lc1 + m2 * (l1 * l1 + lc2 * lc2 + 2.0 * l1 * lc2 * c2) + i1 + i2;
        let d12 = m2 * (lc2 * lc2 + l1 * lc2 * c2) + i2;
        let d22 = m2 * lc2 * lc2 + i2;
        let h1 = -m2 * l1 * lc2 * s2 * (qd[1] * qd[1] + 2.0 * qd[0] * qd[1]);
        let h2 = m2 * l1 * lc2 * s2 * qd[0] * qd[0];
        let phi1 = -(m1 * lc1 + m2 * l1) * G * q[0].sin() - m2 * lc2 * G * (q[0] + q[1]).sin();
        let phi2 = -m2 * lc2 * G * (q[0] + q[1]).sin();
        let (r1, r2) = (-h1 - phi1, tau - h2 - phi2);
        let det = d11 * d22 - d12 * d12;
        let spong = [(d22 * r1 - d12 * r2) / det, (d11 * r2 - d12 * r1) / det];
        let twin = twin_qdd(&model, &["shoulder", "elbow"], &q, &qd, &[tau]);
        worst = worst.max(rel(&spong, &twin));
    }
    assert!(worst < 2e-13, "acrobot: twin − Spong {worst:e} (relative)");
}

/// The Furuta pendulum's geometry (urdf/furuta.urdf): an arm about the world's z, a pendulum
/// hinged at its tip about the arm's x. Positions and orientations of the two bodies' centres of
/// mass, world frame.
struct Furuta {
    arm: Inertial,
    pend: Inertial,
    /// The hinge's place on the arm (arm frame), m.
    tip: Vector3<f64>,
    damping: [f64; 2],
}

impl Furuta {
    fn read() -> Self {
        let text = urdf_text("furuta.urdf");
        let doc = roxmltree::Document::parse(&text).unwrap();
        let tip = numbers(&doc, "pendulum_hinge", "origin", "xyz");
        let damping = |j: &str| numbers(&doc, j, "dynamics", "damping")[0];
        Furuta {
            arm: inertial(&doc, "arm"),
            pend: inertial(&doc, "pendulum"),
            tip: Vector3::new(tip[0], tip[1], tip[2]),
            damping: [damping("arm_joint"), damping("pendulum_hinge")],
        }
    }

    /// The two links' frames: arm Rz(θa) at the origin, pendulum Rz(θa) Rx(θp) at the tip.
    fn frames(&self, q: &[f64]) -> [(Rotation3<f64>, Vector3<f64>); 2] {
        let ra = Rotation3::from_axis_angle(&Vector3::z_axis(), q[0]);
        let rp = ra * Rotation3::from_axis_angle(&Vector3::x_axis(), q[1]);
        [(ra, Vector3::zeros()), (rp, ra * self.tip)]
    }

    /// Kinetic energy ½ Σ (m |v_c|² + ωᵀ R I Rᵀ ω), J, with the bodies' velocities from the
    /// joint rates: ω_arm = θ̇a z, ω_pend = θ̇a z + θ̇p Rz(θa) x, v_c = ṗ_c by the chain rule.
    fn kinetic(&self, q: &[f64], qd: &[f64]) -> f64 {
        let [(ra, _), (rp, tip)] = self.frames(q);
        let z = Vector3::z();
        let w_arm = z * qd[0];
        let w_pend = w_arm + ra * Vector3::x() * qd[1];
        let c_arm = ra * self.arm.com;
        let c_pend = tip + rp * self.pend.com;
        let v_arm = w_arm.cross(&c_arm);
        // ṗ = θ̇a z × p (the whole pendulum turns with the arm) + θ̇p (Rz x) × (p − tip).
        let v_pend = w_arm.cross(&c_pend) + (ra * Vector3::x() * qd[1]).cross(&(c_pend - tip));
        let body = |b: &Inertial, r: &Rotation3<f64>, v: &Vector3<f64>, w: &Vector3<f64>| {
            let i_world = (r * b.rot).matrix() * b.tensor * (r * b.rot).matrix().transpose();
            0.5 * (b.mass * v.norm_squared() + w.dot(&(i_world * w)))
        };
        body(&self.arm, &ra, &v_arm, &w_arm) + body(&self.pend, &rp, &v_pend, &w_pend)
    }

    /// Potential energy g Σ m z_c, J.
    fn potential(&self, q: &[f64]) -> f64 {
        let [(ra, _), (rp, tip)] = self.frames(q);
        G * (self.arm.mass * (ra * self.arm.com).z + self.pend.mass * (tip + rp * self.pend.com).z)
    }

    /// M(q) from T by polarisation (T is quadratic in q̇): M_ij = T(eᵢ + eⱼ) − T(eᵢ) − T(eⱼ).
    fn mass_matrix(&self, q: &[f64]) -> DMatrix<f64> {
        let e = |i: usize| {
            let mut v = [0.0; 2];
            v[i] = 1.0;
            v
        };
        DMatrix::from_fn(2, 2, |i, j| {
            let both = [e(i)[0] + e(j)[0], e(i)[1] + e(j)[1]];
            let t = |v: &[f64]| self.kinetic(q, v);
            if i == j {
                2.0 * t(&e(i))
            } else {
                t(&both) - t(&e(i)) - t(&e(j))
            }
        })
    }

    /// q̈ from Lagrange's equations d/dt ∂T/∂q̇ − ∂T/∂q + ∂V/∂q = Q, i.e.
    /// M q̈ = Q − Ṁ q̇ + ∂T/∂q − ∂V/∂q, Q = (τ, 0) − b q̇; the q-derivatives by central
    /// differences with h = 1e-5 (truncation h² ≈ 1e-10, rounding ε/h ≈ 1e-11).
    fn qdd(&self, q: &[f64], qd: &[f64], tau: f64) -> Vec<f64> {
        let h = 1e-5;
        let shifted = |k: usize, s: f64| {
            let mut v = q.to_vec();
            v[k] += s;
            v
        };
        let mut rhs =
            DVector::from_column_slice(&[tau - self.damping[0] * qd[0], -self.damping[1] * qd[1]]);
        for k in 0..2 {
            let (up, down) = (shifted(k, h), shifted(k, -h));
            let dm = (self.mass_matrix(&up) - self.mass_matrix(&down)) / (2.0 * h);
            rhs -= dm * DVector::from_column_slice(qd) * qd[k];
            rhs[k] += (self.kinetic(&up, qd) - self.kinetic(&down, qd)) / (2.0 * h);
            rhs[k] -= (self.potential(&up) - self.potential(&down)) / (2.0 * h);
        }
        let qdd = self.mass_matrix(q).lu().solve(&rhs).unwrap();
        qdd.iter().copied().collect()
    }
}

/// The Furuta pendulum (K. Furuta, M. Yamakita, S. Kobayashi, Proc. IMechE I 206, 1992; its
/// general equations with full inertia tensors in B. S. Cazzolato and Z. Prime, "On the dynamics
/// of the Furuta pendulum", J. Control Science and Engineering 2011, 528341). Their closed form
/// assumes each body's principal axes along its link frame; this file turns the pendulum's bar
/// 45° about its own axis (a product of inertia) and writes the arm's inertial frame rotated,
/// so the reference here is Lagrange's equations of the geometry itself ([`Furuta::qdd`]),
/// the bodies' velocities written from the joint rates by hand. At 500 seeded states, with
/// the bearings' damping and a motor torque, the twin agrees to 1e-7 relative (measured 2.4e-9:
/// the finite differences' error). Measured on the reference instead: the pendulum's ixy left
/// out puts it 0.13 (relative) off the twin, the damping left out 0.77, the arm's inertial rpy
/// ignored 3.5 (reversing it changes nothing here: the rod is symmetric under ±90° about y).
#[test]
fn the_furuta_pendulum_follows_lagranges_equations_of_its_geometry() {
    let furuta = Furuta::read();
    let path = common::repo().join("urdf/furuta.urdf");
    let model = RigidModel::from_urdf(&RobotDescription::load(&path).unwrap(), G).unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    let mut worst = 0.0_f64;
    for _ in 0..500 {
        let q: [f64; 2] = [rng.random_range(-3.2..3.2), rng.random_range(-3.2..3.2)];
        let qd = [rng.random_range(-8.0..8.0), rng.random_range(-8.0..8.0)];
        let tau = rng.random_range(-1.0..1.0);
        let lagrange = furuta.qdd(&q, &qd, tau);
        let twin = twin_qdd(&model, &["arm_joint", "pendulum_hinge"], &q, &qd, &[tau]);
        worst = worst.max(rel(&lagrange, &twin));
    }
    assert!(worst < 1e-7, "Furuta: twin − Lagrange {worst:e} (relative)");
}
