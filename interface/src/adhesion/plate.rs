//! The rigid infinite plate (2.18): closed forms, truncated forms, the
//! equilibrium gap, the work of adhesion and the largest attraction.
//!
//! Frame: the plate is the half space below z = 0 with outward normal e_z; the
//! target point sits at height `a > 0` above it. Then (2.15) gives a stress
//! with a single component,
//!
//! sigma_zz = -2 pi a beta_k beta_l \int_a^inf psi(s) s ds = -2 pi a beta_k beta_l G(a)
//!          = -(pi eps beta_k beta_l a^3 / 45) [(s0/a)^12 - 15 (s0/a)^6]      (2.18),
//!
//! as printed (checked against direct quadrature of (2.15) in the tests). A
//! target facing the plate (n_k = -e_z) feels t = sigma . n_k = -sigma_zz e_z:
//! the *normal traction* p(a) = -sigma_zz used below is positive when it
//! pushes the target away (repulsion, a < a0) and negative when it pulls.

use super::lj::LjParams;
use std::f64::consts::PI;

/// sigma_zz of the plate law (2.18), untruncated, Pa. `a_m` > 0 is the height
/// of the point above the plate, m.
pub fn plate_stress_zz(law: &LjParams, a_m: f64) -> f64 {
    let q6 = (law.sigma_m / a_m).powi(6);
    -(PI * law.epsilon_j * law.beta_product() * a_m.powi(3) / 45.0) * (q6 * q6 - 15.0 * q6)
}

/// sigma_zz of the plate law truncated at the cutoff r_c, Pa: only plate
/// points within r_c of the target interact (a disc of radius
/// sqrt(r_c^2 - a^2)), so
/// sigma_zz = -2 pi a beta_k beta_l [G(a) - G(r_c)] for a < r_c, 0 beyond.
pub fn plate_stress_zz_truncated(law: &LjParams, a_m: f64) -> f64 {
    -2.0 * PI * a_m * law.beta_product() * law.g_truncated(a_m)
}

/// Normal traction p(a) = -sigma_zz on a target facing the plate, untruncated,
/// Pa; positive = repulsive.
pub fn plate_normal_traction(law: &LjParams, a_m: f64) -> f64 {
    -plate_stress_zz(law, a_m)
}

/// Normal traction of the truncated plate law, Pa; positive = repulsive.
pub fn plate_normal_traction_truncated(law: &LjParams, a_m: f64) -> f64 {
    -plate_stress_zz_truncated(law, a_m)
}

/// Gap stiffness of the truncated plate law, dp_c/da, Pa/m:
/// p_c = 2 pi a beta_k beta_l [G(a) - G(r_c)] and dG/da = -a psi(a) give
/// dp_c/da = 2 pi beta_k beta_l [G(a) - G(r_c) - a^2 psi(a)] below the
/// cutoff, 0 beyond (negative: the traction falls as the gap grows near
/// the wall; about -8.5e19 Pa/m at the equilibrium gap for water–copper).
pub fn plate_gap_stiffness_truncated(law: &LjParams, a_m: f64) -> f64 {
    if a_m >= law.cutoff_m {
        return 0.0;
    }
    2.0 * PI * law.beta_product() * (law.g_truncated(a_m) - a_m * a_m * law.psi(a_m))
}

/// Curvature of the truncated plate law, d²p_c/da², Pa/m²: the derivative
/// of [`plate_gap_stiffness_truncated`], with dG/da = -a psi(a),
/// -2 pi beta_k beta_l a [3 psi(a) + a psi'(a)], which the closed form of
/// psi (2.12) turns into 2 pi beta_k beta_l a phi(a), phi the pair
/// potential (2.6); 0 beyond the cutoff (about 4e30 Pa/m² at 0.2 nm for
/// water–copper: the stiffness changes by a twentieth over a picometre).
pub fn plate_gap_curvature_truncated(law: &LjParams, a_m: f64) -> f64 {
    if a_m >= law.cutoff_m {
        return 0.0;
    }
    2.0 * PI * law.beta_product() * a_m * law.phi(a_m)
}

/// Equilibrium gap of the plate law, where p(a) = 0: a0 = sigma_0 15^(-1/6), m
/// (0.1943 nm for sigma_0 = 0.305 nm).
pub fn equilibrium_gap(law: &LjParams) -> f64 {
    law.sigma_m * 15f64.powf(-1.0 / 6.0)
}

/// Equilibrium gap of the truncated plate law, m: the root of G(a) = G(r_c)
/// (Newton from a0; a few 1e-5 above a0 for r_c = 5 sigma_0).
pub fn equilibrium_gap_truncated(law: &LjParams) -> f64 {
    let a0 = equilibrium_gap(law);
    if !law.cutoff_m.is_finite() {
        return a0;
    }
    // In reduced units x = a / sigma_0: solve x^-10/90 - x^-4/6 = G(r_c).
    let target = super::lj::g_reduced(law.cutoff_m / law.sigma_m);
    let mut x = a0 / law.sigma_m;
    for _ in 0..50 {
        let f = super::lj::g_reduced(x) - target;
        let df = -x.powi(-11) / 9.0 + (2.0 / 3.0) * x.powi(-5);
        let dx = f / df;
        x -= dx;
        if dx.abs() < 1e-15 * x {
            break;
        }
    }
    x * law.sigma_m
}

/// Work of adhesion of the plate law per unit area, J/m^2: the work to pull a
/// flat target from the equilibrium gap to infinity,
/// W = -\int_{a0}^inf p(a) da = pi eps beta_k beta_l s0^6 / (8 a0^2)
///   = (pi / 8) 15^(1/3) eps beta_k beta_l sigma_0^4
/// (0.200 J/m^2 for water–copper).
pub fn work_of_adhesion(law: &LjParams) -> f64 {
    PI / 8.0 * 15f64.cbrt() * law.epsilon_j * law.beta_product() * law.sigma_m.powi(4)
}

/// Work of adhesion of the truncated plate law, J/m^2:
/// W_c = -\int_{a0c}^{r_c} p_c(a) da with p_c = 2 pi a beta_k beta_l [G(a) - G(r_c)]
/// and a0c = [`equilibrium_gap_truncated`], in closed form from
/// \int a G(a) da = eps [s0^6 a^-2 / 12 - s0^12 a^-8 / 720].
pub fn work_of_adhesion_truncated(law: &LjParams) -> f64 {
    if !law.cutoff_m.is_finite() {
        return work_of_adhesion(law);
    }
    -plate_energy_truncated(law, equilibrium_gap_truncated(law))
}

/// Interaction energy per unit area of a flat target at gap `a_m` above the
/// plate under the truncated law, J/m^2: Phi(a) = \int_a^{r_c} p_c(s) ds
/// (zero at and beyond the cutoff; Phi(a0c) = -W_c at the equilibrium gap),
/// in closed form from \int a G(a) da = eps [s0^6 a^-2 / 12 - s0^12 a^-8 / 720].
/// The force per area on the target, away from the plate, is -dPhi/da = p_c(a).
pub fn plate_energy_truncated(law: &LjParams, a_m: f64) -> f64 {
    let rc = law.cutoff_m;
    if a_m >= rc {
        return 0.0;
    }
    let s = law.sigma_m;
    let prim = |a: f64| law.epsilon_j * (s.powi(6) / (12.0 * a * a) - s.powi(12) / (720.0 * a.powi(8)));
    if !rc.is_finite() {
        return -2.0 * PI * law.beta_product() * prim(a_m);
    }
    let gc = law.g(rc);
    let prim_c = |a: f64| prim(a) - gc * a * a / 2.0;
    2.0 * PI * law.beta_product() * (prim_c(rc) - prim_c(a_m))
}

/// The law's largest attractive plate traction, Pa (a positive number): the
/// magnitude of min p(a), reached at a = sigma_0 5^(-1/6),
/// |p|_max = (2 sqrt(5) / 9) pi eps beta_k beta_l sigma_0^3 (1.058 GPa for water–copper).
/// Tests use it as the normalising traction scale.
pub fn max_attractive_traction(law: &LjParams) -> f64 {
    2.0 * 5f64.sqrt() / 9.0 * PI * law.traction_scale()
}

/// The gap of largest attraction, sigma_0 5^(-1/6), m.
pub fn max_attraction_gap(law: &LjParams) -> f64 {
    law.sigma_m * 5f64.powf(-1.0 / 6.0)
}
