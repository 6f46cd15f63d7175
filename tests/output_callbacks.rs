//! Frame output for embedding: the `ferris_*` callback drivers, as the `nsi` crate's
//! `output` feature shapes them.

mod context_support;

use context_support::quad_scene;
use nodal::output::{AccumulatingCallbacks, Error, LayerDepth, OpenCallback, WriteCallback};
use nodal::{Action, Context};
use std::sync::{Arc, Mutex};

/// A quad covering the left half of a 16 × 8 frame (orthographic camera), with `alpha` and
/// `N.world` layers going to the driver `drv`.
fn scene(ctx: &Context) {
    let p = [
        [-2.0, -1.0, 0.0],
        [0.0, -1.0, 0.0],
        [0.0, 1.0, 0.0],
        [-2.0, 1.0, 0.0],
    ];
    quad_scene(ctx, p, nodal::ORTHOGRAPHIC_CAMERA, 5.0, [16, 8]);
    for (layer, var, ty, key) in [("a", "alpha", "scalar", 0), ("n", "N.world", "vector", 1)] {
        ctx.create(layer, nodal::OUTPUT_LAYER, None);
        ctx.set_attribute(
            layer,
            &[
                nodal::string!("variablename", var),
                nodal::string!("variablesource", "builtin"),
                nodal::string!("layertype", ty),
                nodal::string!("scalarformat", "float"),
                nodal::string!("filter", "box"),
                nodal::i32!("sortkey", key),
            ],
        );
        ctx.connect(layer, None, "scr", "outputlayers", None);
        ctx.connect("drv", None, layer, "outputdrivers", None);
    }
}

fn driver(ctx: &Context, name: &str, args: &[nodal::Arg]) {
    ctx.create("drv", nodal::OUTPUT_DRIVER, None);
    let mut all = vec![
        nodal::string!("drivername", name),
        nodal::string!("imagefilename", "frame"),
    ];
    all.extend_from_slice(args);
    ctx.set_attribute("drv", &all);
}

#[test]
fn buckets_and_the_accumulated_image_reach_the_closures() {
    let ctx = Context::new(None).expect("a render context");
    let opened = Arc::new(Mutex::new(None));
    let o = opened.clone();
    let open = OpenCallback::new(
        move |name: &str, w, h, format: &nodal::output::PixelFormat| {
            *o.lock().unwrap() = Some((name.to_owned(), w, h, format.clone()));
            Error::None
        },
    );
    let image = Arc::new(Mutex::new(None));
    let img = image.clone();
    let (write, finish) = AccumulatingCallbacks::<f32>::new(move |name, w, h, format, pixels| {
        *img.lock().unwrap() = Some((name, w, h, format, pixels));
        Error::None
    });
    driver(
        &ctx,
        nodal::output::FERRIS_F32,
        &[
            nodal::callback!("callback.open", open),
            nodal::callback!("callback.write", write),
            nodal::callback!("callback.finish", finish),
        ],
    );
    scene(&ctx);
    ctx.render_control(Action::Start, None);
    ctx.render_control(Action::Wait, None);

    let (name, w, h, format) = opened.lock().unwrap().clone().expect("open was called");
    assert_eq!((name.as_str(), w, h), ("frame", 16, 8));
    assert_eq!(format.channels(), 4);
    assert_eq!(
        (format[0].name(), format[0].depth(), format[0].offset()),
        ("alpha", LayerDepth::OneChannel, 0)
    );
    assert_eq!(
        (format[1].name(), format[1].depth(), format[1].offset()),
        ("N.world", LayerDepth::Vector, 1)
    );

    let (_, w, h, _, pixels) = image.lock().unwrap().take().expect("finish was called");
    assert_eq!(pixels.len(), w * h * 4);
    for y in 0..h {
        for x in 0..w {
            let p = &pixels[(y * w + x) * 4..][..4];
            // The orthographic screen window [-2, 2] × [-1, 1]: the quad covers x < 8.
            let inside = x < 8;
            assert_eq!(p[0], if inside { 1.0 } else { 0.0 }, "alpha at {x},{y}");
            assert_eq!(
                &p[1..],
                if inside { [0.0, 0.0, 1.0] } else { [0.0; 3] },
                "N at {x},{y}"
            );
        }
    }
}

#[test]
fn write_gets_each_bucket_with_its_rectangle_and_u8_codes() {
    let ctx = Context::new(None).expect("a render context");
    let seen = Arc::new(Mutex::new(Vec::new()));
    let s = seen.clone();
    let write = WriteCallback::<u8>::new(
        move |_: &str, w, h, x0, x1, y0, y1, format: &nodal::output::PixelFormat, data: &[u8]| {
            assert_eq!(data.len(), (x1 - x0) * (y1 - y0) * format.channels());
            s.lock()
                .unwrap()
                .push((w, h, x0, x1, y0, y1, data.to_vec()));
            Error::None
        },
    );
    driver(
        &ctx,
        nodal::output::FERRIS_U8,
        &[nodal::callback!("callback.write", write)],
    );
    scene(&ctx);
    ctx.render_control(Action::Start, None);
    ctx.render_control(Action::Wait, None);
    let seen = seen.lock().unwrap();
    let covered: usize = seen
        .iter()
        .map(|(_, _, x0, x1, y0, y1, _)| (x1 - x0) * (y1 - y0))
        .sum();
    assert_eq!(covered, 16 * 8, "the buckets tile the image exactly once");
    let alpha_codes: Vec<u8> = seen
        .iter()
        .flat_map(|b| b.6.chunks(4).map(|p| p[0]))
        .collect();
    assert!(
        alpha_codes.iter().all(|&a| a == 0 || a == 255),
        "{alpha_codes:?}"
    );
    assert_eq!(alpha_codes.iter().filter(|&&a| a == 255).count(), 8 * 8);
}

#[test]
fn a_write_callback_of_another_pixel_type_is_an_error() {
    let heard = Arc::new(Mutex::new(Vec::new()));
    let h = heard.clone();
    let ctx = Context::new(Some(&[nodal::callback!(
        "errorhandler",
        nodal::ErrorCallback::new(move |_, _, m: &str| h.lock().unwrap().push(m.to_owned()))
    )]))
    .expect("a render context");
    let write = WriteCallback::<f32>::new(
        |_: &str, _, _, _, _, _, _, _: &nodal::output::PixelFormat, _: &[f32]| Error::None,
    );
    driver(
        &ctx,
        nodal::output::FERRIS_U8,
        &[nodal::callback!("callback.write", write)],
    );
    scene(&ctx);
    ctx.render_control(Action::Start, None);
    ctx.render_control(Action::Wait, None);
    let heard = heard.lock().unwrap();
    assert!(
        heard.iter().any(|m| m.contains("another pixel type")),
        "{heard:?}"
    );
}
