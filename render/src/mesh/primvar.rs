//! Primvars (`st`, `N`, colours, user data) on a triangulated mesh: which value each
//! triangle corner reads, and their blend at a hit.

use super::triangulate::TriMesh;

/// How values map onto a mesh (nsi-spec §B.5).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum PrimvarClass {
    /// One value for the whole mesh.
    Constant,
    /// One value per face (a "uniform" primvar).
    PerFace,
    /// One value per point of `P`, shared by every face using the point.
    PerVertex,
    /// One value per face-vertex ("face-varying"), directly or through `X.indices`.
    PerFaceVertex,
}

#[derive(Clone, Debug, PartialEq, Eq)]
pub enum PrimvarError {
    /// Zero components per value.
    NoComponents,
    /// The data length is not a whole number of values.
    Ragged { len: usize, components: usize },
    /// The value count matches no class of the mesh (or not the class its flags ask for).
    Count { values: usize },
    /// `X.indices` must have one entry per face-vertex.
    IndexCount {
        indices: usize,
        face_vertices: usize,
    },
}

impl std::fmt::Display for PrimvarError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            PrimvarError::NoComponents => write!(f, "a primvar needs at least one component"),
            PrimvarError::Ragged { len, components } => {
                write!(
                    f,
                    "{len} floats are not a whole number of {components}-component values"
                )
            }
            PrimvarError::Count { values } => write!(
                f,
                "{values} values match neither 1, the face count, the point count nor the face-vertex count"
            ),
            PrimvarError::IndexCount {
                indices,
                face_vertices,
            } => write!(
                f,
                "{indices} indices given but the mesh has {face_vertices} face-vertices"
            ),
        }
    }
}

impl std::error::Error for PrimvarError {}

/// A primvar bound to a mesh.
#[derive(Clone, Copy, Debug)]
pub struct Primvar<'a> {
    data: &'a [f32],
    components: usize,
    class: PrimvarClass,
    indices: Option<&'a [i32]>,
}

impl<'a> Primvar<'a> {
    /// Binds `data` (`components` floats per value) to `mesh`. With `indices` (`X.indices`)
    /// the primvar is face-varying through them. Otherwise its class follows the value
    /// count; `flags` (NSI's `PerFace`/`PerVertex`) decides when counts collide, and
    /// without flags a collision resolves to per-vertex, then per-face-vertex, per-face,
    /// constant.
    pub fn new(
        data: &'a [f32],
        components: usize,
        indices: Option<&'a [i32]>,
        mesh: &TriMesh,
        flags: Option<PrimvarClass>,
    ) -> Result<Primvar<'a>, PrimvarError> {
        if components == 0 {
            return Err(PrimvarError::NoComponents);
        }
        if !data.len().is_multiple_of(components) {
            return Err(PrimvarError::Ragged {
                len: data.len(),
                components,
            });
        }
        let values = data.len() / components;
        if let Some(idx) = indices {
            if idx.len() != mesh.face_vertex_count {
                return Err(PrimvarError::IndexCount {
                    indices: idx.len(),
                    face_vertices: mesh.face_vertex_count,
                });
            }
            return Ok(Primvar {
                data,
                components,
                class: PrimvarClass::PerFaceVertex,
                indices,
            });
        }
        let count_of = |class| match class {
            PrimvarClass::Constant => 1,
            PrimvarClass::PerFace => mesh.face_count,
            PrimvarClass::PerVertex => mesh.point_count,
            PrimvarClass::PerFaceVertex => mesh.face_vertex_count,
        };
        let order = [
            PrimvarClass::PerVertex,
            PrimvarClass::PerFaceVertex,
            PrimvarClass::PerFace,
            PrimvarClass::Constant,
        ];
        let class = match flags {
            Some(c) => (count_of(c) == values).then_some(c),
            None => order.into_iter().find(|&c| count_of(c) == values),
        }
        .ok_or(PrimvarError::Count { values })?;
        Ok(Primvar {
            data,
            components,
            class,
            indices: None,
        })
    }

    pub fn class(&self) -> PrimvarClass {
        self.class
    }

    pub fn is_indexed(&self) -> bool {
        self.indices.is_some()
    }

    pub fn components(&self) -> usize {
        self.components
    }

    fn value(&self, item: usize) -> Option<&'a [f32]> {
        let start = item.checked_mul(self.components)?;
        self.data.get(start..start + self.components)
    }

    /// The value that corner `corner` (0..3) of `triangle` reads.
    pub fn corner_value(
        &self,
        mesh: &TriMesh,
        triangle: usize,
        corner: usize,
    ) -> Option<&'a [f32]> {
        if triangle >= mesh.triangles.len() || corner >= 3 {
            return None;
        }
        let item = match self.class {
            PrimvarClass::Constant => 0,
            PrimvarClass::PerFace => *mesh.faces.get(triangle)? as usize,
            PrimvarClass::PerVertex => mesh.triangles.get(triangle)?.get(corner).copied()? as usize,
            PrimvarClass::PerFaceVertex => {
                let fv = mesh.corners.get(triangle)?.get(corner).copied()? as usize;
                match self.indices {
                    Some(idx) => usize::try_from(*idx.get(fv)?).ok()?,
                    None => fv,
                }
            }
        };
        self.value(item)
    }

    /// The values corners 0, 1 and 2 of `triangle` read (one value thrice for constant
    /// and per-face primvars).
    pub fn corners(&self, mesh: &TriMesh, triangle: usize) -> Option<[&'a [f32]; 3]> {
        if matches!(self.class, PrimvarClass::Constant | PrimvarClass::PerFace) {
            let a = self.corner_value(mesh, triangle, 0)?;
            return Some([a; 3]);
        }
        Some([
            self.corner_value(mesh, triangle, 0)?,
            self.corner_value(mesh, triangle, 1)?,
            self.corner_value(mesh, triangle, 2)?,
        ])
    }

    /// The value at the hit `(u, v)` of `triangle` (weights `1 − u − v`, `u`, `v` for its
    /// corners) into `out[..components]`. False, with `out` untouched, when the triangle,
    /// an index or `out` is out of range.
    pub fn eval(&self, mesh: &TriMesh, triangle: usize, u: f32, v: f32, out: &mut [f32]) -> bool {
        match self.corners(mesh, triangle) {
            Some(c) => self.eval_corners(&c, u, v, out),
            None => false,
        }
    }

    /// [`Primvar::eval`] from the triangle's [`Primvar::corners`].
    pub fn eval_corners(&self, c: &[&[f32]; 3], u: f32, v: f32, out: &mut [f32]) -> bool {
        let Some(out) = out.get_mut(..self.components) else {
            return false;
        };
        let [a, b, c] = *c;
        if matches!(self.class, PrimvarClass::Constant | PrimvarClass::PerFace) {
            // One value for the whole triangle: copied, so it stays bit-exact.
            out.copy_from_slice(a);
            return true;
        }
        let w = 1.0 - u - v;
        for k in 0..self.components {
            out[k] = w * a[k] + u * b[k] + v * c[k];
        }
        true
    }
}
