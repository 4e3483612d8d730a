//! Live ParaView output of a coupled run: the interface surface of each mesh
//! participant (the liquid's whole free surface, the substrate's top face) as
//! `DIR/vtk/<role>-interface.pvd` + `.vtu` frames, every `output.every_s` of
//! simulated time and at the end. A rigid sphere (the probe tip) has no mesh;
//! for the pictures it is drawn as a latitude-longitude sphere of
//! [`SPHERE_SECTORS`] x [`SPHERE_RINGS`] quads at its pose. The `.pvd` is rewritten after each frame,
//! so an interrupted run leaves a readable series.

use anyhow::Context;
use interface::exchange::{Geometry, InterfaceState, Role};
use run_output::{FrameClock, OutputDir};
use std::path::Path;

/// Sectors (around z) of the drawn rigid sphere.
pub const SPHERE_SECTORS: usize = 48;
/// Rings (pole to pole) of the drawn rigid sphere.
pub const SPHERE_RINGS: usize = 24;

/// The drawn sphere's faces over its nodes: ring k (k = 0..=RINGS, polar
/// angle pi k / RINGS) has SECTORS nodes; the pole rings repeat one point.
fn sphere_faces() -> Vec<[usize; 4]> {
    let node = |k: usize, j: usize| k * SPHERE_SECTORS + j % SPHERE_SECTORS;
    (0..SPHERE_RINGS)
        .flat_map(|k| (0..SPHERE_SECTORS).map(move |j| [node(k, j), node(k + 1, j), node(k + 1, j + 1), node(k, j + 1)]))
        .collect()
}

/// The drawn sphere at a rigid pose: a mesh state of its nodes moving with it.
fn sphere_state(s: &InterfaceState) -> InterfaceState {
    let (c, r) = (s.rigid.point, s.rigid.radius);
    let mut x = Vec::with_capacity((SPHERE_RINGS + 1) * SPHERE_SECTORS);
    for k in 0..=SPHERE_RINGS {
        let p = std::f64::consts::PI * k as f64 / SPHERE_RINGS as f64;
        for j in 0..SPHERE_SECTORS {
            let a = std::f64::consts::TAU * j as f64 / SPHERE_SECTORS as f64;
            x.push(c + interface::exchange::Vec3::new(p.sin() * a.cos(), p.sin() * a.sin(), p.cos()) * r);
        }
    }
    let v = vec![s.rigid.velocity; x.len()];
    InterfaceState::mesh(s.time, std::sync::Arc::from(Vec::new()), x, v)
}

/// The faces a surface of this geometry is drawn with: a mesh's own
/// (`mesh_faces`), the drawn sphere's, or none (a plate, no surface).
pub fn drawn_faces(geometry: Geometry, mesh_faces: Vec<[usize; 4]>) -> Option<Vec<[usize; 4]>> {
    match geometry {
        Geometry::Mesh => Some(mesh_faces),
        Geometry::Sphere => Some(sphere_faces()),
        Geometry::Plate | Geometry::None => None,
    }
}

/// Writes one state as drawn ([`drawn_faces`]): a mesh as it is, a rigid
/// sphere as the drawn sphere at its pose.
pub fn write_drawn_vtu(path: &Path, s: &InterfaceState, faces: &[[usize; 4]]) -> anyhow::Result<()> {
    if s.geometry == Geometry::Sphere {
        write_interface_vtu(path, &sphere_state(s), faces)
    } else {
        write_interface_vtu(path, s, faces)
    }
}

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
            let Some(faces) = drawn_faces(s.geometry, s.faces.iter().map(|f| f.map(|n| n as usize)).collect()) else {
                continue;
            };
            let pvd = fem::vtk::PvdWriter::create(dir.join(format!("{role}-interface.pvd")))?;
            series.push((role, faces, pvd));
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
            write_drawn_vtu(&pvd.dir().join(&name), state, faces)?;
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
