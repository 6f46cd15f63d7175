//! Attribute values as set by `SetAttribute` / `SetAttributeAtTime`, per node.

use bevy_ecs::prelude::*;
use nodal_nsi::{Arg, NsiStr};
use std::collections::BTreeMap;

/// One attribute: a static value, or time samples sorted by time (motion blur).
#[derive(Clone, Debug, PartialEq)]
pub enum Attr {
    Static(Arg),
    Samples(Vec<(f64, Arg)>),
}

impl Attr {
    /// The static value, or the first sample.
    pub fn first(&self) -> &Arg {
        match self {
            Attr::Static(a) => a,
            Attr::Samples(s) => &s[0].1,
        }
    }

    pub fn bit_eq(&self, other: &Attr) -> bool {
        match (self, other) {
            (Attr::Static(a), Attr::Static(b)) => a.bit_eq(b),
            (Attr::Samples(a), Attr::Samples(b)) => {
                a.len() == b.len()
                    && a.iter()
                        .zip(b)
                        .all(|((t1, x), (t2, y))| t1.to_bits() == t2.to_bits() && x.bit_eq(y))
            }
            _ => false,
        }
    }
}

/// Why `SetAttributeAtTime` refused a sample.
#[derive(Debug, PartialEq, Eq)]
pub struct SampleMismatch {
    pub existing: String,
    pub given: String,
}

/// A node's attributes by name. Sorted so that dumps and reports are deterministic.
#[derive(Component, Clone, Debug, Default)]
pub struct Attributes(pub BTreeMap<NsiStr, Attr>);

impl Attributes {
    pub fn get(&self, name: &str) -> Option<&Attr> {
        self.0.get(name.as_bytes())
    }

    /// `SetAttribute`: replaces the value and every time sample. Returns false when the
    /// new value is bitwise equal to the old one (a no-op edit).
    pub fn set(&mut self, arg: Arg) -> bool {
        let new = Attr::Static(arg.clone());
        match self.0.get(arg.name()) {
            Some(old) if old.bit_eq(&new) => false,
            _ => {
                self.0.insert(arg.name().clone(), new);
                true
            }
        }
    }

    /// `SetAttributeAtTime`: keeps samples sorted, replaces a sample at an equal time, and
    /// drops a static value. A sample whose type or array length differs from the existing
    /// samples unsets the attribute (3Delight's rule, its message E6007): the caller reports
    /// the returned mismatch.
    pub fn set_at_time(&mut self, time: f64, arg: Arg) -> Result<bool, SampleMismatch> {
        let name = arg.name().clone();
        let spec = |a: &Arg| (a.ty(), a.is_array().then_some(a.array_length()));
        let describe = |a: &Arg| {
            nodal_nsi::ascii::format_typespec(
                a.ty(),
                a.is_array().then_some(a.array_length()),
                a.flags(),
            )
        };
        match self.0.get_mut(&name) {
            Some(Attr::Samples(samples)) => {
                if spec(&samples[0].1) != spec(&arg) {
                    let existing = describe(&samples[0].1);
                    self.0.remove(&name);
                    return Err(SampleMismatch {
                        existing,
                        given: describe(&arg),
                    });
                }
                match samples.binary_search_by(|(t, _)| t.total_cmp(&time)) {
                    Ok(i) if samples[i].1.bit_eq(&arg) => Ok(false),
                    Ok(i) => {
                        samples[i].1 = arg;
                        Ok(true)
                    }
                    Err(i) => {
                        samples.insert(i, (time, arg));
                        Ok(true)
                    }
                }
            }
            _ => {
                self.0.insert(name, Attr::Samples(vec![(time, arg)]));
                Ok(true)
            }
        }
    }

    /// `DeleteAttribute`: back to the default. Returns whether anything was removed.
    pub fn delete(&mut self, name: &[u8]) -> bool {
        self.0.remove(name).is_some()
    }
}
