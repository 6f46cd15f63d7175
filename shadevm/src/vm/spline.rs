//! OSL's `spline` and `splineinverse` (liboslexec's splineimpl.h): the six bases, the
//! segment arithmetic, and the inverse by OIIO's `invert` (regula falsi, then bisection),
//! each in plain floats or in duals as OSL chooses by the operands' derivatives.

use std::ops::{Add, Mul, Sub};

use super::access::D;

/// A basis: knots consumed per segment and the 4×4 matrix (rows give the cubic's
/// coefficients, highest power first).
pub struct Basis {
    step: usize,
    m: [[f32; 4]; 4],
    constant: bool,
}

const fn b(step: usize, m: [[f32; 4]; 4]) -> Basis {
    Basis {
        step,
        m,
        constant: false,
    }
}

static CATMULL_ROM: Basis = b(
    1,
    [
        [-0.5, 1.5, -1.5, 0.5],
        [1.0, -2.5, 2.0, -0.5],
        [-0.5, 0.0, 0.5, 0.0],
        [0.0, 1.0, 0.0, 0.0],
    ],
);
static BEZIER: Basis = b(
    3,
    [
        [-1.0, 3.0, -3.0, 1.0],
        [3.0, -6.0, 3.0, 0.0],
        [-3.0, 3.0, 0.0, 0.0],
        [1.0, 0.0, 0.0, 0.0],
    ],
);
static BSPLINE: Basis = b(
    1,
    [
        [-1.0 / 6.0, 0.5, -0.5, 1.0 / 6.0],
        [0.5, -1.0, 0.5, 0.0],
        [-0.5, 0.0, 0.5, 0.0],
        [1.0 / 6.0, 4.0 / 6.0, 1.0 / 6.0, 0.0],
    ],
);
static HERMITE: Basis = b(
    2,
    [
        [2.0, 1.0, -2.0, 1.0],
        [-3.0, -2.0, 3.0, -1.0],
        [0.0, 1.0, 0.0, 0.0],
        [1.0, 0.0, 0.0, 0.0],
    ],
);
static LINEAR: Basis = b(
    1,
    [
        [0.0, 0.0, 0.0, 0.0],
        [0.0, 0.0, 0.0, 0.0],
        [0.0, -1.0, 1.0, 0.0],
        [0.0, 1.0, 0.0, 0.0],
    ],
);
static CONSTANT: Basis = Basis {
    step: 1,
    m: [[0.0; 4]; 4],
    constant: true,
};

/// The basis OSL names so; any other name is linear.
pub fn basis(name: &str) -> &'static Basis {
    match name {
        "catmull-rom" => &CATMULL_ROM,
        "bezier" => &BEZIER,
        "bspline" => &BSPLINE,
        "hermite" => &HERMITE,
        "constant" => &CONSTANT,
        _ => &LINEAR,
    }
}

/// The number types OSL evaluates splines in: `float`, or `Dual2<float>` when the result
/// carries derivatives (the operations below are dual.h's).
pub trait Num: Copy + Add<Output = Self> + Sub<Output = Self> + Mul<Output = Self> {
    fn of(v: f32) -> Self;
    fn val(self) -> f32;
    fn scale(self, k: f32) -> Self;
    /// `a / b`: a float division, or dual.h's `a·(1/b)` with its partials.
    fn div(self, b: Self) -> Self;
    /// `clamp(x, 0, 1)`: OIIO's for floats (NaN → 0), dual.h's for duals (NaN passes).
    fn clamp01(self) -> Self;
}

impl Num for f32 {
    fn of(v: f32) -> Self {
        v
    }
    fn val(self) -> f32 {
        self
    }
    fn scale(self, k: f32) -> Self {
        self * k
    }
    fn div(self, b: Self) -> Self {
        self / b
    }
    fn clamp01(self) -> Self {
        let mut v = self;
        if v.is_nan() || v < 0.0 {
            v = 0.0;
        }
        if v > 1.0 {
            v = 1.0;
        }
        v
    }
}

impl Num for D {
    fn of(v: f32) -> Self {
        D::constant(v)
    }
    fn val(self) -> f32 {
        self.val
    }
    fn scale(self, k: f32) -> Self {
        self * k
    }
    fn div(self, b: Self) -> Self {
        let inv = 1.0 / b.val;
        let q = self.val * inv;
        D::new(q, inv * (self.dx - q * b.dx), inv * (self.dy - q * b.dy))
    }
    fn clamp01(self) -> Self {
        if self.val < 0.0 {
            D::constant(0.0)
        } else if self.val > 1.0 {
            D::constant(1.0)
        } else {
            self
        }
    }
}

/// `SplineInterp::evaluate`: `knot(k)` is knot `k` (one component), `count` the knots
/// used (at least 4).
pub fn evaluate<T: Num>(basis: &Basis, x: T, count: usize, knot: impl Fn(usize) -> T) -> T {
    let x = x.clamp01();
    let nsegs = (count as i32 - 4) / basis.step as i32 + 1;
    let x = x.scale(nsegs as f32);
    let mut seg = x.val() as i32;
    if seg < 0 {
        seg = 0;
    }
    if seg > nsegs - 1 {
        seg = nsegs - 1;
    }
    if basis.constant {
        return T::of(knot(seg as usize + 1).val());
    }
    let x = x - T::of(seg as f32);
    let s = seg as usize * basis.step;
    let p = [knot(s), knot(s + 1), knot(s + 2), knot(s + 3)];
    let m = &basis.m;
    let tk = |k: usize| {
        p[0].scale(m[k][0]) + p[1].scale(m[k][1]) + p[2].scale(m[k][2]) + p[3].scale(m[k][3])
    };
    let r = tk(0) * x + tk(1);
    let r = r * x + tk(2);
    r * x + tk(3)
}

/// `SplineInterp::inverse`: the x in [0, 1] where the spline of the float `knots` (the
/// first `count`, at least 4) is `y`; each segment searched in turn by OIIO's `invert`
/// (32 iterations, tolerance 1e-6), the first that brackets `y` answering.
pub fn inverse<T: Num>(basis: &Basis, y: T, knots: &[f32], count: usize) -> T {
    let (lo, hi) = if basis.step == 1 {
        (1, count - 2)
    } else {
        (0, count - 1)
    };
    let increasing = knots[1] < knots[count - 2];
    let yv = y.val();
    if increasing {
        if yv <= knots[lo] {
            return T::of(0.0);
        }
        if yv >= knots[hi] {
            return T::of(1.0);
        }
    } else {
        if yv >= knots[lo] {
            return T::of(0.0);
        }
        if yv <= knots[hi] {
            return T::of(1.0);
        }
    }
    let f = |x: T| evaluate(basis, x, count, |k| T::of(knots[k]));
    let nsegs = (count as i32 - 4) / basis.step as i32 + 1;
    let nseginv = 1.0 / nsegs as f32;
    let mut r0 = T::of(0.0);
    let mut x = T::of(0.0);
    for s in 0..nsegs {
        let r1 = T::of(nseginv * (s + 1) as f32);
        let (found, bracketed) = invert(&f, y, r0, r1, 32, 1.0e-6);
        x = found;
        if bracketed {
            return x;
        }
        r0 = r1;
    }
    x
}

/// OIIO's `invert(func, y, xmin, xmax, maxiters, eps, &brack)`: regula falsi for the first
/// three quarters of the iterations, then bisection; the x found and whether
/// `[xmin, xmax]` brackets `y`.
fn invert<T: Num>(
    func: &impl Fn(T) -> T,
    y: T,
    mut xmin: T,
    mut xmax: T,
    maxiters: i32,
    eps: f32,
) -> (T, bool) {
    let (mut v0, mut v1) = (func(xmin), func(xmax));
    let mut x = xmin;
    let increasing = v0.val() < v1.val();
    let (vmin, vmax) = if increasing { (v0, v1) } else { (v1, v0) };
    let yv = y.val();
    let bracketed = yv >= vmin.val() && yv <= vmax.val();
    if !bracketed {
        let edge = if (yv < vmin.val()) == increasing {
            xmin
        } else {
            xmax
        };
        return (edge, false);
    }
    if (v0 - v1).val().abs() < eps {
        return (x, true);
    }
    let rfiters = (3 * maxiters) / 4;
    for iters in 0..maxiters {
        let t = if iters < rfiters {
            let t = (y - v0).div(v1 - v0);
            if t.val() <= 0.0 || t.val() >= 1.0 {
                T::of(0.5)
            } else {
                t
            }
        } else {
            T::of(0.5)
        };
        // OIIO's lerp: a·(1 − t) + b·t.
        x = xmin * (T::of(1.0) - t) + xmax * t;
        let v = func(x);
        if (v.val() < yv) == increasing {
            xmin = x;
            v0 = v;
        } else {
            xmax = x;
            v1 = v;
        }
        if (xmax - xmin).val().abs() < eps || (v - y).val().abs() < eps {
            return (x, true);
        }
    }
    (x, true)
}
