//! What a case measured ([`CaseMetrics`], filled by the [`crate::CaseRunner`]) and the
//! metric columns a spec can ask for ([`Metric`]).

use crate::table::{Cell, ColumnType};

/// The measurements of one finished run.
///
/// Everything but [`CaseMetrics::run_wall_s`] must be a deterministic function of the
/// world and the seed: it goes into the results table.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct CaseMetrics {
    /// Whether every expectation of the world held.
    pub passed: bool,
    /// Whether every waypoint was reached.
    pub mission_complete: bool,
    /// When the last waypoint was reached (simulated s); `None` if it was not.
    pub time_to_goal_s: Option<f64>,
    /// Smallest clearance (m) to any obstacle or the net over the run (negative:
    /// penetration); `None` when there is nothing to clear.
    pub min_clearance_m: Option<f64>,
    /// Smallest clearance (m) to each target the run measured (obstacle names, `net`,
    /// `seafloor`, `surface`).
    pub clearances: Vec<(String, f64)>,
    /// Contacts between the vehicle and anything.
    pub collisions: u64,
    /// Waypoints reached.
    pub waypoints_reached: u64,
    /// Distance travelled (m).
    pub path_length_m: f64,
    /// Simulated time (s).
    pub simulated_s: f64,
    /// Band updates that reported `blocked`.
    pub planner_blocked: u64,
    /// Band updates that reported `degraded`.
    pub planner_degraded: u64,
    /// The expectations that failed, in words.
    pub failed_expectations: Vec<String>,
    /// Wall time of the run itself (s): not deterministic, never written to the results;
    /// used to measure the sweep's own overhead (`seaband sweep bench`).
    pub run_wall_s: f64,
}

/// A metric column of the results table.
#[derive(Debug, Clone, PartialEq, Eq, PartialOrd, Ord)]
pub enum Metric {
    /// `passed`: every expectation held (bool).
    Passed,
    /// `mission_complete`: every waypoint reached (bool).
    MissionComplete,
    /// `time_to_goal_s`: when the last waypoint was reached (s; null if never).
    TimeToGoal,
    /// `min_clearance_m`: smallest clearance to any obstacle or the net (m).
    MinClearance,
    /// `collisions`: number of contacts.
    Collisions,
    /// `waypoints_reached`: count.
    WaypointsReached,
    /// `path_length_m`: distance travelled (m).
    PathLength,
    /// `simulated_s`: simulated time (s).
    Simulated,
    /// `planner_blocked`: band updates reported blocked.
    PlannerBlocked,
    /// `planner_degraded`: band updates reported degraded.
    PlannerDegraded,
    /// `failed_expectations`: the failed expectations, `; `-separated (null if none).
    FailedExpectations,
    /// `clearance.TARGET`: smallest clearance to one target (m; null if not measured).
    Clearance(String),
}

impl Metric {
    /// Every metric with a fixed name, in the default column order.
    pub const STANDARD: [Metric; 11] = [
        Metric::Passed,
        Metric::MissionComplete,
        Metric::TimeToGoal,
        Metric::MinClearance,
        Metric::Collisions,
        Metric::WaypointsReached,
        Metric::PathLength,
        Metric::Simulated,
        Metric::PlannerBlocked,
        Metric::PlannerDegraded,
        Metric::FailedExpectations,
    ];

    /// The column name.
    pub fn name(&self) -> String {
        match self {
            Metric::Passed => "passed".into(),
            Metric::MissionComplete => "mission_complete".into(),
            Metric::TimeToGoal => "time_to_goal_s".into(),
            Metric::MinClearance => "min_clearance_m".into(),
            Metric::Collisions => "collisions".into(),
            Metric::WaypointsReached => "waypoints_reached".into(),
            Metric::PathLength => "path_length_m".into(),
            Metric::Simulated => "simulated_s".into(),
            Metric::PlannerBlocked => "planner_blocked".into(),
            Metric::PlannerDegraded => "planner_degraded".into(),
            Metric::FailedExpectations => "failed_expectations".into(),
            Metric::Clearance(t) => format!("clearance.{t}"),
        }
    }

    /// The metric named `name`, if there is one.
    pub fn from_name(name: &str) -> Option<Metric> {
        if let Some(t) = name.strip_prefix("clearance.") {
            return (!t.is_empty()).then(|| Metric::Clearance(t.to_string()));
        }
        Metric::STANDARD.iter().find(|m| m.name() == name).cloned()
    }

    /// The column's type.
    pub fn column_type(&self) -> ColumnType {
        match self {
            Metric::Passed | Metric::MissionComplete => ColumnType::Bool,
            Metric::Collisions
            | Metric::WaypointsReached
            | Metric::PlannerBlocked
            | Metric::PlannerDegraded => ColumnType::Int,
            Metric::FailedExpectations => ColumnType::Text,
            _ => ColumnType::Float,
        }
    }

    /// This metric's cell for `m`. Non-finite numbers become null.
    pub fn cell(&self, m: &CaseMetrics) -> Cell {
        let float = |x: Option<f64>| match x {
            Some(v) if v.is_finite() => Cell::Float(v),
            _ => Cell::Null,
        };
        let int = |x: u64| Cell::Int(i64::try_from(x).unwrap_or(i64::MAX));
        match self {
            Metric::Passed => Cell::Bool(m.passed),
            Metric::MissionComplete => Cell::Bool(m.mission_complete),
            Metric::TimeToGoal => float(m.time_to_goal_s),
            Metric::MinClearance => float(m.min_clearance_m),
            Metric::Collisions => int(m.collisions),
            Metric::WaypointsReached => int(m.waypoints_reached),
            Metric::PathLength => float(Some(m.path_length_m)),
            Metric::Simulated => float(Some(m.simulated_s)),
            Metric::PlannerBlocked => int(m.planner_blocked),
            Metric::PlannerDegraded => int(m.planner_degraded),
            Metric::FailedExpectations => {
                if m.failed_expectations.is_empty() {
                    Cell::Null
                } else {
                    Cell::Text(m.failed_expectations.join("; "))
                }
            }
            Metric::Clearance(t) => float(
                m.clearances
                    .iter()
                    .find(|(name, _)| name == t)
                    .map(|(_, v)| *v),
            ),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_round_trip() {
        for m in Metric::STANDARD {
            assert_eq!(Metric::from_name(&m.name()), Some(m));
        }
        assert_eq!(
            Metric::from_name("clearance.O1"),
            Some(Metric::Clearance("O1".into()))
        );
        assert_eq!(Metric::from_name("clearance."), None);
        assert_eq!(Metric::from_name("min_clearance"), None);
    }

    #[test]
    fn cells_never_carry_non_finite_numbers() {
        let m = CaseMetrics {
            min_clearance_m: Some(f64::INFINITY),
            path_length_m: f64::NAN,
            clearances: vec![("O1".into(), 0.7)],
            failed_expectations: vec!["a".into(), "b".into()],
            ..CaseMetrics::default()
        };
        assert_eq!(Metric::MinClearance.cell(&m), Cell::Null);
        assert_eq!(Metric::PathLength.cell(&m), Cell::Null);
        assert_eq!(Metric::Clearance("O1".into()).cell(&m), Cell::Float(0.7));
        assert_eq!(Metric::Clearance("O2".into()).cell(&m), Cell::Null);
        assert_eq!(
            Metric::FailedExpectations.cell(&m),
            Cell::Text("a; b".into())
        );
    }
}
