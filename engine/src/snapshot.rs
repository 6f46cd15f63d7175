//! The immutable view of the resolved scene that a renderer reads: published on demand
//! after a synchronize, shared by `Arc`, never touched by later edits.

use crate::attributes::Attributes;
use crate::connection::incoming;
use crate::facesets::FaceSetRecord;
use crate::geometry::GeometryDecl;
use crate::networks::slot_connections;
use crate::node::NodeType;
use crate::paths::PathId;
use crate::resolve::ResolvedSet;
use crate::xform::Motion;
use crate::{ChangeReport, Engine};
use bevy_ecs::entity::Entity;
use nodal_nsi::NsiStr;
use slotmap::SecondaryMap;
use std::collections::{BTreeMap, HashMap, HashSet};
use std::sync::Arc;

/// One valid, reachable geometry, shared by all its instances.
#[derive(Clone, Debug)]
pub struct GeometryRecord {
    pub handle: NsiStr,
    pub ty: NodeType,
    /// Stable while the node lives: a renderer keys its BLAS cache by it.
    pub key: u64,
    pub decl: Arc<GeometryDecl>,
    /// The node's own attributes (primvars such as `N`, `st`).
    pub attributes: Arc<Attributes>,
    pub revision: u64,
    pub points_revision: u64,
    pub topology_revision: u64,
}

/// One render instance: a path from `.root` to a geometry.
#[derive(Clone, Debug)]
pub struct InstanceRecord {
    /// Handles from `.root` to the geometry.
    pub path: Arc<[NsiStr]>,
    /// A hash of the path: the same instance gets the same id in every snapshot and in a
    /// from-scratch rebuild of the same scene.
    pub id: u32,
    /// Index into [`RenderSnapshot::geometries`].
    pub geometry: usize,
    pub world: Arc<Motion>,
    pub attributes: Arc<ResolvedSet>,
    /// A mesh's facesets: some of its faces with other attributes.
    pub facesets: Arc<[FaceSetRecord]>,
    /// The attributes nodes on its path that some instance's attributes are overridden
    /// for (`value` connections, nsi-spec §F.6): rays leaving this instance see those
    /// overrides. Empty in a scene without overrides.
    pub carries: Arc<[Entity]>,
}

impl InstanceRecord {
    /// The shader nodes its attributes and its facesets' connect to slots.
    fn slots(&self) -> Vec<Entity> {
        let mut v: Vec<Entity> = slot_connections(&self.attributes).collect();
        for f in self.facesets.iter() {
            v.extend(slot_connections(&f.attributes));
        }
        v
    }
}

#[derive(Clone, Debug)]
pub struct NodeRecord {
    pub handle: NsiStr,
    pub attributes: Arc<Attributes>,
}

#[derive(Clone, Debug)]
pub struct LayerRecord {
    pub layer: NodeRecord,
    pub drivers: Vec<NodeRecord>,
    /// Handles connected to the layer's `lightset`, `set` nodes replaced by their members
    /// (recursively); empty means every light.
    pub lightset: Vec<NsiStr>,
}

/// One camera path seen through one of its screens.
#[derive(Clone, Debug)]
pub struct ViewRecord {
    pub camera: NodeRecord,
    pub camera_type: NodeType,
    pub camera_path: Arc<[NsiStr]>,
    pub world: Arc<Motion>,
    pub screen: NodeRecord,
    pub layers: Vec<LayerRecord>,
}

#[derive(Clone, Debug, Default)]
pub struct RenderSnapshot {
    /// Increases with every published change.
    pub generation: u64,
    pub geometries: Vec<GeometryRecord>,
    /// Sorted by id, then path.
    pub instances: Vec<InstanceRecord>,
    pub views: Vec<ViewRecord>,
    /// Screens with output layers but no camera under `.root`: a broken chain to report.
    pub unviewed_screens: Vec<NsiStr>,
    pub global: Arc<Attributes>,
    /// Every shader network an instance's shader slot uses, sorted by key.
    pub networks: Vec<crate::networks::NetworkRecord>,
}

/// FNV-1a over the handles, separated by a byte no handle ends with.
fn path_id(path: &[NsiStr]) -> u32 {
    let mut h: u32 = 0x811c_9dc5;
    for s in path {
        for &b in s.as_bytes().iter().chain(std::iter::once(&0xff)) {
            h = (h ^ u32::from(b)).wrapping_mul(0x0100_0193);
        }
    }
    h
}

/// Where the last snapshot put each record, and what changed since. While edits keep
/// the structure (no node created, deleted or renamed, no connection or path added or
/// removed, no geometry turned valid or invalid), the next snapshot is the last one with
/// the changed records replaced.
#[derive(Default)]
pub(crate) struct Layout {
    /// The position in `instances` of each geometry path's record.
    instances: SecondaryMap<PathId, usize>,
    /// The position in `geometries` of each geometry's record.
    geometries: HashMap<Entity, usize>,
    /// Camera paths with their handles, in the order the path tree listed them.
    cameras: Vec<(PathId, Arc<[NsiStr]>)>,
    /// How many instance shader slots connect to each node (network roots, when shaders).
    slots: BTreeMap<Entity, usize>,
    /// Geometry paths recomputed since the last snapshot.
    pub(crate) recomputed: HashSet<PathId>,
    /// Geometries decoded since the last snapshot.
    pub(crate) decoded: HashSet<Entity>,
}

impl Layout {
    /// Whether the layout still describes the scene after a synchronize that changed `r`.
    pub(crate) fn survives(r: &ChangeReport) -> bool {
        r.nodes_created == 0
            && r.nodes_deleted == 0
            && r.nodes_renamed == 0
            && r.connections_changed == 0
            && r.paths_added == 0
            && r.paths_removed == 0
    }

    fn add_slots(&mut self, nodes: impl Iterator<Item = Entity>) {
        for r in nodes {
            *self.slots.entry(r).or_default() += 1;
        }
    }

    fn remove_slots(&mut self, nodes: impl Iterator<Item = Entity>) {
        for r in nodes {
            if let Some(n) = self.slots.get_mut(&r) {
                *n -= 1;
                if *n == 0 {
                    self.slots.remove(&r);
                }
            }
        }
    }
}

/// The receivers of the scene's overrides: every attributes node an instance's resolved
/// attributes (or a faceset's) hold a conditional winner for.
fn override_receivers<'a>(records: impl Iterator<Item = &'a InstanceRecord>) -> HashSet<Entity> {
    let mut receivers = HashSet::new();
    for r in records {
        for set in std::iter::once(&r.attributes).chain(r.facesets.iter().map(|f| &f.attributes)) {
            receivers.extend(set.values().flat_map(|v| v.conditional.iter().map(|c| c.0)));
        }
    }
    receivers
}

/// Whether a record holds a conditional winner (an override) anywhere.
fn has_overrides(r: &InstanceRecord) -> bool {
    std::iter::once(&r.attributes)
        .chain(r.facesets.iter().map(|f| &f.attributes))
        .any(|set| set.values().any(|v| !v.conditional.is_empty()))
}

impl Engine {
    /// What an instance on path `path` carries ([`InstanceRecord::carries`]): the
    /// `receivers` of the scene's overrides among the attributes nodes on its path.
    fn carries(&self, receivers: &HashSet<Entity>, path: PathId) -> Arc<[Entity]> {
        if receivers.is_empty() {
            return Arc::from([]);
        }
        let mut carried: Vec<Entity> = self
            .paths
            .chain(path)
            .into_iter()
            .flat_map(|(e, _)| crate::sources::attribute_sources(&self.world, e))
            .filter(|a| receivers.contains(a))
            .collect();
        carried.sort();
        carried.dedup();
        carried.into()
    }

    /// The lights of an output layer's `lightset`, with sets expanded.
    fn lightset(&self, layer: Entity) -> Vec<NsiStr> {
        let mut out = Vec::new();
        let mut seen = std::collections::HashSet::new();
        let mut stack: Vec<Entity> = incoming(&self.world, layer, Some(b"lightset"))
            .into_iter()
            .map(|l| l.from)
            .collect();
        while let Some(e) = stack.pop() {
            if !seen.insert(e) {
                continue;
            }
            if self.type_of(e) == Some(&NodeType::Set) {
                // A set's members arrive on `members` (nsi-spec §E.16); `objects` as well.
                let members = incoming(&self.world, e, Some(b"members"));
                let objects = incoming(&self.world, e, Some(b"objects"));
                stack.extend(members.into_iter().chain(objects).map(|l| l.from));
            } else {
                out.push(self.handle_of(e));
            }
        }
        out.sort();
        out
    }

    fn record(&self, e: Entity) -> NodeRecord {
        NodeRecord {
            handle: self.handle_of(e),
            attributes: Arc::new(self.world.get::<Attributes>(e).cloned().unwrap_or_default()),
        }
    }

    fn geometry_record(&self, e: Entity, ty: &NodeType) -> Option<GeometryRecord> {
        let state = self.caches.geometry.get(&e)?;
        Some(GeometryRecord {
            handle: self.handle_of(e),
            ty: ty.clone(),
            key: e.to_bits(),
            decl: state.decl.as_ref().ok()?.clone(),
            attributes: state.attributes.clone(),
            revision: state.revision,
            points_revision: state.points_revision,
            topology_revision: state.topology_revision,
        })
    }

    /// A path's handles from `.root` and their hash, from `cache` or computed into it.
    fn handle_path(
        &self,
        cache: &mut SecondaryMap<PathId, (Arc<[NsiStr]>, u32)>,
        id: PathId,
    ) -> (Arc<[NsiStr]>, u32) {
        if let Some(h) = cache.get(id) {
            return h.clone();
        }
        let path: Arc<[NsiStr]> = self
            .paths
            .chain(id)
            .iter()
            .map(|(e, _)| self.handle_of(*e))
            .collect();
        let pid = path_id(&path);
        cache.insert(id, (path.clone(), pid));
        (path, pid)
    }

    /// One view per camera path and screen, sorted by camera path, then screen.
    fn views(&self, cameras: &[(PathId, Arc<[NsiStr]>)]) -> Vec<ViewRecord> {
        let mut views = Vec::new();
        for (id, path) in cameras {
            let node = &self.paths.nodes[*id];
            let Some(ty) = self.type_of(node.entity) else {
                continue;
            };
            for s in incoming(&self.world, node.entity, Some(b"screens")) {
                let layers = incoming(&self.world, s.from, Some(b"outputlayers"))
                    .into_iter()
                    .map(|l| LayerRecord {
                        layer: self.record(l.from),
                        drivers: incoming(&self.world, l.from, Some(b"outputdrivers"))
                            .into_iter()
                            .map(|d| self.record(d.from))
                            .collect(),
                        lightset: self.lightset(l.from),
                    })
                    .collect();
                views.push(ViewRecord {
                    camera: self.record(node.entity),
                    camera_type: ty.clone(),
                    camera_path: path.clone(),
                    world: node.world.clone(),
                    screen: self.record(s.from),
                    layers,
                });
            }
        }
        views.sort_by(|a, b| {
            a.camera_path
                .cmp(&b.camera_path)
                .then_with(|| a.screen.handle.cmp(&b.screen.handle))
        });
        views
    }

    fn unviewed_screens(&mut self) -> Vec<NsiStr> {
        let mut unviewed_screens = Vec::new();
        let mut q = self.world.query::<(Entity, &crate::node::Node)>();
        for (e, n) in q.iter(&self.world) {
            if n.ty != NodeType::Screen {
                continue;
            }
            let has_layers = !incoming(&self.world, e, Some(b"outputlayers")).is_empty();
            let viewed = crate::connection::outgoing(&self.world, e, Some(b"screens"))
                .iter()
                .any(|l| {
                    self.paths.is_reachable(l.to)
                        && self.type_of(l.to).is_some_and(NodeType::is_camera)
                });
            if has_layers && !viewed {
                unviewed_screens.push(n.handle.clone());
            }
        }
        unviewed_screens.sort();
        unviewed_screens
    }

    fn global_attributes(&self) -> Arc<Attributes> {
        Arc::new(
            self.world
                .get::<Attributes>(self.global)
                .cloned()
                .unwrap_or_default(),
        )
    }

    /// The resolved scene as of the last synchronize. Built again only when a
    /// synchronize changed something since the last call; after edits that kept the
    /// structure, by patching the last one.
    pub fn snapshot(&mut self) -> Arc<RenderSnapshot> {
        if let Some(s) = &self.published
            && s.generation == self.generation
        {
            return s.clone();
        }
        let patched = match (self.published.take(), self.layout.take()) {
            (Some(last), Some(layout)) => self.patch(last, layout),
            _ => None,
        };
        let snapshot = Arc::new(match patched {
            Some(s) => s,
            None => self.build(),
        });
        self.published = Some(snapshot.clone());
        snapshot
    }

    /// The last snapshot with the records that edits since changed replaced: the
    /// snapshot [`Engine::build`] would make. `None` when a geometry became valid or
    /// invalid, which adds or removes instances.
    fn patch(&mut self, last: Arc<RenderSnapshot>, mut layout: Layout) -> Option<RenderSnapshot> {
        let decoded = std::mem::take(&mut layout.decoded);
        let valid = |e: &Entity| self.caches.geometry.get(e).is_some_and(|g| g.decl.is_ok());
        if decoded
            .iter()
            .any(|e| valid(e) != layout.geometries.contains_key(e))
        {
            return None;
        }
        // Copied only when a renderer still holds the last snapshot; otherwise edited in
        // place (copying and later dropping every record is most of the cost).
        let mut snap = Arc::unwrap_or_clone(last);
        for e in &decoded {
            if let Some(&g) = layout.geometries.get(e) {
                snap.geometries[g] = self.geometry_record(*e, &snap.geometries[g].ty)?;
            }
        }
        // An attribute edit can make an override win or lose (a priority, a value), which
        // changes what every instance carries.
        let mut overrides = false;
        for p in std::mem::take(&mut layout.recomputed) {
            let (Some(&i), Some(node)) = (layout.instances.get(p), self.paths.nodes.get(p)) else {
                continue;
            };
            let record = &mut snap.instances[i];
            overrides |= has_overrides(record);
            layout.remove_slots(record.slots().into_iter());
            record.world = node.world.clone();
            record.attributes = node.attrs.clone();
            record.facesets = node.facesets.clone();
            layout.add_slots(record.slots().into_iter());
            overrides |= has_overrides(record);
        }
        if overrides {
            let receivers = override_receivers(snap.instances.iter());
            for (p, &i) in layout.instances.iter() {
                snap.instances[i].carries = self.carries(&receivers, p);
            }
        }
        // Unviewed screens depend only on the structure: kept.
        snap.generation = self.generation;
        snap.views = self.views(&layout.cameras);
        snap.global = self.global_attributes();
        snap.networks = self.networks(&layout.slots);
        self.layout = Some(layout);
        Some(snap)
    }

    /// The snapshot from the path tree; records where everything went for the next
    /// [`Engine::patch`].
    fn build(&mut self) -> RenderSnapshot {
        let mut layout = Layout::default();
        let mut geometries = Vec::new();
        let mut instances = Vec::new();
        // Handle paths are kept between snapshots: building them is most of a snapshot of
        // many instances.
        let mut handles = std::mem::take(&mut self.caches.path_handles);
        let mut seen = SecondaryMap::new();
        for (id, node) in &self.paths.nodes {
            let Some(ty) = self.type_of(node.entity) else {
                continue;
            };
            if ty.is_geometry() {
                let g = match layout.geometries.get(&node.entity) {
                    Some(&g) => g,
                    None => {
                        let Some(record) = self.geometry_record(node.entity, ty) else {
                            continue;
                        };
                        geometries.push(record);
                        layout.geometries.insert(node.entity, geometries.len() - 1);
                        geometries.len() - 1
                    }
                };
                let (path, pid) = self.handle_path(&mut handles, id);
                seen.insert(id, ());
                let record = InstanceRecord {
                    id: pid,
                    path,
                    geometry: g,
                    world: node.world.clone(),
                    attributes: node.attrs.clone(),
                    facesets: node.facesets.clone(),
                    carries: Arc::from([]),
                };
                layout.add_slots(record.slots().into_iter());
                instances.push((record, id));
            } else if ty.is_camera() {
                let (path, _) = self.handle_path(&mut handles, id);
                seen.insert(id, ());
                layout.cameras.push((id, path));
            }
        }
        if handles.len() > seen.len() {
            handles.retain(|k, _| seen.contains_key(k));
        }
        self.caches.path_handles = handles;
        let receivers = override_receivers(instances.iter().map(|(r, _)| r));
        for (r, p) in &mut instances {
            r.carries = self.carries(&receivers, *p);
        }
        instances.sort_by(|(a, _), (b, _)| a.id.cmp(&b.id).then_with(|| a.path.cmp(&b.path)));
        let instances = instances
            .into_iter()
            .enumerate()
            .map(|(i, (record, id))| {
                layout.instances.insert(id, i);
                record
            })
            .collect();
        let views = self.views(&layout.cameras);
        let unviewed_screens = self.unviewed_screens();
        let networks = self.networks(&layout.slots);
        let snapshot = RenderSnapshot {
            generation: self.generation,
            geometries,
            instances,
            views,
            unviewed_screens,
            global: self.global_attributes(),
            networks,
        };
        self.layout = Some(layout);
        snapshot
    }
}
