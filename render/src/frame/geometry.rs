//! A snapshot geometry made ready for tracing: triangulated, with the primvars the
//! built-in outputs read (`N`, `st`) bound once.

use crate::mesh::{PolygonMesh, Primvar, PrimvarClass, TriMesh, triangulate};
use nodal_engine::attributes::{Attr, Attributes};
use nodal_engine::geometry::{GeometryDecl, MeshDecl};
use nodal_nsi::{Flags, Values};
use std::sync::Arc;

/// Primvar data kept alive with its binding (class resolved once).
#[derive(Clone, Debug)]
pub struct OwnedPrimvar {
    data: Arc<[f32]>,
    components: usize,
    indices: Option<Arc<[i32]>>,
    class: Option<PrimvarClass>,
}

impl OwnedPrimvar {
    pub fn view<'a>(&'a self, mesh: &TriMesh) -> Option<Primvar<'a>> {
        Primvar::new(
            &self.data,
            self.components,
            self.indices.as_deref(),
            mesh,
            self.class,
        )
        .ok()
    }
}

#[derive(Debug)]
pub struct Prepared {
    pub positions: Arc<[f32]>,
    pub mesh: TriMesh,
    pub n: Option<OwnedPrimvar>,
    pub st: Option<OwnedPrimvar>,
    /// Every other float primvar, for shaders' `getattribute`.
    pub primvars: std::collections::HashMap<String, OwnedPrimvar>,
}

impl OwnedPrimvar {
    /// Floats per value.
    pub fn components(&self) -> usize {
        self.components
    }
}

/// Mesh attributes that are topology or positions, not primvars.
const NOT_PRIMVARS: &[&str] = &["P", "N", "st", "nvertices", "nholes", "clockwisewinding"];

fn flags_class(flags: Flags) -> Option<PrimvarClass> {
    if flags.contains(Flags::PER_FACE) {
        Some(PrimvarClass::PerFace)
    } else if flags.contains(Flags::PER_VERTEX) {
        Some(PrimvarClass::PerVertex)
    } else {
        None
    }
}

/// Binds primvar `name` (`components` floats per value) if present and well-formed;
/// otherwise a message for the caller's one warning.
fn primvar(
    attrs: &Attributes,
    name: &str,
    components: usize,
    mesh: &TriMesh,
) -> Result<Option<OwnedPrimvar>, String> {
    let Some(Attr::Static(arg)) = attrs.get(name) else {
        return Ok(None);
    };
    let Values::F32(data) = arg.values() else {
        return Err(format!("\"{name}\" must be float data"));
    };
    let indices = match attrs.get(&format!("{name}.indices")) {
        Some(Attr::Static(i)) => match i.values() {
            Values::I32(v) => Some(v.clone()),
            _ => return Err(format!("\"{name}.indices\" must be int data")),
        },
        _ => None,
    };
    let mut p = OwnedPrimvar {
        data: data.clone(),
        components,
        indices,
        class: flags_class(arg.flags()),
    };
    match Primvar::new(&p.data, components, p.indices.as_deref(), mesh, p.class) {
        Ok(view) => {
            p.class = Some(view.class());
            Ok(Some(p))
        }
        Err(e) => Err(format!("\"{name}\": {e}")),
    }
}

/// Triangulates a mesh (first time sample of `P`) and binds its primvars. Problems are
/// returned for one warning per geometry.
pub fn prepare(decl: &GeometryDecl, attrs: &Attributes) -> (Option<Prepared>, Vec<String>) {
    let GeometryDecl::Mesh(m) = decl else {
        return (None, vec![]);
    };
    let mut problems = Vec::new();
    let positions = positions(m);
    let poly = PolygonMesh {
        positions: &positions,
        nvertices: &m.nvertices,
        nholes: m.nholes.as_deref(),
        indices: m.p_indices.as_deref(),
        clockwise: m.clockwise,
    };
    let mesh = triangulate(&poly);
    let dropped = mesh.dropped.total();
    if dropped > 0 {
        problems.push(format!(
            "{dropped} degenerate face(s) dropped ({})",
            mesh.dropped
        ));
    }
    let mut bind = |name: &str, c: usize| match primvar(attrs, name, c, &mesh) {
        Ok(p) => p,
        Err(e) => {
            problems.push(format!("{e}; ignored"));
            None
        }
    };
    let n = bind("N", 3);
    let st = bind("st", 2);
    let mut primvars = std::collections::HashMap::new();
    for (name, attr) in &attrs.0 {
        let name = name.to_string();
        let arg = attr.first();
        if NOT_PRIMVARS.contains(&name.as_str())
            || name.ends_with(".indices")
            || name.starts_with("subdivision")
            || !matches!(arg.values(), Values::F32(_))
        {
            continue;
        }
        if let Ok(Some(p)) = primvar(attrs, &name, arg.item_size().max(1), &mesh) {
            primvars.insert(name, p);
        }
    }
    (
        Some(Prepared {
            positions,
            mesh,
            n,
            st,
            primvars,
        }),
        problems,
    )
}

pub fn positions(m: &MeshDecl) -> Arc<[f32]> {
    m.p[0].1.clone()
}
