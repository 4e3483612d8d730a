//! Reference integrals: (2.11) and (2.15) integrated numerically from their
//! definitions, with no closed form involved. The tests and the probe check
//! the closed forms against these.
//!
//! Lengths are reduced by sigma_0 inside; the adaptive Gauss–Kronrod rule is
//! driven to ~1e-14 relative.

use super::lj::{psi_reduced, LjParams};
use super::quadrature::{integrate, integrate_to_infinity};
use fem::Vec3;
use std::f64::consts::PI;

/// A 3x3 stress tensor, Pa: `s[(i, j)]` = sigma_ij, with t = sigma n,
/// t_i = sum_j sigma_ij n_j.
pub type Tensor = fem::Mat3;

const REL_TOL: f64 = 1e-14;
const ABS_TOL: f64 = 1e-17;
/// Absolute tolerance of the components that vanish by symmetry, relative to
/// the largest diagonal one (their integrands are rounding noise).
const OFF_DIAGONAL_TOL: f64 = 1e-12;

/// psi(s) from its definition (2.11), s^-3 \int_s^inf phi(r) r^2 dr, by
/// adaptive quadrature, J.
pub fn psi_by_quadrature(law: &LjParams, s_m: f64) -> f64 {
    let x = s_m / law.sigma_m;
    let phi = |r: f64| {
        let q6 = r.powi(-6);
        (q6 * q6 - 2.0 * q6) * r * r
    };
    let i = integrate_to_infinity(phi, x, x, REL_TOL, ABS_TOL * x.powi(-3));
    law.epsilon_j * i.value / (x * x * x)
}

/// G(s) = \int_s^inf psi(t) t dt by adaptive quadrature of (2.12), J m^2.
pub fn g_by_quadrature(law: &LjParams, s_m: f64) -> f64 {
    let x = s_m / law.sigma_m;
    let i = integrate_to_infinity(|t| psi_reduced(t) * t, x, x, REL_TOL, ABS_TOL * x.powi(-4));
    law.epsilon_j * law.sigma_m * law.sigma_m * i.value
}

/// Trapezoidal rule in the azimuth with 8 points: the azimuthal dependence of
/// every component of n_l (x) s is a trigonometric polynomial of degree <= 2,
/// which this integrates exactly.
const N_AZIMUTH: usize = 8;

fn adapt_tensor(f: impl Fn(f64) -> Tensor, lo: f64, hi: Option<f64>, length: f64, splits: &[f64]) -> Tensor {
    let component = |i: usize, j: usize, abs_tol: f64| {
        let fij = |x: f64| f(x)[(i, j)];
        match hi {
            Some(hi) => integrate(fij, lo, hi, splits, REL_TOL, abs_tol).value,
            None => integrate_to_infinity(fij, lo, length, REL_TOL, abs_tol).value,
        }
    };
    let mut out = Tensor::zeros();
    // Diagonal first (relative accuracy), then the off-diagonal components,
    // which vanish by symmetry, to an absolute tolerance on that scale.
    for i in 0..3 {
        out[(i, i)] = component(i, i, ABS_TOL);
    }
    let scale = (0..3).map(|i| out[(i, i)].abs()).fold(0.0, f64::max);
    for i in 0..3 {
        for j in 0..3 {
            if i != j {
                out[(i, j)] = component(i, j, (OFF_DIAGONAL_TOL * scale).max(ABS_TOL));
            }
        }
    }
    out
}

/// k n (x) s.
fn outer(n: Vec3, s: Vec3, k: f64) -> Tensor {
    n * s.transpose() * k
}

/// The plate stress (2.15) by direct quadrature over the plane z = 0 (normal
/// e_z) for a point at height `a_m`, all nine components, Pa. Uses the law's
/// cutoff (psi truncated beyond r_c).
pub fn plate_stress_by_quadrature(law: &LjParams, a_m: f64) -> Tensor {
    let a = a_m / law.sigma_m;
    let rc = law.cutoff_m / law.sigma_m;
    // Integrand of the radial integral: azimuthal sum of n (x) s psi rho.
    let f = |rho: f64| {
        let mut acc = Tensor::zeros();
        let s_len = (rho * rho + a * a).sqrt();
        if s_len >= rc {
            return acc;
        }
        let psi = psi_reduced(s_len);
        for k in 0..N_AZIMUTH {
            let phi = 2.0 * PI * k as f64 / N_AZIMUTH as f64;
            let s = Vec3::new(rho * phi.cos(), rho * phi.sin(), -a);
            acc += outer(Vec3::z(), s, psi * rho * 2.0 * PI / N_AZIMUTH as f64);
        }
        acc
    };
    let t = if rc.is_finite() {
        if a >= rc {
            return Tensor::zeros();
        }
        let rho_c = (rc * rc - a * a).sqrt();
        let splits: Vec<f64> = [0.5, 1.0, 2.0, 4.0].iter().map(|k| k * a).filter(|&x| x < rho_c).collect();
        adapt_tensor(f, 0.0, Some(rho_c), a, &splits)
    } else {
        adapt_tensor(f, 0.0, None, a, &[])
    };
    t * law.traction_scale()
}

/// The sphere stress (2.15) by direct quadrature over the sphere of radius
/// `radius_m` centred at the origin, for the point a e_z (`a_m` > radius),
/// all nine components, Pa. Uses the law's cutoff.
pub fn sphere_stress_by_quadrature(law: &LjParams, a_m: f64, radius_m: f64) -> Tensor {
    let a = a_m / law.sigma_m;
    let r = radius_m / law.sigma_m;
    let rc = law.cutoff_m / law.sigma_m;
    let f = |theta: f64| {
        let mut acc = Tensor::zeros();
        let (st, ct) = theta.sin_cos();
        // |s|^2 = a^2 + R^2 - 2 a R cos(theta), written without cancellation near theta = 0.
        let half = (0.5 * theta).sin();
        let s_len = ((a - r) * (a - r) + 4.0 * a * r * half * half).sqrt();
        if s_len >= rc {
            return acc;
        }
        let w = psi_reduced(s_len) * r * r * st * 2.0 * PI / N_AZIMUTH as f64;
        for k in 0..N_AZIMUTH {
            let phi = 2.0 * PI * k as f64 / N_AZIMUTH as f64;
            let (sp, cp) = phi.sin_cos();
            let n = Vec3::new(st * cp, st * sp, ct);
            let s = n * r - Vec3::new(0.0, 0.0, a);
            acc += outer(n, s, w);
        }
        acc
    };
    // The integrand peaks at theta = 0 with width ~ (a - R) / R: start the
    // subdivision geometrically there; stop at the cutoff if it bites.
    let theta_max = if rc.is_finite() {
        let c = (a * a + r * r - rc * rc) / (2.0 * a * r);
        if c >= 1.0 {
            return Tensor::zeros();
        }
        c.max(-1.0).acos()
    } else {
        PI
    };
    let width = ((a - r) / r).max(1e-6);
    let splits: Vec<f64> = (0..40).map(|k| width * 2f64.powi(k)).take_while(|&x| x < theta_max).collect();
    let t = adapt_tensor(f, 0.0, Some(theta_max), 1.0, &splits);
    t * law.traction_scale()
}
