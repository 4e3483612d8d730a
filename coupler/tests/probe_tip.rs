//! The §4(c) probe tip: the rigid sphere follows its prescribed path at the
//! stated times, the liquid feels the sphere and the support plate at once
//! (the sum of the two closed forms over its surface points, and the
//! combined wetting of both), and the probe force the liquid reports is
//! minus what it receives from the sphere, which the solid side finds too.

use interface::adhesion::{plate_stress_zz_truncated, sphere_stress_truncated, Partner, PreparedPartner};
use interface::exchange::{Geometry, InterfaceState, Role, Vec3};
use interface::participant::Participant;
use interface::scene::{Bodies, Plan};
use liquid_solver::participant::LiquidParticipant;
use solid_solver::participant::SolidParticipant;
use std::path::{Path, PathBuf};

const NM: f64 = 1e-9;

fn scenes() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../scenes")
}

fn tip_scene() -> String {
    std::fs::read_to_string(scenes().join("capillary-tip.toml")).unwrap()
}

/// The tip scene with the sphere held at `centre_z_m` (its bottom 0.3 nm
/// above the film's top at 4.7 nm for 10 nm): both partners act from the start.
fn held_tip(centre_z_m: f64) -> Plan {
    let text = tip_scene();
    let start = text.find("path = [").unwrap();
    let end = start + text[start..].find("\n]").unwrap() + 2;
    let text = format!("{}path = [[0.0, 0.0, 0.0, {centre_z_m:e}]]{}", &text[..start], &text[end..])
        .replace("center_m = [0.0, 0.0, 11.7e-9]", &format!("center_m = [0.0, 0.0, {centre_z_m:e}]"));
    Plan::from_toml_str(&text, "held tip", &scenes()).unwrap()
}

#[test]
fn the_tip_follows_its_path_at_the_stated_times() {
    let plan = Plan::from_toml_str(&tip_scene(), "tip", &scenes()).unwrap();
    let mut solid = SolidParticipant::from_plan(&plan).unwrap();
    let none = InterfaceState::none();
    // (step, time after it, centre z, velocity z (NaN at a knot, where the
    // summed time may fall on either side)): down 5 nm at 200 m/s by
    // 0.025 ns, back up by 0.05 ns, held.
    let expect = [
        (0.0, 0.0, 11.7 * NM, -200.0),
        (10e-12, 10e-12, 9.7 * NM, -200.0),
        (15e-12, 25e-12, 6.7 * NM, f64::NAN),
        (5e-12, 30e-12, 7.7 * NM, 200.0),
        (7.5e-12, 37.5e-12, 9.2 * NM, 200.0),
        (12.5e-12, 50e-12, 11.7 * NM, f64::NAN),
        (50e-12, 100e-12, 11.7 * NM, 0.0),
    ];
    for (dt, t, z, vz) in expect {
        if dt > 0.0 {
            solid.advance(dt, &none).unwrap();
        }
        let s = solid.state();
        assert_eq!(s.geometry, Geometry::Sphere);
        assert!((s.time - t).abs() < 1e-24, "{} vs {t:e}", s.time);
        assert!(
            (s.rigid.point - Vec3::new(0.0, 0.0, z)).norm() < 1e-21,
            "t = {t:e}: {:?} vs {z:e}",
            s.rigid.point
        );
        if !vz.is_nan() {
            assert!(
                (s.rigid.velocity - Vec3::new(0.0, 0.0, vz)).norm() < 1e-9,
                "t = {t:e}: {:?}",
                s.rigid.velocity
            );
        }
        assert_eq!(s.rigid.radius, 5.0 * NM);
        // The support plate is served beside it: z <= 0, normal +z.
        let p = s.support.expect("support plate");
        assert_eq!((p.point, p.normal), (Vec3::zeros(), Vec3::z()));
    }
    // While it moves the solid limits the step to the approach: 0.02 of the
    // equilibrium gap (0.1942 nm) at 200 m/s; none once held.
    let moving = SolidParticipant::from_plan(&plan).unwrap();
    let dt = moving.stable_dt();
    assert!((dt - 0.02 * 0.19422e-9 / 200.0).abs() < 1e-3 * dt, "{dt:e}");
    assert!(solid.stable_dt().is_infinite());
}

#[test]
fn the_liquid_feels_sphere_and_plate_and_reports_the_probe_force() {
    let plan = held_tip(10.0 * NM);
    let Bodies::Wetting { adhesion, .. } = &plan.bodies else {
        unreachable!()
    };
    let law = adhesion.law(Role::Liquid);
    let (centre, radius) = (Vec3::new(0.0, 0.0, 10.0 * NM), 5.0 * NM);
    let mut liquid = LiquidParticipant::from_plan(&plan).unwrap();
    let mut solid = SolidParticipant::from_plan(&plan).unwrap();

    // The closed forms of both bodies over the liquid's target-side points:
    // t = tr(sigma) n, sigma from (2.19)-(2.21) (corrected (2.20)) and (2.18).
    let closed_forms = |s: &InterfaceState| -> (Vec3, Vec3) {
        let (x, faces) = s.mesh_parts().unwrap();
        let sum = |partner: Partner, trace: &dyn Fn(Vec3) -> f64| -> Vec3 {
            let rule = PreparedPartner::new(&law, &partner).unwrap().target_quadrature(x, faces);
            rule.points(x, faces).iter().map(|q| q.n * (trace(q.x) * q.da)).sum()
        };
        let sphere = sum(Partner::Sphere { centre, radius }, &|p| {
            let [xx, zz] = sphere_stress_truncated(&law, (p - centre).norm(), radius);
            2.0 * xx + zz
        });
        let plate = sum(
            Partner::Plate {
                point: Vec3::zeros(),
                normal: Vec3::z(),
            },
            &|p| plate_stress_zz_truncated(&law, p.z),
        );
        (sphere, plate)
    };
    let close = |a: Vec3, b: Vec3, what: &str| {
        assert!((a - b).norm() <= 1e-12 * b.norm(), "{what}: {a:?} vs {b:?}");
    };
    let obs_vec = |o: &interface::exchange::Observables, name: &str| {
        Vec3::new(o[&format!("{name}_x_n")], o[&format!("{name}_y_n")], o[&format!("{name}_z_n")])
    };

    // Before the first step: both partners are known from the scene.
    let (sphere, plate) = closed_forms(liquid.state());
    assert!(sphere.z > 0.0 && plate.z < 0.0, "sphere pulls up, plate down: {sphere:?} {plate:?}");
    assert!(sphere.z.abs() > 1e-3 * plate.z.abs(), "both act: {sphere:?} {plate:?}");
    let o = liquid.observables();
    close(obs_vec(&o, "adhesion_force"), sphere + plate, "observed total");
    close(obs_vec(&o, "sphere_adhesion_force"), sphere, "observed sphere share");

    // One coupling step: the force applied at the step's start is the sum
    // of both closed forms there.
    let start = liquid.state().clone();
    let partner = solid.state().clone();
    liquid.advance(1e-16, &partner).unwrap();
    let (sphere0, plate0) = closed_forms(&start);
    close(liquid.state().force, sphere0 + plate0, "applied force");

    // The wetting of every face is the union of the two bodies' fractions
    // at its centroid: w = 1 - (1 - w_sphere)(1 - w_plate). No face of this
    // film is within reach of both (4.5 nm apart against a 0.3 nm switch),
    // so this holds each body's fraction on its faces; the product term
    // itself is tested in `liquid_solver::capillarity` (`FaceWetting::or`).
    let switch = adhesion.switch();
    let x = liquid.solver().positions();
    for (q, w) in liquid.solver().surface_faces().iter().zip(liquid.solver().face_wetting()) {
        let c = q.nodes.iter().map(|&n| x[n]).sum::<Vec3>() * 0.25;
        let (ws, _) = switch.fraction((c - centre).norm() - radius);
        let (wp, _) = switch.fraction(c.z);
        let want = 1.0 - (1.0 - ws) * (1.0 - wp);
        assert!((w.w - want).abs() < 1e-12, "face wetting {} vs {want}", w.w);
    }

    // The probe force is minus the adhesion and wetting the liquid receives
    // from the sphere, and the solid side finds the same adhesion reaction
    // on the sphere from the liquid's new state (serial step, same partner
    // pose), and the plate's beside it.
    let o = liquid.observables();
    let (adh, wet) = (obs_vec(&o, "sphere_adhesion_force"), obs_vec(&o, "sphere_wetting_force"));
    assert_eq!(obs_vec(&o, "probe_force"), -(adh + wet));
    assert!(wet.norm() > 0.0, "the sphere's wetting share acts");
    solid.advance(1e-16, liquid.state()).unwrap();
    let os = solid.observables();
    close(obs_vec(&os, "sphere_adhesion_force"), -adh, "sphere reaction");
    close(obs_vec(&os, "adhesion_force"), -obs_vec(&o, "adhesion_force"), "total reaction");
    let plate_share = obs_vec(&os, "support_adhesion_force");
    close(
        plate_share + obs_vec(&os, "sphere_adhesion_force"),
        obs_vec(&os, "adhesion_force"),
        "shares",
    );
}
