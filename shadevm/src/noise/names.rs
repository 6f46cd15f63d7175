//! The noise names of OSL's `noise("name", ...)` and `pnoise("name", ...)`, resolved the way
//! OSL resolves them.
//!
//! OSL has two resolvers. When the name is a constant, the code generator picks the
//! function (`llvm_gen_noise`); when it is only known at run time, `GenericNoise` and
//! `GenericPNoise` match it on every call. They accept different sets (a runtime
//! `"cellnoise"` is an error, a constant `"null"` is one), and [`NameSource`] selects which
//! one to follow.

use std::fmt;

use super::{Domain, Vector};
use super::{
    cellnoise, hashnoise, noise, pcellnoise, phashnoise, pnoise, psnoise, simplex, snoise,
    usimplex, vcellnoise, vhashnoise, vnoise, vpcellnoise, vphashnoise, vpnoise, vpsnoise,
    vsimplex, vsnoise, vusimplex,
};
use crate::noise::dual::Scalar;

/// A noise function chosen by name.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum NoiseKind {
    /// Signed Perlin noise, about [-1, 1]: "perlin", "snoise".
    Perlin,
    /// Unsigned Perlin noise, [0, 1]: "uperlin", "noise".
    UPerlin,
    /// "cell", "cellnoise".
    Cell,
    /// "hash", "hashnoise".
    Hash,
    /// Signed simplex noise: "simplex".
    Simplex,
    /// Unsigned simplex noise: "usimplex".
    USimplex,
    /// Constant 0, a runtime-only name ("null") meant for profiling.
    Null,
    /// Constant 0.5 ("unull").
    UNull,
}

/// Whether the name was a constant in the shader (resolved once, as OSL's code generator
/// does) or a value computed at run time.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum NameSource {
    Constant,
    Runtime,
}

/// A name OSL would not evaluate.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum NoiseError {
    /// OSL reports it as an unknown noise type.
    Unknown { name: String, periodic: bool },
    /// OSL knows it but Nodal does not implement it (Gabor noise).
    Unsupported { name: String, periodic: bool },
}

impl fmt::Display for NoiseError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let (name, periodic, what) = match self {
            NoiseError::Unknown { name, periodic } => (name, *periodic, "is unknown"),
            NoiseError::Unsupported { name, periodic } => (name, *periodic, "is not supported"),
        };
        let p = if periodic { "periodic " } else { "" };
        write!(f, "{p}noise type \"{name}\" {what}")
    }
}

impl std::error::Error for NoiseError {}

impl NoiseKind {
    /// The noise `name` selects, for `noise` (`periodic == false`) or `pnoise`.
    pub fn resolve(name: &str, periodic: bool, source: NameSource) -> Result<Self, NoiseError> {
        use NoiseKind::*;
        let kind = match (source, periodic, name) {
            // The code generator: `pnoise`/`psnoise` are names too, simplex has no periodic
            // form.
            (NameSource::Constant, _, "perlin" | "snoise" | "psnoise") => Some(Perlin),
            (NameSource::Constant, _, "uperlin" | "noise" | "pnoise") => Some(UPerlin),
            (NameSource::Constant, _, "cell" | "cellnoise") => Some(Cell),
            (NameSource::Constant, _, "hash" | "hashnoise") => Some(Hash),
            (NameSource::Constant, false, "simplex") => Some(Simplex),
            (NameSource::Constant, false, "usimplex") => Some(USimplex),
            // GenericNoise and GenericPNoise.
            (NameSource::Runtime, _, "perlin" | "snoise") => Some(Perlin),
            (NameSource::Runtime, _, "uperlin" | "noise") => Some(UPerlin),
            (NameSource::Runtime, _, "cell") => Some(Cell),
            (NameSource::Runtime, _, "hash") => Some(Hash),
            (NameSource::Runtime, false, "simplex" | "simplexnoise") => Some(Simplex),
            (NameSource::Runtime, false, "usimplex" | "usimplexnoise") => Some(USimplex),
            (NameSource::Runtime, false, "null") => Some(Null),
            (NameSource::Runtime, false, "unull") => Some(UNull),
            (_, _, "gabor") => {
                return Err(NoiseError::Unsupported {
                    name: name.into(),
                    periodic,
                });
            }
            _ => None,
        };
        kind.ok_or_else(|| NoiseError::Unknown {
            name: name.into(),
            periodic,
        })
    }

    /// The canonical OSL name.
    pub fn name(self) -> &'static str {
        match self {
            NoiseKind::Perlin => "perlin",
            NoiseKind::UPerlin => "uperlin",
            NoiseKind::Cell => "cell",
            NoiseKind::Hash => "hash",
            NoiseKind::Simplex => "simplex",
            NoiseKind::USimplex => "usimplex",
            NoiseKind::Null => "null",
            NoiseKind::UNull => "unull",
        }
    }

    /// Float-valued noise at `p`; derivatives follow when `p` carries them (zero for cell
    /// and hash noise, as in OSL).
    pub fn eval<D: Domain>(self, p: D) -> D::Value {
        match self {
            NoiseKind::Perlin => snoise(p),
            NoiseKind::UPerlin => noise(p),
            NoiseKind::Cell => cellnoise(p),
            NoiseKind::Hash => hashnoise(p),
            NoiseKind::Simplex => simplex(p),
            NoiseKind::USimplex => usimplex(p),
            NoiseKind::Null => D::Value::constant(0.0),
            NoiseKind::UNull => D::Value::constant(0.5),
        }
    }

    /// Vector-valued (colour, point, vector) noise at `p`.
    pub fn eval_vector<D: Domain>(self, p: D) -> Vector<D> {
        let c = |v: f32| D::Value::vector([D::Value::constant(v); 3]);
        match self {
            NoiseKind::Perlin => vsnoise(p),
            NoiseKind::UPerlin => vnoise(p),
            NoiseKind::Cell => vcellnoise(p),
            NoiseKind::Hash => vhashnoise(p),
            NoiseKind::Simplex => vsimplex(p),
            NoiseKind::USimplex => vusimplex(p),
            NoiseKind::Null => c(0.0),
            NoiseKind::UNull => c(0.5),
        }
    }

    /// Periodic float-valued noise. Only Perlin, cell and hash noise have periodic forms.
    pub fn eval_periodic<D: Domain>(self, p: D, period: D::Period) -> Result<D::Value, NoiseError> {
        Ok(match self {
            NoiseKind::Perlin => psnoise(p, period),
            NoiseKind::UPerlin => pnoise(p, period),
            NoiseKind::Cell => pcellnoise(p, period),
            NoiseKind::Hash => phashnoise(p, period),
            _ => return Err(self.no_periodic_form()),
        })
    }

    /// Periodic vector-valued noise.
    pub fn eval_periodic_vector<D: Domain>(
        self,
        p: D,
        period: D::Period,
    ) -> Result<Vector<D>, NoiseError> {
        Ok(match self {
            NoiseKind::Perlin => vpsnoise(p, period),
            NoiseKind::UPerlin => vpnoise(p, period),
            NoiseKind::Cell => vpcellnoise(p, period),
            NoiseKind::Hash => vphashnoise(p, period),
            _ => return Err(self.no_periodic_form()),
        })
    }

    fn no_periodic_form(self) -> NoiseError {
        NoiseError::Unknown {
            name: self.name().into(),
            periodic: true,
        }
    }
}

/// `noise("name", p)` with a constant name, float result.
pub fn noise_by_name<D: Domain>(name: &str, p: D) -> Result<D::Value, NoiseError> {
    Ok(NoiseKind::resolve(name, false, NameSource::Constant)?.eval(p))
}

/// `noise("name", p)` with a constant name, vector result.
pub fn vnoise_by_name<D: Domain>(name: &str, p: D) -> Result<Vector<D>, NoiseError> {
    Ok(NoiseKind::resolve(name, false, NameSource::Constant)?.eval_vector(p))
}

/// `pnoise("name", p, period)` with a constant name, float result.
pub fn pnoise_by_name<D: Domain>(
    name: &str,
    p: D,
    period: D::Period,
) -> Result<D::Value, NoiseError> {
    NoiseKind::resolve(name, true, NameSource::Constant)?.eval_periodic(p, period)
}

/// `pnoise("name", p, period)` with a constant name, vector result.
pub fn vpnoise_by_name<D: Domain>(
    name: &str,
    p: D,
    period: D::Period,
) -> Result<Vector<D>, NoiseError> {
    NoiseKind::resolve(name, true, NameSource::Constant)?.eval_periodic_vector(p, period)
}

#[cfg(test)]
mod tests {
    use super::*;
    use NameSource::*;
    use NoiseKind::*;

    #[test]
    fn constant_names_follow_the_code_generator() {
        let ok = |n, p| NoiseKind::resolve(n, p, Constant);
        for (name, kind) in [
            ("perlin", Perlin),
            ("snoise", Perlin),
            ("uperlin", UPerlin),
            ("noise", UPerlin),
            ("cell", Cell),
            ("cellnoise", Cell),
            ("hash", Hash),
            ("hashnoise", Hash),
        ] {
            assert_eq!(ok(name, false), Ok(kind), "{name}");
            assert_eq!(ok(name, true), Ok(kind), "periodic {name}");
        }
        assert_eq!(ok("psnoise", true), Ok(Perlin));
        assert_eq!(ok("pnoise", false), Ok(UPerlin));
        assert_eq!(ok("simplex", false), Ok(Simplex));
        assert_eq!(ok("usimplex", false), Ok(USimplex));
        let unknown = |n: &str, periodic| {
            Err(NoiseError::Unknown {
                name: n.into(),
                periodic,
            })
        };
        assert_eq!(ok("simplex", true), unknown("simplex", true));
        assert_eq!(ok("usimplex", true), unknown("usimplex", true));
        assert_eq!(ok("simplexnoise", false), unknown("simplexnoise", false));
        assert_eq!(ok("null", false), unknown("null", false));
        assert_eq!(ok("Perlin", false), unknown("Perlin", false));
        assert_eq!(
            ok("gabor", false),
            Err(NoiseError::Unsupported {
                name: "gabor".into(),
                periodic: false
            })
        );
    }

    #[test]
    fn runtime_names_follow_generic_noise() {
        let ok = |n, p| NoiseKind::resolve(n, p, Runtime);
        assert_eq!(ok("simplexnoise", false), Ok(Simplex));
        assert_eq!(ok("usimplexnoise", false), Ok(USimplex));
        assert_eq!(ok("null", false), Ok(Null));
        assert_eq!(ok("unull", false), Ok(UNull));
        assert_eq!(ok("hash", true), Ok(Hash));
        assert_eq!(ok("cell", true), Ok(Cell));
        for name in ["cellnoise", "hashnoise", "pnoise", "psnoise"] {
            assert!(
                matches!(ok(name, false), Err(NoiseError::Unknown { .. })),
                "{name}"
            );
        }
        for name in ["simplex", "usimplex", "null", "unull"] {
            assert!(
                matches!(ok(name, true), Err(NoiseError::Unknown { .. })),
                "{name}"
            );
        }
        assert!(matches!(
            ok("gabor", true),
            Err(NoiseError::Unsupported { .. })
        ));
    }

    #[test]
    fn errors_read_like_osls() {
        let e = NoiseKind::resolve("simplex", true, Constant).unwrap_err();
        assert_eq!(e.to_string(), "periodic noise type \"simplex\" is unknown");
        let e = NoiseKind::resolve("gabor", false, Constant).unwrap_err();
        assert_eq!(e.to_string(), "noise type \"gabor\" is not supported");
    }
}
