//! The simulator and the driver fly one pilot (issue 11): configured each its own way — the
//! simulator from the world file (`seaband_sim::gnc::pilot_config`), the driver from its
//! SIL example config with the world's obstacles as virtual obstacles — and fed the same
//! navigation states, they plan the same setpoints.
//!
//! The states are the true ones of the simulator's own run of field case 6.2.2, one per GNC
//! step. (Closing the loop through MAVLink is `sil_e2e.rs`; there the driver sees `f32`
//! positions and answers a cycle later, so trajectories cannot be bit-equal.)

use nalgebra::Vector4;
use seaband_driver::band_nav::BandNavigator;
use seaband_driver::config::DriverConfig;
use seaband_driver::feeds::{ObstacleTable, ObstacleUpdate};
use seaband_driver::navigator::{NavStatus, Navigator};
use seaband_gnc::{ControllerConfig, NavState, Pilot, PilotStatus};
use seaband_planner::{BandStatus, ObstacleSet, Vec3};
use seaband_sim::build::load;
use seaband_sim::gnc::{RunOptions, pilot_config, run};

#[test]
fn the_driver_plans_what_the_simulator_plans_along_6_2_2() {
    let root = seaband_tests::workspace();
    let (_world, built) = load(&root.join("worlds/field-virtual-obstacles.toml")).unwrap();
    let opts = RunOptions {
        collect_series: true,
        ..Default::default()
    };
    let run = run(&built, &opts).unwrap();
    assert!(run.series.len() > 1000, "{} GNC steps", run.series.len());

    // The simulator's pilot, planning only (its controller has the perturbed model; the
    // driver's GUIDED mode has none).
    let mut config = pilot_config(&built);
    config.controller = ControllerConfig::None;
    let mut sim = Pilot::new(config, &built.vehicle).unwrap();
    let waypoints: Vec<Vec3> = built.mission.iter().map(|p| Vec3::from(*p)).collect();
    sim.set_mission(Vec3::from(built.start), built.start_heading, &waypoints)
        .unwrap();
    let mut obstacles = ObstacleSet::new();
    for o in built.obstacles.iter().filter(|o| o.avoid) {
        obstacles.insert(o.planner_obstacle.clone());
    }

    // The driver's, from its SIL example.
    let cfg = DriverConfig::load(&root.join("driver/examples/argus-field-sil.toml")).unwrap();
    let vehicle = seaband_vehicles::load_urdf(cfg.resolve(&cfg.vehicle.model)).unwrap();
    let mut driver = BandNavigator::from_config(&cfg, &vehicle).unwrap();
    let mut table = ObstacleTable::default();
    let world_file = cfg.resolve(cfg.obstacles.world.as_ref().unwrap());
    for (name, o) in seaband_driver::world_obstacles::load(&world_file).unwrap() {
        table.apply(ObstacleUpdate::Upsert(name, o));
    }
    // The driver's mission starts at its first waypoint's leg like the world's.
    assert_eq!(cfg.mission.waypoints.len(), built.mission.len());
    let first = &run.series[0];
    driver.set_mission(
        Vec3::new(first.x, first.y, first.z),
        first.psi,
        &cfg.mission
            .waypoints
            .iter()
            .map(|w| Vec3::from(*w))
            .collect::<Vec<_>>(),
    );

    let dt = built.gnc_dt;
    let (mut reached_sim, mut reached_driver, mut worst) = (0, 0, 0.0f64);
    for (k, row) in run.series.iter().enumerate() {
        let nav = NavState {
            eta: Vector4::new(row.x, row.y, row.z, row.psi),
            nu: Vector4::new(row.u, row.v, row.w, row.r),
        };
        let plan = sim.plan(dt, &nav, &obstacles, &built.seafloor);
        let out = driver.step(dt, &nav, &table);
        assert_eq!(
            plan.waypoints_reached, out.waypoints_reached,
            "step {k}: waypoints popped"
        );
        reached_sim += plan.waypoints_reached;
        reached_driver += out.waypoints_reached;
        let status_agrees = matches!(
            (&plan.status, &out.status),
            (PilotStatus::Band(BandStatus::Ok), NavStatus::Ok)
                | (
                    PilotStatus::Band(BandStatus::Degraded(_)),
                    NavStatus::Degraded(_)
                )
                | (
                    PilotStatus::Band(BandStatus::Blocked(_)),
                    NavStatus::Blocked(_)
                )
                | (PilotStatus::Done, NavStatus::Done)
        );
        assert!(
            status_agrees,
            "step {k}: {:?} vs {:?}",
            plan.status, out.status
        );
        let dv =
            (plan.velocity_setpoint_world - nalgebra::Vector3::from(out.velocity_world)).norm();
        let dpsi = seaband_gnc::wrap_angle(plan.heading - out.heading).abs();
        worst = worst.max(dv).max(dpsi);
        assert!(
            dv <= 1e-9 && dpsi <= 1e-9,
            "step {k} (t = {:.1} s): velocity {:?} vs {:?}, heading {} vs {}",
            row.t_s,
            plan.velocity_setpoint_world,
            out.velocity_world,
            plan.heading,
            out.heading
        );
        if plan.status == PilotStatus::Done {
            break;
        }
    }
    println!("largest setpoint difference {worst:e}");
    assert_eq!(reached_sim, reached_driver);
    // Both pilots pop on half the acceptance radius (`ESTIMATE_POP_FRACTION`: they are
    // built to steer from an estimate). Fed the true path of a run whose own pilot popped
    // on its estimate, they pop the first three waypoints; the truth comes within 0.83 m of
    // the last, inside the 1 m the world requires but not the 0.5 m they pop on, and the
    // run ends before the 2 m of travel after which they would give up and pop it.
    assert_eq!(
        reached_sim,
        built.mission.len() - 1,
        "the mission along the true path"
    );
}
