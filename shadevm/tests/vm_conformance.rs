//! VM conformance, part 1: arithmetic and promotion, components and arrays, control flow,
//! math builtins. Each test runs a tests/osl/vm_*.oso shader and checks its printf text and
//! its output parameters against values worked out here (by hand, or with the formula in
//! Rust), never against the VM's own output.

mod vm_harness;

use vm_harness::*;

#[test]
fn arithmetic_follows_osl_promotion_and_safe_division() {
    let g = single("vm_arith", vec![]);
    let (ctx, svc) = shade(&g, &grid(0, 0, 2, 2));
    // ia = 7, ib = -3: C truncating division and remainder; by zero gives 0.
    // (7 & 3) | (-3 ^ 1) = 3 | -4 = -1; (7 << 2) + (-3 >> 1) = 28 - 2 (arithmetic shift);
    // ~7 = -8; 7·-3 − 7 = -28; (7 > 2.5) + 2(-3 < 0) + 4(7 == 7.0) = 7.
    let iout = [-2, 1, -1, 0, 0, -1, 26, -8, -28, 7];
    assert_eq!(ints(&ctx, &g, 0, "iout"), iout);
    // 7/2 is int division (3); 7/2.0 = 3.5; 2.5/0 = 0; mod(±2.5, 1) = a − b·floor(a/b) = 0.5;
    // fmod by 0 = 0; 7 + 2.5·-3 = -0.5; 1/2.5 = 0.4.
    let fout = [3.0, 3.5, 0.0, 0.5, 0.5, 0.0, -0.5, 0.4];
    close(&floats(&ctx, &g, 0, "fout"), &fout, 1e-6);
    // 7·(1,2,3)/2 + 2.5 − (1,2,3)/0 = (6, 9.5, 13); (1,2,3)·(7,2.5,-3) + 1 = (8, 6, -8).
    close(&floats(&ctx, &g, 0, "cout"), &[6.0, 9.5, 13.0], 1e-6);
    close(&floats(&ctx, &g, 0, "vout"), &[8.0, 6.0, -8.0], 1e-6);
    assert_eq!(
        svc.out(),
        "int -2 1 -1 0 0 -1 26 -8 -28 7\n\
         float 3 3.5 0 0.5 0.5 0 -0.5 0.4\n\
         color 6 9.5 13 vector 8 6 -8 hex fffffffd\n"
    );
    assert_eq!(svc.errors(), "");
}

#[test]
fn components_arrays_and_matrix_elements() {
    let g = single("vm_access", vec![]);
    let (ctx, svc) = shade(&g, &grid(0, 0, 2, 2));
    // c = (0.1, 5, 0.3); a2 = arr with [1] = 10; m[1][2] of 1..16 row-major is 7;
    // carr[1][2] = 6; indices 5 and -5 clamp to the last and first element.
    close(
        &floats(&ctx, &g, 0, "fout"),
        &[0.3, 4.0, 7.0, 6.0, 0.3, 1.0],
        1e-6,
    );
    close(&floats(&ctx, &g, 0, "acopy"), &[1.0, 10.0, 3.0, 4.0], 0.0);
    close(&floats(&ctx, &g, 0, "cout"), &[0.1, 5.0, 0.3], 1e-6);
    // m[2][0] is flat element 2·4 + 0.
    let mut m: Vec<f32> = (1..=16).map(|i| i as f32).collect();
    m[8] = 100.0;
    close(&floats(&ctx, &g, 0, "mout"), &m, 0.0);
    assert_eq!(ints(&ctx, &g, 0, "len"), [4]);
    assert_eq!(
        svc.out(),
        "c 0.1 5 0.3 a 1 10 3 4 m 1 2 3 4 5 6 7 8 100 10 11 12 13 14 15 16 len 4\n"
    );
    // OSL reports every out-of-range index with the valid range and clamps.
    let errors = svc.errors();
    for want in [
        "Index [5] out of range a2[0..3]: vm_access.osl:20 ",
        "Index [5] out of range c[0..2]: vm_access.osl:28 ",
        "Index [-5] out of range arr[0..3]: vm_access.osl:29 ",
    ] {
        assert!(errors.contains(want), "{want:?} not in {errors:?}");
    }
    assert_eq!(errors.matches("ERROR: ").count(), 3, "{errors}");
}

/// OSL's `osl_range_check`: a matrix element checks its row, then its column, each against
/// 0..3 and clamped (not the flat index row·4 + col against 0..15); each message is
/// `Index [i] out of range SYM[0..n]: FILE:LINE (group G, layer L NAME, shader S)`.
#[test]
fn range_checks_clamp_rows_and_columns_and_name_the_symbol() {
    let mut g = single("vm_range", vec![]);
    let (_, svc) = shade(&g, &grid(0, 0, 1, 1));
    // i = 4, j = -1, k = 7. m = 1..16 row-major: m[3][1] = 14, m[1][0] = 5, m[3][3] = 16;
    // c[2] = 3; scoped[1] = 30; w[-1][4] = 9 writes w[0][3].
    assert_eq!(svc.out(), "14 5 16 3 30\n0 0 0 9 0 0 0 0 0 0 0 0 0 0 0 0\n");
    let at = |line: u32| {
        format!(": vm_range.osl:{line} (group <unnamed group>, layer 0 vm_range, shader vm_range)")
    };
    let want = [
        format!("ERROR: Index [4] out of range m[0..3]{}", at(7)),
        format!("ERROR: Index [-1] out of range m[0..3]{}", at(8)),
        format!("ERROR: Index [4] out of range m[0..3]{}", at(9)),
        format!("ERROR: Index [7] out of range m[0..3]{}", at(9)),
        format!("ERROR: Index [-1] out of range w[0..3]{}", at(11)),
        format!("ERROR: Index [4] out of range w[0..3]{}", at(11)),
        format!("ERROR: Index [7] out of range c[0..2]{}", at(13)),
        // Declared in the loop's scope: oslc's ___369_scoped, unmangled as OSL does.
        format!("ERROR: Index [4] out of range scoped[0..1]{}", at(17)),
    ];
    assert_eq!(svc.errors(), want.concat());

    // A named group is named; in-range indices report nothing.
    g.set_name("net");
    let (_, svc) = shade(&g, &grid(0, 0, 1, 1));
    assert!(
        svc.errors()
            .contains("(group net, layer 0 vm_range, shader vm_range)"),
        "{}",
        svc.errors()
    );
    let g = single(
        "vm_range",
        vec![("i", iv(&[2])), ("j", iv(&[3])), ("k", iv(&[0]))],
    );
    let (_, svc) = shade(&g, &grid(0, 0, 1, 1));
    // m[2][1] = 10, m[1][3] = 8, m[2][0] = 9, c[0] = 1, w[3][2] is flat 14; scoped[2]
    // clamps to scoped[1] (the only error).
    assert_eq!(svc.out(), "10 8 9 1 30\n0 0 0 0 0 0 0 0 0 0 0 0 0 0 9 0\n");
    assert_eq!(
        svc.errors().matches("ERROR: ").count(),
        1,
        "{}",
        svc.errors()
    );
}

#[test]
fn loops_returns_short_circuits_and_exit() {
    let g = single("vm_flow", vec![]);
    let (ctx, svc) = shade(&g, &grid(0, 0, 2, 2));
    // pairs (i, j ≤ i, i ≠ 2, n = 4): 0 + (10 + 11) + (30 + 31 + 32 + 33) = 147.
    // The smallest w with w² ≥ 50 is 8; d: 100 → 93 → 86 (the body runs before the test).
    // Only the third noisy() is evaluated: 0 + 2 + 4 = 6. classify: -1 + 10·0 + 100·1 = 99.
    assert_eq!(ints(&ctx, &g, 0, "iout"), [147, 8, 86, 6, 40, 1]);
    close(&floats(&ctx, &g, 0, "fout"), &[99.0], 0.0);
    assert_eq!(svc.out(), "noisy(3)\nflow 147 8 86 6 40 99\nafter exit\n");

    let g = single("vm_flow", vec![("stop", iv(&[1])), ("n", iv(&[1]))]);
    let (ctx, svc) = shade(&g, &grid(0, 0, 2, 2));
    // n = 1: pairs 0; (1 > 1 || noisy(2)) calls noisy(2), which returns 2 (true);
    // n > 1 && … is false without calling noisy(3): 0 + 2 + 0. exit() skips the rest.
    assert_eq!(ints(&ctx, &g, 0, "iout"), [0, 8, 86, 2, 30, 0]);
    assert_eq!(svc.out(), "noisy(2)\nflow 0 8 86 2 30 99\n");
}

/// erf by its Maclaurin series in f64 (|x| ≤ 2 converges well).
fn erf(x: f64) -> f64 {
    let (mut term, mut sum) = (x, x);
    for n in 1..60 {
        term *= -x * x / n as f64;
        sum += term / (2 * n + 1) as f64;
    }
    sum * 2.0 / std::f64::consts::PI.sqrt()
}

#[test]
fn math_builtins_and_their_safe_edge_cases() {
    let g = single("vm_math", vec![]);
    let (ctx, svc) = shade(&g, &grid(0, 0, 2, 2));
    let (a, b) = (0.3f32, -1.7f32);
    let fmin_log = f32::MIN_POSITIVE.ln(); // OSL's safe log clamps to the smallest normal
    let want: Vec<f32> = vec![
        a.sin(),
        a.cos(),
        a.tan(),
        a.asin(),
        a.acos(),
        b.atan(),
        a.atan2(b),
        a.sinh(),
        a.cosh(),
        b.tanh(),
        b.sin(),
        b.cos(),
        a.exp(),
        b.exp2(),
        a.exp_m1(),
        a.ln(),
        a.log2(),
        a.log10(),
        4.0, // logb(-17): 17 = 1.0625·2⁴
        a.powf(b),
        a.sqrt(),
        1.0 / a.sqrt(),
        b.cbrt(),
        -2.0,
        -1.0,
        -2.0,
        -1.0,
        -1.0,
        b,
        a,
        -1.0,
        a * 0.75 + b * 0.25,
        0.0,
        a * a * (3.0 - 2.0 * a),
        erf(a as f64) as f32,
        1.0 - erf(b as f64) as f32,
        1.7,
        1.7,
        -0.2, // C fmod keeps the dividend's sign: -1.7 − (−5)·0.3
        b,    // select(a, b, true)
        // safe forms
        0.0,
        fmin_log,
        fmin_log,
        0.0,
        b * b * b,
        std::f32::consts::FRAC_PI_2,
        std::f32::consts::PI,
        0.0,
        -3.0, // round half away from zero
        0.0,
        0.0,
        1.0,
        -126.0,
        f32::MIN_POSITIVE.log10(),
        0.0, // pow(0, y) = 0
        1.0, // pow(x, 0) = 1
        a.to_degrees(),
        b.to_radians(),
    ];
    let got = floats(&ctx, &g, 0, "fout");
    close(&got[..want.len()], &want, 2e-5);
    assert!(
        !got[58].is_nan() && got[58] > 1e37,
        "exp(1e30) = {}",
        got[58]
    );
    assert_eq!(ints(&ctx, &g, 0, "iout"), [1, 0, 1, 1, 0, 1, 0, 0, 428]);
    // mix per component (2, 2, 6) + safe sqrt (2, 3, 0) + clamp (0, 0.5, 1).
    close(&floats(&ctx, &g, 0, "cout"), &[4.0, 5.5, 7.0], 1e-6);
    let line1 = format!(
        "math {:.5} {:.5} {:.5} {:.5} {:.5}\n",
        want[0], want[6], want[19], want[22], want[31]
    );
    assert_eq!(
        svc.out(),
        format!("{line1}safe 0 -87.3365 0 -4.913 1.5708 3.14159 0\ntests 1 0 1 1 0 1 0 0 428\n")
    );
}

/// `hash()` is lookup3's `hashword` over the int's or the floats' bits (seed 0xdeadbeef +
/// 4·words + 13), `split()` OIIO's `Strutil::split` into the array (whitespace runs without
/// a separator; at most `maxsplit` pieces, clamped to the array, the last the rest),
/// `isconstant()` what is known when the group is built.
#[test]
fn hash_split_and_isconstant() {
    let g = single("vm_ops", vec![]);
    let (ctx, svc) = shade(&g, &grid(0, 0, 2, 2));
    // From a separate lookup3 implementation (Python, from Bob Jenkins' hashword):
    // hash(7), hash(0.5), hash(0.5, 2.0), hash(point(1, 2, 3)), hash(point(1, 2, 3), 0.5).
    let hashes = [1490488290, -71661746, 1495541274, 1265289404, 1455492444];
    assert_eq!(ints(&ctx, &g, 0, "hashes"), hashes);
    // "x,,y,z" into 3: x, "", "y,z"; " a  b c " on whitespace: a, b, c (q[3] untouched);
    // maxsplit 2: x, ",y,z"; maxsplit 0: nothing; "" by ",": one empty piece.
    assert_eq!(ints(&ctx, &g, 0, "counts"), [3, 3, 2, 0, 1]);
    // isconstant(3.0) = 1, isconstant(u) = 0, isconstant(f * 2) with f unconnected = 1.
    assert_eq!(ints(&ctx, &g, 0, "consts"), [1, 0, 1]);
    assert_eq!(
        svc.out(),
        "a x||y,z\nb a|b|c|-\nc x|,y,z|-\nd |,y,z\n\
         1490488290 -71661746 1495541274 1265289404 1455492444\n3 3 2 0 1 / 1 0 1\n"
    );
    // An instance value is hashed instead: hash(0.25) differs.
    let g = single("vm_ops", vec![("f", fv(&[0.25]))]);
    let (ctx, _) = shade(&g, &grid(0, 0, 2, 2));
    assert_ne!(ints(&ctx, &g, 0, "hashes")[1], hashes[1]);
}

/// `spline()` and `splineinverse()` as OSL 1.14's splineimpl.h: the six bases (an unknown
/// name is linear), (count − 4)/step + 1 segments, x clamped into [0, 1], a knot count
/// using the first knots; the inverse searched segment by segment with OIIO's `invert`
/// (regula falsi then bisection, 32 iterations, 1e-6) and clamped to 0 / 1 outside the
/// knots; derivatives through x and the knots in dual arithmetic. The expected values come
/// from tests/data/spline_ref.py (float32, written from the C++ sources, not from the VM);
/// the derivatives there are the analytic S'(x)·dx and dx/S'(x).
#[test]
fn splines_and_their_inverse() {
    let g = single("vm_spline", vec![]);
    let (ctx, svc) = shade(&g, &grid(1, 0, 4, 2));
    // k = {0, 1, 4, 2, 3, 5, 1}, x = 0.3. Catmull-rom: 4 segments, x·4 = 1.2 → segment 1
    // at t = 0.2 over knots 1, 4, 2, 3: ½(8 + 0.2 − 13·0.04 + 8·0.008) = 3.872.
    let fs = [3.872, 2.448, 3.177_333_4, 2.4, 3.6, 4.0];
    close(&floats(&ctx, &g, 0, "fs"), &fs, 1e-6);
    // x = -0.5 → 0 (knot 1), 1 and 7 → 1 (knot 5), the first 5 knots, an unknown basis.
    close(
        &floats(&ctx, &g, 0, "edges"),
        &[1.0, 5.0, 5.0, 3.064, 3.6],
        1e-6,
    );
    close(&floats(&ctx, &g, 0, "cs"), &[0.9, 0.748, 2.477], 1e-6);
    let inv = [0.5, 0.718_641_3, 0.166_666_66, 0.0, 1.0, 0.500_000_06];
    close(&floats(&ctx, &g, 0, "inv"), &inv, 1e-6);
    // At u = 1/3 (du/dx = 1/3): the value and its Dx, the inverse and its Dx, Dx of a
    // bezier colour spline.
    let ds = [3.592_592_5, -3.333_334, 0.190_131_93, 0.236_135_33];
    close(&floats(&ctx, &g, 0, "ds"), &ds, 2e-5);
    close(
        &floats(&ctx, &g, 0, "dc"),
        &[1.0, 0.333_333_34, -0.777_778],
        1e-5,
    );
    assert_eq!(
        svc.out(),
        "fs 3.872 2.448 3.17733 2.4 3.6 4\nedges 1 5 5 3.064 3.6\ncs 0.9 0.748 2.477\n\
         inv 0.5 0.718641 0.166667 0 1 0.5\n"
    );
    // At u = 0 the inverse is clamped to 0 (no derivatives); at u = 1 x is not clamped
    // away, so the spline keeps its slope there (OSL's dual clamp).
    let (ctx, _) = shade(&g, &grid(0, 0, 4, 2));
    close(&floats(&ctx, &g, 0, "ds")[2..], &[0.0, 0.0], 0.0);
    let (ctx, _) = shade(&g, &grid(3, 0, 4, 2));
    // Segment 3 at t = 1 over knots P = 2, 3, 5, 1: dS/dx = ½(−P0 + P2 + 2(2P0 − 5P1 +
    // 4P2 − P3) + 3(−P0 + 3P1 − 3P2 + P3)) · 4 segments · 1/3 = −4/3.
    close(&floats(&ctx, &g, 0, "ds")[..2], &[5.0, -4.0 / 3.0], 1e-5);
}

fn texinfo_dir() -> std::path::PathBuf {
    use std::sync::atomic::{AtomicUsize, Ordering};
    static N: AtomicUsize = AtomicUsize::new(0);
    let n = N.fetch_add(1, Ordering::Relaxed);
    let dir = std::env::temp_dir().join(format!("nodal-texinfo-{}-{n}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// `gettextureinfo()` answers OIIO's data names when the destination has their type:
/// resolution int[2] / int[3], channels, type "Plain Texture", the data and display
/// windows as inclusive bounds, the average colour and alpha (the image mean); an unknown
/// name or a mismatched type gives 0 and leaves the destination alone. A missing file
/// answers "exists" with 0 (result 1, no error) and every other name with 0 and an error.
#[test]
fn gettextureinfo_answers_for_exr_files() {
    let dir = texinfo_dir();
    let path = dir.join("info.exr");
    // 5×3 pixels at (1, 2) in an 8×6 display window; R = x, G = y, B = x·y, A = 0.5:
    // means 2, 1, 2·1 (x and y independent over the grid), 0.5.
    write_exr(
        &path,
        (5, 3),
        (1, 2),
        ((0, 0), (8, 6)),
        &["R", "G", "B", "A"],
        |x, y, c| [x as f32, y as f32, (x * y) as f32, 0.5][c],
    );
    let file = path.to_str().unwrap().to_string();
    let g = single(
        "vm_texinfo",
        vec![("filename", nodal_shadevm::vm::ParamValue::Str(vec![file]))],
    );
    let (ctx, svc) = shade_textured(&g, &grid(0, 0, 2, 2));
    assert_eq!(
        ints(&ctx, &g, 0, "ok"),
        [1, 1, 1, 1, 1, 1, 1, 1, 1, 0, 0, 1]
    );
    assert_eq!(ints(&ctx, &g, 0, "res"), [5, 3]);
    assert_eq!(ints(&ctx, &g, 0, "res3"), [5, 3, 1]);
    assert_eq!(ints(&ctx, &g, 0, "data"), [1, 2, 5, 4]);
    assert_eq!(ints(&ctx, &g, 0, "display"), [0, 0, 7, 5]);
    close(&floats(&ctx, &g, 0, "avg"), &[2.0, 1.0, 2.0], 1e-6);
    close(&floats(&ctx, &g, 0, "alpha"), &[0.5], 1e-6);
    assert_eq!(
        svc.base.out(),
        "ok 1 1 1 1 1 1 1 1 1 0 0 1\n\
         exists 1 res 5 3 1 channels 4 type Plain Texture wrong 1\n\
         data 1 2 5 4 display 0 0 7 5\navg 2 1 2 alpha 0.5\n"
    );
    assert_eq!(svc.base.errors(), "");

    // One channel, no alpha: averagecolor pads with 0; averagealpha is not answered.
    let grey = dir.join("grey.exr");
    write_exr(
        &grey,
        (2, 2),
        (0, 0),
        ((0, 0), (2, 2)),
        &["Y"],
        |x, y, _| (x + 2 * y) as f32,
    );
    let file = grey.to_str().unwrap().to_string();
    let g = single(
        "vm_texinfo",
        vec![("filename", nodal_shadevm::vm::ParamValue::Str(vec![file]))],
    );
    let (ctx, _) = shade_textured(&g, &grid(0, 0, 2, 2));
    assert_eq!(ints(&ctx, &g, 0, "ok")[7..9], [1, 0]);
    close(&floats(&ctx, &g, 0, "avg"), &[1.5, 0.0, 0.0], 1e-6);
    close(&floats(&ctx, &g, 0, "alpha"), &[-1.0], 0.0);

    // A missing file.
    let g = single("vm_texinfo", vec![]);
    let (ctx, svc) = shade_textured(&g, &grid(0, 0, 2, 2));
    assert_eq!(
        ints(&ctx, &g, 0, "ok"),
        [1, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 1]
    );
    assert_eq!(ints(&ctx, &g, 0, "res"), [-1, -1]);
    let out = svc.base.out();
    assert!(
        out.contains("exists 0 res -1 -1 -1 channels -1 type - wrong 0\n"),
        "{out}"
    );
    let errors = svc.base.errors();
    let want = "ERROR: [RendererServices::get_texture_info] Invalid image file \
                \"no-such-file.exr\": cannot read EXR: ";
    assert!(errors.starts_with(want), "{errors}");
    assert_eq!(errors.matches("ERROR: ").count(), 10, "{errors}");
    // Without a texture system every query gives 0.
    let (ctx, _) = shade(&g, &grid(0, 0, 2, 2));
    assert_eq!(ints(&ctx, &g, 0, "ok"), [0; 12]);
}

/// `environment()` reads every file as a lat-long map, as OIIO does: z up,
/// s = atan2(y, x)/2π + ½, t = ½ − atan2(z, hypot(x, y))/π (with `oiio:updirection` "y":
/// s = atan2(−x, z)/2π + ½, t = ½ − atan2(y, hypot(z, −x))/π), s periodic and t clamped;
/// the filter is the angle between R and R + dR (width, blur in radians), a radian being
/// height/π texels, filtered as `texture()` filters; missing files as `texture()`.
#[test]
fn environment_lat_long_lookups() {
    use nodal_shadevm::texture::{Interp, TextureOpt, TextureSystem, Wrap};
    use std::f32::consts::PI;
    let dir = texinfo_dir();
    // 8×4 RGBA: R = x, G = y, B = x² + y³, A = 0.5 + x/100 (texel (x, y)).
    let texel = |x: usize, y: usize| {
        let (x, y) = (x as f32, y as f32);
        [x, y, x * x + y * y * y, 0.5 + x / 100.0]
    };
    let names = ["R", "G", "B", "A"];
    let zup = dir.join("zup.exr");
    write_exr(&zup, (8, 4), (0, 0), ((0, 0), (8, 4)), &names, |x, y, c| {
        texel(x, y)[c]
    });
    let yup = dir.join("yup.exr");
    write_exr_text(
        &yup,
        (8, 4),
        (0, 0),
        ((0, 0), (8, 4)),
        &names,
        &[("oiio:updirection", "y")],
        |x, y, c| texel(x, y)[c],
    );
    let (a, b) = ((PI / 8.0).cos(), (PI / 8.0).sin());
    let e = (PI / 8.0).tan();
    let run = |file: &std::path::Path,
               dir: [f32; 3],
               more: Vec<(&str, nodal_shadevm::vm::ParamValue)>| {
        let mut v = vec![
            (
                "filename",
                nodal_shadevm::vm::ParamValue::Str(vec![file.to_str().unwrap().to_string()]),
            ),
            ("dir", fv(&dir)),
        ];
        v.extend(more);
        let g = single("vm_env", v);
        let (ctx, svc) = shade_textured(&g, &grid(0, 0, 2, 2));
        (g, ctx, svc)
    };
    // Texel (4, 1)'s centre is s = 4.5/8 (azimuth π/8), t = 1.5/4 (elevation π/8): z up,
    // R = (cos π/8, sin π/8, tan π/8) (any length); y up, R = (−sin π/8, tan π/8, cos π/8).
    let want = texel(4, 1);
    for (file, r) in [
        (&zup, [a, b, e]),
        (&zup, [3.0 * a, 3.0 * b, 3.0 * e]),
        (&yup, [-b, e, a]),
    ] {
        let (g, ctx, svc) = run(file, r, vec![]);
        close(&floats(&ctx, &g, 0, "closest"), &want[..3], 1e-6);
        close(&floats(&ctx, &g, 0, "alpha"), &want[3..], 1e-6);
        close(&floats(&ctx, &g, 0, "bilinear"), &want[..3], 1e-5);
        // A 100-radian blur reads the coarsest level: the image mean (3.5, 1.5, 140/8 + 36/4).
        close(&floats(&ctx, &g, 0, "blurred"), &[3.5, 1.5, 26.5], 1e-5);
        // A missing file: missingcolor without an error, else fill with one.
        close(&floats(&ctx, &g, 0, "missing"), &[1.0, 0.0, 1.0], 0.0);
        close(&floats(&ctx, &g, 0, "nofile"), &[0.25; 3], 0.0);
        let errors = svc.base.errors();
        assert_eq!(errors.matches("ERROR: ").count(), 1, "{errors}");
        assert!(errors.contains("no-such-env.exr"), "{errors}");
    }
    // Azimuth π (s = 1 ≡ 0): bilinear blends texels 7 and 0 of the row (periodic in s).
    let (g, ctx, _) = run(&zup, [-1.0, 0.0, e], vec![]);
    let (t7, t0) = (texel(7, 1), texel(0, 1));
    let mid: Vec<f32> = (0..3).map(|c| (t7[c] + t0[c]) / 2.0).collect();
    close(&floats(&ctx, &g, 0, "bilinear"), &mid, 1e-5);
    // Straight up: t = 0, s = ½; the row above clamps to row 0, between texels 3 and 4.
    let (g, ctx, _) = run(&zup, [0.0, 0.0, 1.0], vec![]);
    let (t3, t4) = (texel(3, 0), texel(4, 0));
    let mid: Vec<f32> = (0..3).map(|c| (t3[c] + t4[c]) / 2.0).collect();
    close(&floats(&ctx, &g, 0, "bilinear"), &mid, 1e-5);

    // The footprint: R = x̂ (s = t = ½) with dRdy = 2ŷ spans atan(2) radians, i.e.
    // 4·atan(2)/π ≈ 1.4 texels: the same as texture() at (½, ½) with dt/dy = atan(2)/π.
    // Explicitly (dRdx = 0 counts as 1e-8), and from the derivatives of x̂ + 2·(u, v, 0)
    // at u = v = 0 (du/dx = dv/dy = 1: dRdx = 2x̂, parallel to R, and dRdy = 2ŷ).
    let ts = TextureSystem::new(1 << 20);
    let o = TextureOpt {
        swrap: Wrap::Periodic,
        twrap: Wrap::Clamp,
        interp: Interp::Bilinear,
        ..TextureOpt::default()
    };
    let mut want = [0.0; 3];
    let dt = 2.0f32.atan() / PI;
    ts.texture(
        zup.to_str().unwrap(),
        &o,
        0.5,
        0.5,
        0.0,
        0.0,
        0.0,
        dt,
        &mut want,
        None,
    )
    .unwrap();
    let mut point = [0.0; 3];
    ts.texture(
        zup.to_str().unwrap(),
        &o,
        0.5,
        0.5,
        0.0,
        0.0,
        0.0,
        0.0,
        &mut point,
        None,
    )
    .unwrap();
    assert!(
        (want[2] - point[2]).abs() > 0.1,
        "the footprint must matter"
    );
    let (g, ctx, _) = run(
        &zup,
        [1.0, 0.0, 0.0],
        vec![("ddy", fv(&[0.0, 2.0, 0.0])), ("k", fv(&[2.0]))],
    );
    close(&floats(&ctx, &g, 0, "explicit"), &want, 1e-5);
    close(&floats(&ctx, &g, 0, "implicit"), &want, 1e-5);
}
