//! Which part of the liquid surface wets the solid, and the wetting tension
//! that gives a target contact angle.
//!
//! # The switch
//!
//! A liquid surface element at gap g from the solid carries the wetting
//! tension gamma_w in proportion to its wetted fraction
//!
//! w(g) = Phi(g) / Phi(a0)   (a0 < g < r_c),   1 below a0,   0 beyond r_c,
//!
//! where Phi(g) = \int_g^{r_c} p(s) ds is the interaction energy per area of
//! a flat element at gap g under the truncated plate law (2.18)
//! ([`super::plate_energy_truncated`]) and a0 its equilibrium gap, where
//! Phi(a0) = -W. So an element is wetted exactly as far as the adhesion
//! energy is realised: fully at the equilibrium gap, not at all beyond the
//! cutoff. There is no free parameter. w is C1 at a0 (p(a0) = 0) and falls
//! smoothly with the gap; dw/dg = -p(g) / Phi(a0) = p(g) / W.
//!
//! # Calibration
//!
//! A flat wetted film at the equilibrium gap carries, per unit area of the
//! solid it covers, the wetting tension gamma_w and the adhesion energy
//! Phi(a0) = -W of the LJ law itself. Against the dry solid, the liquid's
//! free energy is gamma_GL A_GL + (gamma_w - W) A_wet, so the solid–liquid
//! minus solid–gas tension of Young's law (3.42) is gamma_w - W and
//!
//! cos(theta) = (W - gamma_w) / gamma_GL,   gamma_w = W - gamma_GL cos(theta).
//!
//! For water on copper (W = 0.1917 J/m^2 at the default cutoff, gamma_GL =
//! 0.0728 N/m), theta = 50 degrees gives gamma_w = 0.1449 N/m. Without it
//! (gamma_w = 0) W > 2 gamma_GL would make water wet copper completely.
//! Phi is the plate law, so the calibration holds where the solid is locally
//! flat on the scale of the cutoff (a meshed copper top, a plate; a 5 nm
//! sphere only approximately).
//!
//! # Line tension
//!
//! The calibration is that of a flat film. Within the cutoff of the contact
//! line the liquid is neither film nor free surface, and the model has a
//! line tension of its own. Take the straight line on a plate, the liquid
//! on the side x > x(z) of its free surface, the base at the equilibrium
//! gap a0, Young's angle theta far away. Per unit length of line the
//! excess free energy over the sharp wedge at theta is, with
//! c(z) = gamma_GL + (gamma_w - gamma_GL) w(z) the surface's tension at
//! height z and W w(z) = -Phi(z) the LJ energy per area the liquid column
//! under a free surface at z misses (the plate law is a function of height
//! alone, so the liquid's energy U = \int u dV sums over columns),
//!
//! tau[x] = \int_{a0}^{r_c} [c sqrt(1 + x'^2) + (W w - gamma_GL cos theta) x' - gamma_GL sin theta] dz
//!
//! (the base's gamma_w - W = -gamma_GL cos theta per area folded in by
//! parts). The integrand depends on x' alone at each height, so the
//! minimum is taken height by height: a local Young's law
//!
//! c(z) cos(alpha(z)) = gamma_GL cos(theta) - W w(z)
//!
//! for the surface's angle alpha against the plate (alpha = 180 degrees at
//! a0, where the surface lies down on the base, theta beyond the cutoff),
//! and
//!
//! tau = \int_{a0}^{r_c} [c(z) sin(alpha(z)) - gamma_GL sin(theta)] dz.
//!
//! 1 + cos(alpha) = gamma_GL (1 + cos theta)(1 - w) / c >= 0, so the
//! profile exists for every partial-wetting angle. At the scenes' cutoff
//! tau = 1.58e-11 N at 50 degrees, 6.1e-12 N at 90 and 2.6e-12 N at 120
//! ([`WettingSwitch::line_tension_n`]). A drop of base radius r then rests
//! at cos(theta_r) = cos(theta) - tau / (gamma_GL r), the modified Young's
//! law: the 5 nm drop at 50 degrees (r = 8.6 nm) at 51.9 degrees.

use super::plate::{equilibrium_gap_truncated, plate_energy_truncated, plate_normal_traction_truncated};
use super::quadrature::gauss_legendre;
use super::{LjParams, PartnerMesh};
use fem::Vec3;

/// The largest number of points per side of [`WettedAreaRule`]
/// (`capillarity.wetted_area_points`).
pub const MAX_WETTED_AREA_POINTS: usize = 8;

/// How a liquid face's wetted area is integrated (`capillarity.wetted_area_points`).
///
/// With one point (the default) a face is wetted by the fraction w(g(c)) of
/// its centroid c, and its wetting energy is A_f (gamma_w - gamma_GL) w(g(c)).
/// The switch falls from 0.9 to 0.1 within about 0.4 nm of gap, less than
/// one face of the 5 nm drop's mesh (0.8 nm), so that energy depends on
/// where the nodes sit on the surface, not only on the surface: sliding the
/// nodes of a plane meeting a plate at 90 degrees along it by part of a
/// face changes its wetted area by up to 48 % of a face. With n
/// points per side the wetted area is the n x n Gauss–Legendre rule of the
/// face's own area element,
///
/// A_w = Σ_p ω_p |n(ξ_p)| w(g(x(ξ_p))),   n = x_ξ × x_η,
///
/// and the face's energy gamma_GL A_f + (gamma_w - gamma_GL) A_w; the same
/// slide changes the wetted area by 21 % of a face with 2 points, 7.1 %
/// with 4, 3.3 % with 6, 1.7 % with 8 (slowly: w'' jumps at a0). Faces
/// farther than the cutoff from the partner at every point are dry and
/// cost nothing.
#[derive(Clone, Debug, PartialEq)]
pub struct WettedAreaRule {
    points: Vec<RulePoint>,
}

/// One point of a [`WettedAreaRule`] on the reference quad [-1, 1]^2.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RulePoint {
    /// Weight ω_p (the weights sum to 4).
    pub weight: f64,
    /// Bilinear shape functions N_a at the point.
    pub shape: [f64; 4],
    /// Their derivatives [∂N_a/∂ξ, ∂N_a/∂η].
    pub shape_gradients: [[f64; 4]; 2],
}

impl Default for WettedAreaRule {
    fn default() -> Self {
        Self::new(1)
    }
}

impl WettedAreaRule {
    /// The n x n rule (`points_per_side` in 1..=[`MAX_WETTED_AREA_POINTS`]);
    /// 1 is the centroid (the face wetted uniformly).
    ///
    /// # Panics
    /// Outside that range (the scene's check refuses it first).
    pub fn new(points_per_side: usize) -> Self {
        assert!(
            (1..=MAX_WETTED_AREA_POINTS).contains(&points_per_side),
            "wetted-area rule with {points_per_side} points per side"
        );
        let (x, w) = gauss_legendre(points_per_side);
        let mut points = Vec::with_capacity(x.len() * x.len());
        for (&eta, &we) in x.iter().zip(w) {
            for (&xi, &wx) in x.iter().zip(w) {
                points.push(RulePoint {
                    weight: wx * we,
                    shape: fem::quad4::shape([xi, eta]),
                    shape_gradients: fem::quad4::shape_gradients([xi, eta]),
                });
            }
        }
        Self { points }
    }

    /// Whether the rule is the centroid alone (the face wetted uniformly).
    pub fn is_centroid(&self) -> bool {
        self.points.len() == 1
    }

    /// The points, row by row in η, each row in ξ.
    pub fn points(&self) -> &[RulePoint] {
        &self.points
    }

    /// The position x(ξ_p) of `point` on the face `corners` and the area
    /// element's weight there, ω_p |n(ξ_p)|, m and m^2.
    pub fn place(point: &RulePoint, corners: &[Vec3; 4]) -> (Vec3, f64) {
        let [t_xi, t_eta] = fem::quad4::tangents(&point.shape_gradients, corners);
        (
            fem::quad4::interpolate(&point.shape, corners),
            point.weight * t_xi.cross(&t_eta).norm(),
        )
    }

    /// The distance from the mean of `corners` to the farthest corner, m: no
    /// point of the face is farther from that mean (the face lies in the
    /// convex hull of its corners), so a face whose mean is farther than the
    /// cutoff plus this from the partner is dry at every point.
    pub fn reach(corners: &[Vec3; 4]) -> (Vec3, f64) {
        let c = Self::centroid(corners);
        (c, corners.iter().map(|x| (x - c).norm()).fold(0.0, f64::max))
    }

    /// The mean of `corners`, m: the centroid rule's one point.
    pub fn centroid(corners: &[Vec3; 4]) -> Vec3 {
        corners.iter().sum::<Vec3>() * 0.25
    }
}

/// The wetted fraction of a liquid surface element from its gap (module docs).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WettingSwitch {
    law: LjParams,
    a0_m: f64,
    work_j_per_m2: f64,
}

impl WettingSwitch {
    /// The switch of `law` (the law the liquid feels; validated by the caller).
    pub fn new(law: &LjParams) -> Self {
        let a0 = equilibrium_gap_truncated(law);
        Self {
            law: *law,
            a0_m: a0,
            work_j_per_m2: -plate_energy_truncated(law, a0),
        }
    }

    /// The work of adhesion W of the truncated plate law, J/m^2.
    pub fn work_of_adhesion_j_per_m2(&self) -> f64 {
        self.work_j_per_m2
    }

    /// The equilibrium gap a0 of the truncated plate law, m.
    pub fn equilibrium_gap_m(&self) -> f64 {
        self.a0_m
    }

    /// The gap beyond which an element is dry (the cutoff), m.
    pub fn dry_gap_m(&self) -> f64 {
        self.law.cutoff_m
    }

    /// w(g) and dw/dg (1/m) at gap `gap_m` (module docs).
    pub fn fraction(&self, gap_m: f64) -> (f64, f64) {
        // A NaN gap counts as touching.
        if gap_m.is_nan() || gap_m <= self.a0_m {
            (1.0, 0.0)
        } else if gap_m >= self.law.cutoff_m {
            (0.0, 0.0)
        } else {
            let w = -plate_energy_truncated(&self.law, gap_m) / self.work_j_per_m2;
            (
                w.clamp(0.0, 1.0),
                plate_normal_traction_truncated(&self.law, gap_m) / self.work_j_per_m2,
            )
        }
    }

    /// The wetting tension gamma_w = W - gamma_GL cos(theta) that makes
    /// `theta_deg` the equilibrium contact angle, N/m (module docs).
    pub fn calibrated_tension(&self, gamma_gl_n_per_m: f64, theta_deg: f64) -> f64 {
        self.work_j_per_m2 - gamma_gl_n_per_m * theta_deg.to_radians().cos()
    }

    /// The line tension tau of a straight contact line on a plate, N (module
    /// docs, *Line tension*), for surface tension `gamma_gl_n_per_m` and
    /// wetting tension `gamma_w_n_per_m` (N/m). None where these tensions
    /// have no Young's angle strictly between 0 and 180 degrees (complete
    /// wetting or drying: no line at rest) or a tension is not positive.
    pub fn line_tension_n(&self, gamma_gl_n_per_m: f64, gamma_w_n_per_m: f64) -> Option<f64> {
        let (gamma, w_total) = (gamma_gl_n_per_m, self.work_j_per_m2);
        let cos_theta = (w_total - gamma_w_n_per_m) / gamma;
        let finite = self.law.cutoff_m.is_finite();
        if !(finite && gamma > 0.0 && gamma_w_n_per_m > 0.0 && cos_theta > -1.0 && cos_theta < 1.0) {
            return None;
        }
        let sin_theta = (1.0 - cos_theta * cos_theta).sqrt();
        // c sin(alpha) - gamma sin(theta) at height z: smooth on [a0, r_c]
        // (w is C1, sin(alpha) grows linearly from a0), so Simpson's rule.
        let integrand = |z: f64| {
            let w = self.fraction(z).0;
            let c = gamma + (gamma_w_n_per_m - gamma) * w;
            let cos_alpha = ((gamma * cos_theta - w_total * w) / c).clamp(-1.0, 1.0);
            c * (1.0 - cos_alpha * cos_alpha).sqrt() - gamma * sin_theta
        };
        const INTERVALS: usize = 2048;
        let (a, b) = (self.a0_m, self.law.cutoff_m);
        let h = (b - a) / INTERVALS as f64;
        let inner: f64 = (1..INTERVALS)
            .map(|k| integrand(a + k as f64 * h) * if k % 2 == 1 { 4.0 } else { 2.0 })
            .sum();
        Some((integrand(a) + inner + integrand(b)) * h / 3.0)
    }
}

/// The wetting energy as an interaction: E_w = Σ_f (gamma_w - gamma_GL)
/// A_w,f over the liquid faces f, with the wetted area A_w,f of the
/// [`WettedAreaRule`] (A_f w(g(c_f)) for the centroid c_f, the mean of its
/// corners, with one point). The liquid feels its gradient with respect to
/// the liquid nodes; this is the other half, the gradient with respect to
/// the solid surface, which moves the gaps g.
#[derive(Clone, Debug, PartialEq)]
pub struct WettingReaction {
    /// The switch.
    pub switch: WettingSwitch,
    /// gamma_w - gamma_GL, N/m: what a wetted face costs beyond a free one.
    pub excess_tension_n_per_m: f64,
    /// The rule of the liquid faces' wetted area (the liquid's own).
    pub rule: WettedAreaRule,
}

impl WettingReaction {
    /// Adds to `forces` (N, one per solid surface node of `solid`'s
    /// numbering) the reaction of the liquid faces `liquid_faces` over
    /// `liquid_positions` (m): for each point of each face's rule with
    /// dw/dg != 0, its area weight (the face's area A_f for the centroid)
    /// times (gamma_w - gamma_GL) (dw/dg) e_g at the closest point of the
    /// solid (e_g the unit gap gradient), spread over the corners of the
    /// solid face it lies on by that point's weights. `solid_faces` are
    /// the corners of `solid`'s faces in `forces`' numbering. Returns the
    /// total, N: minus the resultant of the liquid's gap-dependent capillary
    /// forces. Faces and points in order (deterministic).
    pub fn add_forces(
        &self,
        solid: &PartnerMesh,
        solid_faces: &[[usize; 4]],
        liquid_positions: &[Vec3],
        liquid_faces: &[[u32; 4]],
        forces: &mut [Vec3],
    ) -> Vec3 {
        let mut total = Vec3::zeros();
        if self.excess_tension_n_per_m == 0.0 {
            return total;
        }
        let mut push = |x: Vec3, area_m2: f64| {
            let Some(closest) = solid.closest(x) else {
                return;
            };
            let (_, dw) = self.switch.fraction(closest.gap_m);
            if dw == 0.0 {
                return;
            }
            let f = closest.direction * (area_m2 * self.excess_tension_n_per_m * dw);
            for (&node, w) in solid_faces[closest.face].iter().zip(closest.weights) {
                forces[node] += f * w;
            }
            total += f;
        };
        for face in liquid_faces {
            let corners = face.map(|n| liquid_positions[n as usize]);
            if self.rule.is_centroid() {
                push(WettedAreaRule::centroid(&corners), fem::surface::quad_area(&corners));
                continue;
            }
            let (centroid, radius) = WettedAreaRule::reach(&corners);
            if solid.reaches(centroid, radius) {
                for point in self.rule.points() {
                    let (x, area_m2) = WettedAreaRule::place(point, &corners);
                    push(x, area_m2);
                }
            }
        }
        total
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::adhesion::quadrature::integrate;

    fn switch() -> WettingSwitch {
        WettingSwitch::new(&LjParams::WATER_COPPER)
    }

    #[test]
    fn the_energy_is_the_integral_of_the_traction() {
        let law = LjParams::WATER_COPPER;
        for a in [0.17e-9, 0.2e-9, 0.35e-9, 0.9e-9, 1.4e-9] {
            let q = integrate(|s| plate_normal_traction_truncated(&law, s), a, law.cutoff_m, &[], 1e-13, 0.0).value;
            let e = plate_energy_truncated(&law, a);
            assert!((e - q).abs() < 1e-11 * e.abs().max(1e-3), "{a:e}: {e} vs {q}");
        }
        assert_eq!(plate_energy_truncated(&law, 2e-9), 0.0);
    }

    #[test]
    fn fraction_falls_from_one_to_zero_with_its_exact_slope() {
        let s = switch();
        let a0 = s.equilibrium_gap_m();
        assert!((s.work_of_adhesion_j_per_m2() - 0.191684).abs() < 1e-6);
        assert_eq!(s.fraction(0.9 * a0), (1.0, 0.0));
        assert_eq!(s.fraction(s.dry_gap_m()), (0.0, 0.0));
        let (w1, d1) = s.fraction(a0 * (1.0 + 1e-9));
        assert!((w1 - 1.0).abs() < 1e-12 && d1.abs() < 1e3, "C1 at a0: {w1} {d1}");
        let mut last = 1.0;
        for k in 1..50 {
            let g = a0 + (s.dry_gap_m() - a0) * k as f64 / 50.0;
            let (w, dw) = s.fraction(g);
            assert!(w < last && w >= 0.0, "monotone");
            last = w;
            let h = 1e-15;
            let fd = (s.fraction(g + h).0 - s.fraction(g - h).0) / (2.0 * h);
            assert!((fd - dw).abs() <= 1e-5 * dw.abs() + 1e3, "{g:e}: {fd:e} vs {dw:e}");
        }
        // Half wetted at 1.59 a0 (0.31 nm), a tenth at 3.14 a0 (0.61 nm).
        let half = bisect(|g| s.fraction(g).0 - 0.5, a0, s.dry_gap_m());
        let tenth = bisect(|g| s.fraction(g).0 - 0.1, a0, s.dry_gap_m());
        assert!(
            (half / a0 - 1.587).abs() < 1e-3 && (tenth / a0 - 3.136).abs() < 1e-3,
            "{} {}",
            half / a0,
            tenth / a0
        );
    }

    fn bisect(f: impl Fn(f64) -> f64, mut lo: f64, mut hi: f64) -> f64 {
        for _ in 0..100 {
            let mid = 0.5 * (lo + hi);
            if f(mid) > 0.0 {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        lo
    }

    /// The wetted area of a plane meeting the plate at `theta_deg`, meshed
    /// by square faces of side h = 0.8 nm (the 5 nm drop's) in a strip of
    /// width h from the plate up through the switch, as the mesh slides
    /// along the plane by `shift_m` (m^2, plus what the slide moves out of
    /// the strip's wetted end, so that the exact value does not change).
    fn slid_wetted_area(s: &WettingSwitch, rule: &WettedAreaRule, theta_deg: f64, shift_m: f64) -> f64 {
        let h = 0.8e-9;
        let (sin, cos) = theta_deg.to_radians().sin_cos();
        let at = |u: f64, y: f64| Vec3::new(-u * cos, y, s.equilibrium_gap_m() + u * sin);
        let mut area = shift_m * h;
        for k in -4..4 {
            let u = k as f64 * h + shift_m;
            let corners = [at(u, 0.0), at(u + h, 0.0), at(u + h, h), at(u, h)];
            for point in rule.points() {
                let (x, da) = WettedAreaRule::place(point, &corners);
                area += da * s.fraction(x.z).0;
            }
        }
        area
    }

    /// With the centroid alone a face's wetted area depends on where its
    /// nodes sit on the surface, not only on the surface (module docs of
    /// [`WettedAreaRule`]); more points per side take that out.
    #[test]
    fn more_points_make_the_wetted_area_a_function_of_the_surface() {
        let s = scene_switch();
        let face = 0.64e-18;
        for theta in [50.0, 90.0, 120.0] {
            let swing: Vec<f64> = [1, 2, 4, 6, 8]
                .iter()
                .map(|&n| {
                    let rule = WettedAreaRule::new(n);
                    let a: Vec<f64> = (0..=40)
                        .map(|k| slid_wetted_area(&s, &rule, theta, 0.8e-9 * k as f64 / 40.0))
                        .collect();
                    let (lo, hi) = a.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), &v| (l.min(v), h.max(v)));
                    (hi - lo) / face
                })
                .collect();
            eprintln!("{theta} degrees: the wetted area swings by {swing:.4?} of a face with 1, 2, 4, 6, 8 points per side");
            assert!(swing.windows(2).all(|p| p[1] < 0.8 * p[0]), "{theta}: {swing:?}");
            assert!(swing[0] > 0.3 && swing[2] < 0.1 && swing[4] < 0.03, "{theta}: {swing:?}");
        }
    }

    /// The scenes' law: water on copper truncated at 1.5 nm.
    fn scene_switch() -> WettingSwitch {
        WettingSwitch::new(&LjParams {
            cutoff_m: 1.5e-9,
            ..LjParams::WATER_COPPER
        })
    }

    /// The closed form is the least excess energy: the functional tau[x] of
    /// the module docs minimised numerically, slice by slice over the
    /// surface's angle (golden sections), gives the same number; the sharp
    /// wedge at theta gives more.
    #[test]
    fn the_line_tension_is_the_least_excess_energy() {
        let s = scene_switch();
        let (gamma, w_total) = (0.0728, s.work_of_adhesion_j_per_m2());
        for (theta, expected) in [
            (30.0, 2.45e-11),
            (50.0, 1.58e-11),
            (90.0, 6.1e-12),
            (120.0, 2.57e-12),
            (150.0, 8.35e-13),
        ] {
            let gamma_w = s.calibrated_tension(gamma, theta);
            let tau = s.line_tension_n(gamma, gamma_w).expect("a partial-wetting angle");
            let t = f64::to_radians(theta);
            let excess = |z: f64, slope: f64| {
                let w = s.fraction(z).0;
                let c = gamma + (gamma_w - gamma) * w;
                c * (1.0 + slope * slope).sqrt() + (w_total * w - gamma * t.cos()) * slope - gamma * t.sin()
            };
            let (a0, rc) = (s.equilibrium_gap_m(), s.dry_gap_m());
            let slices = 4000;
            let dz = (rc - a0) / slices as f64;
            let (mut least, mut wedge) = (0.0, 0.0);
            for k in 0..slices {
                let z = a0 + (k as f64 + 0.5) * dz;
                // The surface's angle beta against the plate, slope x' = cot(beta).
                let at = |beta: f64| excess(z, beta.cos() / beta.sin());
                let (mut lo, mut hi) = (1e-6, std::f64::consts::PI - 1e-6);
                let r = 0.5 * (5f64.sqrt() - 1.0);
                for _ in 0..200 {
                    let (m1, m2) = (hi - r * (hi - lo), lo + r * (hi - lo));
                    if at(m1) < at(m2) {
                        hi = m2;
                    } else {
                        lo = m1;
                    }
                }
                least += at(0.5 * (lo + hi)) * dz;
                wedge += at(t) * dz;
            }
            assert!((least / tau - 1.0).abs() < 1e-4, "{theta}: {least:e} vs {tau:e}");
            assert!(wedge > 1.5 * tau, "{theta}: the wedge {wedge:e} against {tau:e}");
            eprintln!("{theta}: tau {tau:e}, the sharp wedge {wedge:e}");
            assert!((tau / expected - 1.0).abs() < 0.01, "{theta}: {tau:e}");
        }
        // No line at rest without an angle: complete wetting, drying.
        assert_eq!(s.line_tension_n(gamma, w_total - 1.01 * gamma), None);
        assert_eq!(s.line_tension_n(gamma, w_total + 1.01 * gamma), None);
        // It fades as the liquid dries the plate.
        let near_dry = s.line_tension_n(gamma, s.calibrated_tension(gamma, 179.0)).unwrap();
        assert!(near_dry > 0.0 && near_dry < 3e-14, "{near_dry:e}");
    }

    /// The line tension of a line of flat faces of length `l_m` at Young's
    /// angle `theta_deg` on the scenes' law, N: the free energy of the
    /// faces' polyline from the base over the sharp wedge (each face
    /// l [c(z_mid) - gamma_GL cos(alpha - theta)], the switch at the face's
    /// centre as the liquid takes it, plus the LJ energy its column misses,
    /// cot(alpha) \int W w dz over its heights), minimised over the faces'
    /// angles.
    fn line_of_faces_tension(theta_deg: f64, l_m: f64) -> f64 {
        let s = scene_switch();
        let (gamma, theta) = (0.0728, theta_deg.to_radians());
        let gamma_w = s.calibrated_tension(gamma, theta_deg);
        let (a0, rc, w_total) = (s.equilibrium_gap_m(), s.dry_gap_m(), s.work_of_adhesion_j_per_m2());
        // psi(z) = \int_z^rc W w dz', tabulated (trapezoids).
        let n = 20_000;
        let dz = (rc - a0) / n as f64;
        let mut psi = vec![0.0; n + 1];
        for k in (0..n).rev() {
            let z = a0 + k as f64 * dz;
            psi[k] = psi[k + 1] + 0.5 * w_total * (s.fraction(z).0 + s.fraction(z + dz).0) * dz;
        }
        let psi_at = |z: f64| {
            let x = ((z - a0) / dz).clamp(0.0, n as f64);
            let k = (x.floor() as usize).min(n - 1);
            psi[k] + (psi[k + 1] - psi[k]) * (x - k as f64)
        };
        let excess = |angles: &[f64]| {
            let mut z = a0;
            let mut e = 0.0;
            for &a in angles {
                let top = z + l_m * a.sin();
                let w = s.fraction(0.5 * (z + top)).0;
                e += l_m * (gamma + (gamma_w - gamma) * w - gamma * (a - theta).cos()) + a.cos() / a.sin() * (psi_at(z) - psi_at(top));
                z = top;
            }
            e
        };
        let faces = ((rc - a0) / (0.2 * l_m)).ceil() as usize + 2;
        // Angles within 0.02 rad of the plate either way, from free
        // variables u: alpha = 0.02 + (pi - 0.04) (1 + tanh u) / 2.
        let span = std::f64::consts::PI - 0.04;
        let angles = |u: &nalgebra::DVector<f64>| u.iter().map(|u| 0.02 + 0.5 * span * (1.0 + u.tanh())).collect::<Vec<_>>();
        let f = |u: &nalgebra::DVector<f64>| 1e11 * excess(&angles(u));
        // Two starts, for two local minima: the sharp wedge, and the first
        // face lying down on the base (lower at 50 degrees: by 0.3 % at
        // 0.8 nm, 2 % at 0.4 nm).
        let u = |a: f64| (2.0 * (a - 0.02) / span - 1.0).atanh();
        let wedge = nalgebra::DVector::from_element(faces, u(theta));
        let mut lying = wedge.clone();
        lying[0] = u(f64::to_radians(178.0));
        minimise(&f, wedge).min(minimise(&f, lying)) * 1e-11
    }

    /// At 50 degrees a line of faces has a larger line tension than the
    /// closed form, converging to it from above as the faces shrink; at 90
    /// degrees 0.8 nm faces have about two fifths of it.
    #[test]
    fn a_line_of_faces_has_a_larger_line_tension() {
        let s = scene_switch();
        let tension = |theta: f64| s.line_tension_n(0.0728, s.calibrated_tension(0.0728, theta)).unwrap();
        let tau = tension(50.0);
        let mut last = f64::INFINITY;
        for (l, measured) in [(0.8e-9, 2.00e-11), (0.55e-9, 1.86e-11), (0.4e-9, 1.78e-11), (0.2e-9, 1.66e-11)] {
            let e = line_of_faces_tension(50.0, l);
            eprintln!("50 deg, l = {:.2} nm: tau {e:.4e} N (closed form {tau:.4e} N)", l * 1e9);
            assert!(e > tau && e < last, "{l:e}: {e:e}");
            assert!((e / measured - 1.0).abs() < 0.02, "{l:e}: {e:e}");
            last = e;
        }
        let (e, tau) = (line_of_faces_tension(90.0, 0.8e-9), tension(90.0));
        eprintln!("90 deg, l = 0.80 nm: tau {e:.4e} N (closed form {tau:.4e} N)");
        assert!(e > 0.2 * tau && e < 0.5 * tau, "{e:e} against {tau:e}");
    }

    /// The least value of `f` from `x` (BFGS with central-difference
    /// gradients and a backtracking line search; small smooth problems).
    fn minimise(f: &impl Fn(&nalgebra::DVector<f64>) -> f64, mut x: nalgebra::DVector<f64>) -> f64 {
        let n = x.len();
        let grad = |x: &nalgebra::DVector<f64>| {
            nalgebra::DVector::from_fn(n, |k, _| {
                let (mut a, mut b) = (x.clone(), x.clone());
                a[k] += 1e-6;
                b[k] -= 1e-6;
                (f(&a) - f(&b)) / 2e-6
            })
        };
        let mut h = nalgebra::DMatrix::<f64>::identity(n, n);
        let (mut fx, mut g) = (f(&x), grad(&x));
        for _ in 0..2000 {
            let d = -(&h * &g);
            let mut t = 1.0;
            let slope = g.dot(&d);
            while f(&(&x + &d * t)) > fx + 1e-4 * t * slope && t > 1e-12 {
                t *= 0.5;
            }
            let step = &d * t;
            let next = &x + &step;
            let (f_next, g_next) = (f(&next), grad(&next));
            if fx - f_next < 1e-15 * fx.abs().max(1.0) && g_next.norm() < 1e-7 {
                return f_next;
            }
            let y = &g_next - &g;
            let sy = step.dot(&y);
            if sy > 1e-18 {
                let rho = 1.0 / sy;
                let eye = nalgebra::DMatrix::<f64>::identity(n, n);
                let left = &eye - &step * y.transpose() * rho;
                h = &left * &h * left.transpose() + &step * step.transpose() * rho;
            }
            (x, fx, g) = (next, f_next, g_next);
        }
        fx
    }

    #[test]
    fn calibration_gives_youngs_law() {
        let s = switch();
        let g = s.calibrated_tension(0.0728, 50.0);
        assert!((g - 0.144891).abs() < 1e-5, "{g}");
        // Young: gamma_GL cos theta = -(gamma_w - W).
        for theta in [0.0, 50.0, 90.0, 120.0, 180.0] {
            let gw = s.calibrated_tension(0.0728, theta);
            let cos = (s.work_of_adhesion_j_per_m2() - gw) / 0.0728;
            assert!((cos - f64::to_radians(theta).cos()).abs() < 1e-12);
        }
    }
}
