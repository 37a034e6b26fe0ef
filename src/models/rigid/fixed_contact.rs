//! The floor's contact on a fixed-base twin ([`RigidModel::contact`]): the law of
//! [`super::contact`] at the moving links' collision shapes, its normal forces as joint torques
//! τ = Σ Jᵢᵀ fᵢ in the vector field, its friction as impulses after each substep. A shape on a
//! link fixed to the world touches nothing that moves and is left out.

use nalgebra::{DMatrix, DVector, Vector3};
use smallvec::SmallVec;

use super::contact::{GroundContact, Touch};
use super::dynamics::{mass_matrix, transforms, velocities, world_transforms, Ldl, PerBody};
use super::scalar::Real;
use super::spatial::{Force, Motion, Transform};
use super::RigidModel;

impl RigidModel {
    /// The points touching the floor at joint positions `q` (transforms `xs`) and rates `qd`,
    /// and the normal forces on each body (body coordinates).
    fn floor_touches<T: Real>(
        &self,
        contact: &GroundContact,
        xs: &[Transform<T>],
        qd: &[T],
    ) -> (Vec<Touch<T>>, PerBody<Force<T>>) {
        let frames = world_transforms(&self.tree, xs);
        let v = velocities(&self.tree, xs, qd);
        let frame_of = |body: Option<usize>| match body {
            Some(b) => (frames[b], v[b]),
            None => (Transform::identity(), Motion::zero()),
        };
        let touches: Vec<Touch<T>> = contact
            .touches(frame_of)
            .into_iter()
            .filter(|t| t.body.is_some())
            .collect();
        let mut f_ext: PerBody<Force<T>> = SmallVec::from_elem(Force::zero(), xs.len());
        for t in &touches {
            if let Some(b) = t.body {
                f_ext[b].add_assign(&GroundContact::spatial_force(&frames[b], t));
            }
        }
        (touches, f_ext)
    }

    /// The floor's normal forces on each body (body coordinates), zero where nothing touches
    /// (what the articulated-body algorithm takes as external forces).
    pub(super) fn floor_forces<T: Real>(&self, xs: &[Transform<T>], qd: &[T]) -> PerBody<Force<T>> {
        match &self.contact {
            None => SmallVec::from_elem(Force::zero(), xs.len()),
            Some(contact) => self.floor_touches(contact, xs, qd).1,
        }
    }

    /// The world velocity of body points as a linear map of the joint rates: three rows (x, y,
    /// z) per point, one column per joint.
    fn floor_jacobian(
        &self,
        xs: &[Transform<f64>],
        points: &[(usize, Vector3<f64>)],
    ) -> DMatrix<f64> {
        let n = xs.len();
        let frames = world_transforms(&self.tree, xs);
        let mut j = DMatrix::zeros(3 * points.len(), n);
        let mut unit = vec![0.0; n];
        for k in 0..n {
            unit[k] = 1.0;
            let v = velocities(&self.tree, xs, &unit);
            for (c, (b, p)) in points.iter().enumerate() {
                let pv = frames[*b].rot * (v[*b].v + v[*b].w.cross(p));
                for r in 0..3 {
                    j[(3 * c + r, k)] = pv[r];
                }
            }
            unit[k] = 0.0;
        }
        j
    }

    /// The floor's fastest contact rate at the posture of `x` (1/s; 0 without a floor):
    /// [`super::contact::fastest_rate`] over the moving links' shapes.
    pub(super) fn floor_rate(&self, x: &DVector<f64>) -> f64 {
        let Some(contact) = &self.contact else {
            return 0.0;
        };
        let q: Vec<f64> = x.iter().step_by(2).copied().collect();
        let xs = transforms(&self.tree, &q);
        let points: Vec<(usize, Vector3<f64>)> = contact
            .elements
            .iter()
            .filter_map(|e| e.body.map(|b| (b, e.bound.0)))
            .collect();
        let j = self.floor_jacobian(&xs, &points);
        let Some(ldl) = Ldl::factor(mass_matrix(&self.tree, &xs)) else {
            return 0.0;
        };
        let rows: Vec<Vec<f64>> = (0..points.len())
            .map(|e| j.row(3 * e + 2).iter().copied().collect())
            .collect();
        super::contact::fastest_rate(&contact.law, &rows, |y| ldl.solve(y))
    }

    /// The floor's Coulomb friction over a substep of `h_s` ([`super::contact::coulomb_impulses`]),
    /// the positions moved by ½ h of the rates' change.
    pub(super) fn apply_floor_friction(
        &self,
        x: &mut DVector<f64>,
        h_s: f64,
        impulses: Option<&mut [f64]>,
    ) {
        let Some(contact) = &self.contact else {
            return;
        };
        let mu = contact.law.friction;
        let n = self.tree.bodies.len();
        let q: Vec<f64> = x.iter().step_by(2).copied().collect();
        let qd: Vec<f64> = x.iter().skip(1).step_by(2).copied().collect();
        let xs = transforms(&self.tree, &q);
        let (touches, _) = self.floor_touches(contact, &xs, &qd);
        if touches.is_empty() || mu <= 0.0 {
            return;
        }
        let points: Vec<(usize, Vector3<f64>)> = touches
            .iter()
            .filter_map(|t| t.body.map(|b| (b, t.point)))
            .collect();
        let j3 = self.floor_jacobian(&xs, &points);
        let j = DMatrix::from_fn(2 * points.len(), n, |r, k| j3[(3 * (r / 2) + r % 2, k)]);
        let Some(ldl) = Ldl::factor(mass_matrix(&self.tree, &xs)) else {
            return;
        };
        let bounds: Vec<f64> = touches.iter().map(|t| mu * t.normal * h_s).collect();
        let mut v = DVector::from_vec(qd.clone());
        let p = super::contact::coulomb_impulses(&j, |y| ldl.solve(y), &bounds, &mut v);
        if let Some(out) = impulses {
            let elements: Vec<usize> = touches.iter().map(|t| t.element).collect();
            super::contact::add_impulses(contact, &elements, &p, out);
        }
        for i in 0..n {
            x[2 * i] += 0.5 * h_s * (v[i] - qd[i]);
            x[2 * i + 1] = v[i];
        }
    }

    /// Each touching point's normal force, for drawing.
    pub(super) fn floor_arrows(&self, x: &DVector<f64>) -> Vec<([f32; 3], [f32; 3])> {
        let Some(contact) = &self.contact else {
            return Vec::new();
        };
        let q: Vec<f64> = x.iter().step_by(2).copied().collect();
        let qd: Vec<f64> = x.iter().skip(1).step_by(2).copied().collect();
        let xs = transforms(&self.tree, &q);
        let frames = world_transforms(&self.tree, &xs);
        let (touches, _) = self.floor_touches(contact, &xs, &qd);
        touches
            .iter()
            .filter_map(|t| t.body.map(|b| super::contact::arrow(&frames[b], t)))
            .collect()
    }

    /// The floor's normal force on each link that can touch it at state `x`, N.
    pub(super) fn floor_signals(&self, x: &DVector<f64>) -> Vec<(String, f64)> {
        let Some(contact) = &self.contact else {
            return Vec::new();
        };
        let q: Vec<f64> = x.iter().step_by(2).copied().collect();
        let qd: Vec<f64> = x.iter().skip(1).step_by(2).copied().collect();
        let xs = transforms(&self.tree, &q);
        let (touches, _) = self.floor_touches(contact, &xs, &qd);
        contact
            .links()
            .into_iter()
            .map(|link| {
                let f: f64 = touches
                    .iter()
                    .filter(|t| contact.elements[t.element].link == link)
                    .map(|t| t.normal)
                    .sum();
                (format!("{link}_normal_n"), f)
            })
            .collect()
    }
}
