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

use super::plate::{equilibrium_gap_truncated, plate_energy_truncated, plate_normal_traction_truncated};
use super::{LjParams, PartnerMesh};
use fem::Vec3;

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
}

/// The wetting energy as an interaction: E_w = Σ_f A_f (gamma_w - gamma_GL)
/// w(g(c_f)) over the liquid faces f (area A_f, centroid c_f = the mean of
/// its corners, gap g to the solid). The liquid feels its gradient with
/// respect to the liquid nodes (through A_f and c_f); this is the other
/// half, the gradient with respect to the solid surface, which moves g.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WettingReaction {
    /// The switch.
    pub switch: WettingSwitch,
    /// gamma_w - gamma_GL, N/m: what a wetted face costs beyond a free one.
    pub excess_tension_n_per_m: f64,
}

impl WettingReaction {
    /// Adds to `forces` (N, one per solid surface node of `solid`'s
    /// numbering) the reaction of the liquid faces `liquid_faces` over
    /// `liquid_positions` (m): for each face with dw/dg != 0,
    /// A_f (gamma_w - gamma_GL) (dw/dg) e_g at the closest point of the
    /// solid (e_g the unit gap gradient), spread over the corners of the
    /// solid face it lies on by that point's weights. `solid_faces` are
    /// the corners of `solid`'s faces in `forces`' numbering. Returns the
    /// total, N: minus the resultant of the liquid's gap-dependent capillary
    /// forces. Faces in order (deterministic).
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
        for face in liquid_faces {
            let corners = face.map(|n| liquid_positions[n as usize]);
            let centroid = corners.iter().sum::<Vec3>() * 0.25;
            let Some(closest) = solid.closest(centroid) else {
                continue;
            };
            let (_, dw) = self.switch.fraction(closest.gap_m);
            if dw == 0.0 {
                continue;
            }
            let f = closest.direction * (fem::surface::quad_area(&corners) * self.excess_tension_n_per_m * dw);
            for (&node, w) in solid_faces[closest.face].iter().zip(closest.weights) {
                forces[node] += f * w;
            }
            total += f;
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
