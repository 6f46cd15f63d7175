//! The facesets of an instance as the path tracer shades them: each triangle's part (the
//! mesh itself, or the faceset that lists its face), and each faceset's material and
//! attributes.

use std::sync::Arc;

use nodal_engine::resolve::ResolvedSet;
use nodal_shadevm::vm::ShaderGroup;

/// One faceset's shading.
#[derive(Clone)]
pub struct Part {
    pub material: Arc<ShaderGroup>,
    pub attributes: Arc<ResolvedSet>,
    /// As [`super::ShadeInstance::emissive`], for its faces.
    pub emissive: bool,
    /// World-space area of its faces, when its material asks (`surfacearea()`).
    pub area: f32,
}

/// The parts of a mesh with facesets.
#[derive(Clone)]
pub struct FaceParts {
    /// By triangle: 0 for the mesh's own shading, `k` for `parts[k - 1]`.
    pub of_triangle: Vec<u16>,
    pub parts: Vec<Part>,
}

impl FaceParts {
    /// Which part each of the mesh's triangles (from faces `faces_of_triangle`) belongs to,
    /// for facesets listing `faces` each. A face listed by several facesets belongs to the
    /// first; indices outside the mesh are ignored. `None` when no face is in a faceset.
    pub fn new(
        faces_of_triangle: &[u32],
        face_count: usize,
        facesets: impl IntoIterator<Item = (Arc<[i32]>, Part)>,
    ) -> Option<FaceParts> {
        let mut of_face = vec![0u16; face_count];
        let mut parts = Vec::new();
        for (faces, part) in facesets {
            let Ok(k) = u16::try_from(parts.len() + 1) else {
                break;
            };
            for &f in faces.iter() {
                if let Some(slot) = usize::try_from(f).ok().and_then(|f| of_face.get_mut(f))
                    && *slot == 0
                {
                    *slot = k;
                }
            }
            parts.push(part);
        }
        if of_face.iter().all(|&k| k == 0) {
            return None;
        }
        let of_triangle = faces_of_triangle
            .iter()
            .map(|&f| of_face.get(f as usize).copied().unwrap_or(0))
            .collect();
        Some(FaceParts { of_triangle, parts })
    }

    /// The part of `triangle`, `None` for the mesh's own.
    pub fn part(&self, triangle: u32) -> Option<&Part> {
        let k = *self.of_triangle.get(triangle as usize)?;
        self.parts.get(usize::from(k).checked_sub(1)?)
    }

    pub fn any_emissive(&self) -> bool {
        self.parts.iter().any(|p| p.emissive)
    }
}
