//! Diffuse lobes: Lambert (and its transmitted twin, translucent), Oren–Nayar in OSL's
//! `sigma` form and MaterialX's energy-compensated form, and Burley's (Disney) diffuse.
//! All are sampled with the cosine-weighted hemisphere; only their values differ.
//!
//! Colour parameters are folded into the lobe weight by the flattener, so every lobe here
//! has unit albedo parameter. For the energy-compensated Oren–Nayar that means its
//! multiple-scattering term is computed for a white albedo (`ρ_ms = 1`): its slight colour
//! saturation for dark albedos is lost, its energy is right.

use std::f32::consts::{FRAC_1_PI, PI};

use glam::Vec3;

use super::frame::Frame;
use super::lobe::{Sampled, Value};
use super::sampling::{cosine_hemisphere, cosine_hemisphere_pdf};

#[derive(Copy, Clone, Debug, PartialEq)]
pub enum DiffuseModel {
    Lambert,
    /// Qualitative Oren–Nayar, Fujii's formulation, as testrender's `OrenNayar` (`A`, `B`
    /// from `sigma`).
    OrenNayar {
        a: f32,
        b: f32,
    },
    /// Fujii's energy-preserving Oren–Nayar with Portsmouth's multiple-scattering term
    /// (testrender's `EnergyCompensatedOrenNayar`), `sigma` in [0, 1].
    OrenNayarFon {
        sigma: f32,
    },
    /// Burley's diffuse with roughness in [0, 1].
    Burley {
        roughness: f32,
    },
}

#[derive(Copy, Clone, Debug, PartialEq)]
pub struct Diffuse {
    /// For a translucent lobe the frame's normal is already the far side's.
    pub frame: Frame,
    pub model: DiffuseModel,
    /// Translucent: scatters into the hemisphere opposite the shading normal.
    pub transmit: bool,
}

const FON_C1: f32 = 0.5 - 2.0 / (3.0 * PI);
const FON_C2: f32 = 2.0 / 3.0 - 28.0 / (15.0 * PI);

impl DiffuseModel {
    pub fn oren_nayar(sigma: f32) -> DiffuseModel {
        let s2 = sigma * sigma;
        DiffuseModel::OrenNayar {
            a: 1.0 - 0.50 * s2 / (s2 + 0.33),
            b: 0.45 * s2 / (s2 + 0.09),
        }
    }

    /// `f·π` for unit local directions above the surface (`wo.z ≥ 0`, `wi.z > 0`).
    fn value(&self, wo: Vec3, wi: Vec3) -> f32 {
        let (nl, nv) = (wi.z, wo.z);
        match *self {
            DiffuseModel::Lambert => 1.0,
            DiffuseModel::OrenNayar { a, b } => {
                let s = wo.dot(wi) - nl * nv;
                let stinv = if s > 0.0 { s / nl.max(nv) } else { 0.0 };
                a + b * stinv
            }
            DiffuseModel::OrenNayarFon { sigma } => {
                let s = wo.dot(wi) - nl * nv;
                let stinv = if s > 0.0 { s / nl.max(nv) } else { s };
                let af = 1.0 / (1.0 + FON_C1 * sigma);
                let f_ss = af * (1.0 + sigma * stinv);
                let avg = af * (1.0 + FON_C2 * sigma);
                let f_ms = (1.0 - fon_albedo(nv, sigma)).max(1e-7)
                    * (1.0 - fon_albedo(nl, sigma)).max(1e-7)
                    / (1.0 - avg).max(1e-7);
                (f_ss + f_ms).max(0.0)
            }
            DiffuseModel::Burley { roughness } => {
                let h = (wo + wi).normalize_or(Vec3::Z);
                let lh = wi.dot(h).clamp(0.0, 1.0);
                let f90 = 0.5 + 2.0 * roughness * lh * lh;
                let schlick = |c: f32| 1.0 + (f90 - 1.0) * (1.0 - c.clamp(0.0, 1.0)).powi(5);
                schlick(nl) * schlick(nv)
            }
        }
    }

    /// Whether the value depends on the view (then light from below the normal scatters
    /// nothing, as in testrender; Lambert ignores `wo`).
    fn needs_view(&self) -> bool {
        !matches!(self, DiffuseModel::Lambert)
    }
}

/// Directional albedo of the single-scattering FON lobe for `ρ = 1` (Portsmouth's analytic
/// `E_FON`).
fn fon_albedo(mu: f32, sigma: f32) -> f32 {
    let mu = mu.clamp(1e-6, 1.0);
    let af = 1.0 / (1.0 + FON_C1 * sigma);
    let bf = sigma * af;
    let si = (1.0 - mu * mu).max(0.0).sqrt();
    let g = si * (mu.acos() - si * mu) + (2.0 / 3.0) * ((si / mu) * (1.0 - si * si * si) - si);
    af + bf * FRAC_1_PI * g
}

impl Diffuse {
    pub fn eval(&self, wo: Vec3, wi: Vec3) -> Value {
        let wo_l = self.frame.to_local(wo);
        let mut wi_l = self.frame.to_local(wi);
        if wi_l.z <= 0.0 {
            return Value::ZERO;
        }
        // The view as seen from the scattering side: for a translucent lobe the viewer is on
        // the other side; mirrored through the surface plane.
        let wo_l = if self.transmit {
            Vec3::new(wo_l.x, wo_l.y, -wo_l.z)
        } else {
            wo_l
        };
        if self.model.needs_view() && wo_l.z < 0.0 {
            return Value::ZERO;
        }
        wi_l.z = wi_l.z.min(1.0);
        let pdf = cosine_hemisphere_pdf(wi_l.z);
        Value {
            fcos: Vec3::splat(self.model.value(wo_l, wi_l) * pdf),
            pdf,
            transmit: self.transmit,
        }
    }

    pub fn sample(&self, u: [f32; 2]) -> Option<Sampled> {
        let wi = self.frame.to_world(cosine_hemisphere(u));
        Some(Sampled::Smooth {
            wi: wi.normalize_or(self.frame.n),
            transmit: self.transmit,
        })
    }
}
