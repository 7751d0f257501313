//! gz-sim's `Hydrodynamics` and `Thruster` systems (also their older
//! `ignition-gazebo` names), as gz-sim's own sources read them.
//!
//! **Hydrodynamics.** Coefficients use SNAME names (`xDotU`, `xU`, `xUabsU`,
//! the deprecated signed form `xUU`), Fossen's negative signs, in the FLU
//! frame of `<link_name>`. gz-sim applies, per step and in the link frame,
//! `−M_A ν̇_r` (unless `<disable_added_mass>`), `−C_A(ν_r) ν_r` built from the
//! diagonal of the same `M_A` (unless `<disable_coriolis>`; the flags are
//! independent, so `disable_added_mass` alone keeps `C_A`), and `−D(ν_r) ν_r`,
//! with `ν_r` the velocity relative to `<default_current>` (m/s, world frame)
//! or to the ocean-current topic. The rigid-body `C_RB` is the physics
//! engine's and no flag touches it. `<water_density>` was never read by
//! gz-sim; `<namespace>` only names the current topic.
//!
//! **Thruster.** The force acts at the origin of the joint's child link, along
//! the joint axis (rotated to the world). In the default mode the command is
//! the force, clamped to `[min_thrust_cmd, max_thrust_cmd]` (default
//! ±1000); with `<use_angvel_cmd>` the command is the propeller speed ω
//! (rad/s) in that range and the force `K_T ρ D⁴ ω|ω|`, with `K_T` the
//! `<thrust_coefficient>` (or, when absent, `<alpha_1>` at zero advance
//! speed), `ρ` `<fluid_density>` (1000) and `D` `<propeller_diameter>`
//! (0.02 m).

use nalgebra::Vector3;
use roxmltree::Node;

use crate::VehicleError;
use crate::frames::FLU_TO_FRD_SIGN;
use crate::plugins::{Hydro, HydrodynamicsSource, ThrusterMount, ThrusterSpec, ignored};
use crate::reduce::{Term, TermKind};
use crate::thrust_command::{ThrustCommand, ThrustConversion};
use crate::warning::LoadWarning;
use crate::xml::Xml;

/// gz-sim's default `max_thrust_cmd` (N, or rad/s with `use_angvel_cmd`).
pub const GZ_DEFAULT_MAX_THRUST_N: f64 = 1000.0;
/// gz-sim's default `min_thrust_cmd` (N, or rad/s with `use_angvel_cmd`).
pub const GZ_DEFAULT_MIN_THRUST_N: f64 = -1000.0;

/// The 6 SNAME letters of force (lowercase) and velocity (uppercase) DOFs.
const FORCE_LETTERS: [char; 6] = ['x', 'y', 'z', 'k', 'm', 'n'];
const VEL_LETTERS: [char; 6] = ['U', 'V', 'W', 'P', 'Q', 'R'];

/// Parses an SNAME coefficient name (`xDotU`, `nR`, `xUabsU`, `xUU`, ...)
/// into its kind, force DOF and velocity DOF.
pub(crate) fn parse_coef_name(name: &str) -> Option<(TermKind, usize, usize)> {
    let first = name.chars().next()?;
    let row = FORCE_LETTERS.iter().position(|&c| c == first)?;
    let rest: &str = name.get(1..)?;
    let vel = |s: &str| -> Option<usize> {
        let mut c = s.chars();
        let head = c.next()?;
        let v = VEL_LETTERS.iter().position(|&l| l == head)?;
        if c.next().is_some() { None } else { Some(v) }
    };
    if let Some(r) = rest.strip_prefix("Dot") {
        return vel(r).map(|c| (TermKind::AddedMass, row, c));
    }
    match rest.len() {
        1 => vel(rest).map(|c| (TermKind::Linear, row, c)),
        2 => {
            let c = vel(rest.get(0..1)?)?;
            let k = vel(rest.get(1..2)?)?;
            Some((TermKind::QuadraticSigned(k), row, c))
        }
        5 if rest.get(1..4) == Some("abs") => {
            let c = vel(rest.get(0..1)?)?;
            let k = vel(rest.get(4..5)?)?;
            Some((TermKind::QuadraticAbs(k), row, c))
        }
        _ => None,
    }
}

/// One SNAME coefficient (Fossen sign, FLU) as a model term (FRD, positive =
/// inertia or dissipation), checking the sign of diagonal terms.
fn term(x: &Xml, node: Node, kind: TermKind, row: usize, col: usize) -> Result<Term, VehicleError> {
    let value = x.number(node)?;
    let s = FLU_TO_FRD_SIGN;
    // F_i' = s_i F_i, ν_j' = s_j ν_j, |ν_k'| = |ν_k|, ν_k' = s_k ν_k.
    let frame = match kind {
        TermKind::QuadraticSigned(k) => s[row] * s[col] * s[k],
        _ => s[row] * s[col],
    };
    let diagonal = row == col
        && match kind {
            TermKind::QuadraticAbs(k) => k == row,
            TermKind::QuadraticSigned(_) => false,
            _ => true,
        };
    if diagonal && value > 0.0 {
        let reason = match kind {
            TermKind::AddedMass => "added-mass derivatives are ≤ 0 in Fossen's convention",
            _ => {
                "damping derivatives are ≤ 0 in Fossen's convention (a positive value adds \
                 energy)"
            }
        };
        return Err(x.bad(node, &value.to_string(), reason));
    }
    Ok(Term {
        kind,
        row,
        col,
        value: 0.0 - frame * value,
        element: node.tag_name().name().into(),
        line: x.line(node),
        note: None,
    })
}

/// Reads a gz-sim `Hydrodynamics` plugin element.
pub(crate) fn read_hydrodynamics(
    x: &Xml,
    el: Node,
    warnings: &mut Vec<LoadWarning>,
) -> Result<Hydro, VehicleError> {
    let mut h = Hydro {
        source: HydrodynamicsSource::GzSim,
        link: None,
        terms: Vec::new(),
        disable_added_mass: false,
        disable_coriolis: false,
        default_current_enu: None,
        buoyancy: None,
        line: x.line(el),
    };
    let mut seen: Vec<(String, u32)> = Vec::new();
    for c in Xml::elements(el) {
        let tag = c.tag_name().name();
        // sdformat's Get<> reads the first element of a name; a second one is
        // ambiguous in a file, so it is an error here.
        if let Some((_, line)) = seen.iter().find(|(t, _)| t == tag) {
            return Err(x.invalid(c, tag, format!("given twice (first on line {line})")));
        }
        seen.push((tag.to_string(), x.line(c)));
        match tag {
            "link_name" => h.link = Some(Xml::text(c)),
            "disable_added_mass" => h.disable_added_mass = x.boolean(c)?,
            "disable_coriolis" => h.disable_coriolis = x.boolean(c)?,
            "default_current" => h.default_current_enu = Some(x.vector3(c)?),
            // No effect on the model: gz-sim never read <water_density>;
            // <namespace> only names the ocean-current topic.
            "water_density" | "namespace" => {}
            "lookup_current_x" | "lookup_current_y" | "lookup_current_z" => {
                warnings.push(ignored(
                    x,
                    c,
                    "gz-sim reads the current from an EnvironmentPreload table; the seaband \
                     world sets the current",
                ));
            }
            _ => match parse_coef_name(tag) {
                Some((kind, row, col)) => h.terms.push(term(x, c, kind, row, col)?),
                None => warnings.push(ignored(
                    x,
                    c,
                    "not a gz-sim Hydrodynamics parameter (gz-sim ignores it too)",
                )),
            },
        }
    }
    Ok(h)
}

/// Reads a gz-sim `Thruster` plugin element.
pub(crate) fn read_thruster(
    x: &Xml,
    el: Node,
    warnings: &mut Vec<LoadWarning>,
) -> Result<ThrusterSpec, VehicleError> {
    let line = x.line(el);
    let mut joint = None;
    let mut max_cmd = GZ_DEFAULT_MAX_THRUST_N;
    let mut min_cmd = GZ_DEFAULT_MIN_THRUST_N;
    let mut angvel = false;
    let mut thrust_coefficient = None;
    let mut alpha_1 = 1.0;
    let mut density = 1000.0;
    let mut diameter = 0.02;
    let mut rate_limit = None;
    for c in Xml::elements(el) {
        match c.tag_name().name() {
            "joint_name" => joint = Some(Xml::text(c)),
            "max_thrust_cmd" => max_cmd = x.number(c)?,
            "min_thrust_cmd" => min_cmd = x.number(c)?,
            "use_angvel_cmd" => angvel = x.boolean(c)?,
            "thrust_coefficient" => thrust_coefficient = Some(x.number(c)?),
            "alpha_1" => alpha_1 = x.number(c)?,
            "fluid_density" => density = positive(x, c, "kg/m³")?,
            "propeller_diameter" => diameter = positive(x, c, "m")?,
            "seaband_rate_limit_n_per_s" => rate_limit = Some(positive(x, c, "N/s")?),
            "deadband" => {
                if x.number(c)? != 0.0 {
                    warnings.push(ignored(
                        x,
                        c,
                        "the thruster deadband (no force below it) is not modelled",
                    ));
                }
            }
            // Propeller spin, advance-speed correction, topics, battery: they
            // do not change the force for a command at rest.
            "alpha_2" | "wake_fraction" | "namespace" | "topic" | "velocity_control" | "p_gain"
            | "i_gain" | "d_gain" | "power_load" | "battery_name" => {}
            _ => warnings.push(ignored(
                x,
                c,
                "not a gz-sim Thruster parameter (gz-sim ignores it too)",
            )),
        }
    }
    let Some(joint) = joint.filter(|j| !j.is_empty()) else {
        return Err(x.invalid(el, "Thruster plugin", "missing <joint_name>"));
    };
    if min_cmd >= max_cmd {
        return Err(VehicleError::BadValue {
            source_name: x.source_name.into(),
            line,
            element: format!("{joint}: min_thrust_cmd/max_thrust_cmd"),
            value: format!("[{min_cmd}, {max_cmd}]"),
            reason: "expected min_thrust_cmd < max_thrust_cmd".into(),
        });
    }
    let command = if angvel {
        let k_t = thrust_coefficient.unwrap_or(alpha_1);
        ThrustCommand {
            conversion: ThrustConversion::Quadratic {
                k: k_t * density * diameter.powi(4),
            },
            command_min: min_cmd,
            command_max: max_cmd,
            ..ThrustCommand::force(min_cmd, max_cmd)
        }
    } else {
        // The force acts along the axis whatever the coefficient's sign
        // (a negative one only reverses the propeller's spin).
        ThrustCommand::force(min_cmd, max_cmd)
    };
    Ok(ThrusterSpec {
        name: joint.clone(),
        mount: ThrusterMount::Joint(joint),
        command,
        rate_limit,
        id: None,
        line,
    })
}

fn positive(x: &Xml, node: Node, unit: &str) -> Result<f64, VehicleError> {
    let v = x.number(node)?;
    if v <= 0.0 {
        return Err(x.bad(
            node,
            &v.to_string(),
            &format!("expected a value > 0 {unit}"),
        ));
    }
    Ok(v)
}

/// gz-sim's world frame (ENU: x east, y north, z up) to NED.
pub(crate) fn enu_to_ned(v: &Vector3<f64>) -> Vector3<f64> {
    Vector3::new(v.y, v.x, -v.z)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sname_names_parse() {
        assert_eq!(parse_coef_name("xDotU"), Some((TermKind::AddedMass, 0, 0)));
        assert_eq!(parse_coef_name("nR"), Some((TermKind::Linear, 5, 5)));
        assert_eq!(
            parse_coef_name("zWabsW"),
            Some((TermKind::QuadraticAbs(2), 2, 2))
        );
        assert_eq!(
            parse_coef_name("xUabsV"),
            Some((TermKind::QuadraticAbs(1), 0, 0))
        );
        assert_eq!(parse_coef_name("xDotR"), Some((TermKind::AddedMass, 0, 5)));
        assert_eq!(
            parse_coef_name("yVV"),
            Some((TermKind::QuadraticSigned(1), 1, 1))
        );
        assert!(parse_coef_name("link_name").is_none());
        assert!(parse_coef_name("water_density").is_none());
        assert!(parse_coef_name("xUabs").is_none());
        assert!(parse_coef_name("xUabsu").is_none());
    }

    #[test]
    fn enu_current_becomes_ned() {
        // 0.5 m/s towards gz +x (east), rising 0.1 m/s.
        let ned = enu_to_ned(&Vector3::new(0.5, 0.0, 0.1));
        assert_eq!(ned, Vector3::new(0.0, 0.5, -0.1));
    }
}
