//! What a decoder says when it replaces a bad or missing value by a default.

use std::fmt;

/// A recoverable problem in one attribute: the decoder used a default and went on.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Warning {
    /// The NSI attribute name, e.g. `"resolution"` or `"filterwidth"`.
    pub attribute: &'static str,
    pub message: String,
}

impl Warning {
    pub fn new(attribute: &'static str, message: impl Into<String>) -> Self {
        Self {
            attribute,
            message: message.into(),
        }
    }
}

impl fmt::Display for Warning {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}: {}", self.attribute, self.message)
    }
}
