//! Elementwise float math with OSL's semantics: the "safe" forms OSL compiles to (division
//! by zero gives 0, `sqrt` of a negative 0, `log` clamps to the smallest normal float, `pow`
//! of a negative base and fractional exponent 0, `asin`/`acos` clamp their input), and
//! derivatives by the chain rule, as OSL's `dual.h` does.

use super::inst::{Bin, Tern, Un};
use crate::noise::Dual2;

type D = Dual2<f32>;

pub fn safe_div(a: f32, b: f32) -> f32 {
    if b == 0.0 { 0.0 } else { a / b }
}

fn safe_log(x: f32) -> f32 {
    x.clamp(f32::MIN_POSITIVE, f32::MAX).ln()
}

pub fn safe_pow(x: f32, y: f32) -> f32 {
    if y == 0.0 {
        return 1.0;
    }
    if x == 0.0 {
        return 0.0;
    }
    if x < 0.0 && y != y.floor() {
        return 0.0;
    }
    x.powf(y)
}

fn safe_fmod(a: f32, b: f32) -> f32 {
    if b == 0.0 {
        return 0.0;
    }
    // Integers below 2^24 (cells, counters): the integers' remainder is exactly fmod's,
    // with the dividend's sign (a zero's too), and needs no libm call.
    const EXACT: f32 = 16_777_216.0;
    if a.abs() < EXACT && b.abs() < EXACT {
        let (ai, bi) = (a as i32, b as i32);
        if ai as f32 == a && bi as f32 == b {
            return ((ai % bi) as f32).copysign(a);
        }
    }
    a % b
}

fn sign(x: f32) -> f32 {
    if x < 0.0 {
        -1.0
    } else if x == 0.0 {
        0.0
    } else {
        1.0
    }
}

/// Abramowitz–Stegun 7.1.26 is too coarse for a shading language; this is the
/// Numerical Recipes `erfc` Chebyshev fit (relative error below 1.2e-7).
fn erfc(x: f32) -> f32 {
    let x = x as f64;
    let z = x.abs();
    let t = 1.0 / (1.0 + 0.5 * z);
    let r = t
        * (-z * z - 1.26551223
            + t * (1.00002368
                + t * (0.37409196
                    + t * (0.09678418
                        + t * (-0.18628806
                            + t * (0.27886807
                                + t * (-1.13520398
                                    + t * (1.48851587 + t * (-0.82215223 + t * 0.17087277)))))))))
            .exp();
    (if x >= 0.0 { r } else { 2.0 - r }) as f32
}

/// [`unary`] with the cheap, frequent functions inline (the interpreter's one-value form):
/// the same code for those, a call for the rest.
#[inline(always)]
pub fn unary_fast(f: Un, x: f32) -> f32 {
    match f {
        Un::Neg => -x,
        Un::Abs => x.abs(),
        Un::Floor => crate::noise::floor(x),
        Un::Sqrt => {
            if x >= 0.0 {
                x.sqrt()
            } else {
                0.0
            }
        }
        f => unary(f, x),
    }
}

pub fn unary(f: Un, x: f32) -> f32 {
    match f {
        Un::Neg => -x,
        Un::Abs => x.abs(),
        Un::Sin => x.sin(),
        Un::Cos => x.cos(),
        Un::Tan => x.tan(),
        Un::Asin => x.clamp(-1.0, 1.0).asin(),
        Un::Acos => x.clamp(-1.0, 1.0).acos(),
        Un::Atan => x.atan(),
        Un::Sinh => x.sinh(),
        Un::Cosh => x.cosh(),
        Un::Tanh => x.tanh(),
        Un::Exp => x.exp(),
        Un::Exp2 => x.exp2(),
        Un::Expm1 => x.exp_m1(),
        Un::Log => safe_log(x),
        Un::Log2 => x.clamp(f32::MIN_POSITIVE, f32::MAX).log2(),
        Un::Log10 => x.clamp(f32::MIN_POSITIVE, f32::MAX).log10(),
        Un::Logb => {
            // The unbiased exponent, as C `logb` (OIIO's `safe_logb`: of |x| clamped).
            let a = x.abs().clamp(f32::MIN_POSITIVE, f32::MAX);
            ((a.to_bits() >> 23) as i32 - 127) as f32
        }
        Un::Sqrt => {
            if x >= 0.0 {
                x.sqrt()
            } else {
                0.0
            }
        }
        Un::InverseSqrt => {
            if x > 0.0 {
                1.0 / x.sqrt()
            } else {
                0.0
            }
        }
        Un::Cbrt => x.cbrt(),
        Un::Floor => crate::noise::floor(x),
        Un::Ceil => x.ceil(),
        Un::Round => x.round(),
        Un::Trunc => x.trunc(),
        Un::Sign => sign(x),
        Un::Erf => 1.0 - erfc(x),
        Un::Erfc => erfc(x),
        Un::Degrees => x.to_degrees(),
        Un::Radians => x.to_radians(),
    }
}

/// The derivative of `f` at `x` (0 where OSL gives none: the step functions).
fn unary_slope(f: Un, x: f32, fx: f32) -> f32 {
    match f {
        Un::Neg => -1.0,
        Un::Abs => {
            if x >= 0.0 {
                1.0
            } else {
                -1.0
            }
        }
        Un::Sin => x.cos(),
        Un::Cos => -x.sin(),
        Un::Tan => {
            let c = x.cos();
            1.0 / (c * c)
        }
        Un::Asin => {
            if x.abs() < 1.0 {
                1.0 / (1.0 - x * x).sqrt()
            } else {
                0.0
            }
        }
        Un::Acos => {
            if x.abs() < 1.0 {
                -1.0 / (1.0 - x * x).sqrt()
            } else {
                0.0
            }
        }
        Un::Atan => 1.0 / (1.0 + x * x),
        Un::Sinh => x.cosh(),
        Un::Cosh => x.sinh(),
        Un::Tanh => 1.0 - fx * fx,
        Un::Exp => fx,
        Un::Exp2 => fx * std::f32::consts::LN_2,
        Un::Expm1 => fx + 1.0,
        Un::Log => safe_div(1.0, x),
        Un::Log2 => safe_div(1.0, x * std::f32::consts::LN_2),
        Un::Log10 => safe_div(1.0, x * std::f32::consts::LN_10),
        Un::Sqrt => {
            if x > 0.0 {
                0.5 / fx
            } else {
                0.0
            }
        }
        Un::InverseSqrt => {
            if x > 0.0 {
                -0.5 * fx / x
            } else {
                0.0
            }
        }
        Un::Cbrt => {
            if fx != 0.0 {
                1.0 / (3.0 * fx * fx)
            } else {
                0.0
            }
        }
        Un::Erf => std::f32::consts::FRAC_2_SQRT_PI * (-x * x).exp(),
        Un::Erfc => -std::f32::consts::FRAC_2_SQRT_PI * (-x * x).exp(),
        Un::Degrees => 180.0 / std::f32::consts::PI,
        Un::Radians => std::f32::consts::PI / 180.0,
        Un::Logb | Un::Floor | Un::Ceil | Un::Round | Un::Trunc | Un::Sign => 0.0,
    }
}

pub fn unary_d(f: Un, x: D) -> D {
    let v = unary(f, x.val);
    let s = unary_slope(f, x.val, v);
    D::new(v, s * x.dx, s * x.dy)
}

#[inline]
pub fn binary(f: Bin, a: f32, b: f32) -> f32 {
    match f {
        Bin::Add => a + b,
        Bin::Sub => a - b,
        Bin::Mul => a * b,
        Bin::Div => safe_div(a, b),
        Bin::Fmod => safe_fmod(a, b),
        Bin::Mod => {
            if b == 0.0 {
                0.0
            } else {
                a - b * crate::noise::floor(a / b)
            }
        }
        Bin::Pow => safe_pow(a, b),
        Bin::Atan2 => a.atan2(b),
        Bin::Min => a.min(b),
        Bin::Max => a.max(b),
        Bin::Step => {
            if b < a {
                0.0
            } else {
                1.0
            }
        }
    }
}

pub fn binary_d(f: Bin, a: D, b: D) -> D {
    match f {
        Bin::Add => a + b,
        Bin::Sub => a - b,
        Bin::Mul => a * b,
        Bin::Div => {
            if b.val == 0.0 {
                D::constant(0.0)
            } else {
                let inv = 1.0 / b.val;
                let v = a.val * inv;
                D::new(v, inv * (a.dx - v * b.dx), inv * (a.dy - v * b.dy))
            }
        }
        Bin::Fmod | Bin::Mod => D::new(binary(f, a.val, b.val), a.dx, a.dy),
        Bin::Pow => {
            let v = safe_pow(a.val, b.val);
            let da = b.val * safe_pow(a.val, b.val - 1.0);
            let db = if a.val > 0.0 { v * a.val.ln() } else { 0.0 };
            D::new(v, da * a.dx + db * b.dx, da * a.dy + db * b.dy)
        }
        Bin::Atan2 => {
            let v = a.val.atan2(b.val);
            let den = a.val * a.val + b.val * b.val;
            if den == 0.0 {
                D::constant(v)
            } else {
                let (ca, cb) = (b.val / den, -a.val / den);
                D::new(v, ca * a.dx + cb * b.dx, ca * a.dy + cb * b.dy)
            }
        }
        Bin::Min => {
            if b.val < a.val {
                b
            } else {
                a
            }
        }
        Bin::Max => {
            if b.val > a.val {
                b
            } else {
                a
            }
        }
        Bin::Step => D::constant(binary(f, a.val, b.val)),
    }
}

pub fn ternary(f: Tern, a: f32, b: f32, c: f32) -> f32 {
    match f {
        Tern::Mix => a * (1.0 - c) + b * c,
        Tern::Smoothstep => {
            if c < a {
                0.0
            } else if c >= b {
                1.0
            } else {
                let t = (c - a) / (b - a);
                (3.0 - 2.0 * t) * (t * t)
            }
        }
        Tern::Clamp => a.max(b).min(c),
    }
}

pub fn ternary_d(f: Tern, a: D, b: D, c: D) -> D {
    match f {
        Tern::Mix => a * (D::constant(1.0) - c) + b * c,
        Tern::Smoothstep => {
            if c.val < a.val {
                D::constant(0.0)
            } else if c.val >= b.val {
                D::constant(1.0)
            } else {
                let t = binary_d(Bin::Div, c - a, b - a);
                (D::constant(3.0) - t * 2.0) * (t * t)
            }
        }
        Tern::Clamp => {
            let lo = binary_d(Bin::Max, a, b);
            binary_d(Bin::Min, lo, c)
        }
    }
}

#[cfg(test)]
mod fast_tests {
    use super::*;

    /// fmod's integer path gives libm's bits: signs, zeros, and the values around it.
    #[test]
    fn integer_fmod_equals_libms() {
        let mut vals: Vec<f32> = (-40..=40).map(|k| k as f32 * 0.5).collect();
        vals.extend([
            -0.0,
            16_777_215.0,
            -16_777_215.0,
            16_777_216.0,
            -16_777_217.0,
            1e9,
            f32::NAN,
            f32::INFINITY,
            f32::MIN_POSITIVE,
        ]);
        for &a in &vals {
            for &b in &vals {
                let want = if b == 0.0 { 0.0 } else { a % b };
                assert_eq!(safe_fmod(a, b).to_bits(), want.to_bits(), "fmod({a}, {b})");
            }
        }
    }

    /// The inline forms are `unary`'s, bit for bit.
    #[test]
    fn unary_fast_equals_unary() {
        use Un::*;
        let all = [
            Neg,
            Abs,
            Sin,
            Cos,
            Tan,
            Asin,
            Acos,
            Atan,
            Sinh,
            Cosh,
            Tanh,
            Exp,
            Exp2,
            Expm1,
            Log,
            Log2,
            Log10,
            Logb,
            Sqrt,
            InverseSqrt,
            Cbrt,
            Floor,
            Ceil,
            Round,
            Trunc,
            Sign,
            Erf,
            Erfc,
            Degrees,
            Radians,
        ];
        let xs = [
            0.0f32,
            -0.0,
            0.5,
            -0.5,
            -2.75,
            1e30,
            -1e-40,
            f32::NAN,
            f32::INFINITY,
            f32::NEG_INFINITY,
        ];
        for f in all {
            for x in xs {
                assert_eq!(
                    unary_fast(f, x).to_bits(),
                    unary(f, x).to_bits(),
                    "{f:?} {x}"
                );
            }
        }
    }
}
