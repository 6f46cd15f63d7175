//! Shader networks as the renderer needs them: for each shader connected to a
//! `surfaceshader`, `displacementshader` or `volumeshader` slot, the shader nodes upstream of
//! it in dependency order with their parameter values and the connections between them.
//!
//! A network's `revision` moves whenever one of its shader nodes or connections changed
//! (the change report's `shaders_recompile`), so a renderer recompiles exactly the
//! networks that changed.

use crate::Engine;
use crate::attributes::Attributes;
use crate::connection::incoming;
use crate::node::NodeType;
use crate::resolve::{ResolvedSet, Value};
use bevy_ecs::entity::Entity;
use nodal_nsi::NsiStr;
use std::collections::{BTreeMap, HashMap};
use std::sync::Arc;

/// The attribute slots that take a shader network.
pub const SHADER_SLOTS: [&str; 3] = ["surfaceshader", "displacementshader", "volumeshader"];

#[derive(Clone, Debug)]
pub struct ShaderNodeRecord {
    pub handle: NsiStr,
    pub attributes: Arc<Attributes>,
}

/// `nodes[from].from_attr → nodes[to].to_attr`.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct ShaderLink {
    pub from: usize,
    pub from_attr: NsiStr,
    pub to: usize,
    pub to_attr: NsiStr,
}

/// A non-shader node connected to a shader parameter: the parameter receives the node's
/// handle (a string), so shaders can name other objects (e.g. as a transform space).
#[derive(Clone, Debug)]
pub struct HandleParam {
    pub node: usize,
    pub attr: NsiStr,
    pub handle: NsiStr,
    /// The world matrix of the connected node (its first path from `.root`), so a shader
    /// can use the handle as a space; `None` when it is not under `.root`.
    pub world: Option<Arc<crate::xform::Motion>>,
}

#[derive(Clone, Debug)]
pub struct NetworkRecord {
    /// The root shader node's key (its entity bits), as a renderer finds it in an
    /// instance's resolved `surfaceshader`.
    pub key: u64,
    pub root: NsiStr,
    /// Upstream first; the root is last.
    pub nodes: Vec<ShaderNodeRecord>,
    pub links: Vec<ShaderLink>,
    pub handles: Vec<HandleParam>,
    pub revision: u64,
}

/// The nodes an instance's shader slots connect to, once per definition (winner or
/// conditional override).
pub(crate) fn slot_connections(attrs: &ResolvedSet) -> impl Iterator<Item = Entity> + '_ {
    SHADER_SLOTS
        .iter()
        .filter_map(|slot| attrs.get(slot.as_bytes()))
        .flat_map(|r| r.winner.iter().chain(r.conditional.iter().map(|(_, w)| w)))
        .filter_map(|w| match w.value {
            Value::Connected(e) => Some(e),
            _ => None,
        })
}

/// The shader entity an instance's slot resolves to (its unconditional winner).
pub fn slot_shader(attrs: &ResolvedSet, slot: &str) -> Option<u64> {
    match attrs.get(slot.as_bytes())?.winner.as_ref()?.value {
        Value::Connected(e) => Some(e.to_bits()),
        _ => None,
    }
}

impl Engine {
    /// Records the networks rooted at the shaders among `slots` (what instance shader
    /// slots connect to, with their use counts), sorted by key: entities order by their
    /// bits. The type is checked here, once per node, rather than per instance.
    pub(crate) fn networks(&self, slots: &BTreeMap<Entity, usize>) -> Vec<NetworkRecord> {
        slots
            .keys()
            .filter(|&&e| self.type_of(e) == Some(&NodeType::Shader))
            .map(|&r| self.network(r))
            .collect()
    }

    fn network(&self, root: Entity) -> NetworkRecord {
        let mut order: Vec<Entity> = Vec::new();
        let mut index: HashMap<Entity, usize> = HashMap::new();
        // Iterative post-order: upstream shaders before the shaders they feed. The engine
        // refuses cyclic shader connections, and `visiting` guards against any left over.
        let mut stack = vec![(root, false)];
        let mut visiting = std::collections::HashSet::new();
        while let Some((e, expanded)) = stack.pop() {
            if index.contains_key(&e) {
                continue;
            }
            if expanded {
                index.insert(e, order.len());
                order.push(e);
                continue;
            }
            if !visiting.insert(e) {
                continue;
            }
            stack.push((e, true));
            for l in incoming(&self.world, e, None) {
                if self.type_of(l.from) == Some(&NodeType::Shader) && !index.contains_key(&l.from) {
                    stack.push((l.from, false));
                }
            }
        }
        let mut links = Vec::new();
        let mut handles = Vec::new();
        for (to, &e) in order.iter().enumerate() {
            for l in incoming(&self.world, e, None) {
                match index.get(&l.from) {
                    Some(&from) => links.push(ShaderLink {
                        from,
                        from_attr: l.conn.from_attr.clone(),
                        to,
                        to_attr: l.conn.to_attr.clone(),
                    }),
                    None => handles.push(HandleParam {
                        node: to,
                        attr: l.conn.to_attr.clone(),
                        handle: self.handle_of(l.from),
                        world: self
                            .paths
                            .paths_of(l.from)
                            .into_iter()
                            .min()
                            .map(|p| self.paths.nodes[p].world.clone()),
                    }),
                }
            }
        }
        NetworkRecord {
            key: root.to_bits(),
            root: self.handle_of(root),
            nodes: order
                .iter()
                .map(|&e| ShaderNodeRecord {
                    handle: self.handle_of(e),
                    attributes: Arc::new(
                        self.world.get::<Attributes>(e).cloned().unwrap_or_default(),
                    ),
                })
                .collect(),
            links,
            handles,
            revision: self
                .caches
                .network_revision
                .get(&root)
                .copied()
                .unwrap_or(0),
        }
    }
}
