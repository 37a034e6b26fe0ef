//! The recursions of Featherstone's *Rigid Body Dynamics Algorithms* (2008) on a [`Tree`], generic
//! over the scalar: the recursive Newton–Euler algorithm (RNEA, Table 5.1) for the bias forces
//! C(q, q̇) q̇ + g(q), the composite-rigid-body algorithm (CRBA, Table 6.2) for the joint-space
//! inertia H(q), and forward dynamics H q̈ = τ − C by an LDLᵀ factorisation (§6.3).

use nalgebra::Vector3;
use smallvec::SmallVec;

use super::scalar::Real;
use super::spatial::{lift3, rotation, Force, Inertia, Motion, Transform};
use super::tree::{Body, Joint, Tree};

/// Per-body storage that stays on the stack for trees of up to eight moving joints.
pub type PerBody<T> = SmallVec<[T; 8]>;

/// A dense symmetric n × n matrix, row-major, on the stack up to n = 8.
#[derive(Clone, Debug, PartialEq)]
pub struct Square<T> {
    pub n: usize,
    pub a: SmallVec<[T; 64]>,
}

impl<T: Real> Square<T> {
    pub fn zeros(n: usize) -> Self {
        Self {
            n,
            a: SmallVec::from_elem(T::zero(), n * n),
        }
    }

    pub fn at(&self, i: usize, j: usize) -> T {
        self.a[i * self.n + j]
    }

    pub fn set(&mut self, i: usize, j: usize, v: T) {
        self.a[i * self.n + j] = v;
    }
}

/// The joint's motion subspace S in its child frame: (a, 0) revolute, (0, a) prismatic.
pub fn subspace<T: Real>(body: &Body) -> Motion<T> {
    let a = lift3(&body.axis);
    match body.joint {
        Joint::Revolute => Motion {
            w: a,
            v: Vector3::zeros(),
        },
        Joint::Prismatic => Motion {
            w: Vector3::zeros(),
            v: a,
        },
    }
}

/// The child frame in the parent body's frame at joint position `q`: the placement followed by
/// the joint's rotation about (or translation along) its axis.
pub fn joint_transform<T: Real>(body: &Body, q: T) -> Transform<T> {
    let placed = Transform::<T>::lift(&body.placement);
    let a = lift3::<T>(&body.axis);
    match body.joint {
        Joint::Revolute => Transform {
            rot: placed.rot * rotation(&a, q),
            pos: placed.pos,
        },
        Joint::Prismatic => Transform {
            rot: placed.rot,
            pos: placed.pos + placed.rot * (a * q),
        },
    }
}

/// The joint transforms of all bodies at `q`.
pub fn transforms<T: Real>(tree: &Tree, q: &[T]) -> PerBody<Transform<T>> {
    tree.bodies
        .iter()
        .zip(q)
        .map(|(b, qi)| joint_transform(b, *qi))
        .collect()
}

/// [`transforms`] into `out` (no allocation once it has grown to the tree).
pub fn transforms_into<T: Real>(tree: &Tree, q: &[T], out: &mut Vec<Transform<T>>) {
    out.clear();
    out.extend(
        tree.bodies
            .iter()
            .zip(q)
            .map(|(b, qi)| joint_transform(b, *qi)),
    );
}

/// Each body's frame in the root (world) frame.
pub fn world_transforms<T: Real>(tree: &Tree, xs: &[Transform<T>]) -> PerBody<Transform<T>> {
    let mut out: PerBody<Transform<T>> = SmallVec::with_capacity(xs.len());
    for (b, x) in tree.bodies.iter().zip(xs) {
        let w = match b.parent {
            Some(p) => out[p].then(x),
            None => *x,
        };
        out.push(w);
    }
    out
}

/// Body velocities (body coordinates) for joint rates `qd`: v_i = X_i v_λ(i) + S_i q̇_i.
pub fn velocities<T: Real>(tree: &Tree, xs: &[Transform<T>], qd: &[T]) -> PerBody<Motion<T>> {
    let mut v: PerBody<Motion<T>> = SmallVec::with_capacity(xs.len());
    for (i, b) in tree.bodies.iter().enumerate() {
        let vj = subspace::<T>(b).scale(qd[i]);
        let vi = match b.parent {
            Some(p) => xs[i].motion_to_child(&v[p]).add(&vj),
            None => vj,
        };
        v.push(vi);
    }
    v
}

/// The root frame's motion as the recursions take it: its spatial velocity and acceleration in
/// root coordinates, gravity included as an upward acceleration of the root (Featherstone §5.3).
#[derive(Clone, Copy, Debug)]
pub struct RootMotion<T: Real> {
    pub v: Motion<T>,
    pub a: Motion<T>,
}

impl<T: Real> RootMotion<T> {
    /// A fixed root under gravity along −z: v₀ = 0, a₀ = (0, 0, 0, 0, 0, g).
    pub fn fixed(gravity_m_s2: f64) -> Self {
        Self {
            v: Motion::zero(),
            a: Motion {
                w: Vector3::zeros(),
                v: Vector3::new(T::zero(), T::zero(), T::from_f64(gravity_m_s2)),
            },
        }
    }
}

/// RNEA (Featherstone Table 5.1) from a root moving with `root`, with external forces `f_ext`
/// on the bodies (body coordinates; none when `None`): the joint forces τᵢ = Sᵢᵀ fᵢ with
/// fᵢ = Iᵢ aᵢ + vᵢ ×* Iᵢ vᵢ − fᵢᵉˣᵗ + Σ children, and the total force the root's children
/// exert on it, Σ ⁰X*ᵢ fᵢ in root coordinates (what a floating base's own equation balances,
/// Featherstone §9.3).
pub fn rnea<T: Real>(
    tree: &Tree,
    xs: &[Transform<T>],
    root: &RootMotion<T>,
    qd: &[T],
    qdd: &[T],
    f_ext: Option<&[Force<T>]>,
) -> (PerBody<T>, Force<T>) {
    let n = tree.bodies.len();
    let mut v: PerBody<Motion<T>> = SmallVec::with_capacity(n);
    let mut a: PerBody<Motion<T>> = SmallVec::with_capacity(n);
    let mut f: PerBody<Force<T>> = SmallVec::with_capacity(n);
    for (i, b) in tree.bodies.iter().enumerate() {
        let s = subspace::<T>(b);
        let vj = s.scale(qd[i]);
        let (vp, ap) = match b.parent {
            Some(p) => (xs[i].motion_to_child(&v[p]), xs[i].motion_to_child(&a[p])),
            None => (
                xs[i].motion_to_child(&root.v),
                xs[i].motion_to_child(&root.a),
            ),
        };
        let vi = vp.add(&vj);
        let ai = ap.add(&s.scale(qdd[i])).add(&vi.cross_motion(&vj));
        let inertia = lift_inertia::<T>(&b.inertia);
        let mut fi = inertia.apply(&ai);
        fi.add_assign(&vi.cross_force(&inertia.apply(&vi)));
        if let Some(ext) = f_ext {
            fi.sub_assign(&ext[i]);
        }
        v.push(vi);
        a.push(ai);
        f.push(fi);
    }
    let mut tau: PerBody<T> = SmallVec::from_elem(T::zero(), n);
    let mut to_root = Force::zero();
    for i in (0..n).rev() {
        let b = &tree.bodies[i];
        tau[i] = subspace::<T>(b).dot(&f[i]);
        let fp = xs[i].force_to_parent(&f[i]);
        match b.parent {
            Some(p) => f[p].add_assign(&fp),
            None => to_root.add_assign(&fp),
        }
    }
    (tau, to_root)
}

/// RNEA (Featherstone Table 5.1): τ = H(q) q̈ + C(q, q̇) q̇ + g(q), with gravity as the base
/// accelerating upwards: a₀ = (0, 0, 0, 0, 0, g).
pub fn inverse_dynamics<T: Real>(
    tree: &Tree,
    xs: &[Transform<T>],
    qd: &[T],
    qdd: &[T],
    gravity_m_s2: f64,
) -> PerBody<T> {
    rnea(tree, xs, &RootMotion::fixed(gravity_m_s2), qd, qdd, None).0
}

/// A constant inertia in any scalar.
pub fn lift_inertia<T: Real>(i: &Inertia<f64>) -> Inertia<T> {
    Inertia {
        m: T::from_f64(i.m),
        h: lift3(&i.h),
        i: i.i.map(T::from_f64),
    }
}

/// The composite inertia Iᶜᵢ of the subtree at each body, in its body's coordinates
/// (Featherstone Table 6.2's first loop).
pub fn composite_inertias<T: Real>(tree: &Tree, xs: &[Transform<T>]) -> PerBody<Inertia<T>> {
    let mut ic: PerBody<Inertia<T>> = tree
        .bodies
        .iter()
        .map(|b| lift_inertia(&b.inertia))
        .collect();
    for i in (0..tree.bodies.len()).rev() {
        if let Some(p) = tree.bodies[i].parent {
            let moved = xs[i].inertia_to_parent(&ic[i]);
            ic[p].add_assign(&moved);
        }
    }
    ic
}

/// CRBA (Featherstone Table 6.2): H_ii = S_iᵀ Iᶜ_i S_i and H_ij = S_jᵀ ᵢX_jᵀ Iᶜ_i S_i up the
/// path from i to the root, with Iᶜ the composite inertia of the subtree at i.
pub fn mass_matrix<T: Real>(tree: &Tree, xs: &[Transform<T>]) -> Square<T> {
    let n = tree.bodies.len();
    let ic = composite_inertias(tree, xs);
    let mut h = Square::zeros(n);
    for i in 0..n {
        let mut f = ic[i].apply(&subspace(&tree.bodies[i]));
        h.set(i, i, subspace::<T>(&tree.bodies[i]).dot(&f));
        let mut j = i;
        while let Some(p) = tree.bodies[j].parent {
            f = xs[j].force_to_parent(&f);
            j = p;
            let hij = subspace::<T>(&tree.bodies[j]).dot(&f);
            h.set(i, j, hij);
            h.set(j, i, hij);
        }
    }
    h
}

/// The LDLᵀ factors of a symmetric positive-definite matrix (L unit lower triangular, stored
/// below the diagonal; D on it).
#[derive(Clone, Debug)]
pub struct Ldl<T> {
    f: Square<T>,
}

impl<T: Real> Ldl<T> {
    /// Factors `h`; `None` when a pivot is not positive (the matrix is not positive definite).
    pub fn factor(mut h: Square<T>) -> Option<Self> {
        let n = h.n;
        for j in 0..n {
            let mut d = h.at(j, j);
            for k in 0..j {
                d -= h.at(j, k) * h.at(j, k) * h.at(k, k);
            }
            // Not positive, or NaN.
            if d.re().partial_cmp(&0.0) != Some(std::cmp::Ordering::Greater) {
                return None;
            }
            h.set(j, j, d);
            for i in j + 1..n {
                let mut l = h.at(i, j);
                for k in 0..j {
                    l -= h.at(i, k) * h.at(j, k) * h.at(k, k);
                }
                h.set(i, j, l / d);
            }
        }
        Some(Self { f: h })
    }

    /// Solves H x = b in place.
    pub fn solve(&self, b: &mut [T]) {
        let (n, f) = (self.f.n, &self.f);
        for i in 0..n {
            for k in 0..i {
                let s = f.at(i, k) * b[k];
                b[i] -= s;
            }
        }
        for (i, bi) in b.iter_mut().enumerate() {
            *bi /= f.at(i, i);
        }
        for i in (0..n).rev() {
            for k in i + 1..n {
                let s = f.at(k, i) * b[k];
                b[i] -= s;
            }
        }
    }
}

/// q̈ = H⁻¹ (τ − C(q, q̇) q̇ − g(q)) for generalised forces `tau` on every joint; `None` when H
/// is not positive definite at q.
pub fn forward_dynamics<T: Real>(
    tree: &Tree,
    xs: &[Transform<T>],
    qd: &[T],
    tau: &[T],
    gravity_m_s2: f64,
) -> Option<(PerBody<T>, Ldl<T>)> {
    let zero: PerBody<T> = SmallVec::from_elem(T::zero(), qd.len());
    let bias = inverse_dynamics(tree, xs, qd, &zero, gravity_m_s2);
    let ldl = Ldl::factor(mass_matrix(tree, xs))?;
    let mut qdd: PerBody<T> = tau.iter().zip(&bias).map(|(t, c)| *t - *c).collect();
    ldl.solve(&mut qdd);
    Some((qdd, ldl))
}

/// Kinetic energy ½ q̇ᵀ H q̇ = Σ ½ v_iᵀ I_i v_i, J.
pub fn kinetic_energy<T: Real>(tree: &Tree, xs: &[Transform<T>], qd: &[T]) -> T {
    let v = velocities(tree, xs, qd);
    tree.bodies.iter().zip(&v).fold(T::zero(), |e, (b, vi)| {
        e + lift_inertia::<T>(&b.inertia).kinetic_energy(vi)
    })
}

/// Potential energy Σ m_i g z_i of the centres of mass (z up in the root frame), J.
pub fn potential_energy<T: Real>(tree: &Tree, xs: &[Transform<T>], gravity_m_s2: f64) -> T {
    let w = world_transforms(tree, xs);
    tree.bodies.iter().zip(&w).fold(T::zero(), |e, (b, wi)| {
        let h = lift3::<T>(&b.inertia.h);
        let first_moment_z = (wi.rot * h).z + wi.pos.z * T::from_f64(b.inertia.m);
        e + first_moment_z * T::from_f64(gravity_m_s2)
    })
}
