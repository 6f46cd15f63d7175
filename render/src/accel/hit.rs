//! What a ray hit, and where a secondary ray may start from it.

use super::instance::Placed;
use super::ray::Ray;
use super::triangle::TriHit;
use glam::{DVec3, Vec3A};

/// The closest hit of a ray as traversal finds it: which triangle of which instance,
/// where on it and how far. This is all a query pays for (as Embree's `rtcIntersect`
/// returns ids, barycentrics and distance); the surface there (the f64 point, unit
/// normals and spawn offset) is [`RayHit::surface`], computed when a caller needs it.
/// It borrows the scene, so it cannot outlive the instance it names.
#[derive(Clone, Copy, Debug)]
pub struct RayHit<'s> {
    /// The instance id given to [`super::Scene::set_instance`].
    pub instance: u32,
    /// Barycentric weights of the triangle's corners 1 and 2, as in [`Hit`].
    pub u: f32,
    pub v: f32,
    /// Distance along the ray, in units of its direction (rounded to f32 in object space:
    /// [`Hit::p_world`] is the precise point).
    pub t: f64,
    placed: &'s Placed,
    slot: u32,
}

impl<'s> RayHit<'s> {
    pub(crate) fn new(instance: u32, placed: &'s Placed, slot: u32, h: TriHit) -> RayHit<'s> {
        RayHit {
            instance,
            u: h.u,
            v: h.v,
            t: h.t as f64,
            placed,
            slot,
        }
    }

    /// The geometry id given to [`super::Scene::set_geometry`].
    pub fn geometry(&self) -> u32 {
        self.placed.geometry
    }

    /// The triangle, as indexed in the [`super::Blas`] (the `TriMesh` triangle).
    pub fn triangle(&self) -> u32 {
        self.placed.blas.slot_triangle(self.slot)
    }

    /// The surface at the hit.
    pub fn surface(&self) -> Hit {
        Hit::new(self)
    }

    /// [`Hit::p_world`] alone, for callers that need no normal (a depth).
    pub fn point(&self) -> DVec3 {
        self.placed.world_point(self.object_point().1)
    }

    /// The triangle's vertices and [`Hit::p_object`].
    fn object_point(&self) -> ([DVec3; 3], DVec3) {
        let v: [DVec3; 3] = (self.placed.blas)
            .slot_vertices(self.slot)
            .map(Vec3A::as_dvec3);
        let (u, w) = (self.u as f64, self.v as f64);
        // The weights sum to one exactly, so the point is an affine combination of the
        // vertices: on their plane up to f64 rounding.
        (v, v[0] * (1.0 - u - w) + v[1] * u + v[2] * w)
    }
}

/// A ray's hit with the surface there: [`RayHit::surface`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Hit {
    /// The instance id given to [`super::Scene::set_instance`].
    pub instance: u32,
    pub geometry: u32,
    /// The triangle, as indexed in the [`super::Blas`] (the `TriMesh` triangle).
    pub triangle: u32,
    /// Barycentric weights of the triangle's corners 1 and 2 (corner 0 weighs
    /// `1 − u − v`), as `Primvar::eval` takes them.
    pub u: f32,
    pub v: f32,
    /// Distance along the ray, in units of its direction.
    pub t: f64,
    /// The hit point from the barycentrics, in f64: it lies on the triangle's plane to
    /// f64 precision, unlike `origin + t·dir`.
    pub p_object: DVec3,
    pub p_world: DVec3,
    /// Unit geometric normal on the front side (the mesh's triangles are counter-clockwise
    /// seen from the front). In world space through the inverse transpose, so it keeps
    /// pointing to the object's front side under mirroring transforms.
    pub ng_object: DVec3,
    pub ng_world: DVec3,
    /// World-space displacement that moves `p_world` off the surface, to the front side,
    /// far enough for an f32 object-space ray to miss this triangle.
    offset: DVec3,
}

/// Error bounds for spawning (see `Hit::spawn_origin`), as powers of two.
const F32_SLACK: f64 = 1.0 / (1u64 << 18) as f64;
const F64_SLACK: f64 = 1.0 / (1u64 << 48) as f64;

impl Hit {
    /// A hit at a chosen point of a triangle (a sampled light point), for shading only: it
    /// carries no spawn offset, so rays must not be spawned from it.
    pub fn synthetic(
        instance: u32,
        triangle: u32,
        u: f32,
        v: f32,
        p_world: DVec3,
        ng_world: DVec3,
    ) -> Hit {
        Hit {
            instance,
            geometry: 0,
            triangle,
            u,
            v,
            t: 0.0,
            p_object: p_world,
            p_world,
            ng_object: ng_world,
            ng_world,
            offset: DVec3::ZERO,
        }
    }

    fn new(h: &RayHit) -> Hit {
        let p = h.placed;
        let (v, p_object) = h.object_point();
        let ng_object = (v[1] - v[0]).cross(v[2] - v[0]).normalize_or_zero();
        let p_world = p.world_point(p_object);
        let ng_world = if p.identity {
            ng_object
        } else {
            (p.normal_to_world * ng_object).normalize_or_zero()
        };
        // How far off the plane a spawned origin must be, in object space:
        // - f32: the next ray's origin is rounded to f32 in object space, and the
        //   watertight test subtracts it from the vertices in f32; both err by a few ulps
        //   of the coordinates involved. 2^-18 of them is 32 ulps, ample.
        // - f64: the origin goes to world space and back through the inverse.
        let edge = (v[1] - v[0])
            .abs()
            .max((v[2] - v[0]).abs())
            .max((v[2] - v[1]).abs())
            .max_element();
        let coord = p_object.abs().max_element();
        let round_trip =
            p.round_trip[0] * (p_world.abs().max_element() + p.round_trip[1]) + p.round_trip[2];
        let eps = (coord + edge) * F32_SLACK + (round_trip + coord) * F64_SLACK;
        Hit {
            instance: h.instance,
            geometry: p.geometry,
            triangle: h.triangle(),
            u: h.u,
            v: h.v,
            t: h.t,
            p_object,
            p_world,
            ng_object,
            ng_world,
            offset: if p.identity {
                ng_object * eps
            } else {
                p.to_world.matrix3 * (ng_object * eps)
            },
        }
    }

    /// The origin for a ray leaving the surface along `dir` (reflected or transmitted):
    /// the hit point moved off the surface to `dir`'s side, just far enough that a ray
    /// from there with `tmin = 0` cannot hit this triangle again (after Wächter and
    /// Binder, "A Fast and Robust Method for Avoiding Self-Intersection", Ray Tracing
    /// Gems ch. 6, with bounds for f64 transforms and f32 object space).
    pub fn spawn_origin(&self, dir: DVec3) -> DVec3 {
        if dir.dot(self.ng_world) >= 0.0 {
            self.p_world + self.offset
        } else {
            self.p_world - self.offset
        }
    }

    /// A ray leaving the surface along `dir`, from [`Hit::spawn_origin`].
    pub fn spawn_ray(&self, dir: DVec3) -> Ray {
        Ray::new(self.spawn_origin(dir), dir)
    }
}
