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

/// The interpolation of `curves`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum CurveBasis {
    CatmullRom,
    BSpline,
    Linear,
}

impl CurveBasis {
    /// Vertices a curve needs at least.
    pub fn min_vertices(self) -> i64 {
        match self {
            CurveBasis::Linear => 2,
            _ => 4,
        }
    }
}

/// Validated `curves`: `nvertices` expanded to one value per curve.
#[derive(Clone, Debug, PartialEq)]
pub struct CurvesDecl {
    pub p: Vec<(Option<f64>, Arc<[f32]>)>,
    pub nvertices: Arc<[i32]>,
    pub basis: CurveBasis,
    pub width: Option<Arc<[f32]>>,
}

/// Validated `particles`.
#[derive(Clone, Debug, PartialEq)]
pub struct ParticlesDecl {
    pub p: Vec<(Option<f64>, Arc<[f32]>)>,
    /// One value, or one per particle.
    pub width: Arc<[f32]>,
    pub id: Option<Arc<[i32]>>,
}

/// What a renderer needs to know about a geometry change.
#[derive(Clone, Debug, PartialEq)]
pub enum GeometryDecl {
    Mesh(MeshDecl),
    Curves(CurvesDecl),
    Particles(ParticlesDecl),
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
            (GeometryDecl::Curves(a), GeometryDecl::Curves(b)) => {
                a.nvertices == b.nvertices && a.basis == b.basis && same_sizes(&a.p, &b.p)
            }
            (GeometryDecl::Particles(a), GeometryDecl::Particles(b)) => {
                a.id == b.id && same_sizes(&a.p, &b.p)
            }
            (GeometryDecl::Other, GeometryDecl::Other) => true,
            _ => false,
        }
    }
}

fn same_sizes(a: &[(Option<f64>, Arc<[f32]>)], b: &[(Option<f64>, Arc<[f32]>)]) -> bool {
    a.len() == b.len()
        && a.iter()
            .zip(b)
            .all(|(x, y)| x.0 == y.0 && x.1.len() == y.1.len())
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

/// The samples of `P` (one static value, or one per time).
type PointSamples = Vec<(Option<f64>, Arc<[f32]>)>;

/// `P`, required; with `same_size`, every time sample must hold as many points as the
/// first (particles with `id` may vary).
fn point_samples(attrs: &Attributes, same_size: bool) -> Result<PointSamples, String> {
    let p: PointSamples = match attrs.get("P") {
        None => return Err("\"P\" is missing".into()),
        Some(Attr::Static(a)) => vec![(None, points(a)?)],
        Some(Attr::Samples(s)) => s
            .iter()
            .map(|(t, a)| points(a).map(|p| (Some(*t), p)))
            .collect::<Result<_, _>>()?,
    };
    let first = p[0].1.len();
    if same_size && let Some((t, bad)) = p.iter().find(|(_, s)| s.len() != first) {
        return Err(format!(
            "\"P\" has {} points at time {} but {} at the first sample",
            bad.len() / 3,
            t.unwrap_or(0.0),
            first / 3
        ));
    }
    Ok(p)
}

/// A float attribute with one value, or one per item (`items`), if present.
fn per_item_floats(
    attrs: &Attributes,
    name: &str,
    items: usize,
    what: &str,
) -> Result<Option<Arc<[f32]>>, String> {
    match attrs.get(name) {
        None => Ok(None),
        Some(attr) => match attr.first().values() {
            nodal_nsi::Values::F32(v) if v.len() == 1 || v.len() == items => Ok(Some(v.clone())),
            nodal_nsi::Values::F32(v) => Err(format!(
                "\"{name}\" has {} values; it takes one, or one per {what} ({items})",
                v.len()
            )),
            _ => Err(format!("\"{name}\" must be float data")),
        },
    }
}

fn decode_mesh(attrs: &Attributes) -> Result<MeshDecl, String> {
    let p = point_samples(attrs, true)?;
    let n_points = p[0].1.len() / 3;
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
fn decode_curves(attrs: &Attributes) -> Result<CurvesDecl, String> {
    let p = point_samples(attrs, true)?;
    let n_points = (p[0].1.len() / 3) as i64;
    let basis = match attrs
        .get("basis")
        .and_then(|a| a.first().as_strings())
        .and_then(|s| s.first().cloned())
    {
        None => CurveBasis::CatmullRom,
        Some(b) if b == "catmull-rom" => CurveBasis::CatmullRom,
        Some(b) if b == "b-spline" => CurveBasis::BSpline,
        Some(b) if b == "linear" => CurveBasis::Linear,
        Some(b) => {
            return Err(format!(
                "unknown \"basis\" \"{b}\" (b-spline, catmull-rom, linear)"
            ));
        }
    };
    let given = ints(attrs, "nvertices")?.ok_or("\"nvertices\" is missing")?;
    let nvertices: Arc<[i32]> = match &*given {
        // One value for every curve: the curves share it.
        [n] if *n > 0 => {
            if n_points % i64::from(*n) != 0 {
                return Err(format!(
                    "\"P\" has {n_points} points, not a whole number of curves of {n}"
                ));
            }
            vec![*n; (n_points / i64::from(*n)) as usize].into()
        }
        v => {
            let total: i64 = v.iter().map(|&n| i64::from(n)).sum();
            if total != n_points {
                return Err(format!(
                    "\"nvertices\" adds up to {total} but \"P\" has {n_points} points"
                ));
            }
            given.clone()
        }
    };
    if let Some(bad) = nvertices
        .iter()
        .position(|&n| i64::from(n) < basis.min_vertices())
    {
        return Err(format!(
            "curve {bad} has {} vertices; a {basis:?} curve needs at least {}",
            nvertices[bad],
            basis.min_vertices()
        ));
    }
    let width = per_item_floats(attrs, "width", n_points as usize, "vertex")?;
    Ok(CurvesDecl {
        p,
        nvertices,
        basis,
        width,
    })
}

fn decode_particles(attrs: &Attributes) -> Result<ParticlesDecl, String> {
    let id = ints(attrs, "id").or_else(|_| match attrs.get("id") {
        // `id` is set per time sample, like the P it goes with.
        Some(a) => a
            .first()
            .as_i32()
            .map(|v| Some(Arc::from(v)))
            .ok_or_else(|| "\"id\" must be int".to_string()),
        None => Ok(None),
    })?;
    let p = point_samples(attrs, id.is_none())?;
    let n = p[0].1.len() / 3;
    if let Some(id) = &id
        && id.len() != n
    {
        return Err(format!("\"id\" has {} values for {n} particles", id.len()));
    }
    let width = per_item_floats(attrs, "width", n, "particle")?.ok_or("\"width\" is missing")?;
    Ok(ParticlesDecl { p, width, id })
}

pub fn decode(ty: &NodeType, attrs: &Attributes) -> Result<GeometryDecl, String> {
    match ty {
        NodeType::Mesh => decode_mesh(attrs).map(GeometryDecl::Mesh),
        NodeType::Curves => decode_curves(attrs).map(GeometryDecl::Curves),
        NodeType::Particles => decode_particles(attrs).map(GeometryDecl::Particles),
        _ => Ok(GeometryDecl::Other),
    }
}
