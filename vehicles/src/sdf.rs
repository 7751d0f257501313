//! SDF 1.6–1.9 `<model>` files: links, joints and frames with SDF's pose
//! semantics, inertials with SDF's defaults, collision geometry, and the
//! model's `<plugin>` elements (gz-sim or uuv_simulator, see [`crate::load`]).
//!
//! Poses are resolved in the model frame (`__model__`):
//! * `<link><pose>` is relative to the model frame, `<joint><pose>` to the
//!   child link, `<frame><pose>` to its `attached_to` (else the model frame),
//!   `<collision><pose>` to its link; `relative_to` (SDF 1.7+) names another
//!   link, joint or frame. `rotation_format="quat_xyzw"` and `degrees="true"`
//!   (SDF 1.9) are read. The SDF ≤ 1.6 `frame` attribute is not supported;
//! * `<inertial><pose>` is relative to its link; `<inertial>` defaults are
//!   SDF's (mass 1 kg, `ixx = iyy = izz = 1` kg·m²), and a link without
//!   `<inertial>` gets them too, as in gz-sim (reported as a warning);
//! * a joint axis `<xyz>` (default `0 0 1`) is in the joint frame, or in the
//!   frame named by `expressed_in` (1.7+), or in the model frame with
//!   `<use_parent_model_frame>true` (1.6).
//!
//! `<include>` and nested `<model>`s are not supported (seaband reads one
//! self-contained file); neither are SDF 1.11's automatic inertia and
//! `<fluid_added_mass>`.

use std::collections::BTreeMap;

use nalgebra::{Matrix3, Quaternion, UnitQuaternion, Vector3};
use roxmltree::Node;

use crate::VehicleError;
use crate::body::{Body, Geometry, Inertial, Joint, Link, Pose, pose_xyz_rpy};
use crate::load::{self, LoadedVehicle, VehicleFormat};
use crate::warning::{LoadWarning, WarningKind};
use crate::xml::Xml;

/// `<sdf version="…">` with exactly one `<model>`.
pub(crate) fn read_document(x: &Xml, root: Node) -> Result<LoadedVehicle, VehicleError> {
    let version = root.attribute("version").unwrap_or("").trim().to_string();
    let mut warnings = Vec::new();
    match parse_version(&version) {
        Some((1, minor)) if (6..=9).contains(&minor) => {}
        Some((1, minor)) if minor > 9 => warnings.push(LoadWarning {
            line: x.line(root),
            element: "sdf@version".into(),
            kind: WarningKind::Assumed {
                reason: format!("SDF {version} read with SDF 1.9 rules"),
            },
        }),
        Some(_) => {
            return Err(load::unsupported(
                x.source_name,
                format!(
                    "SDF {version} (its pose frames differ from 1.6+; convert it with \
                     `gz sdf -p FILE`)"
                ),
            ));
        }
        None => {
            return Err(x.bad(
                root,
                &version,
                "expected an SDF version attribute such as version=\"1.9\"",
            ));
        }
    }
    if let Some(world) = Xml::child(root, "world") {
        return Err(load::unsupported(
            x.source_name,
            format!(
                "an SDF world (<world name={:?}>, line {}): give the vehicle's model file",
                world.attribute("name").unwrap_or(""),
                x.line(world)
            ),
        ));
    }
    let models: Vec<Node> = Xml::elements(root)
        .filter(|n| n.has_tag_name("model"))
        .collect();
    let model = match models.as_slice() {
        [m] => *m,
        [] => {
            return Err(load::unsupported(
                x.source_name,
                "an SDF file without a <model>".into(),
            ));
        }
        [_, second, ..] => {
            return Err(x.unsupported(
                *second,
                "several <model>s in one file: one vehicle per file",
            ));
        }
    };
    read_model(x, model, VehicleFormat::Sdf { version }, warnings)
}

/// A `<model>` at the root: an SDF model, read with SDF 1.9 rules. A Gazebo
/// `model.config` (also rooted at `<model>`) is recognised and refused.
pub(crate) fn read_bare_model(x: &Xml, root: Node) -> Result<LoadedVehicle, VehicleError> {
    if Xml::child(root, "link").is_none() && Xml::child(root, "sdf").is_some() {
        let sdf = Xml::child(root, "sdf").map(Xml::text).unwrap_or_default();
        return Err(load::unsupported(
            x.source_name,
            format!("a Gazebo model.config: load the SDF file it names ({sdf:?})"),
        ));
    }
    read_model(
        x,
        root,
        VehicleFormat::Sdf {
            version: "1.9".into(),
        },
        Vec::new(),
    )
}

fn parse_version(v: &str) -> Option<(u32, u32)> {
    let (major, minor) = v.split_once('.')?;
    Some((major.parse().ok()?, minor.parse().ok()?))
}

/// A frame of the model's frame graph: a pose relative to another frame.
struct FrameDef<'a, 'input> {
    pose: Pose,
    relative_to: String,
    node: Node<'a, 'input>,
}

const MODEL_FRAME: &str = "__model__";

struct Frames<'a, 'input> {
    defs: BTreeMap<String, FrameDef<'a, 'input>>,
}

impl Frames<'_, '_> {
    /// Pose of frame `name` in the model frame.
    fn resolve(&self, x: &Xml, name: &str, at: Node) -> Result<Pose, VehicleError> {
        let mut pose = Pose::identity();
        let mut current = name;
        for _ in 0..=self.defs.len() {
            if current == MODEL_FRAME {
                return Ok(pose);
            }
            let Some(def) = self.defs.get(current) else {
                return Err(if current == "world" {
                    x.unsupported(at, "a pose relative to the world: give poses in the model")
                } else {
                    x.invalid(
                        at,
                        "pose@relative_to",
                        format!("no link, joint or frame named {current:?} in the model"),
                    )
                });
            };
            pose = def.pose * pose;
            current = &def.relative_to;
        }
        Err(x.invalid(
            at,
            "pose@relative_to",
            format!("the poses relative to {name:?} form a cycle"),
        ))
    }

    /// Pose of a `<pose>` element relative to `default` (or its `relative_to`).
    fn pose_in_model(
        &self,
        x: &Xml,
        pose_el: Option<Node>,
        default: &str,
        at: Node,
    ) -> Result<Pose, VehicleError> {
        let (pose, relative_to) = read_pose(x, pose_el)?;
        let base = relative_to.as_deref().unwrap_or(default);
        Ok(self.resolve(x, base, pose_el.unwrap_or(at))? * pose)
    }
}

/// A `<pose>`: the transform and its `relative_to`, if any.
fn read_pose(x: &Xml, el: Option<Node>) -> Result<(Pose, Option<String>), VehicleError> {
    let Some(el) = el else {
        return Ok((Pose::identity(), None));
    };
    if el.attribute("frame").is_some_and(|f| !f.trim().is_empty()) {
        return Err(x.unsupported(
            el,
            "the SDF ≤ 1.6 pose@frame attribute; convert the file with `gz sdf -p FILE` \
             (it writes relative_to)",
        ));
    }
    let relative_to = el
        .attribute("relative_to")
        .map(str::trim)
        .filter(|s| !s.is_empty())
        .map(String::from);
    let text = Xml::text(el);
    if text.is_empty() {
        return Ok((Pose::identity(), relative_to));
    }
    let format = el.attribute("rotation_format").unwrap_or("euler_rpy");
    let degrees = matches!(el.attribute("degrees"), Some("true" | "1"));
    let pose = match format {
        "euler_rpy" => {
            let v = x.numbers(el, &[6])?;
            let k = if degrees {
                std::f64::consts::PI / 180.0
            } else {
                1.0
            };
            pose_xyz_rpy([v[0], v[1], v[2]], [v[3] * k, v[4] * k, v[5] * k])
        }
        "quat_xyzw" => {
            let v = x.numbers(el, &[7])?;
            let q = Quaternion::new(v[6], v[3], v[4], v[5]);
            if q.norm() < 1e-9 {
                return Err(x.bad(el, &text, "the quaternion is zero"));
            }
            Pose::from_parts(
                nalgebra::Translation3::new(v[0], v[1], v[2]),
                UnitQuaternion::from_quaternion(q),
            )
        }
        other => {
            return Err(x.bad(el, other, "expected rotation_format euler_rpy or quat_xyzw"));
        }
    };
    Ok((pose, relative_to))
}

fn name_of(x: &Xml, el: Node) -> Result<String, VehicleError> {
    el.attribute("name")
        .map(str::trim)
        .filter(|n| !n.is_empty())
        .map(String::from)
        .ok_or_else(|| x.invalid(el, el.tag_name().name(), "missing the name attribute"))
}

fn read_model(
    x: &Xml,
    model: Node,
    format: VehicleFormat,
    mut warnings: Vec<LoadWarning>,
) -> Result<LoadedVehicle, VehicleError> {
    let name = name_of(x, model)?;
    for c in Xml::elements(model) {
        match c.tag_name().name() {
            "include" => {
                return Err(x.unsupported(
                    c,
                    "<include> is not expanded: seaband reads one self-contained file (`gz sdf \
                     -p FILE` writes one)",
                ));
            }
            "model" => {
                return Err(x.unsupported(c, "nested models: give the vehicle as one model"));
            }
            "static" if x.boolean(c)? => warnings.push(LoadWarning {
                line: x.line(c),
                element: "static".into(),
                kind: WarningKind::Assumed {
                    reason: "a static model does not move in gz-sim; read as a free vehicle".into(),
                },
            }),
            _ => {}
        }
    }

    // The frame graph: links, joints and explicit frames.
    let mut frames = Frames {
        defs: BTreeMap::new(),
    };
    for c in Xml::elements(model) {
        let tag = c.tag_name().name();
        if !matches!(tag, "link" | "joint" | "frame") {
            continue;
        }
        let name = name_of(x, c)?;
        let (pose, relative_to) = read_pose(x, Xml::child(c, "pose"))?;
        let default = match tag {
            "link" => MODEL_FRAME.to_string(),
            "joint" => Xml::child(c, "child")
                .map(Xml::text)
                .filter(|s| !s.is_empty())
                .ok_or_else(|| x.invalid(c, &format!("joint {name:?}"), "missing <child>"))?,
            _ => c
                .attribute("attached_to")
                .map(str::trim)
                .filter(|s| !s.is_empty())
                .unwrap_or(MODEL_FRAME)
                .to_string(),
        };
        let def = FrameDef {
            pose,
            relative_to: relative_to.unwrap_or(default),
            node: c,
        };
        if let Some(first) = frames.defs.insert(name.clone(), def) {
            return Err(x.invalid(
                c,
                tag,
                format!(
                    "the name {name:?} is used twice (first on line {}): links, joints and \
                     frames need unique names",
                    x.line(first.node)
                ),
            ));
        }
    }

    let mut links = Vec::new();
    let mut joints = Vec::new();
    for c in Xml::elements(model) {
        match c.tag_name().name() {
            "link" => links.push(read_link(x, &frames, c, &mut warnings)?),
            "joint" => joints.push(read_joint(x, &frames, c)?),
            _ => {}
        }
    }
    if links.is_empty() {
        return Err(x.invalid(
            model,
            "model",
            "no <link>: a vehicle needs at least one link",
        ));
    }
    let body = Body {
        name,
        links,
        joints,
        default_link: None,
    };
    let plugins: Vec<Node> = Xml::elements(model)
        .filter(|n| n.has_tag_name("plugin"))
        .collect();
    // The seaband element, with or without a namespace prefix (sdformat
    // copies prefixed custom elements without a warning).
    let seaband: Vec<Node> = Xml::elements(model)
        .filter(|n| n.tag_name().name() == "seaband")
        .collect();
    load::finish(x, &body, &plugins, &seaband, format, warnings)
}

fn read_link(
    x: &Xml,
    frames: &Frames,
    el: Node,
    warnings: &mut Vec<LoadWarning>,
) -> Result<Link, VehicleError> {
    let name = name_of(x, el)?;
    let pose = frames.resolve(x, &name, el)?;
    let inertial = match Xml::child(el, "inertial") {
        Some(i) => read_inertial(x, i, &pose)?,
        None => {
            warnings.push(LoadWarning {
                line: x.line(el),
                element: format!("link {name:?}"),
                kind: WarningKind::Assumed {
                    reason: "no <inertial>: SDF's default 1 kg and unit inertia at the link \
                             origin apply, as in gz-sim"
                        .into(),
                },
            });
            Some(Inertial {
                mass_kg: 1.0,
                pose,
                inertia: Matrix3::identity(),
            })
        }
    };
    let mut collisions = Vec::new();
    for c in Xml::elements(el).filter(|n| n.has_tag_name("collision")) {
        let at = frames.pose_in_model(x, Xml::child(c, "pose"), &name, c)?;
        let g = match Xml::child(c, "geometry") {
            Some(g) => read_geometry(x, g)?,
            None => Geometry::Other,
        };
        collisions.push((at, g));
    }
    Ok(Link {
        name,
        line: x.line(el),
        pose,
        inertial: inertial.filter(|i| i.mass_kg > 0.0),
        collisions,
    })
}

fn read_inertial(x: &Xml, el: Node, link_pose: &Pose) -> Result<Option<Inertial>, VehicleError> {
    if el
        .attribute("auto")
        .is_some_and(|a| a == "true" || a == "1")
    {
        return Err(x.unsupported(
            el,
            "automatic inertia (SDF 1.11): give <mass> and <inertia>",
        ));
    }
    if let Some(f) = Xml::child(el, "fluid_added_mass") {
        return Err(x.unsupported(
            f,
            "<fluid_added_mass> (SDF 1.11): give the added mass in the Hydrodynamics plugin \
             (xDotU, ...)",
        ));
    }
    let pose_el = Xml::child(el, "pose");
    if let Some(p) = pose_el.filter(|p| p.attribute("relative_to").is_some()) {
        return Err(x.unsupported(
            p,
            "inertial/pose@relative_to (SDF: the inertial pose is relative to its link)",
        ));
    }
    let (pose, _) = read_pose(x, pose_el)?;
    let mass_kg = match Xml::child(el, "mass") {
        Some(m) => x.number(m)?,
        None => 1.0,
    };
    if mass_kg < 0.0 {
        let m = Xml::child(el, "mass").unwrap_or(el);
        return Err(x.bad(m, &mass_kg.to_string(), "expected a mass ≥ 0 kg"));
    }
    let mut i = [1.0, 1.0, 1.0, 0.0, 0.0, 0.0]; // ixx iyy izz ixy ixz iyz
    if let Some(inertia) = Xml::child(el, "inertia") {
        for (k, name) in ["ixx", "iyy", "izz", "ixy", "ixz", "iyz"]
            .iter()
            .enumerate()
        {
            if let Some(c) = Xml::child(inertia, name) {
                i[k] = x.number(c)?;
            }
        }
    }
    let inertia = Matrix3::new(i[0], i[3], i[4], i[3], i[1], i[5], i[4], i[5], i[2]);
    Ok(Some(Inertial {
        mass_kg,
        pose: link_pose * pose,
        inertia,
    }))
}

fn read_geometry(x: &Xml, g: Node) -> Result<Geometry, VehicleError> {
    let Some(shape) = Xml::elements(g).next() else {
        return Ok(Geometry::Other);
    };
    let len = |name: &str| -> Result<f64, VehicleError> {
        let c = Xml::child(shape, name).ok_or_else(|| {
            x.invalid(shape, shape.tag_name().name(), format!("missing <{name}>"))
        })?;
        let v = x.number(c)?;
        if v < 0.0 {
            return Err(x.bad(c, &v.to_string(), "expected a length ≥ 0 m"));
        }
        Ok(v)
    };
    Ok(match shape.tag_name().name() {
        "box" => {
            let c = Xml::child(shape, "size")
                .ok_or_else(|| x.invalid(shape, "box", "missing <size>"))?;
            let s = x.vector3(c)?;
            if s.iter().any(|v| *v < 0.0) {
                return Err(x.bad(c, &Xml::text(c), "expected sizes ≥ 0 m"));
            }
            Geometry::Box(s)
        }
        "sphere" => Geometry::Sphere(len("radius")?),
        "cylinder" => Geometry::Cylinder(len("radius")?, len("length")?),
        "capsule" => Geometry::Capsule(len("radius")?, len("length")?),
        _ => Geometry::Other,
    })
}

fn read_joint(x: &Xml, frames: &Frames, el: Node) -> Result<Joint, VehicleError> {
    let name = name_of(x, el)?;
    let text_of = |tag: &str| Xml::child(el, tag).map(Xml::text).unwrap_or_default();
    let pose = frames.resolve(x, &name, el)?;
    let mut axis = Vector3::z();
    if let Some(a) = Xml::child(el, "axis")
        && let Some(xyz) = Xml::child(a, "xyz")
    {
        let v = x.vector3(xyz)?;
        let parent_model_frame = match Xml::child(a, "use_parent_model_frame") {
            Some(u) => x.boolean(u)?,
            None => false,
        };
        let expressed_in = xyz
            .attribute("expressed_in")
            .map(str::trim)
            .filter(|s| !s.is_empty() && *s != name);
        axis = match (expressed_in, parent_model_frame) {
            (Some(frame), _) => {
                let r = frames.resolve(x, frame, xyz)?.rotation;
                pose.rotation.inverse() * (r * v)
            }
            (None, true) => pose.rotation.inverse() * v,
            (None, false) => v,
        };
    }
    Ok(Joint {
        name,
        line: x.line(el),
        parent: text_of("parent"),
        child: text_of("child"),
        pose,
        axis,
    })
}
