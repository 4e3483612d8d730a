//! The least squares `min_α ‖V α + r‖₂` of IQN-ILS, by Householder QR of `V`
//! with a filter against (nearly) linearly dependent columns.
//!
//! The columns are taken in the given order (newest first). With the `p`
//! columns kept so far factored as `Q R`, the next column `v` is reflected by
//! `Qᵀ`; the norm `σ` of its rows `p..` is the norm of the part of `v`
//! orthogonal to the kept columns. If `σ < QR_FILTER ‖v‖₂` the column is
//! dropped for this solve, otherwise a Householder reflector maps those rows
//! to `(∓σ, 0, …)` and the column joins `R`. The kept columns `V_K = Q R`
//! then give `α_K` from `R α_K = −(Qᵀ r)_{0..p}` by back substitution.
//!
//! Deciding column by column matters: a column that is dependent up to a
//! tiny remainder would, if factored, make that remainder's direction look
//! available to every later column.

use nalgebra::{DMatrix, DVector};

/// Relative threshold of the QR filter: a column whose part orthogonal to
/// the kept ones is below this fraction of its norm is dropped.
pub const QR_FILTER: f64 = 1e-10;

/// Solution of [`filtered_least_squares`].
#[derive(Clone, Debug, PartialEq)]
pub struct FilteredSolution {
    /// One coefficient per column of `V`; `None` for a column the filter
    /// dropped (a zero column included).
    pub alpha: Vec<Option<f64>>,
    /// Number of dropped columns.
    pub dropped: usize,
}

/// Solves `min_α ‖V α + r‖₂` over the columns of `V` that pass the QR filter
/// (see the module docs), each of the length of `r`.
pub fn filtered_least_squares(columns: &[&[f64]], r: &[f64]) -> FilteredSolution {
    let n = r.len();
    let m = columns.len();
    // Unit Householder vectors: reflector i is I − 2 h hᵀ on rows i.. .
    let mut reflectors: Vec<DVector<f64>> = Vec::with_capacity(m.min(n));
    let mut rmat = DMatrix::<f64>::zeros(m.min(n), m.min(n));
    let mut kept = Vec::with_capacity(m.min(n));
    for (ci, col) in columns.iter().enumerate() {
        assert_eq!(col.len(), n, "column {ci} has the wrong length");
        let mut u = DVector::from_column_slice(col);
        let norm0 = u.norm();
        let p = reflectors.len();
        if norm0 == 0.0 || p == n {
            continue;
        }
        apply_reflectors(&reflectors, &mut u);
        let tail = u.rows(p, n - p);
        let sigma = tail.norm();
        if sigma < QR_FILTER * norm0 {
            continue;
        }
        // Reflect onto −sign(u_p) σ e_p so that h_0 = u_p + sign(u_p) σ
        // does not cancel.
        let beta = if tail[0] >= 0.0 { -sigma } else { sigma };
        let mut h = tail.clone_owned();
        h[0] -= beta;
        let hn = h.norm();
        h /= hn;
        for i in 0..p {
            rmat[(i, p)] = u[i];
        }
        rmat[(p, p)] = beta;
        reflectors.push(h);
        kept.push(ci);
    }
    let p = kept.len();
    let mut b = DVector::from_column_slice(r);
    apply_reflectors(&reflectors, &mut b);
    let rhs = -b.rows(0, p);
    let alpha_kept = rmat
        .view((0, 0), (p, p))
        .solve_upper_triangular(&rhs)
        .expect("R has a nonzero diagonal: every kept column passed the filter");
    let mut alpha = vec![None; m];
    for (k, &ci) in kept.iter().enumerate() {
        alpha[ci] = Some(alpha_kept[k]);
    }
    FilteredSolution { alpha, dropped: m - p }
}

/// `y ← Qᵀ y`: the reflectors in the order they were made.
fn apply_reflectors(reflectors: &[DVector<f64>], y: &mut DVector<f64>) {
    let n = y.len();
    for (i, h) in reflectors.iter().enumerate() {
        let mut rows = y.rows_mut(i, n - i);
        let s = h.dot(&rows);
        rows.axpy(-2.0 * s, h, 1.0);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Deterministic uniform numbers in [-1, 1) (SplitMix64).
    struct Rng(u64);

    impl Rng {
        fn next(&mut self) -> f64 {
            self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
            let mut z = self.0;
            z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
            z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
            z ^= z >> 31;
            (z >> 11) as f64 / (1u64 << 52) as f64 - 1.0
        }

        fn vector(&mut self, n: usize) -> Vec<f64> {
            (0..n).map(|_| self.next()).collect()
        }
    }

    /// `min ‖V α + r‖` from the normal equations `VᵀV α = −Vᵀ r` (Cholesky).
    fn normal_equations(columns: &[&[f64]], r: &[f64]) -> Vec<f64> {
        let v = DMatrix::from_fn(r.len(), columns.len(), |i, j| columns[j][i]);
        let rhs = -(v.transpose() * DVector::from_column_slice(r));
        let chol = (v.transpose() * &v).cholesky().expect("well-conditioned");
        chol.solve(&rhs).iter().copied().collect()
    }

    fn assert_close(qr: &[f64], ne: &[f64]) {
        let scale = ne.iter().fold(0.0f64, |a, x| a.max(x.abs()));
        for (a, b) in qr.iter().zip(ne) {
            assert!((a - b).abs() <= 1e-10 * scale, "QR {qr:?} vs normal equations {ne:?}");
        }
    }

    #[test]
    fn matches_the_normal_equations_on_a_random_problem() {
        let mut rng = Rng(7);
        let (n, m) = (30, 6);
        let cols: Vec<Vec<f64>> = (0..m).map(|_| rng.vector(n)).collect();
        let r = rng.vector(n);
        let refs: Vec<&[f64]> = cols.iter().map(|c| c.as_slice()).collect();
        let sol = filtered_least_squares(&refs, &r);
        assert_eq!(sol.dropped, 0);
        let qr: Vec<f64> = sol.alpha.iter().map(|a| a.expect("kept")).collect();
        assert_close(&qr, &normal_equations(&refs, &r));
        // The residual of the fit is orthogonal to every column.
        let fit: Vec<f64> = (0..n).map(|i| r[i] + (0..m).map(|j| qr[j] * cols[j][i]).sum::<f64>()).collect();
        for c in &cols {
            let d: f64 = c.iter().zip(&fit).map(|(a, b)| a * b).sum();
            assert!(d.abs() < 1e-12, "Vᵀ(Vα + r) = {d:e}");
        }

        // A combination of two kept columns, inserted among them, is dropped
        // and the others solve the problem without it.
        let dependent: Vec<f64> = (0..n).map(|i| 0.3 * cols[0][i] - 1.2 * cols[2][i]).collect();
        let mut with: Vec<&[f64]> = refs.clone();
        with.insert(4, &dependent);
        let sol = filtered_least_squares(&with, &r);
        assert_eq!(sol.dropped, 1);
        assert_eq!(sol.alpha[4], None);
        let qr: Vec<f64> = sol.alpha.iter().flatten().copied().collect();
        assert_close(&qr, &normal_equations(&refs, &r));
    }

    #[test]
    fn filter_drops_dependent_columns() {
        let a = [1.0, 0.0, 0.0];
        let b = [2.0, 0.0, 0.0];
        let c = [0.0, 1.0, 0.0];
        let sol = filtered_least_squares(&[&a, &b, &c], &[-1.0, -2.0, 5.0]);
        assert_eq!(sol.dropped, 1);
        assert_eq!(sol.alpha[1], None);
        assert!((sol.alpha[0].unwrap() - 1.0).abs() < 1e-14);
        assert!((sol.alpha[2].unwrap() - 2.0).abs() < 1e-14);
    }

    #[test]
    fn filter_decides_against_the_kept_columns_only() {
        // b is a up to 1e-12: dropped. c is then orthogonal to all that is
        // kept and must stay, although it is in the span of a and b.
        let a = [1.0, 0.0, 0.0];
        let b = [1.0, 1e-12, 0.0];
        let c = [0.0, 1.0, 0.0];
        let sol = filtered_least_squares(&[&a, &b, &c], &[-1.0, -2.0, 5.0]);
        assert_eq!(sol.alpha, vec![Some(1.0), None, Some(2.0)]);
        // Zero columns and columns beyond the dimension are dropped too.
        let z = [0.0; 3];
        let e3 = [0.0, 0.0, 1.0];
        let sol = filtered_least_squares(&[&z, &a, &c, &e3, &b], &[-1.0, -2.0, 5.0]);
        assert_eq!(sol.dropped, 2);
        assert_eq!((sol.alpha[0], sol.alpha[4]), (None, None));
        assert!((sol.alpha[3].unwrap() + 5.0).abs() < 1e-14);
    }
}
