//! The one entry point for vehicle files: [`load_vehicle`] / [`parse_vehicle`]
//! recognise the format by content (not by extension) and read it.
//!
//! | found | read as |
//! |---|---|
//! | `<robot>` | URDF ([`crate::urdf`]); plugins in `<gazebo><plugin>` |
//! | `<sdf version="1.6"…"1.9">` with one `<model>` | SDF ([`crate::sdf`]); plugins in `<model><plugin>` |
//! | a bare `<model>` with links | an SDF model, read with SDF 1.9 rules |
//!
//! In either format the hydrodynamics come from gz-sim's `Hydrodynamics`
//! system ([`crate::gz`]) or uuv_simulator's `UnderwaterObjectPlugin`
//! ([`crate::uuv`]), and the thrusters from gz-sim `Thruster` or uuv
//! `ThrusterPlugin` plugins. Anything else (binary data, an unexpanded xacro,
//! MJCF, an SDF world, a Gazebo `model.config`, other XML or text) is a
//! [`VehicleError::UnsupportedFormat`] that says what was found.

use std::path::Path;

use nalgebra::Vector3;
use roxmltree::{Document, Node};

use crate::assemble::assemble;
use crate::body::Body;
use crate::thrust_command::ThrustCommand;
use crate::warning::LoadWarning;
use crate::xml::Xml;
use crate::{HydrodynamicsSource, VehicleError, VehicleModel, plugins, sdf, urdf};

/// What [`VehicleError::UnsupportedFormat`] lists as supported.
pub const SUPPORTED_FORMATS: &str = "URDF (<robot>, xacro expanded) and SDF 1.6–1.9 models \
     (<sdf><model> or a bare <model>), with gz-sim Hydrodynamics and Thruster plugins or \
     uuv_simulator UnderwaterObjectPlugin and ThrusterPlugin plugins";

/// The file format a vehicle was read from.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum VehicleFormat {
    /// URDF (`<robot>`).
    Urdf,
    /// SDF: `version` is the `<sdf version>` attribute, or `"1.9"` for a bare
    /// `<model>` (read with SDF 1.9 rules).
    Sdf {
        /// The SDF version the file was read as.
        version: String,
    },
}

/// A vehicle file, read: the model, and what a user of the file should know.
#[derive(Debug, Clone, PartialEq)]
pub struct LoadedVehicle {
    /// The 4-DOF model.
    pub model: VehicleModel,
    /// The file format.
    pub format: VehicleFormat,
    /// Whose hydrodynamic plugin the coefficients came from.
    pub hydrodynamics: HydrodynamicsSource,
    /// Per thruster (same order as `model.thrusters`): the plugin's command
    /// interface, from which `f_min` and `f_max` were computed.
    pub thrust_commands: Vec<ThrustCommand>,
    /// gz-sim's `<default_current>`, converted from gz's ENU world frame to
    /// NED (`(x, y, z)_NED = (y, x, −z)_ENU`, m/s). It belongs to the world,
    /// not to the vehicle: the model does not use it, and a simulator that
    /// wants the file's current sets it in its world.
    pub default_current_ned_m_s: Option<Vector3<f64>>,
    /// What was dropped, ignored or assumed (see [`crate::reduce`] for the rule
    /// on dropped coefficients). Never printed by the library.
    pub warnings: Vec<LoadWarning>,
}

/// Reads and parses a vehicle file of any supported format (see [`parse_vehicle`]).
///
/// # Errors
/// [`VehicleError::Io`] if the file cannot be read,
/// [`VehicleError::UnsupportedFormat`] for binary data, otherwise as
/// [`parse_vehicle`].
pub fn load_vehicle(path: impl AsRef<Path>) -> Result<LoadedVehicle, VehicleError> {
    let path = path.as_ref();
    let bytes = std::fs::read(path).map_err(|source| VehicleError::Io {
        path: path.to_path_buf(),
        source,
    })?;
    let source_name = path.display().to_string();
    let text = match std::str::from_utf8(&bytes) {
        Ok(t) => t,
        Err(_) => return Err(unsupported(&source_name, describe_binary(&bytes))),
    };
    parse_vehicle(text, &source_name)
}

/// Parses vehicle-file text, recognising the format by content;
/// `source_name` (a path, or e.g. `"builtin:bluerov2"`) names it in errors.
///
/// # Errors
/// [`VehicleError::UnsupportedFormat`] when the text is no supported format
/// (saying what it is), [`VehicleError::Xml`] for malformed XML, and the
/// errors of the format readers (bad values with their line, unknown links
/// or joints, unsupported features).
pub fn parse_vehicle(text: &str, source_name: &str) -> Result<LoadedVehicle, VehicleError> {
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    if text.contains('\0') {
        return Err(unsupported(source_name, describe_binary(text.as_bytes())));
    }
    if !text.trim_start().starts_with('<') {
        return Err(unsupported(source_name, describe_text(text)));
    }
    let doc = parse_xml(text, source_name)?;
    let x = Xml {
        doc: &doc,
        source_name,
    };
    let root = doc.root_element();
    match root.tag_name().name() {
        "robot" => {
            if let Some(line) = xacro_line(&x, root) {
                return Err(unsupported(
                    source_name,
                    format!(
                        "an unexpanded xacro file (xacro elements or ${{…}}/$(…) expressions, \
                         line {line}); expand it first: `xacro FILE > FILE.urdf`"
                    ),
                ));
            }
            urdf::read(&x, text)
        }
        "sdf" => sdf::read_document(&x, root),
        "model" => sdf::read_bare_model(&x, root),
        _ => Err(unsupported_root(root, source_name)),
    }
}

/// Parses XML, or a [`VehicleError::Xml`] with the reader's position.
pub(crate) fn parse_xml<'input>(
    text: &'input str,
    source_name: &str,
) -> Result<Document<'input>, VehicleError> {
    Document::parse(text).map_err(|e| VehicleError::Xml {
        source_name: source_name.to_string(),
        message: e.to_string(),
    })
}

/// Plugins → model: shared by the URDF and SDF readers.
pub(crate) fn finish(
    x: &Xml,
    body: &Body,
    plugin_nodes: &[Node],
    seaband_nodes: &[Node],
    format: VehicleFormat,
    mut warnings: Vec<LoadWarning>,
) -> Result<LoadedVehicle, VehicleError> {
    let plugins = plugins::read(x, plugin_nodes, seaband_nodes)?;
    let a = assemble(body, plugins, x.source_name)?;
    warnings.extend(a.warnings);
    Ok(LoadedVehicle {
        model: a.model,
        format,
        hydrodynamics: a.hydrodynamics,
        thrust_commands: a.thrust_commands,
        default_current_ned_m_s: a.default_current_ned_m_s,
        warnings,
    })
}

pub(crate) fn unsupported(source_name: &str, found: String) -> VehicleError {
    VehicleError::UnsupportedFormat {
        source_name: source_name.into(),
        found,
        supported: SUPPORTED_FORMATS,
    }
}

/// The error for an XML document whose root is no vehicle format.
pub(crate) fn unsupported_root(root: Node, source_name: &str) -> VehicleError {
    let name = root.tag_name().name();
    let found = match name {
        "mujoco" => "an MJCF (MuJoCo) model, root <mujoco>".to_string(),
        "COLLADA" => "a COLLADA mesh, root <COLLADA>".to_string(),
        "sdf" => "an SDF file (read it with parse_vehicle / load_vehicle)".to_string(),
        "model" => "an SDF <model> (read it with parse_vehicle / load_vehicle)".to_string(),
        "robot" => "a URDF".to_string(),
        _ => format!("XML with root <{name}>"),
    };
    unsupported(source_name, found)
}

/// The line of the first xacro element, or of a `${…}` / `$(…)` expression.
fn xacro_line(x: &Xml, root: Node) -> Option<u32> {
    root.descendants()
        .find(|n| {
            (n.is_element()
                && (n.tag_name().namespace() == Some("http://www.ros.org/wiki/xacro")
                    || n.tag_name().namespace() == Some("http://ros.org/wiki/xacro")))
                || n.attributes().any(|a| is_expression(a.value()))
                || (n.is_text() && n.text().is_some_and(is_expression))
        })
        .map(|n| x.line(n))
}

fn is_expression(s: &str) -> bool {
    s.contains("${") || s.contains("$(")
}

fn describe_binary(bytes: &[u8]) -> String {
    let kind = if bytes.starts_with(&[0x1f, 0x8b]) {
        "a gzip archive"
    } else if bytes.starts_with(b"PK\x03\x04") {
        "a zip archive"
    } else if bytes.starts_with(b"\x7fELF") {
        "an ELF executable"
    } else if bytes.starts_with(b"glTF") {
        "a binary glTF mesh"
    } else {
        "binary data"
    };
    format!("{kind}, not text")
}

fn describe_text(text: &str) -> String {
    let first = text
        .lines()
        .map(str::trim)
        .find(|l| !l.is_empty())
        .unwrap_or("");
    let shown: String = first.chars().take(60).collect();
    let kind = if first.starts_with('{') {
        "JSON"
    } else if first.starts_with('[') || first.contains(" = ") {
        "TOML or INI (a seaband world file names its vehicle in [vehicle])"
    } else if first.starts_with("---") || first.contains(": ") {
        "YAML"
    } else if first.is_empty() {
        "an empty file"
    } else {
        "text that is not XML"
    };
    format!("{kind} (first line: {shown:?})")
}
