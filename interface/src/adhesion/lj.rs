//! The 12-6 Lennard-Jones law (2.6), its surface form psi (2.11)–(2.12), the
//! radial moment G used by every closed form, the cutoff, and coarse-graining.

use super::AdhesionError;

/// Parameters of the Lennard-Jones surface–surface adhesion law between a
/// phase k (the phase that feels the traction, usually the liquid) and a
/// phase l (its partner, usually the solid). All SI.
///
/// The paper's water–copper values are [`LjParams::WATER_COPPER`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LjParams {
    /// LJ equilibrium distance sigma_0 (the minimum of phi, eq. 2.6), m.
    pub sigma_m: f64,
    /// LJ well depth epsilon, J.
    pub epsilon_j: f64,
    /// Number density beta_k of the phase that feels the traction, 1/m^3.
    pub beta_k_per_m3: f64,
    /// Number density beta_l of the partner phase, 1/m^3.
    pub beta_l_per_m3: f64,
    /// Interaction cutoff radius r_c, m: surface points farther apart than
    /// r_c do not interact (psi is truncated, not shifted). `f64::INFINITY`
    /// switches the cutoff off (the closed forms of the paper integrate to
    /// infinity). See [`LjParams::DEFAULT_CUTOFF_SIGMAS`] for the default.
    pub cutoff_m: f64,
}

impl LjParams {
    /// Default cutoff in units of sigma_0: r_c = 5 sigma_0 (1.525 nm for
    /// water–copper).
    ///
    /// Why 5: the plate traction the truncation removes is
    /// 2 pi a beta_k beta_l G(r_c), about 0.43 (a / sigma_0) (sigma_0 / r_c)^4
    /// times the law's largest attractive traction; at the equilibrium gap
    /// that is 6.8e-4 of it (the gap moves by 4.4e-5 of itself) and at a 1 nm
    /// gap 3.5e-3. The truncated work of adhesion is 4.3 % below the
    /// untruncated one ([`crate::adhesion::work_of_adhesion_truncated`] gives
    /// the exact value, and the wetting calibration uses that one). Doubling
    /// r_c (1.1 % on W, 4e-5 on the traction) would make each target see four times
    /// as many partner faces.
    pub const DEFAULT_CUTOFF_SIGMAS: f64 = 5.0;

    /// The paper's water (k = liquid) on copper (l = solid) law (seed §4):
    /// sigma_0 = 3.05e-10 m, epsilon = 8.4725e-21 J, beta_L = 3.33e28 m^-3,
    /// beta_S = 8.47e28 m^-3, cutoff 5 sigma_0.
    pub const WATER_COPPER: LjParams = LjParams {
        sigma_m: 3.05e-10,
        epsilon_j: 8.4725e-21,
        beta_k_per_m3: 3.33e28,
        beta_l_per_m3: 8.47e28,
        cutoff_m: Self::DEFAULT_CUTOFF_SIGMAS * 3.05e-10,
    };

    /// A law with the default cutoff (5 sigma_0), validated.
    pub fn new(sigma_m: f64, epsilon_j: f64, beta_k_per_m3: f64, beta_l_per_m3: f64) -> Result<Self, AdhesionError> {
        let law = LjParams {
            sigma_m,
            epsilon_j,
            beta_k_per_m3,
            beta_l_per_m3,
            cutoff_m: Self::DEFAULT_CUTOFF_SIGMAS * sigma_m,
        };
        law.validate()?;
        Ok(law)
    }

    /// The same law with another cutoff radius, m (`f64::INFINITY` for none).
    pub fn with_cutoff(self, cutoff_m: f64) -> Self {
        LjParams { cutoff_m, ..self }
    }

    /// The same law without a cutoff (`cutoff_m = infinity`).
    pub fn untruncated(self) -> Self {
        self.with_cutoff(f64::INFINITY)
    }

    /// Checks every parameter is finite and positive and that the cutoff is
    /// beyond the equilibrium gap (at least 1.5 sigma_0).
    pub fn validate(&self) -> Result<(), AdhesionError> {
        let positive = |name: &'static str, value: f64, unit: &'static str| {
            if value.is_finite() && value > 0.0 {
                Ok(())
            } else {
                Err(AdhesionError::Parameter {
                    name,
                    value,
                    range: format!("finite and > 0 {unit}"),
                })
            }
        };
        positive("sigma_m", self.sigma_m, "m")?;
        positive("epsilon_j", self.epsilon_j, "J")?;
        positive("beta_k_per_m3", self.beta_k_per_m3, "1/m^3")?;
        positive("beta_l_per_m3", self.beta_l_per_m3, "1/m^3")?;
        if self.cutoff_m.is_nan() || self.cutoff_m < 1.5 * self.sigma_m {
            return Err(AdhesionError::Parameter {
                name: "cutoff_m",
                value: self.cutoff_m,
                range: format!(">= 1.5 sigma_0 = {:e} m, or infinity", 1.5 * self.sigma_m),
            });
        }
        Ok(())
    }

    /// beta_k beta_l, 1/m^6.
    pub fn beta_product(&self) -> f64 {
        self.beta_k_per_m3 * self.beta_l_per_m3
    }

    /// The 12-6 LJ pair potential (2.6), J: phi(r) = eps [(s0/r)^12 - 2 (s0/r)^6],
    /// minimum -eps at r = sigma_0. `r` in m.
    pub fn phi(&self, r_m: f64) -> f64 {
        let q6 = (self.sigma_m / r_m).powi(6);
        self.epsilon_j * (q6 * q6 - 2.0 * q6)
    }

    /// The surface potential psi(s) (2.12), J:
    /// psi(s) = (2/3) eps [(1/6)(s0/s)^12 - (s0/s)^6], the closed form of
    /// (2.11) psi(s) = s^-3 \int_s^inf phi(r) r^2 dr. `s` in m.
    pub fn psi(&self, s_m: f64) -> f64 {
        self.epsilon_j * psi_reduced(s_m / self.sigma_m)
    }

    /// psi truncated at the cutoff: psi(s) for s < r_c, 0 beyond. J.
    pub fn psi_truncated(&self, s_m: f64) -> f64 {
        if s_m < self.cutoff_m {
            self.psi(s_m)
        } else {
            0.0
        }
    }

    /// G(s) = \int_s^inf psi(t) t dt in closed form, J m^2:
    /// G(s) = eps [s0^12 s^-10 / 90 - s0^6 s^-4 / 6].
    ///
    /// It is the radial moment of every planar integral: over a disc of
    /// radius rho about the foot point of a target at height h,
    /// \int psi(|s|) da = 2 pi [G(h) - G(sqrt(h^2 + rho^2))].
    pub fn g(&self, s_m: f64) -> f64 {
        self.epsilon_j * self.sigma_m * self.sigma_m * g_reduced(s_m / self.sigma_m)
    }

    /// G of the truncated psi: G(s) - G(r_c) for s < r_c, 0 beyond. J m^2.
    pub fn g_truncated(&self, s_m: f64) -> f64 {
        if s_m < self.cutoff_m {
            self.g(s_m) - self.g(self.cutoff_m)
        } else {
            0.0
        }
    }

    /// The coarse-grained law at scale factor `eta >= 1` (the seed's eta,
    /// its ref. \[14\]; eta = 1 returns the law unchanged).
    ///
    /// Each coarse-grained particle stands for eta^3 molecules, so lengths
    /// grow and densities fall:
    ///
    /// sigma_0 -> eta sigma_0, r_c -> eta r_c, beta -> beta / eta^3 (both
    /// phases), epsilon -> eta^2 epsilon.
    ///
    /// The energy scale is chosen so that eps beta_k beta_l sigma_0^4, and with it
    /// the work of adhesion per unit area W (the quantity that, with the
    /// surface tensions, sets the contact angle), is unchanged. Everything
    /// else follows by similarity: the equilibrium gap and the range grow by
    /// eta, tractions fall by eta (p'(eta a) = p(a) / eta), so a droplet
    /// eta times larger can be meshed with eta times larger elements and
    /// still resolve the gap. (The seed quotes eta = 2.215 for a 5 um droplet
    /// without stating its scaling rule; here eta is the length factor.)
    pub fn coarse_grained(&self, eta: f64) -> Result<Self, AdhesionError> {
        if !(eta.is_finite() && eta >= 1.0) {
            return Err(AdhesionError::Parameter {
                name: "coarse_graining_eta",
                value: eta,
                range: "finite and >= 1 (1 = molecular scale)".into(),
            });
        }
        let eta3 = eta * eta * eta;
        Ok(LjParams {
            sigma_m: eta * self.sigma_m,
            epsilon_j: eta * eta * self.epsilon_j,
            beta_k_per_m3: self.beta_k_per_m3 / eta3,
            beta_l_per_m3: self.beta_l_per_m3 / eta3,
            cutoff_m: eta * self.cutoff_m,
        })
    }

    /// The traction scale eps beta_k beta_l sigma_0^3, Pa: every traction of the
    /// law is this times a function of lengths in units of sigma_0.
    pub fn traction_scale(&self) -> f64 {
        self.epsilon_j * self.beta_product() * self.sigma_m.powi(3)
    }
}

impl Default for LjParams {
    fn default() -> Self {
        Self::WATER_COPPER
    }
}

/// psi / eps as a function of x = s / sigma_0.
#[inline]
pub(crate) fn psi_reduced(x: f64) -> f64 {
    let i2 = 1.0 / (x * x);
    let i6 = i2 * i2 * i2;
    (2.0 / 3.0) * (i6 * i6 / 6.0 - i6)
}

/// G / (eps sigma_0^2) as a function of x = s / sigma_0.
#[inline]
pub(crate) fn g_reduced(x: f64) -> f64 {
    g_reduced_inv2(1.0 / (x * x))
}

/// G / (eps sigma_0^2) as a function of 1 / x^2.
#[inline]
pub(crate) fn g_reduced_inv2(i2: f64) -> f64 {
    let i4 = i2 * i2;
    let i10 = i4 * i4 * i2;
    i10 / 90.0 - i4 / 6.0
}
