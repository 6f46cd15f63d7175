//! The two-level scene: a TLAS over instances, each an f64-placed shared BLAS.

use super::blas::Blas;
use super::bvh::{Bvh, Links, NO_PRIM, empty_box};
use super::hit::{Hit, RayHit};
use super::instance::{
    ALL_RAYS, Instance, Placed, RAY_TYPES, Rejection, TLAS_MARGIN, object_org_dir,
};
use super::kernel::{Dispatched, Kernel, dispatch};
use super::quality::BuildQuality;
use super::ray::{LocalRay, LocalRays, Ray, WorldRay, usable};
use super::subnormal::flush;
use super::traverse::{Any, BoxRay, Closest};
use super::triangle::TriHit;
use glam::DAffine3;
use obvhs::aabb::Aabb;
use std::sync::Arc;

/// Geometries and instances, with the TLAS over the instances as of the last
/// [`Scene::commit`]. Queries see only committed state, so edits can be staged while
/// other threads trace a clone (clones share every BLAS).
///
/// Ids are dense indices chosen by the caller (the snapshot's geometry and instance
/// tables); hits report the instance id.
#[derive(Clone, Debug, Default)]
pub struct Scene {
    quality: BuildQuality,
    geometries: Vec<Option<Arc<Blas>>>,
    instances: Vec<Option<Instance>>,
    /// Committed: instance id → ready instance, or why it is left out.
    placed: Vec<Option<Result<Placed, Rejection>>>,
    pub(super) tlas: Bvh,
    /// The TLAS's way up from an instance, for refits of a few.
    tlas_links: Links,
    /// TLAS slot → what tracing needs of its instance, in the TLAS's leaf order (`None`
    /// for padding): a leaf's instances share cache lines, and a ray entering one reads
    /// one compact record instead of `tlas.order`, `placed` and the `Blas` behind its `Arc`.
    pub(super) hot: Vec<Hot>,
    /// Instance id → its TLAS slot (`NO_PRIM` for instances not in the TLAS).
    slot_of: Vec<u32>,
    live: usize,
    rejected: usize,
    dirty_geometries: Vec<u32>,
    dirty_instances: Vec<u32>,
    rebuild: bool,
    /// Instances moved by refits since the TLAS was last built.
    refitted: usize,
    /// Visibility by where a ray comes from (see [`Scene::set_overrides`]).
    overrides: std::collections::HashMap<u32, Box<[u32]>>,
}

/// An instance as a TLAS leaf traverses it (see `Scene::hot`).
#[derive(Clone, Debug, Default)]
#[repr(C, align(64))]
pub(super) struct Hot {
    to_object: DAffine3,
    blas: Option<Arc<Blas>>,
    pub(super) id: u32,
    mask: u32,
    pub(super) identity: bool,
}

impl Hot {
    fn new(id: u32, p: &Placed) -> Hot {
        Hot {
            to_object: p.to_object,
            blas: Some(p.blas.clone()),
            id,
            mask: p.mask,
            identity: p.identity,
        }
    }

    /// The world ray in object space, as [`Placed::local_ray`] computes it.
    #[inline(always)]
    pub(super) fn local_ray<'r>(&self, rays: &'r mut LocalRays, ray: &Ray) -> Option<&'r LocalRay> {
        if self.identity {
            return Some(rays.identity());
        }
        self.transformed_ray(rays, ray)
    }

    /// [`Hot::local_ray`] of an instance not placed by the identity.
    #[inline(always)]
    fn transformed_ray<'r>(&self, rays: &'r mut LocalRays, ray: &Ray) -> Option<&'r LocalRay> {
        let (o, d) = object_org_dir(&self.to_object, ray);
        rays.get(o, d)
    }
}

/// What [`Scene::commit`] did to the TLAS.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum TlasUpdate {
    Unchanged,
    /// Boxes of moved instances updated over the same tree.
    Refitted,
    /// Built anew: instances appeared or disappeared, the quality changed, or refits
    /// had moved too much since the last build.
    Rebuilt,
}

/// The outcome of a [`Scene::commit`], for the change report.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Commit {
    pub tlas: TlasUpdate,
    /// Instances whose placement was recomputed.
    pub instances_updated: usize,
    /// Instances now traced.
    pub live: usize,
    /// Instances left out ([`Scene::rejection`] says why): one warning per commit.
    pub rejected: usize,
}

/// Edits in plain data, for [`Scene::apply`].
#[derive(Clone, Debug, Default)]
pub struct Changes {
    /// New, rebuilt or refitted BLAS by geometry id (`None` removes the geometry).
    pub geometries: Vec<(u32, Option<Arc<Blas>>)>,
    /// Moved, new (`Some`) or removed (`None`) instances by id.
    pub instances: Vec<(u32, Option<Instance>)>,
}

fn slot_mut<T: Default>(v: &mut Vec<T>, id: u32) -> &mut T {
    let i = id as usize;
    if v.len() <= i {
        v.resize_with(i + 1, T::default);
    }
    &mut v[i]
}

impl Scene {
    pub fn new(quality: BuildQuality) -> Scene {
        Scene {
            quality,
            ..Scene::default()
        }
    }

    pub fn quality(&self) -> BuildQuality {
        self.quality
    }

    /// The TLAS quality; new BLAS take theirs from [`Blas::build`].
    pub fn set_quality(&mut self, quality: BuildQuality) {
        if quality != self.quality {
            self.quality = quality;
            self.rebuild = true;
        }
    }

    /// Sets (or with `None` removes) a geometry; its instances follow at the next commit.
    pub fn set_geometry(&mut self, id: u32, blas: Option<Arc<Blas>>) {
        *slot_mut(&mut self.geometries, id) = blas;
        self.dirty_geometries.push(id);
    }

    pub fn geometry(&self, id: u32) -> Option<&Arc<Blas>> {
        self.geometries.get(id as usize)?.as_ref()
    }

    /// The geometry for a refit in place (copied first if a clone of the scene still
    /// shares it); its instances follow at the next commit.
    pub fn geometry_mut(&mut self, id: u32) -> Option<&mut Blas> {
        let blas = self.geometries.get_mut(id as usize)?.as_mut()?;
        self.dirty_geometries.push(id);
        Some(Arc::make_mut(blas))
    }

    /// Sets (or with `None` removes) an instance.
    pub fn set_instance(&mut self, id: u32, instance: Option<Instance>) {
        *slot_mut(&mut self.instances, id) = instance;
        self.dirty_instances.push(id);
    }

    pub fn instance(&self, id: u32) -> Option<&Instance> {
        self.instances.get(id as usize)?.as_ref()
    }

    /// Why a committed instance takes no part in tracing (`None` if it does, or does
    /// not exist).
    pub fn rejection(&self, id: u32) -> Option<Rejection> {
        match self.placed.get(id as usize)? {
            Some(Err(r)) => Some(*r),
            _ => None,
        }
    }

    /// Stages `changes` and commits them.
    pub fn apply(&mut self, changes: Changes) -> Commit {
        for (id, blas) in changes.geometries {
            self.set_geometry(id, blas);
        }
        for (id, inst) in changes.instances {
            self.set_instance(id, inst);
        }
        self.commit()
    }

    /// Makes staged edits visible to queries: re-places the changed instances and the
    /// instances of changed geometries, then refits the TLAS when only a few instances
    /// moved, or rebuilds it.
    pub fn commit(&mut self) -> Commit {
        let mut dirty = std::mem::take(&mut self.dirty_instances);
        if !self.dirty_geometries.is_empty() {
            let mut changed = vec![false; self.geometries.len()];
            for &g in &self.dirty_geometries {
                if let Some(c) = changed.get_mut(g as usize) {
                    *c = true;
                }
            }
            self.dirty_geometries.clear();
            for (id, inst) in self.instances.iter().enumerate() {
                if inst.is_some_and(|i| changed.get(i.geometry as usize) == Some(&true)) {
                    dirty.push(id as u32);
                }
            }
        }
        dirty.sort_unstable();
        dirty.dedup();
        let mut structural = std::mem::take(&mut self.rebuild);
        let mut moved = 0;
        let mut retags = Vec::new();
        for &id in &dirty {
            let new = self.instances[id as usize].map(|inst| {
                let blas = self
                    .geometries
                    .get(inst.geometry as usize)
                    .and_then(Option::clone)
                    .ok_or(Rejection::MissingGeometry)?;
                Placed::new(&inst, blas)
            });
            let slot = slot_mut(&mut self.placed, id);
            // Only the mask changed (a BLAS refitted in place keeps its `Arc`, so the
            // boxes are compared too): the TLAS stands, the hot record takes the mask.
            let retagged = match (&*slot, &new) {
                (Some(Ok(a)), Some(Ok(b))) => {
                    a.to_world == b.to_world
                        && Arc::ptr_eq(&a.blas, &b.blas)
                        && a.world_box.min == b.world_box.min
                        && a.world_box.max == b.world_box.max
                }
                _ => false,
            };
            let was_live = matches!(slot, Some(Ok(_)));
            let was_rejected = matches!(slot, Some(Err(_)));
            let live = matches!(new, Some(Ok(_)));
            self.rejected -= was_rejected as usize;
            self.rejected += matches!(new, Some(Err(_))) as usize;
            self.live -= was_live as usize;
            self.live += live as usize;
            *slot = new;
            if was_live != live {
                structural = true;
            } else if retagged {
                retags.push(id);
            } else if live {
                moved += 1;
            }
        }
        // Refitting keeps the tree of old positions; past a quarter of the instances
        // moved since the last build its boxes overlap enough that a build (fast for a
        // TLAS: about 12 ms for 100k instances) pays.
        let tlas = if structural || 4 * (self.refitted + moved) > self.live {
            self.build_tlas();
            TlasUpdate::Rebuilt
        } else if moved > 0 {
            self.refitted += moved;
            for &id in &dirty {
                self.refresh_hot(id);
            }
            let (placed, slot_of) = (&self.placed, &self.slot_of);
            let slots = (dirty.iter())
                .filter_map(|&id| slot_of.get(id as usize))
                .filter(|&&s| s != NO_PRIM)
                .map(|&s| s as usize);
            // Only the paths above the moved instances: refitting the whole TLAS read
            // every instance's box, ~1 ms for one moved instance among 10k.
            (self.tlas).refit_slots(&self.tlas_links, slots, |_, id| world_box(placed, id));
            TlasUpdate::Refitted
        } else {
            TlasUpdate::Unchanged
        };
        if tlas != TlasUpdate::Rebuilt {
            for id in retags {
                self.refresh_hot(id);
            }
        }
        Commit {
            tlas,
            instances_updated: dirty.len(),
            live: self.live,
            rejected: self.rejected,
        }
    }

    /// Copies instance `id`'s committed state into its TLAS slot's hot record.
    fn refresh_hot(&mut self, id: u32) {
        let slot = self.slot_of.get(id as usize).copied().unwrap_or(NO_PRIM);
        if let (Some(Some(Ok(p))), Some(h)) = (
            self.placed.get(id as usize),
            self.hot.get_mut(slot as usize),
        ) {
            *h = Hot::new(id, p);
        }
    }

    fn build_tlas(&mut self) {
        let mut boxes = Vec::with_capacity(self.live);
        let mut ids = Vec::with_capacity(self.live);
        for (id, p) in self.placed.iter().enumerate() {
            if let Some(Ok(p)) = p {
                boxes.push(p.world_box);
                ids.push(id as u32);
            }
        }
        // Leaves of one instance: entering an instance (its ray transform and BLAS root)
        // costs more than a node test, so the TLAS's boxes should cull each one (against
        // leaves of 4: −29% instructions, frames of the edit bench's 10k instances ~15%
        // faster once `intersect_stream` hides the extra level's latency).
        self.tlas = Bvh::build(&boxes, &ids, self.quality, 1);
        let placed = &self.placed;
        self.tlas.refit(|_, id| world_box(placed, id));
        self.tlas_links = self.tlas.links();
        self.slot_of = vec![NO_PRIM; self.placed.len()];
        self.hot = (self.tlas.order.iter().enumerate())
            .map(|(slot, &id)| match self.placed.get(id as usize) {
                Some(Some(Ok(p))) => {
                    self.slot_of[id as usize] = slot as u32;
                    Hot::new(id, p)
                }
                _ => Hot::default(),
            })
            .collect();
        self.refitted = 0;
    }

    /// The instance at TLAS slot `slot` and its BLAS, if rays of `mask` see it: its
    /// [`Instance::mask`] shares a bit with the ray's types, or, for a ray from a
    /// [source group](super::instance::source_bits) its overrides name, that group's mask does.
    #[inline(always)]
    pub(super) fn visible(&self, slot: u32, mask: u32) -> Option<(&Hot, &Blas)> {
        let h = self.hot.get(slot as usize)?;
        let blas = h.blas.as_deref()?;
        let seen = match mask >> 16 {
            0 => h.mask,
            g => self.override_mask(h.id, g).unwrap_or(h.mask),
        };
        (seen & mask & RAY_TYPES != 0).then_some((h, blas))
    }

    #[cold]
    fn override_mask(&self, id: u32, group: u32) -> Option<u32> {
        let row = self.overrides.get(&id)?;
        row.get(group as usize - 1).copied()
    }

    /// Inter-object visibility (nsi-spec §F.6): for instance id `i` with an entry, the
    /// mask rays of source group `g` (1, 2, …; see [`source_bits`](super::instance::source_bits)) see it with is
    /// `entry[g - 1]`, instead of its [`Instance::mask`]. Replaces the previous overrides.
    pub fn set_overrides(&mut self, overrides: std::collections::HashMap<u32, Box<[u32]>>) {
        self.overrides = overrides;
    }

    /// Where instance `id`'s placement is, and its size, for a prefetch.
    pub(super) fn placement(&self, id: u32) -> (*const u8, usize) {
        match self.placed.get(id as usize) {
            Some(p) => (
                (p as *const Option<Result<Placed, Rejection>>).cast(),
                size_of_val(p),
            ),
            None => (std::ptr::null(), 0),
        }
    }

    pub(super) fn live(&self, id: u32) -> Option<&Placed> {
        match self.placed.get(id as usize) {
            Some(Some(Ok(p))) => Some(p),
            _ => None,
        }
    }

    /// The closest hit of `ray`; [`RayHit::surface`] has the surface there.
    pub fn intersect(&self, ray: &Ray) -> Option<RayHit<'_>> {
        self.intersect_masked(ray, ALL_RAYS)
    }

    /// The closest hit of `ray` among the instances whose [`Instance::mask`] shares a bit
    /// with `mask` (visibility by ray type). The mask sits with the instance's transform,
    /// so the test costs no memory access of its own.
    pub fn intersect_masked(&self, ray: &Ray, mask: u32) -> Option<RayHit<'_>> {
        struct Query<'a, 'r>(&'a Scene, &'r Ray, u32);
        impl<'a> Dispatched<Option<RayHit<'a>>> for Query<'a, '_> {
            #[inline(always)]
            fn call<K: Kernel>(self, k: K) -> Option<RayHit<'a>> {
                self.0.closest_with(k, self.1, self.2)
            }
        }
        dispatch(Query(self, ray, mask))
    }

    /// [`Scene::intersect_masked`] with the box test `k`.
    #[inline(always)]
    pub(crate) fn closest_with(&self, k: impl Kernel, ray: &Ray, mask: u32) -> Option<RayHit<'_>> {
        let world = world_ray(ray)?;
        let mut tmax = world.tmax;
        let mut v = Nearest {
            kernel: k,
            scene: self,
            ray,
            mask,
            rays: LocalRays::new(world),
            best: None,
        };
        self.tlas.closest(k, &world.boxes, &mut tmax, &mut v);
        let (id, slot, h) = v.best?;
        Some(RayHit::new(id, self.live(id)?, slot, h))
    }

    /// Whether anything blocks `ray` between `tmin` and `tmax` (shadow rays).
    pub fn occluded(&self, ray: &Ray) -> bool {
        self.occluded_masked(ray, ALL_RAYS)
    }

    /// Whether an instance whose mask shares a bit with `mask` blocks `ray`.
    pub fn occluded_masked(&self, ray: &Ray, mask: u32) -> bool {
        struct Query<'a>(&'a Scene, &'a Ray, u32);
        impl Dispatched<bool> for Query<'_> {
            #[inline(always)]
            fn call<K: Kernel>(self, k: K) -> bool {
                self.0.any_with(k, self.1, self.2)
            }
        }
        dispatch(Query(self, ray, mask))
    }

    /// [`Scene::occluded_masked`] with the box test `k`.
    #[inline(always)]
    pub(crate) fn any_with(&self, k: impl Kernel, ray: &Ray, mask: u32) -> bool {
        let Some(world) = world_ray(ray) else {
            return false;
        };
        let mut v = Blocked {
            kernel: k,
            scene: self,
            ray,
            mask,
            rays: LocalRays::new(world),
        };
        self.tlas.any(k, &world.boxes, world.tmax, &mut v)
    }

    /// Every hit of `ray`, testing every triangle of every instance without the BVHs:
    /// the reference the tests hold traversal to, and a debugging aid. Slow.
    pub fn all_hits(&self, ray: &Ray) -> Vec<Hit> {
        let mut out = Vec::new();
        let Some(WorldRay { tmin, tmax, .. }) = world_ray(ray) else {
            return out;
        };
        for id in 0..self.placed.len() as u32 {
            let Some(p) = self.live(id) else { continue };
            let Some(local) = p.local_ray(ray, tmin) else {
                continue;
            };
            for (first, h) in p.blas.all_hits(&local, tmax) {
                let mut m = h.mask;
                while m != 0 {
                    let l = m.trailing_zeros();
                    m &= m - 1;
                    out.push(RayHit::new(id, p, first + l, h.lane(l as usize)).surface());
                }
            }
        }
        out
    }
}

/// Closest-hit TLAS leaf: each instance's BLAS, in its object space.
struct Nearest<'a, K> {
    kernel: K,
    scene: &'a Scene,
    ray: &'a Ray,
    mask: u32,
    rays: LocalRays,
    best: Option<(u32, u32, TriHit)>,
}

impl<K: Kernel> Closest for Nearest<'_, K> {
    #[inline(always)]
    fn visit(&mut self, first: u32, count: u32, tmax: &mut f32) {
        for slot in first..first + count {
            let Some((h, blas)) = self.scene.visible(slot, self.mask) else {
                continue;
            };
            // The identity's ray by parts and a reference to a transformed one measured
            // fewest instructions (callgrind: the single mesh, and 10k instances).
            let found = if h.identity {
                let (boxes, tri, tmin) = self.rays.identity_parts();
                blas.intersect_parts(self.kernel, boxes, &tri, tmin, tmax)
            } else {
                let Some(local) = h.transformed_ray(&mut self.rays, self.ray) else {
                    continue;
                };
                blas.intersect(self.kernel, local, tmax)
            };
            if let Some((s, hit)) = found {
                self.best = Some((h.id, s, hit));
            }
        }
    }
}

struct Blocked<'a, K> {
    kernel: K,
    scene: &'a Scene,
    ray: &'a Ray,
    mask: u32,
    rays: LocalRays,
}

impl<K: Kernel> Any for Blocked<'_, K> {
    #[inline(always)]
    fn visit(&mut self, first: u32, count: u32, tmax: f32) -> bool {
        (first..first + count).any(|slot| {
            self.scene
                .visible(slot, self.mask)
                .is_some_and(|(h, blas)| {
                    h.local_ray(&mut self.rays, self.ray)
                        .is_some_and(|local| blas.occluded(self.kernel, local, tmax))
                })
        })
    }
}

fn world_box(placed: &[Option<Result<Placed, Rejection>>], id: u32) -> Aabb {
    match placed.get(id as usize) {
        Some(Some(Ok(p))) => p.world_box,
        _ => empty_box(),
    }
}

/// The ray in f32 world space for the TLAS.
#[inline]
pub(super) fn world_ray(ray: &Ray) -> Option<WorldRay> {
    let (org, dir) = (flush(ray.origin.as_vec3a()), flush(ray.dir.as_vec3a()));
    let (tmin, tmax) = (ray.tmin as f32, ray.tmax as f32);
    // A non-finite f64 coordinate stays non-finite in f32, so `usable` rejects it too.
    if !(usable(org, dir, tmin) && tmax > tmin) {
        return None;
    }
    let margin = (org.abs().max_element() * 0.5 * TLAS_MARGIN).max(f32::MIN_POSITIVE);
    Some(WorldRay {
        org,
        dir,
        boxes: BoxRay::with_margin(org, dir, tmin, margin),
        tmin,
        tmax,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::accel::kernel::Halves;
    use glam::{DMat4, DVec3};

    /// The portable kernel traces exactly what the dispatched one (AVX here, where the
    /// CPU has it) does, through both levels: the brute-force property tests of
    /// `tests/accel.rs` run on the dispatched kernel, and this carries them over.
    #[test]
    fn the_portable_kernel_traces_what_the_dispatched_one_does() {
        let mut s = 0x9E37_79B9_7F4A_7C15u64;
        let mut rnd = move || {
            s ^= s << 13;
            s ^= s >> 7;
            s ^= s << 17;
            (s >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
        };
        let mut scene = Scene::new(BuildQuality::Fast);
        for g in 0..3 {
            let positions: Vec<f32> = (0..600).map(|_| rnd() as f32).collect();
            let tris: Vec<[u32; 3]> = (0..200).map(|i| [3 * i, 3 * i + 1, 3 * i + 2]).collect();
            let blas = Blas::build(&positions, &tris, BuildQuality::High);
            scene.set_geometry(g, Some(Arc::new(blas)));
        }
        for id in 0..40u32 {
            let transform = if id % 4 == 0 {
                DMat4::IDENTITY
            } else {
                DMat4::from_scale_rotation_translation(
                    DVec3::splat(0.5 + rnd().abs()),
                    glam::DQuat::from_rotation_y(rnd() * 3.0),
                    DVec3::new(rnd(), rnd(), rnd()) * 4.0,
                )
            };
            let inst = Instance {
                geometry: id % 3,
                transform,
                mask: 1 << (id % 2),
            };
            scene.set_instance(id, Some(inst));
        }
        scene.commit();
        let (mut hits, mut blocked) = (0, 0);
        let mut batches: [Vec<(Ray, Option<Hit>)>; 3] = Default::default();
        for i in 0..4000 {
            let origin = DVec3::new(rnd(), rnd(), rnd()) * 8.0;
            let dir = DVec3::new(rnd(), rnd(), rnd());
            let mut ray = Ray::new(origin, dir);
            ray.tmax = if i % 3 == 0 {
                f64::INFINITY
            } else {
                rnd().abs() * 10.0
            };
            let mask = [ALL_RAYS, 1, 2][i % 3];
            let want = scene.intersect_masked(&ray, mask).map(|h| h.surface());
            let got = scene.closest_with(Halves, &ray, mask).map(|h| h.surface());
            assert_eq!(got, want, "ray {i}");
            let occluded = scene.occluded_masked(&ray, mask);
            assert_eq!(scene.any_with(Halves, &ray, mask), occluded, "ray {i}");
            hits += want.is_some() as usize;
            blocked += occluded as usize;
            batches[i % 3].push((ray, want));
        }
        // The interleaved traversal, with either kernel, finds the same hits.
        for (batch, mask) in batches.iter().zip([ALL_RAYS, 1, 2]) {
            let rays: Vec<Ray> = batch.iter().map(|b| b.0).collect();
            let mut out = vec![None; rays.len()];
            scene.intersect_stream(&rays, mask, &mut out);
            let mut portable = vec![None; rays.len()];
            scene.stream_with(Halves, &rays, mask, &mut portable);
            for (i, ((_, want), (got, port))) in
                batch.iter().zip(out.iter().zip(&portable)).enumerate()
            {
                assert_eq!(&got.map(|h| h.surface()), want, "ray {i} of mask {mask}");
                assert_eq!(&port.map(|h| h.surface()), want, "ray {i} of mask {mask}");
            }
        }
        // The rays are worth comparing: many hit, many miss.
        assert!(
            (400..3600).contains(&hits) && (400..3600).contains(&blocked),
            "{hits} {blocked}"
        );
    }
}

#[cfg(test)]
mod override_tests {
    use super::*;
    use crate::accel::source_bits;
    use glam::{DMat4, DVec3};

    /// Two quads on the ray's line: the nearer one hidden from camera rays, except for
    /// rays of source group 1; rays of group 2 (no entry) and of no group see its own
    /// mask. The closest, any-hit and stream queries agree.
    #[test]
    fn a_source_group_sees_an_instance_by_its_override() {
        let quad = Blas::build(
            &[
                -1.0, -1.0, 0.0, 1.0, -1.0, 0.0, 1.0, 1.0, 0.0, -1.0, 1.0, 0.0,
            ],
            &[[0, 1, 2], [0, 2, 3]],
            BuildQuality::Fast,
        );
        let mut scene = Scene::new(BuildQuality::Fast);
        scene.set_geometry(0, Some(Arc::new(quad)));
        for (id, z, mask) in [(0, -2.0, 0), (1, -5.0, ALL_RAYS)] {
            let transform = DMat4::from_translation(DVec3::new(0.0, 0.0, z));
            let inst = Instance {
                geometry: 0,
                transform,
                mask,
            };
            scene.set_instance(id, Some(inst));
        }
        scene.commit();
        scene.set_overrides([(0u32, vec![ALL_RAYS].into_boxed_slice())].into());
        let ray = Ray::new(DVec3::ZERO, -DVec3::Z);
        let cam = 1;
        let hit = |mask: u32| scene.intersect_masked(&ray, mask).map(|h| h.instance);
        assert_eq!(hit(cam), Some(1), "no group: the hidden quad stays hidden");
        assert_eq!(hit(cam | source_bits(1)), Some(0), "group 1 sees it");
        assert_eq!(
            hit(cam | source_bits(2)),
            Some(1),
            "group 2 has no override"
        );
        assert_eq!(hit(ALL_RAYS), Some(1), "ALL_RAYS names no group");
        // The shadow query and the stream see the same.
        let mut short = ray;
        short.tmax = 3.0;
        assert!(!scene.occluded_masked(&short, cam));
        assert!(scene.occluded_masked(&short, cam | source_bits(1)));
        let mut out = vec![None; 1];
        scene.intersect_stream(&[ray], cam | source_bits(1), &mut out);
        assert_eq!(out[0].map(|h| h.instance), Some(0));
    }
}
