//! Parameter presets and their overrides: the band (Sec. 5.1.1, Table 1a, Table 2), the
//! guidance, the controller (GSTA, PI/SMC, open loop), the estimator and the sensors. The
//! planner's and the autopilot's own `validate` judge the values.

use nalgebra::Vector4;
use seaband_autopilot::{EkfParams, GstaParams, PiSlidingModeParams};
use seaband_planner::guidance::GuidanceParams;
use seaband_planner::{BandParams, ObstacleMotion, Prediction};
use serde::Serialize;
use serde::de::DeserializeOwned;

use super::{BuiltObstacle, ControllerChoice, EstimatorChoice, Findings};
use crate::scenario::{Diagnostic, LoadedWorld, ScenarioError, Severity};
use crate::sensors::SensorsConfig;

/// The band: `[planner] preset` (default `field`) with its overrides, validated.
pub(super) fn band(found: &mut Findings<'_>, preset_name: &str) -> Option<BandParams> {
    let f = &found.world.file;
    let Some(p) = band_preset(preset_name) else {
        found.error(
            "planner.preset",
            format!("unknown planner preset `{preset_name}`"),
            "one of: simulation (Sec. 5.1.1), lab (Table 1a), field (Table 2)",
        );
        return None;
    };
    match with_overrides(p, &f.planner.overrides) {
        Ok(b) => match b.validate() {
            Ok(()) => Some(b),
            Err(e) => {
                found.error("planner", format!("invalid planner parameters: {e}"), "");
                None
            }
        },
        Err(e) => {
            found.error(
                "planner",
                e,
                "see the fields of seaband_planner::BandParams",
            );
            None
        }
    }
}

/// The guidance: `[guidance] preset` (default the planner's) with its overrides, validated.
pub(super) fn guidance(found: &mut Findings<'_>, planner_preset: &str) -> Option<GuidanceParams> {
    let f = &found.world.file;
    let g_name = f
        .guidance
        .preset
        .clone()
        .unwrap_or_else(|| planner_preset.to_string());
    let Some(p) = guidance_preset(&g_name) else {
        found.error(
            "guidance.preset",
            format!("unknown guidance preset `{g_name}`"),
            "one of: simulation, lab, field",
        );
        return None;
    };
    match with_overrides(p, &f.guidance.overrides) {
        Ok(g) => match g.validate() {
            Ok(()) => Some(g),
            Err(e) => {
                found.error("guidance", format!("invalid guidance parameters: {e}"), "");
                None
            }
        },
        Err(e) => {
            found.error(
                "guidance",
                e,
                "see seaband_planner::guidance::GuidanceParams",
            );
            None
        }
    }
}

/// The estimator: the truth, or the EKF of Sec. 4.3 with its model error.
pub(super) fn estimator(found: &mut Findings<'_>) -> Option<EstimatorChoice> {
    let f = &found.world.file;
    match f.estimator.kind.as_deref().unwrap_or("truth") {
        "truth" => Some(EstimatorChoice::Truth),
        "ekf" => {
            if !(0.0..0.9).contains(&f.estimator.model_error) {
                found.error(
                    "estimator.model_error",
                    format!("{} is outside [0, 0.9)", f.estimator.model_error),
                    "a relative perturbation, e.g. 0.1 for ±10 %",
                );
            }
            Some(EstimatorChoice::Ekf {
                params: Box::new(EkfParams::field()),
                model_error: f.estimator.model_error,
            })
        }
        other => {
            found.error(
                "estimator.kind",
                format!("unknown estimator `{other}`"),
                "one of: truth, ekf",
            );
            None
        }
    }
}

/// Whether the planner sees the obstacles through USBL tracking (`[estimator] obstacles`).
pub(super) fn obstacle_source(found: &mut Findings<'_>) -> bool {
    match found
        .world
        .file
        .estimator
        .obstacles
        .as_deref()
        .unwrap_or("truth")
    {
        "truth" => false,
        "usbl" => true,
        other => {
            found.error(
                "estimator.obstacles",
                format!("unknown obstacle source `{other}`"),
                "one of: truth, usbl",
            );
            false
        }
    }
}

/// The simulated sensors (`[sensors]`), validated.
pub(super) fn sensors(found: &mut Findings<'_>) -> SensorsConfig {
    match &found.world.file.sensors {
        None => SensorsConfig::default(),
        Some(t) => match t.clone().try_into::<SensorsConfig>() {
            Ok(c) => {
                if let Err(e) = c.validate() {
                    found.error("sensors", format!("invalid sensors: {e}"), "");
                }
                c
            }
            Err(e) => {
                found.error(
                    "sensors",
                    e.message().to_string(),
                    "sections: usbl, depth, compass, dvl, gyro (see sim/README.md)",
                );
                SensorsConfig::default()
            }
        },
    }
}

/// Issue 12: the band's obstacle motion (`[planner] obstacle_motion`). By default the
/// band predicts when an obstacle's velocity is known: a moving obstacle whose true state
/// is fed to the planner, or one seen through the USBL tracker, whose constant-velocity
/// filter estimates the velocity and its standard deviation (the band's swept volumes
/// grow with it). Otherwise the paper's static band.
pub(super) fn obstacle_motion(
    found: &Findings<'_>,
    guidance: &GuidanceParams,
    track_obstacles_by_usbl: bool,
    obstacles: &[BuiltObstacle],
) -> Result<ObstacleMotion, ScenarioError> {
    let velocities_known = obstacles
        .iter()
        .any(|o| (track_obstacles_by_usbl && o.tracked) || !o.motion.is_static());
    Ok(match found.world.file.planner.obstacle_motion.as_deref() {
        Some("static") => ObstacleMotion::Static,
        Some("predict") => ObstacleMotion::Predict(Prediction::from_guidance(guidance)),
        None if velocities_known => ObstacleMotion::Predict(Prediction::from_guidance(guidance)),
        None => ObstacleMotion::Static,
        Some(other) => {
            return Err(ScenarioError::Invalid(vec![found.diagnostic(
                "planner.obstacle_motion",
                format!("unknown obstacle motion `{other}`"),
                "one of: static (the paper's band), predict (the velocity-aware band of issue 12)",
            )]));
        }
    })
}

fn band_preset(name: &str) -> Option<BandParams> {
    match name {
        "simulation" => Some(BandParams::simulation()),
        "lab" => Some(BandParams::lab()),
        "field" => Some(BandParams::field()),
        _ => None,
    }
}

fn guidance_preset(name: &str) -> Option<GuidanceParams> {
    match name {
        "simulation" => Some(GuidanceParams::simulation()),
        "lab" => Some(GuidanceParams::lab()),
        "field" => Some(GuidanceParams::field()),
        _ => None,
    }
}

/// `preset` with the fields of `overrides` replaced; unknown fields are errors.
pub fn with_overrides<T: Serialize + DeserializeOwned>(
    preset: T,
    overrides: &toml::Table,
) -> Result<T, String> {
    if overrides.is_empty() {
        return Ok(preset);
    }
    let mut table = toml::Table::try_from(&preset).map_err(|e| e.to_string())?;
    for (k, v) in overrides {
        table.insert(k.clone(), v.clone());
    }
    table
        .try_into()
        .map_err(|e: toml::de::Error| e.message().to_string())
}

fn vec4_override(
    world: &LoadedWorld,
    key: &str,
    table: &toml::Table,
) -> Result<Option<Vector4<f64>>, Box<Diagnostic>> {
    let Some(v) = table.get(key) else {
        return Ok(None);
    };
    let parsed: Option<Vec<f64>> = v.as_array().and_then(|a| {
        a.iter()
            .map(|x| x.as_float().or_else(|| x.as_integer().map(|i| i as f64)))
            .collect()
    });
    match parsed {
        Some(x) if x.len() == 4 && x.iter().all(|g| g.is_finite() && *g > 0.0) => {
            Ok(Some(Vector4::new(x[0], x[1], x[2], x[3])))
        }
        _ => Err(Box::new(world.diagnostic(
            Severity::Error,
            &format!("controller.{key}"),
            format!("`{key}` must be four positive numbers [u, v, w, ψ]"),
            Some("e.g. k1 = [1, 1, 1, 2]".into()),
        ))),
    }
}

/// The low-level controller: `[controller]` kind, preset and gains, or an open-loop
/// schedule (thruster rows checked against `thruster_count`, the vehicle's, when it was
/// read).
pub(super) fn controller(
    world: &LoadedWorld,
    thruster_count: Option<usize>,
) -> Result<ControllerChoice, Box<Diagnostic>> {
    let c = &world.file.controller;
    let bad = |field: &str, msg: String, help: &str| {
        Box::new(world.diagnostic(Severity::Error, field, msg, Some(help.to_string())))
    };
    let kind = c.kind.as_deref().unwrap_or("gsta");
    let allowed: &[&str] = match kind {
        "gsta" => &["k1", "k2", "beta"],
        "pi-smc" | "open-loop" => &[],
        other => {
            return Err(bad(
                "controller.kind",
                format!("unknown controller `{other}`"),
                "one of: gsta (Sec. 4.2), pi-smc (Sec. 5.2.1), open-loop",
            ));
        }
    };
    if let Some(k) = c.overrides.keys().find(|k| !allowed.contains(&k.as_str())) {
        return Err(bad(
            &format!("controller.{k}"),
            format!("unknown field `{k}` for controller `{kind}`"),
            &if allowed.is_empty() {
                "this controller takes no gain overrides".to_string()
            } else {
                format!("allowed: kind, preset, {}", allowed.join(", "))
            },
        ));
    }
    match kind {
        "gsta" => {
            let mut p = match c.preset.as_deref().unwrap_or("simulation") {
                "simulation" => GstaParams::simulation(),
                "field" => GstaParams::field(),
                other => {
                    return Err(bad(
                        "controller.preset",
                        format!("unknown GSTA preset `{other}`"),
                        "one of: simulation (Sec. 5.1.1), field (Sec. 6.2)",
                    ));
                }
            };
            if let Some(k) = vec4_override(world, "k1", &c.overrides)? {
                p.k1 = k;
            }
            if let Some(k) = vec4_override(world, "k2", &c.overrides)? {
                p.k2 = k;
            }
            if let Some(k) = vec4_override(world, "beta", &c.overrides)? {
                p.beta = k;
            }
            Ok(ControllerChoice::Gsta(p))
        }
        "pi-smc" => match c.preset.as_deref().unwrap_or("lab") {
            "lab" => Ok(ControllerChoice::PiSlidingMode(PiSlidingModeParams::lab())),
            other => Err(bad(
                "controller.preset",
                format!("unknown PI/sliding-mode preset `{other}`"),
                "one of: lab",
            )),
        },
        _ => {
            if !c.thruster_schedule.is_empty() {
                let m = thruster_count;
                if let Some((i, row)) = c
                    .thruster_schedule
                    .iter()
                    .enumerate()
                    .find(|(_, r)| m.is_some_and(|m| r.len() != m + 1))
                {
                    return Err(bad(
                        &format!("controller.thruster_schedule[{i}]"),
                        format!(
                            "row has {} numbers; this vehicle has {} thrusters",
                            row.len(),
                            m.unwrap_or(0)
                        ),
                        "each row is [t_s, f_1, ..., f_m]",
                    ));
                }
                if c.thruster_schedule.windows(2).any(|w| w[1][0] < w[0][0]) {
                    return Err(bad(
                        "controller.thruster_schedule",
                        "schedule times must not decrease".into(),
                        "",
                    ));
                }
                return Ok(ControllerChoice::OpenLoopThrusters(
                    c.thruster_schedule.clone(),
                ));
            }
            if c.schedule.is_empty() {
                return Err(bad(
                    "controller.schedule",
                    "an open-loop controller needs a schedule".into(),
                    "schedule = [[t_s, X, Y, Z, N], ...] or thruster_schedule = [[t_s, f_1, ...], ...]",
                ));
            }
            if c.schedule.windows(2).any(|w| w[1][0] < w[0][0]) {
                return Err(bad(
                    "controller.schedule",
                    "schedule times must not decrease".into(),
                    "",
                ));
            }
            Ok(ControllerChoice::OpenLoop(c.schedule.clone()))
        }
    }
}
