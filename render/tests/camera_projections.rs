//! Fisheye (four mappings), cylindrical and spherical projections and the perspective
//! camera's thin lens: analytic checks of the rays, then whole frames through the engine
//! and the renderer (the attributes read from the scene, lens samples per camera sample,
//! depth-of-field blur against the thin-lens formula, thread-count invariance).

mod scene_support;

use glam::{DMat4, DVec2, DVec3};
use nodal_nsi::Diagnostic;
use nodal_render::camera::{
    Aperture, Camera, ClippingRange, DepthOfField, DepthOfFieldParams, FisheyeMapping, Projection,
    ProjectionParams, Screen, ScreenParams, lens_sample,
};
use nodal_render::frame::sampler::pixel_sample;
use scene_support::{channel, render_saying, scratch};
use std::f64::consts::{FRAC_PI_2, PI};
use std::path::{Path, PathBuf};

fn screen(x: i32, y: i32) -> Screen {
    let (s, w) = Screen::decode(&ScreenParams {
        resolution: Some([x, y]),
        ..Default::default()
    });
    assert!(w.is_empty(), "{w:?}");
    s
}

fn camera(p: Projection, s: Screen) -> Camera {
    Camera::new(p, ClippingRange::default(), DMat4::IDENTITY, s).unwrap()
}

/// The raster position of screen point `sp` (the inverse of `Screen::raster_to_screen`).
fn raster_of(s: &Screen, sp: DVec2) -> DVec2 {
    let w = s.screen_window;
    DVec2::new(
        (sp.x - w.left) / (w.right - w.left) * s.resolution[0] as f64,
        (w.top - sp.y) / (w.top - w.bottom) * s.resolution[1] as f64,
    )
}

const MAPPINGS: [FisheyeMapping; 4] = [
    FisheyeMapping::Equidistant,
    FisheyeMapping::EquisolidAngle,
    FisheyeMapping::Orthographic,
    FisheyeMapping::Stereographic,
];

/// The angle from the axis at radius `r` of the image circle, by the textbook formulas.
fn textbook_theta(m: FisheyeMapping, r: f64, tmax: f64) -> f64 {
    match m {
        FisheyeMapping::Equidistant => r * tmax,
        FisheyeMapping::EquisolidAngle => 2.0 * (r * (tmax / 2.0).sin()).asin(),
        FisheyeMapping::Orthographic => (r * tmax.sin()).asin(),
        FisheyeMapping::Stereographic => 2.0 * (r * (tmax / 2.0).tan()).atan(),
    }
}

#[test]
fn fisheye_mappings_put_the_angle_from_the_axis_at_their_radius() {
    let s = screen(200, 200);
    for mapping in MAPPINGS {
        for fov in [60.0, 120.0, 180.0, 250.0, 360.0] {
            let (p, w) = Projection::decode_params(
                "fisheyecamera",
                &ProjectionParams {
                    fov: Some(fov),
                    mapping: Some(mapping.name().into()),
                    ..Default::default()
                },
            )
            .unwrap();
            let limit = match mapping {
                FisheyeMapping::Orthographic => 180.0,
                FisheyeMapping::Stereographic => 359.0,
                _ => 360.0,
            };
            assert_eq!(w.is_empty(), fov <= limit, "{mapping:?} {fov}: {w:?}");
            let fov = fov.min(limit);
            let cam = camera(p, s.clone());
            let tmax = fov.to_radians() / 2.0;
            for r in [0.0, 0.1, 0.37, 0.5, 0.8, 0.999] {
                for azimuth in [0.0, 0.7, 2.0, -2.5] {
                    let sp = r * DVec2::new(f64::cos(azimuth), f64::sin(azimuth));
                    let ray = cam.generate_ray(raster_of(&s, sp));
                    assert!(!ray.is_cancelled());
                    let d = ray.direction;
                    assert!((d.length() - 1.0).abs() < 1e-12);
                    let theta = (-d.z).clamp(-1.0, 1.0).acos();
                    let want = textbook_theta(mapping, r, tmax);
                    assert!(
                        (theta - want).abs() < 1e-9,
                        "{mapping:?} fov {fov} r {r}: θ {theta} vs {want}"
                    );
                    if r > 0.0 && theta > 1e-6 && theta < PI - 1e-6 {
                        let az = d.y.atan2(d.x);
                        let diff = (az - azimuth).rem_euclid(2.0 * PI);
                        assert!(diff.min(2.0 * PI - diff) < 1e-9, "{mapping:?} azimuth");
                    }
                    // And back: the direction lands where it came from.
                    if theta < tmax * 0.999 {
                        let back = cam.world_to_raster(d * 3.0).unwrap();
                        assert!((back - raster_of(&s, sp)).length() < 1e-6);
                    }
                }
            }
            // Equidistant in the brief's words: a direction θ from the axis lands at
            // θ / (fov/2) of the image circle.
            if mapping == FisheyeMapping::Equidistant {
                let theta = 0.3 * tmax;
                let d = DVec3::new(theta.sin(), 0.0, -theta.cos());
                let sp = DVec2::new(0.3, 0.0);
                let back = cam.world_to_raster(d).unwrap();
                assert!((back - raster_of(&s, sp)).length() < 1e-9);
            }
        }
    }
}

#[test]
fn fisheye_pixels_outside_the_image_circle_have_no_ray() {
    let s = screen(100, 100);
    let (p, _) = Projection::decode("fisheyecamera", None).unwrap();
    assert_eq!(
        p,
        Projection::Fisheye {
            fov_degrees: 180.0,
            mapping: FisheyeMapping::Equidistant
        }
    );
    let cam = camera(p, s.clone());
    let centre = cam.generate_ray(DVec2::new(50.0, 50.0));
    assert!((centre.direction - DVec3::NEG_Z).length() < 1e-15);
    // The rim at 180° looks sideways.
    let rim = cam.generate_ray(DVec2::new(100.0, 50.0)).direction;
    assert!((rim - DVec3::X).length() < 1e-12, "{rim}");
    let mut inside = 0;
    for y in 0..100 {
        for x in 0..100 {
            let r = DVec2::new(x as f64 + 0.5, y as f64 + 0.5);
            let ray = cam.generate_ray(r);
            let sp = s.raster_to_screen(r);
            assert_eq!(ray.is_cancelled(), sp.length() > 1.0, "{r}");
            inside += usize::from(!ray.is_cancelled());
        }
    }
    // π/4 of the square.
    assert!((inside as f64 / 1e4 - PI / 4.0).abs() < 0.01, "{inside}");
}

#[test]
fn spherical_maps_longitude_and_latitude_linearly() {
    let s = screen(360, 180);
    let (p, w) = Projection::decode("sphericalcamera", Some(30.0)).unwrap();
    assert_eq!((p, w), (Projection::Spherical, None));
    let cam = camera(p, s.clone());
    let cases = [
        (DVec2::new(180.0, 90.0), DVec3::NEG_Z),
        (DVec2::new(270.0, 90.0), DVec3::X),
        (DVec2::new(90.0, 90.0), DVec3::NEG_X),
        (DVec2::new(0.0, 90.0), DVec3::Z),
        (DVec2::new(360.0, 90.0), DVec3::Z),
        (DVec2::new(123.0, 0.0), DVec3::Y),
        (DVec2::new(17.0, 180.0), DVec3::NEG_Y),
    ];
    for (raster, want) in cases {
        let d = cam.generate_ray(raster).direction;
        assert!((d - want).length() < 1e-12, "{raster}: {d} vs {want}");
    }
    // A general direction: 30° right, 20° up, lands on pixel (180 + 30, 90 − 20).
    let (lon, lat) = (30f64.to_radians(), 20f64.to_radians());
    let d = DVec3::new(lat.cos() * lon.sin(), lat.sin(), -lat.cos() * lon.cos());
    let r = cam.world_to_raster(d * 7.0).unwrap();
    assert!((r - DVec2::new(210.0, 70.0)).length() < 1e-9, "{r}");
    let back = cam.generate_ray(DVec2::new(210.0, 70.0)).direction;
    assert!((back - d).length() < 1e-12);
    // Depth: the distance from the eye, in every direction.
    assert!((cam.depth(DVec3::new(0.0, 0.0, 4.0)) - 4.0).abs() < 1e-12);
    assert!((cam.depth(DVec3::new(3.0, 4.0, 0.0)) - 5.0).abs() < 1e-12);
}

#[test]
fn cylindrical_longitude_is_linear_in_x_and_fov_spans_the_height() {
    let s = screen(400, 100);
    let params = ProjectionParams {
        fov: Some(60.0),
        horizontalfov: Some(270.0),
        ..Default::default()
    };
    let (p, w) = Projection::decode_params("cylindricalcamera", &params).unwrap();
    assert!(w.is_empty());
    let cam = camera(p, s.clone());
    let half_v = 30f64.to_radians();
    for x in [0.0, 10.0, 100.0, 200.0, 250.5, 399.0, 400.0] {
        let want_lon = (x / 400.0 - 0.5) * 270f64.to_radians();
        for (y, want_tan) in [
            (0.0, half_v.tan()),
            (50.0, 0.0),
            (25.0, 0.5 * half_v.tan()),
            (100.0, -half_v.tan()),
        ] {
            let d = cam.generate_ray(DVec2::new(x, y)).direction;
            assert!((d.length() - 1.0).abs() < 1e-12);
            let lon = d.x.atan2(-d.z);
            assert!((lon - want_lon).abs() < 1e-12, "x {x}: {lon} vs {want_lon}");
            let tan = d.y / d.x.hypot(d.z);
            assert!((tan - want_tan).abs() < 1e-12, "y {y}: {tan} vs {want_tan}");
        }
    }
    // Defaults: 90° high, 360° around.
    let (p, _) = Projection::decode("cylindricalcamera", None).unwrap();
    let cam = camera(p, s);
    let left = cam.generate_ray(DVec2::new(0.0, 50.0)).direction;
    let right = cam.generate_ray(DVec2::new(400.0, 50.0)).direction;
    assert!((left - DVec3::Z).length() < 1e-12 && (right - DVec3::Z).length() < 1e-12);
    let top = cam.generate_ray(DVec2::new(200.0, 0.0)).direction;
    assert!((top - DVec3::new(0.0, 1.0, -1.0).normalize()).length() < 1e-12);
}

#[test]
fn cylindrical_eye_offset_moves_the_eye_sideways_to_each_direction() {
    let s = screen(360, 90);
    let params = ProjectionParams {
        eyeoffset: Some(0.065),
        ..Default::default()
    };
    let (p, _) = Projection::decode_params("cylindricalcamera", &params).unwrap();
    let cam = camera(p, s);
    for x in [0.5, 90.0, 180.0, 300.0] {
        let r = cam.generate_ray(DVec2::new(x, 30.0));
        assert!((r.origin.length() - 0.065).abs() < 1e-12);
        assert!(r.origin.y.abs() < 1e-15);
        assert!(r.origin.dot(r.direction).abs() < 1e-12, "perpendicular");
        // To the right of the direction: origin × direction is up (the centre column's
        // eye is at +X, looking down −Z).
        let up = r.origin.cross(r.direction).y;
        assert!(up > 0.0, "right eye at x {x}");
    }
    let (_, w) = Projection::decode_params(
        "cylindricalcamera",
        &ProjectionParams {
            eyeoffset: Some(f64::NAN),
            horizontalfov: Some(400.0),
            fov: Some(180.0),
            ..Default::default()
        },
    )
    .unwrap();
    let names: Vec<_> = w.iter().map(|w| w.attribute).collect();
    assert_eq!(names, ["fov", "horizontalfov", "eyeoffset"]);
}

fn curved_cameras(s: &Screen) -> Vec<(String, Camera)> {
    let mut out = Vec::new();
    for mapping in MAPPINGS {
        for fov in [90.0, 180.0, 300.0] {
            let (p, _) = Projection::decode_params(
                "fisheyecamera",
                &ProjectionParams {
                    fov: Some(fov),
                    mapping: Some(mapping.name().into()),
                    ..Default::default()
                },
            )
            .unwrap();
            out.push((format!("{mapping:?} {fov}"), camera(p, s.clone())));
        }
    }
    for ty in ["cylindricalcamera", "sphericalcamera"] {
        let (p, _) = Projection::decode(ty, None).unwrap();
        out.push((ty.to_string(), camera(p, s.clone())));
    }
    out
}

#[test]
fn curved_rays_are_finite_everywhere_with_first_order_differentials() {
    for (xres, yres) in [(64, 64), (90, 45), (33, 17)] {
        let s = screen(xres, yres);
        for (name, cam) in curved_cameras(&s) {
            // Every pixel corner and centre, the frame's edges and centre included.
            for j in 0..=2 * yres {
                for i in 0..=2 * xres {
                    let raster = DVec2::new(i as f64 * 0.5, j as f64 * 0.5);
                    let r = cam.generate_ray(raster);
                    let all = [
                        r.origin,
                        r.direction,
                        r.dx.origin,
                        r.dx.direction,
                        r.dy.origin,
                        r.dy.direction,
                    ];
                    assert!(
                        all.iter().all(|v| v.is_finite()),
                        "{name} at {raster}: {r:?}"
                    );
                    assert!((r.direction.length() - 1.0).abs() < 1e-12, "{name}");
                    if r.is_cancelled() {
                        continue;
                    }
                    // The orthographic mapping's dθ/dr is infinite at 90° from the axis:
                    // there the pixel's footprint is unbounded, and no finite
                    // difference is its derivative.
                    let sp = s.raster_to_screen(raster);
                    if name.starts_with("Orthographic") && sp.length() > 0.98 {
                        continue;
                    }
                    // The differential is the change per pixel step to first order.
                    let h = 1e-4;
                    for (axis, d) in [(DVec2::X, r.dx), (DVec2::Y, r.dy)] {
                        let n = cam.generate_ray(raster + axis * h);
                        if n.is_cancelled() {
                            continue;
                        }
                        let fd = (n.direction - r.direction) / h;
                        let scale = d.direction.length().max(1e-3);
                        assert!(
                            (fd - d.direction).length() < 1e-3 * scale + 1e-6,
                            "{name} at {raster}: {fd} vs {}",
                            d.direction
                        );
                        // Unit directions change perpendicular to themselves.
                        assert!(d.direction.dot(r.direction).abs() < 1e-6);
                    }
                }
            }
        }
    }
}

#[test]
fn curved_projections_have_only_the_camera_space() {
    let s = screen(64, 32);
    for (name, cam) in curved_cameras(&s) {
        assert!(cam.space_to_world("camera").is_some(), "{name}");
        for space in ["screen", "NDC", "raster"] {
            assert!(cam.space_to_world(space).is_none(), "{name} {space}");
        }
    }
}

/// A perspective camera (fov 40° on a 64² frame) with a thin lens.
fn dof_camera(fd: f64, fstop: f64, fl: f64, aperture: Option<(i32, f64)>) -> Camera {
    let (dof, w) = DepthOfField::decode(&DepthOfFieldParams {
        enable: Some(1),
        fstop: Some(fstop),
        focallength: Some(fl),
        focaldistance: Some(fd),
        aperture_enable: Some(i32::from(aperture.is_some())),
        aperture_sides: aperture.map(|a| a.0),
        aperture_angle: aperture.map(|a| a.1),
        focallengthratio: None,
    });
    assert!(w.is_empty(), "{w:?}");
    let dof = dof.unwrap();
    assert!((dof.radius - fl / (2.0 * fstop)).abs() < 1e-15);
    camera(
        Projection::Perspective { fov_degrees: 40.0 },
        screen(64, 64),
    )
    .with_depth_of_field(Some(dof))
}

/// Where the ray meets the camera-space plane at depth `z` (identity camera).
fn at_depth(r: &nodal_render::camera::CameraRay, z: f64) -> DVec3 {
    let t = (-z - r.origin.z) / r.direction.z;
    r.at(t)
}

#[test]
fn thin_lens_focuses_the_focal_plane_and_blurs_by_the_circle_of_confusion() {
    let (fd, fstop, fl) = (5.0, 1.4, 0.7);
    let radius = fl / (2.0 * fstop);
    let cam = dof_camera(fd, fstop, fl, None);
    let pinhole = camera(
        Projection::Perspective { fov_degrees: 40.0 },
        screen(64, 64),
    );
    for raster in [DVec2::new(32.0, 32.0), DVec2::new(3.25, 60.5)] {
        let p = pinhole.generate_ray(raster);
        let focus = at_depth(&p, fd);
        for z in [2.0, 5.0, 12.0] {
            let centre = at_depth(&p, z);
            let (mut max, mut sq) = (0.0f64, 0.0);
            let n = 4096;
            for i in 0..n {
                let r = cam.generate_ray_with_lens(raster, lens_sample(7, 9, i, 3), true);
                assert!((r.direction.length() - 1.0).abs() < 1e-12);
                assert!(r.origin.z == 0.0 && r.origin.truncate().length() <= radius + 1e-12);
                // Every lens ray goes through the pinhole ray's point of focus.
                assert!((at_depth(&r, fd) - focus).length() < 1e-12);
                let off = (at_depth(&r, z) - centre).length();
                max = max.max(off);
                sq += off * off;
            }
            // The blur at depth z: a disk of radius R·|1 − z/fd| (scene units), which
            // is R·|1/fd − 1/z| over tan(fov/2) screen units.
            let disk = radius * (1.0 - z / fd).abs();
            if disk == 0.0 {
                assert!(max < 1e-12);
                continue;
            }
            assert!(
                max <= disk * (1.0 + 1e-9) && max > 0.98 * disk,
                "{max} vs {disk}"
            );
            // Uniform over the disk: mean squared radius ρ²/2.
            let msq = sq / n as f64;
            assert!((msq / (disk * disk) - 0.5).abs() < 0.01, "{msq}");
        }
    }
    // Clipping is still camera-space depth, through the lens too.
    let (clip, _) = ClippingRange::decode(Some([1.5, 9.0]));
    let cam = Camera::new(
        Projection::Perspective { fov_degrees: 40.0 },
        clip,
        DMat4::from_translation(DVec3::new(1.0, 2.0, 3.0)),
        screen(64, 64),
    )
    .unwrap()
    .with_depth_of_field(dof_camera(fd, fstop, fl, None).depth_of_field().copied());
    for i in 0..64 {
        let r = cam.generate_ray_with_lens(DVec2::new(10.5, 50.5), lens_sample(0, 0, i, 0), true);
        assert!((cam.depth(r.at(r.tmin)) - 1.5).abs() < 1e-12);
        assert!((cam.depth(r.at(r.tmax)) - 9.0).abs() < 1e-12);
    }
}

#[test]
fn polygonal_apertures_fill_their_rotated_polygon() {
    for (sides, angle) in [(3, 0.0), (5, 0.0), (6, 30.0), (7, -12.5)] {
        let cam = dof_camera(4.0, 2.0, 1.0, Some((sides, angle)));
        let radius = 0.25;
        let a0 = FRAC_PI_2 + f64::to_radians(angle);
        let apothem = radius * (PI / sides as f64).cos();
        let mut best = vec![0.0f64; sides as usize];
        for i in 0..8192 {
            let r =
                cam.generate_ray_with_lens(DVec2::new(32.0, 32.0), lens_sample(1, 2, i, 0), false);
            let l = r.origin.truncate();
            for k in 0..sides {
                let mid = a0 + 2.0 * PI / sides as f64 * (k as f64 + 0.5);
                let n = DVec2::new(mid.cos(), mid.sin());
                assert!(
                    l.dot(n) <= apothem + 1e-12,
                    "{sides} sides: outside edge {k}"
                );
            }
            for (k, b) in best.iter_mut().enumerate() {
                let c = a0 + 2.0 * PI / sides as f64 * k as f64;
                *b = b.max(l.dot(DVec2::new(c.cos(), c.sin())));
            }
        }
        // The corners are reached: the shape is the polygon, not a disk inside it.
        assert!(best.iter().all(|&b| b > 0.97 * radius), "{sides}: {best:?}");
    }
    let (d, w) = DepthOfField::decode(&DepthOfFieldParams {
        enable: Some(1),
        fstop: Some(2.0),
        focallength: Some(1.0),
        focaldistance: Some(3.0),
        aperture_enable: Some(1),
        aperture_sides: Some(2),
        aperture_angle: None,
        focallengthratio: None,
    });
    assert_eq!(
        d.unwrap().aperture,
        Aperture::Polygon {
            sides: 3,
            angle_degrees: 0.0
        }
    );
    assert_eq!(w[0].attribute, "depthoffield.aperture.sides");
}

#[test]
fn depth_of_field_needs_its_numbers() {
    let off = DepthOfField::decode(&DepthOfFieldParams {
        fstop: Some(2.0),
        ..Default::default()
    });
    assert_eq!(off, (None, vec![]));
    let (d, w) = DepthOfField::decode(&DepthOfFieldParams {
        enable: Some(1),
        fstop: Some(0.0),
        focallength: None,
        focaldistance: Some(2.0),
        ..Default::default()
    });
    assert!(d.is_none());
    let names: Vec<_> = w.iter().map(|w| w.attribute).collect();
    assert_eq!(names, ["depthoffield.fstop", "depthoffield.focallength"]);
}

#[test]
fn lens_samples_are_stratified_and_independent_of_the_pixel_samples() {
    // Stratified: 256 samples of one pixel in 16 × 16 cells leave few empty (random
    // points would fill about 63%).
    for (x, y) in [(0, 0), (10, 20), (-3, 7)] {
        let mut hit = [false; 256];
        for i in 0..256 {
            let u = lens_sample(x, y, i, 5);
            hit[(u.y * 16.0) as usize * 16 + (u.x * 16.0) as usize] = true;
        }
        let filled = hit.iter().filter(|&&h| h).count();
        assert!(filled > 195, "({x}, {y}): {filled}");
    }
    // Independent: the joint (pixel offset, lens) cells of 4096 samples fill a 4 × 4 × 4
    // × 4 grid evenly (a lens sample that were a function of the pixel offset would
    // leave most of them empty), and no axis pair is correlated.
    let n = 4096;
    let mut cells = vec![0u32; 256];
    let mut sums = [[0.0f64; 4]; 4];
    for i in 0..n {
        let p = pixel_sample(10, 20, i, 5) - DVec2::new(10.0, 20.0);
        let l = lens_sample(10, 20, i, 5);
        let v = [p.x, p.y, l.x, l.y];
        let c = v.iter().fold(0, |acc, &t| acc * 4 + (t * 4.0) as usize);
        cells[c] += 1;
        for a in 0..4 {
            for b in 0..4 {
                sums[a][b] += (v[a] - 0.5) * (v[b] - 0.5);
            }
        }
    }
    let (lo, hi) = (cells.iter().min().unwrap(), cells.iter().max().unwrap());
    assert!(*lo >= 6 && *hi <= 26, "cells {lo}..{hi} (16 each expected)");
    for (a, row) in sums.iter().enumerate() {
        for (b, &s) in row.iter().enumerate().skip(a + 1) {
            // Correlation: covariance over the variance 1/12.
            let corr = s / n as f64 * 12.0;
            assert!(corr.abs() < 0.05, "axes {a} {b}: {corr}");
        }
    }
    // Deterministic, and per pixel and seed.
    assert_eq!(lens_sample(4, 5, 6, 7), lens_sample(4, 5, 6, 7));
    assert_ne!(lens_sample(4, 5, 6, 7), lens_sample(5, 5, 6, 7));
    assert_ne!(lens_sample(4, 5, 6, 7), lens_sample(4, 5, 6, 8));
}

// --- Whole frames -------------------------------------------------------------------

fn out_path(name: &str) -> PathBuf {
    scratch("camera_projections", name)
}

/// Renders `nsi`'s one view; returns the warnings and errors said.
fn render(nsi: &str) -> Vec<Diagnostic> {
    let (frame, said) = render_saying(nsi);
    assert_eq!(frame.views_rendered, 1, "{frame:?}");
    said
}

/// A `res`² frame of `spp` samples from a camera of type `camera` (attributes
/// `camera_attrs`) at the origin looking down −Z, built-in `alpha` and `z` layers (box
/// filter, one pixel; `zmax`, so that pixels partly covered have the depth of what covers
/// them) into `file`, and a square of side `side` facing the camera at
/// depth `depth`, centred on the axis.
#[allow(clippy::too_many_arguments)]
fn scene(
    file: &Path,
    res: u32,
    spp: u32,
    threads: i32,
    camera: &str,
    camera_attrs: &str,
    side: f64,
    depth: f64,
) -> String {
    let h = side / 2.0;
    format!(
        r#"
SetAttribute ".global" "numberofthreads" "int" 1 {threads} "bucketsize" "int" 1 16
Create "cam" "{camera}"
SetAttribute "cam" "fov" "float" 1 40 {camera_attrs}
Connect "cam" "" ".root" "objects"
Create "scr" "screen"
SetAttribute "scr" "resolution" "int[2]" 1 [{res} {res}] "oversampling" "int" 1 {spp}
Connect "scr" "" "cam" "screens"
Create "la" "outputlayer"
SetAttribute "la" "variablename" "string" 1 "alpha" "variablesource" "string" 1 "builtin" "layertype" "string" 1 "scalar" "scalarformat" "string" 1 "float" "layername" "string" 1 "a" "filter" "string" 1 "box" "filterwidth" "double" 1 1
Create "lz" "outputlayer"
SetAttribute "lz" "variablename" "string" 1 "z" "variablesource" "string" 1 "builtin" "layertype" "string" 1 "scalar" "scalarformat" "string" 1 "float" "layername" "string" 1 "z" "filter" "string" 1 "zmax"
Create "drv" "outputdriver"
SetAttribute "drv" "drivername" "string" 1 "exr" "imagefilename" "string" 1 "{file}"
Connect "drv" "" "la" "outputdrivers"
Connect "drv" "" "lz" "outputdrivers"
Connect "la" "" "scr" "outputlayers"
Connect "lz" "" "scr" "outputlayers"
Create "q" "mesh"
SetAttribute "q" "nvertices" "int" 1 4 "P" "point" 4 [ {nh} {nh} -{depth}  {h} {nh} -{depth}  {h} {h} -{depth}  {nh} {h} -{depth} ]
Connect "q" "" ".root" "objects"
"#,
        file = file.display(),
        nh = -h,
    )
}

/// Alpha's total, and its variance along x about the centre (in pixels²).
fn moments(alpha: &[f64], res: usize) -> (f64, f64, usize) {
    let c = res as f64 / 2.0;
    let (mut total, mut var, mut covered) = (0.0, 0.0, 0);
    for (i, &a) in alpha.iter().enumerate() {
        let x = (i % res) as f64 + 0.5 - c;
        total += a;
        var += a * x * x;
        covered += usize::from(a > 0.0);
    }
    (total, var / total, covered)
}

#[test]
fn depth_of_field_blurs_a_frame_by_the_thin_lens_formula() {
    // Camera fov 40°, 64²: 32 pixels per screen unit, tan(20°) screen units per unit of
    // depth-normalised offset. A square of 4 pixels' side at depth 10, focus at 5 with
    // R = 0.5: blur radius ρ = R·|1/5 − 1/10| / tan(20°) · 32 ≈ 4.4 px.
    let (res, depth, fd) = (64usize, 10.0, 5.0);
    let t = 20f64.to_radians().tan();
    let px = res as f64 / 2.0 / t; // pixels per unit of x/depth
    let side_px = 4.0;
    let side = side_px / px * depth;
    let (fl, fstop) = (1.0, 1.0);
    let radius = fl / (2.0 * fstop);
    let dof = |fd: f64| {
        format!(
            r#""depthoffield.enable" "int" 1 1 "depthoffield.fstop" "double" 1 {fstop} "depthoffield.focallength" "double" 1 {fl} "depthoffield.focaldistance" "double" 1 {fd}"#
        )
    };
    // Sharp: focused on the square, it renders exactly as without depth of field.
    let sharp = out_path("sharp.exr");
    let w = render(&scene(
        &sharp,
        res as u32,
        64,
        2,
        "perspectivecamera",
        &dof(depth),
        side,
        depth,
    ));
    assert!(w.is_empty(), "{w:#?}");
    let pin = out_path("pinhole.exr");
    render(&scene(
        &pin,
        res as u32,
        64,
        2,
        "perspectivecamera",
        "",
        side,
        depth,
    ));
    let (a_sharp, a_pin) = (channel(&sharp, "a.Y"), channel(&pin, "a.Y"));
    // (To a sample or two on the square's edges, where the lens ray meets the plane a
    // rounding away from the pinhole's point.)
    let diff: f64 = a_sharp.iter().zip(&a_pin).map(|(a, b)| (a - b).abs()).sum();
    assert!(
        diff <= 3.0 / 64.0,
        "in focus: the pinhole's image, off by {diff}"
    );
    let (total, var, covered) = moments(&a_sharp, res);
    assert!((total - side_px * side_px).abs() < 0.1, "{total}");
    assert!(
        covered <= 36,
        "a 4-pixel square covers at most 6 × 6 pixels: {covered}"
    );
    // The square covers pixels 30..34 of each row: the variance of 4 pixel centres.
    assert!((var - 15.0 / 12.0).abs() < 0.05, "{var}");

    // Off focus: the square convolved with a uniform disk of radius ρ.
    let blurred = out_path("blurred.exr");
    render(&scene(
        &blurred,
        res as u32,
        256,
        2,
        "perspectivecamera",
        &dof(fd),
        side,
        depth,
    ));
    let alpha = channel(&blurred, "a.Y");
    let rho = radius * (1.0 / fd - 1.0 / depth) / t * (res as f64 / 2.0);
    let (total, var, covered) = moments(&alpha, res);
    // Coverage is conserved: the blur moves it, it does not add any.
    assert!(
        (total - side_px * side_px).abs() < 0.05 * side_px * side_px,
        "{total}"
    );
    // A disk of radius ρ has a variance of ρ²/4 along x.
    let measured = (4.0 * (var - side_px * side_px / 12.0 - 1.0 / 12.0)).sqrt();
    eprintln!("blur radius {measured:.3} px, thin lens {rho:.3} px; coverage {total:.3}");
    assert!(
        (measured - rho).abs() < 0.05 * rho,
        "blur radius {measured:.3} px, thin lens {rho:.3} px"
    );
    // Its support: the square grown by ρ, no further.
    let reach = rho + side_px / 2.0 * 2f64.sqrt();
    for (i, &a) in alpha.iter().enumerate() {
        let p = DVec2::new((i % res) as f64 + 0.5, (i / res) as f64 + 0.5) - res as f64 / 2.0;
        if a > 0.0 {
            assert!(p.length() < reach + 1.0, "alpha {a} at {p}");
        }
    }
    assert!(covered > 60, "{covered}");
    // The depth of what is seen is still the square's camera-space depth.
    let z = channel(&blurred, "z.Y");
    for (&a, &z) in alpha.iter().zip(&z) {
        if a > 0.0 {
            assert!((z - depth).abs() < 1e-4, "{z}");
        }
    }
}

#[test]
fn frames_are_the_same_for_any_thread_count() {
    let attrs = r#""depthoffield.enable" "int" 1 1 "depthoffield.fstop" "double" 1 0.5 "depthoffield.focallength" "double" 1 0.5 "depthoffield.focaldistance" "double" 1 3 "depthoffield.aperture.enable" "int" 1 1 "depthoffield.aperture.sides" "int" 1 6 "depthoffield.aperture.angle" "float" 1 10"#;
    let cases = [
        ("perspectivecamera", attrs),
        ("fisheyecamera", r#""mapping" "string" 1 "equisolidangle""#),
        (
            "cylindricalcamera",
            r#""horizontalfov" "float" 1 200 "eyeoffset" "float" 1 0.1"#,
        ),
        ("sphericalcamera", ""),
    ];
    for (camera, attrs) in cases {
        let mut images = Vec::new();
        for threads in [1, 3] {
            let path = out_path(&format!("threads-{camera}-{threads}.exr"));
            let w = render(&scene(&path, 40, 16, threads, camera, attrs, 3.0, 6.0));
            assert!(w.is_empty(), "{camera}: {w:#?}");
            images.push((channel(&path, "a.Y"), channel(&path, "z.Y")));
        }
        assert!(images[0].0.iter().any(|&a| a > 0.0 && a < 1.0), "{camera}");
        assert!(images[0] == images[1], "{camera}: 1 and 3 threads differ");
    }
}

#[test]
fn a_fisheye_frame_is_empty_outside_its_circle_even_before_an_environment() {
    let path = out_path("fisheye_env.exr");
    let nsi = format!(
        r#"
Create "cam" "fisheyecamera"
SetAttribute "cam" "fov" "float" 1 180 "mapping" "string" 1 "stereographic"
Connect "cam" "" ".root" "objects"
Create "scr" "screen"
SetAttribute "scr" "resolution" "int[2]" 1 [32 32] "oversampling" "int" 1 4
Connect "scr" "" "cam" "screens"
Create "lci" "outputlayer"
SetAttribute "lci" "variablename" "string" 1 "Ci" "scalarformat" "string" 1 "float" "withalpha" "int" 1 1 "layername" "string" 1 "beauty" "filter" "string" 1 "box" "filterwidth" "double" 1 1
Create "drv" "outputdriver"
SetAttribute "drv" "drivername" "string" 1 "exr" "imagefilename" "string" 1 "{}"
Connect "drv" "" "lci" "outputdrivers"
Connect "lci" "" "scr" "outputlayers"
Create "env" "environment"
Connect "env" "" ".root" "objects"
Create "envsh" "shader"
SetAttribute "envsh" "shaderfilename" "string" 1 "{}" "intensity" "float" 1 2
Create "ea" "attributes"
Connect "envsh" "Ci" "ea" "surfaceshader"
Connect "ea" "" "env" "geometryattributes"
"#,
        path.display(),
        Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("../shadevm/shaders/environmentlight.oso")
            .display()
    );
    let w = render(&nsi);
    assert!(w.is_empty(), "{w:#?}");
    let (r, a) = (channel(&path, "beauty.R"), channel(&path, "beauty.A"));
    // Corners: outside the circle, nothing at all.
    for i in [0, 31, 32 * 31, 32 * 32 - 1] {
        assert_eq!((r[i], a[i]), (0.0, 0.0), "pixel {i}");
    }
    // The centre sees the environment (radiance 2), which is a background: alpha 0.
    let c = 16 * 32 + 16;
    assert!((r[c] - 2.0).abs() < 1e-3, "{}", r[c]);
}

#[test]
fn focal_length_ratio_blurs_wider_than_tall() {
    // The frame of `depth_of_field_blurs_a_frame_by_the_thin_lens_formula`, off focus, with
    // an anamorphic ratio of 2: the disk of radius ρ becomes an ellipse 2ρ wide, ρ tall.
    let (res, depth, fd) = (64usize, 10.0, 5.0);
    let t = 20f64.to_radians().tan();
    let side_px = 4.0;
    let side = side_px / (res as f64 / 2.0 / t) * depth;
    let attrs = r#""depthoffield.enable" "int" 1 1 "depthoffield.fstop" "double" 1 1 "depthoffield.focallength" "double" 1 1 "depthoffield.focaldistance" "double" 1 5 "depthoffield.focallengthratio" "double" 1 2"#;
    let path = out_path("anamorphic.exr");
    let w = render(&scene(
        &path,
        res as u32,
        256,
        2,
        "perspectivecamera",
        attrs,
        side,
        depth,
    ));
    assert!(w.is_empty(), "{w:#?}");
    let alpha = channel(&path, "a.Y");
    let transposed: Vec<f64> = (0..res * res)
        .map(|i| alpha[(i % res) * res + i / res])
        .collect();
    let rho = 0.5 * (1.0 / fd - 1.0 / depth) / t * (res as f64 / 2.0);
    let radius = |a: &[f64]| {
        let (_, var, _) = moments(a, res);
        (4.0 * (var - side_px * side_px / 12.0 - 1.0 / 12.0)).sqrt()
    };
    let (wide, tall) = (radius(&alpha), radius(&transposed));
    eprintln!("blur {wide:.3} px wide, {tall:.3} px tall; thin lens {rho:.3} px tall");
    assert!(
        (wide - 2.0 * rho).abs() < 0.06 * 2.0 * rho,
        "{wide} against {}",
        2.0 * rho
    );
    assert!((tall - rho).abs() < 0.06 * rho, "{tall} against {rho}");
}
