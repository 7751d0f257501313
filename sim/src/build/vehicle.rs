//! The vehicle of a world: its file read once (built-in, URDF, gz SDF or uuv_simulator
//! URDF), what the loader warned about, and the faults checked against its thrusters.

use std::path::Path;

use seaband_vehicles::VehicleModel;

use super::Findings;

/// The world's vehicle, with `[vehicle] thruster_rate_limit_n_per_s` applied; `None`
/// (and an error) when its file cannot be read.
pub(super) fn vehicle(found: &mut Findings<'_>) -> Option<VehicleModel> {
    let world = found.world;
    let f = &world.file;
    match load_vehicle(&f.vehicle.model, &world.base_dir) {
        Ok(file) => {
            let mut v = file.model;
            for w in &file.warnings {
                found.warning("vehicle.model", w.clone(), None);
            }
            if let Some(c) = file.default_current_ned_m_s {
                found.warning(
                    "vehicle.model",
                    format!(
                        "the vehicle file sets a default current of [{:.3}, {:.3}, {:.3}] m/s (NED); seaband does not apply it",
                        c[0], c[1], c[2]
                    ),
                    Some("a world's current is set in [environment] current (see worlds/README.md)".into()),
                );
            }
            if let Some(r) = f.vehicle.thruster_rate_limit_n_per_s {
                for t in &mut v.thrusters {
                    t.rate_limit_n_per_s = Some(r);
                }
            }
            Some(v)
        }
        Err(e) => {
            found.error(
                "vehicle.model",
                e,
                "a URDF or SDF in the gz-sim Hydrodynamics/Thruster convention, or a uuv_simulator URDF (see vehicles/README.md)",
            );
            None
        }
    }
}

/// Faults: thruster indices and stuck forces against the vehicle's thrusters.
pub(super) fn check_faults(found: &mut Findings<'_>, v: &VehicleModel) {
    let world = found.world;
    for (i, entry) in world.file.faults.iter().enumerate() {
        let Some(j) = entry.fault.thruster() else {
            continue;
        };
        let n = v.thrusters.len();
        let Some(t) = v.thrusters.get(j) else {
            found.error(
                &format!("faults[{i}].thruster"),
                format!("thruster index {j} is out of range: this vehicle has {n} thrusters"),
                &format!(
                    "an index 0..{} in the vehicle file's thruster order (`seaband vehicle show` lists them)",
                    n.saturating_sub(1)
                ),
            );
            continue;
        };
        if let crate::scenario::Fault::ThrusterStuck { force_n, .. } = entry.fault
            && !(t.f_min..=t.f_max).contains(&force_n)
        {
            found.error(
                &format!("faults[{i}].force_n"),
                format!(
                    "{force_n} N is outside thruster {j}'s limits [{}, {}] N",
                    t.f_min, t.f_max
                ),
                "a stuck thruster produces a force it could produce when healthy",
            );
        }
    }
}

/// A vehicle as read from a world's `vehicle.model`: the model plus what its file said
/// besides (see [`seaband_vehicles::LoadedVehicle`]).
#[derive(Debug, Clone)]
pub struct VehicleFile {
    /// The 4-DOF model.
    pub model: VehicleModel,
    /// `"built-in"`, `"URDF"` or `"SDF 1.x"`, and whose hydrodynamics plugin.
    pub format: String,
    /// gz-sim's `<default_current>` in NED (m/s). The simulator does not apply it: a
    /// world's current is its `[environment]`'s (the build warns when a file has one).
    pub default_current_ned_m_s: Option<[f64; 3]>,
    /// What the loader dropped, ignored or assumed, one line each.
    pub warnings: Vec<String>,
}

/// Loads a built-in vehicle (`argus_mini`, `bluerov2`) or a vehicle file (URDF, gz SDF,
/// uuv_simulator URDF) relative to `base_dir`.
pub fn load_vehicle(model: &str, base_dir: &Path) -> Result<VehicleFile, String> {
    let builtin = |model| VehicleFile {
        model,
        format: "built-in".into(),
        default_current_ned_m_s: None,
        warnings: Vec::new(),
    };
    match model {
        "argus_mini" => Ok(builtin(seaband_vehicles::builtin::argus_mini())),
        "bluerov2" => Ok(builtin(seaband_vehicles::builtin::bluerov2())),
        path => {
            let v =
                seaband_vehicles::load_vehicle(base_dir.join(path)).map_err(|e| e.to_string())?;
            let format = match &v.format {
                seaband_vehicles::VehicleFormat::Urdf => "URDF".to_string(),
                seaband_vehicles::VehicleFormat::Sdf { version } => format!("SDF {version}"),
            };
            Ok(VehicleFile {
                model: v.model,
                format: format!("{format}, {:?} hydrodynamics", v.hydrodynamics),
                default_current_ned_m_s: v.default_current_ned_m_s.map(|c| [c.x, c.y, c.z]),
                warnings: v.warnings.iter().map(ToString::to_string).collect(),
            })
        }
    }
}
