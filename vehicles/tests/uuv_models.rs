//! uuv_simulator-style URDF: the UnderwaterObjectPlugin (`fossen` model with
//! 6×6 matrices) and uuv thruster plugins with their conversion functions,
//! reduced to the 4-DOF model. `tests/data/argus_mini_uuv.urdf` is the Argus
//! Mini of App. A written that way; it must give the model of
//! `argus_mini.urdf`.

use nalgebra::Vector4;
use seaband_vehicles::{
    Allocator, HydrodynamicsSource, LoadedVehicle, ThrustConversion, VehicleError, VehicleFormat,
    WarningKind, builtin, load_vehicle, parse_vehicle,
};

const ARGUS_UUV: &str = include_str!("data/argus_mini_uuv.urdf");

fn load(text: &str) -> LoadedVehicle {
    parse_vehicle(text, "uuv.urdf").unwrap()
}

fn err(text: &str) -> String {
    parse_vehicle(text, "uuv.urdf").unwrap_err().to_string()
}

const DIAGONAL_ADDED_MASS: &str = "54 0 0 0 0 0
            0 72 0 0 0 0
            0 0 360 0 0 0
            0 0 0 3 0 0
            0 0 0 0 4 0
            0 0 0 0 0 5.2";

#[test]
fn uuv_argus_is_the_appendix_a_model() {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/data/argus_mini_uuv.urdf"
    );
    let v = load_vehicle(path).unwrap();
    assert_eq!(v.format, VehicleFormat::Urdf);
    assert_eq!(v.hydrodynamics, HydrodynamicsSource::UuvSimulator);
    assert!(v.warnings.is_empty(), "{:?}", v.warnings);
    let (m, a) = (&v.model, &builtin::argus_mini());
    assert_eq!(m.m_rb, a.m_rb);
    assert_eq!(m.m_a, a.m_a);
    assert_eq!(m.d_linear, a.d_linear);
    assert_eq!(m.d_quadratic, a.d_quadratic);
    // B − W = −0.91 N from ρ g ∇ and m g.
    assert!(
        (m.restoring() - a.restoring()).abs().max() < 1e-9,
        "{}",
        m.restoring()
    );
    assert!((m.buoyancy_n - 881.99).abs() < 1e-9);
    // Thrusters ordered by thrusterID, along each thruster link's x axis.
    let names: Vec<&str> = m.thrusters.iter().map(|t| t.name.as_str()).collect();
    assert_eq!(
        names,
        (1..=6)
            .map(|i| format!("argus/thruster_{i}_joint"))
            .collect::<Vec<_>>()
    );
    for (t, u) in m.thrusters.iter().zip(&a.thrusters) {
        assert!(
            (t.position_body - u.position_body).norm() < 1e-12,
            "{}",
            t.name
        );
        assert!(
            (t.direction_body - u.direction_body).norm() < 1e-12,
            "{}: {} vs {}",
            t.name,
            t.direction_body,
            u.direction_body
        );
        assert_eq!((t.f_min, t.f_max), (u.f_min, u.f_max), "{}", t.name);
        assert_eq!(t.rate_limit_n_per_s, Some(176.25));
    }
    let b = m.allocation_matrix();
    assert!((b - a.allocation_matrix()).abs().max() < 1e-12);
    Allocator::new(m).unwrap();
    // The conversions stay with the model, for a driver that sends commands.
    assert!(matches!(
        v.thrust_commands[0].conversion,
        ThrustConversion::Quadratic { k } if k == 0.0049
    ));
    assert!(matches!(
        v.thrust_commands[2].conversion,
        ThrustConversion::DeadZone { .. }
    ));
    assert!(matches!(
        v.thrust_commands[3].conversion,
        ThrustConversion::Table { .. }
    ));
    assert_eq!(v.thrust_commands[0].force_n(100.0), 0.0049 * 1e4);
    assert_eq!(v.thrust_commands[0].force_n(1e6), 117.5);
    assert_eq!(v.thrust_commands[3].force_n(0.75), (40.0 + 117.5) / 2.0);
}

#[test]
fn off_diagonal_added_mass_is_kept_in_frd_and_large_couplings_are_reported() {
    // uuv matrices are already FRD: (Y, r) = 3 stays +3 (gz's yDotR would too,
    // but (X, r) = 2 stays +2 where gz's xDotR flips).
    let full = "54 0 0 0 20 2
            0 72 0.5 0 0 3
            0 0.5 360 1 0 0
            0 0 1 3 0 0
            20 0 0 0 4 0
            2 3 0 0 0 5.2";
    let v = load(&ARGUS_UUV.replace(DIAGONAL_ADDED_MASS, full));
    let m_a = v.model.m_a;
    assert_eq!(m_a[(0, 3)], 2.0);
    assert_eq!(m_a[(3, 0)], 2.0);
    assert_eq!(m_a[(1, 3)], 3.0);
    assert_eq!(m_a[(1, 2)], 0.5);
    assert_eq!(m_a.diagonal(), Vector4::new(54.0, 72.0, 360.0, 5.2));
    // (X, q) = 20 against √((90 + 54)(7.95 + 4)) = 41.5: 48 %, reported twice
    // (row and column). (Z, p) = 1 against √(450 · 8.04) = 60: 1.7 %, silent.
    let dropped: Vec<(&str, f64)> = v
        .warnings
        .iter()
        .map(|w| match &w.kind {
            WarningKind::LargeDroppedTerm { ratio, reason, .. } => {
                assert!(reason.contains("roll or pitch"), "{reason}");
                (w.element.as_str(), *ratio)
            }
            other => panic!("{other:?}"),
        })
        .collect();
    let expected = 20.0 / (144.0f64 * 11.95).sqrt();
    assert_eq!(dropped.len(), 2, "{dropped:?}");
    assert_eq!(dropped[0].0, "added_mass[X,q]");
    assert_eq!(dropped[1].0, "added_mass[M,u]");
    assert!((dropped[0].1 - expected).abs() < 1e-12);
}

#[test]
fn damping_the_model_cannot_carry_is_dropped_and_large_terms_reported() {
    let linear = "-250 -60 0 0 0 0
        0 -200 0 0 0 0
        0 0 -175 0 0 0
        0 0 0 -20 0 0
        0 0 0 0 -20 0
        0 -5 0 0 0 -15";
    let quadratic = "-350 0 0 0 0 0
        0 -350 0 0 0 -100
        0 0 -400 0 0 0
        0 0 0 -40 0 0
        0 0 0 0 -40 0
        0 0 0 0 0 -75";
    let text = ARGUS_UUV
        .replace(
            "<linear_damping>-250 -200 -175 -20 -20 -15</linear_damping>",
            &format!(
                "<linear_damping>{linear}</linear_damping>\
                 <linear_damping_forward_speed>-100 -20 0 0 0 -30</linear_damping_forward_speed>"
            ),
        )
        .replace(
            "<quadratic_damping>-350 -350 -400 -40 -40 -75</quadratic_damping>",
            &format!("<quadratic_damping>{quadratic}</quadratic_damping>"),
        );
    let v = load(&text);
    let a = builtin::argus_mini();
    assert_eq!(v.model.d_linear, a.d_linear);
    assert_eq!(v.model.d_quadratic, a.d_quadratic);
    // Unit-speed damping: u 600, v 550, r 90. Warnings come in file order.
    let report: Vec<(String, f64, String)> = v
        .warnings
        .iter()
        .map(|w| match &w.kind {
            WarningKind::LargeDroppedTerm { ratio, reason, .. } => {
                (w.element.clone(), *ratio, reason.clone())
            }
            other => panic!("{other:?}"),
        })
        .collect();
    let names: Vec<&str> = report.iter().map(|r| r.0.as_str()).collect();
    // X from v: 60/√(600·550) = 10.4 %; N from v: 5/√(90·550) = 2.2 % (silent);
    // Y from |r| r: 100/√(550·90) = 45 %; forward speed X: 100/600 = 16.7 %,
    // Y: 20/550 = 3.6 % (silent), N: 30/90 = 33 %.
    assert_eq!(
        names,
        [
            "linear_damping[X,v]",
            "linear_damping_forward_speed[X,u]",
            "linear_damping_forward_speed[N,r]",
            "quadratic_damping[Y,r]",
        ]
    );
    assert!((report[0].1 - 60.0 / (600.0f64 * 550.0).sqrt()).abs() < 1e-12);
    assert!(report[1].2.contains("forward-speed"), "{}", report[1].2);
    assert!((report[2].1 - 30.0 / 90.0).abs() < 1e-12);
    assert!(
        report[3].2.contains("uuv_simulator ignores it too"),
        "{}",
        report[3].2
    );
    // The warning prints its line, element and share.
    let shown = v.warnings[0].to_string();
    assert!(
        shown.contains("<linear_damping[X,v]>") && shown.contains("10 %"),
        "{shown}"
    );
}

#[test]
fn uuv_buoyancy_volume_neutral_and_absent() {
    let neutral = ARGUS_UUV
        .replace(
            "<neutrally_buoyant>0</neutrally_buoyant>",
            "<neutrally_buoyant>1</neutrally_buoyant>",
        )
        .replace("<volume>0.0899072375127421</volume>", "");
    let v = load(&neutral);
    assert_eq!(v.model.buoyancy_n, v.model.weight_n);
    assert!(v.warnings.is_empty());
    let none = ARGUS_UUV.replace("<volume>0.0899072375127421</volume>", "");
    let v = load(&none);
    assert_eq!(v.model.buoyancy_n, 0.0);
    assert!(
        matches!(v.warnings[0].kind, WarningKind::Assumed { .. }),
        "{:?}",
        v.warnings
    );
    // Given twice: the seaband element and the uuv volume.
    let twice = ARGUS_UUV.replace(
        "</robot>",
        "<gazebo><seaband><net_buoyancy_n>-1</net_buoyancy_n></seaband></gazebo></robot>",
    );
    assert!(err(&twice).contains("buoyancy given twice"));
    // The seaband weight alone is fine: W changes, B stays ρ g ∇.
    let weight = ARGUS_UUV.replace(
        "</robot>",
        "<gazebo><seaband><weight_n>900</weight_n></seaband></gazebo></robot>",
    );
    let v = load(&weight);
    assert_eq!(v.model.weight_n, 900.0);
    assert!((v.model.buoyancy_n - 881.99).abs() < 1e-9);
}

#[test]
fn bad_uuv_files_get_errors_that_name_the_problem() {
    let cases = [
        (ARGUS_UUV.replace("54 0 0 0 0 0", "-54 0 0 0 0 0"), "added mass is positive"),
        (
            ARGUS_UUV.replace("<linear_damping>-250 ", "<linear_damping>250 "),
            "adds energy",
        ),
        (ARGUS_UUV.replace("54 0 0 0 0 0", "54 0 0 0 0"), "expected 36 numbers, found 35"),
        (
            // |m_ur| = 1000 against m_uu = 144 and m_rr = 18.2: no mass matrix.
            ARGUS_UUV
                .replace("54 0 0 0 0 0", "54 0 0 0 0 1000")
                .replace("0 0 0 0 0 5.2", "1000 0 0 0 0 5.2"),
            "not positive definite",
        ),
        (
            ARGUS_UUV.replace("<type>fossen</type>", "<type>sphere</type>"),
            "hydrodynamic model type \"sphere\"",
        ),
        (
            ARGUS_UUV.replace("<volume>", "<metacentric_width>0.1</metacentric_width><volume>"),
            "surface vessel",
        ),
        (
            ARGUS_UUV.replace(
                "<link name=\"argus/base_link\">\n        <neutrally",
                "<link name=\"argus/arm\"><volume>0</volume></link><link name=\"argus/base_link\">\n        <neutrally",
            ),
            "several links",
        ),
        (
            ARGUS_UUV.replace("<link name=\"argus/base_link\">\n        <neutrally", "<link name=\"argus/hull\">\n        <neutrally"),
            "unknown link \"argus/hull\"",
        ),
        (
            ARGUS_UUV.replacen("<thrustMin>-85</thrustMin>\n        <thrustMax>117.5</thrustMax>", "", 1),
            "unbounded",
        ),
        (ARGUS_UUV.replace("<thrusterID>4</thrusterID>", "<thrusterID>0</thrusterID>"), "two thrusters with thrusterID 0"),
        (ARGUS_UUV.replacen("<type>Basic</type>", "<type>Cubic</type>", 1), "Cubic"),
        (ARGUS_UUV.replacen("<type>FirstOrder</type>", "<type>Second</type>", 1), "Second"),
        (
            ARGUS_UUV.replacen("<jointName>argus/thruster_4_joint</jointName>", "", 1),
            "missing <jointName>",
        ),
        (
            ARGUS_UUV.replace("<outputValues>-85 -30 0 40 117.5</outputValues>", "<outputValues>-85 0 117.5</outputValues>"),
            "expected 5 numbers, found 3",
        ),
    ];
    for (text, needle) in cases {
        let msg = err(&text);
        assert!(msg.starts_with("uuv.urdf"), "{msg}");
        assert!(msg.contains(needle), "expected {needle:?} in: {msg}");
    }
    let e = parse_vehicle(
        &ARGUS_UUV.replace("<type>fossen</type>", "<type>cylinder</type>"),
        "c.urdf",
    )
    .unwrap_err();
    assert!(matches!(e, VehicleError::Unsupported { .. }), "{e:?}");
}
