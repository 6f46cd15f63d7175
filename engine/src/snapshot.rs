//! The immutable view of the resolved scene that a renderer reads: published on demand
//! after a synchronize, shared by `Arc`, never touched by later edits.

use crate::attributes::Attributes;
use crate::connection::incoming;
use crate::geometry::GeometryDecl;
use crate::node::NodeType;
use crate::resolve::ResolvedSet;
use crate::xform::Motion;
use crate::{Engine, GeometryState};
use bevy_ecs::entity::Entity;
use nodal_nsi::NsiStr;
use std::collections::HashMap;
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

impl Engine {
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
                stack.extend(
                    incoming(&self.world, e, Some(b"objects"))
                        .into_iter()
                        .map(|l| l.from),
                );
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

    /// The resolved scene as of the last synchronize. Built again only when a
    /// synchronize changed something since the last call.
    pub fn snapshot(&mut self) -> Arc<RenderSnapshot> {
        if let Some(s) = &self.published
            && s.generation == self.generation
        {
            return s.clone();
        }
        let mut geometries = Vec::new();
        let mut index: HashMap<Entity, usize> = HashMap::new();
        let mut instances = Vec::new();
        let mut views = Vec::new();
        // Handle paths are kept between snapshots: building them is most of a snapshot of
        // many instances.
        let mut handles = std::mem::take(&mut self.caches.path_handles);
        let mut seen = Vec::new();
        for (id, node) in &self.paths.nodes {
            let ty = self.type_of(node.entity).cloned();
            let Some(ty) = ty else { continue };
            let handle_path = || {
                let path: Arc<[NsiStr]> = self
                    .paths
                    .chain(id)
                    .iter()
                    .map(|(e, _)| self.handle_of(*e))
                    .collect();
                let pid = path_id(&path);
                (path, pid)
            };
            if ty.is_geometry() {
                let Some(GeometryState {
                    decl: Ok(decl),
                    attributes,
                    revision,
                    points_revision,
                    topology_revision,
                }) = self.caches.geometry.get(&node.entity)
                else {
                    continue;
                };
                let g = *index.entry(node.entity).or_insert_with(|| {
                    geometries.push(GeometryRecord {
                        handle: self.handle_of(node.entity),
                        ty: ty.clone(),
                        key: node.entity.to_bits(),
                        decl: decl.clone(),
                        attributes: attributes.clone(),
                        revision: *revision,
                        points_revision: *points_revision,
                        topology_revision: *topology_revision,
                    });
                    geometries.len() - 1
                });
                let (path, pid) = handles.entry(id).or_insert_with(handle_path).clone();
                seen.push(id);
                instances.push(InstanceRecord {
                    id: pid,
                    path,
                    geometry: g,
                    world: node.world.clone(),
                    attributes: node.attrs.clone(),
                });
            } else if ty.is_camera() {
                let (path, _) = handles.entry(id).or_insert_with(handle_path).clone();
                seen.push(id);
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
        }
        if handles.len() > seen.len() {
            let live: std::collections::HashSet<_> = seen.into_iter().collect();
            handles.retain(|k, _| live.contains(k));
        }
        self.caches.path_handles = handles;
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
        instances.sort_by(|a, b| a.id.cmp(&b.id).then_with(|| a.path.cmp(&b.path)));
        views.sort_by(|a, b| {
            a.camera_path
                .cmp(&b.camera_path)
                .then_with(|| a.screen.handle.cmp(&b.screen.handle))
        });
        let networks = self.networks(&instances);
        let snapshot = Arc::new(RenderSnapshot {
            networks,
            generation: self.generation,
            geometries,
            instances,
            views,
            unviewed_screens,
            global: Arc::new(
                self.world
                    .get::<Attributes>(self.global)
                    .cloned()
                    .unwrap_or_default(),
            ),
        });
        self.published = Some(snapshot.clone());
        snapshot
    }
}
