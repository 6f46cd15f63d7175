//! Interned strings: OSL compares strings constantly (`eq`, `raytype`, space names) and
//! stores them in registers, so a string is a `StrId` and equal text means equal id.
//!
//! A group interns its constants once ([`StringTable`], immutable and shared); strings made
//! while shading (`format`, `concat`, attributes) go to a per-context overlay that is
//! cleared between shades and that looks the group's table up first, so ids stay canonical.

use std::collections::HashMap;
use std::sync::Arc;

/// An interned string. `StrId::EMPTY` is `""`.
#[derive(Copy, Clone, Debug, Default, PartialEq, Eq, Hash)]
pub struct StrId(pub u32);

impl StrId {
    pub const EMPTY: StrId = StrId(0);
}

/// The strings of one shader group, frozen when the group is built.
#[derive(Clone, Debug)]
pub struct StringTable {
    strings: Vec<Arc<str>>,
    ids: HashMap<Arc<str>, StrId>,
}

impl Default for StringTable {
    fn default() -> Self {
        let mut t = StringTable {
            strings: Vec::new(),
            ids: HashMap::new(),
        };
        t.intern("");
        t
    }
}

impl StringTable {
    pub fn intern(&mut self, s: &str) -> StrId {
        if let Some(&id) = self.ids.get(s) {
            return id;
        }
        let id = StrId(self.strings.len() as u32);
        let text: Arc<str> = Arc::from(s);
        self.strings.push(text.clone());
        self.ids.insert(text, id);
        id
    }

    pub fn find(&self, s: &str) -> Option<StrId> {
        self.ids.get(s).copied()
    }

    pub(crate) fn len(&self) -> usize {
        self.strings.len()
    }

    pub fn get(&self, id: StrId) -> Option<&Arc<str>> {
        self.strings.get(id.0 as usize)
    }
}

/// Strings created during one shade, numbered after the group's.
#[derive(Debug, Default)]
pub struct ShadeStrings {
    base: u32,
    strings: Vec<Arc<str>>,
    ids: HashMap<Arc<str>, StrId>,
}

impl ShadeStrings {
    /// Forgets the strings of the previous shade and numbers new ones after `table`'s.
    pub fn reset(&mut self, table: &StringTable) {
        self.base = table.len() as u32;
        // Most shades make no strings: clearing an empty table still walks its buckets.
        if !self.strings.is_empty() {
            self.strings.clear();
            self.ids.clear();
        }
    }

    pub fn intern(&mut self, table: &StringTable, s: &str) -> StrId {
        if let Some(id) = table.find(s) {
            return id;
        }
        if let Some(&id) = self.ids.get(s) {
            return id;
        }
        let id = StrId(self.base + self.strings.len() as u32);
        let text: Arc<str> = Arc::from(s);
        self.strings.push(text.clone());
        self.ids.insert(text, id);
        id
    }

    /// The text of `id`; an id from neither table reads as `""` (registers start at 0, so
    /// this only happens to an unwritten string, which OSL also reads as empty).
    pub fn resolve<'a>(&'a self, table: &'a StringTable, id: StrId) -> &'a str {
        if id.0 < self.base || self.base == 0 {
            return table.get(id).map(|s| &**s).unwrap_or("");
        }
        self.strings
            .get((id.0 - self.base) as usize)
            .map(|s| &**s)
            .unwrap_or("")
    }

    /// The shared text of `id`, as [`resolve_arc`](Self::resolve_arc) without the clone.
    pub fn resolve_shared<'a>(&'a self, table: &'a StringTable, id: StrId) -> &'a Arc<str> {
        let s = if id.0 < self.base || self.base == 0 {
            table.get(id)
        } else {
            self.strings.get((id.0 - self.base) as usize)
        };
        s.unwrap_or_else(|| crate::closure::arena::empty_str_ref())
    }

    pub fn resolve_arc(&self, table: &StringTable, id: StrId) -> Arc<str> {
        if id.0 < self.base || self.base == 0 {
            return table.get(id).cloned().unwrap_or_else(|| Arc::from(""));
        }
        self.strings
            .get((id.0 - self.base) as usize)
            .cloned()
            .unwrap_or_else(|| Arc::from(""))
    }
}
