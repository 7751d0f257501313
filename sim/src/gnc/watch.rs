//! Turning what the sensors and the planner report into events, once per change.

use seaband_autopilot::Measurements;
use seaband_planner::global::FallbackReport;
use seaband_planner::{BandStatus, Progress};

use crate::metrics::PlannerStats;
use crate::telemetry::EventLevel;

/// Turns sensor arrivals into events: a channel that has been silent for longer than
/// its dropout threshold is reported once as dropped, and again when it returns.
#[derive(Debug, Default)]
pub(super) struct SensorWatch {
    last: [Option<f64>; 5],
    dropped: [bool; 5],
}

impl SensorWatch {
    /// Silence (s) after which a channel counts as dropped: USBL, depth, compass, DVL, gyro.
    const THRESHOLD_S: [f64; 5] = [8.0, 2.0, 2.0, 2.0, 2.0];
    const NAMES: [&'static str; 5] = ["USBL", "depth", "compass", "DVL", "gyro"];

    pub(super) fn observe(
        &mut self,
        t: f64,
        m: &Measurements,
        emit: &mut dyn FnMut(EventLevel, String),
    ) {
        let arrived = [
            m.usbl_xy.is_some(),
            m.depth.is_some(),
            m.heading.is_some(),
            m.dvl_uvw.is_some(),
            m.gyro_r.is_some(),
        ];
        for (i, &came) in arrived.iter().enumerate() {
            if came {
                if self.dropped[i] {
                    let gap = self.last[i].map_or(t, |l| t - l);
                    emit(
                        EventLevel::Info,
                        format!("{} back after {gap:.1} s", Self::NAMES[i]),
                    );
                    self.dropped[i] = false;
                } else if let (0, Some(xy)) = (i, m.usbl_xy) {
                    emit(
                        EventLevel::Info,
                        format!("USBL fix [{:.2}, {:.2}]", xy[0], xy[1]),
                    );
                }
                self.last[i] = Some(t);
            } else if !self.dropped[i] && t - self.last[i].unwrap_or(0.0) > Self::THRESHOLD_S[i] {
                emit(
                    EventLevel::Warn,
                    format!(
                        "{} dropout: nothing for {:.0} s",
                        Self::NAMES[i],
                        Self::THRESHOLD_S[i]
                    ),
                );
                self.dropped[i] = true;
            }
        }
    }
}

/// The band's status, as the events name it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
enum BandState {
    #[default]
    Ok,
    Degraded,
    Blocked,
}

impl BandState {
    fn of(status: &BandStatus) -> Self {
        match status {
            BandStatus::Ok => Self::Ok,
            BandStatus::Degraded(_) => Self::Degraded,
            BandStatus::Blocked(_) => Self::Blocked,
        }
    }

    fn name(self) -> &'static str {
        match self {
            Self::Ok => "ok",
            Self::Degraded => "degraded",
            Self::Blocked => "blocked",
        }
    }

    fn level(self) -> EventLevel {
        match self {
            Self::Ok => EventLevel::Info,
            Self::Degraded => EventLevel::Warn,
            Self::Blocked => EventLevel::Error,
        }
    }
}

/// Counts the planner's statuses and the fallback's actions in the metrics, and reports
/// each change as an event: the band's status, stuck, reseeded, held or released.
#[derive(Debug, Default)]
pub(super) struct PlannerWatch {
    last_status: BandState,
    was_stuck: bool,
    was_holding: bool,
}

impl PlannerWatch {
    /// The fallback's step: counted in `stats`; the events of what changed, in order.
    pub(super) fn fallback(
        &mut self,
        fb: &FallbackReport,
        stats: &mut PlannerStats,
    ) -> Vec<(EventLevel, String)> {
        let mut events = Vec::new();
        let stuck = matches!(fb.progress, Progress::Stuck { .. });
        stats.stuck += u64::from(stuck);
        if stuck && !self.was_stuck {
            events.push((
                EventLevel::Warn,
                format!("planner stuck: {:?}", fb.progress),
            ));
        }
        self.was_stuck = stuck;
        // (The pilot's report is the reseed's, with the update's popped waypoints.)
        if let Some(r) = &fb.reseeded
            && !fb.holding
        {
            stats.reseeds += 1;
            events.push((
                EventLevel::Info,
                format!("band reseeded along a global path ({} bubbles)", r.bubbles),
            ));
        }
        stats.held += u64::from(fb.holding);
        if fb.holding != self.was_holding {
            let msg = if fb.holding {
                "band held on the global path (the paper's band relapsed)"
            } else {
                "band released from the global path"
            };
            events.push((EventLevel::Warn, msg.into()));
        }
        self.was_holding = fb.holding;
        events
    }

    /// A band update's status: counted in `stats`; an event when it changed.
    pub(super) fn status(
        &mut self,
        status: &BandStatus,
        stats: &mut PlannerStats,
    ) -> Option<(EventLevel, String)> {
        let state = BandState::of(status);
        match state {
            BandState::Ok => stats.ok += 1,
            BandState::Degraded => stats.degraded += 1,
            BandState::Blocked => stats.blocked += 1,
        }
        if state == self.last_status {
            return None;
        }
        self.last_status = state;
        Some((
            state.level(),
            format!("planner {}: {status:?}", state.name()),
        ))
    }
}
