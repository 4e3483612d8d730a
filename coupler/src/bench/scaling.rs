//! `coupler bench --scaling`: wall time per step against mesh size, for each
//! part of a coupled step alone, side by side in one run, from mesh 1 up to
//! about 100 000 liquid elements.
//!
//! * **liquid**: `LiquidSolver::step` on the cube-sphere drop (radius 5.7 nm,
//!   paper water, the automatic step) with (n, m) = (10, 5) (mesh 1), (14, 7),
//!   (18, 9), (23, 11), (29, 14) inner divisions and radial layers: 4000 to
//!   95 033 elements. Per element-step.
//! * **solid**: `ElasticSubstrate::step` on the paper's substrate (20 nm x
//!   4.5 nm copper cylinder with the copper membrane on its top and a
//!   traction at every top point, as `cargo bench -p solid-solver --bench
//!   step`) with its divisions grown from (18, 9, 3): 2916 to 96 330
//!   elements. Per element-step.
//! * **adhesion**: one exchange of both sides against a drop on the
//!   substrate, per interface point (the target points of the target-side
//!   rule, `PreparedPartner::target_loads`). The drop is the liquid
//!   mesh of the level with the cap below z = -R/2 pressed flat onto the
//!   equilibrium gap above the substrate's top (a spread drop: contact
//!   radius 0.87 R). The liquid side makes the calls its participant makes
//!   per exchange (prepare the substrate's top as the partner, the rule over
//!   the drop's surface refined for the tractions -u n at its points, their
//!   nodal forces, every face's gap for its wetted fraction); the solid side is
//!   `Substrate::adhesion_from_partner` with the wetting reaction. Two
//!   series: the interface grows at the paper's element size (drop radius
//!   and substrate radius grow with the divisions), and the paper's drop
//!   at growing resolution (where each point sees (r_c / h)^2 more partner
//!   faces within the cutoff, so its cost per point grows by the physics of
//!   the quadrature, not by overhead).
//!
//! For each series the log-log slope of the wall time per step (exchange)
//! against the element (point) count, least squares over the sizes; 1 is
//! linear. Timing as the crates' own benches: `std::time::Instant`, a
//! warm-up, the best of three repetitions, one solver thread unless
//! `--threads` says otherwise. Writes `scaling.csv` and `scaling.md` into
//! `--out` and prints the table. `--quick` runs the two smallest sizes with
//! less work per size (the test of the benchmark in the default suite).

use super::{cell, num, BenchArgs};
use anyhow::{bail, Context};
use fem::generators::{cube_sphere, o_grid_cylinder};
use fem::surface::SurfaceMesh;
use fem::{HexMesh, Quad, Vec3};
use interface::adhesion::{
    equilibrium_gap_truncated, LjParams, Partner, PreparedPartner, TargetLoads, WettedAreaRule, WettingReaction, WettingSwitch,
};
use interface::exchange::Face;
use interface::participant::Participant;
use interface::scene::DEFAULT_SAFETY_FACTOR;
use liquid_solver::participant::LiquidParticipant;
use liquid_solver::{LiquidConfig, LiquidSolver};
use solid_solver::participant::SolidParticipant;
use solid_solver::{ElasticConfig, ElasticSubstrate, Substrate, SurfaceParams, SvkMaterial};
use std::fmt::Write as _;
use std::time::Instant;

/// Radius of the paper's drop, m.
const DROP_RADIUS_M: f64 = 5.7e-9;
/// Radius and height of the paper's substrate, m.
const SUBSTRATE_RADIUS_M: f64 = 20e-9;
const SUBSTRATE_HEIGHT_M: f64 = 4.5e-9;
/// Surface tension of water, N/m, and the contact angle of the wetting
/// reaction, degrees (the default spreading scene's).
const GAMMA_GL_N_PER_M: f64 = 0.0728;
const THETA_DEG: f64 = 50.0;

/// The sizes: the liquid's (inner divisions, radial layers) and the
/// substrate's (inner, radial, layers); the first is mesh 1 and the paper's
/// substrate.
const LIQUID_SIZES: [(usize, usize); 5] = [(10, 5), (14, 7), (18, 9), (23, 11), (29, 14)];
const SOLID_SIZES: [[usize; 3]; 5] = [[18, 9, 3], [27, 13, 4], [36, 18, 6], [45, 23, 8], [57, 28, 10]];

/// The series of the benchmark, in the order they run (`--only` picks by name).
const SERIES: [&str; 5] = ["liquid", "solid", "adhesion-growing", "adhesion-refined", "coupled"];

/// One measured size of one series.
#[derive(Clone, Debug)]
struct Row {
    series: &'static str,
    /// What the size is, e.g. "n=10 m=5" or "n=18 r=9 l=3".
    size: String,
    /// Elements (liquid, solid) or interface points (adhesion, both sides).
    count: usize,
    /// What `count` counts.
    unit: &'static str,
    /// Steps (exchanges) per timed repetition.
    steps: usize,
    /// Best wall time per step (exchange), s.
    wall_s: f64,
    /// Adhesion: pairs of a target point and a partner face within the
    /// cutoff ([`pairs_within`]), both sides; 0 for the other series.
    pairs: usize,
    /// Where the time goes, in words.
    detail: String,
}

impl Row {
    /// A row of a series timed per element-step (no point-face pairs).
    fn per_element(series: &'static str, size: String, elements: usize, steps: usize, wall_s: f64, detail: String) -> Self {
        Row {
            series,
            size,
            count: elements,
            unit: "elements",
            steps,
            wall_s,
            pairs: 0,
            detail,
        }
    }

    /// Wall time per unit of `count` per step, µs.
    fn per_unit_us(&self) -> f64 {
        self.wall_s / self.count as f64 * 1e6
    }
}

/// Least-squares slope of log y against log x: the exponent p of y ~ x^p.
/// NaN for fewer than two distinct x.
pub fn log_log_slope(x: &[f64], y: &[f64]) -> f64 {
    crate::fit::slope(x.iter().zip(y).map(|(a, b)| (a.ln(), b.ln()))).unwrap_or(f64::NAN)
}

/// Best of `reps` timings of `steps` calls of `f`, per call, s.
fn best_per_call(reps: usize, steps: usize, mut f: impl FnMut() -> anyhow::Result<()>) -> anyhow::Result<f64> {
    let mut best = f64::INFINITY;
    for _ in 0..reps {
        let t0 = Instant::now();
        for _ in 0..steps {
            f()?;
        }
        best = best.min(t0.elapsed().as_secs_f64() / steps as f64);
    }
    Ok(best)
}

/// How much work each size gets.
#[derive(Clone, Copy, Debug)]
struct Effort {
    /// Element-steps per timed repetition of a solver.
    element_steps: f64,
    /// Fewest steps per repetition.
    min_steps: usize,
    /// Timed repetitions (the best counts).
    reps: usize,
    /// How many of the sizes run.
    sizes: usize,
}

impl Effort {
    fn new(quick: bool) -> Self {
        if quick {
            Effort {
                element_steps: 4e4,
                min_steps: 2,
                reps: 2,
                sizes: 2,
            }
        } else {
            Effort {
                element_steps: 1.5e6,
                min_steps: 4,
                reps: 3,
                sizes: LIQUID_SIZES.len(),
            }
        }
    }

    fn steps(&self, elements: usize) -> usize {
        ((self.element_steps / elements as f64) as usize).max(self.min_steps)
    }
}

fn liquid(n: usize, m: usize, e: Effort) -> anyhow::Result<Row> {
    let t0 = Instant::now();
    let mut solver = LiquidSolver::new(cube_sphere(DROP_RADIUS_M, n, m), LiquidConfig::water()).context("liquid solver")?;
    let setup = t0.elapsed().as_secs_f64();
    let elements = solver.mesh().n_elements();
    for _ in 0..2 {
        solver.step().context("liquid warm-up step")?;
    }
    solver.reset_phase_times();
    let steps = e.steps(elements);
    let wall = best_per_call(e.reps, steps, || Ok(solver.step()?))?;
    let p = solver.phase_times();
    let total = p.elements_s + p.faces_s + p.gather_s + p.update_s;
    Ok(Row::per_element(
        "liquid",
        format!("n={n} m={m}"),
        elements,
        steps,
        wall,
        format!(
            "kernel {:.0} %, faces {:.0} %, gather+update {:.0} %; mesh and solver built in {setup:.2} s",
            100.0 * p.elements_s / total,
            100.0 * p.faces_s / total,
            100.0 * (p.gather_s + p.update_s) / total
        ),
    ))
}

fn copper(mesh: HexMesh, threads: usize) -> anyhow::Result<ElasticSubstrate> {
    let mut s = ElasticSubstrate::new(mesh, ElasticConfig::new(SvkMaterial::copper(), SurfaceParams::copper())).context("substrate")?;
    s.set_threads(threads);
    Ok(s)
}

fn solid(d: [usize; 3], e: Effort, threads: usize) -> anyhow::Result<Row> {
    let [n, r, l] = d;
    let t0 = Instant::now();
    let mut s = copper(o_grid_cylinder(SUBSTRATE_RADIUS_M, SUBSTRATE_HEIGHT_M, n, r, l), threads)?;
    let setup = t0.elapsed().as_secs_f64();
    // A bump of pressure on the top, as the solid's own step benchmark.
    let t: Vec<Vec3> = s
        .surface_points()
        .iter()
        .map(|p| Vec3::new(0.0, 0.0, -1e8) * (-(p.x.norm_squared()) / 25e-18).exp())
        .collect();
    s.set_point_tractions(&t)?;
    let dt = 0.5 * s.stable_dt().stable_s;
    for _ in 0..2 {
        s.step(dt)?;
    }
    let elements = s.mesh().n_elements();
    let steps = e.steps(elements);
    let wall = best_per_call(e.reps, steps, || Ok(s.step(dt).map(|_| ())?))?;
    Ok(Row::per_element(
        "solid",
        format!("n={n} r={r} l={l}"),
        elements,
        steps,
        wall,
        format!(
            "{} membrane quads; mesh and substrate built in {setup:.2} s",
            s.interface().quads.len()
        ),
    ))
}

/// The drop of radius `radius` at (n, m) with the cap below z = -R/2 pressed
/// flat and set at `gap` above z = 0: its node positions and surface quads.
fn spread_drop(radius: f64, n: usize, m: usize, gap: f64) -> (Vec<Vec3>, Vec<Quad>) {
    let mesh = cube_sphere(radius, n, m);
    let quads = mesh.boundary_quads();
    let flat = -0.5 * radius;
    let x = mesh.nodes.iter().map(|p| Vec3::new(p.x, p.y, p.z.max(flat) - flat + gap)).collect();
    (x, quads)
}

/// Pairs of a target point and a partner face whose bounding sphere (about
/// the mean of its corners) comes within `cutoff` (m) of it: the work of the
/// adhesion quadrature, which integrates every partner face within the
/// cutoff of a point. A uniform grid of face centres, cells of the cutoff
/// plus the largest face radius; counted once, outside the timing.
fn pairs_within(targets: &[Vec3], positions: &[Vec3], faces: &[[u32; 4]], cutoff: f64) -> usize {
    use std::collections::HashMap;
    let spheres: Vec<(Vec3, f64)> = faces
        .iter()
        .map(|f| {
            let c = f.iter().map(|&k| positions[k as usize]).sum::<Vec3>() * 0.25;
            let r = f.iter().map(|&k| (positions[k as usize] - c).norm()).fold(0.0, f64::max);
            (c, r)
        })
        .collect();
    let reach = cutoff + spheres.iter().map(|s| s.1).fold(0.0, f64::max);
    let key = |p: &Vec3| [p.x, p.y, p.z].map(|v| (v / reach).floor() as i64);
    let mut grid: HashMap<[i64; 3], Vec<usize>> = HashMap::new();
    for (i, (c, _)) in spheres.iter().enumerate() {
        grid.entry(key(c)).or_default().push(i);
    }
    let mut count = 0;
    for x in targets {
        let [a, b, c] = key(x);
        for (i, j, k) in (-1..=1).flat_map(|i| (-1..=1).flat_map(move |j| (-1..=1).map(move |k| (i, j, k)))) {
            if let Some(cell) = grid.get(&[a + i, b + j, c + k]) {
                count += cell.iter().filter(|&&f| (x - spheres[f].0).norm() <= cutoff + spheres[f].1).count();
            }
        }
    }
    count
}

/// One exchange of both sides at one size: the drop at (n, m) of radius
/// `drop_r` on the substrate of radius `sub_r` with top divisions (ns, rs).
fn adhesion(series: &'static str, (n, m): (usize, usize), drop_r: f64, [ns, rs]: [usize; 2], sub_r: f64, e: Effort) -> anyhow::Result<Row> {
    let law = LjParams::WATER_COPPER;
    let (x, quads) = spread_drop(drop_r, n, m, equilibrium_gap_truncated(&law));
    // The liquid's interface as the partner sees it: surface nodes only.
    let surface = SurfaceMesh::from_faces(&quads);
    let liquid_x = surface.gather(&x);
    let liquid_faces: Vec<Face> = surface.faces.iter().map(|f| f.map(|i| i as u32)).collect();
    // One layer: only the top takes part in the adhesion.
    let mut sub = Substrate::Elastic(Box::new(copper(o_grid_cylinder(sub_r, SUBSTRATE_HEIGHT_M, ns, rs, 1), 1)?));
    let top_faces = sub.interface_faces();
    let top_x = {
        let el = sub.as_elastic().expect("elastic");
        el.interface().local.gather(el.positions())
    };
    let reaction = wetting_reaction(&law);

    // The liquid side: what its participant evaluates per exchange.
    let mut phase = [f64::INFINITY; 4];
    let mut liquid_targets = Vec::new();
    let mut liquid_side = || -> anyhow::Result<()> {
        let mut t = [0.0; 4];
        let t0 = Instant::now();
        let partner = PreparedPartner::new(
            &law,
            &Partner::Mesh {
                positions: &top_x,
                faces: &top_faces,
            },
        )?;
        t[0] = t0.elapsed().as_secs_f64();
        let t0 = Instant::now();
        let TargetLoads { rule, points, tractions } = partner.target_loads(&x, &quads)?;
        t[1] = t0.elapsed().as_secs_f64();
        let t0 = Instant::now();
        let mut f = vec![Vec3::zeros(); x.len()];
        rule.add_forces(&quads, &points, &tractions, &mut f);
        std::hint::black_box((rule.face_sums(&tractions, &points), f));
        t[2] = t0.elapsed().as_secs_f64();
        let t0 = Instant::now();
        let gaps: Vec<Option<(f64, Vec3)>> = quads
            .iter()
            .map(|q| partner.gap(q.nodes.iter().map(|&k| x[k]).sum::<Vec3>() * 0.25))
            .collect();
        std::hint::black_box(gaps);
        t[3] = t0.elapsed().as_secs_f64();
        for (p, t) in phase.iter_mut().zip(t) {
            *p = p.min(t);
        }
        liquid_targets = points.iter().map(|p| p.x).collect();
        Ok(())
    };
    liquid_side()?;
    let liquid_wall = best_per_call(e.reps, 1, &mut liquid_side)?;

    // The solid side: its whole adhesion against the drop's surface.
    let mut solid_targets = Vec::new();
    let mut solid_side = || -> anyhow::Result<()> {
        let a = sub.adhesion_from_partner(&law, &liquid_x, &liquid_faces, Some(&reaction))?;
        solid_targets = a.points.iter().map(|p| p.x).collect();
        Ok(())
    };
    solid_side()?;
    let solid_wall = best_per_call(e.reps, 1, &mut solid_side)?;
    // Its share of the wetting reaction: the same without it.
    let dry_wall = best_per_call(e.reps, 1, || {
        Ok(sub.adhesion_from_partner(&law, &liquid_x, &liquid_faces, None).map(|_| ())?)
    })?;

    let (liquid_points, solid_points) = (liquid_targets.len(), solid_targets.len());
    if liquid_points == 0 || solid_points == 0 {
        bail!("{series} at n={n}: the drop does not reach the substrate ({liquid_points} liquid and {solid_points} solid points)");
    }
    let pairs = pairs_within(&liquid_targets, &top_x, &top_faces, law.cutoff_m)
        + pairs_within(&solid_targets, &liquid_x, &liquid_faces, law.cutoff_m);
    let phases: f64 = phase.iter().sum();
    let pct = |k: usize| 100.0 * phase[k] / phases;
    Ok(Row {
        series,
        size: format!("drop n={n} m={m} R={:.1} nm, top n={ns} r={rs} R={:.0} nm", drop_r * 1e9, sub_r * 1e9),
        count: liquid_points + solid_points,
        unit: "points",
        steps: 1,
        wall_s: liquid_wall + solid_wall,
        pairs,
        detail: format!(
            "liquid {liquid_points} points {:.2} us/point (prepare {:.0} %, rule and tractions {:.0} %, nodal forces {:.0} %, face gaps {:.0} %); solid {solid_points} points {:.2} us/point (wetting reaction {:.0} %)",
            liquid_wall / liquid_points as f64 * 1e6,
            pct(0),
            pct(1),
            pct(2),
            pct(3),
            solid_wall / solid_points as f64 * 1e6,
            100.0 * (1.0 - dry_wall / solid_wall).max(0.0),
        ),
    })
}

/// The wetting reaction of water on copper at [`THETA_DEG`]; the liquid's
/// wetting tension gamma_w is its excess plus gamma_GL.
fn wetting_reaction(law: &LjParams) -> WettingReaction {
    let switch = WettingSwitch::new(law);
    WettingReaction {
        switch,
        excess_tension_n_per_m: switch.calibrated_tension(GAMMA_GL_N_PER_M, THETA_DEG) - GAMMA_GL_N_PER_M,
        rule: WettedAreaRule::default(),
    }
}

/// One serial-explicit coupled step of the two participants (the liquid
/// advances against the frozen substrate, then the substrate against the
/// new liquid): the paper's drop at (n, m), resting with its lowest point at
/// the equilibrium gap on the paper's substrate at divisions `d`, at the
/// automatic step (the smaller stable step of the two times the default
/// safety factor), each subcycling its own as in a run. Built by hand, not
/// from a scene plan: the substrate starts from its stress-free mesh, not
/// from the static equilibrium a run starts from (that solve takes minutes
/// at 96 000 copper elements), which changes what a step costs by nothing.
fn coupled((n, m): (usize, usize), d: [usize; 3], e: Effort, threads: usize) -> anyhow::Result<Row> {
    let law = LjParams::WATER_COPPER;
    let reaction = wetting_reaction(&law);
    let mut mesh = cube_sphere(DROP_RADIUS_M, n, m);
    let lift = DROP_RADIUS_M + equilibrium_gap_truncated(&law);
    for p in &mut mesh.nodes {
        p.z += lift;
    }
    let mut config = LiquidConfig::water();
    config.capillarity.gamma_w_n_per_m = reaction.excess_tension_n_per_m + GAMMA_GL_N_PER_M;
    let mut liquid = LiquidParticipant::new(LiquidSolver::new(mesh, config).context("liquid solver")?, Some(law));
    let elements = liquid.solver().mesh().n_elements();
    let [ns, rs, ls] = d;
    let sub = Substrate::Elastic(Box::new(copper(
        o_grid_cylinder(SUBSTRATE_RADIUS_M, SUBSTRATE_HEIGHT_M, ns, rs, ls),
        threads,
    )?));
    let mut solid = SolidParticipant::new(sub, Some(law)).with_wetting(Some(reaction));
    liquid.set_threads(threads);
    solid.set_threads(threads);
    // The first step gives the liquid its partner (and its stable step with one).
    let mut times = [0.0; 2];
    coupled_step(&mut liquid, &mut solid, 1e-16, &mut times)?;
    // The automatic coupling step of a scene with the default safety factor.
    let dt = DEFAULT_SAFETY_FACTOR * liquid.stable_dt().min(solid.stable_dt());
    let mut substeps = coupled_step(&mut liquid, &mut solid, dt, &mut times)?;
    times = [0.0; 2];
    let wall = best_per_call(e.reps, 1, || {
        substeps = coupled_step(&mut liquid, &mut solid, dt, &mut times)?;
        Ok(())
    })?;
    let [t_liquid, t_solid] = times;
    let share = 100.0 * t_liquid / (t_liquid + t_solid);
    Ok(Row::per_element(
        "coupled",
        format!("n={n} m={m}, substrate n={ns} r={rs} l={ls}"),
        elements,
        1,
        wall,
        format!(
            "dt {:.1} fs; liquid advance {share:.0} % ({} substeps), solid {:.0} % ({} substeps)",
            dt * 1e15,
            substeps[0],
            100.0 - share,
            substeps[1]
        ),
    ))
}

/// One serial-explicit step; adds each side's wall time to `times` and
/// returns their substeps.
fn coupled_step(liquid: &mut LiquidParticipant, solid: &mut SolidParticipant, dt: f64, times: &mut [f64; 2]) -> anyhow::Result<[u32; 2]> {
    let t0 = Instant::now();
    let a = liquid.advance(dt, solid.state())?.substeps;
    times[0] += t0.elapsed().as_secs_f64();
    let t0 = Instant::now();
    let b = solid.advance(dt, liquid.state())?.substeps;
    times[1] += t0.elapsed().as_secs_f64();
    Ok([a, b])
}

/// Runs `coupler bench --scaling`.
pub fn run(args: &BenchArgs) -> anyhow::Result<()> {
    if args.threads == 0 {
        bail!(crate::probe::UsageError("--threads must be at least 1 (got 0)".into()));
    }
    let wanted: Vec<&'static str> = SERIES
        .into_iter()
        .filter(|s| args.only.as_ref().is_none_or(|o| s.contains(o.as_str())))
        .collect();
    if wanted.is_empty() {
        bail!(crate::probe::UsageError(format!(
            "--only {:?} matches no series of --scaling (valid: {})",
            args.only.as_deref().unwrap_or_default(),
            SERIES.join(", ")
        )));
    }
    std::fs::create_dir_all(&args.out).with_context(|| format!("creating {}", args.out.display()))?;
    let e = Effort::new(args.quick);
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(args.threads)
        .build()
        .context("thread pool")?;
    let started = Instant::now();
    let mut rows: Vec<Row> = Vec::new();
    pool.install(|| -> anyhow::Result<()> {
        for series in &wanted {
            for k in 0..e.sizes {
                let (n, m) = LIQUID_SIZES[k];
                let [ns, rs, _] = SOLID_SIZES[k];
                // The substrate's radius grows with the drop's (10 inner
                // divisions at mesh 1), so its elements keep their size.
                let grow = n as f64 / LIQUID_SIZES[0].0 as f64;
                let row = match *series {
                    "liquid" => liquid(n, m, e)?,
                    "solid" => solid(SOLID_SIZES[k], e, args.threads)?,
                    "adhesion-growing" => adhesion(series, (n, m), DROP_RADIUS_M * grow, [ns, rs], SUBSTRATE_RADIUS_M * grow, e)?,
                    "adhesion-refined" => adhesion(series, (n, m), DROP_RADIUS_M, [ns, rs], SUBSTRATE_RADIUS_M, e)?,
                    _ => coupled((n, m), SOLID_SIZES[k], e, args.threads)?,
                };
                eprintln!(
                    "scaling: {} {} ({} {}): {:.3} ms per step, {:.3} us per {} per step",
                    row.series,
                    row.size,
                    row.count,
                    row.unit,
                    row.wall_s * 1e3,
                    row.per_unit_us(),
                    row.unit.trim_end_matches('s')
                );
                rows.push(row);
            }
        }
        Ok(())
    })?;
    let total = started.elapsed().as_secs_f64();
    let (csv, md) = tables(&rows, args.threads, args.quick, total);
    std::fs::write(args.out.join("scaling.csv"), csv).context("writing scaling.csv")?;
    std::fs::write(args.out.join("scaling.md"), &md).context("writing scaling.md")?;
    println!("{md}");
    println!(
        "bench --scaling: {} rows in {total:.0} s; {}/scaling.csv, scaling.md",
        rows.len(),
        args.out.display()
    );
    Ok(())
}

/// The slopes of a series: against its count, and against its
/// point-face pairs (adhesion; NaN for the others).
#[derive(Clone, Copy, Debug)]
struct Slope {
    series: &'static str,
    count: f64,
    pairs: f64,
}

/// The slope of each series, in order of appearance.
fn slopes(rows: &[Row]) -> Vec<Slope> {
    let mut out: Vec<Slope> = Vec::new();
    for r in rows {
        if out.iter().all(|s| s.series != r.series) {
            let of = |x: &dyn Fn(&Row) -> f64| {
                let (x, y): (Vec<f64>, Vec<f64>) = rows.iter().filter(|q| q.series == r.series).map(|q| (x(q), q.wall_s)).unzip();
                log_log_slope(&x, &y)
            };
            out.push(Slope {
                series: r.series,
                count: of(&|q| q.count as f64),
                pairs: if r.pairs > 0 { of(&|q| q.pairs as f64) } else { f64::NAN },
            });
        }
    }
    out
}

/// A number for the markdown table, "-" where it is not finite.
fn md_num(v: f64, digits: usize) -> String {
    if v.is_finite() {
        format!("{v:.digits$}")
    } else {
        "-".into()
    }
}

/// scaling.csv and scaling.md.
fn tables(rows: &[Row], threads: usize, quick: bool, total_s: f64) -> (String, String) {
    let slopes = slopes(rows);
    let slope_of = |s: &str| slopes.iter().find(|v| v.series == s).copied();
    let mut csv =
        String::from("series,size,count,unit,steps,wall_s_per_step,us_per_unit_step,pairs,ns_per_pair,slope,slope_pairs,detail\n");
    let per_pair_ns = |r: &Row| if r.pairs > 0 { r.wall_s / r.pairs as f64 * 1e9 } else { f64::NAN };
    for r in rows {
        let s = slope_of(r.series).expect("every series has its slope");
        let _ = writeln!(
            csv,
            "{},{},{},{},{},{},{},{},{},{},{},{}",
            r.series,
            cell(&r.size),
            r.count,
            r.unit,
            r.steps,
            num(r.wall_s),
            num(r.per_unit_us()),
            r.pairs,
            num(per_pair_ns(r)),
            num(s.count),
            num(s.pairs),
            cell(&r.detail)
        );
    }
    let mut md = format!(
        "Wall time per step against size ({}, {threads} thread{}, best of the repetitions; {total_s:.0} s in all)\n\n",
        if quick { "quick: the two smallest sizes" } else { "full" },
        if threads == 1 { "" } else { "s" }
    );
    md.push_str(
        "| series | size | count | ms per step | µs per unit-step | ns per point-face pair | detail |\n|---|---|---|---|---|---|---|\n",
    );
    for r in rows {
        let _ = writeln!(
            md,
            "| {} | {} | {} {} | {:.3} | {:.3} | {} | {} |",
            r.series,
            r.size,
            r.count,
            r.unit,
            r.wall_s * 1e3,
            r.per_unit_us(),
            md_num(per_pair_ns(r), 1),
            r.detail
        );
    }
    md.push_str("\n| series | log-log slope of wall per step against count (1: linear) | against point-face pairs |\n|---|---|---|\n");
    for s in &slopes {
        let _ = writeln!(md, "| {} | {} | {} |", s.series, md_num(s.count, 3), md_num(s.pairs, 3));
    }
    (csv, md)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_slope_is_the_exponent_of_a_power_law() {
        let x = [4000.0, 11000.0, 23000.0, 95000.0];
        for p in [1.0, 1.5, 2.0] {
            let y: Vec<f64> = x.iter().map(|v: &f64| 3e-7 * v.powf(p)).collect();
            assert!((log_log_slope(&x, &y) - p).abs() < 1e-12, "{p}");
        }
        assert!(log_log_slope(&[1.0], &[2.0]).is_nan());
    }
}
