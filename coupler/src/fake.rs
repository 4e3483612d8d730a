//! A fake participant with an analytic, prescribed interface motion, for
//! coupler tests (schemes, acceleration, transports, faults, recording).
//!
//! A flat `n x n` sheet of quads with spacing `h` in the plane `z = z0`. Each
//! step its node heights are
//!
//! ```text
//! z_i(t) = z0 + A sin(w t + phi_i) + g sum_j K_ij (p_j - p0)
//! ```
//!
//! where `p_j` is the partner's height under node `j` (its node `j` for a
//! mesh partner of the same size, its plane or sphere top for a rigid one,
//! `p0` when there is none), `p0` the partner's rest height, `K` the
//! tridiagonal matrix `K_ii = a, K_i,i±1 = c` and `g` the gain. Linear in the
//! partner, so implicit coupling has a fixed point, with a spread of
//! eigenvalues that makes plain iteration slow or divergent (stiff). The node
//! velocity is `(z_i - z_i(old)) / dt`; the reported "adhesion" traction is a
//! linear spring `k (p_i - z_i - (p0 - z0))` along z, Pa.

use interface::exchange::{Face, Geometry, InterfaceDescription, InterfaceState, Observables, Role, StepReport, Vec3};
use interface::participant::{Participant, ParticipantError};
use std::sync::Arc;

/// Parameters of a [`FakeSheet`].
#[derive(Clone, Debug, PartialEq)]
pub struct FakeConfig {
    /// Which side it plays.
    pub role: Role,
    /// Nodes per side of the sheet.
    pub n: usize,
    /// Node spacing, m.
    pub h: f64,
    /// Rest height, m.
    pub z0: f64,
    /// Partner's rest height, m.
    pub partner_z0: f64,
    /// Amplitude of the prescribed motion, m.
    pub amplitude: f64,
    /// Angular frequency of the prescribed motion, rad/s.
    pub omega: f64,
    /// Gain on the partner displacement (dimensionless).
    pub gain: f64,
    /// Diagonal `a` of the response matrix.
    pub diagonal: f64,
    /// Neighbour coupling `c` of the response matrix.
    pub neighbour: f64,
    /// Spring constant of the reported traction, Pa/m.
    pub traction_stiffness: f64,
    /// Reported stable time step, s.
    pub stable_dt: f64,
}

impl FakeConfig {
    /// The default fake for `role`: liquid sheet 1 nm above a solid sheet at
    /// z = 0, 5 x 5 nodes of 1 nm, 10 GHz motion of 0.05 nm. The liquid
    /// responds with `a = 0.2, c = 0.4` (eigenvalues of both signs), the solid
    /// with gain -0.95 on its own node: the Gauss–Seidel iteration matrix has
    /// eigenvalues spread over about (-0.95, 0.57), so plain iteration is
    /// slow, constant relaxation helps little, and explicit coupling is stable.
    pub fn default_for(role: Role) -> Self {
        let (z0, partner_z0, gain, diagonal, neighbour, phase_scale) = match role {
            Role::Liquid => (1e-9, 0.0, 1.0, 0.2, 0.4, 1.0_f64),
            Role::Solid => (0.0, 1e-9, -0.95, 1.0, 0.0, -0.5),
        };
        Self {
            role,
            n: 5,
            h: 1e-9,
            z0,
            partner_z0,
            amplitude: 5e-11 * phase_scale.abs(),
            omega: 2.0 * std::f64::consts::PI * 1e10 * phase_scale.abs(),
            gain,
            diagonal,
            neighbour,
            traction_stiffness: 1e17,
            stable_dt: if role == Role::Liquid { 2e-15 } else { 3e-15 },
        }
    }
}

#[derive(Clone, Debug)]
struct FakeCore {
    time: f64,
    z: Vec<f64>,
    state: InterfaceState,
    steps: u64,
}

/// The fake participant (see the module docs).
#[derive(Clone, Debug)]
pub struct FakeSheet {
    cfg: FakeConfig,
    faces: Arc<[Face]>,
    core: FakeCore,
    checkpoint: Option<FakeCore>,
}

impl FakeSheet {
    /// A sheet at rest at time 0.
    pub fn new(cfg: FakeConfig) -> Self {
        let n = cfg.n;
        let mut faces = Vec::new();
        for j in 0..n - 1 {
            for i in 0..n - 1 {
                let a = (j * n + i) as u32;
                let b = a + 1;
                let c = a + 1 + n as u32;
                let d = a + n as u32;
                // Outward normal +z for the solid (top face), -z for the liquid (bottom face).
                faces.push(if cfg.role == Role::Solid { [a, b, c, d] } else { [a, d, c, b] });
            }
        }
        let faces: Arc<[Face]> = Arc::from(faces);
        let positions: Vec<Vec3> = (0..n * n)
            .map(|k| Vec3::new((k % n) as f64 * cfg.h, (k / n) as f64 * cfg.h, cfg.z0))
            .collect();
        let z = vec![cfg.z0; n * n];
        let state = InterfaceState::mesh(0.0, faces.clone(), positions, vec![Vec3::zeros(); n * n]);
        Self {
            cfg,
            faces,
            core: FakeCore {
                time: 0.0,
                z,
                state,
                steps: 0,
            },
            checkpoint: None,
        }
    }

    fn phase(&self, i: usize) -> f64 {
        0.3 * i as f64
    }

    fn partner_height(&self, partner: &InterfaceState, i: usize) -> Result<f64, ParticipantError> {
        Ok(match partner.geometry {
            Geometry::Mesh => {
                if partner.positions.len() != self.core.z.len() {
                    return Err(ParticipantError::Partner(format!(
                        "fake sheet needs a partner of {} nodes, got {}",
                        self.core.z.len(),
                        partner.positions.len()
                    )));
                }
                partner.positions[i][2]
            }
            Geometry::Plate => partner.rigid.point[2],
            Geometry::Sphere => partner.rigid.point[2] + partner.rigid.radius,
            Geometry::None => self.cfg.partner_z0,
        })
    }
}

impl Participant for FakeSheet {
    fn describe(&self) -> InterfaceDescription {
        InterfaceDescription {
            role: self.cfg.role,
            name: format!("fake {} sheet {}x{}", self.cfg.role, self.cfg.n, self.cfg.n),
            geometry: Geometry::Mesh,
            node_count: self.core.z.len(),
            faces: self.faces.clone(),
        }
    }

    fn stable_dt(&self) -> f64 {
        self.cfg.stable_dt
    }

    fn state(&self) -> &InterfaceState {
        &self.core.state
    }

    fn advance(&mut self, dt: f64, partner: &InterfaceState) -> Result<StepReport, ParticipantError> {
        if !(dt > 0.0 && dt.is_finite()) {
            return Err(ParticipantError::Other(format!("bad dt {dt:e} s")));
        }
        let m = self.core.z.len();
        let c = &self.cfg;
        let disp: Vec<f64> = (0..m)
            .map(|i| self.partner_height(partner, i).map(|p| p - c.partner_z0))
            .collect::<Result<_, _>>()?;
        let t = self.core.time + dt;
        let mut force = Vec3::zeros();
        for i in 0..m {
            let mut k = c.diagonal * disp[i];
            if i > 0 {
                k += c.neighbour * disp[i - 1];
            }
            if i + 1 < m {
                k += c.neighbour * disp[i + 1];
            }
            let z = c.z0 + c.amplitude * (c.omega * t + self.phase(i)).sin() + c.gain * k;
            let st = &mut self.core.state;
            st.velocities[i] = Vec3::new(0.0, 0.0, (z - self.core.z[i]) / dt);
            st.positions[i][2] = z;
            let tz = c.traction_stiffness * ((disp[i] + c.partner_z0 - z) - (c.partner_z0 - c.z0));
            st.tractions[i] = Vec3::new(0.0, 0.0, tz);
            force[2] += tz * c.h * c.h;
            self.core.z[i] = z;
        }
        self.core.time = t;
        self.core.steps += 1;
        self.core.state.time = t;
        self.core.state.force = force;
        Ok(StepReport { substeps: 1 })
    }

    fn save_checkpoint(&mut self) {
        self.checkpoint = Some(self.core.clone());
    }

    fn restore_checkpoint(&mut self) {
        let cp = self.checkpoint.as_ref().expect("restore_checkpoint without save_checkpoint");
        self.core.time = cp.time;
        self.core.z.copy_from_slice(&cp.z);
        self.core.state.assign(&cp.state);
        self.core.steps = cp.steps;
    }

    fn observables(&self) -> Observables {
        let mean = self.core.z.iter().sum::<f64>() / self.core.z.len() as f64;
        let mut o = Observables::new();
        o.insert("mean_height_m".into(), mean);
        o.insert("force_z_n".into(), self.core.state.force[2]);
        o.insert("steps".into(), self.core.steps as f64);
        o
    }
}

/// `coupler fake-participant`: serves a fake sheet over iceoryx2 (hidden;
/// used by the transport and fault tests and by `coupler run --fake`).
#[derive(clap::Args, Debug, Clone)]
pub struct FakeArgs {
    /// The run to join.
    #[arg(long)]
    pub run_id: String,
    /// Which side to play.
    #[arg(long, value_parser = ["liquid", "solid"])]
    pub role: String,
    /// Seconds to wait for the coupler to appear.
    #[arg(long, default_value_t = 60.0)]
    pub startup_timeout: f64,
}

/// Runs the fake participant's serve loop.
pub fn serve(args: &FakeArgs) -> anyhow::Result<()> {
    let role = if args.role == "liquid" { Role::Liquid } else { Role::Solid };
    let mut p = FakeSheet::new(FakeConfig::default_for(role));
    let opts = transport::ipc::ServeOptions {
        startup_timeout_s: args.startup_timeout,
        ..Default::default()
    };
    transport::ipc::serve(&mut p, &args.run_id, &opts)?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn checkpoint_repeats_a_step_bitwise() {
        let mut liquid = FakeSheet::new(FakeConfig::default_for(Role::Liquid));
        let solid = FakeSheet::new(FakeConfig::default_for(Role::Solid));
        liquid.advance(1e-15, solid.state()).unwrap();
        liquid.save_checkpoint();
        liquid.advance(1e-15, solid.state()).unwrap();
        let first = liquid.state().clone();
        liquid.restore_checkpoint();
        liquid.advance(1e-15, solid.state()).unwrap();
        assert!(liquid.state().bitwise_eq(&first));
        assert!(liquid.state().check(&liquid.describe()).is_ok());
    }
}
