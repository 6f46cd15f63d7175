//! Values from OSL itself.
//!
//! * `testsuite/hash/ref/out.txt`: testshade's output for `hash()` on a 2×2 grid: exact
//!   integers, so they pin the lookup3 hash and the bit-casting of float inputs.
//! * `src/liboslnoise/oslnoise_test.cpp`: OSL's unit-test tables for `snoise`, `vsnoise`,
//!   `cellnoise`, `vcellnoise`, `hashnoise` and `vhashnoise`, printed with `%g` (six
//!   significant digits). Ours must print the same.
//! * Saturated inputs and odd periods, printed by OSL 1.14.7 in Cycles with `%.9g` (the
//!   harness of `tests/data/gen_osl_noise.py`, which covers ordinary inputs wholesale).

use super::*;

/// `x` printed with six significant digits equals the reference as OSL printed it.
fn same_g6(x: f32, reference: f32) -> bool {
    if reference == 0.0 {
        return x == 0.0;
    }
    format!("{x:.5e}") == format!("{reference:.5e}")
}

#[track_caller]
fn check(what: &str, x: f32, reference: f32) {
    assert!(
        same_g6(x, reference),
        "{what}: {x:.9} but OSL printed {reference}"
    );
}

#[track_caller]
fn check_v(what: &str, v: Vec3, reference: [f32; 3]) {
    for c in 0..3 {
        check(&format!("{what}[{c}]"), v[c], reference[c]);
    }
}

#[test]
fn hash_matches_testshade() {
    // testshade -g 2 2 -center: u, v in {0.25, 0.75}, P = (u, v, 1); t is v.
    let cases: [((f32, f32), [i32; 4]); 4] = [
        (
            (0.25, 0.25),
            [-1518044388, -1622002383, -11273046, -2129896790],
        ),
        (
            (0.75, 0.25),
            [-1375811879, -802388107, -1172708893, 1884197054],
        ),
        (
            (0.25, 0.75),
            [-1518044388, 1343286349, 451400267, 418112862],
        ),
        (
            (0.75, 0.75),
            [-1375811879, 2050085294, 1398623619, -626565092],
        ),
    ];
    for ((u, v), want) in cases {
        let p = Vec3::new(u, v, 1.0);
        assert_eq!(hash(u), want[0], "hash({u})");
        assert_eq!(hash((u, v)), want[1], "hash({u}, {v})");
        assert_eq!(hash(p), want[2], "hash({p})");
        assert_eq!(hash((p, v)), want[3], "hash({p}, {v})");
    }
}

#[test]
fn perlin_matches_oslnoise_test() {
    let s1 = [
        0.0, 0.316772, 0.3125, 0.0604248, 0.0, 0.211304, 0.5625, 0.467651, 0.0,
    ];
    let s2 = [
        0.0, 0.0874839, 0.0, 0.219915, 0.0, -0.32144, 0.3308, 0.567027, 0.0,
    ];
    let s3 = [
        0.0, -0.298763, 0.12275, 0.0533643, 0.0, -0.106914, -0.61375, -0.504605, 0.0,
    ];
    let s4 = [
        0.0, 0.261616, 0.1043, -0.0740929, 0.0, -0.0687704, -0.1043, 0.0645373, 0.0,
    ];
    let v1 = [
        [0.0, 0.0, 0.0],
        [0.316772, -0.416016, -0.267334],
        [0.3125, -0.75, -0.625],
        [0.0604248, -0.489258, -0.487061],
        [0.0, 0.0, 0.0],
        [0.211304, 0.43103, 0.351196],
        [0.5625, 0.5625, 0.1875],
        [0.467651, 0.247925, -0.124878],
        [0.0, 0.0, 0.0],
    ];
    let v2 = [
        [0.0, 0.0, 0.0],
        [0.0874839, 0.414739, 0.0248834],
        [0.0, 0.4962, -0.4962],
        [0.219915, 0.414739, -0.546962],
        [0.0, 0.0, 0.0],
        [-0.32144, -0.290742, 0.526898],
        [0.3308, 0.0, 0.4962],
        [0.567027, 0.290742, 0.14888],
        [0.0, 0.0, 0.0],
    ];
    let v3 = [
        [0.0, 0.0, 0.0],
        [-0.298763, -0.18861, 0.0753458],
        [0.12275, -0.491, 0.0],
        [0.0533643, -0.476305, -0.303479],
        [0.0, 0.0, 0.0],
        [-0.106914, 0.331779, 0.196719],
        [-0.61375, 0.36825, 0.0],
        [-0.504605, 0.0252173, 0.29568],
        [0.0, 0.0, 0.0],
    ];
    let v4 = [
        [0.0, 0.0, 0.0],
        [0.261616, -0.0846003, 0.353395],
        [0.1043, -0.1043, -0.1043],
        [-0.0740929, -0.168687, -0.333449],
        [0.0, 0.0, 0.0],
        [-0.0687704, 0.0508762, 0.224071],
        [-0.1043, -0.15645, 0.0],
        [0.0645373, -0.14268, -0.229348],
        [0.0, 0.0, 0.0],
    ];
    for i in 0..=8 {
        let x = i as f32 / 4.0;
        let p = Vec3::splat(x);
        check(&format!("snoise({x})"), snoise(x), s1[i]);
        check(&format!("snoise({x},{x})"), snoise((x, x)), s2[i]);
        check(&format!("snoise({p})"), snoise(p), s3[i]);
        check(&format!("snoise({p},{x})"), snoise((p, x)), s4[i]);
        check_v(&format!("vsnoise({x})"), vsnoise(x), v1[i]);
        check_v(&format!("vsnoise({x},{x})"), vsnoise((x, x)), v2[i]);
        check_v(&format!("vsnoise({p})"), vsnoise(p), v3[i]);
        check_v(&format!("vsnoise({p},{x})"), vsnoise((p, x)), v4[i]);
        // OSL's test holds noise to 0.5 + 0.5 * snoise; ours is exactly OSL's 0.5*(s+1).
        assert_eq!(noise(x), 0.5 * (snoise(x) + 1.0));
        assert_eq!(noise((p, x)), 0.5 * (snoise((p, x)) + 1.0));
    }
}

#[test]
fn cellnoise_matches_oslnoise_test() {
    let f = [
        [0.582426, 0.292355],
        [0.860313, 0.241469],
        [0.611068, 0.149855],
        [0.111573, 0.646492],
    ];
    let v = [
        [
            [0.860313, 0.842521, 0.974821],
            [0.295013, 0.241469, 0.0633514],
        ],
        [
            [0.611068, 0.185824, 0.0413061],
            [0.73866, 0.149855, 0.984101],
        ],
        [[0.111573, 0.3251, 0.339947], [0.576891, 0.646492, 0.270396]],
        [
            [0.14575, 0.0431595, 0.531032],
            [0.847126, 0.733529, 0.911791],
        ],
    ];
    for i in 0..2 {
        let x = 0.5 + i as f32;
        let p = Vec3::splat(x);
        check("cellnoise 1d", cellnoise(x), f[0][i]);
        check("cellnoise 2d", cellnoise((x, x)), f[1][i]);
        check("cellnoise 3d", cellnoise(p), f[2][i]);
        check("cellnoise 4d", cellnoise((p, x)), f[3][i]);
        check_v("vcellnoise 1d", vcellnoise(x), v[0][i]);
        check_v("vcellnoise 2d", vcellnoise((x, x)), v[1][i]);
        check_v("vcellnoise 3d", vcellnoise(p), v[2][i]);
        check_v("vcellnoise 4d", vcellnoise((p, x)), v[3][i]);
    }
}

#[test]
fn hashnoise_matches_oslnoise_test() {
    let f = [
        [0.983315, 0.914303],
        [0.716016, 0.360764],
        [0.311887, 0.273953],
        [0.480826, 0.84257],
    ];
    let v = [
        [
            [0.253513, 0.658608, 0.718555],
            [0.673784, 0.825515, 0.827693],
        ],
        [
            [0.172726, 0.779528, 0.780237],
            [0.431263, 0.443849, 0.592155],
        ],
        [
            [0.59078, 0.79799, 0.0202766],
            [0.593547, 0.156555, 0.978352],
        ],
        [
            [0.297735, 0.240833, 0.386421],
            [0.642915, 0.367309, 0.879035],
        ],
    ];
    for i in 0..2 {
        let x = 0.5 + i as f32;
        let p = Vec3::splat(x);
        check("hashnoise 1d", hashnoise(x), f[0][i]);
        check("hashnoise 2d", hashnoise((x, x)), f[1][i]);
        check("hashnoise 3d", hashnoise(p), f[2][i]);
        check("hashnoise 4d", hashnoise((p, x)), f[3][i]);
        check_v("vhashnoise 1d", vhashnoise(x), v[0][i]);
        check_v("vhashnoise 2d", vhashnoise((x, x)), v[1][i]);
        check_v("vhashnoise 3d", vhashnoise(p), v[2][i]);
        check_v("vhashnoise 4d", vhashnoise((p, x)), v[3][i]);
    }
}

#[test]
fn cellnoise_at_lattice_points_is_the_hash_of_the_cell() {
    // Worked by hand from the definition: the cell of an integer n is n itself, and the
    // value is the 1-word hash of its two's-complement bits over 2^32.
    for n in [-3i32, -1, 0, 1, 7, 1000] {
        let want = hash::bits_to_01(hash::inthash1(n as u32));
        assert_eq!(cellnoise(n as f32), want);
        assert_eq!(cellnoise(n as f32 + 0.999), want);
        assert_eq!(
            cellnoise((n as f32, 2.0)),
            hash::bits_to_01(hash::inthash2(n as u32, 2))
        );
    }
    // hashnoise of a float is the hash of its bits: 0.0 and -0.0 differ.
    assert_eq!(hashnoise(0.0f32), hash::bits_to_01(hash::inthash1(0)));
    assert_ne!(hashnoise(0.0f32), hashnoise(-0.0f32));
    assert_eq!(hash_int(0), hash::inthash1(0) as i32);
}

#[test]
fn perlin_is_zero_on_the_lattice_and_the_scales_are_oslss() {
    // At a lattice point every offset is 0, so every gradient dot product is 0.
    for n in -3..3 {
        let x = n as f32;
        assert_eq!(snoise(x), 0.0);
        assert_eq!(snoise((x, 2.0)), 0.0);
        assert_eq!(snoise(Vec3::new(x, -1.0, 5.0)), 0.0);
        assert_eq!(snoise((Vec3::new(x, -1.0, 5.0), 9.0)), 0.0);
    }
    // At a cell centre in 1D, fade(0.5) = 0.5, so the value is 0.25 * 0.25 * (g0 - g1),
    // with g the corner slopes from the hash: a hand check of the 1D scale 0.25.
    for n in -4..4 {
        let slope = |h: u32| {
            let h = h & 15;
            let g = 1.0 + (h & 7) as f32;
            if h & 8 != 0 { -g } else { g }
        };
        let g0 = slope(hash::inthash1(n as u32));
        let g1 = slope(hash::inthash1((n + 1) as u32));
        let x = n as f32 + 0.5;
        assert_eq!(snoise(x), (0.5 * g0 * 0.5 + -0.5 * g1 * 0.5) * 0.25, "{x}");
    }
}

#[test]
fn saturated_and_periodic_edge_cases_match_osl() {
    // Printed by OSL 1.14.7 in Cycles (the harness of tests/data/gen_osl_noise.py) with
    // %.9g; written here as the shortest literals of the same floats.
    let int_min_cell = 0.9026079f32;
    for x in [
        3.0e9f32,
        -3.0e9,
        1.0e30,
        2_147_483_648.0,
        f32::INFINITY,
        f32::NEG_INFINITY,
        f32::NAN,
    ] {
        assert_eq!(cellnoise(x), int_min_cell, "cellnoise({x})");
    }
    // A period of 0, NaN or inf is 1 for Perlin noise.
    for period in [0.0f32, 1.0, f32::NAN, f32::INFINITY, 3.0e9] {
        assert_eq!(psnoise(0.25f32, period), 0.21972656, "period {period}");
    }
    assert_eq!(psnoise(2.25f32, 0.0), 0.21972656);
    // Cell noise wraps in floats: an infinite or NaN period makes the coordinate NaN.
    assert_eq!(pcellnoise(0.75f32, f32::INFINITY), int_min_cell);
    assert_eq!(pcellnoise(0.75f32, f32::NAN), int_min_cell);
    assert_eq!(pcellnoise(0.75f32, 0.0), 0.58242583);
    assert_eq!(cellnoise(-0.5f32), 0.2599315);
    assert_eq!(snoise(-0.5f32), -0.5);
    assert_eq!(simplex(-0.5f32), 0.17085938);
    assert_eq!(simplex(0.5f32), -0.05695313);
}
