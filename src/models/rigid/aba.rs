//! Forward dynamics in O(n): the articulated-body algorithm (ABA) of Featherstone, *Rigid Body
//! Dynamics Algorithms* (2008), Table 7.1 for a fixed base and §9.3 (Table 9.6) for a floating
//! one, generic over the scalar like the other recursions ([`super::dynamics`]).
//!
//! Everything is expressed in the root's frame (as Pinocchio's ABA works in the world frame),
//! so that no articulated inertia is ever transformed: each body's inertia and joint subspace
//! are moved to the root once, and the inward pass only adds. For each body i (1-DoF joint,
//! subspace Sᵢ), three passes:
//! 1. outwards: vᵢ = v_λ + Sᵢ q̇ᵢ, cᵢ = vᵢ × Sᵢ q̇ᵢ, Iᴬᵢ = Iᵢ, pᴬᵢ = vᵢ ×* Iᵢ vᵢ − fᵢᵉˣᵗ;
//! 2. inwards: Uᵢ = Iᴬᵢ Sᵢ, Dᵢ = Sᵢᵀ Uᵢ, uᵢ = τᵢ − Sᵢᵀ pᴬᵢ, and the parent takes
//!    Iᴬ_λ += Iᴬᵢ − Uᵢ Dᵢ⁻¹ Uᵢᵀ and pᴬ_λ += pᴬᵢ + Iᵃᵢ cᵢ + Uᵢ Dᵢ⁻¹ uᵢ;
//! 3. outwards: a′ᵢ = a_λ + cᵢ, q̈ᵢ = (uᵢ − Uᵢᵀ a′ᵢ) / Dᵢ, aᵢ = a′ᵢ + Sᵢ q̈ᵢ.
//!
//! Gravity is the root accelerating upwards (a₀ = −a_g, §5.3). A floating base is body 0 with its
//! own articulated inertia: its acceleration (in that fictitious frame) is ã₀ = −(Iᴬ₀)⁻¹ pᴬ₀,
//! and the true one ã₀ + a_g. The pivots Dᵢ are those of a factorisation of H(q) (§6.5): the
//! algorithm fails exactly where H is not positive definite.

use nalgebra::{Matrix3, Vector3};

use super::dynamics::{lift_inertia, subspace, Ldl, RootMotion, Square};
use super::scalar::Real;
use super::spatial::{skew, Force, Inertia, Motion, Transform};
use super::tree::Tree;

/// A spatial articulated-body inertia (Featherstone §7.1) as its three 3 × 3 blocks, mapping a
/// motion (ω, v) to the force (n, f) = (A ω + B v, Bᵀ ω + C v); A and C are symmetric.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ArticulatedInertia<T: Real> {
    pub a: Matrix3<T>,
    pub b: Matrix3<T>,
    pub c: Matrix3<T>,
}

impl<T: Real> ArticulatedInertia<T> {
    /// A rigid body's inertia (m, h, Ī) as an articulated one: A = Ī, B = [h]×, C = m 1.
    pub fn of_body(i: &Inertia<T>) -> Self {
        Self {
            a: i.i,
            b: skew(&i.h),
            c: Matrix3::from_diagonal_element(i.m),
        }
    }

    pub fn apply(&self, m: &Motion<T>) -> Force<T> {
        Force {
            n: self.a * m.w + self.b * m.v,
            f: self.b.transpose() * m.w + self.c * m.v,
        }
    }

    /// I − U Uᵀ / d for the force U = (n, f): the blocks lose n nᵀ, n fᵀ and f fᵀ over d.
    pub fn downdate(&mut self, u: &Force<T>, d: T) {
        let (n, f) = (u.n / d, u.f / d);
        self.a -= n * u.n.transpose();
        self.b -= n * u.f.transpose();
        self.c -= f * u.f.transpose();
    }

    pub fn add_assign(&mut self, o: &Self) {
        self.a += o.a;
        self.b += o.b;
        self.c += o.c;
    }
}

/// The root the recursion starts from.
#[derive(Clone, Copy, Debug)]
pub enum Root<'a, T: Real> {
    /// A fixed root moving as given (gravity as its upward acceleration).
    Fixed(RootMotion<T>),
    /// A free base body: its inertia (base coordinates), velocity, the external force on it and
    /// gravity's upward acceleration a_g in base coordinates.
    Floating {
        inertia: &'a Inertia<f64>,
        v: Motion<T>,
        f_ext: Force<T>,
        gravity_up: Vector3<T>,
    },
}

/// The per-body arrays of [`aba`], kept by the caller so that a step allocates nothing once they
/// have grown to the tree's size.
#[derive(Clone, Debug)]
pub struct AbaWork<T: Real> {
    x0: Vec<Transform<T>>,
    s: Vec<Motion<T>>,
    v: Vec<Motion<T>>,
    c: Vec<Motion<T>>,
    ia: Vec<ArticulatedInertia<T>>,
    pa: Vec<Force<T>>,
    u: Vec<Force<T>>,
    d: Vec<T>,
    rest: Vec<T>,
    acc: Vec<Motion<T>>,
}

impl<T: Real> Default for AbaWork<T> {
    fn default() -> Self {
        Self {
            x0: Vec::new(),
            s: Vec::new(),
            v: Vec::new(),
            c: Vec::new(),
            ia: Vec::new(),
            pa: Vec::new(),
            u: Vec::new(),
            d: Vec::new(),
            rest: Vec::new(),
            acc: Vec::new(),
        }
    }
}

impl<T: Real> AbaWork<T> {
    /// Sizes every array for `n` bodies (each entry is written before it is read).
    fn reset(&mut self, n: usize) {
        let (m, f) = (Motion::zero(), Force::zero());
        let i = ArticulatedInertia {
            a: Matrix3::zeros(),
            b: Matrix3::zeros(),
            c: Matrix3::zeros(),
        };
        self.x0.resize(n, Transform::identity());
        for v in [&mut self.s, &mut self.v, &mut self.c, &mut self.acc] {
            v.resize(n, m);
        }
        self.pa.resize(n, f);
        self.u.resize(n, f);
        self.ia.resize(n, i);
        self.d.resize(n, T::zero());
        self.rest.resize(n, T::zero());
    }
}

/// q̈ (into `qdd`) for joint transforms `xs`, rates `qd`, joint forces `tau` and external forces
/// `f_ext` on the bodies (body coordinates), from `root`; for a floating root also the base's
/// true spatial acceleration (base coordinates). `None` where a pivot Dᵢ (or the base's
/// articulated inertia) is not positive definite.
#[allow(clippy::too_many_arguments)]
pub fn aba<T: Real>(
    tree: &Tree,
    xs: &[Transform<T>],
    root: &Root<'_, T>,
    qd: &[T],
    tau: &[T],
    f_ext: Option<&[Force<T>]>,
    work: &mut AbaWork<T>,
    qdd: &mut [T],
) -> Option<Option<Motion<T>>> {
    let n = tree.bodies.len();
    work.reset(n);
    let v_root = match root {
        Root::Fixed(m) => m.v,
        Root::Floating { v, .. } => *v,
    };
    for (i, b) in tree.bodies.iter().enumerate() {
        let (x0, vp) = match b.parent {
            Some(p) => (work.x0[p].then(&xs[i]), work.v[p]),
            None => (xs[i], v_root),
        };
        let s = x0.motion_to_parent(&subspace::<T>(b));
        let vj = s.scale(qd[i]);
        let vi = vp.add(&vj);
        let inertia = x0.inertia_to_parent(&lift_inertia::<T>(&b.inertia));
        let mut pa = vi.cross_force(&inertia.apply(&vi));
        if let Some(ext) = f_ext {
            pa.sub_assign(&x0.force_to_parent(&ext[i]));
        }
        work.x0[i] = x0;
        work.s[i] = s;
        work.c[i] = vi.cross_motion(&vj);
        work.v[i] = vi;
        work.ia[i] = ArticulatedInertia::of_body(&inertia);
        work.pa[i] = pa;
    }
    let mut base = match root {
        Root::Floating {
            inertia, v, f_ext, ..
        } => {
            let i0 = lift_inertia::<T>(inertia);
            let mut p0 = v.cross_force(&i0.apply(v));
            p0.sub_assign(f_ext);
            Some((ArticulatedInertia::of_body(&i0), p0))
        }
        Root::Fixed(_) => None,
    };
    for i in (0..n).rev() {
        let b = &tree.bodies[i];
        let s = work.s[i];
        let u = work.ia[i].apply(&s);
        let d = s.dot(&u);
        // Not positive, or NaN: H is not positive definite.
        if d.re().partial_cmp(&0.0) != Some(std::cmp::Ordering::Greater) {
            return None;
        }
        let rest = tau[i] - s.dot(&work.pa[i]);
        work.u[i] = u;
        work.d[i] = d;
        work.rest[i] = rest;
        let mut ia = work.ia[i];
        ia.downdate(&u, d);
        let mut pa = work.pa[i];
        pa.add_assign(&ia.apply(&work.c[i]));
        pa.add_assign(&scale_force(&u, rest / d));
        match (b.parent, &mut base) {
            (Some(p), _) => {
                work.ia[p].add_assign(&ia);
                work.pa[p].add_assign(&pa);
            }
            (None, Some((ia0, pa0))) => {
                ia0.add_assign(&ia);
                pa0.add_assign(&pa);
            }
            (None, None) => {}
        }
    }
    let (a_root, base_acc) = match (root, base) {
        (Root::Fixed(m), _) => (m.a, None),
        (Root::Floating { gravity_up, .. }, Some((ia0, pa0))) => {
            let a0 = solve_base(&ia0, &pa0)?;
            let true_acc = Motion {
                w: a0.w,
                v: a0.v - *gravity_up,
            };
            (a0, Some(true_acc))
        }
        (Root::Floating { .. }, None) => return None,
    };
    for (i, b) in tree.bodies.iter().enumerate() {
        let ap = match b.parent {
            Some(p) => work.acc[p],
            None => a_root,
        };
        let a = ap.add(&work.c[i]);
        let qddi = (work.rest[i] - a.dot(&work.u[i])) / work.d[i];
        qdd[i] = qddi;
        work.acc[i] = a.add(&work.s[i].scale(qddi));
    }
    Some(base_acc)
}

fn scale_force<T: Real>(f: &Force<T>, s: T) -> Force<T> {
    Force {
        n: f.n * s,
        f: f.f * s,
    }
}

/// ã₀ = −(Iᴬ₀)⁻¹ pᴬ₀ by an LDLᵀ factorisation of the 6 × 6 articulated inertia of the whole
/// robot at its base (motion order ω, v); `None` where it is not positive definite.
fn solve_base<T: Real>(ia: &ArticulatedInertia<T>, pa: &Force<T>) -> Option<Motion<T>> {
    let mut m = Square::zeros(6);
    for r in 0..3 {
        for c in 0..3 {
            m.set(r, c, ia.a[(r, c)]);
            m.set(r, 3 + c, ia.b[(r, c)]);
            m.set(3 + c, r, ia.b[(r, c)]);
            m.set(3 + r, 3 + c, ia.c[(r, c)]);
        }
    }
    let mut rhs = [-pa.n.x, -pa.n.y, -pa.n.z, -pa.f.x, -pa.f.y, -pa.f.z];
    Ldl::factor(m)?.solve(&mut rhs);
    Some(Motion {
        w: Vector3::new(rhs[0], rhs[1], rhs[2]),
        v: Vector3::new(rhs[3], rhs[4], rhs[5]),
    })
}

#[cfg(test)]
mod tests {
    //! The ABA against the composite-rigid-body path (CRBA + LDLᵀ, [`super::super::dynamics`]),
    //! an independent O(n³) computation of the same q̈, on random trees with random inertias,
    //! axes and placements: fixed and floating bases, values and dual-number derivatives.

    use nalgebra::{Matrix3, Vector3};
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;
    use smallvec::SmallVec;

    use super::*;
    use crate::models::rigid::dynamics::{forward_dynamics, rnea, transforms, PerBody};
    use crate::models::rigid::floating::floating_mass_matrix;
    use crate::models::rigid::scalar::Dual;
    use crate::models::rigid::spatial::rotation;
    use crate::models::rigid::tree::{Body, Joint, LinkFrame};

    fn unit(rng: &mut ChaCha8Rng) -> Vector3<f64> {
        let v = Vector3::new(
            rng.random_range(-1.0..1.0),
            rng.random_range(-1.0..1.0),
            rng.random_range(-1.0..1.0),
        );
        v.normalize()
    }

    fn inertia(rng: &mut ChaCha8Rng) -> Inertia<f64> {
        let c = unit(rng) * rng.random_range(0.0..0.2);
        let r = rotation(&unit(rng), rng.random_range(0.0..3.0));
        let d = Matrix3::from_diagonal(&Vector3::new(
            rng.random_range(0.01..0.1),
            rng.random_range(0.01..0.1),
            rng.random_range(0.01..0.1),
        ));
        Inertia::<f64>::from_com(rng.random_range(0.2..2.0), &c, &(r * d * r.transpose()))
    }

    /// A tree of `n` bodies, each hanging from a random earlier one (or the root).
    fn random_tree(n: usize, seed: u64) -> Tree {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let bodies = (0..n)
            .map(|i| Body {
                name: format!("j{i}"),
                joint: if rng.random_bool(0.3) {
                    Joint::Prismatic
                } else {
                    Joint::Revolute
                },
                parent: (i > 0 && rng.random_bool(0.9)).then(|| rng.random_range(0..i)),
                placement: Transform {
                    rot: rotation(&unit(&mut rng), rng.random_range(0.0..3.0)),
                    pos: unit(&mut rng) * rng.random_range(0.05..0.4),
                },
                axis: unit(&mut rng),
                inertia: inertia(&mut rng),
                damping: 0.0,
                friction: 0.0,
                effort: 1.0,
            })
            .collect();
        Tree {
            bodies,
            links: vec![LinkFrame {
                name: "root".into(),
                body: None,
                offset: Transform::identity(),
            }],
            base_inertia: inertia(&mut rng),
        }
    }

    fn random_vec(rng: &mut ChaCha8Rng, n: usize, scale: f64) -> Vec<f64> {
        (0..n).map(|_| rng.random_range(-scale..scale)).collect()
    }

    fn fixed_aba<T: Real>(tree: &Tree, q: &[T], qd: &[T], tau: &[T]) -> Vec<T> {
        let xs = transforms(tree, q);
        let mut qdd = vec![T::zero(); q.len()];
        let root = Root::Fixed(RootMotion::fixed(9.81));
        aba(
            tree,
            &xs,
            &root,
            qd,
            tau,
            None,
            &mut AbaWork::default(),
            &mut qdd,
        )
        .unwrap();
        qdd
    }

    #[test]
    fn fixed_base_matches_crba_values_and_derivatives() {
        for (seed, n) in [(1, 1), (2, 2), (3, 7), (4, 12), (5, 30)] {
            let tree = random_tree(n, seed);
            let mut rng = ChaCha8Rng::seed_from_u64(100 + seed);
            let q = random_vec(&mut rng, n, 3.0);
            let qd = random_vec(&mut rng, n, 2.0);
            let tau = random_vec(&mut rng, n, 5.0);
            let qdd = fixed_aba(&tree, &q, &qd, &tau);
            let (reference, _) =
                forward_dynamics(&tree, &transforms(&tree, &q), &qd, &tau, 9.81).unwrap();
            let scale = reference.iter().fold(1.0_f64, |m, v| m.max(v.abs()));
            for (a, r) in qdd.iter().zip(&reference) {
                // Both are exact up to rounding; the CRBA's LDLᵀ of an ill-conditioned 30-body H
                // loses a few digits more than the ABA (1e-13 measured at n = 30).
                assert!((a - r).abs() <= 1e-10 * scale, "n = {n}: {a} against {r}");
            }
            // The derivative along a random direction of (q, q̇, τ), by duals through both.
            let dir = random_vec(&mut rng, 3 * n, 1.0);
            let dual = |v: &[f64], off: usize| -> Vec<Dual<f64>> {
                v.iter()
                    .enumerate()
                    .map(|(i, x)| Dual::new(*x, dir[off + i]))
                    .collect()
            };
            let (qx, qdx, taux) = (dual(&q, 0), dual(&qd, n), dual(&tau, 2 * n));
            let d_aba = fixed_aba(&tree, &qx, &qdx, &taux);
            let (d_ref, _) =
                forward_dynamics(&tree, &transforms(&tree, &qx), &qdx, &taux, 9.81).unwrap();
            let dscale = d_ref.iter().fold(1.0_f64, |m, v| m.max(v.eps.abs()));
            for (a, r) in d_aba.iter().zip(&d_ref) {
                assert!(
                    (a.eps - r.eps).abs() <= 1e-9 * dscale,
                    "n = {n}: {a:?} against {r:?}"
                );
            }
        }
    }

    #[test]
    fn floating_base_matches_crba() {
        for (seed, n) in [(11, 0), (12, 3), (13, 12)] {
            let tree = random_tree(n, seed);
            let mut rng = ChaCha8Rng::seed_from_u64(200 + seed);
            let q = random_vec(&mut rng, n, 3.0);
            let qd = random_vec(&mut rng, n, 2.0);
            let tau = random_vec(&mut rng, n, 5.0);
            let nu = random_vec(&mut rng, 6, 1.0);
            let rot = rotation(&unit(&mut rng), 1.1);
            let g_up = rot.transpose() * Vector3::new(0.0, 0.0, 9.81);
            let f_ext: Vec<Force<f64>> = (0..n)
                .map(|_| Force {
                    n: unit(&mut rng),
                    f: unit(&mut rng) * 3.0,
                })
                .collect();
            let f_base = Force {
                n: unit(&mut rng),
                f: unit(&mut rng),
            };
            let v0 = Motion {
                w: Vector3::new(nu[3], nu[4], nu[5]),
                v: Vector3::new(nu[0], nu[1], nu[2]),
            };
            let xs = transforms(&tree, &q);
            let root = Root::Floating {
                inertia: &tree.base_inertia,
                v: v0,
                f_ext: f_base,
                gravity_up: g_up,
            };
            let mut qdd = vec![0.0; n];
            let a0 = aba(
                &tree,
                &xs,
                &root,
                &qd,
                &tau,
                Some(&f_ext),
                &mut AbaWork::default(),
                &mut qdd,
            )
            .unwrap()
            .unwrap();
            // H ν̇ = (0, τ) − C + external, C by the RNEA from the base with gravity (§9.3).
            let rm = RootMotion {
                v: v0,
                a: Motion {
                    w: Vector3::zeros(),
                    v: g_up,
                },
            };
            let zero: PerBody<f64> = SmallVec::from_elem(0.0, n);
            let (bias, to_base) = rnea(&tree, &xs, &rm, &qd, &zero, Some(&f_ext));
            let i0 = tree.base_inertia;
            let mut c0 = i0.apply(&rm.a);
            c0.add_assign(&rm.v.cross_force(&i0.apply(&rm.v)));
            c0.sub_assign(&f_base);
            c0.add_assign(&to_base);
            let mut rhs: Vec<f64> = [c0.f.x, c0.f.y, c0.f.z, c0.n.x, c0.n.y, c0.n.z]
                .iter()
                .map(|v| -v)
                .chain((0..n).map(|i| tau[i] - bias[i]))
                .collect();
            Ldl::factor(floating_mass_matrix(&tree, &xs))
                .unwrap()
                .solve(&mut rhs);
            let got: Vec<f64> = [a0.v.x, a0.v.y, a0.v.z, a0.w.x, a0.w.y, a0.w.z]
                .into_iter()
                .chain(qdd)
                .collect();
            let scale = rhs.iter().fold(1.0_f64, |m, v| m.max(v.abs()));
            for (a, r) in got.iter().zip(&rhs) {
                assert!((a - r).abs() <= 1e-10 * scale, "n = {n}: {a} against {r}");
            }
        }
    }

    #[test]
    fn a_massless_tip_is_refused_as_the_ldl_refuses_it() {
        let mut tree = random_tree(3, 7);
        tree.bodies[2].inertia = Inertia::zero();
        tree.bodies[2].parent = Some(1);
        let q = [0.1, 0.2, 0.3];
        let xs = transforms(&tree, &q);
        let root = Root::Fixed(RootMotion::fixed(9.81));
        let mut qdd = [0.0; 3];
        let got = aba(
            &tree,
            &xs,
            &root,
            &q,
            &q,
            None,
            &mut AbaWork::default(),
            &mut qdd,
        );
        assert!(got.is_none());
        assert!(forward_dynamics(&tree, &xs, &q, &q, 9.81).is_none());
    }
}
