//! The NSI calls as data.

use crate::arg::Arg;
use crate::diagnostic::Location;
use crate::nsi_str::NsiStr;

/// One NSI call. The twelve calls of the manual: `Begin`/`End` open and close a context
/// (a stream may carry them; the engine ignores them with a warning), the other ten edit
/// or control the scene.
#[derive(Clone, Debug, PartialEq)]
pub enum Command {
    Begin {
        args: Vec<Arg>,
    },
    End,
    Create {
        handle: NsiStr,
        node_type: NsiStr,
        args: Vec<Arg>,
    },
    Delete {
        handle: NsiStr,
        args: Vec<Arg>,
    },
    Rename {
        from: NsiStr,
        to: NsiStr,
        args: Vec<Arg>,
    },
    SetAttribute {
        handle: NsiStr,
        args: Vec<Arg>,
    },
    SetAttributeAtTime {
        handle: NsiStr,
        time: f64,
        args: Vec<Arg>,
    },
    DeleteAttribute {
        handle: NsiStr,
        name: NsiStr,
    },
    Connect {
        from: NsiStr,
        from_attr: NsiStr,
        to: NsiStr,
        to_attr: NsiStr,
        args: Vec<Arg>,
    },
    Disconnect {
        from: NsiStr,
        from_attr: NsiStr,
        to: NsiStr,
        to_attr: NsiStr,
    },
    Evaluate {
        args: Vec<Arg>,
    },
    RenderControl {
        args: Vec<Arg>,
    },
}

impl Command {
    /// The call's name, as the ASCII stream spells it.
    pub fn keyword(&self) -> &'static str {
        match self {
            Command::Begin { .. } => "Begin",
            Command::End => "End",
            Command::Create { .. } => "Create",
            Command::Delete { .. } => "Delete",
            Command::Rename { .. } => "Rename",
            Command::SetAttribute { .. } => "SetAttribute",
            Command::SetAttributeAtTime { .. } => "SetAttributeAtTime",
            Command::DeleteAttribute { .. } => "DeleteAttribute",
            Command::Connect { .. } => "Connect",
            Command::Disconnect { .. } => "Disconnect",
            Command::Evaluate { .. } => "Evaluate",
            Command::RenderControl { .. } => "RenderControl",
        }
    }

    /// The optional arguments, if the call takes any.
    pub fn args(&self) -> &[Arg] {
        match self {
            Command::Begin { args }
            | Command::Create { args, .. }
            | Command::Delete { args, .. }
            | Command::Rename { args, .. }
            | Command::SetAttribute { args, .. }
            | Command::SetAttributeAtTime { args, .. }
            | Command::Connect { args, .. }
            | Command::Evaluate { args }
            | Command::RenderControl { args } => args,
            Command::End | Command::DeleteAttribute { .. } | Command::Disconnect { .. } => &[],
        }
    }

    /// Equality with floats compared bit for bit (NaN payloads, signed zeros).
    pub fn bit_eq(&self, other: &Command) -> bool {
        let same_args =
            |a: &[Arg], b: &[Arg]| a.len() == b.len() && a.iter().zip(b).all(|(x, y)| x.bit_eq(y));
        match (self, other) {
            (
                Command::SetAttributeAtTime {
                    handle: h1,
                    time: t1,
                    args: a1,
                },
                Command::SetAttributeAtTime {
                    handle: h2,
                    time: t2,
                    args: a2,
                },
            ) => h1 == h2 && t1.to_bits() == t2.to_bits() && same_args(a1, a2),
            _ => {
                std::mem::discriminant(self) == std::mem::discriminant(other)
                    && same_args(self.args(), other.args())
                    && self.strip_args() == other.strip_args()
            }
        }
    }

    fn strip_args(&self) -> Command {
        let mut c = self.clone();
        match &mut c {
            Command::Begin { args }
            | Command::Create { args, .. }
            | Command::Delete { args, .. }
            | Command::Rename { args, .. }
            | Command::SetAttribute { args, .. }
            | Command::SetAttributeAtTime { args, .. }
            | Command::Connect { args, .. }
            | Command::Evaluate { args }
            | Command::RenderControl { args } => args.clear(),
            Command::End | Command::DeleteAttribute { .. } | Command::Disconnect { .. } => {}
        }
        c
    }
}

/// Anything that consumes NSI calls in order: the engine, a stream writer, a recorder.
/// `origin` is where the command was read from, when it came from a stream, so that the
/// sink's own diagnostics can name the position.
pub trait CommandSink {
    fn command(&mut self, command: Command, origin: Option<&Location>);
}

impl CommandSink for Vec<Command> {
    fn command(&mut self, command: Command, _origin: Option<&Location>) {
        self.push(command);
    }
}
