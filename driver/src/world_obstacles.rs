//! Virtual obstacles from a world file (Sec. 6.2.2: the field trial's two
//! spheres existed only in the planner).
//!
//! The driver reads a seaband world file through `seaband_scenario`, the
//! simulator's own world format (no physics in it): the file is parsed and
//! validated exactly as `seaband validate` does, so a typo is an error with
//! file, line and column, not a silently missing obstacle. Of its
//! `[[obstacles]]` it keeps the static ones the planner is meant to see
//! (`avoid`, default true): `ball`, `capsule` (`a`, `b`, `radius`) and
//! `cuboid` (`size`, `yaw_deg`). A moving obstacle, or a `convex`/`mesh`
//! shape, is an error rather than silently ignored: a virtual obstacle the
//! driver cannot represent must not be pretended away.

use std::path::{Path, PathBuf};

use nalgebra::Vector3;
use seaband_scenario::{MotionSection, ObstacleSection, ScenarioError, ShapeSection};

use crate::feeds::{ShapeMsg, TrackedObstacle};

/// Errors reading virtual obstacles.
#[derive(Debug, thiserror::Error)]
pub enum WorldObstacleError {
    /// The world file could not be read, or is not a valid world: the
    /// scenario's diagnostics (file:line:column, field, help).
    #[error("{0}")]
    World(#[from] ScenarioError),
    /// An obstacle the driver cannot use.
    #[error("{path}: obstacles[{index}] ({name}): {message}")]
    Obstacle {
        /// The world file.
        path: PathBuf,
        /// Index in `[[obstacles]]`.
        index: usize,
        /// Its name.
        name: String,
        /// What is wrong.
        message: String,
    },
}

/// Reads the virtual obstacles of `path`: `(name, obstacle)` pairs.
pub fn load(path: &Path) -> Result<Vec<(String, TrackedObstacle)>, WorldObstacleError> {
    let world = seaband_scenario::load_world(path)?;
    from_obstacles(&world.file.obstacles, path)
}

/// Parses and validates world-file `text` as if read from `path` (relative
/// paths in it resolve against `path`'s directory).
pub fn parse(
    text: &str,
    path: &Path,
) -> Result<Vec<(String, TrackedObstacle)>, WorldObstacleError> {
    let world = seaband_scenario::parse_world(text, path)?;
    from_obstacles(&world.file.obstacles, path)
}

/// The virtual obstacles among a validated world's `[[obstacles]]`.
fn from_obstacles(
    obstacles: &[ObstacleSection],
    path: &Path,
) -> Result<Vec<(String, TrackedObstacle)>, WorldObstacleError> {
    let mut out = Vec::new();
    for (index, o) in obstacles.iter().enumerate() {
        let err = |message: &str| WorldObstacleError::Obstacle {
            path: path.to_owned(),
            index,
            name: o.name.clone(),
            message: message.to_owned(),
        };
        if !o.avoid {
            continue;
        }
        if !matches!(o.motion, None | Some(MotionSection::Static {})) {
            return Err(err(
                "moving obstacles cannot be virtual obstacles of the driver; send them on the obstacle feed",
            ));
        }
        // The scenario's validation has checked that the numbers are finite and
        // the sizes positive.
        let shape = match &o.shape {
            ShapeSection::Ball { radius } => ShapeMsg::Ball { radius: *radius },
            ShapeSection::Cuboid { size } => ShapeMsg::Cuboid {
                half_extents: size.map(|s| s / 2.0),
            },
            ShapeSection::Capsule { a, b, radius } => ShapeMsg::Capsule {
                radius: *radius,
                a: *a,
                b: *b,
            },
            ShapeSection::Convex { .. } | ShapeSection::Mesh { .. } => {
                let kind = if matches!(o.shape, ShapeSection::Convex { .. }) {
                    "convex"
                } else {
                    "mesh"
                };
                return Err(err(&format!(
                    "shape kind `{kind}` cannot be a virtual obstacle of the driver (ball, capsule, cuboid)"
                )));
            }
        };
        out.push((
            o.name.clone(),
            TrackedObstacle {
                shape,
                position: Vector3::from(o.position),
                yaw: o.yaw_deg.to_radians(),
                velocity: Vector3::zeros(),
                sender_t: 0.0,
                received_s: f64::INFINITY,
                is_virtual: true,
            },
        ));
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The rest of a valid world: the driver validates the whole file.
    const WORLD: &str = r#"
        [world]
        name = "x"
        duration_s = 10
        [vehicle]
        model = "argus_mini"
        start = [0, 0, 2]
        [mission]
        waypoints = [[5, 0, 2]]
    "#;

    fn world(obstacles: &str) -> String {
        format!("{WORLD}\n{obstacles}")
    }

    #[test]
    fn reads_the_papers_virtual_obstacles() {
        // Eq. (36).
        let text = world(
            r#"
            [[obstacles]]
            name = "O1"
            shape = { kind = "ball", radius = 1.0 }
            position = [8.0, 19.0, 2.0]
            [[obstacles]]
            name = "O2"
            shape = { kind = "ball", radius = 1 }
            position = [3, 15, 4]
            motion = { kind = "static" }
            [[obstacles]]
            name = "ghost"
            shape = { kind = "ball", radius = 1 }
            position = [0, 0, 4]
            avoid = false
            [[obstacles]]
            name = "rope"
            shape = { kind = "capsule", a = [0, 0, 0], b = [2, 0, 0], radius = 0.1 }
            position = [1, 1, 1]
            [[obstacles]]
            name = "box"
            shape = { kind = "cuboid", size = [2, 4, 6] }
            position = [20, 20, 3]
            yaw_deg = 90
        "#,
        );
        let obs = parse(&text, Path::new("w.toml")).unwrap();
        assert_eq!(obs.len(), 4);
        assert_eq!(obs[0].0, "O1");
        assert_eq!(obs[0].1.position, Vector3::new(8.0, 19.0, 2.0));
        assert_eq!(obs[0].1.shape, ShapeMsg::Ball { radius: 1.0 });
        assert_eq!(obs[1].1.position, Vector3::new(3.0, 15.0, 4.0));
        let (_, rope) = &obs[2];
        assert_eq!(rope.position, Vector3::new(1.0, 1.0, 1.0));
        assert_eq!(
            rope.shape,
            ShapeMsg::Capsule {
                radius: 0.1,
                a: [0.0; 3],
                b: [2.0, 0.0, 0.0]
            }
        );
        let (_, cuboid) = &obs[3];
        assert_eq!(
            cuboid.shape,
            ShapeMsg::Cuboid {
                half_extents: [1.0, 2.0, 3.0]
            }
        );
        assert_eq!(cuboid.yaw, 90f64.to_radians());
    }

    #[test]
    fn unusable_obstacles_are_errors() {
        let moving = world(
            r#"
            [[obstacles]]
            name = "boat"
            shape = { kind = "ball", radius = 1 }
            position = [0, 20, 1]
            motion = { kind = "constant_velocity", velocity = [1, 0, 0] }
        "#,
        );
        let e = parse(&moving, Path::new("w.toml")).unwrap_err().to_string();
        assert!(e.contains("boat") && e.contains("moving"), "{e}");
        let convex = world(
            r#"
            [[obstacles]]
            name = "rock"
            shape = { kind = "convex", points = [[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]] }
            position = [0, 20, 1]
        "#,
        );
        let e = parse(&convex, Path::new("w.toml")).unwrap_err().to_string();
        assert!(e.contains("rock") && e.contains("convex"), "{e}");
    }

    /// The loose `toml::Value` reading this replaced skipped what it did not
    /// know: `[[obstacle]]` (singular) gave no obstacles, a misspelt `yaw_dge`
    /// an unrotated box. Read through the world format, both are errors that
    /// point at the line.
    #[test]
    fn typos_are_located_errors_not_missing_obstacles() {
        let singular = world(
            r#"
            [[obstacle]]
            name = "O1"
            shape = { kind = "ball", radius = 1.0 }
            position = [8.0, 19.0, 2.0]
        "#,
        );
        let e = parse(&singular, Path::new("w.toml")).unwrap_err();
        let WorldObstacleError::World(e) = e else {
            panic!("{e}")
        };
        let d = &e.diagnostics()[0];
        assert!(d.message.contains("obstacle"), "{d}");
        assert!(d.line > 0 && d.column > 0, "{d}");
        let misspelt = world(
            r#"
            [[obstacles]]
            name = "box"
            shape = { kind = "cuboid", size = [2, 4, 6] }
            position = [20, 20, 3]
            yaw_dge = 90
        "#,
        );
        let e = parse(&misspelt, Path::new("w.toml"))
            .unwrap_err()
            .to_string();
        assert!(e.contains("yaw_dge") && e.contains("w.toml:"), "{e}");
    }

    #[test]
    fn an_invalid_value_is_the_scenario_diagnostic() {
        let text = world(
            r#"
            [[obstacles]]
            name = "O1"
            shape = { kind = "ball", radius = -1.0 }
            position = [8.0, 19.0, 2.0]
        "#,
        );
        let e = parse(&text, Path::new("w.toml")).unwrap_err();
        let WorldObstacleError::World(e) = e else {
            panic!("{e}")
        };
        assert!(
            e.diagnostics()
                .iter()
                .any(|d| d.field == "obstacles[0].shape.radius" && d.line > 0),
            "{e}"
        );
    }
}
