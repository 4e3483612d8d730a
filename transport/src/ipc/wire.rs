//! The zero-copy wire records: `#[repr(C)]` plain-old-data headers and
//! slices that travel as iceoryx2 payloads, written in place into shared
//! memory, and their conversion from and to the [`InterfaceState`] of the
//! coupling contract. The records carry `[f64; 3]`; the conversion is the
//! copy into (or out of) shared memory that a send needs anyway.

use iceoryx2::prelude::ZeroCopySend;
use interface::exchange::{Face, Geometry, InterfaceState, RigidPose, Role, Vec3};

/// User header of an interface-state sample; the payload is a slice of
/// [`NodeRecord`] of length `node_count`.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, Default, ZeroCopySend)]
#[type_name("mmcl::StateHeader")]
pub struct StateHeader {
    /// [`Role::code`] of the participant this state belongs to.
    pub role: u32,
    /// [`Geometry::code`].
    pub geometry: u32,
    /// Number of [`NodeRecord`]s in the payload.
    pub node_count: u64,
    /// Coupling step this state ends (0 = initial state).
    pub step: u64,
    /// Coupling iteration within the step (0-based).
    pub iteration: u32,
    /// Status: 0 = ok; otherwise the sample carries an error (see [`StateHeader::STATUS_ERROR`]).
    pub status: u32,
    /// Number of substeps the participant took (see `StepReport::substeps`).
    pub substeps: u32,
    /// Padding, zero.
    pub reserved: u32,
    /// Simulated time, s.
    pub time: f64,
    /// The participant's stable time step at this state, s (0 when unknown).
    pub stable_dt: f64,
    /// Rigid pose: point (plate) or centre (sphere), m.
    pub point: [f64; 3],
    /// Rigid pose: plate normal.
    pub normal: [f64; 3],
    /// Rigid pose: sphere radius, m.
    pub radius: f64,
    /// Rigid-body velocity, m/s.
    pub velocity: [f64; 3],
    /// Total adhesion force applied, N.
    pub force: [f64; 3],
    /// Support plate beside the rigid body (`InterfaceState::support`): a
    /// point of its surface, m.
    pub support_point: [f64; 3],
    /// Support plate: unit normal; all zero when there is none.
    pub support_normal: [f64; 3],
}

impl StateHeader {
    /// `status` of a sample that reports a participant error other than an
    /// instability; the message follows on the `text` channel.
    pub const STATUS_ERROR: u32 = 1;
    /// `status` of a sample that reports an instability (a step guard).
    pub const STATUS_UNSTABLE: u32 = 2;
    /// `status` of a sample that reports a bad partner state.
    pub const STATUS_PARTNER: u32 = 3;
}

/// One interface node on the wire: position (m), velocity (m/s), applied
/// adhesion traction (Pa).
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, Default, ZeroCopySend)]
#[type_name("mmcl::NodeRecord")]
pub struct NodeRecord {
    /// Position, m.
    pub position: [f64; 3],
    /// Velocity, m/s.
    pub velocity: [f64; 3],
    /// Adhesion traction applied at the node, Pa.
    pub traction: [f64; 3],
}

/// One surface quad on the wire (node indices, see [`Face`]).
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, ZeroCopySend)]
#[type_name("mmcl::FaceRecord")]
pub struct FaceRecord {
    /// Node indices.
    pub nodes: Face,
}

/// Command codes of [`CommandHeader::kind`].
pub mod command {
    /// Reply with the description (faces on the faces channel) and the initial state.
    pub const DESCRIBE: u32 = 1;
    /// The payload carries the partner's faces ([`super::FaceRecord`] on the faces channel); no reply.
    pub const PARTNER_FACES: u32 = 2;
    /// Advance by `dt` against the partner state in the payload; reply with the new state.
    pub const ADVANCE: u32 = 3;
    /// Save a checkpoint; reply with an empty state sample as acknowledgement.
    pub const SAVE: u32 = 4;
    /// Restore the checkpoint; reply with the restored state.
    pub const RESTORE: u32 = 5;
    /// Reply with the observables.
    pub const OBSERVE: u32 = 6;
    /// Set the thread count to `threads`; no reply.
    pub const THREADS: u32 = 7;
    /// Exit the serve loop; no reply.
    pub const SHUTDOWN: u32 = 8;
}

/// User header of a coupler-to-participant command sample. For
/// [`command::ADVANCE`] the payload is the partner's state as
/// [`NodeRecord`]s and `partner` carries the rest of the partner state.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, Default, ZeroCopySend)]
#[type_name("mmcl::CommandHeader")]
pub struct CommandHeader {
    /// One of the [`command`] codes.
    pub kind: u32,
    /// Thread count for [`command::THREADS`].
    pub threads: u32,
    /// Coupling step (1-based for `ADVANCE`).
    pub step: u64,
    /// Coupling iteration within the step.
    pub iteration: u32,
    /// Padding, zero.
    pub reserved: u32,
    /// Step size for `ADVANCE`, s.
    pub dt: f64,
    /// The partner's state header (for `ADVANCE`).
    pub partner: StateHeader,
}

/// One named scalar observable on the wire (see `interface::exchange::Observables`).
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, ZeroCopySend)]
#[type_name("mmcl::ObservableRecord")]
pub struct ObservableRecord {
    /// UTF-8 name, zero-padded (at most [`ObservableRecord::NAME_LEN`] bytes).
    pub name: [u8; 48],
    /// Value, in the unit its name states.
    pub value: f64,
}

impl ObservableRecord {
    /// Maximum name length in bytes.
    pub const NAME_LEN: usize = 48;

    /// A record; the name is truncated to [`ObservableRecord::NAME_LEN`] bytes (at a char boundary).
    pub fn new(name: &str, value: f64) -> Self {
        let mut buf = [0u8; 48];
        let mut end = name.len().min(Self::NAME_LEN);
        while !name.is_char_boundary(end) {
            end -= 1;
        }
        buf[..end].copy_from_slice(&name.as_bytes()[..end]);
        Self { name: buf, value }
    }

    /// The name as a string (up to the first zero byte).
    pub fn name(&self) -> &str {
        let end = self.name.iter().position(|&b| b == 0).unwrap_or(self.name.len());
        std::str::from_utf8(&self.name[..end]).unwrap_or("?")
    }
}

impl Default for ObservableRecord {
    fn default() -> Self {
        Self { name: [0; 48], value: 0.0 }
    }
}

/// The wire header of `state` (node payload not included).
pub fn header(state: &InterfaceState, role: Role, step: u64, iteration: u32) -> StateHeader {
    StateHeader {
        role: role.code(),
        geometry: state.geometry.code(),
        node_count: state.positions.len() as u64,
        step,
        iteration,
        status: 0,
        substeps: 1,
        reserved: 0,
        time: state.time,
        stable_dt: 0.0,
        point: state.rigid.point.into(),
        normal: state.rigid.normal.into(),
        radius: state.rigid.radius,
        velocity: state.rigid.velocity.into(),
        force: state.force.into(),
        support_point: state.support.map_or([0.0; 3], |s| s.point.into()),
        support_normal: state.support.map_or([0.0; 3], |s| s.normal.into()),
    }
}

/// Node `i` of `state` as a wire record.
pub fn node_record(state: &InterfaceState, i: usize) -> NodeRecord {
    NodeRecord {
        position: state.positions[i].into(),
        velocity: state.velocities[i].into(),
        traction: state.tractions[i].into(),
    }
}

/// Fills `state` from a wire header and node records, keeping its `faces`
/// (topology is exchanged once, not with every state). Reuses allocations.
pub fn assign(state: &mut InterfaceState, header: &StateHeader, nodes: &[NodeRecord]) -> Result<(), String> {
    state.geometry = Geometry::from_code(header.geometry).ok_or_else(|| format!("bad geometry code {}", header.geometry))?;
    if header.node_count as usize != nodes.len() {
        return Err(format!("header says {} nodes, payload has {}", header.node_count, nodes.len()));
    }
    state.time = header.time;
    state.rigid = RigidPose {
        point: header.point.into(),
        normal: header.normal.into(),
        radius: header.radius,
        velocity: header.velocity.into(),
    };
    // A plate normal is never zero, so a zero one means no support plate.
    state.support = (header.support_normal != [0.0; 3]).then(|| RigidPose {
        point: header.support_point.into(),
        normal: header.support_normal.into(),
        radius: 0.0,
        velocity: Vec3::zeros(),
    });
    state.force = header.force.into();
    state.positions.clear();
    state.velocities.clear();
    state.tractions.clear();
    state.positions.extend(nodes.iter().map(|r| Vec3::from(r.position)));
    state.velocities.extend(nodes.iter().map(|r| Vec3::from(r.velocity)));
    state.tractions.extend(nodes.iter().map(|r| Vec3::from(r.traction)));
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use interface::exchange::Face;
    use std::sync::Arc;

    #[test]
    fn wire_round_trip_is_bitwise() {
        let faces: Arc<[Face]> = Arc::from(vec![[0, 1, 2, 3]]);
        let mut s = InterfaceState::mesh(
            1.5e-12,
            faces.clone(),
            vec![
                Vec3::new(0.0, 0.0, 1e-9),
                Vec3::new(1e-9, 0.0, 0.0),
                Vec3::new(1e-9, 1e-9, -0.0),
                Vec3::new(0.0, 1e-9, f64::MIN_POSITIVE),
            ],
            vec![Vec3::new(1.0, 2.0, 3.0); 4],
        );
        s.tractions[2] = Vec3::new(1e6, -2e6, 3.25);
        s.force = Vec3::new(0.0, 0.0, -1e-9);
        let h = header(&s, Role::Liquid, 7, 2);
        let nodes: Vec<NodeRecord> = (0..4).map(|i| node_record(&s, i)).collect();
        let mut r = InterfaceState::none();
        r.faces = faces;
        assign(&mut r, &h, &nodes).unwrap();
        assert!(r.bitwise_eq(&s));
        assert_eq!(Role::from_code(h.role), Some(Role::Liquid));
    }

    #[test]
    fn sphere_and_support_plate_round_trip() {
        let mut s = InterfaceState::sphere(2e-11, Vec3::new(0.0, 0.0, 9e-9), 5e-9, Vec3::new(0.0, 0.0, -200.0));
        s.support = Some(RigidPose {
            point: Vec3::new(0.0, 0.0, -0.0),
            normal: Vec3::z(),
            radius: 0.0,
            velocity: Vec3::zeros(),
        });
        let mut r = InterfaceState::none();
        assign(&mut r, &header(&s, Role::Solid, 3, 0), &[]).unwrap();
        assert!(r.bitwise_eq(&s));
        // Without a support plate none comes back.
        s.support = None;
        assign(&mut r, &header(&s, Role::Solid, 3, 0), &[]).unwrap();
        assert!(r.bitwise_eq(&s) && r.support.is_none());
    }

    #[test]
    fn observable_names_truncate_at_char_boundary() {
        let r = ObservableRecord::new("contact_angle_deg", 42.0);
        assert_eq!(r.name(), "contact_angle_deg");
        let long = "é".repeat(40);
        assert!(ObservableRecord::new(&long, 0.0).name().len() <= 48);
    }
}
