//! Acceleration of implicit coupling iterations: one type per method behind
//! the [`Acceleration`] trait, chosen by the scene through [`from_config`].
//!
//! All methods work on one flat, already scaled vector (the coupling iterate,
//! see `schemes`). In iteration `k` of a coupling step the participants get
//! the iterate `x_k` and answer `x̃_k = H(x_k)`; the fixed-point residual is
//! `r_k = x̃_k − x_k`, and a method computes the next iterate `x_{k+1}`:
//!
//! * [`NoAcceleration`]: `x_{k+1} = x̃_k`, plain fixed-point iteration.
//! * [`ConstantRelaxation`]: `x_{k+1} = x_k + ω r_k` with `ω` the scene's
//!   `relaxation`.
//! * [`Aitken`]: `x_{k+1} = x_k + ω_k r_k` with Aitken's Δ² factor
//!   `ω_k = −ω_{k−1} r_{k−1}·(r_k − r_{k−1}) / ‖r_k − r_{k−1}‖₂²`, restarting
//!   from `ω_1 = relaxation` at every step (and kept when `r_k = r_{k−1}`).
//! * [`IqnIls`]: interface quasi-Newton with inverse least squares. The
//!   difference columns `ΔV_i = r_{i+1} − r_i` and `ΔW_i = x̃_{i+1} − x̃_i` are
//!   ordered newest first: this step's, then those of the last `reuse_steps`
//!   steps that produced any (newest step first). With `V`, `W` the matrices
//!   of these columns the update is
//!   `α = argmin_α ‖V α + r_k‖₂`, `x_{k+1} = x̃_k + W α`:
//!   the residual change `V α` that best cancels `r_k`, applied through the
//!   answers' changes. For an affine `H` the update is exact (`x_{k+1}` is
//!   the fixed point) once the columns of `V` span the residual space.
//!   Without columns (the first iteration of a step, nothing reused) it
//!   relaxes with `ω = relaxation`. The least squares is solved by Householder
//!   QR of `V` with a filter ([`qr::filtered_least_squares`]): a column whose
//!   part orthogonal to the newer kept ones is below [`qr::QR_FILTER`] of its
//!   norm is (nearly) linearly dependent and left out of that update.
//!
//! Everything is sequential and deterministic: no parallel reductions, the
//! same inputs give bitwise the same iterates.

mod iqn_ils;
pub mod qr;
mod relaxation;

pub use iqn_ils::IqnIls;
pub use relaxation::{Aitken, ConstantRelaxation, NoAcceleration};

use interface::scene;

/// A method that turns the answers of a coupling iteration into the next
/// iterate. Call [`Acceleration::begin_step`] at the start of each coupling
/// step and [`Acceleration::next`] once per iteration that is not the last.
pub trait Acceleration {
    /// Starts a new coupling step: forgets this step's history (IQN-ILS keeps
    /// the columns of the last `reuse_steps` steps).
    fn begin_step(&mut self);

    /// Computes the next iterate `out = x_{k+1}` from `x = x_k` and
    /// `xt = x̃_k`, all three of the same length. Returns `‖r_k‖₂`.
    fn next(&mut self, x: &[f64], xt: &[f64], out: &mut [f64]) -> f64;

    /// The relaxation factor `ω` of the last [`Acceleration::next`] of this
    /// step (the one the first would use right after
    /// [`Acceleration::begin_step`]); `None` after a quasi-Newton update.
    fn omega(&self) -> Option<f64>;

    /// Difference columns the last [`Acceleration::next`] fitted (this
    /// step's and reused ones, before the filter); 0 for relaxation methods.
    fn columns(&self) -> usize {
        0
    }

    /// Columns the QR filter left out of the last [`Acceleration::next`]; 0
    /// for relaxation methods.
    fn filtered(&self) -> usize {
        0
    }
}

/// The method `kind` with relaxation factor `relaxation` (constant, or the
/// start of Aitken's and of IQN-ILS's first iteration; in (0, 1]) and IQN-ILS
/// reuse of `reuse_steps` past steps' columns.
pub fn from_config(kind: scene::Acceleration, relaxation: f64, reuse_steps: usize) -> Box<dyn Acceleration> {
    match kind {
        scene::Acceleration::None => Box::new(NoAcceleration),
        scene::Acceleration::Constant => Box::new(ConstantRelaxation::new(relaxation)),
        scene::Acceleration::Aitken => Box::new(Aitken::new(relaxation)),
        scene::Acceleration::IqnIls => Box::new(IqnIls::new(relaxation, reuse_steps)),
    }
}

/// `r = xt − x`.
fn residual(x: &[f64], xt: &[f64]) -> Vec<f64> {
    assert_eq!(x.len(), xt.len());
    xt.iter().zip(x).map(|(a, b)| a - b).collect()
}

/// `out = x + ω r`.
fn relax(x: &[f64], r: &[f64], omega: f64, out: &mut [f64]) {
    assert_eq!(x.len(), out.len());
    for ((o, xi), ri) in out.iter_mut().zip(x).zip(r) {
        *o = xi + omega * ri;
    }
}

/// Sequential dot product (fixed summation order).
fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Fixed point of the affine map H(x) = A x + b with a stiff A; returns
    /// the iterations each method needs to reach ‖r‖ < 1e-10.
    fn iterations(kind: scene::Acceleration, omega: f64) -> usize {
        let n = 8;
        // Eigenvalues spread over [-1.6, 0.6]: plain iteration diverges.
        let lam: Vec<f64> = (0..n).map(|i| -1.6 + 2.2 * i as f64 / (n - 1) as f64).collect();
        let b: Vec<f64> = (0..n).map(|i| 1.0 + i as f64).collect();
        let h = |x: &[f64]| -> Vec<f64> { (0..n).map(|i| lam[i] * x[i] + b[i]).collect() };
        let mut acc = from_config(kind, omega, 0);
        acc.begin_step();
        let mut x = vec![0.0; n];
        let mut out = vec![0.0; n];
        for k in 1..=500 {
            let xt = h(&x);
            let r = acc.next(&x, &xt, &mut out);
            if r < 1e-10 {
                return k;
            }
            x.copy_from_slice(&out);
        }
        500
    }

    #[test]
    fn quasi_newton_and_aitken_beat_constant_relaxation() {
        let c = iterations(scene::Acceleration::Constant, 0.5);
        let a = iterations(scene::Acceleration::Aitken, 0.5);
        let q = iterations(scene::Acceleration::IqnIls, 0.5);
        assert!(q < a && a < c, "IQN-ILS {q}, Aitken {a}, constant {c}");
        // Linear problem in 8 unknowns: IQN-ILS is exact after n + 1 updates.
        assert!(q <= 10, "IQN-ILS took {q}");
        assert_eq!(iterations(scene::Acceleration::None, 1.0), 500, "plain iteration must diverge here");
    }

    #[test]
    fn relaxation_factors_are_reported() {
        let (x, xt) = ([1.0, 2.0], [3.0, 0.0]);
        let mut out = [0.0; 2];
        let mut none = from_config(scene::Acceleration::None, 0.5, 0);
        none.begin_step();
        assert_eq!(none.omega(), Some(1.0));
        assert_eq!(none.next(&x, &xt, &mut out), 8f64.sqrt());
        assert_eq!(out, xt);
        let mut constant = from_config(scene::Acceleration::Constant, 0.25, 0);
        constant.begin_step();
        constant.next(&x, &xt, &mut out);
        assert_eq!((out, constant.omega()), ([1.5, 1.5], Some(0.25)));
        // Aitken on the scalar map H(x) = 2 - x, r = 2 - 2x: from x = 0 with
        // ω = 1/4 the secant gives the exact factor 1/2 and the fixed point 1.
        let mut aitken = from_config(scene::Acceleration::Aitken, 0.25, 0);
        aitken.begin_step();
        let mut y = [0.0];
        let mut o = [0.0];
        aitken.next(&y, &[2.0 - y[0]], &mut o);
        y = o;
        aitken.next(&y, &[2.0 - y[0]], &mut o);
        assert_eq!(aitken.omega(), Some(0.5));
        assert_eq!(o, [1.0]);
        aitken.begin_step();
        assert_eq!(aitken.omega(), Some(0.25));
    }
}
