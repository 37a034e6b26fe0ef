//! URDF robot descriptions: parsed once with urdf-rs, validated, and shared by the physics plant
//! and the analytic models so that both see the same numbers.
//!
//! The physics world is built from this description (`src/plant/physics/urdf_world.rs`); joint
//! `<dynamics>` and effort limits, which rapier's joints do not hold, travel in
//! [`JointDynamics`] to the plants that apply them.

pub mod edit;
pub mod mesh;
pub mod parse_counts;
mod reading;

pub use reading::position_limits;

use std::collections::HashMap;
use std::path::{Path, PathBuf};

use nalgebra::{Isometry3, Matrix3, Translation3, UnitQuaternion, Vector3};

use crate::error::{Error, Location, Result};

/// A parsed and validated URDF file.
#[derive(Clone, Debug)]
pub struct RobotDescription {
    pub path: PathBuf,
    pub source: String,
    pub urdf: urdf_rs::Robot,
    /// The liberties taken in reading the file as ROS reads it (`file:line:col: message`), each
    /// said once as a warning by `validate` and `run`.
    pub warnings: Vec<String>,
    /// The meshes its `<visual>` and `<collision>` elements name, by `filename` as written
    /// (filled by [`RobotDescription::load_meshes`]).
    pub meshes: HashMap<String, std::sync::Arc<mesh::TriangleMesh>>,
}

/// What a rapier joint does not hold: viscous damping, Coulomb friction, effort limit.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct JointDynamics {
    /// Viscous damping, N·s/m (prismatic) or N·m·s/rad (revolute).
    pub damping: f64,
    /// Coulomb friction, N or N·m.
    pub friction: f64,
    /// Largest force/torque the actuator can apply, N or N·m (`<limit effort>`).
    pub effort_limit: f64,
}

/// A joint's motion type, reduced to what the plants need.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum JointKind {
    Fixed,
    Prismatic,
    /// Revolute or continuous.
    Revolute,
    Other,
}

impl RobotDescription {
    /// Reads, parses and validates a URDF file.
    pub fn load(path: &Path) -> Result<Self> {
        Self::load_edited(path, &edit::UrdfEdits::default())
    }

    /// Reads a URDF file, makes the changes `edits` names in its text, then parses and
    /// validates it.
    pub fn load_edited(path: &Path, edits: &edit::UrdfEdits) -> Result<Self> {
        let bytes = std::fs::read(path).map_err(|e| Error::io("cannot read URDF", path, e))?;
        let source = crate::urdf_check::decode(path, bytes)?;
        if edits.is_empty() {
            return Self::from_source(path, source);
        }
        let edited = edits.apply(path, &source)?;
        Self::from_source(path, edited)
    }

    /// Parses and validates URDF text; `path` is used for messages and mesh look-up.
    ///
    /// The text is checked first ([`crate::urdf_check::check`]: XML, depth, structure, numbers,
    /// the link tree), so urdf-rs only ever sees a file it can read.
    pub fn from_source(path: &Path, source: String) -> Result<Self> {
        let checked = crate::urdf_check::check(path, &source)?;
        let urdf = urdf_rs::read_from_string(&checked.blanked(&source)).map_err(|e| {
            let at = Self::root_location(path, &source);
            Error::input(
                at,
                format!("malformed URDF: {e}"),
                "check that the file is well-formed XML with a <robot> root and valid <link>/<joint> elements",
            )
        })?;
        let mut desc = Self {
            path: path.to_path_buf(),
            source,
            urdf,
            warnings: checked.warnings,
            meshes: HashMap::new(),
        };
        reading::normalize(&mut desc);
        desc.validate()?;
        Ok(desc)
    }

    /// Finds and reads every mesh the file's links name ([`mesh`]): a located error for one that
    /// is not found (naming every place searched), unreadable, empty or not finite; a warning
    /// for a liberty taken (`package:///NAME`, read as `package://NAME`).
    pub fn load_meshes(&mut self, paths: &mesh::PackagePaths) -> Result<()> {
        let names: Vec<String> = self
            .urdf
            .links
            .iter()
            .flat_map(|l| {
                let v = l.visual.iter().map(|v| &v.geometry);
                v.chain(l.collision.iter().map(|c| &c.geometry))
            })
            .filter_map(|g| match g {
                urdf_rs::Geometry::Mesh { filename, .. } => Some(filename.clone()),
                _ => None,
            })
            .collect();
        for uri in names {
            if self.meshes.contains_key(&uri) {
                continue;
            }
            let at = self.locate(&format!("\"{uri}\""));
            if let Some(rest) = uri.strip_prefix("package:///") {
                self.warnings.push(format!(
                    "{at}: mesh `{uri}` has an empty package name (`package:///`): read as `package://{rest}`, as Pinocchio reads it"
                ));
            }
            let file = mesh::resolve(&uri, &self.path, paths).map_err(|nf| {
                let mut searched: Vec<String> = nf.searched.iter().map(|p| p.display().to_string()).collect();
                if !nf.sources.is_empty() {
                    searched.push(format!("package folders from {}", nf.sources.join(", ")));
                }
                Error::input(
                    at.clone(),
                    format!("mesh `{uri}` is not found; searched: {}", searched.join("; ")),
                    "give the package's folder in [model] package_paths = [\"…\"] (or ROS_PACKAGE_PATH / AMENT_PREFIX_PATH), or point the URDF at the file",
                )
            })?;
            let m = mesh::load(&file).map_err(|e| {
                Error::input(
                    at.clone(),
                    format!("mesh `{uri}` ({}) {e}", file.display()),
                    "re-export it (binary STL, COLLADA or OBJ with triangles and finite vertices), or point the URDF at another file",
                )
            })?;
            self.meshes.insert(uri, m);
        }
        Ok(())
    }

    /// Where the `<robot>` element starts (line 1 if it cannot be found).
    fn root_location(path: &Path, source: &str) -> Location {
        let offset = roxmltree::Document::parse(source)
            .map(|d| d.root_element().range().start)
            .unwrap_or(0);
        let (line, col) = crate::error::line_col(source, offset);
        Location::at(path, line, col)
    }

    /// Location of the first line containing `needle` (for error messages).
    pub fn locate(&self, needle: &str) -> Location {
        match self.source.find(needle) {
            Some(offset) => {
                let (line, col) = crate::error::line_col(&self.source, offset);
                Location::at(&self.path, line, col)
            }
            None => Location::file(&self.path),
        }
    }

    /// Location of the `<tag name="name" ...>` element directly under `<robot>` (for error
    /// messages); the file's `<robot>` element when there is none.
    fn element_location(&self, tag: &str, name: &str) -> Location {
        let Ok(doc) = roxmltree::Document::parse(&self.source) else {
            return Location::file(&self.path);
        };
        let root = doc.root_element();
        let node = root
            .children()
            .find(|n| n.has_tag_name(tag) && n.attribute("name") == Some(name))
            .unwrap_or(root);
        let (line, col) = crate::error::line_col(&self.source, node.range().start);
        Location::at(&self.path, line, col)
    }

    /// Location of a `<link>` element.
    pub fn link_location(&self, name: &str) -> Location {
        self.element_location("link", name)
    }

    /// Location of a `<joint>` element.
    pub fn joint_location(&self, name: &str) -> Location {
        self.element_location("joint", name)
    }

    fn validate(&self) -> Result<()> {
        let links: HashMap<&str, &urdf_rs::Link> = self
            .urdf
            .links
            .iter()
            .map(|l| (l.name.as_str(), l))
            .collect();
        for link in &self.urdf.links {
            let m = link.inertial.mass.value;
            if !m.is_finite() || m < 0.0 {
                return Err(Error::input(
                    self.link_location(&link.name),
                    format!("link `{}` has mass {m} kg", link.name),
                    "a mass must be a finite, non-negative number in kilograms",
                ));
            }
            let i = &link.inertial.inertia;
            let tensor = Matrix3::new(
                i.ixx, i.ixy, i.ixz, i.ixy, i.iyy, i.iyz, i.ixz, i.iyz, i.izz,
            );
            let eig = tensor.symmetric_eigenvalues();
            // Rounding of the eigen-decomposition scales with the tensor's size.
            let tol = 1e-12 * tensor.norm().max(1.0);
            if tensor.iter().any(|v| !v.is_finite()) || eig.min() < -tol {
                return Err(Error::input(
                    self.link_location(&link.name),
                    format!("link `{}` has an inertia tensor that is not positive semi-definite (eigenvalues {:?})", link.name, eig.as_slice()),
                    "give ixx, iyy, izz >= 0 about the centre of mass, in kg·m², satisfying the triangle inequalities",
                ));
            }
        }
        for joint in &self.urdf.joints {
            for end in [&joint.parent.link, &joint.child.link] {
                if !links.contains_key(end.as_str()) {
                    return Err(Error::input(
                        self.joint_location(&joint.name),
                        format!(
                            "joint `{}` refers to a link `{end}` that does not exist",
                            joint.name
                        ),
                        "add the link or correct the joint's <parent>/<child> element",
                    ));
                }
            }
            let kind = joint_kind(joint);
            if kind != JointKind::Fixed {
                let child = links[joint.child.link.as_str()];
                // A massless link is fine when what it carries has mass (a planar base's sliders).
                let mut carried = 0.0;
                let mut stack = vec![child.name.as_str()];
                while let Some(l) = stack.pop() {
                    carried += links.get(l).map_or(0.0, |k| k.inertial.mass.value);
                    stack.extend(
                        self.urdf
                            .joints
                            .iter()
                            .filter(|j| j.parent.link == l)
                            .map(|j| j.child.link.as_str()),
                    );
                }
                if carried <= 0.0 {
                    return Err(Error::input(
                        self.link_location(&child.name),
                        format!(
                            "link `{}` moves on joint `{}` but it and the links it carries have zero mass: its motion would be undefined",
                            child.name, joint.name
                        ),
                        "give the link an <inertial> with a positive <mass value=...> (kg) and its inertia",
                    ));
                }
                let a = joint.axis.xyz.0;
                if matches!(kind, JointKind::Prismatic | JointKind::Revolute)
                    && (a[0] * a[0] + a[1] * a[1] + a[2] * a[2]).sqrt() < 1e-9
                {
                    return Err(Error::input(
                        self.joint_location(&joint.name),
                        format!("joint `{}` has a zero axis", joint.name),
                        "give the joint an <axis xyz=\"...\"/> with a non-zero direction",
                    ));
                }
            }
            let d = self.dynamics_of(joint);
            if !(d.damping.is_finite()
                && d.damping >= 0.0
                && d.friction.is_finite()
                && d.friction >= 0.0)
            {
                return Err(Error::input(
                    self.joint_location(&joint.name),
                    format!("joint `{}` has damping {} and friction {}", joint.name, d.damping, d.friction),
                    "<dynamics damping=... friction=...> must be finite and non-negative (SI units)",
                ));
            }
            if !(d.effort_limit.is_finite() && d.effort_limit >= 0.0) {
                return Err(Error::input(
                    self.joint_location(&joint.name),
                    format!("joint `{}` has effort limit {}", joint.name, d.effort_limit),
                    "<limit effort=...> must be a finite, non-negative force (N) or torque (N·m)",
                ));
            }
        }
        Ok(())
    }

    /// The link `name`, or a located error (for models that follow a joint to its link).
    pub fn require_link(&self, name: &str) -> Result<&urdf_rs::Link> {
        self.link(name).ok_or_else(|| {
            Error::input(
                self.locate("<robot"),
                format!("the URDF has no link `{name}`"),
                "add the link or correct the joint that names it",
            )
        })
    }

    /// The pose of `link` in `poses` (from [`Self::forward_kinematics`]), or a located error
    /// when the link is not connected to the root.
    pub fn pose_in(
        &self,
        poses: &HashMap<String, Isometry3<f64>>,
        link: &str,
    ) -> Result<Isometry3<f64>> {
        poses.get(link).copied().ok_or_else(|| {
            Error::input(
                self.link_location(link),
                format!("link `{link}` is not connected to the root link"),
                "connect every link to the tree with a <joint>",
            )
        })
    }

    pub fn joint(&self, name: &str) -> Option<&urdf_rs::Joint> {
        self.urdf.joints.iter().find(|j| j.name == name)
    }

    pub fn link(&self, name: &str) -> Option<&urdf_rs::Link> {
        self.urdf.links.iter().find(|l| l.name == name)
    }

    /// The damping, friction and effort limit of a joint (zero where the URDF gives none).
    pub fn dynamics_of(&self, joint: &urdf_rs::Joint) -> JointDynamics {
        let (damping, friction) = joint
            .dynamics
            .as_ref()
            .map_or((0.0, 0.0), |d| (d.damping, d.friction));
        JointDynamics {
            damping,
            friction,
            effort_limit: joint.limit.effort,
        }
    }

    /// The root link: the one that is no joint's child.
    pub fn root_link(&self) -> &str {
        self.urdf
            .links
            .iter()
            .find(|l| !self.urdf.joints.iter().any(|j| j.child.link == l.name))
            .map(|l| l.name.as_str())
            .unwrap_or_else(|| self.urdf.links[0].name.as_str())
    }

    /// World poses of all links for the given joint positions (m or rad; missing joints at 0).
    pub fn forward_kinematics(&self, q: &HashMap<String, f64>) -> HashMap<String, Isometry3<f64>> {
        let mut poses = HashMap::new();
        poses.insert(self.root_link().to_string(), Isometry3::identity());
        // Joints are not necessarily listed root first: sweep until every reachable link is placed.
        let mut progress = true;
        while progress {
            progress = false;
            for joint in &self.urdf.joints {
                if poses.contains_key(&joint.child.link) {
                    continue;
                }
                let Some(parent) = poses.get(&joint.parent.link).copied() else {
                    continue;
                };
                let qj = q.get(&joint.name).copied().unwrap_or(0.0);
                let pose = parent * pose_of(&joint.origin) * joint_motion(joint, qj);
                poses.insert(joint.child.link.clone(), pose);
                progress = true;
            }
        }
        poses
    }
}

/// The motion type of a URDF joint.
pub fn joint_kind(joint: &urdf_rs::Joint) -> JointKind {
    match joint.joint_type {
        urdf_rs::JointType::Fixed => JointKind::Fixed,
        urdf_rs::JointType::Prismatic => JointKind::Prismatic,
        urdf_rs::JointType::Revolute | urdf_rs::JointType::Continuous => JointKind::Revolute,
        _ => JointKind::Other,
    }
}

/// The unit joint axis in the joint frame.
pub fn joint_axis(joint: &urdf_rs::Joint) -> Vector3<f64> {
    Vector3::from(joint.axis.xyz.0).normalize()
}

/// A URDF `<origin xyz rpy>` as an isometry (rpy: fixed-axis roll, pitch, yaw, as URDF specifies).
pub fn pose_of(origin: &urdf_rs::Pose) -> Isometry3<f64> {
    let [r, p, y] = origin.rpy.0;
    Isometry3::from_parts(
        Translation3::from(Vector3::from(origin.xyz.0)),
        UnitQuaternion::from_euler_angles(r, p, y),
    )
}

/// The child-to-joint-frame motion of a joint at position `q`.
pub fn joint_motion(joint: &urdf_rs::Joint, q: f64) -> Isometry3<f64> {
    match joint_kind(joint) {
        JointKind::Prismatic => Isometry3::from_parts(
            Translation3::from(joint_axis(joint) * q),
            UnitQuaternion::identity(),
        ),
        JointKind::Revolute => Isometry3::from_parts(
            Translation3::identity(),
            UnitQuaternion::from_axis_angle(&nalgebra::Unit::new_normalize(joint_axis(joint)), q),
        ),
        _ => Isometry3::identity(),
    }
}

/// A loop-closing revolute joint (the `<loop_closure>` URDF extension): a point of `parent` and a
/// point of `child`, each in its link's frame, held together, turning about `axis` (parent frame).
#[derive(Clone, Debug, PartialEq)]
pub struct LoopClosure {
    pub name: String,
    pub parent: String,
    pub parent_xyz: Vector3<f64>,
    pub child: String,
    pub child_xyz: Vector3<f64>,
    pub axis: Vector3<f64>,
}

impl RobotDescription {
    /// The `<loop_closure>` elements of the URDF (none for a tree). Their structure, numbers and
    /// links were checked when the file was loaded ([`crate::urdf_check`]).
    pub fn loop_closures(&self) -> Result<Vec<LoopClosure>> {
        let doc = roxmltree::Document::parse(&self.source).map_err(|e| {
            Error::input(
                Location::at(&self.path, e.pos().row as usize, e.pos().col as usize),
                format!("cannot read the URDF's XML: {e}"),
                "fix the XML",
            )
        })?;
        let mut out = Vec::new();
        for e in doc
            .root_element()
            .children()
            .filter(|c| c.has_tag_name("loop_closure"))
        {
            let name = e.attribute("name").unwrap_or("").to_string();
            let (line, col) = crate::error::line_col(&self.source, e.range().start);
            let bad = |why: String| {
                Error::input(
                    Location::at(&self.path, line, col),
                    why,
                    "<loop_closure name=\"…\" type=\"revolute\"><parent link=\"…\" xyz=\"x y z\"/><child link=\"…\" xyz=\"x y z\"/><axis xyz=\"0 0 1\"/></loop_closure>",
                )
            };
            let part = |tag: &str, attr: &str| -> Result<&str> {
                e.children()
                    .find(|c| c.has_tag_name(tag))
                    .and_then(|c| c.attribute(attr))
                    .ok_or_else(|| bad(format!("loop closure `{name}` has no <{tag} {attr}=…>")))
            };
            let vec3 = |tag: &str| -> Result<Vector3<f64>> {
                let s = part(tag, "xyz")?;
                let v: Vec<f64> = s
                    .split_whitespace()
                    .filter_map(|t| t.parse().ok())
                    .collect();
                match v[..] {
                    [x, y, z] if v.iter().all(|c| c.is_finite()) => Ok(Vector3::new(x, y, z)),
                    _ => Err(bad(format!(
                        "loop closure `{name}`: `{s}` is not three numbers"
                    ))),
                }
            };
            let link = |tag: &str| -> Result<String> {
                let l = part(tag, "link")?;
                match self.link(l) {
                    Some(_) => Ok(l.to_string()),
                    None => Err(bad(format!(
                        "loop closure `{name}` names the unknown link `{l}`"
                    ))),
                }
            };
            let axis = vec3("axis")?;
            if axis.norm() == 0.0 {
                return Err(bad(format!("loop closure `{name}` has a zero axis")));
            }
            out.push(LoopClosure {
                name: name.clone(),
                parent: link("parent")?,
                parent_xyz: vec3("parent")?,
                child: link("child")?,
                child_xyz: vec3("child")?,
                axis: axis.normalize(),
            });
        }
        Ok(out)
    }
}
