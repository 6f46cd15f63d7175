//! Delete (plain and recursive), Rename, and the cycle check of Connect.

use crate::Engine;
use crate::connection::{incoming, outgoing};
use crate::dirty::Dirty;
use crate::node::{Handles, Node, NodeType};
use bevy_ecs::entity::Entity;
use nodal_nsi::{Arg, Code, Level, Location, NsiStr, arg::find};
use std::collections::{BTreeSet, HashMap};

impl Engine {
    fn protected(&self, e: Entity) -> bool {
        e == self.root || e == self.global
    }

    pub(crate) fn delete_call(
        &mut self,
        handle: &NsiStr,
        args: &[Arg],
        origin: Option<&Location>,
        dirty: &mut Dirty,
    ) {
        let Some(e) = self.entity(handle.as_bytes()) else {
            return self.diag(
                Level::Error,
                Code::UNKNOWN_NODE,
                origin,
                format!("Delete: there is no node \"{handle}\""),
            );
        };
        if self.protected(e) {
            return self.diag(
                Level::Error,
                Code::PROTECTED_NODE,
                origin,
                format!("Delete: \"{handle}\" cannot be deleted"),
            );
        }
        let recursive = find(args, "recursive")
            .and_then(|a| a.as_i32())
            .and_then(|v| v.first().copied())
            .unwrap_or(0)
            != 0;
        let doomed = if recursive {
            self.doomed_by(e)
        } else {
            BTreeSet::from([e])
        };
        for d in doomed {
            self.delete_node(d, dirty);
        }
    }

    /// The node and, recursively, the upstream nodes that feed only nodes being deleted.
    /// The walk does not cross a connection with `strength` > 0, never takes `.root` or
    /// `.global`, and keeps a node that also feeds something that survives.
    fn doomed_by(&self, target: Entity) -> BTreeSet<Entity> {
        let mut doomed = BTreeSet::from([target]);
        loop {
            let mut grew = false;
            let feeders: Vec<Entity> = doomed
                .iter()
                .flat_map(|&d| incoming(&self.world, d, None))
                .filter(|l| l.conn.strength <= 0)
                .map(|l| l.from)
                .collect();
            for u in feeders {
                if doomed.contains(&u) || self.protected(u) {
                    continue;
                }
                let outs = outgoing(&self.world, u, None);
                let only_doomed = outs
                    .iter()
                    .all(|l| doomed.contains(&l.to) && l.conn.strength <= 0);
                if only_doomed {
                    doomed.insert(u);
                    grew = true;
                }
            }
            if !grew {
                return doomed;
            }
        }
    }

    /// Removes a node with all its connections.
    pub(crate) fn delete_node(&mut self, e: Entity, dirty: &mut Dirty) {
        let links: Vec<_> = incoming(&self.world, e, None)
            .into_iter()
            .chain(outgoing(&self.world, e, None))
            .collect();
        for l in &links {
            self.world.despawn(l.entity);
        }
        let ty = self.type_of(e).cloned();
        for l in &links {
            self.connection_changed(l.from, l.to, l.conn.to_attr.as_bytes(), dirty);
        }
        if ty == Some(NodeType::Shader) {
            dirty.shaders.insert(e);
        }
        let handle = self.handle_of(e);
        self.world.resource_mut::<Handles>().0.remove(&handle);
        self.world.despawn(e);
        self.caches.forget(e);
        dirty.deleted += 1;
    }

    pub(crate) fn rename(
        &mut self,
        from: &NsiStr,
        to: &NsiStr,
        origin: Option<&Location>,
        dirty: &mut Dirty,
    ) {
        let Some(e) = self.entity(from.as_bytes()) else {
            return self.diag(
                Level::Error,
                Code::UNKNOWN_NODE,
                origin,
                format!("Rename: there is no node \"{from}\""),
            );
        };
        if from == to {
            return;
        }
        if self.protected(e)
            || to == nodal_nsi::ROOT
            || to == nodal_nsi::GLOBAL
            || to == nodal_nsi::ALL
        {
            return self.diag(
                Level::Error,
                Code::PROTECTED_NODE,
                origin,
                format!("Rename: \"{from}\" cannot be renamed to \"{to}\""),
            );
        }
        if let Some(existing) = self.entity(to.as_bytes()) {
            self.delete_node(existing, dirty);
        }
        let mut handles = self.world.resource_mut::<Handles>();
        handles.0.remove(from);
        handles.0.insert(to.clone(), e);
        if let Some(mut n) = self.world.get_mut::<Node>(e) {
            n.handle = to.clone();
        }
        self.caches.path_handles.clear();
        dirty.renamed += 1;
        // Handles appear in resolved results only through entities; shaders may name other
        // nodes by handle (spaces), so their networks are recompiled.
        for l in outgoing(&self.world, e, None) {
            if self.type_of(l.to) == Some(&NodeType::Shader) {
                dirty.shaders.insert(l.to);
            }
        }
    }

    /// Whether connecting `from` into `to.to_attr` closes a cycle, and the cycle if so.
    /// Hierarchy edges (`objects`, `sourcemodels`) point from child to parent; shader edges
    /// from an upstream shader to a downstream one. The edge closes a cycle when `from` is
    /// already reachable from `to` along the same kind of edges.
    pub(crate) fn would_cycle(
        &self,
        from: Entity,
        to: Entity,
        to_attr: &[u8],
    ) -> Option<Vec<Entity>> {
        let hierarchy = |a: &[u8]| a == b"objects" || a == b"sourcemodels";
        let kind_hierarchy = hierarchy(to_attr);
        let is_shader = |e: Entity| self.type_of(e) == Some(&NodeType::Shader);
        if !(kind_hierarchy || is_shader(from) && is_shader(to)) {
            return None;
        }
        // Breadth-first from `to` along outgoing edges of the same kind, looking for `from`.
        let mut came_from: HashMap<Entity, Entity> = HashMap::new();
        let mut queue = std::collections::VecDeque::from([to]);
        let mut seen = BTreeSet::from([to]);
        while let Some(n) = queue.pop_front() {
            if n == from {
                let mut cycle = vec![from];
                let mut cur = from;
                while cur != to {
                    cur = came_from[&cur];
                    cycle.push(cur);
                }
                // from → to → … → from
                cycle.reverse();
                cycle.insert(0, from);
                cycle.dedup();
                if cycle.len() == 1 {
                    cycle.push(from);
                }
                return Some(cycle);
            }
            for l in outgoing(&self.world, n, None) {
                let same_kind = if kind_hierarchy {
                    hierarchy(l.conn.to_attr.as_bytes())
                } else {
                    is_shader(l.to)
                };
                if same_kind && seen.insert(l.to) {
                    came_from.insert(l.to, n);
                    queue.push_back(l.to);
                }
            }
        }
        None
    }
}
