//! Standalone runs (`solid-solver run SCENE --out DIR`): the substrate under a
//! prescribed surface load (or a rigid body on its path), with VTK frames
//! and a `.pvd`, a CSV time series, a progress bar and `DIR/summary.json`.
//!
//! # Wave-speed measurement
//!
//! When the elastic cylinder has roller sides and the pressure covers its
//! whole top, every node column moves alike: the discrete model is exactly a
//! bar in uniaxial strain, whose longitudinal wave travels at the dilatational
//! speed c = sqrt((lambda + 2 mu) / rho) = sqrt(E (1 - nu) / (rho (1 + nu) (1 - 2 nu))).
//! The run then records the axial displacement of two axis nodes at 1/4 and
//! 3/4 of the height below the top. Behind a ramped step front the
//! displacement at depth d grows linearly, u = -v0 (t - d/c - T/2); a
//! least-squares line through the samples between the front's passage and
//! the return of the reflection from the base gives the zero crossing
//! t0(d) = d/c + T/2, and the measured speed is (d2 - d1) / (t0(d2) - t0(d1)),
//! independent of the ramp time T. The analytic speed only places the
//! fitting windows.

use crate::config::{SolidConfig, SubstrateConfig};
use crate::elastic::{Energies, StableDt};
use crate::load::LoadShape;
use crate::substrate::Substrate;
use crate::{SolidError, Vec3};
use fem::vtk::{frame_file_name, Field, VtkSeries, VtuFrame};
use run_output::{progress_bar, write_json, CsvSeries, OutputDir};
use serde::Serialize;
use std::path::Path;
use std::time::Instant;

/// Options of a standalone run.
#[derive(Clone, Copy, Debug, Default)]
pub struct RunOptions {
    /// Draw a progress bar on stderr (when it is a terminal).
    pub progress: bool,
    /// Worker threads for the element loops (0: rayon's default).
    pub threads: usize,
}

/// Energy bookkeeping of a run.
#[derive(Clone, Copy, Debug, Default, Serialize)]
pub struct EnergySummary {
    /// Energies at the start, J.
    pub initial: Energies,
    /// Energies at the end, J.
    pub last: Energies,
    /// Largest |total(t) - total(0)| over the run, J.
    pub max_abs_drift_j: f64,
    /// That drift relative to the largest kinetic + strain + |surface change| + |external work| seen.
    pub max_relative_drift: f64,
}

/// `summary.json` of a standalone run.
#[derive(Clone, Debug, Serialize)]
pub struct Summary {
    /// Scene name.
    pub name: String,
    /// Substrate kind.
    pub kind: String,
    /// Mesh nodes (0 for rigid kinds).
    pub nodes: usize,
    /// Mesh elements (0 for rigid kinds).
    pub elements: usize,
    /// Time step used, s.
    pub dt_s: f64,
    /// Stable time step of the mesh (elastic), s.
    pub stable_dt: Option<StableDt>,
    /// Steps taken.
    pub steps: u64,
    /// Simulated end time, s.
    pub end_time_s: f64,
    /// Wall time of the time loop, s.
    pub wall_time_s: f64,
    /// Wall time of the steps alone (loads and element loops, no output) per
    /// element and step (elastic), s.
    pub time_per_element_step_s: Option<f64>,
    /// Energy bookkeeping (elastic).
    pub energy: Option<EnergySummary>,
    /// Reaction force at the end (support reaction, or adhesion reaction on a rigid body), N.
    pub reaction_force_n: [f64; 3],
    /// Total applied load at the end, N.
    pub applied_load_n: [f64; 3],
    /// Largest nodal displacement at the end, m.
    pub max_displacement_m: f64,
    /// Axial displacement of the top centre node at the end, m.
    pub top_centre_displacement_z_m: Option<f64>,
    /// Measured longitudinal wave speed (roller-sided bar with a full-top pressure), m/s.
    pub wave_speed_m_per_s: Option<f64>,
    /// sqrt(E (1 - nu) / (rho (1 + nu) (1 - 2 nu))), m/s.
    pub analytic_wave_speed_m_per_s: Option<f64>,
    /// Relative error of the measured wave speed.
    pub wave_speed_relative_error: Option<f64>,
    /// Rigid sphere centre at the end, m.
    pub sphere_centre_m: Option<[f64; 3]>,
    /// VTK frames written.
    pub frames: usize,
}

fn a3(v: &Vec3) -> [f64; 3] {
    [v.x, v.y, v.z]
}

struct Probe {
    node: usize,
    depth_m: f64,
    samples: Vec<(f64, f64)>,
}

/// Least-squares line u = a + b t through samples with t in [t0, t1]: zero crossing -a/b.
fn zero_crossing(samples: &[(f64, f64)], t0: f64, t1: f64) -> Option<f64> {
    let pts: Vec<&(f64, f64)> = samples.iter().filter(|(t, _)| *t >= t0 && *t <= t1).collect();
    if pts.len() < 10 {
        return None;
    }
    let n = pts.len() as f64;
    let mt = pts.iter().map(|p| p.0).sum::<f64>() / n;
    let mu = pts.iter().map(|p| p.1).sum::<f64>() / n;
    let stt: f64 = pts.iter().map(|p| (p.0 - mt) * (p.0 - mt)).sum();
    let stu: f64 = pts.iter().map(|p| (p.0 - mt) * (p.1 - mu)).sum();
    let b = stu / stt;
    let a = mu - b * mt;
    (b != 0.0).then(|| -a / b)
}

/// Runs a configuration standalone and writes its outputs into `out`.
/// An instability stops the run with [`SolidError::Unstable`] after the
/// outputs so far are flushed.
pub fn run(cfg: &SolidConfig, out: &Path, opts: &RunOptions) -> Result<Summary, SolidError> {
    let mut dir = OutputDir::claim(out)?;
    let mut sub = Substrate::build(&cfg.substrate)?;
    sub.set_threads(opts.threads);
    let stable = sub.as_elastic().map(|e| e.stable_dt());
    let dt = match cfg.dt_s {
        Some(dt) => dt,
        None => match stable {
            Some(s) => cfg.safety_factor * s.stable_s,
            None => cfg.end_time_s / 1000.0,
        },
    };
    if !(dt > 0.0 && dt.is_finite()) {
        return Err(SolidError::input("time.dt_s", dt, "a positive time step in s"));
    }
    if let (Some(s), Some(_)) = (stable, cfg.dt_s) {
        if dt > s.stable_s {
            tracing::warn!(
                "time.dt_s = {dt:e} s exceeds the stable step {:e} s of the substrate mesh",
                s.stable_s
            );
        }
    }
    let n_steps = (cfg.end_time_s / dt - 1e-9).ceil().max(1.0) as u64;
    let name = &cfg.name;

    // Wave probes: roller-sided cylinder, pressure over the whole top.
    let mut probes: Vec<Probe> = Vec::new();
    let mut analytic_c = None;
    if let SubstrateConfig::Elastic { geometry, elastic } = &cfg.substrate {
        analytic_c = Some(elastic.material.dilatational_wave_speed());
        let full_top =
            matches!(cfg.load.map(|l| l.shape), Some(LoadShape::Pressure { patch_radius_m, .. }) if patch_radius_m >= geometry.radius_m);
        if full_top && !elastic.roller_face_sets.is_empty() {
            let e = sub.as_elastic().expect("elastic");
            for frac in [0.25, 0.75] {
                let target = Vec3::new(0.0, 0.0, geometry.top_z_m - frac * geometry.height_m);
                if let Some(node) = fem::generators::nearest_node(e.mesh(), target) {
                    probes.push(Probe {
                        node,
                        depth_m: geometry.top_z_m - e.mesh().nodes[node].z,
                        samples: Vec::new(),
                    });
                }
            }
        }
    }
    let top_centre = sub.as_elastic().and_then(|e| {
        let top = e.interface();
        top.local.nodes.iter().copied().min_by(|&a, &b| {
            let (pa, pb) = (e.mesh().nodes[a], e.mesh().nodes[b]);
            (pa.x * pa.x + pa.y * pa.y).total_cmp(&(pb.x * pb.x + pb.y * pb.y))
        })
    });
    let reference_points = sub.as_elastic().map(|e| e.reference_surface_points());

    let mut csv = CsvSeries::create(
        &dir.file(&format!("{name}.csv"))?,
        &[
            "time_s",
            "kinetic_j",
            "strain_j",
            "surface_j",
            "external_work_j",
            "damping_loss_j",
            "total_j",
            "reaction_x_n",
            "reaction_y_n",
            "reaction_z_n",
            "load_x_n",
            "load_y_n",
            "load_z_n",
            "max_displacement_m",
            "top_centre_uz_m",
            "sphere_x_m",
            "sphere_y_m",
            "sphere_z_m",
        ],
    )?;
    let csv_every = (n_steps / 5000).max(1);
    let mut frames = if cfg.vtk && sub.as_elastic().is_some() {
        dir.file(&format!("{name}.pvd"))?;
        Some(VtkSeries::create(out, name)?)
    } else {
        None
    };
    let frame_every = if cfg.output_every_s > 0.0 {
        ((cfg.output_every_s / dt).round() as u64).max(1)
    } else {
        u64::MAX
    };

    let apply_load = |sub: &mut Substrate| -> Result<(), SolidError> {
        if let (Some(load), Some(e), Some(r0)) = (&cfg.load, sub.as_elastic_mut(), &reference_points) {
            let cur = e.surface_points();
            let t = load.tractions(e.time_s(), r0, &cur);
            e.set_point_tractions(&t)?;
        }
        Ok(())
    };
    apply_load(&mut sub)?;
    let e0 = sub.as_elastic().map(|e| e.energies());
    let mut max_drift = 0.0_f64;
    let mut scale = 0.0_f64;

    let mut write_outputs = |sub: &Substrate, csv: &mut CsvSeries, frames: &mut Option<VtkSeries>, frame: bool| -> Result<(), SolidError> {
        let t = sub.time_s();
        let r = sub.reaction_force();
        let (en, load, umax, uc) = match sub.as_elastic() {
            Some(e) => {
                let u = e.displacements();
                let umax = u.iter().map(|v| v.norm()).fold(0.0, f64::max);
                (
                    e.energies(),
                    e.total_external_force(),
                    umax,
                    top_centre.map(|n| u[n].z).unwrap_or(0.0),
                )
            }
            None => (Energies::default(), Vec3::zeros(), 0.0, 0.0),
        };
        let sc = match sub {
            Substrate::RigidSphere(s, _) => s.centre(),
            _ => Vec3::zeros(),
        };
        csv.row(&[
            t,
            en.kinetic_j,
            en.strain_j,
            en.surface_j,
            en.external_work_j,
            en.damping_loss_j,
            en.total_j(),
            r.x,
            r.y,
            r.z,
            load.x,
            load.y,
            load.z,
            umax,
            uc,
            sc.x,
            sc.y,
            sc.z,
        ])?;
        if let (true, Some(series), Some(e)) = (frame, frames.as_mut(), sub.as_elastic()) {
            dir.file(&frame_file_name(name, series.len()))?;
            let u = e.displacements();
            let fields = [
                Field::vector("displacement_m", &u),
                Field::vector("velocity_m_per_s", e.velocities()),
            ];
            series.push(
                t,
                &VtuFrame::hexahedra(e.positions(), &e.mesh().elements).point_data(&fields).time(t),
            )?;
        }
        Ok(())
    };

    write_outputs(&sub, &mut csv, &mut frames, true)?;
    let bar = progress_bar(opts.progress, n_steps);
    let t_start = Instant::now();
    let mut step_time = 0.0;
    let mut failure = None;
    for k in 1..=n_steps {
        apply_load(&mut sub)?;
        let t_step = Instant::now();
        let res = sub.advance(dt);
        step_time += t_step.elapsed().as_secs_f64();
        if let Err(e) = res {
            failure = Some(e);
            break;
        }
        if let Some(e) = sub.as_elastic() {
            let en = e.energies();
            let init = e0.expect("elastic");
            max_drift = max_drift.max((en.total_j() - init.total_j()).abs());
            scale = scale.max(en.kinetic_j + en.strain_j + (en.surface_j - init.surface_j).abs() + en.external_work_j.abs());
            for p in &mut probes {
                p.samples.push((e.time_s(), e.positions()[p.node].z - e.mesh().nodes[p.node].z));
            }
        }
        let last = k == n_steps;
        if k % csv_every == 0 || last || k % frame_every == 0 {
            write_outputs(&sub, &mut csv, &mut frames, last || k % frame_every == 0)?;
        }
        if k % 64 == 0 || k == n_steps {
            bar.set_position(k);
            bar.set_message(format!("t = {:.3e} s", sub.time_s()));
        }
    }
    let wall = t_start.elapsed().as_secs_f64();
    bar.finish_and_clear();
    if let Some(err) = failure {
        return Err(err);
    }

    let mut wave = None;
    if let (Some(c), [p1, p2], SubstrateConfig::Elastic { geometry, .. }) = (analytic_c, probes.as_slice(), &cfg.substrate) {
        let ramp = cfg.load.map(|l| l.ramp_s).unwrap_or(0.0);
        let h = geometry.height_m;
        let margin = 0.05 * h / c;
        let fit = |p: &Probe| {
            zero_crossing(
                &p.samples,
                p.depth_m / c + ramp + margin,
                ((2.0 * h - p.depth_m) / c - margin).min(sub.time_s()),
            )
        };
        if let (Some(t1), Some(t2)) = (fit(p1), fit(p2)) {
            wave = Some((p2.depth_m - p1.depth_m) / (t2 - t1));
        }
    }
    let (nodes, elements, energy, load, umax, uc) = match sub.as_elastic() {
        Some(e) => {
            let u = e.displacements();
            let init = e0.expect("elastic");
            (
                e.mesh().n_nodes(),
                e.mesh().n_elements(),
                Some(EnergySummary {
                    initial: init,
                    last: e.energies(),
                    max_abs_drift_j: max_drift,
                    max_relative_drift: if scale > 0.0 { max_drift / scale } else { 0.0 },
                }),
                e.total_external_force(),
                u.iter().map(|v| v.norm()).fold(0.0, f64::max),
                top_centre.map(|n| u[n].z),
            )
        }
        None => (0, 0, None, Vec3::zeros(), 0.0, None),
    };
    let steps = n_steps;
    let summary = Summary {
        name: name.clone(),
        kind: sub.kind().to_string(),
        nodes,
        elements,
        dt_s: dt,
        stable_dt: stable,
        steps,
        end_time_s: sub.time_s(),
        wall_time_s: wall,
        time_per_element_step_s: (elements > 0).then(|| step_time / (elements as f64 * steps as f64)),
        energy,
        reaction_force_n: a3(&sub.reaction_force()),
        applied_load_n: a3(&load),
        max_displacement_m: umax,
        top_centre_displacement_z_m: uc,
        wave_speed_m_per_s: wave,
        analytic_wave_speed_m_per_s: analytic_c,
        wave_speed_relative_error: wave.zip(analytic_c).map(|(w, c)| (w - c) / c),
        sphere_centre_m: match &sub {
            Substrate::RigidSphere(s, _) => Some(a3(&s.centre())),
            _ => None,
        },
        frames: frames.as_ref().map(VtkSeries::len).unwrap_or(0),
    };
    let json = serde_json::to_value(&summary).expect("the summary serialises");
    write_json(&dir.file("summary.json")?, &json)?;
    Ok(summary)
}
