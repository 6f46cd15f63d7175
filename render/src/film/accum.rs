//! The film of one screen: the accumulated samples of every layer over the data window,
//! kept across progressive passes.

use super::spec::{Accum, LayerSpec, max_apron, stride};
use super::tile::{TileFilm, combine, resolve_pixels};
use crate::camera::PixelRect;

#[derive(Clone, Debug, PartialEq, Eq)]
pub enum FilmError {
    /// The buffers for this window and these layers cannot be allocated.
    TooLarge { bytes: u128 },
}

impl std::fmt::Display for FilmError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            FilmError::TooLarge { bytes } => write!(f, "film of {bytes} bytes cannot be allocated"),
        }
    }
}

impl std::error::Error for FilmError {}

/// Sums per data-window pixel and layer (8 bytes × (channels + 1) each), so that later
/// passes refine earlier ones. Tiles of one pass cover disjoint pixels, so merging them
/// in any order gives the same sums.
#[derive(Clone, Debug)]
pub struct Film {
    window: PixelRect,
    specs: Vec<LayerSpec>,
    data: Vec<Vec<Accum>>,
}

impl Film {
    /// Fails instead of aborting when the memory is not there.
    pub fn new(window: PixelRect, layers: Vec<LayerSpec>) -> Result<Film, FilmError> {
        let px = window.area() as u128;
        let bytes: u128 = layers
            .iter()
            .map(|l| px * stride(l) as u128 * size_of::<Accum>() as u128)
            .sum();
        let too_large = FilmError::TooLarge { bytes };
        let mut data = Vec::with_capacity(layers.len());
        for l in &layers {
            let n = usize::try_from(px * stride(l) as u128).map_err(|_| too_large.clone())?;
            let mut v: Vec<Accum> = Vec::new();
            v.try_reserve_exact(n).map_err(|_| too_large.clone())?;
            v.resize(n, 0.0);
            data.push(v);
        }
        Ok(Film {
            window,
            specs: layers,
            data,
        })
    }

    pub fn window(&self) -> PixelRect {
        self.window
    }

    pub fn layers(&self) -> &[LayerSpec] {
        &self.specs
    }

    /// Pixels around a tile whose samples it must render.
    pub fn apron(&self) -> u32 {
        max_apron(&self.specs)
    }

    /// An empty tile film for the part of `rect` inside the window.
    pub fn tile(&self, rect: PixelRect) -> TileFilm {
        TileFilm::new(rect.intersect(&self.window), &self.specs)
    }

    /// Adds a finished tile's sums; the part outside the window and layers the film
    /// does not have are ignored.
    pub fn merge(&mut self, tile: &TileFilm) {
        let t = tile.rect();
        let part = t.intersect(&self.window);
        let w = self.window.width() as usize;
        let tw = t.width() as usize;
        for (i, tl) in tile.layers().iter().enumerate() {
            let (Some(spec), Some(data)) = (self.specs.get(i), self.data.get_mut(i)) else {
                continue;
            };
            if tl.spec != *spec {
                continue;
            }
            let s = stride(spec);
            for y in part.y0..part.y1 {
                let row = (y - self.window.y0) as usize * w;
                let trow = (y - t.y0) as usize * tw;
                for x in part.x0..part.x1 {
                    let d = (row + (x - self.window.x0) as usize) * s;
                    let o = (trow + (x - t.x0) as usize) * s;
                    combine(spec, &mut data[d..d + s], &tl.data[o..o + s]);
                }
            }
        }
    }

    /// Normalised values of `layer` over the part of `rect` inside the window:
    /// row-major, channels interleaved.
    pub fn resolve(&self, layer: usize, rect: PixelRect) -> Vec<f32> {
        let (Some(spec), Some(data)) = (self.specs.get(layer), self.data.get(layer)) else {
            return Vec::new();
        };
        let part = rect.intersect(&self.window);
        let s = stride(spec);
        let w = self.window.width() as usize;
        let mut out = Vec::with_capacity(part.area() as usize * spec.channels);
        for y in part.y0..part.y1 {
            let row = (y - self.window.y0) as usize * w;
            let a = (row + (part.x0 - self.window.x0) as usize) * s;
            let b = a + part.width() as usize * s;
            out.extend(resolve_pixels(spec, &data[a..b]));
        }
        out
    }

    /// Forgets every sample, e.g. when a new scene generation restarts accumulation.
    pub fn clear(&mut self) {
        for d in &mut self.data {
            d.fill(0.0);
        }
    }
}
