//! Shared helpers of the light-transport tests (`tests/render_light.rs`): ASCII NSI scene
//! builders, meshes, an in-process render (engine + renderer) into an EXR file under the
//! system's temporary directory, and reading the `Ci` layer back with the `exr` crate.
//!
//! Conventions: NSI matrices are row-major with the translation in 12–14, which is glam's
//! column-major layout of the column-vector matrix; perspective cameras look down −Z; raster
//! (0, 0) is the top-left pixel, y down; the default screen window is [−1, 1]² for square
//! images, so a pixel centre (x + ½, y + ½) of an n × n image looks along
//! (sx·tan(fov/2), sy·tan(fov/2), −1) with sx = 2(x + ½)/n − 1, sy = 1 − 2(y + ½)/n.

#![allow(dead_code)]

use crate::session_support::Session;
use exr::prelude::{FlatSamples, read_all_flat_layers_from_file};
use glam::{DMat4, DVec3};
use nodal_nsi::Diagnostic;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};

// --- Running scenes ------------------------------------------------------------------

/// A fresh, unique output path under the system's temporary directory.
pub fn out_path(name: &str) -> PathBuf {
    static COUNT: AtomicU64 = AtomicU64::new(0);
    let dir = std::env::temp_dir().join(format!("nodal_render_light_{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("scratch directory");
    let n = COUNT.fetch_add(1, Ordering::Relaxed);
    let path = dir.join(format!("{n}_{name}.exr"));
    let _ = std::fs::remove_file(&path);
    path
}

/// The compiled test shader `tests/light/NAME.oso`, as an absolute path (library shaders
/// are named by their bare name instead).
pub fn test_shader(name: &str) -> String {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/light")
        .join(format!("{name}.oso"))
        .display()
        .to_string()
}

// --- Images --------------------------------------------------------------------------

/// The `Ci` layer of a render: RGB per pixel, row by row from the top-left.
#[derive(Clone, Debug)]
pub struct Image {
    pub width: usize,
    pub height: usize,
    pub rgb: Vec<[f32; 3]>,
}

impl Image {
    pub fn read(path: &Path) -> Image {
        let image = read_all_flat_layers_from_file(path)
            .unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        let part = &image.layer_data[0];
        let (w, h) = (part.size.x(), part.size.y());
        let mut rgb = vec![[0.0f32; 3]; w * h];
        let mut found = 0;
        for c in &part.channel_data.list {
            let name = c.name.to_string();
            let k = match name.rsplit('.').next() {
                Some("R") => 0,
                Some("G") => 1,
                Some("B") => 2,
                _ => continue,
            };
            found += 1;
            let values: Vec<f32> = match &c.sample_data {
                FlatSamples::F16(v) => v.iter().map(|h| h.to_f32()).collect(),
                FlatSamples::F32(v) => v.clone(),
                FlatSamples::U32(_) => panic!("{name}: u32 samples"),
            };
            for (p, v) in rgb.iter_mut().zip(values) {
                p[k] = v;
            }
        }
        assert_eq!(found, 3, "{}: an RGB layer", path.display());
        Image {
            width: w,
            height: h,
            rgb,
        }
    }

    /// The green channel (every test scene is grey) at (x, y).
    pub fn at(&self, x: usize, y: usize) -> f64 {
        f64::from(self.rgb[y * self.width + x][1])
    }

    /// Grey values, row by row.
    pub fn grey(&self) -> Vec<f64> {
        self.rgb.iter().map(|p| f64::from(p[1])).collect()
    }

    pub fn mean(&self) -> f64 {
        mean(&self.grey())
    }

    /// Every channel of every pixel is finite.
    pub fn all_finite(&self) -> bool {
        self.rgb.iter().flatten().all(|v| v.is_finite())
    }

    /// The largest |R − G| or |B − G|: a grey scene renders grey.
    pub fn max_chroma(&self) -> f64 {
        self.rgb
            .iter()
            .map(|p| f64::from((p[0] - p[1]).abs().max((p[2] - p[1]).abs())))
            .fold(0.0, f64::max)
    }

    /// Mean over the pixels where `keep(x, y)`.
    pub fn mean_where(&self, keep: impl Fn(usize, usize) -> bool) -> f64 {
        let mut v = Vec::new();
        for y in 0..self.height {
            for x in 0..self.width {
                if keep(x, y) {
                    v.push(self.at(x, y));
                }
            }
        }
        assert!(!v.is_empty(), "no pixel selected");
        mean(&v)
    }
}

pub fn mean(v: &[f64]) -> f64 {
    v.iter().sum::<f64>() / v.len() as f64
}

/// Root-mean-square difference of two images' grey values.
pub fn rmse(a: &Image, b: &Image) -> f64 {
    assert_eq!((a.width, a.height), (b.width, b.height));
    let s: f64 = a
        .grey()
        .iter()
        .zip(b.grey())
        .map(|(x, y)| (x - y) * (x - y))
        .sum();
    (s / (a.width * a.height) as f64).sqrt()
}

// --- Writing scenes ------------------------------------------------------------------

pub fn numbers(v: impl IntoIterator<Item = f64>) -> String {
    v.into_iter()
        .map(|x| x.to_string())
        .collect::<Vec<_>>()
        .join(" ")
}

pub fn quoted(s: &str) -> String {
    format!("\"{}\"", s.replace('\\', "\\\\").replace('"', "\\\""))
}

/// An ASCII NSI stream under construction.
#[derive(Default, Clone)]
pub struct Scene(pub String);

impl Scene {
    pub fn raw(&mut self, s: &str) -> &mut Scene {
        self.0.push_str(s);
        self.0.push('\n');
        self
    }

    pub fn global(&mut self, attrs: &str) -> &mut Scene {
        self.raw(&format!("SetAttribute \".global\" {attrs}"))
    }

    /// `maximumraydepth.*` of the three kinds.
    pub fn depths(&mut self, diffuse: u32, reflection: u32, refraction: u32) -> &mut Scene {
        self.global(&format!(
            "\"maximumraydepth.diffuse\" \"int\" 1 {diffuse} \
             \"maximumraydepth.reflection\" \"int\" 1 {reflection} \
             \"maximumraydepth.refraction\" \"int\" 1 {refraction}"
        ))
    }

    pub fn connect(&mut self, from: &str, to: &str, attr: &str) -> &mut Scene {
        self.raw(&format!(
            "Connect {} \"\" {} {}",
            quoted(from),
            quoted(to),
            quoted(attr)
        ))
    }

    pub fn transform(&mut self, handle: &str, parent: &str, m: DMat4) -> &mut Scene {
        self.raw(&format!(
            "Create {h} \"transform\"\nSetAttribute {h} \"transformationmatrix\" \
             \"doublematrix\" 1 [ {} ]",
            numbers(m.to_cols_array()),
            h = quoted(handle)
        ))
        .connect(handle, parent, "objects")
    }

    /// A polygon mesh under `parent`.
    pub fn mesh(&mut self, handle: &str, parent: &str, m: &Mesh) -> &mut Scene {
        let nv = numbers(m.nvertices.iter().map(|&n| f64::from(n)));
        let p = numbers(m.points.iter().flat_map(|p| p.to_array()));
        let idx = numbers(m.indices.iter().map(|&i| f64::from(i)));
        self.raw(&format!(
            "Create {h} \"mesh\"\nSetAttribute {h} \"nvertices\" \"int\" {} [ {nv} ] \
             \"P\" \"point\" {} [ {p} ] \"P.indices\" \"int\" {} [ {idx} ]",
            m.nvertices.len(),
            m.points.len(),
            m.indices.len(),
            h = quoted(handle)
        ))
        .connect(handle, parent, "objects")
    }

    /// A shader node `handle` of file `file` (a library name or an .oso path) with its
    /// parameters (`params`, NSI argument syntax), bound as the surface shader of `object`
    /// through a new attributes node `handle.attrs` carrying `attrs`.
    pub fn material(&mut self, object: &str, handle: &str, file: &str, params: &str) -> &mut Scene {
        self.material_with(object, handle, file, params, "")
    }

    pub fn material_with(
        &mut self,
        object: &str,
        handle: &str,
        file: &str,
        params: &str,
        attrs: &str,
    ) -> &mut Scene {
        let a = format!("{handle}.attrs");
        self.raw(&format!(
            "Create {h} \"shader\"\nSetAttribute {h} \"shaderfilename\" \"string\" 1 {} {params}",
            quoted(file),
            h = quoted(handle)
        ))
        .raw(&format!("Create {} \"attributes\"", quoted(&a)));
        if !attrs.is_empty() {
            self.raw(&format!("SetAttribute {} {attrs}", quoted(&a)));
        }
        self.connect(handle, &a, "surfaceshader")
            .connect(&a, object, "geometryattributes")
    }

    /// An `environment` node of `angle` degrees under `parent`, with the library
    /// `environmentlight` shader of radiance (or, at angle 0, irradiance) `intensity`;
    /// `attrs` go on its attributes node (e.g. `visibility.camera`).
    pub fn environment(
        &mut self,
        handle: &str,
        parent: &str,
        angle: f64,
        intensity: f64,
        attrs: &str,
    ) -> &mut Scene {
        let h = quoted(handle);
        self.raw(&format!(
            "Create {h} \"environment\"\nSetAttribute {h} \"angle\" \"double\" 1 {angle}"
        ))
        .connect(handle, parent, "objects")
        .material_with(
            handle,
            &format!("{handle}.light"),
            "environmentlight",
            &format!("\"intensity\" \"float\" 1 {intensity}"),
            attrs,
        )
    }

    /// A perspective camera under a new transform `m` (a world placement), with a square
    /// `res` × `res` screen of `spp` samples per pixel, and a float `Ci` layer, box
    /// filtered (each pixel averages its own samples only), written to `path`.
    pub fn camera(&mut self, m: DMat4, fov: f64, res: u32, spp: u32, path: &Path) -> &mut Scene {
        self.transform("cam_xform", ".root", m)
            .raw(&format!(
                "Create \"cam\" \"perspectivecamera\"\nSetAttribute \"cam\" \"fov\" \"float\" 1 {fov}"
            ))
            .connect("cam", "cam_xform", "objects")
            .raw(&format!(
                "Create \"screen\" \"screen\"\nSetAttribute \"screen\" \"resolution\" \
                 \"int[2]\" 1 [ {res} {res} ] \"oversampling\" \"int\" 1 {spp}"
            ))
            .connect("screen", "cam", "screens")
            .raw(
                "Create \"ci\" \"outputlayer\"\nSetAttribute \"ci\" \"variablename\" \"string\" 1 \
                 \"Ci\" \"variablesource\" \"string\" 1 \"shader\" \"layertype\" \"string\" 1 \
                 \"color\" \"scalarformat\" \"string\" 1 \"float\" \"filter\" \"string\" 1 \
                 \"box\" \"layername\" \"string\" 1 \"Ci\"",
            )
            .connect("ci", "screen", "outputlayers")
            .raw(&format!(
                "Create \"out\" \"outputdriver\"\nSetAttribute \"out\" \"drivername\" \"string\" \
                 1 \"exr\" \"imagefilename\" \"string\" 1 {}",
                quoted(&path.display().to_string())
            ))
            .connect("out", "ci", "outputdrivers")
    }
}

/// What a render gave: the image, the diagnostics (warnings and above) and the time.
pub struct Rendered {
    pub image: Image,
    pub problems: Vec<Diagnostic>,
    pub seconds: f64,
}

/// Renders `scene` (which must write `path`) in a new session and reads the image back.
pub fn render_to(scene: &Scene, path: &Path) -> Rendered {
    let started = std::time::Instant::now();
    let mut s = Session::new();
    s.apply(&scene.0);
    let frame = s.frame();
    let problems = s.problems();
    assert!(frame.views_rendered > 0, "{frame:?} {problems:#?}");
    let image = Image::read(path);
    Rendered {
        image,
        problems,
        seconds: started.elapsed().as_secs_f64(),
    }
}

/// [`render_to`], requiring no warning (a non-finite sample is one) and finite pixels.
pub fn render_clean(scene: &Scene, path: &Path, what: &str) -> Image {
    let r = render_to(scene, path);
    assert!(r.problems.is_empty(), "{what}: {:#?}", r.problems);
    assert!(r.image.all_finite(), "{what}: non-finite pixels");
    eprintln!("{what}: {:.2} s", r.seconds);
    r.image
}

// --- Meshes --------------------------------------------------------------------------

pub use crate::mesh_support::Mesh;

// --- Analytic irradiance -------------------------------------------------------------

/// Irradiance at `p` on a surface of unit normal `n` from a uniform Lambertian polygon of
/// radiance `l` (Lambert's contour formula: E = L/2 · Σ Θᵢ n·(vᵢ × vᵢ₊₁)/|vᵢ × vᵢ₊₁|, with
/// vᵢ the unit vectors from p to the corners and Θᵢ the angle between consecutive ones).
/// The polygon must lie wholly above p's tangent plane. Its sign follows the winding, so
/// the absolute value is returned.
pub fn polygon_irradiance(p: DVec3, n: DVec3, corners: &[DVec3], l: f64) -> f64 {
    let mut sum = 0.0;
    for i in 0..corners.len() {
        let a = (corners[i] - p).normalize();
        let b = (corners[(i + 1) % corners.len()] - p).normalize();
        let c = a.cross(b);
        let len = c.length();
        if len > 0.0 {
            let theta = a.dot(b).clamp(-1.0, 1.0).acos();
            sum += theta * n.dot(c) / len;
        }
    }
    (0.5 * l * sum).abs()
}

/// Irradiance at radial distance `r` from the axis, on a plane parallel to a uniform
/// Lambertian disk of radius `big_r` and radiance `l` at height `h` above it:
/// E = (πL/2)·(1 − (h² + r² − R²)/√((h² + r² + R²)² − 4r²R²)); on the axis πL·sin²θ.
pub fn disk_irradiance(h: f64, r: f64, big_r: f64, l: f64) -> f64 {
    let (h2, r2, rr2) = (h * h, r * r, big_r * big_r);
    let q = ((h2 + r2 + rr2).powi(2) - 4.0 * r2 * rr2).sqrt();
    0.5 * std::f64::consts::PI * l * (1.0 - (h2 + r2 - rr2) / q)
}

/// The direction of the centre of pixel (x, y) of an n × n image through a camera of
/// `fov` degrees, in camera space (looking down −Z).
pub fn pixel_dir(x: usize, y: usize, n: usize, fov: f64, sub: (f64, f64)) -> DVec3 {
    let t = (fov.to_radians() * 0.5).tan();
    let sx = 2.0 * (x as f64 + sub.0) / n as f64 - 1.0;
    let sy = 1.0 - 2.0 * (y as f64 + sub.1) / n as f64;
    DVec3::new(sx * t, sy * t, -1.0)
}
