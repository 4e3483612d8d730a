//! The probe-tip figures of a run (the seed's §4(c)): the meniscus on the
//! rigid sphere and the force the liquid exerts on it, for `summary.json`
//! and two PNG plots.
//!
//! The liquid reports them each recorded step (`liquid_solver::participant`):
//! `meniscus_height_m`, the mean height of the contact line on the sphere
//! above the film's initial top (`liquid_solver::contact::meniscus`),
//! `sphere_wetted_area_m2`, `probe_force_z_n`, minus the adhesion and
//! wetting forces the liquid receives from the sphere, and
//! `probe_impulse_z_n_s`, its time integral over every coupling step. The
//! hold is the sphere path's last knot: the values there are interpolated
//! linearly between the recorded steps around it. Single force samples
//! scatter (the surface nodes ring in the LJ well, faster than the steps
//! are recorded), so the probe forces reported are means over spans from
//! the impulse: the first [`HOLD_WINDOW_S`] after the stop, the last
//! tenth of the run, and the whole hold.

use interface::exchange::Observables;
use serde::Serialize;
use std::path::Path;

/// The span after the stop over which the probe force at the hold is
/// averaged, s.
pub const HOLD_WINDOW_S: f64 = 2e-12;

/// What a probe-tip run reports.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct TipSummary {
    /// Time the sphere stops (its path's last knot), s.
    pub hold_time_s: f64,
    /// Meniscus height above the film's initial top when the sphere stops, m
    /// (null when the run ends before).
    pub meniscus_height_at_hold_m: Option<f64>,
    /// Meniscus height at the end of the run, m.
    pub meniscus_height_final_m: f64,
    /// Highest meniscus recorded after the hold, m (null before it).
    pub meniscus_height_max_after_hold_m: Option<f64>,
    /// The rate of rise over the last tenth of the run after the hold
    /// (least-squares slope), m/s: how far from equilibrium the end is.
    pub meniscus_rate_final_m_per_s: Option<f64>,
    /// Probe force (z) when the sphere stops: its mean over the first
    /// [`HOLD_WINDOW_S`] of the hold, N (negative: pulled down).
    pub probe_force_z_at_hold_n: Option<f64>,
    /// Probe force (z) at the end: its mean over the last tenth of the hold, N.
    pub probe_force_z_final_n: Option<f64>,
    /// Mean probe force (z) from the hold to the end, N.
    pub probe_force_z_mean_after_hold_n: Option<f64>,
    /// The recorded force sample nearest after the stop, N (scatters; see
    /// the module docs).
    pub probe_force_z_sample_at_hold_n: Option<f64>,
    /// Wetted area of the sphere when it stops, m^2.
    pub sphere_wetted_area_at_hold_m2: Option<f64>,
    /// Wetted area of the sphere at the end, m^2.
    pub sphere_wetted_area_final_m2: f64,
}

/// The recorded series of a probe-tip run.
#[derive(Clone, Debug, Default)]
pub struct TipTracker {
    hold_time_s: f64,
    t: Vec<f64>,
    height: Vec<f64>,
    force: Vec<f64>,
    impulse: Vec<f64>,
    area: Vec<f64>,
}

impl TipTracker {
    /// A tracker for a sphere that stops at `hold_time_s`.
    pub fn new(hold_time_s: f64) -> Self {
        Self {
            hold_time_s,
            ..Default::default()
        }
    }

    /// Takes one recorded step's liquid observables at time `t` (s).
    pub fn observe(&mut self, t: f64, liquid: &Observables) {
        let get = |k: &str| liquid.get(k).copied().unwrap_or(f64::NAN);
        self.t.push(t);
        self.height.push(get("meniscus_height_m"));
        self.force.push(get("probe_force_z_n"));
        self.impulse.push(get("probe_impulse_z_n_s"));
        self.area.push(get("sphere_wetted_area_m2"));
    }

    fn at(&self, y: &[f64], t: f64) -> Option<f64> {
        let i = self.t.iter().position(|&x| x >= t)?;
        if i == 0 {
            return Some(y[0]);
        }
        let (t0, t1) = (self.t[i - 1], self.t[i]);
        let s = if t1 > t0 { (t - t0) / (t1 - t0) } else { 1.0 };
        Some(y[i - 1] + (y[i] - y[i - 1]) * s)
    }

    /// The summary after the last recorded step.
    pub fn finish(&self) -> TipSummary {
        let last = |y: &[f64]| y.last().copied().unwrap_or(f64::NAN);
        let hold = self.hold_time_s;
        let after: Vec<usize> = (0..self.t.len()).filter(|&i| self.t[i] >= hold).collect();
        let max_after = after.iter().map(|&i| self.height[i]).filter(|h| h.is_finite()).reduce(f64::max);
        let end = last(&self.t);
        let tail: Vec<usize> = after
            .iter()
            .copied()
            .filter(|&i| self.t[i] >= end - 0.1 * (end - hold) && self.height[i].is_finite())
            .collect();
        let rate = (tail.len() >= 3)
            .then(|| crate::fit::slope(tail.iter().map(|&i| (self.t[i], self.height[i]))))
            .flatten();
        // The mean force over [a, b] from the impulse (interpolated).
        let mean = |a: f64, b: f64| -> Option<f64> {
            (b > a && b <= end)
                .then(|| Some((self.at(&self.impulse, b)? - self.at(&self.impulse, a)?) / (b - a)))
                .flatten()
        };
        TipSummary {
            hold_time_s: hold,
            probe_force_z_mean_after_hold_n: mean(hold, end),
            probe_force_z_sample_at_hold_n: after.first().map(|&i| self.force[i]),
            meniscus_height_at_hold_m: self.at(&self.height, hold),
            meniscus_height_final_m: last(&self.height),
            meniscus_height_max_after_hold_m: max_after,
            meniscus_rate_final_m_per_s: rate,
            probe_force_z_at_hold_n: mean(hold, hold + HOLD_WINDOW_S),
            probe_force_z_final_n: mean(end - 0.1 * (end - hold), end),
            sphere_wetted_area_at_hold_m2: self.at(&self.area, hold),
            sphere_wetted_area_final_m2: last(&self.area),
        }
    }

    /// Writes the meniscus height (nm) and the probe force (nN) against
    /// time (ns) as PNG line plots to `height_png` and `force_png`
    /// (recorded steps without a contact line are left out of the line).
    /// The force plot shows the samples (grey) and the mean force over each
    /// interval between recorded steps from the impulse (blue).
    pub fn plot(&self, height_png: &Path, force_png: &Path) -> anyhow::Result<()> {
        let finite = |x: &[f64], y: &[f64], scale: f64| -> (Vec<f64>, Vec<f64>) {
            x.iter()
                .zip(y)
                .filter(|(a, v)| a.is_finite() && v.is_finite())
                .map(|(a, v)| (a * 1e9, v * scale))
                .unzip()
        };
        let (x, y) = finite(&self.t, &self.height, 1e9);
        if x.len() >= 2 {
            let s = crate::plot::Series {
                x: &x,
                y: &y,
                colour: [20, 80, 200],
            };
            crate::plot::plot(height_png, "meniscus height on the tip", "time_ns", "height_nm", &[s], false)?;
        }
        let (xs, ys) = finite(&self.t, &self.force, 1e9);
        let mid: Vec<f64> = self.t.windows(2).map(|w| 0.5 * (w[0] + w[1])).collect();
        let means: Vec<f64> = self
            .t
            .windows(2)
            .zip(self.impulse.windows(2))
            .map(|(t, i)| if t[1] > t[0] { (i[1] - i[0]) / (t[1] - t[0]) } else { f64::NAN })
            .collect();
        let (xm, ym) = finite(&mid, &means, 1e9);
        if xs.len() >= 2 && xm.len() >= 2 {
            let samples = crate::plot::Series {
                x: &xs,
                y: &ys,
                colour: [170, 170, 170],
            };
            let mean = crate::plot::Series {
                x: &xm,
                y: &ym,
                colour: [20, 80, 200],
            };
            crate::plot::plot(
                force_png,
                "probe force z on the tip",
                "time_ns",
                "force_nN",
                &[samples, mean],
                false,
            )?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hold_values_interpolate_and_the_tail_rate_is_fitted() {
        let mut t = TipTracker::new(0.05e-9);
        for k in 0..=100 {
            let time = k as f64 * 1e-12;
            let mut o = Observables::new();
            // Rises linearly at 10 m/s, force proportional to the height.
            o.insert("meniscus_height_m".into(), 10.0 * time);
            o.insert("probe_force_z_n".into(), -time);
            o.insert("probe_impulse_z_n_s".into(), -0.5 * time * time);
            o.insert("sphere_wetted_area_m2".into(), 2.0 * time);
            t.observe(time, &o);
        }
        let s = t.finish();
        assert!((s.meniscus_height_at_hold_m.unwrap() - 0.5e-9).abs() < 1e-21);
        // Force -t: its mean over 50..52 ps is -51 ps x 1 N/s.
        assert!((s.probe_force_z_at_hold_n.unwrap() + 0.051e-9).abs() < 1e-21);
        assert!((s.probe_force_z_final_n.unwrap() + 0.0975e-9).abs() < 1e-21);
        assert!((s.meniscus_height_final_m - 1e-9).abs() < 1e-21);
        assert!((s.meniscus_rate_final_m_per_s.unwrap() - 10.0).abs() < 1e-9);
        assert!((s.meniscus_height_max_after_hold_m.unwrap() - 1e-9).abs() < 1e-21);
        // The force's mean from 50 to 100 ps: -75 ps x 1 N/s.
        assert!((s.probe_force_z_mean_after_hold_n.unwrap() + 0.075e-9).abs() < 1e-21);
        assert_eq!(s.probe_force_z_sample_at_hold_n, Some(-0.05e-9));
    }
}
