//! What the applied edits touched, gathered while applying and consumed by the update.

use bevy_ecs::entity::Entity;
use std::collections::BTreeSet;

#[derive(Default, Debug)]
pub struct Dirty {
    /// Nodes whose children (objects, sourcemodels, instance lists) may have changed.
    pub structure: BTreeSet<Entity>,
    /// Nodes whose own matrix changed.
    pub xform: BTreeSet<Entity>,
    /// Nodes whose own attribute definitions (attributes nodes, sets) changed.
    pub candidates: BTreeSet<Entity>,
    /// Attributes nodes whose definitions changed; expanded to the nodes they feed.
    pub attribute_nodes: BTreeSet<Entity>,
    pub geometry: BTreeSet<Entity>,
    pub shaders: BTreeSet<Entity>,
    pub created: usize,
    pub renamed: usize,
    pub deleted: usize,
    pub attributes_changed: usize,
    pub connections_changed: usize,
    pub cameras: bool,
    pub outputs: bool,
    pub globals: bool,
}
