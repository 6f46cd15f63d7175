//! The current NSI state as commands: replaying them into a fresh engine rebuilds the same
//! scene from scratch (the reference for the incremental-equals-scratch invariant).

use crate::Engine;
use crate::attributes::{Attr, Attributes};
use crate::connection::{ConnFrom, ConnTo, Connection};
use crate::node::{Node, NodeType};
use nodal_nsi::{Arg, Command, NsiStr};

impl Engine {
    /// Creates, attribute settings and connections (in creation order) describing the
    /// applied scene. Queued edits are not included.
    pub fn dump(&mut self) -> Vec<Command> {
        let mut out = Vec::new();
        let mut q = self.world.query::<(&Node, &Attributes)>();
        let mut nodes: Vec<(NsiStr, NodeType, Attributes)> = q
            .iter(&self.world)
            .map(|(n, a)| (n.handle.clone(), n.ty.clone(), a.clone()))
            .collect();
        nodes.sort_by(|a, b| a.0.cmp(&b.0));
        for (handle, ty, _) in &nodes {
            if !matches!(ty, NodeType::Root | NodeType::Global) {
                out.push(Command::Create {
                    handle: handle.clone(),
                    node_type: ty.name().into(),
                    args: vec![],
                });
            }
        }
        for (handle, _, attrs) in nodes {
            let statics: Vec<Arg> = attrs
                .0
                .values()
                .filter_map(|a| match a {
                    Attr::Static(arg) => Some(arg.clone()),
                    Attr::Samples(_) => None,
                })
                .collect();
            if !statics.is_empty() {
                out.push(Command::SetAttribute {
                    handle: handle.clone(),
                    args: statics,
                });
            }
            for a in attrs.0.values() {
                if let Attr::Samples(s) = a {
                    for (t, arg) in s {
                        out.push(Command::SetAttributeAtTime {
                            handle: handle.clone(),
                            time: *t,
                            args: vec![arg.clone()],
                        });
                    }
                }
            }
        }
        let mut qc = self.world.query::<(&ConnFrom, &ConnTo, &Connection)>();
        let mut conns: Vec<(u64, Command)> = qc
            .iter(&self.world)
            .map(|(f, t, c)| {
                let mut args = Vec::new();
                if let Some(v) = &c.value {
                    args.push(v.clone());
                }
                if c.priority != 0 {
                    args.push(Arg::integer("priority", &[c.priority]));
                }
                if c.strength != 0 {
                    args.push(Arg::integer("strength", &[c.strength]));
                }
                if let Some(i) = c.index {
                    args.push(Arg::integer("index", &[i]));
                }
                if let Some(comp) = &c.component {
                    args.push(Arg::string("component", std::slice::from_ref(comp)));
                }
                (
                    c.seq,
                    (f.0, c.from_attr.clone(), t.0, c.to_attr.clone(), args),
                )
            })
            .map(|(seq, (f, fa, t, ta, args))| {
                (
                    seq,
                    Command::Connect {
                        from: self.handle_of(f),
                        from_attr: fa,
                        to: self.handle_of(t),
                        to_attr: ta,
                        args,
                    },
                )
            })
            .collect();
        conns.sort_by_key(|(s, _)| *s);
        out.extend(conns.into_iter().map(|(_, c)| c));
        out
    }
}
