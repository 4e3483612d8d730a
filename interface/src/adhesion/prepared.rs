//! A partner prepared once for the many queries of a coupling step: the
//! adhesive tractions at a set of targets and the gap of a point to the
//! partner surface. A meshed partner's reduced geometry and cell grid are
//! built once ([`PartnerMesh`]) and reused for every target and every
//! substep of the step over which the partner is frozen.
//!
//! # The traction the solvers apply
//! The LJ interaction of two bodies is a body force b = -grad u on body k,
//! u(x) = beta_k beta_l \int_{V_l} phi(|x - y|) dV_y the energy density of
//! body l's field at x. The stress (2.15) sigma = beta_k beta_l \int_{S_l}
//! n_l (x) s psi(|s|) da satisfies div sigma = b, and its trace is -u:
//! psi(s) = s^-3 \int_s^inf phi r^2 dr makes s psi(|s|) a field whose
//! divergence is -phi, so \int_{S_l} (n_l . s) psi da = -\int_{V_l} phi dV.
//! The seed's traction (2.16) t = sigma . n_k has the right resultant on a
//! closed body, but it is not the gradient of any energy once the body
//! deforms: a drop released above a rigid plate without viscosity gains
//! 2.6 % of its energy in 3 ps with it. The traction of the energy itself,
//!
//! t = -u n_k = tr(sigma) n_k,
//!
//! is the exact variation of U = \int_{V_k} u dV over the surface
//! (dU = \oint u (dx . n) da), so the same drop keeps its energy to 2.5e-5
//! (see `docs/architecture.md` and the README). It has the same resultant
//! (\oint u n da = \int grad u dV), equal and opposite on the two bodies
//! (u is a volume integral of the central pair potential), and it is the
//! same number for the plate: sigma = sigma_zz e e there, so -u n = sigma_zz n
//! where (2.16) gives sigma_zz (e . n) e. With the cutoff (psi truncated,
//! not shifted) u is the energy of the pair potential phi below r_c plus a
//! shell term at r_c: still central, so all of this still holds.

use super::plate::{equilibrium_gap_truncated, max_attractive_traction, plate_normal_traction_truncated};
use super::surface::{rigid_stresses, Partner, PartnerMesh, Target};
use super::{AdhesionError, LjParams, Tensor};
use fem::surface::FaceNodes;
use fem::{Refinement, SurfaceQuadrature, Vec3};

/// A partner surface ready for queries.
#[derive(Clone, Debug)]
pub enum PreparedPartner {
    /// A meshed partner with its reduced geometry and cell grid.
    Mesh(Box<PartnerMesh>),
    /// A rigid half-space: a point of its surface and its unit outward normal.
    Plate {
        /// The law.
        law: LjParams,
        /// A point of the plate surface, m.
        point: Vec3,
        /// Unit outward normal.
        normal: Vec3,
    },
    /// A rigid sphere.
    Sphere {
        /// The law.
        law: LjParams,
        /// Centre, m.
        centre: Vec3,
        /// Radius, m.
        radius: f64,
    },
}

/// Tolerance of the target-side refinement: each piece's integral of its
/// indicator (the traction's energy density against a meshed partner, the
/// plate law's pressure against a rigid one) is converged to this fraction
/// of the law's largest attraction times the piece's area (see
/// [`PreparedPartner::target_loads`]). At 3e-3 the default spreading run's
/// largest imbalance rose from 5.0e-3 to 6.9e-3 and the cost stayed the
/// same: it is the children every tested piece keeps that cost.
pub const TARGET_TOLERANCE: f64 = 1e-3;

/// Most halvings of a target fan triangle's sides (at most 4^2 = 16 pieces
/// each). On the default spreading run (20 ps, every step recorded; README
/// *Action and reaction*) the action-reaction imbalance |F_L + F_S| / Σ|t| da
/// had median 9.2e-4, 90th percentile 2.4e-3 and largest 5.0e-3 at depth 2;
/// 2.4e-4, 9.5e-4 and 5.0e-3 at depth 3 for 1.6 times the wall time; at
/// depth 1 (every tested fan triangle kept as its 4 children, untested) the
/// median rose to 6.3e-3 with 77 of 282 steps above 1e-2.
pub const TARGET_MAX_DEPTH: u32 = 2;

/// The tractions of a partner on a target surface and the rule they are
/// integrated with ([`PreparedPartner::target_loads`]).
#[derive(Clone, Debug, Default)]
pub struct TargetLoads {
    /// The target-side rule.
    pub rule: SurfaceQuadrature,
    /// Its points on the target surface.
    pub points: Vec<Target>,
    /// The traction at each point, Pa.
    pub tractions: Vec<Vec3>,
}

impl TargetLoads {
    /// The force Σ t da, N.
    pub fn force(&self) -> Vec3 {
        self.tractions.iter().zip(&self.points).map(|(t, q)| t * q.da).sum()
    }

    /// Σ |t| da, N: the scale the balance of two sides' forces is judged against.
    pub fn force_abs_n(&self) -> f64 {
        self.tractions.iter().zip(&self.points).map(|(t, q)| t.norm() * q.da).sum()
    }
}

/// The refinement of the target-side rules.
fn target_refinement(law: &LjParams) -> Refinement {
    Refinement {
        tolerance: TARGET_TOLERANCE,
        scale: max_attractive_traction(law),
        max_depth: TARGET_MAX_DEPTH,
    }
}

/// The target rule against a meshed partner and the energy density at its
/// points (see [`PreparedPartner::target_loads`]).
fn mesh_target_rule<F: FaceNodes + Sync>(mesh: &PartnerMesh, x: &[Vec3], faces: &[F]) -> (SurfaceQuadrature, Vec<f64>) {
    let law = mesh.law();
    let tail = TAIL_GAP_A0 * equilibrium_gap_truncated(law);
    let density_near = |c: Vec3, r: f64| {
        let u = mesh.energy_density_near(c, r)?;
        // The gap is 1-Lipschitz: no point of the face is nearer than this
        // (with no answer, the centre is beyond the cutoff only if no
        // partner face's bounding sphere reaches it).
        let nearest = match mesh.gap(c) {
            Some((g, _)) => g - r,
            None if !mesh.reaches(c, 0.0) => law.cutoff_m - r,
            None => f64::NEG_INFINITY,
        };
        Some((u, if nearest > tail { 0 } else { TARGET_MAX_DEPTH }))
    };
    SurfaceQuadrature::refined_with_values(x, faces, density_near, &target_refinement(law))
}

/// Faces of the target whose every point lies farther than this many
/// equilibrium gaps (0.49 nm for water on copper) from a meshed partner keep
/// the plain rule, untested: the traction there is the smooth tail of the
/// law, below a sixth of its largest attraction. On the default spreading
/// run that saves a tenth of the wall time and moves the median and largest
/// imbalance by 4e-6 and 2e-5.
const TAIL_GAP_A0: f64 = 2.5;

impl PreparedPartner {
    /// Prepares `partner` for the law `law` (validated).
    pub fn new(law: &LjParams, partner: &Partner) -> Result<Self, AdhesionError> {
        law.validate()?;
        Ok(match *partner {
            Partner::Mesh { positions, faces } => PreparedPartner::Mesh(Box::new(PartnerMesh::new(law, positions, faces)?)),
            Partner::Plate { point, normal } => {
                let l = normal.norm();
                if !(l > 0.0 && l.is_finite()) {
                    return Err(AdhesionError::Geometry(format!("plate normal {normal:?} has no direction")));
                }
                PreparedPartner::Plate {
                    law: *law,
                    point,
                    normal: normal / l,
                }
            }
            Partner::Sphere { centre, radius } => {
                if !(radius > 0.0 && radius.is_finite()) {
                    return Err(AdhesionError::Geometry(format!("sphere radius {radius} m is not finite and > 0")));
                }
                PreparedPartner::Sphere { law: *law, centre, radius }
            }
        })
    }

    /// The law.
    pub fn law(&self) -> &LjParams {
        match self {
            PreparedPartner::Mesh(m) => m.law(),
            PreparedPartner::Plate { law, .. } | PreparedPartner::Sphere { law, .. } => law,
        }
    }

    /// How a target surface (node positions `x`, m, and its faces) is to be
    /// integrated against this partner: the rule of [`Self::target_loads`].
    pub fn target_quadrature<F: FaceNodes + Sync>(&self, x: &[Vec3], faces: &[F]) -> SurfaceQuadrature {
        match self {
            PreparedPartner::Mesh(mesh) => mesh_target_rule(mesh, x, faces).0,
            _ => self.rigid_target_rule(x, faces),
        }
    }

    /// The partner's tractions on a target surface (node positions `x`, m,
    /// and its faces) and the rule they are integrated with. Both bodies
    /// integrate the partner's traction over their own faces, and the sum
    /// of the two forces is zero only as far as both double integrals are
    /// exact over the same two surfaces. So the target faces are taken as
    /// the same flat fan triangles the partner's faces are integrated over,
    /// and each triangle is cut where the traction changes across it (at
    /// the contact line the gap goes from 0.2 to 1 nm within one 0.8 nm
    /// face, and a fixed rule there misses much of the force). Faces that
    /// cannot reach the partner get no points (their traction is zero).
    ///
    /// * A meshed partner: the rule is refined
    ///   ([`SurfaceQuadrature::refined_with_values`]) for the energy density
    ///   u itself, to [`TARGET_TOLERANCE`] times the largest attraction per
    ///   unit area, and the values the refinement computed are the
    ///   tractions -u n: nothing is evaluated twice. A cheaper indicator
    ///   misjudges the contact: inside it the gap sits at the law's zero,
    ///   where the plate law at the gap is about zero across a face while pm
    ///   differences in the gap change the traction by 8.5e19 Pa/m, and on
    ///   the contact line, where the traction changes sign, a piece's 3
    ///   points can agree with its children's 12 by chance (README *Action
    ///   and reaction*).
    /// * A rigid body: the rule is refined for the truncated plate law's
    ///   normal pressure |p_c(g)| at each point's gap g (gaps below half the
    ///   equilibrium gap count as half of it), and the closed-form tractions
    ///   are evaluated at its points. The rigid side's force is the reaction
    ///   of these same tractions, so action equals reaction whatever the rule.
    pub fn target_loads<F: FaceNodes + Sync>(&self, x: &[Vec3], faces: &[F]) -> Result<TargetLoads, AdhesionError> {
        match self {
            PreparedPartner::Mesh(mesh) => {
                let (rule, u) = mesh_target_rule(mesh, x, faces);
                let points = rule.points(x, faces);
                let tractions = points.iter().zip(&u).map(|(q, u)| q.n * -u).collect();
                Ok(TargetLoads { rule, points, tractions })
            }
            _ => {
                let rule = self.rigid_target_rule(x, faces);
                let points = rule.points(x, faces);
                let tractions = self.tractions(&points)?;
                Ok(TargetLoads { rule, points, tractions })
            }
        }
    }

    /// The target rule against a rigid body (see [`Self::target_loads`]).
    fn rigid_target_rule<F: FaceNodes + Sync>(&self, x: &[Vec3], faces: &[F]) -> SurfaceQuadrature {
        let law = *self.law();
        let floor = 0.5 * equilibrium_gap_truncated(&law);
        let indicator = |p: Vec3| match self.gap(p) {
            Some((g, _)) if g < law.cutoff_m => plate_normal_traction_truncated(&law, g.max(floor)).abs(),
            _ => 0.0,
        };
        SurfaceQuadrature::refined(x, faces, |c, r| self.reaches(c, r), indicator, &target_refinement(&law))
    }

    /// Whether any point within `radius` of `centre` (m) may be within the
    /// cutoff of the partner surface.
    pub fn reaches(&self, centre: Vec3, radius: f64) -> bool {
        match *self {
            PreparedPartner::Mesh(ref mesh) => mesh.reaches(centre, radius),
            PreparedPartner::Plate { law, point, normal } => (centre - point).dot(&normal) < law.cutoff_m + radius,
            PreparedPartner::Sphere { law, centre: c, radius: r } => (centre - c).norm() - r < law.cutoff_m + radius,
        }
    }

    /// The adhesive tractions the solvers apply at the targets, Pa, in
    /// target order: t = -u n with u = -tr(sigma) the partner's interaction
    /// energy density at the target (module docs), sigma the stress (2.15).
    /// Targets run in parallel, each summing in a fixed order: bitwise the
    /// same for any thread count.
    pub fn tractions(&self, targets: &[Target]) -> Result<Vec<Vec3>, AdhesionError> {
        match self {
            PreparedPartner::Mesh(mesh) => Ok(mesh.energy_densities(targets).iter().zip(targets).map(|(u, t)| t.n * -u).collect()),
            _ => {
                let stresses = self.rigid_stresses(targets.iter().map(|t| t.x))?;
                Ok(stresses.iter().zip(targets).map(|(s, t)| t.n * s.trace()).collect())
            }
        }
    }

    /// The interaction energy density u = -tr(sigma) at `x`, J/m^3 (module
    /// docs): negative where the partner attracts.
    pub fn energy_density(&self, x: Vec3) -> Result<f64, AdhesionError> {
        match self {
            PreparedPartner::Mesh(mesh) => Ok(mesh.energy_density(x)),
            _ => Ok(-self.rigid_stresses(std::iter::once(x))?[0].trace()),
        }
    }

    fn rigid_stresses(&self, points: impl Iterator<Item = Vec3>) -> Result<Vec<Tensor>, AdhesionError> {
        match *self {
            PreparedPartner::Plate { law, point, normal } => rigid_stresses(&law, &Partner::Plate { point, normal }, points),
            PreparedPartner::Sphere { law, centre, radius } => rigid_stresses(&law, &Partner::Sphere { centre, radius }, points),
            PreparedPartner::Mesh(_) => unreachable!("meshed partners integrate their faces"),
        }
    }

    /// The signed distance from `x` to the partner surface, m, and its
    /// gradient (unit, pointing away from the partner); `None` for a meshed
    /// partner farther than the cutoff (the rigid bodies always answer).
    pub fn gap(&self, x: Vec3) -> Option<(f64, Vec3)> {
        match *self {
            PreparedPartner::Mesh(ref mesh) => mesh.gap(x),
            PreparedPartner::Plate { point, normal, .. } => Some(((x - point).dot(&normal), normal)),
            PreparedPartner::Sphere { centre, radius, .. } => {
                let d = x - centre;
                let a = d.norm();
                (a > 0.0).then(|| (a - radius, d / a))
            }
        }
    }

    /// The plane the partner presents near the points `near`: a point of it
    /// and its unit normal (the plate itself; for a mesh the mean partner
    /// node and mean face normal within the cutoff of `near`). `None` for a
    /// sphere or when no partner face is near.
    pub fn plane(&self, near: &[Vec3]) -> Option<(Vec3, Vec3)> {
        match self {
            PreparedPartner::Plate { point, normal, .. } => Some((*point, *normal)),
            PreparedPartner::Sphere { .. } => None,
            PreparedPartner::Mesh(mesh) => mesh.plane_near(near),
        }
    }
}
