//! The hydrodynamics as a Rapier plugin (paper Eq. (1)–(2), App. A; DESIGN.md
//! "Hydrodynamics on Rapier" and "A plugin for Rapier").
//!
//! A [`HydroVehicle`] attaches a [`VehicleModel`] to one dynamic body of any
//! Rapier world expressed in **NED** (x north, y east, z down). Each physics step,
//! before `PhysicsPipeline::step`, call [`HydroVehicle::apply`] with the water at
//! the vehicle and the generalised thrust `τ`; it resets the body's user forces
//! and sets the force, torque and start velocity that make Rapier's integrator
//! reproduce the model over the step.
//!
//! # Why a force alone is not enough, and what is done
//!
//! Rapier's scalar mass cannot hold `M = M_RB + M_A` (added mass differs per
//! axis). So the plugin integrates the model itself: with the body's pose and
//! velocity at the start of the step it integrates
//!
//! ```text
//! η̇ = J(ψ) ν                                                      (2)
//! M ν̇ = τ + τ_wave + τ_current − C(ν) ν − D(ν) ν − g                (1)
//! ```
//!
//! over `dt` with classical RK4, giving the end velocity `v₁` (world) and
//! displacement `Δp`. Rapier 0.36 (checked in its source:
//! `staged_island_solver/worker.rs`, `rigid_body_components.rs`) integrates a
//! body with constant user force `F` in `n = num_solver_iterations` substeps of
//! `h = dt/n` by symplectic Euler: `v_j = v_s + j h F/m`, `x += h v_j`, then
//! divides velocities by `1 + dt·damping`. Over the step this gives
//!
//! ```text
//! v_end = v_s + dt F/m,     Δx = dt v_s + dt² F/m (n + 1)/(2n).
//! ```
//!
//! With the two unknowns `v_s` (the velocity set at the start of the step) and
//! `F`, both `v_end = v₁` and `Δx = Δp` hold exactly:
//!
//! ```text
//! v_s = (2n Δp/dt − (n + 1) v₁) / (n − 1),      F = m (v₁ − v_s)/dt
//! ```
//!
//! and the same for the yaw rate and torque (`I_z`). `v_s` differs from the
//! body's velocity by `O(dt·ν̇)`: a correction of the discretisation, not a
//! physical impulse. With `n = 1` only the velocity is matched (`v_s = v₀`);
//! the position then lags by `dt/2 · Δv`, bounded and not growing. Body
//! damping must be zero, gravity is not used (the plugin applies `g` itself;
//! set the body's gravity scale to 0), roll and pitch are locked, and the body's
//! Rapier mass is `m` and yaw inertia `I_z` of `M_RB` with the centre of mass at
//! the body origin: [`HydroVehicle::body_builder`] builds such a body. Contacts
//! change the velocity during the step; the next step starts from the velocity
//! Rapier leaves, so the model sees the collision. Rapier computes the contact
//! impulse with this scalar `m` only, not with the added mass (see
//! [`crate::physics`], "Contacts see the rigid-body mass only").
//!
//! # Environment forces
//!
//! With the water state held over the step (current `v_c`, wave velocity
//! `v_w` and acceleration `a_w`, world frame; rotated into the body frame by
//! `R_z(ψ)ᵀ` at each RK4 stage):
//!
//! * App. A ([`CurrentModel::AppendixA`]): `τ_current = −C_A(ν_c)ν_c + D(ν_c)ν_c`,
//!   `τ_wave = ((B/W) M_RB + M_A) ν̇_w` (Morison form, Faltinsen 1990), `ν̇_w = [a_w; 0]`.
//!   App. A prints `τ_c = C(ν_c)ν_c + D(ν_c)ν_c` with its own `C(ν)` (entries `+162 v`,
//!   `−144 u` in the last column), which is the negative of Fossen's `C(ν)` that
//!   seaband uses everywhere else (`seaband_vehicles`, "corrected" so that `νᵀC(ν)ν = 0`
//!   holds with Eq. (1)'s signs). With the corrected `C` the printed formula would give
//!   the Munk moment `+(m22 − m11) u_c v_c`, the wrong sign: a vehicle at rest in the
//!   current moves through the water with `ν_r = −ν_c`, and the physical moment is
//!   `−C_A(ν_r)ν_r = −(m22 − m11) u_c v_c` (turning it broadside, the relative-velocity
//!   path below). `−C_A(ν_c)ν_c` is the printed `C(ν_c)ν_c` exactly for a rigid body with
//!   equal surge and sway mass (then `C_RB(ν_c)ν_c = 0`, as `r_c = 0`), and both current
//!   models give the same force on a vehicle at rest (issue 10 §1.8; test
//!   `current_models_agree_on_a_vehicle_at_rest`). On a moving vehicle they differ, as the
//!   paper's independent-force model is not Fossen's relative-velocity one: a vehicle
//!   drifting with the current (`ν = ν_c`) feels `−2(m22 − m11) u_c v_c` in yaw from
//!   App. A's form (its own `C(ν)ν` is in the absolute velocity) and nothing from the
//!   relative one; the translational drift is the same in both.
//! * Relative velocity ([`CurrentModel::RelativeVelocity`]): with `ν_r = ν − ν_c`
//!   (`ν_c` = current + wave velocity), `τ_current + τ_wave = C(ν)ν + D(ν)ν −
//!   C_RB(ν)ν − C_A(ν_r)ν_r − D(ν_r)ν_r + M_A ν̇_c + (B/W) M_RB [a_w; 0]`, where
//!   `ν̇_c = [r v_c, −r u_c, 0, 0] + [a_w; 0]` is the body-frame rate of the water
//!   velocity `ν_c = [u_c, v_c, w_c, 0]` (the first part is the turning of the
//!   body axes under a constant current). Eq. (1) then becomes Fossen's (2021,
//!   Ch. 10.3) relative-velocity model.

use nalgebra::{Matrix4, Vector3, Vector4};
use rapier3d_f64::math::Vector;
use rapier3d_f64::prelude::{MassProperties, RigidBodyBuilder, RigidBodyHandle, RigidBodySet};
use seaband_vehicles::VehicleModel;

use crate::environment::{CurrentModel, WaterState};

/// Rapier's default `IntegrationParameters::num_solver_iterations` (substeps per step).
pub const RAPIER_DEFAULT_SUBSTEPS: usize = 4;

/// Position, velocity and acceleration of a vehicle (4-DOF, paper Eq. (1)–(2)).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct VehicleState {
    /// `η = [x, y, z, ψ]`: position (m, world NED) and heading (rad, in (−π, π]).
    pub eta: Vector4<f64>,
    /// `ν = [u, v, w, r]`: body velocity (m/s, FRD) and yaw rate (rad/s).
    pub nu: Vector4<f64>,
    /// `ν̇` (m/s², rad/s²) from Eq. (1) at the start of the last applied step.
    pub nu_dot: Vector4<f64>,
}

/// Errors of the plugin.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum HydroError {
    /// The body handle is not in the set.
    #[error("rigid body {0:?} is not in the body set")]
    MissingBody(RigidBodyHandle),
    /// The model's mass matrix is singular or not finite.
    #[error("vehicle {0:?}: the mass matrix M = M_RB + M_A is not invertible")]
    SingularMass(String),
}

/// A vehicle model attached to a Rapier body.
#[derive(Debug, Clone)]
pub struct HydroVehicle {
    /// The maneuvering model.
    pub model: VehicleModel,
    /// The Rapier body it drives.
    pub body: RigidBodyHandle,
    /// Rapier substeps per step: the world's
    /// `IntegrationParameters::num_solver_iterations` (the body's own
    /// `additional_solver_iterations` are added by [`Self::apply`]). Default
    /// [`RAPIER_DEFAULT_SUBSTEPS`] (4), Rapier's default.
    pub substeps: usize,
    m_inv: Matrix4<f64>,
    froude_krylov: Matrix4<f64>,
    last_nu_dot: Vector4<f64>,
}

/// Heading ψ (rad) of a rotation about the world z axis.
pub fn yaw_of(rotation: &rapier3d_f64::math::Rotation) -> f64 {
    wrap_angle(2.0 * rotation.z.atan2(rotation.w))
}

/// Wraps an angle (rad) into (−π, π] — the autopilot's, one definition for the workspace.
pub use seaband_autopilot::wrap_angle;

fn rot_z(psi: f64) -> nalgebra::Matrix3<f64> {
    let (s, c) = psi.sin_cos();
    nalgebra::Matrix3::new(c, -s, 0.0, s, c, 0.0, 0.0, 0.0, 1.0)
}

/// Water vectors in the world frame, held over one step.
#[derive(Debug, Clone, Copy)]
struct Water {
    current: Vector3<f64>,
    wave_vel: Vector3<f64>,
    wave_acc: Vector3<f64>,
    model: CurrentModel,
}

impl HydroVehicle {
    /// Attaches `model` to `body`.
    ///
    /// # Errors
    /// [`HydroError::SingularMass`] if `M = M_RB + M_A` cannot be inverted.
    pub fn new(model: VehicleModel, body: RigidBodyHandle) -> Result<Self, HydroError> {
        let m = model.mass_matrix();
        let m_inv = m
            .try_inverse()
            .filter(|inv| inv.iter().all(|x| x.is_finite()))
            .ok_or_else(|| HydroError::SingularMass(model.name.clone()))?;
        let bw = if model.weight_n > 0.0 {
            model.buoyancy_n / model.weight_n
        } else {
            1.0
        };
        let froude_krylov = model.m_rb * bw;
        Ok(Self {
            model,
            body,
            substeps: RAPIER_DEFAULT_SUBSTEPS,
            m_inv,
            froude_krylov,
            last_nu_dot: Vector4::zeros(),
        })
    }

    /// A Rapier body builder for `model` at `eta = [x, y, z, ψ]` (m, rad, NED):
    /// dynamic, roll and pitch locked, no damping, gravity scale 0, never
    /// sleeping, gyroscopic forces off, mass `m` and yaw inertia `I_z` of `M_RB`
    /// at the body origin. Attach colliders with density 0 so they add no mass.
    pub fn body_builder(model: &VehicleModel, eta: &Vector4<f64>) -> RigidBodyBuilder {
        let m = model.mass_kg().max(f64::MIN_POSITIVE);
        let iz = model.yaw_inertia().max(f64::MIN_POSITIVE);
        RigidBodyBuilder::dynamic()
            .pose(rapier3d_f64::math::Pose::from_parts(
                Vector::new(eta[0], eta[1], eta[2]),
                rapier3d_f64::math::Rotation::from_rotation_z(eta[3]),
            ))
            .enabled_rotations(false, false, true)
            .linear_damping(0.0)
            .angular_damping(0.0)
            .gravity_scale(0.0)
            .can_sleep(false)
            .gyroscopic_forces_enabled(false)
            .additional_mass_properties(MassProperties::new(
                Vector::ZERO,
                m,
                Vector::new(iz, iz, iz),
            ))
    }

    /// The vehicle's state as Rapier holds it now (`nu_dot` from the last [`Self::apply`]).
    pub fn state(&self, bodies: &RigidBodySet) -> VehicleState {
        let Some(rb) = bodies.get(self.body) else {
            return VehicleState::default();
        };
        let p = rb.translation();
        let psi = yaw_of(rb.rotation());
        let v = rb.linvel();
        let v_body = rot_z(psi).transpose() * Vector3::new(v.x, v.y, v.z);
        VehicleState {
            eta: Vector4::new(p.x, p.y, p.z, psi),
            nu: Vector4::new(v_body.x, v_body.y, v_body.z, rb.angvel().z),
            nu_dot: self.last_nu_dot,
        }
    }

    /// Generalised environment force `τ_current + τ_wave` (N, N·m) on the vehicle at
    /// heading `psi` (rad) and velocity `nu`, for the water state `water` (module docs).
    pub fn environment_force(
        &self,
        psi: f64,
        nu: &Vector4<f64>,
        water: &WaterState,
    ) -> Vector4<f64> {
        self.env_force(psi, nu, &Water::from(water))
    }

    fn env_force(&self, psi: f64, nu: &Vector4<f64>, w: &Water) -> Vector4<f64> {
        let rt = rot_z(psi).transpose();
        let a_w = rt * w.wave_acc;
        let a_w4 = Vector4::new(a_w.x, a_w.y, a_w.z, 0.0);
        let m = &self.model;
        match w.model {
            CurrentModel::AppendixA => {
                let c = rt * w.current;
                let nu_c = Vector4::new(c.x, c.y, c.z, 0.0);
                // App. A's printed C(ν_c)ν_c, with seaband's (Fossen's) sign: module docs.
                let tau_c = -(m.coriolis_added_mass(&nu_c) * nu_c) + m.damping(&nu_c) * nu_c;
                let tau_w = (self.froude_krylov + m.m_a) * a_w4;
                tau_c + tau_w
            }
            CurrentModel::RelativeVelocity => {
                let c = rt * (w.current + w.wave_vel);
                let nu_c = Vector4::new(c.x, c.y, c.z, 0.0);
                let nu_r = nu - nu_c;
                let r = nu[3];
                let nu_c_dot = Vector4::new(r * c.y, -r * c.x, 0.0, 0.0) + a_w4;
                m.coriolis(nu) * nu + m.damping(nu) * nu
                    - m.coriolis_rigid_body(nu) * nu
                    - m.coriolis_added_mass(&nu_r) * nu_r
                    - m.damping(&nu_r) * nu_r
                    + m.m_a * nu_c_dot
                    + self.froude_krylov * a_w4
            }
        }
    }

    /// Right-hand side of Eq. (1)–(2) for the state `s = [x, y, z, ψ, u, v, w, r]`.
    fn rhs(&self, s: &[f64; 8], tau: &Vector4<f64>, water: &Water) -> [f64; 8] {
        let psi = s[3];
        let nu = Vector4::new(s[4], s[5], s[6], s[7]);
        let m = &self.model;
        let total = tau + self.env_force(psi, &nu, water)
            - m.coriolis(&nu) * nu
            - m.damping(&nu) * nu
            - m.restoring();
        let a = self.m_inv * total;
        let (sn, c) = psi.sin_cos();
        [
            c * nu[0] - sn * nu[1],
            sn * nu[0] + c * nu[1],
            nu[2],
            nu[3],
            a[0],
            a[1],
            a[2],
            a[3],
        ]
    }

    /// One RK4 step of Eq. (1)–(2) from `s` over `dt` (s).
    fn rk4(
        &self,
        s: &[f64; 8],
        tau: &Vector4<f64>,
        water: &Water,
        dt: f64,
    ) -> ([f64; 8], [f64; 8]) {
        let add = |a: &[f64; 8], k: &[f64; 8], h: f64| {
            let mut o = *a;
            for i in 0..8 {
                o[i] += h * k[i];
            }
            o
        };
        let k1 = self.rhs(s, tau, water);
        let k2 = self.rhs(&add(s, &k1, 0.5 * dt), tau, water);
        let k3 = self.rhs(&add(s, &k2, 0.5 * dt), tau, water);
        let k4 = self.rhs(&add(s, &k3, dt), tau, water);
        let mut out = *s;
        for i in 0..8 {
            out[i] += dt / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
        }
        (out, k1)
    }

    /// Prepares the body for one Rapier step of `dt` (s): resets its user forces
    /// and sets the start velocity, force and torque that make Rapier reproduce
    /// Eq. (1)–(2) under the generalised thrust `tau_thrust` (N, N·m, body) and
    /// the water state `water` (module docs).
    ///
    /// With a non-finite or non-positive `dt`, or a non-finite result (never for
    /// finite inputs), the forces are reset and nothing else changes.
    ///
    /// # Errors
    /// [`HydroError::MissingBody`] if the body is not in `bodies`.
    pub fn apply(
        &mut self,
        bodies: &mut RigidBodySet,
        water: &WaterState,
        tau_thrust: &Vector4<f64>,
        dt: f64,
    ) -> Result<(), HydroError> {
        let rb = bodies
            .get_mut(self.body)
            .ok_or(HydroError::MissingBody(self.body))?;
        rb.reset_forces(true);
        rb.reset_torques(true);
        if !(dt.is_finite() && dt > 0.0) {
            return Ok(());
        }
        let tau = tau_thrust.map(|x| if x.is_finite() { x } else { 0.0 });
        let w = Water::from(water);
        let p0 = rb.translation();
        let psi0 = yaw_of(rb.rotation());
        let v0 = rb.linvel();
        let r0 = rb.angvel().z;
        let nu0 = rot_z(psi0).transpose() * Vector3::new(v0.x, v0.y, v0.z);
        let s0 = [p0.x, p0.y, p0.z, psi0, nu0.x, nu0.y, nu0.z, r0];
        let (s1, k1) = self.rk4(&s0, &tau, &w, dt);
        if !s1.iter().chain(k1.iter()).all(|x| x.is_finite()) {
            return Ok(());
        }
        let v1 = rot_z(s1[3]) * Vector3::new(s1[4], s1[5], s1[6]);
        let r1 = s1[7];
        let dp = Vector3::new(s1[0] - p0.x, s1[1] - p0.y, s1[2] - p0.z);
        let dpsi = s1[3] - psi0;
        let n = (self.substeps + rb.additional_solver_iterations()).max(1) as f64;
        let (vs, rs) = if n >= 2.0 {
            (
                (dp * (2.0 * n / dt) - v1 * (n + 1.0)) / (n - 1.0),
                (2.0 * n * dpsi / dt - (n + 1.0) * r1) / (n - 1.0),
            )
        } else {
            (Vector3::new(v0.x, v0.y, v0.z), r0)
        };
        let mass = self.model.mass_kg();
        let iz = self.model.yaw_inertia();
        let force = (v1 - vs) * (mass / dt);
        let torque = (r1 - rs) * iz / dt;
        rb.set_linvel(Vector::new(vs.x, vs.y, vs.z), true);
        rb.set_angvel(Vector::new(0.0, 0.0, rs), true);
        rb.add_force(Vector::new(force.x, force.y, force.z), true);
        rb.add_torque(Vector::new(0.0, 0.0, torque), true);
        self.last_nu_dot = Vector4::new(k1[4], k1[5], k1[6], k1[7]);
        Ok(())
    }
}

impl From<&WaterState> for Water {
    fn from(w: &WaterState) -> Self {
        let clean = |v: Vector3<f64>| {
            if v.iter().all(|x| x.is_finite()) {
                v
            } else {
                Vector3::zeros()
            }
        };
        Self {
            current: clean(w.current_velocity),
            wave_vel: clean(w.wave_velocity),
            wave_acc: clean(w.wave_acceleration),
            model: w.current_model,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn default_substeps_are_rapiers() {
        let p = rapier3d_f64::dynamics::IntegrationParameters::default();
        assert_eq!(p.num_solver_iterations, RAPIER_DEFAULT_SUBSTEPS);
    }

    #[test]
    fn bad_inputs_leave_no_nan_and_missing_body_is_an_error() {
        let model = seaband_vehicles::builtin::argus_mini();
        let mut bodies = RigidBodySet::new();
        let h = bodies.insert(HydroVehicle::body_builder(
            &model,
            &Vector4::new(1.0, 2.0, 3.0, 0.5),
        ));
        let mut hv = HydroVehicle::new(model.clone(), h).unwrap();
        let nan = Vector4::new(f64::NAN, f64::INFINITY, 0.0, 0.0);
        let mut water = WaterState::still();
        water.current_velocity.x = f64::NAN;
        hv.apply(&mut bodies, &water, &nan, 0.01).unwrap();
        hv.apply(&mut bodies, &water, &Vector4::zeros(), f64::NAN)
            .unwrap();
        let rb = &bodies[h];
        assert!(rb.user_force().is_finite() && rb.linvel().is_finite());
        let s = hv.state(&bodies);
        assert!(s.eta.iter().chain(s.nu.iter()).all(|x| x.is_finite()));
        assert!((s.eta[3] - 0.5).abs() < 1e-12);
        let mut other = RigidBodySet::new();
        assert!(matches!(
            hv.apply(&mut other, &water, &Vector4::zeros(), 0.01),
            Err(HydroError::MissingBody(_))
        ));
        let mut singular = model;
        singular.m_rb = Matrix4::zeros();
        singular.m_a = Matrix4::zeros();
        assert!(HydroVehicle::new(singular, h).is_err());
    }

    #[test]
    fn current_models_agree_on_a_vehicle_at_rest() {
        // Issue 10 §1.8: a vehicle at rest in a current at 45° to its heading feels the same
        // force (surge, sway, heave and the Munk yaw moment) in both current models.
        let model = seaband_vehicles::builtin::argus_mini();
        let mut bodies = RigidBodySet::new();
        let h = bodies.insert(HydroVehicle::body_builder(&model, &Vector4::zeros()));
        let hv = HydroVehicle::new(model.clone(), h).unwrap();
        let speed = 0.5;
        let rest = Vector4::zeros();
        for psi in [0.0, 0.6, -2.3] {
            let beta = psi + core::f64::consts::FRAC_PI_4;
            let mut water = WaterState::still();
            water.current_velocity = Vector3::new(speed * beta.cos(), speed * beta.sin(), 0.0);
            water.current_model = CurrentModel::AppendixA;
            let a = hv.environment_force(psi, &rest, &water);
            water.current_model = CurrentModel::RelativeVelocity;
            let r = hv.environment_force(psi, &rest, &water);
            assert!(
                (a - r).norm() < 1e-9,
                "ψ = {psi}: App. A {a:?}, relative {r:?}"
            );
            // Body-frame current u_c = v_c = 0.5/√2; Munk moment −(m22 − m11) u_c v_c with the
            // Argus' added mass 72 − 54 = 18 kg: −18 · 0.125 = −2.25 N·m (nose away from the flow
            // line), and the drag D(ν_c)ν_c downstream.
            let (m11, m22) = (model.m_a[(0, 0)], model.m_a[(1, 1)]);
            let uc = speed * core::f64::consts::FRAC_1_SQRT_2;
            assert!((a[3] + (m22 - m11) * uc * uc).abs() < 1e-9, "N = {}", a[3]);
            assert!((a[3] + 2.25).abs() < 1e-9, "N = {}", a[3]);
            let drag =
                model.damping(&Vector4::new(uc, uc, 0.0, 0.0)) * Vector4::new(uc, uc, 0.0, 0.0);
            assert!((a.fixed_rows::<3>(0) - drag.fixed_rows::<3>(0)).norm() < 1e-9);
        }
    }

    #[test]
    fn wrap_angle_range() {
        use core::f64::consts::PI;
        assert_eq!(wrap_angle(PI), PI);
        assert!((wrap_angle(-PI) - PI).abs() < 1e-15);
        assert!((wrap_angle(3.0 * PI / 2.0) + PI / 2.0).abs() < 1e-12);
        assert!((wrap_angle(0.1 + 4.0 * PI) - 0.1).abs() < 1e-12);
    }
}
