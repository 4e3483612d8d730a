//! One solver-side interface over every substrate kind. A scene switches
//! between them with `substrate.kind` alone: the coupling talks to a
//! [`Substrate`] and never to a concrete kind.
//!
//! | operation | elastic | rigid plate | rigid sphere | none |
//! |---|---|---|---|---|
//! | [`Substrate::advance`] | one explicit step | clock only | follows its path | clock only |
//! | [`Substrate::write_state`] | interface node positions, velocities | plane | sphere (and its support plate) | nothing |
//! | [`Substrate::adhesion_from_partner`] | tractions on its own surface from a partner mesh, and the wetting reaction | closed form at the partner's points | closed form at the partner's points | none |
//! | [`Substrate::reaction_force`] | support reaction at the fixed base and rollers | -sum of partner tractions | the sphere's share of -sum of partner tractions (the support plate's is apart) | zero |
//! | [`Substrate::checkpoint`] / [`Substrate::restore`] | the state, bitwise | pose and clock | pose and clock | clock |

use crate::config::SubstrateConfig;
use crate::elastic::{ElasticState, ElasticSubstrate};
use crate::rigid::{RigidPlate, RigidSphere};
use crate::statics::{solve_static, StaticOptions};
use crate::{SolidError, Vec3};
use fem::{SurfacePoint, SurfaceQuadrature};
use interface::adhesion::{HeldAdhesion, LinearWall, LjParams, Partner, PartnerMesh, PreparedPartner, TargetLoads, WettingReaction};
use interface::exchange::{Face, Geometry, InterfaceState};

/// A substrate of any kind.
#[derive(Clone, Debug)]
pub enum Substrate {
    /// The elastic cylinder.
    Elastic(Box<ElasticSubstrate>),
    /// A rigid half-space.
    RigidPlate(RigidPlate),
    /// A rigid sphere on a path, with an optional fixed support plate the
    /// partner feels too (two rigid bodies served by one participant).
    RigidSphere(RigidSphere, Option<RigidPlate>),
    /// No substrate (a free droplet's partner).
    None {
        /// Simulated time, s.
        time_s: f64,
    },
}

/// A checkpoint of any substrate: restore it with [`Substrate::restore`].
#[derive(Clone, Debug, PartialEq)]
pub enum SubstrateCheckpoint {
    /// Elastic state.
    Elastic(Box<ElasticState>),
    /// Rigid plate.
    RigidPlate(RigidPlate),
    /// Rigid sphere and its support plate.
    RigidSphere(RigidSphere, Option<RigidPlate>),
    /// No substrate: the clock.
    None(f64),
}

/// The adhesion a substrate evaluated against its partner for one step.
#[derive(Clone, Debug, PartialEq)]
pub struct Adhesion {
    /// Tractions, Pa: on this substrate's own surface points (elastic) or on
    /// the partner's (rigid).
    pub tractions: Vec<Vec3>,
    /// The points the tractions act at (own or partner's, as above): the
    /// target-side adaptive rule of [`PreparedPartner::target_loads`].
    pub points: Vec<SurfacePoint>,
    /// Per face of the surface the points lie on (own or partner's): the
    /// force Σ t da, N, and the area Σ da, m².
    pub face_sums: Vec<(Vec3, f64)>,
    /// The total force on the substrate, N: Σ t da (elastic), or the
    /// reaction -Σ t da of the partner's tractions (rigid).
    pub force: Vec3,
    /// Σ |t| da over the points, N: the scale the balance of the two
    /// sides' forces is judged against.
    pub force_abs_n: f64,
    /// The reaction of the liquid's wetting energy on this substrate, N
    /// (elastic, when a [`WettingReaction`] is given; zero otherwise).
    pub wetting_force: Vec3,
    /// A sphere's support plate: its share of `force`, the reaction of the
    /// partner's tractions from the plate, N (zero otherwise).
    pub support_force: Vec3,
    /// Whether the integral was taken (false: held loads were used).
    pub integral: bool,
    /// Points of the held loads that took their density afresh
    /// ([`interface::adhesion::HeldLoads::afresh`]; 0 when the integral was taken).
    pub points_afresh: usize,
    /// The integral taken, held for the next steps (elastic, with
    /// [`Holding`]).
    pub held: Option<HeldAdhesion>,
}

/// How [`Substrate::adhesion_holding`] may hold an elastic substrate's
/// adhesion integral.
#[derive(Clone, Copy, Debug)]
pub struct Holding<'a> {
    /// The integral held so far, if any.
    pub held: Option<&'a HeldAdhesion>,
    /// How far its points and the watched partner nodes may move, m.
    pub distance_m: f64,
    /// The partner's reported tractions, Pa, one per partner node: a new
    /// integral watches the nodes with a non-zero one.
    pub partner_tractions: &'a [Vec3],
    /// The partner's node velocities, m/s: a new integral is held only
    /// where the next step's moves may stay within the distance
    /// ([`HeldAdhesion::may_hold`]).
    pub partner_velocities: &'a [Vec3],
    /// The coupling step those moves are taken over, s.
    pub step_s: f64,
    /// The adhesion force the partner reported applying, N: a held
    /// integral ends once the two bodies' forces drift apart
    /// ([`HeldAdhesion::balanced`]).
    pub partner_force: Vec3,
}

impl Adhesion {
    fn none() -> Self {
        Adhesion {
            tractions: Vec::new(),
            points: Vec::new(),
            face_sums: Vec::new(),
            force: Vec3::zeros(),
            force_abs_n: 0.0,
            wetting_force: Vec3::zeros(),
            support_force: Vec3::zeros(),
            integral: true,
            points_afresh: 0,
            held: None,
        }
    }

    fn new(tractions: Vec<Vec3>, points: Vec<SurfacePoint>, rule: &SurfaceQuadrature, force: Vec3) -> Self {
        let face_sums = rule.face_sums(&tractions, &points);
        let force_abs_n = tractions.iter().zip(&points).map(|(t, q)| t.norm() * q.da).sum();
        Adhesion {
            tractions,
            points,
            face_sums,
            force,
            force_abs_n,
            wetting_force: Vec3::zeros(),
            support_force: Vec3::zeros(),
            integral: true,
            points_afresh: 0,
            held: None,
        }
    }
}

impl Substrate {
    /// Builds the substrate a configuration describes (meshes only for "elastic").
    pub fn build(cfg: &SubstrateConfig) -> Result<Self, SolidError> {
        Ok(match cfg {
            SubstrateConfig::Elastic { geometry, elastic } => {
                let mut e = ElasticSubstrate::new(geometry.mesh(), elastic.clone())?;
                // The mesh is the stress-free bulk; its Gurtin-Murdoch surface
                // stress would set an undisturbed slab ringing (pm at the
                // top, 1e-7 N at the base), which the LJ gap stiffness turns
                // into hundreds of MPa of spurious traction. Start at rest
                // in the static equilibrium of the two instead.
                if !elastic.surface.is_zero() {
                    solve_static(&mut e, StaticOptions::default())?;
                }
                Substrate::Elastic(Box::new(e))
            }
            SubstrateConfig::RigidPlate { top_z_m } => Substrate::RigidPlate(RigidPlate::horizontal(*top_z_m)),
            SubstrateConfig::RigidSphere {
                radius_m,
                path,
                support_plate_top_z_m,
            } => Substrate::RigidSphere(
                RigidSphere::new(*radius_m, path.clone())?,
                support_plate_top_z_m.map(RigidPlate::horizontal),
            ),
            SubstrateConfig::None => Substrate::None { time_s: 0.0 },
        })
    }

    /// The kind, as named in scenes (`substrate.kind`).
    pub fn kind(&self) -> &'static str {
        match self {
            Substrate::Elastic(_) => "elastic",
            Substrate::RigidPlate(_) => "rigid-plate",
            Substrate::RigidSphere(..) => "rigid-sphere",
            Substrate::None { .. } => "none",
        }
    }

    /// The kind of surface the partner sees.
    pub fn geometry(&self) -> Geometry {
        match self {
            Substrate::Elastic(_) => Geometry::Mesh,
            Substrate::RigidPlate(_) => Geometry::Plate,
            Substrate::RigidSphere(..) => Geometry::Sphere,
            Substrate::None { .. } => Geometry::None,
        }
    }

    /// The interface faces over the interface nodes' local numbering
    /// (elastic; empty for the others). Constant for the run.
    pub fn interface_faces(&self) -> Vec<Face> {
        match self {
            Substrate::Elastic(e) => e.interface().local.faces.iter().map(|f| f.map(|n| n as u32)).collect(),
            _ => Vec::new(),
        }
    }

    /// The elastic substrate, if this is one.
    pub fn as_elastic(&self) -> Option<&ElasticSubstrate> {
        match self {
            Substrate::Elastic(e) => Some(e),
            _ => None,
        }
    }

    /// The elastic substrate, mutably, if this is one.
    pub fn as_elastic_mut(&mut self) -> Option<&mut ElasticSubstrate> {
        match self {
            Substrate::Elastic(e) => Some(e),
            _ => None,
        }
    }

    /// Simulated time, s.
    pub fn time_s(&self) -> f64 {
        match self {
            Substrate::Elastic(e) => e.time_s(),
            Substrate::RigidPlate(p) => p.time_s(),
            Substrate::RigidSphere(s, _) => s.time_s(),
            Substrate::None { time_s } => *time_s,
        }
    }

    /// Largest stable time step, s (before a safety factor); infinite for
    /// the rigid kinds, which impose no limit.
    pub fn stable_dt_s(&self) -> f64 {
        match self {
            Substrate::Elastic(e) => e.stable_dt().stable_s,
            _ => f64::INFINITY,
        }
    }

    /// Advances by `dt` s with the loads in force.
    pub fn advance(&mut self, dt: f64) -> Result<(), SolidError> {
        match self {
            Substrate::Elastic(e) => e.step(dt).map(|_| ()),
            Substrate::RigidPlate(p) => {
                p.advance(dt);
                Ok(())
            }
            Substrate::RigidSphere(s, support) => {
                s.advance(dt);
                if let Some(p) = support {
                    p.advance(dt);
                }
                Ok(())
            }
            Substrate::None { time_s } => {
                *time_s += dt;
                Ok(())
            }
        }
    }

    /// Writes the surface the partner sees at the current time into
    /// `state`, reusing its allocations: interface node positions and
    /// velocities (elastic, local numbering of [`Self::interface_faces`]), the
    /// pose of a rigid body, or nothing. Tractions and force are left alone.
    pub fn write_state(&self, state: &mut InterfaceState) {
        state.time = self.time_s();
        state.geometry = self.geometry();
        match self {
            Substrate::Elastic(e) => {
                let nodes = &e.interface().local.nodes;
                state.positions.clear();
                state.positions.extend(nodes.iter().map(|&n| e.positions()[n]));
                state.velocities.clear();
                state.velocities.extend(nodes.iter().map(|&n| e.velocities()[n]));
                state.tractions.resize(nodes.len(), Vec3::zeros());
            }
            Substrate::RigidPlate(p) => {
                state.rigid.point = p.point;
                state.rigid.normal = p.normal;
            }
            Substrate::RigidSphere(s, support) => {
                state.rigid.point = s.centre();
                state.rigid.radius = s.radius_m;
                state.rigid.velocity = s.velocity();
                state.support = support.as_ref().map(|p| interface::exchange::RigidPose {
                    point: p.point,
                    normal: p.normal,
                    radius: 0.0,
                    velocity: Vec3::zeros(),
                });
            }
            Substrate::None { .. } => {}
        }
    }

    /// Adhesion with a meshed partner (the liquid surface: node positions
    /// and quads), frozen over the coming step (unilateral approximation,
    /// seed (3.30)-(3.32)). The surface that feels the tractions is
    /// integrated with the adaptive target-side rule
    /// ([`PreparedPartner::target_loads`]), so that this side's force
    /// and the partner's are action and reaction.
    ///
    /// * Elastic: the traction (2.15)-(2.16) from the partner at this
    ///   substrate's own surface points, applied as the consistent nodal
    ///   forces of the rule from the next step on; `law` has k = solid, l =
    ///   liquid. With `wetting`, the reaction of the liquid's wetting energy
    ///   on the surface is added ([`WettingReaction`]).
    /// * Rigid: the closed forms at the partner's points; `law` has k =
    ///   liquid, l = solid; the force is the reaction on the rigid body. A
    ///   sphere with a support plate evaluates both, each over its own
    ///   target-side rule (the partner sums them in the same order: sphere,
    ///   then plate); the force is the sum of both reactions, the returned
    ///   tractions and points are the sphere's.
    /// * None: nothing.
    pub fn adhesion_from_partner(
        &mut self,
        law: &LjParams,
        positions: &[Vec3],
        faces: &[Face],
        wetting: Option<&WettingReaction>,
    ) -> Result<Adhesion, SolidError> {
        self.adhesion_holding(law, positions, faces, wetting, None)
    }

    /// [`Self::adhesion_from_partner`], where an elastic substrate may hold
    /// its adhesion integral ([`HeldAdhesion`], `adhesion.refresh_gap_fraction`):
    /// with `holding`, the held loads of `holding.held` are used while they
    /// hold, else the integral is taken and returned held
    /// ([`Adhesion::held`]). The wetting reaction and the wall model are
    /// taken as always. The rigid kinds and none take theirs every time.
    pub fn adhesion_holding(
        &mut self,
        law: &LjParams,
        positions: &[Vec3],
        faces: &[Face],
        wetting: Option<&WettingReaction>,
        holding: Option<Holding>,
    ) -> Result<Adhesion, SolidError> {
        let rigid_points = |shape: Partner| -> Result<(SurfaceQuadrature, Vec<SurfacePoint>), SolidError> {
            let rule = PreparedPartner::new(law, &shape)?.target_quadrature(positions, faces);
            let points = rule.points(positions, faces);
            Ok((rule, points))
        };
        match self {
            Substrate::Elastic(e) => {
                let partner = PreparedPartner::new(law, &Partner::Mesh { positions, faces })?;
                let x = e.positions();
                let quads = &e.interface().quads;
                let kept = holding.as_ref().and_then(|h| {
                    h.held?
                        .balanced_loads(x, quads, (&partner, positions, h.partner_force), h.distance_m)
                });
                let integral = kept.is_none();
                let points_afresh = kept.as_ref().map_or(0, |h| h.afresh);
                let loads = match kept {
                    Some(h) => h.loads,
                    None => partner.target_loads(x, quads)?,
                };
                let held = match (&holding, integral) {
                    (Some(h), true) => {
                        let partner_vt = (h.partner_velocities, h.partner_tractions, faces);
                        HeldAdhesion::may_hold(&loads, e.velocities(), quads, partner_vt, h.step_s, h.distance_m)
                            .then(|| HeldAdhesion::new(&loads, &partner, (positions, faces), h.partner_tractions, h.partner_force))
                    }
                    _ => None,
                };
                let TargetLoads {
                    rule,
                    points,
                    tractions: t,
                } = loads;
                let mut f = vec![Vec3::zeros(); x.len()];
                rule.add_forces(quads, &points, &t, &mut f);
                let force = f.iter().sum();
                let wetting_force = match wetting {
                    Some(w) => {
                        let own: Vec<Face> = quads.iter().map(|q| q.map(|n| n as u32)).collect();
                        let surface = PartnerMesh::new(law, x, &own)?;
                        w.add_forces(&surface, quads, positions, faces, &mut f)
                    }
                    None => Vec3::zeros(),
                };
                // The gap stiffness's response to the copper's own motion
                // over the step (module docs of `interface::adhesion::wall`).
                let mut area = vec![Vec3::zeros(); x.len()];
                for q in quads {
                    let v = fem::surface::quad_nodal_area_vectors(&q.map(|n| x[n]));
                    for (&n, v) in q.iter().zip(v) {
                        area[n] += v;
                    }
                }
                let mut wall = LinearWall::none();
                wall.add_partner(&partner, x, &area, &e.interface().local.nodes);
                e.set_nodal_forces(&f)?;
                e.set_wall(wall);
                e.set_point_tractions(&vec![Vec3::zeros(); e.interface().n_points()])?;
                Ok(Adhesion {
                    wetting_force,
                    integral,
                    points_afresh,
                    held,
                    ..Adhesion::new(t, points, &rule, force)
                })
            }
            Substrate::RigidPlate(p) => {
                let (rule, points) = rigid_points(Partner::Plate {
                    point: p.point,
                    normal: p.normal,
                })?;
                let t = p.tractions_on_partner(law, &points)?;
                Ok(Adhesion::new(t, points, &rule, p.reaction_force()))
            }
            Substrate::RigidSphere(s, support) => {
                let (rule, points) = rigid_points(Partner::Sphere {
                    centre: s.centre(),
                    radius: s.radius_m,
                })?;
                let t = s.tractions_on_partner(law, &points)?;
                let mut a = Adhesion::new(t, points, &rule, s.reaction_force());
                if let Some(p) = support {
                    let (_, points) = rigid_points(Partner::Plate {
                        point: p.point,
                        normal: p.normal,
                    })?;
                    let t = p.tractions_on_partner(law, &points)?;
                    a.support_force = p.reaction_force();
                    a.force += a.support_force;
                    a.force_abs_n += t.iter().zip(&points).map(|(t, q)| t.norm() * q.da).sum::<f64>();
                }
                Ok(a)
            }
            Substrate::None { .. } => Ok(Adhesion::none()),
        }
    }

    /// Rigid kinds: closed-form tractions at arbitrary partner points (with
    /// their area weights for the reaction). Elastic and none: unsupported.
    pub fn closed_form_tractions(&mut self, law: &LjParams, points: &[SurfacePoint]) -> Result<Vec<Vec3>, SolidError> {
        match self {
            Substrate::RigidPlate(p) => p.tractions_on_partner(law, points),
            Substrate::RigidSphere(s, _) => s.tractions_on_partner(law, points),
            Substrate::Elastic(_) => Err(SolidError::Unsupported {
                kind: "elastic",
                what: "closed-form tractions (use adhesion_from_partner)",
            }),
            Substrate::None { .. } => Err(SolidError::Unsupported {
                kind: "none",
                what: "closed-form tractions",
            }),
        }
    }

    /// The reaction force, N: the support reaction of the elastic body (fixed
    /// base and rollers), or the adhesion reaction on a rigid body (for the
    /// sphere its own, without its support plate's).
    pub fn reaction_force(&self) -> Vec3 {
        match self {
            Substrate::Elastic(e) => e.reaction_force(),
            Substrate::RigidPlate(p) => p.reaction_force(),
            Substrate::RigidSphere(s, _) => s.reaction_force(),
            Substrate::None { .. } => Vec3::zeros(),
        }
    }

    /// A checkpoint of the whole state.
    pub fn checkpoint(&self) -> SubstrateCheckpoint {
        match self {
            Substrate::Elastic(e) => SubstrateCheckpoint::Elastic(Box::new(e.checkpoint())),
            Substrate::RigidPlate(p) => SubstrateCheckpoint::RigidPlate(p.clone()),
            Substrate::RigidSphere(s, p) => SubstrateCheckpoint::RigidSphere(s.clone(), p.clone()),
            Substrate::None { time_s } => SubstrateCheckpoint::None(*time_s),
        }
    }

    /// Returns bitwise to a checkpoint of this substrate.
    ///
    /// # Panics
    /// If the checkpoint belongs to another kind.
    pub fn restore(&mut self, cp: &SubstrateCheckpoint) {
        match (self, cp) {
            (Substrate::Elastic(e), SubstrateCheckpoint::Elastic(s)) => e.restore(s),
            (Substrate::RigidPlate(p), SubstrateCheckpoint::RigidPlate(c)) => *p = c.clone(),
            (Substrate::RigidSphere(s, p), SubstrateCheckpoint::RigidSphere(c, q)) => {
                *s = c.clone();
                *p = q.clone();
            }
            (Substrate::None { time_s }, SubstrateCheckpoint::None(t)) => *time_s = *t,
            (s, c) => panic!("checkpoint of another kind ({c:?}) restored into a {} substrate", s.kind()),
        }
    }

    /// Sets the worker threads of the element loops (elastic); results do not change.
    pub fn set_threads(&mut self, threads: usize) {
        if let Substrate::Elastic(e) = self {
            e.set_threads(threads);
        }
    }
}
