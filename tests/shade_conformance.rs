//! VM conformance through `nodal shade`, the way OSL's testsuite runs testshade: the
//! conformance shaders of `shadevm/tests/osl` (the same ones `shadevm/tests/vm_*.rs` run
//! in-process) on a one-point grid, their printf output checked against values worked out
//! by hand — arithmetic and promotion, arrays and index clamping, control flow with
//! parameters set on the command line.

use std::process::Command;

/// Runs `nodal shade ARGS` in the shaders' directory. Its stdout ends with testshade's
/// blank line (printed when no output is named).
fn shade(args: &[&str]) -> (String, String, i32) {
    let out = Command::new(env!("CARGO_BIN_EXE_nodal"))
        .arg("shade")
        .args(args)
        .current_dir(concat!(env!("CARGO_MANIFEST_DIR"), "/shadevm/tests/osl"))
        .output()
        .expect("nodal runs");
    (
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
        out.status.code().unwrap_or(-1),
    )
}

#[test]
fn arithmetic_and_promotion() {
    let (out, err, code) = shade(&["-g", "1", "1", "vm_arith"]);
    assert_eq!((code, err.as_str()), (0, ""));
    // ia = 7, ib = -3: truncating / and %, by zero 0; (7 & 3) | (-3 ^ 1) = -1;
    // (7 << 2) + (-3 >> 1) = 26; ~7 = -8; 7·-3 − 7 = -28; (7 > 2.5) + 2(-3 < 0) + 4 = 7.
    // Floats: 7/2 = 3 (int division), 7/2.0 = 3.5, x/0 = 0, mod(±2.5, 1) = 0.5, fmod by 0
    // = 0, 7 + 2.5·-3 = -0.5, 1/2.5 = 0.4. Triples: 7·(1,2,3)/2 + 2.5 − (1,2,3)/0 and
    // (1,2,3)·(7,2.5,-3) + 1; -3 as %x is unsigned.
    assert_eq!(
        out,
        "int -2 1 -1 0 0 -1 26 -8 -28 7\n\
         float 3 3.5 0 0.5 0.5 0 -0.5 0.4\n\
         color 6 9.5 13 vector 8 6 -8 hex fffffffd\n\n"
    );
}

#[test]
fn arrays_components_and_clamped_indices() {
    let (out, err, code) = shade(&["-g", "1", "1", "vm_access"]);
    assert_eq!(code, 0);
    // c = (0.1, 5, 0.3), a[1] = 10, m[2][0] = 100 in 1..16 row-major, 4 elements.
    assert_eq!(
        out,
        "c 0.1 5 0.3 a 1 10 3 4 m 1 2 3 4 5 6 7 8 100 10 11 12 13 14 15 16 len 4\n\n"
    );
    // Out-of-range indices are reported with the symbol and its valid range, as testshade
    // prints OSL's errors (an unnamed group and layer).
    for want in [
        "ERROR: Index [5] out of range a2[0..3]: vm_access.osl:20 (group <unnamed group>, \
         layer 0 <unnamed layer>, shader vm_access)\n",
        "ERROR: Index [-5] out of range arr[0..3]: vm_access.osl:29 (group <unnamed group>, \
         layer 0 <unnamed layer>, shader vm_access)\n",
    ] {
        assert!(err.contains(want), "{want} not in {err}");
    }
}

#[test]
fn matrix_rows_and_columns_are_checked_apart_in_named_layers() {
    // i = 4 clamps to row 3, j = -1 to column 0: m[3][1] = 14, m[1][0] = 5, m[3][3] = 16;
    // w[-1][4] = 9 writes w[0][3]. --groupname and --layer name the group and the layer.
    let (out, err, code) = shade(&[
        "-g",
        "1",
        "1",
        "--groupname",
        "net",
        "--layer",
        "lay",
        "vm_range",
    ]);
    assert_eq!(code, 0);
    assert_eq!(out, "14 5 16 3 30\n0 0 0 9 0 0 0 0 0 0 0 0 0 0 0 0\n\n");
    let tail = "(group net, layer 0 lay, shader vm_range)\n";
    for want in [
        format!("ERROR: Index [4] out of range m[0..3]: vm_range.osl:7 {tail}"),
        format!("ERROR: Index [-1] out of range m[0..3]: vm_range.osl:8 {tail}"),
        format!("ERROR: Index [7] out of range m[0..3]: vm_range.osl:9 {tail}"),
        format!("ERROR: Index [4] out of range w[0..3]: vm_range.osl:11 {tail}"),
    ] {
        assert!(err.contains(&want), "{want} not in {err}");
    }
}

#[test]
fn control_flow_follows_parameters_from_the_command_line() {
    // Defaults: nested loops with break/continue give 147; the short-circuit call
    // noisy(3) prints once; exit() is not reached, so "after exit" prints.
    let (out, _, code) = shade(&["-g", "1", "1", "vm_flow"]);
    assert_eq!(code, 0);
    assert_eq!(out, "noisy(3)\nflow 147 8 86 6 40 99\nafter exit\n\n");
    // n = 1, stop = 1: no pairs; (1 > 1 || noisy(2)) calls noisy(2) only; exit() ends the
    // shader before its last printf.
    let (out, _, _) = shade(&[
        "-g", "1", "1", "--param", "stop", "1", "--param", "n", "1", "vm_flow",
    ]);
    assert_eq!(out, "noisy(2)\nflow 0 8 86 2 30 99\n\n");
}

#[test]
fn hash_split_and_isconstant() {
    // Hashes from a separate lookup3 (Bob Jenkins' hashword) implementation; the splits
    // worked out from OIIO's Strutil::split (see shadevm/tests/vm_conformance.rs).
    let (out, err, code) = shade(&["-g", "1", "1", "vm_ops"]);
    assert_eq!((code, err.as_str()), (0, ""));
    assert_eq!(
        out,
        "a x||y,z\nb a|b|c|-\nc x|,y,z|-\nd |,y,z\n\
         1490488290 -71661746 1495541274 1265289404 1455492444\n3 3 2 0 1 / 1 0 1\n\n"
    );
}

#[test]
fn splines_and_their_inverse() {
    // Worked out from OSL's splineimpl.h and OIIO's invert() in float32 by
    // shadevm/tests/data/spline_ref.py (see shadevm/tests/vm_conformance.rs): the six bases
    // at x = 0.3, x clamped, a knot count, an unknown basis (linear), a colour bezier, and
    // splineinverse inside and outside the knots.
    let (out, err, code) = shade(&["-g", "1", "1", "vm_spline"]);
    assert_eq!((code, err.as_str()), (0, ""));
    assert_eq!(
        out,
        "fs 3.872 2.448 3.17733 2.4 3.6 4\nedges 1 5 5 3.064 3.6\ncs 0.9 0.748 2.477\n\
         inv 0.5 0.718641 0.166667 0 1 0.5\n\n"
    );
    // x and knots from the command line. x = 0.75: linear over k's 4 segments is knot 4
    // (3), constant knot 4 too. mono = {0, 0, 1, 2, 3, 3}: linear is 3x on [0, 1], so
    // splineinverse("linear", 0.55) = 0.55/3.
    let (out, err, code) = shade(&[
        "--param",
        "x",
        "0.75",
        "--param:type=float[6]",
        "mono",
        "0,0,1,2,3,3",
        "vm_spline",
    ]);
    assert_eq!((code, err.as_str()), (0, ""), "{out}");
    assert!(out.starts_with("fs 3 3.375 3.16667 3.125 3 3\n"), "{out}");
    assert!(out.contains("\ninv 0.183333 "), "{out}");
}

#[test]
fn gettextureinfo_of_a_written_exr_and_a_missing_file() {
    use exr::prelude::*;
    // 5×3 RGBA at (1, 2) in an 8×6 display window; R = x, G = y, B = x·y, A = 0.5, whose
    // means are 2, 1, 2 and 0.5 (see shadevm/tests/vm_conformance.rs).
    let dir = std::env::temp_dir().join(format!("nodal-shade-texinfo-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("info.exr");
    let channels: Vec<AnyChannel<FlatSamples>> = ["R", "G", "B", "A"]
        .iter()
        .enumerate()
        .map(|(c, name)| {
            let v = (0..15)
                .map(|i| {
                    let (x, y) = ((i % 5) as f32, (i / 5) as f32);
                    [x, y, x * y, 0.5][c]
                })
                .collect();
            AnyChannel::new(*name, FlatSamples::F32(v))
        })
        .collect();
    let mut attrs = LayerAttributes::named("");
    attrs.layer_position = Vec2(1, 2);
    let layer = Layer::new(
        (5, 3),
        attrs,
        Encoding::FAST_LOSSLESS,
        AnyChannels::sort(channels.into()),
    );
    let window = IntegerBounds::new((0, 0), (8, 6));
    Image::new(ImageAttributes::new(window), layer)
        .write()
        .to_file(&path)
        .unwrap();
    let file = path.to_str().unwrap();
    let (out, err, code) = shade(&["--param", "filename", file, "vm_texinfo"]);
    assert_eq!((code, err.as_str()), (0, ""));
    assert_eq!(
        out,
        "ok 1 1 1 1 1 1 1 1 1 0 0 1\n\
         exists 1 res 5 3 1 channels 4 type Plain Texture wrong 1\n\
         data 1 2 5 4 display 0 0 7 5\navg 2 1 2 alpha 0.5\n\n"
    );
    // The default file name does not exist: only "exists" is answered (with 0).
    let (out, err, code) = shade(&["vm_texinfo"]);
    assert_eq!(code, 0);
    assert!(
        out.starts_with("ok 1 0 0 0 0 0 0 0 0 0 0 1\nexists 0 res -1 -1 -1 channels -1"),
        "{out}"
    );
    assert!(
        err.contains(
            "[RendererServices::get_texture_info] Invalid image file \"no-such-file.exr\""
        ),
        "{err}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn environment_of_a_written_lat_long_map() {
    use exr::prelude::*;
    // 8×4 RGB: R = x, G = y, B = x² + y³ (texel (x, y)), z up. Texel (4, 1)'s centre is
    // azimuth π/8, elevation π/8 (see shadevm/tests/vm_conformance.rs).
    let dir = std::env::temp_dir().join(format!("nodal-shade-env-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("env.exr");
    let channels: Vec<AnyChannel<FlatSamples>> = ["R", "G", "B"]
        .iter()
        .enumerate()
        .map(|(c, name)| {
            let v = (0..32)
                .map(|i| {
                    let (x, y) = ((i % 8) as f32, (i / 8) as f32);
                    [x, y, x * x + y * y * y][c]
                })
                .collect();
            AnyChannel::new(*name, FlatSamples::F32(v))
        })
        .collect();
    let layer = Layer::new(
        (8, 4),
        LayerAttributes::named(""),
        Encoding::FAST_LOSSLESS,
        AnyChannels::sort(channels.into()),
    );
    Image::from_layer(layer).write().to_file(&path).unwrap();
    let a = std::f32::consts::FRAC_PI_8;
    let r = format!("{},{},{}", a.cos(), a.sin(), a.tan());
    let (out, err, code) = shade(&[
        "--param",
        "filename",
        path.to_str().unwrap(),
        "--param:type=vector",
        "dir",
        &r,
        "-o",
        "closest",
        "null",
        "-o",
        "blurred",
        "null",
        "-o",
        "missing",
        "null",
        "--print",
        "vm_env",
    ]);
    assert_eq!(code, 0, "{err}");
    // Texel (4, 1) = (4, 1, 17); a 100-radian blur is the mean (3.5, 1.5, 17.5 + 9);
    // the missing file gives its missingcolor.
    assert!(
        out.contains("closest : 4 1 17\n  blurred : 3.5 1.5 26.5\n  missing : 1 0 1\n"),
        "{out}"
    );
    // The lookup without missingcolor reports the missing file.
    assert!(err.contains("no-such-env.exr"), "{err}");
    let _ = std::fs::remove_dir_all(&dir);
}
