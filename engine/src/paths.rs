//! The path tree: one node per distinct path from `.root` along `objects` (and
//! `sourcemodels`) connections. Every path that ends at a geometry is one render instance;
//! a geometry under two transforms has two paths.

use crate::facesets::FaceSetRecord;
use crate::resolve::ResolvedSet;
use crate::xform::Motion;
use bevy_ecs::entity::Entity;
use glam::DMat4;
use slotmap::{SlotMap, new_key_type};
use std::collections::{HashMap, HashSet};
use std::sync::Arc;

new_key_type! {
    pub struct PathId;
}

/// What a path ends at. Fixed when the path is built (a node's type never changes), so
/// that removing the paths of a node that was just deleted still counts its instances and
/// camera views.
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub enum PathKind {
    Geometry,
    Camera,
    Other,
}

pub struct PathNode {
    pub entity: Entity,
    pub kind: PathKind,
    pub parent: Option<PathId>,
    pub children: Vec<PathId>,
    pub depth: u32,
    /// Under an `instances` node: this element's index and matrix.
    pub instance: Option<(u32, DMat4)>,
    pub world: Arc<Motion>,
    pub attrs: Arc<ResolvedSet>,
    /// A mesh's facesets, resolved on top of `attrs`.
    pub facesets: Arc<[FaceSetRecord]>,
}

impl PathNode {
    /// The key that identifies a child among its siblings (paths are hash-consed by
    /// parent and key).
    pub fn key(&self) -> (Entity, Option<u32>) {
        (self.entity, self.instance.map(|(i, _)| i))
    }
}

pub struct Paths {
    pub nodes: SlotMap<PathId, PathNode>,
    pub by_entity: HashMap<Entity, HashSet<PathId>>,
    pub root: PathId,
}

impl Paths {
    pub fn new(root_entity: Entity) -> Paths {
        let mut nodes = SlotMap::with_key();
        let root = nodes.insert(PathNode {
            entity: root_entity,
            kind: PathKind::Other,
            parent: None,
            children: Vec::new(),
            depth: 0,
            instance: None,
            world: Arc::new(Motion::default()),
            attrs: Arc::new(ResolvedSet::new()),
            facesets: Arc::from([]),
        });
        let mut by_entity: HashMap<Entity, HashSet<PathId>> = HashMap::new();
        by_entity.entry(root_entity).or_default().insert(root);
        Paths {
            nodes,
            by_entity,
            root,
        }
    }

    pub fn insert(&mut self, node: PathNode) -> PathId {
        let e = node.entity;
        let id = self.nodes.insert(node);
        self.by_entity.entry(e).or_default().insert(id);
        id
    }

    /// Removes one node (not its children); returns it.
    pub fn remove(&mut self, id: PathId) -> Option<PathNode> {
        let node = self.nodes.remove(id)?;
        if let Some(set) = self.by_entity.get_mut(&node.entity) {
            set.remove(&id);
            if set.is_empty() {
                self.by_entity.remove(&node.entity);
            }
        }
        Some(node)
    }

    pub fn paths_of(&self, e: Entity) -> Vec<PathId> {
        self.by_entity
            .get(&e)
            .map(|s| s.iter().copied().collect())
            .unwrap_or_default()
    }

    pub fn is_reachable(&self, e: Entity) -> bool {
        self.by_entity.contains_key(&e)
    }

    /// The entities from `.root` to `id`, with the instance index of each level.
    pub fn chain(&self, id: PathId) -> Vec<(Entity, Option<u32>)> {
        let mut v = Vec::new();
        let mut cur = Some(id);
        while let Some(c) = cur {
            let n = &self.nodes[c];
            v.push(n.key());
            cur = n.parent;
        }
        v.reverse();
        v
    }
}
