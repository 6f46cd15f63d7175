//! Read-only views of the resolved scene: instances, cameras and the output chain, as
//! `nodal inspect` prints them and tests compare them.

use crate::Engine;
use crate::attributes::{Attr, Attributes};
use crate::connection::incoming;
use crate::node::{Node, NodeType};
use crate::paths::PathId;
use crate::resolve::{RAY_TYPES, Resolved, ResolvedSet, Value, Winner, effective};
use crate::xform::Motion;
use bevy_ecs::entity::Entity;
use nodal_nsi::NsiStr;
use std::collections::BTreeSet;

#[derive(Clone, Debug, PartialEq)]
pub enum ValueView {
    Attr(Attr),
    /// A connection-valued attribute: the connected node's handle.
    Connected(NsiStr),
    /// Defined only through `ATTR.priority`: the attribute's default.
    Default,
}

#[derive(Clone, Debug, PartialEq)]
pub struct AttrView {
    pub name: NsiStr,
    pub value: ValueView,
    /// The node the winning definition came from.
    pub from: NsiStr,
    /// Overrides for rays leaving objects that carry the receiving attributes node:
    /// (receiver, value, from).
    pub conditional: Vec<(NsiStr, ValueView, NsiStr)>,
}

#[derive(Clone, Debug)]
pub struct InstanceView {
    /// Handles from `.root` to the geometry.
    pub path: Vec<NsiStr>,
    /// The element index of each `instances` node expansion along the path.
    pub instance_indices: Vec<u32>,
    pub geometry: NsiStr,
    pub ty: String,
    pub world: Motion,
    pub attributes: Vec<AttrView>,
}

impl PartialEq for InstanceView {
    fn eq(&self, o: &InstanceView) -> bool {
        self.path == o.path
            && self.instance_indices == o.instance_indices
            && self.geometry == o.geometry
            && self.ty == o.ty
            && self.world.bit_eq(&o.world)
            && self.attributes == o.attributes
    }
}

#[derive(Clone, Debug)]
pub struct CameraView {
    pub path: Vec<NsiStr>,
    pub camera: NsiStr,
    pub ty: String,
    pub world: Motion,
    pub screens: Vec<NsiStr>,
}

/// The output chain reachable from the cameras that have paths.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct OutputsView {
    /// (screen, the cameras it is connected to)
    pub screens: Vec<(NsiStr, Vec<NsiStr>)>,
    /// (output layer, its screens, its drivers)
    pub layers: Vec<(NsiStr, Vec<NsiStr>, Vec<NsiStr>)>,
    pub drivers: Vec<NsiStr>,
}

/// The overrides of `visibility.<ray>` (`name`, resolved as `r`): for every receiver of an
/// override of either the specific or the general `visibility`, the effective winner for
/// rays leaving it, when that is not the unconditional winner.
fn ray_overrides(set: &ResolvedSet, name: &str, r: &Resolved) -> Vec<(Entity, Winner)> {
    let general = set.get(b"visibility".as_slice());
    let mut receivers: Vec<Entity> = r
        .conditional
        .iter()
        .chain(general.iter().flat_map(|g| &g.conditional))
        .map(|(e, _)| *e)
        .collect();
    receivers.sort();
    receivers.dedup();
    let base = effective(set, name, &[]);
    receivers
        .into_iter()
        .filter_map(|recv| {
            let w = effective(set, name, &[recv])?;
            let unconditional = base.is_some_and(|b| std::ptr::eq(b, w));
            (!unconditional).then(|| (recv, w.clone()))
        })
        .collect()
}

impl Engine {
    fn value_view(&self, v: &Value) -> ValueView {
        match v {
            Value::Attr(a) => ValueView::Attr(a.clone()),
            Value::Connected(e) => ValueView::Connected(self.handle_of(*e)),
            Value::Default => ValueView::Default,
        }
    }

    fn winner_view(&self, name: &NsiStr, w: &Winner, conditional: &[(Entity, Winner)]) -> AttrView {
        let mut conditional: Vec<(NsiStr, ValueView, NsiStr)> = conditional
            .iter()
            .map(|(r, cw)| {
                (
                    self.handle_of(*r),
                    self.value_view(&cw.value),
                    self.handle_of(cw.from),
                )
            })
            .collect();
        conditional.sort_by(|a, b| a.0.cmp(&b.0));
        AttrView {
            name: name.clone(),
            value: self.value_view(&w.value),
            from: self.handle_of(w.from),
            conditional,
        }
    }

    fn path_handles(&self, p: PathId) -> (Vec<NsiStr>, Vec<u32>) {
        let chain = self.paths.chain(p);
        let handles = chain.iter().map(|(e, _)| self.handle_of(*e)).collect();
        let indices = chain.iter().filter_map(|(_, i)| *i).collect();
        (handles, indices)
    }

    fn attribute_views(&self, p: PathId) -> Vec<AttrView> {
        let set = &self.paths.nodes[p].attrs;
        let mut out = Vec::new();
        for (name, r) in set.iter() {
            let text = name.to_str().unwrap_or("");
            let is_ray = text
                .strip_prefix("visibility.")
                .is_some_and(|ray| RAY_TYPES.contains(&ray));
            let (winner, conditional) = if is_ray {
                // The effective per-ray value also weighs the general `visibility`, and so
                // do its overrides.
                (effective(set, text, &[]), ray_overrides(set, text, r))
            } else {
                (r.winner.as_ref(), r.conditional.clone())
            };
            if let Some(w) = winner {
                out.push(self.winner_view(name, w, &conditional));
            } else if let Some((_, w)) = conditional.first() {
                // Only conditional definitions: report them with no unconditional value.
                let mut v = self.winner_view(name, w, &conditional);
                v.value = ValueView::Default;
                v.from = NsiStr::default();
                out.push(v);
            }
        }
        out
    }

    fn sorted_paths(&self, keep: impl Fn(&NodeType) -> bool) -> Vec<PathId> {
        let mut ids: Vec<PathId> = self
            .paths
            .nodes
            .iter()
            .filter(|(_, n)| self.type_of(n.entity).is_some_and(&keep))
            .map(|(id, _)| id)
            .collect();
        ids.sort_by_cached_key(|&id| self.path_handles(id));
        ids
    }

    /// Every render instance: each path to a geometry whose attributes are valid, sorted
    /// by path.
    pub fn instances(&self) -> Vec<InstanceView> {
        self.sorted_paths(NodeType::is_geometry)
            .into_iter()
            .filter(|&p| {
                let e = self.paths.nodes[p].entity;
                self.caches.geometry.get(&e).is_some_and(|g| g.decl.is_ok())
            })
            .map(|p| {
                let n = &self.paths.nodes[p];
                let (path, instance_indices) = self.path_handles(p);
                InstanceView {
                    path,
                    instance_indices,
                    geometry: self.handle_of(n.entity),
                    ty: self
                        .type_of(n.entity)
                        .map(NodeType::name)
                        .unwrap_or_default(),
                    world: (*n.world).clone(),
                    attributes: self.attribute_views(p),
                }
            })
            .collect()
    }

    /// Every camera view: one per path to a camera.
    pub fn cameras(&self) -> Vec<CameraView> {
        self.sorted_paths(NodeType::is_camera)
            .into_iter()
            .map(|p| {
                let n = &self.paths.nodes[p];
                let (path, _) = self.path_handles(p);
                CameraView {
                    path,
                    camera: self.handle_of(n.entity),
                    ty: self
                        .type_of(n.entity)
                        .map(NodeType::name)
                        .unwrap_or_default(),
                    world: (*n.world).clone(),
                    screens: self.inputs_of(n.entity, b"screens"),
                }
            })
            .collect()
    }

    fn inputs_of(&self, e: Entity, attr: &[u8]) -> Vec<NsiStr> {
        incoming(&self.world, e, Some(attr))
            .into_iter()
            .map(|l| self.handle_of(l.from))
            .collect()
    }

    /// The screens, layers and drivers reachable from the cameras that have paths.
    pub fn outputs(&self) -> OutputsView {
        let cams: BTreeSet<Entity> = self
            .paths
            .nodes
            .values()
            .map(|n| n.entity)
            .filter(|&e| self.type_of(e).is_some_and(NodeType::is_camera))
            .collect();
        let mut view = OutputsView::default();
        let mut screens: std::collections::BTreeMap<NsiStr, (Entity, Vec<NsiStr>)> =
            Default::default();
        for &c in &cams {
            for l in incoming(&self.world, c, Some(b"screens")) {
                screens
                    .entry(self.handle_of(l.from))
                    .or_insert((l.from, Vec::new()))
                    .1
                    .push(self.handle_of(c));
            }
        }
        let mut layers: std::collections::BTreeMap<NsiStr, (Entity, Vec<NsiStr>)> =
            Default::default();
        for (h, (e, cams)) in &screens {
            view.screens.push((h.clone(), cams.clone()));
            for l in incoming(&self.world, *e, Some(b"outputlayers")) {
                layers
                    .entry(self.handle_of(l.from))
                    .or_insert((l.from, Vec::new()))
                    .1
                    .push(h.clone());
            }
        }
        let mut drivers = BTreeSet::new();
        for (h, (e, screens)) in layers {
            let ds = self.inputs_of(e, b"outputdrivers");
            drivers.extend(ds.iter().cloned());
            view.layers.push((h, screens, ds));
        }
        view.drivers = drivers.into_iter().collect();
        view
    }

    /// The attributes set on a node, by handle.
    pub fn attributes_of(&self, handle: &str) -> Option<&Attributes> {
        self.world
            .get::<Attributes>(self.entity(handle.as_bytes())?)
    }

    /// The type of a node, by handle.
    pub fn node_type(&self, handle: &str) -> Option<NodeType> {
        self.type_of(self.entity(handle.as_bytes())?).cloned()
    }

    /// Every node handle, sorted.
    pub fn handles(&self) -> Vec<NsiStr> {
        let mut v: Vec<NsiStr> = self
            .world
            .resource::<crate::node::Handles>()
            .0
            .keys()
            .cloned()
            .collect();
        v.sort();
        v
    }

    /// Path nodes (including `.root`'s).
    pub fn path_count(&self) -> usize {
        self.paths.nodes.len()
    }

    /// Checks the invariants that tie the ECS world and the path tree together; returns
    /// the first violation. Used by property tests.
    pub fn check_integrity(&mut self) -> Result<(), String> {
        use crate::connection::{ConnFrom, ConnTo, InConns, OutConns};
        let mut q = self.world.query::<(Entity, &ConnFrom, &ConnTo)>();
        let conns: Vec<(Entity, Entity, Entity)> =
            q.iter(&self.world).map(|(c, f, t)| (c, f.0, t.0)).collect();
        for &(c, f, t) in &conns {
            for (end, what) in [(f, "source"), (t, "destination")] {
                if self.world.get::<Node>(end).is_none() {
                    return Err(format!("connection {c:?} has a dangling {what}"));
                }
            }
            if !self
                .world
                .get::<OutConns>(f)
                .is_some_and(|o| o.list().contains(&c))
            {
                return Err(format!(
                    "connection {c:?} missing from its source's outgoing list"
                ));
            }
            if !self
                .world
                .get::<InConns>(t)
                .is_some_and(|i| i.list().contains(&c))
            {
                return Err(format!(
                    "connection {c:?} missing from its destination's incoming list"
                ));
            }
        }
        let mut qo = self.world.query::<(Entity, &OutConns)>();
        let total_out: usize = qo.iter(&self.world).map(|(_, o)| o.list().len()).sum();
        let mut qi = self.world.query::<(Entity, &InConns)>();
        let total_in: usize = qi.iter(&self.world).map(|(_, i)| i.list().len()).sum();
        if total_out != conns.len() || total_in != conns.len() {
            return Err(format!(
                "{} connections but {total_out} outgoing and {total_in} incoming entries",
                conns.len()
            ));
        }
        for (id, n) in &self.paths.nodes {
            if self.world.get::<Node>(n.entity).is_none() {
                return Err(format!("path {id:?} refers to a deleted node"));
            }
            if !self
                .paths
                .by_entity
                .get(&n.entity)
                .is_some_and(|s| s.contains(&id))
            {
                return Err(format!("path {id:?} missing from its node's path index"));
            }
            if let Some(p) = n.parent
                && !self
                    .paths
                    .nodes
                    .get(p)
                    .is_some_and(|pn| pn.children.contains(&id))
            {
                return Err(format!("path {id:?} missing from its parent's children"));
            }
        }
        let indexed: usize = self.paths.by_entity.values().map(|s| s.len()).sum();
        if indexed != self.paths.nodes.len() {
            return Err(format!(
                "{indexed} indexed paths for {} path nodes",
                self.paths.nodes.len()
            ));
        }
        Ok(())
    }
}
