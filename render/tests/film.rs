//! Films: filter normalisation, seamless and order-independent tiles, extremum
//! filters, background, bad samples.

mod common;

use common::pixel_samples;
use glam::DVec2;
use nodal_render::camera::{BucketOrder, PixelRect, buckets};
use nodal_render::film::{Film, FilmError, Filter, FilterKind, LayerSpec, TileFilm};
use rayon::prelude::*;

type Scene = fn(DVec2, usize) -> [f32; 4];

struct Setup {
    window: PixelRect,
    specs: Vec<LayerSpec>,
    spp: u32,
    passes: u32,
    scene: Scene,
}

fn render_tile(film: &Film, rect: PixelRect, pass: u32, setup: &Setup) -> TileFilm {
    let mut tile = film.tile(rect);
    // Row-major over the sample region, every pixel's samples a function of the pixel.
    for (x, y) in tile.sample_region().pixels() {
        for p in pixel_samples(x, y, pass, setup.spp) {
            for layer in 0..setup.specs.len() {
                tile.splat(layer, p, &(setup.scene)(p, layer));
            }
        }
    }
    tile
}

/// Renders with buckets of `size` in `order` on `threads` threads, merging finished
/// tiles in reverse order, and returns every layer resolved over the window.
fn render(setup: &Setup, size: u32, order: BucketOrder, threads: usize) -> Vec<Vec<f32>> {
    let mut film = Film::new(setup.window, setup.specs.clone()).unwrap();
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap();
    for pass in 0..setup.passes {
        let tiles = buckets(setup.window, size, order, None);
        let done: Vec<TileFilm> = pool.install(|| {
            tiles
                .par_iter()
                .map(|&r| render_tile(&film, r, pass, setup))
                .collect()
        });
        for t in done.iter().rev() {
            film.merge(t);
        }
    }
    (0..setup.specs.len())
        .map(|l| film.resolve(l, setup.window))
        .collect()
}

fn spec(kind: FilterKind, width: f64, channels: usize) -> LayerSpec {
    LayerSpec {
        channels,
        filter: Filter::new(kind, width),
        background: -7.0,
    }
}

const COLOUR: [f32; 4] = [0.3, 0.7, 0.123_456_7, 1.0];

#[test]
fn constant_input_gives_exactly_that_value_everywhere() {
    for kind in FilterKind::ALL {
        for width in [1.0, 2.0, 3.0, 4.5] {
            let setup = Setup {
                window: PixelRect::new(-3, 2, 34, 31),
                specs: vec![spec(kind, width, 4), spec(kind, width, 1)],
                spp: 3,
                passes: 1,
                scene: |_, layer| {
                    if layer == 0 {
                        COLOUR
                    } else {
                        [-2.5e-3, 0.0, 0.0, 0.0]
                    }
                },
            };
            for (size, order) in [(8, BucketOrder::Horizontal), (16, BucketOrder::Spiral)] {
                let img = render(&setup, size, order, 2);
                for px in img[0].chunks_exact(4) {
                    assert_eq!(px, COLOUR, "{kind:?} width {width} size {size}");
                }
                assert!(
                    img[1].iter().all(|&v| v == -2.5e-3),
                    "{kind:?} width {width}"
                );
                assert_eq!(img[0].len(), 37 * 29 * 4);
            }
        }
    }
}

fn pattern(p: DVec2, layer: usize) -> [f32; 4] {
    let (x, y) = (p.x, p.y);
    let a = ((x * 0.37).sin() * (y * 0.21).cos()) as f32;
    let b = (x * 0.013 - y * 0.029) as f32;
    let edge = if x + 0.5 * y > 30.0 { 1.0 } else { 0.0 };
    [a + layer as f32, b, edge, 1.0]
}

#[test]
fn result_is_identical_for_any_bucket_order_size_and_thread_count() {
    for kind in FilterKind::ALL {
        let setup = Setup {
            window: PixelRect::new(0, 0, 45, 38),
            specs: vec![spec(kind, 3.0, 4), spec(FilterKind::Gaussian, 5.0, 3)],
            spp: 2,
            passes: 2,
            scene: pattern,
        };
        let reference = render(&setup, 1024, BucketOrder::Horizontal, 1);
        for (size, order, threads) in [
            (4, BucketOrder::Circle, 2),
            (8, BucketOrder::Spiral, 3),
            (16, BucketOrder::Zigzag, 2),
            (13, BucketOrder::Vertical, 1),
        ] {
            let img = render(&setup, size, order, threads);
            for (l, (a, b)) in reference.iter().zip(&img).enumerate() {
                let same = a.iter().zip(b).all(|(x, y)| x.to_bits() == y.to_bits());
                assert!(
                    same,
                    "{kind:?} layer {l}: {size} {order:?} {threads} threads differ"
                );
            }
        }
        // Not a blank image: the pattern got through the filter.
        let spread = reference[0]
            .iter()
            .fold((f32::MAX, f32::MIN), |(lo, hi), &v| (lo.min(v), hi.max(v)));
        assert!(spread.1 - spread.0 > 0.5, "{kind:?}");
    }
}

#[test]
fn box_filter_keeps_samples_in_their_pixel() {
    let window = PixelRect::new(0, 0, 6, 6);
    let film = Film::new(window, vec![spec(FilterKind::Box, 3.0, 1)]).unwrap();
    assert_eq!(film.apron(), 0);
    let mut t = film.tile(window);
    assert_eq!(t.sample_region(), window);
    t.splat(0, DVec2::new(2.5, 3.5), &[1.0]);
    // On the edge between pixels 2 and 3: only pixel 3 (half-open footprint).
    t.splat(0, DVec2::new(4.0, 1.2), &[5.0]);
    let v = t.resolve(0);
    for (i, &x) in v.iter().enumerate() {
        let (px, py) = (i % 6, i / 6);
        let want = match (px, py) {
            (2, 3) => 1.0,
            (4, 1) => 5.0,
            _ => -7.0,
        };
        assert_eq!(x, want, "pixel ({px}, {py})");
    }
}

#[test]
fn wide_filters_reach_neighbours_with_the_right_weights() {
    let window = PixelRect::new(0, 0, 5, 5);
    let f = Filter::new(FilterKind::Triangle, 4.0);
    let film = Film::new(
        window,
        vec![LayerSpec {
            channels: 1,
            filter: f,
            background: 0.0,
        }],
    )
    .unwrap();
    assert_eq!(film.apron(), 2);
    let mut t = film.tile(window);
    assert_eq!(t.sample_region(), PixelRect::new(-2, -2, 7, 7));
    // Two samples, values 1 and 3; pixel (2, 2) averages them by weight.
    let (a, b) = (DVec2::new(2.5, 2.5), DVec2::new(3.5, 2.5));
    t.splat(0, a, &[1.0]);
    t.splat(0, b, &[3.0]);
    let v = t.resolve(0);
    let wa = f.weight(0.0, 0.0);
    let wb = f.weight(1.0, 0.0);
    let want = ((wa * 1.0 + wb * 3.0) / (wa + wb)) as f32;
    assert_eq!(v[2 * 5 + 2], want);
    // Pixel (1, 2) is 1 and 2 away in x: b is on the radius, so weightless.
    assert_eq!(v[2 * 5 + 1], 1.0);
    // Pixel (0, 2) is 2 and 3 away: outside for both.
    assert_eq!(v[2 * 5], 0.0);
}

#[test]
fn extremum_filters_keep_min_and_max_across_tiles_and_passes() {
    let window = PixelRect::new(0, 0, 4, 4);
    for (kind, want) in [
        (FilterKind::ZMin, [-1.0, 2.0]),
        (FilterKind::ZMax, [5.0, 9.0]),
    ] {
        let mut film = Film::new(window, vec![spec(kind, 3.0, 2)]).unwrap();
        for values in [[5.0, 2.0], [-1.0, 9.0], [0.0, 3.0]] {
            let mut t = film.tile(window);
            t.splat(0, DVec2::new(1.5, 1.5), &values);
            film.merge(&t);
        }
        let v = film.resolve(0, PixelRect::new(1, 1, 3, 2));
        assert_eq!(v, [want[0], want[1], -7.0, -7.0], "{kind:?}");
    }
}

#[test]
fn bad_samples_and_arguments_are_harmless() {
    let window = PixelRect::new(0, 0, 3, 3);
    let mut film = Film::new(window, vec![spec(FilterKind::BlackmanHarris, 3.0, 3)]).unwrap();
    let mut t = film.tile(PixelRect::new(-10, -10, 100, 100));
    assert_eq!(t.rect(), window);
    t.splat(0, DVec2::new(1.5, 1.5), &[f32::NAN, f32::INFINITY, 1.0]);
    t.splat(0, DVec2::new(f64::NAN, 1.0), &[1.0, 1.0, 1.0]);
    t.splat(0, DVec2::new(1e300, -1e300), &[1.0, 1.0, 1.0]);
    t.splat(7, DVec2::new(1.5, 1.5), &[1.0, 1.0, 1.0]);
    t.splat(0, DVec2::new(0.5, 0.5), &[]);
    film.merge(&t);
    let v = film.resolve(0, window);
    assert!(v.iter().all(|x| x.is_finite()), "{v:?}");
    // Pixel (1, 1) mixes the sanitised sample (NaN → 0, inf → MAX) with the empty one
    // at (0.5, 0.5), whose missing values read as 0.
    let f = Filter::default();
    let (w1, w0) = (f.weight(0.0, 0.0), f.weight(1.0, 1.0));
    let mean = |x: f64| ((x * w1) / (w1 + w0)) as f32;
    assert_eq!(&v[12..15], &[mean(0.0), mean(f32::MAX as f64), mean(1.0)]);
    assert!(film.resolve(3, window).is_empty());
    assert!(film.resolve(0, PixelRect::new(50, 50, 60, 60)).is_empty());
    film.clear();
    assert!(film.resolve(0, window).iter().all(|&x| x == -7.0));
}

#[test]
fn oversized_films_fail_cleanly() {
    let huge = PixelRect::new(i32::MIN, i32::MIN, i32::MAX, i32::MAX);
    let err = Film::new(huge, vec![spec(FilterKind::Box, 1.0, 4)]).unwrap_err();
    assert!(matches!(err, FilmError::TooLarge { .. }));
    assert!(Film::new(huge, vec![]).is_ok());
}
