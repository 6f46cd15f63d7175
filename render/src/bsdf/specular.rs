//! Smooth interfaces: perfect mirror reflection and perfect refraction (delta lobes).
//!
//! OSL's `reflection(N, eta)` and `refraction(N, eta)`, and every microfacet lobe whose
//! roughness is 0, become one [`Smooth`]: the interface's Fresnel split at the view angle
//! gives `R` and `T`; sampling picks one in proportion to their sums, so a lobe that can do
//! both (microfacet `Both`, a transmissive MaterialX dielectric) returns weight `R/p` or
//! `T/(1−p)` and a glass made of `reflection + refraction` picks by Fresnel through the lobe
//! selection instead (weights `F` and `1 − F`, selected with those probabilities).

use glam::Vec3;

use super::frame::{Frame, positive};
use super::fresnel::{ETA_ONE_EPS, Interface, reflect_probability, refract};
use super::lobe::Sampled;

#[derive(Copy, Clone, Debug, PartialEq)]
pub struct Smooth {
    pub frame: Frame,
    pub interface: Interface,
    /// Relative index n(far side) / n(side the normal points to); > 0.
    pub eta: f32,
}

impl Smooth {
    /// The frame with `wo` on its +z side and the index seen from there.
    fn oriented(&self, wo: Vec3) -> Option<(Frame, f32)> {
        self.interface.oriented(self.frame, self.eta, wo)
    }

    /// `R + T` at the view angle: what the lobe returns in expectation.
    pub fn albedo(&self, wo: Vec3) -> Vec3 {
        match self.oriented(wo) {
            Some((frame, eta)) => {
                let (r, t) = self.split(frame.n.dot(wo), eta);
                r + t
            }
            None => Vec3::ZERO,
        }
    }

    fn split(&self, cos: f32, eta: f32) -> (Vec3, Vec3) {
        let (r, mut t) = self.interface.split(cos, eta);
        // The dielectric split can leave a sliver of T under total internal reflection when
        // F rounds below 1; no direction exists there.
        if t != Vec3::ZERO && (eta - 1.0).abs() > ETA_ONE_EPS {
            let sin2 = (1.0 - cos * cos).max(0.0);
            if sin2 >= eta * eta {
                t = Vec3::ZERO;
            }
        }
        (r, t)
    }

    pub fn sample(&self, wo: Vec3, u_choice: f32) -> Option<Sampled> {
        let (frame, eta) = self.oriented(wo)?;
        let cos = frame.n.dot(wo);
        if !positive(cos) {
            // Exactly grazing: the mirror direction is wo itself, no energy is exchanged.
            return None;
        }
        let (r, t) = self.split(cos, eta);
        let p_r = reflect_probability(r, t);
        if r == Vec3::ZERO && t == Vec3::ZERO {
            return None;
        }
        if u_choice < p_r {
            let wi = 2.0 * cos * frame.n - wo;
            Some(Sampled::Delta {
                wi: wi.normalize_or(frame.n),
                weight: r / p_r,
                prob: p_r,
                transmit: false,
            })
        } else {
            let p_t = 1.0 - p_r;
            if !positive(p_t) {
                return None;
            }
            let wi = if (eta - 1.0).abs() <= ETA_ONE_EPS {
                -wo
            } else {
                refract(wo, frame.n, eta)?
            };
            Some(Sampled::Delta {
                wi: wi.normalize_or(-frame.n),
                weight: t / p_t,
                prob: p_t,
                transmit: true,
            })
        }
    }
}
