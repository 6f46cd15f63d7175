//! Simplex noise against OSL's own: `data/osl_simplex.txt` holds the results of calling
//! liboslnoise 1.14's `simplexnoise1..4` (see `data/gen_osl_simplex.py`) on 1600 points:
//! random, near lattice points, around ±1e5, and with ties between axes. Values must agree
//! bit for bit, gradients up to the sign of a zero (the chain rule here adds `±0` terms).

use glam::Vec3;
use nodal_shadevm::noise::{Dual2, simplex, usimplex, vsimplex};

struct Case {
    dims: usize,
    seed: usize,
    p: [f32; 4],
    value: f32,
    grad: [f32; 4],
}

fn cases() -> Vec<Case> {
    let f = |s: &str| f32::from_bits(u32::from_str_radix(s, 16).unwrap());
    include_str!("data/osl_simplex.txt")
        .lines()
        .map(|line| {
            let w: Vec<&str> = line.split_whitespace().collect();
            Case {
                dims: w[0].parse().unwrap(),
                seed: w[1].parse().unwrap(),
                p: [f(w[2]), f(w[3]), f(w[4]), f(w[5])],
                value: f(w[7]),
                grad: [f(w[8]), f(w[9]), f(w[10]), f(w[11])],
            }
        })
        .collect()
}

/// Value and gradient (through unit input derivatives) for seed `seed`.
fn ours(dims: usize, seed: usize, p: [f32; 4]) -> (f32, [f32; 4]) {
    let d = |v: f32, dx: f32, dy: f32| Dual2::new(v, dx, dy);
    let pick = |r: Dual2<Vec3>| r.component(seed);
    let plain = |r: Vec3| r[seed];
    match dims {
        1 => {
            let r = pick(vsimplex(d(p[0], 1.0, 0.0)));
            assert_eq!(plain(vsimplex(p[0])).to_bits(), r.val.to_bits());
            (r.val, [r.dx, 0.0, 0.0, 0.0])
        }
        2 => {
            let r = pick(vsimplex((d(p[0], 1.0, 0.0), d(p[1], 0.0, 1.0))));
            assert_eq!(plain(vsimplex((p[0], p[1]))).to_bits(), r.val.to_bits());
            (r.val, [r.dx, r.dy, 0.0, 0.0])
        }
        3 => {
            let v = Vec3::new(p[0], p[1], p[2]);
            let a = pick(vsimplex(Dual2::new(v, Vec3::X, Vec3::Y)));
            let b = pick(vsimplex(Dual2::new(v, Vec3::Z, Vec3::ZERO)));
            assert_eq!(plain(vsimplex(v)).to_bits(), a.val.to_bits());
            (a.val, [a.dx, a.dy, b.dx, 0.0])
        }
        _ => {
            let v = Vec3::new(p[0], p[1], p[2]);
            let a = pick(vsimplex((
                Dual2::new(v, Vec3::X, Vec3::Y),
                d(p[3], 0.0, 0.0),
            )));
            let b = pick(vsimplex((
                Dual2::new(v, Vec3::Z, Vec3::ZERO),
                d(p[3], 0.0, 1.0),
            )));
            assert_eq!(plain(vsimplex((v, p[3]))).to_bits(), a.val.to_bits());
            (a.val, [a.dx, a.dy, b.dx, b.dy])
        }
    }
}

#[test]
fn simplex_equals_liboslnoise_bit_for_bit() {
    let cases = cases();
    assert_eq!(cases.len(), 1600);
    let mut mismatches = Vec::new();
    for c in &cases {
        let (v, g) = ours(c.dims, c.seed, c.p);
        let value_ok = v.to_bits() == c.value.to_bits();
        let grad_ok = (0..c.dims).all(|k| g[k] == c.grad[k]);
        if !(value_ok && grad_ok) {
            mismatches.push(format!(
                "{}D seed {} at {:?}: ({v:e}, {g:?}) but OSL ({:e}, {:?})",
                c.dims, c.seed, c.p, c.value, c.grad
            ));
        }
    }
    assert!(
        mismatches.is_empty(),
        "{} of {} differ:\n{}",
        mismatches.len(),
        cases.len(),
        mismatches[..mismatches.len().min(20)].join("\n")
    );
}

#[test]
fn usimplex_is_osls_affine_map_of_simplex() {
    for c in cases().iter().filter(|c| c.seed == 0 && c.dims == 2) {
        let p = (c.p[0], c.p[1]);
        assert_eq!(usimplex(p), 0.5 * (simplex(p) + 1.0));
        let dp = (Dual2::new(c.p[0], 1.0, 0.0), Dual2::new(c.p[1], 0.0, 1.0));
        let u = usimplex(dp);
        assert_eq!(u.dx, 0.5 * c.grad[0]);
        assert_eq!(u.dy, 0.5 * c.grad[1]);
    }
}
