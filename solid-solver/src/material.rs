//! The St. Venant–Kirchhoff bulk law of the substrate, seed eq. (2.4):
//!
//! S = lambda tr(E) I + 2 mu E,   E = (F^T F - I) / 2,
//!
//! with S the second Piola–Kirchhoff stress and E the Green–Lagrange strain.
//! Its stored energy per reference volume is W = lambda/2 tr(E)^2 + mu E:E,
//! so S = dW/dE and the first Piola–Kirchhoff stress is P = F S.
//!
//! (The seed writes the bulk Lamé constants as lambda_S, mu_S; here they are
//! `lambda_pa`, `mu_pa` to keep them apart from the surface constants of
//! eq. (3.17), which are in N/m.)

use crate::SolidError;
use fem::Mat3;

/// An isotropic St. Venant–Kirchhoff material (2.4).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SvkMaterial {
    /// Mass density in the reference configuration, kg/m³.
    pub density_kg_per_m3: f64,
    /// First Lamé constant lambda, Pa.
    pub lambda_pa: f64,
    /// Shear modulus mu, Pa.
    pub mu_pa: f64,
}

impl SvkMaterial {
    /// From density (kg/m³), Young's modulus E (Pa) and Poisson's ratio nu:
    /// lambda = E nu / ((1 + nu)(1 - 2 nu)), mu = E / (2 (1 + nu)).
    pub fn from_youngs(density_kg_per_m3: f64, youngs_modulus_pa: f64, poisson_ratio: f64) -> Result<Self, SolidError> {
        if !(density_kg_per_m3.is_finite() && density_kg_per_m3 > 0.0) {
            return Err(SolidError::input(
                "substrate.density_kg_per_m3",
                density_kg_per_m3,
                "a positive density in kg/m^3",
            ));
        }
        if !(youngs_modulus_pa.is_finite() && youngs_modulus_pa > 0.0) {
            return Err(SolidError::input(
                "substrate.youngs_modulus_pa",
                youngs_modulus_pa,
                "a positive modulus in Pa",
            ));
        }
        if !(poisson_ratio > -1.0 && poisson_ratio < 0.5) {
            return Err(SolidError::input("substrate.poisson_ratio", poisson_ratio, "-1 < nu < 0.5"));
        }
        let (e, nu) = (youngs_modulus_pa, poisson_ratio);
        Ok(Self {
            density_kg_per_m3,
            lambda_pa: e * nu / ((1.0 + nu) * (1.0 - 2.0 * nu)),
            mu_pa: e / (2.0 * (1.0 + nu)),
        })
    }

    /// The paper's copper (seed §4(b)): rho = 8940 kg/m³, E = 120 GPa, nu = 0.34.
    pub fn copper() -> Self {
        Self::from_youngs(8940.0, 1.2e11, 0.34).expect("copper constants are valid")
    }

    /// Young's modulus E = mu (3 lambda + 2 mu) / (lambda + mu), Pa.
    pub fn youngs_modulus_pa(&self) -> f64 {
        self.mu_pa * (3.0 * self.lambda_pa + 2.0 * self.mu_pa) / (self.lambda_pa + self.mu_pa)
    }

    /// Poisson's ratio nu = lambda / (2 (lambda + mu)).
    pub fn poisson_ratio(&self) -> f64 {
        self.lambda_pa / (2.0 * (self.lambda_pa + self.mu_pa))
    }

    /// Constrained (P-wave) modulus lambda + 2 mu, Pa.
    pub fn p_wave_modulus_pa(&self) -> f64 {
        self.lambda_pa + 2.0 * self.mu_pa
    }

    /// Dilatational wave speed c_d = sqrt((lambda + 2 mu) / rho)
    /// = sqrt(E (1 - nu) / (rho (1 + nu) (1 - 2 nu))), m/s.
    pub fn dilatational_wave_speed(&self) -> f64 {
        (self.p_wave_modulus_pa() / self.density_kg_per_m3).sqrt()
    }

    /// Shear wave speed sqrt(mu / rho), m/s.
    pub fn shear_wave_speed(&self) -> f64 {
        (self.mu_pa / self.density_kg_per_m3).sqrt()
    }

    /// Second Piola–Kirchhoff stress S(E) of eq. (2.4), Pa.
    #[inline]
    pub fn pk2(&self, e: &Mat3) -> Mat3 {
        let mut s = e * (2.0 * self.mu_pa);
        let l = self.lambda_pa * e.trace();
        s[(0, 0)] += l;
        s[(1, 1)] += l;
        s[(2, 2)] += l;
        s
    }

    /// Stored energy per reference volume W(E) = lambda/2 tr(E)^2 + mu E:E, J/m³.
    #[inline]
    pub fn energy_density(&self, e: &Mat3) -> f64 {
        let tr = e.trace();
        0.5 * self.lambda_pa * tr * tr + self.mu_pa * e.component_mul(e).sum()
    }
}

/// Green–Lagrange strain E = (F^T F - I) / 2 of a deformation gradient.
#[inline]
pub fn green_strain(f: &Mat3) -> Mat3 {
    (f.transpose() * f - Mat3::identity()) * 0.5
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn copper_constants() {
        let m = SvkMaterial::copper();
        assert!((m.youngs_modulus_pa() - 1.2e11).abs() < 1.0);
        assert!((m.poisson_ratio() - 0.34).abs() < 1e-14);
        let (e, nu, rho) = (1.2e11_f64, 0.34_f64, 8940.0_f64);
        let c = (e * (1.0 - nu) / (rho * (1.0 + nu) * (1.0 - 2.0 * nu))).sqrt();
        assert!((m.dilatational_wave_speed() - c).abs() < 1e-9 * c);
    }

    #[test]
    fn stress_is_energy_gradient() {
        let m = SvkMaterial::copper();
        let e = Mat3::new(1e-3, 2e-4, -1e-4, 2e-4, -3e-4, 5e-4, -1e-4, 5e-4, 7e-4);
        let s = m.pk2(&e);
        let h = 1e-8;
        for i in 0..3 {
            for j in 0..3 {
                // Symmetric perturbation: dW = S : dE with dE_ij = dE_ji = h/2.
                let mut d = Mat3::zeros();
                d[(i, j)] += 0.5 * h;
                d[(j, i)] += 0.5 * h;
                let num = (m.energy_density(&(e + d)) - m.energy_density(&(e - d))) / (2.0 * h);
                let want = 0.5 * (s[(i, j)] + s[(j, i)]);
                assert!((num - want).abs() < 1e-6 * s.norm(), "{i}{j}: {num} vs {want}");
            }
        }
    }

    #[test]
    fn bad_poisson_is_named() {
        let err = SvkMaterial::from_youngs(8940.0, 1e11, 0.5).unwrap_err();
        assert!(err.to_string().contains("substrate.poisson_ratio"));
    }
}
