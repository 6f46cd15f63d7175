//! Cameras and screens.
//!
//! Camera space looks down −Z with +Y up and +X right; raster space has pixel (0, 0) at
//! the top-left and y down. A [`Screen`] maps raster to screen space; a [`Camera`]
//! maps screen space to world-space rays through its f64 camera-to-world matrix.

mod bucket;
mod clipping;
mod lens;
mod projection;
mod ray;
mod raygen;
mod rect;
mod screen;
mod warning;

pub use bucket::{BucketOrder, DEFAULT_BUCKET_SIZE, MAX_BUCKET_SIZE, MIN_BUCKET_SIZE, buckets};
pub use clipping::ClippingRange;
pub use lens::{
    Aperture, DEFAULT_APERTURE_SIDES, DepthOfField, DepthOfFieldParams, MIN_APERTURE_SIDES,
    lens_sample,
};
pub use projection::{
    DEFAULT_CYLINDRICAL_FOV_DEGREES, DEFAULT_CYLINDRICAL_HFOV_DEGREES, DEFAULT_FISHEYE_FOV_DEGREES,
    DEFAULT_FOV_DEGREES, FisheyeMapping, Projection, ProjectionParams,
};
pub use ray::{CameraRay, Differential};
pub use raygen::{Camera, CameraError};
pub use rect::PixelRect;
pub use screen::{
    DEFAULT_RESOLUTION, MAX_OVERSAMPLING, MAX_PIXELS, MAX_RESOLUTION, Overscan, Screen,
    ScreenParams, ScreenWindow,
};
pub use warning::Warning;
