//! Shared by the physics tests: the App. A model written out by hand (not
//! through the URDF loader) and an RK4 integration of Eq. (1)–(2).
#![allow(dead_code, missing_docs)]

pub const M: [f64; 4] = [144.0, 162.0, 450.0, 18.2];
pub const D_LIN: [f64; 4] = [250.0, 200.0, 175.0, 15.0];
pub const D_QUAD: [f64; 4] = [350.0, 350.0, 400.0, 75.0];
pub const G_HEAVE: f64 = -0.91;

/// State `[x, y, z, ψ, u, v, w, r]`.
pub type State = [f64; 8];

/// Eq. (1)–(2) for the Argus of App. A with thrust `tau` and an extra force `tau_env`.
pub fn rhs(s: &State, tau: &[f64; 4], tau_env: &[f64; 4]) -> State {
    let (psi, u, v, w, r) = (s[3], s[4], s[5], s[6], s[7]);
    // C(ν)ν with the derived sign (model.rs): [−m22 v r, m11 u r, 0, (m22 − m11) u v].
    let c_nu = [-M[1] * v * r, M[0] * u * r, 0.0, (M[1] - M[0]) * u * v];
    let nu = [u, v, w, r];
    let g = [0.0, 0.0, G_HEAVE, 0.0];
    let mut a = [0.0; 4];
    for i in 0..4 {
        let d = (D_LIN[i] + D_QUAD[i] * nu[i].abs()) * nu[i];
        a[i] = (tau[i] + tau_env[i] - c_nu[i] - d - g[i]) / M[i];
    }
    let (sn, c) = psi.sin_cos();
    [c * u - sn * v, sn * u + c * v, w, r, a[0], a[1], a[2], a[3]]
}

pub fn rk4(s: &State, tau: &[f64; 4], tau_env: &[f64; 4], dt: f64) -> State {
    let add = |a: &State, k: &State, h: f64| {
        let mut o = *a;
        for i in 0..8 {
            o[i] += h * k[i];
        }
        o
    };
    let k1 = rhs(s, tau, tau_env);
    let k2 = rhs(&add(s, &k1, dt / 2.0), tau, tau_env);
    let k3 = rhs(&add(s, &k2, dt / 2.0), tau, tau_env);
    let k4 = rhs(&add(s, &k3, dt), tau, tau_env);
    let mut o = *s;
    for i in 0..8 {
        o[i] += dt / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
    }
    o
}

/// The one angle wrap, to `(−π, π]`.
pub use seaband_autopilot::wrap_angle as wrap;
