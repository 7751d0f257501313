//! How obstacles move: static, constant velocity, along a path, scripted
//! keyframes, or a 3-DOF surface vessel steering to a goal (the docking vessel
//! of the paper's Sec. 5.1, case 2).
//!
//! Every model is a deterministic function of time (the vessel integrates its
//! own small state with the physics step), and reports its velocity so the
//! planner and the recording know it.

use seaband_autopilot::wrap_angle;

use crate::scenario::MotionSection;

/// Where an obstacle is at an instant.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Placement {
    /// Position of the obstacle's origin (m, NED).
    pub position: [f64; 3],
    /// Yaw (rad).
    pub yaw: f64,
    /// Velocity (m/s, NED).
    pub velocity: [f64; 3],
}

/// A 3-DOF surface vessel (surge speed, heading) steering along via points to a goal.
///
/// Heading follows the line of sight to the current target with a limited turn
/// rate; speed follows `U_d = U · min(1, d / d_slow)` with a first-order lag
/// of [`VESSEL_SPEED_TIME_CONSTANT_S`]; the vessel stops within
/// [`VESSEL_ARRIVAL_M`] of its goal (it docks).
#[derive(Debug, Clone, PartialEq)]
struct Vessel {
    targets: Vec<[f64; 2]>,
    next: usize,
    x: f64,
    y: f64,
    z: f64,
    psi: f64,
    speed: f64,
    cruise: f64,
    max_turn_rate: f64,
    slowdown: f64,
    start_s: f64,
}

/// Speed lag of the vessel model (s).
pub const VESSEL_SPEED_TIME_CONSTANT_S: f64 = 5.0;
/// Distance at which the vessel counts a via point or its goal as reached (m).
pub const VESSEL_ARRIVAL_M: f64 = 0.5;

/// The motion of one obstacle.
#[derive(Debug, Clone, PartialEq)]
pub struct Motion {
    start: [f64; 3],
    yaw0: f64,
    kind: Kind,
}

#[derive(Debug, Clone, PartialEq)]
enum Kind {
    Static,
    ConstantVelocity([f64; 3]),
    Path {
        points: Vec<[f64; 3]>,
        speed: f64,
        looped: bool,
        start_s: f64,
        total: f64,
    },
    Keyframes(Vec<[f64; 4]>),
    Vessel(Box<Vessel>),
}

fn sub(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

fn norm(a: [f64; 3]) -> f64 {
    (a[0] * a[0] + a[1] * a[1] + a[2] * a[2]).sqrt()
}

fn lerp(a: [f64; 3], b: [f64; 3], s: f64) -> [f64; 3] {
    [
        a[0] + (b[0] - a[0]) * s,
        a[1] + (b[1] - a[1]) * s,
        a[2] + (b[2] - a[2]) * s,
    ]
}

impl Motion {
    /// The motion described in a world file, starting at `start` with `yaw0` (rad).
    pub fn new(start: [f64; 3], yaw0: f64, section: Option<&MotionSection>) -> Self {
        let kind = match section {
            None | Some(MotionSection::Static {}) => Kind::Static,
            Some(MotionSection::ConstantVelocity { velocity }) => Kind::ConstantVelocity(*velocity),
            Some(MotionSection::Path {
                points,
                speed_m_s,
                looped,
                start_s,
            }) => {
                let mut pts = vec![start];
                pts.extend(points.iter().copied());
                if *looped {
                    pts.push(start);
                }
                let total = pts.windows(2).map(|w| norm(sub(w[1], w[0]))).sum();
                Kind::Path {
                    points: pts,
                    speed: *speed_m_s,
                    looped: *looped,
                    start_s: *start_s,
                    total,
                }
            }
            Some(MotionSection::Keyframes { keys }) => Kind::Keyframes(keys.clone()),
            Some(MotionSection::Vessel {
                goal,
                via,
                speed_m_s,
                max_turn_rate_deg_s,
                slowdown_m,
                start_s,
            }) => {
                let mut targets: Vec<[f64; 2]> = via.iter().map(|p| [p[0], p[1]]).collect();
                targets.push([goal[0], goal[1]]);
                Kind::Vessel(Box::new(Vessel {
                    targets,
                    next: 0,
                    x: start[0],
                    y: start[1],
                    z: start[2],
                    psi: yaw0,
                    speed: 0.0,
                    cruise: *speed_m_s,
                    max_turn_rate: max_turn_rate_deg_s.unwrap_or(3.0).to_radians(),
                    slowdown: slowdown_m.unwrap_or(10.0),
                    start_s: *start_s,
                }))
            }
        };
        Self { start, yaw0, kind }
    }

    /// Whether it never moves.
    pub fn is_static(&self) -> bool {
        matches!(self.kind, Kind::Static)
    }

    /// Advances stateful models to time `t` (s) with step `dt` (s); call once per physics step.
    pub fn advance(&mut self, t: f64, dt: f64) {
        if let Kind::Vessel(v) = &mut self.kind {
            if t < v.start_s || v.next >= v.targets.len() {
                v.speed = 0.0;
                return;
            }
            let target = v.targets[v.next];
            let (dx, dy) = (target[0] - v.x, target[1] - v.y);
            let d = (dx * dx + dy * dy).sqrt();
            let last = v.next + 1 == v.targets.len();
            if d < VESSEL_ARRIVAL_M {
                v.next += 1;
                if last {
                    v.speed = 0.0;
                }
                return;
            }
            let psi_d = dy.atan2(dx);
            let err = wrap_angle(psi_d - v.psi);
            let max = v.max_turn_rate * dt;
            v.psi = wrap_angle(v.psi + err.clamp(-max, max));
            let u_d = if last {
                v.cruise * (d / v.slowdown).min(1.0)
            } else {
                v.cruise
            };
            // Slow down in sharp turns so the vessel does not orbit its target.
            let u_d = u_d * err.cos().max(0.2);
            v.speed += (u_d - v.speed) * (dt / VESSEL_SPEED_TIME_CONSTANT_S).min(1.0);
            v.x += v.speed * v.psi.cos() * dt;
            v.y += v.speed * v.psi.sin() * dt;
        }
    }

    /// Where the obstacle is written in the world file: its `position` and `yaw_deg` (rad),
    /// at rest (keyframes may start elsewhere).
    pub fn start(&self) -> ([f64; 3], f64) {
        (self.start, self.yaw0)
    }

    /// Placement at time `t` (s). For the vessel, the state reached by [`Self::advance`].
    pub fn at(&self, t: f64) -> Placement {
        let still = |p: [f64; 3]| Placement {
            position: p,
            yaw: self.yaw0,
            velocity: [0.0; 3],
        };
        match &self.kind {
            Kind::Static => still(self.start),
            Kind::ConstantVelocity(v) => Placement {
                position: [
                    self.start[0] + v[0] * t,
                    self.start[1] + v[1] * t,
                    self.start[2] + v[2] * t,
                ],
                yaw: self.yaw0,
                velocity: *v,
            },
            Kind::Path {
                points,
                speed,
                looped,
                start_s,
                total,
            } => {
                if t <= *start_s || *total <= 0.0 {
                    return still(points[0]);
                }
                let mut s = (t - start_s) * speed;
                if *looped {
                    s %= total;
                } else if s >= *total {
                    return still(points[points.len() - 1]);
                }
                for w in points.windows(2) {
                    let seg = norm(sub(w[1], w[0]));
                    if s <= seg && seg > 0.0 {
                        let dir = sub(w[1], w[0]);
                        return Placement {
                            position: lerp(w[0], w[1], s / seg),
                            yaw: self.yaw0,
                            velocity: [
                                dir[0] / seg * speed,
                                dir[1] / seg * speed,
                                dir[2] / seg * speed,
                            ],
                        };
                    }
                    s -= seg;
                }
                still(points[points.len() - 1])
            }
            Kind::Keyframes(keys) => {
                let first = keys[0];
                if t <= first[0] || keys.len() == 1 {
                    return still([first[1], first[2], first[3]]);
                }
                for w in keys.windows(2) {
                    let (a, b) = (w[0], w[1]);
                    if t <= b[0] {
                        let s = (t - a[0]) / (b[0] - a[0]);
                        let pa = [a[1], a[2], a[3]];
                        let pb = [b[1], b[2], b[3]];
                        let dt = b[0] - a[0];
                        return Placement {
                            position: lerp(pa, pb, s),
                            yaw: self.yaw0,
                            velocity: [
                                (pb[0] - pa[0]) / dt,
                                (pb[1] - pa[1]) / dt,
                                (pb[2] - pa[2]) / dt,
                            ],
                        };
                    }
                }
                let last = keys[keys.len() - 1];
                still([last[1], last[2], last[3]])
            }
            Kind::Vessel(v) => Placement {
                position: [v.x, v.y, v.z],
                yaw: v.psi,
                velocity: [v.speed * v.psi.cos(), v.speed * v.psi.sin(), 0.0],
            },
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn keyframes_interpolate_and_hold() {
        let m = Motion::new(
            [0.0; 3],
            0.0,
            Some(&MotionSection::Keyframes {
                keys: vec![[0.0, 0.0, 0.0, 0.0], [10.0, 10.0, 0.0, 2.0]],
            }),
        );
        let p = m.at(5.0);
        assert_eq!(p.position, [5.0, 0.0, 1.0]);
        assert_eq!(p.velocity, [1.0, 0.0, 0.2]);
        assert_eq!(m.at(20.0).position, [10.0, 0.0, 2.0]);
        assert_eq!(m.at(20.0).velocity, [0.0; 3]);
    }

    #[test]
    fn path_moves_at_speed_and_loops() {
        let m = Motion::new(
            [0.0; 3],
            0.0,
            Some(&MotionSection::Path {
                points: vec![[4.0, 0.0, 0.0]],
                speed_m_s: 1.0,
                looped: true,
                start_s: 1.0,
            }),
        );
        assert_eq!(m.at(0.5).position, [0.0; 3]);
        assert_eq!(m.at(3.0).position, [2.0, 0.0, 0.0]);
        assert_eq!(m.at(7.0).position, [2.0, 0.0, 0.0]); // 6 m along: back at 2 m
        assert_eq!(m.at(7.0).velocity, [-1.0, 0.0, 0.0]);
    }

    #[test]
    fn vessel_reaches_its_goal_and_stops() {
        let mut m = Motion::new(
            [40.0, -30.0, 1.0],
            core::f64::consts::PI,
            Some(&MotionSection::Vessel {
                goal: [-25.0, 12.0, 0.0],
                via: vec![[0.0, -35.0, 0.0]],
                speed_m_s: 1.0,
                max_turn_rate_deg_s: None,
                slowdown_m: None,
                start_s: 0.0,
            }),
        );
        let dt = 0.01;
        for k in 0..40_000 {
            m.advance(k as f64 * dt, dt);
        }
        let p = m.at(400.0);
        let d = ((p.position[0] + 25.0).powi(2) + (p.position[1] - 12.0).powi(2)).sqrt();
        assert!(
            d < 1.0,
            "vessel ended {d} m from its dock at {:?}",
            p.position
        );
        assert_eq!(p.velocity, [0.0; 3]);
        assert_eq!(p.position[2], 1.0);
    }
}
