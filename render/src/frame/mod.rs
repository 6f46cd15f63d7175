//! A frame: from the engine's snapshot to pixels in the output drivers.
//!
//! - [`params`]: snapshot attributes into the camera/film/output parameter structs.
//! - [`view`]: camera + screen + layers + drivers of one view, broken chains reported.
//! - [`geometry`]: triangulation and primvar binding of a snapshot geometry.
//! - [`builtin`]: the built-in output variables (z, alpha, N.world, …).
//! - [`sampler`]: camera sample positions, a function of the pixel alone.
//! - [`options`]: `.global` settings.
//! - [`renderer`]: BLAS/TLAS kept across frames, the parallel tile loop.
//! - [`control`]: stopping and suspending a frame from another thread.
//! - [`passes`]: progressive passes and the coarse preview's resolution divider.
//! - [`shading`]: per-frame shading setup: layer sources, instance materials, lights.
//! - `traversal`: whether a view's camera rays are traced one at a time or interleaved.

pub mod builtin;
pub mod control;
pub mod geometry;
pub mod options;
pub mod overrides;
pub mod params;
pub mod passes;
pub mod renderer;
pub mod sampler;
pub mod shading;
mod traversal;
pub mod view;

pub use control::FrameControl;
pub use options::RenderOptions;
pub use renderer::{FrameReport, Renderer};
