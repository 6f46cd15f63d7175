//! Closest hits of many rays, their traversals interleaved: a few rays are in flight at
//! once, each advanced one node (or leaf) at a time in turn, and the node or packet each
//! one goes to next is prefetched before the others take their steps. Among many
//! instances, or on a mesh bigger than the caches, a single traversal waits on one load
//! after another; interleaved, those waits overlap.
//!
//! Each ray takes exactly the steps [`Scene::intersect_masked`] takes for it (the same
//! `Bvh::descend` / `Bvh::pop` / leaf tests, in the same order), so the hits are the
//! same, bit for bit.

use super::blas::Blas;
use super::bvh::{Bvh, LEAF, Node};
use super::hit::RayHit;
use super::kernel::{Dispatched, Kernel, dispatch};
use super::ray::{LocalRays, Ray, WorldRay};
use super::scene::{Hot, Scene, world_ray};
use super::triangle::{Packet, TriHit};
use std::mem::MaybeUninit;

/// Rays in flight. On the edit bench's frame, 12 and 16 measured ~5% faster than 8 (and 8
/// than 4); each track is some 2 KB, so 12 stay well inside L1.
const TRACKS: usize = 12;
/// Stack entries a track holds per level. A tree that could need more (`stack_size`) is
/// traversed the single-ray way, so no entry is ever dropped.
const DEPTH: usize = 64;

impl Scene {
    /// [`Scene::intersect_masked`] of each ray of `rays` into the same place of `out`
    /// (which must be as long), interleaved (see the module comment): the same hits,
    /// faster where traversal waits on memory.
    pub fn intersect_stream<'s>(&'s self, rays: &[Ray], mask: u32, out: &mut [Option<RayHit<'s>>]) {
        struct Query<'a, 'r, 'o>(&'a Scene, &'r [Ray], u32, &'o mut [Option<RayHit<'a>>]);
        impl<'a> Dispatched<()> for Query<'a, '_, '_> {
            #[inline(always)]
            fn call<K: Kernel>(self, k: K) {
                self.0.stream_with(k, self.1, self.2, self.3)
            }
        }
        dispatch(Query(self, rays, mask, out))
    }

    #[inline(always)]
    pub(super) fn stream_with<'s>(
        &'s self,
        k: impl Kernel,
        rays: &[Ray],
        mask: u32,
        out: &mut [Option<RayHit<'s>>],
    ) {
        let n = rays.len().min(out.len());
        if self.tlas.stack_size > DEPTH {
            for (r, o) in rays.iter().zip(out.iter_mut()) {
                *o = self.closest_with(k, r, mask);
            }
            return;
        }
        // The next ray that can hit anything, as (index, world ray); the others get
        // their `None` on the way.
        let mut next = 0usize;
        let mut upcoming = |out: &mut [Option<RayHit<'s>>]| {
            while next < n {
                let i = next;
                next += 1;
                match world_ray(&rays[i]).filter(|_| !self.tlas.nodes.is_empty()) {
                    Some(w) => return Some((i, w)),
                    None => out[i] = None,
                }
            }
            None
        };
        // The tracks' stacks, outside them: left uninitialised (see `Track::new`), and
        // a track is then small enough to move (this runs once per batch).
        let mut stacks = [[MaybeUninit::uninit(); DEPTH]; 2 * TRACKS];
        let mut tracks: [Option<Track<'s, '_, '_>>; TRACKS] = std::array::from_fn(|_| None);
        for (t, pair) in tracks.iter_mut().zip(stacks.chunks_exact_mut(2)) {
            let [tlas, blas] = pair else { continue };
            *t = upcoming(out).map(|(i, w)| Track::new(&rays[i], i, w, mask, tlas, blas));
        }
        loop {
            let mut live = false;
            for slot in &mut tracks {
                let Some(t) = slot else { continue };
                live = true;
                if !t.advance(k, self) {
                    out[t.index] = t.result(self);
                    // Restarted in place: a track (its rays) is 1 KB to move.
                    match upcoming(out) {
                        Some((i, w)) => t.restart(&rays[i], i, w),
                        None => *slot = None,
                    }
                }
            }
            if !live {
                break;
            }
        }
    }
}

/// One ray's closest-hit traversal, TLAS and the BLAS of the instance it is in, kept
/// between steps.
struct Track<'s, 'r, 'k> {
    ray: &'r Ray,
    index: usize,
    mask: u32,
    rays: LocalRays,
    tmax: f32,
    best: Option<(u32, u32, TriHit)>,
    tlas_stack: &'k mut [MaybeUninit<u64>; DEPTH],
    tlas_sp: usize,
    tlas_cur: u32,
    /// `tlas_cur` was a leaf, taken into `next..end`: the TLAS pops once its instances
    /// are done.
    pop_pending: bool,
    /// The TLAS slots of the leaf being traced still to enter.
    next: u32,
    end: u32,
    /// The instance being traced: its BLAS, id, and whether it is placed by the identity.
    blas: Option<(&'s Blas, u32, bool)>,
    blas_stack: &'k mut [MaybeUninit<u64>; DEPTH],
    blas_sp: usize,
    blas_cur: u32,
}

impl<'s, 'r, 'k> Track<'s, 'r, 'k> {
    #[inline(always)]
    fn new(
        ray: &'r Ray,
        index: usize,
        world: WorldRay,
        mask: u32,
        tlas_stack: &'k mut [MaybeUninit<u64>; DEPTH],
        blas_stack: &'k mut [MaybeUninit<u64>; DEPTH],
    ) -> Track<'s, 'r, 'k> {
        Track {
            ray,
            index,
            mask,
            tmax: world.tmax,
            rays: LocalRays::new(world),
            best: None,
            // Left uninitialised, as in `Bvh::closest`: only entries below a stack
            // pointer are read, each written when pushed.
            tlas_stack,
            tlas_sp: 0,
            tlas_cur: 0,
            pop_pending: false,
            next: 0,
            end: 0,
            blas: None,
            blas_stack,
            blas_sp: 0,
            blas_cur: 0,
        }
    }

    /// [`Track::new`] over this one, leaving its stacks as they are.
    #[inline(always)]
    fn restart(&mut self, ray: &'r Ray, index: usize, world: WorldRay) {
        (self.ray, self.index, self.tmax, self.best) = (ray, index, world.tmax, None);
        self.rays = LocalRays::new(world);
        (self.tlas_sp, self.tlas_cur, self.pop_pending) = (0, 0, false);
        (self.next, self.end, self.blas) = (0, 0, None);
    }

    fn result(&self, scene: &'s Scene) -> Option<RayHit<'s>> {
        let (id, slot, h) = self.best?;
        Some(RayHit::new(id, scene.live(id)?, slot, h))
    }

    /// One step; false once the traversal is over.
    #[inline(always)]
    fn advance(&mut self, k: impl Kernel, scene: &'s Scene) -> bool {
        if let Some((blas, id, identity)) = self.blas {
            let local = if identity {
                self.rays.identity_ready()
            } else {
                self.rays.last()
            };
            let Some(local) = local else {
                self.blas = None;
                return true;
            };
            let (bvh, mut v) = blas.stepper(local);
            let going = bvh.step(
                k,
                &mut self.blas_stack[..],
                &mut self.blas_sp,
                &mut self.blas_cur,
                &local.boxes,
                &mut self.tmax,
                &mut v,
            );
            if let Some((slot, h)) = v.best {
                self.best = Some((id, slot, h));
                // Likely the ray's hit: its placement is read for the hit's point.
                let (p, len) = scene.placement(id);
                prefetch(p, len);
            }
            if going {
                prefetch_blas(blas, bvh, self.blas_cur);
            } else {
                self.blas = None;
            }
            return true;
        }
        if self.enter(k, scene) {
            return true;
        }
        if self.pop_pending {
            self.pop_pending = false;
            return self.pop_tlas(scene);
        }
        if self.tlas_cur & LEAF != 0 {
            let (first, count) = scene.tlas.leaf_range(self.tlas_cur);
            (self.next, self.end) = (first, first + count);
            self.pop_pending = true;
            return true;
        }
        let boxes = &self.rays.world().boxes;
        if scene.tlas.descend(
            k,
            &mut self.tlas_stack[..],
            &mut self.tlas_sp,
            &mut self.tlas_cur,
            boxes,
            self.tmax,
        ) {
            prefetch_tlas(scene, self.tlas_cur);
            return true;
        }
        self.pop_tlas(scene)
    }

    #[inline(always)]
    fn pop_tlas(&mut self, scene: &Scene) -> bool {
        let going = scene.tlas.pop(
            &self.tlas_stack[..],
            &mut self.tlas_sp,
            &mut self.tlas_cur,
            self.tmax,
        );
        if going {
            prefetch_tlas(scene, self.tlas_cur);
        }
        going
    }

    /// Starts on the next instance of the current TLAS leaf the ray can see, as
    /// `Nearest::visit` in `scene.rs` does; false when none is left. A BLAS too deep
    /// for the track's stack is traced whole, here.
    #[inline(always)]
    fn enter(&mut self, k: impl Kernel, scene: &'s Scene) -> bool {
        while self.next < self.end {
            let slot = self.next;
            self.next += 1;
            let Some((h, blas)) = scene.visible(slot, self.mask) else {
                continue;
            };
            let Some(local) = h.local_ray(&mut self.rays, self.ray) else {
                continue;
            };
            let (bvh, _) = blas.stepper(local);
            if bvh.stack_size > DEPTH {
                if let Some((s, hit)) = blas.intersect(k, local, &mut self.tmax) {
                    self.best = Some((h.id, s, hit));
                }
                continue;
            }
            if bvh.nodes.is_empty() {
                continue;
            }
            self.blas = Some((blas, h.id, h.identity));
            (self.blas_sp, self.blas_cur) = (0, 0);
            return true;
        }
        false
    }
}

/// Asks for the cache lines at `p..p + len` (a hint: no fault, no effect on results).
#[inline(always)]
fn prefetch(p: *const u8, len: usize) {
    #[cfg(target_arch = "x86_64")]
    {
        use std::arch::x86_64::{_MM_HINT_T0, _mm_prefetch};
        let mut off = 0;
        while off < len {
            // SAFETY: a prefetch of any address is allowed and cannot fault.
            unsafe { _mm_prefetch::<_MM_HINT_T0>(p.wrapping_add(off).cast()) };
            off += 64;
        }
    }
    #[cfg(not(target_arch = "x86_64"))]
    let _ = (p, len);
}

#[inline(always)]
fn prefetch_node(bvh: &Bvh, cur: u32) {
    if let Some(n) = bvh.nodes.get(cur as usize) {
        prefetch((n as *const Node).cast(), size_of::<Node>());
    }
}

/// The BLAS node or leaf packet at `cur`.
#[inline(always)]
fn prefetch_blas(blas: &Blas, bvh: &Bvh, cur: u32) {
    if cur & LEAF != 0 {
        let (first, _) = bvh.leaf_range(cur);
        prefetch(blas.packet_ptr(first), size_of::<Packet>());
    } else {
        prefetch_node(bvh, cur);
    }
}

/// The TLAS node at `cur`, or its leaf's instance records.
#[inline(always)]
fn prefetch_tlas(scene: &Scene, cur: u32) {
    if cur & LEAF != 0 {
        let (first, count) = scene.tlas.leaf_range(cur);
        if let Some(h) = scene.hot.get(first as usize) {
            prefetch((h as *const Hot).cast(), size_of::<Hot>() * count as usize);
        }
    } else {
        prefetch_node(&scene.tlas, cur);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::accel::{ALL_RAYS, BuildQuality, Instance};
    use glam::{DMat4, DVec3};
    use std::sync::Arc;

    /// Triangles (or instances) at exponentially growing distances make deep trees:
    /// deeper than a track's stack, so both levels take the single-ray fallback.
    #[test]
    fn trees_too_deep_for_a_track_are_traced_the_single_ray_way() {
        let n = 1500u32;
        let at = |i: u32| 1.02f64.powi(i as i32) - 1.0;
        let mut positions = Vec::new();
        for i in 0..n {
            let x = at(i) as f32;
            positions.extend_from_slice(&[x, -1.0, -1.0, x, 1.0, -1.0, x, 0.0, 1.0]);
        }
        let tris: Vec<[u32; 3]> = (0..n).map(|i| [3 * i, 3 * i + 1, 3 * i + 2]).collect();
        let deep = Blas::build(&positions, &tris, BuildQuality::Fast);
        assert!(deep.stepper_depth() > DEPTH, "the BLAS is not deep enough");
        let small = Blas::build(&positions[..9], &tris[..1], BuildQuality::Fast);
        let mut scene = Scene::new(BuildQuality::Fast);
        scene.set_geometry(0, Some(Arc::new(deep)));
        scene.set_geometry(1, Some(Arc::new(small)));
        scene.set_instance(
            0,
            Some(Instance {
                geometry: 0,
                transform: DMat4::IDENTITY,
                mask: ALL_RAYS,
            }),
        );
        for i in 1..n {
            let t = DVec3::new(at(i), 5.0, 0.0);
            let inst = Instance {
                geometry: 1,
                transform: DMat4::from_translation(t),
                mask: ALL_RAYS,
            };
            scene.set_instance(i, Some(inst));
        }
        scene.commit();
        assert!(scene.tlas.stack_size > DEPTH, "the TLAS is not deep enough");
        // Rays along +x through both rows, and across them.
        let mut rays = Vec::new();
        for k in 0..400 {
            let s = k as f64 / 400.0;
            let origin = DVec3::new(-1.0, -0.5 + s, 0.1 + 4.0 * s);
            rays.push(Ray::new(origin, DVec3::new(1.0, 0.01 * s, 0.02 - 0.03 * s)));
            let x = at((k * 3) as u32 % n) + 0.5;
            rays.push(Ray::new(
                DVec3::new(x, -3.0, 0.0),
                DVec3::new(-0.2, 1.0, 0.0),
            ));
        }
        let mut out = vec![None; rays.len()];
        scene.intersect_stream(&rays, ALL_RAYS, &mut out);
        let mut hits = 0;
        for (r, got) in rays.iter().zip(&out) {
            let want = scene.intersect(r).map(|h| h.surface());
            assert_eq!(got.map(|h| h.surface()), want, "{r:?}");
            hits += want.is_some() as usize;
        }
        assert!(hits > 100, "{hits} hits");
    }
}
