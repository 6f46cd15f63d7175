//! Orthonormal shading frames and the normal clean-up every lobe goes through.
//!
//! Lobes work in a local frame where the shading normal is +z and, for anisotropic lobes,
//! the tangent is +x. Building the frame is where degenerate input (zero-length or
//! non-finite normals and tangents, tangents parallel to the normal) is absorbed, so that the
//! lobe code can assume unit vectors.

use glam::Vec3;

/// A right-handed orthonormal basis: `t` (x), `b` (y), `n` (z).
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct Frame {
    pub t: Vec3,
    pub b: Vec3,
    pub n: Vec3,
}

impl Frame {
    /// A frame around the unit normal `n` with an arbitrary (but continuous except at one
    /// pole) tangent: Duff et al. 2017, "Building an Orthonormal Basis, Revisited", which has
    /// no branch-induced precision loss near the poles.
    pub fn from_normal(n: Vec3) -> Frame {
        let sign = 1.0f32.copysign(n.z);
        let a = -1.0 / (sign + n.z);
        let b = n.x * n.y * a;
        let t = Vec3::new(1.0 + sign * n.x * n.x * a, sign * b, -sign * n.x);
        let bt = Vec3::new(b, sign + n.y * n.y * a, -n.y);
        Frame { t, b: bt, n }
    }

    /// A frame whose x axis is `u` made orthogonal to the unit normal `n` (Gram–Schmidt).
    /// A tangent that is zero, non-finite or (nearly) parallel to `n` carries no direction,
    /// so the frame falls back to [`Frame::from_normal`].
    pub fn from_normal_tangent(n: Vec3, u: Vec3) -> Frame {
        let t = u - n * n.dot(u);
        let len2 = t.length_squared();
        // Relative to |u|², so that a tiny but well-defined tangent still counts.
        if !len2.is_finite() || len2 <= 1e-8 * u.length_squared().max(f32::MIN_POSITIVE) {
            return Frame::from_normal(n);
        }
        let t = t / len2.sqrt();
        Frame {
            t,
            b: n.cross(t),
            n,
        }
    }

    pub fn to_local(&self, v: Vec3) -> Vec3 {
        Vec3::new(v.dot(self.t), v.dot(self.b), v.dot(self.n))
    }

    pub fn to_world(&self, v: Vec3) -> Vec3 {
        self.t * v.x + self.b * v.y + self.n * v.z
    }

    /// The same frame seen from the other side (normal negated, still right-handed), used
    /// when `wo` is below a transmitting lobe's normal.
    pub fn flipped(&self) -> Frame {
        Frame {
            t: self.t,
            b: -self.b,
            n: -self.n,
        }
    }
}

/// The shading normal a lobe uses: `n` normalized and turned to the side of the (unit,
/// forward-facing) geometric normal `ng`. A zero-length or non-finite `n` falls back to `ng`:
/// a shader that computed a degenerate normal should shade like the bare surface.
pub fn prepare_normal(n: Vec3, ng: Vec3) -> Vec3 {
    let len2 = n.length_squared();
    if !(len2.is_finite() && len2 > 1e-20) {
        return ng;
    }
    let n = n / len2.sqrt();
    if n.dot(ng) < 0.0 { -n } else { n }
}

/// A unit vector from `v`, or `fallback` when `v` has no direction.
pub fn normalize_or(v: Vec3, fallback: Vec3) -> Vec3 {
    let len2 = v.length_squared();
    if len2.is_finite() && len2 > 1e-20 {
        v / len2.sqrt()
    } else {
        fallback
    }
}

/// `x > 0`, false for NaN: written as a function so that "not positive" (which must catch
/// NaN) reads as `!positive(x)`.
pub fn positive(x: f32) -> bool {
    x > 0.0
}
