//! Range checks and the valid ranges of scene values.

use super::SceneError;

/// Valid ranges, in SI units. Wide enough for nanometre to micrometre
/// wetting, narrow enough to catch unit mistakes (a 5 m droplet, a density in g/cm³).
pub mod limits {
    /// Liquid or substrate length scale, m: 0.1 nm to 100 µm.
    pub const LENGTH_M: (f64, f64) = (1e-10, 1e-4);
    /// Mass density, kg/m³.
    pub const DENSITY: (f64, f64) = (10.0, 1e5);
    /// Dynamic viscosity, Pa s.
    pub const VISCOSITY: (f64, f64) = (1e-7, 1e4);
    /// Bulk or Young's modulus, Pa.
    pub const MODULUS: (f64, f64) = (1e3, 1e13);
    /// Liquid–gas surface tension, N/m.
    pub const GAMMA_GL: (f64, f64) = (1e-4, 10.0);
    /// Magnitude of a surface Lamé constant or surface tension of the solid, N/m.
    pub const SURFACE_PARAM: f64 = 1e3;
    /// LJ sigma, m.
    pub const SIGMA: (f64, f64) = (1e-11, 1e-8);
    /// LJ epsilon, J.
    pub const EPSILON: (f64, f64) = (1e-24, 1e-17);
    /// Number density, 1/m³.
    pub const BETA: (f64, f64) = (1e25, 1e31);
    /// Time step, s.
    pub const DT: (f64, f64) = (1e-19, 1e-6);
    /// End time, s.
    pub const END_TIME: (f64, f64) = (1e-16, 1.0);
    /// Mesh divisions per direction.
    pub const DIVISIONS: (usize, usize) = (1, 200);
    /// Worker threads (0: all cores).
    pub const THREADS: (usize, usize) = (0, 1024);
    /// Peer timeout, s.
    pub const PEER_TIMEOUT_S: (f64, f64) = (0.05, 3600.0);
    /// Longest scene name, characters.
    pub const NAME_LEN: usize = 64;
}

/// A number as a person writes it: plain for ordinary magnitudes, else
/// scientific (`180`, `0.34`, `5e-9`).
pub fn fmt_num(v: f64) -> String {
    if v == 0.0 || (1e-3..1e5).contains(&v.abs()) {
        format!("{v}")
    } else {
        format!("{v:e}")
    }
}

/// Checks `lo <= v <= hi` (and finiteness) for a key, with `unit` in the message.
pub(crate) fn check_range(key: &str, v: f64, lo: f64, hi: f64, unit: &str) -> Result<f64, SceneError> {
    if v.is_finite() && v >= lo && v <= hi {
        Ok(v)
    } else {
        Err(SceneError::OutOfRange {
            key: key.into(),
            value: fmt_num(v),
            range: format!("{} to {} {unit}", fmt_num(lo), fmt_num(hi)),
        })
    }
}

/// [`check_range`] on a pair `(lo, hi)`.
pub(crate) fn in_range(key: &str, v: f64, (lo, hi): (f64, f64), unit: &str) -> Result<f64, SceneError> {
    check_range(key, v, lo, hi, unit)
}

/// Checks the magnitude of every component of a vector.
pub(crate) fn magnitudes(key: &str, v: [f64; 3], hi: f64, unit: &str) -> Result<[f64; 3], SceneError> {
    for (i, c) in v.iter().enumerate() {
        check_range(&format!("{key}[{i}]"), c.abs(), 0.0, hi, &format!("{unit} (magnitude)"))?;
    }
    Ok(v)
}

/// Checks that every division count lies in [`limits::DIVISIONS`].
pub(crate) fn divisions<const N: usize>(key: &str, d: [usize; N], what: &str) -> Result<[usize; N], SceneError> {
    let (lo, hi) = limits::DIVISIONS;
    if d.iter().all(|&n| (lo..=hi).contains(&n)) {
        Ok(d)
    } else {
        Err(SceneError::OutOfRange {
            key: key.into(),
            value: format!("{d:?}"),
            range: format!("{what}, each {lo} to {hi}"),
        })
    }
}

/// A `Missing` error for `key`.
pub(crate) fn missing(key: &str, why: &str) -> SceneError {
    SceneError::Missing {
        key: key.into(),
        why: why.into(),
    }
}

/// A `NotApplicable` error for `key`.
pub(crate) fn not_applicable(key: &str, why: &str) -> SceneError {
    SceneError::NotApplicable {
        key: key.into(),
        why: why.into(),
    }
}
