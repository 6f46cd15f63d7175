//! Shading for the renderer: compiled networks per snapshot (`cache`), NSI values as OSL
//! parameters (`params`), and the renderer services a shade can call (`services`).

pub mod cache;
pub mod params;
pub mod services;

pub use cache::{ShaderCache, ShaderStats};
pub use services::{Barycentric, HitServices, ShaderLog, Spaces};
