//! Prescribed surface loads for standalone substrate runs: a uniform
//! pressure on a disc-shaped patch, or a ring line load (the shape of the
//! contact-line pull of a droplet), both with a linear ramp in time.
//!
//! Patches are selected by the reference position of each surface quadrature
//! point (distance from the load axis through `centre`, along z), so the
//! loaded area does not drift as the surface deforms.

use crate::{SolidError, Vec3};
use fem::SurfacePoint;

/// The spatial shape of a prescribed load.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum LoadShape {
    /// Uniform pressure (positive pushes into the surface: t = -p n, per
    /// current area) on points within `patch_radius_m` of the axis.
    Pressure {
        /// Pressure, Pa.
        pressure_pa: f64,
        /// Radius of the loaded disc, m.
        patch_radius_m: f64,
    },
    /// A ring line load of `line_force_n_per_m` (N per m of ring length),
    /// spread uniformly over the band |r - radius_m| <= width_m / 2 and acting
    /// along `direction` (a unit vector, e.g. +z for a contact line pulling up).
    Ring {
        /// Line force, N/m.
        line_force_n_per_m: f64,
        /// Ring radius, m.
        radius_m: f64,
        /// Band width over which the line force is spread, m.
        width_m: f64,
        /// Direction of the force (normalised).
        direction: Vec3,
    },
}

/// A prescribed load: shape, axis position and ramp.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SurfaceLoad {
    /// Spatial shape.
    pub shape: LoadShape,
    /// A point on the load axis (the axis is parallel to z), m.
    pub centre: Vec3,
    /// Linear ramp time, s (0: a step load).
    pub ramp_s: f64,
}

impl SurfaceLoad {
    /// Checks the values; errors name the scene key.
    pub fn validate(&self) -> Result<(), SolidError> {
        if !(self.ramp_s >= 0.0 && self.ramp_s.is_finite()) {
            return Err(SolidError::input("substrate.load.ramp_s", self.ramp_s, "0 or a positive time in s"));
        }
        match self.shape {
            LoadShape::Pressure {
                pressure_pa,
                patch_radius_m,
            } => {
                if !pressure_pa.is_finite() {
                    return Err(SolidError::input(
                        "substrate.load.pressure_pa",
                        pressure_pa,
                        "a finite pressure in Pa",
                    ));
                }
                if !(patch_radius_m > 0.0) {
                    return Err(SolidError::input(
                        "substrate.load.patch_radius_m",
                        patch_radius_m,
                        "a positive radius in m",
                    ));
                }
            }
            LoadShape::Ring {
                line_force_n_per_m,
                radius_m,
                width_m,
                direction,
            } => {
                if !line_force_n_per_m.is_finite() || !(radius_m > 0.0) || !(width_m > 0.0) || !(direction.norm() > 0.0) {
                    return Err(SolidError::input(
                        "load.ring",
                        format!("{line_force_n_per_m} N/m, r {radius_m} m, w {width_m} m"),
                        "finite force, positive radius and width, non-zero direction",
                    ));
                }
            }
        }
        Ok(())
    }

    /// The ramp factor at time `t`, in [0, 1].
    pub fn amplitude(&self, t: f64) -> f64 {
        if self.ramp_s > 0.0 {
            (t / self.ramp_s).clamp(0.0, 1.0)
        } else {
            1.0
        }
    }

    /// Point tractions (Pa) at time `t` for points with reference positions
    /// `reference` and current geometry `current` (same order).
    pub fn tractions(&self, t: f64, reference: &[SurfacePoint], current: &[SurfacePoint]) -> Vec<Vec3> {
        let amp = self.amplitude(t);
        reference
            .iter()
            .zip(current)
            .map(|(r0, c)| {
                let d = r0.x - self.centre;
                let r = (d.x * d.x + d.y * d.y).sqrt();
                match self.shape {
                    LoadShape::Pressure {
                        pressure_pa,
                        patch_radius_m,
                    } => {
                        if r <= patch_radius_m {
                            -c.n * (pressure_pa * amp)
                        } else {
                            Vec3::zeros()
                        }
                    }
                    LoadShape::Ring {
                        line_force_n_per_m,
                        radius_m,
                        width_m,
                        direction,
                    } => {
                        if (r - radius_m).abs() <= 0.5 * width_m {
                            direction.normalize() * (line_force_n_per_m / width_m * amp)
                        } else {
                            Vec3::zeros()
                        }
                    }
                }
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn pt(x: f64, y: f64) -> SurfacePoint {
        SurfacePoint {
            x: Vec3::new(x, y, 0.0),
            n: Vec3::z(),
            da: 1.0,
        }
    }

    #[test]
    fn pressure_patch_and_ring_select_by_reference_radius() {
        let pts = [pt(0.0, 0.0), pt(2.0, 0.0), pt(0.0, 3.05), pt(3.0, 0.0)];
        let p = SurfaceLoad {
            shape: LoadShape::Pressure {
                pressure_pa: 5.0,
                patch_radius_m: 2.5,
            },
            centre: Vec3::zeros(),
            ramp_s: 2.0,
        };
        p.validate().unwrap();
        let t = p.tractions(1.0, &pts, &pts);
        assert_eq!(t[0], Vec3::new(0.0, 0.0, -2.5));
        assert_eq!(t[1], Vec3::new(0.0, 0.0, -2.5));
        assert_eq!(t[2], Vec3::zeros());
        let r = SurfaceLoad {
            shape: LoadShape::Ring {
                line_force_n_per_m: 0.07,
                radius_m: 3.0,
                width_m: 0.2,
                direction: Vec3::z(),
            },
            centre: Vec3::zeros(),
            ramp_s: 0.0,
        };
        let t = r.tractions(0.0, &pts, &pts);
        assert_eq!(t[0], Vec3::zeros());
        assert!((t[2].z - 0.35).abs() < 1e-15 && (t[3].z - 0.35).abs() < 1e-15);
        let bad = SurfaceLoad { ramp_s: -1.0, ..p };
        assert!(bad.validate().unwrap_err().to_string().contains("substrate.load.ramp_s"));
    }
}
