//! What the simulator plugins of a vehicle file say, whichever file format
//! carries them: the hydrodynamics (gz-sim `Hydrodynamics` or uuv_simulator
//! `UnderwaterObjectPlugin`), the thrusters (gz-sim `Thruster` or uuv
//! `ThrusterPlugin`) and the seaband extension element.
//!
//! URDF files carry plugins in `<gazebo><plugin>`, SDF files in
//! `<model><plugin>`; the readers here see only the `<plugin>` elements.

use nalgebra::Vector3;
use roxmltree::Node;

use crate::reduce::Term;
use crate::thrust_command::ThrustCommand;
use crate::warning::{LoadWarning, WarningKind};
use crate::xml::Xml;
use crate::{VehicleError, gz, uuv};

/// Which simulator's hydrodynamics the file uses.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum HydrodynamicsSource {
    /// gz-sim's `Hydrodynamics` system (also the older `ignition-gazebo` name).
    GzSim,
    /// uuv_simulator's `UnderwaterObjectPlugin` (`<hydrodynamic_model>` `fossen`).
    UuvSimulator,
}

/// Buoyancy as uuv_simulator's plugin defines it: `B = ρ g ∇`.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct UuvBuoyancy {
    /// `<volume>` (m³; 0 when absent, as in uuv_simulator).
    pub volume_m3: f64,
    /// The plugin's `<fluid_density>` (kg/m³, default 1028).
    pub fluid_density: f64,
    /// `<neutrally_buoyant>`: `B` equals the link's weight.
    pub neutrally_buoyant: bool,
    /// Whether `<volume>` was given.
    pub has_volume: bool,
    pub line: u32,
}

/// The hydrodynamic plugin's content.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Hydro {
    pub source: HydrodynamicsSource,
    /// The link whose frame is the body frame (`<link_name>`, uuv `<link name>`).
    pub link: Option<String>,
    /// Its coefficients, body FRD, model sign convention.
    pub terms: Vec<Term>,
    /// gz-sim `<disable_added_mass>`.
    pub disable_added_mass: bool,
    /// gz-sim `<disable_coriolis>`.
    pub disable_coriolis: bool,
    /// gz-sim `<default_current>` (m/s, gz world frame, ENU).
    pub default_current_enu: Option<Vector3<f64>>,
    /// uuv buoyancy.
    pub buoyancy: Option<UuvBuoyancy>,
    pub line: u32,
}

/// Where a thruster sits and points.
#[derive(Debug, Clone, PartialEq)]
pub(crate) enum ThrusterMount {
    /// gz-sim: the force acts at the joint's child-link origin, along the
    /// joint axis (`Thruster.cc`: `AddWorldWrench` at the link origin).
    Joint(String),
    /// uuv_simulator: the force acts at the link's centre of mass, along the
    /// joint axis taken in the link frame (`AddRelativeForce`).
    Link { link: String, joint: String },
}

/// One thruster plugin.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct ThrusterSpec {
    /// The thruster's name (its joint).
    pub name: String,
    pub mount: ThrusterMount,
    pub command: ThrustCommand,
    /// `<seaband_rate_limit_n_per_s>` (N/s).
    pub rate_limit: Option<f64>,
    /// uuv `<thrusterID>`: thrusters are ordered by it.
    pub id: Option<i64>,
    pub line: u32,
}

/// The seaband extension element (`<seaband>`).
#[derive(Debug, Clone, Default, PartialEq)]
pub(crate) struct SeabandExt {
    pub weight_n: Option<f64>,
    pub buoyancy_n: Option<f64>,
    pub net_buoyancy_n: Option<f64>,
    pub line: u32,
}

/// Everything the plugins of one file say.
#[derive(Debug, Clone, Default, PartialEq)]
pub(crate) struct Plugins {
    pub hydro: Option<Hydro>,
    pub thrusters: Vec<ThrusterSpec>,
    pub seaband: SeabandExt,
    pub warnings: Vec<LoadWarning>,
}

/// What a `<plugin>` element is, from its `name` and `filename`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum PluginKind {
    GzHydrodynamics,
    GzThruster,
    UuvUnderwaterObject,
    UuvThruster,
    /// Plugins that apply forces seaband does not model (lift/drag, fins).
    UnmodelledForces,
    Other,
}

fn classify(name: &str, filename: &str) -> PluginKind {
    let file = filename.to_ascii_lowercase();
    if name.ends_with("::Hydrodynamics") || file.contains("hydrodynamics-system") {
        PluginKind::GzHydrodynamics
    } else if name.ends_with("systems::Thruster") || file.contains("-thruster-system") {
        PluginKind::GzThruster
    } else if file.contains("uuv_underwater_object") {
        PluginKind::UuvUnderwaterObject
    } else if file.contains("uuv_thruster") {
        PluginKind::UuvThruster
    } else if name.ends_with("::LiftDrag")
        || file.contains("lift-drag-system")
        || file.contains("uuv_fin")
    {
        PluginKind::UnmodelledForces
    } else {
        PluginKind::Other
    }
}

/// Reads every plugin and seaband element, in file order.
pub(crate) fn read(x: &Xml, plugins: &[Node], seaband: &[Node]) -> Result<Plugins, VehicleError> {
    let mut out = Plugins::default();
    for &el in plugins {
        let name = el.attribute("name").unwrap_or("");
        let file = el.attribute("filename").unwrap_or("");
        let kind = classify(name, file);
        match kind {
            PluginKind::GzHydrodynamics | PluginKind::UuvUnderwaterObject => {
                if let Some(first) = &out.hydro {
                    return Err(x.invalid(
                        el,
                        "plugin",
                        format!(
                            "a second hydrodynamics plugin (the first is on line {}): one per \
                             vehicle",
                            first.line
                        ),
                    ));
                }
                out.hydro = Some(if kind == PluginKind::GzHydrodynamics {
                    gz::read_hydrodynamics(x, el, &mut out.warnings)?
                } else {
                    uuv::read_underwater_object(x, el, &mut out.warnings)?
                });
            }
            PluginKind::GzThruster => {
                out.thrusters
                    .push(gz::read_thruster(x, el, &mut out.warnings)?)
            }
            PluginKind::UuvThruster => {
                out.thrusters
                    .push(uuv::read_thruster(x, el, &mut out.warnings)?)
            }
            PluginKind::UnmodelledForces => out.warnings.push(LoadWarning {
                line: x.line(el),
                element: format!("plugin {name} ({file})"),
                kind: WarningKind::Ignored {
                    reason: "fin lift and drag are not in the 4-DOF model".into(),
                },
            }),
            PluginKind::Other => {}
        }
    }
    // uuv_simulator addresses thrusters by <thrusterID>: keep that order.
    if out.thrusters.iter().any(|t| t.id.is_some()) {
        let mut ids: Vec<(i64, u32)> = out
            .thrusters
            .iter()
            .filter_map(|t| t.id.map(|id| (id, t.line)))
            .collect();
        ids.sort();
        if let Some(w) = ids.windows(2).find(|w| w[0].0 == w[1].0) {
            return Err(VehicleError::Invalid {
                source_name: x.source_name.into(),
                element: format!("lines {} and {}: thrusterID", w[0].1, w[1].1),
                reason: format!("two thrusters with thrusterID {}", w[0].0),
            });
        }
        // Stable: gz-sim thrusters (no id) keep their place after the uuv ones.
        out.thrusters.sort_by_key(|t| t.id.unwrap_or(i64::MAX));
    }
    for &el in seaband {
        read_seaband(x, el, &mut out.seaband)?;
    }
    Ok(out)
}

/// `<seaband>`: `weight_n`, `buoyancy_n` or `net_buoyancy_n`; strict.
fn read_seaband(x: &Xml, el: Node, s: &mut SeabandExt) -> Result<(), VehicleError> {
    s.line = x.line(el);
    for c in Xml::elements(el) {
        let v = x.number(c)?;
        let tag = c.tag_name().name();
        let slot = match tag {
            "weight_n" => &mut s.weight_n,
            "buoyancy_n" => &mut s.buoyancy_n,
            "net_buoyancy_n" => &mut s.net_buoyancy_n,
            other => {
                return Err(x.invalid(
                    c,
                    &format!("seaband/{other}"),
                    "unknown element (expected weight_n, buoyancy_n or net_buoyancy_n)",
                ));
            }
        };
        if tag != "net_buoyancy_n" && v < 0.0 {
            return Err(x.bad(c, &v.to_string(), "expected a force ≥ 0 N"));
        }
        if slot.is_some() {
            return Err(x.invalid(c, &format!("seaband/{tag}"), "given twice"));
        }
        *slot = Some(v);
    }
    Ok(())
}

/// A warning for an element of a plugin that does not enter the model.
pub(crate) fn ignored(x: &Xml, node: Node, reason: &str) -> LoadWarning {
    LoadWarning {
        line: x.line(node),
        element: node.tag_name().name().into(),
        kind: WarningKind::Ignored {
            reason: reason.into(),
        },
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn plugin_names_old_and_new() {
        use PluginKind::*;
        for (n, f, k) in [
            (
                "gz::sim::systems::Hydrodynamics",
                "gz-sim-hydrodynamics-system",
                GzHydrodynamics,
            ),
            (
                "ignition::gazebo::systems::Hydrodynamics",
                "libignition-gazebo6-hydrodynamics-system.so",
                GzHydrodynamics,
            ),
            (
                "gz::sim::systems::Thruster",
                "gz-sim-thruster-system",
                GzThruster,
            ),
            ("", "ignition-gazebo-thruster-system", GzThruster),
            ("", "gz-sim-spacecraft-thruster-model-system", Other),
            (
                "uuv_plugin",
                "libuuv_underwater_object_ros_plugin.so",
                UuvUnderwaterObject,
            ),
            ("t0", "libuuv_thruster_ros_plugin.so", UuvThruster),
            (
                "gz::sim::systems::LiftDrag",
                "gz-sim-lift-drag-system",
                UnmodelledForces,
            ),
            ("ArduPilotPlugin", "libArduPilotPlugin.so", Other),
        ] {
            assert_eq!(classify(n, f), k, "{n} {f}");
        }
    }
}
