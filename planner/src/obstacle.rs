//! Obstacles as parry shapes, and the set that indexes them in parry's BVH.
//!
//! The paper's obstacles are spheres `o_j = [p_j, r_j]` (Sec. 3.3). Here an obstacle is any
//! parry shape with a pose; the band uses the *exact* signed distance `d` from a bubble centre
//! to the shape's surface and the unit normal `n` (from the closest surface point towards the
//! bubble). For a ball `d = ‖p_b − p_o‖ − r_o` and `n = (p_b − p_o)/‖p_b − p_o‖`, so Eqs. (12),
//! (13) and (19) are recovered exactly; balls take a dedicated fast path that computes exactly
//! these expressions.
//!
//! Signed distance by shape:
//! * ball, capsule, cuboid, convex polyhedron: negative inside (parry's `is_inside`).
//! * triangle mesh: closed meshes (every edge shared by two triangles) are re-oriented outward
//!   and built with pseudo-normals, so the distance is signed; open meshes (a wall, a net
//!   panel) have no inside and the distance is unsigned.
//! * heightfield: negative below the surface (the side opposite its up normal).
//! * nets ([`ObstacleKind::Net`]): the unsigned distance to the nearest panel, and the side of
//!   the panel (from the mesh's pseudo-normals), used by Eq. (31).
//!
//! # Moving obstacles
//! An obstacle carries a velocity `v` (and, in its [`ObstacleSet`], an optional speed
//! uncertainty `σ`, [`ObstacleSet::set_velocity_uncertainty`]). The paper's band ignores
//! them. The velocity-aware band ([`ObstacleMotion::Predict`](crate::ObstacleMotion)) asks
//! [`Obstacle::query_swept`] for the distance to the volume the obstacle sweeps while it
//! translates at `v` over a time window `[t₀, t₁]`, grown by `σ t₁`:
//! `S(t₀, t₁) = ⋃_{τ ∈ [t₀, t₁]} (O + v τ) ⊕ B(σ t₁)`. Outside it the distance is exact for
//! every shape: for a ball it is the capsule `‖p − seg(c + v t₀, c + v t₁)‖ − r`; for any
//! other shape it is the parry distance between the shape at its current pose and the
//! segment `p − v τ`, `τ ∈ [t₀, t₁]` (moving the point against the obstacle instead of the
//! obstacle along its path). The pose is translated only: a yaw rate is not predicted.

use alloc::collections::BTreeMap;
use alloc::vec::Vec;

use parry3d_f64::bounding_volume::Aabb;
use parry3d_f64::math::{Pose, Rotation, Vector};
use parry3d_f64::partitioning::{Bvh, BvhWorkspace};
use parry3d_f64::query::{PointQuery, PointQueryWithLocation};
use parry3d_f64::shape::{
    HeightField, HeightFieldCellStatus, Segment, SharedShape, TriMesh, TriMeshFlags,
};
use thiserror::Error;

use crate::Vec3;
use crate::numerics::{from_glam, is_finite_vec, safe_normalize, to_glam};
use crate::seafloor::HeightGrid;

/// What an obstacle is for the band.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "snake_case"))]
pub enum ObstacleKind {
    /// A solid obstacle: repulsion Eq. (11)–(13), counted in Eq. (19) and in clearances.
    #[default]
    Solid,
    /// A net (triangle mesh) with a free side: repulsion Eq. (31).
    Net,
}

/// Which side of a net a point is on, relative to the net mesh's triangle orientation.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "snake_case"))]
pub enum NetSide {
    /// Behind the triangles' normals (inside a closed, outward-oriented net pen).
    Inside,
    /// In front of the triangles' normals.
    Outside,
}

/// Why an obstacle could not be built or inserted.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum ObstacleError {
    /// A coordinate or dimension that is NaN or infinite.
    #[error("obstacle has a non-finite coordinate or dimension")]
    NotFinite,
    /// A radius or half extent that is not positive.
    #[error("obstacle dimension must be positive")]
    NotPositive,
    /// Fewer than 4 non-coplanar points for a convex hull.
    #[error("convex hull needs at least 4 non-coplanar points")]
    DegenerateHull,
    /// The triangle mesh was rejected by parry (empty, bad index, ...).
    #[error("invalid triangle mesh: {0}")]
    BadMesh(&'static str),
    /// The id does not name an obstacle of this set (removed, or from another set).
    #[error("unknown obstacle id")]
    UnknownId,
}

/// An obstacle: a parry shape placed in the world (NED, metres) with a velocity.
#[derive(Clone)]
pub struct Obstacle {
    /// The shape, in its local frame.
    pub shape: SharedShape,
    /// World-from-shape pose (parry's glam-based `Pose`).
    pub pose: Pose,
    /// Velocity of the obstacle in the world frame \[m/s\]; ignored by the paper's band, used
    /// by the velocity-aware band ([`ObstacleMotion::Predict`](crate::ObstacleMotion)).
    pub velocity: Vec3,
    /// Solid or net.
    pub kind: ObstacleKind,
}

impl core::fmt::Debug for Obstacle {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.debug_struct("Obstacle")
            .field("shape", &self.shape.shape_type())
            .field("pose", &self.pose)
            .field("velocity", &self.velocity)
            .field("kind", &self.kind)
            .finish()
    }
}

/// Exact distance query result of one obstacle at one point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SurfaceQuery {
    /// Signed distance from the point to the surface \[m\] (negative inside; unsigned for
    /// shapes without an inside and for nets).
    pub distance: f64,
    /// Unit vector from the closest surface point towards the outside at the query point
    /// (for a point outside: towards the point). For nets: from the panel towards the point.
    pub normal: Vec3,
    /// Closest point on the surface \[m\].
    pub closest: Vec3,
    /// `true` when the normal could not be computed from the geometry (point on the surface or
    /// at a ball's centre) and a fallback was used.
    pub degenerate: bool,
    /// For nets: the side of the panel the point is on. `None` for solids.
    pub net_side: Option<NetSide>,
}

/// A distance query bounded by a range (issue 13 §4): the exact [`SurfaceQuery`] when the
/// surface may be within the range, or the proof that it is not.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum Bounded {
    /// The query, exactly as [`Obstacle::query`] (or [`Obstacle::query_swept`]) gives it. Its
    /// distance may still exceed the range by a rounding margin: callers compare as before.
    Within(SurfaceQuery),
    /// The surface is farther than the range: every point of it is.
    Beyond,
    /// The point or the obstacle is not finite (the unbounded query gives `None`).
    Invalid,
}

impl From<Option<SurfaceQuery>> for Bounded {
    fn from(q: Option<SurfaceQuery>) -> Self {
        q.map_or(Bounded::Invalid, Bounded::Within)
    }
}

/// Slack \[m\] added to a range before it bounds a mesh's BVH descent: the descent measures in
/// the mesh's local frame, the caller in the world frame, and the two differ by rounding (far
/// below a micrometre), so a surface the caller would keep is never cut off.
const BOUND_SLACK_M: f64 = 1e-6;

/// A pose from a translation \[m\] and a yaw angle \[rad\] about the world z axis (down).
pub fn pose_from_translation_yaw(translation: Vec3, yaw: f64) -> Pose {
    Pose::from_parts(to_glam(&translation), Rotation::from_rotation_z(yaw))
}

fn finite_all(vs: &[Vec3]) -> bool {
    vs.iter().all(is_finite_vec)
}

impl Obstacle {
    fn new(shape: SharedShape, pose: Pose, kind: ObstacleKind) -> Self {
        Self {
            shape,
            pose,
            velocity: Vec3::zeros(),
            kind,
        }
    }

    /// A ball (the paper's sphere obstacle) of `radius` \[m\] centred at `center` \[m\].
    ///
    /// Invalid values (non-finite, radius ≤ 0) give an obstacle that [`ObstacleSet::insert`]
    /// stores but never indexes (see [`Obstacle::validate`]).
    pub fn ball(center: Vec3, radius: f64) -> Self {
        Self::new(
            SharedShape::ball(radius),
            Pose::from_translation(to_glam(&center)),
            ObstacleKind::Solid,
        )
    }

    /// A capsule (a rope, a pipe) around the segment `a`–`b` \[m\] with `radius` \[m\]. The pose is
    /// at the segment midpoint.
    pub fn capsule(a: Vec3, b: Vec3, radius: f64) -> Self {
        let mid = (a + b) * 0.5;
        Self::new(
            SharedShape::capsule(to_glam(&(a - mid)), to_glam(&(b - mid)), radius),
            Pose::from_translation(to_glam(&mid)),
            ObstacleKind::Solid,
        )
    }

    /// A box (a vessel hull) centred at `center` \[m\] with `half_extents` \[m\] along its own
    /// axes, rotated by `yaw` \[rad\] about the world z axis.
    pub fn cuboid(center: Vec3, half_extents: Vec3, yaw: f64) -> Self {
        Self::new(
            SharedShape::cuboid(half_extents.x, half_extents.y, half_extents.z),
            pose_from_translation_yaw(center, yaw),
            ObstacleKind::Solid,
        )
    }

    /// The convex hull of `points` \[m, world\]. The pose is at the points' centroid.
    pub fn convex(points: &[Vec3]) -> Result<Self, ObstacleError> {
        if !finite_all(points) {
            return Err(ObstacleError::NotFinite);
        }
        if points.len() < 4 {
            return Err(ObstacleError::DegenerateHull);
        }
        let centroid = points.iter().fold(Vec3::zeros(), |a, p| a + p) / points.len() as f64;
        let local: Vec<Vector> = points.iter().map(|p| to_glam(&(p - centroid))).collect();
        let shape = SharedShape::convex_hull(&local).ok_or(ObstacleError::DegenerateHull)?;
        if shape.compute_local_aabb().volume() <= 0.0 {
            return Err(ObstacleError::DegenerateHull);
        }
        Ok(Self::new(
            shape,
            Pose::from_translation(to_glam(&centroid)),
            ObstacleKind::Solid,
        ))
    }

    /// A solid triangle mesh with vertices in world coordinates \[m\] (pose = identity).
    ///
    /// A closed mesh (every edge shared by exactly two triangles) is treated as a solid with an
    /// inside: it is re-oriented outward if needed and built with pseudo-normals, so distances
    /// are signed. An open mesh (a wall, a panel) is a surface with unsigned distance.
    pub fn trimesh(vertices: Vec<Vec3>, indices: Vec<[u32; 3]>) -> Result<Self, ObstacleError> {
        let (verts, mut idx) = check_mesh(&vertices, indices)?;
        let flags = if mesh_is_closed(&idx) {
            if signed_volume(&verts, &idx) < 0.0 {
                for t in idx.iter_mut() {
                    t.swap(1, 2);
                }
            }
            TriMeshFlags::ORIENTED
        } else {
            TriMeshFlags::empty()
        };
        let mesh = TriMesh::with_flags(verts, idx, flags).map_err(mesh_error)?;
        Ok(Self::new(
            SharedShape::new(mesh),
            Pose::IDENTITY,
            ObstacleKind::Solid,
        ))
    }

    /// A net (e.g. a net pen: a cylinder wall with a conical bottom) as a triangle mesh with
    /// world vertices \[m\]. Triangles must be consistently oriented (all normals to the same
    /// side); which side is free is decided by the band (see `Band::set_net_free_side`).
    pub fn net(vertices: Vec<Vec3>, indices: Vec<[u32; 3]>) -> Result<Self, ObstacleError> {
        let (verts, idx) = check_mesh(&vertices, indices)?;
        let mesh = TriMesh::with_flags(verts, idx, TriMeshFlags::ORIENTED).map_err(mesh_error)?;
        Ok(Self::new(
            SharedShape::new(mesh),
            Pose::IDENTITY,
            ObstacleKind::Net,
        ))
    }

    /// A heightfield obstacle (a seafloor relief, a rock field) from a depth grid: the surface
    /// passes through the grid's depths \[m\]; points below it are inside.
    ///
    /// Grid convention (the one of [`HeightGrid`]): node `(i, j)`, `i` along world `x`
    /// (north), `j` along world `y` (east), is at `(x0 + i·dx, y0 + j·dy)` with depth
    /// `depths[j·nx + i]`. Between the nodes the surface is parry's triangulation: each cell
    /// `[x_i, x_{i+1}] × [y_j, y_{j+1}]` is split along its diagonal from node `(i, j)` to
    /// node `(i+1, j+1)`, so the depth is linear on each of the two triangles (it equals
    /// [`HeightGrid::depth_at`]'s bilinear value on the nodes, on the cell edges and wherever
    /// the cell is planar).
    pub fn heightfield(grid: &HeightGrid) -> Result<Self, ObstacleError> {
        let (nx, ny) = grid.dims();
        let (x0, y0) = grid.origin();
        let (dx, dy) = grid.spacing();
        // parry: rows along local z, columns along local x, heights along local y, stored
        // column-major (`Array2::flat_index(row, col) = row + col · nrows`).
        // The pose rotates by −90° about x: local (x, y, z) is world (x, z, −y), so local z
        // is world y and a local height h is the world depth −h. Hence row = j (world y),
        // column = i (world x), and the flat index of node (i, j) is j + i · ny.
        let mut heights = Vec::with_capacity(nx * ny);
        for i in 0..nx {
            for j in 0..ny {
                heights.push(-grid.depths()[j * nx + i]);
            }
        }
        let mut hf = HeightField::new(
            parry3d_f64::utils::Array2::new(ny, nx, heights),
            Vector::new((nx - 1) as f64 * dx, 1.0, (ny - 1) as f64 * dy),
        );
        // Split every cell along (row j, col i) – (row j+1, col i+1), i.e. world nodes
        // (i, j) – (i+1, j+1) (parry's default is the other diagonal).
        for status in hf.cells_statuses_mut().data_mut() {
            status.insert(HeightFieldCellStatus::ZIGZAG_SUBDIVISION);
        }
        let centre = Vec3::new(
            x0 + (nx - 1) as f64 * dx * 0.5,
            y0 + (ny - 1) as f64 * dy * 0.5,
            0.0,
        );
        Ok(Self::new(
            SharedShape::new(hf),
            Pose::from_parts(
                to_glam(&centre),
                Rotation::from_rotation_x(-core::f64::consts::FRAC_PI_2),
            ),
            ObstacleKind::Solid,
        ))
    }

    /// Sets the velocity \[m/s\] (builder style).
    #[must_use]
    pub fn with_velocity(mut self, velocity: Vec3) -> Self {
        self.velocity = velocity;
        self
    }

    /// World-frame bounding box, or `None` when it is not finite or inverted.
    pub fn aabb(&self) -> Option<Aabb> {
        if !self.pose.is_finite() {
            return None;
        }
        let aabb = self.shape.compute_aabb(&self.pose);
        let ok = aabb.mins.is_finite()
            && aabb.maxs.is_finite()
            && aabb.mins.x <= aabb.maxs.x
            && aabb.mins.y <= aabb.maxs.y
            && aabb.mins.z <= aabb.maxs.z;
        ok.then_some(aabb)
    }

    /// Checks that the obstacle has a finite pose, a finite velocity and a valid, non-empty
    /// bounding box (which rules out non-positive ball radii).
    pub fn validate(&self) -> Result<(), ObstacleError> {
        if !is_finite_vec(&self.velocity) {
            return Err(ObstacleError::NotFinite);
        }
        if let Some(ball) = self.shape.as_ball()
            && (ball.radius.is_nan() || ball.radius <= 0.0)
        {
            return Err(ObstacleError::NotPositive);
        }
        if let Some(c) = self.shape.as_capsule()
            && (c.radius.is_nan() || c.radius <= 0.0)
        {
            return Err(ObstacleError::NotPositive);
        }
        if let Some(c) = self.shape.as_cuboid() {
            let h = c.half_extents;
            if [h.x, h.y, h.z].iter().any(|v| v.is_nan() || *v <= 0.0) {
                return Err(ObstacleError::NotPositive);
            }
        }
        self.aabb().map(|_| ()).ok_or(ObstacleError::NotFinite)
    }

    /// Signed exact distance from `point` \[m\] to the surface \[m\] (negative inside; unsigned for
    /// open meshes and nets). Returns `f64::INFINITY` for an invalid obstacle or point.
    pub fn distance(&self, point: &Vec3) -> f64 {
        self.query(point).map_or(f64::INFINITY, |q| q.distance)
    }

    /// Exact distance, closest point and normal at `point` (see [`SurfaceQuery`]). `None` when
    /// the point or the obstacle is not finite.
    pub fn query(&self, point: &Vec3) -> Option<SurfaceQuery> {
        if !is_finite_vec(point) || !self.pose.is_finite() {
            return None;
        }
        let q = if let Some(ball) = self.shape.as_ball() {
            // Fast path, exactly Eq. (12)/(13)/(19): d = ‖p_b − p_o‖ − r_o, n = (p_b − p_o)/‖·‖.
            ball_surface(point, &from_glam(self.pose.translation), ball.radius)
        } else {
            self.general_query(point, f64::MAX)?
        };
        (q.distance.is_finite() && is_finite_vec(&q.normal)).then_some(q)
    }

    /// [`Obstacle::query`] when only a surface within `range` \[m\] matters (issue 13 §4): the
    /// same query bit for bit whenever the distance is at most `range`, and
    /// [`Bounded::Beyond`] (or the query itself) when it is larger. For triangle meshes and
    /// nets the BVH descent is cut at `range`: triangles whose boxes are farther are never
    /// looked at, which is most of a large net seen from a bubble ten metres away. A closed
    /// (signed) solid mesh is queried in full when the point is inside its bounding box,
    /// where it may be deep inside (negative distance) with the surface far away.
    pub(crate) fn query_within(&self, point: &Vec3, range: f64) -> Bounded {
        let Some(mesh) = self.shape.as_trimesh() else {
            return self.query(point).into();
        };
        if !is_finite_vec(point) || !self.pose.is_finite() || range.is_nan() {
            return Bounded::Invalid;
        }
        let limit = range + BOUND_SLACK_M;
        let signed_solid =
            self.kind == ObstacleKind::Solid && mesh.pseudo_normals_if_oriented().is_some();
        if limit >= f64::MAX
            || limit.is_nan()
            || (signed_solid
                && mesh
                    .local_aabb()
                    .contains_local_point(self.pose.inverse_transform_point(to_glam(point))))
        {
            return self.query(point).into();
        }
        match self.general_query(point, limit) {
            Some(q) => Some(q)
                .filter(|q| q.distance.is_finite() && is_finite_vec(&q.normal))
                .into(),
            None => Bounded::Beyond,
        }
    }

    /// Distance, closest point and normal at `point` to the volume the obstacle sweeps while
    /// it translates at its velocity over the times `[t0, t1]` \[s\] from now, grown by
    /// `sigma · t1` (`sigma` \[m/s\] a bound on the velocity error): see the
    /// [module docs](self). `t0 ≤ t1` are clamped to `≥ 0`.
    ///
    /// * With zero velocity and zero `sigma`, exactly [`Obstacle::query`].
    /// * Outside the swept volume the distance is exact (the ball's capsule, or parry's
    ///   segment–shape distance), and `closest` is the closest point of the swept volume.
    /// * Inside a ball's swept capsule the signed distance is exact too. Inside the swept
    ///   volume of another shape the distance is negative or zero: the smaller of `0` and the
    ///   signed distances to the obstacle at `t0` and at `t1` (an upper bound of the signed
    ///   distance: the point is inside, by no less than that).
    /// * Nets ([`ObstacleKind::Net`]) are not swept: their side (Eq. 31) is a property of the
    ///   net at one pose; they get [`Obstacle::query`] at their pose predicted at the
    ///   window's middle.
    ///
    /// `None` when the point, the obstacle, the times or `sigma` are not finite.
    pub fn query_swept(&self, point: &Vec3, t0: f64, t1: f64, sigma: f64) -> Option<SurfaceQuery> {
        if self.kind != ObstacleKind::Net
            && let Some(ball) = self.shape.as_ball()
        {
            return self.query_swept_ball(ball.radius, point, t0, t1, sigma);
        }
        if !(t0.is_finite() && t1.is_finite() && sigma.is_finite()) {
            return None;
        }
        let sigma = sigma.max(0.0);
        let (t0, t1) = (t0.max(0.0), t1.max(0.0));
        let (t0, t1) = (t0.min(t1), t0.max(t1));
        if self.velocity == Vec3::zeros() && sigma == 0.0 {
            return self.query(point);
        }
        if !is_finite_vec(point) || !self.pose.is_finite() || !is_finite_vec(&self.velocity) {
            return None;
        }
        let grow = sigma * t1;
        let v = self.velocity;
        let q = if self.kind == ObstacleKind::Net {
            let shifted = point - v * (0.5 * (t0 + t1));
            let mut q = self.query(&shifted)?;
            q.closest += v * (0.5 * (t0 + t1));
            q
        } else if t0 == t1 {
            // A window of one instant (two windows clipped to the prediction horizon): the
            // obstacle where it will be then, a point query instead of a shape cast.
            let shift = v * t0;
            let mut q = self.query(&(point - shift))?;
            q.closest += shift;
            q
        } else {
            self.swept_general(point, t0, t1)?
        };
        let q = SurfaceQuery {
            distance: q.distance - grow,
            closest: q.closest - q.normal * grow,
            ..q
        };
        (q.distance.is_finite() && is_finite_vec(&q.normal)).then_some(q)
    }

    /// [`Obstacle::query_swept`] of a solid ball of `radius` (the shape downcast once by the
    /// caller: with a thousand moving balls the downcasts were a measurable share of a run).
    fn query_swept_ball(
        &self,
        radius: f64,
        point: &Vec3,
        t0: f64,
        t1: f64,
        sigma: f64,
    ) -> Option<SurfaceQuery> {
        if !(t0.is_finite() && t1.is_finite() && sigma.is_finite()) {
            return None;
        }
        let sigma = sigma.max(0.0);
        let (t0, t1) = (t0.max(0.0), t1.max(0.0));
        let (t0, t1) = (t0.min(t1), t0.max(t1));
        if !is_finite_vec(point) || !self.pose.is_finite() {
            return None;
        }
        let c = from_glam(self.pose.translation);
        let q = if self.velocity == Vec3::zeros() && sigma == 0.0 {
            // Not moving: `Obstacle::query`'s ball, Eq. (12)/(13)/(19).
            ball_surface(point, &c, radius)
        } else {
            if !is_finite_vec(&self.velocity) {
                return None;
            }
            let (grow, v) = (sigma * t1, self.velocity);
            // The capsule of Eq. (12)'s ball: d = ‖p − s*‖ − r, s* the closest point of the
            // centre's path [c + v t0, c + v t1] (the ball around that point).
            let (a, b) = (c + v * t0, c + v * t1);
            let q = ball_surface(point, &closest_on_segment(point, &a, &b), radius);
            SurfaceQuery {
                distance: q.distance - grow,
                closest: q.closest - q.normal * grow,
                ..q
            }
        };
        (q.distance.is_finite() && is_finite_vec(&q.normal)).then_some(q)
    }

    /// A lower bound \[m\] of [`Obstacle::query_swept`]'s distance at `point`: the distance to
    /// the box of the shape swept at its velocity over `[t0, t1]` (clamped as there), minus
    /// `sigma · t1`. `None` when something is not finite.
    fn swept_box_distance(&self, point: &Vec3, t0: f64, t1: f64, sigma: f64) -> Option<f64> {
        if !(t0.is_finite() && t1.is_finite() && sigma.is_finite() && is_finite_vec(point)) {
            return None;
        }
        let (t0, t1) = (t0.max(0.0), t1.max(0.0));
        let (t0, t1) = (t0.min(t1), t0.max(t1));
        let aabb = self.aabb()?;
        let (a, b) = (self.velocity * t0, self.velocity * t1);
        let lo = from_glam(aabb.mins) + a.inf(&b);
        let hi = from_glam(aabb.maxs) + a.sup(&b);
        let gap = (lo - point).sup(&(point - hi)).sup(&Vec3::zeros());
        let d = gap.norm() - sigma.max(0.0) * t1;
        d.is_finite().then_some(d)
    }

    /// parry's exact distance \[m\] from `seg` (world frame) to the obstacle,
    /// `parry3d_f64::query::distance(&Pose::IDENTITY, seg, &self.pose, &*self.shape)`, when only
    /// a distance below `limit` \[m\] matters (issue 13 §4). For a triangle mesh the BVH
    /// descent is cut at `limit`: `Some(Some(d))` with the same `d` bit for bit whenever it is
    /// below `limit`, `Some(None)` when no triangle is closer than `limit`. Other shapes are
    /// queried in full (`Some(Some(d))`, whatever `d`). `None` when parry does not support the
    /// pair.
    pub(crate) fn segment_distance_below(&self, seg: &Segment, limit: f64) -> Option<Option<f64>> {
        self.shape_distance_below(seg, limit)
    }

    /// [`Obstacle::segment_distance_below`] for any shape `seg` given in world coordinates
    /// (identity pose): a segment or a triangle.
    fn shape_distance_below(
        &self,
        seg: &dyn parry3d_f64::shape::Shape,
        limit: f64,
    ) -> Option<Option<f64>> {
        use parry3d_f64::query::{DefaultQueryDispatcher, QueryDispatcher};
        use parry3d_f64::shape::TypedCompositeShape;
        let Some(mesh) = self.shape.as_trimesh() else {
            return parry3d_f64::query::distance(&Pose::IDENTITY, seg, &self.pose, &*self.shape)
                .ok()
                .map(|d| Some(d.distance));
        };
        // What `query::distance` does for a shape against a composite shape, step by step
        // (`DefaultQueryDispatcher::distance` → `distance_shape_composite_shape` →
        // `CompositeShapeRef::distance_to_shape`), with `limit` instead of `Real::MAX` as the
        // best-first descent's initial bound. The descent visits boxes and triangles in the
        // same order, keeps every candidate below `limit` that the unbounded one keeps, and so
        // ends on the same triangle with the same distance.
        let pos12 = Pose::IDENTITY.inv_mul(&self.pose);
        let pose_in_mesh = pos12.inverse();
        let seg_aabb = seg.compute_aabb(&pose_in_mesh);
        let shift = -seg_aabb.center();
        let margin = seg_aabb.half_extents();
        let best = mesh.bvh().find_best(
            limit,
            |node: &parry3d_f64::partitioning::BvhNode, _| {
                Aabb {
                    mins: node.mins() + shift - margin,
                    maxs: node.maxs() + shift + margin,
                }
                .distance_to_origin()
            },
            |part, _| {
                mesh.map_untyped_part_at(part, |part_pose, part_shape, _| {
                    let pose = match part_pose {
                        Some(p) => p.inv_mul(&pose_in_mesh),
                        None => pose_in_mesh,
                    };
                    DefaultQueryDispatcher.distance(&pose, part_shape, seg)
                })?
                .ok()
            },
        );
        Some(match best {
            Some((_, d)) => Some(d.distance),
            // parry's unbounded answer when no triangle gives a distance.
            None if limit == f64::MAX => Some(f64::MAX),
            None => None,
        })
    }

    /// [`Obstacle::query_swept`] when only a surface within `range` \[m\] (after the growth by
    /// `sigma · t1`) matters: bit for bit the same query whenever its distance is at most
    /// `range`, else [`Bounded::Beyond`] or the query itself. Only a net's query is bounded
    /// ([`Obstacle::query_within`] at the shifted point); every other shape is swept in full.
    pub(crate) fn query_swept_within(
        &self,
        point: &Vec3,
        t0: f64,
        t1: f64,
        sigma: f64,
        range: f64,
    ) -> Bounded {
        if self.kind != ObstacleKind::Net
            && let Some(ball) = self.shape.as_ball()
        {
            return self
                .query_swept_ball(ball.radius, point, t0, t1, sigma)
                .into();
        }
        if self.kind != ObstacleKind::Net || self.shape.as_trimesh().is_none() {
            // A lower bound first: the distance to the box that holds the swept volume (the
            // shape's box swept over the window, grown by `sigma · t1`). Beyond the range, no
            // point of the volume is within it; balls are cheaper to query than to bound, and
            // only convex shapes (where parry's segment distance is exact) are bounded.
            if self.shape.as_ball().is_none()
                && self.shape.is_convex()
                && range < f64::MAX
                && let Some(lb) = self.swept_box_distance(point, t0, t1, sigma)
                && lb > range + BOUND_SLACK_M
            {
                return Bounded::Beyond;
            }
            return self.query_swept(point, t0, t1, sigma).into();
        }
        if !(t0.is_finite() && t1.is_finite() && sigma.is_finite()) {
            return Bounded::Invalid;
        }
        let sigma = sigma.max(0.0);
        let (t0, t1) = (t0.max(0.0), t1.max(0.0));
        let (t0, t1) = (t0.min(t1), t0.max(t1));
        if self.velocity == Vec3::zeros() && sigma == 0.0 {
            return self.query_within(point, range);
        }
        if !is_finite_vec(point) || !self.pose.is_finite() || !is_finite_vec(&self.velocity) {
            return Bounded::Invalid;
        }
        let grow = sigma * t1;
        let v = self.velocity;
        let shifted = point - v * (0.5 * (t0 + t1));
        let mut q = match self.query_within(&shifted, range + grow) {
            Bounded::Within(q) => q,
            other => return other,
        };
        q.closest += v * (0.5 * (t0 + t1));
        let q = SurfaceQuery {
            distance: q.distance - grow,
            closest: q.closest - q.normal * grow,
            ..q
        };
        Some(q)
            .filter(|q| q.distance.is_finite() && is_finite_vec(&q.normal))
            .into()
    }

    /// Distance \[m\] from the segment `[a, b]` to the volume the obstacle sweeps over
    /// `[t0, t1]` \[s\], grown by `sigma · t1` (as [`Obstacle::query_swept`], for a segment
    /// of points that may be anywhere on it at any time of the window: a lower bound of the
    /// clearance of a vehicle that runs along the segment within that window). Exact for
    /// this definition outside the volume (a ball: segment to the swept capsule; another
    /// shape: the parallelogram `[a, b] ⊕ (−v [t0, t1])` to the shape, as two triangles);
    /// `0` or less when they touch (not signed). Nets are not swept (their pose at the
    /// window's middle). `None` when something is not finite or parry cannot compute it.
    pub fn segment_swept_distance(
        &self,
        a: &Vec3,
        b: &Vec3,
        t0: f64,
        t1: f64,
        sigma: f64,
    ) -> Option<f64> {
        self.segment_swept_distance_below(a, b, t0, t1, sigma, f64::MAX)
    }

    /// [`Obstacle::segment_swept_distance`] when only a distance below `limit` \[m\] matters
    /// (issue 13 §4): the same value bit for bit whenever it is below `limit`; otherwise that
    /// value or `None`. A mesh's BVH descents stop at `limit` (plus the growth `sigma · t1`
    /// and a rounding margin); `f64::MAX` is the unbounded query.
    pub(crate) fn segment_swept_distance_below(
        &self,
        a: &Vec3,
        b: &Vec3,
        t0: f64,
        t1: f64,
        sigma: f64,
        limit: f64,
    ) -> Option<f64> {
        use parry3d_f64::query::distance;
        use parry3d_f64::shape::Triangle;
        let finite = t0.is_finite()
            && t1.is_finite()
            && sigma.is_finite()
            && is_finite_vec(a)
            && is_finite_vec(b)
            && self.pose.is_finite()
            && is_finite_vec(&self.velocity);
        if !finite {
            return None;
        }
        let sigma = sigma.max(0.0);
        let (t0, t1) = (t0.max(0.0), t1.max(0.0));
        let (t0, t1) = (t0.min(t1), t0.max(t1));
        let v = self.velocity;
        let (t0, t1) = if self.kind == ObstacleKind::Net {
            let m = 0.5 * (t0 + t1);
            (m, m)
        } else {
            (t0, t1)
        };
        // The bound on the raw distances (before the growth is taken off), with a rounding
        // margin so that nothing the caller keeps is cut off.
        let raw_limit = if limit < f64::MAX && self.shape.as_trimesh().is_some() {
            limit + sigma.max(0.0) * t1.max(t0).max(0.0) + BOUND_SLACK_M * (1.0 + limit.abs())
        } else {
            f64::MAX
        };
        let shape_dist = |g: &dyn parry3d_f64::shape::Shape| {
            if raw_limit < f64::MAX {
                // Beyond the bound: a distance that no caller keeps.
                return self
                    .shape_distance_below(g, raw_limit)
                    .map(|d| d.unwrap_or(f64::INFINITY));
            }
            distance(&Pose::IDENTITY, g, &self.pose, &*self.shape)
                .ok()
                .map(|d| d.distance)
        };
        if v == Vec3::zeros() && sigma == 0.0 {
            // Not moving: the band's static segment distance, to the bit.
            return if let Some(ball) = self.shape.as_ball() {
                let c = from_glam(self.pose.translation);
                Some((c - closest_on_segment(&c, a, b)).norm() - ball.radius)
            } else {
                let seg = Segment::new(to_glam(a), to_glam(b));
                shape_dist(&seg)
            }
            .filter(|d| d.is_finite());
        }
        let d = if let Some(ball) = self.shape.as_ball() {
            let c = from_glam(self.pose.translation);
            let axis = Segment::new(to_glam(&(c + v * t0)), to_glam(&(c + v * t1)));
            let seg = Segment::new(to_glam(a), to_glam(b));
            distance(&Pose::IDENTITY, &seg, &Pose::IDENTITY, &axis)
                .ok()?
                .distance
                - ball.radius
        } else {
            let (a0, b0, a1, b1) = (a - v * t0, b - v * t0, a - v * t1, b - v * t1);
            let area = (b0 - a0).cross(&(b1 - b0)).norm();
            if area > 1e-12 * (1.0 + (b0 - a0).norm_squared() + (b1 - b0).norm_squared()) {
                let t = |p: Vec3, q: Vec3, r: Vec3| {
                    Triangle::new(to_glam(&p), to_glam(&q), to_glam(&r))
                };
                shape_dist(&t(a0, b0, b1))?.min(shape_dist(&t(a0, b1, a1))?)
            } else {
                // Degenerate parallelogram (no motion, or motion along the segment): the
                // union of these segments covers it.
                let mut best = f64::INFINITY;
                for (p, q) in [(a0, b0), (a1, b1), (a0, a1), (b0, b1), (a0, b1), (b0, a1)] {
                    best = best.min(shape_dist(&Segment::new(to_glam(&p), to_glam(&q)))?);
                }
                best
            }
        };
        let d = d - sigma * t1;
        d.is_finite().then_some(d)
    }

    /// [`Obstacle::query_swept`] for a shape other than a ball (no growth).
    fn swept_general(&self, point: &Vec3, t0: f64, t1: f64) -> Option<SurfaceQuery> {
        use parry3d_f64::query::{ClosestPoints, closest_points};
        let v = self.velocity;
        // The point moved against the obstacle: p − v τ for τ in [t0, t1].
        let (a, b) = (point - v * t0, point - v * t1);
        let seg = Segment::new(to_glam(&a), to_glam(&b));
        let cp = closest_points(&Pose::IDENTITY, &seg, &self.pose, &*self.shape, f64::MAX);
        match cp {
            Ok(ClosestPoints::WithinMargin(on_seg, on_shape)) => {
                let (q_seg, q_shape) = (from_glam(on_seg), from_glam(on_shape));
                // τ* where the segment point is: p − v τ* = q_seg.
                let tau = point - q_seg;
                let closest = q_shape + tau;
                match safe_normalize(&(q_seg - q_shape)) {
                    Some((n, d)) => Some(SurfaceQuery {
                        distance: d,
                        normal: n,
                        closest,
                        degenerate: false,
                        net_side: None,
                    }),
                    None => self.swept_inside(&a, &b, v, t0, t1),
                }
            }
            Ok(ClosestPoints::Intersecting) => self.swept_inside(&a, &b, v, t0, t1),
            // Unsupported by parry, or Disjoint (impossible with an infinite margin): the
            // nearer of the two end poses, with its distance reduced by half the relative
            // travel, a lower bound of the swept distance.
            _ => {
                let qa = self.query(&a)?;
                let qb = self.query(&b)?;
                let half = 0.5 * (v * (t1 - t0)).norm();
                let (q, t) = if qa.distance <= qb.distance {
                    (qa, t0)
                } else {
                    (qb, t1)
                };
                Some(SurfaceQuery {
                    distance: q.distance - half,
                    closest: q.closest + v * t,
                    ..q
                })
            }
        }
    }

    /// Inside (or on) the swept volume of a non-ball shape: the smaller of 0 and the signed
    /// distances at the window's ends (see [`Obstacle::query_swept`]).
    fn swept_inside(&self, a: &Vec3, b: &Vec3, v: Vec3, t0: f64, t1: f64) -> Option<SurfaceQuery> {
        let qa = self.query(a)?;
        let qb = self.query(b)?;
        let (q, t) = if qa.distance <= qb.distance {
            (qa, t0)
        } else {
            (qb, t1)
        };
        let distance = q.distance.min(0.0);
        Some(SurfaceQuery {
            distance,
            closest: q.closest + v * t,
            degenerate: q.degenerate || distance == 0.0,
            ..q
        })
    }

    /// The query to a shape other than a ball. For a triangle mesh the BVH descent stops at
    /// `limit` \[m\] (local frame): `None` when no triangle is closer. `f64::MAX` is parry's
    /// unbounded query, which never gives `None`.
    fn general_query(&self, point: &Vec3, limit: f64) -> Option<SurfaceQuery> {
        let p = to_glam(point);
        let mesh = self.shape.as_trimesh();
        let (proj_point, is_inside, tri_normal) = if let Some(mesh) = mesh {
            let local = self.pose.inverse_transform_point(p);
            let found =
                mesh.project_local_point_and_get_location_with_max_dist(local, false, limit);
            // What parry's unbounded `project_local_point_and_get_location` answers when nothing
            // is found (only for a non-finite point or mesh).
            let (proj, (tri, _)) = match found {
                Some(f) => f,
                None if limit == f64::MAX => (
                    parry3d_f64::query::PointProjection::new(false, local),
                    (0, parry3d_f64::shape::TrianglePointLocation::OnVertex(0)),
                ),
                None => return None,
            };
            let n = mesh
                .triangle_normal(tri)
                .map(|n| self.pose.transform_vector(n));
            // With pseudo-normals (closed solids, nets) `is_inside` is the side of the panel.
            let signed = mesh.pseudo_normals_if_oriented().is_some();
            (
                self.pose.transform_point(proj.point),
                signed && proj.is_inside,
                n,
            )
        } else if let Some(hf) = self.shape.as_heightfield() {
            let local = self.pose.inverse_transform_point(p);
            let proj = hf.project_local_point(local, false);
            let below = local.y < proj.point.y;
            (self.pose.transform_point(proj.point), below, None)
        } else {
            let proj = self.shape.project_point(&self.pose, p, false);
            (proj.point, proj.is_inside, None)
        };
        let closest = from_glam(proj_point);
        let v = point - closest;
        let net_side = match self.kind {
            ObstacleKind::Net if is_inside => Some(NetSide::Inside),
            ObstacleKind::Net => Some(NetSide::Outside),
            ObstacleKind::Solid => None,
        };
        match safe_normalize(&v) {
            Some((dir, dist)) => {
                let (distance, normal) = if net_side.is_none() && is_inside {
                    (-dist, -dir)
                } else {
                    (dist, dir)
                };
                Some(SurfaceQuery {
                    distance,
                    normal,
                    closest,
                    degenerate: false,
                    net_side,
                })
            }
            None => {
                // On the surface: the triangle normal if any, else away from the box centre,
                // else up.
                let fallback = tri_normal
                    .map(from_glam)
                    .and_then(|n| safe_normalize(&n))
                    .map(|(n, _)| n)
                    .or_else(|| {
                        self.aabb()
                            .map(|a| point - from_glam(a.center()))
                            .and_then(|v| safe_normalize(&v))
                            .map(|(n, _)| n)
                    })
                    .unwrap_or(-Vec3::z());
                Some(SurfaceQuery {
                    distance: 0.0,
                    normal: fallback,
                    closest,
                    degenerate: true,
                    net_side,
                })
            }
        }
    }
}

/// Distance, normal and closest point from `point` to the surface of the ball of `radius`
/// around `centre` (Eq. (12)/(13)/(19): d = ‖p_b − p_o‖ − r_o, n = (p_b − p_o)/‖·‖). A point
/// exactly at the centre is pushed up (towards the surface, −z) and marked degenerate.
fn ball_surface(point: &Vec3, centre: &Vec3, radius: f64) -> SurfaceQuery {
    match safe_normalize(&(point - centre)) {
        Some((n, norm)) => SurfaceQuery {
            distance: norm - radius,
            normal: n,
            closest: centre + n * radius,
            degenerate: false,
            net_side: None,
        },
        None => SurfaceQuery {
            distance: -radius,
            normal: -Vec3::z(),
            closest: centre - Vec3::z() * radius,
            degenerate: true,
            net_side: None,
        },
    }
}

/// The point of the segment `[a, b]` closest to `p`.
pub(crate) fn closest_on_segment(p: &Vec3, a: &Vec3, b: &Vec3) -> Vec3 {
    let ab = b - a;
    let len2 = ab.norm_squared();
    let t = if len2 > 0.0 {
        ((p - a).dot(&ab) / len2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    a + ab * t
}

fn mesh_error(e: parry3d_f64::shape::TriMeshBuilderError) -> ObstacleError {
    use parry3d_f64::shape::TriMeshBuilderError as E;
    ObstacleError::BadMesh(match e {
        E::EmptyIndices => "no triangles",
        E::TopologyError(_) => "inconsistent topology",
        #[allow(unreachable_patterns)]
        _ => "rejected by parry",
    })
}

fn check_mesh(
    vertices: &[Vec3],
    indices: Vec<[u32; 3]>,
) -> Result<(Vec<Vector>, Vec<[u32; 3]>), ObstacleError> {
    if !finite_all(vertices) {
        return Err(ObstacleError::NotFinite);
    }
    if indices.is_empty() {
        return Err(ObstacleError::BadMesh("no triangles"));
    }
    let n = vertices.len() as u64;
    if indices.iter().flatten().any(|&i| u64::from(i) >= n) {
        return Err(ObstacleError::BadMesh("index out of range"));
    }
    Ok((vertices.iter().map(to_glam).collect(), indices))
}

/// Every undirected edge used by exactly two triangles.
fn mesh_is_closed(indices: &[[u32; 3]]) -> bool {
    let mut edges: BTreeMap<(u32, u32), u32> = BTreeMap::new();
    for t in indices {
        for k in 0..3 {
            let (a, b) = (t[k], t[(k + 1) % 3]);
            *edges.entry((a.min(b), a.max(b))).or_insert(0) += 1;
        }
    }
    edges.values().all(|&c| c == 2)
}

fn signed_volume(v: &[Vector], indices: &[[u32; 3]]) -> f64 {
    indices
        .iter()
        .map(|t| {
            let (a, b, c) = (v[t[0] as usize], v[t[1] as usize], v[t[2] as usize]);
            a.dot(b.cross(c)) / 6.0
        })
        .sum()
}

/// Handle of an obstacle in an [`ObstacleSet`]. Stale handles (removed obstacles) are detected.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct ObstacleId {
    index: u32,
    generation: u32,
}

impl ObstacleId {
    /// Slot index (stable while the obstacle exists; reused after removal).
    pub fn index(&self) -> u32 {
        self.index
    }
}

struct Slot {
    generation: u32,
    obstacle: Option<Obstacle>,
    indexed: bool,
    /// Bound on the velocity error \[m/s\] (0: the velocity is exact).
    velocity_uncertainty: f64,
}

/// The obstacles of a world, indexed by parry's bounding-volume hierarchy.
///
/// Insertion, moves ([`ObstacleSet::set_pose`]) and removal update the BVH incrementally (no
/// rebuild); after many moves the tree is refitted (`O(n)`, amortised over the moves) so it
/// stays tight. Range queries cost `O(log n + k)` for `k` obstacles in range.
pub struct ObstacleSet {
    slots: Vec<Slot>,
    free: Vec<u32>,
    bvh: Bvh,
    workspace: BvhWorkspace,
    len: usize,
    moves_since_refit: usize,
}

impl Default for ObstacleSet {
    fn default() -> Self {
        Self::new()
    }
}

impl core::fmt::Debug for ObstacleSet {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.debug_struct("ObstacleSet")
            .field("len", &self.len)
            .finish()
    }
}

impl ObstacleSet {
    /// An empty set.
    pub fn new() -> Self {
        Self {
            slots: Vec::new(),
            free: Vec::new(),
            bvh: Bvh::new(),
            workspace: BvhWorkspace::default(),
            len: 0,
            moves_since_refit: 0,
        }
    }

    /// Adds an obstacle. An invalid one ([`Obstacle::validate`] fails) is stored, so its id
    /// works with `get`/`set_pose`/`remove`, but it is not indexed and never seen by queries
    /// until a valid pose is set; use [`ObstacleSet::try_insert`] to get the error instead.
    pub fn insert(&mut self, obstacle: Obstacle) -> ObstacleId {
        let aabb = obstacle.validate().ok().and_then(|_| obstacle.aabb());
        let index = match self.free.pop() {
            Some(i) => i,
            None => {
                self.slots.push(Slot {
                    generation: 0,
                    obstacle: None,
                    indexed: false,
                    velocity_uncertainty: 0.0,
                });
                (self.slots.len() - 1) as u32
            }
        };
        let slot = &mut self.slots[index as usize];
        slot.obstacle = Some(obstacle);
        slot.indexed = aabb.is_some();
        slot.velocity_uncertainty = 0.0;
        if let Some(aabb) = aabb {
            self.bvh.insert(aabb, index);
        }
        self.len += 1;
        ObstacleId {
            index,
            generation: slot.generation,
        }
    }

    /// Adds a valid obstacle, or says why it is not valid.
    pub fn try_insert(&mut self, obstacle: Obstacle) -> Result<ObstacleId, ObstacleError> {
        obstacle.validate()?;
        Ok(self.insert(obstacle))
    }

    fn slot(&self, id: ObstacleId) -> Option<&Slot> {
        self.slots
            .get(id.index as usize)
            .filter(|s| s.generation == id.generation && s.obstacle.is_some())
    }

    /// The obstacle of `id`, if it still exists.
    pub fn get(&self, id: ObstacleId) -> Option<&Obstacle> {
        self.slot(id).and_then(|s| s.obstacle.as_ref())
    }

    /// Moves an obstacle: new `pose` and `velocity` \[m/s\]. Incremental BVH update.
    pub fn set_pose(
        &mut self,
        id: ObstacleId,
        pose: Pose,
        velocity: Vec3,
    ) -> Result<(), ObstacleError> {
        if self.slot(id).is_none() {
            return Err(ObstacleError::UnknownId);
        }
        let slot = &mut self.slots[id.index as usize];
        let Some(obstacle) = slot.obstacle.as_mut() else {
            return Err(ObstacleError::UnknownId);
        };
        obstacle.pose = pose;
        obstacle.velocity = velocity;
        let aabb = obstacle.validate().ok().and_then(|_| obstacle.aabb());
        match aabb {
            Some(aabb) => {
                self.bvh.insert(aabb, id.index);
                slot.indexed = true;
            }
            None => {
                if slot.indexed {
                    self.bvh.remove(id.index);
                }
                slot.indexed = false;
            }
        }
        self.moves_since_refit += 1;
        if self.moves_since_refit > 16.max(self.len / 4) {
            self.refit();
        }
        if aabb.is_none() {
            return Err(ObstacleError::NotFinite);
        }
        Ok(())
    }

    /// Moves an obstacle to a translation \[m\] and yaw \[rad\] (see [`pose_from_translation_yaw`]).
    pub fn set_translation_yaw(
        &mut self,
        id: ObstacleId,
        translation: Vec3,
        yaw: f64,
        velocity: Vec3,
    ) -> Result<(), ObstacleError> {
        self.set_pose(id, pose_from_translation_yaw(translation, yaw), velocity)
    }

    /// Replaces the obstacle of `id` (shape, pose, velocity and kind) and keeps its id: for an
    /// obstacle whose geometry changes while it is the same object (a net pen deforming in the
    /// current and the waves). What the band remembers per obstacle id (a net's free side,
    /// Eq. 31) then carries over, which a `remove` + `insert` (a new id) would lose.
    /// Incremental BVH update; returns the old obstacle.
    ///
    /// # Errors
    /// [`ObstacleError::UnknownId`] for a removed or foreign id, or the reason `obstacle` is
    /// not valid ([`Obstacle::validate`]); the set is then unchanged.
    pub fn replace(
        &mut self,
        id: ObstacleId,
        obstacle: Obstacle,
    ) -> Result<Obstacle, ObstacleError> {
        if self.slot(id).is_none() {
            return Err(ObstacleError::UnknownId);
        }
        obstacle.validate()?;
        let aabb = obstacle.aabb().ok_or(ObstacleError::NotFinite)?;
        let slot = &mut self.slots[id.index as usize];
        let old = slot.obstacle.replace(obstacle);
        // `insert` on an indexed leaf moves it (as in `set_pose`).
        self.bvh.insert(aabb, id.index);
        slot.indexed = true;
        self.moves_since_refit += 1;
        if self.moves_since_refit > 16.max(self.len / 4) {
            self.refit();
        }
        old.ok_or(ObstacleError::UnknownId)
    }

    /// Sets the bound `sigma` \[m/s\] on the error of obstacle `id`'s velocity (a tracker's
    /// speed uncertainty; 0, the default, for an exact velocity). The velocity-aware band
    /// grows the obstacle's swept volume by `sigma · t` over a window ending at `t`
    /// ([`Obstacle::query_swept`]).
    ///
    /// # Errors
    /// [`ObstacleError::UnknownId`], or [`ObstacleError::NotFinite`] /
    /// [`ObstacleError::NotPositive`] for a `sigma` that is not finite or is negative (the
    /// set is then unchanged).
    pub fn set_velocity_uncertainty(
        &mut self,
        id: ObstacleId,
        sigma: f64,
    ) -> Result<(), ObstacleError> {
        if self.slot(id).is_none() {
            return Err(ObstacleError::UnknownId);
        }
        if !sigma.is_finite() {
            return Err(ObstacleError::NotFinite);
        }
        if sigma < 0.0 {
            return Err(ObstacleError::NotPositive);
        }
        self.slots[id.index as usize].velocity_uncertainty = sigma;
        Ok(())
    }

    /// The velocity uncertainty of obstacle `id` \[m/s\] (see
    /// [`ObstacleSet::set_velocity_uncertainty`]); `None` for an unknown id.
    pub fn velocity_uncertainty(&self, id: ObstacleId) -> Option<f64> {
        self.slot(id).map(|s| s.velocity_uncertainty)
    }

    /// The largest `‖v‖ + σ` over the indexed obstacles \[m/s\] (0 for a static world): how
    /// far a swept volume can reach per second of prediction. `O(n)`.
    pub fn max_speed_bound(&self) -> f64 {
        self.slots
            .iter()
            .filter(|s| s.indexed)
            .filter_map(|s| {
                s.obstacle
                    .as_ref()
                    .map(|o| o.velocity.norm() + s.velocity_uncertainty)
            })
            .fold(0.0, f64::max)
    }

    /// As [`ObstacleSet::for_each_in_box`], with each obstacle's velocity uncertainty.
    pub(crate) fn for_each_in_box_with_sigma(
        &self,
        min: &Vec3,
        max: &Vec3,
        mut f: impl FnMut(ObstacleId, &Obstacle, f64),
    ) {
        if self.bvh.is_empty() {
            return;
        }
        let aabb = Aabb::new(to_glam(min), to_glam(max));
        for leaf in self.bvh.intersect_aabb(&aabb) {
            if let Some(slot) = self.slots.get(leaf as usize)
                && let Some(o) = slot.obstacle.as_ref()
            {
                f(
                    ObstacleId {
                        index: leaf,
                        generation: slot.generation,
                    },
                    o,
                    slot.velocity_uncertainty,
                );
            }
        }
    }

    /// Tightens the BVH after moves (called automatically; `O(n)`).
    pub fn refit(&mut self) {
        if !self.bvh.is_empty() {
            self.bvh.refit(&mut self.workspace);
        }
        self.moves_since_refit = 0;
    }

    /// Removes an obstacle and returns it.
    pub fn remove(&mut self, id: ObstacleId) -> Option<Obstacle> {
        self.slot(id)?;
        let slot = &mut self.slots[id.index as usize];
        let obstacle = slot.obstacle.take();
        if slot.indexed {
            self.bvh.remove(id.index);
        }
        slot.indexed = false;
        slot.generation = slot.generation.wrapping_add(1);
        self.free.push(id.index);
        self.len -= 1;
        obstacle
    }

    /// Number of obstacles (indexed or not).
    pub fn len(&self) -> usize {
        self.len
    }

    /// `true` when the set holds no obstacle.
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// All obstacles with their ids, in slot order.
    pub fn iter(&self) -> impl Iterator<Item = (ObstacleId, &Obstacle)> + '_ {
        self.slots.iter().enumerate().filter_map(|(i, s)| {
            s.obstacle.as_ref().map(|o| {
                (
                    ObstacleId {
                        index: i as u32,
                        generation: s.generation,
                    },
                    o,
                )
            })
        })
    }

    /// Calls `f(id, obstacle)` for every indexed obstacle whose bounding box intersects the
    /// box `[min, max]` \[m\]. `O(log n + k)`.
    pub fn for_each_in_box(
        &self,
        min: &Vec3,
        max: &Vec3,
        mut f: impl FnMut(ObstacleId, &Obstacle),
    ) {
        self.for_each_in_box_with_sigma(min, max, |id, o, _| f(id, o));
    }

    /// Calls `f` for every obstacle within `range` \[m\] (by bounding box) of `point`.
    pub fn for_each_near(&self, point: &Vec3, range: f64, f: impl FnMut(ObstacleId, &Obstacle)) {
        let r = Vec3::repeat(range);
        self.for_each_in_box(&(point - r), &(point + r), f);
    }

    /// Signed exact distance \[m\] from `point` to the nearest *solid* obstacle surface
    /// (negative inside), and that obstacle; `None` without solid obstacles. Best-first BVH
    /// search; nets are ignored (use [`Obstacle::distance`] on them).
    pub fn clearance(&self, point: &Vec3) -> Option<(f64, ObstacleId)> {
        if self.bvh.is_empty() || !is_finite_vec(point) {
            return None;
        }
        let p = to_glam(point);
        let (leaf, d) = self.bvh.find_best(
            f64::MAX,
            |node, _| node.aabb().distance_to_local_point(p, true),
            |leaf, _| {
                let slot = self.slots.get(leaf as usize)?;
                let o = slot.obstacle.as_ref()?;
                if o.kind != ObstacleKind::Solid {
                    return None;
                }
                o.query(point).map(|q| q.distance)
            },
        )?;
        let generation = self.slots[leaf as usize].generation;
        Some((
            d,
            ObstacleId {
                index: leaf,
                generation,
            },
        ))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use alloc::vec;

    #[test]
    fn ball_distance_is_eq_12_exactly() {
        let o = Obstacle::ball(Vec3::new(8.0, 19.0, 2.0), 1.0);
        let p = Vec3::new(8.5, 17.0, 3.25);
        let q = o.query(&p).unwrap();
        let v = p - Vec3::new(8.0, 19.0, 2.0);
        assert!((q.distance - (v.norm() - 1.0)).abs() < 1e-12);
        assert!((q.normal - v / v.norm()).norm() < 1e-12);
        // centre: defined fallback, flagged
        let q = o.query(&Vec3::new(8.0, 19.0, 2.0)).unwrap();
        assert!(q.degenerate);
        assert_eq!(q.distance, -1.0);
    }

    #[test]
    fn cuboid_signed_distance() {
        let o = Obstacle::cuboid(Vec3::new(0.0, 0.0, 10.0), Vec3::new(2.0, 1.0, 1.0), 0.0);
        assert!((o.distance(&Vec3::new(5.0, 0.0, 10.0)) - 3.0).abs() < 1e-12);
        assert!((o.distance(&Vec3::new(0.0, 0.0, 10.5)) + 0.5).abs() < 1e-12);
        // yawed 90°: long axis along y
        let o = Obstacle::cuboid(
            Vec3::new(0.0, 0.0, 10.0),
            Vec3::new(2.0, 1.0, 1.0),
            core::f64::consts::FRAC_PI_2,
        );
        assert!((o.distance(&Vec3::new(0.0, 5.0, 10.0)) - 3.0).abs() < 1e-9);
    }

    /// A wavy open cylinder (a net pen's wall): `seg` around, `rings` down.
    fn wavy_cylinder(seg: u32, rings: u32) -> (Vec<Vec3>, Vec<[u32; 3]>) {
        let mut v = Vec::new();
        for k in 0..=rings {
            for j in 0..seg {
                let a = core::f64::consts::TAU * f64::from(j) / f64::from(seg);
                let r = 12.0 + 0.7 * libm::sin(3.0 * a + f64::from(k));
                v.push(Vec3::new(
                    r * libm::cos(a),
                    r * libm::sin(a),
                    1.5 * f64::from(k),
                ));
            }
        }
        let mut t = Vec::new();
        for k in 0..rings {
            for j in 0..seg {
                let (a, b) = (k * seg + j, k * seg + (j + 1) % seg);
                let (c, d) = (a + seg, b + seg);
                t.push([a, b, c]);
                t.push([b, d, c]);
            }
        }
        (v, t)
    }

    /// Points on a deterministic pseudo-random walk through the box `[-20, 20]² × [-5, 20]`.
    fn probe_points(n: usize) -> Vec<Vec3> {
        let mut x: u64 = 0x9e37_79b9_7f4a_7c15;
        let mut next = || {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            (x >> 11) as f64 / (1u64 << 53) as f64
        };
        (0..n)
            .map(|_| {
                Vec3::new(
                    40.0 * next() - 20.0,
                    40.0 * next() - 20.0,
                    25.0 * next() - 5.0,
                )
            })
            .collect()
    }

    /// Issue 13 §4: the bounded queries are the unbounded ones, bit for bit, wherever the
    /// distance is within the range, and say `Beyond` only where it is not.
    #[test]
    fn bounded_queries_equal_the_full_ones_within_the_range() {
        let (v, t) = wavy_cylinder(40, 10);
        let net = Obstacle::net(v.clone(), t.clone()).unwrap();
        let wall = Obstacle::trimesh(v, t).unwrap();
        let moving_net = net.clone().with_velocity(Vec3::new(0.2, -0.1, 0.05));
        let (mut within, mut beyond) = (0, 0);
        for p in probe_points(400) {
            for range in [0.5, 3.0, 10.8] {
                for o in [&net, &wall] {
                    let full = o.query(&p).unwrap();
                    match o.query_within(&p, range) {
                        Bounded::Within(q) => {
                            within += 1;
                            assert_eq!(q, full);
                        }
                        Bounded::Beyond => {
                            beyond += 1;
                            assert!(full.distance > range, "{p:?} {range}: {full:?}");
                        }
                        Bounded::Invalid => panic!("invalid at {p:?}"),
                    }
                }
                let full = moving_net.query_swept(&p, 2.0, 6.0, 0.05).unwrap();
                match moving_net.query_swept_within(&p, 2.0, 6.0, 0.05, range) {
                    Bounded::Within(q) => assert_eq!(q, full),
                    Bounded::Beyond => assert!(full.distance > range),
                    Bounded::Invalid => panic!("invalid at {p:?}"),
                }
                // Segments: below the limit the same distance, else nothing below it.
                let q = p + Vec3::new(3.0, -2.0, 1.0);
                let seg = Segment::new(to_glam(&p), to_glam(&q));
                let full =
                    parry3d_f64::query::distance(&Pose::IDENTITY, &seg, &net.pose, &*net.shape)
                        .unwrap()
                        .distance;
                match net.segment_distance_below(&seg, range) {
                    Some(Some(d)) => assert_eq!(d.to_bits(), full.to_bits()),
                    Some(None) => assert!(full >= range),
                    None => panic!("unsupported"),
                }
                for o in [&net, &moving_net] {
                    let full = o.segment_swept_distance(&p, &q, 1.0, 5.0, 0.02).unwrap();
                    match o.segment_swept_distance_below(&p, &q, 1.0, 5.0, 0.02, range) {
                        Some(d) if d < range => assert_eq!(d.to_bits(), full.to_bits()),
                        _ => assert!(full >= range, "{full} < {range}"),
                    }
                }
            }
        }
        assert!(
            within > 100 && beyond > 100,
            "{within} within, {beyond} beyond"
        );
    }

    /// A solid ball's swept query (its own path, the shape downcast once): the distance to
    /// the capsule its centre's path sweeps, less `sigma · t1`, as parry computes it; the
    /// ball at rest is `Obstacle::query`; the bounded query is the same query.
    #[test]
    fn a_balls_swept_query_is_the_capsule() {
        let still = Obstacle::ball(Vec3::new(1.0, -2.0, 5.0), 1.3);
        let moving = still.clone().with_velocity(Vec3::new(0.4, 0.1, -0.2));
        for p in probe_points(200) {
            assert_eq!(still.query_swept(&p, 1.0, 4.0, 0.0), still.query(&p));
            for (o, sigma) in [(&moving, 0.0), (&moving, 0.05), (&still, 0.05)] {
                let q = o.query_swept(&p, 1.0, 4.0, sigma).unwrap();
                let c = o.pose.translation;
                let v = to_glam(&o.velocity);
                let capsule = parry3d_f64::shape::Capsule::new(c + v * 1.0, c + v * 4.0, 1.3);
                let d = capsule.distance_to_point(&Pose::IDENTITY, to_glam(&p), true);
                let expected = if capsule.contains_point(&Pose::IDENTITY, to_glam(&p)) {
                    -capsule
                        .project_point(&Pose::IDENTITY, to_glam(&p), false)
                        .point
                        .distance(to_glam(&p))
                } else {
                    d
                } - sigma * 4.0;
                assert!(
                    (q.distance - expected).abs() < 1e-12,
                    "{p:?}: {q:?} vs {expected}"
                );
                for range in [0.5, 5.0, f64::MAX] {
                    assert_eq!(
                        o.query_swept_within(&p, 1.0, 4.0, sigma, range),
                        Bounded::Within(q)
                    );
                }
            }
        }
    }

    /// A closed mesh is signed: a point deep inside, farther than the range from every
    /// triangle, still gets its (negative) distance from the bounded query.
    #[test]
    fn bounded_query_of_a_closed_mesh_sees_deep_inside() {
        let c = Obstacle::cuboid(Vec3::zeros(), Vec3::new(20.0, 20.0, 20.0), 0.0);
        let (v, idx) = c.shape.as_cuboid().unwrap().to_trimesh();
        let v: Vec<Vec3> = v.iter().map(|p| from_glam(*p)).collect();
        let o = Obstacle::trimesh(v, idx).unwrap();
        let p = Vec3::new(1.0, 2.0, 3.0);
        match o.query_within(&p, 5.0) {
            Bounded::Within(q) => assert!((q.distance + 17.0).abs() < 1e-9, "{q:?}"),
            other => panic!("{other:?}"),
        }
    }

    /// A window of one instant (`t0 == t1`, e.g. two windows clipped to the prediction
    /// horizon) is the obstacle at its pose then: [`Obstacle::query_swept`] answers it with
    /// a point query at `p − v t0`. It equals the point query to the obstacle moved to
    /// that pose (the definition) to 1e-12 in distance, normal and closest point, inside and
    /// out. The shape cast of a zero-length segment (`swept_general`, what answered before)
    /// is GJK's approximation of the same: measured up to 5.5e-6 m off in distance and 1.5e-3
    /// m in the closest point on these probes.
    #[test]
    fn one_instant_window_is_the_point_query_at_the_predicted_pose() {
        let v = Vec3::new(0.3, -0.4, 0.1);
        let shapes = [
            Obstacle::cuboid(Vec3::new(1.0, -2.0, 6.0), Vec3::new(1.0, 1.5, 0.8), 0.4),
            Obstacle::capsule(Vec3::new(0.0, 0.0, 4.0), Vec3::new(1.0, 2.0, 6.0), 0.8),
        ];
        let (mut worst, mut cast_worst): (f64, f64) = (0.0, 0.0);
        let mut inside = 0;
        for o in shapes {
            let o = o.with_velocity(v);
            for t in [0.0, 2.5, 30.0] {
                let mut moved = o.clone();
                moved.pose.translation +=
                    crate::Pose::from_translation(to_glam(&(v * t))).translation;
                // Far and near, and close around the predicted centre (inside).
                let centre = from_glam(moved.pose.translation);
                let near = probe_points(500).into_iter().map(|p| centre + p * 0.05);
                for p in probe_points(2000).into_iter().chain(near) {
                    let fast = o.query_swept(&p, t, t, 0.0).unwrap();
                    let exact = moved.query(&p).unwrap();
                    inside += usize::from(fast.distance < 0.0);
                    worst = worst
                        .max((fast.distance - exact.distance).abs())
                        .max((fast.closest - exact.closest).norm())
                        .max((fast.normal - exact.normal).norm());
                    let cast = o.swept_general(&p, t, t).unwrap();
                    cast_worst = cast_worst.max((cast.distance - exact.distance).abs());
                }
            }
        }
        assert!(worst <= 1e-12, "largest difference {worst:e}");
        assert!(
            cast_worst <= 1e-5,
            "the shape cast was {cast_worst:e} m off"
        );
        assert!(inside > 50, "{inside} probes inside");
    }

    /// The swept box bound of a moving cuboid never says `Beyond` for a surface within range.
    #[test]
    fn swept_box_bound_is_conservative() {
        let o = Obstacle::cuboid(Vec3::new(1.0, -2.0, 6.0), Vec3::new(1.0, 1.5, 0.8), 0.4)
            .with_velocity(Vec3::new(0.3, 0.4, -0.1));
        let (mut beyond, mut within) = (0, 0);
        for p in probe_points(2000) {
            for (t0, t1, sigma) in [(0.0, 0.0, 0.0), (1.0, 4.0, 0.0), (3.0, 12.0, 0.05)] {
                let full = o.query_swept(&p, t0, t1, sigma).unwrap();
                match o.query_swept_within(&p, t0, t1, sigma, 6.0) {
                    Bounded::Within(q) => {
                        within += 1;
                        assert_eq!(q, full);
                    }
                    Bounded::Beyond => {
                        beyond += 1;
                        assert!(full.distance > 6.0, "{p:?}: {full:?}");
                    }
                    Bounded::Invalid => panic!(),
                }
            }
        }
        assert!(
            within > 100 && beyond > 100,
            "{within} within, {beyond} beyond"
        );
    }

    #[test]
    fn closed_trimesh_is_signed_open_is_not() {
        // unit cube [0,1]^3 given with inward orientation on purpose
        let v = vec![
            Vec3::new(0., 0., 0.),
            Vec3::new(1., 0., 0.),
            Vec3::new(1., 1., 0.),
            Vec3::new(0., 1., 0.),
            Vec3::new(0., 0., 1.),
            Vec3::new(1., 0., 1.),
            Vec3::new(1., 1., 1.),
            Vec3::new(0., 1., 1.),
        ];
        let outward: Vec<[u32; 3]> = vec![
            [0, 2, 1],
            [0, 3, 2],
            [4, 5, 6],
            [4, 6, 7],
            [0, 1, 5],
            [0, 5, 4],
            [1, 2, 6],
            [1, 6, 5],
            [2, 3, 7],
            [2, 7, 6],
            [3, 0, 4],
            [3, 4, 7],
        ];
        let inward: Vec<[u32; 3]> = outward.iter().map(|t| [t[0], t[2], t[1]]).collect();
        for idx in [outward.clone(), inward] {
            let o = Obstacle::trimesh(v.clone(), idx).unwrap();
            assert!((o.distance(&Vec3::new(0.5, 0.5, 0.6)) + 0.4).abs() < 1e-12);
            assert!((o.distance(&Vec3::new(0.5, 0.5, 3.0)) - 2.0).abs() < 1e-12);
        }
        // open: just the bottom face
        let o = Obstacle::trimesh(v.clone(), outward[..2].to_vec()).unwrap();
        assert!((o.distance(&Vec3::new(0.5, 0.5, 0.25)) - 0.25).abs() < 1e-12);
        assert!((o.distance(&Vec3::new(0.5, 0.5, -0.25)) - 0.25).abs() < 1e-12);
    }

    #[test]
    fn replace_keeps_the_id_and_moves_the_bvh_leaf() {
        let mut set = ObstacleSet::new();
        let a = set.insert(Obstacle::ball(Vec3::new(0.0, 0.0, 5.0), 1.0));
        let b = set.insert(Obstacle::ball(Vec3::new(50.0, 0.0, 5.0), 1.0));
        let old = set
            .replace(
                a,
                Obstacle::cuboid(Vec3::new(20.0, 0.0, 5.0), Vec3::new(1.0, 1.0, 1.0), 0.0),
            )
            .unwrap();
        assert!((old.distance(&Vec3::new(0.0, 0.0, 5.0)) + 1.0).abs() < 1e-12);
        assert_eq!(set.len(), 2);
        // The id is the same and queries see the new shape where it now is, not the old one.
        assert!(set.get(a).unwrap().shape.as_cuboid().is_some());
        let mut near_old = Vec::new();
        set.for_each_near(&Vec3::new(0.0, 0.0, 5.0), 2.0, |id, _| near_old.push(id));
        assert!(near_old.is_empty(), "{near_old:?}");
        let (d, id) = set.clearance(&Vec3::new(17.0, 0.0, 5.0)).unwrap();
        assert_eq!(id, a);
        assert!((d - 2.0).abs() < 1e-9, "{d}");
        // An invalid replacement or a stale id changes nothing.
        assert_eq!(
            set.replace(a, Obstacle::ball(Vec3::new(0.0, 0.0, 5.0), -1.0))
                .err(),
            Some(ObstacleError::NotPositive)
        );
        assert!(set.get(a).unwrap().shape.as_cuboid().is_some());
        set.remove(b).unwrap();
        assert_eq!(
            set.replace(b, Obstacle::ball(Vec3::zeros(), 1.0)).err(),
            Some(ObstacleError::UnknownId)
        );
        assert_eq!(set.len(), 1);
    }

    #[test]
    fn heightfield_below_is_inside() {
        let g = HeightGrid::new((0.0, 0.0), (1.0, 1.0), 3, 3, vec![20.0; 9]).unwrap();
        let o = Obstacle::heightfield(&g).unwrap();
        assert!((o.distance(&Vec3::new(1.0, 1.0, 18.0)) - 2.0).abs() < 1e-9);
        assert!((o.distance(&Vec3::new(1.0, 1.0, 21.0)) + 1.0).abs() < 1e-9);
        let q = o.query(&Vec3::new(1.0, 1.0, 18.0)).unwrap();
        assert!((q.normal - Vec3::new(0.0, 0.0, -1.0)).norm() < 1e-9);
    }

    /// Depth of the heightfield obstacle's surface below `(x, y)`: a vertical ray cast
    /// against each of its triangles (in world coordinates).
    fn surface_depth(o: &Obstacle, x: f64, y: f64) -> f64 {
        use parry3d_f64::query::{Ray, RayCast};
        let hf = o.shape.as_heightfield().unwrap();
        let ray = Ray::new(Vector::new(x, y, -100.0), Vector::new(0.0, 0.0, 1.0));
        let toi = hf
            .triangles()
            .filter_map(|t| t.cast_ray(&o.pose, &ray, 1000.0, true))
            .fold(f64::INFINITY, f64::min);
        assert!(toi.is_finite(), "the ray misses the floor at ({x}, {y})");
        -100.0 + toi
    }

    /// Issue 10 §1.1: `heightfield` pushed row-major depths into parry's column-major array,
    /// so a grid that is not symmetric came out transposed. A floor shallowing from 25 m to
    /// 6 m along x (and not along y), on a grid with different node counts and spacings.
    #[test]
    fn heightfield_is_not_transposed() {
        let (nx, ny, dx, dy) = (20, 5, 1.0, 2.5);
        let depth = |x: f64| 25.0 - 19.0 * x / 19.0;
        let mut depths = Vec::new();
        for _row in 0..ny {
            for i in 0..nx {
                depths.push(depth(i as f64 * dx));
            }
        }
        let g = HeightGrid::new((100.0, -20.0), (dx, dy), nx, ny, depths).unwrap();
        let o = Obstacle::heightfield(&g).unwrap();
        for &(x, y) in &[
            (100.1, -19.9),
            (103.0, -17.5),
            (110.5, -15.2),
            (117.25, -11.0),
            (118.9, -10.1),
        ] {
            let expected = depth(x - 100.0);
            assert!((g.depth_at(x, y) - expected).abs() < 1e-12);
            let d = surface_depth(&o, x, y);
            assert!(
                (d - expected).abs() < 1e-9,
                "floor at ({x}, {y}) is {d} m deep, the grid says {expected} m"
            );
        }
        // Distance from a point 2 m above the floor: the plane's normal distance 2 cos α,
        // with tan α = 1 (19 m over 19 m).
        let p = Vec3::new(110.0, -15.0, depth(10.0) - 2.0);
        let c = libm::cos(core::f64::consts::FRAC_PI_4);
        assert!((o.distance(&p) - 2.0 * c).abs() < 1e-9);
    }

    /// Between nodes a non-planar cell is split along the diagonal (i, j)–(i+1, j+1).
    #[test]
    fn heightfield_cell_diagonal_is_documented_one() {
        // One cell, depths 10 at (0,0), 20 at (1,0), 30 at (0,1), 10 at (1,1) (x fastest).
        let g =
            HeightGrid::new((0.0, 0.0), (1.0, 1.0), 2, 2, vec![10.0, 20.0, 30.0, 10.0]).unwrap();
        let o = Obstacle::heightfield(&g).unwrap();
        // Nodes (a hair inside: a ray through a triangle's vertex may miss it).
        let e = 1e-9;
        for (x, y, d) in [
            (e, e, 10.0),
            (1.0 - e, e, 20.0),
            (e, 1.0 - e, 30.0),
            (1.0 - e, 1.0 - e, 10.0),
        ] {
            assert!(
                (surface_depth(&o, x, y) - d).abs() < 1e-6,
                "node ({x}, {y})"
            );
        }
        // On the diagonal (0,0)–(1,1) the surface is linear between 10 and 10.
        assert!((surface_depth(&o, 0.5, 0.5) - 10.0).abs() < 1e-9);
        // Inside triangle (0,0),(1,0),(1,1): plane through 10, 20, 10 → 10 + 10 (x − y).
        assert!((surface_depth(&o, 0.75, 0.25) - 15.0).abs() < 1e-9);
        // Inside triangle (0,0),(1,1),(0,1): 10 + 20 (y − x).
        assert!((surface_depth(&o, 0.25, 0.75) - 20.0).abs() < 1e-9);
    }

    #[test]
    fn set_insert_move_remove_and_clearance() {
        let mut set = ObstacleSet::new();
        let a = set.insert(Obstacle::ball(Vec3::new(0.0, 0.0, 5.0), 1.0));
        let b = set.insert(Obstacle::capsule(
            Vec3::new(10.0, 0.0, 5.0),
            Vec3::new(10.0, 5.0, 5.0),
            0.5,
        ));
        assert_eq!(set.len(), 2);
        let (d, id) = set.clearance(&Vec3::new(0.0, 3.0, 5.0)).unwrap();
        assert_eq!(id, a);
        assert!((d - 2.0).abs() < 1e-12);
        set.set_translation_yaw(a, Vec3::new(100.0, 0.0, 5.0), 0.0, Vec3::x())
            .unwrap();
        let (d, id) = set.clearance(&Vec3::new(0.0, 3.0, 5.0)).unwrap();
        assert_eq!(id, b);
        assert!((d - 9.5).abs() < 1e-12);
        assert!(set.remove(b).is_some());
        assert!(set.remove(b).is_none());
        assert!(set.get(b).is_none());
        let (_, id) = set.clearance(&Vec3::new(0.0, 3.0, 5.0)).unwrap();
        assert_eq!(id, a);
        // a new obstacle reuses the slot; the stale id stays dead
        let c = set.insert(Obstacle::ball(Vec3::zeros(), 1.0));
        assert_eq!(c.index(), b.index());
        assert!(set.get(b).is_none());
        assert!(set.get(c).is_some());
        // invalid obstacle is stored, not indexed
        let bad = set.insert(Obstacle::ball(Vec3::new(f64::NAN, 0.0, 0.0), 1.0));
        assert!(set.get(bad).is_some());
        assert!(set.try_insert(Obstacle::ball(Vec3::zeros(), -1.0)).is_err());
        let mut n = 0;
        set.for_each_near(&Vec3::zeros(), 1000.0, |_, _| n += 1);
        assert_eq!(n, 2);
    }
}
