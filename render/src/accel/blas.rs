//! The bottom-level acceleration structure: one per geometry, shared by its instances.

use super::bvh::{Bvh, LEAF_SIZE, MAX_PRIMS, NO_PRIM, empty_box};
use super::kernel::Kernel;
use super::quality::BuildQuality;
use super::ray::LocalRay;
use super::subnormal::flush;
use super::traverse::{Any, BoxRay, Closest};
use super::triangle::{Hits4, Packet, TriHit, TriRay};
use crate::mesh::TriMesh;
use glam::{Vec3, Vec3A};
use obvhs::aabb::Aabb;
use rayon::prelude::*;

/// A BVH over a triangle mesh in object space, with each leaf's triangles stored as one
/// packet of four (no indirection while tracing, one SIMD test per leaf).
#[derive(Clone, Debug)]
pub struct Blas {
    bvh: Bvh,
    /// Leaf slots `4i..4i + 4` (`bvh.order`) are the lanes of packet `i`.
    packets: Vec<Packet>,
    /// The triangles as given, for refits.
    triangles: Vec<[u32; 3]>,
    point_count: usize,
    quality: BuildQuality,
    /// Triangles left out of the BVH: a point index outside the positions, or a NaN or
    /// infinite position, or no area at build time.
    excluded: Vec<u32>,
}

/// What [`Blas::refit`] did.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Refit {
    /// Boxes recomputed over the same tree.
    Refitted,
    /// A triangle left out of the build (non-finite point, no area) became valid, so the
    /// tree was rebuilt to include it.
    Rebuilt,
}

/// A refit needs the same points, moved: a different count is a new topology.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct PointCountMismatch {
    pub expected: usize,
    pub got: usize,
}

impl std::fmt::Display for PointCountMismatch {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "refit with {} points of a BVH built over {}: rebuild instead",
            self.got, self.expected
        )
    }
}

impl std::error::Error for PointCountMismatch {}

fn fetch(positions: &[f32], point_count: usize, tri: [u32; 3]) -> Option<[Vec3A; 3]> {
    let p = |i: u32| {
        let i = i as usize;
        if i >= point_count {
            return None;
        }
        let v = Vec3A::new(positions[3 * i], positions[3 * i + 1], positions[3 * i + 2]);
        v.is_finite().then(|| flush(v))
    };
    let v = [p(tri[0])?, p(tri[1])?, p(tri[2])?];
    usable(&v).then_some(v)
}

/// Whether a triangle can be hit: finite, with area. A triangle without area has no
/// normal, and rounding in the test could still report a hit on it.
fn usable(v: &[Vec3A; 3]) -> bool {
    let [a, b, c] = v.map(Vec3A::as_dvec3);
    v.iter().all(|p| p.is_finite()) && (b - a).cross(c - a) != glam::DVec3::ZERO
}

/// The box of a triangle; empty when it is not `usable`, so it is never hit.
fn tri_box(v: &[Vec3A; 3]) -> Aabb {
    if usable(v) {
        Aabb {
            min: v[0].min(v[1]).min(v[2]),
            max: v[0].max(v[1]).max(v[2]),
        }
    } else {
        empty_box()
    }
}

/// Packets for the slots of `order`, lanes from `tri(id)`; padding and `None` stay NaN.
fn packets(order: &[u32], tri: impl Fn(u32) -> Option<[Vec3A; 3]> + Sync) -> Vec<Packet> {
    order
        .par_chunks(LEAF_SIZE)
        .map(|ids| {
            let mut p = Packet::default();
            for (lane, &id) in ids.iter().enumerate() {
                if let Some(v) = (id != NO_PRIM).then(|| tri(id)).flatten() {
                    p.set(lane, id, v);
                }
            }
            p
        })
        .collect()
}

fn slot_box(packets: &[Packet], slot: usize) -> Aabb {
    tri_box(&packets[slot / LEAF_SIZE].get(slot % LEAF_SIZE))
}

impl Blas {
    /// Builds over `triangles` (point indices into `positions`, xyz triples). Triangles
    /// with an index out of range, a non-finite point or no area are left out and
    /// counted. Runs in the current rayon pool.
    pub fn build(positions: &[f32], triangles: &[[u32; 3]], quality: BuildQuality) -> Blas {
        let point_count = positions.len() / 3;
        let valid: Vec<(Aabb, u32)> = triangles
            .par_iter()
            .enumerate()
            .filter_map(|(i, &t)| fetch(positions, point_count, t).map(|v| (tri_box(&v), i as u32)))
            .collect();
        // Past what a leaf reference addresses, triangles are left out (counted).
        let (boxes, ids): (Vec<Aabb>, Vec<u32>) = valid.into_iter().take(MAX_PRIMS).unzip();
        let mut excluded = Vec::new();
        if ids.len() != triangles.len() {
            let mut k = 0;
            for i in 0..triangles.len() as u32 {
                if ids.get(k) == Some(&i) {
                    k += 1;
                } else {
                    excluded.push(i);
                }
            }
        }
        let mut bvh = Bvh::build(&boxes, &ids, quality, LEAF_SIZE);
        drop(boxes);
        let packets = packets(&bvh.order, |t| {
            fetch(positions, point_count, triangles[t as usize])
        });
        bvh.refit(|slot, _| slot_box(&packets, slot));
        Blas {
            bvh,
            packets,
            triangles: triangles.to_vec(),
            point_count,
            quality,
            excluded,
        }
    }

    /// [`Blas::build`] over a triangulated mesh; triangle ids are the mesh's.
    pub fn from_mesh(positions: &[f32], mesh: &TriMesh, quality: BuildQuality) -> Blas {
        Blas::build(positions, &mesh.triangles, quality)
    }

    /// Moves the points, keeping the tree (cost linear in the triangles, no build). The
    /// tree's quality degrades with large motions; rebuild now and then.
    pub fn refit(&mut self, positions: &[f32]) -> Result<Refit, PointCountMismatch> {
        if positions.len() / 3 != self.point_count {
            return Err(PointCountMismatch {
                expected: self.point_count,
                got: positions.len() / 3,
            });
        }
        let revived = self
            .excluded
            .iter()
            .any(|&t| fetch(positions, self.point_count, self.triangles[t as usize]).is_some());
        if revived {
            let triangles = std::mem::take(&mut self.triangles);
            *self = Blas::build(positions, &triangles, self.quality);
            return Ok(Refit::Rebuilt);
        }
        let triangles = &self.triangles;
        // Indices were checked at build; a point may have become NaN, or a triangle flat,
        // which `slot_box` turns into a box no ray hits.
        self.packets = packets(&self.bvh.order, |t| {
            let tri = triangles[t as usize];
            let p = |i: u32| flush(Vec3A::from_slice(&positions[i as usize * 3..]));
            Some([p(tri[0]), p(tri[1]), p(tri[2])])
        });
        let packets = &self.packets;
        self.bvh.refit(|slot, _| slot_box(packets, slot));
        Ok(Refit::Refitted)
    }

    pub fn triangle_count(&self) -> usize {
        self.triangles.len()
    }

    /// Triangles left out (bad index, non-finite point, no area): for the caller's warning.
    pub fn excluded_count(&self) -> usize {
        self.excluded.len()
    }

    pub fn point_count(&self) -> usize {
        self.point_count
    }

    pub fn quality(&self) -> BuildQuality {
        self.quality
    }

    /// The object-space bounds, `None` when nothing can be hit.
    pub fn bounds(&self) -> Option<[Vec3; 2]> {
        let b = self.bvh.bounds();
        b.min
            .cmple(b.max)
            .all()
            .then(|| [b.min.into(), b.max.into()])
    }

    pub(crate) fn bvh_bounds(&self) -> Aabb {
        self.bvh.bounds()
    }

    pub(crate) fn slot_triangle(&self, slot: u32) -> u32 {
        self.packets[slot as usize / LEAF_SIZE].id(slot as usize % LEAF_SIZE)
    }

    pub(crate) fn slot_vertices(&self, slot: u32) -> [Vec3A; 3] {
        self.packets[slot as usize / LEAF_SIZE].get(slot as usize % LEAF_SIZE)
    }

    /// Every slot's hits, for the brute-force reference: (first slot, hits) per packet.
    pub(crate) fn all_hits(&self, r: &LocalRay, tmax: f32) -> impl Iterator<Item = (u32, Hits4)> {
        self.packets
            .iter()
            .enumerate()
            .map(move |(i, p)| ((i * LEAF_SIZE) as u32, r.tri.intersect(p, r.tmin, tmax)))
    }

    /// The closest hit before `tmax`, lowering `tmax` to it: (leaf slot, hit).
    #[inline(always)]
    pub(crate) fn intersect(
        &self,
        k: impl Kernel,
        r: &LocalRay,
        tmax: &mut f32,
    ) -> Option<(u32, TriHit)> {
        self.intersect_parts(k, &r.boxes, &r.tri, r.tmin, tmax)
    }

    /// [`Blas::intersect`] of a ray given by its parts (which need not sit together).
    #[inline(always)]
    pub(crate) fn intersect_parts(
        &self,
        k: impl Kernel,
        boxes: &BoxRay,
        tri: &TriRay,
        tmin: f32,
        tmax: &mut f32,
    ) -> Option<(u32, TriHit)> {
        let mut v = Nearest {
            packets: &self.packets,
            tri,
            tmin,
            best: None,
        };
        self.bvh.closest(k, boxes, tmax, &mut v);
        v.best
    }

    /// The BVH and the leaf test of [`Blas::intersect`], for a traversal driven step by
    /// step (`stream.rs`).
    #[inline(always)]
    pub(crate) fn stepper<'a>(&'a self, r: &'a LocalRay) -> (&'a Bvh, Nearest<'a>) {
        let v = Nearest {
            packets: &self.packets,
            tri: &r.tri,
            tmin: r.tmin,
            best: None,
        };
        (&self.bvh, v)
    }

    /// The traversal stack this BLAS can need.
    #[cfg(test)]
    pub(crate) fn stepper_depth(&self) -> usize {
        self.bvh.stack_size
    }

    /// Where leaf `first`'s triangles are, for a prefetch.
    #[inline(always)]
    pub(crate) fn packet_ptr(&self, first: u32) -> *const u8 {
        self.packets
            .get(first as usize / LEAF_SIZE)
            .map_or(std::ptr::null(), |p| (p as *const Packet).cast())
    }

    /// Whether any triangle is hit before `tmax`.
    #[inline(always)]
    pub(crate) fn occluded(&self, k: impl Kernel, r: &LocalRay, tmax: f32) -> bool {
        self.bvh.any(
            k,
            &r.boxes,
            tmax,
            &mut Blocked {
                packets: &self.packets,
                ray: r,
            },
        )
    }
}

/// Closest-hit leaf test: one packet per leaf.
pub(crate) struct Nearest<'a> {
    packets: &'a [Packet],
    tri: &'a TriRay,
    tmin: f32,
    pub(crate) best: Option<(u32, TriHit)>,
}

impl Closest for Nearest<'_> {
    #[inline(always)]
    fn visit(&mut self, first: u32, _: u32, tmax: &mut f32) {
        let Some(p) = self.packets.get(first as usize / LEAF_SIZE) else {
            return;
        };
        let h = self.tri.intersect(p, self.tmin, *tmax);
        if let Some(l) = h.nearest() {
            *tmax = h.t[l];
            self.best = Some((first + l as u32, h.lane(l)));
        }
    }
}

struct Blocked<'a> {
    packets: &'a [Packet],
    ray: &'a LocalRay,
}

impl Any for Blocked<'_> {
    #[inline(always)]
    fn visit(&mut self, first: u32, _: u32, tmax: f32) -> bool {
        self.packets
            .get(first as usize / LEAF_SIZE)
            .is_some_and(|p| self.ray.tri.intersect(p, self.ray.tmin, tmax).mask != 0)
    }
}
