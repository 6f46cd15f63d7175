//! Ray traversal of a [`Bvh`]: closest hit (children front to back) and any hit.
//!
//! The slab test is conservative: far distances are scaled by `1 + 2γ₃` (Ize, "Robust BVH
//! Ray Traversal", JCGT 2013), so rounding never culls a box the ray touches, and a
//! triangle test that is watertight stays watertight through the tree. A zero direction
//! component gives an infinite inverse; the only NaN (`0 · ∞`) then comes from a ray lying
//! exactly in the plane of a box face, and since every leaf box is padded one ulp beyond
//! its primitives (`bvh::pad`), no primitive touches such a plane: hit or miss, that box
//! holds nothing the ray can hit.
//!
//! Children hit are ordered by entry distance over 64-bit keys (distance bits above, child
//! reference below).
//! The box test itself is the [`Kernel`] the query was dispatched with (AVX or two
//! 4-lane halves).

use super::bvh::{Bvh, LEAF, Lanes, Node, WIDTH};
use super::kernel::Kernel;
use glam::Vec3A;
use std::mem::MaybeUninit;

const GAMMA3: f32 = 3.0 * (f32::EPSILON / 2.0) / (1.0 - 3.0 * (f32::EPSILON / 2.0));
pub(super) const ROBUST: f32 = 1.0 + 2.0 * GAMMA3;
/// Boxes are culled against the closest hit so far only beyond this factor of its
/// distance: the triangle test's `t` has errors of its own (large for grazing triangles),
/// so a hit can come out slightly nearer than the entry of the box that holds it, and a
/// box entered just past the current hit may still hold a nearer one. The triangle test
/// itself keeps the exact bound, so the result is the true closest hit.
pub(super) const CULL: f32 = 1.0 + 1.0 / 4096.0;

/// Stack entries kept inline (left uninitialised, so their number costs nothing); deeper
/// trees traverse with a heap stack.
const INLINE_STACK: usize = 256;

/// A ray prepared for box tests against all lanes of a node at once.
#[derive(Clone, Copy, Debug)]
pub(crate) struct BoxRay {
    /// Origin for the near planes and for the far planes: equal, or moved apart by a
    /// margin that widens every box (`with_margin`).
    pub(super) org_near: [Lanes; 3],
    pub(super) org_far: [Lanes; 3],
    pub(super) inv: [Lanes; 3],
    /// Per axis, whether the direction is negative: then the maxima are the near planes.
    neg: [bool; 3],
    pub(super) tmin: Lanes,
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
        let inv = Vec3A::new(self.inv[0].0[0], self.inv[1].0[0], self.inv[2].0[0]);
        BoxRay::with_inverse(org, inv, self.tmin.0[0], margin)
    }

    #[inline(always)]
    fn with_inverse(org: Vec3A, inv: Vec3A, tmin: f32, margin: f32) -> BoxRay {
        // The sign of the inverse, not of the direction: 1/−0 = −∞ selects like a
        // negative direction, consistently.
        let m = Vec3A::splat(margin).copysign(inv);
        let (near, far) = (org + m, org - m);
        BoxRay {
            org_near: [near.x, near.y, near.z].map(Lanes::splat),
            org_far: [far.x, far.y, far.z].map(Lanes::splat),
            inv: [inv.x, inv.y, inv.z].map(Lanes::splat),
            neg: [inv.x, inv.y, inv.z].map(f32::is_sign_negative),
            tmin: Lanes::splat(tmin),
        }
    }

    /// Per axis, the planes the ray enters a node's boxes through.
    #[inline(always)]
    pub(super) fn near_planes<'n>(&self, n: &'n Node) -> [&'n Lanes; 3] {
        let [x, y, z] = self.neg.map(usize::from);
        [&n.b[0][x], &n.b[1][y], &n.b[2][z]]
    }

    /// Per axis, the planes the ray leaves them through.
    #[inline(always)]
    pub(super) fn far_planes<'n>(&self, n: &'n Node) -> [&'n Lanes; 3] {
        let [x, y, z] = self.neg.map(|neg| usize::from(!neg));
        [&n.b[0][x], &n.b[1][y], &n.b[2][z]]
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

impl Bvh {
    /// Visits the leaves the ray reaches, nearest box first, skipping boxes beyond
    /// `tmax`.
    #[inline(always)]
    pub(crate) fn closest(
        &self,
        k: impl Kernel,
        ray: &BoxRay,
        tmax: &mut f32,
        leaf: &mut impl Closest,
    ) {
        if self.nodes.is_empty() {
            return;
        }
        // Left uninitialised (zeroing it was 2% of a primary ray): only entries below
        // the stack pointer are read, and each was written when pushed.
        if self.stack_size <= INLINE_STACK {
            self.closest_with(
                k,
                &mut [MaybeUninit::uninit(); INLINE_STACK],
                ray,
                tmax,
                leaf,
            );
        } else {
            let mut stack = vec![MaybeUninit::uninit(); self.stack_size];
            self.closest_with(k, &mut stack, ray, tmax, leaf);
        }
    }

    #[inline(always)]
    fn closest_with(
        &self,
        k: impl Kernel,
        stack: &mut [MaybeUninit<u64>],
        ray: &BoxRay,
        tmax: &mut f32,
        leaf: &mut impl Closest,
    ) {
        let (mut sp, mut cur) = (0, 0);
        while self.step(k, stack, &mut sp, &mut cur, ray, tmax, leaf) {}
    }

    /// One step of a closest-hit traversal: the node or leaf `cur`, then the next one to
    /// visit into `cur`. False once nothing is left. A traversal starts at `cur = 0`
    /// with an empty stack (`sp = 0`) of `stack_size` entries.
    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn step(
        &self,
        k: impl Kernel,
        stack: &mut [MaybeUninit<u64>],
        sp: &mut usize,
        cur: &mut u32,
        ray: &BoxRay,
        tmax: &mut f32,
        leaf: &mut impl Closest,
    ) -> bool {
        if *cur & LEAF != 0 {
            let (first, count) = self.leaf_range(*cur);
            leaf.visit(first, count, tmax);
        } else if self.descend(k, stack, sp, cur, ray, *tmax) {
            return true;
        }
        self.pop(stack, sp, cur, *tmax)
    }

    /// The node part of [`Bvh::step`]: tests the inner node `cur` and, when the ray
    /// enters children, pushes the farther ones and makes the nearest `cur` (true).
    #[inline(always)]
    pub(crate) fn descend(
        &self,
        k: impl Kernel,
        stack: &mut [MaybeUninit<u64>],
        sp: &mut usize,
        cur: &mut u32,
        ray: &BoxRay,
        tmax: f32,
    ) -> bool {
        if let Some(node) = self.nodes.get(*cur as usize) {
            let (tn, mask) = k.hit(ray, node, tmax);
            if mask != 0 {
                let tn = tn.0;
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
                // Three or more: sorted by insertion (few enough), the farther ones
                // pushed farthest deepest.
                let mut keys = [0u64; WIDTH];
                let mut n = 0;
                let mut m = mask;
                while m != 0 {
                    let lane = m.trailing_zeros() as usize;
                    m &= m - 1;
                    let e = key(lane);
                    let mut j = n;
                    while j > 0 && keys[j - 1] < e {
                        keys[j] = keys[j - 1];
                        j -= 1;
                    }
                    keys[j] = e;
                    n += 1;
                }
                for &e in &keys[..n - 1] {
                    if let Some(slot) = stack.get_mut(*sp) {
                        *slot = MaybeUninit::new(e);
                        *sp += 1;
                    }
                }
                *cur = keys[n - 1] as u32;
                return true;
            }
        }
        false
    }

    /// The rest of [`Bvh::step`]: the nearest stacked entry not beyond `tmax` (with the
    /// culling margin) into `cur`; false once none is left.
    #[inline(always)]
    pub(crate) fn pop(
        &self,
        stack: &[MaybeUninit<u64>],
        sp: &mut usize,
        cur: &mut u32,
        tmax: f32,
    ) -> bool {
        let cull = order_bits(tmax * CULL);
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
    pub(crate) fn any(&self, k: impl Kernel, ray: &BoxRay, tmax: f32, leaf: &mut impl Any) -> bool {
        if self.nodes.is_empty() {
            return false;
        }
        if self.stack_size < INLINE_STACK {
            self.any_with(
                k,
                &mut [MaybeUninit::uninit(); INLINE_STACK],
                ray,
                tmax,
                leaf,
            )
        } else {
            let mut stack = vec![MaybeUninit::uninit(); self.stack_size + 1];
            self.any_with(k, &mut stack, ray, tmax, leaf)
        }
    }

    #[inline(always)]
    fn any_with(
        &self,
        k: impl Kernel,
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
                let (first, count) = self.leaf_range(cur);
                if leaf.visit(first, count, tmax) {
                    return true;
                }
                continue;
            }
            let Some(node) = self.nodes.get(cur as usize) else {
                continue;
            };
            let (_, mut mask) = k.hit(ray, node, tmax);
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
    use crate::accel::kernel::Halves;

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
            bvh.closest(Halves, &ray, &mut tmax, &mut c);
            c.0.sort_unstable();
            assert_eq!(
                c.0,
                (0..depth as u32).map(|i| i * 4).collect::<Vec<_>>(),
                "{depth}"
            );
            let mut a = Count(Vec::new());
            assert!(!bvh.any(Halves, &ray, f32::INFINITY, &mut a));
            assert_eq!(a.0.len(), depth);
            // A ray beside the boxes reaches nothing.
            let miss = BoxRay::with_margin(Vec3A::new(5.0, 0.5, -10.0), Vec3A::Z, 0.0, 0.0);
            let mut m = Count(Vec::new());
            let mut tmax = f32::INFINITY;
            bvh.closest(Halves, &miss, &mut tmax, &mut m);
            assert!(m.0.is_empty());
        }
    }
}
