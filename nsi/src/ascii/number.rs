//! Float parsing for the value lists that dominate large streams.
//!
//! Exporters write coordinates as plain decimals (`-12.345678`, `0.5`, `42`). For those, a
//! digit loop and one division are exact and several times cheaper than a general parser.
//! Every other spelling (exponents, `inf`, more than 19 digits, a leading `+` or `.`) goes
//! to `fast_float2`, and the fast path is only taken where it provably rounds the same way,
//! so it changes speed, never a value.

/// Exact powers of ten in f64 (10^22 is the largest).
const POW10: [f64; 23] = [
    1e0, 1e1, 1e2, 1e3, 1e4, 1e5, 1e6, 1e7, 1e8, 1e9, 1e10, 1e11, 1e12, 1e13, 1e14, 1e15, 1e16,
    1e17, 1e18, 1e19, 1e20, 1e21, 1e22,
];

/// `[-]digits[.digits]` at the start of `s`, with at most 19 digits in all and no exponent:
/// (all the digits as an integer, the number of them after the point, negative, bytes used).
#[inline]
fn plain_decimal(s: &[u8]) -> Option<(u64, usize, bool, usize)> {
    let neg = s.first() == Some(&b'-');
    let mut i = usize::from(neg);
    let mut m: u64 = 0;
    // Wrapping: more than 19 digits are refused below, before the value is used.
    let mut digits = |i: &mut usize| {
        let start = *i;
        while let Some(d) = s.get(*i).map(|b| b.wrapping_sub(b'0')).filter(|&d| d <= 9) {
            m = m.wrapping_mul(10).wrapping_add(u64::from(d));
            *i += 1;
        }
        *i - start
    };
    let int_digits = digits(&mut i);
    if int_digits == 0 {
        return None;
    }
    let mut frac_digits = 0;
    if s.get(i) == Some(&b'.') {
        i += 1;
        frac_digits = digits(&mut i);
        if frac_digits == 0 {
            return None;
        }
    }
    if int_digits + frac_digits > 19 || matches!(s.get(i), Some(b'e' | b'E' | b'.')) {
        return None;
    }
    Some((m, frac_digits, neg, i))
}

/// The f64 at the start of `s` and the bytes it takes, as `fast_float2::parse_partial`.
#[inline]
pub(crate) fn f64_prefix(s: &[u8]) -> Option<(f64, usize)> {
    if let Some((m, k, neg, n)) = plain_decimal(s)
        && m <= 1 << 53
        && k < POW10.len()
    {
        // Clinger's fast path: both operands are exact, so the one rounding of the
        // division is the correct rounding of the decimal.
        let v = m as f64 / POW10[k];
        return Some((if neg { -v } else { v }, n));
    }
    fast_float2::parse_partial(s).ok()
}

/// The f32 at the start of `s` and the bytes it takes, as `fast_float2::parse_partial`.
#[inline]
pub(crate) fn f32_prefix(s: &[u8]) -> Option<(f32, usize)> {
    if let Some((m, k, neg, n)) = plain_decimal(s)
        && m < 1 << 53
        && k <= 8
    {
        // Rounding m / 10^k to f64 and then to f32 rounds correctly here: an f32 rounding
        // midpoint M has at most 25 significant bits, so a quotient q != M is at least
        // M / (2^25 10^k) > 2^-53 q away from it (10^k < 2^28), farther than the f64
        // rounding moves q. So the f64 result is on the same side of every midpoint as q,
        // and when q is a midpoint, f64 holds it exactly and the cast breaks the tie.
        let v = (m as f64 / POW10[k]) as f32;
        return Some((if neg { -v } else { v }, n));
    }
    fast_float2::parse_partial(s).ok()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn same(s: &str) {
        let b = s.as_bytes();
        let want64 = fast_float2::parse_partial::<f64, _>(b).ok();
        let got64 = f64_prefix(b);
        assert_eq!(
            got64.map(|(v, n)| (v.to_bits(), n)),
            want64.map(|(v, n)| (v.to_bits(), n)),
            "f64 {s:?}"
        );
        let want32 = fast_float2::parse_partial::<f32, _>(b).ok();
        let got32 = f32_prefix(b);
        assert_eq!(
            got32.map(|(v, n)| (v.to_bits(), n)),
            want32.map(|(v, n)| (v.to_bits(), n)),
            "f32 {s:?}"
        );
    }

    #[test]
    fn edge_cases_match_the_general_parser() {
        for s in [
            "0",
            "-0",
            "-0.0",
            "0.5",
            "-12.5",
            "0.123456",
            "42",
            "007.250",
            "16777216",
            "16777217",
            "16777219",
            "33554435",
            "9007199254740992",
            "9007199254740993",
            "9999999999999999999",
            "99999999999999999999",
            "1.0000000596",
            "0.00000001",
            "0.000000001",
            "3.4028235e38",
            "1e5",
            "1.5E-3",
            "1.",
            ".5",
            "+1",
            "-",
            "-.5",
            "1.2.3",
            "12abc",
            "inf",
            "-nan",
            "0.30000001192092896",
            "123456789.12345678",
            "4294967297.5",
            "1 2",
            "1]",
            "1#c",
            // Just above the f32 midpoint 1 + 2^-24: rounds up, not to the even neighbour.
            "1.000000059604645",
            "1.0000000596046448",
        ] {
            same(s);
        }
    }

    #[test]
    fn random_plain_decimals_match_the_general_parser() {
        // xorshift64: the same cases on every run.
        let mut x: u64 = 0x9e37_79b9_7f4a_7c15;
        let mut next = || {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            x
        };
        let mut s = String::new();
        for _ in 0..300_000 {
            s.clear();
            let r = next();
            if r & 1 == 1 {
                s.push('-');
            }
            let digits = 1 + (r >> 1) as usize % 20;
            let point = (r >> 8) as usize % (digits + 1);
            for i in 0..digits {
                if i == point && i > 0 {
                    s.push('.');
                }
                // Mostly 9s and 0s near the ends make many values land near midpoints.
                let d = match (r >> 16).wrapping_add(i as u64 * 7) % 4 {
                    0 => 9,
                    1 => 0,
                    _ => next() % 10,
                };
                s.push(char::from(b'0' + d as u8));
            }
            if r >> 40 & 3 == 0 {
                s.push(' ');
            }
            same(&s);
        }
    }

    #[test]
    fn f32_midpoints_round_to_even() {
        // Integers between consecutive f32 values above 2^24, and halves above 2^23.
        for m in (1u64 << 24)..(1 << 24) + 4096 {
            same(&m.to_string());
            same(&format!("{}.5", m >> 1));
        }
    }
}
