//! Coupling schemes: serial-explicit, parallel-explicit, serial-implicit and
//! parallel-implicit, with convergence checks and acceleration.
//!
//! * Serial (Gauss–Seidel): the liquid advances against the solid's state,
//!   then the solid advances against the liquid's new state.
//! * Parallel (Jacobi): both advance against the other's previous iterate
//!   (over IPC they compute at the same time).
//! * Explicit: once per step. Implicit: both save a checkpoint; iterations
//!   repeat the step from it until the coupling iterate stops changing.
//!
//! The coupling iterate `x` is what one side sends the other: node positions
//! and velocities (rigid: pose point and velocity). Serial-implicit iterates
//! on the solid's state, parallel-implicit on both. The accelerator works on
//! the scaled vector `[w_p x_pos, w_p dt x_vel]` with `w_p` the inverse RMS
//! of the positions at the step's first iteration, so positions and
//! velocities weigh alike.
//!
//! Convergence (implicit), per side, after at least `min_iterations`
//! ([`convergence`]):
//! * positions: `‖Δx‖₂ <= rel_tol ‖x − x_n‖₂ + abs_tol_m √N`: the change
//!   between iterations relative to the change over the step (the absolute
//!   positions are nanometres while a step moves them by femtometres, so a
//!   relative change of the positions themselves would mean nothing);
//! * tractions: `‖Δt‖₂ <= rel_tol ‖t‖₂`.
//!
//! `Δx` is the fixed-point residual `x~ − x` for the iterated side and the
//! change from the previous iteration for the other; `Δt` is the change from
//! the previous iteration on both sides. A step that reaches
//! `max_iterations` unconverged is accepted with a warning and logged as such.

pub mod convergence;

use crate::acceleration;
use convergence::{RelativePositionChange, SideStates, TractionChange, Verdict};
use interface::exchange::{Geometry, InterfaceState, Role, Vec3};
use interface::scene::{Acceleration, CouplingScheme};
use serde::Serialize;
use transport::{Link, LinkError};

/// Scheme settings: the scene's `[coupling]` section (validated there:
/// 1 <= min_iterations <= max_iterations), after any command-line overrides.
pub type SchemeConfig = interface::scene::Coupling;

/// What happened in one coupling step (logged and recorded).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct StepLog {
    /// Step number (1-based).
    pub step: u64,
    /// Simulated time at the end of the step, s.
    pub time_s: f64,
    /// Step size, s.
    pub dt_s: f64,
    /// Coupling iterations taken (1 for explicit schemes).
    pub iterations: u32,
    /// Whether the implicit iteration met the tolerances (true for explicit).
    pub converged: bool,
    /// Final relative position residual (see module docs; 0 for explicit).
    pub residual_position: f64,
    /// Final relative traction residual (0 for explicit).
    pub residual_traction: f64,
    /// Relaxation factor of the last update (1 for none; null for IQN-ILS or explicit).
    pub omega: Option<f64>,
    /// Substeps of the liquid in its last advance.
    pub substeps_liquid: u32,
    /// Substeps of the solid in its last advance.
    pub substeps_solid: u32,
}

/// Drives two participants through coupling steps.
pub struct Coupling {
    cfg: SchemeConfig,
    liquid: Box<dyn Link>,
    solid: Box<dyn Link>,
    accel: Box<dyn acceleration::Acceleration>,
    position: RelativePositionChange,
    traction: TractionChange,
    step: u64,
    time: f64,
    /// Coupling iterates sent to the partners: [liquid, solid].
    iterate: [InterfaceState; 2],
    /// States at the start of the step: [liquid, solid].
    start: [InterfaceState; 2],
    /// Previous iteration's answers (for the change of the non-iterated side).
    prev: [InterfaceState; 2],
    /// Steps accepted without convergence so far.
    unconverged: u64,
    // scratch vectors for the accelerator
    xv: Vec<f64>,
    xtv: Vec<f64>,
    outv: Vec<f64>,
}

impl Coupling {
    /// Connects the two links (each gets the other's description) and takes
    /// their initial states as the first iterates.
    pub fn new(cfg: SchemeConfig, mut liquid: Box<dyn Link>, mut solid: Box<dyn Link>) -> Result<Self, LinkError> {
        assert_eq!(liquid.role(), Role::Liquid);
        assert_eq!(solid.role(), Role::Solid);
        let ld = liquid.description().clone();
        let sd = solid.description().clone();
        for (link, desc) in [(&liquid, &ld), (&solid, &sd)] {
            link.state()
                .check(desc)
                .map_err(|message| LinkError::Transport { role: desc.role, message })?;
        }
        liquid.set_partner(&sd)?;
        solid.set_partner(&ld)?;
        let accel = acceleration::from_config(cfg.acceleration, cfg.relaxation, cfg.iqn_reuse_steps);
        let position = RelativePositionChange {
            relative_tolerance: cfg.relative_tolerance,
            absolute_tolerance_m: cfg.absolute_tolerance_m,
        };
        let traction = TractionChange {
            relative_tolerance: cfg.relative_tolerance,
        };
        let l0 = liquid.state().clone();
        let s0 = solid.state().clone();
        Ok(Self {
            cfg,
            liquid,
            solid,
            accel,
            position,
            traction,
            step: 0,
            time: 0.0,
            iterate: [l0.clone(), s0.clone()],
            start: [l0.clone(), s0.clone()],
            prev: [l0, s0],
            unconverged: 0,
            xv: Vec::new(),
            xtv: Vec::new(),
            outv: Vec::new(),
        })
    }

    /// Steps taken.
    pub fn steps(&self) -> u64 {
        self.step
    }

    /// Simulated time, s.
    pub fn time(&self) -> f64 {
        self.time
    }

    /// The link of `role`.
    pub fn link(&mut self, role: Role) -> &mut dyn Link {
        match role {
            Role::Liquid => self.liquid.as_mut(),
            Role::Solid => self.solid.as_mut(),
        }
    }

    /// The accepted state of `role` (after the last step).
    pub fn state(&self, role: Role) -> &InterfaceState {
        match role {
            Role::Liquid => self.liquid.state(),
            Role::Solid => self.solid.state(),
        }
    }

    /// The smaller stable time step of the two participants, s.
    pub fn stable_dt(&self) -> f64 {
        self.liquid.stable_dt().min(self.solid.stable_dt())
    }

    /// Stops both participants (best effort; the first error is returned).
    pub fn shutdown(&mut self) -> Result<(), LinkError> {
        let a = self.liquid.shutdown();
        let b = self.solid.shutdown();
        a.and(b)
    }

    /// Takes one coupling step of `dt` seconds.
    pub fn step(&mut self, dt: f64) -> Result<StepLog, LinkError> {
        self.step += 1;
        let step = self.step;
        let log = match self.cfg.scheme {
            CouplingScheme::SerialExplicit => {
                self.liquid.send_advance(step, 0, dt, self.solid.state())?;
                let sl = self.liquid.recv_advance()?;
                self.solid.send_advance(step, 0, dt, self.liquid.state())?;
                let ss = self.solid.recv_advance()?;
                self.explicit_log(step, dt, sl.substeps, ss.substeps)
            }
            CouplingScheme::ParallelExplicit => {
                self.iterate[0].assign(self.liquid.state());
                self.iterate[1].assign(self.solid.state());
                self.liquid.send_advance(step, 0, dt, &self.iterate[1])?;
                self.solid.send_advance(step, 0, dt, &self.iterate[0])?;
                let sl = self.liquid.recv_advance()?;
                let ss = self.solid.recv_advance()?;
                self.explicit_log(step, dt, sl.substeps, ss.substeps)
            }
            CouplingScheme::SerialImplicit | CouplingScheme::ParallelImplicit => self.implicit_step(step, dt)?,
        };
        self.time += dt;
        Ok(log)
    }

    fn explicit_log(&self, step: u64, dt: f64, substeps_liquid: u32, substeps_solid: u32) -> StepLog {
        StepLog {
            step,
            time_s: self.time + dt,
            dt_s: dt,
            iterations: 1,
            converged: true,
            residual_position: 0.0,
            residual_traction: 0.0,
            omega: None,
            substeps_liquid,
            substeps_solid,
        }
    }

    fn implicit_step(&mut self, step: u64, dt: f64) -> Result<StepLog, LinkError> {
        let parallel = self.cfg.scheme == CouplingScheme::ParallelImplicit;
        self.liquid.save_checkpoint()?;
        self.solid.save_checkpoint()?;
        self.accel.begin_step();
        self.start[0].assign(self.liquid.state());
        self.start[1].assign(self.solid.state());
        self.iterate[0].assign(&self.start[0]);
        self.iterate[1].assign(&self.start[1]);
        self.prev[0].assign(&self.start[0]);
        self.prev[1].assign(&self.start[1]);
        let mut weight = 1.0;
        let mut k = 0u32;
        loop {
            k += 1;
            if k > 1 {
                self.liquid.restore_checkpoint()?;
                self.solid.restore_checkpoint()?;
            }
            let (sl, ss) = if parallel {
                self.liquid.send_advance(step, k - 1, dt, &self.iterate[1])?;
                self.solid.send_advance(step, k - 1, dt, &self.iterate[0])?;
                (self.liquid.recv_advance()?, self.solid.recv_advance()?)
            } else {
                self.liquid.send_advance(step, k - 1, dt, &self.iterate[1])?;
                let sl = self.liquid.recv_advance()?;
                self.solid.send_advance(step, k - 1, dt, self.liquid.state())?;
                (sl, self.solid.recv_advance()?)
            };
            // Residuals. Iterated sides compare the answer with the iterate,
            // the other side with its previous answer.
            let answers = [self.liquid.state(), self.solid.state()];
            let sides = [0, 1].map(|side| SideStates {
                answer: answers[side],
                reference: if parallel || side == 1 {
                    &self.iterate[side]
                } else {
                    &self.prev[side]
                },
                previous: &self.prev[side],
                start: &self.start[side],
            });
            let pos = Verdict::over(&self.position, &sides);
            let trac = Verdict::over(&self.traction, &sides);
            let (res_pos, res_trac) = (pos.residual, trac.residual);
            let converged = pos.converged && trac.converged && k as usize >= self.cfg.min_iterations;
            if converged || k as usize >= self.cfg.max_iterations {
                if !converged {
                    self.unconverged += 1;
                    if self.unconverged.is_power_of_two() {
                        tracing::warn!(
                            step,
                            iterations = k,
                            res_pos,
                            res_trac,
                            unconverged_steps = self.unconverged,
                            "coupling did not converge within max_iterations; accepting the step (logged for the 1st, 2nd, 4th, ... such step)"
                        );
                    }
                }
                return Ok(StepLog {
                    step,
                    time_s: self.time + dt,
                    dt_s: dt,
                    iterations: k,
                    converged,
                    residual_position: res_pos,
                    residual_traction: res_trac,
                    omega: if self.cfg.acceleration == Acceleration::IqnIls && k > 1 {
                        None
                    } else {
                        self.accel.omega()
                    },
                    substeps_liquid: sl.substeps,
                    substeps_solid: ss.substeps,
                });
            }
            // Next iterate.
            if k == 1 {
                let both = [answers[0], answers[1]];
                let rms = rms_positions(if parallel { &both[..] } else { &both[1..] });
                weight = if rms > 0.0 { 1.0 / rms } else { 1.0 };
            }
            let sides: &[usize] = if parallel { &[0, 1] } else { &[1] };
            self.xv.clear();
            self.xtv.clear();
            for &s in sides {
                pack(&self.iterate[s], weight, dt, &mut self.xv);
                pack(answers[s], weight, dt, &mut self.xtv);
            }
            self.outv.resize(self.xv.len(), 0.0);
            let residual = self.accel.next(&self.xv, &self.xtv, &mut self.outv);
            tracing::trace!(
                step,
                iteration = k,
                residual,
                columns = self.accel.columns(),
                filtered = self.accel.filtered(),
                "acceleration update"
            );
            let mut off = 0;
            for &s in sides {
                self.iterate[s].assign(answers[s]);
                off += unpack(&mut self.iterate[s], weight, dt, &self.outv[off..]);
            }
            self.prev[0].assign(answers[0]);
            self.prev[1].assign(answers[1]);
        }
    }
}

fn positions_of(s: &InterfaceState) -> &[Vec3] {
    match s.geometry {
        Geometry::Mesh => &s.positions,
        Geometry::Plate | Geometry::Sphere => std::slice::from_ref(&s.rigid.point),
        Geometry::None => &[],
    }
}

fn rms_positions(states: &[&InterfaceState]) -> f64 {
    let mut sum = 0.0;
    let mut n = 0usize;
    for s in states {
        for p in positions_of(s) {
            sum += p.iter().map(|x| x * x).sum::<f64>();
            n += 3;
        }
    }
    if n == 0 {
        0.0
    } else {
        (sum / n as f64).sqrt()
    }
}

fn velocities_of(s: &InterfaceState) -> &[Vec3] {
    match s.geometry {
        Geometry::Mesh => &s.velocities,
        Geometry::Plate | Geometry::Sphere => std::slice::from_ref(&s.rigid.velocity),
        Geometry::None => &[],
    }
}

fn pack(s: &InterfaceState, w: f64, dt: f64, out: &mut Vec<f64>) {
    for p in positions_of(s) {
        out.extend(p.iter().map(|x| x * w));
    }
    for v in velocities_of(s) {
        out.extend(v.iter().map(|x| x * w * dt));
    }
}

fn unpack(s: &mut InterfaceState, w: f64, dt: f64, v: &[f64]) -> usize {
    let mut k = 0;
    let (pos, vel): (&mut [Vec3], &mut [Vec3]) = match s.geometry {
        Geometry::Mesh => (&mut s.positions, &mut s.velocities),
        Geometry::Plate | Geometry::Sphere => (
            std::slice::from_mut(&mut s.rigid.point),
            std::slice::from_mut(&mut s.rigid.velocity),
        ),
        Geometry::None => (&mut [], &mut []),
    };
    for p in pos.iter_mut() {
        for x in p.iter_mut() {
            *x = v[k] / w;
            k += 1;
        }
    }
    for p in vel.iter_mut() {
        for x in p.iter_mut() {
            *x = v[k] / (w * dt);
            k += 1;
        }
    }
    k
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fake::{FakeConfig, FakeSheet};
    use transport::LocalLink;

    fn coupling(scheme: CouplingScheme, acceleration: Acceleration) -> Coupling {
        let cfg = SchemeConfig {
            scheme,
            acceleration,
            relative_tolerance: 1e-8,
            absolute_tolerance_m: 0.0,
            min_iterations: 1,
            max_iterations: 200,
            relaxation: 0.5,
            iqn_reuse_steps: 0,
            ..Default::default()
        };
        let l = LocalLink::new(Box::new(FakeSheet::new(FakeConfig::default_for(Role::Liquid))));
        let s = LocalLink::new(Box::new(FakeSheet::new(FakeConfig::default_for(Role::Solid))));
        Coupling::new(cfg, Box::new(l), Box::new(s)).unwrap()
    }

    fn total_iterations(scheme: CouplingScheme, acceleration: Acceleration) -> (u32, bool) {
        let mut c = coupling(scheme, acceleration);
        let mut total = 0;
        let mut all = true;
        for _ in 0..20 {
            let log = c.step(1e-15).unwrap();
            total += log.iterations;
            all &= log.converged;
        }
        (total, all)
    }

    #[test]
    fn accelerations_converge_faster_than_constant_relaxation() {
        for scheme in [CouplingScheme::SerialImplicit, CouplingScheme::ParallelImplicit] {
            let (c, cc) = total_iterations(scheme, Acceleration::Constant);
            let (a, ac) = total_iterations(scheme, Acceleration::Aitken);
            let (q, qc) = total_iterations(scheme, Acceleration::IqnIls);
            assert!(cc && ac && qc, "{scheme:?}: not all converged ({c} {a} {q})");
            assert!(a < c && q < c, "{scheme:?}: constant {c}, Aitken {a}, IQN-ILS {q}");
        }
    }

    #[test]
    fn plain_iteration_of_the_stiff_problem_does_not_converge() {
        let (_, conv) = total_iterations(CouplingScheme::SerialImplicit, Acceleration::None);
        assert!(!conv);
    }

    #[test]
    fn implicit_fixed_point_is_consistent() {
        // At convergence the solid's state is its answer to the liquid's
        // state, which answered the (converged) solid iterate.
        let mut c = coupling(CouplingScheme::SerialImplicit, Acceleration::IqnIls);
        let log = c.step(1e-15).unwrap();
        assert!(log.converged && log.iterations > 2, "{log:?}");
        let mut l = FakeSheet::new(FakeConfig::default_for(Role::Liquid));
        use interface::participant::Participant;
        l.advance(1e-15, c.state(Role::Solid)).unwrap();
        let d = convergence::position_change(l.state(), c.state(Role::Liquid));
        let inc = convergence::position_change(l.state(), &FakeSheet::new(FakeConfig::default_for(Role::Liquid)).state().clone());
        assert!(d <= 1e-6 * inc, "{d:e} vs {inc:e}");
    }

    #[test]
    fn explicit_schemes_are_deterministic() {
        for scheme in [CouplingScheme::SerialExplicit, CouplingScheme::ParallelExplicit] {
            let run = || {
                let mut c = coupling(scheme, Acceleration::None);
                for _ in 0..50 {
                    c.step(1e-15).unwrap();
                }
                (c.state(Role::Liquid).clone(), c.state(Role::Solid).clone())
            };
            let (a, b) = (run(), run());
            assert!(a.0.bitwise_eq(&b.0) && a.1.bitwise_eq(&b.1));
        }
    }
}
