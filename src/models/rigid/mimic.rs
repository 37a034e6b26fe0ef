//! `<mimic>` joints as reduced coordinates.
//!
//! A mimic joint follows another, q_m = k · q_s + c (the URDF's `multiplier` and `offset`;
//! a chain of mimics resolves to the joint at its end). The tree's coordinates are then
//! q = G q_r + q_c, with q_r the independent joints, G the n × r matrix with a 1 (or k) in each
//! row, and the equations of motion projected on the independent coordinates (Kane's method;
//! Featherstone, *Rigid Body Dynamics Algorithms*, §3.2, eq. 3.8 with a constant G):
//!
//! Gᵀ H(q) G q̈_r = Gᵀ (τ − C(q, q̇)),   q̇ = G q̇_r,   q̈ = G q̈_r,
//!
//! where τ holds every joint's damping, friction and external force and C is the bias of the
//! recursive Newton–Euler pass. The mimic joint's effort is not an input: the coupling carries it.

use super::dynamics::{PerBody, Square};
use super::scalar::Real;
use super::tree::Tree;
use crate::error::{Error, Result};
use crate::robot::RobotDescription;

/// How each tree body's coordinate follows the independent ones.
#[derive(Clone, Debug)]
pub struct Coupling {
    /// Per tree body: (independent coordinate, multiplier k, offset c) with q = k q_r + c.
    pub of_body: Vec<(usize, f64, f64)>,
    /// The tree body of each independent coordinate, in tree order.
    pub independent: Vec<usize>,
}

impl Coupling {
    /// The coupling of `desc`'s mimic joints on `tree`, or `None` when it has none. A mimic
    /// that names a joint the tree does not move, or a cycle of mimics, is a located error.
    pub fn of(desc: &RobotDescription, tree: &Tree) -> Result<Option<Self>> {
        let index = |name: &str| tree.bodies.iter().position(|b| b.name == name);
        // Per body: the body it mimics directly, with (k, c).
        let mut direct: Vec<Option<(usize, f64, f64)>> = vec![None; tree.bodies.len()];
        for (i, b) in tree.bodies.iter().enumerate() {
            let Some(m) = desc.joint(&b.name).and_then(|j| j.mimic.as_ref()) else {
                continue;
            };
            let source = index(&m.joint).ok_or_else(|| {
                Error::input(
                    desc.joint_location(&b.name),
                    format!(
                        "joint `{}` mimics `{}`, which is not a moving joint of the tree",
                        b.name, m.joint
                    ),
                    "name a revolute, continuous or prismatic joint in <mimic joint=\"…\">",
                )
            })?;
            direct[i] = Some((source, m.multiplier.unwrap_or(1.0), m.offset.unwrap_or(0.0)));
        }
        if direct.iter().all(Option::is_none) {
            return Ok(None);
        }
        let independent: Vec<usize> = (0..tree.bodies.len())
            .filter(|i| direct[*i].is_none())
            .collect();
        let mut of_body = Vec::with_capacity(tree.bodies.len());
        for i in 0..tree.bodies.len() {
            let (mut at, mut k, mut c) = (i, 1.0, 0.0);
            let mut hops = 0;
            // q_i = k q_at + c, followed to an independent joint.
            while let Some((s, ks, cs)) = direct[at] {
                (at, k, c) = (s, k * ks, k * cs + c);
                hops += 1;
                if hops > tree.bodies.len() {
                    return Err(Error::input(
                        desc.joint_location(&tree.bodies[i].name),
                        format!(
                            "the <mimic> of joint `{}` is part of a cycle of mimics",
                            tree.bodies[i].name
                        ),
                        "let every chain of <mimic> joints end at a joint without one",
                    ));
                }
            }
            let r = independent
                .iter()
                .position(|b| *b == at)
                .expect("independent");
            of_body.push((r, k, c));
        }
        Ok(Some(Self {
            of_body,
            independent,
        }))
    }

    /// The number of independent coordinates.
    pub fn dof(&self) -> usize {
        self.independent.len()
    }

    /// The tree's positions and rates from the independent ones: q = G q_r + q_c, q̇ = G q̇_r.
    pub fn expand<T: Real>(&self, qr: &[T], qdr: &[T]) -> (PerBody<T>, PerBody<T>) {
        let q = self
            .of_body
            .iter()
            .map(|&(r, k, c)| qr[r] * T::from_f64(k) + T::from_f64(c))
            .collect();
        let qd = self
            .of_body
            .iter()
            .map(|&(r, k, _)| qdr[r] * T::from_f64(k))
            .collect();
        (q, qd)
    }

    /// Gᵀ f for a force on every tree body.
    pub fn reduce_force<T: Real>(&self, f: &[T]) -> PerBody<T> {
        let mut out: PerBody<T> = (0..self.dof()).map(|_| T::zero()).collect();
        for (&(r, k, _), fi) in self.of_body.iter().zip(f) {
            out[r] += *fi * T::from_f64(k);
        }
        out
    }

    /// Gᵀ H G.
    pub fn reduce_mass<T: Real>(&self, h: &Square<T>) -> Square<T> {
        let mut out = Square::zeros(self.dof());
        for (i, &(ri, ki, _)) in self.of_body.iter().enumerate() {
            for (j, &(rj, kj, _)) in self.of_body.iter().enumerate() {
                let v = out.at(ri, rj) + h.at(i, j) * T::from_f64(ki * kj);
                out.set(ri, rj, v);
            }
        }
        out
    }
}
