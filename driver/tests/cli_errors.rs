//! The binary's error messages (issue 11 §4).

use std::process::Command;

/// A config whose `obstacles.world` does not exist: the error names the field and the file
/// and says "No such file or directory" once (anyhow's `{:#}` used to print the cause three
/// times, once per error in the chain that displays it).
#[test]
fn a_missing_obstacle_world_is_reported_once() {
    let dir = std::env::temp_dir().join(format!("seaband-cli-errors-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let urdf = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../vehicles/argus_mini.urdf");
    let config = dir.join("driver.toml");
    std::fs::write(
        &config,
        format!(
            "[vehicle]\nmodel = {:?}\n[mission]\nwaypoints = [[8.0, 22.0, 3.0]]\n\
             [link]\naddress = \"udpout:127.0.0.1:14550\"\n[obstacles]\nworld = \"missing.toml\"\n",
            urdf.display().to_string()
        ),
    )
    .unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_seaband-driver"))
        .arg("validate")
        .arg(&config)
        .output()
        .unwrap();
    let _ = std::fs::remove_dir_all(&dir);
    assert_eq!(out.status.code(), Some(1));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("obstacles.world"), "{err}");
    assert!(err.contains("missing.toml"), "{err}");
    let io = std::io::Error::from(std::io::ErrorKind::NotFound).to_string();
    let times = err.matches("No such file or directory").count();
    assert_eq!(times, 1, "{err} ({io})");
}
