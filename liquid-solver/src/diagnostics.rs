//! Figures of a liquid state: volume, area, energies, pressures, shape.

use crate::solver::LiquidSolver;
use crate::{LiquidError, Vec3};
use fem::hex8;
use fem::hex8::DN_GAUSS;
use fem::Mat3;

/// One snapshot of the liquid's figures (SI units in the names).
#[derive(Clone, Debug, PartialEq)]
pub struct Diagnostics {
    /// Simulated time, s.
    pub time_s: f64,
    /// Steps taken.
    pub step: u64,
    /// Volume Σ v_e, m³.
    pub volume_m3: f64,
    /// Discrete surface area, m².
    pub surface_area_m2: f64,
    /// Kinetic energy of the velocities at this time v^n, J.
    pub kinetic_energy_j: f64,
    /// Stored volumetric energy, J.
    pub stored_energy_j: f64,
    /// Surface energy, J.
    pub surface_energy_j: f64,
    /// Volume centroid, m.
    pub centroid_m: Vec3,
    /// Semi-axes of the ellipsoid with the same volume second moments,
    /// descending, m: `a_i = sqrt(5 lambda_i / V)` for the eigenvalues
    /// `lambda_i` of `∫ (x - c)(x - c)^T dV`.
    pub semi_axes_m: [f64; 3],
    /// Pressure at the centroid: the volume-weighted mean of the pressures of
    /// the elements that contain it (several when it lies on a shared node,
    /// edge or face), Pa.
    pub center_pressure_pa: f64,
    /// Volume-weighted mean pressure `Σ p_e v_e / Σ v_e`, Pa.
    pub mean_pressure_pa: f64,
    /// Smallest element pressure, Pa.
    pub min_pressure_pa: f64,
    /// Largest element pressure, Pa.
    pub max_pressure_pa: f64,
    /// Linear momentum, kg m/s.
    pub linear_momentum: Vec3,
    /// Angular momentum about the origin, kg m²/s.
    pub angular_momentum: Vec3,
}

impl Diagnostics {
    /// Radius of the sphere of equal volume `(3 V / 4 pi)^(1/3)`, m.
    pub fn equivalent_radius_m(&self) -> f64 {
        (3.0 * self.volume_m3 / (4.0 * std::f64::consts::PI)).cbrt()
    }

    /// Total mechanical energy (kinetic + stored + surface), J.
    pub fn total_energy_j(&self) -> f64 {
        self.kinetic_energy_j + self.stored_energy_j + self.surface_energy_j
    }
}

/// Evaluates the current state and collects its figures.
pub fn diagnostics(solver: &mut LiquidSolver) -> Result<Diagnostics, LiquidError> {
    let (time_s, step) = (solver.time_s(), solver.step_count());
    let (linear_momentum, angular_momentum) = (solver.linear_momentum(), solver.angular_momentum());
    let e = solver.evaluate()?;
    let v = e.velocities_at_time();
    let kinetic: f64 = e.masses().iter().zip(&v).map(|(m, v)| 0.5 * m * v.norm_squared()).sum();
    let (x, elements) = (e.positions(), &e.mesh().elements);
    let (volume, centroid, moment) = volume_moments(x, elements);
    let p = e.element_pressures();
    let vols = e.element_volumes();
    let mean_p = p.iter().zip(&vols).map(|(p, v)| p * v).sum::<f64>() / vols.iter().sum::<f64>();
    let (min_p, max_p) = p
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &x| (lo.min(x), hi.max(x)));
    Ok(Diagnostics {
        time_s,
        step,
        volume_m3: e.volume_m3(),
        surface_area_m2: e.surface_area_m2(),
        kinetic_energy_j: kinetic,
        stored_energy_j: e.stored_energy_j(),
        surface_energy_j: e.surface_energy_j(),
        centroid_m: centroid,
        semi_axes_m: semi_axes(&moment, volume),
        center_pressure_pa: pressure_at(x, elements, centroid, &p, &vols),
        mean_pressure_pa: mean_p,
        min_pressure_pa: min_p,
        max_pressure_pa: max_p,
        linear_momentum,
        angular_momentum,
    })
}

/// Volume, centroid and central second moment `∫ (x - c)(x - c)^T dV` of a
/// hex mesh in configuration `x` (2x2x2 Gauss: exact for the volume and the
/// centroid, fourth order for the moment), m³, m, m⁵.
pub fn volume_moments(x: &[Vec3], elements: &[[usize; 8]]) -> (f64, Vec3, Mat3) {
    let pts = fem::quadrature::hex_2x2x2();
    let mut vol = 0.0;
    let mut first = Vec3::zeros();
    let mut second = Mat3::zeros();
    for conn in elements {
        let xe = conn.map(|n| x[n]);
        for (q, qp) in pts.iter().enumerate() {
            let dn = &DN_GAUSS[q];
            let mut c = [Vec3::zeros(); 3];
            for a in 0..8 {
                for j in 0..3 {
                    c[j] += xe[a] * dn[j][a];
                }
            }
            let det = c[0].dot(&c[1].cross(&c[2])) * qp.weight;
            let n = hex8::shape(qp.xi);
            let p: Vec3 = (0..8).map(|a| xe[a] * n[a]).sum();
            vol += det;
            first += p * det;
            second += p * p.transpose() * det;
        }
    }
    let c = first / vol;
    (vol, c, second - c * c.transpose() * vol)
}

/// Semi-axes (descending) of the solid ellipsoid with volume `volume` and
/// central second moment `moment`: for it `moment = V/5 diag(a², b², c²)`, m.
pub fn semi_axes(moment: &Mat3, volume: f64) -> [f64; 3] {
    let eig = moment.symmetric_eigen();
    let mut a: Vec<f64> = eig.eigenvalues.iter().map(|l| (5.0 * l.max(0.0) / volume).sqrt()).collect();
    a.sort_by(|x, y| y.total_cmp(x));
    [a[0], a[1], a[2]]
}

/// Reference coordinates of `p` in the element with nodes `x` (Newton on
/// the trilinear map), or `None` when it does not converge.
pub fn locate_in_element(x: &[Vec3; 8], p: Vec3) -> Option<[f64; 3]> {
    let mut xi = [0.0; 3];
    for _ in 0..30 {
        let n = hex8::shape(xi);
        let r: Vec3 = p - (0..8).map(|a| x[a] * n[a]).sum::<Vec3>();
        let j = hex8::jacobian(x, &hex8::shape_gradients(xi));
        let d = j.try_inverse()? * r;
        for i in 0..3 {
            xi[i] += d[i];
        }
        if d.norm() < 1e-12 {
            return Some(xi);
        }
        if xi.iter().any(|v| v.abs() > 10.0) {
            return None;
        }
    }
    None
}

/// Volume-weighted mean pressure of the elements containing `point`
/// (tolerance 1e-9 in reference coordinates); the nearest element centroid's
/// pressure when none contains it, Pa.
pub fn pressure_at(x: &[Vec3], elements: &[[usize; 8]], point: Vec3, pressures: &[f64], volumes: &[f64]) -> f64 {
    let mut sum = 0.0;
    let mut wsum = 0.0;
    let mut nearest = (f64::INFINITY, 0usize);
    for (e, conn) in elements.iter().enumerate() {
        let xe = conn.map(|n| x[n]);
        let centre = xe.iter().sum::<Vec3>() / 8.0;
        let d = (centre - point).norm();
        if d < nearest.0 {
            nearest = (d, e);
        }
        let (lo, hi) = xe
            .iter()
            .fold((Vec3::repeat(f64::INFINITY), Vec3::repeat(f64::NEG_INFINITY)), |(lo, hi), p| {
                (lo.inf(p), hi.sup(p))
            });
        let pad = 1e-9 * (hi - lo).norm();
        if (0..3).any(|i| point[i] < lo[i] - pad || point[i] > hi[i] + pad) {
            continue;
        }
        if let Some(xi) = locate_in_element(&xe, point) {
            if xi.iter().all(|v| v.abs() <= 1.0 + 1e-9) {
                sum += pressures[e] * volumes[e];
                wsum += volumes[e];
            }
        }
    }
    if wsum > 0.0 {
        sum / wsum
    } else {
        pressures[nearest.1]
    }
}

/// Deformation of the drop along `axis` (unit vector): with the central
/// second moment M and volume V, `d = (5 / (2 V R)) (M_aa - (tr M - M_aa) / 2)`
/// where R is the equal-volume radius; for a spheroid with semi-axes
/// `(a, a, c)` along `axis` it is `(c² - a²) / (2R) ≈ c - a`, m.
pub fn axial_deformation(moment: &Mat3, volume: f64, axis: &Vec3) -> f64 {
    let r = (3.0 * volume / (4.0 * std::f64::consts::PI)).cbrt();
    let m_aa = (axis.transpose() * moment * axis)[0];
    let rest = moment.trace() - m_aa;
    5.0 / (2.0 * volume * r) * (m_aa - 0.5 * rest)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn box_moments_and_semi_axes() {
        let mesh = fem::generators::box_mesh(2.0, 1.0, 1.0, 4, 2, 2);
        let (v, c, m) = volume_moments(&mesh.nodes, &mesh.elements);
        assert!((v - 2.0).abs() < 1e-12);
        assert!((c - Vec3::new(1.0, 0.5, 0.5)).norm() < 1e-12);
        // ∫ (x - 1)^2 over [0,2]x[0,1]^2 = 2/3.
        assert!((m[(0, 0)] - 2.0 / 3.0).abs() < 1e-12);
        assert!(m[(0, 1)].abs() < 1e-12);
    }

    #[test]
    fn locate_finds_reference_coordinates() {
        let x = hex8::NODE_XI.map(|r| Vec3::new(r[0], r[1] * 2.0, r[2] + 0.1 * r[0] * r[1]));
        let xi = locate_in_element(&x, Vec3::new(0.5, -1.0, 0.2)).unwrap();
        let n = hex8::shape(xi);
        let p: Vec3 = (0..8).map(|a| x[a] * n[a]).sum();
        assert!((p - Vec3::new(0.5, -1.0, 0.2)).norm() < 1e-10);
    }

    #[test]
    fn spheroid_deformation_formula() {
        // Analytic moments of a spheroid (a, a, c): M = V/5 diag(a², a², c²).
        let (a, c) = (1.0f64, 1.1f64);
        let v = 4.0 / 3.0 * std::f64::consts::PI * a * a * c;
        let m = Mat3::from_diagonal(&Vec3::new(a * a, a * a, c * c)) * (v / 5.0);
        let r = (a * a * c).cbrt();
        let d = axial_deformation(&m, v, &Vec3::z());
        assert!((d - (c * c - a * a) / (2.0 * r)).abs() < 1e-14);
        assert_eq!(semi_axes(&m, v).map(|x| (x * 1e12).round() / 1e12), [c, a, a]);
    }
}
