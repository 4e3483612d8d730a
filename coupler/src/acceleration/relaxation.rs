//! Relaxation methods: `x_{k+1} = x_k + ω_k r_k` with `ω_k = 1` (none),
//! a constant `ω` or Aitken's dynamic factor.

use super::{dot, relax, residual, Acceleration};

/// Plain fixed-point iteration, `x_{k+1} = x̃_k` (`ω = 1`).
#[derive(Clone, Copy, Debug, Default)]
pub struct NoAcceleration;

impl Acceleration for NoAcceleration {
    fn begin_step(&mut self) {}

    fn next(&mut self, x: &[f64], xt: &[f64], out: &mut [f64]) -> f64 {
        let r = residual(x, xt);
        out.copy_from_slice(xt);
        dot(&r, &r).sqrt()
    }

    fn omega(&self) -> Option<f64> {
        Some(1.0)
    }
}

/// Constant under-relaxation, `x_{k+1} = x_k + ω r_k`.
#[derive(Clone, Copy, Debug)]
pub struct ConstantRelaxation {
    omega: f64,
}

impl ConstantRelaxation {
    /// Relaxation by `omega` (in (0, 1]).
    pub fn new(omega: f64) -> Self {
        Self { omega }
    }
}

impl Acceleration for ConstantRelaxation {
    fn begin_step(&mut self) {}

    fn next(&mut self, x: &[f64], xt: &[f64], out: &mut [f64]) -> f64 {
        let r = residual(x, xt);
        relax(x, &r, self.omega, out);
        dot(&r, &r).sqrt()
    }

    fn omega(&self) -> Option<f64> {
        Some(self.omega)
    }
}

/// Aitken dynamic relaxation: `x_{k+1} = x_k + ω_k r_k` with
/// `ω_k = −ω_{k−1} r_{k−1}·(r_k − r_{k−1}) / ‖r_k − r_{k−1}‖₂²`, the secant
/// factor of the residual along the last update, and `ω_1 = ω_0` at each step.
#[derive(Clone, Debug)]
pub struct Aitken {
    omega0: f64,
    omega: f64,
    /// This step's previous residual.
    prev_r: Option<Vec<f64>>,
}

impl Aitken {
    /// Aitken relaxation starting each step from `omega0` (in (0, 1]).
    pub fn new(omega0: f64) -> Self {
        Self {
            omega0,
            omega: omega0,
            prev_r: None,
        }
    }
}

impl Acceleration for Aitken {
    fn begin_step(&mut self) {
        self.prev_r = None;
        self.omega = self.omega0;
    }

    fn next(&mut self, x: &[f64], xt: &[f64], out: &mut [f64]) -> f64 {
        let r = residual(x, xt);
        if let Some(pr) = &self.prev_r {
            let dr: Vec<f64> = r.iter().zip(pr).map(|(a, b)| a - b).collect();
            let den = dot(&dr, &dr);
            // An unchanged residual gives no secant: keep the last factor.
            if den > 0.0 {
                self.omega = -self.omega * dot(pr, &dr) / den;
            }
        }
        relax(x, &r, self.omega, out);
        let norm = dot(&r, &r).sqrt();
        self.prev_r = Some(r);
        norm
    }

    fn omega(&self) -> Option<f64> {
        Some(self.omega)
    }
}
