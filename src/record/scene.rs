//! The 3-D scene: each plant's URDF shapes (physics solid, the analytic model as a wireframe
//! ghost a little larger, so that both show where they overlap), markers on rotating discs, a
//! closed-chain link drawn as the polygon of its joints, the link poses, the planar paths, and
//! the box the robot sweeps over the run (for the camera).

use std::collections::BTreeMap;

use nalgebra::{Point3, Vector3};
use rerun::{RecordingStream, TimeColumn};

use super::colors;
use super::{LogResult, TIMELINE};
use crate::plant::PlantKind;
use crate::robot::mesh::TriangleMesh;
use crate::robot::{pose_of, RobotDescription};
use crate::sim::Trace;

/// How much larger the analytic ghost is drawn than the physics body (relative): its wireframe
/// then lies just outside the solid shape instead of in its faces (no z-fighting).
const GHOST_SCALE: f64 = 1.03;

/// At most this many triangles of a mesh visual are drawn (simplified beyond it), within this
/// fraction of the mesh's extent: what keeps a robot's recording to a few MB.
const MAX_DRAWN_TRIANGLES: usize = 2000;
const MAX_DRAWN_ERROR: f32 = 0.01;

/// Line width of wireframes, markers and polygons, ui points.
const LINE_UI: f32 = 1.5;

/// A cylinder whose diameter is at least its length is a disc (wheel, flywheel, hub): it gets
/// radial markers on its faces so that its rotation shows.
fn is_disc(radius: f64, length: f64) -> bool {
    2.0 * radius >= length
}

/// What a link is drawn as.
enum Drawing {
    /// Its URDF visuals.
    Visuals,
    /// The closed polygon through its joints (link-frame points) at the height of its visual:
    /// a closed-chain platform, whose disc would hide the legs.
    Polygon(Vec<[f64; 3]>),
}

/// The joint points of `link` in its frame, when it closes a kinematic loop and has three or more
/// (its parent joint at its origin, its child joints' origins, its loop-closure anchors).
fn closure_polygon(robot: &RobotDescription, link: &urdf_rs::Link) -> Option<Vec<[f64; 3]>> {
    let closures = robot.loop_closures().ok()?;
    let anchors: Vec<Vector3<f64>> = closures
        .iter()
        .flat_map(|c| {
            let mut a = Vec::new();
            if c.parent == link.name {
                a.push(c.parent_xyz);
            }
            if c.child == link.name {
                a.push(c.child_xyz);
            }
            a
        })
        .collect();
    if anchors.is_empty() {
        return None;
    }
    let joints = &robot.urdf.joints;
    let mut points: Vec<Vector3<f64>> = Vec::new();
    if joints.iter().any(|j| j.child.link == link.name) {
        points.push(Vector3::zeros());
    }
    points.extend(
        joints
            .iter()
            .filter(|j| j.parent.link == link.name)
            .map(|j| Vector3::from(j.origin.xyz.0)),
    );
    for a in anchors {
        if points.iter().all(|p| (p - a).norm() > 1e-9) {
            points.push(a);
        }
    }
    let z = link.visual.first().map_or(0.0, |v| v.origin.xyz.0[2]);
    (points.len() >= 3).then(|| points.iter().map(|p| [p.x, p.y, z]).collect())
}

fn drawing(robot: &RobotDescription, link: &urdf_rs::Link) -> Drawing {
    closure_polygon(robot, link).map_or(Drawing::Visuals, Drawing::Polygon)
}

fn f32s(v: [f64; 3]) -> [f32; 3] {
    v.map(|x| x as f32)
}

/// The URDF's shapes, static, under each link of one plant: the physics plant solid, the
/// analytic one as a slightly larger wireframe.
pub fn log_shapes(rec: &RecordingStream, robot: &RobotDescription, plant: PlantKind) -> LogResult {
    let name = plant.name();
    for link in &robot.urdf.links {
        match drawing(robot, link) {
            Drawing::Polygon(points) => {
                let mut strip: Vec<[f32; 3]> = points.iter().map(|p| f32s(*p)).collect();
                strip.push(strip[0]);
                let path = format!("world/{name}/{}/joint_polygon", link.name);
                rec.log_static(
                    path.as_str(),
                    &rerun::LineStrips3D::new([strip])
                        .with_colors([colors::plant(plant)])
                        .with_radii([rerun::Radius::new_ui_points(2.0 * LINE_UI)]),
                )?;
                rec.log_static(
                    format!("{path}/joints"),
                    &rerun::Points3D::new(points.iter().map(|p| f32s(*p)))
                        .with_colors([colors::plant(plant)])
                        .with_radii([rerun::Radius::new_ui_points(5.0)]),
                )?;
            }
            Drawing::Visuals => {
                for (i, visual) in link.visual.iter().enumerate() {
                    let path = format!("world/{name}/{}/visual_{i}", link.name);
                    log_visual(rec, &path, visual, plant, robot)?;
                }
            }
        }
    }
    Ok(())
}

/// The shapes the physics collides (`[physics] mesh_collision`'s choice: hulls, convex parts or
/// triangles), static and translucent, under each link of the physics plant at
/// `world/physics/LINK/collision/I`; returns those links' `…/collision` paths (the scene's view
/// leaves them out, the "collision shapes" view shows them).
pub fn log_collision_shapes(
    rec: &RecordingStream,
    robot: &RobotDescription,
    mesh_collision: crate::plant::physics::MeshCollision,
) -> LogResult<Vec<String>> {
    use crate::plant::physics::urdf_world::{link_shapes, shape_triangles, Insertion};
    let how = Insertion {
        meshes: Some(&robot.meshes),
        mesh_collision,
        ..Insertion::default()
    };
    let mut paths = Vec::new();
    for link in &robot.urdf.links {
        let fixed = !robot.urdf.joints.iter().any(|j| j.child.link == link.name);
        let shapes = link_shapes(link, fixed, &how);
        let base = format!(
            "world/{}/{}/collision",
            PlantKind::Physics.name(),
            link.name
        );
        for (i, shape) in shapes.iter().enumerate() {
            let Some((vertices, triangles)) = shape_triangles(shape.as_ref()) else {
                continue;
            };
            let m = rerun::Mesh3D::new(vertices)
                .with_triangle_indices(triangles.into_iter().map(rerun::TriangleIndices::from))
                .with_albedo_factor(collision_color().0);
            rec.log_static(format!("{base}/{i}"), &m)?;
        }
        if !shapes.is_empty() {
            paths.push(format!("/{base}"));
        }
    }
    Ok(paths)
}

/// The collision shapes' colour: translucent green, apart from both plants' colours.
fn collision_color() -> rerun::Color {
    rerun::Color::from_unmultiplied_rgba(60, 200, 90, 110)
}

/// The fixed boxes of the world (`[[world.boxes]]`) at `world/boxes/NAME`, solid grey: they
/// stand in the physics plant's world (the twin has no contacts).
pub fn log_world_boxes(
    rec: &RecordingStream,
    boxes: &[crate::plant::physics::WorldBox],
) -> LogResult {
    for (i, b) in boxes.iter().enumerate() {
        let path = format!("world/boxes/{}", b.label(i));
        let o = b.pose();
        let t = o.translation.vector;
        let q = o.rotation.into_inner();
        rec.log_static(
            path.as_str(),
            &rerun::Transform3D::from_translation_rotation(
                [t.x as f32, t.y as f32, t.z as f32],
                rerun::Quaternion::from_xyzw([q.i as f32, q.j as f32, q.k as f32, q.w as f32]),
            ),
        )?;
        let half = b.size_m.map(|v| 0.5 * v as f32);
        rec.log_static(
            path.as_str(),
            &rerun::Boxes3D::from_half_sizes([half])
                .with_colors([rerun::Color::from_rgb(150, 140, 125)])
                .with_fill_mode(rerun::FillMode::Solid),
        )?;
    }
    Ok(())
}

/// One URDF visual at `path`: its offset in the link, its shape, and a disc's markers.
fn log_visual(
    rec: &RecordingStream,
    path: &str,
    visual: &urdf_rs::Visual,
    plant: PlantKind,
    robot: &RobotDescription,
) -> LogResult {
    let o = pose_of(&visual.origin);
    let t = o.translation.vector;
    let q = o.rotation.into_inner();
    rec.log_static(
        path,
        &rerun::Transform3D::from_translation_rotation(
            [t.x as f32, t.y as f32, t.z as f32],
            rerun::Quaternion::from_xyzw([q.i as f32, q.j as f32, q.k as f32, q.w as f32]),
        ),
    )?;
    let (fill, k) = match plant {
        PlantKind::Physics => (rerun::FillMode::Solid, 1.0),
        PlantKind::Analytic => (rerun::FillMode::MajorWireframe, GHOST_SCALE),
    };
    let c = colors::plant(plant);
    let line = rerun::Radius::new_ui_points(LINE_UI);
    let s = |v: f64| (v * k) as f32;
    match &visual.geometry {
        urdf_rs::Geometry::Box { size } => {
            let b = size.0;
            rec.log_static(
                path,
                &rerun::Boxes3D::from_sizes([[s(b[0]), s(b[1]), s(b[2])]])
                    .with_colors([c])
                    .with_radii([line])
                    .with_fill_mode(fill),
            )?;
        }
        urdf_rs::Geometry::Cylinder { radius, length } => {
            rec.log_static(
                path,
                &rerun::Cylinders3D::from_lengths_and_radii([s(*length)], [s(*radius)])
                    .with_colors([c])
                    .with_line_radii([line])
                    .with_fill_mode(fill),
            )?;
            if is_disc(*radius, *length) {
                log_disc_marker(rec, path, *radius, *length * k, plant)?;
            }
        }
        urdf_rs::Geometry::Sphere { radius } => {
            rec.log_static(
                path,
                &rerun::Ellipsoids3D::from_radii([s(*radius)])
                    .with_colors([c])
                    .with_line_radii([line])
                    .with_fill_mode(fill),
            )?;
        }
        urdf_rs::Geometry::Capsule { radius, length } => {
            rec.log_static(
                path,
                &rerun::Capsules3D::from_lengths_and_radii([s(*length)], [s(*radius)])
                    .with_colors([c])
                    .with_line_radii([line])
                    .with_fill_mode(fill),
            )?;
        }
        urdf_rs::Geometry::Mesh { filename, scale } => {
            let Some(mesh) = robot.meshes.get(filename) else {
                return Ok(());
            };
            let k3 = scale.map_or([1.0; 3], |s| s.0);
            log_mesh(rec, path, mesh, k3, visual, plant)?;
        }
    }
    Ok(())
}

/// A mesh visual scaled by `scale`: on the physics plant the mesh itself, solid, in the URDF
/// material's colour (else the file's own, else the plant's); on the analytic plant the
/// wireframe box around it (a ghost that shows the pose and costs eight corners).
fn log_mesh(
    rec: &RecordingStream,
    path: &str,
    mesh: &TriangleMesh,
    scale: [f64; 3],
    visual: &urdf_rs::Visual,
    plant: PlantKind,
) -> LogResult {
    let k = scale.map(|v| v as f32);
    let drawn = mesh.for_drawing(MAX_DRAWN_TRIANGLES, MAX_DRAWN_ERROR);
    let mesh = &drawn;
    let points: Vec<[f32; 3]> = mesh
        .vertices
        .iter()
        .map(|v| [v[0] * k[0], v[1] * k[1], v[2] * k[2]])
        .collect();
    if plant == PlantKind::Analytic {
        let (mut lo, mut hi) = ([f32::INFINITY; 3], [f32::NEG_INFINITY; 3]);
        for p in &points {
            for a in 0..3 {
                lo[a] = lo[a].min(p[a]);
                hi[a] = hi[a].max(p[a]);
            }
        }
        let g = GHOST_SCALE as f32;
        let center: [f32; 3] = std::array::from_fn(|a| 0.5 * (lo[a] + hi[a]));
        let half: [f32; 3] = std::array::from_fn(|a| 0.5 * g * (hi[a] - lo[a]));
        rec.log_static(
            path,
            &rerun::Boxes3D::from_centers_and_half_sizes([center], [half])
                .with_colors([colors::plant(plant)])
                .with_radii([rerun::Radius::new_ui_points(LINE_UI)])
                .with_fill_mode(rerun::FillMode::MajorWireframe),
        )?;
        return Ok(());
    }
    let color = visual
        .material
        .as_ref()
        .and_then(|m| m.color.as_ref())
        .map(|c| c.rgba.0.map(|v| v as f32))
        .or(mesh.color)
        .map_or(colors::plant(plant), |c| {
            let b = |v: f32| (v.clamp(0.0, 1.0) * 255.0).round() as u8;
            rerun::Color::from_unmultiplied_rgba(b(c[0]), b(c[1]), b(c[2]), 255)
        });
    let mut m = rerun::Mesh3D::new(points)
        .with_triangle_indices(
            mesh.triangles
                .iter()
                .map(|t| rerun::TriangleIndices::from(*t)),
        )
        .with_albedo_factor(color.0);
    // Normals only where the scale keeps them (a mirroring or uneven scale would bend them).
    if !mesh.normals.is_empty() && k[0] == k[1] && k[1] == k[2] && k[0] > 0.0 {
        m = m.with_vertex_normals(mesh.normals.iter().copied());
    }
    rec.log_static(path, &m)?;
    Ok(())
}

/// Radial lines on both faces of a disc (cylinder axis z, centred), just outside them, so that
/// its rotation about its axis shows: white on the solid physics disc, the plant's colour on
/// the ghost.
fn log_disc_marker(
    rec: &RecordingStream,
    path: &str,
    radius: f64,
    length: f64,
    plant: PlantKind,
) -> LogResult {
    let c = match plant {
        PlantKind::Physics => colors::rgb(colors::MARKER_RGB),
        PlantKind::Analytic => colors::plant(plant),
    };
    let h = (0.5 * length * 1.05) as f32;
    let r = (radius * 0.95) as f32;
    rec.log_static(
        format!("{path}/marker"),
        &rerun::LineStrips3D::new([[[0.0, 0.0, h], [r, 0.0, h]], [[0.0, 0.0, -h], [r, 0.0, -h]]])
            .with_colors([c])
            .with_radii([rerun::Radius::new_ui_points(2.5)]),
    )?;
    Ok(())
}

/// A trace's link poses, one transform column per link.
/// How long the robot's whole weight is drawn as a contact force, m: a quadruped standing on
/// four feet shows four arrows of an eighth of a metre.
const WEIGHT_ARROW_M: f64 = 0.5;

/// The drawn length of a contact force, m per N, for `robot`: [`WEIGHT_ARROW_M`] for its
/// weight (under 9.81 m/s²; 1 cm per N for a robot without mass).
pub fn arrow_m_per_n(robot: &RobotDescription) -> f32 {
    let mass: f64 = robot.urdf.links.iter().map(|l| l.inertial.mass.value).sum();
    if mass > 0.0 {
        (WEIGHT_ARROW_M / (mass * 9.81)) as f32
    } else {
        0.01
    }
}

/// One plant's contact forces with the floor, per sample, as arrows at `world/PLANT/contacts`
/// (from each point, `m_per_n` long per newton: [`arrow_m_per_n`]). A chunk without any logs
/// nothing, or with `clear` (an earlier chunk had some) one empty batch at its start.
pub fn log_contacts(rec: &RecordingStream, trace: &Trace, m_per_n: f32, clear: bool) -> LogResult {
    let none = trace.contacts.iter().all(Vec::is_empty);
    if none && !clear {
        return Ok(());
    }
    let path = format!("world/{}/contacts", trace.plant.name());
    let color = colors::plant(trace.plant);
    for (t, arrows) in trace.t_s.iter().zip(&trace.contacts) {
        rec.set_duration_secs(TIMELINE, *t);
        rec.log(
            path.as_str(),
            &rerun::Arrows3D::from_vectors(arrows.iter().map(|(_, f)| f.map(|v| v * m_per_n)))
                .with_origins(arrows.iter().map(|(p, _)| *p))
                .with_colors([color]),
        )?;
        if none {
            break;
        }
    }
    Ok(())
}

pub fn log_link_poses(rec: &RecordingStream, trace: &Trace) -> LogResult {
    if trace.poses.is_empty() {
        return Ok(());
    }
    let plant = trace.plant.name();
    for (li, link) in trace.link_names.iter().enumerate() {
        let translations: Vec<[f32; 3]> = trace
            .poses
            .iter()
            .map(|p| {
                let t = p[li].translation.vector;
                [t.x as f32, t.y as f32, t.z as f32]
            })
            .collect();
        let rotations: Vec<rerun::Quaternion> = trace
            .poses
            .iter()
            .map(|p| {
                let q = p[li].rotation.into_inner();
                rerun::Quaternion::from_xyzw([q.i as f32, q.j as f32, q.k as f32, q.w as f32])
            })
            .collect();
        rec.send_columns(
            format!("world/{plant}/{link}"),
            [TimeColumn::new_duration_secs(
                TIMELINE,
                trace.t_s.iter().copied(),
            )],
            rerun::Transform3D::update_fields()
                .with_many_translation(translations)
                .with_many_quaternion(rotations)
                .columns_of_unit_batches()?,
        )?;
    }
    Ok(())
}

/// A box in a link's frame, m: (lower corner, upper corner).
pub type LinkBox = (Vector3<f64>, Vector3<f64>);

/// The box each link's visuals fill in its own frame (each visual's box in its `<origin>`, its
/// corners moved into the link's frame): what the swept box adds around a link's pose.
pub fn link_boxes(robot: &RobotDescription) -> BTreeMap<String, LinkBox> {
    let mut out = BTreeMap::new();
    for link in &robot.urdf.links {
        let mut b: Option<LinkBox> = None;
        for v in &link.visual {
            let Some((lo, hi)) = shape_box(&v.geometry, robot) else {
                continue;
            };
            let at = pose_of(&v.origin);
            for p in corners(&(lo, hi)) {
                let q = (at * Point3::from(p)).coords;
                b = Some(b.map_or((q, q), |(l, h)| (l.inf(&q), h.sup(&q))));
            }
        }
        if let Some(b) = b {
            out.insert(link.name.clone(), b);
        }
    }
    out
}

/// The eight corners of a box.
fn corners((lo, hi): &LinkBox) -> [Vector3<f64>; 8] {
    std::array::from_fn(|k| {
        Vector3::new(
            if k & 1 == 0 { lo.x } else { hi.x },
            if k & 2 == 0 { lo.y } else { hi.y },
            if k & 4 == 0 { lo.z } else { hi.z },
        )
    })
}

/// A shape's box in its own frame, m: a primitive's, or a loaded mesh's vertices' (scaled).
fn shape_box(g: &urdf_rs::Geometry, robot: &RobotDescription) -> Option<LinkBox> {
    let half = |x: f64, y: f64, z: f64| Some((-Vector3::new(x, y, z), Vector3::new(x, y, z)));
    match g {
        urdf_rs::Geometry::Box { size } => half(0.5 * size[0], 0.5 * size[1], 0.5 * size[2]),
        urdf_rs::Geometry::Cylinder { radius, length } => half(*radius, *radius, 0.5 * length),
        urdf_rs::Geometry::Capsule { radius, length } => {
            half(*radius, *radius, 0.5 * length + radius)
        }
        urdf_rs::Geometry::Sphere { radius } => half(*radius, *radius, *radius),
        urdf_rs::Geometry::Mesh { filename, scale } => {
            let s = scale.map_or([1.0; 3], |s| s.0);
            let mesh = robot.meshes.get(filename)?;
            let mut points = mesh
                .vertices
                .iter()
                .map(|v| Vector3::new(v[0] as f64 * s[0], v[1] as f64 * s[1], v[2] as f64 * s[2]));
            let first = points.next()?;
            Some(points.fold((first, first), |(l, h), p| (l.inf(&p), h.sup(&p))))
        }
    }
}

/// The box every link's shapes swept over the run, m (world frame).
#[derive(Clone, Debug)]
pub struct SweptBox {
    boxes: BTreeMap<String, LinkBox>,
    min: Point3<f64>,
    max: Point3<f64>,
}

impl SweptBox {
    /// An empty box, holding the fixed links (those never posed: the world's shapes) at the
    /// origin.
    pub fn new(boxes: BTreeMap<String, LinkBox>, fixed: &[&str]) -> Self {
        let mut b = Self {
            boxes,
            min: Point3::from([f64::INFINITY; 3]),
            max: Point3::from([f64::NEG_INFINITY; 3]),
        };
        for link in fixed {
            if let Some(lb) = b.boxes.get(*link).copied() {
                b.add(&nalgebra::Isometry3::identity(), Some(&lb));
            }
        }
        b
    }

    /// Adds a link at `pose`: its box's corners, or its origin for a link with no visual.
    fn add(&mut self, pose: &nalgebra::Isometry3<f64>, b: Option<&LinkBox>) {
        let mut put = |p: Point3<f64>| {
            self.min = self.min.inf(&p);
            self.max = self.max.sup(&p);
        };
        match b {
            Some(b) => corners(b)
                .into_iter()
                .for_each(|c| put(pose * Point3::from(c))),
            None => put(Point3::from(pose.translation.vector)),
        }
    }

    /// Adds the link poses of a chunk.
    pub fn feed(&mut self, t: &Trace) {
        let boxes: Vec<Option<LinkBox>> = t
            .link_names
            .iter()
            .map(|l| self.boxes.get(l).copied())
            .collect();
        for pose in &t.poses {
            for (p, b) in pose.iter().zip(&boxes) {
                self.add(p, b.as_ref());
            }
        }
    }

    /// The box's corners (min, max), when something was added and is finite.
    pub fn bounds(&self) -> Option<([f64; 3], [f64; 3])> {
        let ok = (0..3).all(|i| self.min[i].is_finite() && self.max[i] >= self.min[i]);
        ok.then(|| (self.min.coords.into(), self.max.coords.into()))
    }
}

/// A planar robot's platform path (states x_p, y_p) and the desired one (x_d, y_d), collected
/// while the run goes and drawn whole above the plane at its end. Memory stays bounded: past
/// [`PathTracker::MAX_POINTS`] points every other one is dropped and the stride doubles.
#[derive(Clone, Debug)]
pub struct PathTracker {
    plant: PlantKind,
    actual: Vec<[f32; 3]>,
    desired: Vec<[f32; 3]>,
    stride: usize,
    seen: usize,
}

impl PathTracker {
    pub const MAX_POINTS: usize = 20_000;

    pub fn new(plant: PlantKind) -> Self {
        Self {
            plant,
            actual: Vec::new(),
            desired: Vec::new(),
            stride: 1,
            seen: 0,
        }
    }

    /// Adds a chunk's samples of x_p, y_p (states or signals) and x_d, y_d.
    pub fn feed(&mut self, t: &Trace) {
        let column = |name: &str| {
            t.state_names
                .iter()
                .position(|n| n == name)
                .map(|i| &t.states[i])
                .or_else(|| t.signals.iter().find(|(n, _)| n == name).map(|(_, v)| v))
        };
        let (actual, desired) = (
            column("x_p").zip(column("y_p")),
            column("x_d").zip(column("y_d")),
        );
        if actual.is_none() && desired.is_none() {
            return;
        }
        for k in 0..t.t_s.len() {
            if self.seen.is_multiple_of(self.stride) {
                if let Some((xs, ys)) = actual {
                    self.actual.push([xs[k] as f32, ys[k] as f32, 0.07]);
                }
                if let Some((xs, ys)) = desired {
                    self.desired.push([xs[k] as f32, ys[k] as f32, 0.07]);
                }
            }
            self.seen += 1;
            if self.actual.len().max(self.desired.len()) > Self::MAX_POINTS {
                self.stride *= 2;
                for v in [&mut self.actual, &mut self.desired] {
                    *v = v.iter().step_by(2).copied().collect();
                }
            }
        }
    }

    pub(super) fn log(&self, rec: &RecordingStream) -> LogResult {
        let plant = self.plant.name();
        for (strip, path, rgb) in [
            (
                &self.actual,
                format!("world/{plant}/platform_path"),
                colors::plant(self.plant),
            ),
            (
                &self.desired,
                "world/desired_path".to_string(),
                colors::rgb(colors::DESIRED_RGB),
            ),
        ] {
            if !strip.is_empty() {
                rec.log_static(
                    path,
                    &rerun::LineStrips3D::new([strip.clone()]).with_colors([rgb]),
                )?;
            }
        }
        Ok(())
    }
}
