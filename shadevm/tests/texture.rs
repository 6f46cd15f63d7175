//! The texture system against small EXR files written here: coordinate conventions, wrap
//! modes, MIP selection, channel rules, missing files, the memory bound, threads, and
//! robustness against arbitrary input.

use std::path::{Path, PathBuf};
use std::sync::OnceLock;
use std::sync::atomic::{AtomicUsize, Ordering};

use exr::prelude::{
    AnyChannel, AnyChannels, Encoding, FlatSamples, Image, Layer, LayerAttributes, Text,
    WritableImage, f16,
};
use nodal_shadevm::texture::{Interp, TextureOpt, TextureSystem, Wrap};
use proptest::prelude::*;

// ---------------------------------------------------------------------------------------
// Fixtures

/// A fresh directory under the system temp dir, unique per process and call.
fn temp_dir() -> PathBuf {
    static N: AtomicUsize = AtomicUsize::new(0);
    let n = N.fetch_add(1, Ordering::Relaxed);
    let dir = std::env::temp_dir().join(format!("nodal-texture-{}-{n}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// Writes `channels` (name, per-pixel values row-major top first) as a float EXR.
fn write_exr_with(
    path: &Path,
    w: usize,
    h: usize,
    channels: Vec<AnyChannel<FlatSamples>>,
    wrapmodes: Option<&str>,
) {
    let mut attrs = LayerAttributes::named("");
    if let Some(wm) = wrapmodes {
        attrs.wrap_mode_name = Some(Text::from(wm));
    }
    let layer = Layer::new(
        (w, h),
        attrs,
        Encoding::FAST_LOSSLESS,
        AnyChannels::sort(channels.into()),
    );
    Image::from_layer(layer).write().to_file(path).unwrap();
}

fn write_exr(
    path: &Path,
    w: usize,
    h: usize,
    names: &[&str],
    f: impl Fn(usize, usize, usize) -> f32,
) {
    let channels = names
        .iter()
        .enumerate()
        .map(|(c, name)| {
            let v = (0..w * h).map(|i| f(i % w, i / w, c)).collect();
            AnyChannel::new(*name, FlatSamples::F32(v))
        })
        .collect();
    write_exr_with(path, w, h, channels, None);
}

fn path_str(p: &Path) -> &str {
    p.to_str().unwrap()
}

/// A texel value that encodes its position and channel.
fn code(x: usize, y: usize, c: usize) -> f32 {
    (100 * y + 10 * x + c) as f32
}

fn opt(interp: Interp, wrap: Wrap) -> TextureOpt {
    TextureOpt {
        swrap: wrap,
        twrap: wrap,
        interp,
        ..TextureOpt::default()
    }
}

/// Point lookup (zero derivatives) of `n` channels.
fn point(ts: &TextureSystem, path: &str, o: &TextureOpt, s: f32, t: f32, n: usize) -> Vec<f32> {
    let mut out = vec![f32::NAN; n];
    ts.texture(path, o, s, t, 0.0, 0.0, 0.0, 0.0, &mut out, None)
        .unwrap();
    out
}

fn close(a: f32, b: f32) -> bool {
    (a - b).abs() <= 1e-4 * (1.0 + b.abs())
}

// ---------------------------------------------------------------------------------------
// Coordinates and interpolation

#[test]
fn pixel_centres_give_exact_texels() {
    let dir = temp_dir();
    let p = dir.join("codes.exr");
    let (w, h) = (5, 3);
    write_exr(&p, w, h, &["R", "G", "B"], code);
    let ts = TextureSystem::new(1 << 20);
    for interp in [Interp::Bilinear, Interp::Closest] {
        let o = opt(interp, Wrap::Clamp);
        for y in 0..h {
            for x in 0..w {
                let s = (x as f32 + 0.5) / w as f32;
                let t = (y as f32 + 0.5) / h as f32;
                let v = point(&ts, path_str(&p), &o, s, t, 3);
                for (c, &got) in v.iter().enumerate() {
                    assert_eq!(got, code(x, y, c), "{interp:?} texel ({x},{y}) channel {c}");
                }
            }
        }
    }
}

#[test]
fn t_zero_is_the_first_scanline() {
    let dir = temp_dir();
    let p = dir.join("rows.exr");
    // Row 0 (first scanline written) is 1, row 1 is 2.
    write_exr(&p, 2, 2, &["Y"], |_, y, _| (y + 1) as f32);
    let ts = TextureSystem::new(1 << 20);
    let o = opt(Interp::Closest, Wrap::Clamp);
    assert_eq!(point(&ts, path_str(&p), &o, 0.5, 0.1, 1), [1.0]);
    assert_eq!(point(&ts, path_str(&p), &o, 0.5, 0.9, 1), [2.0]);
    // And s = 0 is the left column.
    let p2 = dir.join("cols.exr");
    write_exr(&p2, 2, 2, &["Y"], |x, _, _| (x + 1) as f32);
    assert_eq!(point(&ts, path_str(&p2), &o, 0.1, 0.5, 1), [1.0]);
    assert_eq!(point(&ts, path_str(&p2), &o, 0.9, 0.5, 1), [2.0]);
}

#[test]
fn bilinear_midpoints_average_neighbours() {
    let dir = temp_dir();
    let p = dir.join("codes.exr");
    let (w, h) = (4, 4);
    write_exr(&p, w, h, &["R", "G", "B"], code);
    let ts = TextureSystem::new(1 << 20);
    let o = opt(Interp::Bilinear, Wrap::Clamp);
    // Between texels (1,2) and (2,2): s on the shared edge, t at the row centre.
    let v = point(&ts, path_str(&p), &o, 2.0 / 4.0, 2.5 / 4.0, 3);
    for (c, &got) in v.iter().enumerate() {
        assert!(close(got, (code(1, 2, c) + code(2, 2, c)) / 2.0));
    }
    // The corner shared by four texels.
    let v = point(&ts, path_str(&p), &o, 1.0 / 4.0, 1.0 / 4.0, 3);
    let avg = (code(0, 0, 0) + code(1, 0, 0) + code(0, 1, 0) + code(1, 1, 0)) / 4.0;
    assert!(close(v[0], avg));
    // A quarter of the way: weights 3/4 and 1/4.
    let v = point(&ts, path_str(&p), &o, 1.75 / 4.0, 0.5 / 4.0, 1);
    assert!(close(v[0], 0.75 * code(1, 0, 0) + 0.25 * code(2, 0, 0)));
}

#[test]
fn bicubic_is_smooth_and_bounded() {
    let dir = temp_dir();
    let p = dir.join("ramp.exr");
    write_exr(&p, 8, 8, &["Y"], |x, _, _| x as f32);
    let ts = TextureSystem::new(1 << 20);
    // A B-spline reproduces linear ramps exactly away from the edges.
    for interp in [Interp::Bicubic, Interp::SmartBicubic] {
        let o = opt(interp, Wrap::Clamp);
        let v = point(&ts, path_str(&p), &o, 4.25 / 8.0, 0.5, 1);
        assert!(close(v[0], 3.75), "{interp:?}: {}", v[0]);
    }
}

// ---------------------------------------------------------------------------------------
// Wrap modes

/// A 4x1 row 1, 2, 3, 4 (and its transpose), read with closest at texel index `i`.
#[test]
fn every_wrap_mode() {
    let dir = temp_dir();
    let row = dir.join("row.exr");
    let col = dir.join("col.exr");
    write_exr(&row, 4, 1, &["Y"], |x, _, _| (x + 1) as f32);
    write_exr(&col, 1, 4, &["Y"], |_, y, _| (y + 1) as f32);
    let ts = TextureSystem::new(1 << 20);
    let at = |i: i32| (i as f32 + 0.5) / 4.0;
    #[rustfmt::skip]
    let cases: [(Wrap, [f32; 6]); 4] = [
        // texel:          -2   -1    4    5    9   -5
        (Wrap::Black,    [0.0, 0.0, 0.0, 0.0, 0.0, 0.0]),
        (Wrap::Clamp,    [1.0, 1.0, 4.0, 4.0, 4.0, 1.0]),
        (Wrap::Periodic, [3.0, 4.0, 1.0, 2.0, 2.0, 4.0]),
        (Wrap::Mirror,   [2.0, 1.0, 4.0, 3.0, 2.0, 4.0]),
    ];
    for (wrap, want) in cases {
        for (i, want) in [-2, -1, 4, 5, 9, -5].into_iter().zip(want) {
            let so = TextureOpt {
                swrap: wrap,
                twrap: Wrap::Clamp,
                ..opt(Interp::Closest, wrap)
            };
            let to = TextureOpt {
                swrap: Wrap::Clamp,
                twrap: wrap,
                ..opt(Interp::Closest, wrap)
            };
            assert_eq!(
                point(&ts, path_str(&row), &so, at(i), 0.5, 1),
                [want],
                "s {wrap:?} {i}"
            );
            assert_eq!(
                point(&ts, path_str(&col), &to, 0.5, at(i), 1),
                [want],
                "t {wrap:?} {i}"
            );
        }
    }
    // Bilinear across the seam: periodic blends the last and first texels.
    let o = opt(Interp::Bilinear, Wrap::Periodic);
    assert!(close(point(&ts, path_str(&row), &o, 0.0, 0.5, 1)[0], 2.5));
    let o = opt(Interp::Bilinear, Wrap::Black);
    assert!(close(point(&ts, path_str(&row), &o, 0.0, 0.5, 1)[0], 0.5));
    // Huge periodic coordinates: no panic, and integers of s land on the same texel.
    let o = opt(Interp::Closest, Wrap::Periodic);
    assert_eq!(
        point(&ts, path_str(&row), &o, 1000.0 + at(1), 0.5, 1),
        [2.0]
    );
    assert_eq!(
        point(&ts, path_str(&row), &o, -1000.0 + at(2), 0.5, 1),
        [3.0]
    );
    for s in [1e30f32, -1e30, f32::MAX, f32::MIN] {
        assert!(point(&ts, path_str(&row), &o, s, 0.5, 1)[0].is_finite());
    }
}

#[test]
fn default_wrap_is_file_metadata_else_black() {
    let dir = temp_dir();
    let plain = dir.join("plain.exr");
    let tagged = dir.join("tagged.exr");
    write_exr(&plain, 4, 1, &["Y"], |x, _, _| (x + 1) as f32);
    let ch = vec![AnyChannel::new(
        "Y",
        FlatSamples::F32(vec![1.0, 2.0, 3.0, 4.0]),
    )];
    write_exr_with(&tagged, 4, 1, ch, Some("periodic,clamp"));
    let ts = TextureSystem::new(1 << 20);
    let o = opt(Interp::Closest, Wrap::Default);
    assert_eq!(point(&ts, path_str(&plain), &o, -0.125, 0.5, 1), [0.0]);
    assert_eq!(point(&ts, path_str(&tagged), &o, -0.125, 0.5, 1), [4.0]);
    // twrap from the tag is clamp.
    assert_eq!(point(&ts, path_str(&tagged), &o, 0.125, 7.0, 1), [1.0]);
    // An explicit mode overrides the tag.
    let o = opt(Interp::Closest, Wrap::Black);
    assert_eq!(point(&ts, path_str(&tagged), &o, -0.125, 0.5, 1), [0.0]);
}

#[test]
fn names_parse() {
    assert_eq!(Wrap::from_name("periodic"), Some(Wrap::Periodic));
    assert_eq!(Wrap::from_name("mirror"), Some(Wrap::Mirror));
    assert_eq!(Wrap::from_name("black"), Some(Wrap::Black));
    assert_eq!(Wrap::from_name("clamp"), Some(Wrap::Clamp));
    assert_eq!(Wrap::from_name("default"), Some(Wrap::Default));
    assert_eq!(Wrap::from_name("bogus"), None);
    assert_eq!(Interp::from_name("closest"), Some(Interp::Closest));
    assert_eq!(Interp::from_name("bilinear"), Some(Interp::Bilinear));
    assert_eq!(Interp::from_name("linear"), Some(Interp::Bilinear));
    assert_eq!(Interp::from_name("bicubic"), Some(Interp::Bicubic));
    assert_eq!(
        Interp::from_name("smartbicubic"),
        Some(Interp::SmartBicubic)
    );
    assert_eq!(Interp::from_name("smartcubic"), Some(Interp::SmartBicubic));
    assert_eq!(Interp::from_name("nearest-ish"), None);
}

// ---------------------------------------------------------------------------------------
// MIP levels

fn checker(dir: &Path) -> PathBuf {
    let p = dir.join("checker.exr");
    write_exr(&p, 64, 64, &["Y"], |x, y, _| ((x + y) % 2) as f32);
    p
}

#[test]
fn large_footprints_average_a_checkerboard_to_grey() {
    let dir = temp_dir();
    let p = checker(&dir);
    let p = path_str(&p);
    let ts = TextureSystem::new(1 << 20);
    let o = opt(Interp::Bilinear, Wrap::Periodic);
    let look = |d: f32, o: &TextureOpt| {
        let mut v = [0.0];
        ts.texture(p, o, 0.3, 0.7, d, 0.0, 0.0, d, &mut v, None)
            .unwrap();
        v[0]
    };
    // A texel centre, point sampled: exactly black or white.
    let c = (10.5 / 64.0, 20.5 / 64.0);
    assert_eq!(point(&ts, p, &o, c.0, c.1, 1), [0.0]);
    // Footprints of 2, 4, 8 ... texels and the infinite one: grey.
    for d in [2.0 / 64.0, 4.0 / 64.0, 0.5, 1.0, 10.0, f32::INFINITY] {
        assert!(close(look(d, &o), 0.5), "footprint {d}: {}", look(d, &o));
    }
    // Width scales the footprint: 0 point-samples even a huge derivative.
    let zero_width = TextureOpt { width: 0.0, ..o };
    let mut v = [0.0];
    ts.texture(p, &zero_width, c.0, c.1, 1.0, 0.0, 0.0, 1.0, &mut v, None)
        .unwrap();
    assert_eq!(v, [0.0]);
    // Blur alone (a tenth of the image) also lands on grey.
    let blurred = TextureOpt { blur: 0.1, ..o };
    assert!(close(point(&ts, p, &blurred, c.0, c.1, 1)[0], 0.5));
    // The larger derivative axis wins: dsdx tiny, dsdy big.
    let mut v = [0.0];
    ts.texture(p, &o, c.0, c.1, 0.0, 0.0, 0.0, 0.25, &mut v, None)
        .unwrap();
    assert!(close(v[0], 0.5));
    // Between 1 and 2 texels: trilinear between the exact texel and the grey level.
    let mut v = [0.0];
    ts.texture(
        p,
        &o,
        c.0,
        c.1,
        1.5 / 64.0,
        0.0,
        0.0,
        1.5 / 64.0,
        &mut v,
        None,
    )
    .unwrap();
    let w = 1.5f32.log2();
    assert!(close(v[0], 0.5 * w), "{} vs {}", v[0], 0.5 * w);
}

#[test]
fn coarsest_level_is_the_image_mean_for_odd_sizes() {
    let dir = temp_dir();
    let p = dir.join("odd.exr");
    write_exr(&p, 7, 5, &["Y"], |x, y, _| (x * 5 + y) as f32);
    let ts = TextureSystem::new(1 << 20);
    let o = opt(Interp::Bilinear, Wrap::Clamp);
    let mut v = [0.0];
    ts.texture(path_str(&p), &o, 0.5, 0.5, 1e6, 0.0, 0.0, 1e6, &mut v, None)
        .unwrap();
    assert!(close(v[0], 17.0), "{}", v[0]); // mean of 0..35
}

// ---------------------------------------------------------------------------------------
// Channels, alpha, missing files

#[test]
fn firstchannel_and_alpha() {
    let dir = temp_dir();
    let rgba = dir.join("rgba.exr");
    let rgb = dir.join("rgb.exr");
    // Written in an unsorted order: lookups still see R, G, B, A.
    write_exr(&rgba, 2, 2, &["A", "B", "G", "R"], |_, _, c| {
        [4.0, 3.0, 2.0, 1.0][c]
    });
    write_exr(&rgb, 2, 2, &["R", "G", "B"], |_, _, c| (c + 1) as f32);
    let ts = TextureSystem::new(1 << 20);
    let o = opt(Interp::Bilinear, Wrap::Clamp);
    let look = |p: &Path, o: &TextureOpt, n: usize| {
        let mut out = vec![0.0; n];
        let mut a = f32::NAN;
        ts.texture(
            path_str(p),
            o,
            0.5,
            0.5,
            0.0,
            0.0,
            0.0,
            0.0,
            &mut out,
            Some(&mut a),
        )
        .unwrap();
        (out, a)
    };
    assert_eq!(look(&rgba, &o, 3), (vec![1.0, 2.0, 3.0], 4.0));
    assert_eq!(look(&rgba, &o, 1), (vec![1.0], 2.0));
    let g = TextureOpt {
        firstchannel: 1,
        ..o
    };
    assert_eq!(look(&rgba, &g, 1), (vec![2.0], 3.0));
    // RGB has no alpha: it is `fill`, as OSL's extra-channel request gets from OIIO.
    assert_eq!(look(&rgb, &o, 3), (vec![1.0, 2.0, 3.0], 0.0));
    let f = TextureOpt { fill: 0.5, ..o };
    assert_eq!(look(&rgb, &f, 3), (vec![1.0, 2.0, 3.0], 0.5));
    // firstchannel past the end: everything is fill.
    let far = TextureOpt {
        firstchannel: 9,
        fill: 0.25,
        ..o
    };
    assert_eq!(look(&rgb, &far, 3), (vec![0.25; 3], 0.25));
}

#[test]
fn channels_beyond_the_file_get_fill_unless_gray_to_rgb() {
    let dir = temp_dir();
    let y = dir.join("y.exr");
    let ya = dir.join("ya.exr");
    write_exr(&y, 2, 2, &["Y"], |_, _, _| 0.75);
    write_exr(&ya, 2, 2, &["A", "Y"], |_, _, c| [0.5, 0.75][c]);
    let ts = TextureSystem::new(1 << 20);
    let o = TextureOpt {
        fill: 0.25,
        ..opt(Interp::Bilinear, Wrap::Clamp)
    };
    assert_eq!(
        point(&ts, path_str(&y), &o, 0.5, 0.5, 3),
        [0.75, 0.25, 0.25]
    );
    // Y before A.
    assert_eq!(point(&ts, path_str(&ya), &o, 0.5, 0.5, 2), [0.75, 0.5]);
    ts.set_gray_to_rgb(true);
    assert_eq!(
        point(&ts, path_str(&y), &o, 0.5, 0.5, 3),
        [0.75, 0.75, 0.75]
    );
    let mut out = [0.0; 3];
    let mut a = 0.0;
    ts.texture(
        path_str(&ya),
        &o,
        0.5,
        0.5,
        0.0,
        0.0,
        0.0,
        0.0,
        &mut out,
        Some(&mut a),
    )
    .unwrap();
    assert_eq!((out, a), ([0.75, 0.75, 0.75], 0.5));
}

#[test]
fn half_and_uint_channels_load() {
    let dir = temp_dir();
    let p = dir.join("mixed.exr");
    let r = AnyChannel::new("R", FlatSamples::F16(vec![f16::from_f32(0.5); 4]));
    let g = AnyChannel::new("G", FlatSamples::U32(vec![7; 4]));
    let b = AnyChannel::new("B", FlatSamples::F32(vec![2.5; 4]));
    write_exr_with(&p, 2, 2, vec![r, g, b], None);
    let ts = TextureSystem::new(1 << 20);
    let o = opt(Interp::Bilinear, Wrap::Clamp);
    assert_eq!(point(&ts, path_str(&p), &o, 0.5, 0.5, 3), [0.5, 7.0, 2.5]);
}

#[test]
fn missing_files_use_missingcolor_or_fail_once() {
    let dir = temp_dir();
    let gone = dir.join("does-not-exist.exr");
    let gone = path_str(&gone);
    let ts = TextureSystem::new(1 << 20);
    let o = TextureOpt {
        missingcolor: Some([0.1, 0.2, 0.3, 0.4]),
        missingalpha: 0.9,
        ..TextureOpt::default()
    };
    let mut out = [0.0; 3];
    let mut a = 0.0;
    ts.texture(
        gone,
        &o,
        0.5,
        0.5,
        0.0,
        0.0,
        0.0,
        0.0,
        &mut out,
        Some(&mut a),
    )
    .unwrap();
    assert_eq!((out, a), ([0.1, 0.2, 0.3], 0.9));

    let o = TextureOpt {
        fill: 0.5,
        ..TextureOpt::default()
    };
    for _ in 0..3 {
        let mut out = [9.0; 3];
        let e = ts
            .texture(gone, &o, 0.5, 0.5, 0.0, 0.0, 0.0, 0.0, &mut out, None)
            .unwrap_err();
        assert_eq!(out, [0.5; 3]);
        assert_eq!(e.path, gone);
        assert!(e.to_string().contains(gone) && !e.reason.is_empty(), "{e}");
    }
    assert!(ts.image(gone).is_err());
    let st = ts.stats();
    assert_eq!((st.decodes, st.files_failed, st.files_loaded), (1, 1, 0));

    // Not an EXR at all.
    let junk = dir.join("junk.exr");
    std::fs::write(&junk, b"definitely not an image").unwrap();
    let e = ts.image(path_str(&junk)).unwrap_err();
    assert!(e.reason.contains("EXR"), "{e}");
}

#[test]
fn image_gives_level_zero_top_row_first() {
    let dir = temp_dir();
    let p = dir.join("env.exr");
    write_exr(&p, 6, 3, &["R", "G", "B"], code);
    let ts = TextureSystem::new(1 << 20);
    let img = ts.image(path_str(&p)).unwrap();
    assert_eq!((img.width(), img.height(), img.channels()), (6, 3, 3));
    for y in 0..3 {
        for x in 0..6 {
            assert_eq!(
                img.texel(x, y),
                [code(x, y, 0), code(x, y, 1), code(x, y, 2)]
            );
            assert_eq!(img.data()[(y * 6 + x) * 3 + 1], code(x, y, 1));
        }
    }
}

#[test]
fn invalidate_reloads_changed_files() {
    let dir = temp_dir();
    let p = dir.join("changing.exr");
    write_exr(&p, 2, 2, &["Y"], |_, _, _| 1.0);
    let ts = TextureSystem::new(1 << 20);
    let o = opt(Interp::Bilinear, Wrap::Clamp);
    assert_eq!(point(&ts, path_str(&p), &o, 0.5, 0.5, 1), [1.0]);
    write_exr(&p, 2, 2, &["Y"], |_, _, _| 2.0);
    // Not re-checked on disk...
    assert_eq!(point(&ts, path_str(&p), &o, 0.5, 0.5, 1), [1.0]);
    ts.invalidate(path_str(&p));
    assert_eq!(point(&ts, path_str(&p), &o, 0.5, 0.5, 1), [2.0]);
    write_exr(&p, 2, 2, &["Y"], |_, _, _| 3.0);
    ts.invalidate_all();
    assert_eq!(point(&ts, path_str(&p), &o, 0.5, 0.5, 1), [3.0]);
    assert_eq!(ts.stats().files_loaded, 1);
}

// ---------------------------------------------------------------------------------------
// Memory bound and threads

/// `n` RGB 32x32 files, distinct contents; level 0 is 12 KiB, the pyramid 16 KiB.
fn many_files(dir: &Path, n: usize) -> Vec<String> {
    (0..n)
        .map(|i| {
            let p = dir.join(format!("f{i}.exr"));
            write_exr(&p, 32, 32, &["R", "G", "B"], |x, y, c| {
                ((x * 7 + y * 13 + c * 5 + i * 11) % 17) as f32 / 16.0
            });
            p.to_str().unwrap().to_owned()
        })
        .collect()
}

/// A deterministic workload: (file, s, t, derivative, interp) across files and footprints.
fn workload(files: usize, len: usize) -> Vec<(usize, f32, f32, f32, Interp)> {
    let mut x = 0x2545_f491_u32;
    let mut next = || {
        x ^= x << 13;
        x ^= x >> 17;
        x ^= x << 5;
        x
    };
    (0..len)
        .map(|_| {
            let f = next() as usize % files;
            let s = (next() % 10_000) as f32 / 5_000.0 - 0.5;
            let t = (next() % 10_000) as f32 / 5_000.0 - 0.5;
            let d = [0.0, 0.01, 0.05, 0.2, 1.0][next() as usize % 5];
            let interp =
                [Interp::Bilinear, Interp::Closest, Interp::SmartBicubic][next() as usize % 3];
            (f, s, t, d, interp)
        })
        .collect()
}

fn run(
    ts: &TextureSystem,
    files: &[String],
    work: &[(usize, f32, f32, f32, Interp)],
    check_bound: bool,
) -> Vec<[f32; 4]> {
    work.iter()
        .map(|&(f, s, t, d, interp)| {
            let o = opt(interp, Wrap::Periodic);
            let mut out = [0.0; 3];
            let mut a = 0.0;
            ts.texture(&files[f], &o, s, t, d, 0.0, 0.0, d, &mut out, Some(&mut a))
                .unwrap();
            if check_bound {
                let st = ts.stats();
                assert!(st.bytes <= st.max_bytes, "{} > {}", st.bytes, st.max_bytes);
            }
            [out[0], out[1], out[2], a]
        })
        .collect()
}

#[test]
fn memory_bound_holds_and_results_match_an_unbounded_cache() {
    let dir = temp_dir();
    let files = many_files(&dir, 8);
    let work = workload(files.len(), 600);
    let unbounded = TextureSystem::new(usize::MAX);
    let reference = run(&unbounded, &files, &work, false);
    assert_eq!(unbounded.stats().evictions, 0);
    assert_eq!(unbounded.stats().decodes, 8);

    let budget = 40 * 1024; // room for about two and a half files' pyramids
    let bounded = TextureSystem::new(budget);
    assert_eq!(run(&bounded, &files, &work, true), reference);
    let st = bounded.stats();
    assert!(st.evictions > 0 && st.decodes > 8, "{st:?}");
    assert!(st.hits > 0 && st.misses > 0, "{st:?}");

    // A budget smaller than level 0: lookups still work, reading levels transiently.
    let tiny = TextureSystem::new(4 * 1024);
    assert_eq!(run(&tiny, &files, &work, true), reference);

    // Shrinking the budget evicts at once.
    unbounded.set_max_bytes(20 * 1024);
    let st = unbounded.stats();
    assert!(st.bytes <= 20 * 1024 && st.evictions > 0, "{st:?}");
    assert_eq!(run(&unbounded, &files, &work, true), reference);
}

#[test]
fn concurrent_lookups_match_a_single_thread() {
    let dir = temp_dir();
    let files = many_files(&dir, 6);
    let work = workload(files.len(), 400);
    let reference = run(&TextureSystem::new(usize::MAX), &files, &work, false);
    for budget in [usize::MAX, 30 * 1024] {
        let ts = TextureSystem::new(budget);
        std::thread::scope(|scope| {
            let handles: Vec<_> = (0..8)
                .map(|k| {
                    let (ts, files, work) = (&ts, &files, &work);
                    scope.spawn(move || {
                        // Each thread walks the workload from a different start.
                        let mut rotated = work.clone();
                        rotated.rotate_left(k * 50);
                        let mut got = run(ts, files, &rotated, true);
                        got.rotate_right(k * 50);
                        got
                    })
                })
                .collect();
            for h in handles {
                assert_eq!(h.join().unwrap(), reference);
            }
        });
        let st = ts.stats();
        assert!(st.bytes <= st.max_bytes);
        if budget == usize::MAX {
            // Concurrent first use decodes each file once.
            assert_eq!(st.decodes, files.len() as u64);
        }
    }
}

// ---------------------------------------------------------------------------------------
// Robustness

fn robust_fixture() -> &'static (TextureSystem, String) {
    static FIXTURE: OnceLock<(TextureSystem, String)> = OnceLock::new();
    FIXTURE.get_or_init(|| {
        let dir = temp_dir();
        let p = dir.join("robust.exr");
        write_exr(&p, 7, 3, &["R", "G", "B", "A"], |x, y, c| {
            code(x, y, c) / 300.0
        });
        // A small budget so eviction paths run too.
        (TextureSystem::new(200), p.to_str().unwrap().to_owned())
    })
}

fn any_wrap() -> impl Strategy<Value = Wrap> {
    prop_oneof![
        Just(Wrap::Default),
        Just(Wrap::Black),
        Just(Wrap::Clamp),
        Just(Wrap::Periodic),
        Just(Wrap::Mirror)
    ]
}

fn any_interp() -> impl Strategy<Value = Interp> {
    prop_oneof![
        Just(Interp::Closest),
        Just(Interp::Bilinear),
        Just(Interp::Bicubic),
        Just(Interp::SmartBicubic)
    ]
}

proptest! {
    #[test]
    fn arbitrary_lookups_are_finite(
        s in any::<f32>(), t in any::<f32>(),
        d in proptest::array::uniform4(any::<f32>()),
        width in any::<f32>(), blur in any::<f32>(),
        swrap in any_wrap(), twrap in any_wrap(), interp in any_interp(),
        firstchannel in 0u32..6, nout in 0usize..5,
    ) {
        let (ts, path) = robust_fixture();
        let o = TextureOpt { swrap, twrap, interp, firstchannel, width, blur, ..TextureOpt::default() };
        let mut out = vec![f32::NAN; nout];
        let mut a = f32::NAN;
        ts.texture(path, &o, s, t, d[0], d[1], d[2], d[3], &mut out, Some(&mut a)).unwrap();
        prop_assert!(out.iter().all(|v| v.is_finite()) && a.is_finite(), "{out:?} {a}");
        prop_assert!(ts.stats().bytes <= 200);
    }
}

#[test]
fn texture_system_is_send_and_sync() {
    fn assert_send_sync<T: Send + Sync>() {}
    assert_send_sync::<TextureSystem>();
}

#[test]
fn texture_info_names_and_types() {
    use nodal_shadevm::texture::InfoDest;
    let dir = temp_dir();
    let p = dir.join("info.exr");
    write_exr(&p, 3, 2, &["R", "G", "B"], code);
    let ts = TextureSystem::new(1 << 20);
    let path = path_str(&p);
    let ints = |name: &str, n: usize| {
        let mut d = vec![-1; n];
        let ok = ts.texture_info(path, name, InfoDest::Int(&mut d)).unwrap();
        (ok, d)
    };
    // A data window at the origin equal to the display window; int[6] puts z = 0 between.
    assert_eq!(ints("datawindow", 6), (true, vec![0, 0, 0, 2, 1, 0]));
    assert_eq!(ints("displaywindow", 4), (true, vec![0, 0, 2, 1]));
    assert_eq!(ints("subimages", 1), (true, vec![1]));
    assert_eq!(ints("channels", 1), (true, vec![3]));
    // Wrong sizes are not answered and leave the destination alone.
    assert_eq!(ints("datawindow", 5), (false, vec![-1; 5]));
    assert_eq!(ints("channels", 2), (false, vec![-1; 2]));
    let mut s = String::new();
    assert!(
        ts.texture_info(path, "textureformat", InfoDest::Str(&mut s))
            .unwrap()
    );
    assert_eq!(s, "Plain Texture");
    let mut f = [0.0f32; 1];
    assert!(
        !ts.texture_info(path, "channels", InfoDest::Float(&mut f))
            .unwrap()
    );
    // A missing file: "exists" is 0 without an error, anything else is the error.
    let missing = dir.join("missing.exr");
    let mut e = [7];
    let ok = ts.texture_info(path_str(&missing), "exists", InfoDest::Int(&mut e));
    assert_eq!((ok, e), (Ok(true), [0]));
    let err = ts
        .texture_info(path_str(&missing), "channels", InfoDest::Int(&mut e))
        .unwrap_err();
    assert_eq!(err.path, path_str(&missing));
}

#[test]
fn latlong_directions() {
    use nodal_shadevm::texture::latlong;
    // z up: +x is the centre column (s = ½), +y a quarter turn on, +z the top row.
    let near = |(s, t): (f32, f32), (ws, wt): (f32, f32)| {
        assert!(close(s, ws) && close(t, wt), "({s}, {t}) vs ({ws}, {wt})")
    };
    near(latlong(glam::Vec3::X, false), (0.5, 0.5));
    near(latlong(glam::Vec3::Y, false), (0.75, 0.5));
    near(latlong(glam::Vec3::Z, false), (0.5, 0.0));
    // −ẑ is (−0, −0, −1): atan2(−0, −0) = −π, so s = 0 (as C's atan2f in OIIO).
    near(latlong(-glam::Vec3::Z, false), (0.0, 1.0));
    // y up: +z is the centre, −x a quarter turn on, +y the top row.
    near(latlong(glam::Vec3::Z, true), (0.5, 0.5));
    near(latlong(-glam::Vec3::X, true), (0.75, 0.5));
    near(latlong(glam::Vec3::Y, true), (0.5, 0.0));
    // An elevation of π/4 is a quarter of the way down from the top.
    near(latlong(glam::Vec3::new(1.0, 0.0, 1.0), false), (0.5, 0.25));
    // Zero and NaN directions: atan2(0, 0) = 0 gives the centre; NaN becomes 0.
    near(latlong(glam::Vec3::ZERO, false), (0.5, 0.5));
    near(latlong(glam::Vec3::NAN, false), (0.0, 0.0));
}
