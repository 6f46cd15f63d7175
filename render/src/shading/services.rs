//! What a shade may ask the renderer at one hit: the geometry's primitive variables
//! (interpolated at the hit, with screen derivatives from the hit's barycentric
//! differentials), the instance's resolved attributes, named spaces and textures.

use std::sync::Arc;

use glam::Mat4;
use nodal_engine::resolve::{ResolvedSet, Value, effective};
use nodal_nsi::Values;
use nodal_shadevm::texture::TextureSystem;
use nodal_shadevm::vm::{AttrDest, MessageKind, Services, ShaderGlobals};

use crate::frame::geometry::Prepared;

/// Barycentric position of a hit and its screen derivatives.
#[derive(Copy, Clone, Debug, Default)]
pub struct Barycentric {
    pub triangle: usize,
    pub u: f32,
    pub v: f32,
    pub dudx: f32,
    pub dvdx: f32,
    pub dudy: f32,
    pub dvdy: f32,
}

/// The named spaces a renderer knows beyond the globals' own (common, world, object,
/// shader): the view's camera spaces, and the nodes connected to shader parameters.
#[derive(Clone, Debug, Default)]
pub struct Spaces {
    /// "camera", "screen", "NDC", "raster" → world.
    pub camera: Vec<(&'static str, Mat4)>,
    /// Node handles → world.
    pub nodes: std::collections::HashMap<String, Mat4>,
}

impl Spaces {
    pub fn get(&self, name: &str) -> Option<Mat4> {
        self.camera
            .iter()
            .find(|(n, _)| *n == name)
            .map(|(_, m)| *m)
            .or_else(|| self.nodes.get(name).copied())
    }
}

/// Where shader messages go; `printf` output is kept in order per thread by the caller.
pub trait ShaderLog: Sync {
    fn log(&self, kind: MessageKind, text: &str);
}

/// A log that drops everything.
pub struct Silent;

impl ShaderLog for Silent {
    fn log(&self, _kind: MessageKind, _text: &str) {}
}

pub struct HitServices<'a> {
    pub prepared: Option<&'a Prepared>,
    pub bary: Barycentric,
    pub attributes: Option<&'a ResolvedSet>,
    pub spaces: &'a Spaces,
    pub textures: &'a Arc<TextureSystem>,
    pub log: &'a dyn ShaderLog,
}

impl HitServices<'_> {
    fn primvar(&self, name: &str, index: Option<usize>, dest: &mut AttrDest<'_>) -> Option<bool> {
        let AttrDest::Float {
            value: dst, dx, dy, ..
        } = dest
        else {
            return None;
        };
        let p = self.prepared?;
        let pv = match name {
            "st" => p.st.as_ref(),
            _ => p.primvars.get(name),
        }?;
        let view = pv.view(&p.mesh)?;
        let n = pv.components();
        if n > MAX_COMPONENTS {
            return Some(false);
        }
        let b = self.bary;
        let (lo, hi) = match index {
            Some(i) if i < n => (i, i + 1),
            Some(_) => return Some(false),
            None => (0, n),
        };
        // The three corners once, for the value and both derivatives: this runs for every
        // `getattribute` of every shade.
        let corners = view.corners(&p.mesh, b.triangle)?;
        let mut value = [0.0f32; MAX_COMPONENTS];
        if !view.eval_corners(&corners, b.u, b.v, &mut value[..n]) {
            return None;
        }
        fill(dst, &value[lo..hi]);
        let [c0, c1, c2] = corners;
        // Linear interpolation: the derivative is the barycentric step times the edges,
        // exactly zero for a primvar constant over the triangle.
        for (d, (du, dv)) in [(dx, (b.dudx, b.dvdx)), (dy, (b.dudy, b.dvdy))] {
            let Some(d) = d else { continue };
            let mut diff = [0.0f32; MAX_COMPONENTS];
            for k in lo..hi {
                diff[k - lo] = du * (c1[k] - c0[k]) + dv * (c2[k] - c0[k]);
            }
            fill(d, &diff[..hi - lo]);
        }
        Some(true)
    }

    fn attribute(&self, name: &str, index: Option<usize>, dest: AttrDest<'_>) -> bool {
        let Some(set) = self.attributes else {
            return false;
        };
        let Some(w) = effective(set, name, &[]) else {
            return false;
        };
        let Value::Attr(attr) = &w.value else {
            return false;
        };
        let values = attr.first().values();
        let nums: Option<Vec<f64>> = match values {
            Values::F32(v) => Some(v.iter().map(|&x| x as f64).collect()),
            Values::F64(v) => Some(v.to_vec()),
            Values::I32(v) => Some(v.iter().map(|&x| x as f64).collect()),
            Values::I64(v) => Some(v.iter().map(|&x| x as f64).collect()),
            _ => None,
        };
        let nums = nums.map(|v| match index {
            Some(i) => v.get(i).map(|x| vec![*x]).unwrap_or_default(),
            None => v,
        });
        match (dest, nums) {
            (AttrDest::Int(d), Some(v)) if !v.is_empty() => {
                for (o, x) in d
                    .iter_mut()
                    .zip(v.iter().chain(std::iter::repeat(&v[v.len() - 1])))
                {
                    *o = *x as i32;
                }
                true
            }
            (AttrDest::Float { value, .. }, Some(v)) if !v.is_empty() => {
                fill(value, &v.iter().map(|&x| x as f32).collect::<Vec<_>>());
                true
            }
            (AttrDest::Str(out), None) => match values {
                Values::String(v) => {
                    let v: Vec<_> = match index {
                        Some(i) => v.get(i).into_iter().cloned().collect(),
                        None => v.to_vec(),
                    };
                    out.extend(v.iter().map(|s| Arc::<str>::from(s.to_string())));
                    !v.is_empty()
                }
                _ => false,
            },
            _ => false,
        }
    }
}

/// Floats per primvar value that a shader can read (a matrix is 16; arrays of up to 4).
const MAX_COMPONENTS: usize = 64;

/// Copies `v` into `dst`; a single value fills every component (a float for a color).
fn fill(dst: &mut [f32], v: &[f32]) {
    for (i, o) in dst.iter_mut().enumerate() {
        *o = if v.len() == 1 {
            v[0]
        } else {
            v.get(i).copied().unwrap_or(0.0)
        };
    }
}

impl Services for HitServices<'_> {
    fn get_matrix(&self, _sg: &ShaderGlobals, space: &str) -> Option<Mat4> {
        self.spaces.get(space)
    }

    fn get_attribute(
        &self,
        _sg: &ShaderGlobals,
        object: Option<&str>,
        name: &str,
        index: Option<usize>,
        dest: AttrDest<'_>,
    ) -> bool {
        if object.is_some() {
            return false;
        }
        let mut dest = dest;
        if self.primvar(name, index, &mut dest) == Some(true) {
            return true;
        }
        self.attribute(name, index, dest)
    }

    fn textures(&self) -> Option<&TextureSystem> {
        Some(self.textures)
    }

    fn message(&self, kind: MessageKind, text: &str) {
        self.log.log(kind, text);
    }
}
