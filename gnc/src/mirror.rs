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
use alloc::vec::Vec;

use nalgebra::{Rotation3, Vector3};
use seaband_planner::{Obstacle, ObstacleId, ObstacleSet, Vec3};

/// A tracked obstacle's shape, in its own frame (yaw about the world `z`).
#[derive(Debug, Clone, Copy, PartialEq)]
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
}

/// One tracked obstacle as last seen.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Track {
    /// Shape.
    pub shape: TrackedShape,
    /// Position (m, world NED).
    pub position: Vec3,
    /// Yaw (rad).
    pub yaw: f64,
    /// Velocity (m/s, world NED).
    pub velocity: Vec3,
}

impl Track {
    /// The planner obstacle of this track.
    pub fn obstacle(&self) -> Obstacle {
        let p = self.position;
        let ob = match self.shape {
            TrackedShape::Ball { radius } => Obstacle::ball(p, radius),
            TrackedShape::Cuboid { half_extents } => {
                Obstacle::cuboid(p, Vector3::from(half_extents), self.yaw)
            }
            TrackedShape::Capsule { radius, a, b } => {
                let rot = Rotation3::from_axis_angle(&Vector3::z_axis(), self.yaw);
                Obstacle::capsule(
                    p + rot * Vector3::from(a),
                    p + rot * Vector3::from(b),
                    radius,
                )
            }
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

    /// Makes the set mirror `tracks` (every track known now, by key; a key given twice keeps
    /// its last track).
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
            if let Some((id, _)) = self.ids.remove(&k) {
                self.set.remove(id);
            }
        }
        for (key, t) in now {
            match self.ids.get_mut(key) {
                Some((id, known)) => {
                    if known == t {
                        continue;
                    }
                    let movable = matches!(
                        t.shape,
                        TrackedShape::Ball { .. } | TrackedShape::Cuboid { .. }
                    );
                    if known.shape == t.shape
                        && movable
                        && self
                            .set
                            .set_translation_yaw(*id, t.position, t.yaw, t.velocity)
                            .is_ok()
                    {
                        *known = *t;
                        continue;
                    }
                    self.set.remove(*id);
                    *id = self.set.insert(t.obstacle());
                    *known = *t;
                }
                None => {
                    let id = self.set.insert(t.obstacle());
                    self.ids.insert(key.clone(), (id, *t));
                }
            }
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
}
