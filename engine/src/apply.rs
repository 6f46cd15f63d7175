//! Applying one command to the world, in order, recording what it touched.

use crate::Engine;
use crate::attributes::Attributes;
use crate::connection::{ConnFrom, ConnTo, Connection, find_connection, incoming, link, outgoing};
use crate::dirty::Dirty;
use crate::node::{Node, NodeType};
use nodal_nsi::{Arg, Code, Command, Diagnostic, Level, Location, NsiStr};

impl Engine {
    pub(crate) fn diag(
        &self,
        level: Level,
        code: Code,
        origin: Option<&Location>,
        message: String,
    ) {
        self.report
            .report(Diagnostic::new(level, code, message).at(origin));
    }

    fn missing(&self, origin: Option<&Location>, call: &str, handle: &NsiStr) {
        self.diag(
            Level::Error,
            Code::UNKNOWN_NODE,
            origin,
            format!("{call}: there is no node \"{handle}\""),
        );
    }

    pub(crate) fn apply(&mut self, cmd: Command, origin: Option<&Location>, dirty: &mut Dirty) {
        match cmd {
            Command::Begin { .. } | Command::End => self.diag(
                Level::Warning,
                Code::IGNORED_COMMAND,
                origin,
                format!("{} has no effect inside a scene; ignored", cmd.keyword()),
            ),
            // Evaluate is expanded when queued; RenderControl is the context's business, but
            // a call that names no action it knows is reported here, where streams arrive.
            Command::Evaluate { .. } => {}
            Command::RenderControl { args } => self.check_render_control(&args, origin),
            Command::Create {
                handle, node_type, ..
            } => self.create(handle, node_type, origin, dirty),
            Command::Delete { handle, args } => self.delete_call(&handle, &args, origin, dirty),
            Command::Rename { from, to, .. } => self.rename(&from, &to, origin, dirty),
            Command::SetAttribute { handle, args } => {
                self.set_attribute(&handle, None, args, origin, dirty)
            }
            Command::SetAttributeAtTime { handle, time, args } => {
                self.set_attribute(&handle, Some(time), args, origin, dirty)
            }
            Command::DeleteAttribute { handle, name } => {
                self.delete_attribute(&handle, &name, origin, dirty)
            }
            Command::Connect {
                from,
                from_attr,
                to,
                to_attr,
                args,
            } => self.connect(&from, from_attr, &to, to_attr, &args, origin, dirty),
            Command::Disconnect {
                from,
                from_attr,
                to,
                to_attr,
            } => self.disconnect(&from, &from_attr, &to, &to_attr, origin, dirty),
        }
    }

    fn check_render_control(&self, args: &[Arg], origin: Option<&Location>) {
        const ACTIONS: [&str; 6] = ["start", "wait", "synchronize", "suspend", "resume", "stop"];
        let Some(action) = nodal_nsi::arg::find(args, "action") else {
            return self.diag(
                Level::Error,
                Code::MISSING_ARGUMENT,
                origin,
                "RenderControl: no \"action\" (one of start, wait, synchronize, suspend, \
                 resume, stop); the call does nothing"
                    .into(),
            );
        };
        let message = match action.as_strings() {
            Some([name]) if ACTIONS.iter().any(|a| name == a) => return,
            Some([name]) => format!("RenderControl: unknown action \"{name}\""),
            _ => format!(
                "RenderControl: \"action\" must be one string, not {} {}",
                action.count(),
                action.ty()
            ),
        };
        self.diag(
            Level::Error,
            Code::UNKNOWN_VALUE,
            origin,
            format!(
                "{message} (expected one of {}); the call does nothing",
                ACTIONS.join(", ")
            ),
        );
    }

    fn create(
        &mut self,
        handle: NsiStr,
        node_type: NsiStr,
        origin: Option<&Location>,
        dirty: &mut Dirty,
    ) {
        let ty = NodeType::from_name(node_type.as_bytes());
        if let Some(e) = self.entity(handle.as_bytes()) {
            let existing = self.world.get::<Node>(e).map(|n| n.ty.clone());
            if existing.as_ref() != Some(&ty) {
                let was = existing.map(|t| t.name()).unwrap_or_default();
                self.diag(
                    Level::Error,
                    Code::NODE_EXISTS,
                    origin,
                    format!("Create: node \"{handle}\" already exists with type \"{was}\", not \"{node_type}\"; the existing node is kept"),
                );
            }
            return;
        }
        if let NodeType::Unknown(_) = ty {
            self.diag(
                Level::Warning,
                Code::UNKNOWN_NODE_TYPE,
                origin,
                format!("Create: unknown node type \"{node_type}\" for \"{handle}\"; the node is kept but has no effect"),
            );
        }
        if matches!(ty, NodeType::Root | NodeType::Global) {
            self.diag(
                Level::Error,
                Code::PROTECTED_NODE,
                origin,
                format!("Create: \"{node_type}\" nodes cannot be created; \".root\" and \".global\" always exist"),
            );
            return;
        }
        let e = self
            .world
            .spawn((
                Node {
                    handle: handle.clone(),
                    ty,
                },
                Attributes::default(),
            ))
            .id();
        self.world
            .resource_mut::<crate::node::Handles>()
            .0
            .insert(handle, e);
        dirty.created += 1;
    }

    fn set_attribute(
        &mut self,
        handle: &NsiStr,
        time: Option<f64>,
        args: Vec<Arg>,
        origin: Option<&Location>,
        dirty: &mut Dirty,
    ) {
        let call = if time.is_some() {
            "SetAttributeAtTime"
        } else {
            "SetAttribute"
        };
        let Some(e) = self.entity(handle.as_bytes()) else {
            return self.missing(origin, call, handle);
        };
        let mut changed = Vec::new();
        for arg in args {
            if let Err(err) = arg.validate() {
                self.diag(
                    Level::Error,
                    Code::INVALID_ARGUMENT,
                    origin,
                    format!("{call} \"{handle}\": {err}"),
                );
                continue;
            }
            let name = arg.name().clone();
            let Some(mut attrs) = self.world.get_mut::<Attributes>(e) else {
                continue;
            };
            let result = match time {
                None => Ok(attrs.set(arg)),
                Some(t) => attrs.set_at_time(t, arg),
            };
            match result {
                Ok(true) => changed.push(name),
                Ok(false) => {}
                Err(m) => {
                    changed.push(name.clone());
                    self.diag(
                        Level::Error,
                        Code::INVALID_ATTRIBUTE,
                        origin,
                        format!(
                            "SetAttributeAtTime \"{handle}\": a \"{}\" sample does not match the earlier \"{}\" samples of \"{name}\"; the attribute is unset",
                            m.given, m.existing
                        ),
                    );
                }
            }
        }
        for name in changed {
            self.attribute_changed(e, &name, dirty);
        }
    }

    fn delete_attribute(
        &mut self,
        handle: &NsiStr,
        name: &NsiStr,
        origin: Option<&Location>,
        dirty: &mut Dirty,
    ) {
        let Some(e) = self.entity(handle.as_bytes()) else {
            return self.missing(origin, "DeleteAttribute", handle);
        };
        let removed = self
            .world
            .get_mut::<Attributes>(e)
            .is_some_and(|mut a| a.delete(name.as_bytes()));
        if removed {
            self.attribute_changed(e, name, dirty);
        }
    }

    /// Records what a change of attribute `name` on `e` invalidates.
    fn attribute_changed(&mut self, e: bevy_ecs::entity::Entity, name: &NsiStr, dirty: &mut Dirty) {
        dirty.attributes_changed += 1;
        let Some(ty) = self.type_of(e).cloned() else {
            return;
        };
        match ty {
            NodeType::Root | NodeType::Transform if name == "transformationmatrix" => {
                dirty.xform.insert(e);
            }
            NodeType::Instances => {
                dirty.structure.insert(e);
            }
            NodeType::Attributes => {
                dirty.attribute_nodes.insert(e);
            }
            NodeType::FaceSet => {
                dirty
                    .candidates
                    .extend(crate::facesets::meshes_of(&self.world, e));
            }
            NodeType::Shader => {
                dirty.shaders.insert(e);
            }
            NodeType::Global => dirty.globals = true,
            NodeType::Screen | NodeType::OutputLayer | NodeType::OutputDriver => {
                dirty.outputs = true
            }
            t if t.is_camera() => dirty.cameras = true,
            t if t.is_geometry() => {
                dirty.geometry.insert(e);
            }
            _ => {}
        }
    }

    /// Records what adding or removing the connection `from.from_attr → to.to_attr`
    /// invalidates.
    pub(crate) fn connection_changed(
        &mut self,
        from: bevy_ecs::entity::Entity,
        to: bevy_ecs::entity::Entity,
        to_attr: &[u8],
        dirty: &mut Dirty,
    ) {
        dirty.connections_changed += 1;
        let from_ty = self.type_of(from).cloned();
        let to_ty = self.type_of(to).cloned();
        match to_attr {
            b"objects" | b"sourcemodels" => {
                dirty.structure.insert(to);
            }
            b"facesets" => {
                dirty.candidates.insert(to);
            }
            b"geometryattributes" => {
                if to_ty == Some(NodeType::FaceSet) {
                    dirty.candidates.insert(to);
                    dirty
                        .candidates
                        .extend(crate::facesets::meshes_of(&self.world, to));
                } else if to_ty == Some(NodeType::Set) {
                    for m in incoming(&self.world, to, Some(b"members")) {
                        dirty.candidates.insert(m.from);
                    }
                } else {
                    dirty.candidates.insert(to);
                }
            }
            b"members" => {
                dirty.candidates.insert(from);
            }
            _ => {}
        }
        if to_ty == Some(NodeType::Attributes) && !to_attr.is_empty() {
            dirty.attribute_nodes.insert(to);
        }
        if to_ty == Some(NodeType::Shader) {
            dirty.shaders.insert(to);
        } else if from_ty == Some(NodeType::Shader) {
            dirty.shaders.insert(from);
        }
        let output = |t: &Option<NodeType>| {
            t.as_ref().is_some_and(|t| {
                t.is_camera()
                    || matches!(
                        t,
                        NodeType::Screen | NodeType::OutputLayer | NodeType::OutputDriver
                    )
            })
        };
        if output(&to_ty) || output(&from_ty) {
            dirty.outputs = true;
        }
        if to_ty == Some(NodeType::Global) {
            dirty.globals = true;
        }
    }

    #[allow(clippy::too_many_arguments)]
    fn connect(
        &mut self,
        from: &NsiStr,
        from_attr: NsiStr,
        to: &NsiStr,
        to_attr: NsiStr,
        args: &[Arg],
        origin: Option<&Location>,
        dirty: &mut Dirty,
    ) {
        if from == nodal_nsi::ALL || to == nodal_nsi::ALL {
            return self.diag(
                Level::Error,
                Code::BAD_CONNECTION,
                origin,
                format!("Connect: \".all\" is a wildcard for Disconnect only (Connect \"{from}\" → \"{to}\")"),
            );
        }
        let (Some(f), Some(t)) = (self.entity(from.as_bytes()), self.entity(to.as_bytes())) else {
            let which = if self.entity(from.as_bytes()).is_none() {
                from
            } else {
                to
            };
            return self.missing(origin, "Connect", which);
        };
        if find_connection(&self.world, f, from_attr.as_bytes(), t, to_attr.as_bytes()).is_some() {
            return;
        }
        for arg in args {
            if let Err(err) = arg.validate() {
                self.diag(
                    Level::Error,
                    Code::INVALID_ARGUMENT,
                    origin,
                    format!("Connect \"{from}\" → \"{to}\": {err}"),
                );
            }
        }
        if let Some(cycle) = self.would_cycle(f, t, to_attr.as_bytes()) {
            let names: Vec<String> = cycle
                .iter()
                .map(|e| format!("\"{}\"", self.handle_of(*e)))
                .collect();
            return self.diag(
                Level::Error,
                Code::CYCLE,
                origin,
                format!(
                    "Connect \"{from}\" → \"{to}\".\"{to_attr}\" would close a cycle: {}; connection rejected",
                    names.join(" → ")
                ),
            );
        }
        let valid: Vec<Arg> = args
            .iter()
            .filter(|a| a.validate().is_ok())
            .cloned()
            .collect();
        let seq = self.next_seq;
        self.next_seq += 1;
        let conn = Connection::new(from_attr, to_attr.clone(), seq, &valid);
        self.world.spawn((ConnFrom(f), ConnTo(t), conn));
        self.connection_changed(f, t, to_attr.as_bytes(), dirty);
    }

    fn disconnect(
        &mut self,
        from: &NsiStr,
        from_attr: &NsiStr,
        to: &NsiStr,
        to_attr: &NsiStr,
        origin: Option<&Location>,
        dirty: &mut Dirty,
    ) {
        let all = |s: &NsiStr| s == nodal_nsi::ALL;
        let lookup = |h: &NsiStr| {
            if all(h) {
                Ok(None)
            } else {
                self.entity(h.as_bytes()).map(Some).ok_or(())
            }
        };
        let (f, t) = match (lookup(from), lookup(to)) {
            (Ok(f), Ok(t)) => (f, t),
            (Err(()), _) => return self.missing(origin, "Disconnect", from),
            (_, Err(())) => return self.missing(origin, "Disconnect", to),
        };
        let candidates: Vec<bevy_ecs::entity::Entity> = match (f, t) {
            (Some(f), _) => outgoing(&self.world, f, None)
                .into_iter()
                .map(|l| l.entity)
                .collect(),
            (None, Some(t)) => incoming(&self.world, t, None)
                .into_iter()
                .map(|l| l.entity)
                .collect(),
            (None, None) => {
                let mut q = self
                    .world
                    .query::<(bevy_ecs::entity::Entity, &Connection)>();
                q.iter(&self.world).map(|(e, _)| e).collect()
            }
        };
        for c in candidates {
            let Some(l) = link(&self.world, c) else {
                continue;
            };
            let matches = t.is_none_or(|t| l.to == t)
                && f.is_none_or(|f| l.from == f)
                && (all(from_attr) || l.conn.from_attr == *from_attr)
                && (all(to_attr) || l.conn.to_attr == *to_attr);
            if matches {
                self.world.despawn(c);
                self.connection_changed(l.from, l.to, l.conn.to_attr.as_bytes(), dirty);
            }
        }
    }
}
