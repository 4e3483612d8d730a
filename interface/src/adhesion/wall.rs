//! The LJ wall's linear model over a coupling step.
//!
//! A partitioned step holds the partner where it was at the step's start,
//! and the costly adhesion integral over it is taken once, there. Between
//! integrals a body's adhesion force at node a is modelled as the force at
//! the start plus the plate law's normal stiffness at the node's gap,
//!
//!   F_a(x) = F_a(x0) − k_a e_a (e_a · (x_a − x0_a)),
//!   k_a = −|A_a · e_a| dp_c/dg(max(g_a, a_c / 2)),
//!
//! e_a the unit gap direction (away from the partner), A_a = ∫ N_a n da the
//! node's area vector and a_c the truncated law's equilibrium gap (the floor
//! keeps the stiffness of a node pushed deep into the wall bounded). The
//! model is the gradient of a quadratic energy about x0, so a leapfrog step
//! with it conserves energy as it does without.
//!
//! Both solvers use it. The liquid resolves the stiff wall (a surface node
//! vibrates against it with a period of about 0.15 ps on mesh 1) with cheap
//! bulk substeps inside the coupling step. The elastic substrate applies it
//! within its step: holding the liquid's tractions fixed while its own
//! surface moves under them lets the gap stiffness (8.5e19 Pa/m across a
//! wetted base) act a step late on it, which feeds energy into the copper's
//! surface at every step; on the spreading scene with an affine rezone
//! (steps of 82 fs) the copper's top rippled up by e every 13 ps until the
//! guard stopped the run (README, *The longer steps met a coupling
//! instability*).

use super::{equilibrium_gap_truncated, plate_gap_stiffness_truncated, PreparedPartner};
use fem::Vec3;
use std::collections::BTreeMap;

/// One node's spring of a [`LinearWall`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WallSpring {
    /// The node (the body's own numbering).
    pub node: usize,
    /// Unit gap direction, away from the partner.
    pub direction: Vec3,
    /// Normal stiffness k = −|A · e| dp_c/dg, N/m (negative in the law's
    /// softening tail).
    pub stiffness: f64,
    /// The node's position at the step's start, m.
    pub x0: Vec3,
}

/// The wall's linear model for a body's nodes against one or more partners
/// (module docs). A node near several partners has one spring per partner,
/// in the order they were added.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct LinearWall {
    springs: Vec<WallSpring>,
}

impl LinearWall {
    /// No springs.
    pub fn none() -> Self {
        Self::default()
    }

    /// Adds a spring for each of `nodes` within the cutoff of `partner`
    /// (with a non-zero stiffness), at positions `x` (m) with area vectors
    /// `area` (m², indexed like `x`).
    pub fn add_partner(&mut self, partner: &PreparedPartner, x: &[Vec3], area: &[Vec3], nodes: &[usize]) {
        let law = *partner.law();
        let floor = 0.5 * equilibrium_gap_truncated(&law);
        self.springs.extend(nodes.iter().filter_map(|&n| {
            let (g, e) = partner.gap(x[n])?;
            let k = -area[n].dot(&e).abs() * plate_gap_stiffness_truncated(&law, g.max(floor));
            (k != 0.0).then_some(WallSpring {
                node: n,
                direction: e,
                stiffness: k,
                x0: x[n],
            })
        }));
    }

    /// The springs, in the order they were added.
    pub fn springs(&self) -> &[WallSpring] {
        &self.springs
    }

    /// The spring force k e (e · (x − x0)) of each spring at positions `x`,
    /// N, into `out` (one entry per spring; the model's force is the start
    /// force minus it).
    pub fn spring_forces_into(&self, x: &[Vec3], out: &mut [Vec3]) {
        for (w, f) in self.springs.iter().zip(out) {
            *f = w.direction * (w.stiffness * w.direction.dot(&(x[w.node] - w.x0)));
        }
    }

    /// Subtracts the spring forces at positions `x` from the nodal forces
    /// `f` (N, indexed like `x`), in spring order.
    pub fn subtract_spring_forces(&self, x: &[Vec3], f: &mut [Vec3]) {
        for w in &self.springs {
            f[w.node] -= w.direction * (w.stiffness * w.direction.dot(&(x[w.node] - w.x0)));
        }
    }

    /// The explicit step the springs allow, 2 sqrt(m / k) over the nodes
    /// with the sum of their positive stiffnesses (a bound on the largest
    /// eigenvalue of the summed rank-one stiffnesses), with `mass` the
    /// nodes' lumped masses (kg); infinite without a stiff spring.
    pub fn stable_dt_s(&self, mass: &[f64]) -> f64 {
        let mut k = BTreeMap::<usize, f64>::new();
        for w in self.springs.iter().filter(|w| w.stiffness > 0.0) {
            *k.entry(w.node).or_default() += w.stiffness;
        }
        k.iter().map(|(&n, &k)| 2.0 * (mass[n] / k).sqrt()).fold(f64::INFINITY, f64::min)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::adhesion::{plate_normal_traction_truncated, LjParams, Partner};

    /// Above a rigid plate the model is the plate law's linearisation: a
    /// node moved by 0.01 pm towards the plate sees the force change the
    /// plate law gives over its area, to second order in the move (3.6e-2
    /// at 1 pm, the law's curvature); a node beyond the cutoff gets no
    /// spring.
    #[test]
    fn the_springs_are_the_plate_laws_linearisation() {
        let law = LjParams::WATER_COPPER.with_cutoff(1.5e-9);
        let plate = PreparedPartner::new(
            &law,
            &Partner::Plate {
                point: Vec3::zeros(),
                normal: Vec3::z(),
            },
        )
        .unwrap();
        let a0 = equilibrium_gap_truncated(&law);
        let x = vec![Vec3::new(0.0, 0.0, 1.05 * a0), Vec3::new(1e-9, 0.0, 2.0e-9)];
        let area = vec![Vec3::new(0.0, 0.0, -0.64e-18); 2];
        let mut wall = LinearWall::none();
        wall.add_partner(&plate, &x, &area, &[0, 1]);
        assert_eq!(wall.springs().len(), 1, "the node beyond the cutoff has no spring");
        let d = 1e-14;
        let moved = vec![x[0] - Vec3::z() * d, x[1]];
        let mut f = vec![Vec3::zeros(); 2];
        wall.subtract_spring_forces(&moved, &mut f);
        let exact = 0.64e-18 * (plate_normal_traction_truncated(&law, 1.05 * a0 - d) - plate_normal_traction_truncated(&law, 1.05 * a0));
        assert!((f[0].z - exact).abs() < 1e-3 * exact.abs(), "{:e} against {exact:e}", f[0].z);
        assert_eq!((f[0].x, f[0].y, f[1]), (0.0, 0.0, Vec3::zeros()));
        let m = [3.4e-24, 1.0];
        let k = wall.springs()[0].stiffness;
        assert_eq!(wall.stable_dt_s(&m), 2.0 * (m[0] / k).sqrt());
    }
}
