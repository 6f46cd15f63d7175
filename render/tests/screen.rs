//! Screens: decoding with defaults, crop and data windows, overscan, priority window.

use glam::DVec2;
use nodal_render::camera::{
    DEFAULT_RESOLUTION, MAX_OVERSAMPLING, Overscan, PixelRect, Screen, ScreenParams, ScreenWindow,
};

fn with(p: ScreenParams) -> (Screen, Vec<&'static str>) {
    let (s, w) = Screen::decode(&p);
    (s, w.iter().map(|w| w.attribute).collect())
}

fn res(x: i32, y: i32) -> ScreenParams {
    ScreenParams {
        resolution: Some([x, y]),
        ..Default::default()
    }
}

#[test]
fn defaults() {
    let (s, w) = with(res(640, 480));
    assert!(w.is_empty());
    assert_eq!(s.resolution, [640, 480]);
    assert_eq!(s.oversampling, 1);
    assert_eq!(s.pixel_aspect_ratio, 1.0);
    assert_eq!(s.crop, [[0.0, 0.0], [1.0, 1.0]]);
    let f = 640.0 / 480.0;
    assert_eq!(
        s.screen_window,
        ScreenWindow {
            left: -f,
            bottom: -1.0,
            right: f,
            top: 1.0
        }
    );
    assert_eq!(s.overscan, Overscan::default());
    assert_eq!(s.priority_window, None);
    assert_eq!(s.crop_window(), PixelRect::new(0, 0, 640, 480));
    assert_eq!(s.data_window(), s.display_window());
    assert_eq!(
        s.raster_to_screen(DVec2::new(0.0, 0.0)),
        DVec2::new(-f, 1.0)
    );
    assert_eq!(
        s.raster_to_screen(DVec2::new(640.0, 480.0)),
        DVec2::new(f, -1.0)
    );
    assert_eq!(s.raster_to_screen(DVec2::new(320.0, 240.0)), DVec2::ZERO);
}

#[test]
fn bad_resolutions_fall_back_to_the_default() {
    for bad in [
        [0, 480],
        [640, 0],
        [-1, 10],
        [10, -10],
        [i32::MIN, i32::MAX],
        [70_000, 10],
        [30_000, 30_000],
    ] {
        let (s, w) = with(res(bad[0], bad[1]));
        assert_eq!(s.resolution, DEFAULT_RESOLUTION, "{bad:?}");
        assert_eq!(w, ["resolution"], "{bad:?}");
    }
    let (s, w) = with(ScreenParams::default());
    assert_eq!((s.resolution, w), (DEFAULT_RESOLUTION, vec!["resolution"]));
    let (s, w) = with(res(1, 1));
    assert_eq!((s.resolution, w.len()), ([1, 1], 0));
}

#[test]
fn bad_scalars_get_warnings() {
    let (s, w) = with(ScreenParams {
        oversampling: Some(0),
        pixelaspectratio: Some(f32::NAN),
        ..res(10, 10)
    });
    assert_eq!((s.oversampling, s.pixel_aspect_ratio), (1, 1.0));
    assert_eq!(w, ["oversampling", "pixelaspectratio"]);
    let (s, w) = with(ScreenParams {
        oversampling: Some(i32::MAX),
        ..res(10, 10)
    });
    assert_eq!(
        (s.oversampling, w),
        (MAX_OVERSAMPLING, vec!["oversampling"])
    );
    let (s, w) = with(ScreenParams {
        oversampling: Some(64),
        pixelaspectratio: Some(-2.0),
        ..res(10, 10)
    });
    assert_eq!(
        (s.oversampling, s.pixel_aspect_ratio, w),
        (64, 1.0, vec!["pixelaspectratio"])
    );
}

#[test]
fn crop_windows_count_pixels() {
    let crop = |c: [[f32; 2]; 2]| {
        with(ScreenParams {
            crop: Some(c),
            ..res(640, 480)
        })
    };
    let (s, w) = crop([[0.25, 0.25], [0.75, 0.5]]);
    assert!(w.is_empty());
    assert_eq!(s.crop_window(), PixelRect::new(160, 120, 480, 240));
    assert_eq!(s.crop_window().area(), 320 * 120);
    assert_eq!(s.data_window(), s.crop_window());
    // Corners in either order, clamped to the frame.
    let (s, w) = crop([[0.75, 0.5], [0.25, 0.25]]);
    assert!(w.is_empty());
    assert_eq!(s.crop_window(), PixelRect::new(160, 120, 480, 240));
    let (s, _) = crop([[-1.0, -1.0], [2.0, 0.5]]);
    assert_eq!(s.crop_window(), PixelRect::new(0, 0, 640, 240));
    // Empty or non-finite crops render the full frame.
    for bad in [
        [[0.5, 0.5], [0.5, 0.9]],
        [[2.0, 0.0], [3.0, 1.0]],
        [[f32::NAN, 0.0], [1.0, 1.0]],
    ] {
        let (s, w) = crop(bad);
        assert_eq!(s.crop_window(), s.display_window(), "{bad:?}");
        assert_eq!(w, ["crop"], "{bad:?}");
    }
    // NDC values that f32 cannot hold exactly still land on the intended pixel.
    let (s, _) = with(ScreenParams {
        crop: Some([[0.1, 0.2], [0.9, 0.7]]),
        ..res(40, 30)
    });
    assert_eq!(s.crop_window(), PixelRect::new(4, 6, 36, 21));
    // Adjacent crops partition the frame: no pixel lost, none rendered twice.
    let mut total = 0;
    let cuts = [0.0, 1.0 / 3.0, 0.5, 0.71, 1.0];
    let mut last_x1 = 0;
    for pair in cuts.windows(2) {
        let (s, _) = with(ScreenParams {
            crop: Some([[pair[0], 0.0], [pair[1], 1.0]]),
            ..res(101, 7)
        });
        let c = s.crop_window();
        assert_eq!(c.x0, last_x1);
        last_x1 = c.x1;
        total += c.width();
    }
    assert_eq!((total, last_x1), (101, 101));
}

#[test]
fn overscan_grows_the_data_window_at_the_frame_edges() {
    let (s, w) = with(ScreenParams {
        overscan: Some([[4, 3], [2, 1]]),
        ..res(100, 50)
    });
    assert!(w.is_empty());
    assert_eq!(
        s.overscan,
        Overscan {
            left: 4,
            top: 3,
            right: 2,
            bottom: 1
        }
    );
    assert_eq!(s.data_window(), PixelRect::new(-4, -3, 102, 51));
    assert_eq!(s.display_window(), PixelRect::new(0, 0, 100, 50));
    // The mapping continues past the display window at the same pixel size.
    let sw = s.screen_window;
    let left = s.raster_to_screen(DVec2::new(-4.0, 0.0)).x;
    assert!((left - (sw.left - 4.0 * (sw.right - sw.left) / 100.0)).abs() < 1e-12);
    // Inside a crop only the sides on the frame's edge grow.
    let (s, _) = with(ScreenParams {
        overscan: Some([[4, 3], [2, 1]]),
        crop: Some([[0.5, 0.0], [1.0, 0.5]]),
        ..res(100, 50)
    });
    assert_eq!(s.data_window(), PixelRect::new(50, -3, 102, 25));
    let (s, w) = with(ScreenParams {
        overscan: Some([[-4, 0], [0, 0]]),
        ..res(100, 50)
    });
    assert_eq!(
        (s.data_window(), w),
        (PixelRect::new(0, 0, 100, 50), vec!["overscan"])
    );
    let (s, w) = with(ScreenParams {
        overscan: Some([[60_000; 2]; 2]),
        ..res(16_000, 16_000)
    });
    assert_eq!((s.overscan, w), (Overscan::default(), vec!["overscan"]));
}

#[test]
fn priority_windows_are_clipped_and_ordered() {
    let (s, w) = with(ScreenParams {
        prioritywindow: Some([[90, 40], [10, -5]]),
        ..res(100, 50)
    });
    assert!(w.is_empty());
    assert_eq!(s.priority_window, Some(PixelRect::new(10, 0, 90, 40)));
    let (s, w) = with(ScreenParams {
        prioritywindow: Some([[200, 200], [300, 300]]),
        ..res(100, 50)
    });
    assert_eq!((s.priority_window, w), (None, vec!["prioritywindow"]));
}

#[test]
fn screen_windows_may_mirror_but_not_collapse() {
    let (s, w) = with(ScreenParams {
        screenwindow: Some([[1.0, -1.0], [-1.0, 1.0]]),
        ..res(10, 10)
    });
    assert!(w.is_empty());
    assert_eq!(s.raster_to_screen(DVec2::ZERO), DVec2::new(1.0, 1.0));
    for bad in [
        [[0.0, 0.0], [0.0, 1.0]],
        [[0.0, 2.0], [1.0, 2.0]],
        [[f64::NAN, 0.0], [1.0, 1.0]],
        [[-f64::MAX, 0.0], [f64::MAX, 1.0]],
    ] {
        let (s, w) = with(ScreenParams {
            screenwindow: Some(bad),
            ..res(20, 10)
        });
        assert_eq!(
            s.screen_window,
            ScreenWindow {
                left: -2.0,
                bottom: -1.0,
                right: 2.0,
                top: 1.0
            }
        );
        assert_eq!(w, ["screenwindow"], "{bad:?}");
    }
}
