//! Transformation matrices in f64, with motion samples.
//!
//! NSI matrices are row-major for row vectors, translation in elements 12–14. Read as
//! glam's column-major `DMat4` the same 16 numbers are the column-vector form, so
//! `p * A * B` (NSI) is `B * A * p` (glam) and a world matrix is `parent * local`.

use crate::attributes::Attr;
use glam::DMat4;
use nodal_nsi::{Arg, Type};

/// A matrix that may vary over the shutter: static, or samples sorted by time.
#[derive(Clone, Debug)]
pub enum Motion {
    Static(DMat4),
    Samples(Vec<(f64, DMat4)>),
}

impl Default for Motion {
    fn default() -> Motion {
        Motion::Static(DMat4::IDENTITY)
    }
}

fn bits(m: &DMat4) -> [u64; 16] {
    m.to_cols_array().map(f64::to_bits)
}

impl Motion {
    pub fn is_identity(&self) -> bool {
        matches!(self, Motion::Static(m) if bits(m) == bits(&DMat4::IDENTITY))
    }

    /// Bitwise equality (the incremental-equals-scratch invariant is bitwise).
    pub fn bit_eq(&self, other: &Motion) -> bool {
        match (self, other) {
            (Motion::Static(a), Motion::Static(b)) => bits(a) == bits(b),
            (Motion::Samples(a), Motion::Samples(b)) => {
                a.len() == b.len()
                    && a.iter().zip(b).all(|((t1, m1), (t2, m2))| {
                        t1.to_bits() == t2.to_bits() && bits(m1) == bits(m2)
                    })
            }
            _ => false,
        }
    }

    /// The matrix at time `t`: linear between samples, clamped outside them.
    pub fn at(&self, t: f64) -> DMat4 {
        match self {
            Motion::Static(m) => *m,
            Motion::Samples(s) => {
                let i = s.partition_point(|(st, _)| *st <= t);
                if i == 0 {
                    return s[0].1;
                }
                if i == s.len() {
                    return s[s.len() - 1].1;
                }
                let (t0, m0) = s[i - 1];
                let (t1, m1) = s[i];
                if t1 <= t0 {
                    return m0;
                }
                let w = (t - t0) / (t1 - t0);
                m0 * (1.0 - w) + m1 * w
            }
        }
    }

    fn times(&self) -> &[(f64, DMat4)] {
        match self {
            Motion::Static(_) => &[],
            Motion::Samples(s) => s,
        }
    }

    /// `parent * local` at every sample time of either.
    pub fn compose(parent: &Motion, local: &Motion) -> Motion {
        if local.is_identity() {
            return parent.clone();
        }
        if parent.is_identity() {
            return local.clone();
        }
        match (parent, local) {
            (Motion::Static(p), Motion::Static(l)) => Motion::Static(*p * *l),
            _ => {
                let mut ts: Vec<f64> = parent
                    .times()
                    .iter()
                    .chain(local.times())
                    .map(|(t, _)| *t)
                    .collect();
                ts.sort_by(f64::total_cmp);
                ts.dedup_by(|a, b| a.to_bits() == b.to_bits());
                Motion::Samples(
                    ts.into_iter()
                        .map(|t| (t, parent.at(t) * local.at(t)))
                        .collect(),
                )
            }
        }
    }

    /// The 16 numbers of the first sample in NSI order.
    pub fn nsi_array(&self) -> [f64; 16] {
        match self {
            Motion::Static(m) => m.to_cols_array(),
            Motion::Samples(s) => s[0].1.to_cols_array(),
        }
    }

    /// Decodes a `transformationmatrix`-like attribute (`doublematrix` or `matrix`).
    pub fn from_attr(attr: &Attr) -> Result<Motion, String> {
        match attr {
            Attr::Static(a) => matrix(a).map(Motion::Static),
            Attr::Samples(s) => {
                let v: Result<Vec<_>, String> =
                    s.iter().map(|(t, a)| matrix(a).map(|m| (*t, m))).collect();
                let v = v?;
                Ok(if v.len() == 1 {
                    Motion::Static(v[0].1)
                } else {
                    Motion::Samples(v)
                })
            }
        }
    }
}

/// One matrix from an argument holding exactly one `doublematrix` or `matrix`.
pub fn matrix(a: &Arg) -> Result<DMat4, String> {
    matrix_at(a, 0).ok_or_else(|| {
        format!(
            "\"{}\" must be one doublematrix (or matrix), got {}",
            a.name(),
            nodal_nsi::ascii::format_typespec(
                a.ty(),
                a.is_array().then_some(a.array_length()),
                a.flags()
            ) + &format!(" × {}", a.count())
        )
    })
}

/// Matrix number `i` of a `doublematrix`/`matrix` argument.
pub fn matrix_at(a: &Arg, i: usize) -> Option<DMat4> {
    let r = i * 16..(i + 1) * 16;
    match a.ty() {
        Type::DoubleMatrix => a.as_f64()?.get(r).map(DMat4::from_cols_slice),
        Type::Matrix => {
            let f: Vec<f64> = a.as_f32()?.get(r)?.iter().map(|&x| f64::from(x)).collect();
            Some(DMat4::from_cols_slice(&f))
        }
        _ => None,
    }
}
