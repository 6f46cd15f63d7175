//! Instances: a geometry placed in the world by an f64 matrix.

use super::blas::Blas;
use super::bvh::empty_box;
use super::ray::{LocalRay, Ray};
use super::subnormal::{outward_lower, outward_upper};
use glam::{DAffine3, DMat3, DMat4, DVec3, DVec4, Vec3A};
use obvhs::aabb::Aabb;
use std::sync::Arc;

/// One placed copy of a geometry (one root-to-geometry path of the scene).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Instance {
    /// Index of the geometry's [`Blas`] in the scene.
    pub geometry: u32,
    /// Object to world, f64: NSI's row-vector layout read as glam's column-major
    /// `DMat4` (translation in `w_axis`), as the engine stores it.
    pub transform: DMat4,
    /// The ray types that see it, as bits: a query passes its ray's bits and skips
    /// the instances whose mask shares none ([`ALL_RAYS`]: visible to every query).
    pub mask: u32,
}

/// An [`Instance::mask`] or query mask that matches everything.
pub const ALL_RAYS: u32 = u32::MAX;

/// The bits of a query mask that are ray types; the bits above say which source group
/// the ray leaves from ([`source_bits`]), for visibility overrides.
pub const RAY_TYPES: u32 = 0xffff;

/// The query-mask bits of source group `g` (0: no group; at most 0xfffe groups, as
/// `ALL_RAYS` names group 0xffff, which no override has).
pub fn source_bits(g: u32) -> u32 {
    g.min(0xfffe) << 16
}

/// Why an instance takes no part in tracing.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Rejection {
    /// Its geometry id has no BLAS.
    MissingGeometry,
    /// Its geometry has no triangle that can be hit.
    EmptyGeometry,
    /// A NaN or infinite matrix element.
    NonFinite,
    /// Not affine (the projective row is not 0 0 0 1).
    NotAffine,
    /// No inverse: flattened to a plane, line or point.
    Singular,
}

/// Boxes of instances are widened by this fraction of their size and distance from the
/// origin, and the world ray's box test by this fraction of its origin's distance: the
/// TLAS tests an f32 world ray while the BLAS tests an f32 object-space ray derived in
/// f64, and the two roundings must not make the TLAS cull what the BLAS would hit.
pub(crate) const TLAS_MARGIN: f32 = 1.0 / (1 << 20) as f32;

/// An instance ready for tracing (the committed state of the scene).
#[derive(Clone, Debug)]
pub(crate) struct Placed {
    pub geometry: u32,
    pub mask: u32,
    pub blas: Arc<Blas>,
    pub to_world: DAffine3,
    pub to_object: DAffine3,
    /// The inverse transpose: object-space normals to world space.
    pub normal_to_world: DMat3,
    /// World bounds, in f32 rounded outward and widened by `TLAS_MARGIN`.
    pub world_box: Aabb,
    /// For the error of a world point's trip back to object space (`Hit::new`): the
    /// ∞-norm of the inverse's linear part, then the largest translation of the matrix
    /// and of its inverse.
    pub round_trip: [f64; 3],
    /// The matrix is the identity (geometry placed directly under the root, the common
    /// case): hits skip the trip to world space.
    pub identity: bool,
}

fn inf_norm(m: &glam::DMat3) -> f64 {
    let r = |i: usize| m.row(i).abs().element_sum();
    r(0).max(r(1)).max(r(2))
}

fn down(x: f64) -> f32 {
    let f = x as f32;
    outward_lower(if f as f64 > x { f.next_down() } else { f })
}

fn up(x: f64) -> f32 {
    let f = x as f32;
    outward_upper(if (f as f64) < x { f.next_up() } else { f })
}

impl Placed {
    /// An object-space point in world space (the identity's exact copy skips the
    /// product).
    #[inline]
    pub(crate) fn world_point(&self, p: DVec3) -> DVec3 {
        if self.identity {
            p
        } else {
            self.to_world.transform_point3(p)
        }
    }

    pub(crate) fn new(inst: &Instance, blas: Arc<Blas>) -> Result<Placed, Rejection> {
        let m = inst.transform;
        if !m.is_finite() {
            return Err(Rejection::NonFinite);
        }
        if (m.row(3) - DVec4::W).abs().max_element() > 1e-12 {
            return Err(Rejection::NotAffine);
        }
        let to_world = DAffine3::from_mat4(m);
        let det = to_world.matrix3.determinant();
        if det == 0.0 || !det.is_finite() {
            return Err(Rejection::Singular);
        }
        let to_object = to_world.inverse();
        if !to_object.is_finite() {
            return Err(Rejection::Singular);
        }
        let b = blas.bvh_bounds();
        if !b.min.cmple(b.max).all() {
            return Err(Rejection::EmptyGeometry);
        }
        let (lo, hi) = (b.min.as_dvec3(), b.max.as_dvec3());
        let mut wmin = DVec3::INFINITY;
        let mut wmax = DVec3::NEG_INFINITY;
        for k in 0..8 {
            let c = DVec3::new(
                if k & 1 == 0 { lo.x } else { hi.x },
                if k & 2 == 0 { lo.y } else { hi.y },
                if k & 4 == 0 { lo.z } else { hi.z },
            );
            let w = to_world.transform_point3(c);
            wmin = wmin.min(w);
            wmax = wmax.max(w);
        }
        let widen = (wmax - wmin).max_element() + wmin.abs().max(wmax.abs()).max_element();
        let pad = widen * TLAS_MARGIN as f64;
        let world_box = Aabb {
            min: Vec3A::new(down(wmin.x - pad), down(wmin.y - pad), down(wmin.z - pad)),
            max: Vec3A::new(up(wmax.x + pad), up(wmax.y + pad), up(wmax.z + pad)),
        };
        Ok(Placed {
            geometry: inst.geometry,
            mask: inst.mask,
            blas,
            to_world,
            to_object,
            normal_to_world: to_object.matrix3.transpose(),
            identity: to_world == DAffine3::IDENTITY,
            round_trip: [
                inf_norm(&to_object.matrix3),
                to_world.translation.abs().max_element(),
                to_object.translation.abs().max_element(),
            ],
            world_box: if world_box.min.is_nan() || world_box.max.is_nan() {
                empty_box()
            } else {
                world_box
            },
        })
    }

    /// The world ray in object space, through the f64 inverse and only then rounded to
    /// f32. The direction is not normalised, so `t` stays the world `t`.
    #[inline]
    pub(crate) fn local_ray(&self, ray: &Ray, tmin: f32) -> Option<LocalRay> {
        object_ray(&self.to_object, ray, tmin)
    }
}

/// `ray` through `to_object` (an instance's f64 inverse), only then rounded to f32: the
/// one computation every query and the brute-force reference share.
#[inline(always)]
pub(crate) fn object_ray(to_object: &DAffine3, ray: &Ray, tmin: f32) -> Option<LocalRay> {
    let (o, d) = object_org_dir(to_object, ray);
    LocalRay::new(o, d, tmin)
}

/// The origin and direction of [`object_ray`], before its f32 setup.
#[inline(always)]
pub(crate) fn object_org_dir(to_object: &DAffine3, ray: &Ray) -> (Vec3A, Vec3A) {
    let o = to_object.transform_point3(ray.origin);
    let d = to_object.matrix3 * ray.dir;
    (o.as_vec3a(), d.as_vec3a())
}
