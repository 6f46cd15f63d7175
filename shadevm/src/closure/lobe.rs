//! The scattering lobes a flattened closure hands to the path tracer, and their albedo
//! estimates.
//!
//! Conventions for the integrator:
//! * Normals and tangents are exactly as the shader passed them: not normalized, not
//!   faceforwarded. The integrator normalizes them and faceforwards against the view as it
//!   needs (OSL shaders usually pass the already forward-facing `N`).
//! * MaterialX roughness parameters are used directly as microfacet alphas, as testrender does
//!   (`MxMicrofacet` hands `roughness_x/_y` to the distribution unchanged).
//! * A colour parameter that scales a lobe linearly (diffuse/translucent/burley/sheen albedo,
//!   `oren_nayar_diffuse_bsdf`'s albedo) is folded into the lobe weight, as testrender folds
//!   `cw * albedo`; tints that only scale part of a lobe (dielectric reflection vs
//!   transmission) stay in the lobe.

use glam::Vec3;

use super::optics::{
    fresnel_conductor, fresnel_dielectric, fresnel_generalized_schlick, sheen_albedo,
};

/// Microfacet normal distribution.
#[derive(Copy, Clone, Debug, PartialEq, Eq, Hash)]
pub enum Distribution {
    Ggx,
    Beckmann,
}

/// Which half of a `microfacet()` lobe is active: OSL's `int refract` argument, 0, 1 or 2 as
/// testrender's `Microfacet<Dist, Refract>` reads it.
#[derive(Copy, Clone, Debug, PartialEq, Eq, Hash)]
pub enum MicrofacetMode {
    Reflect,
    Refract,
    Both,
}

/// Optional thin-film iridescence on the MaterialX microfacet closures (keywords
/// `"thinfilm_thickness"` in nanometres and `"thinfilm_ior"`); thickness 0 means none.
#[derive(Copy, Clone, Debug, PartialEq, Default)]
pub struct ThinFilm {
    pub thickness: f32,
    pub ior: f32,
}

/// One kind of lobe with its parameters.
#[derive(Copy, Clone, Debug, PartialEq)]
pub enum LobeKind {
    /// Lambert (`diffuse`; also `subsurface_bssrdf`'s fallback, see the flattener).
    Diffuse {
        n: Vec3,
    },
    /// Oren–Nayar with roughness `sigma` (`oren_nayar`, `oren_nayar_diffuse_bsdf`).
    /// `energy_compensation` is the MaterialX keyword: testrender then uses Fujii's
    /// energy-compensated form.
    OrenNayar {
        n: Vec3,
        sigma: f32,
        energy_compensation: bool,
    },
    /// Lambert transmission into the hemisphere opposite `n` (`translucent`,
    /// `translucent_bsdf`).
    Translucent {
        n: Vec3,
    },
    /// Disney/Burley diffuse (`burley_diffuse_bsdf`).
    Burley {
        n: Vec3,
        roughness: f32,
    },
    Phong {
        n: Vec3,
        exponent: f32,
    },
    Ward {
        n: Vec3,
        t: Vec3,
        ax: f32,
        ay: f32,
    },
    /// Perfect mirror; `eta == 0` means no Fresnel factor.
    Reflection {
        n: Vec3,
        eta: f32,
    },
    /// Perfect refraction with relative index `eta`, weighted by 1 − Fresnel.
    Refraction {
        n: Vec3,
        eta: f32,
    },
    /// OSL's `microfacet(dist, N, U, xalpha, yalpha, eta, refract)`. `u == 0` or equal alphas
    /// means isotropic (testrender then builds the frame from `n` alone).
    Microfacet {
        distribution: Distribution,
        n: Vec3,
        u: Vec3,
        alpha_x: f32,
        alpha_y: f32,
        eta: f32,
        mode: MicrofacetMode,
    },
    /// MaterialX `dielectric_bsdf`. Transmission is active when `transmission_tint` is not
    /// black.
    Dielectric {
        distribution: Distribution,
        n: Vec3,
        u: Vec3,
        reflection_tint: Vec3,
        transmission_tint: Vec3,
        alpha_x: f32,
        alpha_y: f32,
        ior: f32,
        thin_film: ThinFilm,
    },
    /// MaterialX `conductor_bsdf`, complex index `ior + i·extinction` per channel.
    Conductor {
        distribution: Distribution,
        n: Vec3,
        u: Vec3,
        alpha_x: f32,
        alpha_y: f32,
        ior: Vec3,
        extinction: Vec3,
        thin_film: ThinFilm,
    },
    /// MaterialX `generalized_schlick_bsdf`.
    GeneralizedSchlick {
        distribution: Distribution,
        n: Vec3,
        u: Vec3,
        reflection_tint: Vec3,
        transmission_tint: Vec3,
        alpha_x: f32,
        alpha_y: f32,
        f0: Vec3,
        f90: Vec3,
        exponent: f32,
        thin_film: ThinFilm,
    },
    /// MaterialX `sheen_bsdf` (albedo folded into the weight).
    Sheen {
        n: Vec3,
        roughness: f32,
    },
}

/// A weighted lobe.
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct Lobe {
    pub weight: Vec3,
    pub kind: LobeKind,
}

impl LobeKind {
    /// The shading normal as given.
    pub fn normal(&self) -> Vec3 {
        match *self {
            LobeKind::Diffuse { n }
            | LobeKind::OrenNayar { n, .. }
            | LobeKind::Translucent { n }
            | LobeKind::Burley { n, .. }
            | LobeKind::Phong { n, .. }
            | LobeKind::Ward { n, .. }
            | LobeKind::Reflection { n, .. }
            | LobeKind::Refraction { n, .. }
            | LobeKind::Microfacet { n, .. }
            | LobeKind::Dielectric { n, .. }
            | LobeKind::Conductor { n, .. }
            | LobeKind::GeneralizedSchlick { n, .. }
            | LobeKind::Sheen { n, .. } => n,
        }
    }

    /// A short stable name of the variant, for statistics and tests.
    pub fn name(&self) -> &'static str {
        match self {
            LobeKind::Diffuse { .. } => "diffuse",
            LobeKind::OrenNayar { .. } => "oren_nayar",
            LobeKind::Translucent { .. } => "translucent",
            LobeKind::Burley { .. } => "burley",
            LobeKind::Phong { .. } => "phong",
            LobeKind::Ward { .. } => "ward",
            LobeKind::Reflection { .. } => "reflection",
            LobeKind::Refraction { .. } => "refraction",
            LobeKind::Microfacet { .. } => "microfacet",
            LobeKind::Dielectric { .. } => "dielectric",
            LobeKind::Conductor { .. } => "conductor",
            LobeKind::GeneralizedSchlick { .. } => "generalized_schlick",
            LobeKind::Sheen { .. } => "sheen",
        }
    }

    /// Whether the lobe is a delta distribution (no `eval`, only `sample`).
    pub fn is_singular(&self) -> bool {
        matches!(
            self,
            LobeKind::Reflection { .. } | LobeKind::Refraction { .. }
        )
    }

    /// Estimated directional albedo (fraction of energy the lobe scatters, per channel) for a
    /// view at `cos_no` = cos(normalized n, direction towards the viewer). Used by `layer()`
    /// (the base gets `1 − albedo(top)`) and meant for the integrator's lobe selection
    /// (probability ∝ weight · albedo). Follows testrender's `get_albedo` overrides; lobes
    /// without one are treated as scattering everything (1), as testrender's base `BSDF` does.
    pub fn albedo(&self, cos_no: f32) -> Vec3 {
        match *self {
            LobeKind::Reflection { eta, .. } => Vec3::splat(if cos_no > 0.0 {
                fresnel_dielectric(cos_no, eta)
            } else {
                1.0
            }),
            LobeKind::Refraction { eta, .. } => Vec3::splat(1.0 - fresnel_dielectric(cos_no, eta)),
            LobeKind::Microfacet { eta, mode, .. } => {
                let fr = fresnel_dielectric(cos_no, eta);
                Vec3::splat(match mode {
                    MicrofacetMode::Both => 1.0,
                    MicrofacetMode::Reflect => fr,
                    MicrofacetMode::Refract => 1.0 - fr,
                })
            }
            LobeKind::Dielectric {
                reflection_tint,
                transmission_tint,
                ior,
                ..
            } => {
                if transmission_tint != Vec3::ZERO {
                    Vec3::ONE
                } else {
                    reflection_tint * fresnel_dielectric(cos_no, ior)
                }
            }
            LobeKind::Conductor {
                ior, extinction, ..
            } => fresnel_conductor(cos_no, ior, extinction),
            LobeKind::GeneralizedSchlick {
                reflection_tint,
                transmission_tint,
                f0,
                f90,
                exponent,
                ..
            } => {
                if transmission_tint != Vec3::ZERO {
                    Vec3::ONE
                } else {
                    reflection_tint * fresnel_generalized_schlick(cos_no, f0, f90, exponent)
                }
            }
            LobeKind::Sheen { roughness, .. } => {
                Vec3::splat(sheen_albedo(cos_no, roughness).clamp(0.0, 1.0))
            }
            LobeKind::Diffuse { .. }
            | LobeKind::OrenNayar { .. }
            | LobeKind::Translucent { .. }
            | LobeKind::Burley { .. }
            | LobeKind::Phong { .. }
            | LobeKind::Ward { .. } => Vec3::ONE,
        }
    }
}

impl Lobe {
    /// `weight × kind.albedo(cos_no)`: the lobe's expected contribution, for lobe selection.
    pub fn expected(&self, cos_no: f32) -> Vec3 {
        self.weight * self.kind.albedo(cos_no)
    }
}
