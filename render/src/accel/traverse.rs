//! Ray traversal of a [`Bvh4`]: closest hit (children front to back) and any hit.
//!
//! The slab test is conservative: far distances are scaled by `1 + 2γ₃` (Ize, "Robust BVH
//! Ray Traversal", JCGT 2013), so rounding never culls a box the ray touches, and a
//! triangle test that is watertight stays watertight through the tree. A zero direction
//! component gives an infinite inverse; the only NaN (`0 · ∞`) then comes from a ray lying
//! exactly in the plane of a box face, and since every leaf box is padded one ulp beyond
//! its primitives (`bvh::pad`), no primitive touches such a plane: hit or miss, that box
//! holds nothing the ray can hit.

use super::bvh::{Bvh4, Node4};
use glam::{Vec3A, Vec4};

const GAMMA3: f32 = 3.0 * (f32::EPSILON / 2.0) / (1.0 - 3.0 * (f32::EPSILON / 2.0));
const ROBUST: f32 = 1.0 + 2.0 * GAMMA3;
/// Boxes are culled against the closest hit so far only beyond this factor of its
/// distance: the triangle test's `t` has errors of its own (large for grazing triangles),
/// so a hit can come out slightly nearer than the entry of the box that holds it, and a
/// box entered just past the current hit may still hold a nearer one. The triangle test
/// itself keeps the exact bound, so the result is the true closest hit.
const CULL: f32 = 1.0 + 1.0 / 4096.0;

/// A ray prepared for box tests against 4 lanes at once.
#[derive(Clone, Copy, Debug)]
pub(crate) struct BoxRay {
    /// Origin for the near planes and for the far planes: equal, or moved apart by a
    /// margin that widens every box (`with_margin`).
    org_near: [Vec4; 3],
    org_far: [Vec4; 3],
    inv: [Vec4; 3],
    /// Index into `Node4::b` of the near and the far plane on each axis.
    near: [usize; 3],
    far: [usize; 3],
    tmin: Vec4,
}

impl BoxRay {
    /// As if every box were `margin` larger on every side: for a ray whose origin was
    /// rounded, so the test stays conservative for the ray before rounding.
    pub(crate) fn with_margin(org: Vec3A, dir: Vec3A, tmin: f32, margin: f32) -> BoxRay {
        let inv = Vec3A::ONE / dir;
        let mut r = BoxRay {
            org_near: [Vec4::ZERO; 3],
            org_far: [Vec4::ZERO; 3],
            inv: [Vec4::ZERO; 3],
            near: [0; 3],
            far: [0; 3],
            tmin: Vec4::splat(tmin),
        };
        for a in 0..3 {
            // The sign of the inverse, not of the direction: 1/−0 = −∞ selects like a
            // negative direction, consistently.
            let neg = inv[a].is_sign_negative();
            let m = if neg { -margin } else { margin };
            r.org_near[a] = Vec4::splat(org[a] + m);
            r.org_far[a] = Vec4::splat(org[a] - m);
            r.inv[a] = Vec4::splat(inv[a]);
            r.near[a] = 2 * a + neg as usize;
            r.far[a] = 2 * a + !neg as usize;
        }
        r
    }

    /// Entry distances of the four lanes and the mask of lanes entered before `tmax`
    /// (give or take `CULL`).
    #[inline(always)]
    fn hit4(&self, n: &Node4, tmax: f32) -> (Vec4, u32) {
        let tnx = (n.b[self.near[0]] - self.org_near[0]) * self.inv[0];
        let tny = (n.b[self.near[1]] - self.org_near[1]) * self.inv[1];
        let tnz = (n.b[self.near[2]] - self.org_near[2]) * self.inv[2];
        let tfx = (n.b[self.far[0]] - self.org_far[0]) * self.inv[0];
        let tfy = (n.b[self.far[1]] - self.org_far[1]) * self.inv[1];
        let tfz = (n.b[self.far[2]] - self.org_far[2]) * self.inv[2];
        let tn = tnx.max(tny).max(tnz).max(self.tmin);
        let tf = (tfx.min(tfy).min(tfz) * ROBUST).min(Vec4::splat(tmax * CULL));
        (tn, tn.cmple(tf).bitmask())
    }
}

#[derive(Clone, Copy, Default)]
struct Entry {
    child: u32,
    count: u32,
    t: f32,
}

/// Inline storage for the usual tree depths, the heap beyond.
#[allow(clippy::large_enum_variant)] // inline is the point: no allocation per ray
enum Stack {
    Inline([Entry; 96], usize),
    Heap(Vec<Entry>),
}

impl Stack {
    fn new(size: usize) -> Stack {
        if size <= 96 {
            Stack::Inline([Entry::default(); 96], 0)
        } else {
            Stack::Heap(Vec::with_capacity(size))
        }
    }

    #[inline(always)]
    fn push(&mut self, e: Entry) {
        match self {
            Stack::Inline(a, n) => {
                // `stack_size` bounds the depth, so this never overflows; checked anyway.
                if let Some(slot) = a.get_mut(*n) {
                    *slot = e;
                    *n += 1;
                }
            }
            Stack::Heap(v) => v.push(e),
        }
    }

    #[inline(always)]
    fn pop(&mut self) -> Option<Entry> {
        match self {
            Stack::Inline(a, n) => {
                if *n == 0 {
                    None
                } else {
                    *n -= 1;
                    Some(a[*n])
                }
            }
            Stack::Heap(v) => v.pop(),
        }
    }
}

impl Bvh4 {
    /// Visits the leaves the ray reaches, nearest box first, skipping boxes beyond
    /// `tmax`. `leaf(first_slot, count, tmax)` tests the leaf's primitives and lowers
    /// `tmax` to the closest hit so far.
    #[inline]
    pub(crate) fn closest(
        &self,
        ray: &BoxRay,
        tmax: &mut f32,
        mut leaf: impl FnMut(u32, u32, &mut f32),
    ) {
        if self.nodes.is_empty() {
            return;
        }
        let mut stack = Stack::new(self.stack_size);
        let mut cur = Entry::default();
        loop {
            if cur.count > 0 {
                leaf(cur.child, cur.count, tmax);
            } else if let Some(node) = self.nodes.get(cur.child as usize) {
                let (tn, mask) = ray.hit4(node, *tmax);
                if mask != 0 {
                    let tn = tn.to_array();
                    let mut hits = [Entry::default(); 4];
                    let mut k = 0;
                    let mut m = mask;
                    while m != 0 {
                        let lane = m.trailing_zeros() as usize;
                        m &= m - 1;
                        let e = Entry {
                            child: node.child[lane],
                            count: node.count[lane],
                            t: tn[lane],
                        };
                        // Insertion by distance, nearest first.
                        let mut j = k;
                        while j > 0 && hits[j - 1].t > e.t {
                            hits[j] = hits[j - 1];
                            j -= 1;
                        }
                        hits[j] = e;
                        k += 1;
                    }
                    for e in hits[1..k].iter().rev() {
                        stack.push(*e);
                    }
                    cur = hits[0];
                    continue;
                }
            }
            loop {
                match stack.pop() {
                    None => return,
                    Some(e) if e.t > *tmax * CULL => continue,
                    Some(e) => {
                        cur = e;
                        break;
                    }
                }
            }
        }
    }

    /// Visits the leaves the ray reaches before `tmax` in no particular order until
    /// `leaf(first_slot, count)` returns true (an occluder found).
    #[inline]
    pub(crate) fn any(
        &self,
        ray: &BoxRay,
        tmax: f32,
        mut leaf: impl FnMut(u32, u32) -> bool,
    ) -> bool {
        if self.nodes.is_empty() {
            return false;
        }
        let mut stack = Stack::new(self.stack_size);
        stack.push(Entry::default());
        while let Some(cur) = stack.pop() {
            if cur.count > 0 {
                if leaf(cur.child, cur.count) {
                    return true;
                }
                continue;
            }
            let Some(node) = self.nodes.get(cur.child as usize) else {
                continue;
            };
            let (_, mut mask) = ray.hit4(node, tmax);
            while mask != 0 {
                let lane = mask.trailing_zeros() as usize;
                mask &= mask - 1;
                stack.push(Entry {
                    child: node.child[lane],
                    count: node.count[lane],
                    t: 0.0,
                });
            }
        }
        false
    }
}
