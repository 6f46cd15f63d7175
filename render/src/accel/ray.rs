//! Rays: the public world-space ray (f64) and the f32 object-space ray the tests use.

use super::subnormal::flush;
use super::traverse::BoxRay;
use super::triangle::TriRay;
use glam::{DVec3, Vec3A};

/// A world-space ray: the points `origin + t·dir` for `tmin < t < tmax`. `dir` need not
/// be unit length; `t` is measured in units of `dir`, in world and object space alike.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Ray {
    pub origin: DVec3,
    pub dir: DVec3,
    pub tmin: f64,
    pub tmax: f64,
}

impl Ray {
    /// A ray from `origin` along `dir` with `tmin = 0`, `tmax = ∞`.
    pub fn new(origin: DVec3, dir: DVec3) -> Ray {
        Ray {
            origin,
            dir,
            tmin: 0.0,
            tmax: f64::INFINITY,
        }
    }

    pub fn at(&self, t: f64) -> DVec3 {
        self.origin + self.dir * t
    }
}

/// Beyond this an f32 origin has no useful precision left (and the slab test overflows).
const MAX_COORD: f32 = 1e30;

/// A ray in f32, prepared for the box and triangle tests.
#[derive(Clone, Copy, Debug)]
pub(crate) struct LocalRay {
    pub boxes: BoxRay,
    pub tri: TriRay,
    pub tmin: f32,
}

/// Whether the f32 tests can handle a ray: a finite origin of sane size, a finite
/// non-zero direction, a `tmin` that is a number.
#[inline]
pub(crate) fn usable(org: Vec3A, dir: Vec3A, tmin: f32) -> bool {
    org.is_finite()
        && org.abs().max_element() < MAX_COORD
        && dir.is_finite()
        && dir.abs().max_element() > 0.0
        && !tmin.is_nan()
}

/// The object-space rays of one query's instances. Instances whose transforms have the
/// same linear part (translated copies, the common case) get the same f32 direction: the
/// last ray derived is kept by its direction, and for the next only the origin's part of
/// the setup is redone. Instances placed by the identity take the world ray itself.
pub(crate) struct LocalRays {
    world: WorldRay,
    identity: Option<LocalRay>,
    last: Option<([u32; 3], LocalRay)>,
}

/// A query's ray in f32 world space, for the TLAS: its box test widened for the rounding
/// of the origin (`TLAS_MARGIN`).
#[derive(Clone, Copy, Debug)]
pub(crate) struct WorldRay {
    pub org: Vec3A,
    pub dir: Vec3A,
    pub boxes: BoxRay,
    pub tmin: f32,
    pub tmax: f32,
}

impl LocalRays {
    pub(crate) fn new(world: WorldRay) -> LocalRays {
        LocalRays {
            world,
            identity: None,
            last: None,
        }
    }

    /// The ray of an instance placed by the identity: the world ray, which is the f32
    /// rounding of the same f64 ray (the identity's f64 product is exact, up to the sign
    /// of zeros, which no test depends on). Its box test keeps the TLAS margin, which only
    /// widens boxes: the triangle test decides.
    #[inline(always)]
    pub(crate) fn identity(&mut self) -> &LocalRay {
        let w = &self.world;
        self.identity.get_or_insert_with(|| LocalRay {
            boxes: w.boxes,
            tri: TriRay::new(w.org, w.dir),
            tmin: w.tmin,
        })
    }

    /// [`LocalRays::identity`] in parts: the world ray's box test, and the triangle
    /// test's setup, a copy (a copy of the box test, 320 bytes, was a `memcpy` call; a
    /// reference to the whole made LLVM reload the ray after every store).
    #[inline(always)]
    pub(crate) fn identity_parts(&mut self) -> (&BoxRay, TriRay, f32) {
        let tri = self.identity().tri;
        (&self.world.boxes, tri, self.world.tmin)
    }

    /// Equals `LocalRay::new(org, dir, tmin)` for the `tmin` of the world ray. The ray
    /// is kept here, not copied out (it is some 400 bytes).
    #[inline(always)]
    pub(crate) fn get(&mut self, org: Vec3A, dir: Vec3A) -> Option<&LocalRay> {
        let tmin = self.world.tmin;
        let (org, dir) = (flush(org), flush(dir));
        let key = dir.to_array().map(f32::to_bits);
        match &mut self.last {
            Some((k, r)) if *k == key => {
                // The direction (and `tmin`) passed `usable` already; the origin is new.
                if !(org.is_finite() && org.abs().max_element() < MAX_COORD) {
                    return None;
                }
                r.boxes = r.boxes.moved(org, 0.0);
                r.tri = r.tri.moved(org);
            }
            last => *last = Some((key, LocalRay::new(org, dir, tmin)?)),
        }
        self.last.as_ref().map(|(_, r)| r)
    }
}

impl LocalRays {
    /// The ray the last [`LocalRays::get`] returned.
    #[inline(always)]
    pub(crate) fn last(&self) -> Option<&LocalRay> {
        self.last.as_ref().map(|(_, r)| r)
    }

    /// [`LocalRays::identity`], once that has been asked for.
    #[inline(always)]
    pub(crate) fn identity_ready(&self) -> Option<&LocalRay> {
        self.identity.as_ref()
    }

    pub(crate) fn world(&self) -> &WorldRay {
        &self.world
    }
}

impl LocalRay {
    /// `None` for a ray that is not `usable`.
    #[inline]
    pub(crate) fn new(org: Vec3A, dir: Vec3A, tmin: f32) -> Option<LocalRay> {
        let (org, dir) = (flush(org), flush(dir));
        usable(org, dir, tmin).then(|| LocalRay {
            boxes: BoxRay::with_margin(org, dir, tmin, 0.0),
            tri: TriRay::new(org, dir),
            tmin,
        })
    }
}
