//! Static equilibrium and stability of the elastic substrate.
//!
//! * [`solve_static`]: Newton's method on f_int(x) + f_ext(x) = 0 over the
//!   free directions, with the exact bulk tangent (see
//!   `elastic::element_tangent`) and the membrane tangent by central
//!   differences of its exact forces. Follower tractions enter the residual
//!   exactly; their (small) load stiffness is left out of the tangent, which
//!   costs iterations, not accuracy. By default it refuses an equilibrium
//!   that is unstable (a negative pivot in the last step's LDL^T factors):
//!   the substrate's static start then fails with what to change instead
//!   of a slab that buckles during the run.
//! * [`tangent_inertia`]: the numbers of negative, zero and positive
//!   eigenvalues of the reduced tangent stiffness (Sylvester's law of
//!   inertia on its LDL^T factors). A state is stable when none is negative.
//!
//! Both factor the reduced stiffness in skyline (profile) storage after a
//! reverse Cuthill–McKee ordering of the nodes, which keeps the profile of
//! the paper's substrate small enough to factor in seconds.

use crate::elastic::ElasticSubstrate;
use crate::{SolidError, Vec3};
use std::collections::VecDeque;

/// Options of the Newton solver.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StaticOptions {
    /// Stop when the residual norm is below this fraction of the load
    /// scale (the largest of the external, internal and reaction force norms).
    pub relative_tolerance: f64,
    /// Maximum Newton iterations.
    pub max_iterations: usize,
    /// Refuse an equilibrium whose tangent stiffness has a negative
    /// eigenvalue (an unstable one: a Gurtin–Murdoch surface stress too
    /// compressive for the bulk on this mesh), read from the inertia of the
    /// last Newton step's factors at no extra cost. On by default; studies
    /// of the instability itself turn it off.
    pub require_stable: bool,
}

impl Default for StaticOptions {
    fn default() -> Self {
        Self {
            relative_tolerance: 1e-10,
            max_iterations: 30,
            require_stable: true,
        }
    }
}

/// Outcome of a static solve.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StaticReport {
    /// Newton iterations taken.
    pub iterations: usize,
    /// Final residual norm, N.
    pub residual_n: f64,
    /// The load scale the tolerance was relative to, N.
    pub scale_n: f64,
}

/// Inertia of a symmetric matrix: counts of negative, zero and positive eigenvalues.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize)]
pub struct Inertia {
    /// Negative eigenvalues.
    pub negative: usize,
    /// Zero (to round-off) eigenvalues.
    pub zero: usize,
    /// Positive eigenvalues.
    pub positive: usize,
}

/// A symmetric matrix in skyline (profile) storage: column j holds rows
/// `first[j]..=j`. Factored in place as U^T D U with U unit upper triangular.
#[derive(Clone, Debug)]
pub struct Skyline {
    first: Vec<usize>,
    start: Vec<usize>,
    data: Vec<f64>,
    diag: Vec<f64>,
}

impl Skyline {
    /// An all-zero matrix with the given first row of each column.
    pub fn new(first: Vec<usize>) -> Self {
        let mut start = Vec::with_capacity(first.len() + 1);
        let mut s = 0;
        for (j, &f) in first.iter().enumerate() {
            start.push(s);
            s += j - f + 1;
        }
        start.push(s);
        let n = first.len();
        Self {
            first,
            start,
            data: vec![0.0; s],
            diag: vec![0.0; n],
        }
    }

    /// Dimension.
    pub fn n(&self) -> usize {
        self.first.len()
    }

    /// Number of stored entries (the profile).
    pub fn profile(&self) -> usize {
        self.data.len()
    }

    /// Adds `v` to entry (i, j) and (j, i); requires `first[max(i, j)] <= min(i, j)`.
    #[inline]
    pub fn add(&mut self, i: usize, j: usize, v: f64) {
        let (r, c) = if i <= j { (i, j) } else { (j, i) };
        debug_assert!(r >= self.first[c]);
        self.data[self.start[c] + r - self.first[c]] += v;
    }

    #[inline]
    fn col(&self, j: usize) -> &[f64] {
        &self.data[self.start[j]..self.start[j + 1]]
    }

    /// Factors A = U^T D U in place (no pivoting). Returns false on a zero pivot.
    pub fn factor(&mut self) -> bool {
        let n = self.n();
        for j in 0..n {
            let fj = self.first[j];
            let sj = self.start[j];
            // g_ij = a_ij - sum_r u_ri g_rj, for i in fj..j (in place).
            for i in fj..j {
                let fi = self.first[i];
                let lo = fi.max(fj);
                let mut dot = 0.0;
                if lo < i {
                    let ci = &self.data[self.start[i] + lo - fi..self.start[i] + i - fi];
                    let cj = &self.data[sj + lo - fj..sj + i - fj];
                    dot = ci.iter().zip(cj).map(|(a, b)| a * b).sum();
                }
                self.data[sj + i - fj] -= dot;
            }
            // u_ij = g_ij / d_i ; d_j = a_jj - sum_i u_ij g_ij.
            let mut d = self.data[sj + j - fj];
            for i in fj..j {
                let g = self.data[sj + i - fj];
                let u = g / self.diag[i];
                d -= u * g;
                self.data[sj + i - fj] = u;
            }
            if d == 0.0 || !d.is_finite() {
                return false;
            }
            self.diag[j] = d;
            self.data[sj + j - fj] = 1.0;
        }
        true
    }

    /// Inertia from the factored D (call after [`Skyline::factor`]).
    pub fn inertia(&self, zero_tol: f64) -> Inertia {
        let scale = self.diag.iter().fold(0.0_f64, |a, d| a.max(d.abs()));
        let mut out = Inertia::default();
        for d in &self.diag {
            if d.abs() <= zero_tol * scale {
                out.zero += 1;
            } else if *d < 0.0 {
                out.negative += 1;
            } else {
                out.positive += 1;
            }
        }
        out
    }

    /// Solves A x = b with the factors (in place).
    pub fn solve(&self, b: &mut [f64]) {
        let n = self.n();
        for j in 0..n {
            let fj = self.first[j];
            let c = self.col(j);
            let s: f64 = c[..j - fj].iter().zip(&b[fj..j]).map(|(u, y)| u * y).sum();
            b[j] -= s;
        }
        for j in 0..n {
            b[j] /= self.diag[j];
        }
        for j in (0..n).rev() {
            let fj = self.first[j];
            let xj = b[j];
            let c = self.col(j);
            for (r, u) in (fj..j).zip(&c[..j - fj]) {
                b[r] -= u * xj;
            }
        }
    }
}

/// Reduced degrees of freedom: per node, the free basis and the first dof index.
struct Dofs {
    basis: Vec<Vec<Vec3>>,
    offset: Vec<usize>,
    n: usize,
    first: Vec<usize>,
}

/// Reverse Cuthill–McKee order of the nodes over the element graph.
fn rcm(n_nodes: usize, elements: &[[usize; 8]]) -> Vec<usize> {
    let mut adj: Vec<Vec<usize>> = vec![Vec::new(); n_nodes];
    for e in elements {
        for &a in e {
            for &b in e {
                if a != b {
                    adj[a].push(b);
                }
            }
        }
    }
    for l in &mut adj {
        l.sort_unstable();
        l.dedup();
    }
    let mut order = Vec::with_capacity(n_nodes);
    let mut seen = vec![false; n_nodes];
    let mut by_degree: Vec<usize> = (0..n_nodes).collect();
    by_degree.sort_by_key(|&i| (adj[i].len(), i));
    for &s in &by_degree {
        if seen[s] {
            continue;
        }
        let mut q = VecDeque::from([s]);
        seen[s] = true;
        while let Some(v) = q.pop_front() {
            order.push(v);
            let mut nb: Vec<usize> = adj[v].iter().copied().filter(|&w| !seen[w]).collect();
            nb.sort_by_key(|&w| (adj[w].len(), w));
            for w in nb {
                seen[w] = true;
                q.push_back(w);
            }
        }
    }
    order.reverse();
    order
}

fn dofs(sub: &ElasticSubstrate) -> Dofs {
    let mesh = sub.mesh();
    let order = rcm(mesh.n_nodes(), &mesh.elements);
    let basis: Vec<Vec<Vec3>> = sub.constraints().iter().map(|c| c.free_basis()).collect();
    let mut offset = vec![0; mesh.n_nodes()];
    let mut n = 0;
    for &node in &order {
        offset[node] = n;
        n += basis[node].len();
    }
    // first[j]: the smallest dof coupled to dof j.
    let mut first: Vec<usize> = (0..n).collect();
    for e in &mesh.elements {
        let lo = e.iter().filter(|&&a| !basis[a].is_empty()).map(|&a| offset[a]).min();
        if let Some(lo) = lo {
            for &a in e {
                for k in 0..basis[a].len() {
                    let j = offset[a] + k;
                    first[j] = first[j].min(lo);
                }
            }
        }
    }
    Dofs { basis, offset, n, first }
}

/// Assembles the reduced tangent Q^T K Q at the substrate's current state.
fn assemble(sub: &ElasticSubstrate, d: &Dofs) -> Skyline {
    let mut k = Skyline::new(d.first.clone());
    let mesh = sub.mesh();
    let mut add_block = |nodes: &[usize], ke: &dyn Fn(usize, usize) -> f64| {
        for (a, &na) in nodes.iter().enumerate() {
            for (b, &nb) in nodes.iter().enumerate() {
                if d.offset[na] > d.offset[nb] {
                    continue; // upper triangle only; diagonal blocks handled below
                }
                for (p, qa) in d.basis[na].iter().enumerate() {
                    for (r, qb) in d.basis[nb].iter().enumerate() {
                        let i = d.offset[na] + p;
                        let j = d.offset[nb] + r;
                        if na == nb && i > j {
                            continue;
                        }
                        let mut v = 0.0;
                        for s in 0..3 {
                            for t in 0..3 {
                                v += qa[s] * ke(3 * a + s, 3 * b + t) * qb[t];
                            }
                        }
                        k.add(i, j, v);
                    }
                }
            }
        }
    };
    for e in 0..mesh.n_elements() {
        let ke = sub.element_tangent_now(e);
        add_block(&mesh.elements[e], &|r, c| ke[(r, c)]);
    }
    for (nodes, km) in sub.membrane_tangents_now() {
        add_block(&nodes, &|r, c| km[(r, c)]);
    }
    k
}

/// Newton iteration to static equilibrium under the loads in force, from
/// the current positions; leaves the substrate at rest in equilibrium.
pub fn solve_static(sub: &mut ElasticSubstrate, opts: StaticOptions) -> Result<StaticReport, SolidError> {
    let d = dofs(sub);
    let n_nodes = sub.mesh().n_nodes();
    let x = sub.positions().to_vec();
    sub.set_static_positions(x)?;
    let mut scale = 0.0_f64;
    let mut previous = f64::INFINITY;
    // Inertia of the last factored tangent (one Newton increment from the
    // equilibrium found).
    let mut inertia = None;
    for it in 0..=opts.max_iterations {
        let r = sub.residual();
        let res = r.iter().map(|v| v.norm_squared()).sum::<f64>().sqrt();
        let fint = sub.internal_forces_now().iter().map(|v| v.norm_squared()).sum::<f64>().sqrt();
        let fext = sub.total_external_force().norm();
        scale = scale.max(fint).max(fext).max(f64::MIN_POSITIVE);
        // Converged, or stalled at the round-off floor of the absolute
        // positions (eps |x| / h in the strain) far below the loads.
        if res <= opts.relative_tolerance * scale || (res < 1e-6 * scale && res > 0.5 * previous) {
            if opts.require_stable {
                let inertia = match inertia {
                    Some(i) => i,
                    None => tangent_inertia(sub)?,
                };
                if inertia.negative > 0 {
                    return Err(SolidError::Static(format!(
                        "the substrate's equilibrium under its surface stress is unstable: its tangent stiffness has {} negative \
                         eigenvalue(s) (a Gurtin-Murdoch instability: the surface stress is too compressive for the bulk at this \
                         mesh size); raise substrate.youngs_modulus_pa, make substrate.mu_s_n_per_m less negative, or use coarser \
                         substrate.divisions",
                        inertia.negative
                    )));
                }
            }
            return Ok(StaticReport {
                iterations: it,
                residual_n: res,
                scale_n: scale,
            });
        }
        if it == opts.max_iterations {
            return Err(SolidError::Static(format!(
                "no convergence in {} Newton iterations: residual {res:e} N against tolerance {:e} N",
                opts.max_iterations,
                opts.relative_tolerance * scale
            )));
        }
        previous = res;
        let mut k = assemble(sub, &d);
        if !k.factor() {
            return Err(SolidError::Static(
                "singular tangent stiffness (a rigid-body mode is not constrained?)".into(),
            ));
        }
        inertia = Some(k.inertia(1e-13));
        let mut b = vec![0.0; d.n];
        for i in 0..n_nodes {
            for (p, q) in d.basis[i].iter().enumerate() {
                b[d.offset[i] + p] = q.dot(&r[i]);
            }
        }
        k.solve(&mut b);
        let mut x = sub.positions().to_vec();
        for i in 0..n_nodes {
            for (p, q) in d.basis[i].iter().enumerate() {
                x[i] += q * b[d.offset[i] + p];
            }
        }
        sub.set_static_positions(x)?;
    }
    unreachable!("the loop returns")
}

/// Inertia of the reduced tangent stiffness at the current state.
pub fn tangent_inertia(sub: &ElasticSubstrate) -> Result<Inertia, SolidError> {
    let d = dofs(sub);
    let mut k = assemble(sub, &d);
    if !k.factor() {
        return Err(SolidError::Static("zero pivot in the tangent stiffness".into()));
    }
    Ok(k.inertia(1e-13))
}

/// Profile size (stored entries) of the reduced tangent, for diagnostics.
pub fn tangent_profile(sub: &ElasticSubstrate) -> usize {
    let d = dofs(sub);
    Skyline::new(d.first).profile()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn skyline_solves_and_counts_inertia() {
        // A small symmetric indefinite tridiagonal-plus matrix.
        let a = [
            [4.0, 1.0, 0.0, 0.0],
            [1.0, -3.0, 2.0, 0.0],
            [0.0, 2.0, 5.0, 1.0],
            [0.0, 0.0, 1.0, 2.0],
        ];
        let mut s = Skyline::new(vec![0, 0, 1, 2]);
        for i in 0..4 {
            for j in i..4 {
                if a[i][j] != 0.0 {
                    s.add(i, j, a[i][j]);
                }
            }
        }
        assert!(s.factor());
        let inertia = s.inertia(1e-14);
        assert_eq!((inertia.negative, inertia.positive), (1, 3));
        let mut b = [1.0, 2.0, 3.0, 4.0];
        let want = b;
        s.solve(&mut b);
        for i in 0..4 {
            let ax: f64 = (0..4).map(|j| a[i][j] * b[j]).sum();
            assert!((ax - want[i]).abs() < 1e-12);
        }
    }
}
