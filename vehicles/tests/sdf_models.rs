//! SDF models with gz-sim's Hydrodynamics and Thruster systems: the shipped
//! `bluerov2.sdf` against `bluerov2.urdf`, SDF's pose semantics (1.6–1.9),
//! SDF's inertial defaults, and the errors for what is not supported.

use nalgebra::{Vector3, Vector4};
use seaband_vehicles::{
    Allocator, HydrodynamicsSource, VehicleError, VehicleFormat, WarningKind, builtin,
    parse_vehicle,
};

const BLUEROV2_SDF: &str = include_str!("../bluerov2.sdf");

#[test]
fn shipped_bluerov2_sdf_is_the_urdf_vehicle_plus_its_propeller_placeholders() {
    let sdf = parse_vehicle(BLUEROV2_SDF, "bluerov2.sdf").unwrap();
    assert_eq!(
        sdf.format,
        VehicleFormat::Sdf {
            version: "1.9".into()
        }
    );
    assert_eq!(sdf.hydrodynamics, HydrodynamicsSource::GzSim);
    assert!(sdf.warnings.is_empty(), "{:?}", sdf.warnings);
    assert_eq!(sdf.default_current_ned_m_s, None);
    let (s, u) = (&sdf.model, &builtin::bluerov2());
    assert_eq!(s.name, u.name);
    // Hydrodynamics and restoring force: identical.
    assert_eq!(s.m_a, u.m_a);
    assert_eq!(s.d_linear, u.d_linear);
    assert_eq!(s.d_quadratic, u.d_quadratic);
    assert_eq!((s.weight_n, s.buoyancy_n), (u.weight_n, u.buoyancy_n));
    assert_eq!(s.added_mass_coriolis, u.added_mass_coriolis);
    // Six 1 g propeller links: mass and yaw inertia grow by exactly their share.
    assert!((s.mass_kg() - (u.mass_kg() + 0.006)).abs() < 1e-12);
    let horizontal = 0.156f64.powi(2) + 0.111f64.powi(2);
    let vertical = 0.11f64.powi(2);
    let d_iz = 0.001 * (4.0 * horizontal + 2.0 * vertical) + 6.0 * 1e-6;
    assert!(
        (s.yaw_inertia() - (u.yaw_inertia() + d_iz)).abs() < 1e-12,
        "{} vs {}",
        s.yaw_inertia(),
        u.yaw_inertia() + d_iz
    );
    assert!(s.m_rb[(0, 3)].abs() < 1e-15 && s.m_rb[(1, 3)].abs() < 1e-15);
    // Thrusters: same order, geometry (SDF rotations instead of URDF axes), limits.
    assert_eq!(s.thrusters.len(), 6);
    for (a, b) in s.thrusters.iter().zip(&u.thrusters) {
        assert_eq!(a.name, b.name);
        assert!(
            (a.position_body - b.position_body).norm() < 1e-12,
            "{}",
            a.name
        );
        assert!(
            (a.direction_body - b.direction_body).norm() < 1e-12,
            "{}: {} vs {}",
            a.name,
            a.direction_body,
            b.direction_body
        );
        assert_eq!((a.f_min, a.f_max), (-40.2, 51.5));
        assert_eq!(a.rate_limit_n_per_s, b.rate_limit_n_per_s);
    }
    assert_eq!(s.collision, u.collision);
    Allocator::new(s).unwrap();
}

/// A small SDF model; `links` and `plugins` are spliced in.
fn model(version: &str, links: &str, hydro_extra: &str, thrusters: &str) -> String {
    format!(
        r#"<?xml version="1.0"?>
<sdf version="{version}">
  <model name="frames_rov">
    <pose>10 20 30 0 0 1</pose>
    <link name="hull">
      <pose>0 0 0 0 0 0</pose>
      <inertial>
        <pose>0.1 0 0 0 0 0</pose>
        <mass>20</mass>
        <inertia><ixx>0.4</ixx><iyy>0.5</iyy><izz>0.6</izz></inertia>
      </inertial>
      <collision name="c"><pose>0 0 0.05 0 0 0</pose><geometry><box><size>0.6 0.4 0.2</size></box></geometry></collision>
      <collision name="m"><geometry><mesh><uri>model://x/hull.dae</uri></mesh></geometry></collision>
    </link>
    {links}
    <plugin filename="gz-sim-hydrodynamics-system" name="gz::sim::systems::Hydrodynamics">
      <link_name>hull</link_name>
      <xDotU>-4</xDotU><yDotV>-8</yDotV><zDotW>-9</zDotW><nDotR>-0.3</nDotR>
      <xU>-2</xU><yV>-3</yV><zW>-4</zW><nR>-0.5</nR>
      <xUabsU>-20</xUabsU><yVabsV>-30</yVabsV><zWabsW>-40</zWabsW><nRabsR>-2</nRabsR>
      {hydro_extra}
    </plugin>
    {thrusters}
  </model>
</sdf>"#
    )
}

fn gz_thruster(joint: &str) -> String {
    format!(
        r#"<plugin filename="gz-sim-thruster-system" name="gz::sim::systems::Thruster">
      <joint_name>{joint}</joint_name><max_thrust_cmd>30</max_thrust_cmd><min_thrust_cmd>-20</min_thrust_cmd>
    </plugin>"#
    )
}

const PROP: &str = "<inertial><mass>0.001</mass><inertia><ixx>1e-6</ixx><iyy>1e-6</iyy><izz>1e-6</izz></inertia></inertial>";

fn joint(name: &str, child: &str, inner: &str) -> String {
    format!(
        r#"<joint name="{name}" type="revolute"><parent>hull</parent><child>{child}</child>{inner}</joint>"#
    )
}

#[test]
fn sdf_poses_resolve_through_frames_quaternions_and_degrees() {
    let links = format!(
        r#"
    <frame name="stern" attached_to="hull"><pose>-0.3 0 0 0 0 0</pose></frame>
    <frame name="stern_port"><pose relative_to="stern">0 0.2 0 0 0 90</pose></frame>
    <link name="p1"><pose relative_to="stern_port" degrees="true">0.1 0 0 0 0 0</pose>{PROP}</link>
    <link name="p2"><pose rotation_format="quat_xyzw">0.2 -0.1 0 0 0 0.7071067811865476 0.7071067811865476</pose>{PROP}</link>
    <link name="p3"><pose degrees="true">0 0 0.1 0 90 0</pose>{PROP}</link>
    {j1}{j2}{j3}"#,
        j1 = joint("j1", "p1", "<axis><xyz>1 0 0</xyz></axis>"),
        // The joint frame, rotated 90° about z relative to the child: the axis
        // turns with it; the force still acts at the child link's origin.
        j2 = joint(
            "j2",
            "p2",
            r#"<pose degrees="true">0.5 0.5 0.5 0 0 90</pose><axis><xyz>1 0 0</xyz></axis>"#
        ),
        // No <axis>: SDF's default axis is z (of the joint frame = p3, pitched 90°).
        j3 = joint("j3", "p3", ""),
    );
    let thrusters = ["j1", "j2", "j3"].map(gz_thruster).join("\n");
    let v = parse_vehicle(&model("1.9", &links, "", &thrusters), "frames.sdf").unwrap();
    let t = &v.model.thrusters;
    // stern_port: (−0.3, 0.2, 0) yawed 90° (the degrees attribute is on p1 only:
    // stern_port's "90" is radians). p1 = stern_port · (0.1, 0, 0).
    let yaw = 90.0f64;
    let p1_flu = Vector3::new(-0.3 + 0.1 * yaw.cos(), 0.2 + 0.1 * yaw.sin(), 0.0);
    let frd = |v: Vector3<f64>| Vector3::new(v.x, -v.y, -v.z);
    assert!(
        (t[0].position_body - frd(p1_flu)).norm() < 1e-12,
        "{}",
        t[0].position_body
    );
    let d1_flu = Vector3::new(yaw.cos(), yaw.sin(), 0.0);
    assert!((t[0].direction_body - frd(d1_flu)).norm() < 1e-12);
    // p2: quaternion = 90° about z; joint 90° more: axis x → −x in the model.
    assert!((t[1].position_body - Vector3::new(0.2, 0.1, 0.0)).norm() < 1e-12);
    assert!((t[1].direction_body - Vector3::new(-1.0, 0.0, 0.0)).norm() < 1e-12);
    // p3 pitched +90°: its z axis points forward (+x).
    assert!((t[2].position_body - Vector3::new(0.0, 0.0, -0.1)).norm() < 1e-12);
    assert!((t[2].direction_body - Vector3::new(1.0, 0.0, 0.0)).norm() < 1e-12);
    assert_eq!((t[0].f_min, t[0].f_max), (-20.0, 30.0));
    // The model's own <pose> (its place in the world) does not enter the body.
    // Hull inertial 0.1 m forward: x_g > 0, M_RB(1, 3) = m x_g.
    let m = &v.model;
    let mass = 20.0 + 0.003;
    assert!((m.mass_kg() - mass).abs() < 1e-12);
    let x_g = (20.0 * 0.1 + 0.001 * (p1_flu.x + 0.2 + 0.0)) / mass;
    assert!((m.m_rb[(1, 3)] - mass * x_g).abs() < 1e-12);
    // Collision box 0.05 m up (FLU) → −0.05 m in FRD; the mesh is skipped.
    assert_eq!(m.collision.len(), 1);
    // Hydrodynamics: Fossen's negative values become the model's positive ones.
    assert_eq!(m.m_a.diagonal(), Vector4::new(4.0, 8.0, 9.0, 0.3));
    assert_eq!(m.d_linear, Vector4::new(2.0, 3.0, 4.0, 0.5));
    assert_eq!(m.d_quadratic, Vector4::new(20.0, 30.0, 40.0, 2.0));
}

#[test]
fn sdf_axis_expressed_in_another_frame_and_the_1_6_parent_model_frame() {
    // p yawed 90°: an axis "1 0 0" in the joint (= p) frame points left (+y FLU),
    // in the model frame it points forward.
    let p = format!(r#"<link name="p"><pose degrees="true">0 0 0 0 0 90</pose>{PROP}</link>"#);
    let direction = |version: &str, axis: &str| {
        let links = format!("{p}{}", joint("j", "p", axis));
        let v = parse_vehicle(&model(version, &links, "", &gz_thruster("j")), "axis.sdf").unwrap();
        v.model.thrusters[0].direction_body
    };
    let left_frd = Vector3::new(0.0, -1.0, 0.0);
    let forward = Vector3::new(1.0, 0.0, 0.0);
    let close = |a: Vector3<f64>, b: Vector3<f64>| (a - b).norm() < 1e-12;
    assert!(close(
        direction("1.9", "<axis><xyz>1 0 0</xyz></axis>"),
        left_frd
    ));
    assert!(close(
        direction(
            "1.8",
            r#"<axis><xyz expressed_in="__model__">1 0 0</xyz></axis>"#
        ),
        forward
    ));
    assert!(close(
        direction(
            "1.7",
            r#"<axis><xyz expressed_in="hull">1 0 0</xyz></axis>"#
        ),
        forward
    ));
    assert!(close(
        direction(
            "1.6",
            "<axis><xyz>1 0 0</xyz><use_parent_model_frame>true</use_parent_model_frame></axis>"
        ),
        forward
    ));
    assert!(close(
        direction(
            "1.6",
            "<axis><xyz>1 0 0</xyz><use_parent_model_frame>0</use_parent_model_frame></axis>"
        ),
        left_frd
    ));
}

#[test]
fn a_link_without_inertial_weighs_one_kilogram_as_in_gz_sim() {
    let links = format!(
        r#"<link name="p"><pose>0 0.5 0 0 0 0</pose></link>{}"#,
        joint("j", "p", "")
    );
    let v = parse_vehicle(
        &model("1.9", &links, "", &gz_thruster("j")),
        "noinertia.sdf",
    )
    .unwrap();
    assert!((v.model.mass_kg() - 21.0).abs() < 1e-12);
    // I_z: hull 0.6 + 20·0.1² + (1 + 1·0.5²).
    assert!((v.model.yaw_inertia() - (0.6 + 0.2 + 1.25)).abs() < 1e-12);
    match v.warnings.as_slice() {
        [w] => {
            assert!(w.element.contains("\"p\""), "{w}");
            assert!(matches!(w.kind, WarningKind::Assumed { .. }));
            assert!(w.to_string().contains("1 kg"), "{w}");
        }
        other => panic!("{other:?}"),
    }
}

#[test]
fn bare_model_and_gz_default_current_are_read() {
    let links = format!(r#"<link name="p">{PROP}</link>{}"#, joint("j", "p", ""));
    let text = model(
        "1.9",
        &links,
        "<default_current>0.3 -0.1 0.05</default_current><namespace>rov</namespace>",
        &gz_thruster("j"),
    );
    let start = text.find("<model").unwrap();
    let end = text.find("</model>").unwrap() + "</model>".len();
    let bare = &text[start..end];
    let v = parse_vehicle(bare, "bare.sdf").unwrap();
    assert_eq!(
        v.format,
        VehicleFormat::Sdf {
            version: "1.9".into()
        }
    );
    // gz world ENU (0.3 east, −0.1 north, 0.05 up) → NED (−0.1, 0.3, −0.05).
    assert_eq!(
        v.default_current_ned_m_s,
        Some(Vector3::new(-0.1, 0.3, -0.05))
    );
    // The current belongs to the world: the model is the one without it.
    let plain = parse_vehicle(&model("1.9", &links, "", &gz_thruster("j")), "p.sdf").unwrap();
    assert_eq!(v.model, plain.model);
}

#[test]
fn gz_angular_velocity_commands_become_force_limits() {
    let links = format!(r#"<link name="p">{PROP}</link>{}"#, joint("j", "p", ""));
    let thruster = r#"<plugin filename="gz-sim-thruster-system" name="gz::sim::systems::Thruster">
      <joint_name>j</joint_name><use_angvel_cmd>True</use_angvel_cmd>
      <thrust_coefficient>-0.02</thrust_coefficient><fluid_density>998</fluid_density>
      <propeller_diameter>0.1</propeller_diameter>
      <max_thrust_cmd>300</max_thrust_cmd><min_thrust_cmd>-200</min_thrust_cmd>
    </plugin>"#;
    let v = parse_vehicle(&model("1.9", &links, "", thruster), "angvel.sdf").unwrap();
    // f = K_T ρ D⁴ ω|ω| with K_T < 0: ω = −200 rad/s gives the largest force.
    let k = -0.02 * 998.0 * 1e-4;
    let t = &v.model.thrusters[0];
    assert!((t.f_max - k * -200.0 * 200.0).abs() < 1e-9, "{}", t.f_max);
    assert!((t.f_min - k * 300.0 * 300.0).abs() < 1e-9, "{}", t.f_min);
    assert!((v.thrust_commands[0].force_n(100.0) - k * 1e4).abs() < 1e-12);
}

fn err(text: &str) -> VehicleError {
    parse_vehicle(text, "bad.sdf").unwrap_err()
}

#[test]
fn unsupported_sdf_features_are_named() {
    let links = format!(r#"<link name="p">{PROP}</link>{}"#, joint("j", "p", ""));
    let ok = model("1.9", &links, "", &gz_thruster("j"));
    let cases: Vec<(String, &str)> = vec![
        (
            ok.replace("<link name=\"p\">", "<include><uri>model://prop</uri></include><link name=\"p\">"),
            "<include>",
        ),
        (
            ok.replace("<link name=\"p\">", "<model name=\"arm\"/><link name=\"p\">"),
            "nested models",
        ),
        (
            model("1.6", &links.replace("<link name=\"p\">", "<link name=\"p\"><pose frame=\"hull\">0 0 0 0 0 0</pose>"), "", &gz_thruster("j")),
            "pose@frame",
        ),
        (model("1.5", &links, "", &gz_thruster("j")), "SDF 1.5"),
        (ok.replace("<link_name>hull</link_name>", ""), "missing <link_name>"),
        (ok.replace("<link_name>hull</link_name>", "<link_name>nope</link_name>"), "unknown link \"nope\""),
        (
            ok.replace("<link name=\"p\">", "<link name=\"p\"><pose relative_to=\"ghost\"/>"),
            "no link, joint or frame named \"ghost\"",
        ),
        (
            ok.replace(
                "<link name=\"p\">",
                "<frame name=\"a\"><pose relative_to=\"b\"/></frame><frame name=\"b\"><pose relative_to=\"a\"/></frame><link name=\"p\"><pose relative_to=\"a\"/>",
            ),
            "cycle",
        ),
        (ok.replace("<link name=\"p\">", "<frame name=\"p\"/><link name=\"p\">"), "used twice"),
        (ok.replace("<mass>20</mass>", "<mass>heavy</mass>"), "heavy"),
        (
            ok.replace("<mass>20</mass>", "<mass>20</mass><fluid_added_mass><xx>1</xx></fluid_added_mass>"),
            "fluid_added_mass",
        ),
        (ok.replace("<joint_name>j</joint_name>", "<joint_name>k</joint_name>"), "no joint named \"k\""),
    ];
    for (text, needle) in cases {
        let msg = err(&text).to_string();
        assert!(msg.starts_with("bad.sdf"), "{msg}");
        assert!(msg.contains(needle), "expected {needle:?} in: {msg}");
    }
    let world = r#"<sdf version="1.9"><world name="lake"><model name="m"/></world></sdf>"#;
    let e = err(world);
    assert!(matches!(e, VehicleError::UnsupportedFormat { .. }), "{e}");
    assert!(e.to_string().contains("an SDF world"), "{e}");
}

#[test]
fn unknown_gz_parameters_are_reported_not_silently_read() {
    let links = format!(r#"<link name="p">{PROP}</link>{}"#, joint("j", "p", ""));
    // A typo (xUabsu) and a table current: warned, and the typo adds nothing.
    let v = parse_vehicle(
        &model("1.9", &links, "<xUabsu>-99</xUabsu><lookup_current_x>cx</lookup_current_x><water_density>1025</water_density>", &gz_thruster("j")),
        "typo.sdf",
    )
    .unwrap();
    let elements: Vec<&str> = v.warnings.iter().map(|w| w.element.as_str()).collect();
    assert_eq!(elements, ["xUabsu", "lookup_current_x"]);
    assert_eq!(v.model.d_quadratic[0], 20.0);
    // A coefficient given twice is ambiguous.
    let msg = err(&model("1.9", &links, "<xU>-1</xU>", &gz_thruster("j"))).to_string();
    assert!(msg.contains("xU") && msg.contains("given twice"), "{msg}");
    // gz-sim's own check on the sign of a diagonal term.
    let msg =
        err(&model("1.9", &links, "", &gz_thruster("j")).replace("<zW>-4</zW>", "<zW>4</zW>"))
            .to_string();
    assert!(msg.contains("zW") && msg.contains("Fossen"), "{msg}");
}
