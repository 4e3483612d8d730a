//! The wetting ridge: how far an elastic substrate's wetted surface has
//! risen and sunk since its static start.
//!
//! A drop at rest pulls on the solid with the vertical part of its surface
//! tension along the contact line, gamma sin(theta) per length, and pushes
//! on the wetted base with its Laplace pressure; the two balance. The solid
//! answers with a ridge at the contact line and a dip under the drop. On a
//! linear-elastic half space a line force f gives the vertical displacement
//! u_z(r) = f (1 - nu) / (pi mu) ln(L / r) (Flamant), cut off at the width l
//! over which the force is spread: the ridge height is about
//! gamma sin(theta) (1 - nu) / (pi mu) ln(L / l) (for nu = 1/2 the familiar
//! gamma sin(theta) / (2 pi mu) ln(L / l)).
//!
//! The measure is taken against the start (the static equilibrium under the
//! surface stress, before any adhesion), along +z, the outward normal of the
//! substrate's top, over the nodes the liquid reaches (those with an
//! adhesion load: elastic waves and, near the Gurtin–Murdoch limit, the
//! surface's own long buckles elsewhere are not the ridge): the highest
//! rise, where it is (its distance from the axis of the start surface), and
//! the deepest fall.

use crate::Vec3;

/// The relief of a surface against its start.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct SurfaceRelief {
    /// The largest rise of a node along +z, m (0 or more).
    pub ridge_height_m: f64,
    /// That node's distance from the axis, m.
    pub ridge_radius_m: f64,
    /// The largest fall of a node along -z, m (0 or more).
    pub dip_depth_m: f64,
}

/// The vertical relief of the nodes `now` against the same nodes at `start`
/// (m), over the nodes whose `reached` is true; the axis is the xy centroid
/// of all of `start`. `None` without such nodes or for slices of different
/// lengths.
pub fn surface_relief(start: &[Vec3], now: &[Vec3], reached: &[bool]) -> Option<SurfaceRelief> {
    if start.len() != now.len() || start.len() != reached.len() || !reached.contains(&true) {
        return None;
    }
    let inv = 1.0 / start.len() as f64;
    let (cx, cy) = start.iter().fold((0.0, 0.0), |(x, y), p| (x + p.x * inv, y + p.y * inv));
    let mut relief = SurfaceRelief {
        ridge_height_m: 0.0,
        ridge_radius_m: 0.0,
        dip_depth_m: 0.0,
    };
    for ((s, p), _) in start.iter().zip(now).zip(reached).filter(|(_, &r)| r) {
        let rise = p.z - s.z;
        if rise > relief.ridge_height_m {
            relief.ridge_height_m = rise;
            relief.ridge_radius_m = (p.x - cx).hypot(p.y - cy);
        }
        relief.dip_depth_m = relief.dip_depth_m.max(-rise);
    }
    Some(relief)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_highest_rise_and_its_radius_and_the_deepest_fall() {
        // A ring of nodes around (1, 2): one risen at radius 3, one sunk.
        let start: Vec<Vec3> = (0..8)
            .map(|k| {
                let a = k as f64 * std::f64::consts::FRAC_PI_4;
                Vec3::new(1.0 + 3.0 * a.cos(), 2.0 + 3.0 * a.sin(), 0.5)
            })
            .collect();
        let mut now = start.clone();
        now[2].z += 4e-12;
        now[3].z += 1e-12;
        now[6].z -= 2e-12;
        let all = vec![true; 8];
        let r = surface_relief(&start, &now, &all).unwrap();
        assert_eq!(r.ridge_height_m, now[2].z - start[2].z);
        assert!((r.ridge_radius_m - 3.0).abs() < 1e-12, "{r:?}");
        assert_eq!(r.dip_depth_m, start[6].z - now[6].z);
        // Unmoved: no relief; mismatched or empty: none.
        let flat = surface_relief(&start, &start, &all).unwrap();
        assert_eq!((flat.ridge_height_m, flat.dip_depth_m), (0.0, 0.0));
        // Only the reached nodes count: without node 2, node 3's rise.
        let mut some = all.clone();
        some[2] = false;
        let r = surface_relief(&start, &now, &some).unwrap();
        assert_eq!(r.ridge_height_m, now[3].z - start[3].z);
        assert!(surface_relief(&start, &now, &[false; 8]).is_none());
        assert!(surface_relief(&start, &now[1..], &all[1..]).is_none());
        assert!(surface_relief(&[], &[], &[]).is_none());
    }
}
