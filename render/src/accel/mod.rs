//! Ray acceleration: one BLAS per geometry (an 8-wide BVH built with obvhs's PLOC), shared
//! by all its instances, and a TLAS over the instances, each placed by an f64 matrix.
//!
//! Numerics: rays reach object space through the f64 inverse and are rounded to f32 only
//! there; triangles are tested watertight (Woop, Benthin, Wald 2013) under conservative
//! box tests (Ize 2013); hit points come from barycentrics in f64; secondary rays start
//! from [`Hit::spawn_origin`], offset by error bounds of the f32 and f64 steps.

mod blas;
mod bvh;
mod hit;
mod instance;
mod kernel;
mod quality;
mod ray;
mod scene;
mod stream;
mod subnormal;
mod traverse;
mod triangle;

pub use blas::{Blas, PointCountMismatch, Refit};
pub use hit::{Hit, RayHit};
pub use instance::{ALL_RAYS, Instance, RAY_TYPES, Rejection, source_bits};
pub use quality::BuildQuality;
pub use ray::Ray;
pub use scene::{Changes, Commit, Scene, TlasUpdate};
