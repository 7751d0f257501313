//! [`ObstacleMirror`]: tracked obstacles (a feed, a tracker, a table of virtual ones) kept as
//! the planner's [`ObstacleSet`], incrementally and under stable ids.
//!
//! Each [`ObstacleMirror::sync`] takes the tracks known now, by key: a key seen for the first
//! time is inserted; a ball or cuboid that moved is moved in place with
//! `ObstacleSet::set_translation_yaw` (an incremental BVH update, the same `ObstacleId`, so
//! the band's per-obstacle memory stays); a reshaped obstacle or a moved capsule is
//! re-inserted; a key that is gone is removed. An unchanged track costs nothing. Between
//! syncs every obstacle stays where it was last seen (zero-order hold); expiring old tracks
//! is the caller's (it knows its clock), by leaving them out.

use alloc::collections::BTreeMap;
use alloc::sync::Arc;
use alloc::vec::Vec;

use nalgebra::{Rotation3, Vector3};
use seaband_planner::{
    Obstacle, ObstacleId, ObstacleKind, ObstacleSet, SharedShape, Vec3, pose_from_translation_yaw,
};

/// A tracked obstacle's shape, in its own frame (yaw about the world `z`).
#[derive(Clone)]
pub enum TrackedShape {
    /// A ball of `radius` (m).
    Ball {
        /// Radius (m).
        radius: f64,
    },
    /// A box with `half_extents` (m) before the yaw.
    Cuboid {
        /// Half extents (m).
        half_extents: [f64; 3],
    },
    /// A capsule of `radius` (m) between `a` and `b` (m, relative to the position, before
    /// the yaw).
    Capsule {
        /// Radius (m).
        radius: f64,
        /// First end (m).
        a: [f64; 3],
        /// Second end (m).
        b: [f64; 3],
    },
    /// Any rigid planner shape (a simulator's world obstacle: rounded box, convex hull,
    /// mesh), posed at the position and yaw. Two are the same shape when they share the
    /// allocation (`Arc::ptr_eq`), as a world's obstacle does from step to step.
    Rigid(SharedShape),
}

impl PartialEq for TrackedShape {
    fn eq(&self, other: &Self) -> bool {
        match (self, other) {
            (Self::Ball { radius: r1 }, Self::Ball { radius: r2 }) => r1 == r2,
            (Self::Cuboid { half_extents: h1 }, Self::Cuboid { half_extents: h2 }) => h1 == h2,
            (
                Self::Capsule {
                    radius: r1,
                    a: a1,
                    b: b1,
                },
                Self::Capsule {
                    radius: r2,
                    a: a2,
                    b: b2,
                },
            ) => r1 == r2 && a1 == a2 && b1 == b2,
            (Self::Rigid(s1), Self::Rigid(s2)) => Arc::ptr_eq(&s1.0, &s2.0),
            _ => false,
        }
    }
}

impl core::fmt::Debug for TrackedShape {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            Self::Ball { radius } => f.debug_struct("Ball").field("radius", radius).finish(),
            Self::Cuboid { half_extents } => f
                .debug_struct("Cuboid")
                .field("half_extents", half_extents)
                .finish(),
            Self::Capsule { radius, a, b } => f
                .debug_struct("Capsule")
                .field("radius", radius)
                .field("a", a)
                .field("b", b)
                .finish(),
            Self::Rigid(s) => f.debug_tuple("Rigid").field(&s.shape_type()).finish(),
        }
    }
}

/// One tracked obstacle as last seen.
#[derive(Debug, Clone, PartialEq)]
pub struct Track {
    /// Shape.
    pub shape: TrackedShape,
    /// Position (m, world NED).
    pub position: Vec3,
    /// Yaw (rad).
    pub yaw: f64,
    /// Velocity (m/s, world NED).
    pub velocity: Vec3,
    /// Standard deviation of the velocity (m/s), 0 when the velocity is exact (a world's
    /// scripted motion, a feed that gives none): the velocity-aware band grows the swept
    /// volume by `velocity_std · t` (`ObstacleSet::set_velocity_uncertainty`, issue 12). A
    /// value that is not finite or negative is taken as 0 (the band then trusts the
    /// velocity as given, as the paper's band trusts the position).
    pub velocity_std: f64,
}

impl Track {
    /// The planner obstacle of this track.
    pub fn obstacle(&self) -> Obstacle {
        let p = self.position;
        let ob = match &self.shape {
            TrackedShape::Ball { radius } => Obstacle::ball(p, *radius),
            TrackedShape::Cuboid { half_extents } => {
                Obstacle::cuboid(p, Vector3::from(*half_extents), self.yaw)
            }
            TrackedShape::Capsule { radius, a, b } => {
                let rot = Rotation3::from_axis_angle(&Vector3::z_axis(), self.yaw);
                Obstacle::capsule(
                    p + rot * Vector3::from(*a),
                    p + rot * Vector3::from(*b),
                    *radius,
                )
            }
            TrackedShape::Rigid(shape) => Obstacle {
                shape: shape.clone(),
                pose: pose_from_translation_yaw(p, self.yaw),
                velocity: Vec3::zeros(),
                kind: ObstacleKind::Solid,
            },
        };
        ob.with_velocity(self.velocity)
    }
}

/// Tracks by key `K` (a name, a feed id) mirrored into an [`ObstacleSet`].
#[derive(Debug)]
pub struct ObstacleMirror<K: Ord + Clone> {
    set: ObstacleSet,
    ids: BTreeMap<K, (ObstacleId, Track)>,
}

impl<K: Ord + Clone> Default for ObstacleMirror<K> {
    fn default() -> Self {
        Self::new()
    }
}

impl<K: Ord + Clone> ObstacleMirror<K> {
    /// An empty mirror.
    pub fn new() -> Self {
        Self {
            set: ObstacleSet::new(),
            ids: BTreeMap::new(),
        }
    }

    /// The planner's obstacles.
    pub fn set(&self) -> &ObstacleSet {
        &self.set
    }

    /// The planner id of `key`'s obstacle, if it is mirrored.
    pub fn id(&self, key: &K) -> Option<ObstacleId> {
        self.ids.get(key).map(|(id, _)| *id)
    }

    /// The planner's obstacles, to add obstacles the mirror does not track (a world's
    /// static geometry, net pens) or reshape them. The mirror only ever touches the ids it
    /// inserted itself; leave those to it.
    pub fn set_mut(&mut self) -> &mut ObstacleSet {
        &mut self.set
    }

    /// Makes the set mirror `tracks` (every track known now, by key; a key given twice keeps
    /// its last track): a key that is gone is removed, the others [`update`](Self::update)d.
    pub fn sync<'a, I>(&mut self, tracks: I)
    where
        I: IntoIterator<Item = (&'a K, &'a Track)>,
        K: 'a,
    {
        let now: BTreeMap<&K, &Track> = tracks.into_iter().collect();
        let gone: Vec<K> = self
            .ids
            .keys()
            .filter(|k| !now.contains_key(k))
            .cloned()
            .collect();
        for k in gone {
            self.remove(&k);
        }
        for (key, t) in now {
            self.update(key, t);
        }
    }

    /// One track seen now; every other key stays as last seen (zero-order hold). A new key
    /// is inserted; a rigid shape (ball, cuboid, [`TrackedShape::Rigid`]) that moved is
    /// moved in place with `ObstacleSet::set_translation_yaw` (an incremental BVH update,
    /// the same `ObstacleId`, so the band's per-obstacle memory stays); a reshaped obstacle
    /// or a moved capsule is re-inserted. An unchanged track costs nothing.
    pub fn update(&mut self, key: &K, t: &Track) {
        match self.ids.get_mut(key) {
            Some((id, known)) => {
                if known == t {
                    return;
                }
                let movable = matches!(
                    t.shape,
                    TrackedShape::Ball { .. }
                        | TrackedShape::Cuboid { .. }
                        | TrackedShape::Rigid(_)
                );
                if known.shape == t.shape
                    && movable
                    && self
                        .set
                        .set_translation_yaw(*id, t.position, t.yaw, t.velocity)
                        .is_ok()
                {
                    Self::set_sigma(&mut self.set, *id, t);
                    *known = t.clone();
                    return;
                }
                self.set.remove(*id);
                *id = self.set.insert(t.obstacle());
                Self::set_sigma(&mut self.set, *id, t);
                *known = t.clone();
            }
            None => {
                let id = self.set.insert(t.obstacle());
                Self::set_sigma(&mut self.set, id, t);
                self.ids.insert(key.clone(), (id, t.clone()));
            }
        }
    }

    /// The track's velocity uncertainty into the set (0 for one that is not finite or is
    /// negative, see [`Track::velocity_std`]).
    fn set_sigma(set: &mut ObstacleSet, id: ObstacleId, t: &Track) {
        let sigma = if t.velocity_std.is_finite() && t.velocity_std > 0.0 {
            t.velocity_std
        } else {
            0.0
        };
        let _ = set.set_velocity_uncertainty(id, sigma);
    }

    /// Removes `key`'s obstacle (a track that expired); `false` if it was not mirrored.
    pub fn remove(&mut self, key: &K) -> bool {
        match self.ids.remove(key) {
            Some((id, _)) => {
                self.set.remove(id);
                true
            }
            None => false,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ball(y: f64) -> Track {
        Track {
            shape: TrackedShape::Ball { radius: 1.0 },
            position: Vec3::new(8.0, y, 2.0),
            yaw: 0.0,
            velocity: Vec3::zeros(),
            velocity_std: 0.0,
        }
    }

    #[test]
    fn tracks_are_mirrored_under_stable_ids() {
        let mut m = ObstacleMirror::<u32>::new();
        m.sync([(&1, &ball(19.0))]);
        let id = m.id(&1).unwrap();
        assert_eq!(m.set().len(), 1);
        // Moved: the same id, the new clearance.
        m.sync([(&1, &ball(20.0))]);
        assert_eq!(m.id(&1), Some(id));
        let c = m.set().clearance(&Vec3::new(8.0, 20.0, 5.0)).unwrap().0;
        assert!((c - 2.0).abs() < 1e-9, "clearance {c}");
        // Reshaped: re-inserted. A second key; then the first one gone.
        let big = Track {
            shape: TrackedShape::Ball { radius: 2.0 },
            ..ball(20.0)
        };
        let capsule = Track {
            shape: TrackedShape::Capsule {
                radius: 0.5,
                a: [0.0, 0.0, -1.0],
                b: [0.0, 0.0, 1.0],
            },
            ..ball(0.0)
        };
        m.sync([(&1, &big), (&2, &capsule)]);
        assert_eq!(m.set().len(), 2);
        let c = m.set().clearance(&Vec3::new(8.0, 20.0, 5.0)).unwrap().0;
        assert!((c - 1.0).abs() < 1e-9, "clearance {c}");
        m.sync([(&2, &capsule)]);
        assert_eq!(m.set().len(), 1);
        assert_eq!(m.id(&1), None);
        m.sync(core::iter::empty());
        assert!(m.set().is_empty());
    }

    #[test]
    fn rigid_shapes_move_in_place_and_update_holds_the_others() {
        let shape = SharedShape::round_cuboid(1.0, 1.0, 1.0, 0.5);
        let rigid = |y: f64| Track {
            shape: TrackedShape::Rigid(shape.clone()),
            position: Vec3::new(8.0, y, 2.0),
            yaw: 0.3,
            velocity: Vec3::new(0.0, 0.5, 0.0),
            velocity_std: 0.0,
        };
        let mut m = ObstacleMirror::<usize>::new();
        // An obstacle the mirror does not track, beside the tracked ones.
        let net = m
            .set_mut()
            .insert(Obstacle::ball(Vec3::new(0.0, 0.0, 0.0), 1.0));
        m.update(&0, &rigid(19.0));
        m.update(&1, &ball(30.0));
        let id = m.id(&0).unwrap();
        assert_eq!(m.set().len(), 3);
        // Moved: the same id; the pose is the track's.
        m.update(&0, &rigid(21.0));
        assert_eq!(m.id(&0), Some(id));
        let ob = m.set().get(id).unwrap();
        let pose = pose_from_translation_yaw(Vec3::new(8.0, 21.0, 2.0), 0.3);
        assert_eq!(ob.pose, pose);
        assert_eq!(ob.velocity, Vec3::new(0.0, 0.5, 0.0));
        // Another shape (not the same allocation): re-inserted.
        let other = Track {
            shape: TrackedShape::Rigid(SharedShape::ball(1.0)),
            ..rigid(21.0)
        };
        m.update(&0, &other);
        assert_ne!(m.id(&0), Some(id));
        // Key 1 was held; removing a key leaves the untracked obstacle alone.
        assert!(m.remove(&1));
        assert!(!m.remove(&1));
        assert!(m.set().get(net).is_some());
        assert_eq!(m.set().len(), 2);
    }

    #[test]
    fn a_tracks_velocity_uncertainty_reaches_the_set() {
        let mut m = ObstacleMirror::<u32>::new();
        let t = Track {
            velocity: Vec3::new(0.3, 0.0, 0.0),
            velocity_std: 0.2,
            ..ball(0.0)
        };
        m.update(&1, &t);
        let id = m.id(&1).unwrap();
        assert_eq!(m.set().velocity_uncertainty(id), Some(0.2));
        // Moved in place with a new standard deviation: the same id, the new value.
        m.update(
            &1,
            &Track {
                velocity_std: 0.05,
                ..ball(1.0)
            },
        );
        assert_eq!(m.id(&1), Some(id));
        assert_eq!(m.set().velocity_uncertainty(id), Some(0.05));
        // Not finite or negative: taken as 0, never an error.
        for bad in [f64::NAN, -1.0, f64::INFINITY] {
            m.update(
                &1,
                &Track {
                    velocity_std: bad,
                    ..ball(2.0)
                },
            );
            assert_eq!(m.set().velocity_uncertainty(id), Some(0.0));
        }
    }
}
