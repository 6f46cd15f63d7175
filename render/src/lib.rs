//! nodal-render: cameras, sampling, the integrator, tiles, films and output drivers.
//!
//! It reads the engine's published `RenderSnapshot` and never touches the ECS world.
//! See `ARCHITECTURE.md`.

pub mod accel;
pub mod bsdf;
pub mod camera;
pub mod film;
pub mod frame;
pub mod mesh;
pub mod output;
pub mod shading;
pub mod trace;
