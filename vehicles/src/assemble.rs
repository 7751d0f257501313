//! From a [`Body`] and its [`Plugins`] to a [`VehicleModel`]: the body frame,
//! `M_RB`, the reduced hydrodynamics, the gz-sim flags, the thrusters, the
//! restoring force and the collision geometry.

use nalgebra::{Matrix4, Vector3};

use crate::body::{Body, Pose, unit_axis};
use crate::frames::vector_flu_to_frd;
use crate::gz::enu_to_ned;
use crate::plugins::{Plugins, ThrusterMount};
use crate::reduce::reduce;
use crate::thrust_command::ThrustCommand;
use crate::warning::{LoadWarning, WarningKind};
use crate::{AddedMassCoriolis, HydrodynamicsSource, Thruster, VehicleError, VehicleModel};

/// Standard gravity used for `W = m g` (and uuv's `B = ρ g ∇`) (m/s²).
pub const GRAVITY_M_S2: f64 = 9.81;

/// What [`assemble`] produces besides the model.
pub(crate) struct Assembled {
    pub model: VehicleModel,
    pub hydrodynamics: HydrodynamicsSource,
    pub thrust_commands: Vec<ThrustCommand>,
    pub default_current_ned_m_s: Option<Vector3<f64>>,
    pub warnings: Vec<LoadWarning>,
}

pub(crate) fn assemble(
    body: &Body,
    plugins: Plugins,
    source_name: &str,
) -> Result<Assembled, VehicleError> {
    let invalid = |element: &str, reason: String| VehicleError::Invalid {
        source_name: source_name.into(),
        element: element.into(),
        reason,
    };
    let mut warnings = plugins.warnings;
    let hydro = plugins.hydro.ok_or_else(|| {
        invalid(
            "plugin",
            "no hydrodynamics plugin: added mass and damping are required (gz-sim \
             Hydrodynamics, gz::sim::systems::Hydrodynamics, or uuv_simulator's \
             libuuv_underwater_object_ros_plugin.so)"
                .into(),
        )
    })?;

    // The body frame.
    let reference = match (&hydro.link, &body.default_link) {
        (Some(l), _) => l.clone(),
        (None, Some(root)) => root.clone(),
        (None, None) => {
            return Err(invalid(
                &format!("line {}: Hydrodynamics", hydro.line),
                "missing <link_name> (gz-sim applies no hydrodynamics without it)".into(),
            ));
        }
    };
    let element = match hydro.source {
        HydrodynamicsSource::GzSim => "Hydrodynamics/link_name",
        HydrodynamicsSource::UuvSimulator => "UnderwaterObjectPlugin/link@name",
    };
    let ref_link = body
        .link(&reference)
        .ok_or_else(|| invalid(element, format!("unknown link {reference:?}")))?;
    let body_from_model: Pose = ref_link.pose.inverse();

    let rigid = body.rigid_body(&body_from_model, source_name)?;

    // Hydrodynamics, and what the gz-sim flags switch off.
    let (reduced, dropped) = reduce(&hydro.terms, &rigid.diagonal6());
    warnings.extend(dropped);
    let file_m_a = reduced.m_a;
    let (m_a, added_mass_coriolis) = match (hydro.disable_added_mass, hydro.disable_coriolis) {
        (false, false) => (file_m_a, AddedMassCoriolis::FromAddedMass),
        (false, true) => (file_m_a, AddedMassCoriolis::Off),
        (true, true) => (Matrix4::zeros(), AddedMassCoriolis::FromAddedMass),
        (true, false) if file_m_a == Matrix4::zeros() => {
            (file_m_a, AddedMassCoriolis::FromAddedMass)
        }
        (true, false) => (Matrix4::zeros(), AddedMassCoriolis::FromMatrix(file_m_a)),
    };

    // Thrusters.
    let mut thrusters = Vec::with_capacity(plugins.thrusters.len());
    let mut thrust_commands = Vec::with_capacity(plugins.thrusters.len());
    for t in plugins.thrusters {
        let joint_name = match &t.mount {
            ThrusterMount::Joint(j) | ThrusterMount::Link { joint: j, .. } => j,
        };
        let joint = body.joint(joint_name).ok_or_else(|| {
            invalid(
                &format!("line {}: thruster joint", t.line),
                format!("no joint named {joint_name:?}"),
            )
        })?;
        let axis = unit_axis(joint, source_name)?;
        let (position_model, direction_model) = match &t.mount {
            ThrusterMount::Joint(_) => {
                let child = body.link(&joint.child).ok_or_else(|| {
                    invalid(
                        &format!("joint {:?}", joint.name),
                        format!("its child {:?} is not a link of the model", joint.child),
                    )
                })?;
                (child.pose.translation.vector, joint.pose.rotation * axis)
            }
            ThrusterMount::Link { link, .. } => {
                let l = body.link(link).ok_or_else(|| {
                    invalid(
                        &format!("line {}: linkName", t.line),
                        format!("no link named {link:?}"),
                    )
                })?;
                let at = match &l.inertial {
                    Some(i) => i.pose.translation.vector,
                    None => l.pose.translation.vector,
                };
                (at, l.pose.rotation * axis)
            }
        };
        let (f_min, f_max) = t.command.force_range_n();
        if !(f_min.is_finite() && f_max.is_finite()) {
            return Err(VehicleError::Invalid {
                source_name: source_name.into(),
                element: format!("line {}: thruster {:?}", t.line, t.name),
                reason: format!(
                    "its force is unbounded ([{f_min}, {f_max}] N): seaband's model needs \
                     finite limits; give <thrustMin>/<thrustMax> (N) or <clampMin>/<clampMax>"
                ),
            });
        }
        if f_min >= f_max {
            return Err(VehicleError::Invalid {
                source_name: source_name.into(),
                element: format!("line {}: thruster {:?}", t.line, t.name),
                reason: format!("its force range [{f_min}, {f_max}] N is empty"),
            });
        }
        let position = body_from_model * nalgebra::Point3::from(position_model);
        let direction = body_from_model.rotation * direction_model;
        thrusters.push(Thruster {
            name: t.name.clone(),
            position_body: vector_flu_to_frd(&position.coords),
            direction_body: vector_flu_to_frd(&direction),
            f_min,
            f_max,
            rate_limit_n_per_s: t.rate_limit,
        });
        thrust_commands.push(t.command);
    }

    // Restoring force.
    let ext = &plugins.seaband;
    let weight_n = ext.weight_n.unwrap_or(rigid.mass_kg * GRAVITY_M_S2);
    let ext_buoyancy = match (ext.buoyancy_n, ext.net_buoyancy_n) {
        (Some(b), None) => Some(b),
        (None, Some(net)) => Some(weight_n + net),
        (None, None) => None,
        (Some(_), Some(_)) => {
            return Err(invalid(
                &format!("line {}: seaband", ext.line),
                "give either <buoyancy_n> or <net_buoyancy_n>, not both".into(),
            ));
        }
    };
    let buoyancy_n = match (&hydro.buoyancy, ext_buoyancy) {
        (None, Some(b)) => b,
        (None, None) => weight_n,
        (Some(uuv), Some(_)) if uuv.has_volume || uuv.neutrally_buoyant => {
            return Err(invalid(
                &format!("line {}: seaband", ext.line),
                format!(
                    "buoyancy given twice: by <seaband> and by the uuv link (line {})",
                    uuv.line
                ),
            ));
        }
        (Some(_), Some(b)) => b,
        (Some(uuv), None) => {
            if uuv.neutrally_buoyant {
                // uuv_simulator: the link's own weight (V = m_link / ρ).
                ref_link.inertial.as_ref().map_or(0.0, |i| i.mass_kg) * GRAVITY_M_S2
            } else {
                if !uuv.has_volume {
                    warnings.push(LoadWarning {
                        line: uuv.line,
                        element: "volume".into(),
                        kind: WarningKind::Assumed {
                            reason: "no <volume> and not neutrally buoyant: uuv_simulator \
                                     applies no buoyancy (B = 0)"
                                .into(),
                        },
                    });
                }
                uuv.fluid_density * GRAVITY_M_S2 * uuv.volume_m3
            }
        }
    };

    // M = M_RB + M_A must be positive definite (its symmetric part), or
    // Eq. (1) has no physical solution.
    let m = rigid.m_rb() + m_a;
    if (0.5 * (m + m.transpose())).cholesky().is_none() {
        return Err(invalid(
            "added mass",
            format!(
                "the mass matrix M = M_RB + M_A over [u, v, w, r] is not positive definite: \
                 M = {:?}",
                m.as_slice()
            ),
        ));
    }

    let model = VehicleModel {
        name: body.name.clone(),
        m_rb: rigid.m_rb(),
        m_a,
        added_mass_coriolis,
        d_linear: reduced.d_linear,
        d_quadratic: reduced.d_quadratic,
        weight_n,
        buoyancy_n,
        thrusters,
        collision: body.collision_shapes(&body_from_model),
    };
    Ok(Assembled {
        model,
        hydrodynamics: hydro.source,
        thrust_commands,
        default_current_ned_m_s: hydro.default_current_enu.as_ref().map(enu_to_ned),
        warnings,
    })
}
