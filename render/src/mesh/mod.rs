//! Polygon meshes (NSI `mesh` nodes) as triangles: faces of any vertex count, convex or
//! concave, with holes, are ear-clipped in their best-fit plane; every triangle keeps its
//! face and the face-vertices of its corners so that any primvar class interpolates on it.

mod earcut;
mod face;
mod normals;
mod plane;
mod primvar;
mod triangulate;

pub use normals::{geometric_normal, shading_normal};
pub use primvar::{Primvar, PrimvarClass, PrimvarError};
pub use triangulate::{Dropped, PolygonMesh, TriMesh, triangulate};

#[cfg(test)]
mod tests;
