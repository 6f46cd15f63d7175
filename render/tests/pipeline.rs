//! Camera → film → quantisation → EXR, end to end, on an analytic sphere.

mod common;

use common::pixel_samples;
use exr::prelude::{FlatSamples, read_all_flat_layers_from_file};
use glam::{DMat4, DVec3};
use nodal_render::camera::{BucketOrder, Camera, ClippingRange, Projection, Screen, ScreenParams};
use nodal_render::film::{Film, quantize};
use nodal_render::output::{ExrDriver, OutputDriver, OutputLayer, OutputLayerParams, image_desc};

/// Distance along the ray to the unit sphere at the origin, if it is hit.
fn hit_sphere(o: DVec3, d: DVec3) -> Option<f64> {
    let b = o.dot(d);
    let c = o.dot(o) - 1.0;
    let disc = b * b - c;
    (disc >= 0.0).then(|| -b - disc.sqrt()).filter(|&t| t > 0.0)
}

#[test]
fn sphere_renders_with_the_expected_coverage_and_depth() {
    let (screen, w) = Screen::decode(&ScreenParams {
        resolution: Some([64, 48]),
        oversampling: Some(8),
        ..Default::default()
    });
    assert!(w.is_empty());
    let camera = Camera::new(
        Projection::Perspective { fov_degrees: 40.0 },
        ClippingRange::default(),
        DMat4::from_translation(DVec3::new(0.0, 0.0, 5.0)),
        screen.clone(),
    )
    .unwrap();
    let decode = |p: OutputLayerParams| OutputLayer::decode(&p).0;
    let layers = vec![
        decode(OutputLayerParams {
            variablename: Some("Ci".into()),
            scalarformat: Some("half".into()),
            withalpha: Some(1),
            ..Default::default()
        }),
        decode(OutputLayerParams {
            variablename: Some("z".into()),
            variablesource: Some("builtin".into()),
            layertype: Some("scalar".into()),
            scalarformat: Some("float".into()),
            filter: Some("zmin".into()),
            ..Default::default()
        }),
    ];
    let (desc, order, _) = image_desc(&screen, &layers, 16);
    let mut film = Film::new(
        screen.data_window(),
        order.iter().map(|&i| layers[i].film_spec()).collect(),
    )
    .unwrap();
    let path =
        std::env::temp_dir().join(format!("nodal-render-pipeline-{}.exr", std::process::id()));
    let mut driver = ExrDriver::new(&path);
    driver.open(&desc).unwrap();
    for rect in screen.buckets(16, BucketOrder::Spiral) {
        let mut tile = film.tile(rect);
        for (x, y) in tile.sample_region().pixels() {
            for p in pixel_samples(x, y, 0, screen.oversampling) {
                let ray = camera.generate_ray(p);
                match hit_sphere(ray.origin, ray.direction) {
                    Some(t) => {
                        tile.splat(0, p, &[0.5, 0.25, 1.0, 1.0]);
                        tile.splat(1, p, &[camera.depth(ray.at(t)) as f32]);
                    }
                    None => tile.splat(0, p, &[0.0, 0.0, 0.0, 0.0]),
                }
            }
        }
        film.merge(&tile);
        let data: Vec<_> = order
            .iter()
            .enumerate()
            .map(|(slot, &i)| {
                let values = film.resolve(slot, rect);
                quantize(
                    layers[i].format,
                    rect,
                    layers[i].channel_count(),
                    &values,
                    layers[i].dither(slot as u32),
                )
            })
            .collect();
        driver.write(rect, &data).unwrap();
    }
    driver.finish().unwrap();

    let image = read_all_flat_layers_from_file(&path).unwrap();
    std::fs::remove_file(&path).unwrap();
    let part = &image.layer_data[0];
    let channel = |name: &str| -> Vec<f32> {
        let c = part
            .channel_data
            .list
            .iter()
            .find(|c| c.name.to_string() == name)
            .unwrap();
        match &c.sample_data {
            FlatSamples::F16(v) => v.iter().map(|h| h.to_f32()).collect(),
            FlatSamples::F32(v) => v.clone(),
            FlatSamples::U32(_) => panic!("{name} stored as u32"),
        }
    };
    let alpha = channel("Ci.A");
    let red = channel("Ci.R");
    let z = channel("z.Y");
    let at = |x: usize, y: usize| y * 64 + x;
    // The centre is inside, opaque, with depth 4 (the sphere's front at z = 1, eye at 5).
    assert_eq!(alpha[at(32, 24)], 1.0);
    assert_eq!(red[at(32, 24)], 0.5);
    assert!((z[at(32, 24)] - 4.0).abs() < 1e-3, "{}", z[at(32, 24)]);
    assert_eq!((alpha[0], z[0]), (0.0, 0.0));
    // Coverage: the silhouette's angular radius asin(1/5), over tan(20°) screen units
    // per half-height of 24 pixels, is a disc of about π·13.46² pixels.
    let r = (0.2f64.asin().tan() / 20f64.to_radians().tan()) * 24.0;
    let area: f64 = alpha.iter().map(|&a| a as f64).sum();
    let disc = std::f64::consts::PI * r * r;
    assert!(
        (area - disc).abs() < 0.02 * disc,
        "coverage {area} vs {disc}"
    );
    // Antialiased edge: some pixels are partly covered.
    assert!(alpha.iter().any(|&a| a > 0.05 && a < 0.95));
    assert!(alpha.iter().all(|&a| (0.0..=1.0 + 1e-3).contains(&a)));
}
