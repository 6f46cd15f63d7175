//! Light-transport acceptance tests of the path tracer (issue #6): white furnaces, analytic
//! irradiance, the three direct-light estimators, numerics at extreme scales and positions,
//! and per-ray-type visibility. Scenes go in as ASCII NSI, render in-process (engine +
//! renderer) to float EXR files with a box-filtered `Ci` layer (a pixel is the plain mean
//! of its own samples) and are read back with the `exr` crate (`tests/light_support`).
//!
//! Tolerances. A pixel of `spp` samples is the mean of `spp` independent paths (every
//! sample has its own random stream), so the mean of a region of `n` pixels has a standard
//! error σ = s/√(n·spp), where s is the per-sample standard deviation. Where a tolerance is
//! fixed by the issue (0.5 %, 1 %), the sample counts are chosen so that it is ≥ 4σ, and the
//! tests measure σ from the image itself (the spread of the pixels about their expected
//! values, divided by √n) and assert that too, so a tolerance never silently becomes
//! narrower than the noise. Noise-free estimates (a delta light alone) get float-rounding
//! tolerances.
//!
//! Every render also requires that the renderer reported nothing (a non-finite sample is
//! discarded with a warning) and that every pixel is finite.

mod light_support;
mod mesh_support;
mod session_support;

use glam::{DMat4, DVec3};
use light_support::*;
use std::f64::consts::PI;

/// The standard error of the mean of `v` about `expected` (per element): the spread of
/// the residuals, divided by √n.
fn standard_error(v: &[f64], expected: &[f64]) -> f64 {
    let r: Vec<f64> = v.iter().zip(expected).map(|(a, b)| a - b).collect();
    let m = mean(&r);
    let var = r.iter().map(|x| (x - m) * (x - m)).sum::<f64>() / (r.len() as f64 - 1.0);
    (var / r.len() as f64).sqrt()
}

/// The standard error of an image's mean when its true value is flat (an upper bound
/// otherwise: the image's own variation counts as noise).
fn flat_error(img: &Image) -> f64 {
    let g = img.grey();
    let m = vec![mean(&g); g.len()];
    standard_error(&g, &m)
}

fn translate(x: f64, y: f64, z: f64) -> DMat4 {
    DMat4::from_translation(DVec3::new(x, y, z))
}

// --- 1. White furnaces ---------------------------------------------------------------

/// A unit UV sphere 3 units in front of the camera, filling the whole 20° view, inside a
/// uniform dome of radiance 1, with material `file` and `params`.
fn furnace_sphere(file: &str, params: &str, res: u32, spp: u32, what: &str) -> Image {
    let path = out_path("furnace");
    let mut s = Scene::default();
    s.depths(100, 100, 100)
        .transform("obj", ".root", translate(0.0, 0.0, -3.0))
        .mesh("sphere", "obj", &Mesh::uv_sphere(1.0, 48, 24))
        .material("sphere", "m", file, params)
        .environment("env", ".root", 360.0, 1.0, "")
        .camera(DMat4::IDENTITY, 20.0, res, spp, &path);
    render_clean(&s, &path, what)
}

/// A convex Lambertian object of albedo a in a uniform dome of radiance 1 reflects a
/// (it sees only the dome). 24² pixels × 256 samples = 147 456 paths; the per-sample
/// standard deviation is about 0.26·a (measured: MIS of cosine and uniform-sphere
/// sampling), so σ ≈ 0.07 % of a against the 0.5 % tolerance.
#[test]
fn furnace_diffuse_sphere_reflects_its_albedo() {
    for a in [0.2, 0.5, 0.8, 1.0] {
        let what = format!("lambert furnace a = {a}");
        let img = furnace_sphere(
            "lambert",
            &format!("\"Kd\" \"float\" 1 {a}"),
            24,
            256,
            &what,
        );
        let m = img.mean();
        let se = flat_error(&img);
        eprintln!("{what}: mean {m:.5} (expected {a}), σ {se:.2e}");
        assert!(4.0 * se <= 0.005 * a, "{what}: σ {se} too large for 0.5 %");
        assert!((m - a).abs() <= 0.005 * a, "{what}: {m} vs {a}");
        assert!(img.max_chroma() < 1e-4 * a.max(1.0), "{what}: grey");
    }
}

/// Single-scattering directional albedo of a white GGX conductor (F = 1, height-correlated
/// Smith G2 = 1/(1 + Λ(wo) + Λ(wi)), the renderer's model) of alpha `a`, seen at cos θ = `mu`:
/// E = ∫ D·G2/(4 μo) dωi over the upper hemisphere, by a 128 × 128 midpoint rule in
/// cosine-weighted coordinates.
fn ggx_albedo(a: f64, mu: f64) -> f64 {
    let lambda = |c: f64| {
        let t2 = (1.0 - c * c).max(0.0) / (c * c);
        0.5 * (-1.0 + (1.0 + a * a * t2).sqrt())
    };
    let d = |c: f64| {
        let q = c * c * (a * a - 1.0) + 1.0;
        a * a / (PI * q * q)
    };
    let wo = DVec3::new((1.0 - mu * mu).max(0.0).sqrt(), 0.0, mu);
    let n = 128;
    let mut sum = 0.0;
    for i in 0..n {
        for j in 0..n {
            let (u1, u2) = ((i as f64 + 0.5) / n as f64, (j as f64 + 0.5) / n as f64);
            let (r, phi) = (u1.sqrt(), 2.0 * PI * u2);
            let wi = DVec3::new(r * phi.cos(), r * phi.sin(), (1.0 - u1).sqrt());
            let h = (wo + wi).normalize();
            let g2 = 1.0 / (1.0 + lambda(wo.z) + lambda(wi.z));
            // f·cos/pdf with pdf = cos θi/π.
            sum += d(h.z) * g2 / (4.0 * wo.z * wi.z) * PI;
        }
    }
    sum / (n * n) as f64
}

/// Specular and glossy materials that cannot gain energy: a mirror and smooth glass with
/// white tints return exactly the dome (1, every path ends in it), rough GGX metal and glass
/// lose some to single scattering but never exceed 1, and plastic (Kd = 1 under a
/// dielectric coat) neither. Tolerance: 1 + 4σ (σ from the pixel spread, 24² × 128
/// paths), at least 0.5 %. The rough metal (alpha 1) also matches its single-scattering
/// albedo E(μ) ([`ggx_albedo`]) averaged over the pixels' viewing angles on the sphere
/// (μ = 0.6 … 1 in this view, E ≈ 0.31 … 0.41) within 2 % (the UV sphere's facets tilt
/// the normals by up to 4°).
#[test]
fn furnace_specular_and_glossy_never_gain_energy() {
    let cases: [(&str, &str, Option<f64>); 6] = [
        (
            "metal",
            "\"Cs\" \"color\" 1 [ 1 1 1 ] \"roughness\" \"float\" 1 0",
            Some(1.0),
        ),
        (
            "metal",
            "\"Cs\" \"color\" 1 [ 1 1 1 ] \"roughness\" \"float\" 1 1",
            None,
        ),
        ("glass", "\"roughness\" \"float\" 1 0", Some(1.0)),
        ("glass", "\"roughness\" \"float\" 1 1", None),
        (
            "plastic",
            "\"Kd\" \"float\" 1 1 \"roughness\" \"float\" 1 0",
            None,
        ),
        (
            "plastic",
            "\"Kd\" \"float\" 1 1 \"roughness\" \"float\" 1 1",
            None,
        ),
    ];
    let res = 24;
    for (k, (file, params, exact)) in cases.into_iter().enumerate() {
        let what = format!("{file} {params} furnace");
        let img = furnace_sphere(file, params, res, 128, &what);
        let m = img.mean();
        let se = flat_error(&img);
        let max = img.grey().iter().copied().fold(0.0, f64::max);
        eprintln!("{what}: mean {m:.5}, max pixel {max:.4}, σ {se:.2e}");
        let tol = (4.0 * se).max(0.005);
        assert!(m <= 1.0 + tol, "{what}: energy gain, mean {m}");
        assert!(m >= 0.2, "{what}: implausibly dark, mean {m}");
        if let Some(e) = exact {
            assert!((m - e).abs() <= tol, "{what}: {m} vs {e}");
        }
        if k == 1 {
            // The rough metal: E(μ) at each pixel centre's view of the (smooth) sphere.
            let centre = DVec3::new(0.0, 0.0, -3.0);
            let mut e = Vec::new();
            for y in 0..res as usize {
                for x in 0..res as usize {
                    let d = pixel_dir(x, y, res as usize, 20.0, (0.5, 0.5)).normalize();
                    let b = d.dot(centre);
                    let t = b - (b * b - centre.length_squared() + 1.0).sqrt();
                    let n = d * t - centre;
                    e.push(ggx_albedo(1.0, -d.dot(n)));
                }
            }
            let expected = mean(&e);
            eprintln!("{what}: expected single-scattering albedo {expected:.5}");
            assert!(
                (m / expected - 1.0).abs() <= 0.02,
                "{what}: {m} vs {expected}"
            );
        }
    }
}

/// Inside a closed box whose walls have diffuse albedo a and emit radiance e, every
/// point sees radiance L = e + a·L, so L = e/(1 − a). Depth 100: the truncation a¹⁰¹ is
/// negligible. 24² × 256 paths; tolerance 1 % (and ≥ 4σ measured).
#[test]
fn closed_emissive_diffuse_box_converges_to_e_over_one_minus_a() {
    let shader = test_shader("emissive_diffuse");
    for (a, e) in [(0.5, 0.5), (0.8, 0.1), (0.3, 1.4)] {
        let what = format!("closed box a = {a}, e = {e}");
        let path = out_path("box");
        let mut s = Scene::default();
        s.depths(100, 100, 100)
            .mesh(
                "box",
                ".root",
                &Mesh::cuboid(DVec3::splat(-1.0), DVec3::splat(1.0), true),
            )
            .material_with(
                "box",
                "m",
                &shader,
                &format!("\"Kd\" \"float\" 1 {a} \"Ke\" \"float\" 1 {e}"),
                "",
            )
            .camera(
                DMat4::from_rotation_y(0.3) * DMat4::from_rotation_x(0.2),
                90.0,
                24,
                256,
                &path,
            );
        let img = render_clean(&s, &path, &what);
        let expected = e / (1.0 - a);
        let m = img.mean();
        let se = flat_error(&img);
        eprintln!("{what}: mean {m:.5} (expected {expected:.5}), σ {se:.2e}");
        assert!(4.0 * se <= 0.01 * expected, "{what}: σ {se}");
        assert!(
            (m - expected).abs() <= 0.01 * expected,
            "{what}: {m} vs {expected}"
        );
    }
}

// --- 2. Analytic lighting ------------------------------------------------------------

/// The disk-light scene: a Lambertian plane z = 0 (albedo `rho`) under a downward-facing
/// 256-gon fan of radius `r` at height `h` with radiance `l`, seen by a camera at height
/// 0.9·h looking straight down (the light is behind it, the camera casts no shadow).
/// Everything is placed under `world`; the camera transform is `world` times its own
/// placement. `emitter` chooses the light's shader: the library `emitter` (power =
/// L·π·area, its radiance is power/(π·surfacearea())) or `radiance_emitter` (L itself).
#[allow(clippy::too_many_arguments)]
fn disk_scene(
    world: DMat4,
    h: f64,
    r: f64,
    l: f64,
    rho: f64,
    library_emitter: bool,
    res: u32,
    spp: u32,
    extra: &str,
    path: &std::path::Path,
) -> Scene {
    disk_scene_with(
        world,
        h,
        r,
        l,
        rho,
        library_emitter,
        res,
        spp,
        extra,
        "",
        path,
    )
}

/// [`disk_scene`] with `light_attrs` on the light's attributes node.
#[allow(clippy::too_many_arguments)]
fn disk_scene_with(
    world: DMat4,
    h: f64,
    r: f64,
    l: f64,
    rho: f64,
    library_emitter: bool,
    res: u32,
    spp: u32,
    extra: &str,
    light_attrs: &str,
    path: &std::path::Path,
) -> Scene {
    let disk = Mesh::disk(r, h, 256, true);
    let mut s = Scene::default();
    if !extra.is_empty() {
        s.global(extra);
    }
    s.transform("world", ".root", world)
        .mesh(
            "floor",
            "world",
            &Mesh::rect([-50.0 * h, -50.0 * h], [50.0 * h, 50.0 * h], 0.0),
        )
        .material(
            "floor",
            "floor_m",
            "lambert",
            &format!("\"Kd\" \"float\" 1 {rho}"),
        )
        .mesh("light", "world", &disk);
    if library_emitter {
        let power = l * PI * disk.area() * world_scale(world).powi(2);
        s.material_with(
            "light",
            "light_m",
            "emitter",
            &format!("\"power\" \"float\" 1 {power}"),
            light_attrs,
        );
    } else {
        s.material_with(
            "light",
            "light_m",
            &test_shader("radiance_emitter"),
            &format!("\"L\" \"float\" 1 {l}"),
            light_attrs,
        );
    }
    s.camera(world * translate(0.0, 0.0, 0.9 * h), 90.0, res, spp, path);
    s
}

fn world_scale(m: DMat4) -> f64 {
    m.transform_vector3(DVec3::X).length()
}

/// Expected pixel values of [`disk_scene`] (in its unit frame): ρ/π times Lambert's
/// polygon irradiance of the fan, averaged over a 4 × 4 grid of sample positions in each
/// pixel (a box-filtered pixel is the mean over its area). Also the radial distance of
/// each pixel centre's floor point.
fn disk_expected(h: f64, r: f64, l: f64, rho: f64, res: usize) -> (Vec<f64>, Vec<f64>) {
    let outline = Mesh::disk_outline(r, h, 256);
    let cam = DVec3::new(0.0, 0.0, 0.9 * h);
    let floor = |d: DVec3| cam + d * (cam.z / -d.z);
    let (mut v, mut radius) = (Vec::new(), Vec::new());
    for y in 0..res {
        for x in 0..res {
            let mut e = 0.0;
            for i in 0..4 {
                for j in 0..4 {
                    let sub = ((i as f64 + 0.5) / 4.0, (j as f64 + 0.5) / 4.0);
                    let p = floor(pixel_dir(x, y, res, 90.0, sub));
                    e += polygon_irradiance(p, DVec3::Z, &outline, l);
                }
            }
            v.push(rho * e / 16.0 / PI);
            radius.push(
                floor(pixel_dir(x, y, res, 90.0, (0.5, 0.5)))
                    .truncate()
                    .length(),
            );
        }
    }
    (v, radius)
}

/// Irradiance from a disk light: Lo = ρE/π on a Lambertian floor, with E from Lambert's
/// polygon formula for the fan (within 2·10⁻⁴ of the disk's closed form πL·sin²θ on the
/// axis, checked here, and of its off-axis form for a parallel disk), at heights 0.5, 1
/// and 2 radii, on and off the axis (the view reaches 1.27·h from it, past the disk's edge
/// for h ≥ 1). Compared per ring of pixel centres' radial distance (on-axis core
/// r < 0.3, then to 0.7, 1.1, and beyond), each within 1 % with σ ≤ 0.25 %.
/// 32² pixels × 512 samples, `quality.shadingsamples` 1.
#[test]
fn disk_light_irradiance_matches_lamberts_formula() {
    let (rho, res) = (0.5, 32usize);
    for (h, l, library) in [(0.5, 1.0, true), (1.0, 2.0, true), (2.0, 1.0, false)] {
        // The expectation itself: polygon formula against the disk's closed forms.
        let on_axis =
            polygon_irradiance(DVec3::ZERO, DVec3::Z, &Mesh::disk_outline(1.0, h, 256), l);
        let sin2 = 1.0 / (1.0 + h * h);
        assert!((on_axis / (PI * l * sin2) - 1.0).abs() < 2e-4, "{on_axis}");
        for rr in [0.5, 1.0, 1.5] {
            let p = DVec3::new(rr * 0.6, rr * 0.8, 0.0);
            let poly = polygon_irradiance(p, DVec3::Z, &Mesh::disk_outline(1.0, h, 256), l);
            let disk = disk_irradiance(h, rr, 1.0, l);
            assert!(
                (poly / disk - 1.0).abs() < 2e-4,
                "h {h} r {rr}: {poly} vs {disk}"
            );
        }

        let what = format!("disk light h = {h}, L = {l}");
        let path = out_path("disk");
        let s = disk_scene(
            DMat4::IDENTITY,
            h,
            1.0,
            l,
            rho,
            library,
            res as u32,
            512,
            "",
            &path,
        );
        let img = render_clean(&s, &path, &what);
        let (expected, radius) = disk_expected(h, 1.0, l, rho, res);
        let got = img.grey();
        for (lo, hi) in [(0.0, 0.3), (0.3, 0.7), (0.7, 1.1), (1.1, f64::INFINITY)] {
            let pick: Vec<usize> = (0..got.len())
                .filter(|&i| radius[i] >= lo && radius[i] < hi)
                .collect();
            if pick.len() < 100 {
                continue;
            }
            let g: Vec<f64> = pick.iter().map(|&i| got[i]).collect();
            let e: Vec<f64> = pick.iter().map(|&i| expected[i]).collect();
            let (mg, me) = (mean(&g), mean(&e));
            let se = standard_error(&g, &e) / me;
            eprintln!(
                "{what}: r in [{lo}, {hi}) ({} px): {mg:.5} vs {me:.5} ({:+.3} %), σ {:.3} %",
                pick.len(),
                100.0 * (mg / me - 1.0),
                100.0 * se
            );
            assert!(se <= 0.0025, "{what}, r in [{lo}, {hi}): σ {se}");
            assert!(
                (mg / me - 1.0).abs() <= 0.01,
                "{what}, r in [{lo}, {hi}): {mg} vs {me}"
            );
        }
        // The centre pixels against the closed form on the axis (they see r < 0.03·h).
        let c = res / 2;
        let centre =
            (img.at(c - 1, c - 1) + img.at(c, c - 1) + img.at(c - 1, c) + img.at(c, c)) / 4.0;
        let axis = rho * l * sin2;
        eprintln!("{what}: centre {centre:.4} vs ρL·sin²θ {axis:.4}");
        assert!(
            (centre / axis - 1.0).abs() < 0.1,
            "{what}: centre {centre} vs {axis}"
        );
    }
}

/// A directional light (environment, angle 0, along its +Z; the `environmentlight`
/// intensity E is the irradiance it gives a surface facing it) at angle θ to a Lambertian
/// floor's normal: Lo = ρ·E·cos θ/π, and 0 once it is below the horizon. A delta light
/// alone is noise-free (BSDF rays cannot find it), so the tolerance is float rounding:
/// 10⁻³ relative (10⁻⁶ absolute).
#[test]
fn directional_light_follows_the_cosine_law() {
    let (rho, e) = (0.6, 2.5);
    for theta in [0.0f64, 30.0, 60.0, 85.0, 89.0, 120.0] {
        let what = format!("directional light at {theta}°");
        let path = out_path("sun");
        let mut s = Scene::default();
        s.mesh(
            "floor",
            ".root",
            &Mesh::rect([-100.0, -100.0], [100.0, 100.0], 0.0),
        )
        .material(
            "floor",
            "floor_m",
            "lambert",
            &format!("\"Kd\" \"float\" 1 {rho}"),
        )
        .transform(
            "sun_xform",
            ".root",
            DMat4::from_rotation_x(theta.to_radians()),
        )
        .environment("sun", "sun_xform", 0.0, e, "")
        .camera(translate(0.0, 0.0, 5.0), 30.0, 8, 4, &path);
        let img = render_clean(&s, &path, &what);
        let expected = (rho * e * theta.to_radians().cos() / PI).max(0.0);
        let (lo, hi) = img
            .grey()
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &x| {
                (a.min(x), b.max(x))
            });
        eprintln!("{what}: [{lo:.6}, {hi:.6}] vs {expected:.6}");
        let tol = 1e-3 * expected + 1e-6;
        assert!(
            (lo - expected).abs() <= tol && (hi - expected).abs() <= tol,
            "{what}"
        );
    }
}

/// A smooth glass slab (ior 1.5, both tints 1) between the camera and a bright cone of
/// environment behind it (radiance 1 within 30° of the view axis, black elsewhere, so
/// what the slab reflects toward the camera side is lost). At normal incidence each face
/// reflects R = ((n−1)/(n+1))² = 0.04, and summing the internal reflections gives
/// T = (1−R)²·Σ R²ᵏ = (1−R)/(1+R) = 0.92308. Rays are within 7° of the normal (R changes
/// by < 10⁻⁴ there). Each path is 0 or 1, so s ≈ √(T(1−T)) = 0.27 and 16² × 256 paths
/// give σ = 0.1 %; tolerance 1 %.
#[test]
fn glass_slab_transmits_one_minus_r_over_one_plus_r() {
    let path = out_path("slab");
    let mut s = Scene::default();
    s.depths(1, 64, 64)
        .mesh(
            "slab",
            ".root",
            &Mesh::cuboid(
                DVec3::new(-20.0, -20.0, -3.0),
                DVec3::new(20.0, 20.0, -2.0),
                false,
            ),
        )
        .material(
            "slab",
            "glass_m",
            "glass",
            "\"roughness\" \"float\" 1 0 \"ior\" \"float\" 1 1.5",
        )
        .transform("behind", ".root", DMat4::from_rotation_x(PI))
        .environment("bright", "behind", 60.0, 1.0, "")
        .camera(DMat4::IDENTITY, 10.0, 16, 256, &path);
    let img = render_clean(&s, &path, "glass slab");
    let r = 0.04f64;
    let expected = (1.0 - r) / (1.0 + r);
    let m = img.mean();
    let se = flat_error(&img);
    eprintln!("glass slab: T {m:.5} vs {expected:.5}, σ {se:.2e}");
    assert!(4.0 * se <= 0.01);
    assert!((m / expected - 1.0).abs() <= 0.01, "{m} vs {expected}");

    // Without the slab the camera sees the cone's radiance, 1.
    let path = out_path("noslab");
    let mut s = Scene::default();
    s.transform("behind", ".root", DMat4::from_rotation_x(PI))
        .environment("bright", "behind", 60.0, 1.0, "")
        .camera(DMat4::IDENTITY, 10.0, 8, 4, &path);
    let img = render_clean(&s, &path, "no slab");
    assert!((img.mean() - 1.0).abs() < 1e-5, "{}", img.mean());
}

// --- 3. Estimators -------------------------------------------------------------------

/// The estimator scene: a 1 × 0.6 rectangular light (radiance 3) at height 1 facing down
/// over a floor that is half Lambertian (albedo 0.7) and half rough metal (roughness 0.4),
/// seen from height 0.8 by a 30° camera looking down (the view, ±0.21 units, lies under the
/// light and shows both halves). No delta light: all three strategies estimate the same
/// image. The narrow view keeps each pixel's footprint small: camera samples follow a
/// low-discrepancy (R2) pattern inside the pixel, whose error on the pixel-area integral
/// falls faster than 1/√spp, so a footprint with a real gradient (a 90° view, measured:
/// RMSE ratio 6.4 from 4 to 64 spp) would hide the 1/√spp law of the path noise.
fn estimator_scene(sampling: &str, spp: u32, frame: f64, path: &std::path::Path) -> Scene {
    let mut s = Scene::default();
    s.global(&format!(
        "\"nodal.sampling\" \"string\" 1 \"{sampling}\" \"frame\" \"double\" 1 {frame}"
    ))
    .mesh(
        "left",
        ".root",
        &Mesh::rect([-20.0, -20.0], [0.0, 20.0], 0.0),
    )
    .material("left", "left_m", "lambert", "\"Kd\" \"float\" 1 0.7")
    .mesh(
        "right",
        ".root",
        &Mesh::rect([0.0, -20.0], [20.0, 20.0], 0.0),
    )
    .material(
        "right",
        "right_m",
        "metal",
        "\"Cs\" \"color\" 1 [ 0.9 0.9 0.9 ] \"roughness\" \"float\" 1 0.4",
    )
    .mesh("light", ".root", &Mesh::rect([-0.5, -0.3], [0.5, 0.3], 1.0))
    .material_with(
        "light",
        "light_m",
        &test_shader("radiance_emitter"),
        "\"L\" \"float\" 1 3",
        "",
    )
    .camera(translate(0.0, 0.0, 0.8), ESTIMATOR_FOV, 24, spp, path);
    s
}

const ESTIMATOR_FOV: f64 = 30.0;

fn estimator(sampling: &str, spp: u32, frame: f64) -> Image {
    let path = out_path("estimator");
    render_clean(
        &estimator_scene(sampling, spp, frame, &path),
        &path,
        &format!("{sampling} {spp} spp"),
    )
}

/// Light-only, BSDF-only and MIS renders (64 spp) agree with an independent 2048-spp MIS
/// reference (another `frame` seed): each image mean within 4σ of the reference's, σ
/// being RMSE/√pixels (the per-pixel differences are independent), and within 2 %. MIS is
/// no noisier than 1.25 × the better single strategy. And the error falls like 1/√spp:
/// from 4 to 64 spp the RMSE against the reference drops by 4 (3.88 with the reference's
/// own noise), accepted within 25 % (3 to 5) for MIS and for light sampling.
#[test]
fn estimators_agree_and_converge_at_one_over_sqrt_spp() {
    let reference = estimator("mis", 2048, 17.0);
    let npix = (reference.width * reference.height) as f64;
    let mut rmse64 = Vec::new();
    for sampling in ["mis", "light", "bsdf"] {
        let img = estimator(sampling, 64, 1.0);
        let e = rmse(&img, &reference);
        let (m, mr) = (img.mean(), reference.mean());
        let se = e / npix.sqrt();
        eprintln!(
            "{sampling} 64 spp: mean {m:.5} vs reference {mr:.5} ({:+.3} %), RMSE {e:.5}, σ(mean) {se:.2e}",
            100.0 * (m / mr - 1.0)
        );
        assert!(
            (m - mr).abs() <= 4.0 * se,
            "{sampling}: mean {m} vs {mr} (σ {se})"
        );
        assert!((m / mr - 1.0).abs() <= 0.02, "{sampling}: mean {m} vs {mr}");
        rmse64.push(e);
    }
    assert!(
        rmse64[0] <= 1.25 * rmse64[1].min(rmse64[2]),
        "MIS RMSE {} vs light {} and BSDF {}",
        rmse64[0],
        rmse64[1],
        rmse64[2]
    );
    for (sampling, e64) in [("mis", rmse64[0]), ("light", rmse64[1])] {
        let e4 = rmse(&estimator(sampling, 4, 2.0), &reference);
        let ratio = e4 / e64;
        eprintln!(
            "{sampling}: RMSE 4 spp {e4:.5}, 64 spp {e64:.5}, ratio {ratio:.3} (expected 3.88)"
        );
        assert!(
            (3.0..=5.0).contains(&ratio),
            "{sampling}: RMSE ratio {ratio}"
        );
    }
}

/// Regression: a next-event shadow ray toward an emissive triangle must not be blocked by
/// that light itself (it was, when the ray's end was measured from the hit point rather
/// than from its offset origin: light sampling then found no area light). A Lambertian
/// floor (albedo 0.5) under a unit disk of radiance 1 at height 1, camera at 0.9 looking
/// down; every strategy must give ρL·sin²θ = 0.25 at the centre (it rendered 0.00000
/// with `nodal.sampling "light"` and 0.063 with MIS).
#[test]
fn area_light_shadow_rays_are_not_blocked_by_their_own_light() {
    let (h, rho, res) = (1.0, 0.5, 16usize);
    let (expected, _) = disk_expected(h, 1.0, 1.0, rho, res);
    let want = mean(&expected);
    for sampling in ["bsdf", "light", "mis"] {
        let what = format!("disk light, default visibility, {sampling}");
        let path = out_path("ownshadow");
        let s = disk_scene_with(
            DMat4::IDENTITY,
            h,
            1.0,
            1.0,
            rho,
            false,
            res as u32,
            256,
            &format!("\"nodal.sampling\" \"string\" 1 \"{sampling}\""),
            "",
            &path,
        );
        let img = render_clean(&s, &path, &what);
        let got = img.grey();
        let m = mean(&got);
        let se = standard_error(&got, &expected);
        eprintln!(
            "{what}: mean {m:.5} vs {want:.5} ({:+.2} %), σ {se:.2e}",
            100.0 * (m / want - 1.0)
        );
        assert!(4.0 * se <= 0.02 * want, "{what}: σ {se}");
        assert!((m / want - 1.0).abs() <= 0.02, "{what}: {m} vs {want}");
    }
}

// --- 4. Numerics at the extremes -----------------------------------------------------

/// The disk-light scene (`radiance_emitter`, so the radiance does not depend on the
/// scale) at unit size, with its light 10⁻³ and 10⁴ units across, and translated 10⁶
/// from the origin. Rendered with the same sampling seed, each must give the unit image:
/// means within 1 %, and a per-pixel RMSE against it no larger than 1.2 × the RMSE of
/// two unit renders with different seeds (the noise level; the same seed could only make
/// it smaller).
#[test]
fn tiny_huge_and_far_scenes_render_the_same_image() {
    let (h, res, spp) = (1.0, 24u32, 64u32);
    let unit = |world: DMat4, frame: f64, what: &str| {
        let path = out_path("scaled");
        let s = disk_scene(
            world,
            h,
            1.0,
            1.0,
            0.5,
            false,
            res,
            spp,
            &format!("\"frame\" \"double\" 1 {frame}"),
            &path,
        );
        render_clean(&s, &path, what)
    };
    let base = unit(DMat4::IDENTITY, 0.0, "unit disk scene");
    let other = unit(DMat4::IDENTITY, 5.0, "unit disk scene, other seed");
    let noise = rmse(&base, &other);
    // The comparison can tell scenes apart: the 5·10³-scaled scene seen by the unit
    // camera (0.9 above the floor, so only the floor right under the light's centre,
    // lit alike by the scale-invariant sin²θ) differs from the unit image by more than 3
    // times the noise (measured: 4.1).
    {
        let path = out_path("scaled_mismatch");
        let mut s = disk_scene(
            DMat4::IDENTITY,
            5e3 * h,
            5e3,
            1.0,
            0.5,
            false,
            res,
            spp,
            "",
            &path,
        );
        // The camera stays where the unit scene has it.
        s.0 = s.0.replace(
            &numbers(translate(0.0, 0.0, 0.9 * 5e3 * h).to_cols_array()),
            &numbers(translate(0.0, 0.0, 0.9 * h).to_cols_array()),
        );
        let img = render_clean(&s, &path, "scaled scene, unit camera");
        let e = rmse(&img, &base);
        eprintln!("scaled scene, unit camera: RMSE {e:.5} (noise {noise:.5})");
        assert!(
            e > 3.0 * noise,
            "a different view must differ: {e} vs {noise}"
        );
    }
    for (world, what) in [
        (DMat4::from_scale(DVec3::splat(5e-4)), "light 1e-3 across"),
        (DMat4::from_scale(DVec3::splat(5e3)), "light 1e4 across"),
        (translate(1e6, -1e6, 1e6), "translated 1e6"),
        (
            translate(-1e6, 0.0, 0.0) * DMat4::from_scale(DVec3::splat(5e3)),
            "1e4 across, translated 1e6",
        ),
    ] {
        let img = unit(world, 0.0, what);
        let (m, mb) = (img.mean(), base.mean());
        let e = rmse(&img, &base);
        eprintln!(
            "{what}: mean {m:.5} vs {mb:.5} ({:+.3} %), RMSE {e:.5} (noise {noise:.5})",
            100.0 * (m / mb - 1.0)
        );
        assert!((m / mb - 1.0).abs() <= 0.01, "{what}: mean {m} vs {mb}");
        assert!(e <= 1.2 * noise, "{what}: RMSE {e} vs noise {noise}");
    }
}

/// Grazing views: a camera 1 unit above an infinite-looking floor (2000 units wide) looks
/// at it 88.5° to 89.5° from its normal, under a uniform dome of radiance 1. Whatever the
/// material, the floor sees only the upper hemisphere of radiance 1 (and glass also the
/// lower one through itself): Lambert gives its albedo exactly; a white mirror (F = 1)
/// gives 1; rough metal, smooth and rough glass give at most 1. Tolerance 1 + max(4σ,
/// 0.5 %), 16² × 64 paths, no non-finite sample.
#[test]
fn grazing_views_of_all_roughnesses_stay_finite_and_bounded() {
    let cases: [(&str, &str, Option<f64>); 6] = [
        ("lambert", "\"Kd\" \"float\" 1 0.7", Some(0.7)),
        (
            "metal",
            "\"Cs\" \"color\" 1 [ 1 1 1 ] \"roughness\" \"float\" 1 0",
            Some(1.0),
        ),
        (
            "metal",
            "\"Cs\" \"color\" 1 [ 1 1 1 ] \"roughness\" \"float\" 1 1",
            None,
        ),
        ("glass", "\"roughness\" \"float\" 1 0", None),
        ("glass", "\"roughness\" \"float\" 1 1", None),
        (
            "plastic",
            "\"Kd\" \"float\" 1 1 \"roughness\" \"float\" 1 0",
            None,
        ),
    ];
    let camera = translate(0.0, 0.0, 1.0) * DMat4::from_rotation_x(89f64.to_radians());
    for (file, params, exact) in cases {
        let what = format!("grazing {file} {params}");
        let path = out_path("grazing");
        let mut s = Scene::default();
        s.depths(8, 8, 8)
            .mesh(
                "floor",
                ".root",
                &Mesh::rect([-1000.0, -1000.0], [1000.0, 1000.0], 0.0),
            )
            .material("floor", "m", file, params)
            .environment("env", ".root", 360.0, 1.0, "")
            .camera(camera, 1.0, 16, 64, &path);
        let img = render_clean(&s, &path, &what);
        let m = img.mean();
        let se = flat_error(&img);
        eprintln!("{what}: mean {m:.5}, σ {se:.2e}");
        let tol = (4.0 * se).max(0.005);
        assert!(m <= 1.0 + tol, "{what}: energy gain {m}");
        if let Some(e) = exact {
            assert!((m - e).abs() <= tol.max(0.005 * e), "{what}: {m} vs {e}");
        }
    }
}

// --- 5. Visibility -------------------------------------------------------------------

/// A sphere hidden from camera rays (`visibility.camera 0`) above a Lambertian floor lit
/// by a directional light from straight above: the camera, looking down from above the
/// sphere, sees through it to the floor, and the floor under it is in its shadow (black:
/// the only light is blocked, and what the floor's bounce finds is the sphere's unlit
/// underside). With the sphere visible the same pixels show its lit top instead.
#[test]
fn camera_invisible_object_still_casts_a_shadow() {
    let render_it = |attrs: &str, what: &str| {
        let path = out_path("shadow");
        let mut s = Scene::default();
        // Direct light only (diffuse depth 0): the lit floor is exactly ρE/π.
        s.depths(0, 1, 1)
            .mesh(
                "floor",
                ".root",
                &Mesh::rect([-50.0, -50.0], [50.0, 50.0], 0.0),
            )
            .material("floor", "floor_m", "lambert", "\"Kd\" \"float\" 1 0.5")
            .transform("obj", ".root", translate(0.0, 0.0, 1.5))
            .mesh("ball", "obj", &Mesh::uv_sphere(1.0, 48, 24))
            .material_with("ball", "ball_m", "lambert", "\"Kd\" \"float\" 1 0.5", attrs)
            .environment("sun", ".root", 0.0, PI, "")
            .camera(translate(0.0, 0.0, 6.0), 60.0, 16, 16, &path);
        render_clean(&s, &path, what)
    };
    let hidden = render_it("\"visibility.camera\" \"int\" 1 0", "hidden ball");
    let shown = render_it("", "visible ball");
    // Camera at height 6, 60° view: the floor's half-extent is 6·tan 30° = 3.46, 0.43 per
    // pixel; the ball's shadow (radius 1) holds the central pixels 7 and 8 (|x|, |y| < 0.43).
    let centre = |img: &Image| img.mean_where(|x, y| (7..9).contains(&x) && (7..9).contains(&y));
    let corner = |img: &Image| img.mean_where(|x, y| x < 2 && y < 2);
    let lit = 0.5; // ρ·E/π with E = π, from straight above.
    eprintln!(
        "hidden ball: centre {:.4}, corner {:.4}; visible ball: centre {:.4}",
        centre(&hidden),
        corner(&hidden),
        centre(&shown)
    );
    assert!((corner(&hidden) - lit).abs() < 1e-3 * lit, "lit floor");
    assert!((corner(&shown) - lit).abs() < 1e-3 * lit, "lit floor");
    assert!(centre(&hidden) < 1e-6, "the shadow under the hidden ball");
    // The visible ball's top (normal within 45° of the light): at least ρ·cos 45° ≈ 0.35.
    assert!(centre(&shown) > 0.3, "the visible ball's lit top");
}

/// The hidden sphere between the camera and a white mirror (metal, roughness 0, F = 1)
/// still appears in the mirror: camera rays pass through it, reflection rays see it.
/// The dome (radiance 1) is hidden from the camera too, so the mirror alone is seen; it
/// shows the dome (1) around the sphere and the sphere (its back lit by the dome, at most
/// 0.5) in the middle; without the sphere the middle is 1 too.
#[test]
fn camera_invisible_object_shows_in_a_mirror() {
    let render_it = |ball: Option<&str>, what: &str| {
        let path = out_path("mirror");
        let mut s = Scene::default();
        s.depths(1, 2, 2)
            .mesh(
                "mirror",
                ".root",
                &Mesh::rect([-20.0, -20.0], [20.0, 20.0], -6.0),
            )
            .material(
                "mirror",
                "mirror_m",
                "metal",
                "\"Cs\" \"color\" 1 [ 1 1 1 ] \"roughness\" \"float\" 1 0",
            )
            .environment(
                "env",
                ".root",
                360.0,
                1.0,
                "\"visibility.camera\" \"int\" 1 0",
            );
        if let Some(attrs) = ball {
            s.transform("obj", ".root", translate(0.0, 0.0, -3.0))
                .mesh("ball", "obj", &Mesh::uv_sphere(1.0, 48, 24))
                .material_with("ball", "ball_m", "lambert", "\"Kd\" \"float\" 1 0.5", attrs);
        }
        s.camera(DMat4::IDENTITY, 60.0, 16, 32, &path);
        render_clean(&s, &path, what)
    };
    let hidden = render_it(
        Some("\"visibility.camera\" \"int\" 1 0"),
        "hidden ball, mirror",
    );
    let none = render_it(None, "no ball, mirror");
    let centre = |img: &Image| img.mean_where(|x, y| (7..9).contains(&x) && (7..9).contains(&y));
    let corner = |img: &Image| img.mean_where(|x, y| x < 2 && y < 2);
    eprintln!(
        "mirror: hidden ball centre {:.4}, corner {:.4}; no ball centre {:.4}",
        centre(&hidden),
        corner(&hidden),
        centre(&none)
    );
    assert!(
        (centre(&none) - 1.0).abs() < 0.01,
        "the mirror shows the dome"
    );
    assert!(
        (corner(&hidden) - 1.0).abs() < 0.01,
        "the mirror shows the dome"
    );
    assert!(centre(&hidden) < 0.6, "the hidden ball shows in the mirror");
    assert!(centre(&hidden) > 0.05, "the ball's reflection is lit");
}
