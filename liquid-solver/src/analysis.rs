//! Fitting a damped oscillation `s(t) = C + A e^{-beta t} cos(omega t + phi)`
//! to a sampled signal, for the oscillating-drop validation (Rayleigh
//! frequency, Lamb damping).
//!
//! Variable projection: for fixed `(beta, omega)` the model is linear in
//! `(C, B1, B2)` with `s = C + e^{-beta t} (B1 cos omega t + B2 sin omega t)`,
//! solved by least squares; the residual is then minimised over
//! `(beta, omega)` with Nelder–Mead, started from zero-crossing and peak
//! estimates.

use nalgebra::{Complex, Matrix3, Vector3};

/// Result of [`fit_damped_oscillation`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DampedFit {
    /// Angular frequency omega of the damped oscillation, rad/s.
    pub omega_rad_per_s: f64,
    /// Amplitude decay rate beta, 1/s.
    pub decay_rate_per_s: f64,
    /// Initial amplitude A (signal units).
    pub amplitude: f64,
    /// Phase phi, rad.
    pub phase_rad: f64,
    /// Offset C (signal units).
    pub offset: f64,
    /// Root-mean-square residual over the RMS of `s - C`.
    pub relative_rms_residual: f64,
    /// Zero-crossing estimate of the period used as the start, s.
    pub crossing_period_s: f64,
}

impl DampedFit {
    /// Period of the damped oscillation 2 pi / omega, s.
    pub fn period_s(&self) -> f64 {
        2.0 * std::f64::consts::PI / self.omega_rad_per_s
    }
}

/// Fits `C + A e^{-beta t} cos(omega t + phi)` to samples `(t, s)`. Returns
/// `None` with fewer than three zero crossings of `s - mean(s)` (under about
/// one period), or when the fit fails.
pub fn fit_damped_oscillation(t: &[f64], s: &[f64]) -> Option<DampedFit> {
    assert_eq!(t.len(), s.len());
    if t.len() < 8 {
        return None;
    }
    let mean = s.iter().sum::<f64>() / s.len() as f64;
    // Zero crossings of s - mean, linearly interpolated.
    let mut crossings = Vec::new();
    for i in 1..s.len() {
        let (a, b) = (s[i - 1] - mean, s[i] - mean);
        if a == 0.0 || a * b < 0.0 {
            crossings.push(t[i - 1] + (t[i] - t[i - 1]) * a / (a - b));
        }
    }
    if crossings.len() < 3 {
        return None;
    }
    let half = (crossings[crossings.len() - 1] - crossings[0]) / (crossings.len() - 1) as f64;
    let period0 = 2.0 * half;
    let omega0 = std::f64::consts::PI / half;
    // Peaks |s - mean| between successive crossings: ln|peak| against t.
    let mut pts = Vec::new();
    for w in crossings.windows(2) {
        let (i0, i1) = (t.partition_point(|&x| x < w[0]), t.partition_point(|&x| x < w[1]));
        if let Some(i) = (i0..i1).max_by(|&a, &b| (s[a] - mean).abs().total_cmp(&(s[b] - mean).abs())) {
            pts.push((t[i], (s[i] - mean).abs().ln()));
        }
    }
    let beta0 = if pts.len() >= 2 {
        let n = pts.len() as f64;
        let (mt, my) = (pts.iter().map(|p| p.0).sum::<f64>() / n, pts.iter().map(|p| p.1).sum::<f64>() / n);
        let sxy: f64 = pts.iter().map(|p| (p.0 - mt) * (p.1 - my)).sum();
        let sxx: f64 = pts.iter().map(|p| (p.0 - mt).powi(2)).sum();
        (-sxy / sxx).max(0.0)
    } else {
        0.0
    };
    let t0 = t[0];
    let residual = |beta: f64, omega: f64| -> (f64, Vector3<f64>) { linear_part(t, s, t0, beta, omega) };
    // Nelder–Mead over (beta, omega) scaled by omega0.
    let f = |p: [f64; 2]| residual(p[0] * omega0, p[1] * omega0).0;
    let start = [beta0 / omega0, 1.0];
    let best = nelder_mead(f, start, [0.02, 0.02], 400);
    let (beta, omega) = (best[0] * omega0, best[1] * omega0);
    let (rss, c) = residual(beta, omega);
    let amp = (c[1] * c[1] + c[2] * c[2]).sqrt();
    let phase = (-c[2]).atan2(c[1]);
    let var: f64 = s.iter().map(|x| (x - c[0]).powi(2)).sum::<f64>();
    if !(omega > 0.0 && amp > 0.0 && var > 0.0) {
        return None;
    }
    Some(DampedFit {
        omega_rad_per_s: omega,
        decay_rate_per_s: beta,
        amplitude: amp,
        phase_rad: phase,
        offset: c[0],
        relative_rms_residual: (rss / var).sqrt(),
        crossing_period_s: period0,
    })
}

/// Least squares of `s ≈ C + e^{-beta (t - t0)} (B1 cos omega (t - t0) + B2 sin omega (t - t0))`:
/// residual sum of squares and `(C, B1, B2)`. Amplitudes refer to `t0`.
fn linear_part(t: &[f64], s: &[f64], t0: f64, beta: f64, omega: f64) -> (f64, Vector3<f64>) {
    let mut ata = Matrix3::zeros();
    let mut atb = Vector3::zeros();
    let basis = |ti: f64| {
        let tau = ti - t0;
        let e = (-beta * tau).exp();
        Vector3::new(1.0, e * (omega * tau).cos(), e * (omega * tau).sin())
    };
    for (&ti, &si) in t.iter().zip(s) {
        let b = basis(ti);
        ata += b * b.transpose();
        atb += b * si;
    }
    let c = ata.lu().solve(&atb).unwrap_or_else(Vector3::zeros);
    let rss = t.iter().zip(s).map(|(&ti, &si)| (si - basis(ti).dot(&c)).powi(2)).sum();
    (rss, c)
}

/// Minimal 2-D Nelder–Mead.
fn nelder_mead(f: impl Fn([f64; 2]) -> f64, start: [f64; 2], step: [f64; 2], iters: usize) -> [f64; 2] {
    let mut simplex = [start, [start[0] + step[0], start[1]], [start[0], start[1] + step[1]]];
    let mut vals = simplex.map(&f);
    for _ in 0..iters {
        let mut idx = [0, 1, 2];
        idx.sort_by(|&a, &b| vals[a].total_cmp(&vals[b]));
        simplex = idx.map(|i| simplex[i]);
        vals = idx.map(|i| vals[i]);
        let size = ((simplex[1][0] - simplex[0][0]).abs() + (simplex[2][0] - simplex[0][0]).abs())
            .max((simplex[1][1] - simplex[0][1]).abs() + (simplex[2][1] - simplex[0][1]).abs());
        if size < 1e-12 {
            break;
        }
        let c = [(simplex[0][0] + simplex[1][0]) / 2.0, (simplex[0][1] + simplex[1][1]) / 2.0];
        let at = |k: f64| [c[0] + k * (simplex[2][0] - c[0]), c[1] + k * (simplex[2][1] - c[1])];
        let r = at(-1.0);
        let fr = f(r);
        if fr < vals[0] {
            let e = at(-2.0);
            let fe = f(e);
            if fe < fr {
                simplex[2] = e;
                vals[2] = fe;
            } else {
                simplex[2] = r;
                vals[2] = fr;
            }
        } else if fr < vals[1] {
            simplex[2] = r;
            vals[2] = fr;
        } else {
            let k = if fr < vals[2] { -0.5 } else { 0.5 };
            let ct = at(k);
            let fc = f(ct);
            if fc < vals[2].min(fr) {
                simplex[2] = ct;
                vals[2] = fc;
            } else {
                for i in 1..3 {
                    simplex[i] = [(simplex[i][0] + simplex[0][0]) / 2.0, (simplex[i][1] + simplex[0][1]) / 2.0];
                    vals[i] = f(simplex[i]);
                }
            }
        }
    }
    let mut best = 0;
    for i in 1..3 {
        if vals[i] < vals[best] {
            best = i;
        }
    }
    simplex[best]
}

/// The linear normal mode `l` of a free viscous drop in vacuum (Reid 1960,
/// Chandrasekhar 1961 §98): the complex rate `s` of `e^{s t}` in units of
/// `sqrt(gamma / (rho R^3))`, for the Ohnesorge number `Oh = mu / sqrt(rho gamma R)`.
///
/// With the potential part `A r^l P_l` and the poloidal part
/// `B curl curl(r i_l(q r) P_l)`, `q^2 = s / nu` (`nu = Oh` in these units),
/// the stress-free and Laplace conditions at `r = 1` give
///
/// ```text
/// [s + 2 Oh l(l-1) + l(l-1)(l+2)/s] [q^2 + 2(l^2 + l - 1) - 2G]
///     = 2 (l-1) l (l+1) [2 Oh (G - 1) + (l-1)(l+2)/s],     G = q i_l'(q) / i_l(q),
/// ```
///
/// solved by Newton's method from Lamb's approximation
/// `s = -(l-1)(2l+1) Oh + i sqrt(l(l-1)(l+2))`. For `Oh -> 0` the damping is
/// Lamb's `(l-1)(2l+1) nu / R^2`; at `Oh = 0.01` it is 5 % lower (the vortical
/// surface layer). Returns `None` if Newton does not converge (overdamped modes,
/// `Oh` above about 0.77 for `l = 2`).
pub fn free_drop_normal_mode(l: u32, ohnesorge: f64) -> Option<Complex<f64>> {
    if l < 2 || ohnesorge <= 0.0 {
        return None;
    }
    let lf = l as f64;
    let det = |s: Complex<f64>| -> Complex<f64> {
        let q = (s / ohnesorge).sqrt();
        let g = q * bessel_i_ratio(l, q) + lf;
        let m11 = s + 2.0 * ohnesorge * lf * (lf - 1.0) + lf * (lf - 1.0) * (lf + 2.0) / s;
        m11 * (q * q + 2.0 * (lf * lf + lf - 1.0) - g * 2.0)
            - (2.0 * (lf - 1.0) * lf * (lf + 1.0)) * ((g - 1.0) * (2.0 * ohnesorge) + (lf - 1.0) * (lf + 2.0) / s)
    };
    let mut s = Complex::new(-(lf - 1.0) * (2.0 * lf + 1.0) * ohnesorge, (lf * (lf - 1.0) * (lf + 2.0)).sqrt());
    for _ in 0..100 {
        let d = det(s);
        let h = s.norm() * 1e-7;
        let step = d / ((det(s + h) - d) / h);
        s -= step;
        if !(s.re.is_finite() && s.im.is_finite()) {
            return None;
        }
        if step.norm() < 1e-13 * s.norm() {
            return (s.im > 0.0).then_some(s);
        }
    }
    None
}

/// The analytic references of a free drop's l = 2 oscillation, for the
/// oscillating-drop validation: Rayleigh's period `T = 2 pi / sqrt(8 gamma /
/// (rho R^3))`, Lamb's decay rate `beta = 5 nu / R^2` and the exact linear
/// normal mode of the viscous drop ([`free_drop_normal_mode`]), which Lamb's
/// rate approximates for Oh -> 0. The standalone run and `coupler bench`
/// both compare their fits ([`fit_damped_oscillation`]) with these.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct OscillationReference {
    /// Ohnesorge number `mu / sqrt(rho gamma R)`.
    pub ohnesorge: f64,
    /// Rayleigh's l = 2 period, s.
    pub rayleigh_period_s: f64,
    /// Lamb's l = 2 amplitude decay rate, 1/s.
    pub lamb_decay_rate_per_s: f64,
    /// The viscous normal mode's (period s, decay rate 1/s); None where it
    /// is overdamped.
    pub normal_mode: Option<(f64, f64)>,
}

impl OscillationReference {
    /// The references for surface tension `gamma` (N/m), viscosity `mu`
    /// (Pa s), density `rho` (kg/m^3) and radius `r` (m).
    pub fn new(gamma: f64, mu: f64, rho: f64, r: f64) -> Self {
        let unit = (gamma / (rho * r.powi(3))).sqrt();
        let ohnesorge = mu / (rho * gamma * r).sqrt();
        Self {
            ohnesorge,
            rayleigh_period_s: 2.0 * std::f64::consts::PI / (8.0 * gamma / (rho * r.powi(3))).sqrt(),
            lamb_decay_rate_per_s: 5.0 * mu / (rho * r * r),
            normal_mode: free_drop_normal_mode(2, ohnesorge).map(|s| (2.0 * std::f64::consts::PI / (s.im * unit), -s.re * unit)),
        }
    }

    /// The fitted period against Rayleigh's, relative.
    pub fn period_error(&self, fit: &DampedFit) -> f64 {
        fit.period_s() / self.rayleigh_period_s - 1.0
    }

    /// The fitted decay rate against Lamb's, relative.
    pub fn decay_error(&self, fit: &DampedFit) -> f64 {
        fit.decay_rate_per_s / self.lamb_decay_rate_per_s - 1.0
    }

    /// The fitted period against the normal mode's, relative.
    pub fn period_error_vs_normal_mode(&self, fit: &DampedFit) -> Option<f64> {
        self.normal_mode.map(|(t, _)| fit.period_s() / t - 1.0)
    }

    /// The fitted decay rate against the normal mode's, relative.
    pub fn decay_error_vs_normal_mode(&self, fit: &DampedFit) -> Option<f64> {
        self.normal_mode.map(|(_, b)| fit.decay_rate_per_s / b - 1.0)
    }
}

/// `i_{l+1}(z) / i_l(z)` for the modified spherical Bessel functions, by the
/// continued fraction of the recurrence `i_l - i_{l+2} = (2l+3)/z i_{l+1}`:
/// `r_l = 1 / ((2l+3)/z + r_{l+1})`, evaluated backwards from a depth well
/// beyond |z| (convergent for every z).
fn bessel_i_ratio(l: u32, z: Complex<f64>) -> Complex<f64> {
    let depth = (z.norm() as u32 + 60).max(100);
    let mut r = Complex::new(0.0, 0.0);
    for k in (l..l + depth).rev() {
        r = Complex::new(1.0, 0.0) / ((2.0 * k as f64 + 3.0) / z + r);
    }
    r
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn recovers_a_damped_cosine() {
        let (omega, beta) = (5.6e10, 1.0e9);
        let t: Vec<f64> = (0..3000).map(|i| i as f64 * 2e-13).collect();
        let s: Vec<f64> = t
            .iter()
            .map(|&t| 0.01 + 0.3 * (-beta * t).exp() * (omega * t + 0.4).cos() + 1e-4 * (7.3e11 * t).sin())
            .collect();
        let fit = fit_damped_oscillation(&t, &s).unwrap();
        assert!((fit.omega_rad_per_s / omega - 1.0).abs() < 1e-4, "{fit:?}");
        assert!((fit.decay_rate_per_s / beta - 1.0).abs() < 1e-2, "{fit:?}");
        assert!((fit.amplitude - 0.3).abs() < 1e-3 && (fit.offset - 0.01).abs() < 1e-4);
    }

    #[test]
    fn bessel_ratio_matches_the_power_series() {
        // i_3 / i_2 from the power series, at z = 1 and z = 3 + 4i.
        assert!((bessel_i_ratio(2, Complex::new(1.0, 0.0)) - Complex::new(0.140_646_825_733_228_45, 0.0)).norm() < 1e-13);
        assert!(
            (bessel_i_ratio(2, Complex::new(3.0, 4.0)) - Complex::new(0.572_816_406_774_140_9, 0.349_435_388_850_149_4)).norm() < 1e-13
        );
    }

    #[test]
    fn normal_mode_of_a_free_drop() {
        // Small Oh: Lamb's damping and Rayleigh's frequency.
        let s = free_drop_normal_mode(2, 1e-4).unwrap();
        assert!((s.im / 8f64.sqrt() - 1.0).abs() < 1e-5 && (-s.re / 5e-4 - 1.0).abs() < 0.01, "{s}");
        // Oh = 0.01: 5 % below Lamb, frequency 0.1 % below Rayleigh.
        let s = free_drop_normal_mode(2, 0.01).unwrap();
        assert!(
            (-s.re / 0.05 - 0.9482).abs() < 0.001 && (s.im / 8f64.sqrt() - 0.99905).abs() < 1e-4,
            "{s}"
        );
        // The l = 2 mode is overdamped above Oh of about 0.77.
        assert!(free_drop_normal_mode(2, 0.7).is_some());
        assert!(free_drop_normal_mode(2, 0.9).is_none_or(|s| s.im < 1e-6));
    }

    #[test]
    fn too_short_a_signal_is_refused() {
        let t: Vec<f64> = (0..100).map(|i| i as f64 * 1e-3).collect();
        let s: Vec<f64> = t.iter().map(|&t| (2.0 * t).cos()).collect();
        assert!(fit_damped_oscillation(&t, &s).is_none());
    }
}
