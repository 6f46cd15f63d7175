//! Films: filtered accumulation of camera samples per output layer, and quantisation
//! of the result to each layer's `scalarformat`.
//!
//! A renderer makes one [`Film`] per screen, one [`TileFilm`] per bucket and pass,
//! splats samples into it, merges it into the film, then resolves and quantises the
//! bucket for the drivers. The tile module explains why the result does not depend on
//! bucket order, size or thread count.

mod accum;
mod dither;
mod filter;
mod format;
mod jinc;
mod layer_type;
mod quantize;
mod spec;
mod tile;

pub use accum::{Film, FilmError};
pub use dither::dither_noise;
pub use filter::{DEFAULT_FILTER_WIDTH, Filter, FilterKind, MAX_FILTER_WIDTH};
pub use format::{PixelData, ScalarFormat};
pub use layer_type::LayerType;
pub use quantize::{Dither, quantize, quantize_float, quantize_half, quantize_integer};
pub use spec::{LayerSpec, max_apron};
pub use tile::TileFilm;
