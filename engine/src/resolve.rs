//! Attribute resolution per instance path: the ranking rule and the merge of one path level.

use crate::attributes::Attr;
use bevy_ecs::entity::Entity;
use nodal_nsi::NsiStr;
use std::cmp::Ordering;
use std::collections::BTreeMap;
use std::sync::Arc;

/// Where one definition of an attribute stands among all definitions on a path.
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub struct Rank {
    /// `ATTR.priority` on the attributes node, or the connection's `priority` for
    /// connection-valued attributes (`surfaceshader`, …) and `value` overrides.
    pub priority: i32,
    /// The definition is a connection (an override or a connected value).
    pub connection: bool,
    /// `visibility.<ray>` rather than the general `visibility`.
    pub specific: bool,
    /// Depth of the path level that defines it: `.root` is 0, the geometry is deepest.
    pub depth: u32,
    /// Order among the sources of one level: the node's own attributes nodes in connection
    /// order, then the sets it belongs to in membership order; then connection creation
    /// order within one attributes node. Smaller is earlier.
    pub position: (u32, u64),
}

/// The ranking of two definitions of one attribute on one path. `Greater` means `a` wins.
///
/// The rule (NSI manual §attributes, refined by renders with 3Delight):
/// 1. the higher priority wins;
/// 2. at equal priority, a connection (an override carrying `value`, or a connected value
///    such as a `surfaceshader`) beats a plain attribute;
/// 3. then the specific `visibility.<ray>` beats the general `visibility`;
/// 4. then the definition closer to the geometry (deeper on the path) wins;
/// 5. then the one connected first wins (own attributes nodes before sets, sets in
///    membership order, connections in creation order).
pub fn rank_order(a: &Rank, b: &Rank) -> Ordering {
    a.priority
        .cmp(&b.priority)
        .then(a.connection.cmp(&b.connection))
        .then(a.specific.cmp(&b.specific))
        .then(a.depth.cmp(&b.depth))
        .then(b.position.cmp(&a.position))
}

/// What a definition sets.
#[derive(Clone, Debug)]
pub enum Value {
    Attr(Attr),
    /// A connection-valued attribute: the handle of the connected node.
    Connected(Entity),
    /// A lone `ATTR.priority` defines ATTR at its default value.
    Default,
}

impl PartialEq for Value {
    fn eq(&self, other: &Value) -> bool {
        match (self, other) {
            (Value::Attr(a), Value::Attr(b)) => a.bit_eq(b),
            (Value::Connected(a), Value::Connected(b)) => a == b,
            (Value::Default, Value::Default) => true,
            _ => false,
        }
    }
}

/// One definition found at one level of a path, before its depth is known.
#[derive(Clone, Debug, PartialEq)]
pub struct Candidate {
    pub name: NsiStr,
    pub value: Value,
    /// The node that defines it (an attributes node, or the source of a connection).
    pub from: Entity,
    pub priority: i32,
    pub connection: bool,
    pub position: (u32, u64),
    /// For inter-object overrides: the receiving attributes node; rays leaving objects
    /// that carry it see this value.
    pub receiver: Option<Entity>,
}

#[derive(Clone, Debug, PartialEq)]
pub struct Winner {
    pub value: Value,
    pub from: Entity,
    pub rank: Rank,
}

/// The resolution of one attribute name on one path.
#[derive(Clone, Debug, PartialEq, Default)]
pub struct Resolved {
    /// The winner for every ray, if any unconditional definition exists.
    pub winner: Option<Winner>,
    /// Overrides that beat the winner for rays leaving objects carrying the receiver,
    /// sorted by receiver.
    pub conditional: Vec<(Entity, Winner)>,
}

/// All resolved attributes of one path, shared between paths that add nothing.
pub type ResolvedSet = BTreeMap<NsiStr, Resolved>;

fn beats(a: &Rank, b: Option<&Winner>) -> bool {
    b.is_none_or(|w| rank_order(a, &w.rank) == Ordering::Greater)
}

/// The resolved set of a path: its parent's, overridden by the definitions of its own level.
pub fn merge(parent: &Arc<ResolvedSet>, local: &[Candidate], depth: u32) -> Arc<ResolvedSet> {
    if local.is_empty() {
        return parent.clone();
    }
    let mut set = (**parent).clone();
    for c in local {
        let rank = Rank {
            priority: c.priority,
            connection: c.connection,
            specific: false,
            depth,
            position: c.position,
        };
        let w = Winner {
            value: c.value.clone(),
            from: c.from,
            rank,
        };
        let r = set.entry(c.name.clone()).or_default();
        match c.receiver {
            None => {
                if beats(&rank, r.winner.as_ref()) {
                    r.conditional
                        .retain(|(_, cw)| rank_order(&cw.rank, &rank) == Ordering::Greater);
                    r.winner = Some(w);
                }
            }
            Some(receiver) => {
                if !beats(&rank, r.winner.as_ref()) {
                    continue;
                }
                match r.conditional.binary_search_by_key(&receiver, |(e, _)| *e) {
                    Ok(i) => {
                        if rank_order(&rank, &r.conditional[i].1.rank) == Ordering::Greater {
                            r.conditional[i].1 = w;
                        }
                    }
                    Err(i) => r.conditional.insert(i, (receiver, w)),
                }
            }
        }
    }
    Arc::new(set)
}

/// Ray types with their own `visibility.<ray>` attribute.
pub const RAY_TYPES: [&str; 10] = [
    "camera",
    "diffuse",
    "hair",
    "reflection",
    "refraction",
    "shadow",
    "specular",
    "subsurface",
    "transmission",
    "volume",
];

/// The winner of attribute `name` for rays leaving an object that carries `receivers`
/// (empty: the unconditional result). `visibility.<ray>` also weighs the general
/// `visibility`, ranked as less specific.
pub fn effective<'a>(set: &'a ResolvedSet, name: &str, receivers: &[Entity]) -> Option<&'a Winner> {
    let one = |n: &[u8], specific: bool| -> Option<(Rank, &'a Winner)> {
        let r = set.get(n)?;
        let mut best = r.winner.as_ref().map(|w| (Rank { specific, ..w.rank }, w));
        for (recv, w) in &r.conditional {
            if receivers.contains(recv) {
                let rank = Rank { specific, ..w.rank };
                if best
                    .as_ref()
                    .is_none_or(|(b, _)| rank_order(&rank, b) == Ordering::Greater)
                {
                    best = Some((rank, w));
                }
            }
        }
        best
    };
    let specific = one(name.as_bytes(), true);
    let general = name
        .strip_prefix("visibility.")
        .filter(|ray| RAY_TYPES.contains(ray))
        .and_then(|_| one(b"visibility", false));
    match (specific, general) {
        (Some(s), Some(g)) => Some(if rank_order(&s.0, &g.0) == Ordering::Less {
            g.1
        } else {
            s.1
        }),
        (s, g) => s.or(g).map(|x| x.1),
    }
}
