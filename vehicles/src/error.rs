//! Typed errors of the vehicle loader and the allocation.

use alloc::string::String;
#[cfg(feature = "std")]
use std::path::PathBuf;

/// Everything that can go wrong when loading a vehicle or building its allocation.
///
/// Every variant names the source (file path or the `source_name` given to
/// [`crate::parse_vehicle`]), and where it makes sense the line, the element
/// and the value.
#[derive(Debug, thiserror::Error)]
pub enum VehicleError {
    /// The file could not be read.
    #[cfg(feature = "std")]
    #[error("{path}: cannot read vehicle file: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The I/O error.
        #[source]
        source: std::io::Error,
    },
    /// The text is not well-formed XML (line and column from the XML reader).
    #[error("{source_name}: not well-formed XML: {message}")]
    Xml {
        /// File or source name.
        source_name: String,
        /// Reader message, including the position.
        message: String,
    },
    /// The URDF reader (urdf-rs) rejected the document.
    #[error("{source_name}: invalid URDF: {message}")]
    Urdf {
        /// File or source name.
        source_name: String,
        /// Reader message.
        message: String,
    },
    /// An element holds a value that is not a finite number, or out of range.
    #[error("{source_name}:{line}: <{element}> = {value:?}: {reason}")]
    BadValue {
        /// File or source name.
        source_name: String,
        /// 1-based line of the element (0 when unknown).
        line: u32,
        /// Element (or `element@attribute`) name.
        element: String,
        /// The offending text.
        value: String,
        /// What was expected.
        reason: String,
    },
    /// Something required is missing or inconsistent (unknown link or joint, ...).
    #[error("{source_name}: {element}: {reason}")]
    Invalid {
        /// File or source name.
        source_name: String,
        /// Element (or link/joint name) concerned.
        element: String,
        /// What is wrong.
        reason: String,
    },
    /// The file is not one of the supported vehicle formats (binary data,
    /// another XML format, an unexpanded xacro, an SDF world, ...).
    #[error("{source_name}: unsupported vehicle file: found {found}; supported: {supported}")]
    UnsupportedFormat {
        /// File or source name.
        source_name: String,
        /// What the file is (e.g. "an MJCF (MuJoCo) model, root `<mujoco>`").
        found: String,
        /// The supported formats ([`crate::SUPPORTED_FORMATS`]).
        supported: &'static str,
    },
    /// A supported format uses a feature seaband cannot read or model
    /// (`<include>`, nested models, a surface-vessel hydrodynamic model, ...).
    #[error("{source_name}:{line}: <{element}>: not supported: {reason}")]
    Unsupported {
        /// File or source name.
        source_name: String,
        /// 1-based line of the element (0 when unknown).
        line: u32,
        /// Element name.
        element: String,
        /// What is not supported, and what to do instead.
        reason: String,
    },
    /// The thrusters cannot produce every generalised force (`B Bᵀ` is singular).
    #[error("vehicle {vehicle:?}: thrust allocation impossible: {reason}")]
    Allocation {
        /// Vehicle name.
        vehicle: String,
        /// What is wrong (e.g. "B Bᵀ is singular: no thruster produces yaw").
        reason: String,
    },
}
