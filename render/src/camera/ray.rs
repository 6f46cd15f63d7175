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

    /// A ray that sees nothing (a pixel outside a fisheye's image circle): an empty
    /// `tmin..tmax`, so no query hits anything, and [`CameraRay::is_cancelled`] tells
    /// the renderer to shade nothing either (no environment behind it: alpha 0, black).
    pub fn cancelled(origin: DVec3, direction: DVec3) -> CameraRay {
        let none = Differential {
            origin: DVec3::ZERO,
            direction: DVec3::ZERO,
        };
        CameraRay {
            origin,
            direction,
            tmin: 0.0,
            tmax: 0.0,
            dx: none,
            dy: none,
        }
    }

    /// Whether the ray sees nothing: its `tmin..tmax` is empty (no real camera ray's is:
    /// clipping ranges have near < far).
    pub fn is_cancelled(&self) -> bool {
        self.tmin >= self.tmax || self.tmin.is_nan() || self.tmax.is_nan()
    }
}
