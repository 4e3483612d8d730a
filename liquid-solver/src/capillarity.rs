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
use interface::adhesion::WettedAreaRule;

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

/// How much a surface face wets the solid, for its energy
/// `gamma_GL A + (gamma_w - gamma_GL) A_w` (`interface::adhesion::WettedAreaRule`).
///
/// With the centroid rule (`points` empty) the face is wetted uniformly:
/// `A_w = A w`, `w` from the centroid's gap with its gradient `dw_dc` with
/// respect to the centroid `c = (1/4) Σ_a x_a`, 1/m. With a rule of several
/// points, `points` holds each point's fraction and gradient and
/// `A_w = Σ_p ω_p |n_p| w_p`; `w` is then `A_w / A` where it was set (for
/// the measures: wetted area, contact line) and `dw_dc` is zero. The
/// default is a dry face.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct FaceWetting {
    /// Wetted fraction w_f.
    pub w: f64,
    /// dw_f/dc for the centroid rule, 1/m.
    pub dw_dc: Vec3,
    /// The rule's points, in the rule's order; empty for the centroid rule
    /// or a dry face.
    pub points: Vec<PointWetting>,
}

/// The wetting at one point of a face's wetted-area rule.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct PointWetting {
    /// Wetted fraction w_p.
    pub w: f64,
    /// dw_p/dx at the point, 1/m.
    pub dw_dx: Vec3,
    /// The point's area weight ω_p |n_p| where it was set, m^2 (for `w`).
    pub area_m2: f64,
}

impl FaceWetting {
    /// A face wetted by `w` everywhere, its wetting independent of the positions.
    pub fn uniform(w: f64) -> Self {
        Self { w, ..Self::default() }
    }

    /// A face with a rule's points: `w` their area-weighted mean; dry (no
    /// points kept) when no point is wetted or pulled.
    pub fn from_points(points: Vec<PointWetting>) -> Self {
        if points.iter().all(|p| p.w == 0.0 && p.dw_dx == Vec3::zeros()) {
            return Self::default();
        }
        let area: f64 = points.iter().map(|p| p.area_m2).sum();
        let wetted: f64 = points.iter().map(|p| p.area_m2 * p.w).sum();
        let w = if area > 0.0 { (wetted / area).clamp(0.0, 1.0) } else { 0.0 };
        Self {
            w,
            dw_dc: Vec3::zeros(),
            points,
        }
    }

    fn is_dry(&self) -> bool {
        self.w == 0.0 && self.dw_dc == Vec3::zeros() && self.points.is_empty()
    }

    /// The face wetted by this partner or by `other`: the dry fractions
    /// multiply, w = 1 - (1 - w_1)(1 - w_2), and the gradient follows by the
    /// product rule, dw/dc = dw_1/dc (1 - w_2) + dw_2/dc (1 - w_1) (point by
    /// point for a rule of several). Smooth where max(w_1, w_2) is not; a
    /// dry `other` returns `self` (to round-off in w).
    pub fn or(&self, other: &FaceWetting) -> FaceWetting {
        if self.points.is_empty() && other.points.is_empty() {
            return FaceWetting {
                w: 1.0 - (1.0 - self.w) * (1.0 - other.w),
                dw_dc: self.dw_dc * (1.0 - other.w) + other.dw_dc * (1.0 - self.w),
                points: Vec::new(),
            };
        }
        if other.is_dry() {
            return self.clone();
        }
        if self.is_dry() {
            return other.clone();
        }
        assert_eq!(self.points.len(), other.points.len(), "faces wetted under different rules");
        let points = self
            .points
            .iter()
            .zip(&other.points)
            .map(|(a, b)| PointWetting {
                w: 1.0 - (1.0 - a.w) * (1.0 - b.w),
                dw_dx: a.dw_dx * (1.0 - b.w) + b.dw_dx * (1.0 - a.w),
                area_m2: a.area_m2,
            })
            .collect();
        FaceWetting::from_points(points)
    }

    /// This partner's share of the gradient of the face wetted by it or by
    /// `others` ([`Self::or`]): its own gradient times the fraction
    /// `others` leave dry, point by point; w as `self`'s.
    pub fn share_beside(&self, others: &FaceWetting) -> FaceWetting {
        if self.points.is_empty() {
            return FaceWetting {
                w: self.w,
                dw_dc: self.dw_dc * (1.0 - others.w),
                points: Vec::new(),
            };
        }
        let dry_at = |k: usize| others.points.get(k).map_or(1.0 - others.w, |o| 1.0 - o.w);
        FaceWetting {
            points: self
                .points
                .iter()
                .enumerate()
                .map(|(k, p)| PointWetting {
                    dw_dx: p.dw_dx * dry_at(k),
                    ..*p
                })
                .collect(),
            ..self.clone()
        }
    }

    /// `scale` times the gradient of the wetted area A_w with respect to a
    /// common motion of the gaps' points (all points moved by the same
    /// vector), m times the unit of `scale`: `A dw/dc` for the centroid
    /// rule, `Σ_p ω_p |n_p| dw_p/dx` for a rule of several, at the face's
    /// corners `x`.
    pub fn wetted_area_pull(&self, x: &[Vec3; 4], rule: &WettedAreaRule, scale: f64) -> Vec3 {
        if self.points.is_empty() {
            if self.dw_dc == Vec3::zeros() {
                return Vec3::zeros();
            }
            return self.dw_dc * (quad_area(x) * scale);
        }
        rule.points()
            .iter()
            .zip(&self.points)
            .filter(|(_, p)| p.dw_dx != Vec3::zeros())
            .map(|(q, p)| p.dw_dx * (WettedAreaRule::place(q, x).1 * scale))
            .sum()
    }
}

/// One face's surface energy `gamma_GL A + (gamma_w - gamma_GL) A_w` with
/// the wetting `wet` under `rule`, and its exact gradient as nodal forces,
/// J and N. For the centroid rule (`A_w = A w`, w of the centroid):
///
/// `F_a = -gamma(w) ∂A/∂x_a - A (gamma_w - gamma_GL) ∂w/∂x_a`,
/// `∂w/∂x_a = (1/4) dw/dc`;
///
/// for a rule of several points (`A_w = Σ_p ω_p |n_p| w_p`, `x_p = Σ_a N_a(ξ_p) x_a`):
///
/// `F_a = -gamma_GL ∂A/∂x_a - (gamma_w - gamma_GL) Σ_p ω_p [w_p ∂|n_p|/∂x_a + |n_p| N_a(ξ_p) dw_p/dx]`.
///
/// The gap terms pull a face towards the solid where wetting lowers its
/// energy (gamma_w < gamma_GL) and push it away where it raises it; they
/// are what make the capillary forces conservative when w depends on the gap.
#[inline]
pub fn face_response_wetted(
    x: &[Vec3; 4],
    gamma_gl_n_per_m: f64,
    gamma_w_n_per_m: f64,
    wet: &FaceWetting,
    rule: &WettedAreaRule,
) -> (f64, f64, [Vec3; 4]) {
    if wet.points.is_empty() {
        let gamma = face_tension(gamma_gl_n_per_m, gamma_w_n_per_m, wet.w);
        let (area, energy, mut force) = face_response(x, gamma);
        if wet.dw_dc != Vec3::zeros() {
            let pull = wet.dw_dc * (-0.25 * area * (gamma_w_n_per_m - gamma_gl_n_per_m));
            for f in &mut force {
                *f += pull;
            }
        }
        return (area, energy, force);
    }
    let excess = gamma_w_n_per_m - gamma_gl_n_per_m;
    let (area, mut energy, mut force) = face_response(x, gamma_gl_n_per_m);
    for (q, p) in rule.points().iter().zip(&wet.points) {
        let [x_xi, x_eta] = fem::quad4::tangents(&q.shape_gradients, x);
        let n = x_xi.cross(&x_eta);
        let len = n.norm();
        energy += excess * q.weight * len * p.w;
        if len > 0.0 && p.w != 0.0 {
            let nh = n / len;
            let (g_xi, g_eta) = (x_eta.cross(&nh), nh.cross(&x_xi));
            let s = excess * q.weight * p.w;
            for (a, f) in force.iter_mut().enumerate() {
                *f -= (g_xi * q.shape_gradients[0][a] + g_eta * q.shape_gradients[1][a]) * s;
            }
        }
        if p.dw_dx != Vec3::zeros() {
            let pull = p.dw_dx * (excess * q.weight * len);
            for (a, f) in force.iter_mut().enumerate() {
                *f -= pull * q.shape[a];
            }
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
                points: Vec::new(),
            };
            let plate = FaceWetting {
                w: wp,
                dw_dc: Vec3::z() * dwp,
                points: Vec::new(),
            };
            let both = sphere.or(&plate);
            (sphere, plate, both)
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
        let dry = sphere.or(&FaceWetting::default());
        assert!((dry.w - sphere.w).abs() < 1e-15 && dry.dw_dc == sphere.dw_dc, "{dry:?}");
        assert_eq!(sphere.or(&plate), plate.or(&sphere));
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
                points: Vec::new(),
            }
        };
        let (gl, gw) = (0.0728, 0.145);
        let x = warped();
        let rule = WettedAreaRule::default();
        let (_, e0, f) = face_response_wetted(&x, gl, gw, &wet_of(&x), &rule);
        let energy = |x: &[Vec3; 4]| face_response_wetted(x, gl, gw, &wet_of(x), &rule).1;
        assert!((e0 - energy(&x)).abs() < 1e-15);
        assert_forces_are_minus_the_gradient(&x, &f, energy, "centroid");
        // Without the gap term the forces are not the gradient.
        let (_, _, plain) = face_response(&x, face_tension(gl, gw, wet_of(&x).w));
        assert!((plain[0] - f[0]).norm() > 1e-3);
    }

    /// The nodal forces `f` of a face at `x` against central differences of
    /// `energy` (steps of 1e-6, to 1e-9).
    fn assert_forces_are_minus_the_gradient(x: &[Vec3; 4], f: &[Vec3; 4], energy: impl Fn(&[Vec3; 4]) -> f64, what: &str) {
        let h = 1e-6;
        for a in 0..4 {
            for i in 0..3 {
                let (mut xp, mut xm) = (*x, *x);
                xp[a][i] += h;
                xm[a][i] -= h;
                let fd = -(energy(&xp) - energy(&xm)) / (2.0 * h);
                assert!((fd - f[a][i]).abs() < 1e-9, "{what}: node {a} dir {i}: {fd} vs {}", f[a][i]);
            }
        }
    }

    /// A smooth stand-in for the gap switch at a point, w = exp(-k (z - z0))
    /// capped at 1, with its gradient.
    fn stand_in(p: Vec3) -> (f64, Vec3) {
        let (k, z0) = (3.0, 0.05);
        let w = (-k * (p.z - z0)).exp();
        if w >= 1.0 {
            (1.0, Vec3::zeros())
        } else {
            (w, Vec3::new(0.0, 0.0, -k * w))
        }
    }

    fn points_of(x: &[Vec3; 4], rule: &WettedAreaRule) -> FaceWetting {
        let points = rule
            .points()
            .iter()
            .map(|q| {
                let (p, area_m2) = WettedAreaRule::place(q, x);
                let (w, dw_dx) = stand_in(p);
                PointWetting { w, dw_dx, area_m2 }
            })
            .collect();
        FaceWetting::from_points(points)
    }

    /// With a rule of several points the forces are the gradient of
    /// gamma_GL A + (gamma_w - gamma_GL) Σ_p ω_p |n_p| w(x_p), through the
    /// area elements and the points' positions both; the energy is the
    /// centroid's for a planar face wetted uniformly.
    #[test]
    fn forces_of_a_rule_of_points_are_its_energy_gradient() {
        let (gl, gw) = (0.0728, 0.145);
        let x = warped();
        for n in [2, 4, 6] {
            let rule = WettedAreaRule::new(n);
            let energy = |x: &[Vec3; 4]| face_response_wetted(x, gl, gw, &points_of(x, &rule), &rule).1;
            let wet = points_of(&x, &rule);
            assert_eq!(wet.points.len(), n * n);
            assert!(wet.w > 0.2 && wet.w < 0.95, "partly wetted: {}", wet.w);
            let (_, _, f) = face_response_wetted(&x, gl, gw, &wet, &rule);
            assert_forces_are_minus_the_gradient(&x, &f, energy, &format!("{n} x {n} points"));
            let sum: Vec3 = f.iter().sum();
            // The resultant is the gap pull alone (the area terms have none).
            let pull = -wet.wetted_area_pull(&x, &rule, gw - gl);
            assert!((sum - pull).norm() < 1e-12, "n {n}: {sum} vs {pull}");
        }
        let flat = [
            Vec3::new(0.0, 0.0, 0.0),
            Vec3::new(2.0, 0.0, 0.0),
            Vec3::new(3.0, 3.0, 0.0),
            Vec3::new(1.0, 3.0, 0.0),
        ];
        let rule = WettedAreaRule::new(3);
        let points = rule
            .points()
            .iter()
            .map(|q| PointWetting {
                w: 0.4,
                dw_dx: Vec3::zeros(),
                area_m2: WettedAreaRule::place(q, &flat).1,
            })
            .collect();
        let wet = FaceWetting::from_points(points);
        assert!((wet.w - 0.4).abs() < 1e-15);
        let of_points = face_response_wetted(&flat, gl, gw, &wet, &rule).1;
        let centroid = face_response_wetted(&flat, gl, gw, &FaceWetting::uniform(0.4), &WettedAreaRule::default()).1;
        assert!((of_points - centroid).abs() < 1e-14 * centroid, "{of_points} vs {centroid}");
    }

    /// Two partners under a rule of points combine point by point, and a
    /// partner's share of the gradient is its own times what the other
    /// leaves dry.
    #[test]
    fn a_rule_of_points_combines_point_by_point() {
        let rule = WettedAreaRule::new(2);
        let x = warped();
        let a = points_of(&x, &rule);
        let lifted = x.map(|p| p + Vec3::new(0.0, 0.0, 0.2));
        let b = points_of(&lifted, &rule);
        let both = a.or(&b);
        for k in 0..4 {
            let want = 1.0 - (1.0 - a.points[k].w) * (1.0 - b.points[k].w);
            assert!((both.points[k].w - want).abs() < 1e-15);
            let share = a.share_beside(&b).points[k].dw_dx + b.share_beside(&a).points[k].dw_dx;
            assert!((share - both.points[k].dw_dx).norm() < 1e-15);
        }
        assert_eq!(a.or(&FaceWetting::default()), a);
        assert_eq!(FaceWetting::default().or(&a), a);
    }

    #[test]
    fn wetted_tension_blends() {
        assert_eq!(face_tension(0.07, -0.02, 0.0), 0.07);
        assert_eq!(face_tension(0.07, -0.02, 1.0), -0.02);
        assert!((face_tension(0.07, -0.02, 0.5) - 0.025).abs() < 1e-15);
    }
}
