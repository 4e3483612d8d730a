//! The rezone (`liquid_solver::rezone`): an undeformed mesh stays as it is;
//! a sheared interior goes back to the harmonic mesh with its mass and
//! linear momentum kept exactly and a linear velocity field carried over;
//! a checkpoint taken before a rezone restores the old masses; smoothing
//! by positions does not depend on the reference mesh; a relay of the
//! contact line hands it to a row of the mesh and keeps the drop's shape;
//! the fold guard names an element folded at a corner.

use fem::generators::cube_sphere;
use fem::surface::enclosed_volume;
use liquid_solver::capillarity::FaceWetting;
use liquid_solver::rezone::RezoneSmoothing;
use liquid_solver::{LiquidConfig, LiquidSolver, Vec3};

const R: f64 = 5e-9;

/// A drop of radius R whose bottom cap (face centres below -0.85 R) is
/// wetted, so the cap's nodes hold the mesh in place: they are wetted but
/// not flat, so they neither slide on a base nor move along the free surface.
fn drop_with_wetted_cap() -> LiquidSolver {
    wetted_cap_on(cube_sphere(R, 6, 3))
}

/// [`drop_with_wetted_cap`] on the reference mesh `mesh`.
fn wetted_cap_on(mesh: fem::HexMesh) -> LiquidSolver {
    let mut s = LiquidSolver::new(mesh, LiquidConfig::water()).unwrap();
    let x = s.positions().to_vec();
    let wetting: Vec<FaceWetting> = s
        .surface_faces()
        .iter()
        .map(|f| {
            let c = f.nodes.iter().map(|&n| x[n]).sum::<Vec3>() / 4.0;
            FaceWetting::uniform(if c.z < -0.85 * R { 1.0 } else { 0.0 })
        })
        .collect();
    s.set_face_wetting(&wetting).unwrap();
    s
}

fn on_surface(s: &LiquidSolver) -> Vec<bool> {
    let mut b = vec![false; s.positions().len()];
    for f in s.surface_faces() {
        for &n in &f.nodes {
            b[n] = true;
        }
    }
    b
}

#[test]
fn an_undeformed_drop_is_left_as_it_is() {
    let mut s = drop_with_wetted_cap();
    let before = s.checkpoint();
    let r = s.rezone();
    assert_eq!(r.moved_nodes, 0, "{r:?}");
    assert!(!r.accepted);
    assert_eq!(s.checkpoint(), before);
}

#[test]
fn a_sheared_interior_returns_with_its_mass_and_momentum() {
    let mut s = drop_with_wetted_cap();
    let reference = s.mesh().nodes.clone();
    let surface = on_surface(&s);
    let (mass0, quality0) = (s.total_mass_kg(), s.min_scaled_jacobian());
    // Shear the interior (x += 1.2 z (1 - r^2/R^2)); the surface stays.
    let u = Vec3::new(3.0, -1.0, 2.0);
    let omega = Vec3::new(0.0, 1e9, 2e9);
    let mut st = s.checkpoint();
    for (a, x) in st.positions_m.iter_mut().enumerate() {
        if !surface[a] {
            x.x += 1.2 * x.z * (1.0 - x.norm_squared() / (R * R));
        }
    }
    st.velocities_m_per_s = st.positions_m.iter().map(|x| u + omega.cross(x)).collect();
    s.restore(st).unwrap();
    let (sheared, momentum) = (s.min_scaled_jacobian(), s.linear_momentum());
    assert!(sheared < 0.5 * quality0, "the shear distorts: {sheared} against {quality0}");

    let r = s.rezone();
    assert!(r.accepted, "{r:?}");
    assert!(r.quality_after > 0.99 * quality0, "{r:?}");
    assert_eq!(r.moved_surface_nodes, 0, "the surface was not displaced: {r:?}");
    // Back at the harmonic extension of zero displacement: the reference mesh.
    let shortest = 0.1 * R / 6.0;
    let back = s
        .positions()
        .iter()
        .zip(&reference)
        .map(|(x, x0)| (x - x0).norm())
        .fold(0.0, f64::max);
    assert!(back < 1e-3 * shortest, "largest distance from the reference mesh {back:e} m");
    // Mass and linear momentum exactly (to rounding), the linear velocity
    // field to the one shift that restores the momentum.
    assert!(
        (s.total_mass_kg() - mass0).abs() < 1e-13 * mass0,
        "mass {} against {mass0}",
        s.total_mass_kg()
    );
    let dp = (s.linear_momentum() - momentum).norm();
    assert!(dp < 1e-12 * mass0 * u.norm(), "momentum changed by {dp:e} kg m/s");
    let off = s
        .positions()
        .iter()
        .zip(s.velocities())
        .map(|(x, v)| (v - (u + omega.cross(x))).norm())
        .fold(0.0, f64::max);
    assert!(off < 0.05 * u.norm(), "velocity off the linear field by {off} m/s");
    // The nodal masses come from the new shapes, summing to the same total.
    assert!(s.masses().iter().all(|m| *m > 0.0));
}

#[test]
fn a_checkpoint_before_a_rezone_restores_the_old_masses() {
    let mut s = drop_with_wetted_cap();
    let surface = on_surface(&s);
    let mut st = s.checkpoint();
    for (a, x) in st.positions_m.iter_mut().enumerate() {
        if !surface[a] {
            x.y += 0.5 * x.z * (1.0 - x.norm_squared() / (R * R));
        }
    }
    s.restore(st).unwrap();
    let saved = s.checkpoint();
    let masses = s.masses().to_vec();
    assert!(s.rezone().accepted);
    assert_ne!(s.masses(), &masses[..]);
    s.restore(saved.clone()).unwrap();
    assert_eq!(s.masses(), &masses[..]);
    assert_eq!(s.checkpoint(), saved);
    // A checkpoint of another mesh's masses is refused by name.
    let other = LiquidSolver::new(cube_sphere(R, 4, 2), LiquidConfig::water()).unwrap();
    let mut wrong = saved;
    wrong.metric = other.checkpoint().metric;
    let err = s.restore(wrong).unwrap_err().to_string();
    assert!(err.contains("checkpoint nodal masses"), "{err}");
}

/// Smoothing by positions places the nodes from the current mesh alone: two
/// drops with the same current positions over different reference meshes
/// rezone to the same mesh, where the harmonic extension of the
/// displacement takes each back to its own reference.
#[test]
fn smoothing_by_positions_forgets_the_reference_mesh() {
    let plain = cube_sphere(R, 6, 3);
    let surface = on_surface(&drop_with_wetted_cap());
    // The second reference: the interior moved by up to 0.05 R (a valid mesh).
    let mut moved = plain.clone();
    for (a, x) in moved.nodes.iter_mut().enumerate() {
        if !surface[a] {
            x.y += 0.13 * x.z * (1.0 - x.norm_squared() / (R * R));
        }
    }
    // Both start from the first mesh sheared (x += 1.2 z (1 - r^2/R^2)).
    let sheared: Vec<Vec3> = plain
        .nodes
        .iter()
        .enumerate()
        .map(|(a, x)| {
            if surface[a] {
                *x
            } else {
                x + Vec3::new(1.2 * x.z * (1.0 - x.norm_squared() / (R * R)), 0.0, 0.0)
            }
        })
        .collect();
    let rezoned = |reference: &fem::HexMesh, smoothing: RezoneSmoothing| {
        let mut s = wetted_cap_on(reference.clone());
        let mut st = s.checkpoint();
        st.positions_m = sheared.clone();
        s.restore(st).unwrap();
        let (before, volume) = (s.min_scaled_jacobian(), enclosed_volume(s.positions(), s.surface_faces()));
        let r = s.rezone_with(smoothing);
        assert!(r.accepted && r.quality_after > before + 0.2, "{smoothing:?}: {before} -> {r:?}");
        // The free surface slid over its old facets; smoothing by positions
        // gives the volume that cut back (measured 1.2e-10; 8.6e-3 without
        // it). The displacement's extension leaves this surface where it is.
        let moved = (enclosed_volume(s.positions(), s.surface_faces()) / volume - 1.0).abs();
        eprintln!("{smoothing:?}: enclosed volume moved by {moved:e}");
        if smoothing == RezoneSmoothing::Positions {
            assert!(moved < 1e-9, "the enclosed volume moved by {moved:e}");
        }
        s.positions().to_vec()
    };
    let apart = |a: &[Vec3], b: &[Vec3]| a.iter().zip(b).map(|(p, q)| (p - q).norm()).fold(0.0, f64::max);
    let shortest = 0.1 * R / 6.0;
    let by_positions = apart(
        &rezoned(&plain, RezoneSmoothing::Positions),
        &rezoned(&moved, RezoneSmoothing::Positions),
    );
    let by_displacement = apart(
        &rezoned(&plain, RezoneSmoothing::Displacement),
        &rezoned(&moved, RezoneSmoothing::Displacement),
    );
    let offset = apart(&plain.nodes, &moved.nodes);
    eprintln!("positions {by_positions:e} m, displacement {by_displacement:e} m, references {offset:e} m apart");
    assert!(
        by_positions < 1e-2 * shortest,
        "smoothing by positions depends on the reference: {by_positions:e} m"
    );
    assert!(
        by_displacement > 0.5 * offset,
        "the displacement's extension keeps its reference: {by_displacement:e} m"
    );
}

/// A drop of `n` divisions flattened onto the plane z = -0.45 R along
/// vertical lines (where the sphere dips below the plane, [z_b, h] maps
/// linearly onto [-0.45 R, h]), its faces on the plane fully wetted; and the
/// plane's height.
fn flattened_drop(n: usize) -> (LiquidSolver, f64) {
    flattened_onto(n, -0.45 * R)
}

/// [`flattened_drop`] onto the plane z = `zc`.
fn flattened_onto(n: usize, zc: f64) -> (LiquidSolver, f64) {
    let mut s = LiquidSolver::new(cube_sphere(R, n, 3), LiquidConfig::water()).unwrap();
    let h = 0.5 * R;
    let mut st = s.checkpoint();
    for p in st.positions_m.iter_mut() {
        let rho2 = p.x * p.x + p.y * p.y;
        let zb = -(R * R - rho2).max(0.0).sqrt();
        if zb < zc && p.z < h {
            p.z = zc + (p.z - zb) * (h - zc) / (h - zb);
        }
    }
    s.restore(st).unwrap();
    let x = s.positions().to_vec();
    let wetting: Vec<FaceWetting> = s
        .surface_faces()
        .iter()
        .map(|f| FaceWetting::uniform(if f.nodes.iter().all(|&a| on_plane(&x[a], zc)) { 1.0 } else { 0.0 }))
        .collect();
    s.set_face_wetting(&wetting).unwrap();
    (s, zc)
}

/// Whether `p` lies on the plane z = `zc` (to rounding of R).
fn on_plane(p: &Vec3, zc: f64) -> bool {
    (p.z - zc).abs() < 1e-12 * R
}

/// The area of the `faces` that lie on the plane z = `zc` at positions `x`, m².
fn base_area(faces: &[fem::Quad], zc: f64, x: &[Vec3]) -> f64 {
    faces
        .iter()
        .filter(|f| f.nodes.iter().all(|&a| on_plane(&x[a], zc)))
        .map(|f| fem::surface::quad_area(&f.nodes.map(|a| x[a])))
        .sum()
}

/// The contact line on the plane z = `zc`: the nodes on it of a face off it, ascending.
fn line_nodes(faces: &[fem::Quad], zc: f64, x: &[Vec3]) -> Vec<usize> {
    let mut on = vec![false; x.len()];
    for f in faces.iter().filter(|f| !f.nodes.iter().all(|&a| on_plane(&x[a], zc))) {
        for &a in f.nodes.iter().filter(|&&a| on_plane(&x[a], zc)) {
            on[a] = true;
        }
    }
    (0..x.len()).filter(|&a| on[a]).collect()
}

/// A relay (`liquid_solver::relay`) re-lays the surface of a drop flattened
/// onto a plane so that its base is the bottom face and whole rows of the
/// cube-sphere, and keeps the geometry: the base stays on the plane with
/// its area, the contact line's radius and the volume held, the mass exact.
#[test]
fn a_relay_hands_the_contact_line_to_a_row_and_keeps_the_shape() {
    use liquid_solver::relay::CubeSphereRows;
    let n = 6;
    let (mut s, zc) = flattened_drop(n);
    let x = s.positions().to_vec();
    let faces = s.surface_faces().to_vec();
    let base_area = |x: &[Vec3]| base_area(&faces, zc, x);
    // The contact line's nodes and their mean radius.
    let line_radius = |x: &[Vec3]| -> (usize, f64) {
        let r: Vec<f64> = line_nodes(&faces, zc, x).iter().map(|&a| x[a].x.hypot(x[a].y)).collect();
        (r.len(), r.iter().sum::<f64>() / r.len() as f64)
    };
    let (volume0, area0, mass0) = (enclosed_volume(&x, &faces), base_area(&x), s.total_mass_kg());
    let (count0, radius0) = line_radius(&x);
    let cube = CubeSphereRows::of(s.mesh(), &faces, n).unwrap();
    let base = s.base_faces();
    let reached = cube.rows_reached(&faces, &base).unwrap();
    assert!(reached >= 1, "the flattened base reaches the side rows: {reached}");
    let rows = cube.rows_for_share(s.base_area_share(&base)).max(reached as usize);
    let step0 = s.stable_time_step().dt_s;
    let r = s.relay_contact_line(&cube, rows, RezoneSmoothing::Affine);
    assert!(r.accepted && r.quality_after > 0.0, "{r:?}");
    let y = s.positions().to_vec();
    let step = s.stable_time_step().dt_s;
    let (count, radius) = line_radius(&y);
    let volume = enclosed_volume(&y, &faces);
    let area = base_area(&y);
    // Measured: a staircase of 32 nodes to a row of 24; radius 0.7975 to
    // 0.7942 R; base area -1.3e-2; volume 8e-9; quality 0.571 to 0.434;
    // stable step 41.2 to 31.7 fs. With the smoothed interior alone (the
    // shell's columns not laid) the quality is 0.335 and the step 1.57 fs.
    eprintln!(
        "rows {rows}: line nodes {count0} -> {count}, radius {:.4} -> {:.4} R, base area {:+.2e}, volume {:+.2e}, quality {:.3} -> {:.3}, step {:.2} -> {:.2} fs",
        radius0 / R,
        radius / R,
        area / area0 - 1.0,
        volume / volume0 - 1.0,
        r.quality_before,
        r.quality_after,
        step0 * 1e15,
        step * 1e15
    );
    assert_eq!(count, 4 * n, "the contact line is one row of the side faces");
    assert!(
        (radius / radius0 - 1.0).abs() < 1e-2,
        "contact line radius {radius:e} against {radius0:e}"
    );
    assert!((area / area0 - 1.0).abs() < 2e-2, "base area {area:e} against {area0:e}");
    assert!((volume / volume0 - 1.0).abs() < 1e-6, "volume {volume:e} against {volume0:e}");
    assert!(r.quality_after > 0.4, "quality after the relay {}", r.quality_after);
    assert!(
        step > 0.5 * step0,
        "the layers under the base keep the step: {step0:e} to {step:e} s"
    );
    assert!(((s.total_mass_kg() - mass0) / mass0).abs() < 1e-12);
}

/// A ring relay (`liquid_solver::relay`) lays the contact line of a base
/// that lies within the bottom face (a drop flattened onto a plane at
/// z = -0.8 R, as a hydrophobic drop rests) on one of the face's square
/// rings: the line becomes the ring's `4 ring` nodes on the old line's
/// radius but for the ring's four corners, laid out from it until the face
/// inside each opens to `RING_CORNER_ANGLE_DEG`; the base stays on the
/// plane with its area, volume and mass, and the mesh is fairer. A ring the
/// base reaches beyond is refused.
#[test]
fn a_ring_relay_lays_a_base_within_the_bottom_face_on_a_square_ring() {
    use liquid_solver::relay::CubeSphereRows;
    let n = 8;
    let (mut s, zc) = flattened_onto(n, -0.8 * R);
    let x = s.positions().to_vec();
    let faces = s.surface_faces().to_vec();
    let base_area = |x: &[Vec3]| base_area(&faces, zc, x);
    let line = |x: &[Vec3]| line_nodes(&faces, zc, x);
    let radii = |x: &[Vec3], nodes: &[usize]| -> Vec<f64> { nodes.iter().map(|&a| x[a].x.hypot(x[a].y)).collect() };
    let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len() as f64;
    let (volume0, area0, mass0) = (enclosed_volume(&x, &faces), base_area(&x), s.total_mass_kg());
    let line0 = line(&x);
    let r0 = radii(&x, &line0);
    let radius0 = mean(&r0);
    let spread0 = r0.iter().fold(0.0f64, |m, &v| m.max((v / radius0 - 1.0).abs()));
    let cube = CubeSphereRows::of(s.mesh(), &faces, n).unwrap();
    let base = s.base_faces();
    let reached = cube.ring_reached(&faces, &base).unwrap();
    assert!(
        reached > 0 && reached < n as i64,
        "the base lies within the bottom face: ring {reached}"
    );
    let by_share = cube.ring_for_share(s.base_area_share(&base));
    let ring = by_share.max(reached as usize);
    // Inside the rings the base reaches, the relay is refused.
    let inside = s.relay_contact_line_to_ring(&cube, reached as usize - 2, RezoneSmoothing::Affine);
    assert!(!inside.accepted && s.positions() == &x[..], "{inside:?}");
    // On this fair mesh the ring's corners cost more than the staircase:
    // refused, nothing moved.
    let fair = s.relay_contact_line_to_ring(&cube, ring, RezoneSmoothing::Affine);
    assert!(!fair.accepted && s.positions() == &x[..], "{fair:?}");
    // A node just above the base pushed sideways towards its nearest
    // neighbour shears the elements beside it below the tangling warning,
    // as a tangling base does.
    let surface: std::collections::BTreeSet<usize> = faces.iter().flat_map(|f| f.nodes).collect();
    let a = (0..x.len())
        .filter(|a| !surface.contains(a) && x[*a].x.hypot(x[*a].y) < 0.3 * R)
        .min_by(|&a, &b| x[a].z.total_cmp(&x[b].z))
        .unwrap();
    // Towards the node of one of its elements that lies farthest beside it.
    let element = s.mesh().elements.iter().find(|e| e.contains(&a)).unwrap();
    let side = |b: usize| Vec3::new(x[b].x - x[a].x, x[b].y - x[a].y, 0.0);
    let toward = element
        .iter()
        .map(|&b| side(b))
        .max_by(|p, q| p.norm().total_cmp(&q.norm()))
        .unwrap();
    let crushed = [0.5, 0.6, 0.7, 0.8, 0.9, 0.95]
        .iter()
        .find_map(|&f| {
            let mut st = s.checkpoint();
            st.positions_m[a] = x[a] + toward * f;
            s.restore(st).unwrap();
            let q = s.min_scaled_jacobian();
            (q > 0.0 && q < 0.2).then_some(q)
        })
        .expect("a push that shears an element below 0.2 and folds none");
    let r = s.relay_contact_line_to_ring(&cube, ring, RezoneSmoothing::Affine);
    assert!(r.accepted, "{r:?}");
    let y = s.positions().to_vec();
    let line1 = line(&y);
    let bottom = cube.bottom(&faces, &s.base_faces()).unwrap();
    let (corners, round): (Vec<usize>, Vec<usize>) = line1.iter().partition(|&&a| cube.is_ring_corner(a, bottom));
    let r1 = radii(&y, &round);
    let radius = mean(&r1);
    let spread = r1.iter().fold(0.0f64, |m, &v| m.max((v / radius - 1.0).abs()));
    // The angle inside each corner, between its two neighbours on the line.
    let corner_angles: Vec<f64> = corners
        .iter()
        .map(|&c| {
            let ends: Vec<usize> = line1
                .iter()
                .copied()
                .filter(|&b| {
                    faces
                        .iter()
                        .any(|f| (0..4).any(|i| f.nodes[i] == c && (f.nodes[(i + 1) % 4] == b || f.nodes[(i + 3) % 4] == b)))
                })
                .collect();
            assert_eq!(ends.len(), 2, "a corner has two neighbours on the line");
            let (p, q) = (y[ends[0]] - y[c], y[ends[1]] - y[c]);
            p.angle(&q).to_degrees()
        })
        .collect();
    let out = radii(&y, &corners).iter().fold(f64::INFINITY, |m, &v| m.min(v)) / radius - 1.0;
    let volume = enclosed_volume(&y, &faces);
    let area = base_area(&y);
    // Measured: ring 6 (the base reaches it; its share asks for 4), 24 line
    // nodes on a square (spread 0.18) to 20 on a circle (4e-16) of the
    // same mean radius, 0.5066 R, and the 4 corners 3.5 % outside it at
    // 150 degrees (on the circle: 165); base area +1.5e-2, volume +3.4e-10,
    // quality 0.004 to 0.463 (0.215 with the corners on the circle).
    eprintln!(
        "ring {ring} (reached {reached}, by share {by_share}): line nodes {} -> {}, radius {:.4} -> {:.4} R (spread {spread0:.1e} -> {spread:.1e}), corners {:+.2e} out at {corner_angles:.3?} deg, base area {:+.2e}, volume {:+.2e}, quality {:.3} -> {:.3}",
        line0.len(),
        line1.len(),
        radius0 / R,
        radius / R,
        out,
        area / area0 - 1.0,
        volume / volume0 - 1.0,
        r.quality_before,
        r.quality_after,
    );
    assert_eq!(line1.len(), 4 * ring, "the contact line is the square ring");
    assert!(
        spread0 > 1e-2 && spread < 1e-9,
        "the ring but its corners lies on a circle: {spread0:e} to {spread:e}"
    );
    assert!(
        corners.len() == 4
            && out > 0.0
            && corner_angles
                .iter()
                .all(|a| (a - liquid_solver::relay::RING_CORNER_ANGLE_DEG).abs() < 1e-6),
        "the ring's corners lie outside the circle, at the corner angle: {out:e}, {corner_angles:?}"
    );
    assert!(
        (radius / radius0 - 1.0).abs() < 2e-2,
        "contact line radius {radius:e} against {radius0:e}"
    );
    assert!((area / area0 - 1.0).abs() < 3e-2, "base area {area:e} against {area0:e}");
    assert!((volume / volume0 - 1.0).abs() < 1e-6, "volume {volume:e} against {volume0:e}");
    assert!(r.quality_after > 0.4 && r.quality_before == crushed, "{r:?}");
    assert!(((s.total_mass_kg() - mass0) / mass0).abs() < 1e-12);
}

/// `LiquidSolver::check_folded` (what `liquid.stop_when_folded` runs before
/// each step): a fresh drop passes; one node pushed past its element's
/// centre folds that corner, and the guard names the worst element, which
/// is below zero, with its value.
#[test]
fn the_fold_guard_names_the_folded_element() {
    let mut s = LiquidSolver::new(cube_sphere(R, 4, 2), LiquidConfig::water()).unwrap();
    s.check_folded().expect("a fresh drop has no fold");
    let (_, q0) = s.worst_element().unwrap();
    assert!(q0 > 0.5 && (q0 - s.min_scaled_jacobian()).abs() == 0.0, "{q0}");
    let element = s.mesh().elements[0];
    let mut st = s.checkpoint();
    let centre = element.iter().map(|&n| st.positions_m[n]).sum::<Vec3>() / 8.0;
    let corner = st.positions_m[element[0]];
    st.positions_m[element[0]] = centre + (centre - corner) * 0.3;
    s.restore(st).unwrap();
    let (worst, q) = s.worst_element().unwrap();
    assert!(q < 0.0 && q == s.min_scaled_jacobian(), "{q}");
    let msg = s.check_folded().unwrap_err().to_string();
    for needle in [
        "folded element",
        &format!("in element {worst} "),
        &format!("{q:.3}"),
        "liquid.stop_when_folded",
    ] {
        assert!(msg.contains(needle), "{needle}: {msg}");
    }
}
