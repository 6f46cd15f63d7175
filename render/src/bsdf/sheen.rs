//! MaterialX `sheen_bsdf`, as testrender's `MxSheen` and MaterialX's GLSL: Estevez & Kulla's
//! "Charlie" distribution `D = (2 + 1/r)·sin^(1/r)θh / 2π` with Neubelt & Pettineo's
//! visibility `1 / (4 (cos θi + cos θo − cos θi cos θo))`, no Fresnel and no masking, sampled
//! uniformly over the hemisphere. Its albedo is the rational fit in shadevm's
//! `optics::sheen_albedo`.
//!
//! That model gains energy at grazing views with low roughness (albedo 1.54 at r = 0.05
//! and 89°, which the fit reproduces: 1.59). The value is divided by `max(1, fit(cos θo))`,
//! bounding the albedo by ≈ 1; below that (every view at r ≥ 0.3, views up to ~85° at
//! r = 0.05) the lobe is unchanged and reciprocal.

use std::f32::consts::PI;

use glam::Vec3;
use nodal_shadevm::closure::optics::sheen_albedo;

use super::frame::Frame;
use super::lobe::{Sampled, Value};
use super::sampling::{UNIFORM_HEMISPHERE_PDF, uniform_hemisphere};

#[derive(Copy, Clone, Debug, PartialEq)]
pub struct Sheen {
    pub frame: Frame,
    /// Clamped to [0.005, 1] (testrender's lower bound keeps `1/r` finite).
    pub roughness: f32,
}

impl Sheen {
    pub fn eval(&self, wo: Vec3, wi: Vec3) -> Value {
        let wo = self.frame.to_local(wo);
        let wi = self.frame.to_local(wi);
        if wo.z < 0.0 || wi.z <= 0.0 {
            return Value::ZERO;
        }
        let nv = wo.z.min(1.0);
        let nl = wi.z.min(1.0);
        let h = (wo + wi).normalize_or(Vec3::Z);
        let nh = h.z.clamp(0.0, 1.0);
        let inv_r = 1.0 / self.roughness;
        let sin2 = (1.0 - nh * nh).max(0.0);
        let d = (2.0 + inv_r) * sin2.powf(0.5 * inv_r) / (2.0 * PI);
        let vis = 1.0 / (4.0 * (nl + nv - nl * nv));
        let bound = sheen_albedo(nv, self.roughness).max(1.0);
        Value {
            fcos: Vec3::splat(d * vis * nl / bound),
            pdf: UNIFORM_HEMISPHERE_PDF,
            transmit: false,
        }
    }

    pub fn sample(&self, u: [f32; 2]) -> Option<Sampled> {
        let wi = self.frame.to_world(uniform_hemisphere(u));
        Some(Sampled::Smooth {
            wi: wi.normalize_or(self.frame.n),
            transmit: false,
        })
    }
}
