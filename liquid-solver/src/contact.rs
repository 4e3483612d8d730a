//! The contact line and what is measured on it: contact angle, tilt,
//! contact radius, wetted area.
//!
//! # Detection
//!
//! A surface face is *wetted* when its wetted fraction w_f is at least 1/2
//! (see `interface::adhesion::WettingSwitch`: the face centroid within about
//! 1.6 equilibrium gaps of the solid; with a rule of several points, the
//! face at least half wetted by area). The contact line is the set of surface
//! edges shared by a wetted and a free face; its nodes are the nodes of those
//! edges. The edges come from the surface topology, built once.
//!
//! # Measures (against a plane: a point p0 and normal e)
//!
//! The participant measures against the plane of the liquid's base: the
//! solid's plane near the wetted faces lifted by the plate law's equilibrium
//! gap, where the wetted faces rest and below which the drop holds no volume.
//!
//! * `contact_angle_deg`: the apparent angle of the spherical cap fitted (linear
//!   least squares, `|x - c|^2 = R^2`) to the surface nodes more than
//!   [`CAP_FIT_HEIGHT_M`] (times a coarse-grained law's eta) above the
//!   plane, where it meets the plane:
//!   cos(theta) = -(c - p0).e / R.
//! * `tilt_angle_deg`: the seed's definition, the mean over contact-line edges
//!   of the angle between the plane and the free face on the edge,
//!   theta_f = acos(n_f . e) with n_f the face's outward normal.
//! * `contact_radius_m`: the mean in-plane distance of the contact-line nodes
//!   from the centroid of the wetted area.
//! * `base_radius_m`: the radius of the circle where that fitted cap meets the
//!   plane, sqrt(R^2 - d^2) with d the height of its centre.
//! * `apex_height_m`: the highest surface node above the plane.
//! * `wetted_area_m2`: Σ_f w_f A_f.

use crate::capillarity::FaceWetting;
use crate::Vec3;
use fem::Quad;
use nalgebra::{Matrix4, Vector4};
use std::collections::BTreeMap;

/// Only nodes this far above the plane enter the cap fit, m, at the
/// molecular scale (a coarse-grained law's eta times it): the apparent angle
/// is that of the free surface away from the contact zone.
pub const CAP_FIT_HEIGHT_M: f64 = 1e-9;

/// The surface edges and the faces on each side of them.
#[derive(Clone, Debug)]
pub struct SurfaceEdges {
    /// Each edge: its two nodes (ascending) and its two faces (index into the
    /// surface faces); boundary edges of an open surface are left out.
    pub edges: Vec<([usize; 2], [usize; 2])>,
}

impl SurfaceEdges {
    /// The edges of `faces` (a closed or open quad surface), in a fixed order.
    pub fn new(faces: &[Quad]) -> Self {
        let mut map: BTreeMap<[usize; 2], Vec<usize>> = BTreeMap::new();
        for (f, q) in faces.iter().enumerate() {
            for k in 0..4 {
                let (a, b) = (q.nodes[k], q.nodes[(k + 1) % 4]);
                if a != b {
                    map.entry([a.min(b), a.max(b)]).or_default().push(f);
                }
            }
        }
        let edges = map
            .into_iter()
            .filter(|(_, f)| f.len() == 2)
            .map(|(e, f)| (e, [f[0], f[1]]))
            .collect();
        Self { edges }
    }

    /// The contact-line edges: (edge nodes, the free face on it).
    pub fn contact_line(&self, wetted: &[bool]) -> Vec<([usize; 2], usize)> {
        let free: Vec<bool> = wetted.iter().map(|w| !w).collect();
        self.contact_line_between(wetted, &free)
    }

    /// The edges shared by a face of `wetted` and a face of `free` (per
    /// face flags; with several solids a face wetted by one solid and a
    /// face wetted by none): (edge nodes, the free face on it).
    pub fn contact_line_between(&self, wetted: &[bool], free: &[bool]) -> Vec<([usize; 2], usize)> {
        self.edges
            .iter()
            .filter_map(|&(e, [a, b])| {
                if wetted[a] && free[b] {
                    Some((e, b))
                } else if wetted[b] && free[a] {
                    Some((e, a))
                } else {
                    None
                }
            })
            .collect()
    }
}

/// The meniscus on a solid body besides the one the liquid rests on (the
/// §4(c) probe tip): where the liquid wetting that body meets the free
/// surface, measured along the axis `e` (module docs' detection rule).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Meniscus {
    /// Mean height `e . x` of the nodes of the contact line on the body, m
    /// (NaN without a contact line).
    pub contact_line_height_m: f64,
    /// Lowest and highest contact-line node height, m (NaN without a line).
    pub contact_line_range_m: [f64; 2],
    /// Area of the liquid surface wetting the body, Σ_f w_f A_f with the
    /// body's own fraction, m².
    pub wetted_area_m2: f64,
    /// Number of contact-line edges.
    pub contact_line_edges: usize,
}

/// The meniscus on a body: `on_body` is each face's wetted fraction
/// against that body, `all` its fraction against every solid together (a
/// face is free when that is below 1/2); heights along `e` (unit).
pub fn meniscus(x: &[Vec3], faces: &[Quad], edges: &SurfaceEdges, on_body: &[FaceWetting], all: &[FaceWetting], e: Vec3) -> Meniscus {
    let wetted: Vec<bool> = on_body.iter().map(|w| w.w >= 0.5).collect();
    let free: Vec<bool> = all.iter().map(|w| w.w < 0.5).collect();
    let line = edges.contact_line_between(&wetted, &free);
    let mut area = 0.0;
    for (q, wet) in faces.iter().zip(on_body) {
        if wet.w > 0.0 {
            area += wet.w * fem::surface::quad_area(&q.nodes.map(|n| x[n]));
        }
    }
    let mut nodes: Vec<usize> = line.iter().flat_map(|(n, _)| *n).collect();
    nodes.sort_unstable();
    nodes.dedup();
    let heights: Vec<f64> = nodes.iter().map(|&n| x[n].dot(&e)).collect();
    let (height, range) = if heights.is_empty() {
        (f64::NAN, [f64::NAN; 2])
    } else {
        let lo = heights.iter().copied().fold(f64::INFINITY, f64::min);
        let hi = heights.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        (heights.iter().sum::<f64>() / heights.len() as f64, [lo, hi])
    };
    Meniscus {
        contact_line_height_m: height,
        contact_line_range_m: range,
        wetted_area_m2: area,
        contact_line_edges: line.len(),
    }
}

/// The measures of one state (module docs).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ContactMeasures {
    /// Apparent contact angle of the fitted cap, degrees (NaN when fewer than
    /// 4 nodes lie above the fit height).
    pub contact_angle_deg: f64,
    /// Mean tilt of the free faces on the contact line, degrees (180 without a contact line).
    pub tilt_angle_deg: f64,
    /// Mean in-plane distance of the contact-line nodes from the wetted centroid, m.
    pub contact_radius_m: f64,
    /// Wetted area Σ w_f A_f, m².
    pub wetted_area_m2: f64,
    /// Number of contact-line edges.
    pub contact_line_edges: usize,
    /// Radius of the fitted cap, m (NaN without a fit).
    pub cap_radius_m: f64,
    /// Radius of the circle where the fitted cap meets the plane, m (NaN without a fit).
    pub cap_base_radius_m: f64,
    /// Height of the drop's highest node above the plane, m.
    pub apex_height_m: f64,
}

/// Measures the contact of the surface `faces` at positions `x` with
/// wetting `wetting`, against the plane through `p0` with unit normal `e`.
pub fn measure(
    x: &[Vec3],
    faces: &[Quad],
    edges: &SurfaceEdges,
    wetting: &[FaceWetting],
    p0: Vec3,
    e: Vec3,
    cap_fit_height_m: f64,
) -> ContactMeasures {
    let wetted: Vec<bool> = wetting.iter().map(|w| w.w >= 0.5).collect();
    let line = edges.contact_line(&wetted);
    // Wetted area and its centroid.
    let mut area = 0.0;
    let mut centroid = Vec3::zeros();
    for (q, wet) in faces.iter().zip(wetting) {
        if wet.w > 0.0 {
            let g = fem::surface::quad_geometry(&q.nodes.map(|n| x[n]));
            area += wet.w * g.area;
            centroid += g.centroid * (wet.w * g.area);
        }
    }
    let in_plane = |v: Vec3| v - e * v.dot(&e);
    let radius = if area > 0.0 && !line.is_empty() {
        centroid /= area;
        let mut nodes: Vec<usize> = line.iter().flat_map(|(n, _)| *n).collect();
        nodes.sort_unstable();
        nodes.dedup();
        nodes.iter().map(|&n| in_plane(x[n] - centroid).norm()).sum::<f64>() / nodes.len() as f64
    } else {
        0.0
    };
    // Without a contact line the drop touches nowhere: 180 degrees, the
    // limit of a free face turned straight down, as the contact angle.
    let tilt = if line.is_empty() {
        180.0
    } else {
        line.iter()
            .map(|&(_, f)| {
                let n = fem::surface::quad_geometry(&faces[f].nodes.map(|k| x[k])).normal;
                n.dot(&e).clamp(-1.0, 1.0).acos().to_degrees()
            })
            .sum::<f64>()
            / line.len() as f64
    };
    // Cap fit on the surface nodes high above the plane.
    let mut surface: Vec<usize> = faces.iter().flat_map(|q| q.nodes).collect();
    surface.sort_unstable();
    surface.dedup();
    let apex = surface.iter().map(|&n| (x[n] - p0).dot(&e)).fold(f64::NEG_INFINITY, f64::max);
    let high: Vec<Vec3> = surface
        .iter()
        .map(|&n| x[n])
        .filter(|p| (p - p0).dot(&e) > cap_fit_height_m)
        .collect();
    let (angle, cap_r, base_r) = match fit_sphere(&high) {
        Some((c, r)) => {
            let d = (c - p0).dot(&e);
            (((-d) / r).clamp(-1.0, 1.0).acos().to_degrees(), r, (r * r - d * d).max(0.0).sqrt())
        }
        None => (f64::NAN, f64::NAN, f64::NAN),
    };
    ContactMeasures {
        contact_angle_deg: angle,
        tilt_angle_deg: tilt,
        contact_radius_m: radius,
        wetted_area_m2: area,
        contact_line_edges: line.len(),
        cap_radius_m: cap_r,
        cap_base_radius_m: base_r,
        apex_height_m: apex,
    }
}

/// The sphere `|x - c|^2 = R^2` through `points` in the least-squares sense
/// of `2 c.x + k = |x|^2`, k = R^2 - |c|^2 (coordinates about the points'
/// mean for conditioning): (c, R), or `None` for fewer than 4 points or a
/// degenerate set.
pub fn fit_sphere(points: &[Vec3]) -> Option<(Vec3, f64)> {
    if points.len() < 4 {
        return None;
    }
    let mean = points.iter().sum::<Vec3>() / points.len() as f64;
    let mut a = Matrix4::zeros();
    let mut b = Vector4::zeros();
    for p in points {
        let q = p - mean;
        let row = Vector4::new(2.0 * q.x, 2.0 * q.y, 2.0 * q.z, 1.0);
        a += row * row.transpose();
        b += row * q.norm_squared();
    }
    let s = a.cholesky()?.solve(&b);
    let c = Vec3::new(s[0], s[1], s[2]);
    let r2 = s[3] + c.norm_squared();
    (r2 > 0.0).then(|| (c + mean, r2.sqrt()))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sphere_fit_recovers_a_cap() {
        let (c, r) = (Vec3::new(1e-9, -2e-9, -1.5e-9), 4e-9);
        let pts: Vec<Vec3> = (0..200)
            .map(|k| {
                let t = 0.2 + 1.0 * (k % 20) as f64 / 20.0;
                let p = 0.3 * (k / 20) as f64;
                c + Vec3::new(t.sin() * p.cos(), t.sin() * p.sin(), t.cos()) * r
            })
            .collect();
        let (cf, rf) = fit_sphere(&pts).unwrap();
        assert!((cf - c).norm() < 1e-18 && (rf - r).abs() < 1e-18, "{cf} {rf}");
    }

    #[test]
    fn meniscus_on_a_sphere_band_is_its_wetted_rim() {
        // A latitude-longitude band of a sphere about c (radius r), polar
        // angles 100..170 degrees from +z in 7 rings of faces, 24 sectors.
        // The lower 4 rings wet the sphere: the contact line is the node
        // ring at 130 degrees, at height c.z + r cos(130 deg), and the
        // wetted area is that of the zone 130..170 degrees (bilinear quads
        // on 10 x 15 degree cells: 1.2 % less than 2 pi r^2 (cos 130 - cos 170)).
        let (c, r) = (Vec3::new(0.3e-9, -0.2e-9, 9.9e-9), 5.2e-9);
        let (rings, sectors) = (8, 24);
        let polar = |k: usize| (100.0 + 10.0 * k as f64).to_radians();
        let mut x = Vec::new();
        for k in 0..rings {
            for j in 0..sectors {
                let a = std::f64::consts::TAU * j as f64 / sectors as f64;
                let p = polar(k);
                x.push(c + Vec3::new(p.sin() * a.cos(), p.sin() * a.sin(), p.cos()) * r);
            }
        }
        let node = |k: usize, j: usize| k * sectors + j % sectors;
        let mut faces = Vec::new();
        for k in 0..rings - 1 {
            for j in 0..sectors {
                faces.push(Quad {
                    nodes: [node(k, j), node(k + 1, j), node(k + 1, j + 1), node(k, j + 1)],
                    element: faces.len(),
                    local_face: 0,
                });
            }
        }
        let wet = |on: bool| FaceWetting::uniform(if on { 1.0 } else { 0.0 });
        let on_sphere: Vec<FaceWetting> = (0..faces.len()).map(|f| wet(f / sectors >= 3)).collect();
        // The top ring wets another solid: not free, so its edges with the
        // free ring below are no contact line on the sphere.
        let all: Vec<FaceWetting> = (0..faces.len()).map(|f| wet(f / sectors >= 3 || f / sectors == 0)).collect();
        let edges = SurfaceEdges::new(&faces);
        let m = meniscus(&x, &faces, &edges, &on_sphere, &all, Vec3::z());
        let h = c.z + r * polar(3).cos();
        assert_eq!(m.contact_line_edges, sectors);
        assert!((m.contact_line_height_m - h).abs() < 1e-20, "{m:?} vs {h:e}");
        assert!((m.contact_line_range_m[0] - h).abs() < 1e-20 && (m.contact_line_range_m[1] - h).abs() < 1e-20);
        let zone = std::f64::consts::TAU * r * r * (polar(3).cos() - polar(7).cos());
        let ratio = m.wetted_area_m2 / zone;
        assert!(ratio < 1.0 && ratio > 0.98, "{ratio}");
        // Nothing wetted: no line, no area.
        let dry = vec![FaceWetting::default(); faces.len()];
        let m = meniscus(&x, &faces, &edges, &dry, &dry, Vec3::z());
        assert!(m.contact_line_height_m.is_nan() && m.contact_line_edges == 0 && m.wetted_area_m2 == 0.0);
    }

    #[test]
    fn a_cap_on_a_plate_has_its_angle_and_radius() {
        // A disc film mapped onto the spherical cap of base radius b and
        // angle 50 degrees: z -> (z / h) (sqrt(R^2 - r^2) + zc). The base is
        // wetted, the rim where the cap meets z = 0 is the contact line.
        let theta = 50f64.to_radians();
        let b = 4e-9;
        let r = b / theta.sin();
        let zc = -r * theta.cos();
        let h = 1.0;
        let mut m = fem::generators::disc_film(b, h, 8, 8, 4);
        for p in &mut m.nodes {
            let rho2 = (p.x * p.x + p.y * p.y).min(b * b);
            p.z = p.z / h * ((r * r - rho2).sqrt() + zc).max(0.0);
        }
        let faces = m.boundary_quads();
        let x = &m.nodes;
        let wetting: Vec<FaceWetting> = faces
            .iter()
            .map(|q| {
                let c = q.nodes.iter().map(|&n| x[n]).sum::<Vec3>() / 4.0;
                FaceWetting::uniform(if c.z < 1e-13 { 1.0 } else { 0.0 })
            })
            .collect();
        let edges = SurfaceEdges::new(&faces);
        let m = measure(x, &faces, &edges, &wetting, Vec3::zeros(), Vec3::z(), CAP_FIT_HEIGHT_M);
        assert!((m.contact_angle_deg - 50.0).abs() < 0.01, "{m:?}");
        assert!((m.contact_radius_m / b - 1.0).abs() < 1e-6, "{m:?}");
        assert!((m.wetted_area_m2 / (std::f64::consts::PI * b * b) - 1.0).abs() < 0.01, "{m:?}");
        // The rim faces' mean tilt is the cap's slope half a face in from the rim.
        assert!(m.contact_line_edges == 32 && (m.tilt_angle_deg - 50.0).abs() < 4.0, "{m:?}");
        assert!((m.apex_height_m - (r + zc)).abs() < 1e-3 * r);
    }
}
