//! The `.global` settings of light transport.

use nodal_engine::attributes::Attributes;
use nodal_nsi::Values;

/// Ray-depth limits (NSI `maximumraydepth.*`): how many scattering events of each kind a
/// path may have before the vertex it reaches is only allowed to show emission. The
/// manual's defaults: diffuse 1 ("one bounce beyond direct lighting"), reflection 1,
/// refraction 4, hair 4, volume 0.
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct Depths {
    pub diffuse: u32,
    pub reflection: u32,
    pub refraction: u32,
    pub hair: u32,
    pub volume: u32,
}

/// `maximumraylength.*`: a negative value (the default) is no limit.
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct Lengths {
    pub diffuse: f64,
    pub reflection: f64,
    pub refraction: f64,
    pub specular: f64,
}

/// How direct light is estimated (`.global` `nodal.sampling`, a diagnostic dial): both
/// strategies combined by multiple importance sampling (`mis`, the default), light
/// sampling only (`light`: emission found by BSDF rays is not counted, except through
/// perfectly specular paths, which light sampling cannot reach), or BSDF sampling only
/// (`bsdf`: no shadow rays). All three converge to the same image.
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub enum Strategy {
    Mis,
    Light,
    Bsdf,
}

#[derive(Copy, Clone, Debug, PartialEq)]
pub struct TraceSettings {
    pub strategy: Strategy,
    pub depths: Depths,
    pub lengths: Lengths,
    /// `quality.shadingsamples`: light and BSDF samples per shading point at the camera hit.
    pub shading_samples: u32,
    /// Nodal's accuracy dial `clamp.indirect` (≤ 0: off, the default): the luminance an
    /// indirect contribution may reach. Biased when on, trading fireflies for energy.
    pub clamp_indirect: f32,
    /// Paths shorter than this never meet Russian roulette.
    pub roulette_depth: u32,
    /// `.global` `nodal.batchshading` (int, default 1), a diagnostic dial: camera hits are
    /// shaded eight at a time (0: one at a time). Both give the same image, bit for bit.
    pub batch_shading: bool,
}

fn num(g: &Attributes, name: &str) -> Option<f64> {
    match g.get(name)?.first().values() {
        Values::I32(v) => v.first().map(|&x| x as f64),
        Values::I64(v) => v.first().map(|&x| x as f64),
        Values::F32(v) => v.first().map(|&x| x as f64),
        Values::F64(v) => v.first().copied(),
        _ => None,
    }
}

impl TraceSettings {
    pub fn decode(g: &Attributes) -> TraceSettings {
        let depth = |n: &str, d: u32| {
            num(g, &format!("maximumraydepth.{n}"))
                .map(|x| x.clamp(0.0, 1e6) as u32)
                .unwrap_or(d)
        };
        let length = |n: &str| num(g, &format!("maximumraylength.{n}")).unwrap_or(-1.0);
        let strategy = match g.get("nodal.sampling").map(|a| a.first().values()) {
            Some(Values::String(v)) if v.first().is_some_and(|s| s.as_bytes() == b"light") => {
                Strategy::Light
            }
            Some(Values::String(v)) if v.first().is_some_and(|s| s.as_bytes() == b"bsdf") => {
                Strategy::Bsdf
            }
            _ => Strategy::Mis,
        };
        TraceSettings {
            strategy,
            depths: Depths {
                diffuse: depth("diffuse", 1),
                reflection: depth("reflection", 1),
                refraction: depth("refraction", 4),
                hair: depth("hair", 4),
                volume: depth("volume", 0),
            },
            lengths: Lengths {
                diffuse: length("diffuse"),
                reflection: length("reflection"),
                refraction: length("refraction"),
                specular: length("specular"),
            },
            shading_samples: num(g, "quality.shadingsamples")
                .map(|x| x.clamp(1.0, 1024.0) as u32)
                .unwrap_or(1),
            clamp_indirect: num(g, "clamp.indirect").map(|x| x as f32).unwrap_or(0.0),
            roulette_depth: 3,
            batch_shading: num(g, "nodal.batchshading").is_none_or(|x| x != 0.0),
        }
    }
}
