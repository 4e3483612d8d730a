//! The one error type of scene input: every message names the key, the
//! value and what to write instead.

use std::path::PathBuf;

/// Errors from reading or validating a scene (or a command-line flag that
/// overrides a scene key).
#[derive(Debug, thiserror::Error)]
pub enum SceneError {
    /// The file could not be read.
    #[error("cannot read scene file {path}: {error}")]
    Io {
        /// The scene path as given.
        path: PathBuf,
        /// The underlying error.
        error: std::io::Error,
    },
    /// Malformed TOML, an unknown key, or a value of the wrong type.
    #[error("{path}: {message}")]
    Parse {
        /// The scene path (or the origin given for a string, e.g. `embedded scene`).
        path: String,
        /// The parser's message (names the key, and the line where known).
        message: String,
    },
    /// A key that this scene needs is missing.
    #[error("missing key `{key}`: {why}")]
    Missing {
        /// Dotted key path, e.g. `liquid.radius_m`.
        key: String,
        /// Why it is needed and what to write.
        why: String,
    },
    /// A value outside its valid range.
    #[error("`{key}` = {value} is out of range: expected {range}")]
    OutOfRange {
        /// Dotted key path (with the command-line flag that set it, if any).
        key: String,
        /// The offending value as written.
        value: String,
        /// The valid range, in words with units.
        range: String,
    },
    /// A key that does not apply to this kind of part.
    #[error("`{key}` does not apply here: {why}")]
    NotApplicable {
        /// Dotted key path.
        key: String,
        /// Why, and what to do instead.
        why: String,
    },
    /// A referenced mesh file does not exist or does not parse.
    #[error("`{key}`: mesh file {path}: {message}")]
    MeshFile {
        /// Dotted key path.
        key: String,
        /// The resolved path.
        path: PathBuf,
        /// What went wrong.
        message: String,
    },
    /// The scene is valid but would need more memory than the machine has.
    #[error("{what} would need about {need_gib:.1} GiB of memory, but {available_gib:.1} GiB are available: {advice}")]
    TooLarge {
        /// What is too large (names the keys).
        what: String,
        /// Estimated need, GiB.
        need_gib: f64,
        /// Available memory, GiB.
        available_gib: f64,
        /// What to change.
        advice: String,
    },
}

impl SceneError {
    /// The dotted key the error is about, if it names one.
    pub fn key(&self) -> Option<&str> {
        match self {
            SceneError::Missing { key, .. }
            | SceneError::OutOfRange { key, .. }
            | SceneError::NotApplicable { key, .. }
            | SceneError::MeshFile { key, .. } => Some(key),
            _ => None,
        }
    }

    /// The same error with `note` appended to its key (e.g. the flag that set it).
    pub(crate) fn with_key_note(mut self, note: &str) -> Self {
        if let SceneError::Missing { key, .. }
        | SceneError::OutOfRange { key, .. }
        | SceneError::NotApplicable { key, .. }
        | SceneError::MeshFile { key, .. } = &mut self
        {
            key.push_str(note);
        }
        self
    }
}
