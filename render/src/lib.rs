//! nodal-render: cameras, sampling, the integrator, tiles, films and output drivers.
//!
//! It reads the engine's published `RenderSnapshot` and never touches the ECS world.
//! The crate is empty until the renderer issue lands; see `ARCHITECTURE.md`.
