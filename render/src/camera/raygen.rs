//! Ray generation: raster position → world-space ray.

use glam::{DMat4, DVec2, DVec3};

use super::clipping::ClippingRange;
use super::lens::DepthOfField;
use super::projection::{Curved, Projection};
use super::ray::{CameraRay, Differential};
use super::screen::Screen;

/// Why a camera cannot be built.
#[derive(Clone, Debug, PartialEq)]
pub enum CameraError {
    /// The camera-to-world matrix has a non-finite entry or cannot be inverted, so the
    /// rays would be NaN or all parallel.
    DegenerateTransform,
}

impl std::fmt::Display for CameraError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            CameraError::DegenerateTransform => {
                f.write_str("camera transform is not finite or not invertible")
            }
        }
    }
}

impl std::error::Error for CameraError {}

/// A camera bound to one screen: everything ray generation needs, precomputed.
#[derive(Clone, Debug, PartialEq)]
pub struct Camera {
    projection: Projection,
    clipping: ClippingRange,
    camera_to_world: DMat4,
    world_to_camera: DMat4,
    screen: Screen,
    /// tan(fov/2) for perspective, 1 for the others.
    scale: f64,
    /// The fisheye, cylindrical and spherical projections.
    curved: Option<Curved>,
    /// A perspective camera's thin lens.
    lens: Option<DepthOfField>,
}

/// The raster step of the central differences of the curved projections' rays, in
/// pixels: small enough to be the derivative, large enough for f64.
const CURVED_STEP: f64 = 1.0 / 1024.0;

impl Camera {
    /// `camera_to_world` is the resolved world matrix of the camera node (NSI's layout
    /// read as glam's column-major, so it maps camera-space column vectors to world).
    pub fn new(
        projection: Projection,
        clipping: ClippingRange,
        camera_to_world: DMat4,
        screen: Screen,
    ) -> Result<Camera, CameraError> {
        let det = camera_to_world.determinant();
        if !camera_to_world.is_finite() || !det.is_normal() {
            return Err(CameraError::DegenerateTransform);
        }
        let world_to_camera = camera_to_world.inverse();
        if !world_to_camera.is_finite() {
            return Err(CameraError::DegenerateTransform);
        }
        let scale = match projection {
            Projection::Perspective { fov_degrees } => (fov_degrees.to_radians() * 0.5).tan(),
            _ => 1.0,
        };
        let aspect =
            screen.resolution[0] as f64 * screen.pixel_aspect_ratio / screen.resolution[1] as f64;
        Ok(Camera {
            projection,
            clipping,
            camera_to_world,
            world_to_camera,
            screen,
            scale,
            curved: Curved::new(projection, aspect),
            lens: None,
        })
    }

    /// The camera with a thin lens (only a perspective camera has one: the others
    /// ignore it). See [`super::lens`] for the model.
    pub fn with_depth_of_field(mut self, lens: Option<DepthOfField>) -> Camera {
        self.lens = lens.filter(|_| matches!(self.projection, Projection::Perspective { .. }));
        self
    }

    pub fn depth_of_field(&self) -> Option<&DepthOfField> {
        self.lens.as_ref()
    }

    pub fn screen(&self) -> &Screen {
        &self.screen
    }

    pub fn projection(&self) -> Projection {
        self.projection
    }

    pub fn camera_to_world(&self) -> DMat4 {
        self.camera_to_world
    }

    /// A world point in camera space.
    pub fn point_to_camera(&self, world: DVec3) -> DVec3 {
        self.world_to_camera.transform_point3(world)
    }

    /// A world normal in camera space (by the inverse transpose), unit length.
    pub fn normal_to_camera(&self, world: DVec3) -> DVec3 {
        self.camera_to_world
            .transpose()
            .transform_vector3(world)
            .normalize_or_zero()
    }

    /// The ray through raster position `raster` (pixels, y down; pixel (x, y) covers
    /// `x..x+1` × `y..y+1`, so its centre is `(x + 0.5, y + 0.5)`), through the lens's
    /// centre. A [cancelled](CameraRay::is_cancelled) ray outside a fisheye's circle.
    pub fn generate_ray(&self, raster: DVec2) -> CameraRay {
        self.generate(raster, None, true)
    }

    /// [`Camera::generate_ray`] with zero differentials, for samples that only read the
    /// first hit (built-in layers): a third of the work.
    pub fn generate_ray_undifferentiated(&self, raster: DVec2) -> CameraRay {
        self.generate(raster, None, false)
    }

    /// The ray through `raster` from lens position `lens` (in `[0, 1)²`, mapped onto
    /// the aperture; see [`super::lens_sample`]), with or without differentials.
    /// Without depth of field `lens` is ignored.
    pub fn generate_ray_with_lens(
        &self,
        raster: DVec2,
        lens: DVec2,
        differentials: bool,
    ) -> CameraRay {
        self.generate(raster, Some(lens), differentials)
    }

    #[inline]
    fn generate(&self, raster: DVec2, lens: Option<DVec2>, differentials: bool) -> CameraRay {
        let s = self.screen.raster_to_screen(raster);
        let step = self.screen.screen_per_pixel();
        let m = &self.camera_to_world;
        let none = Differential {
            origin: DVec3::ZERO,
            direction: DVec3::ZERO,
        };
        if let Some(curved) = self.curved {
            return self.generate_curved(curved, raster, s, differentials);
        }
        match self.projection {
            Projection::Perspective { .. } => {
                let d_cam = DVec3::new(s.x * self.scale, s.y * self.scale, -1.0);
                // The thin lens: from a point of the aperture through the pinhole ray's
                // point at the focal distance. `depth` is the direction's −z.
                let (origin_cam, d_cam, depth) = match (self.lens, lens) {
                    (Some(dof), Some(u)) => {
                        let l = dof.lens_point(u);
                        let l = DVec3::new(l.x, l.y, 0.0);
                        (l, d_cam * dof.focal_distance - l, dof.focal_distance)
                    }
                    _ => (DVec3::ZERO, d_cam, 1.0),
                };
                let d_world = m.transform_vector3(d_cam);
                // Depth along −Z is the parameter along `d_cam` times `depth`, so world
                // distance is depth times this length over `depth`, whatever scale `m`
                // carries.
                let (dir, len) = unit_and_length(d_world);
                let per_depth = len / depth;
                let diff = |ds: DVec3| {
                    if !differentials {
                        return none;
                    }
                    let dd = m.transform_vector3(ds * depth);
                    Differential {
                        origin: DVec3::ZERO,
                        direction: (dd - dir * dir.dot(dd)) / len,
                    }
                };
                CameraRay {
                    origin: m.transform_point3(origin_cam),
                    direction: dir,
                    tmin: self.clipping.near * per_depth,
                    tmax: self.clipping.far * per_depth,
                    dx: diff(DVec3::new(step.x * self.scale, 0.0, 0.0)),
                    dy: diff(DVec3::new(0.0, step.y * self.scale, 0.0)),
                }
            }
            _ => {
                let (dir, len) = unit_and_length(m.transform_vector3(DVec3::NEG_Z));
                CameraRay {
                    origin: m.transform_point3(DVec3::new(s.x, s.y, 0.0)),
                    direction: dir,
                    tmin: self.clipping.near * len,
                    tmax: self.clipping.far * len,
                    dx: if differentials {
                        Differential {
                            origin: m.transform_vector3(DVec3::new(step.x, 0.0, 0.0)),
                            direction: DVec3::ZERO,
                        }
                    } else {
                        none
                    },
                    dy: if differentials {
                        Differential {
                            origin: m.transform_vector3(DVec3::new(0.0, step.y, 0.0)),
                            direction: DVec3::ZERO,
                        }
                    } else {
                        none
                    },
                }
            }
        }
    }

    /// Fisheye, cylindrical and spherical rays: the clipping range is distances from
    /// the ray's origin, and the differentials central differences of the projection
    /// (evaluated past a fisheye's rim, so edge pixels get them too).
    fn generate_curved(
        &self,
        curved: Curved,
        raster: DVec2,
        s: DVec2,
        differentials: bool,
    ) -> CameraRay {
        let m = &self.camera_to_world;
        let Some((o_cam, d_cam)) = curved.ray(s, false) else {
            return CameraRay::cancelled(m.transform_point3(DVec3::ZERO), self.axis());
        };
        let (dir, len) = unit_and_length(m.transform_vector3(d_cam));
        let world = |r: DVec2| -> (DVec3, DVec3) {
            let s = self.screen.raster_to_screen(r);
            let (o, d) = curved.ray(s, true).unwrap_or((o_cam, d_cam));
            (
                m.transform_point3(o),
                unit_and_length(m.transform_vector3(d)).0,
            )
        };
        let diff = |axis: DVec2| {
            if !differentials {
                return Differential {
                    origin: DVec3::ZERO,
                    direction: DVec3::ZERO,
                };
            }
            let h = CURVED_STEP;
            let (o1, d1) = world(raster + axis * h);
            let (o0, d0) = world(raster - axis * h);
            let k = 0.5 / h;
            Differential {
                origin: (o1 - o0) * k,
                direction: (d1 - d0) * k,
            }
        };
        CameraRay {
            origin: m.transform_point3(o_cam),
            direction: dir,
            tmin: self.clipping.near * len,
            tmax: self.clipping.far * len,
            dx: diff(DVec2::X),
            dy: diff(DVec2::Y),
        }
    }

    /// The camera's viewing axis (−Z) in world space, unit length.
    fn axis(&self) -> DVec3 {
        unit_and_length(self.camera_to_world.transform_vector3(DVec3::NEG_Z)).0
    }

    /// What a `z` output layer holds for a world point. Perspective and orthographic
    /// cameras: its camera-space depth, the distance in front of the camera along −Z
    /// (negative behind it; the lens of depth of field lies in the plane z = 0, so
    /// this does not change with it). Fisheye, cylindrical and spherical cameras see
    /// behind and beside them, where −Z means nothing: their depth is the camera-space
    /// distance from the eye (for a cylindrical camera with an `eyeoffset`, from the
    /// camera's centre, not the offset eye). Either way `clippingrange` bounds it.
    pub fn depth(&self, world: DVec3) -> f64 {
        let p = self.world_to_camera.transform_point3(world);
        if self.curved.is_some() {
            p.length()
        } else {
            -p.z
        }
    }

    /// The matrix from a camera space of OSL's to world: "camera", "screen" (the
    /// projection: x, y divided by depth for a perspective camera, z from 0 at the near
    /// clipping plane to 1 at the far one), "NDC" (the screen window as [0, 1]², y down)
    /// or "raster" (pixels). Column-vector form; points need the homogeneous divide.
    /// Fisheye, cylindrical and spherical projections are no matrix: they have only
    /// "camera".
    pub fn space_to_world(&self, space: &str) -> Option<DMat4> {
        if self.curved.is_some() && space != "camera" {
            return None;
        }
        let (n, f) = (self.clipping.near, self.clipping.far.min(1e30));
        let range = (f - n).max(f64::MIN_POSITIVE);
        let camera_to_screen = match self.projection {
            Projection::Perspective { .. } => DMat4::from_cols(
                glam::DVec4::new(1.0 / self.scale, 0.0, 0.0, 0.0),
                glam::DVec4::new(0.0, 1.0 / self.scale, 0.0, 0.0),
                glam::DVec4::new(0.0, 0.0, -f / range, -1.0),
                glam::DVec4::new(0.0, 0.0, -f * n / range, 0.0),
            ),
            Projection::Orthographic => DMat4::from_cols(
                glam::DVec4::X,
                glam::DVec4::Y,
                glam::DVec4::new(0.0, 0.0, -1.0 / range, 0.0),
                glam::DVec4::new(0.0, 0.0, -n / range, 1.0),
            ),
            _ => DMat4::IDENTITY,
        };
        let w = self.screen.screen_window;
        let (sw, sh) = (w.right - w.left, w.top - w.bottom);
        let screen_to_ndc = DMat4::from_cols(
            glam::DVec4::new(1.0 / sw, 0.0, 0.0, 0.0),
            glam::DVec4::new(0.0, -1.0 / sh, 0.0, 0.0),
            glam::DVec4::Z,
            glam::DVec4::new(-w.left / sw, w.top / sh, 0.0, 1.0),
        );
        let [xres, yres] = self.screen.resolution;
        let ndc_to_raster = DMat4::from_scale(DVec3::new(xres as f64, yres as f64, 1.0));
        let to_camera = match space {
            "camera" => DMat4::IDENTITY,
            "screen" => camera_to_screen.inverse(),
            "NDC" => (screen_to_ndc * camera_to_screen).inverse(),
            "raster" => (ndc_to_raster * screen_to_ndc * camera_to_screen).inverse(),
            _ => return None,
        };
        let m = self.camera_to_world * to_camera;
        m.is_finite().then_some(m)
    }

    /// Raster position of a world point, `None` behind a perspective camera's eye plane,
    /// at the eye of the others, or outside a fisheye's field of view. Seen through the
    /// lens's centre (the pinhole), and for a cylindrical camera from its centre.
    pub fn world_to_raster(&self, world: DVec3) -> Option<DVec2> {
        let p = self.world_to_camera.transform_point3(world);
        let s = match self.projection {
            _ if self.curved.is_some() => self.curved?.screen_of(p)?,
            Projection::Perspective { .. } => {
                if p.z >= 0.0 {
                    return None;
                }
                DVec2::new(p.x, p.y) / (-p.z * self.scale)
            }
            _ => DVec2::new(p.x, p.y),
        };
        let w = self.screen.screen_window;
        let [xres, yres] = self.screen.resolution;
        Some(DVec2::new(
            (s.x - w.left) / (w.right - w.left) * xres as f64,
            (w.top - s.y) / (w.top - w.bottom) * yres as f64,
        ))
    }
}

/// Normalises with a pre-scale so that huge screen windows or wide angles, whose
/// squared length overflows, still give a unit direction.
fn unit_and_length(v: DVec3) -> (DVec3, f64) {
    let m = v.abs().max_element();
    if !m.is_finite() || m <= 0.0 {
        return (DVec3::NEG_Z, 1.0);
    }
    let scaled = v / m;
    let l = scaled.length();
    (scaled / l, l * m)
}
