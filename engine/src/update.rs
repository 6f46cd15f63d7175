//! The incremental update of the path tree after a batch of edits.
//!
//! 1. Structure: the children of every path of a node whose `objects`/`sourcemodels`
//!    inputs (or instance list) changed are re-synchronised; new subtrees are built,
//!    vanished ones removed.
//! 2. Geometry of reachable nodes whose attributes changed is decoded again, and the
//!    change classified as a BLAS build or refit.
//! 3. Paths of nodes whose own matrix or attribute definitions changed are recomputed in
//!    depth order; a path whose world matrix and resolved attributes come out unchanged
//!    does not touch its children (early cut-off).

use crate::change::ChangeReport;
use crate::connection::{incoming, outgoing};
use crate::dirty::Dirty;
use crate::facesets::{self, FaceSetRecord};
use crate::geometry;
use crate::instances;
use crate::node::{Node, NodeType};
use crate::paths::{PathId, PathKind, PathNode};
use crate::resolve::{Candidate, ResolvedSet, merge};
use crate::sources::local_candidates;
use crate::xform::Motion;
use crate::{Caches, Engine, GeometryState};
use bevy_ecs::entity::Entity;
use glam::DMat4;
use nodal_nsi::{Code, Level};
use std::cmp::Reverse;
use std::collections::{BTreeSet, BinaryHeap, HashMap, HashSet};
use std::sync::Arc;

type Heap = BinaryHeap<Reverse<(u32, PathId)>>;

impl Caches {
    pub(crate) fn forget(&mut self, e: Entity) {
        self.xform.remove(&e);
        self.candidates.remove(&e);
        self.instances.remove(&e);
        self.geometry.remove(&e);
    }
}

impl Engine {
    pub(crate) fn update(&mut self, dirty: Dirty, report: &mut ChangeReport) {
        report.nodes_created = dirty.created;
        report.nodes_renamed = dirty.renamed;
        report.nodes_deleted = dirty.deleted;
        report.attributes_changed = dirty.attributes_changed;
        report.connections_changed = dirty.connections_changed;
        report.cameras_changed = dirty.cameras;
        report.outputs_changed = dirty.outputs;
        report.globals_changed = dirty.globals;

        let mut candidates = dirty.candidates.clone();
        for &a in &dirty.attribute_nodes {
            if self.world.get_entity(a).is_err() {
                continue;
            }
            for l in outgoing(&self.world, a, Some(b"geometryattributes")) {
                if self.type_of(l.to) == Some(&NodeType::FaceSet) {
                    candidates.insert(l.to);
                    candidates.extend(facesets::meshes_of(&self.world, l.to));
                } else if self.type_of(l.to) == Some(&NodeType::Set) {
                    candidates.extend(
                        incoming(&self.world, l.to, Some(b"members"))
                            .into_iter()
                            .map(|m| m.from),
                    );
                } else {
                    candidates.insert(l.to);
                }
            }
        }
        for e in &dirty.xform {
            self.caches.xform.remove(e);
        }
        for e in &candidates {
            self.caches.candidates.remove(e);
        }
        for e in &dirty.structure {
            self.caches.instances.remove(e);
        }

        let mut heap = Heap::new();
        for &e in &dirty.structure {
            for p in self.paths.paths_of(e) {
                if self.paths.nodes.contains_key(p) {
                    self.sync_children(p, report, &mut heap);
                }
            }
        }
        for &e in &dirty.geometry {
            if self.paths.is_reachable(e) {
                self.decode_geometry(e, report);
            }
        }
        for &e in dirty.xform.iter().chain(&candidates) {
            for p in self.paths.paths_of(e) {
                heap.push(Reverse((self.paths.nodes[p].depth, p)));
            }
        }
        let mut done = HashSet::new();
        while let Some(Reverse((_, p))) = heap.pop() {
            if !self.paths.nodes.contains_key(p) || !done.insert(p) {
                continue;
            }
            if self.recompute(p, report) {
                for &c in &self.paths.nodes[p].children {
                    heap.push(Reverse((self.paths.nodes[c].depth, c)));
                }
            }
        }
        let roots = self.network_roots(&dirty.shaders);
        for &r in &roots {
            self.next_revision += 1;
            self.caches.network_revision.insert(r, self.next_revision);
        }
        report.shaders_recompile = roots.iter().map(|&r| self.handle_of(r)).collect();
        report.shaders_recompile.sort();
        report.blas_build.sort();
        report.blas_build.dedup();
        report.blas_refit.sort();
        report.blas_refit.dedup();
        report.blas_refit.retain(|h| !report.blas_build.contains(h));
    }

    fn local_xform(&mut self, e: Entity) -> Arc<Motion> {
        if let Some(m) = self.caches.xform.get(&e) {
            return m.clone();
        }
        let is_transform = self.type_of(e).is_some_and(NodeType::is_transform);
        let attr = self
            .world
            .get::<crate::attributes::Attributes>(e)
            .and_then(|a| a.get("transformationmatrix"));
        let m = match (is_transform, attr) {
            (true, Some(attr)) => match Motion::from_attr(attr) {
                Ok(m) => m,
                Err(msg) => {
                    let h = self.handle_of(e);
                    self.diag(
                        Level::Error,
                        Code::INVALID_ATTRIBUTE,
                        None,
                        format!("transform \"{h}\": {msg}; identity used"),
                    );
                    Motion::default()
                }
            },
            _ => Motion::default(),
        };
        let m = Arc::new(m);
        self.caches.xform.insert(e, m.clone());
        m
    }

    fn candidates(&mut self, e: Entity) -> Arc<Vec<Candidate>> {
        if let Some(c) = self.caches.candidates.get(&e) {
            return c.clone();
        }
        let c = Arc::new(local_candidates(&self.world, e));
        self.caches.candidates.insert(e, c.clone());
        c
    }

    fn instance_elements(&mut self, e: Entity) -> Arc<Vec<instances::Element>> {
        if let Some(v) = self.caches.instances.get(&e) {
            return v.clone();
        }
        let (elements, problems) = instances::expand(&self.world, e);
        let h = self.handle_of(e);
        for p in problems {
            self.diag(
                Level::Warning,
                Code::INVALID_ATTRIBUTE,
                None,
                format!("instances \"{h}\": {p}"),
            );
        }
        let v = Arc::new(elements);
        self.caches.instances.insert(e, v.clone());
        v
    }

    /// The children a node has now: `objects` inputs of transforms (in connection order),
    /// or the elements of an `instances` node.
    fn desired_children(&mut self, e: Entity) -> Vec<(Entity, Option<(u32, DMat4)>)> {
        match self.type_of(e) {
            Some(NodeType::Instances) => self
                .instance_elements(e)
                .iter()
                .map(|el| (el.model, Some((el.index, el.matrix))))
                .collect(),
            Some(t) if t.is_transform() => {
                let mut seen = HashSet::new();
                incoming(&self.world, e, Some(b"objects"))
                    .into_iter()
                    .filter(|l| seen.insert(l.from))
                    .map(|l| (l.from, None))
                    .collect()
            }
            _ => Vec::new(),
        }
    }

    /// World matrix and resolved attributes of a path from its parent's.
    fn evaluate(
        &mut self,
        parent: Option<PathId>,
        entity: Entity,
        instance: Option<(u32, DMat4)>,
        depth: u32,
    ) -> (Arc<Motion>, Arc<ResolvedSet>, Arc<[FaceSetRecord]>) {
        let (pw, pa) = match parent {
            Some(p) => {
                let n = &self.paths.nodes[p];
                (n.world.clone(), n.attrs.clone())
            }
            None => (Arc::new(Motion::default()), Arc::new(ResolvedSet::new())),
        };
        let mut world = pw;
        if let Some((_, m)) = instance {
            world = Arc::new(Motion::compose(&world, &Motion::Static(m)));
        }
        let local = self.local_xform(entity);
        if !local.is_identity() {
            world = Arc::new(Motion::compose(&world, &local));
        }
        let cands = self.candidates(entity);
        let attrs = merge(&pa, &cands, depth);
        let facesets = self.resolve_facesets(entity, &attrs, depth);
        (world, attrs, facesets)
    }

    /// The facesets of a mesh on a path whose attributes are `attrs`.
    fn resolve_facesets(
        &mut self,
        mesh: Entity,
        attrs: &Arc<ResolvedSet>,
        depth: u32,
    ) -> Arc<[FaceSetRecord]> {
        if self.type_of(mesh) != Some(&NodeType::Mesh) {
            return Arc::from([]);
        }
        let sets = facesets::facesets_of(&self.world, mesh);
        sets.into_iter()
            .map(|fs| FaceSetRecord {
                handle: self.handle_of(fs),
                faces: facesets::faces(&self.world, fs),
                attributes: merge(attrs, &self.candidates(fs), depth + 1),
            })
            .collect()
    }

    /// Recomputes one path; true when its world matrix or attributes changed.
    fn recompute(&mut self, p: PathId, report: &mut ChangeReport) -> bool {
        report.paths_recomputed += 1;
        let (parent, entity, instance, depth) = {
            let n = &self.paths.nodes[p];
            (n.parent, n.entity, n.instance, n.depth)
        };
        let (world, attrs, facesets) = self.evaluate(parent, entity, instance, depth);
        let n = &mut self.paths.nodes[p];
        // Every recomputed instance, changed or not: its record takes the new `Arc`s, as a
        // snapshot built from the path tree would.
        if n.kind == PathKind::Geometry
            && let Some(layout) = &mut self.layout
        {
            layout.recomputed.insert(p);
        }
        let world_changed = !world.bit_eq(&n.world);
        let attrs_changed =
            (!Arc::ptr_eq(&attrs, &n.attrs) && *attrs != *n.attrs) || *facesets != *n.facesets;
        n.world = world;
        n.attrs = attrs;
        n.facesets = facesets;
        let ty = self.type_of(entity).cloned();
        if ty.as_ref().is_some_and(NodeType::is_geometry) {
            report.instances_moved += usize::from(world_changed);
            report.instances_attributes_changed += usize::from(attrs_changed);
        }
        if world_changed && ty.as_ref().is_some_and(NodeType::is_camera) {
            report.cameras_changed = true;
        }
        world_changed || attrs_changed
    }

    /// Builds the subtree of a new path, without recursion (hierarchies may be deep).
    fn build_subtree(
        &mut self,
        parent: PathId,
        entity: Entity,
        instance: Option<(u32, DMat4)>,
        report: &mut ChangeReport,
    ) -> PathId {
        let mut first = None;
        let mut stack = vec![(parent, entity, instance)];
        while let Some((parent, entity, instance)) = stack.pop() {
            let depth = self.paths.nodes[parent].depth + 1;
            let (world, attrs, facesets) = self.evaluate(Some(parent), entity, instance, depth);
            let newly_reachable = !self.paths.is_reachable(entity);
            let ty = self.type_of(entity).cloned();
            let kind = match &ty {
                Some(t) if t.is_geometry() => PathKind::Geometry,
                Some(t) if t.is_camera() => PathKind::Camera,
                _ => PathKind::Other,
            };
            let id = self.paths.insert(PathNode {
                entity,
                kind,
                parent: Some(parent),
                children: Vec::new(),
                depth,
                instance,
                world,
                attrs,
                facesets,
            });
            if first.is_none() {
                first = Some(id);
            } else {
                self.paths.nodes[parent].children.push(id);
            }
            report.paths_added += 1;
            if kind == PathKind::Geometry {
                report.instances_added += 1;
                if newly_reachable {
                    self.decode_geometry(entity, report);
                }
            }
            if kind == PathKind::Camera {
                report.cameras_changed = true;
            }
            let children = self.desired_children(entity);
            // Reversed so that children are built (and listed) in connection order.
            for (c, inst) in children.into_iter().rev() {
                stack.push((id, c, inst));
            }
        }
        first.expect("the stack starts with one entry")
    }

    fn remove_subtree(&mut self, id: PathId, report: &mut ChangeReport) {
        let mut stack = vec![id];
        while let Some(p) = stack.pop() {
            let Some(node) = self.paths.remove(p) else {
                continue;
            };
            stack.extend(node.children.iter().copied());
            report.paths_removed += 1;
            // By the path's kind: the node may have been deleted already.
            match node.kind {
                PathKind::Geometry => report.instances_removed += 1,
                PathKind::Camera => report.cameras_changed = true,
                PathKind::Other => {}
            }
            if !self.paths.is_reachable(node.entity) {
                self.caches.forget(node.entity);
            }
        }
    }

    fn sync_children(&mut self, p: PathId, report: &mut ChangeReport, heap: &mut Heap) {
        let entity = self.paths.nodes[p].entity;
        let desired = self.desired_children(entity);
        let old = std::mem::take(&mut self.paths.nodes[p].children);
        let mut by_key: HashMap<(Entity, Option<u32>), PathId> = old
            .iter()
            .map(|&c| (self.paths.nodes[c].key(), c))
            .collect();
        let mut children = Vec::with_capacity(desired.len());
        for (child, inst) in desired {
            let key = (child, inst.map(|i| i.0));
            match by_key.remove(&key) {
                Some(c) => {
                    let n = &mut self.paths.nodes[c];
                    if n.instance.map(|i| i.1) != inst.map(|i| i.1) {
                        n.instance = inst;
                        heap.push(Reverse((n.depth, c)));
                    }
                    children.push(c);
                }
                None => {
                    if children.iter().any(|&c| self.paths.nodes[c].key() == key) {
                        continue;
                    }
                    let c = self.build_subtree(p, child, inst, report);
                    children.push(c);
                }
            }
        }
        let mut leftovers: Vec<PathId> = by_key.into_values().collect();
        leftovers.sort();
        for c in leftovers {
            self.remove_subtree(c, report);
        }
        self.paths.nodes[p].children = children;
    }

    /// Decodes a reachable geometry after its attributes changed (or it became reachable),
    /// and classifies the change: a new BLAS when the topology changed, a refit when only
    /// the points moved. An invalid geometry is reported once per distinct problem.
    fn decode_geometry(&mut self, e: Entity, report: &mut ChangeReport) {
        let Some(node) = self.world.get::<Node>(e) else {
            return;
        };
        let (handle, ty) = (node.handle.clone(), node.ty.clone());
        if let Some(layout) = &mut self.layout {
            layout.decoded.insert(e);
        }
        let attributes = Arc::new(
            self.world
                .get::<crate::attributes::Attributes>(e)
                .cloned()
                .unwrap_or_default(),
        );
        let new = geometry::decode(&ty, &attributes).map(Arc::new);
        self.next_revision += 1;
        let revision = self.next_revision;
        let old = self.caches.geometry.remove(&e);
        let (mut points_revision, mut topology_revision) = (revision, revision);
        match (&new, &old) {
            (
                Err(msg),
                Some(GeometryState {
                    decl: Err(old_msg), ..
                }),
            ) if msg == old_msg => {}
            (Err(msg), _) => self.diag(
                Level::Error,
                Code::INVALID_GEOMETRY,
                None,
                format!(
                    "{} \"{handle}\": {msg}; it is not rendered until fixed",
                    ty.name()
                ),
            ),
            (
                Ok(decl),
                Some(
                    old @ GeometryState {
                        decl: Ok(old_decl), ..
                    },
                ),
            ) => {
                if decl.same_topology(old_decl) {
                    topology_revision = old.topology_revision;
                    if decl == old_decl {
                        points_revision = old.points_revision;
                    } else {
                        report.blas_refit.push(handle);
                    }
                } else {
                    report.blas_build.push(handle);
                }
            }
            (Ok(_), _) => report.blas_build.push(handle),
        }
        self.caches.geometry.insert(
            e,
            GeometryState {
                decl: new,
                attributes,
                revision,
                points_revision,
                topology_revision,
            },
        );
    }

    /// The shaders at the end of every network that contains a changed shader: those
    /// connected to something other than a shader (an attributes slot, `.global`, …).
    fn network_roots(&self, changed: &BTreeSet<Entity>) -> Vec<Entity> {
        let is_shader = |e: Entity| self.type_of(e) == Some(&NodeType::Shader);
        let mut roots = BTreeSet::new();
        let mut seen = HashSet::new();
        let mut stack: Vec<Entity> = changed.iter().copied().filter(|&e| is_shader(e)).collect();
        while let Some(s) = stack.pop() {
            if !seen.insert(s) {
                continue;
            }
            for l in outgoing(&self.world, s, None) {
                if is_shader(l.to) {
                    stack.push(l.to);
                } else {
                    roots.insert(s);
                }
            }
        }
        roots.into_iter().collect()
    }
}
