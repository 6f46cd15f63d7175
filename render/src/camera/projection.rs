//! The projection of each supported camera node type.

use super::warning::Warning;

/// The `fov` used when a perspective camera has none (RenderMan's default too).
pub const DEFAULT_FOV_DEGREES: f64 = 90.0;

#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Projection {
    /// Rays from the eye through the plane z = −1, where screen point (sx, sy) sits at
    /// `(sx·tan(fov/2), sy·tan(fov/2), −1)`: `fov` spans the screen window's unit range.
    Perspective { fov_degrees: f64 },
    /// Parallel rays down −Z from camera-space point (sx, sy, 0): one screen unit is one
    /// camera-space unit.
    Orthographic,
}

impl Projection {
    /// The projection of an NSI camera node type with its `fov`; `None` for types this
    /// renderer does not project (fisheye, cylindrical, spherical).
    pub fn decode(node_type: &str, fov: Option<f64>) -> Option<(Projection, Option<Warning>)> {
        match node_type {
            "orthographiccamera" => Some((Projection::Orthographic, None)),
            "perspectivecamera" => {
                let (fov_degrees, warning) = match fov {
                    None => (DEFAULT_FOV_DEGREES, None),
                    Some(f) if f.is_finite() && f > 0.0 && f < 180.0 => (f, None),
                    Some(f) => (
                        DEFAULT_FOV_DEGREES,
                        Some(Warning::new(
                            "fov",
                            format!(
                                "{f} is not strictly between 0 and 180 degrees; using \
                                 {DEFAULT_FOV_DEGREES}"
                            ),
                        )),
                    ),
                };
                Some((Projection::Perspective { fov_degrees }, warning))
            }
            _ => None,
        }
    }
}
