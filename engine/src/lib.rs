//! nodal-engine: NSI nodes as bevy_ecs entities, connections as relations, incremental
//! attribute resolution and instancing.
//!
//! Edits arrive as [`Command`]s (the engine is a [`CommandSink`]) and are queued; they are
//! applied to the ECS world on [`Engine::synchronize`], which brings the path tree (world
//! matrices and resolved attributes per instance) up to date, recomputing only what lies
//! downstream of an edit, and returns a [`ChangeReport`].

use bevy_ecs::prelude::*;
use nodal_nsi::{Command, CommandSink, Location, NsiStr, Report};
use std::collections::HashMap;
use std::sync::Arc;

mod apply;
pub mod attributes;
mod change;
pub mod connection;
mod dirty;
mod dump;
pub mod facesets;
pub mod geometry;
mod instances;
mod lifecycle;
pub mod networks;
pub mod node;
pub mod paths;
pub mod resolve;
pub mod snapshot;
mod sources;
mod update;
mod view;
pub mod xform;

/// Node identities, as resolved attributes name their sources and override receivers.
pub use bevy_ecs::entity::Entity;
pub use change::ChangeReport;
pub use node::NodeType;
pub use snapshot::RenderSnapshot;
pub use view::{AttrView, CameraView, InstanceView, OutputsView, ValueView};

/// The shared reporter every diagnostic of a context goes to.
pub type Reporter = Arc<dyn Report + Send + Sync>;

/// Per-entity results that depend only on the entity's own state; dropped when it changes.
#[derive(Default)]
struct Caches {
    xform: HashMap<Entity, Arc<xform::Motion>>,
    candidates: HashMap<Entity, Arc<Vec<resolve::Candidate>>>,
    instances: HashMap<Entity, Arc<Vec<instances::Element>>>,
    geometry: HashMap<Entity, GeometryState>,
    /// Per network root: bumped whenever a shader node or connection of its network changed.
    network_revision: HashMap<Entity, u64>,
    /// Per path: its handles from `.root` and their hash (the instance id). A path's
    /// entities never change; only a rename changes their handles, and clears this.
    path_handles: slotmap::SecondaryMap<paths::PathId, (Arc<[nodal_nsi::NsiStr]>, u32)>,
}

/// The last decode of a reachable geometry, with revisions that tell a renderer what to
/// rebuild: any change bumps `revision`; `points_revision` moves when the points moved
/// (refit), `topology_revision` when the topology changed (new BLAS). Revisions come from
/// one counter per engine, so they never repeat.
#[derive(Clone, Debug)]
pub struct GeometryState {
    /// `Err`: reported once, the geometry is skipped until fixed.
    pub decl: Result<Arc<geometry::GeometryDecl>, String>,
    pub attributes: Arc<attributes::Attributes>,
    pub revision: u64,
    pub points_revision: u64,
    pub topology_revision: u64,
}

/// The scene of one render context.
pub struct Engine {
    report: Reporter,
    queue: Vec<(Command, Option<Location>)>,
    world: World,
    root: Entity,
    global: Entity,
    next_seq: u64,
    next_revision: u64,
    /// Bumped by every synchronize that changed something.
    generation: u64,
    published: Option<Arc<snapshot::RenderSnapshot>>,
    /// How `published` was laid out and what changed since; `None` once edits changed
    /// the structure (the next snapshot is built from the path tree).
    layout: Option<snapshot::Layout>,
    paths: paths::Paths,
    caches: Caches,
}

impl Engine {
    pub fn new(report: Reporter) -> Engine {
        let mut world = World::new();
        world.init_resource::<node::Handles>();
        let spawn = |world: &mut World, handle: &str, ty| {
            let e = world
                .spawn((
                    node::Node {
                        handle: handle.into(),
                        ty,
                    },
                    attributes::Attributes::default(),
                ))
                .id();
            world
                .resource_mut::<node::Handles>()
                .0
                .insert(handle.into(), e);
            e
        };
        let root = spawn(&mut world, nodal_nsi::ROOT, NodeType::Root);
        let global = spawn(&mut world, nodal_nsi::GLOBAL, NodeType::Global);
        Engine {
            report,
            queue: Vec::new(),
            world,
            root,
            global,
            next_seq: 0,
            next_revision: 0,
            generation: 1,
            published: None,
            layout: None,
            paths: paths::Paths::new(root),
            caches: Caches::default(),
        }
    }

    /// The reporter this engine sends its diagnostics to.
    pub fn reporter(&self) -> &Reporter {
        &self.report
    }

    /// Applies every queued edit and brings the resolved scene up to date.
    pub fn synchronize(&mut self) -> ChangeReport {
        let mut report = ChangeReport::default();
        let mut dirty = dirty::Dirty::default();
        let queue = std::mem::take(&mut self.queue);
        for (cmd, origin) in queue {
            report.commands_applied += 1;
            self.apply(cmd, origin.as_ref(), &mut dirty);
        }
        self.update(dirty, &mut report);
        if !snapshot::Layout::survives(&report) {
            self.layout = None;
        }
        if !report.is_empty() {
            self.generation += 1;
        }
        self.world.clear_trackers();
        report
    }

    /// Edits waiting for the next [`Engine::synchronize`].
    pub fn pending(&self) -> usize {
        self.queue.len()
    }

    fn entity(&self, handle: &[u8]) -> Option<Entity> {
        self.world
            .resource::<node::Handles>()
            .0
            .get(handle)
            .copied()
    }

    fn handle_of(&self, e: Entity) -> NsiStr {
        self.world
            .get::<node::Node>(e)
            .map(|n| n.handle.clone())
            .unwrap_or_default()
    }

    fn type_of(&self, e: Entity) -> Option<&NodeType> {
        self.world.get::<node::Node>(e).map(|n| &n.ty)
    }
}

impl CommandSink for Engine {
    fn command(&mut self, command: Command, origin: Option<&Location>) {
        // Expanded now rather than at synchronize: the included commands take the
        // Evaluate's place in the queue, before any edit made after it.
        if let Command::Evaluate { args } = &command {
            let report = self.report.clone();
            nodal_nsi::evaluate::evaluate(args, origin, self, &*report);
            return;
        }
        self.queue.push((command, origin.cloned()));
    }
}
