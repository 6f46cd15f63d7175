//! One prepared lobe: the shadevm [`LobeKind`] turned into the evaluable form (unit normals,
//! frames, clamped parameters, the Fresnel interface), and the dispatch over lobe types.

use glam::Vec3;
use nodal_shadevm::closure::{Distribution, LobeKind, MicrofacetMode};

use super::diffuse::{Diffuse, DiffuseModel};
use super::frame::{Frame, prepare_normal};
use super::fresnel::{Interface, sanitize_eta, schlick_ior};
use super::glossy::{Phong, Ward};
use super::microfacet::{ALPHA_MAX, ALPHA_MIN, Microfacet};
use super::sheen::Sheen;
use super::specular::Smooth;

/// A lobe's value at one pair of directions: `f·|cos θi|`, the pdf of its own sampling
/// routine there, and whether `wi` crossed the surface.
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct Value {
    pub fcos: Vec3,
    pub pdf: f32,
    pub transmit: bool,
}

impl Value {
    pub const ZERO: Value = Value {
        fcos: Vec3::ZERO,
        pdf: 0.0,
        transmit: false,
    };
}

/// What a lobe's sampling routine produced.
#[derive(Copy, Clone, Debug, PartialEq)]
pub enum Sampled {
    /// A direction of a continuous lobe; its value and pdf come from `eval`.
    Smooth { wi: Vec3, transmit: bool },
    /// A delta direction: `weight` is the throughput (value / `prob`), `prob` the discrete
    /// probability of this branch within the lobe.
    Delta {
        wi: Vec3,
        weight: Vec3,
        prob: f32,
        transmit: bool,
    },
}

/// What the sample counts as for ray-depth limits.
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub enum Class {
    Diffuse,
    Glossy,
    Specular,
}

#[derive(Copy, Clone, Debug, PartialEq)]
pub enum Prepared {
    Diffuse(Diffuse),
    Phong(Phong),
    Ward(Ward),
    Sheen(Sheen),
    Microfacet(Microfacet),
    Smooth(Smooth),
}

/// A finite value in `[lo, hi]`; NaN maps to `lo`.
fn clamp_finite(x: f32, lo: f32, hi: f32) -> f32 {
    if x.is_nan() { lo } else { x.clamp(lo, hi) }
}

/// A colour with NaNs zeroed and negatives clamped: tints and Fresnel inputs.
fn clean(c: Vec3) -> Vec3 {
    Vec3::from_array(c.to_array().map(|x| clamp_finite(x, 0.0, f32::MAX)))
}

/// A rough interface, or the smooth one it becomes at zero roughness.
fn interface_lobe(
    distribution: Distribution,
    n: Vec3,
    u: Vec3,
    alpha: (f32, f32),
    interface: Interface,
    eta: f32,
) -> Prepared {
    let ax = clamp_finite(alpha.0.abs(), 0.0, ALPHA_MAX);
    let ay = clamp_finite(alpha.1.abs(), 0.0, ALPHA_MAX);
    // A refraction needs a positive index; "no index" transmits straight on.
    let eta = if eta > 0.0 { eta } else { 1.0 };
    if ax.max(ay) < ALPHA_MIN {
        return Prepared::Smooth(Smooth {
            frame: Frame::from_normal(n),
            interface,
            eta,
        });
    }
    // testrender: no tangent, or equal alphas, means an isotropic frame from N alone.
    let frame = if u == Vec3::ZERO || ax == ay {
        Frame::from_normal(n)
    } else {
        Frame::from_normal_tangent(n, u)
    };
    Prepared::Microfacet(Microfacet {
        distribution,
        frame,
        ax: ax.max(ALPHA_MIN),
        ay: ay.max(ALPHA_MIN),
        interface,
        eta,
    })
}

impl Prepared {
    /// Prepares `kind` at a hit whose unit geometric normal `ng` faces the viewer.
    /// `backfacing` inverts the MaterialX (absolute) indices, as testrender does for hits
    /// from inside; thin films are ignored.
    pub fn new(kind: &LobeKind, ng: Vec3, backfacing: bool) -> Prepared {
        let mx_eta = |ior: f32| {
            let eta = sanitize_eta(ior);
            if backfacing && eta > 0.0 {
                1.0 / eta
            } else {
                eta
            }
        };
        match *kind {
            LobeKind::Diffuse { n } => Prepared::Diffuse(Diffuse {
                frame: Frame::from_normal(prepare_normal(n, ng)),
                model: DiffuseModel::Lambert,
                transmit: false,
            }),
            LobeKind::Translucent { n } => Prepared::Diffuse(Diffuse {
                frame: Frame::from_normal(-prepare_normal(n, ng)),
                model: DiffuseModel::Lambert,
                transmit: true,
            }),
            LobeKind::OrenNayar {
                n,
                sigma,
                energy_compensation,
            } => Prepared::Diffuse(Diffuse {
                frame: Frame::from_normal(prepare_normal(n, ng)),
                model: if energy_compensation {
                    DiffuseModel::OrenNayarFon {
                        sigma: clamp_finite(sigma, 0.0, 1.0),
                    }
                } else {
                    DiffuseModel::oren_nayar(clamp_finite(sigma.abs(), 0.0, 1e3))
                },
                transmit: false,
            }),
            LobeKind::Burley { n, roughness } => Prepared::Diffuse(Diffuse {
                frame: Frame::from_normal(prepare_normal(n, ng)),
                model: DiffuseModel::Burley {
                    roughness: clamp_finite(roughness, 0.0, 1.0),
                },
                transmit: false,
            }),
            LobeKind::Phong { n, exponent } => Prepared::Phong(Phong {
                frame: Frame::from_normal(prepare_normal(n, ng)),
                exponent: clamp_finite(exponent, 0.0, 1e6),
            }),
            LobeKind::Ward { n, t, ax, ay } => {
                let n = prepare_normal(n, ng);
                let ax = clamp_finite(ax.abs(), 0.0, ALPHA_MAX);
                let ay = clamp_finite(ay.abs(), 0.0, ALPHA_MAX);
                if ax.max(ay) < ALPHA_MIN {
                    // A Ward lobe without roughness is a mirror without Fresnel.
                    return Prepared::Smooth(Smooth {
                        frame: Frame::from_normal(n),
                        interface: Interface::Dielectric {
                            fresnel: false,
                            r_tint: Vec3::ONE,
                            t_tint: Vec3::ZERO,
                        },
                        eta: 1.0,
                    });
                }
                Prepared::Ward(Ward {
                    frame: Frame::from_normal_tangent(n, t),
                    ax: ax.max(ALPHA_MIN),
                    ay: ay.max(ALPHA_MIN),
                })
            }
            LobeKind::Sheen { n, roughness } => Prepared::Sheen(Sheen {
                frame: Frame::from_normal(prepare_normal(n, ng)),
                roughness: clamp_finite(roughness, 0.005, 1.0),
            }),
            LobeKind::Reflection { n, eta } => {
                let eta = sanitize_eta(eta);
                Prepared::Smooth(Smooth {
                    frame: Frame::from_normal(prepare_normal(n, ng)),
                    interface: Interface::Dielectric {
                        fresnel: eta > 0.0,
                        r_tint: Vec3::ONE,
                        t_tint: Vec3::ZERO,
                    },
                    eta: if eta > 0.0 { eta } else { 1.0 },
                })
            }
            LobeKind::Refraction { n, eta } => {
                let eta = sanitize_eta(eta);
                Prepared::Smooth(Smooth {
                    frame: Frame::from_normal(prepare_normal(n, ng)),
                    interface: Interface::Dielectric {
                        fresnel: eta > 0.0,
                        r_tint: Vec3::ZERO,
                        t_tint: Vec3::ONE,
                    },
                    eta: if eta > 0.0 { eta } else { 1.0 },
                })
            }
            LobeKind::Microfacet {
                distribution,
                n,
                u,
                alpha_x,
                alpha_y,
                eta,
                mode,
            } => {
                let eta = sanitize_eta(eta);
                let (r, t) = match mode {
                    MicrofacetMode::Reflect => (Vec3::ONE, Vec3::ZERO),
                    MicrofacetMode::Refract => (Vec3::ZERO, Vec3::ONE),
                    MicrofacetMode::Both => (Vec3::ONE, Vec3::ONE),
                };
                let interface = Interface::Dielectric {
                    fresnel: eta > 0.0,
                    r_tint: r,
                    t_tint: t,
                };
                interface_lobe(
                    distribution,
                    prepare_normal(n, ng),
                    u,
                    (alpha_x, alpha_y),
                    interface,
                    eta,
                )
            }
            LobeKind::Dielectric {
                distribution,
                n,
                u,
                reflection_tint,
                transmission_tint,
                alpha_x,
                alpha_y,
                ior,
                thin_film: _,
            } => {
                let eta = mx_eta(ior);
                let interface = Interface::Dielectric {
                    fresnel: eta > 0.0,
                    r_tint: clean(reflection_tint),
                    t_tint: clean(transmission_tint),
                };
                interface_lobe(
                    distribution,
                    prepare_normal(n, ng),
                    u,
                    (alpha_x, alpha_y),
                    interface,
                    eta,
                )
            }
            LobeKind::Conductor {
                distribution,
                n,
                u,
                alpha_x,
                alpha_y,
                ior,
                extinction,
                thin_film: _,
            } => interface_lobe(
                distribution,
                prepare_normal(n, ng),
                u,
                (alpha_x, alpha_y),
                Interface::Conductor {
                    n: clean(ior),
                    k: clean(extinction),
                },
                1.0,
            ),
            LobeKind::GeneralizedSchlick {
                distribution,
                n,
                u,
                reflection_tint,
                transmission_tint,
                alpha_x,
                alpha_y,
                f0,
                f90,
                exponent,
                thin_film: _,
            } => {
                let f0 = clean(f0).min(Vec3::ONE);
                let eta = mx_eta(schlick_ior(f0));
                interface_lobe(
                    distribution,
                    prepare_normal(n, ng),
                    u,
                    (alpha_x, alpha_y),
                    Interface::Schlick {
                        f0,
                        f90: clean(f90).min(Vec3::ONE),
                        exponent: clamp_finite(exponent, 0.0, 1e3),
                        r_tint: clean(reflection_tint),
                        t_tint: clean(transmission_tint),
                    },
                    eta,
                )
            }
        }
    }

    /// The lobe's normal after preparation (for translucent, the far side's).
    pub fn normal(&self) -> Vec3 {
        match self {
            Prepared::Diffuse(l) => l.frame.n,
            Prepared::Phong(l) => l.frame.n,
            Prepared::Ward(l) => l.frame.n,
            Prepared::Sheen(l) => l.frame.n,
            Prepared::Microfacet(l) => l.frame.n,
            Prepared::Smooth(l) => l.frame.n,
        }
    }

    pub fn class(&self) -> Class {
        match self {
            Prepared::Diffuse(_) | Prepared::Sheen(_) => Class::Diffuse,
            Prepared::Phong(_) | Prepared::Ward(_) | Prepared::Microfacet(_) => Class::Glossy,
            Prepared::Smooth(_) => Class::Specular,
        }
    }

    /// Whether the lobe is entirely a delta distribution.
    pub fn is_delta(&self) -> bool {
        matches!(self, Prepared::Smooth(_))
    }

    /// Estimated albedo for a view `wo`, for lobe selection.
    pub fn albedo(&self, wo: Vec3) -> Vec3 {
        match self {
            Prepared::Sheen(l) => Vec3::splat(
                nodal_shadevm::closure::optics::sheen_albedo(l.frame.n.dot(wo), l.roughness)
                    .clamp(0.0, 1.0),
            ),
            Prepared::Microfacet(l) => l.albedo(wo),
            Prepared::Smooth(l) => l.albedo(wo),
            Prepared::Diffuse(_) | Prepared::Phong(_) | Prepared::Ward(_) => Vec3::ONE,
        }
    }

    pub fn eval(&self, wo: Vec3, wi: Vec3) -> Value {
        match self {
            Prepared::Diffuse(l) => l.eval(wo, wi),
            Prepared::Phong(l) => l.eval(wo, wi),
            Prepared::Ward(l) => l.eval(wo, wi),
            Prepared::Sheen(l) => l.eval(wo, wi),
            Prepared::Microfacet(l) => l.eval(wo, wi),
            Prepared::Smooth(_) => Value::ZERO,
        }
    }

    pub fn sample(&self, wo: Vec3, u: [f32; 3]) -> Option<Sampled> {
        match self {
            Prepared::Diffuse(l) => l.sample([u[0], u[1]]),
            Prepared::Phong(l) => l.sample(wo, [u[0], u[1]]),
            Prepared::Ward(l) => l.sample(wo, [u[0], u[1]]),
            Prepared::Sheen(l) => l.sample([u[0], u[1]]),
            Prepared::Microfacet(l) => l.sample(wo, u),
            Prepared::Smooth(l) => l.sample(wo, u[2]),
        }
    }
}
