//! The attribute definitions one node contributes at its level of a path: its own
//! attributes nodes, then those of the sets it is a direct member of.

use crate::attributes::{Attr, Attributes};
use crate::connection::{incoming, outgoing};
use crate::node::{Node, NodeType};
use crate::resolve::{Candidate, Value};
use bevy_ecs::prelude::*;
use nodal_nsi::{NsiStr, Type};

/// The attributes nodes feeding `node` at its own level, in precedence order (see
/// `Rank::position`). Only `attributes` nodes are sources; anything else connected there
/// is ignored.
pub fn attribute_sources(world: &World, node: Entity) -> Vec<Entity> {
    let is = |e: Entity, ty: NodeType| world.get::<Node>(e).is_some_and(|n| n.ty == ty);
    let feeding = |n: Entity| {
        incoming(world, n, Some(b"geometryattributes"))
            .into_iter()
            .map(|l| l.from)
            .filter(|&a| is(a, NodeType::Attributes))
    };
    let mut v: Vec<Entity> = feeding(node).collect();
    for membership in outgoing(world, node, Some(b"members")) {
        if is(membership.to, NodeType::Set) {
            v.extend(feeding(membership.to));
        }
    }
    v
}

/// `ATTR.priority` counts only when it is exactly one `int`; anything else ranks at 0.
fn priority_of(attrs: &Attributes, name: &[u8]) -> i32 {
    let mut key = name.to_vec();
    key.extend_from_slice(b".priority");
    match attrs.0.get(key.as_slice()) {
        Some(Attr::Static(a)) if a.ty() == Type::Integer && !a.is_array() && a.count() == 1 => {
            a.as_i32().map_or(0, |v| v[0])
        }
        _ => 0,
    }
}

/// The definitions that one attributes node makes, at source position `index`.
pub fn candidates_of(world: &World, attributes_node: Entity, index: u32, out: &mut Vec<Candidate>) {
    let empty = Attributes::default();
    let attrs = world.get::<Attributes>(attributes_node).unwrap_or(&empty);
    let links = incoming(world, attributes_node, None);
    // A connected value (not a `value` override, which is conditional) defines the
    // attribute too: `surfaceshader.priority` next to a connected shader is not alone.
    let connected = |base: &[u8]| {
        links
            .iter()
            .any(|l| l.conn.value.is_none() && l.conn.to_attr.as_bytes() == base)
    };
    for (name, attr) in &attrs.0 {
        let bytes = name.as_bytes();
        if let Some(base) = bytes.strip_suffix(b".priority") {
            if !attrs.0.contains_key(base) && !connected(base) && !base.is_empty() {
                out.push(Candidate {
                    name: NsiStr::new(base),
                    value: Value::Default,
                    from: attributes_node,
                    priority: priority_of(attrs, base),
                    connection: false,
                    position: (index, 0),
                    receiver: None,
                });
            }
            continue;
        }
        out.push(Candidate {
            name: name.clone(),
            value: Value::Attr(attr.clone()),
            from: attributes_node,
            priority: priority_of(attrs, bytes),
            connection: false,
            position: (index, 0),
            receiver: None,
        });
    }
    for link in links {
        if link.conn.to_attr.is_empty() {
            continue;
        }
        let (value, receiver) = match &link.conn.value {
            Some(v) => (Value::Attr(Attr::Static(v.clone())), Some(link.from)),
            None => (Value::Connected(link.from), None),
        };
        out.push(Candidate {
            name: link.conn.to_attr.clone(),
            value,
            from: attributes_node,
            priority: link.conn.priority,
            connection: true,
            position: (index, link.conn.seq),
            receiver,
        });
    }
}

/// Every definition `node` contributes at its level.
pub fn local_candidates(world: &World, node: Entity) -> Vec<Candidate> {
    let mut out = Vec::new();
    for (i, a) in attribute_sources(world, node).into_iter().enumerate() {
        candidates_of(world, a, i as u32, &mut out);
    }
    out
}
