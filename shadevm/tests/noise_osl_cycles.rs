//! Every noise against OSL 1.14.7 as Cycles runs it: `data/osl_noise.txt` is what a shader
//! printed (see `data/gen_osl_noise.py`) for 40 points in each of the four domains: float and
//! colour results of "perlin", "uperlin", "cell", "hash", "simplex" and "usimplex", their
//! periodic forms, and value plus derivatives of the Perlin and simplex noises.
//!
//! Values and derivatives must agree bit for bit (with `==`, so +0 equals -0). That pins the
//! blend order of OSL's SIMD Perlin code, which differs between 3D, 4D and 4D with
//! derivatives; any other order fails here by hundreds of ulp.

use glam::Vec3;
use nodal_shadevm::noise::{Dual2, NameSource, NoiseKind, Vector};

struct Line {
    tag: String,
    dims: usize,
    kind: NoiseKind,
    inputs: Vec<f32>,
    outputs: Vec<f32>,
}

fn lines() -> Vec<Line> {
    include_str!("data/osl_noise.txt")
        .lines()
        .map(|l| {
            let (head, out) = l.split_once(" | ").unwrap();
            let mut w = head.split_whitespace();
            let tag = w.next().unwrap().to_string();
            let dims = w.next().unwrap().parse().unwrap();
            let kind = NoiseKind::resolve(w.next().unwrap(), false, NameSource::Constant).unwrap();
            let f = |s: &str| s.parse::<f32>().unwrap();
            Line {
                tag,
                dims,
                kind,
                inputs: w.map(f).collect(),
                outputs: out.split_whitespace().map(f).collect(),
            }
        })
        .collect()
}

/// Plain results: the float and the three colour components.
fn plain(l: &Line) -> [f32; 4] {
    let i = &l.inputs;
    let p = Vec3::new(i[0], i[1], i[2]);
    let periodic = l.tag == "PP";
    // Periodic lines carry four period components after the four coordinates.
    let per = if periodic {
        Vec3::new(i[4], i[5], i[6])
    } else {
        Vec3::ZERO
    };
    fn join(f: f32, v: Vec3) -> [f32; 4] {
        [f, v.x, v.y, v.z]
    }
    let k = l.kind;
    match (l.dims, periodic) {
        (1, false) => join(k.eval(i[0]), k.eval_vector(i[0])),
        (2, false) => join(k.eval((i[0], i[1])), k.eval_vector((i[0], i[1]))),
        (3, false) => join(k.eval(p), k.eval_vector(p)),
        (4, false) => join(k.eval((p, i[3])), k.eval_vector((p, i[3]))),
        (1, true) => join(
            k.eval_periodic(i[0], per.x).unwrap(),
            k.eval_periodic_vector(i[0], per.x).unwrap(),
        ),
        (2, true) => {
            let (x, pp) = ((i[0], i[1]), (per.x, per.y));
            join(
                k.eval_periodic(x, pp).unwrap(),
                k.eval_periodic_vector(x, pp).unwrap(),
            )
        }
        (3, true) => join(
            k.eval_periodic(p, per).unwrap(),
            k.eval_periodic_vector(p, per).unwrap(),
        ),
        _ => {
            let (x, pp) = ((p, i[3]), (per, i[7]));
            join(
                k.eval_periodic(x, pp).unwrap(),
                k.eval_periodic_vector(x, pp).unwrap(),
            )
        }
    }
}

/// Results with derivatives: (val, dx, dy) of the float, then of each colour component.
fn dual(l: &Line) -> [f32; 12] {
    let i = &l.inputs;
    let d = |k: usize| Dual2::new(i[3 * k], i[3 * k + 1], i[3 * k + 2]);
    let p = Dual2::from_components([d(0), d(1), d(2)]);
    let per = &i[12..];
    let k = l.kind;
    fn join(f: Dual2<f32>, v: Vector<Dual2<f32>>) -> [f32; 12] {
        let mut r = [
            f.val, f.dx, f.dy, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0,
        ];
        for c in 0..3 {
            r[3 + 3 * c] = v.val[c];
            r[4 + 3 * c] = v.dx[c];
            r[5 + 3 * c] = v.dy[c];
        }
        r
    }
    let pv = if per.is_empty() {
        Vec3::ZERO
    } else {
        Vec3::new(per[0], per[1], per[2])
    };
    match (l.dims, l.tag == "DP") {
        (1, false) => join(k.eval(d(0)), k.eval_vector(d(0))),
        (2, false) => join(k.eval((d(0), d(1))), k.eval_vector((d(0), d(1)))),
        (3, false) => join(k.eval(p), k.eval_vector(p)),
        (4, false) => join(k.eval((p, d(3))), k.eval_vector((p, d(3)))),
        (1, true) => join(
            k.eval_periodic(d(0), pv.x).unwrap(),
            k.eval_periodic_vector(d(0), pv.x).unwrap(),
        ),
        (2, true) => {
            let (x, pp) = ((d(0), d(1)), (pv.x, pv.y));
            join(
                k.eval_periodic(x, pp).unwrap(),
                k.eval_periodic_vector(x, pp).unwrap(),
            )
        }
        (3, true) => join(
            k.eval_periodic(p, pv).unwrap(),
            k.eval_periodic_vector(p, pv).unwrap(),
        ),
        _ => {
            let (x, pp) = ((p, d(3)), (pv, per[3]));
            join(
                k.eval_periodic(x, pp).unwrap(),
                k.eval_periodic_vector(x, pp).unwrap(),
            )
        }
    }
}

fn ulps(a: f32, b: f32) -> u32 {
    if a == b {
        return 0;
    }
    let key = |x: f32| {
        let b = x.to_bits() as i32;
        if b < 0 { i32::MIN - b } else { b }
    };
    key(a).abs_diff(key(b))
}

#[test]
fn every_noise_equals_osl_in_cycles() {
    let lines = lines();
    assert_eq!(lines.len(), 3506);
    let mut bad = Vec::new();
    let mut worst = [0u32; 2];
    for l in &lines {
        let (ours, n): (Vec<f32>, usize) = if l.tag.starts_with('P') {
            (plain(l).to_vec(), 4)
        } else {
            (dual(l).to_vec(), 12)
        };
        assert_eq!(l.outputs.len(), n);
        for (k, (a, b)) in ours.iter().zip(&l.outputs).enumerate() {
            let is_value = l.tag.starts_with('P') || k % 3 == 0;
            let u = ulps(*a, *b);
            worst[!is_value as usize] = worst[!is_value as usize].max(u);
            if u > 0 {
                bad.push(format!(
                    "{} {}D {:?} output {k}: {a:e} vs OSL {b:e} ({u} ulp) inputs {:?}",
                    l.tag, l.dims, l.kind, l.inputs
                ));
            }
        }
    }
    assert!(
        bad.is_empty(),
        "{} mismatches (worst value {} ulp, derivative {} ulp):\n{}",
        bad.len(),
        worst[0],
        worst[1],
        bad[..bad.len().min(30)].join("\n")
    );
}
