//! Intrinsic attributes of geometry, decoded and validated. An invalid geometry is reported
//! once (when its attributes change) and skipped until fixed.

use crate::attributes::{Attr, Attributes};
use crate::node::NodeType;
use nodal_nsi::{Arg, Type};
use std::sync::Arc;

/// A validated polygon mesh. `P` may have motion samples, all of the same size.
#[derive(Clone, Debug, PartialEq)]
pub struct MeshDecl {
    pub p: Vec<(Option<f64>, Arc<[f32]>)>,
    pub nvertices: Arc<[i32]>,
    pub nholes: Option<Arc<[i32]>>,
    pub p_indices: Option<Arc<[i32]>>,
    pub clockwise: bool,
}

impl MeshDecl {
    /// Faces (outer loops), which `nholes` counts when given.
    pub fn face_count(&self) -> usize {
        self.nholes
            .as_ref()
            .map_or(self.nvertices.len(), |h| h.len())
    }
}

/// What a renderer needs to know about a geometry change.
#[derive(Clone, Debug, PartialEq)]
pub enum GeometryDecl {
    Mesh(MeshDecl),
    /// Geometry without topology the engine validates (plane, environment, …).
    Other,
}

impl GeometryDecl {
    /// Everything but the point positions: a change here needs a new BLAS; a change of
    /// the positions alone needs a refit.
    pub fn same_topology(&self, other: &GeometryDecl) -> bool {
        match (self, other) {
            (GeometryDecl::Mesh(a), GeometryDecl::Mesh(b)) => {
                a.nvertices == b.nvertices
                    && a.nholes == b.nholes
                    && a.p_indices == b.p_indices
                    && a.clockwise == b.clockwise
                    && a.p.len() == b.p.len()
                    && a.p
                        .iter()
                        .zip(&b.p)
                        .all(|(x, y)| x.0 == y.0 && x.1.len() == y.1.len())
            }
            (GeometryDecl::Other, GeometryDecl::Other) => true,
            _ => false,
        }
    }
}

fn ints(attrs: &Attributes, name: &str) -> Result<Option<Arc<[i32]>>, String> {
    match attrs.get(name) {
        None => Ok(None),
        Some(Attr::Static(a)) => match (a.ty(), a.values()) {
            (Type::Integer, nodal_nsi::Values::I32(v)) => Ok(Some(v.clone())),
            _ => Err(format!("\"{name}\" must be int, got {}", a.ty())),
        },
        Some(Attr::Samples(_)) => Err(format!("\"{name}\" cannot vary over time")),
    }
}

fn points(a: &Arg) -> Result<Arc<[f32]>, String> {
    match (a.ty(), a.values()) {
        (Type::Point | Type::Vector | Type::Normal | Type::Color, nodal_nsi::Values::F32(v))
            if !a.is_array() =>
        {
            Ok(v.clone())
        }
        (Type::Float, nodal_nsi::Values::F32(v)) if a.is_array() && a.array_length() == 3 => {
            Ok(v.clone())
        }
        _ => Err(format!("\"P\" must be point data, got {}", a.ty())),
    }
}

fn decode_mesh(attrs: &Attributes) -> Result<MeshDecl, String> {
    let p = match attrs.get("P") {
        None => return Err("\"P\" is missing".into()),
        Some(Attr::Static(a)) => vec![(None, points(a)?)],
        Some(Attr::Samples(s)) => s
            .iter()
            .map(|(t, a)| points(a).map(|p| (Some(*t), p)))
            .collect::<Result<_, _>>()?,
    };
    let n_points = p[0].1.len() / 3;
    if let Some((t, bad)) = p.iter().find(|(_, s)| s.len() != p[0].1.len()) {
        return Err(format!(
            "\"P\" has {} points at time {} but {n_points} at the first sample",
            bad.len() / 3,
            t.unwrap_or(0.0)
        ));
    }
    let p_indices = ints(attrs, "P.indices")?;
    let nholes = ints(attrs, "nholes")?;
    // The cookbook's minimal mesh gives only P: one polygon through every point.
    let nvertices = match ints(attrs, "nvertices")? {
        Some(v) => v,
        None => {
            let n = p_indices.as_ref().map_or(n_points, |i| i.len());
            Arc::from(vec![i32::try_from(n).map_err(|_| "too many points")?])
        }
    };
    if let Some(bad) = nvertices.iter().position(|&n| n < 0) {
        return Err(format!(
            "\"nvertices\"[{bad}] is negative ({})",
            nvertices[bad]
        ));
    }
    if let Some(h) = &nholes {
        if let Some(bad) = h.iter().position(|&n| n < 0) {
            return Err(format!("\"nholes\"[{bad}] is negative ({})", h[bad]));
        }
        let loops: i64 = h.iter().map(|&n| i64::from(n) + 1).sum();
        if loops != nvertices.len() as i64 {
            return Err(format!(
                "\"nholes\" describes {loops} loops ({} faces plus their holes) but \"nvertices\" has {} values",
                h.len(),
                nvertices.len()
            ));
        }
    }
    let face_vertices: i64 = nvertices.iter().map(|&n| i64::from(n)).sum();
    match &p_indices {
        Some(idx) => {
            if idx.len() as i64 != face_vertices {
                return Err(format!(
                    "\"P.indices\" has {} values but \"nvertices\" adds up to {face_vertices}",
                    idx.len()
                ));
            }
            if let Some(bad) = idx.iter().position(|&i| i < 0 || i as usize >= n_points) {
                return Err(format!(
                    "\"P.indices\"[{bad}] = {} is outside the {n_points} points of \"P\"",
                    idx[bad]
                ));
            }
        }
        None => {
            if n_points as i64 != face_vertices {
                return Err(format!(
                    "\"P\" has {n_points} points but \"nvertices\" adds up to {face_vertices} (give \"P.indices\" to share points)"
                ));
            }
        }
    }
    let clockwise = matches!(attrs.get("clockwisewinding"), Some(Attr::Static(a)) if a.as_i32().is_some_and(|v| v.first() == Some(&1)));
    Ok(MeshDecl {
        p,
        nvertices,
        nholes,
        p_indices,
        clockwise,
    })
}

/// Decodes the intrinsic attributes of a geometry node of type `ty`.
pub fn decode(ty: &NodeType, attrs: &Attributes) -> Result<GeometryDecl, String> {
    match ty {
        NodeType::Mesh => decode_mesh(attrs).map(GeometryDecl::Mesh),
        _ => Ok(GeometryDecl::Other),
    }
}
