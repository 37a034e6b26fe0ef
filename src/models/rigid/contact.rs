//! The twin's contact with the floor (the plane z = 0 that `[world] floor_friction` puts in
//! the physics): a compliant point contact at each collision shape's deepest point, so that the
//! twin's vector field stays smooth.
//!
//! Normal force by a spring–damper that never pulls (Kelvin–Voigt, clipped; Hunt and Crossley,
//! *J. Appl. Mech.* 42, 1975, discuss its rebound): f_n = max(0, k d − c v_z) for a penetration
//! d = −z > 0 of the point and its vertical velocity v_z, in the smooth vector field. Friction
//! is Coulomb's with the coefficient μ the physics uses, as rapier applies it: after each
//! integration substep h, the tangential impulses pᵢ, |pᵢ| ≤ μ f_nᵢ h, that bring the touching
//! points' sliding velocities nearest to rest ([`super::floating::FloatingModel`]'s
//! `end_substep`): a point sticks while the load allows, and slides against μ f_n otherwise.
//! (A regularised law −μ f_n v_t / √(|v_t|² + v_s²) in the vector field would creep where the
//! physics sticks, and its slope μ f_n / v_s would make the twin stiff.)
//!
//! Shapes, from the same `<collision>` elements the physics collides: a sphere touches at its
//! lowest point, a capsule as its two end spheres, a box and a cylinder at each corner (a
//! cylinder's rims as eight points each) below the floor, a mesh at the deepest vertex of the
//! convex hull the physics uses ([`crate::plant::physics::urdf_world::mesh_shape`]).

use nalgebra::{DMatrix, DVector, Vector3};

use super::scalar::Real;
use super::spatial::{lift3, Force, Motion, Transform};
use super::tree::{transform_of, Tree};
use crate::robot::mesh::TriangleMesh;
use crate::robot::RobotDescription;

/// The vertices of a collision mesh's convex hull in its link's frame, for the mesh, its
/// `scale` and its `<collision> <origin>` (the physics' hull, which the robot spec supplies).
pub type HullOf<'a> =
    &'a dyn Fn(&TriangleMesh, Option<[f64; 3]>, &urdf_rs::Pose) -> Option<Vec<Vector3<f64>>>;

/// Projected Gauss–Seidel sweeps of the floor's friction impulses (as the joints' friction).
const FRICTION_SWEEPS: usize = 8;

/// The points a cylinder's rim is drawn through.
const RIM_POINTS: usize = 8;

/// The contact law's parameters (`[world]` keys).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ContactLaw {
    /// k, N/m.
    pub stiffness_n_m: f64,
    /// c, N·s/m.
    pub damping_n_s_m: f64,
    /// μ, the floor's friction coefficient (the physics' `floor_friction`).
    pub friction: f64,
}

/// Where a collision shape can touch the floor, in its body's frame.
#[derive(Clone, Debug, PartialEq)]
pub enum ContactShape {
    /// A ball: its lowest point.
    Sphere { centre: Vector3<f64>, radius: f64 },
    /// Every point below the floor (a box's corners, a cylinder's rims).
    Corners(Vec<Vector3<f64>>),
    /// The deepest of these points (a convex hull's vertices).
    Hull(Vec<Vector3<f64>>),
}

/// One collision shape of one link.
#[derive(Clone, Debug, PartialEq)]
pub struct ContactElement {
    pub link: String,
    /// The body (moving joint) the link rides on; `None`: the base.
    pub body: Option<usize>,
    pub shape: ContactShape,
    /// A sphere (centre in the body's frame, radius) holding the shape: a shape whose sphere
    /// is above the floor is not looked at further.
    pub bound: (Vector3<f64>, f64),
}

impl ContactElement {
    fn new(link: &str, body: Option<usize>, shape: ContactShape) -> Self {
        let bound = match &shape {
            ContactShape::Sphere { centre, radius } => (*centre, *radius),
            ContactShape::Corners(p) | ContactShape::Hull(p) => {
                let n = p.len().max(1) as f64;
                let c = p.iter().fold(Vector3::zeros(), |a, b| a + b) / n;
                let r = p.iter().map(|q| (q - c).norm()).fold(0.0, f64::max);
                (c, r)
            }
        };
        Self {
            link: link.to_string(),
            body,
            shape,
            bound,
        }
    }
}

/// The floor and the robot's shapes that touch it.
#[derive(Clone, Debug, PartialEq)]
pub struct GroundContact {
    pub law: ContactLaw,
    pub elements: Vec<ContactElement>,
    /// Per element, its link's index in [`Self::links`] (found once, for the per-substep sums).
    link_of: Vec<usize>,
}

impl GroundContact {
    /// The robot's collision shapes on `tree`'s bodies (meshes as the hulls `hull` gives: the
    /// physics' own).
    pub fn of_robot(desc: &RobotDescription, tree: &Tree, law: ContactLaw, hull: HullOf) -> Self {
        let mut elements = Vec::new();
        for link in &desc.urdf.links {
            let Some(frame) = tree.link(&link.name) else {
                continue;
            };
            for c in &link.collision {
                let at = frame.offset.then(&transform_of(&c.origin));
                let shape = match &c.geometry {
                    urdf_rs::Geometry::Sphere { radius } => Some(ContactShape::Sphere {
                        centre: at.pos,
                        radius: *radius,
                    }),
                    urdf_rs::Geometry::Capsule { radius, length } => {
                        for z in [-0.5 * length, 0.5 * length] {
                            let shape = ContactShape::Sphere {
                                centre: at.point_to_parent(&Vector3::new(0.0, 0.0, z)),
                                radius: *radius,
                            };
                            elements.push(ContactElement::new(&link.name, frame.body, shape));
                        }
                        None
                    }
                    urdf_rs::Geometry::Box { size } => {
                        let h = Vector3::new(size[0], size[1], size[2]) * 0.5;
                        let corners = (0..8)
                            .map(|k| {
                                let s = |bit: usize| if k & bit == 0 { -1.0 } else { 1.0 };
                                let p = Vector3::new(s(1) * h.x, s(2) * h.y, s(4) * h.z);
                                at.point_to_parent(&p)
                            })
                            .collect();
                        Some(ContactShape::Corners(corners))
                    }
                    urdf_rs::Geometry::Cylinder { radius, length } => {
                        let mut rims = Vec::with_capacity(2 * RIM_POINTS);
                        for z in [-0.5 * length, 0.5 * length] {
                            for k in 0..RIM_POINTS {
                                let a = std::f64::consts::TAU * k as f64 / RIM_POINTS as f64;
                                let p = Vector3::new(radius * a.cos(), radius * a.sin(), z);
                                rims.push(at.point_to_parent(&p));
                            }
                        }
                        Some(ContactShape::Corners(rims))
                    }
                    urdf_rs::Geometry::Mesh { filename, scale } => desc
                        .meshes
                        .get(filename)
                        .and_then(|mesh| hull(mesh, scale.map(|s| s.0), &c.origin))
                        .map(|points| {
                            let points = points
                                .iter()
                                .map(|p| frame.offset.point_to_parent(p))
                                .collect();
                            ContactShape::Hull(points)
                        }),
                };
                if let Some(shape) = shape {
                    elements.push(ContactElement::new(&link.name, frame.body, shape));
                }
            }
        }
        let mut contact = Self {
            law,
            elements,
            link_of: Vec::new(),
        };
        let links = contact.links();
        contact.link_of = contact
            .elements
            .iter()
            .map(|e| links.iter().position(|l| *l == e.link).unwrap_or(0))
            .collect();
        contact
    }

    /// The links with a shape that can touch the floor, each once, in the URDF's order.
    pub fn links(&self) -> Vec<String> {
        let mut out: Vec<String> = Vec::new();
        for e in &self.elements {
            if !out.contains(&e.link) {
                out.push(e.link.clone());
            }
        }
        out
    }

    /// The names of the tangential impulses a twin reports per link that can touch the floor
    /// ([`crate::models::Model::impulse_names`]): `<link>_tangential_n`.
    pub fn impulse_names(&self) -> Vec<String> {
        self.links()
            .into_iter()
            .map(|l| format!("{l}_tangential_n"))
            .collect()
    }

    /// The points that may carry the robot where it stands: each shape's lowest point (every
    /// corner of a box or cylinder) within `reach_m` above (or below) the floor, as (body, point
    /// in body coordinates), for the bodies at the world frames `frame_of` gives. Kinematic, so
    /// the same on a stiff floor (rapier's) and a compliant one (the twin's).
    pub fn supports(
        &self,
        frame_of: impl Fn(Option<usize>) -> Transform<f64>,
        reach_m: f64,
    ) -> Vec<(Option<usize>, Vector3<f64>)> {
        let mut out = Vec::new();
        for e in &self.elements {
            let frame = frame_of(e.body);
            let height = |p: &Vector3<f64>| (frame.pos + frame.rot * p).z;
            if height(&e.bound.0) > e.bound.1 + reach_m {
                continue;
            }
            match &e.shape {
                ContactShape::Sphere { centre, radius } => {
                    let p = centre - frame.rot.transpose() * Vector3::z() * *radius;
                    if height(&p) <= reach_m {
                        out.push((e.body, p));
                    }
                }
                ContactShape::Corners(points) => out.extend(
                    points
                        .iter()
                        .filter(|p| height(p) <= reach_m)
                        .map(|p| (e.body, *p)),
                ),
                ContactShape::Hull(points) => {
                    let lowest = points.iter().min_by(|a, b| height(a).total_cmp(&height(b)));
                    if let Some(p) = lowest.filter(|p| height(p) <= reach_m) {
                        out.push((e.body, *p));
                    }
                }
            }
        }
        out
    }

    /// The points touching the floor: `frame_of(body)` gives a body's world frame and velocity
    /// (body coordinates).
    pub fn touches<T: Real>(
        &self,
        frame_of: impl Fn(Option<usize>) -> (Transform<T>, Motion<T>),
    ) -> Vec<Touch<T>> {
        let mut out = Vec::new();
        for (k, e) in self.elements.iter().enumerate() {
            let (frame, v) = frame_of(e.body);
            // The world height of a body point, in f64 (the choice of points is not
            // differentiated): z = p₀_z + (row 3 of R) · p.
            let (row, z0) = (
                Vector3::new(
                    frame.rot[(2, 0)].re(),
                    frame.rot[(2, 1)].re(),
                    frame.rot[(2, 2)].re(),
                ),
                frame.pos.z.re(),
            );
            let height = |p: &Vector3<f64>| z0 + row.dot(p);
            if height(&e.bound.0) > e.bound.1 {
                continue;
            }
            let mut touch = |p: Vector3<T>| {
                if let Some(normal) = self.normal_force(&frame, &v, &p) {
                    out.push(Touch {
                        element: k,
                        body: e.body,
                        point: p,
                        normal,
                    });
                }
            };
            match &e.shape {
                ContactShape::Sphere { centre, radius } => {
                    // The lowest point: the centre less r along the world's z in body axes.
                    let up = frame.rot.transpose() * Vector3::new(T::zero(), T::zero(), T::one());
                    touch(lift3::<T>(centre) - up * T::from_f64(*radius));
                }
                ContactShape::Corners(points) => {
                    for p in points.iter().filter(|p| height(p) < 0.0) {
                        touch(lift3(p));
                    }
                }
                ContactShape::Hull(points) => {
                    let deepest = points
                        .iter()
                        .map(|p| (height(p), p))
                        .min_by(|a, b| a.0.total_cmp(&b.0));
                    if let Some((_, p)) = deepest {
                        touch(lift3(p));
                    }
                }
            }
        }
        out
    }

    /// The normal force of the law at the body point `p` (body coordinates) of a body at
    /// `frame` moving with `v`, N; `None` above the floor or where the spring–damper would pull.
    fn normal_force<T: Real>(
        &self,
        frame: &Transform<T>,
        v: &Motion<T>,
        p: &Vector3<T>,
    ) -> Option<T> {
        let z = (frame.pos + frame.rot * p).z;
        if z.re() >= 0.0 {
            return None;
        }
        let vz = (frame.rot * (v.v + v.w.cross(p))).z;
        let law = &self.law;
        let normal = -z * T::from_f64(law.stiffness_n_m) - vz * T::from_f64(law.damping_n_s_m);
        (normal.re() > 0.0).then_some(normal)
    }

    /// A touch's normal force on its body, in body coordinates (the world's z turned into the
    /// body's axes, about the body's origin).
    pub fn spatial_force<T: Real>(frame: &Transform<T>, touch: &Touch<T>) -> Force<T> {
        let up = frame.rot.transpose() * Vector3::new(T::zero(), T::zero(), T::one());
        let f = up * touch.normal;
        Force {
            n: touch.point.cross(&f),
            f,
        }
    }
}

/// A touch for drawing: its world point (m) and its normal force (N, along the world's z), for
/// the body at `frame`.
pub fn arrow(frame: &Transform<f64>, t: &Touch<f64>) -> ([f32; 3], [f32; 3]) {
    let w = frame.pos + frame.rot * t.point;
    (
        [w.x as f32, w.y as f32, w.z as f32],
        [0.0, 0.0, t.normal as f32],
    )
}

/// One point of a shape below the floor with a pushing normal force.
#[derive(Clone, Copy, Debug)]
pub struct Touch<T: Real> {
    /// The element's index in [`GroundContact::elements`].
    pub element: usize,
    pub body: Option<usize>,
    /// The point in its body's coordinates, m.
    pub point: Vector3<T>,
    /// f_n, N.
    pub normal: T,
}

/// The fastest rate of the contact law, 1/s, over shapes whose vertical velocity is the row
/// J_z of each of `rows` (`solve` applies H⁻¹ in place): the effective mass m = 1 / (J_z H⁻¹
/// J_zᵀ) and the faster root of m s² + c s + k (|s| = √(k/m) underdamped, (c/m + √disc) / 2
/// overdamped).
pub fn fastest_rate(law: &ContactLaw, rows: &[Vec<f64>], solve: impl Fn(&mut [f64])) -> f64 {
    let (k, c) = (law.stiffness_n_m, law.damping_n_s_m);
    rows.iter()
        .map(|row| {
            let mut y = row.clone();
            solve(&mut y);
            let inv_m: f64 = row.iter().zip(&y).map(|(a, b)| a * b).sum();
            let disc = c * c * inv_m * inv_m - 4.0 * k * inv_m;
            if disc <= 0.0 {
                (k * inv_m).sqrt()
            } else {
                0.5 * (c * inv_m + disc.sqrt())
            }
        })
        .fold(0.0, f64::max)
}

/// Coulomb friction impulses at the touching points, as rapier applies them: with `j` the
/// points' tangential (world x, y) velocities as rows of two per point, linear in the
/// generalised velocity `v`, `solve` applying H⁻¹, and `bounds` each point's μ f_n h, the
/// impulses pᵢ, |pᵢ| ≤ boundᵢ, that bring the sliding nearest to rest, by projected
/// Gauss–Seidel on the 2 × 2 blocks of W = J H⁻¹ Jᵀ: pᵢ ← proj(pᵢ − Wᵢᵢ⁻¹ Jᵢ v) onto the disc,
/// v ← v + H⁻¹ Jᵀ Δp (Moreau 1988; Stewart and Trinkle, IJNME 39, 1996).
///
/// Returns the impulses pᵢ (N·s, world x and y), one per point.
pub fn coulomb_impulses(
    j: &DMatrix<f64>,
    solve: impl Fn(&mut [f64]),
    bounds: &[f64],
    v: &mut DVector<f64>,
) -> Vec<[f64; 2]> {
    let (rows, nv) = j.shape();
    // Y = H⁻¹ Jᵀ, W = J Y.
    let mut y = DMatrix::zeros(nv, rows);
    for r in 0..rows {
        let mut col: Vec<f64> = j.row(r).iter().copied().collect();
        solve(&mut col);
        y.set_column(r, &DVector::from_vec(col));
    }
    let w = j * &y;
    let mut p = vec![[0.0; 2]; bounds.len()];
    for _ in 0..FRICTION_SWEEPS {
        for (c, bound) in bounds.iter().enumerate() {
            let (r0, r1) = (2 * c, 2 * c + 1);
            let vt = [j.row(r0).dot(&v.transpose()), j.row(r1).dot(&v.transpose())];
            let (a, b, d) = (w[(r0, r0)], w[(r0, r1)], w[(r1, r1)]);
            let det = a * d - b * b;
            if det <= 0.0 {
                continue;
            }
            // Δ = −W_cc⁻¹ v_t, then the accumulated impulse onto the disc |p| ≤ μ f_n h.
            let dx = -(d * vt[0] - b * vt[1]) / det;
            let dy = -(a * vt[1] - b * vt[0]) / det;
            let mut next = [p[c][0] + dx, p[c][1] + dy];
            let norm = (next[0] * next[0] + next[1] * next[1]).sqrt();
            if norm > *bound {
                next = [next[0] * bound / norm, next[1] * bound / norm];
            }
            let dp = [next[0] - p[c][0], next[1] - p[c][1]];
            *v += y.column(r0) * dp[0] + y.column(r1) * dp[1];
            p[c] = next;
        }
    }
    p
}

/// Adds each touch's impulse magnitude |pᵢ| (N·s) to its link's entry of `out` (in
/// [`GroundContact::links`]' order).
pub fn add_impulses(contact: &GroundContact, elements: &[usize], p: &[[f64; 2]], out: &mut [f64]) {
    for (e, pi) in elements.iter().zip(p) {
        if let Some(o) = contact.link_of.get(*e).and_then(|&k| out.get_mut(k)) {
            *o += (pi[0] * pi[0] + pi[1] * pi[1]).sqrt();
        }
    }
}
