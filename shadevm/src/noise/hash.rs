//! OSL's integer hash: Bob Jenkins' lookup3 (`bjmix`/`bjfinal`) over 1–5 words, seeded
//! with the word count the way lookup3's `hashword` is, plus the float-to-int conversions
//! that feed it.

/// lookup3's `mix`: folds three words into the state.
#[inline]
pub(crate) fn bjmix(a: &mut u32, b: &mut u32, c: &mut u32) {
    *a = a.wrapping_sub(*c);
    *a ^= c.rotate_left(4);
    *c = c.wrapping_add(*b);
    *b = b.wrapping_sub(*a);
    *b ^= a.rotate_left(6);
    *a = a.wrapping_add(*c);
    *c = c.wrapping_sub(*b);
    *c ^= b.rotate_left(8);
    *b = b.wrapping_add(*a);
    *a = a.wrapping_sub(*c);
    *a ^= c.rotate_left(16);
    *c = c.wrapping_add(*b);
    *b = b.wrapping_sub(*a);
    *b ^= a.rotate_left(19);
    *a = a.wrapping_add(*c);
    *c = c.wrapping_sub(*b);
    *c ^= b.rotate_left(4);
    *b = b.wrapping_add(*a);
}

/// lookup3's `final`: the last avalanche; only `c` is kept.
#[inline]
pub(crate) fn bjfinal(mut a: u32, mut b: u32, mut c: u32) -> u32 {
    c ^= b;
    c = c.wrapping_sub(b.rotate_left(14));
    a ^= c;
    a = a.wrapping_sub(c.rotate_left(11));
    b ^= a;
    b = b.wrapping_sub(a.rotate_left(25));
    c ^= b;
    c = c.wrapping_sub(b.rotate_left(16));
    a ^= c;
    a = a.wrapping_sub(c.rotate_left(4));
    b ^= a;
    b = b.wrapping_sub(a.rotate_left(14));
    c ^= b;
    c = c.wrapping_sub(b.rotate_left(24));
    c
}

pub(crate) const fn seed(len: u32) -> u32 {
    0xdead_beef_u32.wrapping_add(len << 2).wrapping_add(13)
}

// One function per length, each the straight-line form of lookup3's loop for that length,
// because these run eight or sixteen times per Perlin evaluation.

#[inline]
pub(crate) fn inthash1(k0: u32) -> u32 {
    let s = seed(1);
    bjfinal(s.wrapping_add(k0), s, s)
}

#[inline]
pub(crate) fn inthash2(k0: u32, k1: u32) -> u32 {
    let s = seed(2);
    bjfinal(s.wrapping_add(k0), s.wrapping_add(k1), s)
}

#[inline]
pub(crate) fn inthash3(k0: u32, k1: u32, k2: u32) -> u32 {
    let s = seed(3);
    bjfinal(s.wrapping_add(k0), s.wrapping_add(k1), s.wrapping_add(k2))
}

#[inline]
pub(crate) fn inthash4(k0: u32, k1: u32, k2: u32, k3: u32) -> u32 {
    let s = seed(4);
    let (mut a, mut b, mut c) = (s.wrapping_add(k0), s.wrapping_add(k1), s.wrapping_add(k2));
    bjmix(&mut a, &mut b, &mut c);
    bjfinal(a.wrapping_add(k3), b, c)
}

#[inline]
pub(crate) fn inthash5(k0: u32, k1: u32, k2: u32, k3: u32, k4: u32) -> u32 {
    let s = seed(5);
    let (mut a, mut b, mut c) = (s.wrapping_add(k0), s.wrapping_add(k1), s.wrapping_add(k2));
    bjmix(&mut a, &mut b, &mut c);
    bjfinal(a.wrapping_add(k3), b.wrapping_add(k4), c)
}

/// Hash of 1–5 words.
pub(crate) fn inthash(k: &[u32]) -> u32 {
    match *k {
        [a] => inthash1(a),
        [a, b] => inthash2(a, b),
        [a, b, c] => inthash3(a, b, c),
        [a, b, c, d] => inthash4(a, b, c, d),
        [a, b, c, d, e] => inthash5(a, b, c, d, e),
        _ => unreachable!("noise hashes 1 to 5 words"),
    }
}

/// A hash in [0, 1]. The factor is 1/(2^32-1) rounded to float, which is exactly 2^-32, and
/// the word is rounded to float first, so `u32::MAX` maps to exactly 1.
pub(crate) fn bits_to_01(bits: u32) -> f32 {
    const FACTOR: f32 = (1.0f64 / u32::MAX as f64) as f32;
    bits as f32 * FACTOR
}

/// `x.floor()`, bit for bit, without the libm call the baseline x86-64 target makes for it
/// (`roundss` needs SSE4.1): it runs for every coordinate of every noise.
#[inline]
pub(crate) fn floor(x: f32) -> f32 {
    // Every float of magnitude 2^23 or more is an integer; NaN stays NaN.
    if x.abs() >= 8_388_608.0 || x.is_nan() {
        return x;
    }
    let t = (x as i32) as f32;
    let f = if t > x { t - 1.0 } else { t };
    // A floor has its argument's sign (floor(-0.0) is -0.0, floor(0.5) is +0.0).
    f.copysign(x)
}

/// `(int)floorf(x)` as x86 computes it (`cvttss2si`): a floor outside the `i32` range, and
/// NaN, give `i32::MIN`. OSL's cell noise of a huge or NaN coordinate is defined by this on
/// the platforms its references come from.
#[inline]
pub(crate) fn ifloor(x: f32) -> i32 {
    let f = floor(x);
    if (-2_147_483_648.0..2_147_483_648.0).contains(&f) {
        f as i32
    } else {
        i32::MIN
    }
}

/// The lattice cell and the offset inside it.
///
/// Where [`ifloor`] saturates (NaN, ±inf, |x| ≥ 2^31) OSL goes on with `x - (float)INT_MIN`,
/// a huge offset that its fade curve turns into inf and NaN. Every float that large is an
/// integer, so the true offset is 0: that is used instead, which keeps such inputs finite.
/// In range this is exactly OSL's `x - (float)ifloor(x)`.
#[inline]
pub(crate) fn floorfrac(x: f32) -> (i32, f32) {
    let f = floor(x);
    if (-2_147_483_648.0..2_147_483_648.0).contains(&f) {
        (f as i32, x - f)
    } else {
        (i32::MIN, 0.0)
    }
}

/// OSL's `hash(int)`.
pub fn hash_int(x: i32) -> i32 {
    inthash1(x as u32) as i32
}

#[cfg(test)]
mod tests {
    use super::*;

    /// lookup3's `hashword` loop as OSL's `reference_inthash<N>` writes it; the unrolled
    /// functions must agree with it for every length.
    fn reference(k: &[u32]) -> u32 {
        let mut len = k.len();
        let s = seed(len as u32);
        let (mut a, mut b, mut c) = (s, s, s);
        let mut k = k;
        while len > 3 {
            a = a.wrapping_add(k[0]);
            b = b.wrapping_add(k[1]);
            c = c.wrapping_add(k[2]);
            bjmix(&mut a, &mut b, &mut c);
            len -= 3;
            k = &k[3..];
        }
        if len >= 3 {
            c = c.wrapping_add(k[2]);
        }
        if len >= 2 {
            b = b.wrapping_add(k[1]);
        }
        if len >= 1 {
            a = a.wrapping_add(k[0]);
            c = bjfinal(a, b, c);
        }
        c
    }

    #[test]
    fn unrolled_hashes_equal_the_lookup3_loop() {
        let mut x = 0x1234_5678_u32;
        let mut next = || {
            // xorshift32: any spread of words will do.
            x ^= x << 13;
            x ^= x >> 17;
            x ^= x << 5;
            x
        };
        for _ in 0..2000 {
            let k = [next(), next(), next(), next(), next()];
            for n in 1..=5 {
                assert_eq!(inthash(&k[..n]), reference(&k[..n]), "{n} words {k:x?}");
            }
        }
        for n in 1..=5 {
            let zeros = [0u32; 5];
            let ones = [u32::MAX; 5];
            assert_eq!(inthash(&zeros[..n]), reference(&zeros[..n]));
            assert_eq!(inthash(&ones[..n]), reference(&ones[..n]));
        }
    }

    #[test]
    fn bits_to_01_spans_the_closed_unit_interval() {
        assert_eq!(bits_to_01(0), 0.0);
        assert_eq!(bits_to_01(u32::MAX), 1.0);
        assert_eq!(bits_to_01(1 << 31), 0.5);
    }

    #[test]
    fn floor_equals_libms_bit_for_bit() {
        let mut x = 0x9e37_79b9_u32;
        let mut samples = vec![
            0.0f32,
            -0.0,
            0.5,
            -0.5,
            1.0,
            -1.0,
            0.999_999_94,
            -0.999_999_94,
            8_388_607.5,
            -8_388_607.5,
            8_388_608.0,
            -8_388_609.0,
            f32::MIN_POSITIVE,
            -f32::MIN_POSITIVE,
            1.0e-45,
            -1.0e-45,
            f32::MAX,
            f32::MIN,
            f32::INFINITY,
            f32::NEG_INFINITY,
            f32::NAN,
        ];
        for _ in 0..100_000 {
            x ^= x << 13;
            x ^= x >> 17;
            x ^= x << 5;
            samples.push(f32::from_bits(x));
            // Also values of a noise's usual magnitude.
            samples.push((x as i32) as f32 / 65_536.0);
        }
        for v in samples {
            assert_eq!(floor(v).to_bits(), v.floor().to_bits(), "{v:e}");
        }
    }

    #[test]
    fn ifloor_saturates_like_x86() {
        assert_eq!(ifloor(-0.5), -1);
        assert_eq!(ifloor(-1.0), -1);
        assert_eq!(ifloor(2.999), 2);
        assert_eq!(ifloor(-2_147_483_648.0), i32::MIN);
        assert_eq!(ifloor(2_147_483_648.0), i32::MIN);
        assert_eq!(ifloor(f32::NAN), i32::MIN);
        assert_eq!(ifloor(f32::INFINITY), i32::MIN);
        assert_eq!(ifloor(f32::NEG_INFINITY), i32::MIN);
        assert_eq!(floorfrac(-0.25), (-1, 0.75));
        assert_eq!(floorfrac(f32::NAN), (i32::MIN, 0.0));
        assert_eq!(floorfrac(3.0e9), (i32::MIN, 0.0));
    }
}
