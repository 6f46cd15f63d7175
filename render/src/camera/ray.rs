//! Camera rays with their differentials.

use glam::DVec3;

/// The change of a ray per pixel step: added to the ray it gives the ray through the
/// neighbouring pixel, to first order (what texture filtering needs).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Differential {
    pub origin: DVec3,
    /// Change of the *unit* direction.
    pub direction: DVec3,
}

/// A world-space ray: points `origin + t·direction` for `t` in `tmin..tmax`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CameraRay {
    pub origin: DVec3,
    /// Unit length.
    pub direction: DVec3,
    /// The clipping range, converted to distances along `direction`.
    pub tmin: f64,
    pub tmax: f64,
    /// Per raster step in +x (right).
    pub dx: Differential,
    /// Per raster step in +y (down).
    pub dy: Differential,
}

impl CameraRay {
    pub fn at(&self, t: f64) -> DVec3 {
        self.origin + t * self.direction
    }
}
