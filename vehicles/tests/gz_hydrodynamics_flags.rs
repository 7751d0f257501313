//! Regression (issue 10 §1.11): gz-sim's `<disable_added_mass>` and
//! `<disable_coriolis>` were read as if absent. gz-sim's Hydrodynamics system
//! (`Hydrodynamics.cc`) applies three independent terms: `−M_A ν̇` (off with
//! `disable_added_mass`), `−C_A(ν) ν` built from the diagonal of the same
//! `M_A` (off with `disable_coriolis`; `disable_added_mass` alone keeps it),
//! and the damping. The rigid-body Coriolis is the physics engine's and stays.

use nalgebra::{Matrix4, Vector4};
use seaband_vehicles::parse_urdf;

fn rov(flags: &str) -> String {
    format!(
        r#"<?xml version="1.0"?>
<robot name="flag_rov">
  <link name="base_link">
    <inertial>
      <mass value="20"/>
      <inertia ixx="0.5" ixy="0" ixz="0" iyy="0.6" iyz="0" izz="0.8"/>
    </inertial>
  </link>
  <link name="t1"/>
  <joint name="t1_joint" type="continuous">
    <parent link="base_link"/><child link="t1"/>
    <origin xyz="0 0.2 0" rpy="0 0 0"/><axis xyz="1 0 0"/>
  </joint>
  <gazebo>
    <plugin filename="gz-sim-hydrodynamics-system" name="gz::sim::systems::Hydrodynamics">
      <link_name>base_link</link_name>
      <xDotU>-6</xDotU><yDotV>-14</yDotV><zDotW>-16</zDotW><nDotR>-0.2</nDotR>
      <xUabsU>-30</xUabsU><yVabsV>-50</yVabsV><zWabsW>-70</zWabsW><nRabsR>-4</nRabsR>
      {flags}
    </plugin>
  </gazebo>
  <gazebo>
    <plugin filename="gz-sim-thruster-system" name="gz::sim::systems::Thruster">
      <joint_name>t1_joint</joint_name>
    </plugin>
  </gazebo>
</robot>"#
    )
}

const NU: [f64; 4] = [0.4, -0.3, 0.1, 0.25];

fn nu() -> Vector4<f64> {
    Vector4::from_column_slice(&NU)
}

#[test]
fn disable_added_mass_removes_the_inertia_but_keeps_its_coriolis() {
    let plain = parse_urdf(&rov(""), "plain.urdf").unwrap();
    let m = parse_urdf(
        &rov("<disable_added_mass>true</disable_added_mass>"),
        "no_am.urdf",
    )
    .unwrap();
    // No added inertia: M = M_RB.
    assert_eq!(m.m_a, Matrix4::zeros());
    assert_eq!(m.mass_matrix(), m.m_rb);
    // gz-sim still applies C_A(ν) built from xDotU … (disable_coriolis is false).
    let c_a = m.coriolis_added_mass(&nu());
    assert_eq!(c_a, plain.coriolis_added_mass(&nu()));
    assert_eq!(c_a[(0, 3)], -14.0 * NU[1]); // −m_A,22 v
    assert_eq!(
        m.coriolis(&nu()),
        m.coriolis_rigid_body(&nu()) + plain.coriolis_added_mass(&nu())
    );
}

#[test]
fn disable_coriolis_removes_only_the_added_mass_coriolis() {
    let m = parse_urdf(
        &rov("<disable_coriolis>1</disable_coriolis>"),
        "no_cor.urdf",
    )
    .unwrap();
    assert_eq!(m.m_a[(1, 1)], 14.0);
    assert_eq!(m.coriolis_added_mass(&nu()), Matrix4::zeros());
    // The rigid-body Coriolis is the physics engine's in gz-sim: it stays.
    assert_eq!(m.coriolis(&nu()), m.coriolis_rigid_body(&nu()));
    assert_ne!(m.coriolis_rigid_body(&nu()), Matrix4::zeros());
    // And the acceleration feels it: surge from −C_RB ν only.
    let a = m.acceleration(&Vector4::new(0.0, 0.5, 0.0, 1.0), &Vector4::zeros());
    let m11 = 20.0 + 6.0;
    assert!((a[0] - (20.0 * 0.5 * 1.0) / m11).abs() < 1e-12, "{a}");
}

#[test]
fn both_flags_leave_the_rigid_body_and_the_damping() {
    let m = parse_urdf(
        &rov("<disable_added_mass>True</disable_added_mass><disable_coriolis>true</disable_coriolis>"),
        "none.urdf",
    )
    .unwrap();
    assert_eq!(m.m_a, Matrix4::zeros());
    assert_eq!(m.coriolis(&nu()), m.coriolis_rigid_body(&nu()));
    assert_eq!(m.d_quadratic, Vector4::new(30.0, 50.0, 70.0, 4.0));
}

#[test]
fn false_flags_change_nothing_and_a_bad_flag_is_an_error() {
    let plain = parse_urdf(&rov(""), "plain.urdf").unwrap();
    let off = parse_urdf(
        &rov(
            "<disable_added_mass>false</disable_added_mass><disable_coriolis>0</disable_coriolis>",
        ),
        "off.urdf",
    )
    .unwrap();
    assert_eq!(off, plain);
    let msg = parse_urdf(&rov("<disable_coriolis>yes</disable_coriolis>"), "bad.urdf")
        .unwrap_err()
        .to_string();
    assert!(
        msg.contains("bad.urdf:") && msg.contains("disable_coriolis") && msg.contains("yes"),
        "{msg}"
    );
}

/// `<default_current>` is the world's: returned with the model (in NED), not
/// folded into it. (Uses the new `parse_vehicle`; on the old code the element
/// was dropped without a trace.)
#[test]
fn default_current_is_returned_for_the_world_not_applied_to_the_vehicle() {
    let v = seaband_vehicles::parse_vehicle(
        &rov("<default_current>0.2 0.5 0</default_current>"),
        "current.urdf",
    )
    .unwrap();
    // gz-sim's world is ENU: 0.2 m/s east, 0.5 m/s north → NED (0.5, 0.2, 0).
    assert_eq!(
        v.default_current_ned_m_s,
        Some(nalgebra::Vector3::new(0.5, 0.2, 0.0))
    );
    assert_eq!(v.model, parse_urdf(&rov(""), "plain.urdf").unwrap());
    let msg = seaband_vehicles::parse_vehicle(
        &rov("<default_current>0.2 0.5</default_current>"),
        "bad.urdf",
    )
    .unwrap_err()
    .to_string();
    assert!(
        msg.contains("default_current") && msg.contains("expected 3 numbers"),
        "{msg}"
    );
}
