//! The liquid mesh's quality over a run. The liquid is Lagrangian: its
//! elements follow the flow, and a drop that spreads far shears the
//! elements next to its contact line until they tangle. The smallest scaled
//! Jacobian of any element (`liquid.min_scaled_jacobian`, 1 for a brick
//! however flat, 0 for a collapsed corner) is watched at every recorded
//! step; below [`TANGLING_WARNING`] the run warns once, saying what to do,
//! and `summary.json` reports the smallest value seen and when the warning
//! started. Below zero an element's corner has folded (its map is no longer
//! one-to-one, though its Gauss points may still be positive): the run warns
//! again and the summary says when (`folded_from_s`); with
//! `liquid.stop_when_folded` the liquid stops the run there with the step
//! guard's message. The step guard stops a run whose element inverts. A
//! scene with `liquid.rezone_below_quality` rezones the mesh
//! (`liquid_solver::rezone`); the summary then counts the rezones and the
//! energy they moved.

use interface::exchange::Observables;
use serde::Serialize;

/// Scaled Jacobian below which the liquid mesh is about to tangle. The
/// freshly built drops start at 0.75 (mesh 1); the default spreading run
/// ends its 20 ps at 0.36 and passes 0.2 at 33 ps on its way to 1 ns;
/// `equilibrium-50` without its rezone and relay passes 0.2 at 43 ps and
/// reaches 0.06 by 50 ps (with them it stays above 0.24), and the 5 um drop passes it at 0.12 us (on mesh 2 at
/// 0.06 us), in the elements at the bottom corners of the cube-sphere
/// (README *The micrometre droplet*).
pub const TANGLING_WARNING: f64 = 0.2;

/// What `summary.json` reports of the liquid mesh (`liquid_mesh`).
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct MeshQualitySummary {
    /// The smallest scaled Jacobian over the recorded steps.
    pub min_scaled_jacobian: f64,
    /// When it was reached, s.
    pub min_at_s: f64,
    /// The first recorded time it was below [`TANGLING_WARNING`], s.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub below_warning_from_s: Option<f64>,
    /// The first recorded time an element's corner had folded (the smallest
    /// scaled Jacobian below zero), s: from there on the mesh's map is not
    /// one-to-one, and the figures are not those of a valid mesh.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub folded_from_s: Option<f64>,
    /// Rezones taken (`liquid.rezones`; absent without rezoning).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub rezones: Option<u32>,
    /// The kinetic and stored energy the rezones added, J (negative: removed).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub rezone_energy_change_j: Option<f64>,
    /// Against a rigid plate: what the rezones and relays changed the whole
    /// energy ledger by (kinetic, stored, surface and adhesion energy), J.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub rezone_ledger_change_j: Option<f64>,
    /// Relays of the contact line taken (`liquid.relays`; absent unless
    /// `liquid.rezone_contact_line = "relay"`; their energy is in the above).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub relays: Option<u32>,
    /// The side rows the base holds after the last relay (`liquid.relay_rows`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub relay_rows: Option<u32>,
}

impl MeshQualitySummary {
    /// The console line of a run: the smallest quality, when the warning
    /// started, and the rezones.
    pub fn line(&self) -> String {
        let mut line = format!(
            "liquid mesh: smallest scaled Jacobian {:.3} at {:.3e} s",
            self.min_scaled_jacobian, self.min_at_s
        );
        if let Some(t) = self.below_warning_from_s {
            line += &format!(", below {TANGLING_WARNING} from {t:.3e} s");
        }
        if let Some(t) = self.folded_from_s {
            line += &format!(", folded from {t:.3e} s");
        }
        if let Some(n) = self.rezones {
            line += &format!(", {n} rezones ({:.2e} J added)", self.rezone_energy_change_j.unwrap_or(0.0));
        }
        if let Some(e) = self.rezone_ledger_change_j {
            line += &format!(", the energy ledger changed by {e:.2e} J at rezones and relays");
        }
        if let (Some(n), Some(rows)) = (self.relays, self.relay_rows) {
            line += &format!(", {n} relays of the contact line (base: {rows} side rows)");
        }
        line
    }
}

/// Watches `liquid.min_scaled_jacobian` over a run (module docs).
#[derive(Clone, Debug, Default)]
pub struct QualityWatch {
    summary: Option<MeshQualitySummary>,
}

impl QualityWatch {
    /// Takes one recorded step's time, s, and the liquid's observables.
    pub fn observe(&mut self, time_s: f64, liquid: &Observables) {
        let Some(&q) = liquid.get("min_scaled_jacobian") else {
            return;
        };
        let s = self.summary.get_or_insert(MeshQualitySummary {
            min_scaled_jacobian: f64::INFINITY,
            ..Default::default()
        });
        if q < s.min_scaled_jacobian {
            (s.min_scaled_jacobian, s.min_at_s) = (q, time_s);
        }
        if let Some(&n) = liquid.get("rezones") {
            s.rezones = Some(n as u32);
            s.rezone_energy_change_j = liquid.get("rezone_energy_change_j").copied();
            s.rezone_ledger_change_j = liquid.get("rezone_ledger_change_j").copied();
        }
        if let (Some(&n), Some(&rows)) = (liquid.get("relays"), liquid.get("relay_rows")) {
            (s.relays, s.relay_rows) = (Some(n as u32), Some(rows as u32));
        }
        if q < 0.0 && s.folded_from_s.is_none() {
            s.folded_from_s = Some(time_s);
            tracing::warn!(
                min_scaled_jacobian = q,
                time_s,
                "an element of the liquid mesh has folded at a corner (scaled Jacobian below 0): its map is no \
                 longer one-to-one, so from here on the figures are not those of a valid mesh. \
                 liquid.stop_when_folded = true stops a run here with the element named"
            );
        }
        if q < TANGLING_WARNING && s.below_warning_from_s.is_none() {
            s.below_warning_from_s = Some(time_s);
            tracing::warn!(
                min_scaled_jacobian = q,
                time_s,
                "the liquid mesh is shearing towards tangling (scaled Jacobian below {TANGLING_WARNING}); the figures \
                 from here on are those of distorted elements. A smaller time step does not help, nor does a finer \
                 mesh of the same kind (the shear is the spreading's own; mesh 2 of the 5 um drop passes it sooner). \
                 A rezone (liquid.rezone_below_quality, e.g. 0.5, with liquid.rezone_smoothing = \"affine\" for \
                 the longest at the largest steps, and liquid.rezone_contact_line = \"relay\" on a cube-sphere \
                 drop so that the contact line moves through the surface mesh) delays it: read what follows as \
                 qualitative, or end the run here (time.end_time_s)"
            );
        }
    }

    /// The summary, if the liquid reported its quality.
    pub fn finish(self) -> Option<MeshQualitySummary> {
        self.summary
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_smallest_quality_and_the_first_warning_are_kept() {
        let mut w = QualityWatch::default();
        let at = |q: f64| Observables::from([("min_scaled_jacobian".to_string(), q)]);
        for (t, q) in [(0.0, 0.75), (1.0, 0.3), (2.0, 0.15), (3.0, 0.1), (4.0, 0.18)] {
            w.observe(t, &at(q));
        }
        let s = w.finish().unwrap();
        assert_eq!((s.min_scaled_jacobian, s.min_at_s, s.below_warning_from_s), (0.1, 3.0, Some(2.0)));
        assert!(QualityWatch::default().finish().is_none());
        assert_eq!(s.rezones, None);
        assert_eq!(s.folded_from_s, None, "nothing below 0");
    }

    #[test]
    fn the_first_fold_is_kept() {
        let mut w = QualityWatch::default();
        let at = |q: f64| Observables::from([("min_scaled_jacobian".to_string(), q)]);
        for (t, q) in [(0.0, 0.75), (1.0, 0.1), (2.0, 0.0), (3.0, -0.05), (4.0, 0.12), (5.0, -0.4)] {
            w.observe(t, &at(q));
        }
        let s = w.finish().unwrap();
        // 0 is a collapsed corner, not yet a fold; a rezone that lifts it does not undo the report.
        assert_eq!(
            (s.below_warning_from_s, s.folded_from_s, s.min_scaled_jacobian),
            (Some(1.0), Some(3.0), -0.4)
        );
        assert_eq!(
            s.line(),
            "liquid mesh: smallest scaled Jacobian -0.400 at 5.000e0 s, below 0.2 from 1.000e0 s, folded from 3.000e0 s"
        );
    }

    #[test]
    fn the_rezones_are_counted_from_the_last_step() {
        let mut w = QualityWatch::default();
        for (t, n, e) in [(0.0, 0.0, 0.0), (1.0, 1.0, 2e-20), (2.0, 3.0, 5e-20)] {
            let o = Observables::from([
                ("min_scaled_jacobian".to_string(), 0.5),
                ("rezones".to_string(), n),
                ("rezone_energy_change_j".to_string(), e),
                ("rezone_ledger_change_j".to_string(), 2.0 * e),
            ]);
            w.observe(t, &o);
        }
        let s = w.finish().unwrap();
        assert_eq!((s.rezones, s.rezone_energy_change_j), (Some(3), Some(5e-20)));
        assert_eq!(s.rezone_ledger_change_j, Some(1e-19));
        assert_eq!(
            s.line(),
            "liquid mesh: smallest scaled Jacobian 0.500 at 0.000e0 s, 3 rezones (5.00e-20 J added), the energy ledger changed by 1.00e-19 J at rezones and relays"
        );
    }
}
