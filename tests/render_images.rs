//! Image acceptance tests of the renderer: scenes in as ASCII NSI, applied to an engine and
//! rendered with `nodal_render::frame::Renderer` into EXR files, which are read back with
//! the `exr` crate and checked against analytic expectations. Every tolerance is stated
//! where it is asserted.
//!
//! The camera model the expectations use is written out here, independently of the
//! renderer: perspective rays go through (sx·tan(fov/2), sy·tan(fov/2), −1) in camera
//! space for screen point (sx, sy); the default screen window is [−f, −1]..[f, 1] with
//! f = xres/yres × pixelaspectratio; raster (0, 0) is the top-left corner, y down;
//! cameras look down −Z; NSI matrices are row-major with the translation in 12–14, which
//! is glam's column-major layout of the column-vector matrix.

use exr::prelude::{FlatSamples, read_all_flat_layers_from_file};
use glam::{DMat4, DVec2, DVec3};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

mod mesh_support;
mod session_support;

use mesh_support::Mesh;
use nodal_nsi::Level;
use session_support::Session;

// --- Running scenes ------------------------------------------------------------------

/// Renders a scene once, requiring that nothing was worth a warning.
fn render(nsi: &str) {
    let mut s = Session::new();
    s.apply(nsi);
    let frame = s.frame();
    let problems = s.problems();
    assert!(problems.is_empty(), "{problems:#?}");
    assert!(frame.views_rendered > 0, "{frame:?}");
}

/// A fresh output path under the test target's scratch directory: an older file of the
/// same name is removed so that it cannot pass for this run's.
fn out_path(name: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("render_images");
    std::fs::create_dir_all(&dir).expect("scratch directory");
    let path = dir.join(name);
    let _ = std::fs::remove_file(&path);
    path
}

// --- Reading EXR files back ----------------------------------------------------------

struct Channel {
    /// Stored as f16 (else f32).
    half: bool,
    values: Vec<f32>,
}

/// The one part of an EXR file as the tests look at it.
struct Image {
    display_size: [usize; 2],
    display_origin: [i32; 2],
    /// The data window's top-left pixel and size.
    origin: [i32; 2],
    size: [usize; 2],
    pixel_aspect: f32,
    /// Channel names in file order.
    names: Vec<String>,
    channels: BTreeMap<String, Channel>,
}

impl Image {
    fn read(path: &Path) -> Image {
        let image = read_all_flat_layers_from_file(path)
            .unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        assert_eq!(image.layer_data.len(), 1, "one part holds every layer");
        let part = &image.layer_data[0];
        let mut names = Vec::new();
        let mut channels = BTreeMap::new();
        for c in &part.channel_data.list {
            let name = c.name.to_string();
            let (half, values) = match &c.sample_data {
                FlatSamples::F16(v) => (true, v.iter().map(|h| h.to_f32()).collect()),
                FlatSamples::F32(v) => (false, v.clone()),
                FlatSamples::U32(_) => panic!("{name}: u32 samples"),
            };
            names.push(name.clone());
            channels.insert(name, Channel { half, values });
        }
        let dw = image.attributes.display_window;
        Image {
            display_size: [dw.size.x(), dw.size.y()],
            display_origin: [dw.position.x(), dw.position.y()],
            origin: [
                part.attributes.layer_position.x(),
                part.attributes.layer_position.y(),
            ],
            size: [part.size.x(), part.size.y()],
            pixel_aspect: image.attributes.pixel_aspect,
            names,
            channels,
        }
    }

    fn channel(&self, name: &str) -> &Channel {
        self.channels
            .get(name)
            .unwrap_or_else(|| panic!("no channel {name:?} in {:?}", self.names))
    }

    /// Channel `name` at absolute pixel (x, y).
    fn at(&self, name: &str, x: i32, y: i32) -> f32 {
        let i = (x - self.origin[0]) as usize;
        let j = (y - self.origin[1]) as usize;
        assert!(i < self.size[0] && j < self.size[1], "({x}, {y}) outside");
        self.channel(name).values[j * self.size[0] + i]
    }

    /// Every pixel of the data window, row by row, in absolute coordinates.
    fn pixels(&self) -> impl Iterator<Item = (i32, i32)> + use<> {
        let ([x0, y0], [w, h]) = (self.origin, self.size);
        (0..h as i32).flat_map(move |j| (0..w as i32).map(move |i| (x0 + i, y0 + j)))
    }
}

// --- Writing scenes ------------------------------------------------------------------

fn numbers(v: impl IntoIterator<Item = f64>) -> String {
    v.into_iter()
        .map(|x| x.to_string())
        .collect::<Vec<_>>()
        .join(" ")
}

fn quoted(s: &str) -> String {
    format!("\"{}\"", s.replace('\\', "\\\\").replace('"', "\\\""))
}

/// An ASCII NSI stream under construction.
#[derive(Default)]
struct Scene(String);

impl Scene {
    fn raw(&mut self, s: &str) -> &mut Scene {
        self.0.push_str(s);
        self.0.push('\n');
        self
    }

    fn global(&mut self, attrs: &str) -> &mut Scene {
        self.raw(&format!("SetAttribute \".global\" {attrs}"))
    }

    fn connect(&mut self, from: &str, to: &str, attr: &str) -> &mut Scene {
        self.raw(&format!(
            "Connect {} \"\" {} {}",
            quoted(from),
            quoted(to),
            quoted(attr)
        ))
    }

    fn transform(&mut self, handle: &str, parent: &str, m: DMat4) -> &mut Scene {
        self.raw(&format!(
            "Create {h} \"transform\"\nSetAttribute {h} \"transformationmatrix\" \
             \"doublematrix\" 1 [ {} ]",
            numbers(m.to_cols_array()),
            h = quoted(handle)
        ))
        .connect(handle, parent, "objects")
    }

    /// A polygon mesh; `attrs` are extra attributes (primvars).
    fn mesh(&mut self, handle: &str, parent: &str, m: &Mesh, attrs: &str) -> &mut Scene {
        let nv = numbers(m.nvertices.iter().map(|&n| f64::from(n)));
        let p = numbers(m.points.iter().flat_map(|p| p.to_array()));
        let idx = numbers(m.indices.iter().map(|&i| f64::from(i)));
        self.raw(&format!(
            "Create {h} \"mesh\"\nSetAttribute {h} \"nvertices\" \"int\" {} [ {nv} ] \
             \"P\" \"point\" {} [ {p} ] \"P.indices\" \"int\" {} [ {idx} ] {attrs}",
            m.nvertices.len(),
            m.points.len(),
            m.indices.len(),
            h = quoted(handle)
        ))
        .connect(handle, parent, "objects")
    }

    /// A camera node of type `ty` under `parent`, with its attributes.
    fn camera(&mut self, handle: &str, ty: &str, parent: &str, attrs: &str) -> &mut Scene {
        let h = quoted(handle);
        self.raw(&format!(
            "Create {h} {}\nSetAttribute {h} {attrs}",
            quoted(ty)
        ));
        if !parent.is_empty() {
            self.connect(handle, parent, "objects");
        }
        self
    }

    fn screen(
        &mut self,
        handle: &str,
        camera: &str,
        [x, y]: [u32; 2],
        oversampling: u32,
        attrs: &str,
    ) -> &mut Scene {
        self.raw(&format!(
            "Create {h} \"screen\"\nSetAttribute {h} \"resolution\" \"int[2]\" 1 [ {x} {y} ] \
             \"oversampling\" \"int\" 1 {oversampling} {attrs}",
            h = quoted(handle)
        ))
        .connect(handle, camera, "screens")
    }

    /// A built-in output layer on `screen`: `variable` as `layertype` in `format`,
    /// filtered by `filter`, named as its handle; `attrs` adds or overrides (layername,
    /// sortkey, …).
    #[allow(clippy::too_many_arguments)]
    fn layer(
        &mut self,
        handle: &str,
        screen: &str,
        variable: &str,
        layertype: &str,
        format: &str,
        filter: &str,
        attrs: &str,
    ) -> &mut Scene {
        self.raw(&format!(
            "Create {h} \"outputlayer\"\nSetAttribute {h} \"variablename\" \"string\" 1 {} \
             \"variablesource\" \"string\" 1 \"builtin\" \"layertype\" \"string\" 1 {} \
             \"scalarformat\" \"string\" 1 {} \"filter\" \"string\" 1 {} \
             \"layername\" \"string\" 1 {h} {attrs}",
            quoted(variable),
            quoted(layertype),
            quoted(format),
            quoted(filter),
            h = quoted(handle)
        ));
        if !screen.is_empty() {
            self.connect(handle, screen, "outputlayers");
        }
        self
    }

    /// An `exr` driver writing `path`, fed by `layers`.
    fn exr(&mut self, handle: &str, path: &Path, layers: &[&str]) -> &mut Scene {
        self.raw(&format!(
            "Create {h} \"outputdriver\"\nSetAttribute {h} \"drivername\" \"string\" 1 \"exr\" \
             \"imagefilename\" \"string\" 1 {}",
            quoted(&path.display().to_string()),
            h = quoted(handle)
        ));
        for l in layers {
            self.connect(handle, l, "outputdrivers");
        }
        self
    }

    fn text(&self) -> &str {
        &self.0
    }
}

/// The perspective camera model of the module docs, for a camera at the origin with
/// square pixels: where world points land in raster space.
struct Lens {
    resolution: [u32; 2],
    tan_half_fov: f64,
}

impl Lens {
    fn raster(&self, p: DVec3) -> DVec2 {
        let [x, y] = self.resolution.map(f64::from);
        let f = x / y;
        let s = DVec2::new(p.x, p.y) / (-p.z * self.tan_half_fov);
        DVec2::new((s.x + f) / (2.0 * f) * x, (1.0 - s.y) / 2.0 * y)
    }
}

/// A pixel rectangle [x0, x1) × [y0, y1) in raster units (not necessarily whole pixels).
#[derive(Clone, Copy, Debug)]
struct Area {
    min: DVec2,
    max: DVec2,
}

impl Area {
    fn around(points: impl IntoIterator<Item = DVec2>) -> Area {
        let mut a = Area {
            min: DVec2::INFINITY,
            max: DVec2::NEG_INFINITY,
        };
        for p in points {
            a.min = a.min.min(p);
            a.max = a.max.max(p);
        }
        a
    }

    /// Whole-pixel area from column x0 to x1 (exclusive) and row y0 to y1.
    fn pixels(x0: i32, y0: i32, x1: i32, y1: i32) -> Area {
        Area {
            min: DVec2::new(x0 as f64, y0 as f64),
            max: DVec2::new(x1 as f64, y1 as f64),
        }
    }

    fn holds_pixel(&self, x: i32, y: i32) -> bool {
        let (x, y) = (x as f64, y as f64);
        x >= self.min.x && x + 1.0 <= self.max.x && y >= self.min.y && y + 1.0 <= self.max.y
    }

    fn misses_pixel(&self, x: i32, y: i32) -> bool {
        let (x, y) = (x as f64, y as f64);
        x + 1.0 <= self.min.x || x >= self.max.x || y + 1.0 <= self.min.y || y >= self.max.y
    }
}

/// Checks that `channel` is exactly 1 on the pixels inside `areas`, exactly 0 on those
/// touching none, and in [0, 1] on the rest (partly covered). Coverage is exact because
/// camera samples lie strictly inside their pixel and the box filter does not reach
/// past it.
fn assert_coverage(image: &Image, channel: &str, areas: &[Area], what: &str) {
    for (x, y) in image.pixels() {
        let a = image.at(channel, x, y);
        if areas.iter().any(|r| r.holds_pixel(x, y)) {
            assert_eq!(a, 1.0, "{what}: {channel} at ({x}, {y}) is covered");
        } else if areas.iter().all(|r| r.misses_pixel(x, y)) {
            assert_eq!(a, 0.0, "{what}: {channel} at ({x}, {y}) is empty");
        } else {
            assert!(
                (0.0..=1.0).contains(&a),
                "{what}: {channel} at ({x}, {y}) = {a}"
            );
        }
    }
}

const ID: DMat4 = DMat4::IDENTITY;

fn fov(deg: f64) -> String {
    format!("\"fov\" \"float\" 1 {deg}")
}

// --- 1. z ----------------------------------------------------------------------------

/// `z` is the camera-space depth (along −Z), not the ray length: a plane facing the
/// camera at distance d reads d in every pixel, at the corners too (where the rays are
/// 1.5 times longer here), with `zmin` and `box` alike, for a camera at the origin and
/// one turned and moved (the plane is then written in world coordinates).
#[test]
fn z_is_the_camera_space_depth_of_a_facing_plane() {
    let turned = DMat4::from_translation(DVec3::new(3.0, -1.0, 2.0))
        * DMat4::from_rotation_y(100f64.to_radians())
        * DMat4::from_rotation_x(-20f64.to_radians());
    let cases = [
        (ID, 0.25),
        (ID, 2.0),
        (ID, 37.5),
        (ID, 1000.0),
        (turned, 3.0),
        (turned, 250.0),
    ];
    let (res, t) = ([24, 16], 30f64.to_radians().tan());
    for (i, (cam, d)) in cases.into_iter().enumerate() {
        // Twice the half-extent the frame sees at depth d (f = 1.5).
        let (hx, hy) = (2.0 * 1.5 * t * d, 2.0 * t * d);
        let plane = Mesh::rect([-hx, -hy], [hx, hy], -d).transformed(cam);
        let path = out_path(&format!("z_{i}.exr"));
        let mut s = Scene::default();
        s.mesh("plane", ".root", &plane, "")
            .transform("cam_xform", ".root", cam)
            .camera("cam", "perspectivecamera", "cam_xform", &fov(60.0))
            .screen("screen", "cam", res, 4, "")
            .layer("zmin", "screen", "z", "scalar", "float", "zmin", "")
            .layer("zbox", "screen", "z", "scalar", "float", "box", "")
            .layer("Nc", "screen", "N.camera", "vector", "float", "box", "")
            .layer("Pc", "screen", "P.camera", "vector", "float", "box", "")
            .exr("out", &path, &["zmin", "zbox", "Nc", "Pc"]);
        render(s.text());
        let image = Image::read(&path);
        // The book's N.camera (and P.camera): the plane faces the camera along +Z of
        // camera space, at camera-space z = −d, however the camera is turned.
        for (x, y) in image.pixels() {
            let n = ["Nc.X", "Nc.Y", "Nc.Z"].map(|c| image.at(c, x, y) as f64);
            assert!(
                n[0].abs() < 1e-5 && n[1].abs() < 1e-5 && (n[2] - 1.0).abs() < 1e-5,
                "case {i}: N.camera at ({x}, {y}) is {n:?}"
            );
            let pz = image.at("Pc.Z", x, y) as f64;
            assert!((pz + d).abs() <= 1e-5 * d, "case {i}: P.camera z {pz}");
        }
        for name in ["zmin.Y", "zbox.Y"] {
            assert!(!image.channel(name).half);
            for (x, y) in image.pixels() {
                let z = image.at(name, x, y) as f64;
                // Relative 1e-6: f32 vertices and an f32 output, nothing else.
                assert!(
                    (z - d).abs() <= 1e-6 * d,
                    "case {i}: {name} at ({x}, {y}) is {z}, depth {d}"
                );
            }
        }
    }
}

// --- 2. Framing ----------------------------------------------------------------------

/// A quad spanning the screen window exactly (fov 90, so at depth d the window is
/// [−f·d, f·d] × [−d, d]) fills every pixel: alpha exactly 1 everywhere (every sample
/// hits), for square and wide and tall frames and non-square pixels. A quad smaller by
/// b pixels on each side leaves exactly that border at 0 and the rest at 1.
#[test]
fn a_quad_spanning_the_screen_window_fills_the_image() {
    let d = 2.0;
    let frames: [([u32; 2], f64); 6] = [
        ([16, 16], 1.0),
        ([48, 32], 1.0),
        ([20, 40], 1.0),
        ([40, 20], 0.5),
        ([12, 24], 2.0),
        ([30, 20], 1.5),
    ];
    for (i, (res, par)) in frames.into_iter().enumerate() {
        let f = res[0] as f64 / res[1] as f64 * par;
        for border in [0, 1, 2] {
            let bx = f * d * 2.0 * border as f64 / res[0] as f64;
            let by = d * 2.0 * border as f64 / res[1] as f64;
            let quad = Mesh::rect([-f * d + bx, -d + by], [f * d - bx, d - by], -d);
            let path = out_path(&format!("fill_{i}_{border}.exr"));
            let mut s = Scene::default();
            s.mesh("quad", ".root", &quad, "")
                .camera("cam", "perspectivecamera", ".root", &fov(90.0))
                .screen(
                    "screen",
                    "cam",
                    res,
                    4,
                    &format!("\"pixelaspectratio\" \"float\" 1 {par}"),
                )
                .layer("alpha", "screen", "alpha", "scalar", "float", "box", "")
                .exr("out", &path, &["alpha"]);
            render(s.text());
            let image = Image::read(&path);
            assert_eq!(image.size, [res[0] as usize, res[1] as usize]);
            assert_eq!(image.pixel_aspect, par as f32);
            let [w, h] = [res[0] as i32, res[1] as i32];
            let inside = Area::pixels(border, border, w - border, h - border);
            // Exact: the border is whole pixels (see `assert_coverage`).
            assert_coverage(
                &image,
                "alpha.Y",
                &[inside],
                &format!("{res:?} par {par} border {border}"),
            );
            for (x, y) in image.pixels() {
                let a = image.at("alpha.Y", x, y);
                assert!(a == 0.0 || a == 1.0, "({x}, {y}) = {a}");
            }
        }
    }
}

// --- 3. Coverage of a sphere ---------------------------------------------------------

/// A sphere of radius r at distance D on the view axis projects to a disk of radius
/// tan(asin(r/D)) = r/√(D² − r²) on the z = −1 plane. Summed alpha (box filter) is the
/// covered area in pixels. The mesh is a UV sphere with its vertices on the sphere: as
/// a convex polyhedron it lies between its inscribed ball (radius `inradius`, from the
/// face planes) and the sphere, so its true image area lies between the two disks'
/// (here 0.25% apart). The test asks for the measured area within 1% of the sphere's
/// disk, and within the polyhedron's bounds widened by 0.5% for the pixel sampling
/// (16 samples per pixel on a perimeter of some 100 pixels: about 0.1% expected).
#[test]
fn a_sphere_covers_its_projected_disk() {
    // (radius, distance, fov, resolution)
    let cases = [(1.0, 4.0, 40.0, [64, 64]), (0.5, 1.25, 90.0, [96, 64])];
    for (i, (r, dist, fov_deg, res)) in cases.into_iter().enumerate() {
        let sphere = Mesh::uv_sphere(r, 96, 48);
        let r_in = sphere.inradius();
        assert!(r_in > 0.998 * r && r_in < r, "{r_in}");
        let path = out_path(&format!("sphere_{i}.exr"));
        let mut s = Scene::default();
        s.transform(
            "at",
            ".root",
            DMat4::from_translation(DVec3::new(0.0, 0.0, -dist)),
        )
        .mesh("sphere", "at", &sphere, "")
        .camera("cam", "perspectivecamera", ".root", &fov(fov_deg))
        .screen("screen", "cam", res, 16, "")
        .layer("alpha", "screen", "alpha", "scalar", "float", "box", "")
        .exr("out", &path, &["alpha"]);
        render(s.text());
        let image = Image::read(&path);
        let measured: f64 = image
            .channel("alpha.Y")
            .values
            .iter()
            .map(|&a| a as f64)
            .sum();
        // Pixel side on the z = −1 plane (square pixels).
        let side = 2.0 * (fov_deg.to_radians() / 2.0).tan() / res[1] as f64;
        let disk = |radius: f64| {
            let rho = radius / (dist * dist - radius * radius).sqrt();
            std::f64::consts::PI * rho * rho / (side * side)
        };
        let (outer, inner) = (disk(r), disk(r_in));
        assert!(
            (measured / outer - 1.0).abs() <= 0.01,
            "case {i}: {measured} pixels covered, the disk has {outer}"
        );
        assert!(
            measured >= inner * 0.995 && measured <= outer * 1.005,
            "case {i}: {measured} pixels covered, the mesh's image has {inner}..{outer}"
        );
    }
}

// --- 4. Instances --------------------------------------------------------------------

/// One unit quad under three transforms (one of them nested, one scaled) appears three
/// times: each copy's pixels, found by projecting its corners with the camera model,
/// are exactly covered, the pixels between the copies exactly empty. The copies share
/// `id.object` and have distinct `id.instance`.
#[test]
fn a_mesh_under_three_transforms_appears_three_times_where_projected() {
    let res = [64, 48];
    let fov_deg = 50.0;
    // The third copy is nested: an inner move under an outer one.
    let outer = DMat4::from_translation(DVec3::new(0.2, -0.5, 0.0));
    let inner = DMat4::from_translation(DVec3::new(1.8, 1.0, -10.0));
    let placements = [
        DMat4::from_translation(DVec3::new(-2.0, 0.5, -8.0)),
        DMat4::from_translation(DVec3::new(0.0, -1.0, -6.0)) * DMat4::from_scale(DVec3::splat(0.5)),
        outer * inner,
    ];
    let quad = Mesh::rect([-0.5, -0.5], [0.5, 0.5], 0.0);
    let path = out_path("instances.exr");
    let mut s = Scene::default();
    s.transform("t0", ".root", placements[0])
        .transform("t1", ".root", placements[1])
        .transform("outer", ".root", outer)
        .transform("t2", "outer", inner)
        .mesh("quad", "t0", &quad, "")
        .connect("quad", "t1", "objects")
        .connect("quad", "t2", "objects")
        .camera("cam", "perspectivecamera", ".root", &fov(fov_deg))
        .screen("screen", "cam", res, 4, "")
        .layer("alpha", "screen", "alpha", "scalar", "float", "box", "")
        .layer(
            "inst",
            "screen",
            "id.instance",
            "scalar",
            "float",
            "box",
            "",
        )
        .layer("obj", "screen", "id.object", "scalar", "float", "box", "")
        .exr("out", &path, &["alpha", "inst", "obj"]);
    render(s.text());
    let image = Image::read(&path);
    let lens = Lens {
        resolution: res,
        tan_half_fov: (fov_deg / 2.0f64).to_radians().tan(),
    };
    let areas: Vec<Area> = placements
        .iter()
        .map(|m| {
            Area::around(
                quad.points
                    .iter()
                    .map(|&p| lens.raster(m.transform_point3(p))),
            )
        })
        .collect();
    assert_coverage(&image, "alpha.Y", &areas, "three copies");
    let mut ids = Vec::new();
    for (a, m) in areas.iter().zip(&placements) {
        let covered = image.pixels().filter(|&(x, y)| a.holds_pixel(x, y)).count();
        assert!(covered >= 9, "{a:?} covers {covered} whole pixels");
        let c = lens.raster(m.transform_point3(DVec3::ZERO));
        let (x, y) = (c.x.floor() as i32, c.y.floor() as i32);
        assert_eq!(image.at("alpha.Y", x, y), 1.0, "centre ({x}, {y})");
        ids.push((image.at("inst.Y", x, y), image.at("obj.Y", x, y)));
    }
    assert!(ids.iter().all(|&(_, o)| o == ids[0].1), "{ids:?}");
    assert!(
        ids[0].0 != ids[1].0 && ids[1].0 != ids[2].0 && ids[0].0 != ids[2].0,
        "{ids:?}"
    );
}

// --- 5. Orthographic framing ---------------------------------------------------------

/// An orthographic camera maps one screen-window unit to one camera-space unit: with
/// 8 pixels per unit, the edges of a quad land on exactly the predicted pixel columns
/// and rows (alpha 1 on one side, 0 on the other, no partial pixels), for a centred and
/// an off-centre `screenwindow`, with the camera moved off the origin. `z` is the
/// camera-space depth there too.
#[test]
fn orthographic_screenwindow_maps_world_units_to_pixels() {
    let cam_at = DVec3::new(10.0, -3.0, 7.0);
    // (resolution, screenwindow l b r t, quad in camera x0 y0 x1 y1, expected pixels)
    let cases = [
        (
            [64, 32],
            [-4.0, -2.0, 4.0, 2.0],
            [-1.5, -1.0, 2.25, 1.25],
            [20, 6, 50, 24],
        ),
        (
            [32, 16],
            [1.0, -1.0, 5.0, 1.0],
            [2.0, -0.5, 3.5, 0.75],
            [8, 2, 20, 12],
        ),
    ];
    for (i, (res, [l, b, r, t], [qx0, qy0, qx1, qy1], [px0, py0, px1, py1])) in
        cases.into_iter().enumerate()
    {
        let depth = 5.0;
        let quad =
            Mesh::rect([qx0, qy0], [qx1, qy1], -depth).transformed(DMat4::from_translation(cam_at));
        let path = out_path(&format!("ortho_{i}.exr"));
        let mut s = Scene::default();
        s.mesh("quad", ".root", &quad, "")
            .transform("cam_xform", ".root", DMat4::from_translation(cam_at))
            .camera(
                "cam",
                "orthographiccamera",
                "cam_xform",
                "\"clippingrange\" \"double\" 2 [ 1 100 ]",
            )
            .screen(
                "screen",
                "cam",
                res,
                4,
                &format!("\"screenwindow\" \"double[2]\" 2 [ {l} {b} {r} {t} ]"),
            )
            .layer("alpha", "screen", "alpha", "scalar", "float", "box", "")
            .layer("z", "screen", "z", "scalar", "float", "zmax", "")
            .exr("out", &path, &["alpha", "z"]);
        render(s.text());
        let image = Image::read(&path);
        let expected = Area::pixels(px0, py0, px1, py1);
        for (x, y) in image.pixels() {
            let (a, z) = (image.at("alpha.Y", x, y), image.at("z.Y", x, y));
            // Exact: the edges are on pixel boundaries.
            if expected.holds_pixel(x, y) {
                assert_eq!((a, z), (1.0, depth as f32), "case {i} ({x}, {y})");
            } else {
                assert_eq!((a, z), (0.0, 0.0), "case {i} ({x}, {y})");
            }
        }
    }
}

// --- Shared scene for 6, 9 and 10 ----------------------------------------------------

/// A camera 6 units back and 1 up, tilted 10° down, looking at a unit sphere on a floor
/// before a turned wall. Geometry hangs under transform `world` (matrix `world`), the
/// camera under `cam_xform` (matrix `camera`); `screen` gets `screen_attrs`.
fn still_life(
    world: DMat4,
    camera: DMat4,
    res: [u32; 2],
    oversampling: u32,
    screen_attrs: &str,
) -> Scene {
    let floor = Mesh::polygons(&[vec![
        DVec3::new(-4.0, -1.0, 3.0),
        DVec3::new(4.0, -1.0, 3.0),
        DVec3::new(4.0, -1.0, -6.0),
        DVec3::new(-4.0, -1.0, -6.0),
    ]]);
    let wall = Mesh::rect([-5.0, -1.0], [5.0, 4.0], -4.0)
        .transformed(DMat4::from_rotation_y(30f64.to_radians()));
    let mut s = Scene::default();
    s.transform("world", ".root", world)
        .mesh("sphere", "world", &Mesh::uv_sphere(1.0, 32, 16), "")
        .mesh("floor", "world", &floor, "")
        .mesh("wall", "world", &wall, "")
        .transform("cam_xform", ".root", camera)
        .camera("cam", "perspectivecamera", "cam_xform", &fov(45.0))
        .screen("screen", "cam", res, oversampling, screen_attrs);
    s
}

fn still_life_camera() -> DMat4 {
    DMat4::from_translation(DVec3::new(0.0, 1.0, 6.0)) * DMat4::from_rotation_x(-10f64.to_radians())
}

// --- 6. Crop -------------------------------------------------------------------------

/// `crop` (NDC, top-left and bottom-right) selects pixels ceil(xres·left) ≤ x <
/// ceil(xres·right): the EXR's data window is that rectangle, its display window the
/// full resolution, and every value in it equals the uncropped render's bit for bit
/// (tolerance 0: a pixel's samples depend on the pixel alone, and the wide filters'
/// aprons are sampled outside the crop as well).
#[test]
fn crop_gives_the_cropped_data_window_and_the_uncropped_values() {
    let res = [40, 30];
    let layers = |s: &mut Scene, path: &Path| {
        s.layer("alpha", "screen", "alpha", "scalar", "float", "box", "")
            .layer(
                "P",
                "screen",
                "P.world",
                "vector",
                "float",
                "blackman-harris",
                "",
            )
            .layer(
                "N",
                "screen",
                "N.world",
                "vector",
                "half",
                "gaussian",
                "\"filterwidth\" \"double\" 1 2.5",
            )
            .layer("z", "screen", "z", "scalar", "float", "zmin", "")
            .exr("out", path, &["alpha", "P", "N", "z"]);
    };
    let full_path = out_path("crop_full.exr");
    let mut s = still_life(ID, still_life_camera(), res, 4, "");
    layers(&mut s, &full_path);
    render(s.text());
    let full = Image::read(&full_path);
    assert_eq!((full.origin, full.size), ([0, 0], [40, 30]));
    // (crop, data window x0 y0 x1 y1)
    let crops = [
        ([[0.25, 0.2], [0.75, 0.9]], [10, 6, 30, 27]),
        ([[0.0, 0.5], [0.3, 1.0]], [0, 15, 12, 30]),
        ([[0.6, 0.0], [1.0, 0.1]], [24, 0, 40, 3]),
    ];
    for (i, ([[l, t], [r, b]], [x0, y0, x1, y1])) in crops.into_iter().enumerate() {
        let path = out_path(&format!("crop_{i}.exr"));
        let mut s = still_life(
            ID,
            still_life_camera(),
            res,
            4,
            &format!("\"crop\" \"float[2]\" 2 [ {l} {t} {r} {b} ]"),
        );
        layers(&mut s, &path);
        render(s.text());
        let image = Image::read(&path);
        assert_eq!(image.display_origin, [0, 0], "crop {i}");
        assert_eq!(image.display_size, [40, 30], "crop {i}");
        assert_eq!(image.origin, [x0, y0], "crop {i}");
        assert_eq!(
            image.size,
            [(x1 - x0) as usize, (y1 - y0) as usize],
            "crop {i}"
        );
        assert_eq!(image.names, full.names);
        for name in &image.names {
            for (x, y) in image.pixels() {
                assert_eq!(
                    image.at(name, x, y).to_bits(),
                    full.at(name, x, y).to_bits(),
                    "crop {i}: {name} at ({x}, {y})"
                );
            }
        }
    }
}

// --- 7. Quantisation -----------------------------------------------------------------

/// A plane filling the view with a constant `st` = (76.3/255, 200.8/255) written as
/// uint8 (the EXR holds code/255 as f32). Without dithering every pixel is exactly
/// round(v·255)/255 (76/255 and 201/255, bit for bit). With `dithering`, every code is
/// within one LSB of v·255 (floor or ceil), both codes occur, and the mean code over the
/// 4096 pixels is v·255 within 0.03 (the hash noise is uniform: the mean's standard
/// deviation is √(0.3·0.7/4096) ≈ 0.007 codes). The unused third channel stays 0.
#[test]
fn uint8_quantisation_with_and_without_dithering() {
    let codes = [76.3f64, 200.8];
    let st = codes.map(|c| c / 255.0);
    let half = 10.0;
    let plane = Mesh::rect([-half, -half], [half, half], -1.0);
    let path = out_path("quantise.exr");
    let primvar = format!(
        "\"st\" \"float[2]\" 4 [ {} ]",
        numbers((0..4).flat_map(|_| st))
    );
    let mut s = Scene::default();
    s.mesh("plane", ".root", &plane, &primvar)
        .camera("cam", "perspectivecamera", ".root", &fov(60.0))
        .screen("screen", "cam", [64, 64], 1, "")
        .layer("plain", "screen", "st", "vector", "uint8", "box", "")
        .layer(
            "dithered",
            "screen",
            "st",
            "vector",
            "uint8",
            "box",
            "\"dithering\" \"int\" 1 1",
        )
        .exr("out", &path, &["plain", "dithered"]);
    render(s.text());
    let image = Image::read(&path);
    let n = (image.size[0] * image.size[1]) as f64;
    for (c, (channel, code)) in ["X", "Y"].into_iter().zip(codes).enumerate() {
        let exact = (code.round() / 255.0) as f32;
        for v in &image.channel(&format!("plain.{channel}")).values {
            assert_eq!(
                v.to_bits(),
                exact.to_bits(),
                "plain.{channel}: {v} for {code}/255"
            );
        }
        let dithered = &image.channel(&format!("dithered.{channel}")).values;
        let mut sum = 0.0;
        let mut seen = [false; 2];
        for &v in dithered {
            let k = (v as f64 * 255.0).round();
            assert_eq!(v.to_bits(), ((k / 255.0) as f32).to_bits(), "a uint8 code");
            assert!(
                k == code.floor() || k == code.ceil(),
                "channel {c}: code {k} for {code}"
            );
            seen[(k == code.ceil()) as usize] = true;
            sum += k;
        }
        assert_eq!(seen, [true, true], "channel {c}: dithering uses both codes");
        let mean = sum / n;
        assert!(
            (mean - code).abs() <= 0.03,
            "channel {c}: mean code {mean}, value {code}"
        );
    }
    for layer in ["plain", "dithered"] {
        assert!(
            image
                .channel(&format!("{layer}.Z"))
                .values
                .iter()
                .all(|&v| v == 0.0)
        );
    }
}

// --- 8. EXR layout -------------------------------------------------------------------

/// What the files hold: `<layer>.<channel>` names (Y; X Y Z; R G B A), f16 samples for
/// `half` and f32 for `float` and the integer formats, the data and display windows and
/// the pixel aspect ratio; several layers in one file, `sortkey` deciding which of two
/// layers of one name keeps it (the later one becomes `_2`, with one warning); a layer
/// sent to two drivers writes the same pixels to both; and a stereo pair, two cameras
/// 0.5 apart with their own screens and drivers, sees a quad 5 units away shifted by
/// exactly the predicted pixels (fov 90, 0.25 units a pixel at that depth).
#[test]
fn exr_files_hold_the_declared_layers_channels_types_and_windows() {
    let [left1, left2, right] =
        ["stereo_left.exr", "stereo_left_2.exr", "stereo_right.exr"].map(out_path);
    let mut s = Scene::default();
    s.mesh(
        "quad",
        ".root",
        &Mesh::rect([-1.0, -1.0], [1.0, 1.0], -5.0),
        "",
    );
    for (eye, x, res) in [("left", -0.25, [40u32, 40u32]), ("right", 0.25, [32, 40])] {
        s.transform(
            &format!("{eye}_xform"),
            ".root",
            DMat4::from_translation(DVec3::new(x, 0.0, 0.0)),
        )
        .camera(
            eye,
            "perspectivecamera",
            &format!("{eye}_xform"),
            &fov(90.0),
        )
        .screen(&format!("{eye}_screen"), eye, res, 4, "");
    }
    s.layer(
        "depth",
        "left_screen",
        "z",
        "scalar",
        "float",
        "zmin",
        "\"sortkey\" \"int\" 1 2",
    )
    .layer(
        "N",
        "left_screen",
        "N.world",
        "vector",
        "half",
        "box",
        "\"sortkey\" \"int\" 1 0",
    )
    .layer(
        "P",
        "left_screen",
        "P.world",
        "color",
        "float",
        "box",
        "\"withalpha\" \"int\" 1 1 \"sortkey\" \"int\" 1 1",
    )
    // Both named "cov": the lower sortkey (-1, z) keeps the name.
    .layer(
        "cov_alpha",
        "left_screen",
        "alpha",
        "scalar",
        "uint16",
        "box",
        "\"layername\" \"string\" 1 \"cov\" \"sortkey\" \"int\" 1 3",
    )
    .layer(
        "cov_z",
        "left_screen",
        "z",
        "scalar",
        "float",
        "zmin",
        "\"layername\" \"string\" 1 \"cov\" \"sortkey\" \"int\" 1 -1",
    )
    .exr(
        "left_out",
        &left1,
        &["depth", "N", "P", "cov_alpha", "cov_z"],
    )
    .exr("left_out_2", &left2, &["N", "depth"])
    .layer(
        "z",
        "right_screen",
        "z",
        "scalar",
        "half",
        "zmin",
        "\"withalpha\" \"int\" 1 1",
    )
    .exr("right_out", &right, &["z"]);
    let mut session = Session::new();
    session.apply(s.text());
    let frame = session.frame();
    assert_eq!(frame.views_rendered, 2);
    let problems = session.problems();
    assert_eq!(problems.len(), 1, "{problems:#?}");
    assert!(problems[0].message.contains("\"cov_2\""), "{problems:#?}");

    let l1 = Image::read(&left1);
    let l2 = Image::read(&left2);
    let r = Image::read(&right);
    let names = |i: &Image| {
        i.names
            .iter()
            .map(String::as_str)
            .collect::<Vec<_>>()
            .join(" ")
    };
    assert_eq!(
        names(&l1),
        "N.X N.Y N.Z P.A P.B P.G P.R cov.Y cov_2.Y depth.Y"
    );
    assert_eq!(names(&l2), "N.X N.Y N.Z depth.Y");
    assert_eq!(names(&r), "z.A z.Y");
    for (image, halves) in [
        (&l1, &["N.X", "N.Y", "N.Z"][..]),
        (&l2, &["N.X", "N.Y", "N.Z"]),
        (&r, &["z.A", "z.Y"]),
    ] {
        for name in &image.names {
            assert_eq!(
                image.channel(name).half,
                halves.contains(&name.as_str()),
                "{name}"
            );
        }
        assert_eq!(
            (image.pixel_aspect, image.display_origin, image.origin),
            (1.0, [0, 0], [0, 0])
        );
        assert_eq!(image.display_size, image.size);
    }
    assert_eq!((l1.size, r.size), ([40, 40], [32, 40]));
    for name in ["N.X", "N.Y", "N.Z", "depth.Y"] {
        assert_eq!(l1.channel(name).values, l2.channel(name).values, "{name}");
    }
    // The quad spans camera x from -1 - eye to 1 - eye; at depth 5 a pixel is 0.25
    // units, and screen x 0 is column xres/2: left columns 17..25, right 11..19 (of 32),
    // rows 16..24 for both. Edges on pixel boundaries: exact.
    let left_quad = Area::pixels(17, 16, 25, 24);
    let right_quad = Area::pixels(11, 16, 19, 24);
    assert_coverage(&l1, "P.A", &[left_quad], "left");
    assert_coverage(&l1, "cov_2.Y", &[left_quad], "left uint16 alpha");
    assert_coverage(&r, "z.A", &[right_quad], "right");
    for (x, y) in l1.pixels() {
        let inside = left_quad.holds_pixel(x, y);
        let z = if inside { 5.0 } else { 0.0 };
        assert_eq!(
            (l1.at("depth.Y", x, y), l1.at("cov.Y", x, y)),
            (z, z),
            "({x}, {y})"
        );
        let n = [l1.at("N.X", x, y), l1.at("N.Y", x, y), l1.at("N.Z", x, y)];
        assert_eq!(n, [0.0, 0.0, if inside { 1.0 } else { 0.0 }], "({x}, {y})");
    }
    for (x, y) in r.pixels() {
        let z = if right_quad.holds_pixel(x, y) {
            5.0
        } else {
            0.0
        };
        assert_eq!(r.at("z.Y", x, y), z, "right ({x}, {y})");
    }
}

// --- 9. Numerics ---------------------------------------------------------------------

/// Renders the still life under `world` and `camera` with z, N.world and alpha layers;
/// returns the image after checking that no channel holds a NaN or an infinity.
fn still_life_numbers(name: &str, world: DMat4, camera: DMat4) -> Image {
    let path = out_path(name);
    let mut s = still_life(world, camera, [32, 32], 4, "");
    s.layer("z", "screen", "z", "scalar", "float", "box", "")
        .layer("N", "screen", "N.world", "vector", "float", "box", "")
        .layer("alpha", "screen", "alpha", "scalar", "float", "box", "")
        .exr("out", &path, &["z", "N", "alpha"]);
    render(s.text());
    let image = Image::read(&path);
    for (c, channel) in &image.channels {
        assert!(
            channel.values.iter().all(|v| v.is_finite()),
            "{name}: {c} is not finite"
        );
    }
    image
}

/// The still life moved 1e6 away, and scaled by 1e-4 and 1e5, camera included, renders
/// the same image: on every pixel covered in both, `z` equals the reference times the
/// scene's scale within a relative 1e-6 (a few f32 ulps; f64 transforms keep the far
/// scene exact) and each N.world component the reference within 1e-6; summed coverage
/// differs by at most a quarter pixel (one of a pixel's 4 samples grazing an edge).
/// No channel holds a NaN or an infinity. Two kinds of scaling: the scene authored at that scale
/// (the camera moved s times as far, its frame unscaled: `z` scales by s), and the
/// whole scene under one scaling transform, camera included (camera space scales with
/// it, so `z`, a camera-space depth, stays the same).
#[test]
fn far_tiny_and_huge_scenes_give_the_same_depth_and_normals() {
    let camera = still_life_camera();
    let reference = still_life_numbers("numbers_ref.exr", ID, camera);
    let far = DMat4::from_translation(DVec3::splat(1e6));
    // (what, geometry's transform, camera's, the factor on z)
    let mut cases = vec![("moved by 1e6".to_string(), far, far * camera, 1.0)];
    for s in [1e-4, 1e5] {
        let scale = DMat4::from_scale(DVec3::splat(s));
        let authored = scale * camera * scale.inverse();
        cases.push((format!("authored at scale {s}"), scale, authored, s));
        cases.push((format!("scaled by {s}"), scale, scale * camera, 1.0));
    }
    for (i, (label, world, cam, z_scale)) in cases.into_iter().enumerate() {
        let image = still_life_numbers(&format!("numbers_{i}.exr"), world, cam);
        let mut coverage = 0.0;
        for (x, y) in image.pixels() {
            let (a, a_ref) = (image.at("alpha.Y", x, y), reference.at("alpha.Y", x, y));
            coverage += (a - a_ref).abs() as f64;
            if a != 1.0 || a_ref != 1.0 {
                continue;
            }
            let (z, z_ref) = (
                image.at("z.Y", x, y) as f64,
                reference.at("z.Y", x, y) as f64,
            );
            assert!(
                (z - z_ref * z_scale).abs() <= 1e-6 * z_ref * z_scale,
                "{label}: z at ({x}, {y}) is {z}, reference {z_ref} × {z_scale}"
            );
            for c in ["N.X", "N.Y", "N.Z"] {
                let (n, n_ref) = (image.at(c, x, y), reference.at(c, x, y));
                assert!(
                    (n - n_ref).abs() <= 1e-6,
                    "{label}: {c} at ({x}, {y}) is {n}, reference {n_ref}"
                );
            }
        }
        assert!(
            coverage <= 0.25,
            "{label}: coverage differs by {coverage} pixels"
        );
    }
}

// --- 10. Determinism -----------------------------------------------------------------

/// The same scene with 1 and 2 threads and horizontal, spiral and circle bucket orders
/// gives bit-identical pixels in every channel (tolerance 0), with wide filters whose
/// aprons cross buckets, a zmin layer, and a dithered uint8 layer. 70 × 45 pixels make
/// partial buckets on the right and bottom.
#[test]
fn images_are_bit_identical_for_any_thread_count_and_bucket_order() {
    let mut reference: Option<Image> = None;
    for threads in [1, 2] {
        for order in ["horizontal", "spiral", "circle"] {
            let path = out_path(&format!("determinism_{threads}_{order}.exr"));
            let mut s = still_life(ID, still_life_camera(), [70, 45], 3, "");
            s.global(&format!(
                "\"numberofthreads\" \"int\" 1 {threads} \"bucketorder\" \"string\" 1 \"{order}\""
            ))
            .layer("z", "screen", "z", "scalar", "float", "zmin", "")
            .layer(
                "N",
                "screen",
                "N.world",
                "vector",
                "half",
                "blackman-harris",
                "",
            )
            .layer(
                "P",
                "screen",
                "P.world",
                "color",
                "float",
                "gaussian",
                "\"filterwidth\" \"double\" 1 2.5 \"withalpha\" \"int\" 1 1",
            )
            .layer(
                "a",
                "screen",
                "alpha",
                "scalar",
                "uint8",
                "mitchell",
                "\"filterwidth\" \"double\" 1 4 \"dithering\" \"int\" 1 1",
            )
            .layer("id", "screen", "id.instance", "scalar", "float", "box", "")
            .exr("out", &path, &["z", "N", "P", "a", "id"]);
            render(s.text());
            let image = Image::read(&path);
            match &reference {
                None => reference = Some(image),
                Some(r) => {
                    assert_eq!(image.names, r.names);
                    for name in &r.names {
                        let bits = |i: &Image| {
                            i.channel(name)
                                .values
                                .iter()
                                .map(|v| v.to_bits())
                                .collect::<Vec<_>>()
                        };
                        assert!(
                            bits(&image) == bits(r),
                            "{threads} threads, {order}: {name} differs"
                        );
                    }
                }
            }
        }
    }
}

// --- 11. Broken chains ---------------------------------------------------------------

/// A layer with no driver and a screen whose camera is not under `.root` are each
/// reported once, by one warning naming them, over two frames (the second after an
/// edit); they write nothing, and the working view renders both frames.
#[test]
fn broken_chains_are_reported_once_and_skipped() {
    let good = out_path("broken_good.exr");
    let lost = out_path("broken_lost.exr");
    let mut s = Scene::default();
    s.transform("quad_xform", ".root", ID)
        .mesh(
            "quad",
            "quad_xform",
            &Mesh::rect([-1.0, -1.0], [1.0, 1.0], -5.0),
            "",
        )
        .camera("cam", "perspectivecamera", ".root", &fov(90.0))
        .screen("screen", "cam", [40, 40], 1, "")
        .layer("alpha", "screen", "alpha", "scalar", "float", "box", "")
        .exr("good_out", &good, &["alpha"])
        .layer("orphan_layer", "screen", "z", "scalar", "float", "zmin", "")
        // Not connected to .root.
        .camera("lost_cam", "perspectivecamera", "", &fov(90.0))
        .screen("lost_screen", "lost_cam", [40, 40], 1, "")
        .layer(
            "lost_layer",
            "lost_screen",
            "alpha",
            "scalar",
            "float",
            "box",
            "",
        )
        .exr("lost_out", &lost, &["lost_layer"]);
    let mut session = Session::new();
    session.apply(s.text());
    let mut problems = Vec::new();
    // The quad covers columns 16..24 (fov 90, 0.25 units a pixel at depth 5), then moves
    // right by one unit, 4 columns.
    for (frame, shift) in [0, 4].into_iter().enumerate() {
        if frame > 0 {
            let m = DMat4::from_translation(DVec3::new(1.0, 0.0, 0.0));
            session.apply(&format!(
                "SetAttribute \"quad_xform\" \"transformationmatrix\" \"doublematrix\" 1 [ {} ]",
                numbers(m.to_cols_array())
            ));
        }
        let report = session.frame();
        assert_eq!(report.views_rendered, 1, "frame {frame}");
        problems.extend(session.problems());
        let image = Image::read(&good);
        assert_eq!(image.names, ["alpha.Y"]);
        assert_coverage(
            &image,
            "alpha.Y",
            &[Area::pixels(16 + shift, 16, 24 + shift, 24)],
            "good view",
        );
        assert!(
            !lost.exists(),
            "frame {frame}: the lost view wrote its file"
        );
    }
    let about = |needle: &str| {
        problems
            .iter()
            .filter(|d| d.message.contains(needle))
            .count()
    };
    assert_eq!(problems.len(), 2, "{problems:#?}");
    assert!(
        problems.iter().all(|d| d.level == Level::Warning),
        "{problems:#?}"
    );
    assert_eq!(about("\"orphan_layer\""), 1, "{problems:#?}");
    assert_eq!(about("\"lost_screen\""), 1, "{problems:#?}");
}
