//! Every example config in `driver/examples/` parses, validates, and names a
//! vehicle, planner parameters and (virtual) obstacles that load.

use std::path::Path;

use seaband_driver::band_nav::BandNavigator;
use seaband_driver::config::{CommandMode, DriverConfig};
use seaband_driver::navigator::Navigator;

#[test]
fn every_example_config_is_valid() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("examples");
    let mut n = 0;
    for entry in std::fs::read_dir(&dir).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_none_or(|e| e != "toml") {
            continue;
        }
        let cfg = DriverConfig::load(&path).unwrap_or_else(|e| panic!("{e}"));
        let vehicle = seaband_vehicles::load_urdf(cfg.resolve(&cfg.vehicle.model))
            .unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        let nav = BandNavigator::from_config(&cfg, &vehicle)
            .unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        if let Some(w) = &cfg.obstacles.world {
            let obstacles = seaband_driver::world_obstacles::load(&cfg.resolve(w)).unwrap();
            assert!(!obstacles.is_empty(), "{}", path.display());
        }
        if cfg.link.command == CommandMode::ManualControl {
            assert!(!vehicle.thrusters.is_empty());
            assert!(nav.has_controller(), "{}", path.display());
        }
        n += 1;
    }
    assert!(n >= 3, "only {n} examples");
}

#[test]
fn the_sil_example_matches_the_world_it_flies() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("examples");
    let cfg = DriverConfig::load(&dir.join("argus-field-sil.toml")).unwrap();
    // Eq. (35) and (36).
    assert_eq!(
        cfg.mission.waypoints,
        vec![
            [8.0, 15.0, 3.0],
            [8.0, 22.0, 3.0],
            [2.0, 20.0, 3.0],
            [4.0, 12.0, 3.0]
        ]
    );
    let obstacles =
        seaband_driver::world_obstacles::load(&cfg.resolve(cfg.obstacles.world.as_ref().unwrap()))
            .unwrap();
    let names: Vec<_> = obstacles.iter().map(|(n, _)| n.as_str()).collect();
    assert_eq!(names, ["O1", "O2"]);
    assert_eq!(
        obstacles[0].1.position,
        nalgebra::Vector3::new(8.0, 19.0, 2.0)
    );
    assert_eq!(
        obstacles[1].1.position,
        nalgebra::Vector3::new(3.0, 15.0, 4.0)
    );
}
