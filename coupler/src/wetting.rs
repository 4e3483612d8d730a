//! The wetting figures of a run, for `summary.json` and the console: how
//! well the two bodies' adhesion forces cancel over the recorded steps, and
//! the drop's contact measures at the end against the spherical cap of the
//! same volume at the scene's target angle.
//!
//! * `max_force_imbalance_rel`: the largest over recorded steps of
//!   |F_liquid + F_solid| / max(adhesion_force_abs_n of either side), the
//!   forces being each side's integral of the other's traction over its own
//!   faces (`adhesion_force_{x,y,z}_n`). A rigid substrate's reaction is
//!   minus the liquid's force by construction, so only an elastic one tests
//!   anything.
//! * `max_wetting_imbalance_rel`: the same for the wetting energy's forces
//!   (`wetting_force_{x,y,z}_n`), relative to the larger of the two.
//! * `early_exponent`: the spreading law's exponent n of r ~ (t - t0)^n, a
//!   least-squares line through ln r against ln(t - t0) over the recorded
//!   steps with the contact radius r between twice its first value (the
//!   first ring of faces: a mesh effect) and 0.8 of its largest (before it
//!   levels off), t0 the first recorded step with a contact line;
//!   `early_fit_range_s` that window in t - t0. Null with fewer than four
//!   samples in the window. The inertial-capillary law has n = 1/2,
//!   r ~ (gamma R / rho)^(1/4) t^(1/2); Tanner's viscous law n = 1/10.
//! * `ridge_height_m`, `ridge_radius_m`, `dip_depth_m`: an elastic
//!   substrate's wetting ridge at the end (the solid's observables).
//! * The cap of volume V and contact angle theta has base radius
//!   r = (3 V / (pi f(theta)))^(1/3), f = (2 - 3 cos theta + cos^3 theta) / sin^3 theta,
//!   and apex height h = r (1 - cos theta) / sin theta.
//! * `final_window`: the drop over the last [`FINAL_WINDOW_SHARE`] of the
//!   recorded time, the figures a reader needs to say whether it rests: the
//!   contact angle's least, mean and largest value, the base radius's
//!   spread (largest over least, less one) and the largest kinetic energy
//!   in the frame of the drop's centre of mass (`internal_kinetic_energy_j`:
//!   nothing holds a drop on a rigid plate sideways, and its drift is not
//!   motion of its shape). Absent with fewer than three samples there.
//! * `size_corrected`: the cap the model's own line tension tau predicts
//!   (`interface::adhesion::WettingSwitch::line_tension_n`), at the angle
//!   of the modified Young's law cos(theta_r) = cos(theta) - tau / (gamma_GL r),
//!   r that cap's own base radius, and the drop against it.

use interface::exchange::Observables;
use serde::Serialize;

/// What a wetting run reports (see the module documentation).
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct WettingSummary {
    /// Largest relative imbalance of the adhesion forces over recorded steps.
    pub max_force_imbalance_rel: f64,
    /// Largest relative imbalance of the wetting forces (elastic substrates), or null.
    pub max_wetting_imbalance_rel: Option<f64>,
    /// Recorded steps that entered the imbalances (both sides reporting a force).
    pub balance_samples: u64,
    /// Final apparent contact angle (cap fit), degrees.
    pub contact_angle_deg: f64,
    /// Final mean tilt of the contact-line faces (the seed's angle), degrees.
    pub tilt_angle_deg: f64,
    /// The scene's target angle, degrees (null when gamma_w is given).
    pub target_angle_deg: Option<f64>,
    /// Final drop volume, m^3.
    pub volume_m3: f64,
    /// Final base radius of the fitted cap, m.
    pub base_radius_m: f64,
    /// Final mean contact-line radius, m.
    pub contact_radius_m: f64,
    /// Final apex height above the solid, m.
    pub apex_height_m: f64,
    /// Final wetted area, m^2.
    pub wetted_area_m2: f64,
    /// Base radius of the cap of the final volume at the target angle, m.
    pub cap_base_radius_m: Option<f64>,
    /// Apex height of that cap, m.
    pub cap_apex_height_m: Option<f64>,
    /// contact_angle_deg - target_angle_deg.
    pub angle_error_deg: Option<f64>,
    /// base_radius_m / cap_base_radius_m - 1.
    pub base_radius_error_rel: Option<f64>,
    /// apex_height_m / cap_apex_height_m - 1.
    pub apex_height_error_rel: Option<f64>,
    /// Exponent n of the early spreading law r ~ (t - t0)^n (module docs).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub early_exponent: Option<f64>,
    /// The window of that fit in t - t0, s.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub early_fit_range_s: Option<[f64; 2]>,
    /// t0, the first recorded time with a contact line, s.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub first_contact_s: Option<f64>,
    /// Final wetting ridge of an elastic substrate: the largest rise of its
    /// surface since the static start, m (`solid_solver::ridge`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub ridge_height_m: Option<f64>,
    /// Where that rise is: its distance from the substrate's axis, m.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub ridge_radius_m: Option<f64>,
    /// The largest fall of the substrate's surface since the start, m.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub dip_depth_m: Option<f64>,
    /// The drop against the cap its line tension predicts (module docs);
    /// null without a target angle.
    pub size_corrected: Option<SizeCorrected>,
    /// The drop over the last part of the run (module docs); absent with
    /// fewer than three samples there.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub final_window: Option<FinalWindow>,
}

/// The share of the recorded time, at its end, that [`FinalWindow`] covers.
pub const FINAL_WINDOW_SHARE: f64 = 0.3;

/// The drop over the last [`FINAL_WINDOW_SHARE`] of the recorded time.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct FinalWindow {
    /// The window's start, s.
    pub from_s: f64,
    /// Recorded steps in it.
    pub samples: u64,
    /// Least contact angle, degrees.
    pub contact_angle_min_deg: f64,
    /// Mean contact angle over the samples, degrees.
    pub contact_angle_mean_deg: f64,
    /// Largest contact angle, degrees.
    pub contact_angle_max_deg: f64,
    /// Largest base radius over the least, less one.
    pub base_radius_spread_rel: f64,
    /// Largest kinetic energy in the frame of the drop's centre of mass, J.
    pub max_internal_kinetic_energy_j: f64,
}

/// One recorded step's figures for [`FinalWindow`]: time s, contact angle
/// degrees, base radius m, internal kinetic energy J.
type RestSample = (f64, f64, f64, f64);

impl FinalWindow {
    /// The window over the last [`FINAL_WINDOW_SHARE`] of `samples`' time
    /// span (samples with a non-finite angle or radius left out); None with
    /// fewer than three samples in it.
    pub fn of(samples: &[RestSample]) -> Option<Self> {
        let (first, last) = (samples.first()?.0, samples.last()?.0);
        let from_s = last - FINAL_WINDOW_SHARE * (last - first);
        let w: Vec<&RestSample> = samples
            .iter()
            .filter(|s| s.0 >= from_s && s.1.is_finite() && s.2.is_finite() && s.2 > 0.0)
            .collect();
        if w.len() < 3 {
            return None;
        }
        let fold = |f: fn(&RestSample) -> f64, init: f64, pick: fn(f64, f64) -> f64| w.iter().map(|s| f(s)).fold(init, pick);
        Some(Self {
            from_s,
            samples: w.len() as u64,
            contact_angle_min_deg: fold(|s| s.1, f64::INFINITY, f64::min),
            contact_angle_mean_deg: w.iter().map(|s| s.1).sum::<f64>() / w.len() as f64,
            contact_angle_max_deg: fold(|s| s.1, f64::NEG_INFINITY, f64::max),
            base_radius_spread_rel: fold(|s| s.2, f64::NEG_INFINITY, f64::max) / fold(|s| s.2, f64::INFINITY, f64::min) - 1.0,
            max_internal_kinetic_energy_j: fold(|s| s.3, f64::NEG_INFINITY, f64::max),
        })
    }
}

/// The model's line tension and the cap it predicts for the drop's volume.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct SizeCorrected {
    /// The line tension tau, N.
    pub line_tension_n: f64,
    /// theta_r of the modified Young's law, degrees.
    pub angle_deg: f64,
    /// Base radius of the cap of the final volume at theta_r, m.
    pub cap_base_radius_m: f64,
    /// Apex height of that cap, m.
    pub cap_apex_height_m: f64,
    /// contact_angle_deg - angle_deg.
    pub angle_error_deg: f64,
    /// base_radius_m / cap_base_radius_m - 1.
    pub base_radius_error_rel: f64,
    /// apex_height_m / cap_apex_height_m - 1.
    pub apex_height_error_rel: f64,
}

/// A contact line's tension and the surface tension it works against.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LineTension {
    /// tau, N.
    pub tau_n: f64,
    /// gamma_GL, N/m.
    pub gamma_gl_n_per_m: f64,
}

/// The early spreading law of a contact-radius series (time s, radius m):
/// (exponent, window in t - t0, t0) as in the module docs, or None.
pub fn early_spreading_law(series: &[(f64, f64)]) -> Option<(f64, [f64; 2], f64)> {
    let (window, t0) = early_window(series)?;
    let range = [window[0].0.exp(), window[window.len() - 1].0.exp()];
    crate::fit::slope(window).map(|n| (n, range, t0))
}

/// The samples (ln(t - t0), ln r) the early law is fitted to, and t0.
fn early_window(series: &[(f64, f64)]) -> Option<(Vec<(f64, f64)>, f64)> {
    let first = series.iter().position(|s| s.1 > 0.0)?;
    let (t0, r0) = series[first];
    let r_max = series.iter().map(|s| s.1).fold(0.0, f64::max);
    let window: Vec<(f64, f64)> = series[first..]
        .iter()
        .filter(|s| s.0 > t0 && s.1 >= 2.0 * r0 && s.1 <= 0.8 * r_max)
        .map(|s| ((s.0 - t0).ln(), s.1.ln()))
        .collect();
    (window.len() >= 4).then_some((window, t0))
}

/// The cap of volume `volume_m3` with contact angle `theta_deg` (0 < theta < 180):
/// its base radius and apex height, m.
pub fn cap_of_volume(volume_m3: f64, theta_deg: f64) -> (f64, f64) {
    let t = theta_deg.to_radians();
    let (c, s) = (t.cos(), t.sin());
    let f = (2.0 - 3.0 * c + c * c * c) / (s * s * s);
    let r = (3.0 * volume_m3 / (std::f64::consts::PI * f)).cbrt();
    (r, r * (1.0 - c) / s)
}

/// The cap of volume `volume_m3` that rests under the line tension `line`
/// with Young's angle `theta_deg`: (theta_r in degrees, base radius m, apex
/// height m) with cos(theta_r) = cos(theta) - tau / (gamma_GL r) and r its
/// own base radius (a fixed point from the cap at theta); None where the
/// law leaves no angle in (0, 180) degrees.
pub fn cap_under_line_tension(volume_m3: f64, theta_deg: f64, line: LineTension) -> Option<(f64, f64, f64)> {
    let cos_theta = theta_deg.to_radians().cos();
    let (mut r, _) = cap_of_volume(volume_m3, theta_deg);
    for _ in 0..100 {
        let cos_r = cos_theta - line.tau_n / (line.gamma_gl_n_per_m * r);
        if !(cos_r > -1.0 && cos_r < 1.0) {
            return None;
        }
        let theta_r = cos_r.acos().to_degrees();
        let (next, h) = cap_of_volume(volume_m3, theta_r);
        if (next - r).abs() <= 1e-13 * r {
            return Some((theta_r, next, h));
        }
        r = next;
    }
    None
}

/// Accumulates a run's [`WettingSummary`].
#[derive(Clone, Debug, Default)]
pub struct WettingTracker {
    summary: WettingSummary,
    /// The model's line tension (with a target angle).
    line: Option<LineTension>,
    /// (time, contact radius) of the recorded steps, s and m.
    radius: Vec<(f64, f64)>,
    /// The recorded steps' figures for [`FinalWindow`].
    rest: Vec<RestSample>,
}

fn vector(o: &Observables, name: &str) -> Option<[f64; 3]> {
    let get = |axis: &str| o.get(&format!("{name}_{axis}_n")).copied();
    Some([get("x")?, get("y")?, get("z")?])
}

fn relative_sum(a: [f64; 3], b: [f64; 3], scale: f64) -> Option<f64> {
    let d = ((a[0] + b[0]).powi(2) + (a[1] + b[1]).powi(2) + (a[2] + b[2]).powi(2)).sqrt();
    (scale > 0.0).then_some(d / scale)
}

impl WettingTracker {
    /// A tracker for a scene with this target angle (None: gamma_w given)
    /// and the model's line tension there (None: no size-corrected cap).
    pub fn new(target_angle_deg: Option<f64>, line: Option<LineTension>) -> Self {
        Self {
            summary: WettingSummary {
                target_angle_deg,
                ..Default::default()
            },
            line,
            radius: Vec::new(),
            rest: Vec::new(),
        }
    }

    /// Takes one recorded step's observables of both sides; `balance`:
    /// whether the forces enter the imbalances (not the initial state, before
    /// the solid has evaluated anything: a liquid that starts on a rigid
    /// plate already feels it there).
    pub fn observe(&mut self, liquid: &Observables, solid: &Observables, balance: bool) {
        let s = &mut self.summary;
        if let (true, Some(fl), Some(fs)) = (balance, vector(liquid, "adhesion_force"), vector(solid, "adhesion_force")) {
            let scale = liquid
                .get("adhesion_force_abs_n")
                .copied()
                .unwrap_or(0.0)
                .max(solid.get("adhesion_force_abs_n").copied().unwrap_or(0.0));
            if let Some(r) = relative_sum(fl, fs, scale) {
                s.max_force_imbalance_rel = s.max_force_imbalance_rel.max(r);
                s.balance_samples += 1;
            }
        }
        if let (true, Some(wl), Some(ws)) = (balance, vector(liquid, "wetting_force"), vector(solid, "wetting_force")) {
            let norm = |v: [f64; 3]| (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
            if let Some(r) = relative_sum(wl, ws, norm(wl).max(norm(ws))) {
                s.max_wetting_imbalance_rel = Some(s.max_wetting_imbalance_rel.unwrap_or(0.0).max(r));
            }
        }
        let get = |k: &str| liquid.get(k).copied().unwrap_or(f64::NAN);
        s.contact_angle_deg = get("contact_angle_deg");
        s.tilt_angle_deg = get("tilt_angle_deg");
        s.volume_m3 = get("volume_m3");
        s.base_radius_m = get("base_radius_m");
        s.contact_radius_m = get("contact_radius_m");
        s.apex_height_m = get("apex_height_m");
        s.wetted_area_m2 = get("wetted_area_m2");
        s.ridge_height_m = solid.get("ridge_height_m").copied();
        s.ridge_radius_m = solid.get("ridge_radius_m").copied();
        s.dip_depth_m = solid.get("dip_depth_m").copied();
    }

    /// Takes one recorded step's time, s, and the liquid's contact radius,
    /// contact angle, base radius and internal kinetic energy.
    pub fn sample(&mut self, time_s: f64, liquid: &Observables) {
        if let Some(&r) = liquid.get("contact_radius_m").filter(|r| r.is_finite()) {
            self.radius.push((time_s, r));
        }
        let get = |k: &str| liquid.get(k).copied().unwrap_or(f64::NAN);
        self.rest.push((
            time_s,
            get("contact_angle_deg"),
            get("base_radius_m"),
            get("internal_kinetic_energy_j"),
        ));
    }

    /// Writes the contact radius (m) against the time since first contact
    /// (s), log-log, as a PNG (blue), with the early law's fitted line over
    /// its window (red); nothing before two samples in contact.
    pub fn plot_spreading(&self, png: &std::path::Path) -> anyhow::Result<()> {
        let Some(first) = self.radius.iter().position(|s| s.1 > 0.0) else {
            return Ok(());
        };
        let t0 = self.radius[first].0;
        let (x, y): (Vec<f64>, Vec<f64>) = self.radius[first..]
            .iter()
            .filter(|s| s.0 > t0 && s.1 > 0.0)
            .map(|s| (s.0 - t0, s.1))
            .unzip();
        if x.len() < 2 {
            return Ok(());
        }
        let mut series = vec![crate::plot::Series {
            x: &x,
            y: &y,
            colour: [20, 80, 200],
        }];
        // ln r = n ln(t - t0) + c through the window's mean.
        let line = early_window(&self.radius).and_then(|(w, _)| {
            let n = crate::fit::slope(w.iter().copied())?;
            let mean = |f: fn(&(f64, f64)) -> f64| w.iter().map(f).sum::<f64>() / w.len() as f64;
            let c = mean(|p| p.1) - n * mean(|p| p.0);
            let ends = [w[0].0, w[w.len() - 1].0];
            Some((ends.map(f64::exp), ends.map(|l| (n * l + c).exp())))
        });
        if let Some((lx, ly)) = &line {
            series.push(crate::plot::Series {
                x: lx,
                y: ly,
                colour: [200, 40, 40],
            });
        }
        crate::plot::plot(png, "contact radius since first contact", "t_minus_t0_s", "radius_m", &series, true)
    }

    /// The summary after the last recorded step.
    pub fn finish(mut self) -> WettingSummary {
        let s = &mut self.summary;
        s.final_window = FinalWindow::of(&self.rest);
        if let Some((n, range, t0)) = early_spreading_law(&self.radius) {
            s.early_exponent = Some(n);
            s.early_fit_range_s = Some(range);
            s.first_contact_s = Some(t0);
        }
        if let Some(theta) = s.target_angle_deg.filter(|t| *t > 0.0 && *t < 180.0) {
            let (r, h) = cap_of_volume(s.volume_m3, theta);
            s.cap_base_radius_m = Some(r);
            s.cap_apex_height_m = Some(h);
            s.angle_error_deg = Some(s.contact_angle_deg - theta);
            s.base_radius_error_rel = Some(s.base_radius_m / r - 1.0);
            s.apex_height_error_rel = Some(s.apex_height_m / h - 1.0);
            s.size_corrected = self.line.and_then(|line| {
                let (angle, r, h) = cap_under_line_tension(s.volume_m3, theta, line)?;
                Some(SizeCorrected {
                    line_tension_n: line.tau_n,
                    angle_deg: angle,
                    cap_base_radius_m: r,
                    cap_apex_height_m: h,
                    angle_error_deg: s.contact_angle_deg - angle,
                    base_radius_error_rel: s.base_radius_m / r - 1.0,
                    apex_height_error_rel: s.apex_height_m / h - 1.0,
                })
            });
        }
        self.summary
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn caps_of_known_shapes() {
        // A hemisphere of radius a: V = 2/3 pi a^3.
        let a: f64 = 6.3e-9;
        let (r, h) = cap_of_volume(2.0 / 3.0 * std::f64::consts::PI * a.powi(3), 90.0);
        assert!((r / a - 1.0).abs() < 1e-12 && (h / a - 1.0).abs() < 1e-12);
        // The 5 nm drop at 50 degrees: base 8.73 nm, apex 4.07 nm.
        let v = 4.0 / 3.0 * std::f64::consts::PI * 5e-9f64.powi(3);
        let (r, h) = cap_of_volume(v, 50.0);
        assert!((r - 8.73e-9).abs() < 0.01e-9 && (h - 4.07e-9).abs() < 0.01e-9, "{r:e} {h:e}");
        // Back to the volume: pi h (3 r^2 + h^2) / 6.
        let back = std::f64::consts::PI * h * (3.0 * r * r + h * h) / 6.0;
        assert!((back / v - 1.0).abs() < 1e-12);
    }

    /// The modified Young's law: the 5 nm drop's volume under a line
    /// tension rests where cos(theta_r) = cos(theta) - tau / (gamma_GL r) at
    /// its own base radius, steeper for tau > 0; no tension, no change.
    #[test]
    fn a_line_tension_steepens_the_cap() {
        let v = 4.0 / 3.0 * std::f64::consts::PI * 5e-9f64.powi(3);
        let line = |tau_n| LineTension {
            tau_n,
            gamma_gl_n_per_m: 0.0728,
        };
        let (theta, r, h) = cap_under_line_tension(v, 90.0, line(0.0)).unwrap();
        let (r0, h0) = cap_of_volume(v, 90.0);
        assert!((theta - 90.0).abs() < 1e-12 && r == r0 && h == h0);
        let (theta, r, h) = cap_under_line_tension(v, 50.0, line(1.58e-11)).unwrap();
        assert!((theta.to_radians().cos() - (50f64.to_radians().cos() - 1.58e-11 / (0.0728 * r))).abs() < 1e-12);
        // A cap of the drop's own volume, at that angle.
        assert!((std::f64::consts::PI * h * (3.0 * r * r + h * h) / 6.0 / v - 1.0).abs() < 1e-12);
        assert!((h / r - (1.0 - theta.to_radians().cos()) / theta.to_radians().sin()).abs() < 1e-12);
        // The 5 nm drop at 50 degrees: 51.86 degrees, base 8.60 nm.
        assert!((theta - 51.86).abs() < 0.01 && (r - 8.60e-9).abs() < 0.01e-9, "{theta} {r:e}");
        assert!(cap_under_line_tension(v, 50.0, line(1e-9)).is_none());
    }

    /// The fit recovers the exponent of a synthetic law past the first
    /// ring of faces, and says nothing without enough samples.
    #[test]
    fn early_spreading_law_of_known_series() {
        let (t0, a) = (2.0e-8, 4.37e-3);
        let mut series = vec![(0.0, 0.0), (1.0e-8, 0.0)];
        for k in 0..60 {
            let t = t0 + k as f64 * 5e-9;
            // The first ring at t0, then r = a (t - t0)^n, levelling off late.
            let r = if k == 0 { 0.9e-6 } else { (a * (t - t0).powf(0.5)).min(3.2e-6) };
            series.push((t, r));
        }
        let (n, range, first) = early_spreading_law(&series).expect("a fit");
        assert!((n - 0.5).abs() < 1e-9, "{n}");
        assert_eq!(first, t0);
        // From r = 1.8 um to 0.8 of the 3.2 um plateau.
        assert!(range[0] >= (1.8e-6 / a).powi(2) && range[1] <= (2.56e-6 / a).powi(2), "{range:?}");
        assert!(early_spreading_law(&series[..6]).is_none());
        assert!(early_spreading_law(&[(0.0, 0.0), (1.0, 0.0)]).is_none());
    }

    /// The window is the last 30 % of the recorded time: the swing before
    /// it stays out, and so does a step in it without a measured angle.
    #[test]
    fn the_final_window_holds_the_last_share_of_the_run() {
        let samples: Vec<RestSample> = (0..=10)
            .map(|k| {
                // A swing that has died out by t = 7; no angle at t = 9.
                let angle = match k {
                    9 => f64::NAN,
                    k if k < 7 => 130.0,
                    k => 112.0 + k as f64,
                };
                (k as f64, angle, 4.0 + 0.01 * (k % 2) as f64, 1e-21 * k as f64)
            })
            .collect();
        let w = FinalWindow::of(&samples).unwrap();
        assert_eq!((w.from_s, w.samples), (7.0, 3));
        assert_eq!((w.contact_angle_min_deg, w.contact_angle_max_deg), (119.0, 122.0));
        assert!((w.contact_angle_mean_deg - 361.0 / 3.0).abs() < 1e-12);
        assert!((w.base_radius_spread_rel - 0.0025).abs() < 1e-12);
        assert!((w.max_internal_kinetic_energy_j - 1e-20).abs() < 1e-35);
        assert!(FinalWindow::of(&samples[..2]).is_none());
    }

    #[test]
    fn imbalance_is_the_largest_relative_sum() {
        let mut t = WettingTracker::new(Some(90.0), None);
        let side = |f: [f64; 3], abs: f64| -> Observables {
            let mut o = Observables::new();
            for (k, axis) in ["x", "y", "z"].iter().enumerate() {
                o.insert(format!("adhesion_force_{axis}_n"), f[k]);
            }
            o.insert("adhesion_force_abs_n".into(), abs);
            o.insert("volume_m3".into(), 2.0 / 3.0 * std::f64::consts::PI);
            o.insert("base_radius_m".into(), 1.01);
            o.insert("apex_height_m".into(), 0.98);
            o.insert("contact_angle_deg".into(), 91.0);
            o
        };
        // The initial state does not enter the balance.
        t.observe(&side([0.0, 0.0, -1.0], 2.0), &side([0.0, 0.0, 0.0], 2.0), false);
        t.observe(&side([0.0, 0.0, -1.0], 2.0), &side([0.0, 0.0, 1.01], 2.0), true);
        t.observe(&side([0.0, 0.0, -1.0], 2.0), &side([0.0, 0.04, 1.0], 2.0), true);
        let s = t.finish();
        assert_eq!(s.balance_samples, 2);
        assert!((s.max_force_imbalance_rel - 0.02).abs() < 1e-12);
        assert!((s.angle_error_deg.unwrap() - 1.0).abs() < 1e-12);
        assert!((s.base_radius_error_rel.unwrap() - 0.01).abs() < 1e-12);
        assert!((s.apex_height_error_rel.unwrap() + 0.02).abs() < 1e-12);
    }
}
