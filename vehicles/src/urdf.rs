//! URDF files: links, joints, inertials and collision geometry read with
//! urdf-rs, simulator plugins from `<gazebo><plugin>` (gz-sim or
//! uuv_simulator, see [`crate::load`]), the seaband extension from
//! `<gazebo><seaband>`.
//!
//! The model frame is the root link's frame; every joint is treated as fixed
//! at zero angle (thruster joints spin propellers, they do not move the
//! thruster). A link without `<inertial>` has no mass (URDF's convention). The
//! joint frame is the child link's frame, so a gz-sim thruster acts at the
//! joint origin.

use std::collections::HashMap;
use std::path::Path;

use nalgebra::{Matrix3, Vector3};
use roxmltree::Node;

use crate::body::{Body, Geometry, Inertial, Joint, Link, Pose, pose_xyz_rpy};
use crate::xml::Xml;
use crate::{LoadedVehicle, VehicleError, VehicleModel, load};

/// Reads a vehicle file of any supported format (see [`crate::load_vehicle`])
/// and returns its model.
///
/// Kept under its old name for existing callers (the simulator, the driver):
/// it dispatches by content, so an SDF model loads too. The warnings and the
/// extra information of [`crate::load_vehicle`] are not returned.
///
/// # Errors
/// As [`crate::load_vehicle`].
pub fn load_urdf(path: impl AsRef<Path>) -> Result<VehicleModel, VehicleError> {
    crate::load_vehicle(path).map(|v| v.model)
}

/// Parses URDF text (gz-sim or uuv_simulator plugins) into a vehicle model;
/// `source_name` (a path, or e.g. `"builtin:argus_mini"`) is used in errors.
///
/// # Errors
/// A [`VehicleError`] naming `source_name`, the element and the value for
/// malformed XML, a document that is not URDF
/// ([`VehicleError::UnsupportedFormat`]: use [`crate::parse_vehicle`] for
/// other formats), a URDF urdf-rs rejects, unknown links or joints, non-finite
/// or wrongly signed coefficients, and an unusable mass.
pub fn parse_urdf(xml: &str, source_name: &str) -> Result<VehicleModel, VehicleError> {
    let doc = load::parse_xml(xml, source_name)?;
    let root = doc.root_element();
    if !root.has_tag_name("robot") {
        return Err(load::unsupported_root(root, source_name));
    }
    let x = Xml {
        doc: &doc,
        source_name,
    };
    read(&x, xml).map(|v| v.model)
}

/// The URDF reader behind [`parse_urdf`] and [`crate::parse_vehicle`].
pub(crate) fn read(x: &Xml, xml: &str) -> Result<LoadedVehicle, VehicleError> {
    let robot = urdf_rs::read_from_string(xml).map_err(|e| VehicleError::Urdf {
        source_name: x.source_name.to_string(),
        message: e.to_string(),
    })?;
    let body = body(x, &robot)?;
    let root = x.doc.root_element();
    let gazebo: Vec<Node> = root
        .children()
        .filter(|n| n.has_tag_name("gazebo"))
        .collect();
    let plugins: Vec<Node> = gazebo
        .iter()
        .flat_map(|g| g.children().filter(|n| n.has_tag_name("plugin")))
        .collect();
    let seaband: Vec<Node> = gazebo
        .iter()
        .flat_map(|g| g.children().filter(|n| n.has_tag_name("seaband")))
        .collect();
    load::finish(
        x,
        &body,
        &plugins,
        &seaband,
        load::VehicleFormat::Urdf,
        Vec::new(),
    )
}

/// Line of the `<link>` or `<joint>` named `name` (0 when not found).
fn line_of(x: &Xml, tag: &str, name: &str) -> u32 {
    x.doc
        .root_element()
        .children()
        .find(|n| n.has_tag_name(tag) && n.attribute("name") == Some(name))
        .map_or(0, |n| x.line(n))
}

fn pose_of(p: &urdf_rs::Pose) -> Pose {
    pose_xyz_rpy(p.xyz.0, p.rpy.0)
}

fn body(x: &Xml, robot: &urdf_rs::Robot) -> Result<Body, VehicleError> {
    let source_name = x.source_name;
    let tree = LinkTree::new(robot, source_name)?;
    let mut links = Vec::with_capacity(robot.links.len());
    for link in &robot.links {
        let line = line_of(x, "link", &link.name);
        let pose = tree
            .pose_in_root(&link.name)
            .ok_or_else(|| VehicleError::Invalid {
                source_name: source_name.into(),
                element: format!("link {:?}", link.name),
                reason: "not connected to the root link".into(),
            })?;
        let m = link.inertial.mass.value;
        if !m.is_finite() || m < 0.0 {
            return Err(VehicleError::BadValue {
                source_name: source_name.into(),
                line,
                element: format!("link {:?} inertial/mass@value", link.name),
                value: m.to_string(),
                reason: "expected a finite mass ≥ 0 kg".into(),
            });
        }
        let i = &link.inertial.inertia;
        let inertia = Matrix3::new(
            i.ixx, i.ixy, i.ixz, i.ixy, i.iyy, i.iyz, i.ixz, i.iyz, i.izz,
        );
        if inertia.iter().any(|v| !v.is_finite()) {
            return Err(VehicleError::BadValue {
                source_name: source_name.into(),
                line,
                element: format!("link {:?} inertial/inertia", link.name),
                value: format!("{inertia:?}"),
                reason: "expected finite inertia entries (kg·m²)".into(),
            });
        }
        let inertial = (m > 0.0).then(|| Inertial {
            mass_kg: m,
            pose: pose * pose_of(&link.inertial.origin),
            inertia,
        });
        let collisions = link
            .collision
            .iter()
            .map(|c| (pose * pose_of(&c.origin), geometry(&c.geometry)))
            .collect();
        links.push(Link {
            name: link.name.clone(),
            line,
            pose,
            inertial,
            collisions,
        });
    }
    let joints = robot
        .joints
        .iter()
        .map(|j| Joint {
            name: j.name.clone(),
            line: line_of(x, "joint", &j.name),
            parent: j.parent.link.clone(),
            child: j.child.link.clone(),
            // The joint frame is the child link's frame.
            pose: tree
                .pose_in_root(&j.child.link)
                .unwrap_or_else(Pose::identity),
            axis: Vector3::new(j.axis.xyz[0], j.axis.xyz[1], j.axis.xyz[2]),
        })
        .collect();
    Ok(Body {
        name: robot.name.clone(),
        links,
        joints,
        default_link: Some(tree.root),
    })
}

fn geometry(g: &urdf_rs::Geometry) -> Geometry {
    match g {
        urdf_rs::Geometry::Box { size } => Geometry::Box(Vector3::new(size[0], size[1], size[2])),
        urdf_rs::Geometry::Sphere { radius } => Geometry::Sphere(*radius),
        urdf_rs::Geometry::Cylinder { radius, length } => Geometry::Cylinder(*radius, *length),
        urdf_rs::Geometry::Capsule { radius, length } => Geometry::Capsule(*radius, *length),
        urdf_rs::Geometry::Mesh { .. } => Geometry::Other,
    }
}

/// Parent relations of the URDF links, for composing poses.
struct LinkTree {
    root: String,
    /// child link → (parent link, pose of child in parent)
    parent: HashMap<String, (String, Pose)>,
    links: Vec<String>,
}

impl LinkTree {
    fn new(robot: &urdf_rs::Robot, source_name: &str) -> Result<Self, VehicleError> {
        let links: Vec<String> = robot.links.iter().map(|l| l.name.clone()).collect();
        let mut parent = HashMap::new();
        for j in &robot.joints {
            for name in [&j.parent.link, &j.child.link] {
                if !links.contains(name) {
                    return Err(VehicleError::Invalid {
                        source_name: source_name.into(),
                        element: format!("joint {:?}", j.name),
                        reason: format!("refers to unknown link {name:?}"),
                    });
                }
            }
            if parent
                .insert(
                    j.child.link.clone(),
                    (j.parent.link.clone(), pose_of(&j.origin)),
                )
                .is_some()
            {
                return Err(VehicleError::Invalid {
                    source_name: source_name.into(),
                    element: format!("joint {:?}", j.name),
                    reason: format!("link {:?} has two parent joints", j.child.link),
                });
            }
        }
        let roots: Vec<&String> = links.iter().filter(|l| !parent.contains_key(*l)).collect();
        let root = match roots.as_slice() {
            [r] => (*r).clone(),
            [] if links.is_empty() => {
                return Err(VehicleError::Invalid {
                    source_name: source_name.into(),
                    element: "robot".into(),
                    reason: "no <link>: a vehicle needs at least one link".into(),
                });
            }
            [] => {
                return Err(VehicleError::Invalid {
                    source_name: source_name.into(),
                    element: "robot".into(),
                    reason: "no root link: the joints form a cycle".into(),
                });
            }
            many => {
                return Err(VehicleError::Invalid {
                    source_name: source_name.into(),
                    element: "robot".into(),
                    reason: format!("several root links {many:?}: the links must form one tree"),
                });
            }
        };
        Ok(Self {
            root,
            parent,
            links,
        })
    }

    /// Pose of `link` in the root link's frame (FLU), or `None` for an unknown link.
    fn pose_in_root(&self, link: &str) -> Option<Pose> {
        if !self.links.iter().any(|l| l == link) {
            return None;
        }
        let mut pose = Pose::identity();
        let mut current = link.to_string();
        let mut guard = 0;
        while let Some((p, child_in_parent)) = self.parent.get(&current) {
            pose = child_in_parent * pose;
            current = p.clone();
            guard += 1;
            if guard > self.links.len() {
                return None;
            }
        }
        Some(pose)
    }
}
