//! Connections: one entity per NSI connection, related to its two nodes, so that deleting
//! a node despawns its connections and each node keeps exact lists of both directions.

use bevy_ecs::prelude::*;
use nodal_nsi::{Arg, NsiStr, arg::find};

/// The source node of a connection.
#[derive(Component, Debug)]
#[relationship(relationship_target = OutConns)]
pub struct ConnFrom(pub Entity);

/// The destination node of a connection.
#[derive(Component, Debug)]
#[relationship(relationship_target = InConns)]
pub struct ConnTo(pub Entity);

/// The connections leaving a node. Despawning the node despawns them.
#[derive(Component, Debug)]
#[relationship_target(relationship = ConnFrom, linked_spawn)]
pub struct OutConns(Vec<Entity>);

/// The connections arriving at a node. Despawning the node despawns them.
#[derive(Component, Debug)]
#[relationship_target(relationship = ConnTo, linked_spawn)]
pub struct InConns(Vec<Entity>);

impl OutConns {
    pub fn list(&self) -> &[Entity] {
        &self.0
    }
}

impl InConns {
    pub fn list(&self) -> &[Entity] {
        &self.0
    }
}

/// The ports and parameters of a connection. `seq` is its creation order, which breaks
/// ties in attribute resolution (first connected wins) and orders children.
#[derive(Component, Clone, Debug)]
pub struct Connection {
    pub from_attr: NsiStr,
    pub to_attr: NsiStr,
    pub seq: u64,
    /// `value`: the value injected for rays from the source (visibility overrides).
    pub value: Option<Arg>,
    pub priority: i32,
    /// > 0 stops a recursive delete from crossing this connection.
    pub strength: i32,
    /// Orders `instances.sourcemodels`.
    pub index: Option<i32>,
    /// `sun` or `background` on an environment → `outputlayer.lightset` connection.
    pub component: Option<NsiStr>,
}

fn single_int(args: &[Arg], name: &str) -> Option<i32> {
    find(args, name)
        .and_then(|a| a.as_i32())
        .and_then(|v| v.first().copied())
}

impl Connection {
    pub fn new(from_attr: NsiStr, to_attr: NsiStr, seq: u64, args: &[Arg]) -> Connection {
        Connection {
            from_attr,
            to_attr,
            seq,
            value: find(args, "value").cloned(),
            priority: single_int(args, "priority").unwrap_or(0),
            strength: single_int(args, "strength").unwrap_or(0),
            index: single_int(args, "index"),
            component: find(args, "component")
                .and_then(|a| a.as_strings())
                .and_then(|s| s.first().cloned()),
        }
    }
}

/// One resolved connection, as the engine's graph walks see it.
#[derive(Clone, Debug)]
pub struct Link {
    pub entity: Entity,
    pub from: Entity,
    pub to: Entity,
    pub conn: Connection,
}

/// Connections arriving at `node`, optionally only those into attribute `to_attr`, in
/// creation order.
pub fn incoming(world: &World, node: Entity, to_attr: Option<&[u8]>) -> Vec<Link> {
    let Some(ins) = world.get::<InConns>(node) else {
        return Vec::new();
    };
    let mut v: Vec<Link> = ins
        .list()
        .iter()
        .filter_map(|&c| link(world, c))
        .filter(|l| to_attr.is_none_or(|a| l.conn.to_attr.as_bytes() == a))
        .collect();
    v.sort_by_key(|l| l.conn.seq);
    v
}

/// Connections leaving `node`, optionally only those into attribute `to_attr`, in
/// creation order.
pub fn outgoing(world: &World, node: Entity, to_attr: Option<&[u8]>) -> Vec<Link> {
    let Some(outs) = world.get::<OutConns>(node) else {
        return Vec::new();
    };
    let mut v: Vec<Link> = outs
        .list()
        .iter()
        .filter_map(|&c| link(world, c))
        .filter(|l| to_attr.is_none_or(|a| l.conn.to_attr.as_bytes() == a))
        .collect();
    v.sort_by_key(|l| l.conn.seq);
    v
}

pub fn link(world: &World, c: Entity) -> Option<Link> {
    let e = world.get_entity(c).ok()?;
    Some(Link {
        entity: c,
        from: e.get::<ConnFrom>()?.0,
        to: e.get::<ConnTo>()?.0,
        conn: e.get::<Connection>()?.clone(),
    })
}

/// The connection between these exact ports, if it exists.
pub fn find_connection(
    world: &World,
    from: Entity,
    from_attr: &[u8],
    to: Entity,
    to_attr: &[u8],
) -> Option<Entity> {
    outgoing(world, from, Some(to_attr))
        .into_iter()
        .find(|l| l.to == to && l.conn.from_attr.as_bytes() == from_attr)
        .map(|l| l.entity)
}
