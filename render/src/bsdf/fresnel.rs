//! Fresnel terms and the refraction direction, shared by the smooth (delta) and the rough
//! (microfacet) interfaces.
//!
//! An [`Interface`] says how much of the light reaching a (micro)surface at a given angle is
//! reflected (`R`) and how much transmitted (`T`), per channel. The dielectric, conductor and
//! Schlick curves themselves are shadevm's `optics` (testrender's `optics.h`), so that lobe
//! selection in the flattener and scattering here agree.

use super::frame::Frame;
use glam::Vec3;
pub use nodal_shadevm::closure::optics::{
    fresnel_conductor, fresnel_dielectric, fresnel_generalized_schlick,
};

/// Relative indices are kept in `[1/ETA_MAX, ETA_MAX]`: beyond that `eta²` in the Fresnel
/// formula overflows f32 and the interface is a perfect mirror anyway.
pub const ETA_MAX: f32 = 1e4;

/// Below this distance from 1 a refraction does not bend: the transmission is a straight
/// pass-through (a delta even for rough interfaces, whose refraction half-vector degenerates).
pub const ETA_ONE_EPS: f32 = 1e-4;

/// A relative index usable by the formulas: finite, positive, clamped; 0 for "none" (any
/// non-positive or NaN input), which the legacy closures read as "no Fresnel".
pub fn sanitize_eta(eta: f32) -> f32 {
    if eta.is_finite() && eta > 0.0 {
        eta.clamp(1.0 / ETA_MAX, ETA_MAX)
    } else if eta == f32::INFINITY {
        ETA_MAX
    } else {
        0.0
    }
}

/// The transmitted direction of `wo` (unit, pointing away on the `m` side: `wo·m > 0`)
/// through a surface with normal `m` and relative index `eta` = n(far side) / n(wo side).
/// `None` under total internal reflection.
pub fn refract(wo: Vec3, m: Vec3, eta: f32) -> Option<Vec3> {
    let cos_i = wo.dot(m);
    let inv = 1.0 / eta;
    let sin2_t = inv * inv * (1.0 - cos_i * cos_i).max(0.0);
    if sin2_t >= 1.0 {
        return None;
    }
    let cos_t = (1.0 - sin2_t).sqrt();
    Some(-wo * inv + m * (cos_i * inv - cos_t))
}

/// How an interface splits light between reflection and transmission.
#[derive(Copy, Clone, Debug, PartialEq)]
pub enum Interface {
    /// Dielectric Fresnel on the lobe's relative `eta`, `R = r_tint·F`, `T = t_tint·(1 − F)`.
    /// With `fresnel == false` (OSL's `eta == 0`) `F = 1`: everything reflects.
    Dielectric {
        fresnel: bool,
        r_tint: Vec3,
        t_tint: Vec3,
    },
    /// MaterialX `conductor_bsdf`: complex-index Fresnel, no transmission.
    Conductor { n: Vec3, k: Vec3 },
    /// MaterialX `generalized_schlick_bsdf`: `F = lerp(f0, f90, (1 − cos)^exponent)`.
    Schlick {
        f0: Vec3,
        f90: Vec3,
        exponent: f32,
        r_tint: Vec3,
        t_tint: Vec3,
    },
}

impl Interface {
    /// `(R, T)` for light leaving towards `wo` at `cos` = cos(micro-normal, wo) > 0 on the side
    /// where the relative index is `eta`.
    pub fn split(&self, cos: f32, eta: f32) -> (Vec3, Vec3) {
        let cos = cos.clamp(0.0, 1.0);
        match *self {
            Interface::Dielectric {
                fresnel,
                r_tint,
                t_tint,
            } => {
                let f = if fresnel && eta > 0.0 {
                    fresnel_dielectric(cos, eta)
                } else {
                    1.0
                };
                (r_tint * f, t_tint * (1.0 - f))
            }
            Interface::Conductor { n, k } => (fresnel_conductor(cos, n, k), Vec3::ZERO),
            Interface::Schlick {
                f0,
                f90,
                exponent,
                r_tint,
                t_tint,
            } => {
                // Seen from the optically denser side the curve is evaluated at the
                // transmitted angle, which reaches grazing (F = f90) at the critical angle:
                // testrender's `get_fresnel_angle`. Past it nothing can be transmitted.
                let mut tir = false;
                let c = if eta > 0.0 && eta < 1.0 {
                    let c2 = 1.0 - (1.0 - cos * cos) / (eta * eta);
                    tir = c2 <= 0.0;
                    c2.max(0.0).sqrt()
                } else {
                    cos
                };
                let f =
                    fresnel_generalized_schlick(c, f0, f90, exponent).clamp(Vec3::ZERO, Vec3::ONE);
                let t = if tir {
                    Vec3::ZERO
                } else {
                    t_tint * (Vec3::ONE - f)
                };
                (r_tint * f, t)
            }
        }
    }

    /// Whether any transmission is possible at all.
    pub fn transmits(&self) -> bool {
        match *self {
            Interface::Dielectric {
                fresnel, t_tint, ..
            } => fresnel && t_tint != Vec3::ZERO,
            Interface::Conductor { .. } => false,
            Interface::Schlick { t_tint, .. } => t_tint != Vec3::ZERO,
        }
    }

    /// `frame` with `wo` on its +z side and the relative index `eta` seen from there
    /// (inverted from below). An interface that cannot transmit has nothing to do for
    /// light arriving from below its normal.
    pub fn oriented(&self, frame: Frame, eta: f32, wo: Vec3) -> Option<(Frame, f32)> {
        if frame.n.dot(wo) > 0.0 {
            Some((frame, eta))
        } else if self.transmits() {
            Some((frame.flipped(), 1.0 / eta))
        } else {
            None
        }
    }

    /// Whether any reflection is possible at all.
    pub fn reflects(&self) -> bool {
        match *self {
            Interface::Dielectric { r_tint, .. } | Interface::Schlick { r_tint, .. } => {
                r_tint != Vec3::ZERO
            }
            Interface::Conductor { .. } => true,
        }
    }
}

/// The probability of choosing reflection over transmission, in proportion to their summed
/// channels (testrender's `MxMicrofacet`); 1 or 0 when only one side can scatter.
pub fn reflect_probability(r: Vec3, t: Vec3) -> f32 {
    let (sr, st) = (r.element_sum().max(0.0), t.element_sum().max(0.0));
    if st <= 0.0 {
        1.0
    } else if sr <= 0.0 {
        0.0
    } else {
        sr / (sr + st)
    }
}

/// The relative index MaterialX's `generalized_schlick_bsdf` refracts with: from the mean
/// `f0` through `f0 = ((η − 1)/(η + 1))²`, as testrender's `process_medium_closure` does.
pub fn schlick_ior(f0: Vec3) -> f32 {
    let avg = (f0.element_sum() / 3.0).clamp(0.0, 0.99);
    let s = avg.sqrt();
    (1.0 + s) / (1.0 - s)
}
