//! Interface quasi-Newton with inverse least squares (IQN-ILS).
//!
//! From the residuals `r_i` and answers `x̃_i` of the iterations so far it
//! builds the difference columns `ΔV_i = r_{i+1} − r_i`, `ΔW_i = x̃_{i+1} − x̃_i`
//! and takes `x_{k+1} = x̃_k + W α` with `α = argmin ‖V α + r_k‖₂`. For an
//! affine map every pair satisfies `ΔW_i = J ΔX_i` and `ΔV_i = (J − I) ΔX_i`
//! (`J` its Jacobian, `ΔX_i` the iterate differences), so `V α = −r_k` makes
//! `x_k + ΔX α` the fixed point and `x̃_k + W α` equals it.

use super::qr::filtered_least_squares;
use super::{dot, relax, residual, Acceleration};
use std::collections::VecDeque;

/// One step's difference columns, oldest first.
#[derive(Clone, Debug, Default)]
struct Columns {
    /// Residual differences `ΔV`.
    v: Vec<Vec<f64>>,
    /// Answer differences `ΔW`.
    w: Vec<Vec<f64>>,
}

/// IQN-ILS with a QR filter and reuse of past steps' columns.
///
/// Columns enter the least squares newest first: this step's, then those of
/// the last `reuse_steps` steps that produced columns, newest step first. A
/// step that converged before making a column (at its first or second
/// iteration) does not displace older ones. The first iteration of a step
/// without any column relaxes with `omega0`.
#[derive(Clone, Debug)]
pub struct IqnIls {
    omega0: f64,
    reuse_steps: usize,
    /// This step's columns.
    current: Columns,
    /// Columns of earlier steps, newest step first, at most `reuse_steps`.
    reused: VecDeque<Columns>,
    /// This step's previous residual and answer.
    prev: Option<(Vec<f64>, Vec<f64>)>,
    /// Whether the last update was a quasi-Newton one (not relaxation).
    quasi_newton: bool,
    /// Columns fitted and filtered out in the last update.
    columns: usize,
    filtered: usize,
}

impl IqnIls {
    /// IQN-ILS relaxing by `omega0` (in (0, 1]) while it has no column and
    /// keeping the columns of `reuse_steps` past steps.
    pub fn new(omega0: f64, reuse_steps: usize) -> Self {
        Self {
            omega0,
            reuse_steps,
            current: Columns::default(),
            reused: VecDeque::new(),
            prev: None,
            quasi_newton: false,
            columns: 0,
            filtered: 0,
        }
    }
}

impl Acceleration for IqnIls {
    fn begin_step(&mut self) {
        let finished = std::mem::take(&mut self.current);
        if self.reuse_steps > 0 && !finished.v.is_empty() {
            self.reused.push_front(finished);
            self.reused.truncate(self.reuse_steps);
        }
        self.prev = None;
        self.quasi_newton = false;
        self.columns = 0;
        self.filtered = 0;
    }

    fn next(&mut self, x: &[f64], xt: &[f64], out: &mut [f64]) -> f64 {
        assert_eq!(x.len(), out.len());
        let r = residual(x, xt);
        let rnorm = dot(&r, &r).sqrt();
        if let Some((pr, pxt)) = &self.prev {
            self.current.v.push(r.iter().zip(pr).map(|(a, b)| a - b).collect());
            self.current.w.push(xt.iter().zip(pxt).map(|(a, b)| a - b).collect());
        }
        let (v, w): (Vec<&[f64]>, Vec<&[f64]>) = std::iter::once(&self.current)
            .chain(&self.reused)
            .flat_map(|c| c.v.iter().zip(&c.w).rev())
            .map(|(v, w)| (v.as_slice(), w.as_slice()))
            .unzip();
        self.columns = v.len();
        if v.is_empty() {
            self.quasi_newton = false;
            self.filtered = 0;
            relax(x, &r, self.omega0, out);
        } else {
            self.quasi_newton = true;
            let sol = filtered_least_squares(&v, &r);
            self.filtered = sol.dropped;
            out.copy_from_slice(xt);
            for (a, wi) in sol.alpha.iter().zip(&w) {
                if let Some(a) = a {
                    for (o, wv) in out.iter_mut().zip(wi.iter()) {
                        *o += a * wv;
                    }
                }
            }
        }
        self.prev = Some((r, xt.to_vec()));
        rnorm
    }

    fn omega(&self) -> Option<f64> {
        (!self.quasi_newton).then_some(self.omega0)
    }

    fn columns(&self) -> usize {
        self.columns
    }

    fn filtered(&self) -> usize {
        self.filtered
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `H_s(x) = A x + b_s`: a fixed diagonal `A` with eigenvalues in
    /// [-1.6, 0.6] (plain iteration diverges) and a forcing that drifts
    /// slowly from step to step, as a coupling's interface does.
    struct Drifting {
        lam: Vec<f64>,
        b0: Vec<f64>,
    }

    impl Drifting {
        fn new(n: usize) -> Self {
            // Eigenvalues not evenly spaced, so no two steps' columns align.
            let lam = (0..n).map(|i| -1.6 + 2.2 * ((i as f64 + 0.5) / n as f64).powf(1.3)).collect();
            let b0 = (0..n).map(|i| 1.0 + i as f64).collect();
            Self { lam, b0 }
        }

        fn answer(&self, step: usize, x: &[f64]) -> Vec<f64> {
            let t = step as f64;
            (0..x.len())
                .map(|i| self.lam[i] * x[i] + self.b0[i] * (1.0 + 0.05 * t) + 0.3 * (0.7 * t + i as f64).sin())
                .collect()
        }
    }

    /// Runs `steps` coupling steps of `updates` updates each from the previous
    /// step's last iterate; calls `check(step, update, acc, r_before, r_after)`
    /// after every update with the residual norms around it.
    fn run(n: usize, reuse: usize, steps: usize, updates: usize, mut check: impl FnMut(usize, usize, &IqnIls, f64, f64)) {
        let map = Drifting::new(n);
        let mut acc = IqnIls::new(0.5, reuse);
        let mut x = vec![0.0; n];
        let mut out = vec![0.0; n];
        for step in 1..=steps {
            acc.begin_step();
            for update in 1..=updates {
                let before = acc.next(&x, &map.answer(step, &x), &mut out);
                x.copy_from_slice(&out);
                let r = residual(&x, &map.answer(step, &x));
                check(step, update, &acc, before, dot(&r, &r).sqrt());
            }
        }
    }

    #[test]
    fn reuse_keeps_the_columns_of_exactly_the_last_steps() {
        // Four updates a step make three columns (the first has no previous
        // residual). The last update of step s fits this step's three plus
        // three from each of min(s − 1, reuse) earlier steps.
        for reuse in [0, 1, 2, 3] {
            run(24, reuse, 7, 4, |step, update, acc, _, _| {
                let earlier = 3 * (step - 1).min(reuse);
                assert_eq!(acc.columns(), update - 1 + earlier, "reuse {reuse}, step {step}, update {update}");
                assert_eq!(acc.omega().is_none(), acc.columns() > 0);
            });
        }
    }

    #[test]
    fn reused_columns_that_span_make_the_first_update_exact() {
        // n = 6 unknowns, two columns a step: the first update of step 4 has
        // 2 × min(3, reuse) reused columns and is the exact (affine) Newton
        // step only if they span all 6 directions, i.e. for reuse >= 3.
        for (reuse, exact) in [(2, false), (3, true), (4, true)] {
            run(6, reuse, 4, 3, |step, update, acc, before, after| {
                if step == 4 && update == 1 {
                    assert_eq!(acc.filtered(), 0, "reuse {reuse}");
                    let ratio = after / before;
                    assert_eq!(ratio < 1e-9, exact, "reuse {reuse}: ‖r‖ {before:e} -> {after:e}");
                }
            });
        }
    }

    #[test]
    fn without_reuse_a_step_starts_from_relaxation() {
        run(6, 0, 3, 3, |_, update, acc, _, _| {
            assert_eq!(acc.columns(), update - 1);
            let expected = if update == 1 { Some(0.5) } else { None };
            assert_eq!(acc.omega(), expected);
        });
    }
}
