//! The water around the vehicle: ocean current and JONSWAP waves (paper Sec. 2, App. A,
//! Sec. 5.1.1).
//!
//! The seafloor is not here: one model, `seaband_planner::Seafloor` (Eq. 3), is the band's
//! `z_max(x, y)`, the physics' collider ([`crate::physics::PhysicsWorld::add_seafloor`])
//! and the recording's geometry ([`crate::telemetry::SeafloorGeometry::of`]).
//!
//! World frame NED, `z` the depth (positive down), sea surface at `z = 0`.
//! [`Environment::water_at`] gives the [`WaterState`] at a point and time, which
//! [`crate::hydro::HydroVehicle::apply`] turns into `τ_current` and `τ_wave`.

pub mod current;
pub mod waves;

pub use current::{Current, CurrentModel};
pub use waves::{WaveComponent, WaveError, Waves, WavesConfig};

use nalgebra::Vector3;
use serde::Deserialize;

/// Water kinematics at one point and time, world NED.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WaterState {
    /// Ocean-current velocity (m/s, world NED).
    pub current_velocity: Vector3<f64>,
    /// Wave orbital velocity (m/s, world NED; `z` positive down).
    pub wave_velocity: Vector3<f64>,
    /// Local wave acceleration `∂u_w/∂t` (m/s², world NED).
    pub wave_acceleration: Vector3<f64>,
    /// Surface elevation above `z = 0` at the point's horizontal position (m, positive up).
    pub surface_elevation: f64,
    /// How the current enters Eq. (1).
    pub current_model: CurrentModel,
}

impl Default for WaterState {
    /// Still water.
    fn default() -> Self {
        Self::still()
    }
}

impl WaterState {
    /// Still water: no current, no waves.
    pub const fn still() -> Self {
        Self {
            current_velocity: Vector3::new(0.0, 0.0, 0.0),
            wave_velocity: Vector3::new(0.0, 0.0, 0.0),
            wave_acceleration: Vector3::new(0.0, 0.0, 0.0),
            surface_elevation: 0.0,
            current_model: CurrentModel::AppendixA,
        }
    }

    /// Total water velocity, current plus waves (m/s, world NED).
    pub fn velocity(&self) -> Vector3<f64> {
        self.current_velocity + self.wave_velocity
    }
}

/// Current plus (optional) waves; a world's water.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Environment {
    /// The ocean current (uniform, constant).
    pub current: Current,
    /// Waves, if any.
    pub waves: Option<Waves>,
}

/// Serde form of [`Environment`] for world files.
#[derive(Debug, Clone, PartialEq, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EnvironmentConfig {
    /// Ocean current; default none.
    #[serde(default)]
    pub current: Current,
    /// JONSWAP waves; default none.
    #[serde(default)]
    pub waves: Option<waves::WavesConfig>,
}

impl Environment {
    /// Builds the environment from its configuration (generates the wave components).
    ///
    /// # Errors
    /// [`waves::WaveError`] for invalid wave parameters or current.
    pub fn from_config(config: &EnvironmentConfig) -> Result<Self, waves::WaveError> {
        config.current.validate()?;
        let waves = match &config.waves {
            Some(w) => Some(Waves::new(w)?),
            None => None,
        };
        Ok(Self {
            current: config.current,
            waves,
        })
    }

    /// Water state at `p_world` (m, NED) and time `t_s` (s).
    pub fn water_at(&self, p_world: &Vector3<f64>, t_s: f64) -> WaterState {
        let mut s = WaterState {
            current_velocity: self.current.velocity_world(),
            current_model: self.current.model,
            ..WaterState::still()
        };
        if let Some(w) = &self.waves {
            let k = w.kinematics(p_world, t_s);
            s.wave_velocity = k.velocity;
            s.wave_acceleration = k.acceleration;
            s.surface_elevation = k.elevation;
        }
        s
    }
}
