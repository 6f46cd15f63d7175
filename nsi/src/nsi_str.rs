//! NSI strings are bytes: handles, attribute names and string values may hold any byte
//! sequence, including invalid UTF-8, and must survive a read/write round trip unchanged.

use std::borrow::Borrow;
use std::fmt;
use std::sync::Arc;

/// An immutable, cheaply cloned byte string.
#[derive(Clone, PartialEq, Eq, Hash, PartialOrd, Ord, Default)]
pub struct NsiStr(Arc<[u8]>);

impl NsiStr {
    pub fn new(bytes: impl AsRef<[u8]>) -> Self {
        NsiStr(Arc::from(bytes.as_ref()))
    }

    pub fn as_bytes(&self) -> &[u8] {
        &self.0
    }

    /// The string as UTF-8, if it is valid UTF-8.
    pub fn to_str(&self) -> Option<&str> {
        std::str::from_utf8(&self.0).ok()
    }

    /// The string as text, with invalid bytes replaced (for messages only).
    pub fn lossy(&self) -> std::borrow::Cow<'_, str> {
        String::from_utf8_lossy(&self.0)
    }

    pub fn is_empty(&self) -> bool {
        self.0.is_empty()
    }

    pub fn len(&self) -> usize {
        self.0.len()
    }
}

impl From<&str> for NsiStr {
    fn from(s: &str) -> Self {
        NsiStr::new(s)
    }
}

impl From<String> for NsiStr {
    fn from(s: String) -> Self {
        NsiStr(Arc::from(s.into_bytes()))
    }
}

impl From<&String> for NsiStr {
    fn from(s: &String) -> Self {
        NsiStr::new(s)
    }
}

impl From<&[u8]> for NsiStr {
    fn from(s: &[u8]) -> Self {
        NsiStr::new(s)
    }
}

impl From<Vec<u8>> for NsiStr {
    fn from(s: Vec<u8>) -> Self {
        NsiStr(Arc::from(s))
    }
}

impl AsRef<[u8]> for NsiStr {
    fn as_ref(&self) -> &[u8] {
        &self.0
    }
}

impl Borrow<[u8]> for NsiStr {
    fn borrow(&self) -> &[u8] {
        &self.0
    }
}

impl PartialEq<str> for NsiStr {
    fn eq(&self, other: &str) -> bool {
        &*self.0 == other.as_bytes()
    }
}

impl PartialEq<&str> for NsiStr {
    fn eq(&self, other: &&str) -> bool {
        &*self.0 == other.as_bytes()
    }
}

impl fmt::Display for NsiStr {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.lossy())
    }
}

impl fmt::Debug for NsiStr {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "\"{}\"", self.0.escape_ascii())
    }
}
