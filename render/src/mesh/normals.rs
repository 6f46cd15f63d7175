//! Normals at a hit: the smooth `N` primvar and the geometric normal.

use super::primvar::Primvar;
use super::triangulate::TriMesh;
use glam::{DVec3, Vec3};

/// The smooth normal `N` (per vertex, per face, per face-vertex or indexed) at the hit
/// `(u, v)` of `triangle`, unit length, in object space. `None` where `N` has no direction
/// (zero, NaN, not 3 components), when the caller should fall back to the geometric normal.
pub fn shading_normal(
    n: &Primvar<'_>,
    mesh: &TriMesh,
    triangle: usize,
    u: f32,
    v: f32,
) -> Option<Vec3> {
    if n.components() != 3 {
        return None;
    }
    let mut out = [0.0f32; 3];
    if !n.eval(mesh, triangle, u, v, &mut out) {
        return None;
    }
    // Normalised in f64 so that tiny but valid normals do not underflow.
    let d = DVec3::from(out.map(f64::from));
    let len = d.length();
    (len > 0.0 && len.is_finite()).then(|| (d / len).as_vec3())
}

/// The unit front-facing normal of a triangle of a [`TriMesh`] (whose triangles are
/// counter-clockwise seen from the front, whatever `clockwisewinding` was). `None` for a
/// triangle without area or with a point outside `positions`.
pub fn geometric_normal(positions: &[f32], triangle: [u32; 3]) -> Option<DVec3> {
    let p = |i: u32| {
        let i = i as usize * 3;
        positions
            .get(i..i + 3)
            .map(|s| DVec3::new(s[0] as f64, s[1] as f64, s[2] as f64))
    };
    let (a, b, c) = (p(triangle[0])?, p(triangle[1])?, p(triangle[2])?);
    let n = (b - a).cross(c - a);
    let len = n.length();
    (len > 0.0 && len.is_finite()).then(|| n / len)
}
