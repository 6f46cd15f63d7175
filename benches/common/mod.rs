//! Scene-building shorthands shared by the benches that build scenes from commands.

#![allow(dead_code)]

use nodal_nsi::{Arg, Command, Diagnostic, Report};

/// Discards diagnostics: benches time the work, not the printing.
pub struct Quiet;

impl Report for Quiet {
    fn report(&self, _: Diagnostic) {}
}

pub fn translate(x: f64, y: f64, z: f64) -> Arg {
    Arg::double_matrix(
        "transformationmatrix",
        &[[1., 0., 0., 0., 0., 1., 0., 0., 0., 0., 1., 0., x, y, z, 1.]],
    )
}

pub fn create(h: &str, t: &str) -> Command {
    Command::Create {
        handle: h.into(),
        node_type: t.into(),
        args: vec![],
    }
}

pub fn connect(from: &str, to: &str, attr: &str) -> Command {
    Command::Connect {
        from: from.into(),
        from_attr: "".into(),
        to: to.into(),
        to_attr: attr.into(),
        args: vec![],
    }
}

pub fn set(h: &str, args: Vec<Arg>) -> Command {
    Command::SetAttribute {
        handle: h.into(),
        args,
    }
}
