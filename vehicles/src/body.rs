//! The kinematic description every file format is read into: links with their
//! poses, inertials and collision geometry, and joints with their frames and
//! axes, all in one *model frame* (FLU, as the files are written).
//!
//! URDF's model frame is the root link's frame; SDF's is the `<model>` frame.
//! The vehicle's body frame is one link's frame (the hydrodynamic plugin's
//! link), so the assembly only needs `body_from_model`. Joints are treated as
//! fixed at zero angle: thruster joints spin propellers, they do not move the
//! thruster.

use nalgebra::{Isometry3, Matrix3, Matrix4, Rotation3, Translation3, UnitQuaternion, Vector3};

use crate::frames::{inertia_flu_to_frd, vector_flu_to_frd};
use crate::{CollisionShape, VehicleError};

/// A rigid transform (m, rad).
pub(crate) type Pose = Isometry3<f64>;

/// The pose of roll-pitch-yaw angles (fixed axes x, y, z: URDF and SDF's
/// convention) and a translation.
pub(crate) fn pose_xyz_rpy(xyz: [f64; 3], rpy: [f64; 3]) -> Pose {
    let rot = Rotation3::from_euler_angles(rpy[0], rpy[1], rpy[2]);
    Pose::from_parts(
        Translation3::new(xyz[0], xyz[1], xyz[2]),
        UnitQuaternion::from_rotation_matrix(&rot),
    )
}

/// Collision geometry as the files give it.
#[derive(Debug, Clone, PartialEq)]
pub(crate) enum Geometry {
    /// Full side lengths (m).
    Box(Vector3<f64>),
    /// Radius (m).
    Sphere(f64),
    /// Radius and length (m) along the local z axis.
    Cylinder(f64, f64),
    /// Radius and length of the cylindrical part (m) along the local z axis.
    Capsule(f64, f64),
    /// Meshes, planes, ... : not used (the simulator then uses a default box).
    Other,
}

/// A link's inertial.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Inertial {
    /// Mass (kg, finite, ≥ 0).
    pub mass_kg: f64,
    /// Pose of the inertial frame (origin = centre of mass) in the model frame.
    pub pose: Pose,
    /// Inertia about the centre of mass, in the inertial frame (kg·m², finite).
    pub inertia: Matrix3<f64>,
}

/// A link.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Link {
    pub name: String,
    pub line: u32,
    /// Pose of the link frame in the model frame.
    pub pose: Pose,
    pub inertial: Option<Inertial>,
    /// Collision geometry, each posed in the model frame.
    pub collisions: Vec<(Pose, Geometry)>,
}

/// A joint.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Joint {
    pub name: String,
    pub line: u32,
    pub parent: String,
    pub child: String,
    /// Pose of the joint frame in the model frame.
    pub pose: Pose,
    /// Axis in the joint frame, as written (not normalised, may be zero).
    pub axis: Vector3<f64>,
}

/// A vehicle file's links and joints.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Body {
    /// `<robot name>` or `<model name>`.
    pub name: String,
    pub links: Vec<Link>,
    pub joints: Vec<Joint>,
    /// The link whose frame is the body frame when the hydrodynamics plugin
    /// names none (URDF: the root link; SDF: none, gz-sim needs `<link_name>`).
    pub default_link: Option<String>,
}

/// Rigid-body mass properties about the body origin, body FRD.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct RigidBody {
    /// Total mass (kg, > 0).
    pub mass_kg: f64,
    /// Centre of mass (m, FRD).
    pub r_g: Vector3<f64>,
    /// Inertia about the body origin (kg·m², FRD).
    pub inertia_o: Matrix3<f64>,
}

impl RigidBody {
    /// `M_RB` of the 4-DOF model: `[[m, 0, 0, −m y_g], [0, m, 0, m x_g],
    /// [0, 0, m, 0], [−m y_g, m x_g, 0, I_z]]` (Fossen 2021, Eq. 3.44 reduced).
    pub fn m_rb(&self) -> Matrix4<f64> {
        let m = self.mass_kg;
        let mut m_rb =
            Matrix4::from_diagonal(&nalgebra::Vector4::new(m, m, m, self.inertia_o[(2, 2)]));
        m_rb[(0, 3)] = -m * self.r_g.y;
        m_rb[(3, 0)] = -m * self.r_g.y;
        m_rb[(1, 3)] = m * self.r_g.x;
        m_rb[(3, 1)] = m * self.r_g.x;
        m_rb
    }

    /// The 6-DOF rigid-body diagonal `[m, m, m, I_x, I_y, I_z]` about the origin.
    pub fn diagonal6(&self) -> [f64; 6] {
        let (m, i) = (self.mass_kg, &self.inertia_o);
        [m, m, m, i[(0, 0)], i[(1, 1)], i[(2, 2)]]
    }
}

impl Body {
    /// The link named `name`.
    pub fn link(&self, name: &str) -> Option<&Link> {
        self.links.iter().find(|l| l.name == name)
    }

    /// The joint named `name`.
    pub fn joint(&self, name: &str) -> Option<&Joint> {
        self.joints.iter().find(|j| j.name == name)
    }

    /// Mass properties of all links about the origin of `body_from_model`'s
    /// target frame, converted to FRD.
    ///
    /// # Errors
    /// [`VehicleError::Invalid`] when the masses sum to 0 kg or the yaw inertia
    /// about the body origin is not positive.
    pub fn rigid_body(
        &self,
        body_from_model: &Pose,
        source_name: &str,
    ) -> Result<RigidBody, VehicleError> {
        let mut mass = 0.0;
        let mut first_moment = Vector3::zeros();
        let mut inertia_o = Matrix3::zeros();
        for inertial in self.links.iter().filter_map(|l| l.inertial.as_ref()) {
            let m = inertial.mass_kg;
            if m == 0.0 {
                continue;
            }
            let pose = body_from_model * inertial.pose;
            let c = pose.translation.vector;
            let rot = pose.rotation.to_rotation_matrix();
            let i_ref = rot.matrix() * inertial.inertia * rot.matrix().transpose();
            // Parallel-axis theorem: I_o = I_c + m (|c|² 1 − c cᵀ).
            inertia_o += i_ref + m * (Matrix3::identity() * c.norm_squared() - c * c.transpose());
            mass += m;
            first_moment += m * c;
        }
        if mass.is_nan() || mass <= 0.0 {
            return Err(VehicleError::Invalid {
                source_name: source_name.into(),
                element: "link/inertial/mass".into(),
                reason: "the links' masses sum to 0 kg: the vehicle needs a mass".into(),
            });
        }
        let inertia_o = inertia_flu_to_frd(&inertia_o);
        let i_z = inertia_o[(2, 2)];
        if i_z.is_nan() || i_z <= 0.0 {
            return Err(VehicleError::Invalid {
                source_name: source_name.into(),
                element: "link/inertial/inertia@izz".into(),
                reason: format!("yaw inertia about the body origin is {i_z} kg·m², expected > 0"),
            });
        }
        Ok(RigidBody {
            mass_kg: mass,
            r_g: vector_flu_to_frd(&(first_moment / mass)),
            inertia_o,
        })
    }

    /// Collision shapes of every link, in the body FRD frame.
    pub fn collision_shapes(&self, body_from_model: &Pose) -> Vec<CollisionShape> {
        self.links
            .iter()
            .flat_map(|l| l.collisions.iter())
            .filter_map(|(pose, g)| collision_shape(g, &(body_from_model * pose)))
            .collect()
    }
}

/// A unit axis, or an error naming the joint.
pub(crate) fn unit_axis(joint: &Joint, source_name: &str) -> Result<Vector3<f64>, VehicleError> {
    let n = joint.axis.norm();
    if !(n.is_finite() && n > 1e-12) {
        return Err(VehicleError::BadValue {
            source_name: source_name.into(),
            line: joint.line,
            element: format!("joint {:?} axis", joint.name),
            value: format!("{:?}", joint.axis.as_slice()),
            reason: "expected a non-zero finite axis".into(),
        });
    }
    Ok(joint.axis / n)
}

/// Converts one collision geometry, posed in the body FLU frame, to FRD.
///
/// A box or cylinder that is not aligned with the body axes (up to axis sign
/// flips) is replaced by its axis-aligned bounding box; meshes and other
/// geometry are skipped (the simulator then uses a default box).
fn collision_shape(g: &Geometry, pose: &Pose) -> Option<CollisionShape> {
    let origin = vector_flu_to_frd(&pose.translation.vector);
    let rot = pose.rotation.to_rotation_matrix();
    let abs_rot = rot.matrix().map(f64::abs);
    let aligned = (0..3).all(|i| {
        let col = abs_rot.column(i);
        (col.max() - 1.0).abs() < 1e-6
    });
    match g {
        Geometry::Sphere(radius) => Some(CollisionShape::Sphere {
            radius: *radius,
            origin,
        }),
        Geometry::Box(size) => Some(CollisionShape::Box {
            size: abs_rot * size,
            origin,
        }),
        Geometry::Cylinder(radius, length) | Geometry::Capsule(radius, length) => {
            let axis_world = rot * Vector3::z();
            if aligned && axis_world.z.abs() > 0.5 {
                let extra = if matches!(g, Geometry::Capsule(..)) {
                    2.0 * radius
                } else {
                    0.0
                };
                Some(CollisionShape::Cylinder {
                    radius: *radius,
                    length: length + extra,
                    origin,
                })
            } else {
                // Bounding box of the (rotated) cylinder.
                let local = Vector3::new(2.0 * radius, 2.0 * radius, *length);
                Some(CollisionShape::Box {
                    size: abs_rot * local,
                    origin,
                })
            }
        }
        Geometry::Other => None,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn link(name: &str, pose: Pose, mass: f64, izz: f64) -> Link {
        Link {
            name: name.into(),
            line: 0,
            pose,
            inertial: Some(Inertial {
                mass_kg: mass,
                pose,
                inertia: Matrix3::from_diagonal(&Vector3::new(1.0, 1.0, izz)),
            }),
            collisions: vec![],
        }
    }

    #[test]
    fn parallel_axis_and_centre_of_mass_in_frd() {
        let body = Body {
            name: "b".into(),
            links: vec![
                link("a", Pose::identity(), 2.0, 0.5),
                link("b", pose_xyz_rpy([1.0, 1.0, 1.0], [0.0; 3]), 2.0, 0.5),
            ],
            joints: vec![],
            default_link: None,
        };
        let rb = body.rigid_body(&Pose::identity(), "t").unwrap();
        assert_eq!(rb.mass_kg, 4.0);
        // Centre of mass (0.5, 0.5, 0.5) FLU → (0.5, −0.5, −0.5) FRD.
        assert!((rb.r_g - Vector3::new(0.5, -0.5, -0.5)).norm() < 1e-12);
        // I_z = 0.5 + 0.5 + 2 (1² + 1²).
        assert!((rb.inertia_o[(2, 2)] - 5.0).abs() < 1e-12);
        let m_rb = rb.m_rb();
        assert!((m_rb[(0, 3)] - 2.0).abs() < 1e-12); // −m y_g = −4 · (−0.5)
        assert!((m_rb[(1, 3)] - 2.0).abs() < 1e-12); // m x_g
    }
}
