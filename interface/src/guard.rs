//! What a step guard reports when a solver stops a run: the one instability
//! type of both solvers, so every guard message reads the same and names the
//! step, the place and the time steps.

use crate::exchange::Vec3;
use std::fmt;

/// What a step guard caught.
#[derive(Clone, Debug, PartialEq)]
pub enum Cause {
    /// A non-finite force, position or velocity.
    NonFinite {
        /// Which quantity.
        what: &'static str,
    },
    /// An element turned inside out.
    Inverted {
        /// What was measured, e.g. "min det(dx/dxi) = -1e-30 m^3, J-bar = 0.9".
        measure: String,
    },
    /// An element's map folded at a corner (its scaled Jacobian there is
    /// negative) while its Gauss points are still positive: the map is no
    /// longer one-to-one, so the element's integrals are not those of its
    /// shape (the liquid's `liquid.stop_when_folded`).
    Folded {
        /// What was measured, e.g. "smallest corner scaled Jacobian -0.05".
        measure: String,
    },
    /// The stable step collapsed: an element is being crushed (a folded
    /// mesh), and covering a coupling step would take ever more substeps,
    /// so the run would never end.
    StepCollapsed {
        /// What was measured, e.g. "substep 8.7e-17 s against 2.5e-14 s at the start".
        measure: String,
    },
    /// The kinetic energy exceeded the energy available to the body.
    RunawayEnergy {
        /// Kinetic energy, J.
        kinetic_j: f64,
        /// Energy available (initial plus external work), J.
        available_j: f64,
    },
    /// A nodal speed exceeded the runaway limit.
    RunawaySpeed {
        /// The nodal speed, m/s.
        speed_m_per_s: f64,
        /// The limit, m/s.
        limit_m_per_s: f64,
    },
}

impl fmt::Display for Cause {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Cause::NonFinite { what } => write!(f, "non-finite {what}"),
            Cause::Inverted { measure } => write!(f, "inverted element ({measure})"),
            Cause::Folded { measure } => write!(f, "folded element ({measure})"),
            Cause::StepCollapsed { measure } => write!(f, "collapsed stable step ({measure})"),
            Cause::RunawayEnergy { kinetic_j, available_j } => {
                write!(
                    f,
                    "runaway kinetic energy ({kinetic_j:.3e} J against {available_j:.3e} J available)"
                )
            }
            Cause::RunawaySpeed {
                speed_m_per_s,
                limit_m_per_s,
            } => write!(
                f,
                "runaway motion (nodal speed {speed_m_per_s:.3e} m/s above the limit {limit_m_per_s:.3e} m/s)"
            ),
        }
    }
}

/// A step guard's report: where and when a solver went unstable.
#[derive(Clone, Debug, PartialEq)]
pub struct Instability {
    /// Which solver ("liquid", "solid").
    pub solver: &'static str,
    /// The step that failed (0-based).
    pub step: u64,
    /// Simulated time at the start of that step, s.
    pub time_s: f64,
    /// What went wrong.
    pub cause: Cause,
    /// The element concerned, when there is one.
    pub element: Option<usize>,
    /// The node concerned, when there is one.
    pub node: Option<usize>,
    /// Position of the node or element centroid, m.
    pub position_m: Vec3,
    /// Stable time step estimate, s.
    pub stable_dt_s: f64,
    /// Time step in use, s.
    pub dt_s: f64,
}

impl fmt::Display for Instability {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "{} unstable at step {} (t = {:.4e} s): {}",
            self.solver, self.step, self.time_s, self.cause
        )?;
        if let Some(e) = self.element {
            write!(f, " in element {e}")?;
        }
        if let Some(n) = self.node {
            write!(f, " at node {n}")?;
        }
        let p = self.position_m;
        write!(f, " at ({:.4e}, {:.4e}, {:.4e}) m; ", p[0], p[1], p[2])?;
        // A state that has already blown up has no estimate: say so, no NaN.
        if self.stable_dt_s.is_finite() {
            write!(f, "stable dt {:.3e} s", self.stable_dt_s)?;
        } else {
            write!(f, "no stable dt estimate (the state is no longer finite)")?;
        }
        write!(f, ", dt in use {:.3e} s", self.dt_s)?;
        if self.dt_s > self.stable_dt_s {
            write!(f, " (above the stable estimate: lower time.dt_s or use \"auto\")")?;
        }
        Ok(())
    }
}

impl std::error::Error for Instability {}

/// How far a body may close in on its partner within one coupling step, as
/// a fraction of the LJ law's equilibrium gap: the partner is frozen over
/// the step and the liquid's wall model is taken at the step's start, so a
/// body (the §4(c) tip pushed in at 200 m/s) or a surface node (a film
/// jumping to the tip) that crosses the attractive well within a step
/// overshoots into the repulsive wall unseen. Both participants hold their
/// approach to it (`solid_solver::participant`, the moving rigid body;
/// `liquid_solver::participant`, its surface nodes). On the tip the jump to
/// contact inverted an element at a fixed 24 fs step, and at 0.05 (steps of
/// about 40 fs while pushed) a liquid point crossed into the tip; fixed
/// steps of 10 and 20 fs ran through, and 0.02 gives 19 fs at 200 m/s.
/// (This is the step itself: the default safety factor is 1.)
pub const APPROACH_GAP_FRACTION: f64 = 0.02;

/// A participant that subcycles stops once its stable substep falls below
/// this fraction of its stable step at the start: an element is being
/// crushed, and the substeps per coupling step would grow without end (a
/// 120 degree drop whose mesh had folded went from 13 fs to 0.09 fs
/// substeps within 20 coupling steps, its steps from 0.5 s to minutes,
/// before this guard). The thinnest cells of this project's long runs keep
/// 1/40 of the start or more (0.68 fs against 25 fs on the 1 ns spreading
/// drop): 1/1000 stops only a collapse. Only the liquid applies it
/// (`LiquidSolver::check_step_collapse`): its stable step follows its
/// deformed cells, while the copper's is that of its reference mesh and
/// its wall model's stiffness is bounded by the plate law's, so the
/// copper's substeps cannot collapse.
pub const COLLAPSED_STEP_FRACTION: f64 = 1e-3;

/// Substeps a participant takes to cover a coupling step `dt` when its own
/// stable step is `stable` (both s): the fewest equal substeps no longer than
/// `stable`, 1 when `stable` is not finite and positive.
pub fn substeps(dt: f64, stable: f64) -> u32 {
    if stable.is_finite() && stable > 0.0 && dt > stable {
        (dt / stable).ceil() as u32
    } else {
        1
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn substeps_cover_the_step() {
        assert_eq!(substeps(1e-15, 2e-15), 1);
        assert_eq!(substeps(5e-15, 2e-15), 3);
        assert_eq!(substeps(5e-15, f64::INFINITY), 1);
    }

    #[test]
    fn message_names_everything() {
        let i = Instability {
            solver: "liquid",
            step: 12,
            time_s: 6e-14,
            cause: Cause::NonFinite { what: "velocity" },
            element: Some(3),
            node: Some(7),
            position_m: Vec3::new(1e-9, 0.0, 0.0),
            stable_dt_s: 1e-15,
            dt_s: 2e-15,
        };
        let m = i.to_string();
        for n in [
            "liquid",
            "step 12",
            "velocity",
            "element 3",
            "node 7",
            "stable dt",
            "above the stable",
        ] {
            assert!(m.contains(n), "{m}");
        }
        // A blown-up state has no estimate: the message says so, no NaN.
        let blown = Instability {
            stable_dt_s: f64::NAN,
            ..i
        }
        .to_string();
        assert!(blown.contains("no stable dt estimate") && !blown.contains("NaN"), "{blown}");
    }
}
