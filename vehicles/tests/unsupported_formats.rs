//! Files that are not a supported vehicle format get an error that says what
//! was found and what is supported (issue 15, item 10), and an SDF model is no
//! longer read as a URDF with "no root link" (item 8).

use seaband_vehicles::{
    SUPPORTED_FORMATS, VehicleError, load_urdf, load_vehicle, parse_urdf, parse_vehicle,
};

fn found(text: &str) -> String {
    match parse_vehicle(text, "x.file").unwrap_err() {
        VehicleError::UnsupportedFormat {
            source_name,
            found,
            supported,
        } => {
            assert_eq!(source_name, "x.file");
            assert_eq!(supported, SUPPORTED_FORMATS);
            found
        }
        other => panic!("expected UnsupportedFormat, got {other}"),
    }
}

#[test]
fn each_unsupported_kind_is_named() {
    let cases = [
        (
            r#"<?xml version="1.0"?>
<robot xmlns:xacro="http://www.ros.org/wiki/xacro" name="rov">
  <xacro:property name="mass" value="11.5"/>
  <link name="base_link"/>
</robot>"#,
            "an unexpanded xacro file",
        ),
        (
            r#"<robot name="rov"><link name="base_link"><inertial><mass value="${mass}"/></inertial></link></robot>"#,
            "line 1",
        ),
        (
            r#"<mujoco model="rov"><worldbody/></mujoco>"#,
            "MJCF (MuJoCo)",
        ),
        (r#"<COLLADA version="1.4.1"/>"#, "COLLADA mesh"),
        (
            r#"<svg xmlns="http://www.w3.org/2000/svg"/>"#,
            "XML with root <svg>",
        ),
        (
            "<model><name>bluerov2</name><sdf version=\"1.6\">model.sdf</sdf></model>",
            "a Gazebo model.config: load the SDF file it names (\"model.sdf\")",
        ),
        (
            r#"<sdf version="1.9"><light name="sun"/></sdf>"#,
            "an SDF file without a <model>",
        ),
        ("{\"name\": \"rov\"}", "JSON"),
        ("[vehicle]\nurdf = \"bluerov2\"\n", "TOML"),
        ("", "an empty file"),
        ("robot name=rov", "text that is not XML"),
        ("<robot\0>", "binary data"),
    ];
    for (text, needle) in cases {
        let f = found(text);
        assert!(f.contains(needle), "expected {needle:?} in {f:?}");
    }
    // The message says both.
    let msg = parse_vehicle(r#"<mujoco model="rov"/>"#, "rov.xml")
        .unwrap_err()
        .to_string();
    assert!(
        msg.starts_with("rov.xml: unsupported vehicle file: found an MJCF")
            && msg.contains("supported: URDF")
            && msg.contains("SDF 1.6–1.9"),
        "{msg}"
    );
}

#[test]
fn binary_files_are_recognised_before_decoding() {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/data/compressed_vehicle.urdf.gz"
    );
    let msg = load_vehicle(path).unwrap_err().to_string();
    assert!(msg.contains("found a gzip archive, not text"), "{msg}");
    assert!(msg.contains("compressed_vehicle.urdf.gz"), "{msg}");
}

#[test]
fn malformed_xml_keeps_its_position() {
    let msg = parse_vehicle("<robot name='x'>\n<link></robot>", "broken.urdf")
        .unwrap_err()
        .to_string();
    assert!(msg.starts_with("broken.urdf: not well-formed XML"), "{msg}");
    assert!(msg.contains("2:"), "{msg}");
}

const SDF: &str = r#"<sdf version="1.7"><model name="m">
  <link name="hull"><inertial><mass>10</mass></inertial></link>
  <link name="p"><inertial><mass>0.01</mass></inertial></link>
  <joint name="j" type="revolute"><parent>hull</parent><child>p</child></joint>
  <plugin filename="gz-sim-hydrodynamics-system" name="gz::sim::systems::Hydrodynamics">
    <link_name>hull</link_name><xUabsU>-10</xUabsU>
  </plugin>
  <plugin filename="gz-sim-thruster-system" name="gz::sim::systems::Thruster"><joint_name>j</joint_name></plugin>
</model></sdf>"#;

/// Regression: an SDF model given to the URDF reader used to fail with
/// "robot: no root link (no links, or the joints form a cycle)".
#[test]
fn sdf_text_is_not_read_as_a_urdf() {
    let e = parse_urdf(SDF, "m.sdf").unwrap_err();
    assert!(matches!(e, VehicleError::UnsupportedFormat { .. }), "{e}");
    let msg = e.to_string();
    assert!(
        !msg.contains("root link") && msg.contains("an SDF file"),
        "{msg}"
    );
    // The content-dispatching readers take it, under either name.
    let path = std::env::temp_dir().join(format!("seaband-vehicles-{}.sdf", std::process::id()));
    std::fs::write(&path, SDF).unwrap();
    let m = load_urdf(&path);
    std::fs::remove_file(&path).unwrap();
    let m = m.unwrap();
    assert_eq!(m.name, "m");
    assert_eq!(m.thrusters.len(), 1);
    assert_eq!(m.d_quadratic[0], 10.0);
}
