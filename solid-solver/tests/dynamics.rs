//! Explicit dynamics: energy conservation to the integrator's order,
//! determinism across thread counts, checkpoints, and the instability guard.

use solid_solver::config::CylinderGeometry;
use solid_solver::statics::{solve_static, StaticOptions};
use solid_solver::{ElasticConfig, ElasticSubstrate, SolidError, SurfaceParams, SvkMaterial, Vec3};

const NM: f64 = 1e-9;

fn small_cylinder() -> ElasticSubstrate {
    let g = CylinderGeometry {
        radius_m: 5.0 * NM,
        height_m: 3.0 * NM,
        top_z_m: 0.0,
        divisions: [6, 3, 3],
    };
    ElasticSubstrate::new(g.mesh(), ElasticConfig::new(SvkMaterial::copper(), SurfaceParams::copper())).unwrap()
}

/// Largest |E(t) - E(0)| over `t_end`, relative to the initial kinetic energy.
fn energy_error(dt_fraction: f64, t_end: f64) -> f64 {
    let mut s = small_cylinder();
    solve_static(&mut s, StaticOptions::default()).unwrap();
    let x = s.positions().to_vec();
    // A smooth velocity field: 20 m/s at the top, swirling and compressing.
    let v: Vec<Vec3> = x
        .iter()
        .map(|p| Vec3::new(-p.y, p.x, 0.3 * p.x) * (20.0 / (5.0 * NM)) * (1.0 + p.z / (3.0 * NM)))
        .collect();
    s.set_initial(&x, &v).unwrap();
    let e0 = s.energies();
    let dt = dt_fraction * s.stable_dt().stable_s;
    let steps = (t_end / dt).round() as usize;
    let mut err: f64 = 0.0;
    for _ in 0..steps {
        s.step(dt).unwrap();
        err = err.max((s.energies().total_j() - e0.total_j()).abs());
    }
    err / e0.kinetic_j
}

#[test]
fn energy_is_conserved_to_second_order_without_damping() {
    let t_end = 2e-11; // several periods of the lowest modes
    let e1 = energy_error(0.8, t_end);
    let e2 = energy_error(0.4, t_end);
    let e3 = energy_error(0.2, t_end);
    println!(
        "max relative energy error: {e1:.3e} (0.8 dt_stable), {e2:.3e} (0.4), {e3:.3e} (0.2); ratios {:.2}, {:.2}",
        e1 / e2,
        e2 / e3
    );
    assert!(e1 < 1e-2, "{e1:e}");
    // Second order: halving dt divides the error by about four.
    for r in [e1 / e2, e2 / e3] {
        assert!(r > 3.0 && r < 5.5, "ratio {r}");
    }
}

fn loaded_paper_substrate(threads: usize) -> ElasticSubstrate {
    let mut s = ElasticSubstrate::new(
        CylinderGeometry::paper().mesh(),
        ElasticConfig::new(SvkMaterial::copper(), SurfaceParams::copper()),
    )
    .unwrap();
    s.set_threads(threads);
    // A non-uniform traction field on the top (a Gaussian pressure and a shear).
    let t: Vec<Vec3> = s
        .surface_points()
        .iter()
        .map(|p| Vec3::new(1e7, -3e6, -5e8) * (-(p.x.norm_squared()) / (25.0 * NM * NM)).exp())
        .collect();
    s.set_point_tractions(&t).unwrap();
    s
}

fn bits(v: &[Vec3]) -> Vec<[u64; 3]> {
    v.iter().map(|p| [p.x.to_bits(), p.y.to_bits(), p.z.to_bits()]).collect()
}

#[test]
fn results_are_bitwise_identical_with_one_and_two_threads() {
    let mut a = loaded_paper_substrate(1);
    let mut b = loaded_paper_substrate(2);
    let dt = 0.5 * a.stable_dt().stable_s;
    for _ in 0..40 {
        a.step(dt).unwrap();
        b.step(dt).unwrap();
    }
    assert_eq!(bits(a.positions()), bits(b.positions()));
    assert_eq!(bits(a.velocities()), bits(b.velocities()));
    assert_eq!(a.energies().total_j().to_bits(), b.energies().total_j().to_bits());
    assert_eq!(bits(&[a.reaction_force()]), bits(&[b.reaction_force()]));
    // The stable step is computed in parallel too.
    assert_eq!(a.stable_dt(), b.stable_dt());
}

#[test]
fn checkpoint_restore_repeats_steps_bitwise() {
    let mut s = loaded_paper_substrate(2);
    let dt = 0.5 * s.stable_dt().stable_s;
    for _ in 0..10 {
        s.step(dt).unwrap();
    }
    let cp = s.checkpoint();
    for _ in 0..10 {
        s.step(dt).unwrap();
    }
    let first = (bits(s.positions()), bits(s.velocities()), s.time_s());
    s.restore(&cp);
    assert_eq!(s.time_s(), cp.time_s);
    for _ in 0..10 {
        s.step(dt).unwrap();
    }
    assert_eq!(first, (bits(s.positions()), bits(s.velocities()), s.time_s()));
}

#[test]
fn too_large_a_step_stops_with_step_element_and_stable_dt() {
    let mut s = small_cylinder();
    let stable = s.stable_dt().stable_s;
    let dt = 3.0 * stable;
    let mut err = None;
    for _ in 0..2000 {
        let before = s.checkpoint();
        match s.step(dt) {
            Ok(_) => {}
            Err(e) => {
                // The state is left at the start of the failed step.
                assert_eq!(s.checkpoint(), before);
                err = Some(e);
                break;
            }
        }
    }
    let err = err.expect("a step of 3 x the stable dt must blow up");
    let msg = err.to_string();
    println!("{msg}");
    assert!(err.is_instability());
    assert!(matches!(err, SolidError::Unstable { .. }));
    assert!(
        msg.contains("step") && msg.contains("element") && msg.contains("stable dt") && msg.contains(&format!("{stable:.3e}")),
        "{msg}"
    );
}
