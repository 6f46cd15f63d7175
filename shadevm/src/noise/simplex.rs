//! OSL's simplex noise, signed, on 1–4 dimensions, with its analytic gradient.
//!
//! This is Stefan Gustavson's `sdnoise1234` as OSL adapted it: the permutation table is
//! replaced by the lookup3 hash (so the noise does not repeat), a seed selects independent
//! noises for the components of vector results, and the scales (0.36, 64, 68, 54) make the
//! range about [-1, 1]. The arithmetic follows OSL's operation by operation.

use super::hash::{bjfinal, floorfrac, ifloor};

fn scramble(v0: u32, v1: u32, v2: u32) -> u32 {
    bjfinal(v0, v1, v2 ^ 0xdead_beef)
}

fn grad1(i: i32, seed: u32) -> f32 {
    let h = scramble(i as u32, seed, 0);
    let g = 1.0 + (h & 7) as f32;
    if h & 8 != 0 { -g } else { g }
}

const GRAD2: [[f32; 2]; 8] = [
    [-1.0, -1.0],
    [1.0, 0.0],
    [-1.0, 0.0],
    [1.0, 1.0],
    [-1.0, 1.0],
    [0.0, -1.0],
    [0.0, 1.0],
    [1.0, -1.0],
];

/// The twelve cube-edge midpoints, four of them repeated to fill sixteen slots.
const GRAD3: [[f32; 3]; 16] = [
    [1.0, 0.0, 1.0],
    [0.0, 1.0, 1.0],
    [-1.0, 0.0, 1.0],
    [0.0, -1.0, 1.0],
    [1.0, 0.0, -1.0],
    [0.0, 1.0, -1.0],
    [-1.0, 0.0, -1.0],
    [0.0, -1.0, -1.0],
    [1.0, -1.0, 0.0],
    [1.0, 1.0, 0.0],
    [-1.0, 1.0, 0.0],
    [-1.0, -1.0, 0.0],
    [1.0, 0.0, 1.0],
    [-1.0, 0.0, 1.0],
    [0.0, 1.0, -1.0],
    [0.0, -1.0, -1.0],
];

/// The 32 tesseract-edge midpoints: entry `8z + s` has its zero on axis `z`, and bits 2, 1
/// and 0 of `s` make the remaining three axes, in order, negative.
const GRAD4: [[f32; 4]; 32] = {
    let mut t = [[0.0f32; 4]; 32];
    let mut e = 0;
    while e < 32 {
        let zero = e / 8;
        let mut axis = 0;
        let mut bit = 2i32;
        while axis < 4 {
            if axis != zero {
                t[e][axis] = if (e >> bit) & 1 == 1 { -1.0 } else { 1.0 };
                bit -= 1;
            }
            axis += 1;
        }
        e += 1;
    }
    t
};

fn grad2(i: i32, j: i32, seed: u32) -> [f32; 2] {
    GRAD2[(scramble(i as u32, j as u32, seed) & 7) as usize]
}

fn grad3(i: i32, j: i32, k: i32, seed: u32) -> [f32; 3] {
    let h = scramble(i as u32, j as u32, scramble(k as u32, seed, 0));
    GRAD3[(h & 15) as usize]
}

fn grad4(i: i32, j: i32, k: i32, l: i32, seed: u32) -> [f32; 4] {
    let h = scramble(i as u32, j as u32, scramble(k as u32, l as u32, seed));
    GRAD4[(h & 31) as usize]
}

/// A corner's falloff `0.5 - r²` (or `1 - r²` in 1D) with its non-finite values, which come
/// only from non-finite or astronomically large inputs, replaced by a negative number. Such a
/// corner contributes nothing either way; OSL would then compute its zero contribution to the
/// derivative as `0 * -inf` and return NaN.
fn falloff(t: f32) -> f32 {
    if t.is_finite() { t } else { -1.0 }
}

/// Simplex noise at `p` (1–4 coordinates) with `seed`, and, when `deriv`, its gradient
/// (entries past `p.len()` are 0).
///
/// A non-finite coordinate gives 0 with a zero gradient. OSL's value there is 0 as well (no
/// corner is in reach), but its gradient is NaN.
pub(crate) fn simplex(p: &[f32], seed: u32, deriv: bool) -> (f32, [f32; 4]) {
    if p.iter().any(|c| !c.is_finite()) {
        return (0.0, [0.0; 4]);
    }
    match p.len() {
        1 => simplex1(p[0], seed, deriv),
        2..=4 => simplex_n(p, seed, deriv),
        _ => unreachable!("noise domains have 1 to 4 dimensions"),
    }
}

fn simplex1(x: f32, seed: u32, deriv: bool) -> (f32, [f32; 4]) {
    // OSL: ifloor and x - i0; floorfrac also keeps saturated inputs finite.
    let (i0, x0) = floorfrac(x);
    let i1 = i0.wrapping_add(1);
    let x1 = x0 - 1.0;

    let x20 = x0 * x0;
    let t0 = 1.0 - x20;
    let t20 = t0 * t0;
    let t40 = t20 * t20;
    let gx0 = grad1(i0, seed);
    let n0 = t40 * gx0 * x0;

    let x21 = x1 * x1;
    let t1 = 1.0 - x21;
    let t21 = t1 * t1;
    let t41 = t21 * t21;
    let gx1 = grad1(i1, seed);
    let n1 = t41 * gx1 * x1;

    const SCALE: f32 = 0.36;
    let mut g = [0.0; 4];
    if deriv {
        let mut d = t20 * t0 * gx0 * x20;
        d += t21 * t1 * gx1 * x21;
        d *= -8.0;
        d += t40 * gx0 + t41 * gx1;
        d *= SCALE;
        g[0] = d;
    }
    (SCALE * (n0 + n1), g)
}

/// Skew factor F, unskew factor G and output scale for 2, 3 and 4 dimensions, as float
/// literals of OSL's decimal constants.
fn constants(n: usize) -> (f32, f32, f32) {
    // OSL writes them as double literals stored in floats: round through f64 the same way.
    match n {
        2 => (0.366025403f64 as f32, 0.211324865f64 as f32, 64.0),
        3 => (0.333333333f64 as f32, 0.166666667f64 as f32, 68.0),
        _ => (0.309016994f64 as f32, 0.138196601f64 as f32, 54.0),
    }
}

/// Integer offsets of the simplex's corners 1 to n-1 from its origin corner: the corner
/// numbered c steps the c axes with the largest offsets.
fn corner_steps(x0: &[f32]) -> [[i32; 4]; 4] {
    let n = x0.len();
    // rank[d]: how many other coordinates d beats. OSL's 2D test and 4D table compare with
    // `>`, so a tie goes to the later axis; its 3D branches compare with `>=`, so there a tie
    // goes to the earlier one.
    let ties_to_first = n == 3;
    let mut rank = [0i32; 4];
    for a in 0..n {
        for b in a + 1..n {
            let a_wins = if ties_to_first {
                x0[a] >= x0[b]
            } else {
                x0[a] > x0[b]
            };
            if a_wins {
                rank[a] += 1;
            } else {
                rank[b] += 1;
            }
        }
    }
    let mut steps = [[0i32; 4]; 4];
    for (c, s) in steps.iter_mut().enumerate().take(n).skip(1) {
        for d in 0..n {
            s[d] = (rank[d] >= (n - c) as i32) as i32;
        }
    }
    steps
}

fn dot(g: &[f32], d: &[f32]) -> f32 {
    let mut s = g[0] * d[0];
    for k in 1..g.len() {
        s += g[k] * d[k];
    }
    s
}

fn simplex_n(p: &[f32], seed: u32, deriv: bool) -> (f32, [f32; 4]) {
    let n = p.len();
    let (f, g, scale) = constants(n);

    // Skew to find the simplex cell.
    let mut sum = p[0];
    for &c in &p[1..] {
        sum += c;
    }
    let s = sum * f;
    let mut cell = [0i32; 4];
    for d in 0..n {
        cell[d] = ifloor(p[d] + s);
    }
    let mut isum = cell[0];
    for &c in &cell[1..n] {
        isum = isum.wrapping_add(c);
    }
    let unskew = isum as f32 * g;
    // Unskew the cell origin and measure from it.
    let mut x0 = [0.0f32; 4];
    for d in 0..n {
        x0[d] = p[d] - (cell[d] as f32 - unskew);
    }

    let steps = corner_steps(&x0[..n]);
    // Offsets from corner c: x0 - step + c*G; the last corner steps every axis by one.
    let mut offset = [[0.0f32; 4]; 5];
    offset[0] = x0;
    for c in 1..=n {
        let gc = if c == 1 { g } else { c as f32 * g };
        for d in 0..n {
            let step = if c == n { 1.0 } else { steps[c][d] as f32 };
            offset[c][d] = x0[d] - step + gc;
        }
    }

    let mut value = 0.0f32;
    let mut t = [0.0f32; 5];
    let mut t2 = [0.0f32; 5];
    let mut t4 = [0.0f32; 5];
    let mut grads = [[0.0f32; 4]; 5];
    for c in 0..=n {
        let o = &offset[c][..n];
        let mut tc = 0.5 - o[0] * o[0];
        for &k in &o[1..] {
            tc -= k * k;
        }
        let tc = falloff(tc);
        t[c] = tc;
        let mut contribution = 0.0;
        if tc >= 0.0 {
            let mut corner = [0i32; 4];
            for d in 0..n {
                let step = if c == n { 1 } else { steps[c][d] };
                corner[d] = cell[d].wrapping_add(step);
            }
            grads[c] = corner_gradient(&corner[..n], seed);
            t2[c] = tc * tc;
            t4[c] = t2[c] * t2[c];
            contribution = t4[c] * dot(&grads[c][..n], o);
        }
        value = if c == 0 {
            contribution
        } else {
            value + contribution
        };
    }

    let mut grad = [0.0; 4];
    if deriv {
        for c in 0..=n {
            let temp = t2[c] * t[c] * dot(&grads[c][..n], &offset[c][..n]);
            for d in 0..n {
                let term = temp * offset[c][d];
                grad[d] = if c == 0 { term } else { grad[d] + term };
            }
        }
        for (d, gd) in grad.iter_mut().enumerate().take(n) {
            *gd *= -8.0;
            let mut linear = t4[0] * grads[0][d];
            for c in 1..=n {
                linear += t4[c] * grads[c][d];
            }
            *gd += linear;
            *gd *= scale;
        }
    }
    (scale * value, grad)
}

fn corner_gradient(corner: &[i32], seed: u32) -> [f32; 4] {
    let mut out = [0.0; 4];
    match *corner {
        [i, j] => out[..2].copy_from_slice(&grad2(i, j, seed)),
        [i, j, k] => out[..3].copy_from_slice(&grad3(i, j, k, seed)),
        [i, j, k, l] => out = grad4(i, j, k, l, seed),
        _ => unreachable!("simplex corners have 2 to 4 coordinates"),
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn grad4_is_the_tesseract_edge_set() {
        let mut seen = std::collections::HashSet::new();
        for g in GRAD4 {
            assert_eq!(g.iter().filter(|c| **c == 0.0).count(), 1);
            assert_eq!(g.iter().filter(|c| c.abs() == 1.0).count(), 3);
            assert!(seen.insert(g.map(f32::to_bits)));
        }
        assert_eq!(GRAD4[0], [0.0, 1.0, 1.0, 1.0]);
        assert_eq!(GRAD4[1], [0.0, 1.0, 1.0, -1.0]);
        assert_eq!(GRAD4[12], [-1.0, 0.0, 1.0, 1.0]);
        assert_eq!(GRAD4[31], [-1.0, -1.0, -1.0, 0.0]);
    }

    #[test]
    fn corner_steps_walk_from_the_largest_coordinate() {
        // x > z > y: the second corner steps x, the third x and z.
        let s = corner_steps(&[0.5f32, 0.1, 0.3]);
        assert_eq!(s[1][..3], [1, 0, 0]);
        assert_eq!(s[2][..3], [1, 0, 1]);
        // 2D ties go to y, as OSL's `x0 > y0` test does; 3D ties to the earlier axis.
        assert_eq!(corner_steps(&[0.2f32, 0.2])[1][..2], [0, 1]);
        assert_eq!(corner_steps(&[0.2f32, 0.2, 0.2])[1][..3], [1, 0, 0]);
        assert_eq!(corner_steps(&[0.2f32, 0.2, 0.2])[2][..3], [1, 1, 0]);
        // 4D: w > y > x > z.
        let s = corner_steps(&[0.2f32, 0.3, 0.1, 0.4]);
        assert_eq!(s[1], [0, 0, 0, 1]);
        assert_eq!(s[2], [0, 1, 0, 1]);
        assert_eq!(s[3], [1, 1, 0, 1]);
        // NaN compares false everywhere: OSL's table entry 0, ranks 0,1,2,3.
        let s = corner_steps(&[f32::NAN; 4]);
        assert_eq!(s[1], [0, 0, 0, 1]);
        assert_eq!(s[3], [0, 1, 1, 1]);
    }

    #[test]
    fn one_dimensional_simplex_vanishes_on_the_lattice() {
        for i in -5..5 {
            assert_eq!(simplex(&[i as f32], 0, false).0, 0.0);
        }
    }
}
