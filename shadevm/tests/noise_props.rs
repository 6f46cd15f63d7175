//! Properties of the noise functions: ranges, periodicity, determinism, continuity,
//! derivatives against finite differences, and finiteness for every input.

use glam::Vec3;
use nodal_shadevm::noise::*;
use proptest::prelude::*;

/// Coordinates in a range where neighbouring cells and both signs are exercised.
fn coord() -> impl Strategy<Value = f32> {
    -100.0f32..100.0
}

/// Any float, including NaN, infinities, subnormals and the extremes.
fn any_f32() -> impl Strategy<Value = f32> {
    prop_oneof![
        any::<f32>(),
        Just(f32::NAN),
        Just(f32::INFINITY),
        Just(f32::NEG_INFINITY),
        Just(f32::MAX),
        Just(f32::MIN),
        Just(2_147_483_648.0f32),
        Just(-2_147_483_904.0f32),
        Just(-0.0f32),
    ]
}

/// A point on a 1/64 grid: sums with small integers stay exact, so periodicity can be
/// checked with `==`.
fn grid() -> impl Strategy<Value = f32> {
    (-2048i32..2048).prop_map(|i| i as f32 / 64.0)
}

/// Every float-valued noise of every domain at one 4D point.
fn all_noises(p: [f32; 4]) -> Vec<(String, f32)> {
    let v = Vec3::new(p[0], p[1], p[2]);
    let mut out = Vec::new();
    let mut push = |name: &str, d: usize, x: f32| out.push((format!("{name} {d}D"), x));
    macro_rules! each_domain {
        ($f:ident) => {
            push(stringify!($f), 1, $f(p[0]));
            push(stringify!($f), 2, $f((p[0], p[1])));
            push(stringify!($f), 3, $f(v));
            push(stringify!($f), 4, $f((v, p[3])));
        };
    }
    each_domain!(snoise);
    each_domain!(noise);
    each_domain!(cellnoise);
    each_domain!(hashnoise);
    each_domain!(simplex);
    each_domain!(usimplex);
    out
}

/// Exact bounds of |snoise| per dimension. The gradient sets and OSL's scales give 1.0 in
/// 1D and 0.99980 in 2D, but 1.01766 in 3D and 1.28103 in 4D: the sup over points and
/// per-corner gradient choices, computed on a grid of the unit cell (see
/// `perlin_exceeds_one_in_3d` for a point that reaches 1.0168).
const PERLIN_BOUND: [f32; 4] = [1.0, 1.0, 1.0177, 1.2811];

proptest! {
    #[test]
    fn ranges(a in coord(), b in coord(), c in coord(), d in coord()) {
        let v = Vec3::new(a, b, c);
        let s = [snoise(a), snoise((a, b)), snoise(v), snoise((v, d))];
        for (k, s) in s.iter().enumerate() {
            prop_assert!(s.abs() <= PERLIN_BOUND[k], "snoise {}D = {s}", k + 1);
        }
        for (name, x) in all_noises([a, b, c, d]) {
            match name.split(' ').next().unwrap() {
                "snoise" => {}
                "simplex" => prop_assert!((-1.0..=1.0).contains(&x), "{name} = {x}"),
                "noise" if !name.starts_with("noise 1") && !name.starts_with("noise 2") => {
                    // 0.5 * (s + 1) with s bounded as above.
                    prop_assert!(x.abs() <= 1.15, "{name} = {x}")
                }
                _ => prop_assert!((0.0..=1.0).contains(&x), "{name} = {x}"),
            }
        }
        for r in [vsnoise(v), vnoise(v), vcellnoise(v), vhashnoise(v), vsimplex(v), vusimplex(v)] {
            prop_assert!(r.is_finite());
        }
        for r in [vcellnoise((v, d)), vhashnoise((a, b)), vusimplex(a)] {
            prop_assert!(r.cmpge(Vec3::ZERO).all() && r.cmple(Vec3::ONE).all(), "{r}");
        }
    }

    #[test]
    fn finite_for_every_input(a in any_f32(), b in any_f32(), c in any_f32(), d in any_f32()) {
        for (name, x) in all_noises([a, b, c, d]) {
            prop_assert!(x.is_finite(), "{name}({a}, {b}, {c}, {d}) = {x}");
        }
        let v = Vec3::new(a, b, c);
        for r in [vsnoise((v, d)), vnoise(a), vsimplex((a, b)), vusimplex(v)] {
            prop_assert!(r.is_finite(), "{r}");
        }
        prop_assert!(psnoise((v, d), (Vec3::new(b, c, d), a)).is_finite());
        prop_assert!(pnoise((a, b), (c, d)).is_finite());
        prop_assert!(vpcellnoise(v, Vec3::new(d, a, b)).is_finite());
        prop_assert!(phashnoise((v, d), (v, b)).is_finite());
        // Derivatives stay finite when the input derivatives are.
        let dual = |x: f32| Dual2::new(x, 1.0, -0.5);
        let dv = Dual2::new(v, Vec3::new(1.0, 0.25, -2.0), Vec3::new(0.0, 1.0, 0.5));
        for r in [snoise((dv, dual(d))), noise(dual(a)), simplex((dv, dual(d))), simplex(dual(a)),
                  usimplex((dual(a), dual(b))), snoise((dual(a), dual(b)))] {
            prop_assert!(r.val.is_finite() && r.dx.is_finite() && r.dy.is_finite(), "{r:?}");
        }
        let r = vsnoise(dv);
        prop_assert!(r.val.is_finite() && r.dx.is_finite() && r.dy.is_finite(), "{r:?}");
    }

    #[test]
    fn periodic_perlin_repeats_exactly(
        x in grid(), y in grid(), z in grid(), w in grid(),
        per in prop::array::uniform4(1u8..9),
        k in prop::array::uniform4(-3i32..4),
    ) {
        let p = per.map(f32::from);
        let s = [0, 1, 2, 3].map(|i| k[i] as f32 * p[i]);
        let v = Vec3::new(x, y, z);
        let pv = Vec3::new(p[0], p[1], p[2]);
        let vs = v + Vec3::new(s[0], s[1], s[2]);
        prop_assert_eq!(psnoise(x + s[0], p[0]), psnoise(x, p[0]));
        prop_assert_eq!(pnoise((x + s[0], y + s[1]), (p[0], p[1])), pnoise((x, y), (p[0], p[1])));
        prop_assert_eq!(psnoise(vs, pv), psnoise(v, pv));
        prop_assert_eq!(pnoise((vs, w + s[3]), (pv, p[3])), pnoise((v, w), (pv, p[3])));
        prop_assert_eq!(vpsnoise((vs, w + s[3]), (pv, p[3])), vpsnoise((v, w), (pv, p[3])));
        prop_assert_eq!(vpnoise(x + s[0], p[0]), vpnoise(x, p[0]));
        prop_assert_eq!(pcellnoise((vs, w + s[3]), (pv, p[3])), pcellnoise((v, w), (pv, p[3])));
        prop_assert_eq!(vpcellnoise((x + s[0], y + s[1]), (p[0], p[1])),
                        vpcellnoise((x, y), (p[0], p[1])));
        prop_assert_eq!(phashnoise(vs, pv), phashnoise(v, pv));
        prop_assert_eq!(vphashnoise(x + s[0], p[0]), vphashnoise(x, p[0]));
        // Derivatives repeat too.
        let dx = |x: f32| Dual2::new(x, 1.0, 0.0);
        prop_assert_eq!(psnoise(dx(x + s[0]), p[0]), psnoise(dx(x), p[0]));
    }

    #[test]
    fn periods_floor_and_zero_means_one(x in grid(), y in grid(), z in grid(), frac in 0.0f32..0.99) {
        let v = Vec3::new(x, y, z);
        // A period is floored; anything below 1 (0, negatives) is 1, never "off".
        for bad in [0.0, -3.0, 0.5] {
            prop_assert_eq!(psnoise(v, Vec3::splat(bad)), psnoise(v, Vec3::ONE));
            prop_assert_eq!(pnoise(x, bad), pnoise(x, 1.0));
            prop_assert_eq!(pcellnoise((x, y), (bad, bad)), pcellnoise((x, y), (1.0, 1.0)));
            prop_assert_eq!(phashnoise(v, Vec3::splat(bad)), phashnoise(v, Vec3::ONE));
        }
        // A NaN period is 1 for Perlin noise (its integer conversion saturates below 1) but
        // makes the wrapped coordinate NaN for cell noise, whose cell is then i32::MIN.
        prop_assert_eq!(psnoise(v, Vec3::splat(f32::NAN)), psnoise(v, Vec3::ONE));
        prop_assert_eq!(pcellnoise(x, f32::NAN), cellnoise(f32::NAN));
        prop_assert_eq!(psnoise(v, Vec3::splat(3.0 + frac)), psnoise(v, Vec3::splat(3.0)));
        prop_assert_eq!(psnoise(x + 1.0, 1.0), psnoise(x, 1.0));
    }

    #[test]
    fn periodic_equals_plain_inside_the_first_period(
        x in 0.0f32..15.0, y in 0.0f32..15.0, z in 0.0f32..15.0, w in 0.0f32..15.0,
    ) {
        // Lattice corners 0..=15 lie inside a period of 16, so nothing wraps.
        let v = Vec3::new(x, y, z);
        let p = Vec3::splat(16.0);
        prop_assert_eq!(psnoise((v, w), (p, 16.0)), snoise((v, w)));
        prop_assert_eq!(vpnoise((x, y), (16.0, 16.0)), vnoise((x, y)));
        prop_assert_eq!(pcellnoise(v, p), cellnoise(v));
        prop_assert_eq!(phashnoise((v, w), (p, 16.0)), hashnoise((v, w)));
    }

    #[test]
    fn deterministic_and_consistent(a in coord(), b in coord(), c in coord(), d in coord()) {
        let first = all_noises([a, b, c, d]);
        let again = all_noises([a, b, c, d]);
        for ((n, x), (_, y)) in first.iter().zip(&again) {
            prop_assert_eq!(x.to_bits(), y.to_bits(), "{}", n);
        }
        let v = Vec3::new(a, b, c);
        // The x component of vector Perlin and simplex noise is the float noise.
        prop_assert_eq!(vsnoise((v, d)).x, snoise((v, d)));
        prop_assert_eq!(vsnoise(a).x, snoise(a));
        prop_assert_eq!(vnoise((a, b)).x, noise((a, b)));
        prop_assert_eq!(vsimplex(v).x, simplex(v));
        prop_assert_eq!(vusimplex((v, d)).x, usimplex((v, d)));
        // Carrying derivatives does not change values, except in the last bits of 4D Perlin
        // noise, which OSL blends in another order when it carries derivatives. Cell and
        // hash derivatives are zero.
        let dv = Dual2::new(v, Vec3::X, Vec3::Y);
        let dd = Dual2::new(d, 0.5, 0.25);
        prop_assert!((snoise((dv, dd)).val - snoise((v, d))).abs() <= 4.0 * f32::EPSILON);
        prop_assert_eq!(snoise(dv).val, snoise(v));
        prop_assert_eq!(snoise((Dual2::new(a, 1.0, 0.0), Dual2::new(b, 0.0, 1.0))).val, snoise((a, b)));
        prop_assert_eq!(noise(dv).val, noise(v));
        prop_assert_eq!(simplex((dv, dd)).val, simplex((v, d)));
        prop_assert_eq!(vsnoise(dv).val, vsnoise(v));
        prop_assert_eq!(cellnoise((dv, dd)), Dual2::<f32>::constant(cellnoise((v, d))));
        prop_assert_eq!(vhashnoise(dv), Dual2::<Vec3>::constant(vhashnoise(v)));
        // Name dispatch is the same function.
        prop_assert_eq!(noise_by_name("perlin", v), Ok(snoise(v)));
        prop_assert_eq!(noise_by_name("uperlin", (a, b)), Ok(noise((a, b))));
        prop_assert_eq!(noise_by_name("cell", (v, d)), Ok(cellnoise((v, d))));
        prop_assert_eq!(vnoise_by_name("hash", a), Ok(vhashnoise(a)));
        prop_assert_eq!(vnoise_by_name("usimplex", dv), Ok(vusimplex(dv)));
        prop_assert_eq!(pnoise_by_name("snoise", v, Vec3::splat(4.0)), Ok(psnoise(v, Vec3::splat(4.0))));
    }

    #[test]
    fn continuous(a in coord(), b in coord(), c in coord(), d in coord(),
                  dir in prop::array::uniform4(-1.0f32..1.0)) {
        // |gradient| stays below about 12 for every noise and dimension; a step of 1e-3
        // therefore moves the value by well under 0.05.
        let h = 1e-3;
        let p = [a, b, c, d];
        let q = [0, 1, 2, 3].map(|i| p[i] + h * dir[i]);
        for ((name, x), (_, y)) in all_noises(p).iter().zip(all_noises(q)) {
            if name.starts_with("cell") || name.starts_with("hash") {
                continue;
            }
            prop_assert!((x - y).abs() < 0.05, "{name}: {x} then {y}");
        }
    }

    #[test]
    fn cellnoise_is_constant_per_cell(i in -1000i32..1000, j in -1000i32..1000,
                                      fx in 0.0f32..0.999, fy in 0.0f32..0.999) {
        let (x, y) = (i as f32, j as f32);
        prop_assert_eq!(cellnoise(x + fx), cellnoise(x));
        prop_assert_eq!(cellnoise((x + fx, y + fy)), cellnoise((x, y)));
        prop_assert_eq!(vcellnoise((Vec3::new(x + fx, y, y + fy), x)), vcellnoise((Vec3::new(x, y, y), x)));
        // The next cell hashes to another value.
        prop_assert_ne!(cellnoise(x + 1.0), cellnoise(x));
        prop_assert_ne!(cellnoise((x, y + 1.0)), cellnoise((x, y)));
    }

    #[test]
    fn derivatives_match_finite_differences(
        a in coord(), b in coord(), c in coord(), d in coord(),
        ex in prop::array::uniform4(-1.0f32..1.0),
        ey in prop::array::uniform4(-1.0f32..1.0),
    ) {
        let p = [a, b, c, d];
        let h = 1e-2f64;
        // Central differences in f64 around the f32 evaluation; the noises are smooth (C2),
        // so the truncation error is O(h^2) and the f32 rounding about 1e-7 / h.
        let fd = |f: &dyn Fn([f32; 4]) -> f32, e: [f32; 4]| {
            let at = |s: f64| f([0, 1, 2, 3].map(|i| (p[i] as f64 + s * e[i] as f64) as f32)) as f64;
            (at(h) - at(-h)) / (2.0 * h)
        };
        let close = |analytic: f32, numeric: f64| (analytic as f64 - numeric).abs() <= 2e-2 * (1.0 + numeric.abs());
        let kinds: [(&str, DualFn, PlainFn); 8] = [
            ("snoise 1D", |q| snoise(q[0]), |q| snoise(q[0])),
            ("snoise 2D", |q| snoise((q[0], q[1])), |q| snoise((q[0], q[1]))),
            ("noise 3D", |q| noise(vec3d(q)), |q| noise(Vec3::new(q[0], q[1], q[2]))),
            ("snoise 4D", |q| snoise((vec3d(q), q[3])), |q| snoise((Vec3::new(q[0], q[1], q[2]), q[3]))),
            ("simplex 1D", |q| simplex(q[0]), |q| simplex(q[0])),
            ("usimplex 2D", |q| usimplex((q[0], q[1])), |q| usimplex((q[0], q[1]))),
            ("simplex 3D", |q| simplex(vec3d(q)), |q| simplex(Vec3::new(q[0], q[1], q[2]))),
            ("simplex 4D", |q| simplex((vec3d(q), q[3])), |q| simplex((Vec3::new(q[0], q[1], q[2]), q[3]))),
        ];
        let duals = [0, 1, 2, 3].map(|i| Dual2::new(p[i], ex[i], ey[i]));
        for (name, dual_f, f) in kinds {
            let r = dual_f(duals);
            prop_assert!((r.val - f(p)).abs() <= 4.0 * f32::EPSILON, "{name}");
            let (nx, ny) = (fd(&f, ex), fd(&f, ey));
            prop_assert!(close(r.dx, nx), "{name} at {p:?}: d/dx {} vs {nx}", r.dx);
            prop_assert!(close(r.dy, ny), "{name} at {p:?}: d/dy {} vs {ny}", r.dy);
        }
        // Vector results: every component.
        let dv = vsnoise((vec3d(duals), duals[3]));
        let ds = vsimplex(vec3d(duals));
        for k in 0..3 {
            let fk = move |q: [f32; 4]| vsnoise((Vec3::new(q[0], q[1], q[2]), q[3]))[k];
            prop_assert!(close(dv.dx[k], fd(&fk, ex)), "vsnoise[{k}] d/dx");
            let gk = move |q: [f32; 4]| vsimplex(Vec3::new(q[0], q[1], q[2]))[k];
            prop_assert!(close(ds.dy[k], fd(&gk, ey)), "vsimplex[{k}] d/dy");
        }
    }
}

type DualFn = fn([Dual2<f32>; 4]) -> Dual2<f32>;
type PlainFn = fn([f32; 4]) -> f32;

fn vec3d(q: [Dual2<f32>; 4]) -> Dual2<Vec3> {
    Dual2::from_components([q[0], q[1], q[2]])
}

#[test]
fn perlin_exceeds_one_in_3d() {
    // OSL's 3D scale (0.982) leaves room above 1: this point is -1.0168, so uperlin there is
    // just below 0. Nodal keeps OSL's values rather than clamping.
    let p = Vec3::new(24.65, 13.51667, 52.5);
    assert!(snoise(p) < -1.016, "{}", snoise(p));
    assert!(noise(p) < 0.0);
}

#[test]
fn non_finite_inputs_have_defined_values() {
    // Saturated coordinates sit in cell i32::MIN at offset 0, as x86 OSL places them for
    // cell and hash noise; Perlin noise is then 0 along that axis (a lattice point).
    for x in [f32::NAN, f32::INFINITY, f32::NEG_INFINITY, 3.0e9, -1.0e30] {
        assert_eq!(snoise(x), 0.0);
        assert_eq!(noise(x), 0.5);
        assert_eq!(cellnoise(x), cellnoise(-2_147_483_648.0f32));
        assert!(simplex(x).abs() <= 1.0);
    }
    for x in [f32::NAN, f32::INFINITY] {
        assert_eq!(simplex((x, 1.0)), 0.0);
        let d = simplex(Dual2::new(x, 1.0, 1.0));
        assert_eq!((d.val, d.dx, d.dy), (0.0, 0.0, 0.0));
    }
}
