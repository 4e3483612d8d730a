//! Rigid substrates: the plate (a half-space) and the sphere on a prescribed
//! path. They need no mesh: the adhesion they exert is the closed form of
//! `interface::adhesion` (plate (2.18), sphere (2.19)-(2.21) with the
//! corrected (2.20)), evaluated at the partner's surface points, and the
//! reaction force on the rigid body is minus the integral of those
//! tractions over the partner's surface (Newton's third law):
//!
//! R = - sum_q t(x_q) da_q.

use crate::{SolidError, Vec3};
use fem::SurfacePoint;
use interface::adhesion::{LjParams, Partner, PreparedPartner};

/// A piecewise-linear path of (time, position), held at its last point and
/// at its first point before it starts.
#[derive(Clone, Debug, PartialEq)]
pub struct MotionPath {
    knots: Vec<(f64, Vec3)>,
}

impl MotionPath {
    /// A path through `knots` (times in s strictly increasing, positions in m).
    pub fn new(knots: Vec<(f64, Vec3)>) -> Result<Self, SolidError> {
        if knots.is_empty() {
            return Err(SolidError::input("substrate.path", "[]", "at least one (time, position) row"));
        }
        for (i, w) in knots.windows(2).enumerate() {
            if !(w[1].0 > w[0].0) {
                return Err(SolidError::input(
                    &format!("substrate.path[{}][0]", i + 1),
                    w[1].0,
                    &format!("a time after {:e} s", w[0].0),
                ));
            }
        }
        if knots.iter().any(|(t, p)| !t.is_finite() || !p.iter().all(|c| c.is_finite())) {
            return Err(SolidError::input(
                "substrate.path",
                "a non-finite entry",
                "finite times (s) and positions (m)",
            ));
        }
        Ok(Self { knots })
    }

    /// A body at rest at `position`.
    pub fn fixed(position: Vec3) -> Self {
        Self {
            knots: vec![(0.0, position)],
        }
    }

    /// The §4(c) tip motion: from `start`, down by `depth_m` (along -z) at a
    /// constant speed until `t_push_s`, back up to `start` at `t_back_s`, then
    /// held (the paper: 5 nm, 0.025 ns, 0.05 ns).
    pub fn push_pull_hold(start: Vec3, depth_m: f64, t_push_s: f64, t_back_s: f64) -> Result<Self, SolidError> {
        Self::new(vec![(0.0, start), (t_push_s, start - Vec3::z() * depth_m), (t_back_s, start)])
    }

    /// The knots.
    pub fn knots(&self) -> &[(f64, Vec3)] {
        &self.knots
    }

    fn segment(&self, t: f64) -> Option<usize> {
        // Index i with knots[i].0 <= t < knots[i+1].0.
        if self.knots.len() < 2 || t < self.knots[0].0 || t >= self.knots[self.knots.len() - 1].0 {
            return None;
        }
        Some(self.knots.partition_point(|k| k.0 <= t) - 1)
    }

    /// Position at time `t`, m.
    pub fn position(&self, t: f64) -> Vec3 {
        match self.segment(t) {
            Some(i) => {
                let (t0, p0) = self.knots[i];
                let (t1, p1) = self.knots[i + 1];
                p0 + (p1 - p0) * ((t - t0) / (t1 - t0))
            }
            None if t < self.knots[0].0 => self.knots[0].1,
            None => self.knots[self.knots.len() - 1].1,
        }
    }

    /// Velocity at time `t` (of the segment starting at or before t), m/s.
    pub fn velocity(&self, t: f64) -> Vec3 {
        match self.segment(t) {
            Some(i) => {
                let (t0, p0) = self.knots[i];
                let (t1, p1) = self.knots[i + 1];
                (p1 - p0) / (t1 - t0)
            }
            None => Vec3::zeros(),
        }
    }
}

/// Closed-form tractions of a rigid partner at points, and the reaction
/// -sum t da on the rigid body (a serial sum in point order: deterministic).
fn closed_form(law: &LjParams, partner: &Partner, points: &[SurfacePoint]) -> Result<(Vec<Vec3>, Vec3), SolidError> {
    let t = PreparedPartner::new(law, partner)?.tractions(points)?;
    let mut reaction = Vec3::zeros();
    for (ti, p) in t.iter().zip(points) {
        reaction -= ti * p.da;
    }
    Ok((t, reaction))
}

/// A rigid half-space below the plane through `point` with outward normal
/// `normal` (towards the liquid). It does not move.
#[derive(Clone, Debug, PartialEq)]
pub struct RigidPlate {
    /// A point of the plate surface, m.
    pub point: Vec3,
    /// Outward unit normal.
    pub normal: Vec3,
    time_s: f64,
    reaction: Vec3,
}

impl RigidPlate {
    /// The plate z <= `top_z_m` (normal +z).
    pub fn horizontal(top_z_m: f64) -> Self {
        Self {
            point: Vec3::new(0.0, 0.0, top_z_m),
            normal: Vec3::z(),
            time_s: 0.0,
            reaction: Vec3::zeros(),
        }
    }

    /// Simulated time, s.
    pub fn time_s(&self) -> f64 {
        self.time_s
    }

    /// Advances the clock by `dt` s (the plate does not move).
    pub fn advance(&mut self, dt: f64) {
        self.time_s += dt;
    }

    /// The adhesion law's closed form (2.18) at the partner's points: the
    /// tractions on the partner (Pa, per point). Stores the reaction on the
    /// plate, -sum t da. `law` is oriented with k = the partner, l = the plate.
    pub fn tractions_on_partner(&mut self, law: &LjParams, points: &[SurfacePoint]) -> Result<Vec<Vec3>, SolidError> {
        let (t, r) = closed_form(
            law,
            &Partner::Plate {
                point: self.point,
                normal: self.normal,
            },
            points,
        )?;
        self.reaction = r;
        Ok(t)
    }

    /// The reaction force on the plate from the last evaluation, N.
    pub fn reaction_force(&self) -> Vec3 {
        self.reaction
    }

    /// Sets the reaction (when the partner reports the force it felt), N.
    pub fn set_reaction_force(&mut self, r: Vec3) {
        self.reaction = r;
    }
}

/// A rigid sphere of radius `radius_m` following a [`MotionPath`].
#[derive(Clone, Debug, PartialEq)]
pub struct RigidSphere {
    /// Radius, m.
    pub radius_m: f64,
    /// The prescribed path of the centre.
    pub path: MotionPath,
    time_s: f64,
    reaction: Vec3,
}

impl RigidSphere {
    /// A sphere of `radius_m` on `path`.
    pub fn new(radius_m: f64, path: MotionPath) -> Result<Self, SolidError> {
        if !(radius_m > 0.0 && radius_m.is_finite()) {
            return Err(SolidError::input("substrate.radius_m", radius_m, "a positive sphere radius in m"));
        }
        Ok(Self {
            radius_m,
            path,
            time_s: 0.0,
            reaction: Vec3::zeros(),
        })
    }

    /// Simulated time, s.
    pub fn time_s(&self) -> f64 {
        self.time_s
    }

    /// Centre at the current time, m.
    pub fn centre(&self) -> Vec3 {
        self.path.position(self.time_s)
    }

    /// Velocity of the centre at the current time, m/s.
    pub fn velocity(&self) -> Vec3 {
        self.path.velocity(self.time_s)
    }

    /// Advances the clock by `dt` s; the centre follows the path.
    pub fn advance(&mut self, dt: f64) {
        self.time_s += dt;
    }

    /// The closed form (2.19)-(2.21) at the partner's points for the current
    /// centre: tractions on the partner (Pa). Stores the reaction on the
    /// sphere, -sum t da. `law` is oriented with k = the partner, l = the sphere.
    pub fn tractions_on_partner(&mut self, law: &LjParams, points: &[SurfacePoint]) -> Result<Vec<Vec3>, SolidError> {
        let (t, r) = closed_form(
            law,
            &Partner::Sphere {
                centre: self.centre(),
                radius: self.radius_m,
            },
            points,
        )?;
        self.reaction = r;
        Ok(t)
    }

    /// The reaction force on the sphere from the last evaluation, N.
    pub fn reaction_force(&self) -> Vec3 {
        self.reaction
    }

    /// Sets the reaction (when the partner reports the force it felt), N.
    pub fn set_reaction_force(&mut self, r: Vec3) {
        self.reaction = r;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn paper_push_pull_path() {
        let p = MotionPath::push_pull_hold(Vec3::new(0.0, 0.0, 10e-9), 5e-9, 0.025e-9, 0.05e-9).unwrap();
        assert_eq!(p.position(0.0).z, 10e-9);
        assert!((p.position(0.0125e-9).z - 7.5e-9).abs() < 1e-21);
        assert!((p.position(0.025e-9).z - 5e-9).abs() < 1e-21);
        assert!((p.position(0.0375e-9).z - 7.5e-9).abs() < 1e-21);
        assert_eq!(p.position(1e-9).z, 10e-9);
        // 2e-14 m per 1e-16 s step, as in the seed: 200 m/s.
        assert!((p.velocity(0.01e-9).z + 200.0).abs() < 1e-9);
        assert!((p.velocity(0.03e-9).z - 200.0).abs() < 1e-9);
        assert_eq!(p.velocity(0.06e-9), Vec3::zeros());
    }

    #[test]
    fn times_must_increase() {
        let err = MotionPath::new(vec![(0.0, Vec3::zeros()), (0.0, Vec3::x())]).unwrap_err();
        assert!(err.to_string().contains("substrate.path[1][0]"), "{err}");
    }
}
