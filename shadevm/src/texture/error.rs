//! The one error type of the texture system.

use std::fmt;

/// A lookup or load failure. Cloneable because a file that failed to load keeps its error
/// and hands a copy to every later lookup instead of retrying (and re-reporting) each time.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct TextureError {
    /// The path as the shader named it.
    pub path: String,
    /// What went wrong, for a human.
    pub reason: String,
}

impl TextureError {
    pub(crate) fn new(path: &str, reason: impl Into<String>) -> Self {
        Self {
            path: path.to_owned(),
            reason: reason.into(),
        }
    }
}

impl fmt::Display for TextureError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "texture \"{}\": {}", self.path, self.reason)
    }
}

impl std::error::Error for TextureError {}
