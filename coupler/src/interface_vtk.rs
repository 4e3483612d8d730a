//! Live ParaView output of a coupled run: the interface surface of each mesh
//! participant (the liquid's whole free surface, the substrate's top face) as
//! `DIR/vtk/<role>-interface.pvd` + `.vtu` frames, every `output.every_s` of
//! simulated time and at the end. The `.pvd` is rewritten after each frame,
//! so an interrupted run leaves a readable series.

use anyhow::Context;
use interface::exchange::{Geometry, InterfaceState, Role};
use run_output::{FrameClock, OutputDir};
use std::path::Path;

/// The VTK series of one run.
pub struct InterfaceVtk {
    clock: FrameClock,
    series: Vec<(Role, Vec<[usize; 4]>, fem::vtk::PvdWriter)>,
}

impl InterfaceVtk {
    /// Series for the mesh participants among `states`, in `out/vtk` (listed
    /// in the directory's manifest). Writes a frame every `every_s` seconds
    /// of simulated time (infinite: only the first and the last).
    pub fn create(out: &mut OutputDir, every_s: f64, states: [(Role, &InterfaceState); 2]) -> anyhow::Result<Self> {
        let dir = out.file("vtk")?;
        let mut series = Vec::new();
        for (role, s) in states {
            if s.geometry == Geometry::Mesh {
                let faces = s.faces.iter().map(|f| f.map(|n| n as usize)).collect();
                let pvd = fem::vtk::PvdWriter::create(dir.join(format!("{role}-interface.pvd")))?;
                series.push((role, faces, pvd));
            }
        }
        Ok(Self {
            clock: FrameClock::new(every_s),
            series,
        })
    }

    /// Writes a frame of every series if `time_s` has reached the next output
    /// time or `force` is set (the first and the last step).
    pub fn offer(&mut self, step: u64, time_s: f64, force: bool, states: [(Role, &InterfaceState); 2]) -> anyhow::Result<()> {
        if !(self.clock.due(time_s) || force) {
            return Ok(());
        }
        for (role, faces, pvd) in &mut self.series {
            let name = format!("{role}-interface-{step:06}.vtu");
            let Some((_, state)) = states.iter().find(|(r, _)| r == role) else {
                continue;
            };
            write_interface_vtu(&pvd.dir().join(&name), state, faces)?;
            pvd.push(time_s, &name)?;
        }
        Ok(())
    }
}

/// Writes one interface state as a quad surface `.vtu` (`fem::vtk`): node
/// positions with the velocity and the applied traction as point data.
pub fn write_interface_vtu(path: &Path, s: &InterfaceState, faces: &[[usize; 4]]) -> anyhow::Result<()> {
    let fields = [
        fem::vtk::Field::vector("velocity_m_per_s", &s.velocities),
        fem::vtk::Field::vector("traction_pa", &s.tractions),
    ];
    let frame = fem::vtk::VtuFrame::quads(&s.positions, faces).point_data(&fields).time(s.time);
    fem::vtk::write_vtu(path, &frame).with_context(|| format!("writing {}", path.display()))?;
    Ok(())
}
