//! One type the GNC loop can hold for either low-level controller.

use alloc::boxed::Box;
use nalgebra::Vector4;
use seaband_vehicles::VehicleModel;

use crate::error::AutopilotError;
use crate::feedback::{ControlFeedback, ControlReference};
use crate::gsta::{Gsta, GstaParams};
use crate::pi_smc::{PiSlidingMode, PiSlidingModeParams};

/// Either the GSTA of Sec. 4.2 or the lab PI + sliding mode of Sec. 5.2.1.
#[derive(Debug, Clone)]
pub enum Controller {
    /// GSTA, Eq. (27)–(30) (boxed: it carries the model and more state).
    Gsta(Box<Gsta>),
    /// PI velocity + first-order sliding-mode heading.
    PiSlidingMode(Box<PiSlidingMode>),
}

impl Controller {
    /// A GSTA controller for the nominal `model` (not the plant: see
    /// [`Gsta::new`]).
    pub fn gsta(params: GstaParams, model: &VehicleModel) -> Result<Self, AutopilotError> {
        Ok(Self::Gsta(Box::new(Gsta::new(params, model)?)))
    }

    /// A PI + sliding-mode controller for the nominal `model` (not the
    /// plant: see [`PiSlidingMode::new`]).
    pub fn pi_sliding_mode(
        params: PiSlidingModeParams,
        model: &VehicleModel,
    ) -> Result<Self, AutopilotError> {
        Ok(Self::PiSlidingMode(Box::new(PiSlidingMode::new(
            params, model,
        )?)))
    }

    /// One control step; see [`Gsta::update`] and [`PiSlidingMode::update`].
    pub fn update(
        &mut self,
        dt: f64,
        state: &ControlFeedback,
        reference: &ControlReference,
    ) -> Result<Vector4<f64>, AutopilotError> {
        match self {
            Self::Gsta(c) => c.update(dt, state, reference),
            Self::PiSlidingMode(c) => c.update(dt, state, reference),
        }
    }

    /// Reports the force actually applied (anti-windup; ignored by the PI,
    /// which conditions on its own saturation).
    pub fn report_applied(&mut self, tau_applied: &Vector4<f64>) {
        if let Self::Gsta(c) = self {
            c.report_applied(tau_applied);
        }
    }

    /// Replaces the controller's output limits (N, N, N, N·m); see
    /// [`Gsta::set_tau_max`] and [`PiSlidingMode::set_tau_max`].
    pub fn set_tau_max(&mut self, tau_max: &Vector4<f64>) -> Result<(), AutopilotError> {
        match self {
            Self::Gsta(c) => c.set_tau_max(tau_max),
            Self::PiSlidingMode(c) => c.set_tau_max(tau_max),
        }
    }

    /// Clears integral states.
    pub fn reset(&mut self) {
        match self {
            Self::Gsta(c) => c.reset(),
            Self::PiSlidingMode(c) => c.reset(),
        }
    }
}
