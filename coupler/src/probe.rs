//! `coupler adhesion`: the adhesive stress tensor (2.15) of the LJ law at one
//! point near a rigid plate or sphere, from the closed form ((2.18), or
//! (2.19)–(2.21) with the corrected (2.20)) and from direct quadrature of
//! (2.15) over the partner surface, so the two can be compared.
//!
//! The frame's z axis is the plate normal, or points from the sphere centre to
//! the point; `--distance` is the height above the plate, or the distance from
//! the sphere centre. All values are SI (m, J, m^-3; stresses in Pa), and the
//! law is untruncated, as in the paper's closed forms.

use anyhow::Result;
use interface::adhesion::direct::{plate_stress_by_quadrature, sphere_stress_by_quadrature};
use interface::adhesion::{plate_stress_zz, sphere_stress, sphere_stress_as_printed, LjParams, Tensor};
use serde_json::{json, Value};

/// The rigid partner of the probe.
#[derive(clap::ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum Shape {
    /// Rigid infinite plate (2.18).
    Plate,
    /// Rigid sphere (2.19)–(2.21).
    Sphere,
}

/// Arguments of `coupler adhesion`.
#[derive(clap::Args, Debug)]
pub struct ProbeArgs {
    /// Rigid partner: plate or sphere.
    #[arg(long, value_enum)]
    pub shape: Shape,
    /// Sphere radius, m (sphere only; default 5e-9).
    #[arg(long, value_name = "R")]
    pub radius: Option<f64>,
    /// Height of the point above the plate, or its distance from the sphere centre, m.
    #[arg(long, value_name = "A", allow_hyphen_values = true)]
    pub distance: f64,
    /// LJ equilibrium distance sigma_0, m.
    #[arg(long, value_name = "S", default_value_t = LjParams::WATER_COPPER.sigma_m, allow_hyphen_values = true)]
    pub sigma: f64,
    /// LJ well depth epsilon, J.
    #[arg(long, value_name = "E", default_value_t = LjParams::WATER_COPPER.epsilon_j, allow_hyphen_values = true)]
    pub epsilon: f64,
    /// Number density of the liquid (the phase at the point), m^-3.
    #[arg(long = "beta-liquid", value_name = "B1", default_value_t = LjParams::WATER_COPPER.beta_k_per_m3, allow_hyphen_values = true)]
    pub beta_liquid: f64,
    /// Number density of the solid (the plate or sphere), m^-3.
    #[arg(long = "beta-solid", value_name = "B2", default_value_t = LjParams::WATER_COPPER.beta_l_per_m3, allow_hyphen_values = true)]
    pub beta_solid: f64,
    /// Print a JSON object instead of a table.
    #[arg(long)]
    pub json: bool,
}

/// Bad probe input (a flag's value out of range). The main maps it to exit code 2.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct UsageError(pub String);

impl std::fmt::Display for UsageError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for UsageError {}

/// Default sphere radius, m (the §4(c) tip).
pub const DEFAULT_RADIUS_M: f64 = 5e-9;

/// `value` must be finite and in (0, max]; the message names the flag, the
/// value and the range.
fn check(flag: &str, value: f64, max: f64, unit: &str) -> Result<(), UsageError> {
    if value.is_finite() && value > 0.0 && value <= max {
        Ok(())
    } else {
        Err(UsageError(format!(
            "--{flag} {value:e}: must be > 0 and <= {max:e} {unit} (SI units)"
        )))
    }
}

/// The probe's validated law and geometry.
struct Probe {
    law: LjParams,
    shape: Shape,
    radius: f64,
    distance: f64,
}

fn validate(args: &ProbeArgs) -> Result<Probe, UsageError> {
    check("sigma", args.sigma, 1e-5, "m")?;
    check("epsilon", args.epsilon, 1e-10, "J")?;
    check("beta-liquid", args.beta_liquid, 1e32, "m^-3")?;
    check("beta-solid", args.beta_solid, 1e32, "m^-3")?;
    check("distance", args.distance, 1e-3, "m")?;
    let radius = match (args.shape, args.radius) {
        (Shape::Plate, Some(r)) => return Err(UsageError(format!("--radius {r:e}: applies to --shape sphere only"))),
        (Shape::Plate, None) => 0.0,
        (Shape::Sphere, r) => {
            let r = r.unwrap_or(DEFAULT_RADIUS_M);
            check("radius", r, 1e-3, "m")?;
            r
        }
    };
    if args.shape == Shape::Sphere && args.distance <= radius * (1.0 + 1e-9) {
        return Err(UsageError(format!(
            "--distance {:e}: is measured from the sphere centre and must exceed the radius {radius:e} m (the point is inside or on the sphere)",
            args.distance
        )));
    }
    let law = LjParams {
        sigma_m: args.sigma,
        epsilon_j: args.epsilon,
        beta_k_per_m3: args.beta_liquid,
        beta_l_per_m3: args.beta_solid,
        cutoff_m: f64::INFINITY,
    };
    law.validate().map_err(|e| UsageError(e.to_string()))?;
    Ok(Probe {
        law,
        shape: args.shape,
        radius,
        distance: args.distance,
    })
}

fn diagonal(xx: f64, yy: f64, zz: f64) -> Tensor {
    Tensor::from_diagonal(&fem::Vec3::new(xx, yy, zz))
}

fn components(t: &Tensor) -> Value {
    json!({
        "xx": t[(0, 0)], "yy": t[(1, 1)], "zz": t[(2, 2)],
        "xy": t[(0, 1)], "xz": t[(0, 2)], "yx": t[(1, 0)], "yz": t[(1, 2)], "zx": t[(2, 0)], "zy": t[(2, 1)],
    })
}

/// Largest |q - c| over the diagonal, relative to the largest |c| (the
/// off-diagonal components are zero in the closed forms).
fn max_rel_diff(c: &Tensor, q: &Tensor) -> f64 {
    let scale = (0..3).map(|i| c[(i, i)].abs()).fold(0.0, f64::max);
    let mut worst: f64 = 0.0;
    for i in 0..3 {
        for j in 0..3 {
            worst = worst.max((q[(i, j)] - c[(i, j)]).abs());
        }
    }
    if scale > 0.0 {
        worst / scale
    } else {
        worst
    }
}

/// Runs the probe: validates the flags, evaluates both sides, prints them.
pub fn run(args: &ProbeArgs) -> Result<()> {
    let p = validate(args)?;
    let (closed, quad, printed) = match p.shape {
        Shape::Plate => (
            diagonal(0.0, 0.0, plate_stress_zz(&p.law, p.distance)),
            plate_stress_by_quadrature(&p.law, p.distance),
            None,
        ),
        Shape::Sphere => {
            let [xx, zz] = sphere_stress(&p.law, p.distance, p.radius);
            let [pxx, pzz] = sphere_stress_as_printed(&p.law, p.distance, p.radius);
            (
                diagonal(xx, xx, zz),
                sphere_stress_by_quadrature(&p.law, p.distance, p.radius),
                Some(diagonal(pxx, pxx, pzz)),
            )
        }
    };
    let diff = max_rel_diff(&closed, &quad);
    let gap = p.distance - p.radius;
    if args.json {
        let mut out = json!({
            "shape": match p.shape { Shape::Plate => "plate", Shape::Sphere => "sphere" },
            "distance_m": p.distance,
            "gap_m": gap,
            "law": {"sigma_m": p.law.sigma_m, "epsilon_j": p.law.epsilon_j, "beta_liquid_per_m3": p.law.beta_k_per_m3, "beta_solid_per_m3": p.law.beta_l_per_m3},
            "closed_form": components(&closed),
            "quadrature": components(&quad),
            "max_rel_diff": diff,
            "normal_traction_pa": -closed[(2, 2)],
        });
        if let Some(pr) = &printed {
            out["radius_m"] = json!(p.radius);
            out["as_printed"] = json!({"xx": pr[(0, 0)], "yy": pr[(1, 1)], "zz": pr[(2, 2)]});
        }
        println!("{}", serde_json::to_string_pretty(&out)?);
        return Ok(());
    }
    match p.shape {
        Shape::Plate => println!(
            "adhesive stress {:.6e} m above a rigid plate; frame z = plate normal; Pa",
            p.distance
        ),
        Shape::Sphere => println!(
            "adhesive stress {:.6e} m from the centre of a rigid sphere of radius {:.6e} m (gap {:.6e} m); frame z = centre to point; Pa",
            p.distance, p.radius, gap
        ),
    }
    println!(
        "law: sigma_0 = {:e} m, epsilon = {:e} J, beta_liquid = {:e} m^-3, beta_solid = {:e} m^-3, no cutoff",
        p.law.sigma_m, p.law.epsilon_j, p.law.beta_k_per_m3, p.law.beta_l_per_m3
    );
    let (cf_name, pr_name) = match p.shape {
        Shape::Plate => ("closed form (2.18)", ""),
        Shape::Sphere => ("closed form (2.19-21)", "as printed (2.20-21)"),
    };
    println!("{:>4} {:>24} {:>24} {:>24}", "", cf_name, "quadrature (2.15)", pr_name);
    for (name, i) in [("xx", 0), ("yy", 1), ("zz", 2)] {
        let pr = printed.as_ref().map(|t| format!("{:+.15e}", t[(i, i)])).unwrap_or_default();
        println!("{name:>4} {:>+24.15e} {:>+24.15e} {:>24}", closed[(i, i)], quad[(i, i)], pr);
    }
    println!("max relative difference, closed form vs quadrature: {diff:.2e}");
    println!(
        "normal traction on a surface facing the partner: {:+.6e} Pa (positive = repulsive)",
        -closed[(2, 2)]
    );
    if printed.is_some() {
        println!("note: (2.20) as printed has the wrong sign on its middle term; the closed form column uses the corrected formula");
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn args(shape: Shape, distance: f64) -> ProbeArgs {
        let d = LjParams::WATER_COPPER;
        ProbeArgs {
            shape,
            radius: None,
            distance,
            sigma: d.sigma_m,
            epsilon: d.epsilon_j,
            beta_liquid: d.beta_k_per_m3,
            beta_solid: d.beta_l_per_m3,
            json: false,
        }
    }

    #[test]
    fn usage_errors_name_the_flag() {
        let e = validate(&args(Shape::Sphere, 4e-9)).err().unwrap();
        assert!(e.0.contains("--distance") && e.0.contains("radius"), "{e}");
        let mut a = args(Shape::Plate, 1e-9);
        a.sigma = -1.0;
        assert!(validate(&a).err().unwrap().0.contains("--sigma"));
        a = args(Shape::Plate, 1e-9);
        a.radius = Some(1e-9);
        assert!(validate(&a).err().unwrap().0.contains("--radius"));
        assert!(validate(&args(Shape::Plate, 0.0)).err().unwrap().0.contains("--distance"));
        assert!(validate(&args(Shape::Sphere, 5.3e-9)).is_ok());
    }
}
