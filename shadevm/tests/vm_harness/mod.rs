//! A testshade-like harness for the VM conformance tests: the committed shaders of
//! tests/osl, shading globals for a W×H grid, and services that capture messages and answer
//! matrices and attributes with known values.

#![allow(dead_code)] // each test file uses a different part of the harness

use std::sync::{Arc, Mutex};

use glam::{Mat4, Vec3};
use nodal_shadevm::closure::ClosureRegistry;
use nodal_shadevm::noise::Dual2;
use nodal_shadevm::oso::{self, BaseType};
use nodal_shadevm::vm::{
    AttrDest, MessageKind, ParamValue, Services, ShaderGlobals, ShaderGroup, ShadingContext, Value,
};

pub fn load(name: &str) -> Arc<oso::OsoFile> {
    let path = format!("{}/tests/osl/{name}.oso", env!("CARGO_MANIFEST_DIR"));
    Arc::new(oso::load(&path).unwrap_or_else(|e| panic!("{e}")))
}

pub fn single(name: &str, values: Vec<(&str, ParamValue)>) -> ShaderGroup {
    let values = values
        .into_iter()
        .map(|(k, v)| (k.to_string(), v))
        .collect();
    ShaderGroup::single(load(name), values, ClosureRegistry::standard())
        .unwrap_or_else(|e| panic!("{e}"))
}

/// testshade's globals for pixel (x, y) of a w×h grid: u = x/(w−1), v = y/(h−1),
/// P = (u, v, 1) with the matching partials, N = (0, 0, 1), dPdu = x̂, dPdv = ŷ.
pub fn grid(x: u32, y: u32, w: u32, h: u32) -> ShaderGlobals {
    let (du, dv) = (1.0 / (w - 1) as f32, 1.0 / (h - 1) as f32);
    let (u, v) = (x as f32 * du, y as f32 * dv);
    ShaderGlobals {
        p: Dual2 {
            val: Vec3::new(u, v, 1.0),
            dx: Vec3::new(du, 0.0, 0.0),
            dy: Vec3::new(0.0, dv, 0.0),
        },
        u: Dual2 {
            val: u,
            dx: du,
            dy: 0.0,
        },
        v: Dual2 {
            val: v,
            dx: 0.0,
            dy: dv,
        },
        n: Vec3::Z,
        ng: Vec3::Z,
        dpdu: Vec3::X,
        dpdv: Vec3::Y,
        ..ShaderGlobals::default()
    }
}

/// A row-major OSL matrix (m[row][col]) as the globals take it: OSL's 16 numbers in order,
/// read by glam column by column.
pub fn osl_mat(m: [f32; 16]) -> Mat4 {
    Mat4::from_cols_array(&m)
}

/// What the test services answer for `getmatrix(…, "myspace", …)`: myspace → common.
pub const MYSPACE: [f32; 16] = [
    1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, -1.0, 0.0, 0.0, 7.0, 8.0, 9.0, 1.0,
];

/// Captures printf output and warnings/errors; answers a few attributes:
/// `test:float` 0.5, `test:int` 42, `test:string` "abc", `test:color` (0.1, 0.2, 0.3),
/// `test:array` [1, 2, 3] (or one element by index), and `test:float` of object
/// "otherobj" 9.
#[derive(Default)]
pub struct TestServices {
    pub out: Mutex<String>,
    pub errors: Mutex<String>,
}

impl TestServices {
    pub fn out(&self) -> String {
        self.out.lock().unwrap().clone()
    }
    pub fn errors(&self) -> String {
        self.errors.lock().unwrap().clone()
    }
}

impl Services for TestServices {
    fn get_matrix(&self, _sg: &ShaderGlobals, space: &str) -> Option<Mat4> {
        (space == "myspace").then(|| osl_mat(MYSPACE))
    }

    fn get_attribute(
        &self,
        _sg: &ShaderGlobals,
        object: Option<&str>,
        name: &str,
        index: Option<usize>,
        dest: AttrDest<'_>,
    ) -> bool {
        let floats: Option<Vec<f32>> = match (object, name) {
            (None, "test:float") => Some(vec![0.5]),
            (Some("otherobj"), "test:float") => Some(vec![9.0]),
            (None, "test:color") => Some(vec![0.1, 0.2, 0.3]),
            (None, "test:array") => Some(vec![1.0, 2.0, 3.0]),
            _ => None,
        };
        match dest {
            AttrDest::Float { base, value, .. } => {
                let Some(mut v) = floats else { return false };
                if let Some(i) = index {
                    let Some(&x) = v.get(i) else { return false };
                    v = vec![x];
                }
                let triple = matches!(
                    base,
                    BaseType::Color | BaseType::Point | BaseType::Vector | BaseType::Normal
                );
                if v.len() != value.len() || (triple != (name == "test:color")) {
                    return false;
                }
                value.copy_from_slice(&v);
                true
            }
            AttrDest::Int(d) if object.is_none() && name == "test:int" && d.len() == 1 => {
                d[0] = 42;
                true
            }
            AttrDest::Str(d) if object.is_none() && name == "test:string" => {
                d.push(Arc::from("abc"));
                true
            }
            _ => false,
        }
    }

    fn message(&self, kind: MessageKind, text: &str) {
        match kind {
            MessageKind::Printf => self.out.lock().unwrap().push_str(text),
            MessageKind::Warning => self
                .errors
                .lock()
                .unwrap()
                .push_str(&format!("WARNING: {text}")),
            MessageKind::Error => self
                .errors
                .lock()
                .unwrap()
                .push_str(&format!("ERROR: {text}")),
        }
    }
}

/// One shade of `g` at `sg`; returns the context and the captured messages.
pub fn shade(g: &ShaderGroup, sg: &ShaderGlobals) -> (ShadingContext, TestServices) {
    let svc = TestServices::default();
    let mut ctx = ShadingContext::new();
    ctx.execute(g, sg, &svc);
    (ctx, svc)
}

pub fn floats(ctx: &ShadingContext, g: &ShaderGroup, layer: usize, name: &str) -> Vec<f32> {
    match ctx.value(g, layer, name) {
        Some(Value::Float(v)) => v,
        other => panic!("{name}: {other:?}"),
    }
}

pub fn ints(ctx: &ShadingContext, g: &ShaderGroup, layer: usize, name: &str) -> Vec<i32> {
    match ctx.value(g, layer, name) {
        Some(Value::Int(v)) => v,
        other => panic!("{name}: {other:?}"),
    }
}

pub fn strings(ctx: &ShadingContext, g: &ShaderGroup, layer: usize, name: &str) -> Vec<String> {
    match ctx.value(g, layer, name) {
        Some(Value::Str(v)) => v,
        other => panic!("{name}: {other:?}"),
    }
}

/// Asserts `got ≈ want` elementwise, relative tolerance `tol` (absolute below 1).
#[track_caller]
pub fn close(got: &[f32], want: &[f32], tol: f32) {
    assert_eq!(got.len(), want.len(), "{got:?} vs {want:?}");
    for (i, (g, w)) in got.iter().zip(want).enumerate() {
        let ok = if w.is_nan() {
            g.is_nan()
        } else if w.is_infinite() {
            g == w
        } else {
            (g - w).abs() <= tol * w.abs().max(1.0)
        };
        assert!(
            ok,
            "element {i}: got {g}, want {w}\n got {got:?}\nwant {want:?}"
        );
    }
}

pub fn fv(v: &[f32]) -> ParamValue {
    ParamValue::Float(v.to_vec())
}

pub fn iv(v: &[i32]) -> ParamValue {
    ParamValue::Int(v.to_vec())
}

/// [`TestServices`] with a texture system, for the texture queries.
pub struct TextureServices {
    pub base: TestServices,
    pub textures: nodal_shadevm::texture::TextureSystem,
}

impl Default for TextureServices {
    fn default() -> Self {
        Self {
            base: TestServices::default(),
            textures: nodal_shadevm::texture::TextureSystem::new(64 << 20),
        }
    }
}

impl Services for TextureServices {
    fn textures(&self) -> Option<&nodal_shadevm::texture::TextureSystem> {
        Some(&self.textures)
    }

    fn message(&self, kind: MessageKind, text: &str) {
        self.base.message(kind, text)
    }
}

/// One shade of `g` at `sg` with a texture system.
pub fn shade_textured(g: &ShaderGroup, sg: &ShaderGlobals) -> (ShadingContext, TextureServices) {
    let svc = TextureServices::default();
    let mut ctx = ShadingContext::new();
    ctx.execute(g, sg, &svc);
    (ctx, svc)
}

/// Writes a float EXR of `w × h` pixels whose data window starts at `origin` inside the
/// display window `display` (position, size); `f(x, y, c)` gives channel `c` of pixel
/// (x, y) of the data window.
pub fn write_exr(
    path: &std::path::Path,
    (w, h): (usize, usize),
    origin: (i32, i32),
    display: ((i32, i32), (usize, usize)),
    names: &[&str],
    f: impl Fn(usize, usize, usize) -> f32,
) {
    write_exr_text(path, (w, h), origin, display, names, &[], f)
}

/// [`write_exr`] with string attributes in the layer header.
pub fn write_exr_text(
    path: &std::path::Path,
    (w, h): (usize, usize),
    origin: (i32, i32),
    display: ((i32, i32), (usize, usize)),
    names: &[&str],
    text: &[(&str, &str)],
    f: impl Fn(usize, usize, usize) -> f32,
) {
    use exr::prelude::*;
    let channels: Vec<AnyChannel<FlatSamples>> = names
        .iter()
        .enumerate()
        .map(|(c, name)| {
            let v = (0..w * h).map(|i| f(i % w, i / w, c)).collect();
            AnyChannel::new(*name, FlatSamples::F32(v))
        })
        .collect();
    let mut attrs = LayerAttributes::named("");
    attrs.layer_position = Vec2(origin.0, origin.1);
    for (k, v) in text {
        attrs
            .other
            .insert(Text::from(*k), AttributeValue::Text(Text::from(*v)));
    }
    let layer = Layer::new(
        (w, h),
        attrs,
        Encoding::FAST_LOSSLESS,
        AnyChannels::sort(channels.into()),
    );
    let window = IntegerBounds::new(display.0, display.1);
    Image::new(ImageAttributes::new(window), layer)
        .write()
        .to_file(path)
        .unwrap();
}
