//! The EXR driver, read back with the `exr` crate; the null driver; driver selection
//! and layer assembly.

use std::path::PathBuf;

use exr::prelude::{FlatSamples, IntegerBounds, Vec2, read_all_flat_layers_from_file};
use half::f16;
use nodal_render::camera::{BucketOrder, PixelRect, Screen, ScreenParams, buckets};
use nodal_render::film::{Dither, PixelData, ScalarFormat, quantize};
use nodal_render::output::{
    DriverError, ExrDriver, ImageDesc, ImageLayer, NullDriver, OutputDriver, OutputLayer,
    OutputLayerParams, create_driver, image_desc,
};

fn temp_path(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("nodal-render-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir.join(name)
}

fn layer(p: OutputLayerParams) -> OutputLayer {
    let (l, w) = OutputLayer::decode(&p);
    assert!(w.is_empty(), "{w:?}");
    l
}

fn s(v: &str) -> Option<String> {
    Some(v.to_owned())
}

/// Ci (color + alpha, half), depth (scalar float), N (vector float), id (uint8), given
/// out of sortkey order.
fn layers() -> Vec<OutputLayer> {
    vec![
        layer(OutputLayerParams {
            variablename: s("Ci"),
            scalarformat: s("half"),
            withalpha: Some(1),
            sortkey: Some(2),
            ..Default::default()
        }),
        layer(OutputLayerParams {
            variablename: s("z"),
            variablesource: s("builtin"),
            layername: s("depth"),
            layertype: s("scalar"),
            scalarformat: s("float"),
            sortkey: Some(0),
            ..Default::default()
        }),
        layer(OutputLayerParams {
            variablename: s("N"),
            layertype: s("vector"),
            scalarformat: s("float"),
            sortkey: Some(1),
            ..Default::default()
        }),
        layer(OutputLayerParams {
            variablename: s("id"),
            layertype: s("scalar"),
            sortkey: Some(3),
            ..Default::default()
        }),
    ]
}

/// A value exact in half: k/64 for small k, signed so float layers see negatives.
fn value(x: i32, y: i32, c: usize, l: usize) -> f32 {
    let k = (x * 3 + y * 5 + c as i32 * 7 + l as i32 * 11).rem_euclid(64);
    (k - 16) as f32 / 64.0
}

/// The pixels of `rect` for every driver layer, as a renderer would hand them over.
fn tile_data(desc: &ImageDesc, rect: PixelRect) -> Vec<PixelData> {
    desc.layers
        .iter()
        .enumerate()
        .map(|(l, layer)| {
            let n = layer.channels.len();
            let mut values = Vec::new();
            for (x, y) in rect.pixels() {
                values.extend((0..n).map(|c| value(x, y, c, l)));
            }
            quantize(layer.format, rect, n, &values, Dither::Off)
        })
        .collect()
}

/// What the file must hold for channel `c` of driver layer `l` at (x, y).
fn expected(desc: &ImageDesc, x: i32, y: i32, c: usize, l: usize) -> f32 {
    let layer = &desc.layers[l];
    let q = quantize(
        layer.format,
        PixelRect::new(0, 0, 1, 1),
        1,
        &[value(x, y, c, l)],
        Dither::Off,
    );
    q.normalized(0).unwrap() as f32
}

fn write_image(path: &PathBuf, desc: &ImageDesc, bucket: u32, order: BucketOrder) {
    let mut d = ExrDriver::new(path);
    d.open(desc).unwrap();
    for rect in buckets(desc.data_window, bucket, order, None) {
        d.write(rect, &tile_data(desc, rect)).unwrap();
    }
    d.finish().unwrap();
}

fn check_file(path: &PathBuf, desc: &ImageDesc, written: impl Fn(i32, i32) -> bool) {
    let image = read_all_flat_layers_from_file(path).unwrap();
    assert_eq!(
        image.attributes.display_window,
        IntegerBounds::new(
            Vec2(0, 0),
            Vec2(desc.resolution[0] as usize, desc.resolution[1] as usize)
        )
    );
    assert_eq!(image.attributes.pixel_aspect, desc.pixel_aspect_ratio);
    assert_eq!(image.layer_data.len(), 1, "one part holds every layer");
    let part = &image.layer_data[0];
    let dw = desc.data_window;
    assert_eq!(part.attributes.layer_position, Vec2(dw.x0, dw.y0));
    assert_eq!(part.size, Vec2(dw.width() as usize, dw.height() as usize));
    // Every declared channel, sorted as EXR wants, with its sample type.
    let mut want: Vec<(String, usize, usize)> = Vec::new();
    for (l, layer) in desc.layers.iter().enumerate() {
        for (c, ch) in layer.channels.iter().enumerate() {
            want.push((format!("{}.{ch}", layer.name), l, c));
        }
    }
    want.sort();
    let names: Vec<String> = part
        .channel_data
        .list
        .iter()
        .map(|c| c.name.to_string())
        .collect();
    assert_eq!(names, want.iter().map(|w| w.0.clone()).collect::<Vec<_>>());
    for (channel, (name, l, c)) in part.channel_data.list.iter().zip(&want) {
        let format = desc.layers[*l].format;
        let read: Vec<f32> = match (&channel.sample_data, format) {
            (FlatSamples::F16(v), ScalarFormat::Half) => v.iter().map(|h| h.to_f32()).collect(),
            (FlatSamples::F32(v), f) if f != ScalarFormat::Half => v.clone(),
            (other, f) => panic!(
                "{name}: {f:?} stored as {:?}",
                std::mem::discriminant(other)
            ),
        };
        for (i, (x, y)) in dw.pixels().enumerate() {
            let want = if written(x, y) {
                expected(desc, x, y, *c, *l)
            } else {
                0.0
            };
            assert_eq!(read[i].to_bits(), want.to_bits(), "{name} at ({x}, {y})");
        }
    }
}

fn cropped_screen() -> Screen {
    let (screen, w) = Screen::decode(&ScreenParams {
        resolution: Some([40, 30]),
        crop: Some([[0.1, 0.2], [0.9, 1.0]]),
        pixelaspectratio: Some(1.5),
        ..Default::default()
    });
    assert!(w.is_empty());
    assert_eq!(screen.data_window(), PixelRect::new(4, 6, 36, 30));
    screen
}

#[test]
fn layers_channels_types_windows_and_values_round_trip() {
    let (desc, order, warnings) = image_desc(&cropped_screen(), &layers(), 16);
    assert!(warnings.is_empty());
    assert_eq!(order, [1, 2, 0, 3], "sorted by sortkey");
    let names: Vec<&str> = desc.layers.iter().map(|l| l.name.as_str()).collect();
    assert_eq!(names, ["depth", "N", "Ci", "id"]);
    let path = temp_path("round_trip.exr");
    write_image(&path, &desc, 16, BucketOrder::Spiral);
    check_file(&path, &desc, |_, _| true);
    let image = read_all_flat_layers_from_file(&path).unwrap();
    let names: Vec<String> = image.layer_data[0]
        .channel_data
        .list
        .iter()
        .map(|c| c.name.to_string())
        .collect();
    assert_eq!(
        names,
        [
            "Ci.A", "Ci.B", "Ci.G", "Ci.R", "N.X", "N.Y", "N.Z", "depth.Y", "id.Y"
        ]
    );
    // The same image from buckets that do not match the file's tiles.
    let path2 = temp_path("round_trip_small_buckets.exr");
    write_image(&path2, &desc, 8, BucketOrder::Circle);
    check_file(&path2, &desc, |_, _| true);
    std::fs::remove_file(path).unwrap();
    std::fs::remove_file(path2).unwrap();
}

#[test]
fn overscan_data_window_starts_left_of_and_above_the_frame() {
    let (screen, _) = Screen::decode(&ScreenParams {
        resolution: Some([20, 10]),
        overscan: Some([[3, 2], [5, 1]]),
        ..Default::default()
    });
    let (desc, _, _) = image_desc(&screen, &layers()[..2], 8);
    assert_eq!(desc.data_window, PixelRect::new(-3, -2, 25, 11));
    let path = temp_path("overscan.exr");
    write_image(&path, &desc, 8, BucketOrder::Zigzag);
    check_file(&path, &desc, |_, _| true);
    std::fs::remove_file(path).unwrap();
}

#[test]
fn unfinished_images_are_still_valid_files() {
    let (desc, _, _) = image_desc(&cropped_screen(), &layers(), 16);
    let tiles = buckets(desc.data_window, 16, BucketOrder::Horizontal, None);
    let written = tiles[0];
    for finish in [true, false] {
        let path = temp_path(&format!("partial_{finish}.exr"));
        let mut d = ExrDriver::new(&path);
        d.open(&desc).unwrap();
        d.write(written, &tile_data(&desc, written)).unwrap();
        if finish {
            d.finish().unwrap();
        } else {
            drop(d);
        }
        check_file(&path, &desc, |x, y| written.contains(x, y));
        std::fs::remove_file(path).unwrap();
    }
}

#[test]
fn misuse_is_reported_not_panicked() {
    let (desc, _, _) = image_desc(&cropped_screen(), &layers(), 16);
    let path = temp_path("misuse.exr");
    let mut d = ExrDriver::new(&path);
    let t = PixelRect::new(4, 6, 20, 22);
    assert!(matches!(
        d.write(t, &tile_data(&desc, t)),
        Err(DriverError::State(_))
    ));
    assert!(matches!(d.finish(), Err(DriverError::State(_))));
    d.open(&desc).unwrap();
    assert!(matches!(d.open(&desc), Err(DriverError::State(_))));
    let outside = PixelRect::new(0, 0, 8, 8);
    assert!(matches!(
        d.write(outside, &tile_data(&desc, outside)),
        Err(DriverError::Invalid(_))
    ));
    let mut short = tile_data(&desc, t);
    short.pop();
    assert!(matches!(d.write(t, &short), Err(DriverError::Invalid(_))));
    let mut wrong = tile_data(&desc, t);
    wrong[0] = PixelData::Half(vec![f16::ZERO; t.area() as usize]);
    assert!(matches!(d.write(t, &wrong), Err(DriverError::Invalid(_))));
    let mut truncated = tile_data(&desc, t);
    truncated[3] = PixelData::Uint8(vec![0; 3]);
    assert!(matches!(
        d.write(t, &truncated),
        Err(DriverError::Invalid(_))
    ));
    d.write(t, &tile_data(&desc, t)).unwrap();
    // The tile is stored; writing into it again cannot be honoured.
    let inner = PixelRect::new(5, 7, 6, 8);
    assert!(matches!(
        d.write(inner, &tile_data(&desc, inner)),
        Err(DriverError::Invalid(_))
    ));
    d.finish().unwrap();
    check_file(&path, &desc, |x, y| t.contains(x, y));
    std::fs::remove_file(path).unwrap();

    let nowhere = temp_path("no/such/dir/x.exr");
    assert!(matches!(
        ExrDriver::new(nowhere).open(&desc),
        Err(DriverError::Io(_))
    ));

    let mut bad = desc.clone();
    bad.layers[0].name = "z\u{263a}".into();
    assert!(matches!(
        ExrDriver::new(temp_path("bad.exr")).open(&bad),
        Err(DriverError::Invalid(_))
    ));
    let mut dup = desc.clone();
    dup.layers[1].name = dup.layers[0].name.clone();
    dup.layers[1].channels = dup.layers[0].channels.clone();
    assert!(matches!(
        ExrDriver::new(temp_path("dup.exr")).open(&dup),
        Err(DriverError::Invalid(_))
    ));
    let mut empty = desc.clone();
    empty.layers.clear();
    assert!(matches!(
        ExrDriver::new(temp_path("empty.exr")).open(&empty),
        Err(DriverError::Invalid(_))
    ));
}

#[test]
fn null_driver_checks_and_counts() {
    let (desc, _, _) = image_desc(&cropped_screen(), &layers(), 16);
    let mut d = NullDriver::new();
    d.open(&desc).unwrap();
    for rect in buckets(desc.data_window, 16, BucketOrder::Vertical, None) {
        d.write(rect, &tile_data(&desc, rect)).unwrap();
    }
    assert_eq!(d.pixels_written(), desc.data_window.area());
    assert!(d.write(PixelRect::new(0, 0, 1, 1), &[]).is_err());
    d.finish().unwrap();
    assert!(d.finish().is_err());
}

#[test]
fn drivers_by_name() {
    assert!(create_driver("null", "").is_ok());
    assert!(create_driver("exr", temp_path("by_name.exr").to_str().unwrap()).is_ok());
    assert!(matches!(
        create_driver("exr", ""),
        Err(DriverError::Invalid(_))
    ));
    assert_eq!(
        create_driver("idisplay", "x").err(),
        Some(DriverError::UnknownDriver("idisplay".into()))
    );
}

#[test]
fn layer_names_are_unique_per_driver_and_ties_keep_their_order() {
    let same = |key| {
        layer(OutputLayerParams {
            variablename: s("Ci"),
            sortkey: Some(key),
            ..Default::default()
        })
    };
    let (desc, order, warnings) = image_desc(&Screen::default(), &[same(1), same(0), same(1)], 32);
    assert_eq!(order, [1, 0, 2]);
    let names: Vec<&str> = desc.layers.iter().map(|l| l.name.as_str()).collect();
    assert_eq!(names, ["Ci", "Ci_2", "Ci_3"]);
    assert_eq!(warnings.len(), 2);
    assert_eq!(
        desc.layers[0],
        ImageLayer {
            name: "Ci".into(),
            channels: vec!["R".into(), "G".into(), "B".into()],
            format: ScalarFormat::Uint8
        }
    );
}

#[test]
fn output_layer_decoding() {
    let (l, w) = OutputLayer::decode(&OutputLayerParams::default());
    assert_eq!(
        w.iter().map(|w| w.attribute).collect::<Vec<_>>(),
        ["variablename"]
    );
    assert_eq!(
        (l.name.as_str(), l.format, l.with_alpha, l.dithering),
        ("Ci", ScalarFormat::Uint8, false, false)
    );
    assert_eq!(l.film_spec().channels, 3);
    let (l, w) = OutputLayer::decode(&OutputLayerParams {
        variablename: s("P"),
        variablesource: s("magic"),
        layertype: s("tensor"),
        scalarformat: s("double"),
        withalpha: Some(5),
        dithering: Some(1),
        filter: s("lanczos"),
        filterwidth: Some(-1.0),
        backgroundvalue: Some(f32::NAN),
        layername: s(""),
        ..Default::default()
    });
    let attrs: Vec<&str> = w.iter().map(|w| w.attribute).collect();
    assert_eq!(
        attrs,
        [
            "variablesource",
            "layertype",
            "scalarformat",
            "withalpha",
            "filter",
            "filterwidth",
            "backgroundvalue"
        ]
    );
    assert_eq!(l.name, "P");
    assert!(l.with_alpha && l.dithering);
    assert_eq!(l.channel_names(), ["R", "G", "B", "A"]);
    assert_eq!(l.dither(4), Dither::Hash { seed: 4 });
    // Dithering only applies to integer formats.
    let (l, _) = OutputLayer::decode(&OutputLayerParams {
        variablename: s("Ci"),
        scalarformat: s("half"),
        dithering: Some(1),
        layertype: s("quad"),
        ..Default::default()
    });
    assert!(!l.dithering);
    assert_eq!(l.channel_names(), ["X", "Y", "Z", "W"]);
}
