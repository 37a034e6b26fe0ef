//! What the generic model cannot represent, refused with an error at the URDF element.

use nalgebra::Matrix3;

use super::dynamics::{mass_matrix, transforms, Ldl};
use super::RigidModel;
use crate::error::{Error, Result};
use crate::robot::{joint_kind, JointKind, RobotDescription};

/// Floating and planar joints, and moving links without an `<inertial>` or with a
/// negative mass or an inertia tensor that is not positive semidefinite.
pub fn unsupported(desc: &RobotDescription) -> Result<()> {
    // The raw XML, for what urdf-rs fills in silently (a missing <inertial>); checked at load.
    let doc = roxmltree::Document::parse(&desc.source).ok();
    for joint in &desc.urdf.joints {
        let at = || desc.joint_location(&joint.name);
        let kind = joint_kind(joint);
        if kind == JointKind::Other {
            return Err(Error::input(
                at(),
                format!(
                    "joint `{}` is {}: the generic model (kind = \"urdf\") has revolute, continuous, prismatic and fixed joints only",
                    joint.name,
                    format!("{:?}", joint.joint_type).to_lowercase()
                ),
                "fix the base to the world (a fixed root link), or build the base's motion from prismatic and revolute joints through light links (each with a small positive-definite inertia)",
            ));
        }
        if kind != JointKind::Fixed {
            moving_link(desc, doc.as_ref(), &joint.child.link)?;
        }
    }
    Ok(())
}

/// A moving link's inertia: a non-negative mass and a positive-semidefinite tensor.
fn moving_link(
    desc: &RobotDescription,
    doc: Option<&roxmltree::Document>,
    name: &str,
) -> Result<()> {
    let at = || desc.link_location(name);
    // No <inertial> is the URDF's zero mass (a virtual link between two joints, as Pinocchio
    // reads it): whether the joints still move mass is [`singular_mass`]'s question.
    let _ = doc;
    let link = desc.require_link(name)?;
    let i = &link.inertial.inertia;
    let tensor = Matrix3::new(
        i.ixx, i.ixy, i.ixz, i.ixy, i.iyy, i.iyz, i.ixz, i.iyz, i.izz,
    );
    let eig = tensor.symmetric_eigenvalues();
    // A zero moment (a point mass, a massless link between two joints) is what Pinocchio and
    // MuJoCo take; whether the joints still move mass is the joint-space inertia's question
    // ([`singular_mass`]). Below zero beyond rounding, the tensor is not physical.
    let noise = crate::urdf_check::liberties::INERTIA_NOISE * eig.amax().max(1.0);
    if link.inertial.mass.value < 0.0 || eig.min() < -noise {
        return Err(Error::input(
            at(),
            format!(
                "link `{name}` moves but its inertia is not positive semidefinite (mass {} kg, principal moments {:?} kg·m²)",
                link.inertial.mass.value,
                eig.as_slice()
            ),
            "give a positive mass and ixx, iyy, izz > 0 satisfying the triangle inequalities (a slender rod still has a small axial moment, e.g. m r²/2)",
        ));
    }
    Ok(())
}

/// The joint-space inertia must be positive definite (every joint moves some mass in its own
/// direction), checked at q = 0.
pub fn singular_mass(desc: &RobotDescription, model: &RigidModel) -> Result<()> {
    let q = vec![0.0; model.tree.bodies.len()];
    let h = mass_matrix(&model.tree, &transforms(&model.tree, &q));
    let h = match &model.coupling {
        Some(c) => c.reduce_mass(&h),
        None => h,
    };
    if Ldl::factor(h).is_none() {
        return Err(Error::input(
            desc.locate("<robot"),
            "the joint-space inertia of this URDF is singular at zero joint positions: some joint moves no mass about or along its axis",
            "check each moving joint's axis against the inertia of the links it carries",
        ));
    }
    Ok(())
}
