//! The `instances` node: `sourcemodels` × `transformationmatrices`, selected by
//! `modelindices` and filtered by `disabledinstances`.

use crate::attributes::{Attr, Attributes};
use crate::connection::incoming;
use crate::xform::matrix_at;
use bevy_ecs::prelude::*;
use glam::DMat4;
use nodal_nsi::Type;

/// One rendered element of an `instances` node.
#[derive(Clone, Debug)]
pub struct Element {
    pub index: u32,
    pub model: Entity,
    pub matrix: DMat4,
}

/// Expands an `instances` node. Problems are returned as messages for the caller to
/// report; the elements that are well-formed are kept.
pub fn expand(world: &World, node: Entity) -> (Vec<Element>, Vec<String>) {
    let mut problems = Vec::new();
    let empty = Attributes::default();
    let attrs = world.get::<Attributes>(node).unwrap_or(&empty);
    let models = incoming(world, node, Some(b"sourcemodels"));
    let matrices = match attrs.get("transformationmatrices") {
        Some(attr @ (Attr::Static(_) | Attr::Samples(_))) => {
            let a = attr.first();
            if matches!(a.ty(), Type::DoubleMatrix | Type::Matrix) {
                (0..a.count() * a.array_length())
                    .filter_map(|i| matrix_at(a, i))
                    .collect()
            } else {
                problems.push(format!(
                    "\"transformationmatrices\" must be doublematrix data, got {}",
                    a.ty()
                ));
                Vec::new()
            }
        }
        None => Vec::new(),
    };
    let ints = |name: &str| -> Option<Vec<i32>> {
        attrs
            .get(name)
            .and_then(|a| a.first().as_i32().map(<[i32]>::to_vec))
    };
    let model_indices = ints("modelindices");
    if let Some(mi) = &model_indices
        && mi.len() != matrices.len()
    {
        problems.push(format!(
            "\"modelindices\" has {} values for {} instances; missing ones use model 0",
            mi.len(),
            matrices.len()
        ));
    }
    let disabled: std::collections::HashSet<i32> = ints("disabledinstances")
        .unwrap_or_default()
        .into_iter()
        .collect();
    let model_for = |wanted: i32| -> Option<Entity> {
        if models.len() == 1
            && (models[0].conn.index.is_none() || models[0].conn.index == Some(wanted))
        {
            return Some(models[0].from);
        }
        models
            .iter()
            .find(|l| l.conn.index.unwrap_or(0) == wanted)
            .map(|l| l.from)
    };
    let mut out = Vec::new();
    let mut unmatched = 0usize;
    for (i, m) in matrices.into_iter().enumerate() {
        let idx = i as u32;
        if disabled.contains(&(i as i32)) {
            continue;
        }
        let wanted = model_indices
            .as_ref()
            .and_then(|v| v.get(i).copied())
            .unwrap_or(0);
        if wanted < 0 {
            continue;
        }
        match model_for(wanted) {
            Some(model) => out.push(Element {
                index: idx,
                model,
                matrix: m,
            }),
            None => unmatched += 1,
        }
    }
    if unmatched > 0 && !models.is_empty() {
        problems.push(format!(
            "{unmatched} instance(s) select a model index that no \"sourcemodels\" connection has"
        ));
    }
    (out, problems)
}
