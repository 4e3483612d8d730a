//! Convergence measures of implicit coupling iterations: one type per
//! measure behind [`ConvergenceMeasure`].
//!
//! After iteration `k` each side has its answer and three states to compare
//! it with ([`SideStates`]): the iterate it answered (for an iterated side),
//! its previous answer and its state at the step's start `x_n`. A measure
//! turns them into a change, a tolerance and a scale ([`Measurement`]):
//!
//! * [`RelativePositionChange`]: `‖Δx‖₂ <= rel_tol ‖x − x_n‖₂ + abs_tol √N`
//!   over the interface positions (rigid: the pose point), with `Δx` the
//!   answer minus the side's reference and `N` its node count (at least 1).
//!   The change is scaled by the change over the step because the absolute
//!   positions are nanometres while a step moves them by femtometres.
//! * [`TractionChange`]: `‖Δt‖₂ <= rel_tol ‖t‖₂` over the nodal tractions
//!   (rigid: the resultant force), with `Δt` the answer minus the previous
//!   answer.
//!
//! A measure holds for the iteration when it holds on both sides; its
//! reported residual ([`Verdict`]) is the largest `change / scale` over them.

use super::positions_of;
use interface::exchange::{Geometry, InterfaceState};

/// One side's states after a coupling iteration.
#[derive(Clone, Copy, Debug)]
pub struct SideStates<'a> {
    /// This iteration's answer.
    pub answer: &'a InterfaceState,
    /// What the position change is taken against: the iterate the side
    /// answered if it is iterated (the change is then the fixed-point
    /// residual `x̃ − x`), its previous answer otherwise.
    pub reference: &'a InterfaceState,
    /// The previous iteration's answer (the step's start at iteration 1).
    pub previous: &'a InterfaceState,
    /// The state at the start of the step, `x_n`.
    pub start: &'a InterfaceState,
}

/// One measure on one side: it holds when `change <= tolerance`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Measurement {
    /// The change between iterations (a norm).
    pub change: f64,
    /// The largest change accepted.
    pub tolerance: f64,
    /// What the change is reported relative to.
    pub scale: f64,
}

impl Measurement {
    /// Whether the change is within the tolerance.
    pub fn converged(&self) -> bool {
        self.change <= self.tolerance
    }

    /// `change / scale`; infinite for a change against a zero scale, 0 when
    /// both are zero.
    pub fn relative(&self) -> f64 {
        if self.scale > 0.0 {
            self.change / self.scale
        } else if self.change > 0.0 {
            f64::INFINITY
        } else {
            0.0
        }
    }
}

/// A convergence criterion of one quantity of a side.
pub trait ConvergenceMeasure {
    /// Measures `side`'s answer against its reference states.
    fn measure(&self, side: &SideStates) -> Measurement;
}

/// Relative change of the interface positions,
/// `‖x̃ − x_ref‖₂ <= rel_tol ‖x̃ − x_n‖₂ + abs_tol √N`.
#[derive(Clone, Copy, Debug)]
pub struct RelativePositionChange {
    /// `rel_tol`.
    pub relative_tolerance: f64,
    /// `abs_tol`, m per node.
    pub absolute_tolerance_m: f64,
}

impl ConvergenceMeasure for RelativePositionChange {
    fn measure(&self, side: &SideStates) -> Measurement {
        let change = position_change(side.answer, side.reference);
        let scale = position_change(side.answer, side.start);
        let n = side.answer.node_count().max(1) as f64;
        Measurement {
            change,
            tolerance: self.relative_tolerance * scale + self.absolute_tolerance_m * n.sqrt(),
            scale,
        }
    }
}

/// Relative change of the interface tractions, `‖t̃ − t_prev‖₂ <= rel_tol ‖t̃‖₂`.
#[derive(Clone, Copy, Debug)]
pub struct TractionChange {
    /// `rel_tol`.
    pub relative_tolerance: f64,
}

impl ConvergenceMeasure for TractionChange {
    fn measure(&self, side: &SideStates) -> Measurement {
        let change = traction_change(side.answer, side.previous);
        let scale = traction_norm(side.answer);
        Measurement {
            change,
            tolerance: self.relative_tolerance * scale,
            scale,
        }
    }
}

/// One measure over all sides.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Verdict {
    /// Whether it holds on every side.
    pub converged: bool,
    /// The largest [`Measurement::relative`] over the sides.
    pub residual: f64,
}

impl Verdict {
    /// Applies `measure` to each of `sides`.
    pub fn over(measure: &dyn ConvergenceMeasure, sides: &[SideStates]) -> Self {
        let mut v = Verdict {
            converged: true,
            residual: 0.0,
        };
        for side in sides {
            let m = measure.measure(side);
            v.converged &= m.converged();
            v.residual = v.residual.max(m.relative());
        }
        v
    }
}

/// `‖x_a − x_b‖₂` over the positions (rigid: the pose point).
pub fn position_change(a: &InterfaceState, b: &InterfaceState) -> f64 {
    positions_of(a)
        .iter()
        .zip(positions_of(b))
        .map(|(p, q)| (0..3).map(|i| (p[i] - q[i]).powi(2)).sum::<f64>())
        .sum::<f64>()
        .sqrt()
}

/// `‖t_a − t_b‖₂` over the nodal tractions and, for a rigid body, the force.
fn traction_change(a: &InterfaceState, b: &InterfaceState) -> f64 {
    let nodes: f64 = a
        .tractions
        .iter()
        .zip(&b.tractions)
        .map(|(p, q)| (0..3).map(|i| (p[i] - q[i]).powi(2)).sum::<f64>())
        .sum();
    let force: f64 = if a.geometry == Geometry::Mesh {
        0.0
    } else {
        (0..3).map(|i| (a.force[i] - b.force[i]).powi(2)).sum()
    };
    (nodes + force).sqrt()
}

/// `‖t_a‖₂` over the nodal tractions and, for a rigid body, the force.
fn traction_norm(a: &InterfaceState) -> f64 {
    let nodes: f64 = a.tractions.iter().map(|p| p.iter().map(|x| x * x).sum::<f64>()).sum();
    let force: f64 = if a.geometry == Geometry::Mesh {
        0.0
    } else {
        a.force.iter().map(|x| x * x).sum()
    };
    (nodes + force).sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fake::{FakeConfig, FakeSheet};
    use interface::exchange::Role;
    use interface::participant::Participant;

    fn sheet() -> InterfaceState {
        FakeSheet::new(FakeConfig::default_for(Role::Solid)).state().clone()
    }

    /// `s` with every position moved by `dz` along z and every traction by `dt`.
    fn moved(s: &InterfaceState, dz: f64, dt: f64) -> InterfaceState {
        let mut m = s.clone();
        m.positions.iter_mut().for_each(|p| p[2] += dz);
        m.tractions.iter_mut().for_each(|t| t[2] += dt);
        m
    }

    #[test]
    fn position_change_is_relative_to_the_step_and_compares_with_the_reference() {
        let start = sheet();
        let n = start.node_count();
        assert!(n > 1);
        let answer = moved(&start, 1e-15, 0.0);
        let near = moved(&start, 1e-15 * (1.0 - 1e-7), 0.0);
        let far = moved(&start, 1e-15 * (1.0 - 1e-5), 0.0);
        let m = RelativePositionChange {
            relative_tolerance: 1e-6,
            absolute_tolerance_m: 0.0,
        };
        // The reference decides: the previous answer does not enter.
        let side = |reference| SideStates {
            answer: &answer,
            reference,
            previous: &start,
            start: &start,
        };
        let ok = m.measure(&side(&near));
        assert!(ok.converged(), "{ok:?}");
        assert!((ok.relative() - 1e-7).abs() < 1e-9, "{ok:?}");
        assert!((ok.scale - 1e-15 * (n as f64).sqrt()).abs() < 1e-24, "{ok:?}");
        assert!(!m.measure(&side(&far)).converged());
        // The absolute part: abs_tol √N.
        let abs = RelativePositionChange {
            relative_tolerance: 0.0,
            absolute_tolerance_m: 1e-20,
        };
        let got = abs.measure(&side(&far));
        assert_eq!(got.tolerance, 1e-20 * (n as f64).sqrt());
        assert_eq!(got.converged(), got.change <= 1e-20 * (n as f64).sqrt());
    }

    #[test]
    fn traction_change_compares_with_the_previous_answer() {
        let start = moved(&sheet(), 0.0, 1e6);
        let answer = moved(&start, 0.0, 0.5);
        let m = TractionChange { relative_tolerance: 1e-8 };
        let side = |previous| SideStates {
            answer: &answer,
            reference: &answer,
            previous,
            start: &start,
        };
        let changed = m.measure(&side(&start));
        assert!(!changed.converged(), "{changed:?}");
        assert!((changed.relative() - 0.5 / (1e6 + 0.5)).abs() < 1e-12, "{changed:?}");
        let same = m.measure(&side(&answer));
        assert!(same.converged() && same.relative() == 0.0, "{same:?}");
    }

    #[test]
    fn verdict_needs_every_side_and_reports_the_worst() {
        let start = sheet();
        let answer = moved(&start, 1e-15, 0.0);
        let m = RelativePositionChange {
            relative_tolerance: 1e-6,
            absolute_tolerance_m: 0.0,
        };
        let good = SideStates {
            answer: &answer,
            reference: &answer,
            previous: &start,
            start: &start,
        };
        let bad = SideStates { reference: &start, ..good };
        assert_eq!(
            Verdict::over(&m, &[good, good]),
            Verdict {
                converged: true,
                residual: 0.0
            }
        );
        let v = Verdict::over(&m, &[good, bad]);
        assert!(!v.converged && (v.residual - 1.0).abs() < 1e-12, "{v:?}");
        // A change against no motion over the step is infinitely relative.
        let still = SideStates {
            answer: &answer,
            reference: &start,
            previous: &answer,
            start: &answer,
        };
        assert_eq!(Verdict::over(&m, &[still]).residual, f64::INFINITY);
    }
}
