//! The 3-RRR planar parallel robot of Salas et al. 2019 as a constrained Lagrangian system in
//! r = [q₁, q₂, q₃, β₁, β₂, β₃, x_p, y_p, φ] (absolute proximal and distal angles, platform pose).
//!
//! T = Σᵢ ½ s₁ q̇ᵢ² + ½ s₂ β̇ᵢ² + kᵢ cos(qᵢ − βᵢ) q̇ᵢ β̇ᵢ + ½ m_p (ẋ_p² + ẏ_p²) + ½ I_p φ̇², with
//! s₁ = m₁ l_c1² + m₂ l₁² + I₁, s₂ = m₂ l_c2² + I₂, k = m₂ l₁ l_c2; no potential (horizontal plane).
//! Closure of leg i: Φᵢ = Aᵢ + l₁ e(qᵢ) + l₂ e(βᵢ) − P + ρ e(φ + αᵢ) = 0 (vertex Bᵢ = P − ρ e(φ + αᵢ)).
//! Lagrange's equations with multipliers, derived here (the printed signs are not reliable):
//! M r̈ + h = τ + Dᵀλ, D = ∂Φ/∂r, with h_qᵢ = kᵢ sin(qᵢ − βᵢ) β̇ᵢ², h_βᵢ = −kᵢ sin(qᵢ − βᵢ) q̇ᵢ²;
//! the multipliers come from D r̈ = −Ḋṙ − 2a Dṙ − a² Φ (Baumgarte's stabilisation at rate a).
//! Every number is read from the URDF and its `<loop_closure>` elements.
//!
//! Reference: Salas, F. G., Orrante-Sakanassi, J., Juarez-del-Toro, R. and Parada, R. P., "A stable
//! proportional–proportional integral tracking controller with self-organizing fuzzy-tuned gains
//! for parallel robots", International Journal of Advanced Robotic Systems, January–February 2019,
//! 1–16, doi:10.1177/1729881418819956.

use std::collections::HashMap;

use nalgebra::{DMatrix, DVector, Vector2};

use super::{InputVar, Layout, Model, Quantity, StateVar};
use crate::error::{Error, Result};
use crate::robot::RobotDescription;

/// One leg: its base, link lengths, inertia sums and the platform vertex it holds.
#[derive(Clone, Debug, PartialEq)]
pub struct Leg {
    pub base: Vector2<f64>,
    pub l1: f64,
    pub l2: f64,
    pub s1: f64,
    pub s2: f64,
    pub k: f64,
    /// Vertex i at P − ρ e(φ + α): centre-to-vertex distance and angle.
    pub rho: f64,
    pub alpha: f64,
}

#[derive(Clone, Debug)]
pub struct ThreeRrr {
    pub legs: [Leg; 3],
    pub platform_mass: f64,
    pub platform_inertia: f64,
    /// Baumgarte rate a (1/s) of the constraint stabilisation.
    pub baumgarte: f64,
    /// The platform pose [x_p, y_p, φ] the model starts from (its default state).
    pub home: [f64; 3],
    /// The platform's centre of mass in its link frame (the URDF's inertial origin), m.
    pub platform_centre: nalgebra::Vector3<f64>,
    layout: Layout,
}

fn e(a: f64) -> Vector2<f64> {
    Vector2::new(a.cos(), a.sin())
}

fn e_perp(a: f64) -> Vector2<f64> {
    Vector2::new(-a.sin(), a.cos())
}

impl ThreeRrr {
    /// Reads the legs from the URDF: joints `base_i` (on the root), `elbow_i`, `platform_1`
    /// (leg 1's distal link to the platform) and the loop closures `platform_2`, `platform_3`.
    pub fn from_urdf(desc: &RobotDescription, home: [f64; 3], baumgarte: f64) -> Result<Self> {
        let model = Self::build(desc, home, baumgarte)?;
        if !model.reaches(home) {
            return Err(Error::input(
                desc.locate("<robot"),
                format!("the home pose {home:?} is out of reach of the legs"),
                "give a platform pose inside the workspace",
            ));
        }
        Ok(model)
    }

    /// The model from the URDF with `home` as its starting pose, not checked reachable (a
    /// scenario checks that at its own `platform_pose` key).
    pub fn build(desc: &RobotDescription, home: [f64; 3], baumgarte: f64) -> Result<Self> {
        let closures = desc.loop_closures()?;
        let joint = |name: &str| {
            desc.joint(name).ok_or_else(|| {
                Error::input(
                    desc.locate("<robot"),
                    format!("the 3-RRR model needs a joint `{name}`"),
                    "name the joints base_i, elbow_i (i = 1, 2, 3) and platform_1, the loop closures platform_2 and platform_3",
                )
            })
        };
        let inertial = |link: &str| -> Result<(f64, [f64; 3], f64)> {
            let i = &desc.require_link(link)?.inertial;
            Ok((i.mass.value, i.origin.xyz.0, i.inertia.izz))
        };
        let platform = joint("platform_1")?.child.link.clone();
        let (mp, pc, ip) = inertial(&platform)?;
        let centre = Vector2::new(pc[0], pc[1]);
        let mut legs = Vec::new();
        for i in 1..=3 {
            let base = joint(&format!("base_{i}"))?;
            let elbow = joint(&format!("elbow_{i}"))?;
            let (m1, c1, i1) = inertial(&base.child.link)?;
            let (m2, c2, i2) = inertial(&elbow.child.link)?;
            let l1 = elbow.origin.xyz.0[0];
            let (l2, vertex) = if i == 1 {
                (joint("platform_1")?.origin.xyz.0[0], Vector2::zeros())
            } else {
                let c = closures
                    .iter()
                    .find(|c| c.name == format!("platform_{i}"))
                    .ok_or_else(|| {
                        Error::input(
                            desc.locate("<robot"),
                            format!("the 3-RRR model needs the loop closure `platform_{i}`"),
                            "add <loop_closure name=\"platform_i\"> from distal_i to the platform",
                        )
                    })?;
                (c.parent_xyz.x, Vector2::new(c.child_xyz.x, c.child_xyz.y))
            };
            let off = centre - vertex;
            legs.push(Leg {
                base: Vector2::new(base.origin.xyz.0[0], base.origin.xyz.0[1]),
                l1,
                l2,
                s1: m1 * c1[0] * c1[0] + m2 * l1 * l1 + i1,
                s2: m2 * c2[0] * c2[0] + i2,
                k: m2 * l1 * c2[0],
                rho: off.norm(),
                alpha: off.y.atan2(off.x),
            });
        }
        let limit = |i: usize| {
            desc.joint(&format!("base_{i}"))
                .map_or(f64::INFINITY, |j| j.limit.effort)
        };
        let mut states = Vec::new();
        // q are URDF joint coordinates; β and the platform pose are not (Internal).
        let internal = Quantity::Internal;
        for (kind, q) in [(Quantity::Position, ""), (Quantity::Velocity, "_dot")] {
            for i in 1..=3 {
                states.push(StateVar::new(
                    &format!("q{i}{q}"),
                    &format!("base_{i}"),
                    kind,
                    if q.is_empty() { "rad" } else { "rad/s" },
                ));
            }
            for i in 1..=3 {
                states.push(StateVar::new(
                    &format!("beta{i}{q}"),
                    &format!("elbow_{i}"),
                    internal,
                    if q.is_empty() { "rad" } else { "rad/s" },
                ));
            }
            let (m, ms) = if q.is_empty() {
                ("m", "rad")
            } else {
                ("m/s", "rad/s")
            };
            states.push(StateVar::new(&format!("x_p{q}"), "platform_1", internal, m));
            states.push(StateVar::new(&format!("y_p{q}"), "platform_1", internal, m));
            states.push(StateVar::new(
                &format!("phi{q}"),
                "platform_1",
                internal,
                ms,
            ));
        }
        let inputs = (1..=3)
            .map(|i| InputVar {
                name: format!("tau{i}"),
                joints: vec![format!("base_{i}")],
                unit: "N·m",
                limit: limit(i),
                thruster: None,
            })
            .collect();
        let model = Self {
            legs: legs.try_into().expect("three legs"),
            platform_mass: mp,
            platform_inertia: ip,
            baumgarte,
            home,
            platform_centre: nalgebra::Vector3::new(pc[0], pc[1], pc[2]),
            layout: Layout { states, inputs },
        };
        Ok(model)
    }

    /// Whether the legs reach the platform pose [x_p, y_p, φ] (finite, inside the workspace).
    pub fn reaches(&self, pose: [f64; 3]) -> bool {
        pose.iter().all(|v| v.is_finite()) && self.inverse_kinematics(pose).is_some()
    }

    /// The inverse kinematics (eqs. (40)–(48)) of the pose [x_p, y_p, φ] on the elbow branch
    /// qᵢ = atan2(Bᵢ − Aᵢ) + acos(dᵢ / 2l): (q, β), or None out of reach.
    pub fn inverse_kinematics(&self, pose: [f64; 3]) -> Option<([f64; 3], [f64; 3])> {
        let p = Vector2::new(pose[0], pose[1]);
        let (mut q, mut b) = ([0.0; 3], [0.0; 3]);
        for (i, leg) in self.legs.iter().enumerate() {
            let vertex = p - e(pose[2] + leg.alpha) * leg.rho;
            let d = vertex - leg.base;
            let n = d.norm();
            // Law of cosines for unequal links; acos(d / 2l) when l₁ = l₂.
            let c = (leg.l1 * leg.l1 + n * n - leg.l2 * leg.l2) / (2.0 * leg.l1 * n);
            if !(-1.0..=1.0).contains(&c) {
                return None;
            }
            q[i] = d.y.atan2(d.x) + c.acos();
            let elbow = leg.base + e(q[i]) * leg.l1;
            let w = vertex - elbow;
            b[i] = w.y.atan2(w.x);
        }
        Some((q, b))
    }

    /// The constraint Φ(r) (6) and its Jacobian D (6 × 9).
    pub fn constraints(&self, r: &[f64]) -> (DVector<f64>, DMatrix<f64>) {
        let mut phi = DVector::zeros(6);
        let mut d = DMatrix::zeros(6, 9);
        let p = Vector2::new(r[6], r[7]);
        for (i, leg) in self.legs.iter().enumerate() {
            let (q, b, a) = (r[i], r[3 + i], r[8] + leg.alpha);
            let v = leg.base + e(q) * leg.l1 + e(b) * leg.l2 - p + e(a) * leg.rho;
            phi.rows_mut(2 * i, 2).copy_from(&v);
            d.view_mut((2 * i, i), (2, 1))
                .copy_from(&(e_perp(q) * leg.l1));
            d.view_mut((2 * i, 3 + i), (2, 1))
                .copy_from(&(e_perp(b) * leg.l2));
            d[(2 * i, 6)] = -1.0;
            d[(2 * i + 1, 7)] = -1.0;
            d.view_mut((2 * i, 8), (2, 1))
                .copy_from(&(e_perp(a) * leg.rho));
        }
        (phi, d)
    }

    /// The mass matrix M(r) (9 × 9).
    pub fn mass_matrix(&self, r: &[f64]) -> DMatrix<f64> {
        let mut m = DMatrix::zeros(9, 9);
        for (i, leg) in self.legs.iter().enumerate() {
            m[(i, i)] = leg.s1;
            m[(3 + i, 3 + i)] = leg.s2;
            let c = leg.k * (r[i] - r[3 + i]).cos();
            m[(i, 3 + i)] = c;
            m[(3 + i, i)] = c;
        }
        m[(6, 6)] = self.platform_mass;
        m[(7, 7)] = self.platform_mass;
        m[(8, 8)] = self.platform_inertia;
        m
    }

    /// Kinetic energy ½ ṙᵀ M ṙ, J.
    pub fn kinetic_energy(&self, z: &DVector<f64>) -> f64 {
        let (r, rd) = (z.rows(0, 9), z.rows(9, 9));
        0.5 * (rd.transpose() * self.mass_matrix(r.as_slice()) * rd)[0]
    }

    /// ṙ = R(r) q̇: the passive rates that keep the closures, [β̇; ẋ] = −[D_β D_x]⁻¹ D_q q̇, and
    /// J_x (3 × 3) of the platform rates ẋ = J_x q̇ (None at a singularity).
    pub fn velocity_map(&self, r: &[f64]) -> Option<(DMatrix<f64>, DMatrix<f64>)> {
        let (_, d) = self.constraints(r);
        let dq = d.columns(0, 3).into_owned();
        let dp = d.columns(3, 6).into_owned();
        let passive = -(dp.lu().solve(&dq)?);
        let mut map = DMatrix::zeros(9, 3);
        map.view_mut((0, 0), (3, 3))
            .copy_from(&DMatrix::identity(3, 3));
        map.view_mut((3, 0), (6, 3)).copy_from(&passive);
        Some((map.clone(), map.rows(6, 3).into_owned()))
    }

    /// The reciprocal condition number σ_min/σ_max of J_x at the pose (0 at a singularity).
    pub fn reciprocal_condition(&self, pose: [f64; 3]) -> Option<f64> {
        let (q, b) = self.inverse_kinematics(pose)?;
        let r: Vec<f64> = q.iter().chain(&b).chain(&pose).copied().collect();
        let (_, jx) = self.velocity_map(&r)?;
        let s = jx.svd(false, false).singular_values;
        Some(s.min() / s.max())
    }

    /// The URDF tree's joint coordinates [base_1, elbow_1, platform_1, base_2, elbow_2, base_3,
    /// elbow_3] (depth-first, the generic model's order) of the absolute coordinates
    /// r = [q₁, q₂, q₃, β₁, β₂, β₃, x_p, y_p, φ]: qᵢ, βᵢ − qᵢ, φ − β₁. Linear, so it maps rates
    /// and accelerations alike.
    pub fn tree_coordinates(r: &[f64]) -> [f64; 7] {
        [
            r[0],
            r[3] - r[0],
            r[8] - r[3],
            r[1],
            r[4] - r[1],
            r[2],
            r[5] - r[2],
        ]
    }

    /// The state at a pose with actuated rates q̇ (passive rates from the closures).
    pub fn state_at(&self, pose: [f64; 3], qd: [f64; 3]) -> Option<DVector<f64>> {
        let (q, b) = self.inverse_kinematics(pose)?;
        let r: Vec<f64> = q.iter().chain(&b).chain(&pose).copied().collect();
        let (map, _) = self.velocity_map(&r)?;
        let rd = map * DVector::from_column_slice(&qd);
        Some(DVector::from_iterator(
            18,
            r.iter().copied().chain(rd.iter().copied()),
        ))
    }
}

/// The desired trajectory of Salas et al. 2019 (section "Desired trajectory"):
/// x_d = x_c + a_x cos ωt, y_d = y_c + a_y sin ωt, φ constant.
#[derive(Clone, Copy, Debug, PartialEq, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Ellipse {
    pub center_m: [f64; 2],
    pub amplitude_m: [f64; 2],
    pub period_s: f64,
    pub phi_rad: f64,
}

impl Ellipse {
    /// The pose and its rate at time t.
    pub fn at(&self, t: f64) -> ([f64; 3], [f64; 3]) {
        let w = std::f64::consts::TAU / self.period_s;
        let (s, c) = (w * t).sin_cos();
        (
            [
                self.center_m[0] + self.amplitude_m[0] * c,
                self.center_m[1] + self.amplitude_m[1] * s,
                self.phi_rad,
            ],
            [
                -self.amplitude_m[0] * w * s,
                self.amplitude_m[1] * w * c,
                0.0,
            ],
        )
    }
}

impl ThreeRrr {
    /// The joint trajectory of a platform trajectory: q_d by the inverse kinematics, q̇_d =
    /// J_x⁻¹ ẋ_d (None where the pose is out of reach or singular).
    pub fn joint_reference(&self, pose: [f64; 3], rate: [f64; 3]) -> Option<([f64; 3], [f64; 3])> {
        let (q, b) = self.inverse_kinematics(pose)?;
        let r: Vec<f64> = q.iter().chain(&b).chain(&pose).copied().collect();
        let (_, jx) = self.velocity_map(&r)?;
        let qd = jx.lu().solve(&DVector::from_column_slice(&rate))?;
        Some((q, [qd[0], qd[1], qd[2]]))
    }
}

impl Model for ThreeRrr {
    fn layout(&self) -> &Layout {
        &self.layout
    }

    fn derivative_forced(&self, z: &DVector<f64>, u: &DVector<f64>, q: &[f64]) -> DVector<f64> {
        let r: Vec<f64> = z.rows(0, 9).iter().copied().collect();
        let rd = z.rows(9, 9).into_owned();
        let m = self.mass_matrix(&r);
        let (phi, d) = self.constraints(&r);
        let mut rhs = DVector::zeros(15);
        for (i, leg) in self.legs.iter().enumerate() {
            let s = (r[i] - r[3 + i]).sin();
            rhs[i] = u[i] + q[i] - leg.k * s * rd[3 + i] * rd[3 + i];
            rhs[3 + i] = leg.k * s * rd[i] * rd[i];
            let a = r[8] + leg.alpha;
            let ddr = -e(r[i]) * (leg.l1 * rd[i] * rd[i])
                - e(r[3 + i]) * (leg.l2 * rd[3 + i] * rd[3 + i])
                - e(a) * (leg.rho * rd[8] * rd[8]);
            rhs.rows_mut(9 + 2 * i, 2).copy_from(&(-ddr));
        }
        let a = self.baumgarte;
        let stab = &d * &rd * (2.0 * a) + &phi * (a * a);
        let mut tail = rhs.rows(9, 6).into_owned();
        tail -= stab;
        rhs.rows_mut(9, 6).copy_from(&tail);
        let mut kkt = DMatrix::zeros(15, 15);
        kkt.view_mut((0, 0), (9, 9)).copy_from(&m);
        kkt.view_mut((0, 9), (9, 6)).copy_from(&(-d.transpose()));
        kkt.view_mut((9, 0), (6, 9)).copy_from(&d);
        let sol = kkt
            .lu()
            .solve(&rhs)
            .unwrap_or_else(|| DVector::from_element(15, f64::NAN));
        let mut out = DVector::zeros(18);
        out.rows_mut(0, 9).copy_from(&rd);
        out.rows_mut(9, 9).copy_from(&sol.rows(0, 9));
        out
    }

    fn default_state(&self) -> DVector<f64> {
        self.state_at(self.home, [0.0; 3])
            .expect("the home pose was checked reachable")
    }

    fn joint_position_states(&self) -> Option<Vec<(String, usize)>> {
        None
    }

    /// The URDF joint angles of the tree: base qᵢ, elbow βᵢ − qᵢ, platform φ − β₁.
    fn joint_positions(&self, z: &DVector<f64>) -> HashMap<String, f64> {
        let mut out = HashMap::new();
        for i in 0..3 {
            out.insert(format!("base_{}", i + 1), z[i]);
            out.insert(format!("elbow_{}", i + 1), z[3 + i] - z[i]);
        }
        out.insert("platform_1".into(), z[8] - z[3]);
        out
    }

    /// The largest constraint residual |Φ| (m) and the kinetic energy (J).
    fn signals(&self, z: &DVector<f64>) -> Vec<(String, f64)> {
        let r: Vec<f64> = z.rows(0, 9).iter().copied().collect();
        let (phi, _) = self.constraints(&r);
        vec![
            ("constraint_residual".into(), phi.amax()),
            ("kinetic_energy".into(), self.kinetic_energy(z)),
        ]
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::path::Path;

    fn robot() -> ThreeRrr {
        let desc = RobotDescription::load(
            &Path::new(env!("CARGO_MANIFEST_DIR")).join("urdf/three_rrr.urdf"),
        )
        .unwrap();
        ThreeRrr::from_urdf(&desc, [0.31, 0.1789, 1.4811], 0.0).unwrap()
    }

    /// The paper's ellipse at time t (a_x = 0.08 m, a_y = 0.06 m, period 8 s) about the home pose.
    fn ellipse(t: f64) -> [f64; 3] {
        let w = std::f64::consts::TAU / 8.0;
        [
            0.31 + 0.08 * (w * t).cos(),
            0.1789 + 0.06 * (w * t).sin(),
            1.4811,
        ]
    }

    /// The paper's home joint vectors, to the 4 digits of its inputs (ρ = L/√3 from the URDF
    /// against the printed 0.2887, A₃ = 0.5369): measured within 3.5e-4 rad.
    #[test]
    fn inverse_kinematics_reproduces_the_home_vectors() {
        let (q, b) = robot().inverse_kinematics([0.31, 0.1789, 1.4811]).unwrap();
        let (pq, pb) = ([0.4033, 2.4984, -1.6903], [-0.7835, 1.3101, -2.8781]);
        for i in 0..3 {
            assert!(
                (q[i] - pq[i]).abs() < 1e-3,
                "q{}: {} against {}",
                i + 1,
                q[i],
                pq[i]
            );
            assert!(
                (b[i] - pb[i]).abs() < 1e-3,
                "β{}: {} against {}",
                i + 1,
                b[i],
                pb[i]
            );
        }
    }

    /// J_x from the closure Jacobian against finite differences of the inverse kinematics
    /// (∂q/∂x = J_x⁻¹) along the ellipse: measured agreement 1e-8 relative.
    #[test]
    fn jacobian_is_the_inverse_of_the_inverse_kinematics_derivative() {
        let m = robot();
        for k in 0..16 {
            let pose = ellipse(k as f64 * 0.5);
            let (q, b) = m.inverse_kinematics(pose).unwrap();
            let r: Vec<f64> = q.iter().chain(&b).chain(&pose).copied().collect();
            let (_, jx) = m.velocity_map(&r).unwrap();
            let mut dq = DMatrix::zeros(3, 3);
            for j in 0..3 {
                let h = 1e-6;
                let (mut up, mut dn) = (pose, pose);
                up[j] += h;
                dn[j] -= h;
                let (qu, _) = m.inverse_kinematics(up).unwrap();
                let (qd, _) = m.inverse_kinematics(dn).unwrap();
                for i in 0..3 {
                    dq[(i, j)] = (qu[i] - qd[i]) / (2.0 * h);
                }
            }
            let err = (&jx * &dq - DMatrix::<f64>::identity(3, 3)).amax();
            assert!(err < 1e-6, "pose {pose:?}: J_x ∂q/∂x − I = {err}");
        }
    }

    /// ∂q/∂x by central differences of the inverse kinematics alone (step 1e-6): independent of
    /// `velocity_map`. Its reciprocal condition number equals J_x's, since J_x = (∂q/∂x)⁻¹.
    fn reciprocal_condition_by_differences(m: &ThreeRrr, pose: [f64; 3]) -> f64 {
        let h = 1e-6;
        let mut dq = DMatrix::zeros(3, 3);
        for j in 0..3 {
            let (mut up, mut dn) = (pose, pose);
            up[j] += h;
            dn[j] -= h;
            let (qu, _) = m.inverse_kinematics(up).expect("pose reachable");
            let (qd, _) = m.inverse_kinematics(dn).expect("pose reachable");
            for i in 0..3 {
                dq[(i, j)] = (qu[i] - qd[i]) / (2.0 * h);
            }
        }
        let sv = dq.singular_values();
        sv.min() / sv.max()
    }

    /// The promise: along the whole ellipse (800 samples, 8 s) the platform stays clear of
    /// singularities — min 1/cond(J_x), computed independently from finite differences of the
    /// inverse kinematics, stays above 0.05 (measured 0.0797; the paper's 0.1117 is for its own
    /// J_x units; 0 is a singularity). The code's `reciprocal_condition` agrees with that
    /// computation at every sample to 1e-6 (measured 2e-9, the difference quotient's error).
    #[test]
    fn the_ellipse_stays_clear_of_singularities() {
        let m = robot();
        let (mut worst, mut disagreement) = (f64::INFINITY, 0.0_f64);
        for k in 0..800 {
            let pose = ellipse(k as f64 * 0.01);
            let independent = reciprocal_condition_by_differences(&m, pose);
            let code = m.reciprocal_condition(pose).unwrap();
            worst = worst.min(independent);
            disagreement = disagreement.max((independent - code).abs());
        }
        assert!(worst > 0.05, "min 1/cond(J_x) = {worst}");
        assert!(disagreement < 1e-6, "{disagreement}");
        // The measure does see a singularity: along +x from home the workspace ends where a leg
        // is stretched straight (found by bisection to 1e-9 m); 2e-6 m inside that edge (the
        // difference quotient's ±1e-6 stays reachable) it is far below the bound.
        let reachable = |x: f64| m.inverse_kinematics([x, m.home[1], m.home[2]]).is_some();
        let (mut inside, mut outside) = (m.home[0], m.home[0] + 0.5);
        assert!(!reachable(outside));
        while outside - inside > 1e-9 {
            let mid = 0.5 * (inside + outside);
            if reachable(mid) {
                inside = mid;
            } else {
                outside = mid;
            }
        }
        let edge = [inside - 2e-6, m.home[1], m.home[2]];
        let at_edge = reciprocal_condition_by_differences(&m, edge);
        assert!(at_edge < 0.01, "edge {edge:?}: {at_edge}"); // measured 1.3e-3 at x = 0.40209 m
    }

    /// With zero torque and no friction the model conserves its kinetic energy and its closures:
    /// 5 s from the home pose with q̇ = [1, −0.5, 0.8] rad/s at 1 ms (RK4, no stabilisation):
    /// measured relative energy drift 5.1e-10, constraint residual 3.4e-10 m.
    #[test]
    fn energy_and_closures_are_conserved_without_torque() {
        let m = robot();
        let z0 = m.state_at(m.home, [1.0, -0.5, 0.8]).unwrap();
        let e0 = m.kinetic_energy(&z0);
        let (mut z, u) = (z0, DVector::zeros(3));
        let (mut drift, mut residual): (f64, f64) = (0.0, 0.0);
        for _ in 0..5000 {
            z = crate::models::rk4_step(&m, &z, &u, 1e-3);
            drift = drift.max((m.kinetic_energy(&z) - e0).abs() / e0);
            let r: Vec<f64> = z.rows(0, 9).iter().copied().collect();
            residual = residual.max(m.constraints(&r).0.amax());
        }
        assert!(
            drift < 1e-7 && residual < 1e-7,
            "drift {drift}, residual {residual} m"
        );
    }
}
