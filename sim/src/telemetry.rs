//! What a run tells the outside world, as plain data.
//!
//! The GNC loop fills a [`Scene`] once at the start and a [`Snapshot`] at every
//! recorded step; a [`TelemetrySink`] (the Rerun recorder, a CSV writer, a
//! test probe) turns them into whatever it needs. Keeping this plain data
//! means the loop never knows about Rerun, and runs without a sink pay nothing.
//!
//! All positions are world NED (m), all angles radians, time simulated seconds.

/// Geometry of one shape, in its own local frame.
#[derive(Debug, Clone, PartialEq)]
pub enum ShapeGeometry {
    /// Sphere of radius (m).
    Ball {
        /// Radius (m).
        radius: f64,
    },
    /// Capsule along the local z axis between `z = ±half_height` (m), radius (m).
    Capsule {
        /// Half length of the segment (m).
        half_height: f64,
        /// Radius (m).
        radius: f64,
    },
    /// Box with half extents (m).
    Cuboid {
        /// Half extents along local x, y, z (m).
        half_extents: [f64; 3],
    },
    /// Triangle mesh (or convex hull) with vertices (m) and triangles.
    Mesh {
        /// Vertex positions in the local frame (m).
        vertices: Vec<[f64; 3]>,
        /// Triangle vertex indices.
        triangles: Vec<[u32; 3]>,
    },
}

/// A posed object of the scene: world position and orientation (unit quaternion `[x, y, z, w]`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pose {
    /// Position in the world (m, NED).
    pub position: [f64; 3],
    /// Orientation world-from-local as a unit quaternion `[x, y, z, w]`.
    pub rotation_xyzw: [f64; 4],
}

impl Pose {
    /// A pose with identity rotation at `position`.
    pub fn at(position: [f64; 3]) -> Self {
        Self {
            position,
            rotation_xyzw: [0.0, 0.0, 0.0, 1.0],
        }
    }
}

/// One obstacle as shown (static description).
#[derive(Debug, Clone, PartialEq)]
pub struct SceneObstacle {
    /// Name, unique in the world (used as the entity path `world/obstacles/<name>`).
    pub name: String,
    /// Geometry in the local frame.
    pub geometry: ShapeGeometry,
    /// Whether this is a net (has an inside).
    pub is_net: bool,
}

/// What is fixed for a run, given once.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Scene {
    /// World name.
    pub world_name: String,
    /// Vehicle name and its collision box full size (m, body FRD).
    pub vehicle_name: String,
    /// Vehicle box size (m).
    pub vehicle_size: [f64; 3],
    /// Mission waypoints (m, NED), in order.
    pub waypoints: Vec<[f64; 3]>,
    /// Acceptance radius around each waypoint (m).
    pub acceptance_radius: f64,
    /// Obstacles (their poses come with each snapshot).
    pub obstacles: Vec<SceneObstacle>,
    /// Seafloor: flat depth (m) or a heightfield grid.
    pub seafloor: Option<SeafloorGeometry>,
    /// Horizontal extent of the scene `[x_min, x_max, y_min, y_max]` (m), for the sea surface.
    pub extent: [f64; 4],
    /// Safety margin `d_safe` of the planner (m), drawn on clearance plots.
    pub d_safe: f64,
    /// Names of the thrusters, in allocation order.
    pub thruster_names: Vec<String>,
    /// Smallest and largest bubble radius of the band, `[r_min, r_max]` (m)
    /// (`BandParams`, Sec. 3.2; Table 2: `[1, 3]`), for colouring bubbles by
    /// radius. `[0, 0]` (the default) when unknown: a recorder then uses the range
    /// of each snapshot's radii.
    pub bubble_radius_range: [f64; 2],
}

/// The seafloor as shown.
#[derive(Debug, Clone, PartialEq)]
pub enum SeafloorGeometry {
    /// Flat at `depth` (m).
    Flat {
        /// Depth (m, positive down).
        depth: f64,
    },
    /// A grid of depths: `depths[row * ncols + col]` at
    /// `x = x0 + row * dx`, `y = y0 + col * dy`.
    Grid {
        /// First corner `[x0, y0]` (m).
        origin: [f64; 2],
        /// Cell size `[dx, dy]` (m).
        cell: [f64; 2],
        /// Rows (along x).
        nrows: usize,
        /// Columns (along y).
        ncols: usize,
        /// Depths (m), row-major.
        depths: Vec<f64>,
    },
}

impl SeafloorGeometry {
    /// The recording's view of the planner's seafloor (the one model the band, the
    /// collider and the recording share); `None` without a seafloor.
    pub fn of(seafloor: &seaband_planner::Seafloor) -> Option<Self> {
        match seafloor {
            seaband_planner::Seafloor::None => None,
            seaband_planner::Seafloor::Flat { depth } => Some(Self::Flat { depth: *depth }),
            seaband_planner::Seafloor::Heightfield(grid) => {
                let (nx, ny) = grid.dims();
                let (x0, y0) = grid.origin();
                let (dx, dy) = grid.spacing();
                // The planner's depths are `[j·nx + i]` (i along x); the recording's rows
                // are along x: `[i·ny + j]`.
                let depths = (0..nx)
                    .flat_map(|i| (0..ny).map(move |j| grid.depths()[j * nx + i]))
                    .collect();
                Some(Self::Grid {
                    origin: [x0, y0],
                    cell: [dx, dy],
                    nrows: nx,
                    ncols: ny,
                    depths,
                })
            }
        }
    }
}

/// Per-bubble forces by kind (artificial, planner units), for the force arrows.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct BubbleForces {
    /// Internal (Eq. 10).
    pub internal: [f64; 3],
    /// Obstacles (Eq. 13), summed.
    pub obstacle: [f64; 3],
    /// Sea surface (Eq. 15).
    pub surface: [f64; 3],
    /// Seafloor (Eq. 17).
    pub seafloor: [f64; 3],
    /// Net (Eq. 31).
    pub net: [f64; 3],
}

/// A reference and the response it asks for.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Tracking {
    /// Reference value.
    pub reference: f64,
    /// Measured (true) value.
    pub response: f64,
}

/// EKF estimate of one quantity against truth.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Estimate {
    /// Estimated value.
    pub estimate: f64,
    /// True value.
    pub truth: f64,
    /// Standard deviation of the estimate (same unit).
    pub sigma: f64,
}

/// Everything recorded at one instant.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Snapshot {
    /// Simulated time (s).
    pub time_s: f64,
    /// Vehicle pose (world NED).
    pub vehicle: Option<Pose>,
    /// Band bubbles: centre (m) and radius (m).
    pub bubbles: Vec<([f64; 3], f64)>,
    /// Per-bubble forces, same order as `bubbles` (may be empty).
    pub bubble_forces: Vec<BubbleForces>,
    /// Obstacle poses, same order as `Scene::obstacles`.
    pub obstacle_poses: Vec<Pose>,
    /// Mesh vertices of each deforming net pen that has been updated, by pen name (same
    /// triangles as in the scene), world frame.
    pub net_vertices: Vec<(String, Vec<[f64; 3]>)>,
    /// Surge, sway, heave speeds (m/s) and heading (rad): reference vs response.
    pub u: Tracking,
    /// Sway.
    pub v: Tracking,
    /// Heave.
    pub w: Tracking,
    /// Heading (rad).
    pub psi: Tracking,
    /// Clearance of the vehicle to each obstacle (m), same order as `Scene::obstacles`.
    pub clearances: Vec<f64>,
    /// Clearance to the seafloor (m), if any.
    pub seafloor_clearance: Option<f64>,
    /// Thruster forces (N) and whether each is saturated.
    pub thrusters: Vec<(f64, bool)>,
    /// EKF estimates: x, y, z, ψ, u, v, w, r (empty when truth is fed back).
    pub estimates: Vec<(&'static str, Estimate)>,
    /// Planner update time (s) and bubble count.
    pub planner_time_s: f64,
    /// Number of bubbles.
    pub bubble_count: usize,
}

/// Severity of a text event.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum EventLevel {
    /// Informational (waypoint reached).
    Info,
    /// Something to look at (planner degraded, sensor dropout).
    Warn,
    /// A failure (collision, expectation failed, planner blocked).
    Error,
}

/// A text event at an instant.
#[derive(Debug, Clone, PartialEq)]
pub struct Event {
    /// Simulated time (s).
    pub time_s: f64,
    /// Severity.
    pub level: EventLevel,
    /// Short kind: `waypoint`, `collision`, `planner`, `sensor`, `expectation`.
    pub kind: &'static str,
    /// Human-readable text.
    pub text: String,
}

/// Receives a run's telemetry.
pub trait TelemetrySink {
    /// Called once before the first snapshot.
    fn begin(&mut self, scene: &Scene);
    /// Called at each recorded instant.
    fn record(&mut self, snapshot: &Snapshot);
    /// Called for each text event.
    fn event(&mut self, event: &Event);
    /// Called once at the end; flushes.
    fn finish(&mut self) {}
}
