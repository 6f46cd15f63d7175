//! The projection of each camera node type (spec §E.20), as a function from screen space
//! to camera-space directions.
//!
//! Screen space is the `screen` node's: its default window is `[-f, -1]–[f, 1]` with
//! `f = xres · pixelaspectratio / yres`, so the *vertical* unit range is what a field of
//! view opens up, for every projection:
//! - perspective: `fov` spans `sy ∈ [-1, 1]` through the plane z = −1;
//! - fisheye: the image circle is the screen-space unit circle; its rim is `fov/2` from
//!   the axis (so a square image holds the whole circle, a wider one crops nothing
//!   vertically and shows black on the sides); outside the circle there is no ray;
//! - spherical (latitude–longitude): one screen unit is 90°, longitude along x and
//!   latitude along y, so the default window of a 2:1 image is the whole sphere;
//! - cylindrical: `horizontalfov` spans the default window's width `[-f, f]` (longitude
//!   linear in x) and `fov` its height, with the height on the cylinder linear in y
//!   (`tan(latitude) = sy · tan(fov/2)`: vertical lines stay straight). Another
//!   screenwindow shows the part of that mapping it covers.
//!
//! Every projection looks down −Z at the screen's centre, +X right and +Y up.

use super::warning::Warning;
use glam::{DVec2, DVec3};

/// The `fov` used when a perspective camera has none (RenderMan's default too).
pub const DEFAULT_FOV_DEGREES: f64 = 90.0;
/// A fisheye camera's `fov` when it has none: a hemisphere.
pub const DEFAULT_FISHEYE_FOV_DEGREES: f64 = 180.0;
/// A cylindrical camera's `fov` (vertical) and `horizontalfov` defaults (spec §E.20).
pub const DEFAULT_CYLINDRICAL_FOV_DEGREES: f64 = 90.0;
pub const DEFAULT_CYLINDRICAL_HFOV_DEGREES: f64 = 360.0;

/// A fisheye camera's `mapping`: how the angle θ from the axis becomes the radius `r`
/// in the image circle (1 at its rim, where θ = fov/2 = θmax).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum FisheyeMapping {
    /// `r = θ / θmax`.
    #[default]
    Equidistant,
    /// `r = sin(θ/2) / sin(θmax/2)`: equal areas, equal solid angles.
    EquisolidAngle,
    /// `r = sin θ / sin θmax`; θmax at most 90°.
    Orthographic,
    /// `r = tan(θ/2) / tan(θmax/2)`; θmax below 180°.
    Stereographic,
}

impl FisheyeMapping {
    pub fn parse(name: &str) -> Option<FisheyeMapping> {
        Some(match name {
            "equidistant" => FisheyeMapping::Equidistant,
            "equisolidangle" => FisheyeMapping::EquisolidAngle,
            "orthographic" => FisheyeMapping::Orthographic,
            "stereographic" => FisheyeMapping::Stereographic,
            _ => return None,
        })
    }

    pub fn name(self) -> &'static str {
        match self {
            FisheyeMapping::Equidistant => "equidistant",
            FisheyeMapping::EquisolidAngle => "equisolidangle",
            FisheyeMapping::Orthographic => "orthographic",
            FisheyeMapping::Stereographic => "stereographic",
        }
    }

    /// The largest usable `fov` in degrees: beyond it the mapping has no inverse.
    fn max_fov(self) -> f64 {
        match self {
            FisheyeMapping::Equidistant | FisheyeMapping::EquisolidAngle => 360.0,
            FisheyeMapping::Orthographic => 180.0,
            // tan(θmax/2) is infinite at 360°; a little below, the rim is still usable.
            FisheyeMapping::Stereographic => 359.0,
        }
    }

    /// Radius in the image circle of a direction at `theta` from the axis (radians);
    /// `theta_max` is fov/2. Values past the rim extend the same formula.
    pub fn radius(self, theta: f64, theta_max: f64) -> f64 {
        match self {
            FisheyeMapping::Equidistant => theta / theta_max,
            FisheyeMapping::EquisolidAngle => (theta * 0.5).sin() / (theta_max * 0.5).sin(),
            FisheyeMapping::Orthographic => theta.sin() / theta_max.sin(),
            FisheyeMapping::Stereographic => (theta * 0.5).tan() / (theta_max * 0.5).tan(),
        }
    }

    /// The inverse of [`FisheyeMapping::radius`] for `0 ≤ r`; arguments outside a
    /// mapping's domain are clamped, so the result is always finite.
    pub fn theta(self, r: f64, theta_max: f64) -> f64 {
        match self {
            FisheyeMapping::Equidistant => r * theta_max,
            FisheyeMapping::EquisolidAngle => {
                2.0 * (r * (theta_max * 0.5).sin()).clamp(-1.0, 1.0).asin()
            }
            FisheyeMapping::Orthographic => (r * theta_max.sin()).clamp(-1.0, 1.0).asin(),
            FisheyeMapping::Stereographic => 2.0 * (r * (theta_max * 0.5).tan()).atan(),
        }
    }
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Projection {
    /// Rays from the eye through the plane z = −1, where screen point (sx, sy) sits at
    /// `(sx·tan(fov/2), sy·tan(fov/2), −1)`: `fov` spans the screen window's unit range.
    Perspective { fov_degrees: f64 },
    /// Parallel rays down −Z from camera-space point (sx, sy, 0): one screen unit is one
    /// camera-space unit.
    Orthographic,
    /// Rays from the eye; the screen-space unit circle is the image circle, whose rim is
    /// `fov/2` from −Z. Outside the circle there is no ray.
    Fisheye {
        fov_degrees: f64,
        mapping: FisheyeMapping,
    },
    /// Longitude `(hfov/2) · sx / f` (f: the default window's half width), height on
    /// the unit cylinder `sy · tan(fov/2)`; rays start `eyeoffset` to the right of the
    /// eye, perpendicular to their longitude (omnidirectional stereo).
    Cylindrical {
        fov_degrees: f64,
        horizontal_fov_degrees: f64,
        eye_offset: f64,
    },
    /// Latitude–longitude: longitude `sx · 90°`, latitude `sy · 90°`.
    Spherical,
}

/// A camera node's projection attributes as they come from the scene, before
/// validation. `decode` reads those of the node's type and ignores the others.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ProjectionParams {
    pub fov: Option<f64>,
    /// Fisheye `mapping`.
    pub mapping: Option<String>,
    /// Cylindrical `horizontalfov`.
    pub horizontalfov: Option<f64>,
    /// Cylindrical `eyeoffset`.
    pub eyeoffset: Option<f64>,
}

/// `fov` in `(0, max]` (`(0, max)` when `open`), else `default` with a warning.
fn angle(
    attribute: &'static str,
    value: Option<f64>,
    default: f64,
    max: f64,
    open: bool,
    warnings: &mut Vec<Warning>,
) -> f64 {
    match value {
        None => default,
        Some(f) if f.is_finite() && f > 0.0 && (f < max || (!open && f == max)) => f,
        Some(f) => {
            let range = if open {
                format!("strictly between 0 and {max}")
            } else {
                format!("above 0 and at most {max}")
            };
            warnings.push(Warning::new(
                attribute,
                format!("{f} is not {range} degrees; using {default}"),
            ));
            default
        }
    }
}

impl Projection {
    /// The projection of an NSI camera node type with its `fov`; `None` for a node type
    /// that is not a camera. Fisheye and cylindrical cameras take their defaults for
    /// the other attributes ([`Projection::decode_params`] reads them).
    pub fn decode(node_type: &str, fov: Option<f64>) -> Option<(Projection, Option<Warning>)> {
        let params = ProjectionParams {
            fov,
            ..Default::default()
        };
        let (p, w) = Projection::decode_params(node_type, &params)?;
        Some((p, w.into_iter().next()))
    }

    /// The projection of an NSI camera node type with its attributes; `None` for a
    /// node type that is not a camera. Bad values are replaced by defaults, with a
    /// warning each.
    pub fn decode_params(
        node_type: &str,
        p: &ProjectionParams,
    ) -> Option<(Projection, Vec<Warning>)> {
        let mut warnings = Vec::new();
        let projection = match node_type {
            "orthographiccamera" => Projection::Orthographic,
            "perspectivecamera" => Projection::Perspective {
                fov_degrees: angle(
                    "fov",
                    p.fov,
                    DEFAULT_FOV_DEGREES,
                    180.0,
                    true,
                    &mut warnings,
                ),
            },
            "fisheyecamera" => {
                let mapping = match p.mapping.as_deref() {
                    None => FisheyeMapping::Equidistant,
                    Some(name) => FisheyeMapping::parse(name).unwrap_or_else(|| {
                        warnings.push(Warning::new(
                            "mapping",
                            format!(
                                "unknown fisheye mapping {name:?} (equidistant, \
                                 equisolidangle, orthographic, stereographic); using \
                                 equidistant"
                            ),
                        ));
                        FisheyeMapping::Equidistant
                    }),
                };
                let max = mapping.max_fov();
                let fov_degrees = match p.fov {
                    // The documented limits of a mapping: clamp to them.
                    Some(f) if f.is_finite() && f > max => {
                        warnings.push(Warning::new(
                            "fov",
                            format!(
                                "{f} degrees is beyond what the {} mapping can show; using \
                                 {max}",
                                mapping.name()
                            ),
                        ));
                        max
                    }
                    fov => angle(
                        "fov",
                        fov,
                        DEFAULT_FISHEYE_FOV_DEGREES.min(max),
                        max,
                        false,
                        &mut warnings,
                    ),
                };
                Projection::Fisheye {
                    fov_degrees,
                    mapping,
                }
            }
            "cylindricalcamera" => {
                let fov_degrees = angle(
                    "fov",
                    p.fov,
                    DEFAULT_CYLINDRICAL_FOV_DEGREES,
                    180.0,
                    true,
                    &mut warnings,
                );
                let horizontal_fov_degrees = angle(
                    "horizontalfov",
                    p.horizontalfov,
                    DEFAULT_CYLINDRICAL_HFOV_DEGREES,
                    360.0,
                    false,
                    &mut warnings,
                );
                let eye_offset = match p.eyeoffset {
                    None => 0.0,
                    Some(e) if e.is_finite() => e,
                    Some(e) => {
                        warnings.push(Warning::new(
                            "eyeoffset",
                            format!("{e} is not finite; using 0"),
                        ));
                        0.0
                    }
                };
                Projection::Cylindrical {
                    fov_degrees,
                    horizontal_fov_degrees,
                    eye_offset,
                }
            }
            "sphericalcamera" => Projection::Spherical,
            _ => return None,
        };
        Some((projection, warnings))
    }

    /// Whether every ray starts at the eye and goes through a plane: perspective and
    /// orthographic, whose "screen" space is a matrix away from camera space.
    pub fn is_planar(self) -> bool {
        matches!(
            self,
            Projection::Perspective { .. } | Projection::Orthographic
        )
    }
}

/// A non-planar projection, precomputed for ray generation.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) enum Curved {
    Fisheye {
        theta_max: f64,
        mapping: FisheyeMapping,
    },
    Cylindrical {
        /// Longitude per screen unit.
        phi_per_unit: f64,
        tan_half_fov: f64,
        eye_offset: f64,
    },
    Spherical,
}

impl Curved {
    /// `aspect` is the default screen window's half width, `xres · par / yres`.
    pub(crate) fn new(p: Projection, aspect: f64) -> Option<Curved> {
        Some(match p {
            Projection::Fisheye {
                fov_degrees,
                mapping,
            } => Curved::Fisheye {
                theta_max: fov_degrees.to_radians() * 0.5,
                mapping,
            },
            Projection::Cylindrical {
                fov_degrees,
                horizontal_fov_degrees,
                eye_offset,
            } => Curved::Cylindrical {
                phi_per_unit: horizontal_fov_degrees.to_radians() * 0.5 / aspect,
                tan_half_fov: (fov_degrees.to_radians() * 0.5).tan(),
                eye_offset,
            },
            Projection::Spherical => Curved::Spherical,
            Projection::Perspective { .. } | Projection::Orthographic => return None,
        })
    }

    /// The camera-space ray (origin, unit direction) through screen point `s`; `None`
    /// outside a fisheye's image circle. `extend` evaluates the fisheye's formula past
    /// the rim too (for differentials at the edge).
    #[inline]
    pub(crate) fn ray(self, s: DVec2, extend: bool) -> Option<(DVec3, DVec3)> {
        match self {
            Curved::Fisheye { theta_max, mapping } => {
                let r = s.length();
                if !(r <= 1.0 || extend && r.is_finite()) {
                    return None;
                }
                let theta = mapping.theta(r, theta_max);
                let (sin, cos) = theta.sin_cos();
                // sin θ / r → θmax·(dθ/dr at 0)/… : any finite value works at the
                // centre, where the direction is the axis.
                let d = if r > 1e-300 {
                    DVec3::new(s.x / r * sin, s.y / r * sin, -cos)
                } else {
                    DVec3::NEG_Z
                };
                Some((DVec3::ZERO, d))
            }
            Curved::Cylindrical {
                phi_per_unit,
                tan_half_fov,
                eye_offset,
            } => {
                let (sp, cp) = (s.x * phi_per_unit).sin_cos();
                let h = s.y * tan_half_fov;
                let d = DVec3::new(sp, h, -cp) / (1.0 + h * h).sqrt();
                // To the right of the view direction, in the horizontal plane.
                let o = DVec3::new(cp, 0.0, sp) * eye_offset;
                Some((o, d))
            }
            Curved::Spherical => {
                let phi = s.x * std::f64::consts::FRAC_PI_2;
                let lat = s.y * std::f64::consts::FRAC_PI_2;
                let (sp, cp) = phi.sin_cos();
                let (sl, cl) = lat.sin_cos();
                Some((DVec3::ZERO, DVec3::new(cl * sp, sl, -cl * cp)))
            }
        }
    }

    /// Screen position of camera-space point `p` seen from the eye (the inverse of
    /// [`Curved::ray`]; for a cylindrical camera with an eye offset, of the ray from the
    /// eye itself). `None` for the eye itself or outside a fisheye's range.
    pub(crate) fn screen_of(self, p: DVec3) -> Option<DVec2> {
        let len = p.length();
        if len <= 0.0 || !len.is_finite() {
            return None;
        }
        let d = p / len;
        match self {
            Curved::Fisheye { theta_max, mapping } => {
                let rho = d.x.hypot(d.y);
                let theta = rho.atan2(-d.z);
                if theta > theta_max * (1.0 + 1e-12) {
                    return None;
                }
                let r = mapping.radius(theta, theta_max);
                if rho == 0.0 {
                    return Some(DVec2::ZERO);
                }
                Some(DVec2::new(d.x, d.y) * (r / rho))
            }
            Curved::Cylindrical {
                phi_per_unit,
                tan_half_fov,
                ..
            } => {
                let horizontal = d.x.hypot(d.z);
                if horizontal == 0.0 {
                    return None;
                }
                let phi = d.x.atan2(-d.z);
                Some(DVec2::new(
                    phi / phi_per_unit,
                    d.y / horizontal / tan_half_fov,
                ))
            }
            Curved::Spherical => {
                let phi = d.x.atan2(-d.z);
                let lat = d.y.clamp(-1.0, 1.0).asin();
                Some(DVec2::new(phi, lat) / std::f64::consts::FRAC_PI_2)
            }
        }
    }
}
