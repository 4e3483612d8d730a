//! The solver's own plain configuration, built from a scene plan by
//! [`crate::build`] (or by hand in tests).

use crate::Vec3;
pub use interface::scene::LiquidMaterial;

/// Surface tensions of the discrete surface energy (eq. 3.37).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CapillarityConfig {
    /// Liquid–gas surface tension gamma_GL, N/m.
    pub gamma_gl_n_per_m: f64,
    /// Net wetting tension gamma_w = gamma_LS - gamma_GS on wetted faces, N/m
    /// (unused while every face weight is 0, as for a free drop).
    pub gamma_w_n_per_m: f64,
    /// Gauss points per side of each face's wetted-area rule
    /// (`interface::adhesion::WettedAreaRule`; 1: the face's centroid).
    pub wetted_area_points: usize,
}

/// How the time step is chosen.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum TimeStepChoice {
    /// `safety_factor` times the stable estimate of [`crate::StableTimeStep`].
    Auto {
        /// Fraction of the stable step, in (0, 1].
        safety_factor: f64,
    },
    /// A fixed step, s.
    Fixed {
        /// The step, s.
        dt_s: f64,
    },
}

/// Everything the liquid solver needs besides the mesh.
#[derive(Clone, Debug, PartialEq)]
pub struct LiquidConfig {
    /// The liquid.
    pub material: LiquidMaterial,
    /// Surface tension.
    pub capillarity: CapillarityConfig,
    /// Time step choice.
    pub time_step: TimeStepChoice,
    /// Uniform initial velocity, m/s.
    pub initial_velocity_m_per_s: Vec3,
    /// The run stops (guard "runaway kinetic energy") when the kinetic
    /// energy exceeds this multiple of the energy available to the liquid
    /// (initial kinetic + stored + surface energy plus the work of external
    /// forces). Physically the kinetic energy can never exceed 1 times it.
    pub runaway_energy_factor: f64,
}

impl LiquidConfig {
    /// Paper water with gamma_GL = 0.0728 N/m and an automatic step at half
    /// the stable estimate; a convenient base for tests.
    pub fn water() -> Self {
        Self {
            material: LiquidMaterial::WATER,
            capillarity: CapillarityConfig {
                gamma_gl_n_per_m: 0.0728,
                gamma_w_n_per_m: 0.0,
                wetted_area_points: 1,
            },
            time_step: TimeStepChoice::Auto { safety_factor: 0.5 },
            initial_velocity_m_per_s: Vec3::zeros(),
            runaway_energy_factor: 2.0,
        }
    }

    /// Checks the invariants the solver relies on. A scene plan always
    /// satisfies them (its keys are validated when it is read), so a
    /// violation is a programming error.
    ///
    /// # Panics
    /// On a non-positive density or bulk modulus, a negative viscosity or
    /// surface tension, a safety factor outside (0, 1], a non-positive fixed
    /// step, a non-finite velocity or a runaway factor below 1.
    pub fn assert_valid(&self) {
        let m = &self.material;
        let positive = |v: f64| v.is_finite() && v > 0.0;
        let non_negative = |v: f64| v.is_finite() && v >= 0.0;
        assert!(
            positive(m.density_kg_per_m3) && positive(m.bulk_modulus_pa),
            "liquid material {m:?}"
        );
        assert!(non_negative(m.viscosity_pa_s), "liquid viscosity {}", m.viscosity_pa_s);
        assert!(non_negative(self.capillarity.gamma_gl_n_per_m), "{:?}", self.capillarity);
        assert!(self.capillarity.gamma_w_n_per_m.is_finite(), "{:?}", self.capillarity);
        assert!(
            (1..=interface::adhesion::MAX_WETTED_AREA_POINTS).contains(&self.capillarity.wetted_area_points),
            "{:?}",
            self.capillarity
        );
        match self.time_step {
            TimeStepChoice::Auto { safety_factor } => assert!(safety_factor > 0.0 && safety_factor <= 1.0, "safety factor {safety_factor}"),
            TimeStepChoice::Fixed { dt_s } => assert!(positive(dt_s), "fixed time step {dt_s}"),
        }
        assert!(self.initial_velocity_m_per_s.iter().all(|v| v.is_finite()));
        assert!(self.runaway_energy_factor >= 1.0 && self.runaway_energy_factor.is_finite());
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn water_is_valid() {
        LiquidConfig::water().assert_valid();
    }

    #[test]
    #[should_panic(expected = "safety factor")]
    fn bad_values_are_caught() {
        let mut c = LiquidConfig::water();
        c.time_step = TimeStepChoice::Auto { safety_factor: 1.5 };
        c.assert_valid();
    }

    #[test]
    fn water_wave_speed() {
        assert!((LiquidMaterial::WATER.wave_speed_m_per_s() - 1483.24).abs() < 0.01);
    }
}
