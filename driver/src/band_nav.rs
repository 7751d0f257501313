//! The real [`Navigator`]: a thin wrapper around [`seaband_gnc::Pilot`], the
//! pilot the simulator flies too — the elastic band (Sec. 3, Algorithm 1) with
//! its global fallback, the guidance law (Sec. 4.1, Eq. 23–26, or Eq. 32 with
//! the lab preset), the reference models and, for `MANUAL_CONTROL`, the GSTA
//! of Eq. (27)–(30) with the field gains of Sec. 6.2. The heading rule (held
//! while the next bubble is nearly straight above or below) and the ν̇ the
//! controller sees are the pilot's.
//!
//! The driver's obstacle table (virtual obstacles + the feed; expired by the
//! table) is mirrored into the planner's [`ObstacleSet`] by the pilot crate's
//! [`ObstacleMirror`] under stable ids: new names are inserted, moved balls and
//! cuboids are moved in place, reshaped obstacles and moved capsules are
//! re-inserted, and vanished names are removed. Nothing is touched when the
//! table's revision has not changed.
//!
//! The world-frame velocity sent to ArduSub is Eq. (23) before the rotation
//! into the body: `v_d,world = R_z(χ_d) R_y(Γ_d) [U_d, 0, 0]ᵀ
//! = U_d [cos Γ_d cos χ_d, cos Γ_d sin χ_d, −sin Γ_d]ᵀ`, with χ_d from Eq. (24),
//! Γ_d from Eq. (25) and U_d from Eq. (26); the heading reference is ψ_d = χ_d
//! ([`seaband_gnc::course_velocity_world`]).

use nalgebra::Vector3;
use seaband_autopilot::{
    GstaParams, HeadingReferenceParams, ThrusterHealth, VelocityReferenceParams,
};
use seaband_gnc::{
    ControllerConfig, NavState, ObstacleMirror, Pilot, PilotConfig, PilotError, PilotStatus,
    Target, Track, TrackedShape,
};
use seaband_planner::global::FallbackParams;
use seaband_planner::{
    BandParams, BandStatus, GuidanceParams, ObstacleMotion, ObstacleSet, Prediction, Seafloor,
    SpeedLaw,
};
use seaband_vehicles::VehicleModel;

use crate::config::{CommandMode, DriverConfig, ObstacleMotionChoice, Preset};
use crate::feeds::{ObstacleTable, ShapeMsg, TrackedObstacle};
use crate::navigator::{NavOutput, NavStatus, Navigator};

/// Parameters the planner, the guidance law or the pilot refuses.
#[derive(Debug, thiserror::Error)]
pub enum NavConfigError {
    /// `[planner]`.
    #[error("[planner]: {0}")]
    Planner(seaband_planner::ParamsError),
    /// `[guidance]`.
    #[error("[guidance]: {0}")]
    Guidance(seaband_planner::ParamsError),
    /// The pilot (its controller for the vehicle model, its reference models).
    #[error("the pilot: {0}")]
    Pilot(#[from] PilotError),
    /// `[vehicle] failed_motors` names a thruster the vehicle does not have.
    #[error(
        "[vehicle] failed_motors: motor {index} is out of range: the vehicle `{vehicle}` has \
         {count} thrusters (indexes 0 to {last}, in the vehicle file's order)",
        last = .count.saturating_sub(1)
    )]
    FailedMotor {
        /// The index given.
        index: usize,
        /// The vehicle's name.
        vehicle: String,
        /// How many thrusters it has.
        count: usize,
    },
}

/// Band parameters from the config: the preset, the overrides, and the
/// mission's acceptance radius.
pub fn band_params(cfg: &DriverConfig) -> Result<BandParams, seaband_planner::ParamsError> {
    let p = &cfg.planner;
    let mut b = match p.preset {
        Preset::Field => BandParams::field(),
        Preset::Lab => BandParams::lab(),
        Preset::Simulation => BandParams::simulation(),
    };
    let set = |field: &mut f64, v: Option<f64>| {
        if let Some(v) = v {
            *field = v;
        }
    };
    set(&mut b.k_int, p.k_int);
    set(&mut b.k_ext, p.k_ext);
    set(&mut b.k_surface, p.k_surface);
    set(&mut b.k_seafloor, p.k_seafloor);
    set(&mut b.r_min, p.r_min);
    set(&mut b.r_max, p.r_max);
    set(&mut b.d_safe, p.d_safe);
    set(&mut b.d_ol, p.d_ol);
    b.acceptance_radius = cfg.mission.acceptance_radius_m;
    b.obstacle_motion = match p.obstacle_motion {
        ObstacleMotionChoice::Static => ObstacleMotion::Static,
        // Arrival times from the guidance law the pilot flies (its speed law, U_min, U_max).
        ObstacleMotionChoice::Predict => {
            ObstacleMotion::Predict(Prediction::from_guidance(&guidance_params(cfg)?))
        }
    };
    b.validate()?;
    Ok(b)
}

/// Guidance parameters from the config (preset defaults to the planner's).
pub fn guidance_params(cfg: &DriverConfig) -> Result<GuidanceParams, seaband_planner::ParamsError> {
    let g = &cfg.guidance;
    let mut out = match g.preset.unwrap_or(cfg.planner.preset) {
        Preset::Field => GuidanceParams::field(),
        Preset::Lab => GuidanceParams::lab(),
        Preset::Simulation => GuidanceParams::simulation(),
    };
    if let Some(v) = g.u_min {
        out.u_min = v;
    }
    if let Some(v) = g.u_max {
        out.u_max = v;
    }
    if let Some(t_c) = g.t_c {
        out.speed_law = SpeedLaw::TimeConstant { t_c };
    }
    out.validate()?;
    Ok(out)
}

/// The pilot's configuration from the driver's: `[planner]`, `[guidance]`, `[mission]`,
/// the global fallback with its defaults, and the GSTA with the field gains (Sec. 6.2)
/// when `link.command = "manual_control"` (topside force control); with velocity
/// setpoints ArduSub closes the loop and the pilot has no controller.
pub fn pilot_config(cfg: &DriverConfig) -> Result<PilotConfig, NavConfigError> {
    Ok(PilotConfig {
        band: band_params(cfg).map_err(NavConfigError::Planner)?,
        guidance: guidance_params(cfg).map_err(NavConfigError::Guidance)?,
        fallback: Some(FallbackParams::default()),
        controller: match cfg.link.command {
            CommandMode::ManualControl => ControllerConfig::Gsta(GstaParams::field()),
            CommandMode::Velocity => ControllerConfig::None,
        },
        velocity_reference: VelocityReferenceParams::default(),
        heading_reference: HeadingReferenceParams::default(),
    })
}

/// The [`Navigator`] that flies a [`Pilot`].
pub struct BandNavigator {
    pilot: Pilot,
    mirror: ObstacleMirror<String>,
    synced_revision: Option<u64>,
    seafloor: Seafloor,
}

impl BandNavigator {
    /// A pilot of `config` with `model` as its controller's nominal model.
    pub fn new(config: PilotConfig, model: &VehicleModel) -> Result<Self, PilotError> {
        Ok(Self {
            pilot: Pilot::new(config, model)?,
            mirror: ObstacleMirror::new(),
            synced_revision: None,
            seafloor: Seafloor::None,
        })
    }

    /// From the config ([`pilot_config`]) for the vehicle `model`, with the thrusters of
    /// `[vehicle] failed_motors` marked dead ([`Pilot::mark_thrusters_failed`]).
    pub fn from_config(cfg: &DriverConfig, model: &VehicleModel) -> Result<Self, NavConfigError> {
        let count = model.thrusters.len();
        if let Some(&index) = cfg.vehicle.failed_motors.iter().find(|&&j| j >= count) {
            return Err(NavConfigError::FailedMotor {
                index,
                vehicle: model.name.clone(),
                count,
            });
        }
        let mut nav = Self::new(pilot_config(cfg)?, model)?;
        nav.pilot
            .mark_thrusters_failed(&cfg.vehicle.failed_motors)?;
        Ok(nav)
    }

    /// One line on the failed thrusters and what they cost (`None` while all are healthy):
    /// the τ envelope's surge and heave ranges and the derated `U_max`.
    pub fn fault_summary(&self) -> Option<String> {
        let d = self.pilot.derated_speed()?;
        let dead: Vec<usize> = self
            .pilot
            .thruster_health()
            .iter()
            .enumerate()
            .filter(|(_, h)| **h != ThrusterHealth::Healthy)
            .map(|(j, _)| j)
            .collect();
        let env = self.pilot.envelope()?;
        Some(format!(
            "failed motors {dead:?}: envelope X [{:.0}, {:.0}] N, Z [{:.0}, {:.0}] N; \
             U_max {:.3} -> {:.3} m/s{}",
            env.min[0],
            env.max[0],
            env.min[2],
            env.max[2],
            self.pilot.config().guidance.u_max,
            d.u_max,
            if d.below_u_min {
                " (below U_min: the vehicle cannot hold U_min with the margin)"
            } else {
                ""
            }
        ))
    }

    /// The pilot.
    pub fn pilot(&self) -> &Pilot {
        &self.pilot
    }

    /// The planner's obstacle set (mirrors the driver's table after a step).
    pub fn obstacle_set(&self) -> &ObstacleSet {
        self.mirror.set()
    }

    fn track(o: &TrackedObstacle) -> Track {
        Track {
            shape: match o.shape {
                ShapeMsg::Ball { radius } => TrackedShape::Ball { radius },
                ShapeMsg::Cuboid { half_extents } => TrackedShape::Cuboid { half_extents },
                ShapeMsg::Capsule { radius, a, b } => TrackedShape::Capsule { radius, a, b },
            },
            position: o.position,
            yaw: o.yaw,
            velocity: o.velocity,
            // The feed's message gives a velocity and no uncertainty.
            velocity_std: 0.0,
        }
    }

    fn sync(&mut self, table: &ObstacleTable) {
        if self.synced_revision == Some(table.revision) {
            return;
        }
        self.synced_revision = Some(table.revision);
        let tracks: Vec<(String, Track)> = table
            .obstacles
            .iter()
            .map(|(name, o)| (name.clone(), Self::track(o)))
            .collect();
        self.mirror.sync(tracks.iter().map(|(k, t)| (k, t)));
    }
}

impl Navigator for BandNavigator {
    fn set_mission(&mut self, position: Vector3<f64>, heading: f64, waypoints: &[Vector3<f64>]) {
        // An invalid mission leaves the pilot without a band: `step` reports it blocked.
        let _ = self.pilot.set_mission(position, heading, waypoints);
    }

    fn step(&mut self, dt: f64, nav: &NavState, obstacles: &ObstacleTable) -> NavOutput {
        self.sync(obstacles);
        let plan = self.pilot.plan(dt, nav, self.mirror.set(), &self.seafloor);
        let status = match plan.status {
            PilotStatus::Idle => NavStatus::Blocked("no band (invalid mission or position)".into()),
            PilotStatus::Done => NavStatus::Done,
            PilotStatus::Band(BandStatus::Ok) => NavStatus::Ok,
            PilotStatus::Band(BandStatus::Degraded(r)) => NavStatus::Degraded(format!("{r:?}")),
            PilotStatus::Band(BandStatus::Blocked(r)) => NavStatus::Blocked(format!("{r:?}")),
        };
        let remaining = self.pilot.remaining_waypoints();
        NavOutput {
            status,
            velocity_world: plan.velocity_setpoint_world.into(),
            heading: plan.heading,
            speed: plan.guidance.map_or(0.0, |g| g.speed),
            target: plan.target,
            target_waypoint: remaining.first().map(|w| [w.x, w.y, w.z]),
            remaining_waypoints: remaining.len(),
            waypoints_reached: plan.waypoints_reached,
            bubbles: plan.report.map_or(0, |r| r.bubbles),
            min_clearance: plan
                .report
                .map(|r| r.min_clearance)
                .filter(|c| c.is_finite()),
            band: self.pilot.band_xyzr(),
        }
    }

    /// With failed thrusters the controller's τ is cut to what the working ones produce
    /// ([`Pilot::allocate`]) before it goes to ArduSub, and the controller is told
    /// ([`Pilot::report_applied`], the GSTA's anti-windup); healthy, τ goes out as is.
    fn force(&mut self, dt: f64, nav: &NavState, target: &Target) -> Option<[f64; 4]> {
        let mut tau = self.pilot.control(dt, nav, target).tau?;
        if self.pilot.derated_speed().is_some()
            && let Some(a) = self.pilot.allocate(&tau)
        {
            tau = a.tau;
            self.pilot.report_applied(&tau);
        }
        Some([tau[0], tau[1], tau[2], tau[3]])
    }

    fn has_controller(&self) -> bool {
        self.pilot.config().controller != ControllerConfig::None
    }

    fn set_failed_thrusters(&mut self, failed: &[usize]) -> Result<Option<String>, String> {
        self.pilot
            .mark_thrusters_failed(failed)
            .map_err(|e| e.to_string())?;
        Ok(self.fault_summary())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::path::Path;

    const CFG: &str = r#"
        [vehicle]
        urdf = "v.urdf"
        [mission]
        waypoints = [[8.0, 22.0, 3.0]]
        acceptance_radius_m = 0.5
        [link]
        address = "udpout:127.0.0.1:14550"
    "#;

    #[test]
    fn presets_and_overrides() {
        let cfg = DriverConfig::parse(CFG, Path::new("t"), Path::new(".")).unwrap();
        let b = band_params(&cfg).unwrap();
        assert_eq!(
            b,
            BandParams {
                acceptance_radius: 0.5,
                ..BandParams::field()
            }
        );
        assert_eq!(guidance_params(&cfg).unwrap(), GuidanceParams::field());
        let lab = CFG.replace(
            "[link]",
            "[planner]\npreset = \"lab\"\nk_ext = 3.0\n[guidance]\nu_max = 0.2\n[link]",
        );
        let cfg = DriverConfig::parse(&lab, Path::new("t"), Path::new(".")).unwrap();
        let b = band_params(&cfg).unwrap();
        assert_eq!(b.k_ext, 3.0);
        assert_eq!(b.r_max, BandParams::lab().r_max);
        let g = guidance_params(&cfg).unwrap();
        assert_eq!(g.u_max, 0.2);
        assert_eq!(g.speed_law, GuidanceParams::lab().speed_law);
    }

    fn field_navigator() -> BandNavigator {
        let config = PilotConfig {
            band: BandParams::field(),
            guidance: GuidanceParams::field(),
            fallback: Some(FallbackParams::default()),
            controller: ControllerConfig::None,
            velocity_reference: VelocityReferenceParams::default(),
            heading_reference: HeadingReferenceParams::default(),
        };
        BandNavigator::new(config, &seaband_vehicles::builtin::argus_mini()).unwrap()
    }

    fn at(p: Vector3<f64>, psi: f64) -> NavState {
        NavState {
            eta: nalgebra::Vector4::new(p.x, p.y, p.z, psi),
            nu: nalgebra::Vector4::zeros(),
        }
    }

    #[test]
    fn the_heading_is_held_on_a_near_vertical_leg() {
        // A dive with 1 cm of horizontal offset: the course atan2(0, 0.01) = 0 means nothing;
        // the pilot keeps the heading (0.7 rad), as the simulator always did. (The driver
        // used to send ψ_d = 0.)
        let mut nav = field_navigator();
        let p = Vector3::new(8.0, 15.0, 3.0);
        nav.set_mission(p, 0.7, &[Vector3::new(8.01, 15.0, 12.0)]);
        let table = ObstacleTable::default();
        for _ in 0..10 {
            let out = nav.step(0.1, &at(p, 0.7), &table);
            assert_eq!(out.heading, 0.7, "{out:?}");
            assert!(out.velocity_world[2] > 0.0);
        }
    }

    #[test]
    fn manual_control_gets_the_gsta() {
        let cfg = DriverConfig::parse(CFG, Path::new("t"), Path::new(".")).unwrap();
        let model = seaband_vehicles::builtin::argus_mini();
        assert!(
            !BandNavigator::from_config(&cfg, &model)
                .unwrap()
                .has_controller()
        );
        let manual = CFG.replace(
            "address = \"udpout:127.0.0.1:14550\"",
            "address = \"udpout:127.0.0.1:14550\"\ncommand = \"manual_control\"\nmanual_control_full_scale = [40.0, 40.0, 35.0, 10.0]",
        );
        let cfg = DriverConfig::parse(&manual, Path::new("t"), Path::new(".")).unwrap();
        let mut nav = BandNavigator::from_config(&cfg, &model).unwrap();
        assert!(nav.has_controller());
        let p = Vector3::new(8.0, 15.0, 3.0);
        let tau = nav.force(
            0.1,
            &at(p, 0.0),
            &Target::from_world(&Vector3::new(0.2, 0.0, 0.0), 0.0, 0.0),
        );
        assert!(tau.is_some_and(|t| t[0] > 0.0), "{tau:?}");
    }

    /// `[vehicle] failed_motors`: the pilot knows the thruster is dead, flies a lower `U_max`
    /// (the rule of `seaband_gnc::faults::derated_u_max`), and in `MANUAL_CONTROL` asks
    /// ArduSub only for the τ the working thrusters give; an index beyond the vehicle's
    /// thrusters is refused with a clear message.
    #[test]
    fn failed_motors_derate_the_pilot_and_are_range_checked() {
        let model = seaband_vehicles::builtin::argus_mini();
        let with = |motors: &str, extra: &str| {
            let text = CFG
                .replace(
                    "urdf = \"v.urdf\"",
                    &format!("urdf = \"v.urdf\"\nfailed_motors = {motors}"),
                )
                .replace(
                    "[link]",
                    &format!("[guidance]\npreset = \"simulation\"\n[link]{extra}"),
                );
            DriverConfig::parse(&text, Path::new("t"), Path::new(".")).unwrap()
        };
        let healthy = BandNavigator::from_config(&with("[]", ""), &model).unwrap();
        assert_eq!(healthy.pilot().guidance_params().u_max, 0.5);
        assert_eq!(healthy.fault_summary(), None);

        let broken = BandNavigator::from_config(&with("[0]", ""), &model).unwrap();
        assert_eq!(broken.pilot().thruster_health()[0], ThrusterHealth::Dead);
        let u = broken.pilot().guidance_params().u_max;
        assert!((0.1..0.5).contains(&u), "{u}");
        let summary = broken.fault_summary().unwrap();
        assert!(summary.contains("failed motors [0]"), "{summary}");

        // The open-water step asks for the derated U_max.
        let mut broken = broken;
        let p = Vector3::new(0.0, 0.0, 5.0);
        broken.set_mission(p, 0.0, &[Vector3::new(40.0, 0.0, 5.0)]);
        let out = broken.step(0.1, &at(p, 0.0), &ObstacleTable::default());
        assert!((out.speed - u).abs() < 1e-12, "{} vs {u}", out.speed);
        let v = Vector3::from(out.velocity_world).norm();
        assert!((v - u).abs() < 1e-12, "{v}");

        // Out of range: the vehicle has 6 thrusters.
        let e = BandNavigator::from_config(&with("[1, 6]", ""), &model)
            .err()
            .unwrap()
            .to_string();
        assert!(
            e.contains("motor 6 is out of range") && e.contains("6 thrusters (indexes 0 to 5"),
            "{e}"
        );

        // MANUAL_CONTROL: a surge demand beyond the broken envelope is cut to what the five
        // working thrusters produce (thruster 0 at 0 N); the healthy vehicle sends it as is.
        let manual = |motors| {
            with(
                motors,
                "\ncommand = \"manual_control\"\nmanual_control_full_scale = [40.0, 40.0, 35.0, 10.0]",
            )
        };
        let mut broken = BandNavigator::from_config(&manual("[0]"), &model).unwrap();
        let mut healthy = BandNavigator::from_config(&manual("[]"), &model).unwrap();
        let fast = Target::from_world(&Vector3::new(3.0, 0.0, 0.0), 0.0, 0.0);
        // The vehicle does not move: the reference ramps up and the GSTA's integral grows.
        let (mut demand, mut sent) = ([0.0; 4], [0.0; 4]);
        for _ in 0..100 {
            demand = healthy.force(0.1, &at(p, 0.0), &fast).unwrap();
            sent = broken.force(0.1, &at(p, 0.0), &fast).unwrap();
        }
        let x_max = broken.pilot().envelope().unwrap().max[0];
        assert!(demand[0] > x_max, "{demand:?} vs X_max {x_max}");
        assert!(
            sent[0] > 0.0 && sent[0] < demand[0],
            "{sent:?} vs {demand:?}"
        );
        let again = broken
            .pilot()
            .allocate(&nalgebra::Vector4::from(sent))
            .unwrap();
        assert_eq!(again.produced[0], 0.0);
        for (a, s) in again.tau.iter().zip(sent) {
            assert!((a - s).abs() < 1e-6 * (1.0 + s.abs()), "{again:?}");
        }
    }

    /// Issue 12 §2: the obstacle feed's `velocity` reaches the band. A ball 6 m to the side
    /// of a straight leg, heading for it at 0.25 m/s, crosses the route after ~24 s, about
    /// when the vehicle (at the field preset's U_max = 0.25 m/s) gets there. The paper's band
    /// (`obstacle_motion = "static"`) sees it 5 m off the route whatever its velocity; the
    /// velocity-aware band (`"predict"`) gives way where their paths will meet.
    #[test]
    fn the_feed_velocity_bends_the_velocity_aware_band() {
        let model = seaband_vehicles::builtin::argus_mini();
        let start = Vector3::new(0.0, 0.0, 5.0);
        let goal = Vector3::new(20.0, 0.0, 5.0);
        let band_after = |motion: &str, velocity: Vector3<f64>| {
            let text = CFG.replace(
                "[link]",
                &format!("[planner]\nobstacle_motion = \"{motion}\"\n[link]"),
            );
            let cfg = DriverConfig::parse(&text, Path::new("t"), Path::new(".")).unwrap();
            let mut nav = BandNavigator::from_config(&cfg, &model).unwrap();
            nav.set_mission(start, 0.0, &[goal]);
            let mut table = ObstacleTable::default();
            let mut o = ball(6.0);
            o.position = Vector3::new(6.0, -6.0, 5.0);
            o.velocity = velocity;
            table.apply(crate::feeds::ObstacleUpdate::Upsert("O1".into(), o));
            let mut out = None;
            for _ in 0..30 {
                out = Some(nav.step(0.1, &at(start, 0.0), &table));
            }
            let id = nav.mirror.id(&"O1".to_string()).unwrap();
            assert_eq!(nav.obstacle_set().get(id).unwrap().velocity, velocity);
            (out.unwrap(), nav.pilot().band_xyzr())
        };
        let off_line = |band: &[[f64; 4]]| band.iter().map(|b| b[1].abs()).fold(0.0, f64::max);
        let moving = Vector3::new(0.0, 0.25, 0.0);
        let (_, static_moving) = band_after("static", moving);
        let (_, static_still) = band_after("static", Vector3::zeros());
        let (_, predict_still) = band_after("predict", Vector3::zeros());
        let (out, predict_moving) = band_after("predict", moving);
        // The paper's band ignores the velocity: the same band either way (the ball 5 m off
        // the route bends it by 0.09 m).
        assert_eq!(static_moving, static_still);
        assert!(off_line(&static_still) < 0.2, "{static_still:?}");
        // The velocity-aware band on a ball at rest is the paper's band.
        assert_eq!(predict_still, static_still);
        // On the moving ball it gives way where their paths meet (around x = 6 m), passing
        // behind it (−y, where the ball comes from): 1.3 m off the line.
        let most = predict_moving
            .iter()
            .max_by(|a, b| a[1].abs().total_cmp(&b[1].abs()))
            .unwrap();
        assert!(most[1] < -1.0, "{predict_moving:?}");
        assert!((most[0] - 6.0).abs() < 2.0, "{most:?}");
        assert!(out.velocity_world.iter().all(|v| v.is_finite()));

        // Exactly the planner's velocity-aware band on the same ball with the same velocity:
        // the feed's velocity goes through the table and the mirror unchanged.
        let text = CFG.replace("[link]", "[planner]\nobstacle_motion = \"predict\"\n[link]");
        let cfg = DriverConfig::parse(&text, Path::new("t"), Path::new(".")).unwrap();
        let params = band_params(&cfg).unwrap();
        assert!(matches!(params.obstacle_motion, ObstacleMotion::Predict(p)
            if p.u_max == GuidanceParams::field().u_max));
        let mut set = ObstacleSet::new();
        set.insert(
            seaband_planner::Obstacle::ball(Vector3::new(6.0, -6.0, 5.0), 1.0)
                .with_velocity(moving),
        );
        let mut band = seaband_planner::Band::new(params, start, &[goal]).unwrap();
        for _ in 0..30 {
            band.update(start, &set, &Seafloor::None);
        }
        let direct: Vec<[f64; 4]> = band
            .bubbles()
            .iter()
            .map(|b| [b.center.x, b.center.y, b.center.z, b.radius])
            .collect();
        assert_eq!(predict_moving, direct);
    }

    fn ball(x: f64) -> TrackedObstacle {
        TrackedObstacle {
            shape: ShapeMsg::Ball { radius: 1.0 },
            position: Vector3::new(x, 19.0, 2.0),
            yaw: 0.0,
            velocity: Vector3::zeros(),
            sender_t: 0.0,
            received_s: 0.0,
            is_virtual: false,
        }
    }

    #[test]
    fn obstacle_table_is_mirrored() {
        let mut nav = field_navigator();
        let mut table = ObstacleTable::default();
        table.apply(crate::feeds::ObstacleUpdate::Upsert("O1".into(), ball(8.0)));
        nav.sync(&table);
        assert_eq!(nav.obstacle_set().len(), 1);
        let mut moved = ball(9.0);
        moved.sender_t = 1.0;
        table.apply(crate::feeds::ObstacleUpdate::Upsert("O1".into(), moved));
        nav.sync(&table);
        assert_eq!(nav.obstacle_set().len(), 1);
        let c = nav
            .obstacle_set()
            .clearance(&Vector3::new(9.0, 19.0, 5.0))
            .unwrap()
            .0;
        assert!((c - 2.0).abs() < 1e-9, "moved ball: clearance {c}");
        table.apply(crate::feeds::ObstacleUpdate::Remove("O1".into(), 2.0));
        nav.sync(&table);
        assert!(nav.obstacle_set().is_empty());
    }

    #[test]
    fn steers_below_o1_towards_w2() {
        // Sec. 6.2.2: from w1 to w2 with O1 between them, at the same depth.
        let mut nav = field_navigator();
        let mut table = ObstacleTable::default();
        table.apply(crate::feeds::ObstacleUpdate::Upsert("O1".into(), ball(8.0)));
        let p = Vector3::new(8.0, 15.0, 3.0);
        nav.set_mission(p, 0.0, &[Vector3::new(8.0, 22.0, 3.0)]);
        let mut out = nav.step(0.1, &at(p, 0.0), &table);
        for _ in 0..30 {
            out = nav.step(0.1, &at(p, 0.0), &table);
        }
        assert!(
            !matches!(out.status, NavStatus::Blocked(_)),
            "{:?}",
            out.status
        );
        assert_eq!(out.remaining_waypoints, 1);
        assert_eq!(out.target_waypoint, Some([8.0, 22.0, 3.0]));
        // East-going, and the band bends below O1 (centre depth 2 m) — never above it.
        assert!(out.velocity_world[1] > 0.0, "{:?}", out.velocity_world);
        let deepest = out.band.iter().map(|b| b[2]).fold(f64::MIN, f64::max);
        assert!(
            deepest > 3.0,
            "band should dip below the waypoint depth: {:?}",
            out.band
        );
        assert!(
            out.speed >= GuidanceParams::field().u_min
                && out.speed <= GuidanceParams::field().u_max
        );
    }
}
