//! Rough interfaces: anisotropic GGX and Beckmann microfacet reflection and refraction.
//!
//! The model is testrender's `Microfacet`/`MxMicrofacet` (Walter et al. 2007 for refraction,
//! Heitz 2014 for the anisotropic forms): height-correlated masking–shadowing
//! `G2 = 1/(1 + Λ(wo) + Λ(wi))`, Fresnel from an [`Interface`] at the micro-normal, and the
//! choice between reflection and transmission made per sampled micro-normal in proportion to
//! `R` and `T`. Sampling: GGX draws visible normals (Heitz 2018, "Sampling the GGX
//! Distribution of Visible Normals"); Beckmann draws normals in proportion to `D(m)·cos θm`
//! (the classic slope sampling), simpler than its visible-normal routine and exact.
//!
//! Transmission carries no `1/η²` radiance scaling, as in testrender: a path through a slab
//! gains and loses the same factor, and the throughput stays `≤ 1`.
//!
//! In the local frame the lobe normal is +z and the tangent +x; alphas are clamped to
//! [`ALPHA_MIN`], below which the lobe is built as a smooth (delta) interface instead.

use std::f32::consts::PI;

use glam::Vec3;
use nodal_shadevm::closure::Distribution;

use super::frame::{Frame, positive};
use super::fresnel::{ETA_ONE_EPS, Interface, reflect_probability, refract};
use super::lobe::{Sampled, Value};
use super::sampling::{concentric_disk, reflect};

/// Alphas below this (both of them) make a smooth interface; a single smaller alpha of an
/// anisotropic pair is raised to it, which keeps `D` finite in f32.
pub const ALPHA_MIN: f32 = 1e-3;
/// Far beyond any useful roughness; keeps `alpha²·tan²` finite.
pub const ALPHA_MAX: f32 = 1e3;

/// `wo` closer to the horizon than this scatters nothing: every term has a `1/cos θo`.
const COS_MIN: f32 = 1e-6;

#[derive(Copy, Clone, Debug, PartialEq)]
pub struct Microfacet {
    pub distribution: Distribution,
    pub frame: Frame,
    pub ax: f32,
    pub ay: f32,
    pub interface: Interface,
    /// Relative index n(far side) / n(side the normal points to); > 0.
    pub eta: f32,
}

impl Microfacet {
    /// The frame with `wo` on its +z side and the index seen from there.
    fn oriented(&self, wo: Vec3) -> Option<(Frame, f32)> {
        self.interface.oriented(self.frame, self.eta, wo)
    }

    /// Normal distribution `D(m)` (projected-area normalized), 0 below the horizon.
    pub fn d(&self, m: Vec3) -> f32 {
        if m.z <= 0.0 {
            return 0.0;
        }
        let x = m.x / self.ax;
        let y = m.y / self.ay;
        let z2 = m.z * m.z;
        match self.distribution {
            Distribution::Ggx => {
                let k = x * x + y * y + z2;
                1.0 / (PI * self.ax * self.ay * k * k)
            }
            Distribution::Beckmann => {
                let tan2 = (x * x + y * y) / z2;
                (-tan2).exp() / (PI * self.ax * self.ay * z2 * z2)
            }
        }
    }

    /// Smith's `Λ(w)`; GGX exact, Beckmann by Walter's rational fit (as testrender).
    pub fn lambda(&self, w: Vec3) -> f32 {
        let z2 = w.z * w.z;
        let s2 = (self.ax * w.x).powi(2) + (self.ay * w.y).powi(2);
        if s2 <= 0.0 {
            return 0.0;
        }
        if z2 <= 0.0 {
            return f32::INFINITY;
        }
        match self.distribution {
            Distribution::Ggx => 0.5 * ((1.0 + s2 / z2).sqrt() - 1.0),
            Distribution::Beckmann => {
                let a = (z2 / s2).sqrt();
                if a >= 1.6 {
                    0.0
                } else {
                    (1.0 - 1.259 * a + 0.396 * a * a) / (3.535 * a + 2.181 * a * a)
                }
            }
        }
    }

    /// Density of the sampled micro-normal `m` for view `wo` (local, `wo.z > 0`).
    fn pdf_m(&self, wo: Vec3, m: Vec3, lambda_o: f32) -> f32 {
        match self.distribution {
            Distribution::Ggx => {
                let g1 = 1.0 / (1.0 + lambda_o);
                g1 * wo.dot(m).max(0.0) * self.d(m) / wo.z
            }
            Distribution::Beckmann => self.d(m) * m.z.max(0.0),
        }
    }

    fn sample_m(&self, wo: Vec3, u: [f32; 2]) -> Vec3 {
        match self.distribution {
            Distribution::Ggx => {
                // Heitz 2018: stretch to the hemisphere configuration, sample the projected
                // visible hemisphere, unstretch.
                let vh = Vec3::new(self.ax * wo.x, self.ay * wo.y, wo.z).normalize();
                let lensq = vh.x * vh.x + vh.y * vh.y;
                let t1 = if lensq > 0.0 {
                    Vec3::new(-vh.y, vh.x, 0.0) / lensq.sqrt()
                } else {
                    Vec3::X
                };
                let t2 = vh.cross(t1);
                let d = concentric_disk(u);
                let s = 0.5 * (1.0 + vh.z);
                let p1 = d.x;
                let p2 = (1.0 - s) * (1.0 - p1 * p1).max(0.0).sqrt() + s * d.y;
                let nh = p1 * t1 + p2 * t2 + (1.0 - p1 * p1 - p2 * p2).max(0.0).sqrt() * vh;
                Vec3::new(self.ax * nh.x, self.ay * nh.y, nh.z.max(0.0)).normalize_or(Vec3::Z)
            }
            Distribution::Beckmann => {
                // Slopes are Gaussian with deviations ax/√2, ay/√2: a radius from an
                // exponential, stretched per axis.
                let r = (-(1.0 - u[0]).max(f32::MIN_POSITIVE).ln()).sqrt();
                let phi = 2.0 * PI * u[1];
                let sx = r * self.ax * phi.cos();
                let sy = r * self.ay * phi.sin();
                Vec3::new(-sx, -sy, 1.0).normalize()
            }
        }
    }

    /// Whether the transmission is a straight pass-through (a delta part).
    fn passes_through(eta: f32) -> bool {
        (eta - 1.0).abs() <= ETA_ONE_EPS
    }

    /// Expected `R + T` at the view angle, using the macro-normal as the micro-normal (the
    /// same heuristic as shadevm's albedo estimate; shadowing is ignored).
    pub fn albedo(&self, wo: Vec3) -> Vec3 {
        match self.oriented(wo) {
            Some((frame, eta)) => {
                let (r, t) = self.interface.split(frame.n.dot(wo), eta);
                r + t
            }
            None => Vec3::ZERO,
        }
    }

    pub fn eval(&self, wo: Vec3, wi: Vec3) -> Value {
        let Some((frame, eta)) = self.oriented(wo) else {
            return Value::ZERO;
        };
        let wo = frame.to_local(wo);
        let wi = frame.to_local(wi);
        if wo.z < COS_MIN || wi.z == 0.0 {
            return Value::ZERO;
        }
        let lambda_o = self.lambda(wo);
        if wi.z > 0.0 {
            let Some(m) = (wo + wi).try_normalize() else {
                return Value::ZERO;
            };
            let cos_om = wo.dot(m);
            if cos_om <= 0.0 {
                return Value::ZERO;
            }
            let (r, t) = self.interface.split(cos_om, eta);
            let p_r = reflect_probability(r, t);
            if r == Vec3::ZERO {
                return Value::ZERO;
            }
            let d = self.d(m);
            let g2 = 1.0 / (1.0 + lambda_o + self.lambda(wi));
            Value {
                fcos: r * (d * g2 / (4.0 * wo.z)),
                pdf: self.pdf_m(wo, m, lambda_o) / (4.0 * cos_om) * p_r,
                transmit: false,
            }
        } else {
            if Self::passes_through(eta) {
                return Value::ZERO;
            }
            // Walter's generalized half-vector, turned to the +z side.
            let ht = -(wo + eta * wi);
            let Some(mut m) = ht.try_normalize() else {
                return Value::ZERO;
            };
            if m.z < 0.0 {
                m = -m;
            }
            let cos_om = wo.dot(m);
            let cos_im = wi.dot(m);
            if cos_om <= 0.0 || cos_im >= 0.0 {
                return Value::ZERO;
            }
            let (r, t) = self.interface.split(cos_om, eta);
            if t == Vec3::ZERO {
                return Value::ZERO;
            }
            let p_t = 1.0 - reflect_probability(r, t);
            let denom = cos_om + eta * cos_im;
            let denom2 = denom * denom;
            if !positive(denom2) {
                return Value::ZERO;
            }
            // dω_m / dω_i.
            let jacobian = eta * eta * -cos_im / denom2;
            let d = self.d(m);
            let g2 = 1.0 / (1.0 + lambda_o + self.lambda(wi));
            Value {
                fcos: t * (d * g2 * cos_om * jacobian / wo.z),
                pdf: self.pdf_m(wo, m, lambda_o) * jacobian * p_t,
                transmit: true,
            }
        }
    }

    pub fn sample(&self, wo_world: Vec3, u: [f32; 3]) -> Option<Sampled> {
        let (frame, eta) = self.oriented(wo_world)?;
        let wo = frame.to_local(wo_world);
        if wo.z < COS_MIN {
            return None;
        }
        let m = self.sample_m(wo, [u[0], u[1]]);
        let cos_om = wo.dot(m);
        if !positive(cos_om) || m.z <= 0.0 {
            return None;
        }
        let (r, t) = self.interface.split(cos_om, eta);
        let p_r = reflect_probability(r, t);
        if u[2] < p_r {
            let wi = reflect(wo, m);
            if wi.z <= 0.0 {
                return None;
            }
            Some(Sampled::Smooth {
                wi: frame.to_world(wi).normalize(),
                transmit: false,
            })
        } else if Self::passes_through(eta) {
            let p_t = 1.0 - p_r;
            if !positive(p_t) {
                return None;
            }
            Some(Sampled::Delta {
                wi: -wo_world,
                weight: t / p_t,
                prob: p_t,
                transmit: true,
            })
        } else {
            let wi = refract(wo, m, eta)?;
            if wi.z >= 0.0 {
                return None;
            }
            Some(Sampled::Smooth {
                wi: frame.to_world(wi).normalize(),
                transmit: true,
            })
        }
    }
}
