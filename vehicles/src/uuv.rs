//! uuv_simulator's `UnderwaterObjectPlugin` (`libuuv_underwater_object_ros_plugin.so`)
//! and `ThrusterPlugin` (`libuuv_thruster_ros_plugin.so`), as uuv_simulator's
//! own sources read them.
//!
//! **Hydrodynamics.** One `<link name="…">` per hydrodynamic body, with
//! `<volume>` (m³), `<center_of_buoyancy>` (m, link frame), `<neutrally_buoyant>`
//! and `<hydrodynamic_model>` of `<type>fossen</type>`: `<added_mass>` (36
//! values, row-major, **positive** physical values), `<linear_damping>`,
//! `<quadratic_damping>`, `<linear_damping_forward_speed>` (6 values for a
//! diagonal or 36 for a full matrix, **negative** in Fossen's convention).
//! uuv_simulator converts the link's velocities to FRD ("NED") before applying
//! them, so the matrices are already in the model's body frame: no sign flips.
//! It uses only the diagonal of the quadratic damping. The plugin's
//! `<fluid_density>` defaults to 1028 kg/m³; `B = ρ g ∇` (or, neutrally
//! buoyant, the link's weight).
//!
//! **Thrusters.** `<linkName>` (force applied at that link's centre of mass),
//! `<jointName>` (the thrust axis: the joint axis, taken in the link frame),
//! `<thrusterID>`, `<dynamics>` (rotor dynamics: not modelled, the force is
//! the steady state) and `<conversion>` `Basic` (`rotorConstant`), `Bessa`
//! (`rotorConstantL/R`, `deltaL/R`) or `LinearInterp` (`inputValues`,
//! `outputValues`); optional `clampMin/Max` (command), `gain`,
//! `propeller_efficiency`, `thrust_efficiency`, `thrustMin/Max` (N).

use roxmltree::Node;

use crate::VehicleError;
use crate::plugins::{
    Hydro, HydrodynamicsSource, ThrusterMount, ThrusterSpec, UuvBuoyancy, ignored,
};
use crate::reduce::{Term, TermKind};
use crate::thrust_command::{ThrustCommand, ThrustConversion};
use crate::warning::LoadWarning;
use crate::xml::Xml;

/// uuv_simulator's default fluid density (kg/m³).
pub const UUV_DEFAULT_FLUID_DENSITY: f64 = 1028.0;

const FORCE: [&str; 6] = ["X", "Y", "Z", "K", "M", "N"];
const VEL: [&str; 6] = ["u", "v", "w", "p", "q", "r"];

/// Reads an `UnderwaterObjectPlugin` element.
pub(crate) fn read_underwater_object(
    x: &Xml,
    el: Node,
    warnings: &mut Vec<LoadWarning>,
) -> Result<Hydro, VehicleError> {
    let mut density = UUV_DEFAULT_FLUID_DENSITY;
    let mut links = Vec::new();
    for c in Xml::elements(el) {
        match c.tag_name().name() {
            "fluid_density" => {
                density = x.number(c)?;
                if density <= 0.0 {
                    return Err(x.bad(c, &density.to_string(), "expected a density > 0 kg/m³"));
                }
            }
            "link" => links.push(c),
            // Topics and debug output do not change the model.
            "flow_velocity_topic" | "use_global_current" | "debug" => {}
            _ => warnings.push(ignored(
                x,
                c,
                "not an UnderwaterObjectPlugin parameter (uuv_simulator ignores it too)",
            )),
        }
    }
    let link = match links.as_slice() {
        [l] => *l,
        [] => {
            return Err(x.invalid(
                el,
                "plugin",
                "the uuv UnderwaterObjectPlugin names no <link name=\"…\">",
            ));
        }
        [_, second, ..] => {
            return Err(x.unsupported(
                *second,
                "the 4-DOF model has one body; this UnderwaterObjectPlugin describes several \
                 links",
            ));
        }
    };
    let Some(name) = link.attribute("name").filter(|n| !n.is_empty()) else {
        return Err(x.invalid(link, "link", "missing the name attribute"));
    };
    let mut buoyancy = UuvBuoyancy {
        volume_m3: 0.0,
        fluid_density: density,
        neutrally_buoyant: false,
        has_volume: false,
        line: x.line(link),
    };
    let mut model = None;
    for c in Xml::elements(link) {
        match c.tag_name().name() {
            "volume" => {
                let v = x.number(c)?;
                if v < 0.0 {
                    return Err(x.bad(c, &v.to_string(), "expected a volume ≥ 0 m³"));
                }
                buoyancy.volume_m3 = v;
                buoyancy.has_volume = true;
            }
            // Read for validity; it only sets roll and pitch moments, which
            // the 4-DOF model locks.
            "center_of_buoyancy" => {
                x.vector3(c)?;
            }
            "neutrally_buoyant" => buoyancy.neutrally_buoyant = x.boolean(c)?,
            "hydrodynamic_model" => model = Some(c),
            // Only used for partial submergence at the surface.
            "box" => {}
            "metacentric_width" | "metacentric_length" | "submerged_height" => {
                return Err(x.unsupported(
                    c,
                    "a surface vessel (metacentric parameters): seaband models a submerged \
                     vehicle",
                ));
            }
            _ => warnings.push(ignored(
                x,
                c,
                "not a uuv_simulator hydrodynamic-link parameter (uuv_simulator ignores it too)",
            )),
        }
    }
    let Some(model) = model else {
        return Err(x.invalid(link, "link", "missing <hydrodynamic_model>"));
    };
    let terms = read_fossen(x, model, warnings)?;
    Ok(Hydro {
        source: HydrodynamicsSource::UuvSimulator,
        link: Some(name.to_string()),
        terms,
        disable_added_mass: false,
        disable_coriolis: false,
        default_current_enu: None,
        buoyancy: Some(buoyancy),
        line: x.line(el),
    })
}

/// `<hydrodynamic_model><type>fossen</type>…`: the matrices as terms.
fn read_fossen(
    x: &Xml,
    model: Node,
    warnings: &mut Vec<LoadWarning>,
) -> Result<Vec<Term>, VehicleError> {
    let ty = Xml::child(model, "type");
    match ty.map(Xml::text).as_deref() {
        Some("fossen") => {}
        Some(other) => {
            return Err(x.unsupported(
                ty.unwrap_or(model),
                format!(
                    "hydrodynamic model type {other:?} (supported: fossen, with explicit \
                     matrices)"
                ),
            ));
        }
        None => return Err(x.invalid(model, "hydrodynamic_model", "missing <type>")),
    }
    let mut terms = Vec::new();
    for c in Xml::elements(model) {
        let tag = c.tag_name().name();
        let (kind, counts): (TermKind, &[usize]) = match tag {
            "type" => continue,
            "added_mass" => (TermKind::AddedMass, &[36]),
            "linear_damping" => (TermKind::Linear, &[6, 36]),
            "quadratic_damping" => (TermKind::QuadraticAbs(0), &[6, 36]),
            "linear_damping_forward_speed" => (TermKind::ForwardSpeed, &[6, 36]),
            _ => {
                warnings.push(ignored(
                    x,
                    c,
                    "not a parameter of uuv_simulator's fossen model (uuv_simulator ignores it \
                     too)",
                ));
                continue;
            }
        };
        let v = x.numbers(c, counts)?;
        let full = v.len() == 36;
        for row in 0..6 {
            for col in 0..6 {
                let raw = if full {
                    v[6 * row + col]
                } else if row == col {
                    v[row]
                } else {
                    continue;
                };
                let diagonal = row == col;
                // Added mass is positive in uuv_simulator, damping negative.
                let value = if kind == TermKind::AddedMass {
                    raw
                } else {
                    0.0 - raw
                };
                if diagonal && value < 0.0 && kind != TermKind::ForwardSpeed {
                    let reason = if kind == TermKind::AddedMass {
                        format!(
                            "{tag}[{},{}] = {raw}: uuv_simulator's added mass is positive \
                             (physical values)",
                            FORCE[row], VEL[col]
                        )
                    } else {
                        format!(
                            "{tag}[{},{}] = {raw}: uuv_simulator's damping is ≤ 0 in Fossen's \
                             convention (a positive value adds energy)",
                            FORCE[row], VEL[col]
                        )
                    };
                    return Err(x.bad(c, &raw.to_string(), &reason));
                }
                let (kind, note) = match kind {
                    // uuv_simulator applies only the diagonal of the quadratic
                    // damping, ν_i |ν_i|.
                    TermKind::QuadraticAbs(_) => (
                        TermKind::QuadraticAbs(col),
                        (!diagonal).then_some("uuv_simulator ignores it too"),
                    ),
                    k => (k, None),
                };
                terms.push(Term {
                    kind,
                    row,
                    col,
                    value,
                    element: format!("{tag}[{},{}]", FORCE[row], VEL[col]),
                    line: x.line(c),
                    note,
                });
            }
        }
    }
    Ok(terms)
}

/// Reads a uuv `ThrusterPlugin` element.
pub(crate) fn read_thruster(
    x: &Xml,
    el: Node,
    warnings: &mut Vec<LoadWarning>,
) -> Result<ThrusterSpec, VehicleError> {
    let line = x.line(el);
    let mut link = None;
    let mut joint = None;
    let mut id = None;
    let mut dynamics = None;
    let mut conversion = None;
    let (mut clamp_min, mut clamp_max) = (f64::NEG_INFINITY, f64::INFINITY);
    let (mut thrust_min, mut thrust_max) = (f64::NEG_INFINITY, f64::INFINITY);
    let (mut gain, mut eff_thrust, mut eff_prop) = (1.0, 1.0, 1.0);
    let mut rate_limit = None;
    for c in Xml::elements(el) {
        match c.tag_name().name() {
            "linkName" => link = Some(Xml::text(c)),
            "jointName" => joint = Some(Xml::text(c)),
            "thrusterID" => {
                let t = Xml::text(c);
                id = Some(
                    t.parse::<i64>()
                        .map_err(|_| x.bad(c, &t, "expected an integer thruster id"))?,
                );
            }
            "dynamics" => dynamics = Some(c),
            "conversion" => conversion = Some(read_conversion(x, c)?),
            "clampMin" => clamp_min = x.number(c)?,
            "clampMax" => clamp_max = x.number(c)?,
            "thrustMin" => thrust_min = x.number(c)?,
            "thrustMax" => thrust_max = x.number(c)?,
            "gain" => gain = x.number(c)?,
            "thrust_efficiency" => eff_thrust = efficiency(x, c)?,
            "propeller_efficiency" => eff_prop = efficiency(x, c)?,
            "seaband_rate_limit_n_per_s" => {
                let r = x.number(c)?;
                if r <= 0.0 {
                    return Err(x.bad(c, &r.to_string(), "expected a rate limit > 0 N/s"));
                }
                rate_limit = Some(r);
            }
            _ => warnings.push(ignored(
                x,
                c,
                "not a uuv_simulator ThrusterPlugin parameter (uuv_simulator ignores it too)",
            )),
        }
    }
    let required = |v: Option<String>, what: &str| {
        v.filter(|s| !s.is_empty())
            .ok_or_else(|| x.invalid(el, "uuv thruster plugin", format!("missing <{what}>")))
    };
    let link = required(link, "linkName")?;
    // uuv_simulator takes the thrust axis from the joint.
    let joint = required(joint, "jointName")?;
    let id = id.ok_or_else(|| x.invalid(el, "uuv thruster plugin", "missing <thrusterID>"))?;
    let Some(dynamics) = dynamics else {
        return Err(x.invalid(el, "uuv thruster plugin", "missing <dynamics>"));
    };
    match Xml::child(dynamics, "type").map(Xml::text).as_deref() {
        Some("ZeroOrder" | "FirstOrder" | "Yoerger" | "Bessa") => {}
        other => {
            return Err(x.bad(
                dynamics,
                other.unwrap_or(""),
                "expected <type> ZeroOrder, FirstOrder, Yoerger or Bessa",
            ));
        }
    }
    let Some(conversion) = conversion else {
        return Err(x.invalid(el, "uuv thruster plugin", "missing <conversion>"));
    };
    for (lo, hi, what) in [
        (clamp_min, clamp_max, "clampMin/clampMax"),
        (thrust_min, thrust_max, "thrustMin/thrustMax"),
    ] {
        if lo >= hi {
            return Err(VehicleError::BadValue {
                source_name: x.source_name.into(),
                line,
                element: format!("{joint}: {what}"),
                value: format!("[{lo}, {hi}]"),
                reason: "expected min < max".into(),
            });
        }
    }
    Ok(ThrusterSpec {
        name: joint.clone(),
        mount: ThrusterMount::Link { link, joint },
        command: ThrustCommand {
            conversion,
            command_min: clamp_min,
            command_max: clamp_max,
            input_gain: gain * eff_prop,
            output_gain: eff_thrust,
            force_min_n: thrust_min,
            force_max_n: thrust_max,
        },
        rate_limit,
        id: Some(id),
        line,
    })
}

fn efficiency(x: &Xml, node: Node) -> Result<f64, VehicleError> {
    let v = x.number(node)?;
    if !(0.0..=1.0).contains(&v) {
        return Err(x.bad(node, &v.to_string(), "expected an efficiency in [0, 1]"));
    }
    Ok(v)
}

/// `<conversion>`: `Basic`, `Bessa` or `LinearInterp`.
fn read_conversion(x: &Xml, el: Node) -> Result<ThrustConversion, VehicleError> {
    let get = |name: &str| -> Result<f64, VehicleError> {
        let c = Xml::child(el, name)
            .ok_or_else(|| x.invalid(el, "conversion", format!("missing <{name}>")))?;
        x.number(c)
    };
    let ty_node = Xml::child(el, "type");
    let ty = ty_node.map(Xml::text).unwrap_or_default();
    match ty.to_ascii_lowercase().replace('_', "").as_str() {
        "basic" => Ok(ThrustConversion::Quadratic {
            k: get("rotorConstant")?,
        }),
        "bessa" => {
            let (k_left, k_right) = (get("rotorConstantL")?, get("rotorConstantR")?);
            let (delta_left, delta_right) = (get("deltaL")?, get("deltaR")?);
            if k_left < 0.0 || k_right < 0.0 || delta_left > 0.0 || delta_right < 0.0 {
                return Err(x.bad(
                    el,
                    &format!("{k_left} {k_right} {delta_left} {delta_right}"),
                    "Bessa conversion needs rotorConstantL/R ≥ 0, deltaL ≤ 0, deltaR ≥ 0",
                ));
            }
            Ok(ThrustConversion::DeadZone {
                k_left,
                k_right,
                delta_left,
                delta_right,
            })
        }
        "linearinterp" => {
            let node = |name: &str| {
                Xml::child(el, name)
                    .ok_or_else(|| x.invalid(el, "conversion", format!("missing <{name}>")))
            };
            let (ni, no) = (node("inputValues")?, node("outputValues")?);
            let input = x.numbers(ni, &[])?;
            let output = x.numbers(no, &[input.len()])?;
            let mut pairs: Vec<(f64, f64)> = input.into_iter().zip(output).collect();
            pairs.sort_by(|a, b| a.0.total_cmp(&b.0));
            if let Some(w) = pairs.windows(2).find(|w| w[0].0 == w[1].0) {
                return Err(x.bad(
                    ni,
                    &w[0].0.to_string(),
                    "the same input value appears twice in the table",
                ));
            }
            let (input, force_n) = pairs.into_iter().unzip();
            Ok(ThrustConversion::Table { input, force_n })
        }
        _ => Err(x.bad(
            ty_node.unwrap_or(el),
            &ty,
            "expected a conversion <type> Basic, Bessa or LinearInterp",
        )),
    }
}
