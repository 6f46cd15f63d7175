//! An NSI polygon mesh (nsi-spec §B.5, §E.5) into triangles that remember where they came
//! from, so any primvar class can be interpolated on them.

use super::face::{Corner, Face, Reject, Sink};

/// A polygon mesh as NSI gives it.
#[derive(Clone, Copy, Debug, Default)]
pub struct PolygonMesh<'a> {
    /// `P`: xyz triples, one per point.
    pub positions: &'a [f32],
    /// `nvertices`: vertices per loop. Without `nholes` every loop is a face.
    pub nvertices: &'a [i32],
    /// `nholes`: holes per face; each face then takes `nholes + 1` loops of `nvertices`,
    /// the outer loop first.
    pub nholes: Option<&'a [i32]>,
    /// `P.indices`: one point index per face-vertex; without it face-vertex `i` is point `i`.
    pub indices: Option<&'a [i32]>,
    /// `clockwisewinding`: clockwise loops are front-facing.
    pub clockwise: bool,
}

impl PolygonMesh<'_> {
    pub fn face_count(&self) -> usize {
        self.nholes.map_or(self.nvertices.len(), <[i32]>::len)
    }

    pub fn point_count(&self) -> usize {
        self.positions.len() / 3
    }

    /// Face-vertices the loops declare (negative counts count as 0).
    pub fn face_vertex_count(&self) -> usize {
        self.nvertices
            .iter()
            .fold(0usize, |s, &n| s.saturating_add(n.max(0) as usize))
    }
}

/// Faces that gave no triangles, by cause, for one warning per mesh.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Dropped {
    /// Fewer than 3 distinct vertices in the outer loop.
    pub too_few_vertices: usize,
    /// A NaN or infinite position.
    pub non_finite: usize,
    /// A point used twice by one face other than by neighbouring vertices (a pinched or
    /// figure-eight polygon; `[a b c c]` is merged into the triangle `a b c` instead).
    pub repeated_index: usize,
    /// No area (collinear or coincident points).
    pub zero_area: usize,
    /// Counts or indices that point outside the data (the engine validates these, so this
    /// only happens with unchecked input).
    pub malformed: usize,
}

/// The counts that are not zero, as "2 with fewer than 3 distinct vertices, 1 with a
/// non-finite point".
impl std::fmt::Display for Dropped {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let kinds = [
            (self.too_few_vertices, "with fewer than 3 distinct vertices"),
            (self.non_finite, "with a non-finite point"),
            (self.repeated_index, "using a point twice"),
            (self.zero_area, "of zero area"),
            (self.malformed, "with counts or indices out of range"),
        ];
        let parts: Vec<String> = kinds
            .iter()
            .filter(|(n, _)| *n > 0)
            .map(|(n, what)| format!("{n} {what}"))
            .collect();
        f.write_str(&parts.join(", "))
    }
}

impl Dropped {
    pub fn total(&self) -> usize {
        self.too_few_vertices
            + self.non_finite
            + self.repeated_index
            + self.zero_area
            + self.malformed
    }
}

/// A triangulated mesh. Triangle `t` has the points `triangles[t]`, counter-clockwise seen
/// from its front (whatever `clockwisewinding` was), comes from face `faces[t]` and its
/// corners are the face-vertices `corners[t]`.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct TriMesh {
    pub triangles: Vec<[u32; 3]>,
    pub faces: Vec<u32>,
    pub corners: Vec<[u32; 3]>,
    pub face_count: usize,
    pub point_count: usize,
    pub face_vertex_count: usize,
    pub dropped: Dropped,
    /// Faces (self-intersecting ones, in practice) the ear clipper could cover only in
    /// part; the triangles it found are kept.
    pub incomplete: usize,
}

impl TriMesh {
    pub fn len(&self) -> usize {
        self.triangles.len()
    }

    pub fn is_empty(&self) -> bool {
        self.triangles.is_empty()
    }
}

/// Triangulates every face of `mesh`. Never panics: a face that cannot be used is counted
/// in [`TriMesh::dropped`] and skipped.
pub fn triangulate(mesh: &PolygonMesh<'_>) -> TriMesh {
    let point_count = mesh.point_count();
    let face_count = mesh.face_count();
    let fv_available = mesh.indices.map_or(point_count, <[i32]>::len);
    let mut out = TriMesh {
        face_count,
        point_count,
        face_vertex_count: mesh.face_vertex_count(),
        ..TriMesh::default()
    };
    let guess = fv_available.min(mesh.face_vertex_count());
    out.triangles.reserve(guess);
    out.corners.reserve(guess);
    out.faces.reserve(guess);
    let mut face = Face::default();
    let mut fv = 0usize;
    let mut next_loop = 0usize;
    for f in 0..face_count {
        let loops = match mesh.nholes {
            Some(h) => h[f].max(0) as usize + 1,
            None => 1,
        };
        let mut ok = mesh.nholes.is_none_or(|h| h[f] >= 0);
        face.clear();
        for _ in 0..loops {
            let Some(&n) = mesh.nvertices.get(next_loop) else {
                ok = false;
                break;
            };
            next_loop += 1;
            ok &= n >= 0;
            let n = n.max(0) as usize;
            let end = fv.saturating_add(n);
            if end > fv_available {
                ok = false;
                fv = fv_available;
                break;
            }
            face.begin_loop();
            for k in fv..end {
                let point = mesh
                    .indices
                    .map_or(Some(k), |idx| usize::try_from(idx[k]).ok());
                match point {
                    Some(p) if p < point_count => face.push(Corner {
                        point: p as u32,
                        fv: k as u32,
                    }),
                    _ => ok = false,
                }
            }
            face.end_loop();
            fv = end;
        }
        if !ok {
            out.dropped.malformed += 1;
            continue;
        }
        let mut sink = Sink {
            triangles: &mut out.triangles,
            corners: &mut out.corners,
            faces: &mut out.faces,
        };
        match face.triangulate(f as u32, mesh.positions, mesh.clockwise, &mut sink) {
            Ok(true) => {}
            Ok(false) => out.incomplete += 1,
            Err(Reject::TooFew) => out.dropped.too_few_vertices += 1,
            Err(Reject::NonFinite) => out.dropped.non_finite += 1,
            Err(Reject::Repeated) => out.dropped.repeated_index += 1,
            Err(Reject::ZeroArea) => out.dropped.zero_area += 1,
        }
    }
    out
}
