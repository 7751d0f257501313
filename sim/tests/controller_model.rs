//! Issue 10 §1.7: the low-level controller never gets the true plant. By default
//! it gets the estimator's nominal model; `[controller] model_error` sets its own.

use std::path::Path;

use seaband_sim::build::build;
use seaband_sim::gnc::{RunOptions, nominal_model, nominal_models, run};
use seaband_sim::scenario::{LoadedWorld, load_world};
use seaband_vehicles::VehicleModel;

fn world(name: &str) -> LoadedWorld {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../worlds")
        .join(format!("{name}.toml"));
    load_world(&path).unwrap_or_else(|e| panic!("{e}"))
}

fn same_dynamics(a: &VehicleModel, b: &VehicleModel) -> bool {
    a.m_a == b.m_a
        && a.d_linear == b.d_linear
        && a.d_quadratic == b.d_quadratic
        && a.buoyancy_n == b.buoyancy_n
        && a.mass_matrix() == b.mass_matrix()
}

#[test]
fn the_controller_gets_the_estimators_nominal_model_not_the_plant() {
    // An EKF world with model_error = 0.1 and no controller setting.
    let w = world("field-waypoints");
    let built = build(&w).unwrap();
    assert_eq!(built.controller_model_error, 0.1);
    let m = nominal_models(&built).unwrap();
    let ekf = m.estimator.expect("an EKF world");
    assert!(
        !same_dynamics(&m.controller, &built.vehicle),
        "the controller knows the plant"
    );
    assert!(
        same_dynamics(&m.controller, &ekf),
        "controller and EKF share the nominal model"
    );
    // 10 % off on every term of the perturbation.
    let (p, c) = (&built.vehicle, &m.controller);
    assert!((c.m_a[(0, 0)] / p.m_a[(0, 0)] - 1.1).abs() < 1e-12);
    assert!((c.d_linear[0] / p.d_linear[0] - 0.9).abs() < 1e-12);
    assert!((c.d_quadratic[0] / p.d_quadratic[0] - 1.1).abs() < 1e-12);

    // Its own setting.
    let mut w2 = world("field-waypoints");
    w2.file.controller.model_error = Some(0.3);
    let b2 = build(&w2).unwrap();
    let m2 = nominal_models(&b2).unwrap();
    assert!(same_dynamics(
        &m2.controller,
        &nominal_model(&b2.vehicle, 0.3).unwrap()
    ));
    assert!(
        same_dynamics(m2.estimator.as_ref().unwrap(), &ekf),
        "the EKF keeps its 0.1"
    );
    w2.file.controller.model_error = Some(0.0);
    let m0 = nominal_models(&build(&w2).unwrap()).unwrap();
    assert!(
        same_dynamics(&m0.controller, &built.vehicle),
        "0 is the plant"
    );

    // Truth fed back (the paper's simulations): exact unless asked.
    let mut w3 = world("sim-dynamic-obstacles");
    let b3 = build(&w3).unwrap();
    assert_eq!(b3.controller_model_error, 0.0);
    assert!(nominal_models(&b3).unwrap().estimator.is_none());
    w3.file.controller.model_error = Some(0.1);
    let m3 = nominal_models(&build(&w3).unwrap()).unwrap();
    assert!(!same_dynamics(&m3.controller, &b3.vehicle));

    // Out of range is a located error, not a panic.
    w3.file.controller.model_error = Some(0.95);
    let e = build(&w3).unwrap_err().to_string();
    assert!(e.contains("controller.model_error"), "{e}");
}

/// The setting reaches the loop: the first 20 s of `field-waypoints` with the
/// controller on the plant differ from the default (nominal) run, and the
/// default equals an explicit `model_error = 0.1` to the bit.
#[test]
fn the_controllers_model_changes_the_run() {
    let run = |e: Option<f64>| {
        let mut w = world("field-waypoints");
        w.file.world.duration_s = 20.0;
        w.file.controller.model_error = e;
        let built = build(&w).unwrap();
        let options = RunOptions {
            collect_series: true,
            ..RunOptions::default()
        };
        run(&built, &options).unwrap().series
    };
    let default = run(None);
    let explicit = run(Some(0.1));
    let plant = run(Some(0.0));
    assert_eq!(default, explicit);
    assert_ne!(default, plant);
}
