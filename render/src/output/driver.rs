//! The output driver interface.

use std::fmt;

use crate::camera::PixelRect;
use crate::film::{PixelData, ScalarFormat};

/// One layer as a driver sees it.
#[derive(Clone, Debug, PartialEq)]
pub struct ImageLayer {
    /// `layername` (or the variable name), unique on the driver.
    pub name: String,
    /// Channel names within the layer, in the order of the values in each pixel.
    pub channels: Vec<String>,
    pub format: ScalarFormat,
}

/// What a driver is opened with.
#[derive(Clone, Debug, PartialEq)]
pub struct ImageDesc {
    /// The display window: pixels `0..x` × `0..y`.
    pub resolution: [u32; 2],
    /// The pixels that will be written (crop window plus overscan).
    pub data_window: PixelRect,
    pub pixel_aspect_ratio: f32,
    /// The renderer's bucket size: tiled formats use it so one bucket is one file tile.
    pub tile_size: u32,
    /// In `sortkey` order.
    pub layers: Vec<ImageLayer>,
}

#[derive(Clone, Debug, PartialEq, Eq)]
pub enum DriverError {
    /// `write` or `finish` before `open`, or `open` twice.
    State(&'static str),
    /// Arguments that do not match what the driver was opened with.
    Invalid(String),
    /// The destination failed (file system, encoder).
    Io(String),
    /// No driver of that name.
    UnknownDriver(String),
}

impl fmt::Display for DriverError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            DriverError::State(s) => write!(f, "output driver used out of order: {s}"),
            DriverError::Invalid(s) => write!(f, "invalid output: {s}"),
            DriverError::Io(s) => write!(f, "output failed: {s}"),
            DriverError::UnknownDriver(s) => write!(f, "unknown output driver {s:?}"),
        }
    }
}

impl std::error::Error for DriverError {}

/// Receives an image tile by tile. Calls come in the order open, write*, finish, from
/// one thread at a time (the renderer serialises them per driver).
pub trait OutputDriver: Send {
    fn open(&mut self, image: &ImageDesc) -> Result<(), DriverError>;

    /// The pixels of `rect` (inside the data window): one [`PixelData`] per layer in
    /// `ImageDesc::layers` order, row-major, each pixel's channels interleaved, in the
    /// layer's format.
    fn write(&mut self, rect: PixelRect, layers: &[PixelData]) -> Result<(), DriverError>;

    /// Completes the image. Pixels never written are left as zeros.
    fn finish(&mut self) -> Result<(), DriverError>;

    /// Whether the driver shows every progressive pass (writing a bucket again), or only
    /// takes the final pixels (files write each pixel once).
    fn takes_updates(&self) -> bool {
        false
    }
}

/// Checks a `write` against the opened image; shared by the drivers.
pub fn check_write(
    image: &ImageDesc,
    rect: PixelRect,
    layers: &[PixelData],
) -> Result<(), DriverError> {
    if rect.is_empty() || !image.data_window.contains_rect(&rect) {
        return Err(DriverError::Invalid(format!(
            "tile {rect:?} is empty or outside the data window {:?}",
            image.data_window
        )));
    }
    if layers.len() != image.layers.len() {
        return Err(DriverError::Invalid(format!(
            "{} layers written, {} opened",
            layers.len(),
            image.layers.len()
        )));
    }
    for (data, layer) in layers.iter().zip(&image.layers) {
        let want = rect.area() as usize * layer.channels.len();
        if data.format() != layer.format || data.len() != want {
            return Err(DriverError::Invalid(format!(
                "layer {:?}: got {} {} values, expected {want} {}",
                layer.name,
                data.len(),
                data.format().name(),
                layer.format.name()
            )));
        }
    }
    Ok(())
}
