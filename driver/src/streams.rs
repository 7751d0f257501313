//! Asking the vehicle for the messages the driver needs.
//!
//! ArduSub sends a message only as often as its stream rates say (the `SRx_`
//! parameters, or a GCS's requests); at rate zero the driver would sit in a
//! stale-state hold forever. At every link-up (the first heartbeat, and again
//! after a lost link or a re-pin) the driver asks, one message at a time:
//!
//! 1. `MAV_CMD_SET_MESSAGE_INTERVAL` (511): `param1` the message id, `param2`
//!    the interval in µs (`1e6 / loop.rate_hz`), and waits for its
//!    `COMMAND_ACK`. `ACCEPTED` — done with that message. `DENIED`,
//!    `UNSUPPORTED` or `FAILED` (older firmware, or a vehicle that will not),
//!    or no answer after `attempts` requests `retry_s` apart — the fallback:
//! 2. `REQUEST_DATA_STREAM` for the ArduPilot stream group that carries the
//!    message (`POSITION` for `LOCAL_POSITION_NED`, `EXTRA1` for `ATTITUDE`)
//!    at the loop rate (Hz). It has no acknowledgement; the stale-state
//!    failsafe shows whether it worked.
//!
//! One request is outstanding at a time because `COMMAND_ACK` does not say
//! which message an acknowledgement is for.
//!
//! `REQUEST_DATA_STREAM` and `MAV_DATA_STREAM` are superseded in MAVLink since
//! 2015, and used here on purpose, for the firmware that predates the
//! replacement (hence the `allow(deprecated)`).
#![allow(deprecated)]

use mavlink::dialects::ardupilotmega::{MavDataStream, MavResult};

use crate::engage::result_name;

/// A message the driver wants streamed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Wanted {
    /// MAVLink message id.
    pub message_id: u32,
    /// Its name (for reports).
    pub name: &'static str,
    /// The `REQUEST_DATA_STREAM` group that carries it on ArduPilot.
    pub group: MavDataStream,
}

/// `LOCAL_POSITION_NED` (id 32), in ArduPilot's `POSITION` stream.
pub const LOCAL_POSITION_NED: Wanted = Wanted {
    message_id: 32,
    name: "LOCAL_POSITION_NED",
    group: MavDataStream::MAV_DATA_STREAM_POSITION,
};
/// `ATTITUDE` (id 30), in ArduPilot's `EXTRA1` stream.
pub const ATTITUDE: Wanted = Wanted {
    message_id: 30,
    name: "ATTITUDE",
    group: MavDataStream::MAV_DATA_STREAM_EXTRA1,
};

/// What to send.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum StreamRequest {
    /// `MAV_CMD_SET_MESSAGE_INTERVAL` (µs).
    Interval {
        /// Message id.
        message_id: u32,
        /// Interval (µs).
        interval_us: f32,
    },
    /// `REQUEST_DATA_STREAM` (start) at `rate_hz`.
    DataStream {
        /// The group.
        group: MavDataStream,
        /// Rate (Hz).
        rate_hz: u16,
    },
}

#[derive(Debug, Clone, Copy, PartialEq)]
enum State {
    Pending {
        sent: u32,
        last_sent_s: Option<f64>,
        refused: Option<MavResult>,
    },
    Done,
}

/// The request sequence of the [module docs](self).
#[derive(Debug, Clone, PartialEq)]
pub struct StreamRequester {
    wanted: Vec<Wanted>,
    rate_hz: f64,
    retry_s: f64,
    attempts: u32,
    current: usize,
    state: State,
    reports: Vec<String>,
}

impl StreamRequester {
    /// Requests `wanted` at `rate_hz`; each `SET_MESSAGE_INTERVAL` sent at most
    /// `attempts` times, `retry_s` apart. Idle until [`Self::restart`].
    pub fn new(wanted: Vec<Wanted>, rate_hz: f64, retry_s: f64, attempts: u32) -> Self {
        Self {
            current: wanted.len(),
            wanted,
            rate_hz,
            retry_s,
            attempts: attempts.max(1),
            state: State::Done,
            reports: Vec::new(),
        }
    }

    /// Starts the sequence from the first message (at a link-up).
    pub fn restart(&mut self) {
        self.current = 0;
        self.state = State::Pending {
            sent: 0,
            last_sent_s: None,
            refused: None,
        };
    }

    /// Every message has been requested.
    pub fn done(&self) -> bool {
        self.current >= self.wanted.len()
    }

    /// Reports since the last call ("ATTITUDE every 100000 µs: ACCEPTED").
    pub fn take_reports(&mut self) -> Vec<String> {
        std::mem::take(&mut self.reports)
    }

    fn next(&mut self) {
        self.current += 1;
        self.state = State::Pending {
            sent: 0,
            last_sent_s: None,
            refused: None,
        };
    }

    fn interval_us(&self) -> f32 {
        (1e6 / self.rate_hz).round() as f32
    }

    /// A `COMMAND_ACK` for `MAV_CMD_SET_MESSAGE_INTERVAL`.
    pub fn on_ack(&mut self, result: MavResult) {
        let Some(w) = self.wanted.get(self.current).copied() else {
            return;
        };
        let State::Pending { sent, refused, .. } = &mut self.state else {
            return;
        };
        if *sent == 0 {
            return;
        }
        match result {
            MavResult::MAV_RESULT_ACCEPTED => {
                self.reports.push(format!(
                    "stream {} every {} µs: ACCEPTED",
                    w.name,
                    self.interval_us()
                ));
                self.next();
            }
            MavResult::MAV_RESULT_DENIED
            | MavResult::MAV_RESULT_UNSUPPORTED
            | MavResult::MAV_RESULT_FAILED => *refused = Some(result),
            _ => {}
        }
    }

    /// The request to send at `now` (s), if any.
    pub fn poll(&mut self, now_s: f64) -> Option<StreamRequest> {
        let w = *self.wanted.get(self.current)?;
        let State::Pending {
            sent,
            last_sent_s,
            refused,
        } = &mut self.state
        else {
            return None;
        };
        let waiting = last_sent_s.is_some_and(|t| now_s - t < self.retry_s);
        if refused.is_some() || (*sent >= self.attempts && !waiting) {
            let why = refused.map_or("unanswered".to_owned(), result_name);
            let rate_hz = self.rate_hz.round().clamp(1.0, f64::from(u16::MAX)) as u16;
            self.reports.push(format!(
                "stream {}: SET_MESSAGE_INTERVAL {why}; REQUEST_DATA_STREAM {:?} at {rate_hz} Hz",
                w.name, w.group
            ));
            self.next();
            return Some(StreamRequest::DataStream {
                group: w.group,
                rate_hz,
            });
        }
        if waiting {
            return None;
        }
        *sent += 1;
        *last_sent_s = Some(now_s);
        Some(StreamRequest::Interval {
            message_id: w.message_id,
            interval_us: self.interval_us(),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn one_at_a_time_with_fallback() {
        let mut s = StreamRequester::new(vec![LOCAL_POSITION_NED, ATTITUDE], 10.0, 1.0, 2);
        assert_eq!(s.poll(0.0), None, "idle before the link is up");
        s.restart();
        assert_eq!(
            s.poll(0.0),
            Some(StreamRequest::Interval {
                message_id: 32,
                interval_us: 100_000.0
            })
        );
        assert_eq!(s.poll(0.2), None, "one outstanding request");
        s.on_ack(MavResult::MAV_RESULT_ACCEPTED);
        assert_eq!(
            s.poll(0.3),
            Some(StreamRequest::Interval {
                message_id: 30,
                interval_us: 100_000.0
            })
        );
        s.on_ack(MavResult::MAV_RESULT_UNSUPPORTED);
        assert_eq!(
            s.poll(0.4),
            Some(StreamRequest::DataStream {
                group: MavDataStream::MAV_DATA_STREAM_EXTRA1,
                rate_hz: 10
            })
        );
        assert!(s.done());
        assert_eq!(s.poll(5.0), None);
        let r = s.take_reports();
        assert_eq!(r[0], "stream LOCAL_POSITION_NED every 100000 µs: ACCEPTED");
        assert!(
            r[1].contains("UNSUPPORTED") && r[1].contains("EXTRA1"),
            "{r:?}"
        );
    }

    #[test]
    fn unanswered_requests_fall_back_after_the_attempts() {
        let mut s = StreamRequester::new(vec![LOCAL_POSITION_NED], 4.0, 1.0, 2);
        s.restart();
        let sent: Vec<_> = (0..40)
            .filter_map(|k| s.poll(0.1 * f64::from(k)).map(|r| (k, r)))
            .collect();
        assert_eq!(sent.len(), 3, "{sent:?}");
        assert_eq!(sent[0].0, 0);
        assert_eq!(sent[1].0, 10);
        assert_eq!(
            sent[2],
            (
                20,
                StreamRequest::DataStream {
                    group: MavDataStream::MAV_DATA_STREAM_POSITION,
                    rate_hz: 4
                }
            )
        );
        // A link-up starts over.
        s.restart();
        assert!(matches!(s.poll(10.0), Some(StreamRequest::Interval { .. })));
    }
}
