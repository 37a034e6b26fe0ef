//! Loop closures (the `<loop_closure>` URDF extension): a revolute joint holding a point of one
//! link on a point of another, added to the tree's dynamics as constraints with Lagrange
//! multipliers (Featherstone 2008, §8.1–8.3):
//!
//!   H q̈ + C = τ + Jᵀ λ,   J q̈ + J̇ q̇ = −2α J q̇ − α² Φ   (Baumgarte's stabilisation at rate α),
//!
//! solved as q̈ = q̈₀ + H⁻¹ Jᵀ λ with (J H⁻¹ Jᵀ) λ = −(J q̈₀ + J̇ q̇ + 2α J q̇ + α² Φ), where q̈₀ is
//! the unconstrained acceleration. The constraint velocity of one closure, in root coordinates,
//! is c = (v_a − v_b, P (ω_a − ω_b)) with P = 1 − a aᵀ the projection across its axis a; its
//! position error Φ = (p_a − p_b, a_b × a_a). Rows that add nothing at a configuration (the
//! normal of a planar mechanism, parallel axes) are dropped by a Gram–Schmidt pass on J, so that
//! J H⁻¹ Jᵀ is positive definite. J̇ q̇ is the derivative of c along q̇, taken exactly with a dual
//! number.

use nalgebra::Vector3;
use smallvec::SmallVec;

use super::dynamics::{transforms, velocities, world_transforms, Ldl, PerBody, Square};
use super::scalar::{Dual, Real};
use super::spatial::{lift3, Transform};
use super::tree::Tree;

/// One side of a closure: a point and an axis fixed in a body (`None`: the base), body frame.
#[derive(Clone, Debug, PartialEq)]
pub struct Anchor {
    pub body: Option<usize>,
    pub point: Vector3<f64>,
    pub axis: Vector3<f64>,
}

/// A loop-closing revolute joint between two anchors.
#[derive(Clone, Debug, PartialEq)]
pub struct Closure {
    pub name: String,
    pub a: Anchor,
    pub b: Anchor,
}

/// Constraint rows, six per closure, on the stack for up to four closures.
pub type Rows<T> = SmallVec<[T; 24]>;

/// An anchor's world point, axis, point velocity and angular velocity.
struct AnchorState<T: Real> {
    p: Vector3<T>,
    axis: Vector3<T>,
    v: Vector3<T>,
    w: Vector3<T>,
}

fn anchor_state<T: Real>(
    a: &Anchor,
    world: &[Transform<T>],
    vel: &[super::spatial::Motion<T>],
) -> AnchorState<T> {
    let point = lift3::<T>(&a.point);
    let axis = lift3::<T>(&a.axis);
    match a.body {
        Some(b) => {
            let (wt, v) = (&world[b], &vel[b]);
            AnchorState {
                p: wt.point_to_parent(&point),
                axis: wt.rot * axis,
                v: wt.rot * (v.v + v.w.cross(&point)),
                w: wt.rot * v.w,
            }
        }
        None => AnchorState {
            p: point,
            axis,
            v: Vector3::zeros(),
            w: Vector3::zeros(),
        },
    }
}

/// The constraint velocities c(q, q̇) and position errors Φ(q) of all closures.
pub fn constraint<T: Real>(
    tree: &Tree,
    closures: &[Closure],
    q: &[T],
    qd: &[T],
) -> (Rows<T>, Rows<T>) {
    let xs = transforms(tree, q);
    let world = world_transforms(tree, &xs);
    constraint_at(closures, &world, &velocities(tree, &xs, qd))
}

/// [`constraint`] from the bodies' world frames and velocities.
fn constraint_at<T: Real>(
    closures: &[Closure],
    world: &[Transform<T>],
    vel: &[super::spatial::Motion<T>],
) -> (Rows<T>, Rows<T>) {
    let (mut c, mut phi) = (Rows::new(), Rows::new());
    for k in closures {
        let (a, b) = (
            anchor_state(&k.a, world, vel),
            anchor_state(&k.b, world, vel),
        );
        let dw = a.w - b.w;
        let across = dw - a.axis * a.axis.dot(&dw);
        c.extend((a.v - b.v).iter().chain(across.iter()).copied());
        phi.extend(
            (a.p - b.p)
                .iter()
                .chain(b.axis.cross(&a.axis).iter())
                .copied(),
        );
    }
    (c, phi)
}

/// The closure whose two sides are farthest apart at coordinates `q`: (name, distance m).
pub fn largest_gap(tree: &Tree, closures: &[Closure], q: &[f64]) -> Option<(String, f64)> {
    let (_, phi) = constraint(tree, closures, q, &vec![0.0; q.len()]);
    closures
        .iter()
        .zip(phi.chunks(6))
        .map(|(k, p)| (k.name.clone(), Vector3::new(p[0], p[1], p[2]).norm()))
        .max_by(|a, b| a.1.total_cmp(&b.1))
}

/// Coordinates near `q` at which every closure is shut (Φ = 0), by Gauss–Newton with
/// minimum-norm steps q ← q − J⁺ Φ(q), J = ∂Φ/∂q by central differences (Nocedal & Wright 2006,
/// §10.3); `None` when it does not converge to |Φ|∞ < 1e-12 in 50 iterations (no assembly near q).
pub fn assemble(tree: &Tree, closures: &[Closure], q: &[f64]) -> Option<Vec<f64>> {
    let zeros = vec![0.0; q.len()];
    let phi = |q: &[f64]| -> nalgebra::DVector<f64> {
        nalgebra::DVector::from_column_slice(&constraint(tree, closures, q, &zeros).1)
    };
    let mut q = q.to_vec();
    for _ in 0..50 {
        let f = phi(&q);
        if f.amax() < 1e-12 {
            return Some(q);
        }
        let h = 1e-7;
        let mut j = nalgebra::DMatrix::zeros(f.len(), q.len());
        for c in 0..q.len() {
            let (mut up, mut down) = (q.clone(), q.clone());
            up[c] += h;
            down[c] -= h;
            j.set_column(c, &((phi(&up) - phi(&down)) / (2.0 * h)));
        }
        let step = j.svd(true, true).solve(&f, 1e-9).ok()?;
        q.iter_mut().zip(step.iter()).for_each(|(v, d)| *v -= d);
        if !q.iter().all(|v| v.is_finite()) {
            return None;
        }
    }
    None
}

/// The rows of J (value parts) that are independent, by modified Gram–Schmidt with a tolerance
/// relative to the largest row (1e-9: rows that vanish identically come out at rounding, 1e-16).
fn independent_rows(j: &[Rows<f64>], rows: usize) -> SmallVec<[usize; 24]> {
    let n = j.len();
    let row = |r: usize| -> SmallVec<[f64; 8]> { (0..n).map(|k| j[k][r]).collect() };
    let scale = (0..rows)
        .map(|r| row(r).iter().map(|v| v * v).sum::<f64>().sqrt())
        .fold(0.0, f64::max);
    let mut basis: SmallVec<[SmallVec<[f64; 8]>; 24]> = SmallVec::new();
    let mut keep = SmallVec::new();
    for r in 0..rows {
        let mut v = row(r);
        for b in &basis {
            let d: f64 = v.iter().zip(b.iter()).map(|(x, y)| x * y).sum();
            v.iter_mut().zip(b.iter()).for_each(|(x, y)| *x -= d * y);
        }
        let norm = v.iter().map(|x| x * x).sum::<f64>().sqrt();
        if norm > 1e-9 * scale.max(f64::MIN_POSITIVE) {
            v.iter_mut().for_each(|x| *x /= norm);
            basis.push(v);
            keep.push(r);
        }
    }
    keep
}

/// Corrects the unconstrained acceleration `qdd` (from H, factored in `h`) for the closures.
pub fn constrain<T: Real>(
    tree: &Tree,
    closures: &[Closure],
    q: &[T],
    qd: &[T],
    h: &Ldl<T>,
    baumgarte_per_s: f64,
    qdd: &mut [T],
) -> Option<()> {
    let n = q.len();
    // Column k of J is c(q, e_k) (c is linear in q̇), from one set of frames.
    let xs = transforms(tree, q);
    let world = world_transforms(tree, &xs);
    let cols: SmallVec<[Rows<T>; 8]> = (0..n)
        .map(|k| {
            let e: PerBody<T> = (0..n)
                .map(|i| if i == k { T::one() } else { T::zero() })
                .collect();
            constraint_at(closures, &world, &velocities(tree, &xs, &e)).0
        })
        .collect();
    let values: SmallVec<[Rows<f64>; 8]> = cols
        .iter()
        .map(|c| c.iter().map(|v| v.re()).collect())
        .collect();
    let keep = independent_rows(&values, 6 * closures.len());
    // J̇ q̇ = d/dt c(q(t), q̇) at fixed q̇: c at q + ε q̇, its ε part.
    let qe: PerBody<Dual<T>> = q.iter().zip(qd).map(|(a, b)| Dual::new(*a, *b)).collect();
    let qde: PerBody<Dual<T>> = qd.iter().map(|v| Dual::constant(*v)).collect();
    let (ce, phie) = constraint(tree, closures, &qe, &qde);
    let alpha = T::from_f64(baumgarte_per_s);
    let two = T::from_f64(2.0);
    // Y = H⁻¹ Jᵀ column by column, then A = J Y and the right-hand side.
    let r = keep.len();
    let mut y: SmallVec<[PerBody<T>; 24]> = SmallVec::new();
    for &row in &keep {
        let mut col: PerBody<T> = (0..n).map(|k| cols[k][row]).collect();
        h.solve(&mut col);
        y.push(col);
    }
    let mut a = Square::zeros(r);
    let mut rhs: SmallVec<[T; 24]> = SmallVec::new();
    for (i, &row) in keep.iter().enumerate() {
        for (j, yj) in y.iter().enumerate() {
            let v = (0..n).fold(T::zero(), |s, k| s + cols[k][row] * yj[k]);
            a.set(i, j, v);
        }
        let jqdd = (0..n).fold(T::zero(), |s, k| s + cols[k][row] * qdd[k]);
        let (c, phi) = (ce[row].re, phie[row].re);
        rhs.push(-(jqdd + ce[row].eps + two * alpha * c + alpha * alpha * phi));
    }
    Ldl::factor(a)?.solve(&mut rhs);
    for (yj, lambda) in y.iter().zip(&rhs) {
        for k in 0..n {
            qdd[k] += yj[k] * *lambda;
        }
    }
    Some(())
}
