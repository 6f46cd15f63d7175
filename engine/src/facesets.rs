//! Facesets: attributes for some faces of a mesh. A `faceset` node connected to a mesh's
//! `facesets` lists face indices in `faces`; the attributes nodes on its
//! `geometryattributes` apply to those faces, resolved as one level below the mesh (so they
//! win over the mesh's own definitions of the same priority, as the closest level does).

use crate::attributes::Attributes;
use crate::connection::{incoming, outgoing};
use crate::node::{Node, NodeType};
use crate::resolve::ResolvedSet;
use bevy_ecs::prelude::*;
use nodal_nsi::NsiStr;
use std::sync::Arc;

/// One faceset of a mesh, as one path of the mesh resolves it.
#[derive(Clone, Debug, PartialEq)]
pub struct FaceSetRecord {
    pub handle: NsiStr,
    /// Face indices of the mesh, as given (the renderer ignores those out of range).
    pub faces: Arc<[i32]>,
    /// The mesh path's attributes with the faceset's own on top.
    pub attributes: Arc<ResolvedSet>,
}

fn is(world: &World, e: Entity, ty: NodeType) -> bool {
    world.get::<Node>(e).is_some_and(|n| n.ty == ty)
}

/// The facesets connected to `mesh`, in connection order, each once.
pub fn facesets_of(world: &World, mesh: Entity) -> Vec<Entity> {
    let mut out: Vec<Entity> = Vec::new();
    for l in incoming(world, mesh, Some(b"facesets")) {
        if is(world, l.from, NodeType::FaceSet) && !out.contains(&l.from) {
            out.push(l.from);
        }
    }
    out
}

/// The meshes `faceset` is connected to.
pub fn meshes_of(world: &World, faceset: Entity) -> Vec<Entity> {
    outgoing(world, faceset, Some(b"facesets"))
        .into_iter()
        .map(|l| l.to)
        .collect()
}

/// The `faces` of a faceset node (none when missing or not ints).
pub fn faces(world: &World, faceset: Entity) -> Arc<[i32]> {
    world
        .get::<Attributes>(faceset)
        .and_then(|a| a.get("faces"))
        .and_then(|a| a.first().as_i32().map(Arc::from))
        .unwrap_or_else(|| Arc::from([]))
}
