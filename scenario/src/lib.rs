//! # seaband-scenario
//!
//! World files: the scenario format, its validation, and where errors are.
//!
//! A world is a TOML file (see `worlds/` and `sim/README.md`) with a vehicle,
//! a mission, obstacles, an environment, parameter presets and the
//! expectations that must hold at the end of the run. [`load_world`] reads,
//! parses (unknown fields rejected) and validates it, returning every error
//! with file, line, column and field, and what would be valid.
//!
//! This crate knows no physics (no Rapier, no Rerun): the simulator
//! (`seaband-sim`, which re-exports it as `seaband_sim::scenario`) builds its
//! worlds from it, and the driver (`seaband-driver`) reads the virtual
//! obstacles of a world file through it, with the same diagnostics.

mod diagnostic;
mod format;
mod location;
mod validate;

use std::path::{Path, PathBuf};

pub use diagnostic::{Diagnostic, ScenarioError, Severity};
pub use format::*;
pub use location::{LineCol, line_col, span_of};

/// A parsed, validated world file.
#[derive(Debug, Clone)]
pub struct LoadedWorld {
    /// The parsed file.
    pub file: WorldFile,
    /// Where it was read from.
    pub path: PathBuf,
    /// Its directory (relative paths in the file are resolved against it).
    pub base_dir: PathBuf,
    /// Its text (kept for locating later findings).
    pub text: String,
    /// Warnings found while validating.
    pub warnings: Vec<Diagnostic>,
}

impl LoadedWorld {
    /// The world's name: `[world] name`, or the file stem.
    pub fn name(&self) -> String {
        self.file.world.name.clone().unwrap_or_else(|| {
            self.path
                .file_stem()
                .map(|s| s.to_string_lossy().into_owned())
                .unwrap_or_else(|| "world".to_string())
        })
    }

    /// A finding at `field` of this file.
    pub fn diagnostic(
        &self,
        severity: Severity,
        field: &str,
        message: impl Into<String>,
        help: Option<String>,
    ) -> Diagnostic {
        Diagnostic::at_field(severity, &self.path, &self.text, field, message, help)
    }
}

/// Reads, parses and validates the world file at `path`.
pub fn load_world(path: &Path) -> Result<LoadedWorld, ScenarioError> {
    let text = std::fs::read_to_string(path).map_err(|source| ScenarioError::Io {
        path: path.to_path_buf(),
        source,
    })?;
    parse_world(&text, path)
}

/// Parses and validates world-file `text` as if read from `path`.
pub fn parse_world(text: &str, path: &Path) -> Result<LoadedWorld, ScenarioError> {
    let base_dir = path
        .parent()
        .map(Path::to_path_buf)
        .unwrap_or_else(|| PathBuf::from("."));
    // Syntax first, with spans.
    let root = match toml::de::DeTable::parse(text) {
        Ok(root) => root,
        Err(e) => {
            return Err(ScenarioError::Invalid(vec![Diagnostic::at_offset(
                Severity::Error,
                path,
                text,
                e.span().map(|s| s.start),
                e.message().trim().to_string(),
                Some("the file is not valid TOML".into()),
            )]));
        }
    };
    let mut checker = validate::Checker::new(path, text);
    validate::check_finite_numbers(&mut checker, root.get_ref());
    if checker.findings.iter().any(Diagnostic::is_error) {
        return Err(ScenarioError::Invalid(checker.findings));
    }
    let file: WorldFile = match toml::from_str(text) {
        Ok(f) => f,
        Err(e) => {
            return Err(ScenarioError::Invalid(vec![Diagnostic::at_offset(
                Severity::Error,
                path,
                text,
                e.span().map(|s| s.start),
                e.message().trim().to_string(),
                Some(
                    "see `seaband validate --help` and the worlds in `worlds/` for the format"
                        .into(),
                ),
            )]));
        }
    };
    validate::check_world(&mut checker, &file, &base_dir);
    let (errors, warnings): (Vec<_>, Vec<_>) =
        checker.findings.into_iter().partition(Diagnostic::is_error);
    if !errors.is_empty() {
        let mut all = errors;
        all.extend(warnings);
        return Err(ScenarioError::Invalid(all));
    }
    Ok(LoadedWorld {
        file,
        path: path.to_path_buf(),
        base_dir,
        text: text.to_string(),
        warnings,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    const MINIMAL: &str = r#"
[world]
duration_s = 10

[vehicle]
urdf = "argus_mini"
start = [0, 0, 2]

[mission]
waypoints = [[5, 0, 2]]
"#;

    fn parse(text: &str) -> Result<LoadedWorld, ScenarioError> {
        parse_world(text, Path::new("test.toml"))
    }

    #[test]
    fn minimal_world_parses_with_defaults() {
        let w = parse(MINIMAL).unwrap();
        assert_eq!(w.file.world.seed, 1);
        assert_eq!(w.file.world.physics_rate_hz, 100.0);
        assert_eq!(w.file.world.gnc_rate_hz, 10.0);
        assert_eq!(w.name(), "test");
    }

    #[test]
    fn unknown_field_is_located() {
        let text = MINIMAL.replace("duration_s = 10", "duration_s = 10\ndurration = 3");
        let err = parse(&text).unwrap_err();
        let d = &err.diagnostics()[0];
        assert_eq!(d.line, 4, "{err}");
        assert!(d.message.contains("durration"), "{err}");
    }

    #[test]
    fn bad_toml_is_located() {
        let text = MINIMAL.replace("start = [0, 0, 2]", "start = [0, 0, 2");
        let err = parse(&text).unwrap_err();
        assert!(err.diagnostics()[0].line >= 7, "{err}");
    }

    #[test]
    fn nan_and_negative_radius_are_errors_with_places() {
        let text = format!(
            "{MINIMAL}\n[[obstacles]]\nname = \"o\"\nposition = [1, nan, 2]\nshape = {{ kind = \"ball\", radius = -1 }}\n"
        );
        let err = parse(&text).unwrap_err();
        let d = &err.diagnostics()[0];
        assert_eq!(d.field, "obstacles[0].position[1]", "{err}");
        assert_eq!(d.line, 14, "{err}");
        let text = text.replace("nan", "0");
        let err = parse(&text).unwrap_err();
        let d = &err.diagnostics()[0];
        assert_eq!(d.field, "obstacles[0].shape.radius", "{err}");
        assert_eq!(d.line, 15, "{err}");
        assert!(err.to_string().contains("test.toml:15:"), "{err}");
    }

    /// Sizes the builder allocates from are bounded: a mistyped `laps` or net resolution is
    /// a located error, not gigabytes (found by the 10⁶-input fuzz campaign of
    /// sim/tests/fuzz_inputs.rs, which `laps = 300000000` drove out of memory).
    /// The grid is validated by the planner's `HeightGrid::from_rows`, its error placed
    /// at the field.
    #[test]
    fn a_bad_seafloor_grid_is_located() {
        let with = |floor: &str| {
            let text = format!("{MINIMAL}\n[environment]\nseafloor = {floor}\n");
            let line = text
                .lines()
                .position(|l| l.starts_with("seafloor"))
                .unwrap()
                + 1;
            (parse(&text), line)
        };
        let (r, line) = with("{ origin = [0, 0], cell_m = [1, 1], depths_m = [[10, 10], [10]] }");
        let err = r.unwrap_err();
        let d = &err.diagnostics()[0];
        assert_eq!(d.field, "environment.seafloor.depths_m[1]", "{err}");
        assert_eq!(d.line, line, "{err}");
        assert!(
            d.message.contains("row 1 has 1 depths, the first has 2"),
            "{err}"
        );
        let (r, _) = with("{ origin = [0, 0], cell_m = [1, -1], depths_m = [[10, 10], [10, 10]] }");
        let err = r.unwrap_err();
        assert_eq!(
            err.diagnostics()[0].field,
            "environment.seafloor.cell_m",
            "{err}"
        );
        let (r, _) = with("{ origin = [0, 0], cell_m = [1, 1], depths_m = [[10, 10, 10]] }");
        let err = r.unwrap_err();
        assert!(err.to_string().contains("at least 2 × 2"), "{err}");
        let (r, _) = with("{ origin = [0, 0], cell_m = [1, 1], depths_m = [[10, 10], [10, -1]] }");
        let err = r.unwrap_err();
        assert_eq!(
            err.diagnostics()[0].field,
            "environment.seafloor.depths_m[1]",
            "{err}"
        );
        let (r, _) = with("{ origin = [0, 0], cell_m = [1, 1], depths_m = [[10, 10], [10, 12]] }");
        assert!(r.is_ok(), "{:?}", r.err());
    }

    #[test]
    fn allocation_sizes_are_bounded() {
        let text = MINIMAL.replace("[mission]\n", "[mission]\nlaps = 300000000\n");
        let err = parse(&text).unwrap_err();
        let d = &err.diagnostics()[0];
        assert_eq!(d.field, "mission.laps", "{err}");
        assert!(parse(&MINIMAL.replace("[mission]\n", "[mission]\nlaps = 260\n")).is_ok());

        let pen = std::fs::read_to_string(
            Path::new(env!("CARGO_MANIFEST_DIR")).join("../worlds/sim-net-pen-docking.toml"),
        )
        .unwrap();
        let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../worlds/x.toml");
        assert!(parse_world(&pen, &path).is_ok());
        for (field, value) in [("segments", 100_000_000), ("rings", 100_000_000)] {
            let text = pen.replace("[net_pen]\n", &format!("[net_pen]\n{field} = {value}\n"));
            let err = parse_world(&text, &path).unwrap_err();
            assert!(
                err.diagnostics()
                    .iter()
                    .any(|d| d.field == format!("net_pen.{field}")),
                "{err}"
            );
        }
    }

    #[test]
    fn waypoint_inside_obstacle_is_a_warning() {
        let text = format!(
            "{MINIMAL}\n[[obstacles]]\nname = \"o\"\nposition = [5, 0, 2]\nshape = {{ kind = \"ball\", radius = 1 }}\n"
        );
        let w = parse(&text).unwrap();
        assert_eq!(w.warnings.len(), 1);
        assert!(
            w.warnings[0].message.contains("inside obstacle `o`"),
            "{}",
            w.warnings[0]
        );
        assert_eq!(w.warnings[0].field, "mission.waypoints[0]");
    }

    #[test]
    fn missing_urdf_and_unknown_expectation_target() {
        let text = MINIMAL.replace("urdf = \"argus_mini\"", "urdf = \"nope.urdf\"")
            + "\n[[expect]]\nkind = \"passes_below\"\nobstacle = \"O9\"\n";
        let err = parse(&text).unwrap_err();
        let msgs: Vec<&str> = err
            .diagnostics()
            .iter()
            .map(|d| d.message.as_str())
            .collect();
        assert!(msgs.iter().any(|m| m.contains("nope.urdf")), "{err}");
        assert!(msgs.iter().any(|m| m.contains("O9")), "{err}");
    }

    #[test]
    fn the_vehicle_key_is_model_and_urdf_its_alias() {
        for key in ["model", "urdf"] {
            let text = MINIMAL.replace("urdf = \"argus_mini\"", &format!("{key} = \"nope.sdf\""));
            let err = parse(&text).unwrap_err();
            let d = err
                .diagnostics()
                .iter()
                .find(|d| d.message.contains("nope.sdf"))
                .unwrap_or_else(|| panic!("{key}: {err}"));
            assert_eq!(d.field, "vehicle.model");
            // The finding points at the line the user wrote, whichever spelling.
            let line = text.lines().position(|l| l.starts_with(key)).unwrap() + 1;
            assert_eq!(d.line, line, "{key}: {d}");
        }
        let both = MINIMAL.replace(
            "urdf = \"argus_mini\"",
            "urdf = \"argus_mini\"\nmodel = \"bluerov2\"",
        );
        assert!(
            parse(&both).is_err(),
            "both spellings at once must be refused"
        );
    }

    #[test]
    fn faults_parse_and_bad_ones_are_located() {
        let ok = format!(
            "{MINIMAL}\n[estimator]\nkind = \"ekf\"\n\n[[faults]]\nt_s = 60\nkind = \"thruster_stuck\"\nthruster = 1\nforce_n = 50\n\n[[faults]]\nt_s = 5\nkind = \"dvl_loss\"\n"
        );
        let w = parse(&ok).unwrap();
        assert_eq!(w.file.faults.len(), 2);
        assert_eq!(
            w.file.faults[0].fault,
            Fault::ThrusterStuck {
                thruster: 1,
                force_n: 50.0
            }
        );
        assert_eq!(w.file.faults[1].fault, Fault::DvlLoss { duration_s: None });
        assert!(w.warnings.is_empty(), "{:?}", w.warnings);

        let cases: [(&str, &str, &str); 6] = [
            (
                "kind = \"thruster_exploded\"\nthruster = 0",
                "thruster_exploded",
                "",
            ),
            ("kind = \"thruster_dead\"", "missing field `thruster`", ""),
            ("kind = \"thruster_dead\"\nthruster = -1", "", ""),
            (
                "kind = \"thruster_degraded\"\nthruster = 0\nfraction = 1.5",
                "outside [0, 1]",
                "faults[0].fraction",
            ),
            (
                "kind = \"sensor_bias\"\nsensor = \"sonar\"\nbias = [1]",
                "unknown sensor `sonar`",
                "faults[0].sensor",
            ),
            (
                "kind = \"sensor_bias\"\nsensor = \"dvl\"\nbias = [1]",
                "takes 3 bias component(s)",
                "faults[0].bias",
            ),
        ];
        for (body, message, field) in cases {
            let text = format!("{MINIMAL}\n[[faults]]\nt_s = 1\n{body}\n");
            let err = parse(&text).unwrap_err();
            let d = &err.diagnostics()[0];
            assert!(d.message.contains(message), "{body}: {err}");
            if !field.is_empty() {
                assert_eq!(d.field, field, "{body}: {err}");
            }
            // Located on or after the `[[faults]]` line.
            let line = text.lines().position(|l| l == "[[faults]]").unwrap() + 1;
            assert!(d.line >= line, "{body}: {d}");
        }
        let negative = format!("{MINIMAL}\n[[faults]]\nt_s = -1\nkind = \"dvl_loss\"\n");
        let err = parse(&negative).unwrap_err();
        assert_eq!(err.diagnostics()[0].field, "faults[0].t_s", "{err}");
        // A sensor fault without an EKF does nothing: a warning says so.
        let truth = format!("{MINIMAL}\n[[faults]]\nt_s = 1\nkind = \"dvl_loss\"\n");
        let w = parse(&truth).unwrap();
        assert!(
            w.warnings[0].message.contains("no effect"),
            "{:?}",
            w.warnings
        );
    }

    #[test]
    fn several_net_pens_are_named_and_one_table_only() {
        const PEN: &str =
            "center = [0, 0]\ndiameter_m = 10\nwall_depth_m = 5\ncone_tip_depth_m = 8\n";
        // `[net_pen]` is the pen `net`; expectations on `net` hold as before.
        let one = format!(
            "{MINIMAL}\n[net_pen]\n{PEN}\n[[expect]]\nkind = \"min_clearance\"\ntarget = \"net\"\nat_least_m = 1\n"
        );
        let w = parse(&one).unwrap();
        let names: Vec<String> = w.file.net_pens().into_iter().map(|n| n.0).collect();
        assert_eq!(names, ["net"]);
        // `[[net_pens]]`: unnamed pens are `net`, `net2`, … by position; named ones keep
        // their names, and each is an expectation target.
        let many = format!(
            "{MINIMAL}\n[[net_pens]]\n{PEN}\n[[net_pens]]\n{PEN}\n[[net_pens]]\nname = \"north\"\n{PEN}\n[[expect]]\nkind = \"min_clearance\"\ntarget = \"net2\"\nat_least_m = 1\n\n[[expect]]\nkind = \"min_clearance\"\ntarget = \"north\"\nat_least_m = 1\n"
        );
        let w = parse(&many).unwrap();
        let pens = w.file.net_pens();
        let names: Vec<&str> = pens.iter().map(|n| n.0.as_str()).collect();
        assert_eq!(names, ["net", "net2", "north"]);
        assert_eq!(pens[2].1, "net_pens[2]");
        // An unknown pen name is an unknown target.
        let unknown = many.replace("target = \"north\"", "target = \"net4\"");
        let err = parse(&unknown).unwrap_err();
        assert!(err.to_string().contains("net4"), "{err}");
        // Both tables at once: refused, with a message that says what to do.
        let both = format!("{MINIMAL}\n[net_pen]\n{PEN}\n[[net_pens]]\n{PEN}");
        let err = parse(&both).unwrap_err();
        let d = &err.diagnostics()[0];
        assert!(
            d.message
                .contains("`[net_pen]` and `[[net_pens]]` cannot both be given"),
            "{err}"
        );
        // Names are unique, and distinct from the obstacles'.
        let twice = format!(
            "{MINIMAL}\n[[net_pens]]\nname = \"a\"\n{PEN}\n[[net_pens]]\nname = \"a\"\n{PEN}"
        );
        let err = parse(&twice).unwrap_err();
        assert_eq!(err.diagnostics()[0].field, "net_pens[1].name", "{err}");
        let clash = format!(
            "{MINIMAL}\n[[obstacles]]\nname = \"a\"\nposition = [50, 0, 2]\nshape = {{ kind = \"ball\", radius = 1 }}\n\n[[net_pens]]\nname = \"a\"\n{PEN}"
        );
        let err = parse(&clash).unwrap_err();
        assert!(
            err.to_string().contains("both a net pen and an obstacle"),
            "{err}"
        );
        // Checks are located per pen.
        let bad = format!(
            "{MINIMAL}\n[[net_pens]]\n{PEN}\n[[net_pens]]\n{}",
            PEN.replace("diameter_m = 10", "diameter_m = -1")
        );
        let err = parse(&bad).unwrap_err();
        assert_eq!(
            err.diagnostics()[0].field,
            "net_pens[1].diameter_m",
            "{err}"
        );
    }
}
