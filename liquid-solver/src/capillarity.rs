//! Capillarity: the discrete surface energy of the liquid's boundary and its
//! exact gradient, the weak form (3.37) of the surface tension (3.33).
//!
//! Each boundary face f is a bilinear quad `x(xi, eta) = Σ_a N_a(xi, eta) x_a`
//! over `[-1, 1]^2`. Its area is defined as the 2x2 Gauss rule of the area
//! element,
//!
//! ```text
//! A_f = Σ_q |n_q|,      n = x_xi × x_eta,
//! ```
//!
//! (all weights 1), and the surface energy is
//!
//! ```text
//! E = Σ_f A_f [gamma_GL (1 - w_f) + gamma_w w_f],
//! ```
//!
//! with a wetted fraction `w_f` in [0, 1] per face (all 0 for a free drop) and
//! the net wetting tension `gamma_w = gamma_LS - gamma_GS`. The nodal forces are
//! `F_a = -∂E/∂x_a`, differentiated exactly from the same expression:
//!
//! ```text
//! ∂|n|/∂x_a = N_a,xi (x_eta × n̂) + N_a,eta (n̂ × x_xi).
//! ```
//!
//! For a constant tension this is (3.37) with `ς = gamma I_s` integrated by
//! parts, `∫ ∂N_a/∂x : ς ds`, evaluated on the discrete surface. Because `E` is
//! invariant under rigid motions, the forces have zero resultant and zero
//! moment, and a static drop satisfies the discrete Young–Laplace balance
//! `p ∂V/∂x = gamma ∂A/∂x` exactly.

use crate::Vec3;
use fem::quad4::{self, DN_GAUSS};

/// Tangent vectors `x_xi`, `x_eta` of a bilinear quad at Gauss point `q`, m.
#[inline]
pub fn tangents(x: &[Vec3; 4], q: usize) -> (Vec3, Vec3) {
    let [a, b] = quad4::tangents(&DN_GAUSS[q], x);
    (a, b)
}

/// Discrete area `A = Σ_q |x_xi × x_eta|` of a bilinear quad (the 2x2
/// Gauss rule, exact when planar), m².
pub use fem::surface::quad_area;

/// Area of a bilinear quad and its exact gradient `∂A/∂x_a`, m² and m.
pub fn quad_area_gradient(x: &[Vec3; 4]) -> (f64, [Vec3; 4]) {
    let mut area = 0.0;
    let mut grad = [Vec3::zeros(); 4];
    for q in 0..4 {
        let (x_xi, x_eta) = tangents(x, q);
        let n = x_xi.cross(&x_eta);
        let len = n.norm();
        area += len;
        if len > 0.0 {
            let nh = n / len;
            let g_xi = x_eta.cross(&nh); // ∂|n|/∂(x_xi)
            let g_eta = nh.cross(&x_xi); // ∂|n|/∂(x_eta)
            let dn = &DN_GAUSS[q];
            for a in 0..4 {
                grad[a] += g_xi * dn[0][a] + g_eta * dn[1][a];
            }
        }
    }
    (area, grad)
}

/// Surface tension of a face with wetted fraction `w`:
/// `gamma_GL (1 - w) + gamma_w w`, N/m.
#[inline]
pub fn face_tension(gamma_gl_n_per_m: f64, gamma_w_n_per_m: f64, w: f64) -> f64 {
    gamma_gl_n_per_m * (1.0 - w) + gamma_w_n_per_m * w
}

/// How much a surface face wets the solid: its wetted fraction `w` in
/// [0, 1] and the gradient of `w` with respect to the face centroid
/// `c = (1/4) Σ_a x_a`, 1/m (`interface::adhesion::WettingSwitch` of the
/// centroid's gap to the solid). The default is a dry face.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct FaceWetting {
    /// Wetted fraction w_f.
    pub w: f64,
    /// dw_f/dc, 1/m.
    pub dw_dc: Vec3,
}

impl FaceWetting {
    /// The face wetted by this partner or by `other`: the dry fractions
    /// multiply, w = 1 - (1 - w_1)(1 - w_2), and the gradient follows by the
    /// product rule, dw/dc = dw_1/dc (1 - w_2) + dw_2/dc (1 - w_1). Smooth
    /// where max(w_1, w_2) is not; a dry `other` returns `self` (to
    /// round-off in w).
    pub fn or(self, other: FaceWetting) -> FaceWetting {
        FaceWetting {
            w: 1.0 - (1.0 - self.w) * (1.0 - other.w),
            dw_dc: self.dw_dc * (1.0 - other.w) + other.dw_dc * (1.0 - self.w),
        }
    }
}

/// One face's surface energy `A [gamma_GL (1 - w) + gamma_w w]` with the
/// wetted fraction of `wet`, and its exact gradient as nodal forces, J and N:
///
/// `F_a = -gamma(w) ∂A/∂x_a - A (gamma_w - gamma_GL) ∂w/∂x_a`,
/// `∂w/∂x_a = (1/4) dw/dc`.
///
/// The second term pulls a face towards the solid where wetting lowers its
/// energy (gamma_w < gamma_GL) and pushes it away where it raises it; it
/// is what makes the capillary forces conservative when w depends on the gap.
#[inline]
pub fn face_response_wetted(x: &[Vec3; 4], gamma_gl_n_per_m: f64, gamma_w_n_per_m: f64, wet: &FaceWetting) -> (f64, f64, [Vec3; 4]) {
    let gamma = face_tension(gamma_gl_n_per_m, gamma_w_n_per_m, wet.w);
    let (area, energy, mut force) = face_response(x, gamma);
    if wet.dw_dc != Vec3::zeros() {
        let pull = wet.dw_dc * (-0.25 * area * (gamma_w_n_per_m - gamma_gl_n_per_m));
        for f in &mut force {
            *f += pull;
        }
    }
    (area, energy, force)
}

/// One face's surface energy and capillary nodal forces `-gamma ∂A/∂x_a`,
/// J and N.
#[inline]
pub fn face_response(x: &[Vec3; 4], gamma_n_per_m: f64) -> (f64, f64, [Vec3; 4]) {
    let (area, grad) = quad_area_gradient(x);
    (area, gamma_n_per_m * area, grad.map(|g| -gamma_n_per_m * g))
}

#[cfg(test)]
mod tests {
    use super::*;
    use interface::adhesion::{LjParams, WettingSwitch};
    use nalgebra::{Rotation3, Vector3};

    /// A centroid within reach of a sphere and a plate at once (both
    /// fractions strictly between 0 and 1): the union is the product rule,
    /// not the larger fraction, and its gradient is that of the value.
    #[test]
    fn wetting_by_either_partner_is_the_product_of_the_dry_fractions() {
        let switch = WettingSwitch::new(&LjParams::WATER_COPPER);
        let (a0, dry) = (switch.equilibrium_gap_m(), switch.dry_gap_m());
        let (centre, radius) = (Vec3::new(0.0, 0.0, 5.1e-9), 5e-9);
        let of = |c: Vec3| {
            let r = c - centre;
            let (ws, dws) = switch.fraction(r.norm() - radius);
            let (wp, dwp) = switch.fraction(c.z);
            let sphere = FaceWetting {
                w: ws,
                dw_dc: r / r.norm() * dws,
            };
            let plate = FaceWetting {
                w: wp,
                dw_dc: Vec3::z() * dwp,
            };
            (sphere, plate, sphere.or(plate))
        };
        // Beside the sphere's foot: gaps of 0.3 nm to both.
        let c = Vec3::new(2.2e-9, 0.456e-9, 0.3e-9);
        let (sphere, plate, both) = of(c);
        for (name, w) in [("sphere", sphere.w), ("plate", plate.w)] {
            assert!(w > 0.05 && w < 0.95, "{name} fraction {w} at gaps within ({a0:e}, {dry:e})");
        }
        let want = 1.0 - (1.0 - sphere.w) * (1.0 - plate.w);
        assert!((both.w - want).abs() < 1e-15, "{} vs {want}", both.w);
        assert!(both.w > sphere.w.max(plate.w) + 0.01, "the union exceeds the larger fraction");
        let dry = sphere.or(FaceWetting::default());
        assert!((dry.w - sphere.w).abs() < 1e-15 && dry.dw_dc == sphere.dw_dc, "{dry:?}");
        assert_eq!(sphere.or(plate), plate.or(sphere));
        // Central differences of w against dw/dc.
        let h = 1e-13;
        for k in 0..3 {
            let mut e = Vec3::zeros();
            e[k] = h;
            let fd = (of(c + e).2.w - of(c - e).2.w) / (2.0 * h);
            let scale = both.dw_dc.norm();
            assert!(
                (fd - both.dw_dc[k]).abs() < 1e-6 * scale,
                "d w / d c_{k}: {fd:e} vs {:e}",
                both.dw_dc[k]
            );
        }
    }

    fn warped() -> [Vec3; 4] {
        [
            Vec3::new(0.0, 0.0, 0.1),
            Vec3::new(1.1, 0.05, -0.05),
            Vec3::new(0.9, 1.2, 0.2),
            Vec3::new(-0.1, 0.95, 0.0),
        ]
    }

    #[test]
    fn planar_rectangle_area_is_exact() {
        let x = [
            Vec3::new(0.0, 0.0, 0.0),
            Vec3::new(2.0, 0.0, 0.0),
            Vec3::new(2.0, 3.0, 0.0),
            Vec3::new(0.0, 3.0, 0.0),
        ];
        assert!((quad_area(&x) - 6.0).abs() < 1e-14);
        // A planar parallelogram too.
        let x = [
            Vec3::new(0.0, 0.0, 0.0),
            Vec3::new(2.0, 0.0, 0.0),
            Vec3::new(3.0, 3.0, 0.0),
            Vec3::new(1.0, 3.0, 0.0),
        ];
        assert!((quad_area(&x) - 6.0).abs() < 1e-14);
    }

    #[test]
    fn area_gradient_matches_finite_differences() {
        let x = warped();
        let (a0, g) = quad_area_gradient(&x);
        assert!((a0 - quad_area(&x)).abs() < 1e-15);
        let h = 1e-6;
        for a in 0..4 {
            for i in 0..3 {
                let mut xp = x;
                xp[a][i] += h;
                let mut xm = x;
                xm[a][i] -= h;
                let fd = (quad_area(&xp) - quad_area(&xm)) / (2.0 * h);
                assert!((fd - g[a][i]).abs() < 1e-9, "{fd} vs {}", g[a][i]);
            }
        }
    }

    #[test]
    fn capillary_forces_have_no_resultant_or_moment() {
        let rot = Rotation3::from_axis_angle(&nalgebra::Unit::new_normalize(Vector3::new(1.0, 2.0, -0.5)), 1.1);
        let x = warped().map(|p| rot * p + Vec3::new(5.0, -1.0, 2.0));
        let (_, _, f) = face_response(&x, 0.0728);
        let sum: Vec3 = f.iter().sum();
        let moment: Vec3 = (0..4).map(|a| x[a].cross(&f[a])).sum();
        assert!(sum.norm() < 1e-16, "{sum}");
        assert!(moment.norm() < 1e-15, "{moment}");
    }

    #[test]
    fn wetted_face_forces_are_the_energy_gradient() {
        // w(c) = exp(-k (c.z - z0)): a smooth stand-in for the gap switch.
        let (k, z0) = (3.0, 0.05);
        let wet_of = |x: &[Vec3; 4]| {
            let c = (x[0] + x[1] + x[2] + x[3]) / 4.0;
            let w = (-k * (c.z - z0)).exp().min(1.0);
            FaceWetting {
                w,
                dw_dc: Vec3::new(0.0, 0.0, -k * w),
            }
        };
        let (gl, gw) = (0.0728, 0.145);
        let x = warped();
        let (_, e0, f) = face_response_wetted(&x, gl, gw, &wet_of(&x));
        let energy = |x: &[Vec3; 4]| face_response_wetted(x, gl, gw, &wet_of(x)).1;
        assert!((e0 - energy(&x)).abs() < 1e-15);
        let h = 1e-6;
        for a in 0..4 {
            for i in 0..3 {
                let (mut xp, mut xm) = (x, x);
                xp[a][i] += h;
                xm[a][i] -= h;
                let fd = -(energy(&xp) - energy(&xm)) / (2.0 * h);
                assert!((fd - f[a][i]).abs() < 1e-9, "node {a} dir {i}: {fd} vs {}", f[a][i]);
            }
        }
        // Without the gap term the forces are not the gradient.
        let (_, _, plain) = face_response(&x, face_tension(gl, gw, wet_of(&x).w));
        assert!((plain[0] - f[0]).norm() > 1e-3);
    }

    #[test]
    fn wetted_tension_blends() {
        assert_eq!(face_tension(0.07, -0.02, 0.0), 0.07);
        assert_eq!(face_tension(0.07, -0.02, 1.0), -0.02);
        assert!((face_tension(0.07, -0.02, 0.5) - 0.025).abs() < 1e-15);
    }
}
