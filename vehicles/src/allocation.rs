//! Thrust allocation `f = Bᵀ(BBᵀ)⁻¹τ` (App. A).
//!
//! `B ∈ ℝ^{4×m}` is the thrust allocation matrix of [`VehicleModel::allocation_matrix`];
//! `τ = [X, Y, Z, N]` (N, N·m) the generalised force, `f ∈ ℝ^m` the thruster
//! forces (N). The Moore–Penrose right inverse `B⁺ = Bᵀ(BBᵀ)⁻¹` gives the
//! least-norm `f` with `B f = τ`; it is computed once, in [`Allocator::new`].
//! Saturation and rate limit are applied afterwards by
//! [`crate::ThrusterLimiter`].

use alloc::format;
use nalgebra::{DMatrix, DVector, Vector4};

use crate::{VehicleError, VehicleModel};

/// Precomputed least-norm allocation for one vehicle.
#[derive(Debug, Clone, PartialEq)]
pub struct Allocator {
    b: DMatrix<f64>,
    b_pinv: DMatrix<f64>,
}

impl Allocator {
    /// Builds `B` and `B⁺ = Bᵀ(BBᵀ)⁻¹` for `model`.
    ///
    /// # Errors
    /// [`VehicleError::Allocation`] if the vehicle has no thrusters or `BBᵀ` is
    /// singular (some DOF of `[X, Y, Z, N]` cannot be produced).
    pub fn new(model: &VehicleModel) -> Result<Self, VehicleError> {
        let b = model.allocation_matrix();
        if b.ncols() == 0 {
            return Err(VehicleError::Allocation {
                vehicle: model.name.clone(),
                reason: "the vehicle has no thrusters".into(),
            });
        }
        let bbt = &b * b.transpose();
        // Reject a rank-deficient B (with a relative tolerance on the pivots).
        let scale = bbt.diagonal().max().max(f64::MIN_POSITIVE);
        let svd = bbt.clone().svd(false, false);
        let min_sv = svd.singular_values.min();
        if min_sv.is_nan() || min_sv <= 1e-9 * scale {
            return Err(VehicleError::Allocation {
                vehicle: model.name.clone(),
                reason: format!(
                    "B Bᵀ is singular (smallest singular value {min_sv:e}): the thrusters cannot \
                     produce every one of surge, sway, heave and yaw"
                ),
            });
        }
        let inv = bbt.try_inverse().ok_or_else(|| VehicleError::Allocation {
            vehicle: model.name.clone(),
            reason: "B Bᵀ is not invertible".into(),
        })?;
        let b_pinv = b.transpose() * inv;
        Ok(Self { b, b_pinv })
    }

    /// Number of thrusters `m`.
    pub fn thruster_count(&self) -> usize {
        self.b.ncols()
    }

    /// The allocation matrix `B` (4 × m).
    pub fn matrix(&self) -> &DMatrix<f64> {
        &self.b
    }

    /// The right inverse `Bᵀ(BBᵀ)⁻¹` (m × 4).
    pub fn pseudo_inverse(&self) -> &DMatrix<f64> {
        &self.b_pinv
    }

    /// Thruster forces `f = Bᵀ(BBᵀ)⁻¹τ` (N) for a generalised force `tau` (N, N·m).
    ///
    /// Non-finite entries of `tau` are treated as zero, so no NaN leaves.
    pub fn allocate(&self, tau: &Vector4<f64>) -> DVector<f64> {
        let clean = tau.map(|x| if x.is_finite() { x } else { 0.0 });
        &self.b_pinv * clean
    }

    /// Generalised force `τ = B f` (N, N·m) produced by thruster forces `f` (N).
    ///
    /// Entries beyond the thruster count are ignored, missing or non-finite
    /// ones count as 0 N.
    pub fn generalized_force(&self, f: &DVector<f64>) -> Vector4<f64> {
        let mut t = Vector4::zeros();
        for (j, col) in self.b.column_iter().enumerate() {
            let fj = f.get(j).copied().filter(|x| x.is_finite()).unwrap_or(0.0);
            for i in 0..4 {
                t[i] += col[i] * fj;
            }
        }
        t
    }
}
