//! RenderControl through the embedding API: `start` returns at once and renders in the
//! background; `wait`, `stop`, `suspend`/`resume`; statuses in order; interactive renders
//! that pick up edits only at `synchronize`; frame after frame.

mod context_support;

use context_support::{Ears, quad_scene};
use exr::prelude::{FlatSamples, read_all_flat_layers_from_file};
use nodal::{Action, Context, RenderStatus, StatusCallback};
use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex};

fn out(name: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("render_control");
    std::fs::create_dir_all(&dir).expect("scratch dir");
    let p = dir.join(name);
    let _ = std::fs::remove_file(&p);
    p
}

/// A unit quad at x = `x`, seen by a camera 3 units back, `res`² pixels, `samples` per
/// pixel, writing `alpha` (box filter) to `image`.
fn scene(ctx: &Context, image: &Path, res: i32, samples: i32) {
    let p = [
        [-0.5, -0.5, 0.0],
        [0.5, -0.5, 0.0],
        [0.5, 0.5, 0.0],
        [-0.5, 0.5, 0.0],
    ];
    quad_scene(ctx, p, nodal::PERSPECTIVE_CAMERA, 3.0, [res, res]);
    ctx.set_attribute("cam", &[nodal::f32!("fov", 60.0)]);
    ctx.set_attribute("scr", &[nodal::i32!("oversampling", samples)]);
    ctx.create("alpha", nodal::OUTPUT_LAYER, None);
    ctx.set_attribute(
        "alpha",
        &[
            nodal::string!("variablename", "alpha"),
            nodal::string!("variablesource", "builtin"),
            nodal::string!("layertype", "scalar"),
            nodal::string!("scalarformat", "float"),
            nodal::string!("filter", "box"),
        ],
    );
    ctx.connect("alpha", None, "scr", "outputlayers", None);
    ctx.create("drv", nodal::OUTPUT_DRIVER, None);
    ctx.set_attribute(
        "drv",
        &[
            nodal::string!("drivername", "exr"),
            nodal::string!("imagefilename", image.to_string_lossy().as_ref()),
        ],
    );
    ctx.connect("drv", None, "alpha", "outputdrivers", None);
}

fn move_quad(ctx: &Context, x: f64) {
    ctx.set_attribute(
        "quad_xf",
        &[nodal::matrix_f64!(
            "transformationmatrix",
            &[
                1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, x, 0.0, 0.0, 1.0
            ]
        )],
    );
}

/// The alpha channel of an image.
fn alpha(image: &Path) -> Vec<f32> {
    let img = read_all_flat_layers_from_file(image).expect("a readable EXR");
    let c = img.layer_data[0]
        .channel_data
        .list
        .iter()
        .find(|c| c.name.to_string() == "alpha.Y")
        .expect("alpha.Y");
    match &c.sample_data {
        FlatSamples::F32(v) => v.clone(),
        other => panic!("alpha stored as {other:?}"),
    }
}

/// Column of the first covered pixel in the middle row: where the quad starts.
fn left_edge(a: &[f32], res: usize) -> Option<usize> {
    (0..res).find(|&x| a[(res / 2) * res + x] > 0.5)
}

type Statuses = Arc<Mutex<Vec<RenderStatus>>>;

fn recorder() -> (StatusCallback, Statuses) {
    let seen: Statuses = Arc::new(Mutex::new(Vec::new()));
    let s = seen.clone();
    (
        StatusCallback::new(move |_: &Context, st: RenderStatus| {
            s.lock().unwrap_or_else(|e| e.into_inner()).push(st)
        }),
        seen,
    )
}

fn statuses(s: &Statuses) -> Vec<RenderStatus> {
    s.lock().unwrap_or_else(|e| e.into_inner()).clone()
}

fn context(ears: &Ears) -> Context<'static> {
    Context::new(Some(&[nodal::callback!("errorhandler", ears.handler())]))
        .expect("a render context")
}

#[test]
fn start_then_wait_renders_and_completes() {
    let ears = Ears::default();
    let ctx = context(&ears);
    let image = out("wait.exr");
    scene(&ctx, &image, 16, 1);
    let (cb, seen) = recorder();
    ctx.render_control(Action::Start, Some(&[nodal::callback!("callback", cb)]));
    ctx.render_control(Action::Wait, None);
    assert_eq!(statuses(&seen), [RenderStatus::Completed]);
    assert!(left_edge(&alpha(&image), 16).is_some());
    assert!(ears.take().is_empty());
}

#[test]
fn stop_during_the_first_pass_aborts_and_keeps_the_scene() {
    let ears = Ears::default();
    let ctx = context(&ears);
    let image = out("stop.exr");
    // Far more work than the few microseconds between start and stop.
    scene(&ctx, &image, 1024, 4096);
    let (cb, seen) = recorder();
    ctx.render_control(Action::Start, Some(&[nodal::callback!("callback", cb)]));
    ctx.render_control(Action::Stop, None);
    assert_eq!(statuses(&seen), [RenderStatus::Aborted]);
    // The scene stays: a smaller frame of it renders afterwards.
    ctx.set_attribute(
        "scr",
        &[
            nodal::i32_slice!("resolution", &[16, 16]).array_len(2),
            nodal::i32!("oversampling", 1),
        ],
    );
    ctx.render_control(Action::Start, None);
    ctx.render_control(Action::Wait, None);
    assert_eq!(
        statuses(&seen),
        [RenderStatus::Aborted, RenderStatus::Completed]
    );
    assert!(left_edge(&alpha(&image), 16).is_some());
}

#[test]
fn suspend_holds_the_frame_until_resume() {
    let ears = Ears::default();
    let ctx = context(&ears);
    let image = out("suspend.exr");
    scene(&ctx, &image, 256, 64);
    let (cb, seen) = recorder();
    ctx.render_control(Action::Start, Some(&[nodal::callback!("callback", cb)]));
    ctx.render_control(Action::Suspend, None);
    std::thread::sleep(std::time::Duration::from_millis(200));
    assert!(
        statuses(&seen).is_empty(),
        "a suspended frame does not finish"
    );
    ctx.render_control(Action::Resume, None);
    ctx.render_control(Action::Wait, None);
    assert_eq!(statuses(&seen), [RenderStatus::Completed]);
}

#[test]
fn interactive_edits_show_after_synchronize_only() {
    let ears = Ears::default();
    let ctx = context(&ears);
    let image = out("interactive.exr");
    scene(&ctx, &image, 32, 1);
    let (cb, seen) = recorder();
    ctx.render_control(
        Action::Start,
        Some(&[
            nodal::i32!("interactive", 1),
            nodal::callback!("callback", cb),
        ]),
    );
    ctx.render_control(Action::Wait, None);
    assert_eq!(statuses(&seen), [RenderStatus::Synchronized]);
    let before = left_edge(&alpha(&image), 32).expect("the quad is in view");

    // An edit without synchronize changes nothing.
    move_quad(&ctx, 0.4);
    ctx.render_control(Action::Wait, None);
    assert_eq!(statuses(&seen), [RenderStatus::Synchronized]);
    assert_eq!(left_edge(&alpha(&image), 32), Some(before));

    // Synchronize: the render restarts on the edited scene.
    ctx.render_control(Action::Synchronize, None);
    ctx.render_control(Action::Wait, None);
    assert_eq!(
        statuses(&seen),
        [
            RenderStatus::Synchronized,
            RenderStatus::Restarted,
            RenderStatus::Synchronized
        ]
    );
    let after = left_edge(&alpha(&image), 32).expect("the quad is in view");
    assert!(after > before, "the quad moved right: {before} → {after}");

    // Synchronize without edits: nothing restarts.
    ctx.render_control(Action::Synchronize, None);
    ctx.render_control(Action::Wait, None);
    assert_eq!(statuses(&seen).len(), 3);
    ctx.render_control(Action::Stop, None);
    assert!(ears.take().is_empty());
}

#[test]
fn frame_after_frame_and_calls_from_other_threads() {
    let ears = Ears::default();
    let ctx = context(&ears);
    let image = out("frames.exr");
    scene(&ctx, &image, 32, 1);
    ctx.render_control(Action::Start, None);
    // Other threads edit while the frame renders; their edits wait for the next frame.
    let editors: Vec<_> = (0..2)
        .map(|i| {
            let ctx = ctx.clone();
            std::thread::spawn(move || {
                for k in 0..50 {
                    ctx.set_attribute("quad", &[nodal::f32!(&format!("user{i}"), k as f32)]);
                }
            })
        })
        .collect();
    for e in editors {
        e.join().expect("an editor thread");
    }
    ctx.render_control(Action::Wait, None);
    let first = left_edge(&alpha(&image), 32).expect("in view");
    move_quad(&ctx, 0.4);
    ctx.render_control(Action::Start, None);
    ctx.render_control(Action::Wait, None);
    let second = left_edge(&alpha(&image), 32).expect("in view");
    assert!(second > first, "{first} → {second}");
    assert!(ears.take().is_empty());
}

#[test]
fn an_interactive_frame_after_edits_equals_the_final_scene_from_scratch() {
    let ears = Ears::default();
    let live = context(&ears);
    let a = out("live.exr");
    scene(&live, &a, 24, 3);
    live.render_control(Action::Start, Some(&[nodal::i32!("interactive", 1)]));
    for x in [0.3, -0.2, 0.1] {
        move_quad(&live, x);
        live.set_attribute("scr", &[nodal::i32!("oversampling", 3)]);
        live.render_control(Action::Synchronize, None);
    }
    live.render_control(Action::Wait, None);
    live.render_control(Action::Stop, None);

    let fresh = context(&ears);
    let b = out("fresh.exr");
    scene(&fresh, &b, 24, 3);
    move_quad(&fresh, 0.1);
    fresh.render_control(Action::Start, None);
    fresh.render_control(Action::Wait, None);
    let (pa, pb) = (alpha(&a), alpha(&b));
    assert_eq!(
        pa.iter().map(|v| v.to_bits()).collect::<Vec<_>>(),
        pb.iter().map(|v| v.to_bits()).collect::<Vec<_>>()
    );
    assert!(ears.take().is_empty());
}

/// Writes per bucket rectangle, and the final image, seen by a `ferris_f32` driver.
type Seen = Arc<Mutex<(std::collections::HashMap<(usize, usize), usize>, Vec<f32>)>>;

fn callback_driver(ctx: &Context) -> Seen {
    let seen: Seen = Arc::default();
    let s = seen.clone();
    let write = nodal::output::WriteCallback::<f32>::new(
        move |_: &str, w, _h, x0, x1, y0, y1, f: &nodal::output::PixelFormat, data: &[f32]| {
            let mut s = s.lock().unwrap_or_else(|e| e.into_inner());
            *s.0.entry((x0, y0)).or_default() += 1;
            if s.1.is_empty() {
                s.1 = vec![0.0; w * w];
            }
            let c = f.channels();
            for y in y0..y1 {
                for x in x0..x1 {
                    s.1[y * w + x] = data[((y - y0) * (x1 - x0) + (x - x0)) * c];
                }
            }
            nodal::output::Error::None
        },
    );
    ctx.set_attribute(
        "drv",
        &[
            nodal::string!("drivername", nodal::output::FERRIS_F32),
            nodal::callback!("callback.write", write),
        ],
    );
    seen
}

#[test]
fn progressive_renders_preview_and_passes_to_updating_drivers_and_ends_at_the_full_image() {
    let ears = Ears::default();
    let ctx = context(&ears);
    scene(&ctx, &out("unused.exr"), 512, 4);
    let seen = callback_driver(&ctx);
    ctx.render_control(Action::Start, Some(&[nodal::i32!("progressive", 1)]));
    ctx.render_control(Action::Wait, None);
    let (writes, image) = seen.lock().unwrap().clone();
    // 32-px buckets over 512²: 256 buckets; before any measurement the renderer assumes a
    // microsecond a sample, so 512² samples (about 0.26 s) get a coarse preview first, then
    // passes of 1, 1 and 2 samples.
    assert_eq!(writes.len(), 256);
    assert!(
        writes.values().all(|&n| n == 4),
        "{:?}",
        writes.values().collect::<std::collections::BTreeSet<_>>()
    );

    let plain = context(&ears);
    scene(&plain, &out("unused2.exr"), 512, 4);
    let seen2 = callback_driver(&plain);
    plain.render_control(Action::Start, None);
    plain.render_control(Action::Wait, None);
    let (writes2, image2) = seen2.lock().unwrap().clone();
    assert!(writes2.values().all(|&n| n == 1));
    assert_eq!(
        image.iter().map(|v| v.to_bits()).collect::<Vec<_>>(),
        image2.iter().map(|v| v.to_bits()).collect::<Vec<_>>()
    );
    assert!(ears.take().is_empty());
}

#[test]
fn the_frame_number_seeds_the_sampling_pattern() {
    let ears = Ears::default();
    let render = |frame: i32| {
        let ctx = context(&ears);
        let image = out(&format!("frame{frame}.exr"));
        scene(&ctx, &image, 16, 2);
        ctx.render_control(Action::Start, Some(&[nodal::i32!("frame", frame)]));
        ctx.render_control(Action::Wait, None);
        alpha(&image)
    };
    // The quad's edges fall inside pixels, whose coverage depends on where samples land.
    assert_eq!(render(1), render(1));
    assert_ne!(render(1), render(2));
}
