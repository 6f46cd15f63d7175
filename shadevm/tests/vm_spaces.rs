//! VM conformance, part 2: matrices, named spaces and transforms, colour spaces. Expected
//! values use OSL's conventions computed independently here: row-major matrices m[row][col],
//! points as row vectors (p' = p·M), `transform(to, p)` from common to `to`, normals by the
//! inverse transpose.

mod vm_harness;

use vm_harness::*;

type M = [f32; 16];

fn mul(a: &M, b: &M) -> M {
    let mut r = [0.0; 16];
    for i in 0..4 {
        for j in 0..4 {
            r[i * 4 + j] = (0..4).map(|k| a[i * 4 + k] * b[k * 4 + j]).sum();
        }
    }
    r
}

fn transpose(a: &M) -> M {
    let mut r = [0.0; 16];
    for i in 0..4 {
        for j in 0..4 {
            r[i * 4 + j] = a[j * 4 + i];
        }
    }
    r
}

/// Gauss–Jordan in f64.
fn inverse(a: &M) -> M {
    let mut m = [[0.0f64; 8]; 4];
    for i in 0..4 {
        for j in 0..4 {
            m[i][j] = a[i * 4 + j] as f64;
        }
        m[i][4 + i] = 1.0;
    }
    for c in 0..4 {
        let p = (c..4)
            .max_by(|&x, &y| m[x][c].abs().total_cmp(&m[y][c].abs()))
            .unwrap();
        m.swap(c, p);
        let d = m[c][c];
        m[c].iter_mut().for_each(|x| *x /= d);
        for r in 0..4 {
            if r != c {
                let (f, pivot) = (m[r][c], m[c]);
                for (x, p) in m[r].iter_mut().zip(pivot) {
                    *x -= f * p;
                }
            }
        }
    }
    let mut r = [0.0; 16];
    for i in 0..4 {
        for j in 0..4 {
            r[i * 4 + j] = m[i][4 + j] as f32;
        }
    }
    r
}

/// p·M for a point (w = 1, divided out) or a vector (w = 0).
fn xform(p: [f32; 3], m: &M, w: f32) -> [f32; 3] {
    let row = [p[0], p[1], p[2], w];
    let c = |j: usize| (0..4).map(|k| row[k] * m[k * 4 + j]).sum::<f32>();
    let h = if w == 0.0 { 1.0 } else { c(3) };
    [c(0) / h, c(1) / h, c(2) / h]
}

fn normal(n: [f32; 3], m: &M) -> [f32; 3] {
    xform(n, &transpose(&inverse(m)), 0.0)
}

const IDENT: M = [
    1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0,
];
/// Object → common: scale 2, then translate (1, 2, 3).
const OBJ: M = [
    2.0, 0.0, 0.0, 0.0, 0.0, 2.0, 0.0, 0.0, 0.0, 0.0, 2.0, 0.0, 1.0, 2.0, 3.0, 1.0,
];
/// Shader → common: x → y, y → −x (90° about z), then z += 5.
const SHADER: M = [
    0.0, 1.0, 0.0, 0.0, -1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 5.0, 1.0,
];
const XF: M = [
    2.0, 0.0, 0.0, 0.0, 0.0, 3.0, 0.0, 0.0, 0.0, 0.0, 4.0, 0.0, 5.0, 6.0, 7.0, 1.0,
];

#[test]
fn transforms_follow_osl_conventions() {
    let g = single("vm_matrix", vec![]);
    let mut sg = grid(0, 0, 2, 2);
    sg.object2common = osl_mat(OBJ);
    sg.shader2common = osl_mat(SHADER);
    let (ctx, svc) = shade(&g, &sg);
    let p = [1.0, 2.0, 3.0];
    let inv_obj = inverse(&OBJ);
    let sum = |a: [f32; 3], b: [f32; 3], c: [f32; 3]| [0, 1, 2].map(|i| a[i] + b[i] + c[i]);
    let want: Vec<f32> = [
        xform(p, &XF, 1.0),                // (7, 12, 19)
        xform(p, &XF, 0.0),                // (2, 6, 12)
        normal(p, &XF),                    // (1/2, 2/3, 3/4)
        xform(p, &inv_obj, 1.0),           // common → object: (0, 0, 0)
        xform(p, &OBJ, 1.0),               // object → world
        xform(p, &SHADER, 0.0),            // (-2, 1, 3)
        normal([0.0, 0.0, 1.0], &inv_obj), // world → object: (0, 0, 2)
        sum(
            xform([1.0, 0.0, 0.0], &OBJ, 1.0),
            xform([0.0, 1.0, 0.0], &SHADER, 0.0),
            normal([0.0, 0.0, 1.0], &OBJ),
        ),
    ]
    .concat();
    close(&floats(&ctx, &g, 0, "pout"), &want, 1e-5);
    assert_eq!(&want[..3], &[7.0, 12.0, 19.0]);

    let mut two = IDENT;
    two.iter_mut().step_by(5).for_each(|x| *x = 2.0);
    let mats: Vec<f32> = [
        OBJ,                          // matrix("object", 1): object → common
        mul(&OBJ, &inverse(&SHADER)), // object → shader
        mul(&transpose(&XF), &two),   //
        IDENT,                        // xf / xf
        inverse(&XF),                 // 1 / xf
        inverse(&MYSPACE),            // getmatrix("common", "myspace")
    ]
    .concat();
    close(&floats(&ctx, &g, 0, "mout"), &mats, 1e-5);
    // getmatrix of an unknown space fails (0) and says so, as OSL's
    // osl_get_from_to_matrix does (transform() and matrix() report the same way).
    assert_eq!(ints(&ctx, &g, 0, "iout"), [1, 2]);
    assert_eq!(svc.errors(), "ERROR: Unknown transformation \"nospace\"");
    // det(xf) = 2·3·4; xf[3][1] = 6; |(3, 4, 0)| = 5; det(shader · 2I₃) = 1·8.
    close(&floats(&ctx, &g, 0, "fout"), &[24.0, 6.0, 5.0, 8.0], 1e-5);
    assert_eq!(
        svc.out(),
        "xf 2 0 0 0 0 3 0 0 0 0 4 0 5 6 7 1\np 7 12 19\n\
         obj 2 0 0 0 0 2 0 0 0 0 2 0 1 2 3 1 det 24\n"
    );
}

#[test]
fn colour_spaces_round_trip_and_match_known_values() {
    let g = single("vm_color", vec![]);
    let (ctx, svc) = shade(&g, &grid(0, 0, 2, 2));
    let c = [0.8f32, 0.4, 0.2];
    // hsv: v = max = 0.8, s = (max − min)/max = 0.75, h = ((g − b)/(max − min))/6 = 1/18.
    // hsl: l = (max + min)/2 = 0.5, s = (max − min)/(max + min) = 0.6.
    let h = 1.0 / 18.0;
    // YIQ rows (NTSC): Y .299 .587 .114, I .596 −.275 −.321, Q .212 −.523 .311.
    let dot = |r: [f32; 3]| r[0] * c[0] + r[1] * c[1] + r[2] * c[2];
    let yiq = [
        dot([0.299, 0.587, 0.114]),
        dot([0.596, -0.275, -0.321]),
        dot([0.212, -0.523, 0.311]),
    ];
    let srgb = |x: f32| 1.055 * x.powf(1.0 / 2.4) - 0.055;
    let want: Vec<f32> = [
        [h, 0.75, 0.8],
        c,
        [h, 0.6, 0.5],
        c,
        yiq,
        c,
        [0.9505, 1.0, 1.089],  // D65 white in XYZ
        [0.3127, 0.3290, 1.0], // D65 chromaticity
        c,
        [1.0, 0.5, 0.0], // hsv red + half-value green
    ]
    .concat();
    let got = floats(&ctx, &g, 0, "cout");
    close(&got[..30], &want, 1e-3);
    close(&got[33..], &[srgb(0.5), 0.001 * 12.92, 1.0], 1e-4);
    let bb = &got[30..33];
    assert!(bb.iter().all(|x| x.is_finite() && *x > 0.0), "{bb:?}");
    assert!(
        (bb[2] / bb[0] - 1.0).abs() < 0.3,
        "6500 K is near white: {bb:?}"
    );
    // Rec.709 luminance weights .2126 .7152 .0722.
    let lum = 0.2126 * 0.8 + 0.7152 * 0.4 + 0.0722 * 0.2;
    close(&floats(&ctx, &g, 0, "fout"), &[lum, 1.0], 1e-4);
    assert_eq!(
        svc.out(),
        "hsv 0.0555556 0.75 0.8 hsl 0.0555556 0.6 0.5 lum 0.4706\n"
    );
}

#[test]
fn blackbody_is_finite_positive_and_warmer_when_cooler() {
    for k in [800.0f32, 1500.0, 3000.0, 6500.0, 12000.0, 40000.0] {
        let g = single("vm_color", vec![("kelvin", fv(&[k]))]);
        let (ctx, _) = shade(&g, &grid(0, 0, 2, 2));
        let bb = floats(&ctx, &g, 0, "cout")[30..33].to_vec();
        assert!(
            bb.iter().all(|x| x.is_finite() && *x >= 0.0),
            "{k} K: {bb:?}"
        );
        assert!(bb.iter().any(|x| *x > 0.0), "{k} K: {bb:?}");
        if k <= 3000.0 {
            assert!(bb[0] > bb[1] && bb[1] >= bb[2], "{k} K is reddish: {bb:?}");
        }
        if k >= 12000.0 {
            assert!(bb[2] > bb[0], "{k} K is bluish: {bb:?}");
        }
    }
}
