//! Errors of the solid solver. Every message names the key, value or range
//! (configuration errors) or the step, element, position and stable time step
//! (instabilities), so a user can act on it.

/// Errors of the solid-solver library.
#[derive(Debug, thiserror::Error)]
pub enum SolidError {
    /// A value handed to the library outside its range (scene values are
    /// checked when the scene is read; this is for direct library use).
    #[error("{what} = {value} is out of range: expected {range}")]
    Input {
        /// What the value is.
        what: String,
        /// The offending value as written.
        value: String,
        /// The valid range, with units.
        range: String,
    },
    /// A mesh set the configuration names is not in the mesh.
    #[error("the substrate mesh has no {what} set `{name}` (it has: {available})")]
    MissingSet {
        /// "node" or "face".
        what: &'static str,
        /// The requested name.
        name: String,
        /// The names that exist, comma separated.
        available: String,
    },
    /// The mesh is unusable (inverted element, bad connectivity).
    #[error("substrate mesh: {0}")]
    Mesh(#[from] fem::MeshError),
    /// A step made the model unstable; the run must stop (exit code 3).
    #[error("{0}")]
    Unstable(Box<interface::guard::Instability>),
    /// The static (Newton) solver did not converge or met a singular matrix.
    #[error("static solve: {0}")]
    Static(String),
    /// Per-node or per-point data of the wrong length.
    #[error(transparent)]
    Length(#[from] interface::exchange::LengthMismatch),
    /// An operation the substrate kind does not support.
    #[error("substrate kind `{kind}` does not support {what}")]
    Unsupported {
        /// The substrate kind.
        kind: &'static str,
        /// The operation.
        what: &'static str,
    },
    /// The adhesion law rejected its input (penetration, bad geometry).
    #[error("adhesion: {0}")]
    Adhesion(#[from] interface::adhesion::AdhesionError),
    /// Writing a VTK frame failed.
    #[error(transparent)]
    Vtk(#[from] fem::vtk::VtkError),
    /// Reading the scene failed.
    #[error(transparent)]
    Scene(#[from] interface::scene::SceneError),
    /// Writing run output failed (or the output directory is in use).
    #[error(transparent)]
    Output(#[from] run_output::OutputError),
    /// Writing output failed.
    #[error("cannot write {path}: {error}")]
    Io {
        /// The file or directory.
        path: std::path::PathBuf,
        /// The underlying error.
        error: std::io::Error,
    },
}

impl SolidError {
    /// An input error for `what`.
    pub fn input(what: &str, value: impl std::fmt::Display, range: &str) -> Self {
        SolidError::Input {
            what: what.into(),
            value: value.to_string(),
            range: range.into(),
        }
    }

    /// True for instabilities (the binary exits with code 3 on these).
    pub fn is_instability(&self) -> bool {
        matches!(self, SolidError::Unstable(_))
    }
}
