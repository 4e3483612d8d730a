//! `coupler bench`: run time against error, and the largest stable step.
//!
//! Every run goes through `coupler run --in-process` ([`crate::run::execute`]):
//! the scene file read by `Plan::from_file_with` with the command-line
//! overrides (`--dt`, `--end-time`, `--scheme`, `--acceleration`,
//! `--record-every`, `--threads`), the same participants, coupling loop and
//! recording. Each scene runs from a copy under `runs/` with `liquid.mesh`
//! set, VTK frames off and `output.every_s` left out (the spreading scene
//! has its own files for meshes 2 and 3).
//!
//! **The sweep** (`coupler bench --out DIR`, `--quick` for the CI subset):
//! each scene, mesh and coupling scheme at the seed's 5 fs and at the
//! automatic estimate times 0.25, 0.5, 1 and 2 (the estimate: the step
//! `time.dt_s = "auto"` takes at the second step, once the liquid has a
//! partner; the stable step of the participants times `time.safety_factor`),
//! each a fixed step. Per run: the stepping loop's wall time and the error:
//! * ellipsoid relaxation: the final radius of the drop's volume against the
//!   compressible Young–Laplace radius of the same mass
//!   (`liquid_solver::build::compressible_laplace_radius`), relative;
//! * oscillating drop: the period fitted to the axial deformation
//!   (`liquid_solver::analysis`) against Rayleigh's, relative; the decay
//!   against the viscous normal mode in the detail column;
//! * equilibrium on a plate and spreading: the largest relative difference
//!   of the contact-radius curve from the finest serial-explicit run of the
//!   same mesh (5 fs where the sweep has it, else the smallest step of its
//!   list, see `sweep`), interpolated at this run's recorded times, from
//!   0.5 ps on (the drop touches there). The radius jumps when a ring of
//!   faces joins the contact line; a time within one recorded step of such a
//!   jump of the reference curve is left out (counted in the detail column), since there the
//!   two curves differ by when within the step the ring joined.
//!
//! Writes `bench.csv`, `bench.md` and `work-precision.png` (error against
//! wall time, log-log). A run a step guard stops is a row with status
//! `unstable` and the guard's message; no row carries a NaN.
//!
//! **The stability table** (`coupler bench --stability --out DIR`): for each
//! scene on mesh 1 and for serial-explicit and serial-implicit (Aitken), the
//! largest fixed coupling step that runs a short run without a guard
//! stopping it, by bisection, against the automatic estimate. Both solvers
//! subcycle their own stable step within a longer coupling step
//! (`interface::guard::substeps`), so for the free drops the coupling step
//! has no limit; their table adds `liquid-solver run` (the free drops' own
//! path, `liquid_solver::run::run`, which steps at the given step), the
//! test of the liquid's estimate. Writes `stability.csv` and `stability.md`.
//!
//! **The substrate study** (`coupler bench --substrates --out DIR`): the
//! spreading drop on substrates from copper down to a soft solid and on
//! damped copper, the wetting ridge against the linear-elastic estimate
//! ([`substrates`]). Writes `substrates.csv`, `substrates.md` and `ridge.png`.
//!
//! **The mesh comparison and the angles** (`coupler bench --meshes` and
//! `--angles`): the spreading drop on meshes 1 to 3, its curves against
//! mesh 3's, and at target angles 50, 90 and 120 degrees, when the curves
//! separate ([`curves`]).
//!
//! **The scaling table** (`coupler bench --scaling --out DIR`): wall time per
//! step against mesh size for each solver alone and for the adhesion per
//! interface point, with the log-log slopes ([`scaling`]). Writes
//! `scaling.csv` and `scaling.md`.

mod curves;
mod scaling;
mod substrates;

use crate::plot::{self, Series};
use crate::run::{execute, RunArgs};
use anyhow::{bail, Context};
use interface::participant::ParticipantError;
use interface::scene::{Bodies, Plan, TimeStep};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// Arguments of `coupler bench`.
#[derive(clap::Args, Debug, Clone)]
pub struct BenchArgs {
    /// Output directory: bench.csv, bench.md, work-precision.png (or
    /// stability.csv, stability.md) and every run's own output under runs/.
    #[arg(long, default_value = "out/bench")]
    pub out: PathBuf,
    /// The CI subset: mesh 1, two to four steps per scene, short end times
    /// (about 25 s on two cores); with `--scaling`, the two smallest
    /// sizes with less work each (about 10 s).
    #[arg(long)]
    pub quick: bool,
    /// The stability table (largest stable step by bisection) instead of the sweep.
    #[arg(long, conflicts_with = "scaling")]
    pub stability: bool,
    /// Wall time per step against mesh size (scaling.csv, scaling.md)
    /// instead of the sweep: each solver alone and the adhesion, with
    /// their log-log slopes. `--quick`: the two smallest sizes.
    #[arg(long)]
    pub scaling: bool,
    /// The spreading drop on substrates from copper down to a soft solid
    /// and on damped copper (substrates.csv, substrates.md, ridge.png)
    /// instead of the sweep: the wetting ridge against the linear-elastic
    /// estimate and the contact-radius curve against copper's.
    /// `--quick`: copper and the softest solid to 3 ps.
    #[arg(long, conflicts_with_all = ["scaling", "stability"])]
    pub substrates: bool,
    /// The spreading drop on meshes 1, 2 and 3 to 20 ps, every step
    /// recorded (meshes.csv, meshes.md, meshes-radius.png, meshes-tilt.png)
    /// instead of the sweep: the curves' differences from mesh 3.
    /// `--quick`: meshes 1 and 2 to 3 ps.
    #[arg(long, conflicts_with_all = ["scaling", "stability", "substrates"])]
    pub meshes: bool,
    /// The spreading drop at target angles 50, 90 and 120 degrees to 30
    /// ps, every step recorded (angles.csv, angles.md and three plots)
    /// instead of the sweep: when the curves separate.
    /// `--quick`: 50 and 120 degrees to 2 ps.
    #[arg(long, conflicts_with_all = ["scaling", "stability", "substrates", "meshes"])]
    pub angles: bool,
    /// With `--angles`: the 1 ns scene (`droplet-spreading-1ns.toml`:
    /// rezoned, relayed, adhesion held) at the three angles to 1 ns, the
    /// three runs at once, every 10th step recorded, a VTK frame every
    /// 50 ps (angles-1ns.csv, angles-1ns.md and four plots; about 45
    /// minutes on two cores at `--threads 1`). `--quick`: 50 and 120
    /// degrees to 2 ps.
    #[arg(long, requires = "angles")]
    pub long: bool,
    /// Directory holding the scene files.
    #[arg(long, default_value = "scenes")]
    pub scenes: PathBuf,
    /// Solver threads of every run (1: the least noise on a shared machine).
    #[arg(long, default_value_t = 1)]
    pub threads: usize,
    /// Only the scenes whose name contains this (e.g. "spreading"); with
    /// `--scaling`, the series (liquid, solid, adhesion-growing, adhesion-refined).
    #[arg(long)]
    pub only: Option<String>,
}

/// The seed's time step, s.
pub const SEED_DT_S: f64 = 5.0e-15;

/// Contact-radius curves are compared from this time on, s (the drops
/// start 0.25 nm above the substrate and touch before it).
pub const COMPARE_FROM_S: f64 = 5.0e-13;

/// The benchmarked scenes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Kind {
    Ellipsoid,
    Oscillating,
    Equilibrium,
    Spreading,
}

impl Kind {
    const ALL: [Kind; 4] = [Kind::Ellipsoid, Kind::Oscillating, Kind::Equilibrium, Kind::Spreading];

    /// The scene's name (of mesh 1).
    fn name(self) -> &'static str {
        match self {
            Kind::Ellipsoid => "ellipsoid-relaxation",
            Kind::Oscillating => "oscillating-drop",
            Kind::Equilibrium => "equilibrium-50",
            Kind::Spreading => "droplet-spreading",
        }
    }

    /// Whether the error is against the finest run (else against an analytic value).
    fn against_reference(self) -> bool {
        matches!(self, Kind::Equilibrium | Kind::Spreading)
    }

    /// What the error column measures.
    fn measure(self) -> &'static str {
        match self {
            Kind::Ellipsoid => "final radius vs compressible Young-Laplace",
            Kind::Oscillating => "l=2 period vs Rayleigh",
            Kind::Equilibrium | Kind::Spreading => "contact radius vs the finest run (max rel., t >= 0.5 ps)",
        }
    }

    /// Simulated time of a sweep run, s.
    fn end_time_s(self, quick: bool) -> f64 {
        match (self, quick) {
            (Kind::Ellipsoid, true) => 2.0e-11,
            (Kind::Ellipsoid, false) => 2.0e-11,
            // Over two periods of 112.6 ps: the fit needs three zero crossings.
            (Kind::Oscillating, _) => 2.5e-10,
            (Kind::Equilibrium, true) => 1.5e-12,
            (Kind::Equilibrium, false) => 2.0e-12,
            (Kind::Spreading, true) => 1.2e-12,
            (Kind::Spreading, false) => 2.0e-12,
        }
    }

    /// Interval of the recorded observables, s, for a run of a scene whose
    /// automatic estimate is `estimate` (s). Contact curves: the reference
    /// every 10 fs, so that interpolating it costs under 1e-4 (at 60 fs
    /// that alone was about 7e-4), the others every two estimates, so that
    /// their recorded times coincide. The observables integrate the
    /// adhesion again, so recording costs a run time too.
    fn record_interval_s(self, reference: bool, estimate: f64) -> f64 {
        match (self, reference) {
            (Kind::Ellipsoid | Kind::Oscillating, _) => 1.0e-12,
            (Kind::Equilibrium | Kind::Spreading, true) => 1.0e-14,
            (Kind::Equilibrium | Kind::Spreading, false) => 2.0 * estimate,
        }
    }

    /// Simulated time of a stability run, s (at least [`STABILITY_MIN_STEPS`] steps).
    fn stability_time_s(self) -> f64 {
        match self {
            Kind::Ellipsoid | Kind::Oscillating => 5.0e-12,
            Kind::Equilibrium | Kind::Spreading => 2.0e-12,
        }
    }
}

/// Fewest coupling steps of a stability run.
const STABILITY_MIN_STEPS: f64 = 40.0;

/// The coupling schemes benchmarked.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Scheme {
    SerialExplicit,
    SerialImplicit,
    ParallelImplicit,
    /// Not a coupling: `liquid-solver run`, the free drops' own path, which
    /// steps at the given step without subcycling (stability table only).
    StandaloneLiquid,
}

impl Scheme {
    fn label(self) -> &'static str {
        match self {
            Scheme::StandaloneLiquid => "liquid-solver run (standalone)",
            Scheme::SerialExplicit => "serial-explicit",
            Scheme::SerialImplicit => "serial-implicit/aitken",
            Scheme::ParallelImplicit => "parallel-implicit/aitken",
        }
    }

    /// (`--scheme`, `--acceleration`).
    fn flags(self) -> (&'static str, &'static str) {
        match self {
            Scheme::SerialExplicit => ("serial-explicit", "none"),
            Scheme::SerialImplicit => ("serial-implicit", "aitken"),
            Scheme::ParallelImplicit => ("parallel-implicit", "aitken"),
            Scheme::StandaloneLiquid => ("standalone", "none"),
        }
    }
}

/// A time step of the sweep.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Dt {
    /// The seed's 5 fs.
    Seed,
    /// The automatic estimate times this.
    Auto(f64),
}

impl Dt {
    fn label(self) -> String {
        match self {
            Dt::Seed => "5 fs".into(),
            Dt::Auto(k) => format!("auto x {k}"),
        }
    }
}

/// One run of the sweep.
#[derive(Clone, Copy, Debug)]
struct Setting {
    kind: Kind,
    mesh: u8,
    scheme: Scheme,
    dt: Dt,
}

/// The runs of the sweep; of each scene and mesh the finest serial-explicit
/// run first (the 5 fs run; in the quick sweep of the spreading scene the
/// estimate times 0.5), the reference of the runs compared with the finest.
fn sweep(quick: bool) -> Vec<Setting> {
    let mut v = Vec::new();
    let mut add = |kind, meshes: &[u8], scheme, dts: &[Dt]| {
        for &mesh in meshes {
            for &dt in dts {
                v.push(Setting { kind, mesh, scheme, dt });
            }
        }
    };
    use Dt::{Auto, Seed};
    use Scheme::*;
    let all = [Seed, Auto(0.25), Auto(0.5), Auto(1.0), Auto(2.0)];
    if quick {
        add(Kind::Ellipsoid, &[1], SerialExplicit, &[Auto(1.0), Auto(2.0)]);
        add(Kind::Oscillating, &[1], SerialExplicit, &[Auto(2.0)]);
        add(Kind::Equilibrium, &[1], SerialExplicit, &[Seed, Auto(0.5), Auto(1.0), Auto(2.0)]);
        add(Kind::Equilibrium, &[1], SerialImplicit, &[Auto(1.0)]);
        // The spreading scene's 5 fs run alone would take a minute: the
        // finest run here is the estimate times 0.5.
        add(Kind::Spreading, &[1], SerialExplicit, &[Auto(0.5), Auto(1.0), Auto(2.0)]);
        return v;
    }
    // Sized to about 20 minutes on two shared cores. Free drops: no
    // substrate, so the scheme changes nothing; their finer meshes at the
    // larger steps only (mesh 3 would take hours; the liquid's validation
    // tests hold its figures). Wetting scenes: the 5 fs run is the reference
    // on meshes 1 and 2 of the plate and mesh 1 of the copper; on the
    // finer ones the finest run of the list is (module docs).
    add(Kind::Ellipsoid, &[1], SerialExplicit, &all);
    add(Kind::Ellipsoid, &[2], SerialExplicit, &[Auto(2.0)]);
    add(Kind::Oscillating, &[1], SerialExplicit, &[Auto(0.5), Auto(1.0), Auto(2.0)]);
    add(Kind::Oscillating, &[2], SerialExplicit, &[Auto(2.0)]);
    add(Kind::Equilibrium, &[1], SerialExplicit, &all);
    add(Kind::Equilibrium, &[1], SerialImplicit, &[Auto(0.5), Auto(1.0), Auto(2.0)]);
    add(Kind::Equilibrium, &[1], ParallelImplicit, &[Auto(1.0), Auto(2.0)]);
    add(Kind::Equilibrium, &[2], SerialExplicit, &[Seed, Auto(0.5), Auto(1.0), Auto(2.0)]);
    add(Kind::Equilibrium, &[3], SerialExplicit, &[Auto(1.0), Auto(2.0)]);
    add(Kind::Spreading, &[1], SerialExplicit, &all);
    add(Kind::Spreading, &[1], SerialImplicit, &[Auto(0.5), Auto(1.0), Auto(2.0)]);
    add(Kind::Spreading, &[1], ParallelImplicit, &[Auto(1.0), Auto(2.0)]);
    add(Kind::Spreading, &[2], SerialExplicit, &[Auto(1.0), Auto(2.0)]);
    v
}

/// How a run ended.
#[derive(Clone, Debug)]
enum Outcome {
    /// Finished: the recorded observables and the summary.
    Done(RunData),
    /// A step guard stopped it (the guard's message).
    Unstable(String),
    /// Anything else went wrong (the message).
    Failed(String),
}

/// What a finished run gives the analysis.
#[derive(Clone, Debug)]
struct RunData {
    steps: u64,
    iterations: u64,
    wall_s: f64,
    /// `observables.csv`: header and rows.
    header: Vec<String>,
    rows: Vec<Vec<f64>>,
}

impl RunData {
    fn column(&self, name: &str) -> anyhow::Result<Vec<f64>> {
        let k = self
            .header
            .iter()
            .position(|h| h == name)
            .with_context(|| format!("observables.csv has no column {name}"))?;
        Ok(self.rows.iter().map(|r| r[k]).collect())
    }
}

/// Runs scenes through `coupler run --in-process`.
struct Runner {
    args: BenchArgs,
    runs: PathBuf,
}

impl Runner {
    /// The scene file of `kind` on `mesh`: a copy of the scene under
    /// `runs/` with `liquid.mesh` changed (the spreading scene has its own
    /// files for meshes 2 and 3), VTK frames off and `output.every_s` left
    /// out (a frame interval must not exceed the shorter end time).
    fn scene(&self, kind: Kind, mesh: u8) -> anyhow::Result<PathBuf> {
        let dir = &self.args.scenes;
        let (src, from) = match (kind, mesh) {
            (Kind::Spreading, 2 | 3) => (dir.join(format!("spreading-mesh{mesh}.toml")), format!("mesh = \"mesh{mesh}\"")),
            _ => (dir.join(format!("{}.toml", kind.name())), "mesh = \"mesh1\"".to_string()),
        };
        let text = std::fs::read_to_string(&src).with_context(|| format!("reading {}", src.display()))?;
        if !text.contains(&from) {
            bail!("{}: expected `{from}` in [liquid]", src.display());
        }
        let text: String = text
            .replace(&from, &format!("mesh = \"mesh{mesh}\""))
            .replace("vtk = true", "vtk = false")
            .lines()
            .filter(|l| !l.trim_start().starts_with("every_s"))
            .map(|l| format!("{l}\n"))
            .collect();
        let path = self.runs.join(format!("{}-mesh{mesh}.toml", kind.name()));
        std::fs::write(&path, text).with_context(|| format!("writing {}", path.display()))?;
        Ok(path)
    }

    /// One run of `scene` at `dt` until `end_s` (or `max_steps`), output in `runs/<tag>`.
    fn run(&self, scene: &Path, tag: &str, scheme: Scheme, dt: TimeStep, end_s: f64, record_every: u64, max_steps: Option<u64>) -> Outcome {
        let out = self.runs.join(tag);
        let _ = std::fs::remove_dir_all(&out);
        if scheme == Scheme::StandaloneLiquid {
            return self.run_standalone(scene, &out, dt, end_s);
        }
        let (scheme, acceleration) = scheme.flags();
        let args = RunArgs {
            scene: scene.to_path_buf(),
            out: Some(out.clone()),
            end_time: Some(end_s),
            dt: Some(dt),
            in_process: true,
            threads: Some(self.args.threads),
            scheme: Some(scheme.into()),
            acceleration: Some(acceleration.into()),
            record_every: Some(record_every.max(1)),
            max_steps,
            quiet: true,
            ..Default::default()
        };
        match execute(&args) {
            Ok(s) => match read_csv(&out.join("observables.csv")) {
                Ok((header, rows)) => Outcome::Done(RunData {
                    steps: s.steps,
                    iterations: s.iterations,
                    wall_s: s.wall_s,
                    header,
                    rows,
                }),
                Err(e) => Outcome::Failed(format!("{e:#}")),
            },
            Err(e) => match unstable_message(&e) {
                Some(m) => Outcome::Unstable(m),
                None => Outcome::Failed(format!("{e:#}")),
            },
        }
    }

    /// A free drop through `liquid-solver run` (`liquid_solver::run::run`),
    /// the same plan building, without VTK frames.
    fn run_standalone(&self, scene: &Path, out: &Path, dt: TimeStep, end_s: f64) -> Outcome {
        let overrides = interface::scene::Overrides {
            end_time_s: Some(end_s),
            dt_s: Some(dt),
            ..Default::default()
        };
        let mut plan = match Plan::from_file_with(scene, &overrides) {
            Ok(p) => p,
            Err(e) => return Outcome::Failed(e.to_string()),
        };
        plan.output.vtk = false;
        let opts = liquid_solver::run::RunOptions {
            out_dir: out.to_path_buf(),
            progress: false,
        };
        match liquid_solver::run::run(&plan, &opts) {
            Ok(r) => Outcome::Done(RunData {
                steps: r.summary["steps"].as_u64().unwrap_or(0),
                iterations: r.summary["steps"].as_u64().unwrap_or(0),
                wall_s: r.summary["wall_time_s"].as_f64().unwrap_or(0.0),
                header: Vec::new(),
                rows: Vec::new(),
            }),
            Err(e @ liquid_solver::LiquidError::Unstable(_)) => Outcome::Unstable(e.to_string()),
            Err(e) => Outcome::Failed(e.to_string()),
        }
    }

    /// The automatic estimate of `kind` on `mesh`: the step `dt_s = "auto"`
    /// takes at the second step (the first is taken before the liquid has a
    /// partner, at its viscous bound), s.
    fn estimate(&self, kind: Kind, mesh: u8) -> anyhow::Result<f64> {
        let scene = self.scene(kind, mesh)?;
        let tag = format!("{}-mesh{mesh}-estimate", kind.name());
        match self.run(&scene, &tag, Scheme::SerialExplicit, TimeStep::Auto, 1.0, 1, Some(2)) {
            Outcome::Done(_) => {}
            Outcome::Unstable(m) | Outcome::Failed(m) => bail!("{}: the automatic step's first steps failed: {m}", scene.display()),
        }
        let (header, rows) = read_csv(&self.runs.join(&tag).join("steps.csv"))?;
        let k = header.iter().position(|h| h == "dt_s").context("steps.csv has no dt_s")?;
        let dt = rows.last().map(|r| r[k]).unwrap_or(f64::NAN);
        if !(dt.is_finite() && dt > 0.0) {
            bail!("{}: no automatic step ({dt:e} s)", scene.display());
        }
        Ok(dt)
    }
}

/// `text` (a scene) with the keys of its `[table]` set to `values` (each
/// key's line replaced; a key the table lacks is added at its end): the
/// studies' variants of one scene.
fn with_table_keys(text: &str, table: &str, values: &[(&str, f64)]) -> anyhow::Result<String> {
    let header = format!("[{table}]");
    let start = text.find(&header).with_context(|| format!("the scene has no {header} table"))?;
    let end = text[start + 1..].find("\n[").map_or(text.len(), |i| start + 2 + i);
    let mut lines: Vec<String> = text[start..end].lines().map(str::to_string).collect();
    for (key, value) in values {
        let line = format!("{key} = {value:e}");
        match lines.iter_mut().find(|l| l.split('=').next().is_some_and(|k| k.trim() == *key)) {
            Some(l) => *l = line,
            None => lines.push(line),
        }
    }
    Ok(format!("{}{}\n{}", &text[..start], lines.join("\n"), &text[end..]))
}

/// The guard's message when `e` is a step guard stopping the run.
fn unstable_message(e: &anyhow::Error) -> Option<String> {
    e.chain().find_map(|c| match c.downcast_ref() {
        Some(transport::LinkError::Participant {
            error: ParticipantError::Unstable(m),
            ..
        }) => Some(m.clone()),
        _ => None,
    })
}

/// A numeric CSV file (the run's `observables.csv`, `steps.csv`): header and rows.
fn read_csv(path: &Path) -> anyhow::Result<(Vec<String>, Vec<Vec<f64>>)> {
    let text = std::fs::read_to_string(path).with_context(|| format!("reading {}", path.display()))?;
    let mut lines = text.lines();
    let header: Vec<String> = lines.next().unwrap_or_default().split(',').map(str::to_string).collect();
    let rows = lines
        .filter(|l| !l.is_empty())
        .map(|l| {
            l.split(',')
                .map(|c| match c {
                    "true" => Ok(1.0),
                    "false" => Ok(0.0),
                    c => c.parse::<f64>(),
                })
                .collect::<Result<Vec<f64>, _>>()
                .with_context(|| format!("{}: a row that is not numbers: {l}", path.display()))
        })
        .collect::<anyhow::Result<_>>()?;
    Ok((header, rows))
}

/// A row of the sweep's table.
#[derive(Clone, Debug)]
struct Row {
    setting: Setting,
    dt_s: f64,
    estimate_s: f64,
    /// ok, unstable, failed, no-figure.
    status: &'static str,
    steps: u64,
    iterations: u64,
    wall_s: f64,
    /// Finite where status is ok.
    error: f64,
    detail: String,
}

/// (time, contact radius) of a wetting run.
fn contact_curve(d: &RunData) -> anyhow::Result<Vec<[f64; 2]>> {
    let t = d.column("time_s")?;
    let r = d.column("liquid.contact_radius_m")?;
    Ok(t.into_iter().zip(r).map(|(t, r)| [t, r]).collect())
}

/// `curve` linearly interpolated at `t` (clamped to its ends).
fn interpolate(curve: &[[f64; 2]], t: f64) -> f64 {
    let i = curve.partition_point(|s| s[0] < t).clamp(1, curve.len() - 1);
    let (a, b) = (curve[i - 1], curve[i]);
    a[1] + (b[1] - a[1]) * (t - a[0]) / (b[0] - a[0])
}

/// The largest relative difference of `run`'s contact radius from the
/// reference curve at `run`'s times from [`COMPARE_FROM_S`] on, leaving out
/// times within `window` of a jump of the reference (module docs):
/// (difference, times compared, times left out).
pub fn contact_radius_difference(run: &[[f64; 2]], reference: &[[f64; 2]], window: f64) -> (f64, usize, usize) {
    let end = reference.last().map_or(0.0, |s| s[0]);
    let jumps = |t: f64| {
        let (lo, hi) = reference
            .iter()
            .filter(|s| (s[0] - t).abs() <= window)
            .fold((f64::INFINITY, 0.0f64), |(l, h), s| (l.min(s[1]), h.max(s[1])));
        hi > 1.05 * lo
    };
    let (mut worst, mut n, mut skipped) = (0.0f64, 0, 0);
    if reference.len() < 2 {
        return (f64::NAN, 0, 0);
    }
    for s in run.iter().filter(|s| s[0] >= COMPARE_FROM_S && s[0] <= end * (1.0 + 1e-9)) {
        if jumps(s[0]) {
            skipped += 1;
            continue;
        }
        let r = interpolate(reference, s[0]);
        worst = worst.max(((s[1] - r) / r).abs());
        n += 1;
    }
    (if n > 0 { worst } else { f64::NAN }, n, skipped)
}

/// The error of a finished run (module docs) and its detail text.
/// `spacing`: the time between the run's recorded steps, s.
fn figure(setting: &Setting, plan: &Plan, d: &RunData, reference: Option<&RunData>, spacing: f64) -> anyhow::Result<(f64, String)> {
    let liquid = plan.liquid().context("the scene has no liquid")?;
    let volume = d.column("liquid.volume_m3")?;
    let (v0, v1) = (volume[0], *volume.last().unwrap_or(&f64::NAN));
    let radius = (3.0 * v1 / (4.0 * std::f64::consts::PI)).cbrt();
    match setting.kind {
        Kind::Ellipsoid => {
            let nominal = liquid.body.nominal_volume_m3().context("the ellipsoid has no nominal volume")?;
            let r0 = (3.0 * nominal / (4.0 * std::f64::consts::PI)).cbrt();
            let target = liquid_solver::build::compressible_laplace_radius(r0, liquid.gamma_gl_n_per_m, liquid.material.bulk_modulus_pa);
            let e = radius / target - 1.0;
            Ok((
                e.abs(),
                format!("R = {:.6} nm against {:.6} nm ({e:+.3e})", radius * 1e9, target * 1e9),
            ))
        }
        Kind::Oscillating => {
            let t = d.column("time_s")?;
            let s = d.column("liquid.axial_deformation_m")?;
            let fit = liquid_solver::analysis::fit_damped_oscillation(&t, &s)
                .context("no oscillation fit (fewer than three zero crossings of the deformation)")?;
            // Mass is conserved: rho = rho_0 V_0 / V.
            let rho = liquid.material.density_kg_per_m3 * v0 / v1;
            let reference =
                liquid_solver::analysis::OscillationReference::new(liquid.gamma_gl_n_per_m, liquid.material.viscosity_pa_s, rho, radius);
            let pe = reference.period_error(&fit);
            let de = reference.decay_error_vs_normal_mode(&fit).unwrap_or(f64::NAN);
            Ok((
                pe.abs(),
                format!(
                    "period {:.4} ps ({:+.3} % vs Rayleigh), decay {:+.2} % vs the viscous normal mode",
                    fit.period_s() * 1e12,
                    100.0 * pe,
                    100.0 * de
                ),
            ))
        }
        Kind::Equilibrium | Kind::Spreading => {
            let reference = reference.context("the finest run (the reference) did not finish")?;
            let run = contact_curve(d)?;
            let (e, n, skipped) = contact_radius_difference(&run, &contact_curve(reference)?, spacing);
            if !e.is_finite() {
                bail!("no recorded time from 0.5 ps on to compare");
            }
            let angle = d.column("liquid.contact_angle_deg")?;
            let target = match &plan.bodies {
                Bodies::Wetting {
                    wetting: interface::scene::Wetting::TargetAngle { degrees },
                    ..
                } => format!(" (target {degrees} deg)"),
                _ => String::new(),
            };
            Ok((
                e,
                format!(
                    "{n} times compared, {skipped} next to a jump left out; final contact angle {:.2} deg{target}",
                    angle.last().unwrap_or(&f64::NAN)
                ),
            ))
        }
    }
}

/// Runs `coupler bench`.
pub fn run(args: &BenchArgs) -> anyhow::Result<()> {
    crate::run::init_logging();
    if args.scaling {
        return scaling::run(args);
    }
    let runs = args.out.join("runs");
    std::fs::create_dir_all(&runs).with_context(|| format!("creating {}", runs.display()))?;
    let runner = Runner { args: args.clone(), runs };
    let wanted = |k: Kind| args.only.as_ref().is_none_or(|o| k.name().contains(o.as_str()));
    if args.stability {
        return stability(&runner, &wanted);
    }
    if args.substrates {
        return substrates::run(&runner, args);
    }
    if args.meshes {
        return curves::meshes(&runner, args);
    }
    if args.angles {
        return curves::angles(&runner, args);
    }
    let settings: Vec<Setting> = sweep(args.quick).into_iter().filter(|s| wanted(s.kind)).collect();
    let started = std::time::Instant::now();
    let mut estimates: Vec<((Kind, u8), f64)> = Vec::new();
    let mut references: Vec<((Kind, u8), RunData)> = Vec::new();
    let mut tried: Vec<(Kind, u8)> = Vec::new();
    let mut rows = Vec::new();
    for s in &settings {
        let key = (s.kind, s.mesh);
        let estimate = match estimates.iter().find(|(k, _)| *k == key) {
            Some((_, e)) => *e,
            None => {
                let e = runner.estimate(s.kind, s.mesh)?;
                estimates.push((key, e));
                e
            }
        };
        let dt = match s.dt {
            Dt::Seed => SEED_DT_S,
            Dt::Auto(k) => k * estimate,
        };
        let scene = runner.scene(s.kind, s.mesh)?;
        let plan = Plan::from_file(&scene)?;
        let end = s.kind.end_time_s(args.quick);
        // The first serial-explicit run of a scene and mesh is its finest (see `sweep`).
        let is_reference = s.kind.against_reference() && s.scheme == Scheme::SerialExplicit && !tried.contains(&key);
        if is_reference {
            tried.push(key);
        }
        let every = (s.kind.record_interval_s(is_reference, estimate) / dt).round().max(1.0) as u64;
        let tag = format!(
            "{}-mesh{}-{}-{}",
            s.kind.name(),
            s.mesh,
            s.scheme.flags().0,
            s.dt.label().replace(' ', "")
        );
        eprintln!("bench: {tag}: dt {dt:.4e} s to {end:.3e} s");
        let outcome = runner.run(&scene, &tag, s.scheme, TimeStep::Fixed(dt), end, every, None);
        let mut row = Row {
            setting: *s,
            dt_s: dt,
            estimate_s: estimate,
            status: "ok",
            steps: 0,
            iterations: 0,
            wall_s: 0.0,
            error: f64::NAN,
            detail: String::new(),
        };
        match outcome {
            Outcome::Done(d) => {
                row.steps = d.steps;
                row.iterations = d.iterations;
                row.wall_s = d.wall_s;
                let reference = references.iter().find(|(k, _)| *k == key).map(|(_, d)| d);
                match figure(s, &plan, &d, if is_reference { Some(&d) } else { reference }, every as f64 * dt) {
                    Ok((e, detail)) if e.is_finite() => {
                        row.error = e;
                        row.detail = if is_reference { format!("the reference; {detail}") } else { detail };
                    }
                    Ok((e, detail)) => {
                        row.status = "no-figure";
                        row.detail = format!("non-finite error ({e}); {detail}");
                    }
                    Err(e) => {
                        row.status = "no-figure";
                        row.detail = format!("{e:#}");
                    }
                }
                if is_reference {
                    references.push((key, d));
                }
            }
            Outcome::Unstable(m) => {
                row.status = "unstable";
                row.detail = m;
            }
            Outcome::Failed(m) => {
                row.status = "failed";
                row.detail = m;
            }
        }
        eprintln!(
            "bench: {tag}: {} in {:.2} s, error {:.3e} {}",
            row.status, row.wall_s, row.error, row.detail
        );
        rows.push(row);
        // After every run, so that a sweep cut short leaves its table so far.
        write_sweep(&args.out, &rows, args.quick, started.elapsed().as_secs_f64())?;
    }
    println!(
        "bench: {} runs in {:.0} s; {}/bench.csv, bench.md, work-precision.png",
        rows.len(),
        started.elapsed().as_secs_f64(),
        args.out.display()
    );
    Ok(())
}

/// CSV cell: quoted where it holds a comma or a quote.
fn cell(s: &str) -> String {
    if s.contains([',', '"', '\n']) {
        format!("\"{}\"", s.replace('"', "\"\"").replace('\n', " "))
    } else {
        s.to_string()
    }
}

/// A number for the CSV: empty where it is not finite.
fn num(v: f64) -> String {
    if v.is_finite() {
        format!("{v:e}")
    } else {
        String::new()
    }
}

/// A line of the work-precision plot: scene, mesh, scheme.
type LineKey = (Kind, u8, Scheme);
/// A line's label, colour, wall times (s) and errors.
type Line = (String, [u8; 3], Vec<f64>, Vec<f64>);

/// Writes bench.csv, bench.md and work-precision.png.
fn write_sweep(out: &Path, rows: &[Row], quick: bool, total_s: f64) -> anyhow::Result<()> {
    let mut csv = String::from("scene,mesh,scheme,dt,dt_s,estimate_s,end_time_s,status,steps,iterations,wall_s,error,measure,detail\n");
    for r in rows {
        let s = &r.setting;
        let error = if r.status == "ok" { num(r.error) } else { String::new() };
        let _ = writeln!(
            csv,
            "{},{},{},{},{:e},{:e},{:e},{},{},{},{:e},{},{},{}",
            s.kind.name(),
            s.mesh,
            s.scheme.label(),
            s.dt.label(),
            r.dt_s,
            r.estimate_s,
            s.kind.end_time_s(quick),
            r.status,
            r.steps,
            r.iterations,
            r.wall_s,
            error,
            cell(s.kind.measure()),
            cell(&r.detail)
        );
    }
    std::fs::write(out.join("bench.csv"), csv).context("writing bench.csv")?;

    let mut md = format!(
        "Work against precision ({} sweep, {} runs, {:.0} s in all). Wall time: the coupling loop of `coupler run --in-process`. End times: {}.\n\n",
        if quick { "quick" } else { "full" },
        rows.len(),
        total_s,
        Kind::ALL
            .iter()
            .map(|k| format!("{} {:.3} ps", k.name(), k.end_time_s(quick) * 1e12))
            .collect::<Vec<_>>()
            .join(", ")
    );
    md.push_str("| scene | mesh | scheme | dt | dt (fs) | steps | iterations | wall (s) | error | measure | detail |\n");
    md.push_str("|---|---|---|---|---|---|---|---|---|---|---|\n");
    for r in rows {
        let s = &r.setting;
        let error = match r.status {
            "ok" => format!("{:.3e}", r.error),
            other => other.to_string(),
        };
        let _ = writeln!(
            md,
            "| {} | {} | {} | {} | {:.2} | {} | {} | {:.2} | {} | {} | {} |",
            s.kind.name(),
            s.mesh,
            s.scheme.label(),
            s.dt.label(),
            r.dt_s * 1e15,
            r.steps,
            r.iterations,
            r.wall_s,
            error,
            s.kind.measure(),
            r.detail.replace('|', "/")
        );
    }
    std::fs::write(out.join("bench.md"), md).context("writing bench.md")?;

    // One line per scene, mesh and scheme, through its steps in order of wall time.
    const COLOURS: [[u8; 3]; 4] = [[31, 119, 180], [214, 39, 40], [44, 160, 44], [148, 103, 189]];
    let mut groups: Vec<(LineKey, Vec<(f64, f64)>)> = Vec::new();
    for r in rows.iter().filter(|r| r.status == "ok" && r.error > 0.0 && r.wall_s > 0.0) {
        let key = (r.setting.kind, r.setting.mesh, r.setting.scheme);
        match groups.iter_mut().find(|(k, _)| *k == key) {
            Some((_, v)) => v.push((r.wall_s, r.error)),
            None => groups.push((key, vec![(r.wall_s, r.error)])),
        }
    }
    let data: Vec<Line> = groups
        .into_iter()
        .map(|((k, m, sc), mut v)| {
            v.sort_by(|a, b| a.0.total_cmp(&b.0));
            let base = COLOURS[Kind::ALL.iter().position(|x| *x == k).unwrap_or(0)];
            // Finer meshes and implicit schemes in darker shades of the scene's colour.
            let shade = 1.0 - 0.25 * (m as f64 - 1.0) - if sc == Scheme::SerialExplicit { 0.0 } else { 0.15 };
            let colour = base.map(|c| (c as f64 * shade.max(0.3)) as u8);
            let label = format!("{} m{} {}", k.name(), m, sc.label());
            (label, colour, v.iter().map(|p| p.0).collect(), v.iter().map(|p| p.1).collect())
        })
        .collect();
    let series: Vec<Series> = data.iter().map(|(_, c, x, y)| Series { x, y, colour: *c }).collect();
    let legend: Vec<(&str, [u8; 3])> = data.iter().map(|(l, c, _, _)| (l.as_str(), *c)).collect();
    plot::plot_with_legend(
        &out.join("work-precision.png"),
        "coupler bench: error against wall time",
        "wall time, s",
        "error",
        &series,
        true,
        &legend,
    )
}

/// One row of the stability table.
struct StabilityRow {
    kind: Kind,
    scheme: Scheme,
    estimate_s: f64,
    /// The largest step found stable, s.
    stable_s: f64,
    /// The smallest step found unstable, s (None: none up to the search cap).
    unstable_s: Option<f64>,
    /// The guard's message at `unstable_s`, or a note.
    note: String,
}

/// Steps searched: up to this times the estimate.
const STABILITY_CAP: f64 = 16.0;
/// Bisection halvings of the bracket (in log dt): a factor 2 bracket ends within 2^(1/32).
const STABILITY_BISECTIONS: usize = 5;

fn stability(runner: &Runner, wanted: &dyn Fn(Kind) -> bool) -> anyhow::Result<()> {
    let started = std::time::Instant::now();
    let mut rows = Vec::new();
    for kind in Kind::ALL.into_iter().filter(|k| wanted(*k)) {
        let estimate = runner.estimate(kind, 1)?;
        let scene = runner.scene(kind, 1)?;
        let schemes: &[Scheme] = match kind {
            Kind::Ellipsoid | Kind::Oscillating => &[Scheme::SerialExplicit, Scheme::SerialImplicit, Scheme::StandaloneLiquid],
            Kind::Equilibrium | Kind::Spreading => &[Scheme::SerialExplicit, Scheme::SerialImplicit],
        };
        for &scheme in schemes {
            // (stable, the guard's message or whether the liquid subcycled).
            let try_factor = |k: f64| -> (bool, String, bool) {
                let dt = k * estimate;
                let end = kind.stability_time_s().max(STABILITY_MIN_STEPS * dt);
                let tag = format!("stability-{}-{}-{k:.4}", kind.name(), scheme.flags().0);
                let outcome = runner.run(&scene, &tag, scheme, TimeStep::Fixed(dt), end, 1_000_000_000, None);
                let r = match outcome {
                    // The liquid's substep against the coupling step: below it, the liquid subcycled.
                    Outcome::Done(d) => (
                        true,
                        String::new(),
                        d.column("liquid.substep_dt_s")
                            .is_ok_and(|s| s.last().is_some_and(|s| *s < 0.999 * dt)),
                    ),
                    Outcome::Unstable(m) | Outcome::Failed(m) => (false, m, false),
                };
                eprintln!(
                    "stability: {} {} x {k:.4} ({dt:.4e} s): {}",
                    kind.name(),
                    scheme.label(),
                    if r.0 { "stable" } else { "unstable" }
                );
                r
            };
            let (mut lo, mut hi, mut message, mut subcycled) = (1.0, None, String::new(), false);
            let (ok, m, sub) = try_factor(1.0);
            if ok {
                subcycled |= sub;
                let mut k = 2.0;
                while k <= STABILITY_CAP {
                    let (ok, m, sub) = try_factor(k);
                    subcycled |= sub;
                    if ok {
                        lo = k;
                        k *= 2.0;
                    } else {
                        (hi, message) = (Some(k), m);
                        break;
                    }
                }
            } else {
                // Unstable at the estimate itself: search below it.
                (hi, message, lo) = (Some(1.0), m, 0.5);
                loop {
                    let (ok, m, _) = try_factor(lo);
                    if ok {
                        break;
                    }
                    if lo <= 1.0 / STABILITY_CAP {
                        // Unstable down to the search's floor: nothing stable found.
                        (hi, message, lo) = (Some(lo), m, 0.0);
                        break;
                    }
                    (hi, message) = (Some(lo), m);
                    lo *= 0.5;
                }
            }
            if let Some(mut h) = hi.filter(|_| lo > 0.0) {
                for _ in 0..STABILITY_BISECTIONS {
                    let mid = (lo * h).sqrt();
                    let (ok, m, _) = try_factor(mid);
                    if ok {
                        lo = mid;
                    } else {
                        (h, message) = (mid, m);
                    }
                }
                hi = Some(h);
            }
            let message_at_hi = message;
            let note = match hi {
                Some(_) => message_at_hi,
                None if subcycled => format!(
                    "no guard stopped a run up to {STABILITY_CAP} x the estimate: the liquid subcycles its own stable step within a longer coupling step"
                ),
                None => format!("no guard stopped a run up to {STABILITY_CAP} x the estimate"),
            };
            rows.push(StabilityRow {
                kind,
                scheme,
                estimate_s: estimate,
                stable_s: lo * estimate,
                unstable_s: hi.map(|h| h * estimate),
                note,
            });
        }
    }
    let out = &runner.args.out;
    let mut csv = String::from("scene,scheme,estimate_s,largest_stable_s,first_unstable_s,ratio,note\n");
    let mut md = format!(
        "Largest stable coupling step (mesh 1, fixed step, bisection to within {:.1} %, {} or at least {} steps per run; {:.0} s in all) against the automatic estimate.\n\n\
         | scene | scheme | estimate (fs) | largest stable (fs) | first unstable (fs) | ratio | at the first unstable step |\n|---|---|---|---|---|---|---|\n",
        100.0 * (2f64.powf(1.0 / 32.0) - 1.0),
        "short runs of 2 ps (wetting) or 5 ps (free drops)",
        STABILITY_MIN_STEPS,
        started.elapsed().as_secs_f64()
    );
    for r in &rows {
        let ratio = r.stable_s / r.estimate_s;
        let ratio_text = match r.unstable_s {
            Some(_) => format!("{ratio:.2}"),
            None => format!(">= {ratio:.0}"),
        };
        let _ = writeln!(
            csv,
            "{},{},{:e},{:e},{},{ratio:e},{}",
            r.kind.name(),
            r.scheme.label(),
            r.estimate_s,
            r.stable_s,
            r.unstable_s.map(num).unwrap_or_default(),
            cell(&r.note)
        );
        let _ = writeln!(
            md,
            "| {} | {} | {:.2} | {:.2} | {} | {} | {} |",
            r.kind.name(),
            r.scheme.label(),
            r.estimate_s * 1e15,
            r.stable_s * 1e15,
            r.unstable_s.map_or("none".into(), |u| format!("{:.2}", u * 1e15)),
            ratio_text,
            r.note.replace('|', "/")
        );
    }
    std::fs::write(out.join("stability.csv"), csv).context("writing stability.csv")?;
    std::fs::write(out.join("stability.md"), md).context("writing stability.md")?;
    println!(
        "bench --stability: {} rows in {:.0} s; {}/stability.csv, stability.md",
        rows.len(),
        started.elapsed().as_secs_f64(),
        out.display()
    );
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn table_keys_are_replaced_or_added_within_their_table() {
        let text = "[liquid]\ndensity_kg_per_m3 = 1000.0\n\n[substrate]\ndensity_kg_per_m3 = 8940.0\nmu_s_n_per_m = -8.6\n\n[adhesion]\ncutoff_m = 1.5e-9\n";
        let out = with_table_keys(text, "substrate", &[("density_kg_per_m3", 1000.5), ("damping_per_s", 3e11)]).unwrap();
        let plan: toml::Table = out.parse().unwrap();
        assert_eq!(plan["liquid"]["density_kg_per_m3"].as_float(), Some(1000.0));
        assert_eq!(plan["substrate"]["density_kg_per_m3"].as_float(), Some(1000.5));
        assert_eq!(plan["substrate"]["mu_s_n_per_m"].as_float(), Some(-8.6));
        assert_eq!(plan["substrate"]["damping_per_s"].as_float(), Some(3e11));
        assert_eq!(plan["adhesion"]["cutoff_m"].as_float(), Some(1.5e-9));
        // The last table of a file too.
        let out = with_table_keys(text, "adhesion", &[("cutoff_m", 2e-9)]).unwrap();
        assert_eq!(out.parse::<toml::Table>().unwrap()["adhesion"]["cutoff_m"].as_float(), Some(2e-9));
        assert!(with_table_keys(text, "capillarity", &[]).is_err());
    }

    #[test]
    fn contact_radius_difference_is_the_largest_relative_gap() {
        let reference: Vec<[f64; 2]> = (0..=20).map(|i| [i as f64 * 1e-13, 1e-9 * (1.0 + i as f64 * 0.01)]).collect();
        // 2 % above the reference at 1 ps, exact elsewhere; before 0.5 ps a huge gap that does not count.
        let run = vec![[2e-13, 5e-9], [6e-13, 1.06e-9], [1e-12, 1.1e-9 * 1.02], [1.5e-12, 1.15e-9]];
        let (d, n, skipped) = contact_radius_difference(&run, &reference, 1e-14);
        assert_eq!((n, skipped), (3, 0));
        assert!((d - 0.02).abs() < 1e-12, "{d}");
    }

    #[test]
    fn a_jump_of_the_reference_is_left_out() {
        let mut reference: Vec<[f64; 2]> = (0..=20).map(|i| [i as f64 * 1e-13, 1e-9]).collect();
        for s in reference.iter_mut().skip(10) {
            s[1] = 1.5e-9;
        }
        let run = vec![[6e-13, 1e-9], [9.5e-13, 1.5e-9], [1.5e-12, 1.5e-9]];
        let (d, n, skipped) = contact_radius_difference(&run, &reference, 1e-13);
        assert_eq!((n, skipped), (2, 1));
        assert_eq!(d, 0.0);
    }

    #[test]
    fn the_sweep_has_its_references_first() {
        for quick in [true, false] {
            let s = sweep(quick);
            for (i, r) in s.iter().enumerate() {
                if r.kind.against_reference() {
                    let first = s.iter().position(|x| x.kind == r.kind && x.mesh == r.mesh).unwrap();
                    let finest = |d: Dt| match d {
                        Dt::Seed => 0.0,
                        Dt::Auto(k) => k,
                    };
                    assert!(s[first].scheme == Scheme::SerialExplicit, "{r:?} at {i}");
                    assert!(finest(s[first].dt) <= finest(r.dt), "{r:?} at {i}");
                }
            }
        }
    }
}
