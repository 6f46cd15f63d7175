//! What the renderer tells a shade: OSL's `ShaderGlobals`, and the services it answers
//! (matrices, attributes, textures, messages).

use std::sync::Arc;

use glam::{Mat4, Vec3};

use crate::noise::Dual2;
use crate::oso::BaseType;
use crate::texture::TextureSystem;

/// Ray types `raytype(name)` can ask about; a shade carries the bits of its ray.
pub mod ray {
    pub const CAMERA: u32 = 1;
    pub const SHADOW: u32 = 2;
    pub const REFLECTION: u32 = 4;
    pub const REFRACTION: u32 = 8;
    pub const DIFFUSE: u32 = 16;
    pub const GLOSSY: u32 = 32;
    pub const SUBSURFACE: u32 = 64;
    pub const DISPLACEMENT: u32 = 128;
    pub const TRANSMISSION: u32 = 256;
    /// NSI's "specular" covers both specular reflection and refraction.
    pub const SPECULAR: u32 = REFLECTION | REFRACTION;

    /// The bit(s) of a ray type name; 0 for a name no ray has.
    pub fn bits(name: &str) -> u32 {
        match name {
            "camera" => CAMERA,
            "shadow" => SHADOW,
            "reflection" => REFLECTION,
            "refraction" => REFRACTION,
            "diffuse" => DIFFUSE,
            "glossy" => GLOSSY,
            "subsurface" => SUBSURFACE,
            "displacement" => DISPLACEMENT,
            "transmission" => TRANSMISSION,
            "specular" => SPECULAR,
            _ => 0,
        }
    }
}

/// The shading point. Matrices follow OSL's convention (points are row vectors: p' = p·M,
/// which is glam's `M * p` for the same 16 numbers read column by column).
#[derive(Clone, Debug)]
pub struct ShaderGlobals {
    pub p: Dual2<Vec3>,
    pub i: Dual2<Vec3>,
    pub n: Vec3,
    pub ng: Vec3,
    pub u: Dual2<f32>,
    pub v: Dual2<f32>,
    pub dpdu: Vec3,
    pub dpdv: Vec3,
    pub ps: Dual2<Vec3>,
    pub time: f32,
    pub dtime: f32,
    pub dpdtime: Vec3,
    pub surfacearea: f32,
    /// Bits of [`ray`].
    pub raytype: u32,
    pub backfacing: bool,
    /// When the object's transform flips handedness (`calculatenormal` then negates).
    pub flip_handedness: bool,
    /// Object space → common (world) space.
    pub object2common: Mat4,
    /// Shader space → common space (the space of the shader node's geometry).
    pub shader2common: Mat4,
    /// The renderer's handle of the shaded object, passed back to the services.
    pub object: u64,
}

impl Default for ShaderGlobals {
    fn default() -> Self {
        ShaderGlobals {
            p: Dual2::<Vec3>::constant(Vec3::ZERO),
            i: Dual2::<Vec3>::constant(Vec3::ZERO),
            n: Vec3::Z,
            ng: Vec3::Z,
            u: Dual2::<f32>::constant(0.0),
            v: Dual2::<f32>::constant(0.0),
            dpdu: Vec3::X,
            dpdv: Vec3::Y,
            ps: Dual2::<Vec3>::constant(Vec3::ZERO),
            time: 0.0,
            dtime: 0.0,
            dpdtime: Vec3::ZERO,
            surfacearea: 1.0,
            raytype: ray::CAMERA,
            backfacing: false,
            flip_handedness: false,
            object2common: Mat4::IDENTITY,
            shader2common: Mat4::IDENTITY,
            object: 0,
        }
    }
}

/// Where `getattribute` writes: the destination's type and storage.
pub enum AttrDest<'a> {
    Int(&'a mut [i32]),
    /// Values, then (when the destination carries derivatives) d/dx and d/dy.
    Float {
        base: BaseType,
        value: &'a mut [f32],
        dx: Option<&'a mut [f32]>,
        dy: Option<&'a mut [f32]>,
    },
    /// Starts empty: push the value(s), one per element of the destination.
    Str(&'a mut Vec<Arc<str>>),
}

/// A `printf`, `warning` or `error` from a shader.
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub enum MessageKind {
    Printf,
    Warning,
    Error,
}

/// What a shade may ask the renderer. Every method has a default, so a harness implements
/// only what it provides.
pub trait Services: Sync {
    /// The matrix from the named space to common space at `time`; `None` for an unknown
    /// space. "common", "world", "object" and "shader" are answered by the VM itself from
    /// the globals before this is asked.
    fn get_matrix(&self, sg: &ShaderGlobals, space: &str) -> Option<Mat4> {
        let _ = (sg, space);
        None
    }

    /// Fills `dest` with attribute `name` of `object` (`None`: the shaded object); `index`
    /// selects one array element. False when there is no such attribute of that type.
    fn get_attribute(
        &self,
        sg: &ShaderGlobals,
        object: Option<&str>,
        name: &str,
        index: Option<usize>,
        dest: AttrDest<'_>,
    ) -> bool {
        let _ = (sg, object, name, index, dest);
        false
    }

    /// The texture system for `texture()`; `None` makes every lookup fail (missingcolor).
    fn textures(&self) -> Option<&TextureSystem> {
        None
    }

    /// Output of `printf` (as formatted), and of `warning`, `error` and the VM's own run-time
    /// errors (as OSL hands them to its error handler: shader messages prefixed with
    /// `Shader warning [NAME]: `, no newline added). The default prints printf to stdout and
    /// the others to stderr with a newline, as testshade's handler does.
    fn message(&self, kind: MessageKind, text: &str) {
        match kind {
            MessageKind::Printf => print!("{text}"),
            MessageKind::Warning => eprintln!("WARNING: {text}"),
            MessageKind::Error => eprintln!("ERROR: {text}"),
        }
    }
}

/// Services that know nothing beyond the globals.
#[derive(Debug, Default)]
pub struct NoServices;

impl Services for NoServices {}

/// The services of one shade, with the helpers the interpreter uses.
pub(crate) struct ServicesShim<'a>(pub &'a dyn Services);

impl ServicesShim<'_> {
    pub fn message(&self, kind: MessageKind, text: &str) {
        self.0.message(kind, text);
    }
}
