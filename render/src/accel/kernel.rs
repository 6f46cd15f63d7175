//! The box test of one node, compiled twice: with AVX (one 8-lane register per plane) for
//! CPUs that have it, chosen at run time, and with 4-lane halves for the rest (SSE2 on
//! x86-64, NEON or scalar elsewhere through glam). Both do the same IEEE operations lane
//! by lane, so they return the same bits.
//!
//! The kernel is a type parameter of the whole traversal: a query entered through
//! [`dispatch`] runs its TLAS and BLAS loops inside one `#[target_feature]` function, so
//! every box test inlines with the wider instructions (a call per node, or a switch on
//! the CPU inside the loop, would cost more than AVX saves).

use super::bvh::{Lanes, Node, WIDTH};
use super::traverse::BoxRay;

/// A box test: entry distances of the node's lanes and the mask of lanes the ray enters
/// before `tmax` (see `BoxRay::test`).
pub(crate) trait Kernel: Copy {
    fn hit(self, ray: &BoxRay, node: &Node, tmax: f32) -> (Lanes, u32);
}

/// Runs `f` with the best kernel this CPU supports.
#[inline(always)]
pub(crate) fn dispatch<R>(f: impl Dispatched<R>) -> R {
    #[cfg(target_arch = "x86_64")]
    if let Some(avx) = Avx::detect() {
        // SAFETY: `detect` found AVX on this CPU.
        return unsafe { avx.run(f) };
    }
    f.call(Halves)
}

/// A query generic over its kernel (a closure cannot be: it would fix one).
pub(crate) trait Dispatched<R> {
    fn call<K: Kernel>(self, k: K) -> R;
}

/// Two 4-lane halves, on every CPU.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Halves;

impl Kernel for Halves {
    #[inline(always)]
    fn hit(self, ray: &BoxRay, node: &Node, tmax: f32) -> (Lanes, u32) {
        use glam::Vec4;
        const _: () = assert!(WIDTH == 8);
        let mut tn = Lanes::splat(0.0);
        let mut mask = 0;
        for half in 0..2 {
            let v = |l: &Lanes| Vec4::from_slice(&l.0[4 * half..4 * half + 4]);
            let [near, far] = [ray.near_planes(node), ray.far_planes(node)];
            let (on, of, inv) = (&ray.org_near, &ray.org_far, &ray.inv);
            let tnx = (v(near[0]) - v(&on[0])) * v(&inv[0]);
            let tny = (v(near[1]) - v(&on[1])) * v(&inv[1]);
            let tnz = (v(near[2]) - v(&on[2])) * v(&inv[2]);
            let tfx = (v(far[0]) - v(&of[0])) * v(&inv[0]);
            let tfy = (v(far[1]) - v(&of[1])) * v(&inv[1]);
            let tfz = (v(far[2]) - v(&of[2])) * v(&inv[2]);
            let t = tnx.max(tny).max(tnz).max(v(&ray.tmin));
            let f = (tfx.min(tfy).min(tfz) * super::traverse::ROBUST)
                .min(Vec4::splat(tmax * super::traverse::CULL));
            tn.0[4 * half..4 * half + 4].copy_from_slice(&t.to_array());
            mask |= t.cmple(f).bitmask() << (4 * half);
        }
        (tn, mask)
    }
}

/// One 8-lane AVX operation per line; a value exists only on a CPU with AVX.
#[cfg(target_arch = "x86_64")]
#[derive(Clone, Copy, Debug)]
pub(crate) struct Avx(());

#[cfg(target_arch = "x86_64")]
impl Avx {
    #[inline(always)]
    fn detect() -> Option<Avx> {
        std::is_x86_feature_detected!("avx").then_some(Avx(()))
    }

    #[target_feature(enable = "avx")]
    fn run<R>(self, f: impl Dispatched<R>) -> R {
        f.call(self)
    }
}

#[cfg(target_arch = "x86_64")]
impl Kernel for Avx {
    #[inline(always)]
    fn hit(self, ray: &BoxRay, node: &Node, tmax: f32) -> (Lanes, u32) {
        // SAFETY: an `Avx` exists only where `detect` found AVX.
        unsafe { avx_hit(ray, node, tmax) }
    }
}

/// Not `#[target_feature]` itself, which would forbid `inline(always)` (and LLVM then
/// kept it a call per node): it inlines into `Avx::run`, which has the feature, and the
/// intrinsics inline there. Unsafe: only for a CPU with AVX.
#[cfg(target_arch = "x86_64")]
#[inline(always)]
unsafe fn avx_hit(ray: &BoxRay, node: &Node, tmax: f32) -> (Lanes, u32) {
    use std::arch::x86_64::*;
    const _: () = assert!(WIDTH == 8);
    // SAFETY: the caller has AVX; `Lanes` is 8 f32 aligned to 32 bytes, what the aligned
    // loads and the store need.
    unsafe {
        let v = |l: &Lanes| _mm256_load_ps(l.0.as_ptr());
        let [near, far] = [ray.near_planes(node), ray.far_planes(node)];
        let (on, of, inv) = (&ray.org_near, &ray.org_far, &ray.inv);
        let tnx = _mm256_mul_ps(_mm256_sub_ps(v(near[0]), v(&on[0])), v(&inv[0]));
        let tny = _mm256_mul_ps(_mm256_sub_ps(v(near[1]), v(&on[1])), v(&inv[1]));
        let tnz = _mm256_mul_ps(_mm256_sub_ps(v(near[2]), v(&on[2])), v(&inv[2]));
        let tfx = _mm256_mul_ps(_mm256_sub_ps(v(far[0]), v(&of[0])), v(&inv[0]));
        let tfy = _mm256_mul_ps(_mm256_sub_ps(v(far[1]), v(&of[1])), v(&inv[1]));
        let tfz = _mm256_mul_ps(_mm256_sub_ps(v(far[2]), v(&of[2])), v(&inv[2]));
        let t = _mm256_max_ps(_mm256_max_ps(_mm256_max_ps(tnx, tny), tnz), v(&ray.tmin));
        let f = _mm256_min_ps(
            _mm256_mul_ps(
                _mm256_min_ps(_mm256_min_ps(tfx, tfy), tfz),
                _mm256_set1_ps(super::traverse::ROBUST),
            ),
            _mm256_set1_ps(tmax * super::traverse::CULL),
        );
        let mask = _mm256_movemask_ps(_mm256_cmp_ps::<_CMP_LE_OQ>(t, f)) as u32;
        let mut tn = Lanes::splat(0.0);
        _mm256_store_ps(tn.0.as_mut_ptr(), t);
        (tn, mask)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::Vec3A;

    /// A small xorshift: the tests need many varied inputs, not statistics.
    struct Rng(u64);

    impl Rng {
        fn next(&mut self) -> f32 {
            self.0 ^= self.0 << 13;
            self.0 ^= self.0 >> 7;
            self.0 ^= self.0 << 17;
            (self.0 >> 40) as f32 / (1u64 << 24) as f32 * 4.0 - 2.0
        }

        /// Mostly ordinary values, sometimes the ones the slab test must survive: zero,
        /// infinities, equal bounds.
        fn coord(&mut self) -> f32 {
            match (self.next() * 8.0) as i32 {
                -16 => 0.0,
                -15 => f32::INFINITY,
                -14 => f32::NEG_INFINITY,
                _ => self.next(),
            }
        }
    }

    fn node(rng: &mut Rng) -> Node {
        let mut n = Node {
            b: [[Lanes::splat(0.0); 2]; 3],
            child: [0; WIDTH],
        };
        for axis in 0..3 {
            for l in 0..WIDTH {
                let (a, b) = (rng.coord(), rng.coord());
                // Some lanes empty (min > max), as unused lanes are.
                n.b[axis][0].0[l] = a.min(b);
                n.b[axis][1].0[l] = if l % 5 == 4 { a.min(b) - 1.0 } else { a.max(b) };
            }
        }
        n
    }

    fn ray(rng: &mut Rng) -> BoxRay {
        let org = Vec3A::new(rng.next(), rng.next(), rng.next()) * 3.0;
        // Zero components (infinite inverses) in some rays.
        let d = |r: &mut Rng| if r.next() > 1.5 { 0.0 } else { r.next() };
        let mut dir = Vec3A::new(d(rng), d(rng), d(rng));
        if dir == Vec3A::ZERO {
            dir = Vec3A::X;
        }
        let margin = if rng.next() > 0.0 { 1e-3 } else { 0.0 };
        BoxRay::with_margin(org, dir, rng.next().max(0.0), margin)
    }

    /// The lane-by-lane reference: the slab test as the module comment of `traverse`
    /// states it, with the x86 `max`/`min` (second operand on NaN).
    fn scalar(r: &BoxRay, n: &Node, tmax: f32) -> (Lanes, u32) {
        let max = |a: f32, b: f32| if a > b { a } else { b };
        let min = |a: f32, b: f32| if a < b { a } else { b };
        let [near, far] = [r.near_planes(n), r.far_planes(n)];
        let mut tn = Lanes::splat(0.0);
        let mut mask = 0;
        for l in 0..WIDTH {
            let t =
                |p: [&Lanes; 3], o: &[Lanes; 3], a: usize| (p[a].0[l] - o[a].0[l]) * r.inv[a].0[l];
            let enter = max(
                max(
                    max(t(near, &r.org_near, 0), t(near, &r.org_near, 1)),
                    t(near, &r.org_near, 2),
                ),
                r.tmin.0[l],
            );
            let leave = min(
                min(
                    min(t(far, &r.org_far, 0), t(far, &r.org_far, 1)),
                    t(far, &r.org_far, 2),
                ) * super::super::traverse::ROBUST,
                tmax * super::super::traverse::CULL,
            );
            tn.0[l] = enter;
            mask |= ((enter <= leave) as u32) << l;
        }
        (tn, mask)
    }

    fn same(a: (Lanes, u32), b: (Lanes, u32)) -> bool {
        a.1 == b.1 && a.0.0.map(f32::to_bits) == b.0.0.map(f32::to_bits)
    }

    #[test]
    fn every_kernel_returns_the_reference_bits() {
        let mut rng = Rng(0x2545_F491_4F6C_DD1D);
        #[cfg(target_arch = "x86_64")]
        let avx = Avx::detect();
        for i in 0..20_000 {
            let (n, r) = (node(&mut rng), ray(&mut rng));
            let tmax = if i % 7 == 0 {
                f32::INFINITY
            } else {
                rng.next().abs() * 5.0
            };
            let want = scalar(&r, &n, tmax);
            assert!(same(Halves.hit(&r, &n, tmax), want), "halves, case {i}");
            #[cfg(target_arch = "x86_64")]
            if let Some(avx) = avx {
                assert!(same(avx.hit(&r, &n, tmax), want), "avx, case {i}");
            }
        }
    }
}
