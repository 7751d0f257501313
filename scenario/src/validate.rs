//! Checks of a parsed world file: every number finite and in range, every name
//! known, before anything is built or run.

use std::collections::HashSet;
use std::path::Path;

use toml::de::{DeTable, DeValue};

use super::diagnostic::{Diagnostic, Severity};
use super::format::{
    Expectation, FAULT_SENSORS, Fault, MotionSection, ObstacleSection, SeafloorSection,
    ShapeSection, WorldFile, sensor_bias_len,
};

/// Collects findings for one file.
pub(crate) struct Checker<'a> {
    file: &'a Path,
    text: &'a str,
    /// Findings so far.
    pub findings: Vec<Diagnostic>,
}

impl<'a> Checker<'a> {
    pub(crate) fn new(file: &'a Path, text: &'a str) -> Self {
        Self {
            file,
            text,
            findings: Vec::new(),
        }
    }

    pub(crate) fn error(&mut self, field: &str, message: impl Into<String>, help: &str) {
        let help = (!help.is_empty()).then(|| help.to_string());
        self.findings.push(Diagnostic::at_field(
            Severity::Error,
            self.file,
            self.text,
            field,
            message,
            help,
        ));
    }

    pub(crate) fn warning(&mut self, field: &str, message: impl Into<String>, help: &str) {
        let help = (!help.is_empty()).then(|| help.to_string());
        self.findings.push(Diagnostic::at_field(
            Severity::Warning,
            self.file,
            self.text,
            field,
            message,
            help,
        ));
    }

    fn positive(&mut self, field: &str, value: f64, unit: &str) {
        if !(value.is_finite() && value > 0.0) {
            self.error(
                field,
                format!("must be a positive number of {unit}, got {value}"),
                &format!("use a finite value > 0 ({unit})"),
            );
        }
    }

    fn non_negative(&mut self, field: &str, value: f64, unit: &str) {
        if !(value.is_finite() && value >= 0.0) {
            self.error(
                field,
                format!("must be a non-negative number of {unit}, got {value}"),
                &format!("use a finite value >= 0 ({unit})"),
            );
        }
    }

    fn finite3(&mut self, field: &str, v: &[f64; 3]) {
        if v.iter().any(|x| !x.is_finite()) {
            self.error(
                field,
                format!("must be three finite numbers, got {v:?}"),
                "write [x, y, z] in metres (NED: z is depth, positive down)",
            );
        }
    }
}

/// Every float in the document must be finite (TOML allows `nan` and `inf`).
pub(crate) fn check_finite_numbers(checker: &mut Checker<'_>, root: &DeTable<'_>) {
    fn walk(checker: &mut Checker<'_>, prefix: &str, value: &DeValue<'_>) {
        match value {
            DeValue::Float(f) => {
                let s = f.as_str().trim_start_matches(['+', '-']);
                if s == "nan" || s == "inf" {
                    checker.error(
                        prefix,
                        format!("`{}` is not a finite number", f.as_str()),
                        "world files take finite numbers only",
                    );
                }
            }
            DeValue::Array(a) => {
                for (i, v) in a.iter().enumerate() {
                    walk(checker, &format!("{prefix}[{i}]"), v.get_ref());
                }
            }
            DeValue::Table(t) => {
                for (k, v) in t.iter() {
                    let p = if prefix.is_empty() {
                        k.get_ref().to_string()
                    } else {
                        format!("{prefix}.{}", k.get_ref())
                    };
                    walk(checker, &p, v.get_ref());
                }
            }
            _ => {}
        }
    }
    for (k, v) in root.iter() {
        walk(checker, k.get_ref(), v.get_ref());
    }
}

/// Range and consistency checks of a parsed world.
pub(crate) fn check_world(c: &mut Checker<'_>, w: &WorldFile, base_dir: &Path) {
    check_rates(c, w);
    check_vehicle(c, w, base_dir);
    check_mission(c, w);
    check_environment(c, w);
    let names = check_obstacles(c, w, base_dir);
    check_net_pens(c, w, &names);
    check_waypoints_clear(c, w);
    check_expectations(c, w, &names);
    check_faults(c, w);
}

/// `[world]`: duration and rates.
fn check_rates(c: &mut Checker<'_>, w: &WorldFile) {
    c.positive("world.duration_s", w.world.duration_s, "s");
    c.positive("world.physics_rate_hz", w.world.physics_rate_hz, "Hz");
    c.positive("world.gnc_rate_hz", w.world.gnc_rate_hz, "Hz");
    c.non_negative("world.settle_s", w.world.settle_s, "s");
    if w.world.physics_rate_hz.is_finite()
        && w.world.gnc_rate_hz.is_finite()
        && w.world.gnc_rate_hz > w.world.physics_rate_hz
    {
        c.error(
            "world.gnc_rate_hz",
            format!(
                "GNC rate {} Hz is faster than the physics rate {} Hz",
                w.world.gnc_rate_hz, w.world.physics_rate_hz
            ),
            "the GNC loop runs on top of the physics: use gnc_rate_hz <= physics_rate_hz",
        );
    }
    if w.world.physics_rate_hz.is_finite() && !(10.0..=10_000.0).contains(&w.world.physics_rate_hz)
    {
        c.error(
            "world.physics_rate_hz",
            format!("{} Hz is outside 10–10000 Hz", w.world.physics_rate_hz),
            "100 Hz is the default",
        );
    }
}

/// `[vehicle]`: start, clearance radius, rate limit, and that its file exists.
fn check_vehicle(c: &mut Checker<'_>, w: &WorldFile, base_dir: &Path) {
    c.finite3("vehicle.start", &w.vehicle.start);
    c.non_negative(
        "vehicle.clearance_radius_m",
        w.vehicle.clearance_radius_m,
        "m",
    );
    if let Some(r) = w.vehicle.thruster_rate_limit_n_per_s {
        c.positive("vehicle.thruster_rate_limit_n_per_s", r, "N/s");
    }
    let builtin = matches!(w.vehicle.model.as_str(), "argus_mini" | "bluerov2");
    if !builtin && !base_dir.join(&w.vehicle.model).is_file() {
        c.error(
            "vehicle.model",
            format!(
                "vehicle file `{}` not found (looked in {})",
                w.vehicle.model,
                base_dir.display()
            ),
            "give a path relative to the world file, or a built-in vehicle: `argus_mini`, `bluerov2`",
        );
    }
}

/// `[mission]`: waypoints, acceptance radius, laps.
fn check_mission(c: &mut Checker<'_>, w: &WorldFile) {
    if w.mission.waypoints.is_empty() {
        c.error(
            "mission.waypoints",
            "the mission has no waypoints",
            "list at least one [x, y, z] waypoint",
        );
    }
    for (i, wp) in w.mission.waypoints.iter().enumerate() {
        c.finite3(&format!("mission.waypoints[{i}]"), wp);
    }
    if let Some(r) = w.mission.acceptance_radius_m {
        c.positive("mission.acceptance_radius_m", r, "m");
    }
    if w.mission.laps == Some(0) {
        c.error(
            "mission.laps",
            "laps must be at least 1",
            "use laps = 1 or more",
        );
    }
    // The laps are unrolled into one waypoint list when the world is built: bound it, so
    // a mistyped `laps` is an error, not an allocation of gigabytes.
    let laps = w.mission.laps.unwrap_or(1);
    if laps
        .checked_mul(w.mission.waypoints.len())
        .is_none_or(|n| n > MAX_MISSION_WAYPOINTS)
    {
        c.error(
            "mission.laps",
            format!(
                "{laps} laps of {} waypoints is more than {MAX_MISSION_WAYPOINTS} waypoints",
                w.mission.waypoints.len()
            ),
            "use fewer laps (a 24 h soak of 6.2.2 is 260 laps)",
        );
    }
}

/// The most waypoints a mission may unroll to (`laps` × the waypoint list).
pub const MAX_MISSION_WAYPOINTS: usize = 100_000;
/// The most segments around a net pen's mesh.
pub const MAX_NET_SEGMENTS: usize = 1024;
/// The most rings down a net pen's mesh.
pub const MAX_NET_RINGS: usize = 256;

/// `[environment]`: current, waves, seafloor.
fn check_environment(c: &mut Checker<'_>, w: &WorldFile) {
    if let Some(cur) = &w.environment.current {
        c.non_negative("environment.current.speed_m_s", cur.speed_m_s, "m/s");
    }
    if let Some(wv) = &w.environment.waves {
        c.non_negative("environment.waves.hs_m", wv.hs_m, "m");
        c.positive("environment.waves.tp_s", wv.tp_s, "s");
        if let Some(g) = wv.gamma {
            c.positive("environment.waves.gamma", g, "(dimensionless)");
        }
        if wv.components == Some(0) {
            c.error(
                "environment.waves.components",
                "a wave field needs at least one component",
                "omit it for the default",
            );
        }
    }
    if let Some(sf) = &w.environment.seafloor {
        check_seafloor(c, sf);
    }
}

/// `[[obstacles]]`: unique, allowed names, positions, shapes and motions. Returns the
/// obstacles' names.
fn check_obstacles<'w>(c: &mut Checker<'_>, w: &'w WorldFile, base_dir: &Path) -> HashSet<&'w str> {
    let mut names = HashSet::new();
    for (i, o) in w.obstacles.iter().enumerate() {
        let p = format!("obstacles[{i}]");
        if !names.insert(o.name.as_str()) {
            c.error(
                &format!("{p}.name"),
                format!("obstacle name `{}` is used twice", o.name),
                "obstacle names must be unique (expectations refer to them)",
            );
        }
        if matches!(o.name.as_str(), "net" | "seafloor" | "surface" | "any") || o.name.is_empty() {
            c.error(
                &format!("{p}.name"),
                format!("`{}` is not allowed as an obstacle name", o.name),
                "`net`, `seafloor`, `surface` and `any` are reserved for expectations",
            );
        }
        c.finite3(&format!("{p}.position"), &o.position);
        check_shape(c, &p, o, base_dir);
        if let Some(m) = &o.motion {
            check_motion(c, &p, m);
        }
    }
    names
}

/// `[net_pen]` / `[[net_pens]]`: names (unique, not an obstacle's) and dimensions.
fn check_net_pens(c: &mut Checker<'_>, w: &WorldFile, names: &HashSet<&str>) {
    if w.net_pen.is_some() && !w.net_pens.is_empty() {
        c.error(
            "net_pens",
            "`[net_pen]` and `[[net_pens]]` cannot both be given",
            "use `[net_pen]` for one pen, or move it into `[[net_pens]]` (one table per pen)",
        );
    }
    let mut pen_names = HashSet::new();
    for (name, p, net) in w.net_pens() {
        if !pen_names.insert(name.clone()) {
            c.error(
                &format!("{p}.name"),
                format!("net pen name `{name}` is used twice"),
                "net pen names must be unique (unnamed pens are `net`, `net2`, … by position)",
            );
        }
        if matches!(name.as_str(), "seafloor" | "surface" | "any") || name.is_empty() {
            c.error(
                &format!("{p}.name"),
                format!("`{name}` is not allowed as a net pen name"),
                "`seafloor`, `surface` and `any` are reserved for expectations",
            );
        }
        if names.contains(name.as_str()) {
            c.error(
                &format!("{p}.name"),
                format!("`{name}` is both a net pen and an obstacle"),
                "expectations refer to pens and obstacles by name: give them different names",
            );
        }
        c.positive(&format!("{p}.diameter_m"), net.diameter_m, "m");
        c.positive(&format!("{p}.wall_depth_m"), net.wall_depth_m, "m");
        if !(net.cone_tip_depth_m.is_finite() && net.cone_tip_depth_m > net.wall_depth_m) {
            c.error(
                &format!("{p}.cone_tip_depth_m"),
                format!(
                    "the cone tip ({} m) must be deeper than the wall ({} m)",
                    net.cone_tip_depth_m, net.wall_depth_m
                ),
                "e.g. wall_depth_m = 15, cone_tip_depth_m = 25",
            );
        }
        if let Some(s) = net.segments
            && !(8..=MAX_NET_SEGMENTS).contains(&s)
        {
            c.error(
                &format!("{p}.segments"),
                format!("{s} segments: 8 to {MAX_NET_SEGMENTS}"),
                "default 48",
            );
        }
        if let Some(r) = net.rings
            && !(1..=MAX_NET_RINGS).contains(&r)
        {
            c.error(
                &format!("{p}.rings"),
                format!("{r} rings: 1 to {MAX_NET_RINGS}"),
                "default 8",
            );
        }
    }
}

/// A waypoint inside an obstacle (at t = 0) cannot be reached safely: warn.
fn check_waypoints_clear(c: &mut Checker<'_>, w: &WorldFile) {
    for (i, wp) in w.mission.waypoints.iter().enumerate() {
        for o in &w.obstacles {
            if inside_at_start(o, wp) {
                c.warning(
                    &format!("mission.waypoints[{i}]"),
                    format!("waypoint {:?} is inside obstacle `{}` at t = 0", wp, o.name),
                    "the planner holds waypoints fixed; the band will report it as degraded",
                );
            }
        }
    }
}

/// `[[expect]]`: expectations refer to things that exist, with finite bounds.
fn check_expectations(c: &mut Checker<'_>, w: &WorldFile, names: &HashSet<&str>) {
    for (i, entry) in w.expect.iter().enumerate() {
        let p = format!("expect[{i}]");
        if entry
            .known_failure
            .as_ref()
            .is_some_and(|r| r.trim().is_empty())
        {
            c.error(
                &format!("{p}.known_failure"),
                "must say why the expectation fails",
                "state the measured outcome and its cause, or remove the key",
            );
        }
        match &entry.expectation {
            Expectation::MinClearance { target, at_least_m } => {
                if !is_target(w, target) {
                    c.error(
                        &format!("{p}.target"),
                        format!("no obstacle named `{target}`"),
                        &targets_help(w),
                    );
                }
                if !at_least_m.is_finite() {
                    c.error(&format!("{p}.at_least_m"), "must be finite", "");
                }
            }
            Expectation::PassesBelow { obstacle, margin_m }
            | Expectation::PassesAbove { obstacle, margin_m } => {
                if !names.contains(obstacle.as_str()) {
                    c.error(
                        &format!("{p}.obstacle"),
                        format!("no obstacle named `{obstacle}`"),
                        &targets_help(w),
                    );
                }
                if let Some(m) = margin_m {
                    c.non_negative(&format!("{p}.margin_m"), *m, "m");
                }
            }
            Expectation::TimeLimit { at_most_s } => {
                c.positive(&format!("{p}.at_most_s"), *at_most_s, "s");
            }
            Expectation::EstimationError { at_most_m } => {
                c.positive(&format!("{p}.at_most_m"), *at_most_m, "m");
                if w.estimator.kind.as_deref() != Some("ekf") {
                    c.error(
                        &format!("{p}.kind"),
                        "an estimation_error expectation needs an estimator",
                        "set [estimator] kind = \"ekf\"",
                    );
                }
            }
            Expectation::AllWaypointsReached {} | Expectation::NoCollision {} => {}
        }
    }
}

/// `[[faults]]`: times, numbers and sensor names (thruster indices are checked against
/// the vehicle when the world is built, see `seaband_sim::build`).
fn check_faults(c: &mut Checker<'_>, w: &WorldFile) {
    for (i, entry) in w.faults.iter().enumerate() {
        let p = format!("faults[{i}]");
        c.non_negative(&format!("{p}.t_s"), entry.t_s, "s");
        let sensor_ok = |c: &mut Checker<'_>, sensor: &str| {
            let ok = FAULT_SENSORS.contains(&sensor);
            if !ok {
                c.error(
                    &format!("{p}.sensor"),
                    format!("unknown sensor `{sensor}`"),
                    &format!("one of: {}", FAULT_SENSORS.join(", ")),
                );
            }
            ok
        };
        match &entry.fault {
            Fault::ThrusterDead { .. } => {}
            Fault::ThrusterStuck { force_n, .. } => {
                if !force_n.is_finite() {
                    c.error(&format!("{p}.force_n"), "must be finite", "a force in N");
                }
            }
            Fault::ThrusterDegraded { fraction, .. } => {
                if !(0.0..=1.0).contains(fraction) {
                    c.error(
                        &format!("{p}.fraction"),
                        format!("{fraction} is outside [0, 1]"),
                        "the fraction of the thruster's limits that remains, e.g. 0.5",
                    );
                }
            }
            Fault::SensorBias { sensor, bias } => {
                if sensor_ok(c, sensor)
                    && let Some(n) = sensor_bias_len(sensor)
                    && bias.len() != n
                {
                    c.error(
                        &format!("{p}.bias"),
                        format!("`{sensor}` takes {n} bias component(s), got {}", bias.len()),
                        "usbl [north_m, east_m], depth [m], compass [deg], dvl [u, v, w] m/s, gyro [rad/s]",
                    );
                }
            }
            Fault::SensorFrozen { sensor, duration_s } => {
                sensor_ok(c, sensor);
                if let Some(d) = duration_s {
                    c.positive(&format!("{p}.duration_s"), *d, "s");
                }
            }
            Fault::UsblOutliers {
                duration_s,
                magnitude_m,
                probability,
            } => {
                c.positive(&format!("{p}.duration_s"), *duration_s, "s");
                c.non_negative(&format!("{p}.magnitude_m"), *magnitude_m, "m");
                if let Some(q) = probability
                    && !(0.0..=1.0).contains(q)
                {
                    c.error(
                        &format!("{p}.probability"),
                        format!("{q} is outside [0, 1]"),
                        "default 1: every fix in the burst is an outlier",
                    );
                }
            }
            Fault::DvlLoss { duration_s } => {
                if let Some(d) = duration_s {
                    c.positive(&format!("{p}.duration_s"), *d, "s");
                }
            }
            Fault::CurrentStep { speed_m_s, .. } => {
                c.non_negative(&format!("{p}.speed_m_s"), *speed_m_s, "m/s");
            }
        }
        let sensor_fault = !matches!(
            entry.fault,
            Fault::ThrusterDead { .. }
                | Fault::ThrusterStuck { .. }
                | Fault::ThrusterDegraded { .. }
                | Fault::CurrentStep { .. }
        );
        if sensor_fault && w.estimator.kind.as_deref() != Some("ekf") {
            c.warning(
                &format!("{p}.kind"),
                format!(
                    "a `{}` fault has no effect: the vehicle navigates on the truth",
                    entry.fault.kind()
                ),
                "sensor faults act on the EKF's sensors: set [estimator] kind = \"ekf\"",
            );
        }
    }
}

/// Whether `p` is inside the obstacle's shape at its start pose (balls, boxes, capsules).
fn inside_at_start(o: &ObstacleSection, p: &[f64; 3]) -> bool {
    let d = [
        p[0] - o.position[0],
        p[1] - o.position[1],
        p[2] - o.position[2],
    ];
    match &o.shape {
        ShapeSection::Ball { radius } => norm(d) < *radius,
        ShapeSection::Cuboid { size } => {
            let (s, co) = o.yaw_deg.to_radians().sin_cos();
            let local = [co * d[0] + s * d[1], -s * d[0] + co * d[1], d[2]];
            (0..3).all(|k| local[k].abs() < size[k] / 2.0)
        }
        ShapeSection::Capsule { a, b, radius } => {
            let ab = [b[0] - a[0], b[1] - a[1], b[2] - a[2]];
            let ad = [d[0] - a[0], d[1] - a[1], d[2] - a[2]];
            let len2 = ab.iter().map(|x| x * x).sum::<f64>();
            let t = if len2 > 0.0 {
                ((ad[0] * ab[0] + ad[1] * ab[1] + ad[2] * ab[2]) / len2).clamp(0.0, 1.0)
            } else {
                0.0
            };
            norm([ad[0] - t * ab[0], ad[1] - t * ab[1], ad[2] - t * ab[2]]) < *radius
        }
        ShapeSection::Convex { .. } | ShapeSection::Mesh { .. } => false,
    }
}

fn norm(v: [f64; 3]) -> f64 {
    (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt()
}

fn is_target(w: &WorldFile, target: &str) -> bool {
    matches!(target, "seafloor" | "surface" | "any")
        || w.net_pens().iter().any(|(name, _, _)| name == target)
        || w.obstacles.iter().any(|o| o.name == target)
}

fn targets_help(w: &WorldFile) -> String {
    let mut names: Vec<&str> = w.obstacles.iter().map(|o| o.name.as_str()).collect();
    let pens = w.net_pens();
    names.extend(pens.iter().map(|(name, _, _)| name.as_str()));
    names.extend(["seafloor", "surface", "any"]);
    format!("known targets: {}", names.join(", "))
}

fn check_seafloor(c: &mut Checker<'_>, sf: &SeafloorSection) {
    match (&sf.depth_m, &sf.depths_m, &sf.slope) {
        (Some(d), None, None) => c.positive("environment.seafloor.depth_m", *d, "m"),
        (Some(d), None, Some(_)) => {
            c.positive("environment.seafloor.depth_m", *d, "m");
            if sf.origin.is_none() || sf.extent.is_none() {
                c.error(
                    "environment.seafloor.slope",
                    "a sloping seafloor needs `origin` and `extent`",
                    "origin = [x0, y0], extent = [x_min, x_max, y_min, y_max]",
                );
            }
        }
        (None, Some(rows), None) => {
            if sf.origin.is_none() || sf.cell_m.is_none() {
                c.error(
                    "environment.seafloor.depths_m",
                    "a grid seafloor needs `origin` and `cell_m`",
                    "origin = [x0, y0], cell_m = [dx, dy]",
                );
            }
            check_grid(c, sf, rows);
        }
        _ => c.error(
            "environment.seafloor",
            "give either `depth_m` (flat), `depth_m` + `slope` (plane), or `depths_m` (grid)",
            "e.g. seafloor = { depth_m = 30 }",
        ),
    }
}

/// A grid seafloor: the planner's `HeightGrid::from_rows` is the one validation of the
/// grid (shape, spacing, finite depths); its error becomes the field's diagnostic. Positive
/// depths (a floor below the surface) are the world format's own rule.
fn check_grid(c: &mut Checker<'_>, sf: &SeafloorSection, rows: &[Vec<f64>]) {
    use seaband_planner::{HeightGrid, SeafloorError};
    let origin = sf.origin.unwrap_or([0.0; 2]);
    let cell = sf.cell_m.unwrap_or([1.0; 2]);
    let row_field = |i: usize| format!("environment.seafloor.depths_m[{i}]");
    match HeightGrid::from_rows((origin[0], origin[1]), (cell[0], cell[1]), rows) {
        Ok(_) => {}
        Err(SeafloorError::BadShape { .. }) => c.error(
            "environment.seafloor.depths_m",
            "a grid needs at least 2 × 2 depths",
            "",
        ),
        Err(e @ SeafloorError::Ragged { row, .. }) => c.error(
            &row_field(row),
            e.to_string(),
            "every row must have the same length",
        ),
        Err(SeafloorError::BadSpacing) => {
            let field = if cell.iter().all(|d| d.is_finite() && *d > 0.0) {
                "environment.seafloor.origin"
            } else {
                "environment.seafloor.cell_m"
            };
            c.error(
                field,
                "cell sizes must be positive and the origin finite",
                "",
            );
        }
        Err(SeafloorError::NotFinite { index }) => c.error(
            &row_field(index % rows.len().max(1)),
            "depths must be finite and positive (m, below the surface)",
            "",
        ),
    }
    if let Some(i) = rows
        .iter()
        .position(|r| r.iter().any(|d| d.is_finite() && *d <= 0.0))
    {
        c.error(
            &row_field(i),
            "depths must be finite and positive (m, below the surface)",
            "",
        );
    }
}

fn check_shape(c: &mut Checker<'_>, p: &str, o: &ObstacleSection, base_dir: &Path) {
    let s = format!("{p}.shape");
    match &o.shape {
        ShapeSection::Ball { radius } => c.positive(&format!("{s}.radius"), *radius, "m"),
        ShapeSection::Capsule { a, b, radius } => {
            c.finite3(&format!("{s}.a"), a);
            c.finite3(&format!("{s}.b"), b);
            c.positive(&format!("{s}.radius"), *radius, "m");
        }
        ShapeSection::Cuboid { size } => {
            if size.iter().any(|x| !(x.is_finite() && *x > 0.0)) {
                c.error(
                    &format!("{s}.size"),
                    format!("box sides must be positive, got {size:?}"),
                    "size = [length, width, height] in metres",
                );
            }
        }
        ShapeSection::Convex { points } => {
            if points.len() < 4 {
                c.error(
                    &format!("{s}.points"),
                    "a convex hull needs at least 4 points",
                    "",
                );
            }
            for (i, q) in points.iter().enumerate() {
                c.finite3(&format!("{s}.points[{i}]"), q);
            }
        }
        ShapeSection::Mesh {
            file,
            scale,
            vertices,
            triangles,
        } => {
            if let Some(k) = scale {
                c.positive(&format!("{s}.scale"), *k, "(dimensionless)");
            }
            match file {
                Some(f) => {
                    if !base_dir.join(f).is_file() {
                        c.error(
                            &format!("{s}.file"),
                            format!(
                                "mesh file `{f}` not found (looked in {})",
                                base_dir.display()
                            ),
                            "give an OBJ file path relative to the world file",
                        );
                    }
                }
                None => {
                    if vertices.len() < 3 || triangles.is_empty() {
                        c.error(
                            &s,
                            "an inline mesh needs vertices and triangles",
                            "or give `file = \"mesh.obj\"`",
                        );
                    }
                    let n = vertices.len() as u32;
                    if let Some((i, t)) = triangles
                        .iter()
                        .enumerate()
                        .find(|(_, t)| t.iter().any(|&k| k >= n))
                    {
                        c.error(
                            &format!("{s}.triangles[{i}]"),
                            format!("triangle {t:?} refers to a vertex ≥ {n}"),
                            "indices are 0-based into `vertices`",
                        );
                    }
                }
            }
        }
    }
}

fn check_motion(c: &mut Checker<'_>, p: &str, m: &MotionSection) {
    let s = format!("{p}.motion");
    match m {
        MotionSection::Static {} => {}
        MotionSection::ConstantVelocity { velocity } => {
            c.finite3(&format!("{s}.velocity"), velocity)
        }
        MotionSection::Path {
            points,
            speed_m_s,
            start_s,
            ..
        } => {
            if points.is_empty() {
                c.error(
                    &format!("{s}.points"),
                    "a path needs at least one point",
                    "",
                );
            }
            c.positive(&format!("{s}.speed_m_s"), *speed_m_s, "m/s");
            c.non_negative(&format!("{s}.start_s"), *start_s, "s");
        }
        MotionSection::Keyframes { keys } => {
            if keys.is_empty() {
                c.error(&format!("{s}.keys"), "keyframes need at least one key", "");
            }
            if keys.windows(2).any(|k| k[1][0] <= k[0][0]) {
                c.error(
                    &format!("{s}.keys"),
                    "keyframe times must increase strictly",
                    "each key is [t_s, x, y, z]",
                );
            }
        }
        MotionSection::Vessel {
            goal,
            via,
            speed_m_s,
            max_turn_rate_deg_s,
            slowdown_m,
            start_s,
        } => {
            c.finite3(&format!("{s}.goal"), goal);
            for (i, v) in via.iter().enumerate() {
                c.finite3(&format!("{s}.via[{i}]"), v);
            }
            c.positive(&format!("{s}.speed_m_s"), *speed_m_s, "m/s");
            if let Some(r) = max_turn_rate_deg_s {
                c.positive(&format!("{s}.max_turn_rate_deg_s"), *r, "deg/s");
            }
            if let Some(d) = slowdown_m {
                c.positive(&format!("{s}.slowdown_m"), *d, "m");
            }
            c.non_negative(&format!("{s}.start_s"), *start_s, "s");
        }
    }
}
