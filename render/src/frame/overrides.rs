//! Inter-object visibility overrides (nsi-spec §F.6): an attributes node connected to
//! another's `visibility` with a `value` makes that value hold for rays leaving the
//! objects that carry the first node (the ghost seen only in the mirror). Instances that
//! carry the same receivers form a source group; rays leaving them carry the group in
//! their query mask, and each instance with overrides gets, per group, the mask those
//! rays see it with.

use std::collections::HashMap;

use nodal_engine::snapshot::RenderSnapshot;

use super::shading::{visibility_mask, visibility_mask_from};

/// A snapshot's overrides, by instance index.
#[derive(Debug, Default, PartialEq)]
pub struct Overrides {
    /// The query-mask bits of each instance's source group (0: none).
    pub source: Vec<u32>,
    /// Instance index → the mask rays of group `g` see it with, at `g - 1`.
    pub masks: HashMap<u32, Box<[u32]>>,
}

/// The overrides of `snap` (none, cheaply, in a scene without `value` connections).
pub fn overrides(snap: &RenderSnapshot) -> Overrides {
    let mut groups: Vec<&[nodal_engine::Entity]> = Vec::new();
    let mut source = vec![0; snap.instances.len()];
    for (i, inst) in snap.instances.iter().enumerate() {
        if inst.carries.is_empty() {
            continue;
        }
        let g = match groups.iter().position(|g| **g == *inst.carries) {
            Some(g) => g,
            None => {
                groups.push(&inst.carries);
                groups.len() - 1
            }
        };
        source[i] = crate::accel::source_bits(g as u32 + 1);
    }
    let mut masks = HashMap::new();
    if !groups.is_empty() {
        for (i, inst) in snap.instances.iter().enumerate() {
            let conditional = inst.attributes.iter().any(|(name, r)| {
                name.as_bytes().starts_with(b"visibility") && !r.conditional.is_empty()
            });
            if !conditional {
                continue;
            }
            let base = visibility_mask(&inst.attributes);
            let row: Box<[u32]> = groups
                .iter()
                .map(|g| visibility_mask_from(&inst.attributes, g))
                .collect();
            if row.iter().any(|&m| m != base) {
                masks.insert(i as u32, row);
            }
        }
    }
    Overrides { source, masks }
}
