//! The 4-DOF maneuvering model of paper Sec. 2, Eq. (1)–(2), and App. A.
//!
//! ```text
//! η̇ = J(ψ) ν
//! M ν̇ + C(ν) ν + D(ν) ν + g = τ + τ_wave + τ_current          (1)
//! ```
//!
//! with `η = [x, y, z, ψ]` in the world NED frame and `ν = [u, v, w, r]` in
//! the body FRD frame. Roll and pitch are neglected (passively stabilised).

use alloc::{string::String, vec::Vec};
use nalgebra::{DMatrix, Matrix4, Vector3, Vector4};

use crate::thruster::Thruster;

/// The 4-DOF Coriolis–centripetal matrix built from the diagonal of a mass
/// matrix `m` (see [`VehicleModel::coriolis`] for the form and the sign).
pub fn coriolis_from_mass(m: &Matrix4<f64>, nu: &Vector4f) -> Matrix4<f64> {
    let (m11, m22) = (m[(0, 0)], m[(1, 1)]);
    let (u, v) = (nu[0], nu[1]);
    let mut c = Matrix4::zeros();
    c[(0, 3)] = -m22 * v;
    c[(1, 3)] = m11 * u;
    c[(3, 0)] = m22 * v;
    c[(3, 1)] = -m11 * u;
    c
}

/// Generalised 4-DOF vector `[u, v, w, r]` (or `[X, Y, Z, N]` for forces).
pub type Vector4f = Vector4<f64>;

/// Which added mass builds the added-mass Coriolis–centripetal term `C_A(ν)`
/// (Fossen 2021, Eq. 6.43; App. A's `C(ν)` is `C_RB + C_A`).
///
/// In Fossen's model `C_A` is built from the same `M_A` that adds inertia, and
/// that is the default. gz-sim's Hydrodynamics system can switch the two terms
/// off separately (`<disable_added_mass>`, `<disable_coriolis>`); this enum
/// carries what remains, so the model applies exactly the terms the file asks
/// for (see `vehicles/README.md`, "gz-sim flags").
#[derive(Debug, Clone, PartialEq, Default)]
pub enum AddedMassCoriolis {
    /// `C_A(ν)` from [`VehicleModel::m_a`] (Fossen; the default).
    #[default]
    FromAddedMass,
    /// No `C_A(ν)` (gz-sim `<disable_coriolis>true`). The rigid-body
    /// `C_RB(ν)` stays: gz-sim's flag only removes the plugin's added-mass term.
    Off,
    /// `C_A(ν)` from this added-mass matrix (kg, kg·m², order `[u, v, w, r]`)
    /// while `m_a` adds no inertia: gz-sim `<disable_added_mass>true` alone
    /// removes `−M_A ν̇` but keeps the Coriolis term built from the same
    /// coefficients.
    FromMatrix(Matrix4<f64>),
}

/// Collision geometry of the vehicle, in the body FRD frame.
#[derive(Debug, Clone, PartialEq)]
pub enum CollisionShape {
    /// Box with full side lengths `size` (m), centred at `origin` (m, FRD).
    Box {
        /// Full side lengths along body x, y, z (m).
        size: Vector3<f64>,
        /// Centre of the box in the body frame (m, FRD).
        origin: Vector3<f64>,
    },
    /// Sphere of `radius` (m) centred at `origin` (m, FRD).
    Sphere {
        /// Radius (m).
        radius: f64,
        /// Centre in the body frame (m, FRD).
        origin: Vector3<f64>,
    },
    /// Cylinder of `radius` and `length` (m) about the body z axis.
    Cylinder {
        /// Radius (m).
        radius: f64,
        /// Length along body z (m).
        length: f64,
        /// Centre in the body frame (m, FRD).
        origin: Vector3<f64>,
    },
}

/// A vehicle's maneuvering model (paper Sec. 2 and App. A).
///
/// All matrices are in the order `[u, v, w, r]` (surge, sway, heave, yaw).
/// Damping coefficients are stored **positive** (the paper's `D(ν)` of App. A);
/// the loaders convert Fossen/SNAME negative coefficients once.
#[derive(Debug, Clone, PartialEq)]
pub struct VehicleModel {
    /// Vehicle name (URDF `<robot name>`, SDF `<model name>`).
    pub name: String,
    /// Rigid-body mass matrix `M_RB` (kg, kg·m²). Diagonal for the paper's vehicles.
    pub m_rb: Matrix4<f64>,
    /// Added-mass matrix `M_A` (kg, kg·m²), positive semi-definite: the inertia
    /// the water adds (zero when a gz-sim file sets `<disable_added_mass>`).
    pub m_a: Matrix4<f64>,
    /// Where the added-mass Coriolis term `C_A(ν)` comes from (normally `m_a`).
    pub added_mass_coriolis: AddedMassCoriolis,
    /// Linear damping `[X_u, Y_v, Z_w, N_r]` (N·s/m, N·m·s/rad), positive.
    pub d_linear: Vector4f,
    /// Quadratic damping `[X_|u|u, Y_|v|v, Z_|w|w, N_|r|r]` (N·s²/m², N·m·s²/rad²), positive.
    pub d_quadratic: Vector4f,
    /// Weight `W = m g` (N).
    pub weight_n: f64,
    /// Buoyancy `B = ρ g ∇` (N).
    pub buoyancy_n: f64,
    /// Thrusters in the body frame.
    pub thrusters: Vec<Thruster>,
    /// Collision geometry (body frame). May be empty (then a default box is used by the simulator).
    pub collision: Vec<CollisionShape>,
}

impl VehicleModel {
    /// Rigid-body mass `m` (kg): the `(0, 0)` entry of `M_RB`.
    pub fn mass_kg(&self) -> f64 {
        self.m_rb[(0, 0)]
    }

    /// Rigid-body yaw inertia `I_z` (kg·m²): the `(3, 3)` entry of `M_RB`.
    pub fn yaw_inertia(&self) -> f64 {
        self.m_rb[(3, 3)]
    }

    /// System inertia matrix `M = M_RB + M_A` (App. A).
    pub fn mass_matrix(&self) -> Matrix4<f64> {
        self.m_rb + self.m_a
    }

    /// Coriolis and centripetal matrix `C(ν)` built from `M` (App. A; Fossen 2021, Ch. 6).
    ///
    /// For the 4-DOF model with diagonal `M = diag(m11, m22, m33, m44)`:
    ///
    /// ```text
    ///        ⎡  0      0     0   −m22 v ⎤
    /// C(ν) = ⎢  0      0     0    m11 u ⎥
    ///        ⎢  0      0     0     0    ⎥
    ///        ⎣ m22 v −m11 u  0     0    ⎦
    /// ```
    ///
    /// App. A prints this matrix with the opposite overall sign (`+162 v` in
    /// row 1). Both forms are skew-symmetric, so neither adds energy, but only
    /// the form above is the one derived from the kinetic energy (Fossen 2021,
    /// Thm. 6.2): for a body without added mass or damping it reproduces
    /// `m (ν̇ + ω × ν) = τ`, so a spinning body translates in a straight line
    /// in the world frame, whereas the printed sign curves it at twice the yaw
    /// rate. We take the physically derived sign and treat the printed one as
    /// a typesetting sign slip; the test `spinning_body_moves_straight` pins it.
    /// Off-diagonal entries of `M` (if any) are ignored here.
    ///
    /// With [`AddedMassCoriolis::Off`] or [`AddedMassCoriolis::FromMatrix`]
    /// this is `C_RB(ν) + C_A(ν)` with the `C_A` that variant names.
    pub fn coriolis(&self, nu: &Vector4f) -> Matrix4<f64> {
        match self.added_mass_coriolis {
            // One matrix from M = M_RB + M_A, exactly as before the variants
            // existed (bit-identical results for every model without flags).
            AddedMassCoriolis::FromAddedMass => coriolis_from_mass(&self.mass_matrix(), nu),
            _ => self.coriolis_rigid_body(nu) + self.coriolis_added_mass(nu),
        }
    }

    /// Rigid-body part `C_RB(ν)` of [`Self::coriolis`], built from `M_RB` alone.
    pub fn coriolis_rigid_body(&self, nu: &Vector4f) -> Matrix4<f64> {
        coriolis_from_mass(&self.m_rb, nu)
    }

    /// Added-mass part `C_A(ν)` of [`Self::coriolis`], built from `M_A` alone
    /// (`C = C_RB + C_A`, since `C` is linear in the mass entries), or as
    /// [`Self::added_mass_coriolis`] says.
    pub fn coriolis_added_mass(&self, nu: &Vector4f) -> Matrix4<f64> {
        match &self.added_mass_coriolis {
            AddedMassCoriolis::FromAddedMass => coriolis_from_mass(&self.m_a, nu),
            AddedMassCoriolis::Off => Matrix4::zeros(),
            AddedMassCoriolis::FromMatrix(m) => coriolis_from_mass(m, nu),
        }
    }

    /// Damping matrix `D(ν) = diag(d_lin + d_quad ∘ |ν|)` (App. A).
    pub fn damping(&self, nu: &Vector4f) -> Matrix4<f64> {
        let d = self.d_linear + self.d_quadratic.component_mul(&nu.abs());
        Matrix4::from_diagonal(&d)
    }

    /// Restoring force `g = [0, 0, B − W, 0]` (Eq. (1)); for the Argus `[0, 0, −0.91, 0]`.
    ///
    /// With `z` positive down, `B < W` gives a negative entry, and moving `g`
    /// to the right-hand side of Eq. (1) gives a positive (downward) heave
    /// acceleration: the vehicle sinks.
    pub fn restoring(&self) -> Vector4f {
        Vector4f::new(0.0, 0.0, self.buoyancy_n - self.weight_n, 0.0)
    }

    /// Body acceleration `ν̇ = M⁻¹(τ − C(ν)ν − D(ν)ν − g)` for a total
    /// generalised force `tau` (control + environment), Eq. (1).
    ///
    /// Returns zero acceleration if `M` is singular (it never is for a model
    /// that passed validation).
    pub fn acceleration(&self, nu: &Vector4f, tau: &Vector4f) -> Vector4f {
        let rhs = tau - self.coriolis(nu) * nu - self.damping(nu) * nu - self.restoring();
        self.mass_matrix()
            .lu()
            .solve(&rhs)
            .unwrap_or_else(Vector4f::zeros)
    }

    /// Kinetic energy `½ νᵀ M ν` (J), including added mass.
    pub fn kinetic_energy(&self, nu: &Vector4f) -> f64 {
        0.5 * nu.dot(&(self.mass_matrix() * nu))
    }

    /// Thrust allocation matrix `B ∈ ℝ^{4×m}` (App. A): column `i` is the
    /// generalised force `[X, Y, Z, N]` of a unit force of thruster `i`.
    ///
    /// `X, Y, Z` are the thruster's direction; `N = (r × d)_z = r_x d_y − r_y d_x`.
    pub fn allocation_matrix(&self) -> DMatrix<f64> {
        let mut b = DMatrix::zeros(4, self.thrusters.len());
        for (i, t) in self.thrusters.iter().enumerate() {
            let col = t.generalized_force_per_newton();
            b.set_column(i, &col);
        }
        b
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use alloc::vec;

    fn body(m: f64, iz: f64) -> VehicleModel {
        VehicleModel {
            name: "test".into(),
            m_rb: Matrix4::from_diagonal(&Vector4::new(m, m, m, iz)),
            m_a: Matrix4::zeros(),
            added_mass_coriolis: AddedMassCoriolis::FromAddedMass,
            d_linear: Vector4::zeros(),
            d_quadratic: Vector4::zeros(),
            weight_n: 0.0,
            buoyancy_n: 0.0,
            thrusters: vec![],
            collision: vec![],
        }
    }

    fn argus_like() -> VehicleModel {
        let mut v = body(90.0, 13.0);
        v.m_a = Matrix4::from_diagonal(&Vector4::new(54.0, 72.0, 360.0, 5.2));
        v.d_linear = Vector4::new(250.0, 200.0, 175.0, 15.0);
        v.d_quadratic = Vector4::new(350.0, 350.0, 400.0, 75.0);
        v
    }

    /// A spinning body without added mass and damping translates in a straight
    /// line at constant speed in the world frame (the derived Coriolis sign).
    #[test]
    fn spinning_body_moves_straight() {
        let model = body(10.0, 1.0);
        // η = [x, y, ψ], ν = [u, v, r]; RK4 of η̇ = J(ψ)ν, ν̇ = M⁻¹(−C(ν)ν).
        let f = |s: &[f64; 6]| -> [f64; 6] {
            let nu = Vector4::new(s[3], s[4], 0.0, s[5]);
            let a = model.acceleration(&nu, &Vector4::zeros());
            let (c, sn) = (s[2].cos(), s[2].sin());
            [
                c * s[3] - sn * s[4],
                sn * s[3] + c * s[4],
                s[5],
                a[0],
                a[1],
                a[3],
            ]
        };
        let mut s = [0.0, 0.0, 0.0, 1.0, 0.0, 0.5];
        let dt = 1e-3;
        let add = |a: &[f64; 6], b: &[f64; 6], h: f64| -> [f64; 6] {
            let mut o = *a;
            for i in 0..6 {
                o[i] += h * b[i];
            }
            o
        };
        for _ in 0..20_000 {
            let k1 = f(&s);
            let k2 = f(&add(&s, &k1, dt / 2.0));
            let k3 = f(&add(&s, &k2, dt / 2.0));
            let k4 = f(&add(&s, &k3, dt));
            for i in 0..6 {
                s[i] += dt / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
            }
        }
        // 20 s at 1 m/s north: (20, 0), while the body has turned 10 rad.
        assert!((s[0] - 20.0).abs() < 1e-6, "x = {}", s[0]);
        assert!(s[1].abs() < 1e-6, "y = {}", s[1]);
        assert!((s[2] - 10.0).abs() < 1e-9);
    }

    #[test]
    fn coriolis_is_skew_symmetric_and_does_no_work() {
        let m = argus_like();
        for nu in [
            Vector4::new(0.3, -0.2, 0.1, 0.4),
            Vector4::new(-1.0, 0.7, -0.3, -0.9),
        ] {
            let c = m.coriolis(&nu);
            assert_eq!(c, -c.transpose());
            assert!(nu.dot(&(c * nu)).abs() < 1e-12);
            // App. A: C(ν) entries built from M = diag(144, 162, 450, 18.2).
            assert!((c[(0, 3)] + 162.0 * nu[1]).abs() < 1e-12);
            assert!((c[(1, 3)] - 144.0 * nu[0]).abs() < 1e-12);
            // C = C_RB + C_A.
            let sum = m.coriolis_rigid_body(&nu) + m.coriolis_added_mass(&nu);
            assert!((sum - c).abs().max() < 1e-12);
        }
    }

    /// Every source of `C_A` keeps `C` skew-symmetric (no work), and the
    /// variants select exactly the terms they name.
    #[test]
    fn added_mass_coriolis_variants() {
        assert_eq!(
            AddedMassCoriolis::default(),
            AddedMassCoriolis::FromAddedMass
        );
        let base = argus_like();
        let nu = Vector4::new(0.3, -0.2, 0.1, 0.4);
        let other = Matrix4::from_diagonal(&Vector4::new(10.0, 20.0, 30.0, 1.0));
        for source in [
            AddedMassCoriolis::FromAddedMass,
            AddedMassCoriolis::Off,
            AddedMassCoriolis::FromMatrix(other),
        ] {
            let m = VehicleModel {
                added_mass_coriolis: source.clone(),
                ..base.clone()
            };
            let c = m.coriolis(&nu);
            assert!((c + c.transpose()).abs().max() < 1e-12, "{source:?}");
            assert!(nu.dot(&(c * nu)).abs() < 1e-12, "{source:?}");
            let c_a = match source {
                AddedMassCoriolis::FromAddedMass => coriolis_from_mass(&m.m_a, &nu),
                AddedMassCoriolis::Off => Matrix4::zeros(),
                AddedMassCoriolis::FromMatrix(ref a) => coriolis_from_mass(a, &nu),
            };
            assert_eq!(m.coriolis_added_mass(&nu), c_a);
            assert!((c - (m.coriolis_rigid_body(&nu) + c_a)).abs().max() < 1e-12);
        }
    }

    #[test]
    fn damping_and_restoring_match_appendix_a() {
        let m = argus_like();
        let d = m.damping(&Vector4::new(-0.5, 0.2, 1.0, -2.0));
        assert_eq!(d[(0, 0)], 250.0 + 175.0);
        assert_eq!(d[(1, 1)], 200.0 + 70.0);
        assert_eq!(d[(2, 2)], 575.0);
        assert_eq!(d[(3, 3)], 15.0 + 150.0);
        let mut m = m;
        m.weight_n = 100.0;
        m.buoyancy_n = 99.09;
        assert!((m.restoring()[2] + 0.91).abs() < 1e-12);
        // Heavier than water: sinks (positive heave acceleration, z down).
        assert!(m.acceleration(&Vector4::zeros(), &Vector4::zeros())[2] > 0.0);
    }
}
