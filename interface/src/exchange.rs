//! Interface data exchanged between the participants of a co-simulation.
//!
//! [`InterfaceDescription`] is sent once at set-up (which body, its surface
//! connectivity); [`InterfaceState`] every exchange (node positions,
//! velocities and the adhesion tractions the participant applied, or a rigid
//! body's pose). How they travel between processes is the transport's
//! business (the `transport` crate); these are the types both sides and the
//! coupling schemes work with.
//!
//! Units: SI throughout (m, m/s, Pa, N, s). Vectors are [`Vec3`], the one
//! vector type of the solvers, the adhesion law and the exchange.
//!
//! Unilateral traction approximation (seed eq. (3.30)-(3.32)): a participant
//! computes the adhesion traction on its own surface from the partner's
//! *frozen* state and reports it in [`InterfaceState::tractions`] (per node)
//! and [`InterfaceState::force`] (total). The partner never receives a
//! traction to apply; it computes its own from this participant's surface.

use std::collections::BTreeMap;
use std::sync::Arc;

/// A point or vector in 3-D space, in SI units of the field it carries
/// (m for positions, m/s for velocities, Pa for tractions, N for forces).
pub use fem::Vec3;

/// A quadrilateral surface face: four node indices into the interface's node
/// list, counter-clockwise seen from outside the body (outward normal by the
/// right-hand rule). A triangle repeats its last node.
pub type Face = [u32; 4];

/// Which side of the coupling a participant plays.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Role {
    /// The droplet (liquid solver).
    Liquid,
    /// The substrate (elastic solid, rigid plate or rigid sphere).
    Solid,
}

impl Role {
    /// Lower-case name, used in service names, logs and file names.
    pub fn name(self) -> &'static str {
        match self {
            Role::Liquid => "liquid",
            Role::Solid => "solid",
        }
    }

    /// The other side.
    pub fn partner(self) -> Role {
        match self {
            Role::Liquid => Role::Solid,
            Role::Solid => Role::Liquid,
        }
    }

    /// Wire code of the role (0 liquid, 1 solid).
    pub fn code(self) -> u32 {
        match self {
            Role::Liquid => 0,
            Role::Solid => 1,
        }
    }

    /// Inverse of [`Role::code`].
    pub fn from_code(code: u32) -> Option<Role> {
        match code {
            0 => Some(Role::Liquid),
            1 => Some(Role::Solid),
            _ => None,
        }
    }
}

impl std::fmt::Display for Role {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// What kind of surface a participant exposes.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Geometry {
    /// A deformable surface mesh: quads of [`InterfaceDescription::faces`] over
    /// [`InterfaceState::positions`].
    Mesh,
    /// A rigid half-space: [`RigidPose::point`] on its surface and
    /// [`RigidPose::normal`] pointing out of the solid (towards the liquid).
    Plate,
    /// A rigid sphere: [`RigidPose::point`] is the centre, [`RigidPose::radius`] the radius.
    Sphere,
    /// No surface (no substrate: a free droplet's partner).
    None,
}

impl Geometry {
    /// Wire code of the geometry (0 mesh, 1 plate, 2 sphere, 3 none).
    pub fn code(self) -> u32 {
        match self {
            Geometry::Mesh => 0,
            Geometry::Plate => 1,
            Geometry::Sphere => 2,
            Geometry::None => 3,
        }
    }

    /// Inverse of [`Geometry::code`].
    pub fn from_code(code: u32) -> Option<Geometry> {
        match code {
            0 => Some(Geometry::Mesh),
            1 => Some(Geometry::Plate),
            2 => Some(Geometry::Sphere),
            3 => Some(Geometry::None),
            _ => None,
        }
    }
}

/// What a participant tells the coupler and its partner once, at set-up.
///
/// Contract: constant for the whole run (Lagrangian surfaces keep their
/// topology). `faces` index into the node list of every later
/// [`InterfaceState`] of this participant, whose length is `node_count`.
#[derive(Clone, Debug, PartialEq)]
pub struct InterfaceDescription {
    /// Which side this participant plays.
    pub role: Role,
    /// Human-readable name of the model (e.g. "liquid hex8", "rigid plate"), for logs.
    pub name: String,
    /// Kind of surface.
    pub geometry: Geometry,
    /// Number of interface nodes (0 for rigid bodies and `Geometry::None`).
    pub node_count: usize,
    /// Surface quads over the interface nodes (empty unless `Geometry::Mesh`).
    pub faces: Arc<[Face]>,
}

/// Pose of a rigid body (plate or sphere), in SI units.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct RigidPose {
    /// Plate: a point on the surface, m. Sphere: the centre, m.
    pub point: Vec3,
    /// Plate: unit outward normal (out of the solid, towards the liquid). Sphere: unused (zero).
    pub normal: Vec3,
    /// Sphere: radius, m. Plate: unused (zero).
    pub radius: f64,
    /// Rigid-body translational velocity, m/s.
    pub velocity: Vec3,
}

/// A participant's interface at the end of a step (or coupling iterate): what
/// the partner needs to compute its adhesion traction, and what the
/// participant applied to itself.
///
/// Contract:
/// * `Geometry::Mesh`: `positions`, `velocities` and `tractions` all have
///   the description's `node_count` entries, indexed like its `faces`
///   (shared here by `Arc`, so cloning a state never copies the topology).
/// * Rigid bodies and `Geometry::None`: the three node vectors are empty and
///   `faces` is empty; `rigid` carries the pose.
/// * `tractions[i]` is the adhesion traction (force per current area, Pa)
///   this participant applied at its node `i` during the step, computed from
///   the partner's frozen state (unilateral approximation). `force` is the
///   total adhesion force it applied to itself, N (for a rigid body: the
///   reaction force it reports).
/// * All values finite. Equal inputs give bitwise equal states.
#[derive(Clone, Debug, PartialEq)]
pub struct InterfaceState {
    /// Kind of surface.
    pub geometry: Geometry,
    /// Simulated time this state belongs to, s.
    pub time: f64,
    /// Surface quads (shared with the description; empty unless `Mesh`).
    pub faces: Arc<[Face]>,
    /// Node positions, m.
    pub positions: Vec<Vec3>,
    /// Node velocities, m/s.
    pub velocities: Vec<Vec3>,
    /// Adhesion traction applied at each node, Pa.
    pub tractions: Vec<Vec3>,
    /// Rigid-body pose (`Plate`, `Sphere`); default (zeros) otherwise.
    pub rigid: RigidPose,
    /// A second rigid body the same participant serves: a fixed support
    /// plate (its [`RigidPose::point`] on the surface, unit
    /// [`RigidPose::normal`] towards the liquid) beside the rigid sphere of
    /// `rigid` (the probe tip over a film on a plate). `None` otherwise.
    pub support: Option<RigidPose>,
    /// Total adhesion force applied to this participant, N.
    pub force: Vec3,
}

impl InterfaceState {
    /// A state with no surface (the partner of a free droplet), at time 0.
    pub fn none() -> Self {
        Self::empty(Geometry::None)
    }

    fn empty(geometry: Geometry) -> Self {
        Self {
            geometry,
            time: 0.0,
            faces: Arc::from(Vec::new()),
            positions: Vec::new(),
            velocities: Vec::new(),
            tractions: Vec::new(),
            rigid: RigidPose::default(),
            support: None,
            force: Vec3::zeros(),
        }
    }

    /// A mesh state with `faces` and the given nodes; tractions and force zero.
    pub fn mesh(time: f64, faces: Arc<[Face]>, positions: Vec<Vec3>, velocities: Vec<Vec3>) -> Self {
        let n = positions.len();
        Self {
            geometry: Geometry::Mesh,
            time,
            faces,
            positions,
            velocities,
            tractions: vec![Vec3::zeros(); n],
            rigid: RigidPose::default(),
            support: None,
            force: Vec3::zeros(),
        }
    }

    /// A rigid plate through `point` with unit outward `normal`, moving at `velocity`.
    pub fn plate(time: f64, point: Vec3, normal: Vec3, velocity: Vec3) -> Self {
        let mut s = Self::empty(Geometry::Plate);
        s.time = time;
        s.rigid = RigidPose {
            point,
            normal,
            radius: 0.0,
            velocity,
        };
        s
    }

    /// A rigid sphere of `radius` about `centre`, moving at `velocity`.
    pub fn sphere(time: f64, centre: Vec3, radius: f64, velocity: Vec3) -> Self {
        let mut s = Self::empty(Geometry::Sphere);
        s.time = time;
        s.rigid = RigidPose {
            point: centre,
            normal: Vec3::zeros(),
            radius,
            velocity,
        };
        s
    }

    /// An initial state matching `desc` (zero nodes for a mesh; call
    /// [`InterfaceState::resize`] or fill the vectors afterwards).
    pub fn for_description(desc: &InterfaceDescription) -> Self {
        let mut s = Self::empty(desc.geometry);
        s.faces = desc.faces.clone();
        if desc.geometry == Geometry::Mesh {
            s.resize(desc.node_count);
        }
        s
    }

    /// Resizes the three node vectors to `n` entries (new entries zero).
    pub fn resize(&mut self, n: usize) {
        self.positions.resize(n, Vec3::zeros());
        self.velocities.resize(n, Vec3::zeros());
        self.tractions.resize(n, Vec3::zeros());
    }

    /// Number of interface nodes.
    pub fn node_count(&self) -> usize {
        self.positions.len()
    }

    /// Borrowed mesh parts `(positions, faces)` for the adhesion law, if a mesh.
    pub fn mesh_parts(&self) -> Option<(&[Vec3], &[Face])> {
        (self.geometry == Geometry::Mesh).then(|| (self.positions.as_slice(), &self.faces[..]))
    }

    /// The partner view of this state for the adhesion law (borrowed, no
    /// copy); `None` for `Geometry::None` (no partner).
    pub fn as_partner(&self) -> Option<crate::adhesion::Partner<'_>> {
        match self.geometry {
            Geometry::Mesh => Some(crate::adhesion::Partner::Mesh {
                positions: &self.positions,
                faces: &self.faces,
            }),
            Geometry::Plate => Some(crate::adhesion::Partner::Plate {
                point: self.rigid.point,
                normal: self.rigid.normal,
            }),
            Geometry::Sphere => Some(crate::adhesion::Partner::Sphere {
                centre: self.rigid.point,
                radius: self.rigid.radius,
            }),
            Geometry::None => None,
        }
    }

    /// Every rigid or meshed partner this state presents, for the adhesion
    /// law, in a fixed order: the body itself, then the support plate (so
    /// sums over partners are deterministic). Empty for `Geometry::None`.
    pub fn partners(&self) -> Vec<crate::adhesion::Partner<'_>> {
        let mut out: Vec<_> = self.as_partner().into_iter().collect();
        if let (Some(s), false) = (self.support, out.is_empty()) {
            out.push(crate::adhesion::Partner::Plate {
                point: s.point,
                normal: s.normal,
            });
        }
        out
    }

    /// Checks the contract against `desc`: geometry, node count, finite values.
    pub fn check(&self, desc: &InterfaceDescription) -> Result<(), String> {
        if self.geometry != desc.geometry {
            return Err(format!(
                "{} state has geometry {:?}, described as {:?}",
                desc.role, self.geometry, desc.geometry
            ));
        }
        let n = if desc.geometry == Geometry::Mesh { desc.node_count } else { 0 };
        if self.positions.len() != n || self.velocities.len() != n || self.tractions.len() != n {
            return Err(format!(
                "{} state has {}/{}/{} positions/velocities/tractions, expected {n}",
                desc.role,
                self.positions.len(),
                self.velocities.len(),
                self.tractions.len()
            ));
        }
        let finite = |v: &Vec3| v.iter().all(|x| x.is_finite());
        let pose = &self.rigid;
        if let Some(s) = &self.support {
            if !(finite(&s.point) && finite(&s.normal) && s.normal.norm() > 0.0) {
                return Err(format!(
                    "{} support plate at t = {:e} s has a non-finite or zero value",
                    desc.role, self.time
                ));
            }
        }
        if !self.time.is_finite()
            || !self.positions.iter().all(finite)
            || !self.velocities.iter().all(finite)
            || !self.tractions.iter().all(finite)
            || !finite(&pose.point)
            || !finite(&pose.normal)
            || !pose.radius.is_finite()
            || !finite(&pose.velocity)
            || !finite(&self.force)
        {
            return Err(format!("{} state at t = {:e} s has a non-finite value", desc.role, self.time));
        }
        Ok(())
    }

    /// Copies `other` into `self`, reusing the allocations (no reallocation
    /// when the node counts match). Bitwise copy.
    pub fn assign(&mut self, other: &InterfaceState) {
        self.geometry = other.geometry;
        self.time = other.time;
        if !Arc::ptr_eq(&self.faces, &other.faces) {
            self.faces = other.faces.clone();
        }
        copy_vec(&mut self.positions, &other.positions);
        copy_vec(&mut self.velocities, &other.velocities);
        copy_vec(&mut self.tractions, &other.tractions);
        self.rigid = other.rigid;
        self.support = other.support;
        self.force = other.force;
    }

    /// Bitwise equality of all floating-point data (unlike `==`, NaN equals
    /// itself and -0.0 differs from 0.0). Used by the reproducibility checks.
    pub fn bitwise_eq(&self, other: &InterfaceState) -> bool {
        let vb = |a: &[Vec3], b: &[Vec3]| {
            a.len() == b.len()
                && a.iter()
                    .zip(b)
                    .all(|(x, y)| x.iter().zip(y).all(|(p, q)| p.to_bits() == q.to_bits()))
        };
        let pb = |a: &RigidPose, b: &RigidPose| {
            vb(&[a.point, a.normal, a.velocity], &[b.point, b.normal, b.velocity]) && a.radius.to_bits() == b.radius.to_bits()
        };
        self.geometry == other.geometry
            && self.time.to_bits() == other.time.to_bits()
            && self.faces[..] == other.faces[..]
            && vb(&self.positions, &other.positions)
            && vb(&self.velocities, &other.velocities)
            && vb(&self.tractions, &other.tractions)
            && pb(&self.rigid, &other.rigid)
            && match (&self.support, &other.support) {
                (Some(a), Some(b)) => pb(a, b),
                (None, None) => true,
                _ => false,
            }
            && vb(&[self.force], &[other.force])
    }
}

fn copy_vec(dst: &mut Vec<Vec3>, src: &[Vec3]) {
    dst.clear();
    dst.extend_from_slice(src);
}

/// Per-node or per-point data of the wrong length handed to a solver.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("{what}: got {got} values, expected {expected}")]
pub struct LengthMismatch {
    /// What the values are.
    pub what: &'static str,
    /// Number given.
    pub got: usize,
    /// Number expected.
    pub expected: usize,
}

impl LengthMismatch {
    /// `Ok` when `got == expected`, else the mismatch naming `what`.
    pub fn check(what: &'static str, got: usize, expected: usize) -> Result<(), Self> {
        if got == expected {
            Ok(())
        } else {
            Err(Self { what, got, expected })
        }
    }
}

/// Scalar observables a participant reports after a step, by name.
///
/// Keys carry their unit as a suffix (`contact_angle_deg`, `contact_radius_m`,
/// `reaction_force_z_n`, `kinetic_energy_j`, ...). Ordered, so JSON output
/// and recordings are deterministic.
pub type Observables = BTreeMap<String, f64>;

/// What [`Participant::advance`](crate::participant::Participant::advance)
/// reports besides the new interface state.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct StepReport {
    /// Number of internal substeps taken to cover the coupling step (1 when
    /// the participant did not subcycle).
    pub substeps: u32,
}

/// Node tractions (Pa) from each face's force and area (N, m², as
/// [`fem::SurfaceQuadrature::face_sums`] gives them): the area-weighted mean
/// of the face-mean tractions around each node. A node repeated within a
/// degenerate face counts once. Returns the node tractions and the total
/// force (N), summed in face order. Both solvers report their applied
/// adhesion this way (`InterfaceState::tractions`, `force`).
pub fn nodal_tractions(faces: &[Face], n_nodes: usize, face_sums: &[(Vec3, f64)]) -> (Vec<Vec3>, Vec3) {
    let mut acc = vec![Vec3::zeros(); n_nodes];
    let mut area = vec![0.0; n_nodes];
    let mut force = Vec3::zeros();
    for (face, &(ft, fa)) in faces.iter().zip(face_sums) {
        force += ft;
        let mut seen = [u32::MAX; 4];
        for (j, &n) in face.iter().enumerate() {
            if seen[..j].contains(&n) {
                continue;
            }
            seen[j] = n;
            acc[n as usize] += ft;
            area[n as usize] += fa;
        }
    }
    for (a, w) in acc.iter_mut().zip(&area) {
        if *w > 0.0 {
            *a /= *w;
        }
    }
    (acc, force)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn check_catches_mismatch() {
        let desc = InterfaceDescription {
            role: Role::Solid,
            name: "plate".into(),
            geometry: Geometry::Plate,
            node_count: 0,
            faces: Arc::from(Vec::new()),
        };
        let s = InterfaceState::plate(0.0, Vec3::zeros(), Vec3::z(), Vec3::zeros());
        assert!(s.check(&desc).is_ok());
        let mut bad = s.clone();
        bad.rigid.point[0] = f64::NAN;
        assert!(bad.check(&desc).is_err());
        assert!(InterfaceState::none().check(&desc).is_err());
    }

    #[test]
    fn nodal_tractions_average_faces_and_sum_the_force() {
        // Two unit faces sharing an edge, uniform traction on the first only.
        let faces = [[0, 1, 2, 3], [1, 4, 5, 2]];
        let sums = [(Vec3::new(0.0, 0.0, -2.0), 1.0), (Vec3::zeros(), 1.0)];
        let (n, f) = nodal_tractions(&faces, 6, &sums);
        assert_eq!(f, Vec3::new(0.0, 0.0, -2.0));
        assert_eq!(n[0], Vec3::new(0.0, 0.0, -2.0));
        assert_eq!(n[1], Vec3::new(0.0, 0.0, -1.0));
        assert_eq!(n[4], Vec3::zeros());
    }
}
