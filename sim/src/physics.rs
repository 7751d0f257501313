//! seaband's Rapier world: the vehicle(s) as dynamic bodies driven by
//! [`crate::hydro`], obstacles, vessels and the seafloor as fixed, kinematic or
//! dynamic bodies, and contact events with time and body names.
//!
//! The world is NED (gravity zero in Rapier; weight and buoyancy are the `g` of
//! Eq. (1), applied by the plugin). The physics rate is configurable
//! ([`PhysicsConfig::dt_s`], default 0.01 s = 100 Hz).
//!
//! # Contacts see the rigid-body mass only (a limitation)
//!
//! Rapier's contact solver, which computes every contact impulse in
//! [`PhysicsWorld::step`], knows a body's mass as one scalar (isotropic) and
//! its inertia tensor. A vehicle's body carries the rigid-body part of Eq. (1),
//! `m` and `I_z` of `M_RB` ([`HydroVehicle::body_builder`]): for the Argus
//! 90 kg and 13 kg·m², while `M = M_RB + M_A` is 144, 162, 450 kg and
//! 18.2 kg·m² in surge, sway, heave and yaw. An impulse `J` from a contact
//! therefore changes the vehicle's velocity by `J/m`, not `M⁻¹J`: 1.6× (surge),
//! 1.8× (sway), 5× (heave) and 1.4× (yaw) too much, and in a collision with a
//! free body the vehicle takes a larger share of the velocity change than the
//! water around it would let it. The hydrodynamic plugin starts the next step
//! from the velocity Rapier leaves, so the model sees the collision, but not its
//! added-mass inertia. Collision *detection* (events, times, positions) is not
//! affected; impulse magnitudes and post-contact velocities are. Pinned by the
//! test `contacts_see_the_rigid_body_mass_not_the_added_mass`
//! (`sim/tests/physics_contacts.rs`).
//!
//! ```
//! use nalgebra::Vector4;
//! use seaband_sim::physics::{PhysicsConfig, PhysicsWorld};
//!
//! let mut world = PhysicsWorld::new(PhysicsConfig::default())?;
//! let argus = world.add_vehicle("argus", seaband_vehicles::builtin::argus_mini(), &Vector4::new(0.0, 0.0, 5.0, 0.0))?;
//! world.set_vehicle_thrust(argus, &Vector4::new(100.0, 0.0, 0.0, 0.0));
//! for _ in 0..100 {
//!     world.step();
//! }
//! assert!(world.vehicle_state(argus).unwrap().nu[0] > 0.1);
//! # Ok::<(), seaband_sim::physics::PhysicsError>(())
//! ```

use std::collections::HashMap;
use std::sync::Mutex;

use nalgebra::Vector4;
use rapier3d_f64::geometry::{ColliderSet, CollisionEvent, ContactPair};
use rapier3d_f64::math::{Pose, Real, Rotation, Vector};
use rapier3d_f64::pipeline::EventHandler;
use rapier3d_f64::prelude::{
    ActiveEvents, ColliderBuilder, ColliderHandle, RigidBodyBuilder, RigidBodyHandle, RigidBodySet,
    SharedShape,
};
use seaband_vehicles::{CollisionShape, VehicleModel};
use serde::Deserialize;

use seaband_planner::{Obstacle, Seafloor};

use crate::environment::Environment;
use crate::hydro::{HydroError, HydroVehicle, VehicleState};

/// Physics settings of a world.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PhysicsConfig {
    /// Physics step (s, 1e-4 ≤ dt ≤ 0.1). Default 0.01 (100 Hz).
    #[serde(default = "default_dt")]
    pub dt_s: f64,
}

fn default_dt() -> f64 {
    0.01
}

impl Default for PhysicsConfig {
    fn default() -> Self {
        Self { dt_s: default_dt() }
    }
}

/// Errors of the physics world.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum PhysicsError {
    /// The physics step is out of range.
    #[error("physics.dt_s = {0}: expected 1e-4 ≤ dt ≤ 0.1 s")]
    BadStep(f64),
    /// A body name is used twice.
    #[error("body name {0:?} is used twice")]
    DuplicateName(String),
    /// The vehicle model cannot be simulated.
    #[error(transparent)]
    Hydro(#[from] HydroError),
    /// A pose or shape parameter is not finite.
    #[error("{0}: not finite")]
    NotFinite(String),
    /// The seafloor parameters are invalid.
    #[error("seafloor: {0}")]
    Seafloor(String),
}

/// A contact starting or ending between two named bodies.
#[derive(Debug, Clone, PartialEq)]
pub struct ContactEvent {
    /// Simulated time at the end of the step that detected it (s).
    pub time_s: f64,
    /// Name of one body (the vehicle first when a vehicle is involved).
    pub body_a: String,
    /// Name of the other body.
    pub body_b: String,
    /// `true` when the contact started, `false` when it ended.
    pub started: bool,
}

/// How a non-vehicle body moves.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum BodyKind {
    /// Never moves (seafloor, moored structures).
    Fixed,
    /// Moved by the caller through [`PhysicsWorld::set_kinematic_pose`] (vessels, moving obstacles).
    Kinematic,
    /// Moved by contacts (no hydrodynamics); mass from the collider's density.
    Dynamic {
        /// Density (kg/m³).
        density: f64,
    },
}

/// Handle of a vehicle in a [`PhysicsWorld`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct VehicleId(usize);

#[derive(Debug)]
struct WorldVehicle {
    hydro: HydroVehicle,
    tau: Vector4<f64>,
}

#[derive(Default)]
struct EventBuffer(Mutex<Vec<CollisionEvent>>);

impl EventHandler for EventBuffer {
    fn handle_collision_event(
        &self,
        _bodies: &RigidBodySet,
        _colliders: &ColliderSet,
        event: CollisionEvent,
        _contact_pair: Option<&ContactPair>,
    ) {
        if let Ok(mut v) = self.0.lock() {
            v.push(event);
        }
    }

    fn handle_contact_force_event(
        &self,
        _dt: Real,
        _bodies: &RigidBodySet,
        _colliders: &ColliderSet,
        _contact_pair: &ContactPair,
        _total_force_magnitude: Real,
    ) {
    }

    fn handle_soft_body_tear_event(
        &self,
        _soft_bodies: &rapier3d_f64::dynamics::SoftBodySet,
        _event: &rapier3d_f64::dynamics::SoftBodyTearEvent,
    ) {
    }
}

/// The simulator's Rapier world.
pub struct PhysicsWorld {
    /// The Rapier state (bodies, colliders, pipeline); public for advanced use.
    pub rapier: rapier3d_f64::prelude::PhysicsWorld,
    /// Current and waves acting on the vehicles.
    pub environment: Environment,
    config: PhysicsConfig,
    time_s: f64,
    vehicles: Vec<WorldVehicle>,
    names: HashMap<RigidBodyHandle, String>,
    vehicle_bodies: Vec<RigidBodyHandle>,
    events: EventBuffer,
    contacts: Vec<ContactEvent>,
}

impl std::fmt::Debug for PhysicsWorld {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("PhysicsWorld")
            .field("config", &self.config)
            .field("time_s", &self.time_s)
            .field("bodies", &self.names.len())
            .finish_non_exhaustive()
    }
}

/// Default collision box of a vehicle without collision geometry (m).
pub const DEFAULT_VEHICLE_BOX_M: [f64; 3] = [0.5, 0.5, 0.3];

impl PhysicsWorld {
    /// An empty world.
    ///
    /// # Errors
    /// [`PhysicsError::BadStep`] for a step outside 1e-4…0.1 s.
    pub fn new(config: PhysicsConfig) -> Result<Self, PhysicsError> {
        if !(config.dt_s.is_finite() && (1e-4..=0.1).contains(&config.dt_s)) {
            return Err(PhysicsError::BadStep(config.dt_s));
        }
        let mut rapier = rapier3d_f64::prelude::PhysicsWorld::new();
        rapier.gravity = Vector::ZERO;
        rapier.integration_parameters.dt = config.dt_s;
        Ok(Self {
            rapier,
            environment: Environment::default(),
            config,
            time_s: 0.0,
            vehicles: Vec::new(),
            names: HashMap::new(),
            vehicle_bodies: Vec::new(),
            events: EventBuffer::default(),
            contacts: Vec::new(),
        })
    }

    /// Physics step (s).
    pub fn dt_s(&self) -> f64 {
        self.config.dt_s
    }

    /// Simulated time (s).
    pub fn time_s(&self) -> f64 {
        self.time_s
    }

    fn check_name(&self, name: &str) -> Result<(), PhysicsError> {
        if self.names.values().any(|n| n == name) {
            Err(PhysicsError::DuplicateName(name.to_string()))
        } else {
            Ok(())
        }
    }

    /// Adds a vehicle at `eta = [x, y, z, ψ]` (m, rad, NED) with its URDF collision
    /// geometry (or a [`DEFAULT_VEHICLE_BOX_M`] box).
    ///
    /// # Errors
    /// Duplicate name, non-finite pose, or a model that cannot be simulated.
    pub fn add_vehicle(
        &mut self,
        name: &str,
        model: VehicleModel,
        eta: &Vector4<f64>,
    ) -> Result<VehicleId, PhysicsError> {
        self.check_name(name)?;
        if !eta.iter().all(|x| x.is_finite()) {
            return Err(PhysicsError::NotFinite(format!("vehicle {name:?} pose")));
        }
        let rb = HydroVehicle::body_builder(&model, eta).build();
        let handle = self.rapier.bodies.insert(rb);
        let collider = ColliderBuilder::new(vehicle_shape(&model.collision))
            .density(0.0)
            .active_events(ActiveEvents::COLLISION_EVENTS)
            .build();
        self.rapier
            .colliders
            .insert_with_parent(collider, handle, &mut self.rapier.bodies);
        let mut hydro = HydroVehicle::new(model, handle)?;
        hydro.substeps = self.rapier.integration_parameters.num_solver_iterations;
        self.names.insert(handle, name.to_string());
        self.vehicle_bodies.push(handle);
        self.vehicles.push(WorldVehicle {
            hydro,
            tau: Vector4::zeros(),
        });
        Ok(VehicleId(self.vehicles.len() - 1))
    }

    /// Adds a fixed, kinematic or dynamic body with one collider `shape` at `pose` (world NED).
    ///
    /// # Errors
    /// Duplicate name or a non-finite pose.
    pub fn add_body(
        &mut self,
        name: &str,
        shape: SharedShape,
        pose: Pose,
        kind: BodyKind,
    ) -> Result<RigidBodyHandle, PhysicsError> {
        self.check_name(name)?;
        if !pose.is_finite() {
            return Err(PhysicsError::NotFinite(format!("body {name:?} pose")));
        }
        let (builder, density) = match kind {
            BodyKind::Fixed => (RigidBodyBuilder::fixed(), 0.0),
            BodyKind::Kinematic => (RigidBodyBuilder::kinematic_position_based(), 0.0),
            BodyKind::Dynamic { density } => {
                if !(density.is_finite() && density > 0.0) {
                    return Err(PhysicsError::NotFinite(format!("body {name:?} density")));
                }
                (RigidBodyBuilder::dynamic().gravity_scale(0.0), density)
            }
        };
        let handle = self.rapier.bodies.insert(builder.pose(pose).build());
        let collider = ColliderBuilder::new(shape)
            .density(density)
            .active_events(ActiveEvents::COLLISION_EVENTS)
            .build();
        self.rapier
            .colliders
            .insert_with_parent(collider, handle, &mut self.rapier.bodies);
        self.names.insert(handle, name.to_string());
        Ok(handle)
    }

    /// Adds the seafloor as a fixed body named `"seafloor"` (nothing for [`Seafloor::None`]).
    ///
    /// The seafloor is the planner's model (`seaband_planner::Seafloor`, the band's
    /// `z_max(x, y)` of Eq. 3), so the vehicle touches the bottom the band keeps clear of:
    /// a flat bottom is a half-space whose outward normal points up (`−z`), a grid is the
    /// planner's own heightfield shape ([`Obstacle::heightfield`]).
    ///
    /// # Errors
    /// [`PhysicsError::Seafloor`] for a flat depth that is not finite and positive, or a
    /// grid parry refuses; as [`Self::add_body`].
    pub fn add_seafloor(
        &mut self,
        seafloor: &Seafloor,
    ) -> Result<Option<RigidBodyHandle>, PhysicsError> {
        let (shape, pose) = match seafloor {
            Seafloor::None => return Ok(None),
            Seafloor::Flat { depth } => {
                if !(depth.is_finite() && *depth > 0.0) {
                    return Err(PhysicsError::Seafloor(format!(
                        "depth {depth} m: expected a finite depth > 0 m"
                    )));
                }
                (
                    SharedShape::halfspace(Vector::new(0.0, 0.0, -1.0)),
                    Pose::from_translation(Vector::new(0.0, 0.0, *depth)),
                )
            }
            Seafloor::Heightfield(grid) => {
                let o = Obstacle::heightfield(grid)
                    .map_err(|e| PhysicsError::Seafloor(e.to_string()))?;
                (o.shape, o.pose)
            }
        };
        self.add_body("seafloor", shape, pose, BodyKind::Fixed)
            .map(Some)
    }

    /// Moves a kinematic body to `pose` over the next step (its velocity follows).
    pub fn set_kinematic_pose(&mut self, body: RigidBodyHandle, pose: Pose) {
        if let Some(rb) = self.rapier.bodies.get_mut(body)
            && pose.is_finite()
        {
            rb.set_next_kinematic_position(pose);
        }
    }

    /// Sets the generalised thrust `τ = B y` (N, N·m, body) acting on a vehicle
    /// from now on (the output of [`crate::thrusters::ThrusterSystem`]).
    pub fn set_vehicle_thrust(&mut self, id: VehicleId, tau: &Vector4<f64>) {
        if let Some(v) = self.vehicles.get_mut(id.0) {
            v.tau = *tau;
        }
    }

    /// The state of a vehicle.
    pub fn vehicle_state(&self, id: VehicleId) -> Option<VehicleState> {
        self.vehicles
            .get(id.0)
            .map(|v| v.hydro.state(&self.rapier.bodies))
    }

    /// The Rapier body of a vehicle.
    pub fn vehicle_body(&self, id: VehicleId) -> Option<RigidBodyHandle> {
        self.vehicles.get(id.0).map(|v| v.hydro.body)
    }

    /// The vehicle model.
    pub fn vehicle_model(&self, id: VehicleId) -> Option<&VehicleModel> {
        self.vehicles.get(id.0).map(|v| &v.hydro.model)
    }

    /// The name of a body.
    pub fn body_name(&self, body: RigidBodyHandle) -> Option<&str> {
        self.names.get(&body).map(String::as_str)
    }

    /// Advances the world by one physics step: environment → hydrodynamic
    /// forces → Rapier step → contact events.
    pub fn step(&mut self) {
        let dt = self.config.dt_s;
        let substeps = self.rapier.integration_parameters.num_solver_iterations;
        for v in &mut self.vehicles {
            v.hydro.substeps = substeps;
            let Some(rb) = self.rapier.bodies.get(v.hydro.body) else {
                continue;
            };
            let t = rb.translation();
            let p = nalgebra::Vector3::new(t.x, t.y, t.z);
            let water = self.environment.water_at(&p, self.time_s);
            // The body exists (checked above), so apply cannot fail.
            let _ = v.hydro.apply(&mut self.rapier.bodies, &water, &v.tau, dt);
        }
        self.rapier.step_with_events(&(), &self.events);
        self.time_s += dt;
        let drained: Vec<CollisionEvent> = match self.events.0.lock() {
            Ok(mut e) => std::mem::take(&mut *e),
            Err(_) => Vec::new(),
        };
        for e in drained {
            let (a, b) = (
                self.collider_body_name(e.collider1()),
                self.collider_body_name(e.collider2()),
            );
            let (Some((ha, na)), Some((hb, nb))) = (a, b) else {
                continue;
            };
            // The vehicle first.
            let (na, nb) =
                if self.vehicle_bodies.contains(&hb) && !self.vehicle_bodies.contains(&ha) {
                    (nb, na)
                } else {
                    (na, nb)
                };
            self.contacts.push(ContactEvent {
                time_s: self.time_s,
                body_a: na,
                body_b: nb,
                started: e.started(),
            });
        }
    }

    fn collider_body_name(&self, c: ColliderHandle) -> Option<(RigidBodyHandle, String)> {
        let parent = self.rapier.colliders.get(c)?.parent()?;
        Some((parent, self.names.get(&parent)?.clone()))
    }

    /// Takes the contact events collected since the last call.
    pub fn drain_contact_events(&mut self) -> Vec<ContactEvent> {
        std::mem::take(&mut self.contacts)
    }
}

/// The vehicle collider from its URDF collision shapes (body frame FRD).
fn vehicle_shape(shapes: &[CollisionShape]) -> SharedShape {
    let mut parts: Vec<(Pose, SharedShape)> = Vec::new();
    for s in shapes {
        let part = match s {
            CollisionShape::Box { size, origin }
                if size.iter().all(|x| x.is_finite() && *x > 0.0) =>
            {
                Some((
                    Pose::from_translation(Vector::new(origin.x, origin.y, origin.z)),
                    SharedShape::cuboid(size.x / 2.0, size.y / 2.0, size.z / 2.0),
                ))
            }
            CollisionShape::Sphere { radius, origin } if radius.is_finite() && *radius > 0.0 => {
                Some((
                    Pose::from_translation(Vector::new(origin.x, origin.y, origin.z)),
                    SharedShape::ball(*radius),
                ))
            }
            CollisionShape::Cylinder {
                radius,
                length,
                origin,
            } if radius.is_finite() && *radius > 0.0 && length.is_finite() && *length > 0.0 => {
                // parry's cylinder is along y; rotate it onto the body z axis.
                Some((
                    Pose::from_parts(
                        Vector::new(origin.x, origin.y, origin.z),
                        Rotation::from_rotation_x(core::f64::consts::FRAC_PI_2),
                    ),
                    SharedShape::cylinder(length / 2.0, *radius),
                ))
            }
            _ => None,
        };
        parts.extend(part);
    }
    match parts.len() {
        0 => {
            let [x, y, z] = DEFAULT_VEHICLE_BOX_M;
            SharedShape::cuboid(x / 2.0, y / 2.0, z / 2.0)
        }
        1 if parts[0].0.translation == Vector::ZERO => parts.remove(0).1,
        _ => SharedShape::compound(parts),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn default_rate_is_100_hz() {
        assert_eq!(PhysicsConfig::default().dt_s, 0.01);
        let c: PhysicsConfig = toml::from_str("").unwrap();
        assert_eq!(c.dt_s, 0.01);
        assert!(toml::from_str::<PhysicsConfig>("dt = 0.1").is_err());
        assert!(PhysicsWorld::new(PhysicsConfig { dt_s: 0.0 }).is_err());
    }
}
