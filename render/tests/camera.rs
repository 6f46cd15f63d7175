//! Cameras: ray directions, fov, orthographic framing, clipping, transforms,
//! differentials, depth.

use glam::{DMat4, DVec2, DVec3};
use nodal_render::camera::{
    Camera, CameraError, ClippingRange, DEFAULT_FOV_DEGREES, Projection, Screen, ScreenParams,
};

fn screen(x: i32, y: i32) -> Screen {
    let (s, w) = Screen::decode(&ScreenParams {
        resolution: Some([x, y]),
        ..Default::default()
    });
    assert!(w.is_empty(), "{w:?}");
    s
}

fn perspective(fov: f64, s: Screen) -> Camera {
    Camera::new(
        Projection::Perspective { fov_degrees: fov },
        ClippingRange::default(),
        DMat4::IDENTITY,
        s,
    )
    .unwrap()
}

fn close(a: DVec3, b: DVec3, eps: f64) -> bool {
    (a - b).length() < eps
}

#[test]
fn centre_pixel_looks_down_negative_z() {
    let cam = perspective(45.0, screen(641, 481));
    let ray = cam.generate_ray(DVec2::new(320.5, 240.5));
    assert_eq!(ray.origin, DVec3::ZERO);
    assert!(
        close(ray.direction, DVec3::NEG_Z, 1e-15),
        "{:?}",
        ray.direction
    );
    assert_eq!(ray.tmin, 0.0);
    assert_eq!(ray.tmax, f64::INFINITY);
}

#[test]
fn screen_window_edges_match_tan_half_fov() {
    for fov in [10.0, 45.0, 90.0, 120.0, 170.0] {
        let cam = perspective(fov, screen(400, 200));
        let t = (fov.to_radians() / 2.0).tan();
        let f = 2.0; // xres / yres
        // Top edge middle: the vertical half angle is fov/2.
        let top = cam.generate_ray(DVec2::new(200.0, 0.0)).direction;
        assert!((top.y / -top.z - t).abs() < 1e-12 * t.max(1.0), "fov {fov}");
        assert!(top.x.abs() < 1e-15);
        let bottom = cam.generate_ray(DVec2::new(200.0, 200.0)).direction;
        assert!((bottom.y / -bottom.z + t).abs() < 1e-12 * t.max(1.0));
        // The screen window's corners: (±f, ±1) scaled by tan(fov/2).
        let corners = [
            (DVec2::new(0.0, 0.0), -f, 1.0),
            (DVec2::new(400.0, 0.0), f, 1.0),
            (DVec2::new(0.0, 200.0), -f, -1.0),
            (DVec2::new(400.0, 200.0), f, -1.0),
        ];
        for (raster, sx, sy) in corners {
            let d = cam.generate_ray(raster).direction;
            let expect = DVec3::new(sx * t, sy * t, -1.0).normalize();
            assert!(
                close(d, expect, 1e-12),
                "fov {fov} {raster:?}: {d:?} vs {expect:?}"
            );
            assert!((d.length() - 1.0).abs() < 1e-12);
        }
    }
}

#[test]
fn pixel_aspect_ratio_widens_the_default_window() {
    let (s, _) = Screen::decode(&ScreenParams {
        resolution: Some([100, 100]),
        pixelaspectratio: Some(2.0),
        ..Default::default()
    });
    let cam = perspective(90.0, s);
    let right = cam.generate_ray(DVec2::new(100.0, 50.0)).direction;
    assert!((right.x / -right.z - 2.0).abs() < 1e-12);
}

#[test]
fn orthographic_maps_the_screen_window_to_camera_units() {
    let (s, w) = Screen::decode(&ScreenParams {
        resolution: Some([400, 100]),
        screenwindow: Some([[-8.0, -1.0], [8.0, 3.0]]),
        ..Default::default()
    });
    assert!(w.is_empty());
    let cam = Camera::new(
        Projection::Orthographic,
        ClippingRange::default(),
        DMat4::IDENTITY,
        s,
    )
    .unwrap();
    let tl = cam.generate_ray(DVec2::new(0.0, 0.0));
    assert_eq!(tl.origin, DVec3::new(-8.0, 3.0, 0.0));
    assert_eq!(tl.direction, DVec3::NEG_Z);
    let br = cam.generate_ray(DVec2::new(400.0, 100.0));
    assert_eq!(br.origin, DVec3::new(8.0, -1.0, 0.0));
    let px = cam.generate_ray(DVec2::new(10.5, 20.5));
    assert!(close(
        px.origin,
        DVec3::new(-8.0 + 10.5 * 0.04, 3.0 - 20.5 * 0.04, 0.0),
        1e-12
    ));
    assert_eq!(px.direction, DVec3::NEG_Z);
    // Orthographic differentials shift the origin by one pixel of screen space.
    assert!(close(px.dx.origin, DVec3::new(0.04, 0.0, 0.0), 1e-15));
    assert!(close(px.dy.origin, DVec3::new(0.0, -0.04, 0.0), 1e-15));
    assert_eq!(px.dx.direction, DVec3::ZERO);
}

/// NSI's row-vector layout, translation in elements 12..14, read column-major.
fn nsi_matrix(m: [f64; 16]) -> DMat4 {
    DMat4::from_cols_array(&m)
}

#[test]
fn camera_to_world_places_rays() {
    // Rotated 90° about +Y (so −Z turns into −X), then moved to (1, 2, 3).
    let m = nsi_matrix([
        0.0, 0.0, -1.0, 0.0, //
        0.0, 1.0, 0.0, 0.0, //
        1.0, 0.0, 0.0, 0.0, //
        1.0, 2.0, 3.0, 1.0,
    ]);
    let cam = Camera::new(
        Projection::Perspective { fov_degrees: 60.0 },
        ClippingRange::default(),
        m,
        screen(101, 101),
    )
    .unwrap();
    let ray = cam.generate_ray(DVec2::new(50.5, 50.5));
    assert!(close(ray.origin, DVec3::new(1.0, 2.0, 3.0), 1e-15));
    assert!(
        close(ray.direction, DVec3::NEG_X, 1e-15),
        "{:?}",
        ray.direction
    );
    // Up in the image is still +Y.
    let up = cam.generate_ray(DVec2::new(50.5, 0.0)).direction;
    assert!(up.y > 0.0);
    assert!((cam.depth(DVec3::new(-4.0, 2.0, 3.0)) - 5.0).abs() < 1e-12);
    assert!((cam.depth(DVec3::new(6.0, 2.0, 3.0)) + 5.0).abs() < 1e-12);
}

#[test]
fn clipping_range_bounds_depth_even_with_scale() {
    let scale = DMat4::from_scale(DVec3::splat(2.5)) * DMat4::from_rotation_x(0.3);
    for projection in [
        Projection::Perspective { fov_degrees: 50.0 },
        Projection::Orthographic,
    ] {
        let (clip, w) = ClippingRange::decode(Some([0.5, 20.0]));
        assert!(w.is_none());
        let cam = Camera::new(projection, clip, scale, screen(64, 48)).unwrap();
        for raster in [
            DVec2::new(0.0, 0.0),
            DVec2::new(32.0, 24.0),
            DVec2::new(63.0, 5.0),
        ] {
            let ray = cam.generate_ray(raster);
            assert!(
                (cam.depth(ray.at(ray.tmin)) - 0.5).abs() < 1e-12,
                "{projection:?}"
            );
            assert!(
                (cam.depth(ray.at(ray.tmax)) - 20.0).abs() < 1e-10,
                "{projection:?}"
            );
        }
    }
}

#[test]
fn world_to_raster_inverts_ray_generation() {
    let m = DMat4::from_translation(DVec3::new(1e6, -3.0, 2.0)) * DMat4::from_rotation_y(0.7);
    for projection in [
        Projection::Perspective { fov_degrees: 35.0 },
        Projection::Orthographic,
    ] {
        let cam = Camera::new(projection, ClippingRange::default(), m, screen(320, 240)).unwrap();
        for raster in [
            DVec2::new(0.25, 0.75),
            DVec2::new(160.0, 120.0),
            DVec2::new(319.5, 17.0),
        ] {
            let ray = cam.generate_ray(raster);
            let back = cam.world_to_raster(ray.at(7.0)).unwrap();
            assert!(
                (back - raster).length() < 1e-6,
                "{projection:?} {raster:?} {back:?}"
            );
        }
    }
    let cam = Camera::new(
        Projection::Perspective { fov_degrees: 35.0 },
        ClippingRange::default(),
        DMat4::IDENTITY,
        screen(10, 10),
    )
    .unwrap();
    assert_eq!(cam.world_to_raster(DVec3::new(0.0, 0.0, 1.0)), None);
}

#[test]
fn differentials_match_neighbouring_rays() {
    let m = DMat4::from_rotation_z(0.4) * DMat4::from_scale(DVec3::new(3.0, 3.0, 3.0));
    let cam = Camera::new(
        Projection::Perspective { fov_degrees: 70.0 },
        ClippingRange::default(),
        m,
        screen(800, 600),
    )
    .unwrap();
    for raster in [
        DVec2::new(400.0, 300.0),
        DVec2::new(10.0, 590.0),
        DVec2::new(799.0, 1.0),
    ] {
        let r = cam.generate_ray(raster);
        let rx = cam.generate_ray(raster + DVec2::X);
        let ry = cam.generate_ray(raster + DVec2::Y);
        // First order: the error is second order in the per-pixel angle (~1e-3).
        assert!(close(r.direction + r.dx.direction, rx.direction, 1e-5));
        assert!(close(r.direction + r.dy.direction, ry.direction, 1e-5));
        assert!(r.dx.direction.length() > 1e-4);
        // Perpendicular to the unit direction, as a derivative of a unit vector is.
        assert!(r.dx.direction.dot(r.direction).abs() < 1e-15);
        assert_eq!(r.dx.origin, DVec3::ZERO);
    }
}

#[test]
fn degenerate_transforms_are_refused() {
    for m in [
        DMat4::ZERO,
        DMat4::from_scale(DVec3::new(1.0, 0.0, 1.0)),
        DMat4::NAN,
    ] {
        let r = Camera::new(
            Projection::Orthographic,
            ClippingRange::default(),
            m,
            screen(4, 4),
        );
        assert_eq!(r.unwrap_err(), CameraError::DegenerateTransform);
    }
    let mut inf = DMat4::IDENTITY;
    inf.w_axis.x = f64::INFINITY;
    assert!(
        Camera::new(
            Projection::Orthographic,
            ClippingRange::default(),
            inf,
            screen(4, 4)
        )
        .is_err()
    );
}

#[test]
fn projection_and_clipping_decoding() {
    assert_eq!(
        Projection::decode("perspectivecamera", None),
        Some((
            Projection::Perspective {
                fov_degrees: DEFAULT_FOV_DEGREES
            },
            None
        ))
    );
    assert_eq!(
        Projection::decode("orthographiccamera", Some(10.0))
            .unwrap()
            .0,
        Projection::Orthographic
    );
    assert_eq!(Projection::decode("nocamera", Some(10.0)), None);
    for bad in [0.0, -5.0, 180.0, 1000.0, f64::NAN, f64::INFINITY] {
        let (p, w) = Projection::decode("perspectivecamera", Some(bad)).unwrap();
        assert_eq!(
            p,
            Projection::Perspective {
                fov_degrees: DEFAULT_FOV_DEGREES
            }
        );
        assert_eq!(w.unwrap().attribute, "fov");
    }
    assert_eq!(
        ClippingRange::decode(None),
        (ClippingRange::default(), None)
    );
    let (c, w) = ClippingRange::decode(Some([1.0, f64::INFINITY]));
    assert_eq!((c.near, c.far, w), (1.0, f64::INFINITY, None));
    for bad in [
        [-1.0, 10.0],
        [5.0, 5.0],
        [6.0, 5.0],
        [f64::NAN, 1.0],
        [f64::INFINITY, f64::INFINITY],
    ] {
        let (c, w) = ClippingRange::decode(Some(bad));
        assert_eq!(c, ClippingRange::default());
        assert_eq!(w.unwrap().attribute, "clippingrange");
    }
}

#[test]
fn extreme_inputs_never_produce_nan_rays() {
    let (s, _) = Screen::decode(&ScreenParams {
        resolution: Some([1, 1]),
        screenwindow: Some([[-1e300, -1e300], [1e300, 1e300]]),
        ..Default::default()
    });
    let cam = Camera::new(
        Projection::Perspective {
            fov_degrees: 179.999,
        },
        ClippingRange::default(),
        DMat4::from_translation(DVec3::splat(1e15)),
        s,
    )
    .unwrap();
    for raster in [DVec2::new(0.5, 0.5), DVec2::ZERO, DVec2::ONE] {
        let r = cam.generate_ray(raster);
        assert!(r.origin.is_finite() && r.direction.is_finite(), "{r:?}");
        assert!((r.direction.length() - 1.0).abs() < 1e-12, "{r:?}");
    }
}

/// OSL's camera spaces agree with the camera's own raster mapping: a world point taken
/// to raster space through `space_to_world("raster")` lands where `world_to_raster` puts
/// it; NDC is raster over the resolution; screen z runs 0 → 1 from near to far.
#[test]
fn osl_camera_spaces_match_the_raster_mapping() {
    let place = DMat4::from_translation(DVec3::new(1.0, 2.0, 3.0)) * DMat4::from_rotation_y(0.4);
    for projection in [
        Projection::Perspective { fov_degrees: 50.0 },
        Projection::Orthographic,
    ] {
        let cam = Camera::new(
            projection,
            ClippingRange {
                near: 0.5,
                far: 40.0,
            },
            place,
            screen(320, 200),
        )
        .unwrap();
        let project = |space: &str, p: DVec3| {
            let m = cam.space_to_world(space).unwrap().inverse();
            let h = m * p.extend(1.0);
            h.truncate() / h.w
        };
        for local in [DVec3::new(0.3, -0.2, -5.0), DVec3::new(-1.0, 0.7, -12.0)] {
            let p = place.transform_point3(local);
            let r = project("raster", p);
            let want = cam.world_to_raster(p).unwrap();
            assert!(
                (r.truncate() - want).length() < 1e-9,
                "{projection:?}: {r} vs {want}"
            );
            let ndc = project("NDC", p);
            assert!((ndc.truncate() - want / DVec2::new(320.0, 200.0)).length() < 1e-12);
            assert!((project("camera", p) - local).length() < 1e-12);
        }
        for (depth, z) in [(0.5, 0.0), (40.0, 1.0)] {
            let p = place.transform_point3(DVec3::new(0.0, 0.0, -depth));
            assert!(
                (project("screen", p).z - z).abs() < 1e-12,
                "{projection:?} depth {depth}"
            );
        }
        assert!(cam.space_to_world("nosuchspace").is_none());
    }
}

#[test]
fn an_undifferentiated_ray_is_the_same_ray_without_differentials() {
    let xf = DMat4::from_translation(DVec3::new(3.0, -2.0, 1e4)) * DMat4::from_rotation_y(0.4);
    for projection in [
        Projection::Perspective { fov_degrees: 35.0 },
        Projection::Orthographic,
    ] {
        let cam = Camera::new(projection, ClippingRange::default(), xf, screen(64, 48)).unwrap();
        for (x, y) in [(0.0, 0.0), (31.5, 20.25), (63.9, 47.9)] {
            let raster = DVec2::new(x, y);
            let (full, bare) = (
                cam.generate_ray(raster),
                cam.generate_ray_undifferentiated(raster),
            );
            assert_eq!(
                (full.origin, full.direction, full.tmin, full.tmax),
                (bare.origin, bare.direction, bare.tmin, bare.tmax)
            );
            assert_eq!(bare.dx.origin + bare.dx.direction, DVec3::ZERO);
            assert_eq!(bare.dy.origin + bare.dy.direction, DVec3::ZERO);
            assert!(full.dx.origin.length() + full.dx.direction.length() > 0.0);
        }
    }
}
