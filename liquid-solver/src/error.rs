//! Errors of the liquid solver.

use std::path::PathBuf;

/// Errors from building or running the liquid solver.
#[derive(Debug, thiserror::Error)]
pub enum LiquidError {
    /// The mesh is unusable (empty, inverted, no surface).
    #[error("liquid mesh: {0}")]
    Mesh(String),
    /// Per-node or per-point data of the wrong length.
    #[error(transparent)]
    Length(#[from] interface::exchange::LengthMismatch),
    /// An input outside its range (a face weight, a step).
    #[error("{0}")]
    Input(String),
    /// A step guard stopped the run (exit code 3 in the binaries).
    #[error("{0}")]
    Unstable(Box<interface::guard::Instability>),
    /// The scene does not describe what was asked (no liquid, a substrate
    /// for a standalone run), or a mesh file could not be read.
    #[error(transparent)]
    Scene(#[from] interface::scene::SceneError),
    /// The adhesion law rejected its input (a point inside a rigid partner).
    #[error("adhesion: {0}")]
    Adhesion(#[from] interface::adhesion::AdhesionError),
    /// Writing a VTK frame or collection failed.
    #[error(transparent)]
    Vtk(#[from] fem::vtk::VtkError),
    /// Writing output failed.
    #[error(transparent)]
    Output(#[from] run_output::OutputError),
    /// Writing a file failed.
    #[error("cannot write {path}: {error}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The underlying error.
        error: std::io::Error,
    },
}

impl LiquidError {
    /// True for a step-guard stop (the binary exits with code 3).
    pub fn is_instability(&self) -> bool {
        matches!(self, LiquidError::Unstable(_))
    }
}
