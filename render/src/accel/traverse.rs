//! Ray traversal of a [`Bvh4`]: closest hit (children front to back) and any hit.
//!
//! The slab test is conservative: far distances are scaled by `1 + 2γ₃` (Ize, "Robust BVH
//! Ray Traversal", JCGT 2013), so rounding never culls a box the ray touches, and a
//! triangle test that is watertight stays watertight through the tree. A zero direction
//! component gives an infinite inverse; the only NaN (`0 · ∞`) then comes from a ray lying
//! exactly in the plane of a box face, and since every leaf box is padded one ulp beyond
//! its primitives (`bvh::pad`), no primitive touches such a plane: hit or miss, that box
//! holds nothing the ray can hit.
//!
//! Children hit are ordered by entry distance with a branch-free sorting network over
//! 64-bit keys (distance bits above, child reference below), which measured faster than
//! branchy insertion: the hit masks are too irregular to predict.

use super::bvh::{Bvh4, LEAF, Node4, leaf_range};
use glam::{Vec3A, Vec4};
use std::mem::MaybeUninit;

const GAMMA3: f32 = 3.0 * (f32::EPSILON / 2.0) / (1.0 - 3.0 * (f32::EPSILON / 2.0));
const ROBUST: f32 = 1.0 + 2.0 * GAMMA3;
/// Boxes are culled against the closest hit so far only beyond this factor of its
/// distance: the triangle test's `t` has errors of its own (large for grazing triangles),
/// so a hit can come out slightly nearer than the entry of the box that holds it, and a
/// box entered just past the current hit may still hold a nearer one. The triangle test
/// itself keeps the exact bound, so the result is the true closest hit.
const CULL: f32 = 1.0 + 1.0 / 4096.0;

/// Stack entries kept inline; deeper trees traverse with a heap stack.
const INLINE_STACK: usize = 64;

/// A ray prepared for box tests against 4 lanes at once.
#[derive(Clone, Copy, Debug)]
pub(crate) struct BoxRay {
    /// Origin for the near planes and for the far planes: equal, or moved apart by a
    /// margin that widens every box (`with_margin`).
    org_near: [Vec4; 3],
    org_far: [Vec4; 3],
    inv: [Vec4; 3],
    /// Per axis, whether the direction is negative: then the maxima are the near planes.
    neg: [bool; 3],
    tmin: Vec4,
}

impl BoxRay {
    /// As if every box were `margin` larger on every side: for a ray whose origin was
    /// rounded, so the test stays conservative for the ray before rounding.
    #[inline]
    pub(crate) fn with_margin(org: Vec3A, dir: Vec3A, tmin: f32, margin: f32) -> BoxRay {
        BoxRay::with_inverse(org, Vec3A::ONE / dir, tmin, margin)
    }

    /// [`BoxRay::with_margin`] of the same direction from another origin (no division).
    #[inline(always)]
    pub(crate) fn moved(&self, org: Vec3A, margin: f32) -> BoxRay {
        let inv = Vec3A::new(self.inv[0].x, self.inv[1].x, self.inv[2].x);
        BoxRay::with_inverse(org, inv, self.tmin.x, margin)
    }

    #[inline(always)]
    fn with_inverse(org: Vec3A, inv: Vec3A, tmin: f32, margin: f32) -> BoxRay {
        // The sign of the inverse, not of the direction: 1/−0 = −∞ selects like a
        // negative direction, consistently.
        let m = Vec3A::splat(margin).copysign(inv);
        let (near, far) = (org + m, org - m);
        BoxRay {
            org_near: [near.x, near.y, near.z].map(Vec4::splat),
            org_far: [far.x, far.y, far.z].map(Vec4::splat),
            inv: [inv.x, inv.y, inv.z].map(Vec4::splat),
            neg: [inv.x, inv.y, inv.z].map(f32::is_sign_negative),
            tmin: Vec4::splat(tmin),
        }
    }

    /// Entry distances of the four lanes and the mask of lanes entered before `tmax`
    /// (give or take `CULL`).
    #[inline(always)]
    fn hit4(&self, n: &Node4, tmax: f32) -> (Vec4, u32) {
        let near = |a: usize| n.b[a][self.neg[a] as usize];
        let far = |a: usize| n.b[a][!self.neg[a] as usize];
        let tnx = (near(0) - self.org_near[0]) * self.inv[0];
        let tny = (near(1) - self.org_near[1]) * self.inv[1];
        let tnz = (near(2) - self.org_near[2]) * self.inv[2];
        let tfx = (far(0) - self.org_far[0]) * self.inv[0];
        let tfy = (far(1) - self.org_far[1]) * self.inv[1];
        let tfz = (far(2) - self.org_far[2]) * self.inv[2];
        let tn = tnx.max(tny).max(tnz).max(self.tmin);
        let tf = (tfx.min(tfy).min(tfz) * ROBUST).min(Vec4::splat(tmax * CULL));
        (tn, tn.cmple(tf).bitmask())
    }
}

/// What a closest-hit traversal does at a leaf: test its primitives, lower `tmax` to
/// the closest hit so far. Implementations mark `visit` `#[inline(always)]`: a call in
/// the loop spills every ray register (closures did not inline there).
pub(crate) trait Closest {
    fn visit(&mut self, first: u32, count: u32, tmax: &mut f32);
}

/// What an any-hit traversal does at a leaf: true when a primitive blocks the ray.
pub(crate) trait Any {
    fn visit(&mut self, first: u32, count: u32, tmax: f32) -> bool;
}

/// Maps an f32 to bits that sort like it (negative numbers too).
#[inline(always)]
fn order_bits(t: f32) -> u32 {
    let b = t.to_bits();
    if b & 0x8000_0000 != 0 {
        !b
    } else {
        b | 0x8000_0000
    }
}

#[inline(always)]
fn sort2(a: &mut u64, b: &mut u64) {
    let (lo, hi) = ((*a).min(*b), (*a).max(*b));
    *a = lo;
    *b = hi;
}

impl Bvh4 {
    /// Visits the leaves the ray reaches, nearest box first, skipping boxes beyond
    /// `tmax`.
    #[inline(always)]
    pub(crate) fn closest(&self, ray: &BoxRay, tmax: &mut f32, leaf: &mut impl Closest) {
        if self.nodes.is_empty() {
            return;
        }
        // Left uninitialised (zeroing it was 2% of a primary ray): only entries below
        // the stack pointer are read, and each was written when pushed.
        if self.stack_size <= INLINE_STACK {
            self.closest_with(&mut [MaybeUninit::uninit(); INLINE_STACK], ray, tmax, leaf);
        } else {
            let mut stack = vec![MaybeUninit::uninit(); self.stack_size];
            self.closest_with(&mut stack, ray, tmax, leaf);
        }
    }

    #[inline(always)]
    fn closest_with(
        &self,
        stack: &mut [MaybeUninit<u64>],
        ray: &BoxRay,
        tmax: &mut f32,
        leaf: &mut impl Closest,
    ) {
        let (mut sp, mut cur) = (0, 0);
        while self.step(stack, &mut sp, &mut cur, ray, tmax, leaf) {}
    }

    /// One step of a closest-hit traversal: the node or leaf `cur`, then the next one to
    /// visit into `cur`. False once nothing is left. A traversal starts at `cur = 0`
    /// with an empty stack (`sp = 0`) of `stack_size` entries.
    #[inline(always)]
    fn step(
        &self,
        stack: &mut [MaybeUninit<u64>],
        sp: &mut usize,
        cur: &mut u32,
        ray: &BoxRay,
        tmax: &mut f32,
        leaf: &mut impl Closest,
    ) -> bool {
        if *cur & LEAF != 0 {
            let (first, count) = leaf_range(*cur);
            leaf.visit(first, count, tmax);
        } else if let Some(node) = self.nodes.get(*cur as usize) {
            let (tn, mask) = ray.hit4(node, *tmax);
            if mask != 0 {
                let tn = tn.to_array();
                let key =
                    |lane: usize| (order_bits(tn[lane]) as u64) << 32 | node.child[lane] as u64;
                let l0 = mask.trailing_zeros() as usize;
                let rest = mask & (mask - 1);
                if rest == 0 {
                    *cur = node.child[l0];
                    return true;
                }
                let l1 = rest.trailing_zeros() as usize;
                if rest & (rest - 1) == 0 {
                    // Two children, the usual case: one comparison, predicted.
                    let (near, far) = if tn[l0] <= tn[l1] { (l0, l1) } else { (l1, l0) };
                    if let Some(slot) = stack.get_mut(*sp) {
                        *slot = MaybeUninit::new(key(far));
                        *sp += 1;
                    }
                    *cur = node.child[near];
                    return true;
                }
                let mut k = [u64::MAX; 4];
                for (lane, k) in k.iter_mut().enumerate() {
                    if mask & (1 << lane) != 0 {
                        *k = key(lane);
                    }
                }
                let [mut a, mut b, mut c, mut d] = k;
                sort2(&mut a, &mut b);
                sort2(&mut c, &mut d);
                sort2(&mut a, &mut c);
                sort2(&mut b, &mut d);
                sort2(&mut b, &mut c);
                let n = mask.count_ones() as usize;
                // Farther children wait on the stack, farthest deepest.
                for &e in [d, c, b][4 - n..].iter() {
                    if let Some(slot) = stack.get_mut(*sp) {
                        *slot = MaybeUninit::new(e);
                        *sp += 1;
                    }
                }
                *cur = a as u32;
                return true;
            }
        }
        let cull = order_bits(*tmax * CULL);
        while *sp > 0 {
            *sp -= 1;
            // SAFETY: entries below the stack pointer were written by their push (`sp`
            // only grows by one after a write to the slot it then covers).
            let e = unsafe { stack[*sp].assume_init() };
            if (e >> 32) as u32 <= cull {
                *cur = e as u32;
                return true;
            }
        }
        false
    }

    /// Visits the leaves the ray reaches before `tmax` in no particular order until one
    /// holds an occluder.
    #[inline(always)]
    pub(crate) fn any(&self, ray: &BoxRay, tmax: f32, leaf: &mut impl Any) -> bool {
        if self.nodes.is_empty() {
            return false;
        }
        if self.stack_size < INLINE_STACK {
            self.any_with(&mut [MaybeUninit::uninit(); INLINE_STACK], ray, tmax, leaf)
        } else {
            let mut stack = vec![MaybeUninit::uninit(); self.stack_size + 1];
            self.any_with(&mut stack, ray, tmax, leaf)
        }
    }

    #[inline(always)]
    fn any_with(
        &self,
        stack: &mut [MaybeUninit<u32>],
        ray: &BoxRay,
        tmax: f32,
        leaf: &mut impl Any,
    ) -> bool {
        let Some(root) = stack.first_mut() else {
            return false;
        };
        *root = MaybeUninit::new(0);
        let mut sp = 1usize;
        while sp > 0 {
            sp -= 1;
            // SAFETY: entries below the stack pointer were written by their push.
            let cur = unsafe { stack[sp].assume_init() };
            if cur & LEAF != 0 {
                let (first, count) = leaf_range(cur);
                if leaf.visit(first, count, tmax) {
                    return true;
                }
                continue;
            }
            let Some(node) = self.nodes.get(cur as usize) else {
                continue;
            };
            let (_, mut mask) = ray.hit4(node, tmax);
            while mask != 0 {
                let lane = mask.trailing_zeros() as usize;
                mask &= mask - 1;
                if let Some(slot) = stack.get_mut(sp) {
                    *slot = MaybeUninit::new(node.child[lane]);
                    sp += 1;
                }
            }
        }
        false
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::accel::bvh::tests::chain;

    struct Count(Vec<u32>);

    impl Closest for Count {
        fn visit(&mut self, first: u32, _: u32, _: &mut f32) {
            self.0.push(first);
        }
    }

    impl Any for Count {
        fn visit(&mut self, first: u32, _: u32, _: f32) -> bool {
            self.0.push(first);
            false
        }
    }

    #[test]
    fn every_stack_size_reaches_every_leaf() {
        // Chains of nested nodes, each with one leaf: deep enough for every stack tier,
        // the last on the heap.
        for depth in [1, 2, 10, 21, 40] {
            let bvh = chain(depth);
            let ray = BoxRay::with_margin(Vec3A::new(0.5, 0.5, -10.0), Vec3A::Z, 0.0, 0.0);
            let mut c = Count(Vec::new());
            let mut tmax = f32::INFINITY;
            bvh.closest(&ray, &mut tmax, &mut c);
            c.0.sort_unstable();
            assert_eq!(
                c.0,
                (0..depth as u32).map(|i| i * 4).collect::<Vec<_>>(),
                "{depth}"
            );
            let mut a = Count(Vec::new());
            assert!(!bvh.any(&ray, f32::INFINITY, &mut a));
            assert_eq!(a.0.len(), depth);
            // A ray beside the boxes reaches nothing.
            let miss = BoxRay::with_margin(Vec3A::new(5.0, 0.5, -10.0), Vec3A::Z, 0.0, 0.0);
            let mut m = Count(Vec::new());
            let mut tmax = f32::INFINITY;
            bvh.closest(&miss, &mut tmax, &mut m);
            assert!(m.0.is_empty());
        }
    }
}
