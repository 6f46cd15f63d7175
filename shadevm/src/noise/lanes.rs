//! Perlin's steps on vector lanes, written once for every vector width. A module defines
//! its lane operations with [`lane_ops!`] (names for its target's intrinsics) and the few
//! that differ by width by hand, then [`lane_kernel!`] expands the steps over them:
//! `floorfrac`, `fade`, `bjfinal`, `grad3`, `lerp` and `snoise3_points`, the float noise of
//! one point per lane. Each lane runs the scalar kernel's operations in its order (integer
//! lookup3 steps; float multiplies, adds and sign flips, which the vector instructions
//! round as the scalar ones do), so the bits are the scalar kernel's.

/// Lane operations named for a kernel: `$name = $intrinsic` pairs, each an inlined
/// function of the target feature `$feature` over float vectors `$f` and int vectors `$i`.
macro_rules! lane_ops {
    ($feature:literal, $f:ty, $i:ty, {
        fset = $fset:ident, iset = $iset:ident,
        fadd = $fadd:ident, fsub = $fsub:ident, fmul = $fmul:ident,
        fand = $fand:ident, fandnot = $fandnot:ident, f_or = $for:ident,
        iadd = $iadd:ident, isub = $isub:ident, ixor = $ixor:ident,
        iand = $iand:ident, iandnot = $iandnot:ident, i_or = $ior:ident,
        ieq = $ieq:ident, icvt = $icvt:ident, fcvtt = $fcvtt:ident,
        ibits = $ibits:ident, fbits = $fbits:ident,
        shl = $shl:ident, shr = $shr:ident $(,)?
    }) => {
        $crate::noise::lanes::lane_ops!(@one $feature, fset(x: f32) -> $f = $fset);
        $crate::noise::lanes::lane_ops!(@one $feature, iset(x: i32) -> $i = $iset);
        $crate::noise::lanes::lane_ops!(@two $feature, fadd, $f, $f, $fadd);
        $crate::noise::lanes::lane_ops!(@two $feature, fsub, $f, $f, $fsub);
        $crate::noise::lanes::lane_ops!(@two $feature, fmul, $f, $f, $fmul);
        $crate::noise::lanes::lane_ops!(@two $feature, fand, $f, $f, $fand);
        $crate::noise::lanes::lane_ops!(@two $feature, fandnot, $f, $f, $fandnot);
        $crate::noise::lanes::lane_ops!(@two $feature, f_or, $f, $f, $for);
        $crate::noise::lanes::lane_ops!(@two $feature, iadd, $i, $i, $iadd);
        $crate::noise::lanes::lane_ops!(@two $feature, isub, $i, $i, $isub);
        $crate::noise::lanes::lane_ops!(@two $feature, ixor, $i, $i, $ixor);
        $crate::noise::lanes::lane_ops!(@two $feature, iand, $i, $i, $iand);
        $crate::noise::lanes::lane_ops!(@two $feature, iandnot, $i, $i, $iandnot);
        $crate::noise::lanes::lane_ops!(@two $feature, i_or, $i, $i, $ior);
        $crate::noise::lanes::lane_ops!(@two $feature, ieq, $i, $i, $ieq);
        $crate::noise::lanes::lane_ops!(@one $feature, icvt(x: $i) -> $f = $icvt);
        $crate::noise::lanes::lane_ops!(@one $feature, fcvtt(x: $f) -> $i = $fcvtt);
        $crate::noise::lanes::lane_ops!(@one $feature, ibits(x: $f) -> $i = $ibits);
        $crate::noise::lanes::lane_ops!(@one $feature, fbits(x: $i) -> $f = $fbits);

        #[inline]
        #[target_feature(enable = $feature)]
        pub(super) fn shl<const K: i32>(x: $i) -> $i {
            $shl::<K>(x)
        }

        #[inline]
        #[target_feature(enable = $feature)]
        pub(super) fn shr<const K: i32>(x: $i) -> $i {
            $shr::<K>(x)
        }
    };
    (@one $feature:literal, $name:ident($x:ident: $a:ty) -> $r:ty = $intr:ident) => {
        #[inline]
        #[target_feature(enable = $feature)]
        pub(super) fn $name($x: $a) -> $r {
            $intr($x)
        }
    };
    (@two $feature:literal, $name:ident, $a:ty, $r:ty, $intr:ident) => {
        #[inline]
        #[target_feature(enable = $feature)]
        pub(super) fn $name(a: $a, b: $a) -> $r {
            $intr(a, b)
        }
    };
}
pub(crate) use lane_ops;

/// The steps over the lane operations of the module `ops` (float vectors `F`, int vectors
/// `I`) for target feature `$feature`.
macro_rules! lane_kernel {
    ($feature:literal) => {
        #[allow(unused_imports)]
        use ops::{
            f_or, fadd, fand, fandnot, fbits, fcvtt, fge, fgt, flt, fmul, fset, fsub, i_or, iadd,
            iand, iandnot, ibits, icvt, ieq, ilt, iset, isub, ixor, shl, shr,
        };

        /// `x.rotate_left(K)` in each lane (`R` = 32 − `K`).
        #[inline]
        #[target_feature(enable = $feature)]
        fn rotl<const K: i32, const R: i32>(x: I) -> I {
            i_or(shl::<K>(x), shr::<R>(x))
        }

        /// `hash::bjfinal` in each lane.
        #[inline]
        #[target_feature(enable = $feature)]
        fn bjfinal(mut a: I, mut b: I, mut c: I) -> I {
            c = ixor(c, b);
            c = isub(c, rotl::<14, 18>(b));
            a = ixor(a, c);
            a = isub(a, rotl::<11, 21>(c));
            b = ixor(b, a);
            b = isub(b, rotl::<25, 7>(a));
            c = ixor(c, b);
            c = isub(c, rotl::<16, 16>(b));
            a = ixor(a, c);
            a = isub(a, rotl::<4, 28>(c));
            b = ixor(b, a);
            b = isub(b, rotl::<14, 18>(a));
            c = ixor(c, b);
            isub(c, rotl::<24, 8>(b))
        }

        /// `mask ? a : b`, lane by lane.
        #[inline]
        #[target_feature(enable = $feature)]
        fn select(mask: I, a: I, b: I) -> I {
            i_or(iand(mask, a), iandnot(mask, b))
        }

        /// `perlin::grad3` of the low four bits of each lane of `h`, offsets `x`, `y`, `z`
        /// (as bits).
        #[inline]
        #[target_feature(enable = $feature)]
        fn grad3(h: I, x: I, y: I, z: I) -> F {
            let h = iand(h, iset(15));
            let u = select(ilt(h, iset(8)), x, y);
            let x_not_z = i_or(ieq(h, iset(12)), ieq(h, iset(14)));
            let v = select(ilt(h, iset(4)), y, select(x_not_z, x, z));
            // Bit 0 negates u, bit 1 negates v: a sign flip, as `-v` is.
            let u = ixor(u, shl::<31>(h));
            let v = ixor(v, shl::<31>(shr::<1>(h)));
            fadd(fbits(u), fbits(v))
        }

        /// `dual::lerp` in each lane: `a·(1 − t) + b·t`.
        #[inline]
        #[target_feature(enable = $feature)]
        fn lerp(a: F, b: F, t: F) -> F {
            fadd(fmul(a, fsub(fset(1.0), t)), fmul(b, t))
        }

        /// `hash::floorfrac` of each lane: the cells and the offsets in them.
        #[inline]
        #[target_feature(enable = $feature)]
        fn floorfrac(x: F) -> (I, F) {
            let sign = fset(-0.0);
            // `hash::floor`: truncate, step down where that rounded up, keep the argument's
            // sign; magnitudes of 2^23 and more (integers already) and NaN stay as they are.
            let small = flt(fandnot(sign, x), fset(8_388_608.0));
            let t = icvt(fcvtt(x));
            let t = fsub(t, fand(fgt(t, x), fset(1.0)));
            let t = f_or(fandnot(sign, t), fand(sign, x));
            let f = f_or(fand(small, t), fandnot(small, x));
            // Outside the i32 range (and NaN) the cell is i32::MIN, which is what the
            // conversion gives there, and the offset 0.
            let in_range = fand(
                fge(f, fset(-2_147_483_648.0)),
                flt(f, fset(2_147_483_648.0)),
            );
            (fcvtt(f), fand(in_range, fsub(x, f)))
        }

        /// `perlin::fade` in each lane, in its operation order.
        #[inline]
        #[target_feature(enable = $feature)]
        fn fade(t: F) -> F {
            let t3 = fmul(fmul(t, t), t);
            let six = fmul(t, fset(6.0));
            let inner = fadd(fmul(t, fsub(six, fset(15.0))), fset(10.0));
            fmul(t3, inner)
        }

        /// `perlin::perlin3`'s float noise of one point per lane (`x`, `y`, `z` hold the
        /// points' coordinates): the one-point kernel's steps, across points instead of
        /// across one point's corners.
        #[target_feature(enable = $feature)]
        pub(super) fn snoise3_points(x: F, y: F, z: F) -> F {
            let (xi, fx) = floorfrac(x);
            let (yi, fy) = floorfrac(y);
            let (zi, fz) = floorfrac(z);
            let (u, v, w) = (fade(fx), fade(fy), fade(fz));
            let one = fset(1.0);
            let (gx, gy, gz) = (fsub(fx, one), fsub(fy, one), fsub(fz, one));
            // Each axis' two lattice words, lookup3's seed added (corner k steps axis d
            // when bit d of k is set).
            let s = iset($crate::noise::hash::seed(3) as i32);
            let next = iset(1);
            let words = |c: I| (iadd(c, s), iadd(iadd(c, next), s));
            let ((x0, x1), (y0, y1), (z0, z1)) = (words(xi), words(yi), words(zi));
            let g = |a, b, c, rx, ry, rz| grad3(bjfinal(a, b, c), ibits(rx), ibits(ry), ibits(rz));
            // Along z, then x, then y.
            let xy0 = lerp(g(x0, y0, z0, fx, fy, fz), g(x0, y0, z1, fx, fy, gz), w);
            let xy1 = lerp(g(x1, y0, z0, gx, fy, fz), g(x1, y0, z1, gx, fy, gz), w);
            let xy2 = lerp(g(x0, y1, z0, fx, gy, fz), g(x0, y1, z1, fx, gy, gz), w);
            let xy3 = lerp(g(x1, y1, z0, gx, gy, fz), g(x1, y1, z1, gx, gy, gz), w);
            let r = lerp(lerp(xy0, xy1, u), lerp(xy2, xy3, u), v);
            fmul(r, fset($crate::noise::perlin::SCALE3))
        }
    };
}
pub(crate) use lane_kernel;
