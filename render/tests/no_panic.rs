//! Property tests: no input panics, and decoded screens are always renderable.

use glam::{DMat4, DVec2};
use nodal_render::camera::{
    BucketOrder, Camera, ClippingRange, MAX_PIXELS, Projection, Screen, ScreenParams,
};
use nodal_render::film::{Filter, FilterKind, ScalarFormat, quantize_integer};
use proptest::prelude::*;

fn any_f32() -> impl Strategy<Value = f32> {
    prop_oneof![
        -2.0f32..3.0,
        Just(f32::NAN),
        Just(f32::INFINITY),
        Just(f32::NEG_INFINITY),
        Just(0.0),
        any::<f32>()
    ]
}

fn any_f64() -> impl Strategy<Value = f64> {
    prop_oneof![
        -10.0f64..10.0,
        Just(f64::NAN),
        Just(f64::INFINITY),
        Just(0.0),
        any::<f64>()
    ]
}

fn any_i32() -> BoxedStrategy<i32> {
    prop_oneof![-50i32..400, any::<i32>()].boxed()
}

fn screen_params() -> impl Strategy<Value = ScreenParams> {
    (
        proptest::option::of([any_i32(), any_i32()]),
        proptest::option::of(any::<i32>()),
        proptest::option::of([[any_f32(), any_f32()], [any_f32(), any_f32()]]),
        proptest::option::of([[any_i32(), any_i32()], [any_i32(), any_i32()]]),
        proptest::option::of([[any_f64(), any_f64()], [any_f64(), any_f64()]]),
        proptest::option::of([[any_i32(), any_i32()], [any_i32(), any_i32()]]),
        proptest::option::of(any_f32()),
    )
        .prop_map(
            |(resolution, oversampling, crop, prioritywindow, screenwindow, overscan, par)| {
                ScreenParams {
                    resolution,
                    oversampling,
                    crop,
                    prioritywindow,
                    screenwindow,
                    overscan,
                    pixelaspectratio: par,
                }
            },
        )
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 300, ..ProptestConfig::default() })]

    #[test]
    fn decoded_screens_are_renderable(p in screen_params(), raster in [any_f64(), any_f64()]) {
        let (s, _) = Screen::decode(&p);
        let dw = s.data_window();
        prop_assert!(!dw.is_empty());
        prop_assert!(dw.area() <= MAX_PIXELS);
        prop_assert!(s.display_window().contains_rect(&s.crop_window()));
        prop_assert!(dw.contains_rect(&s.crop_window()));
        if let Some(pw) = s.priority_window {
            prop_assert!(dw.contains_rect(&pw) && !pw.is_empty());
        }
        prop_assert!(s.oversampling >= 1);
        if dw.area() <= 1 << 16 {
            let tiles = s.buckets(16, BucketOrder::Spiral);
            prop_assert_eq!(tiles.iter().map(|t| t.area()).sum::<u64>(), dw.area());
        }
        for projection in [Projection::Perspective { fov_degrees: 60.0 }, Projection::Orthographic] {
            let cam = Camera::new(projection, ClippingRange::default(), DMat4::IDENTITY, s.clone())
                .unwrap();
            let r = DVec2::new(raster[0], raster[1]);
            let ray = cam.generate_ray(r);
            if r.is_finite() && r.abs().max_element() < 1e6 {
                prop_assert!(ray.direction.is_finite(), "{:?}", ray);
                prop_assert!((ray.direction.length() - 1.0).abs() < 1e-9);
            }
        }
    }

    #[test]
    fn filters_and_quantisation_take_any_number(
        d in [any_f64(), any_f64()], w in any_f64(), v in any_f32(), noise in -0.5f64..0.5
    ) {
        for kind in FilterKind::ALL {
            let f = Filter::new(kind, w);
            prop_assert!(f.width() >= 1.0 && f.width() <= 16.0);
            let weight = f.weight(d[0], d[1]);
            prop_assert!(weight.is_finite() || d.iter().any(|x| x.is_nan()));
        }
        for format in ScalarFormat::ALL.into_iter().filter(|f| f.is_integer()) {
            let q = quantize_integer(format, v, noise);
            let max = format.max_code().unwrap();
            let min = if format.is_signed() { -max } else { 0 };
            prop_assert!((min..=max).contains(&q));
        }
    }
}
