//! BSDF evaluation and importance sampling of flattened OSL closures, for the path tracer.
//!
//! A [`Bsdf`] is built per hit from shadevm's flattened [`Lobe`]s. It evaluates the sum of
//! the lobes and samples one of them, chosen in proportion to `weight × albedo estimate`;
//! the value and pdf it reports for a sampled direction are those of the whole mixture, so a
//! sample's weight is always `eval.f / eval.pdf` (one-sample MIS over the lobes, as
//! testrender's `CompositeBSDF`).
//!
//! Conventions (all vectors world space, unit length):
//! * `wo` points from the surface towards the viewer, `wi` towards the light.
//! * `ng` is the geometric normal turned to `wo`'s side (the caller flips it; a wrong one is
//!   flipped here, a degenerate one replaced by `wo`).
//! * Lobe normals are normalized and faceforwarded against `ng` (testrender hands shaders a
//!   forward-facing `N`); a zero-length or non-finite normal becomes `ng`. Tangents are made
//!   orthogonal to the normal; a degenerate tangent gives an isotropic frame.
//! * Indices: the OSL closures' `eta` is the relative index n(inside)/n(outside) as the shader
//!   chose it (OSL shaders invert it with `backfacing()`); `eta == 0` means no Fresnel
//!   (reflection: F = 1, refraction: black). When `wo` is below a transmitting lobe's
//!   (faceforwarded) normal — only possible with bent shading normals — the lobe sees the
//!   interface from the other side and uses `1/eta`, as testrender's `fresnel_refraction`.
//!   MaterialX `ior` is absolute: [`Bsdf::with_backfacing`] inverts it for hits from inside,
//!   as testrender's `process_medium_closure`.
//! * A lobe's contribution counts only when `wi` is on the side of `ng` it scatters to
//!   (reflection above, transmission below): bent shading normals then cannot leak light
//!   through the surface. `eval` and `sample` apply the same rule, so they stay consistent.
//! * Delta lobes (perfect reflection/refraction, and any microfacet lobe with roughness 0)
//!   contribute nothing to `eval`; `sample` returns them with `delta: true`, the weight
//!   `lobe weight × Fresnel / probability` and `pdf` = the discrete probability of that
//!   choice (finite, so MIS code never meets infinities).
//! * Thin-film iridescence on the MaterialX lobes is ignored.
//!
//! Modules: [`frame`] (shading frames, normal clean-up), [`sampling`] (warps), [`fresnel`]
//! (Fresnel terms, refraction, interfaces), [`diffuse`], [`glossy`] (Phong, Ward),
//! [`microfacet`] (GGX, Beckmann), [`specular`] (delta lobes), [`sheen`], [`lobe`]
//! (preparation and dispatch).

pub mod diffuse;
pub mod frame;
pub mod fresnel;
pub mod glossy;
pub mod lobe;
pub mod microfacet;
pub mod sampling;
pub mod sheen;
pub mod specular;

use glam::Vec3;
use nodal_shadevm::closure::Lobe;

use frame::{normalize_or, positive};
use lobe::{Class, Prepared, Sampled};

/// What kind of scattering produced a sample, for ray types and ray-depth limits.
#[derive(Copy, Clone, Debug, PartialEq, Eq, Hash)]
pub enum SampleKind {
    /// Diffuse reflection (Lambert, Oren–Nayar, Burley, sheen).
    Diffuse,
    /// Diffuse transmission (translucent).
    DiffuseTransmission,
    /// Rough reflection (microfacet, Phong, Ward).
    Glossy,
    /// Rough refraction (microfacet transmission).
    GlossyTransmission,
    /// Perfect mirror reflection (delta).
    Reflection,
    /// Perfect refraction or straight pass-through (delta).
    Refraction,
}

/// NSI's `maximumraydepth.*` buckets.
#[derive(Copy, Clone, Debug, PartialEq, Eq, Hash)]
pub enum RayDepth {
    Diffuse,
    Reflection,
    Refraction,
}

impl SampleKind {
    fn new(class: Class, transmit: bool) -> SampleKind {
        match (class, transmit) {
            (Class::Diffuse, false) => SampleKind::Diffuse,
            (Class::Diffuse, true) => SampleKind::DiffuseTransmission,
            (Class::Glossy, false) => SampleKind::Glossy,
            (Class::Glossy, true) => SampleKind::GlossyTransmission,
            (Class::Specular, false) => SampleKind::Reflection,
            (Class::Specular, true) => SampleKind::Refraction,
        }
    }

    /// Whether `wi` is on the far side of the surface.
    pub fn is_transmission(self) -> bool {
        matches!(
            self,
            SampleKind::DiffuseTransmission
                | SampleKind::GlossyTransmission
                | SampleKind::Refraction
        )
    }

    /// Which ray-depth limit the continued ray counts against: diffuse (reflected or
    /// transmitted), reflection (glossy or mirror), refraction (rough or perfect).
    pub fn depth(self) -> RayDepth {
        match self {
            SampleKind::Diffuse | SampleKind::DiffuseTransmission => RayDepth::Diffuse,
            SampleKind::Glossy | SampleKind::Reflection => RayDepth::Reflection,
            SampleKind::GlossyTransmission | SampleKind::Refraction => RayDepth::Refraction,
        }
    }
}

/// One sampled direction.
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct BsdfSample {
    pub wi: Vec3,
    /// `f·|cos θi| / pdf` for continuous lobes; `weight × Fresnel / probability` for deltas.
    pub weight: Vec3,
    /// Solid-angle pdf of the mixture at `wi` (continuous), or the discrete probability of
    /// the delta branch (`delta: true`).
    pub pdf: f32,
    pub delta: bool,
    pub kind: SampleKind,
}

#[derive(Copy, Clone, Debug)]
struct Entry {
    weight: Vec3,
    lobe: Prepared,
    /// Selection probability (sums to 1 over the entries when any can be sampled).
    prob: f32,
}

/// The scattering function at one hit.
#[derive(Clone, Debug, Default)]
pub struct Bsdf {
    entries: Vec<Entry>,
    ng: Vec3,
}

/// Continuous lobes keep at least this fraction of their weight in the selection, so one
/// whose albedo estimate is 0 at this view (a Schlick lobe with `f0 = 0` seen head-on) is
/// still sampled where it does reflect. Delta lobes with estimate 0 scatter nothing.
const MIN_ALBEDO: f32 = 1e-3;

impl Bsdf {
    /// From flattened lobes at a hit with geometric normal `ng` facing `wo`'s side. MaterialX
    /// indices are taken as seen from outside; see [`Bsdf::with_backfacing`].
    pub fn new(lobes: &[Lobe], ng: Vec3, wo: Vec3) -> Bsdf {
        Bsdf::with_backfacing(lobes, ng, wo, false)
    }

    /// As [`Bsdf::new`], with `backfacing` = the ray hit the back of the surface (OSL's
    /// `backfacing()`): the MaterialX lobes' absolute `ior` becomes `1/ior`.
    pub fn with_backfacing(lobes: &[Lobe], ng: Vec3, wo: Vec3, backfacing: bool) -> Bsdf {
        let mut bsdf = Bsdf::default();
        bsdf.rebuild(lobes, ng, wo, backfacing);
        bsdf
    }

    /// Rebuilds in place, keeping the allocation (one `Bsdf` per thread).
    pub fn rebuild(&mut self, lobes: &[Lobe], ng: Vec3, wo: Vec3, backfacing: bool) {
        self.entries.clear();
        let wo = normalize_or(wo, Vec3::Z);
        let ng = normalize_or(ng, wo);
        self.ng = if ng.dot(wo) < 0.0 { -ng } else { ng };
        let mut total = 0.0;
        for l in lobes {
            let weight = l.weight;
            if !weight.is_finite() || weight.max_element() <= 0.0 {
                continue;
            }
            let weight = weight.max(Vec3::ZERO);
            let lobe = Prepared::new(&l.kind, self.ng, backfacing);
            let albedo = lobe.albedo(wo).max(Vec3::ZERO);
            let mut score = (weight * albedo).element_sum();
            if !lobe.is_delta() {
                score = score.max(MIN_ALBEDO * weight.element_sum());
            }
            let prob = if score.is_finite() { score } else { 0.0 };
            total += prob;
            self.entries.push(Entry { weight, lobe, prob });
        }
        if total > 0.0 {
            for e in &mut self.entries {
                e.prob /= total;
            }
        }
    }

    /// No lobe can scatter.
    pub fn is_empty(&self) -> bool {
        self.entries.iter().all(|e| e.prob <= 0.0)
    }

    /// The geometric normal used (unit, on `wo`'s side).
    pub fn ng(&self) -> Vec3 {
        self.ng
    }

    /// The selection probability of each input lobe that was kept (lobes with zero or
    /// non-finite weight are dropped), in input order; for tests and statistics.
    pub fn selection_probabilities(&self) -> Vec<f32> {
        self.entries.iter().map(|e| e.prob).collect()
    }

    /// Whether `wi` lies on the side of the geometric normal the contribution scatters to.
    fn same_side(&self, wi: Vec3, transmit: bool) -> bool {
        let c = wi.dot(self.ng);
        if transmit { c < 0.0 } else { c > 0.0 }
    }

    /// `(Σ weight·f·|cos θi|, Σ prob·pdf)` over the lobes. Delta lobes contribute nothing.
    pub fn eval(&self, wo: Vec3, wi: Vec3) -> (Vec3, f32) {
        let mut f = Vec3::ZERO;
        let mut pdf = 0.0;
        for e in &self.entries {
            let v = e.lobe.eval(wo, wi);
            if v.pdf > 0.0 && self.same_side(wi, v.transmit) {
                f += e.weight * v.fcos;
                pdf += e.prob * v.pdf;
            }
        }
        if f.is_finite() && pdf.is_finite() {
            (f.max(Vec3::ZERO), pdf)
        } else {
            (Vec3::ZERO, 0.0)
        }
    }

    /// Samples a direction: `u[0]` picks the lobe (and is reused, rescaled, by it), `u[1]`
    /// and `u[2]` drive the lobe. `None` when nothing scatters (or the sample was lost below
    /// the horizon).
    pub fn sample(&self, wo: Vec3, u: [f32; 3]) -> Option<BsdfSample> {
        let (index, u0) = self.pick(u[0])?;
        let entry = &self.entries[index];
        match entry.lobe.sample(wo, [u0, u[1], u[2]])? {
            Sampled::Delta {
                wi,
                weight,
                prob,
                transmit,
            } => {
                if !self.same_side(wi, transmit) {
                    return None;
                }
                let pdf = entry.prob * prob;
                let weight = entry.weight * weight / entry.prob;
                (pdf > 0.0 && weight.is_finite() && wi.is_finite()).then_some(BsdfSample {
                    wi,
                    weight: weight.max(Vec3::ZERO),
                    pdf,
                    delta: true,
                    kind: SampleKind::new(Class::Specular, transmit),
                })
            }
            Sampled::Smooth { wi, transmit } => {
                // The sampling lobe must itself have density there, or the mixture's pdf
                // would count directions this branch never returns.
                let own = entry.lobe.eval(wo, wi);
                if !positive(own.pdf) || !self.same_side(wi, own.transmit) {
                    return None;
                }
                let (f, pdf) = self.eval(wo, wi);
                if !positive(pdf) {
                    return None;
                }
                let weight = f / pdf;
                weight.is_finite().then_some(BsdfSample {
                    wi,
                    weight,
                    pdf,
                    delta: false,
                    kind: SampleKind::new(entry.lobe.class(), transmit),
                })
            }
        }
    }

    /// The lobe `u` selects, and `u` rescaled to `[0, 1)` within its interval.
    fn pick(&self, u: f32) -> Option<(usize, f32)> {
        let mut acc = 0.0;
        let mut last = None;
        for (i, e) in self.entries.iter().enumerate() {
            if e.prob <= 0.0 {
                continue;
            }
            if u < acc + e.prob {
                return Some((i, ((u - acc) / e.prob).clamp(0.0, 0.99999994)));
            }
            acc += e.prob;
            last = Some(i);
        }
        // Rounding left `u` past the last interval.
        last.map(|i| (i, 0.99999994))
    }
}
