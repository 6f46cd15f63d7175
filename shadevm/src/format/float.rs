//! C printf's floating-point conversions (`%e %f %g %a` and their upper-case
//! forms) for finite, non-negative doubles, exactly as glibc prints them.
//!
//! glibc rounds the *exact* binary value to the requested digits, ties to even
//! (the default rounding mode). Shortcuts through Rust's float formatting would
//! tie this module's correctness to another implementation's rounding, so the
//! exact decimal expansion is computed here with a tiny big integer: every
//! finite double is `m * 2^e`, i.e. the integer `m * 2^e` (for `e >= 0`) or
//! `m * 5^-e` scaled by `10^e` (for `e < 0`). At most ~770 significant digits.
//! Sign, padding and `inf`/`nan` are the caller's (`cfmt.rs`) business.

/// Exact decimal value: `digits` (most significant first, each 0..=9, no
/// leading zeros; empty for zero) times `10^exp`.
struct Decimal {
    digits: Vec<u8>,
    exp: i32,
}

impl Decimal {
    fn of(v: f64) -> Decimal {
        let bits = v.to_bits();
        let biased = ((bits >> 52) & 0x7ff) as i32;
        let frac = bits & ((1u64 << 52) - 1);
        let (m, e) = if biased == 0 {
            (frac, -1074)
        } else {
            (frac | (1u64 << 52), biased - 1075)
        };
        if m == 0 {
            return Decimal {
                digits: Vec::new(),
                exp: 0,
            };
        }
        let mut n = vec![m as u32, (m >> 32) as u32];
        if e >= 0 {
            let mut left = e;
            while left > 0 {
                let s = left.min(31);
                mul_small(&mut n, 1u32 << s);
                left -= s;
            }
            Decimal {
                digits: to_decimal(n),
                exp: 0,
            }
        } else {
            // m / 2^k == m * 5^k / 10^k
            let mut left = -e;
            while left > 0 {
                let s = left.min(13); // 5^13 < 2^32
                mul_small(&mut n, 5u32.pow(s as u32));
                left -= s;
            }
            Decimal {
                digits: to_decimal(n),
                exp: e,
            }
        }
    }

    /// Decimal exponent of the leading digit (value in [10^x, 10^(x+1))).
    fn leading_exp(&self) -> i32 {
        self.exp + self.digits.len() as i32 - 1
    }

    /// The value rounded (ties to even) to an integer number of units of
    /// `10^unit_exp`, as digits without leading zeros (empty for zero).
    fn round_to(&self, unit_exp: i32) -> Vec<u8> {
        let len = self.digits.len() as i64;
        // How many leading digits sit at or above the unit position.
        let keep = len + i64::from(self.exp) - i64::from(unit_exp);
        if keep >= len {
            let mut out = self.digits.clone();
            out.resize(keep as usize, 0);
            return out;
        }
        if keep < 0 {
            return Vec::new(); // below half a unit: rounds to zero
        }
        let keep = keep as usize;
        let mut out = self.digits[..keep].to_vec();
        let first = self.digits[keep];
        let rest_nonzero = self.digits[keep + 1..].iter().any(|&d| d != 0);
        let last_odd = out.last().is_some_and(|d| d % 2 == 1);
        let up = first > 5 || (first == 5 && (rest_nonzero || last_odd));
        if up {
            increment(&mut out);
        }
        out
    }
}

/// Adds one to a decimal digit string (may grow by a digit).
fn increment(digits: &mut Vec<u8>) {
    for d in digits.iter_mut().rev() {
        if *d == 9 {
            *d = 0;
        } else {
            *d += 1;
            return;
        }
    }
    digits.insert(0, 1);
}

fn mul_small(n: &mut Vec<u32>, k: u32) {
    let mut carry = 0u64;
    for limb in n.iter_mut() {
        let p = u64::from(*limb) * u64::from(k) + carry;
        *limb = p as u32;
        carry = p >> 32;
    }
    if carry != 0 {
        n.push(carry as u32);
    }
}

/// Decimal digits of a little-endian big integer (consumed).
fn to_decimal(mut n: Vec<u32>) -> Vec<u8> {
    const CHUNK: u64 = 1_000_000_000;
    let mut chunks = Vec::new(); // base 10^9, least significant first
    while n.last() == Some(&0) {
        n.pop();
    }
    while !n.is_empty() {
        let mut rem = 0u64;
        for limb in n.iter_mut().rev() {
            let cur = (rem << 32) | u64::from(*limb);
            *limb = (cur / CHUNK) as u32;
            rem = cur % CHUNK;
        }
        chunks.push(rem as u32);
        while n.last() == Some(&0) {
            n.pop();
        }
    }
    let mut out = Vec::with_capacity(chunks.len() * 9);
    for (i, c) in chunks.iter().rev().enumerate() {
        let s = c.to_string();
        if i > 0 {
            out.extend(std::iter::repeat_n(0, 9 - s.len()));
        }
        out.extend(s.bytes().map(|b| b - b'0'));
    }
    out
}

fn push_digits(out: &mut String, digits: &[u8]) {
    out.extend(digits.iter().map(|&d| char::from(b'0' + d)));
}

/// `%f`: `prec` digits after the point; `alt` (`#`) keeps a bare point.
pub(super) fn fixed(out: &mut String, v: f64, prec: usize, alt: bool) {
    let d = Decimal::of(v);
    let mut r = d.round_to(-(prec as i32));
    if r.len() < prec + 1 {
        let pad = prec + 1 - r.len();
        r.splice(0..0, std::iter::repeat_n(0, pad));
    }
    let int_len = r.len() - prec;
    push_digits(out, &r[..int_len]);
    if prec > 0 || alt {
        out.push('.');
    }
    push_digits(out, &r[int_len..]);
}

/// `%e`: one digit, point, `prec` digits, `e`, sign, at least two exponent digits.
pub(super) fn exponential(out: &mut String, v: f64, prec: usize, alt: bool, upper: bool) {
    let (digits, x) = significant(v, prec + 1);
    push_digits(out, &digits[..1]);
    if prec > 0 || alt {
        out.push('.');
    }
    push_digits(out, &digits[1..]);
    push_exponent(out, if upper { 'E' } else { 'e' }, x, 2);
}

/// `n >= 1` significant digits of `v` (zero-padded) and the decimal exponent
/// of the first one, after rounding.
fn significant(v: f64, n: usize) -> (Vec<u8>, i32) {
    let d = Decimal::of(v);
    if d.digits.is_empty() {
        return (vec![0; n], 0);
    }
    let mut x = d.leading_exp();
    let mut r = d.round_to(x - (n as i32 - 1));
    if r.len() > n {
        // 9.99.. rounded up to 10.0..: one more leading digit, last one is 0.
        r.truncate(n);
        x += 1;
    }
    r.resize(n, 0);
    (r, x)
}

fn push_exponent(out: &mut String, letter: char, x: i32, min_digits: usize) {
    out.push(letter);
    out.push(if x < 0 { '-' } else { '+' });
    let s = x.unsigned_abs().to_string();
    for _ in s.len()..min_digits {
        out.push('0');
    }
    out.push_str(&s);
}

/// `%g`: `%e` or `%f` by the exponent C99 7.21.6.1 describes, then (unless
/// `alt`) trailing zeros and a trailing point removed.
pub(super) fn general(out: &mut String, v: f64, prec: usize, alt: bool, upper: bool) {
    let p = prec.max(1);
    let (_, x) = significant(v, p);
    let start = out.len();
    if alt && v != 0.0 && x == p as i32 && Decimal::of(v).leading_exp() == x - 1 {
        // glibc quirk, kept because OSL prints through glibc: when rounding
        // carries a value from %f range (999.5 at %#.3g) into %e range, glibc
        // keeps the %f layout's zero fraction digits: "1.e+03", not the
        // "1.00e+03" of C99. Without '#' the zeros are stripped either way.
        exponential(out, v, 0, true, upper);
        return;
    }
    if (p as i64) > i64::from(x) && x >= -4 {
        fixed(out, v, (p as i64 - 1 - i64::from(x)) as usize, alt);
        if !alt {
            strip_fraction_zeros(out, start);
        }
    } else {
        let mut mantissa = String::new();
        exponential(&mut mantissa, v, p - 1, alt, upper);
        let epos = mantissa.find(['e', 'E']).unwrap_or(mantissa.len());
        let (m, e) = mantissa.split_at(epos);
        let mark = out.len();
        out.push_str(m);
        if !alt {
            strip_fraction_zeros(out, mark);
        }
        out.push_str(e);
    }
}

/// Removes trailing zeros after a decimal point in `out[start..]`, and the
/// point itself if nothing follows it.
fn strip_fraction_zeros(out: &mut String, start: usize) {
    if !out[start..].contains('.') {
        return;
    }
    while out.ends_with('0') {
        out.pop();
    }
    if out.ends_with('.') {
        out.pop();
    }
}

/// `%a`: glibc's hex float. Normal numbers print `0x1.<hex>p<exp>`,
/// subnormals `0x0.<hex>p-1022`; without a precision, as many hex digits as
/// needed; with one, rounded (ties to even) or zero-padded. A carry out of the
/// leading digit is printed as `0x2` (glibc does not renormalise).
/// Writes everything after the `0x` prefix, which the caller owns because C
/// zero-pads between the prefix and the digits.
pub(super) fn hex(out: &mut String, v: f64, prec: Option<usize>, alt: bool, upper: bool) {
    let bits = v.to_bits();
    let biased = ((bits >> 52) & 0x7ff) as i32;
    let mut frac = bits & ((1u64 << 52) - 1);
    let (mut lead, exp) = match (biased, frac) {
        (0, 0) => (0u64, 0),
        (0, _) => (0, -1022),
        _ => (1, biased - 1023),
    };
    let ndigits = match prec {
        Some(p) => p,
        None => {
            let mut n = 13;
            while n > 0 && (frac >> (4 * (13 - n))) & 0xf == 0 {
                n -= 1;
            }
            n
        }
    };
    if ndigits < 13 {
        let drop = 4 * (13 - ndigits) as u32;
        let kept = frac >> drop;
        let rem = frac & ((1u64 << drop) - 1);
        let half = 1u64 << (drop - 1);
        let mut kept = kept;
        let last_odd = if ndigits == 0 {
            lead & 1 == 1
        } else {
            kept & 1 == 1
        };
        if rem > half || (rem == half && last_odd) {
            kept += 1;
            if kept >> (4 * ndigits) != 0 {
                lead += 1;
                kept = 0;
            }
        }
        frac = kept;
    }
    let digit = |d: u64| {
        let c = char::from_digit(d as u32, 16).unwrap_or('0');
        if upper { c.to_ascii_uppercase() } else { c }
    };
    out.push(digit(lead));
    if ndigits > 0 || alt {
        out.push('.');
    }
    let shown = ndigits.min(13);
    for i in 0..shown {
        out.push(digit((frac >> (4 * (shown - 1 - i))) & 0xf));
    }
    for _ in shown..ndigits {
        out.push('0');
    }
    push_exponent(out, if upper { 'P' } else { 'p' }, exp, 1);
}
