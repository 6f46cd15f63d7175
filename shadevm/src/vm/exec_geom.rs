//! Vector, matrix, space and derivative instructions.

use glam::{Mat4, Vec3};

use super::access::{D, get, get_m, get3, get3d, getd, put_m, put_plain, put3d, putd};
use super::build::ShaderGroup;
use super::exec::ShadingContext;
use super::globals::{MessageKind, ServicesShim, ShaderGlobals};
use super::inst::{Inst, MatSrc, TripleKind};
use super::layout::F;
use crate::noise::Dual2;

type V = Dual2<Vec3>;

fn dot_d(a: V, b: V) -> D {
    D::new(
        a.val.dot(b.val),
        a.dx.dot(b.val) + a.val.dot(b.dx),
        a.dy.dot(b.val) + a.val.dot(b.dy),
    )
}

fn length_d(a: V) -> D {
    let l = a.val.length();
    if l == 0.0 {
        D::constant(0.0)
    } else {
        D::new(l, a.val.dot(a.dx) / l, a.val.dot(a.dy) / l)
    }
}

fn normalize_d(a: V) -> V {
    let l = a.val.length();
    if l == 0.0 {
        return V::constant(Vec3::ZERO);
    }
    let inv = 1.0 / l;
    let n = a.val * inv;
    // d(v/|v|) = (dv − n (n·dv)) / |v|
    V::new(
        n,
        (a.dx - n * n.dot(a.dx)) * inv,
        (a.dy - n * n.dot(a.dy)) * inv,
    )
}

/// The inverse, or identity for a singular matrix (Imath's `inverse()` without exceptions).
pub(crate) fn inverse(m: Mat4) -> Mat4 {
    let d = m.determinant();
    if d == 0.0 || !d.is_finite() {
        Mat4::IDENTITY
    } else {
        m.inverse()
    }
}

/// OSL's point transform: homogeneous, with 0 for a point sent to infinity.
fn xform_point(m: Mat4, p: Vec3) -> Vec3 {
    let h = m * p.extend(1.0);
    if h.w != 0.0 {
        h.truncate() / h.w
    } else {
        Vec3::ZERO
    }
}

/// Rec. 709 luminance weights, OSL's default colour system.
pub(crate) const LUMINANCE: Vec3 = Vec3::new(0.2126, 0.7152, 0.0722);

impl ShadingContext {
    pub(crate) fn geometry(
        &mut self,
        g: &ShaderGroup,
        inst: &Inst,
        sg: &ShaderGlobals,
        svc: &ServicesShim<'_>,
    ) {
        let f = &mut self.regs.f;
        match inst {
            Inst::Dot { dst, a, b } => {
                let v = dot_d(get3d(f, *a), get3d(f, *b));
                putd(f, *dst, 0, v);
            }
            Inst::Cross { dst, a, b } => {
                let (x, y) = (get3d(f, *a), get3d(f, *b));
                let v = V::new(
                    x.val.cross(y.val),
                    x.dx.cross(y.val) + x.val.cross(y.dx),
                    x.dy.cross(y.val) + x.val.cross(y.dy),
                );
                put3d(f, *dst, v);
            }
            Inst::Length { dst, a } => {
                let v = length_d(get3d(f, *a));
                putd(f, *dst, 0, v);
            }
            Inst::Distance { dst, a, b } => {
                let (x, y) = (get3d(f, *a), get3d(f, *b));
                let v = length_d(V::new(x.val - y.val, x.dx - y.dx, x.dy - y.dy));
                putd(f, *dst, 0, v);
            }
            Inst::Normalize { dst, a } => {
                let v = normalize_d(get3d(f, *a));
                put3d(f, *dst, v);
            }
            Inst::Luminance { dst, a } => {
                let c = get3d(f, *a);
                let v = D::new(
                    c.val.dot(LUMINANCE),
                    c.dx.dot(LUMINANCE),
                    c.dy.dot(LUMINANCE),
                );
                putd(f, *dst, 0, v);
            }
            Inst::Blackbody { dst, a } => {
                let c = super::color::blackbody(get(f, *a, 0));
                for k in 0..3 {
                    put_plain(f, *dst, k, c[k as usize]);
                }
            }
            Inst::MatMul { dst, a, b } => {
                // OSL's A·B (row vectors) is glam's B·A.
                let m = get_m(f, *b) * get_m(f, *a);
                put_m(f, *dst, m);
            }
            Inst::MatDiv { dst, a, b } => {
                let m = inverse(get_m(f, *b)) * get_m_or_scalar(f, *a);
                put_m(f, *dst, m);
            }
            Inst::Determinant { dst, a } => {
                let d = get_m(f, *a).determinant();
                put_plain(f, *dst, 0, d);
            }
            Inst::Transpose { dst, a } => {
                let m = get_m(f, *a).transpose();
                put_m(f, *dst, m);
            }
            Inst::MatrixSpaces {
                dst,
                from,
                to,
                values,
            } => {
                let from_id = self.regs.s[*from as usize];
                let to_id = to.map(|t| self.regs.s[t as usize]);
                let m = self
                    .space_matrix(g, sg, svc, from_id, to_id)
                    .unwrap_or(Mat4::IDENTITY);
                let f = &mut self.regs.f;
                let m = match values {
                    // matrix("space", values): the values are in that space.
                    Some(v) => m * get_m(f, *v),
                    None => m,
                };
                put_m(f, *dst, m);
            }
            Inst::GetMatrix {
                result,
                dst,
                from,
                to,
            } => {
                let (a, b) = (self.regs.s[*from as usize], self.regs.s[*to as usize]);
                let m = self.space_matrix_quiet(g, sg, svc, a, Some(b));
                self.regs.i[*result as usize] = m.is_some() as i32;
                put_m(&mut self.regs.f, *dst, m.unwrap_or(Mat4::IDENTITY));
            }
            Inst::Transform { kind, dst, m, src } => {
                let m = match m {
                    MatSrc::Reg(o) => get_m(
                        &self.regs.f,
                        F {
                            off: *o,
                            n: 16,
                            dstride: 0,
                        },
                    ),
                    MatSrc::Spaces { from, to } => {
                        let (a, b) = (self.regs.s[*from as usize], self.regs.s[*to as usize]);
                        self.space_matrix(g, sg, svc, a, Some(b))
                            .unwrap_or(Mat4::IDENTITY)
                    }
                };
                let f = &mut self.regs.f;
                let p = get3d(f, *src);
                let v = match kind {
                    TripleKind::Point => V::new(
                        xform_point(m, p.val),
                        m.transform_vector3(p.dx),
                        m.transform_vector3(p.dy),
                    ),
                    TripleKind::Vector => V::new(
                        m.transform_vector3(p.val),
                        m.transform_vector3(p.dx),
                        m.transform_vector3(p.dy),
                    ),
                    TripleKind::Normal => {
                        let n = inverse(m).transpose();
                        V::new(
                            n.transform_vector3(p.val),
                            n.transform_vector3(p.dx),
                            n.transform_vector3(p.dy),
                        )
                    }
                };
                put3d(f, *dst, v);
            }
            Inst::TransformC {
                dst,
                from,
                to,
                src,
                op,
            } => {
                let (a, b) = (self.regs.s[*from as usize], self.regs.s[*to as usize]);
                let (fa, fb) = (self.string(g, a).to_string(), self.string(g, b).to_string());
                let c = get3(&self.regs.f, *src);
                match super::color::transform(&fa, &fb, c) {
                    Some(v) => {
                        for k in 0..3 {
                            put_plain(&mut self.regs.f, *dst, k, v[k as usize]);
                        }
                    }
                    None => {
                        if self.reported.insert(*op) {
                            svc.message(
                                MessageKind::Error,
                                &format!("Unknown color space transformation \"{fa}\" -> \"{fb}\""),
                            );
                        }
                        for k in 0..3 {
                            put_plain(&mut self.regs.f, *dst, k, c[k as usize]);
                        }
                    }
                }
            }
            Inst::Deriv { y, dst, src } => {
                for k in 0..dst.n {
                    let d = getd(f, *src, k);
                    put_plain(f, *dst, k, if *y { d.dy } else { d.dx });
                }
            }
            Inst::FilterWidth { dst, src } => {
                for k in 0..dst.n {
                    let d = getd(f, *src, k);
                    put_plain(f, *dst, k, (d.dx * d.dx + d.dy * d.dy).sqrt());
                }
            }
            Inst::Area { dst, p } => {
                let p = get3d(f, *p);
                put_plain(f, *dst, 0, p.dx.cross(p.dy).length());
            }
            Inst::CalculateNormal { dst, p } => {
                let p = get3d(f, *p);
                let n = p.dx.cross(p.dy);
                let n = if sg.flip_handedness { -n } else { n };
                for k in 0..3 {
                    put_plain(f, *dst, k, n[k as usize]);
                }
            }
            Inst::SurfaceArea { dst } => put_plain(f, *dst, 0, sg.surfacearea),
            other => unreachable!("{other:?} is not dispatched here"),
        }
    }

    /// The matrix from space `from` to `to` (common when absent), reporting an unknown
    /// space once per name.
    fn space_matrix(
        &mut self,
        g: &ShaderGroup,
        sg: &ShaderGlobals,
        svc: &ServicesShim<'_>,
        from: super::strings::StrId,
        to: Option<super::strings::StrId>,
    ) -> Option<Mat4> {
        let m = self.space_matrix_quiet(g, sg, svc, from, to);
        if m.is_none() {
            let names = [Some(from), to]
                .into_iter()
                .flatten()
                .map(|s| self.string(g, s).to_string())
                .filter(|n| space_to_common(n, sg, svc).is_none())
                .collect::<Vec<_>>();
            let key = u32::MAX - from.0;
            if self.reported.insert(key) {
                svc.message(
                    MessageKind::Error,
                    &format!("Unknown transformation \"{}\"", names.join("\", \"")),
                );
            }
        }
        m
    }

    fn space_matrix_quiet(
        &self,
        g: &ShaderGroup,
        sg: &ShaderGlobals,
        svc: &ServicesShim<'_>,
        from: super::strings::StrId,
        to: Option<super::strings::StrId>,
    ) -> Option<Mat4> {
        let f = space_to_common(self.string(g, from), sg, svc)?;
        match to {
            None => Some(f),
            Some(t) => {
                let t = space_to_common(self.string(g, t), sg, svc)?;
                // from → common → to: OSL's F·inverse(T), glam's inverse(T)·F.
                Some(inverse(t) * f)
            }
        }
    }
}

fn get_m_or_scalar(f: &[f32], o: F) -> Mat4 {
    if o.n == 1 {
        Mat4::from_diagonal(glam::Vec4::splat(get(f, o, 0)))
    } else {
        get_m(f, o)
    }
}

/// A named space's matrix to common space.
pub(crate) fn space_to_common(
    name: &str,
    sg: &ShaderGlobals,
    svc: &ServicesShim<'_>,
) -> Option<Mat4> {
    match name {
        "common" | "world" => Some(Mat4::IDENTITY),
        "object" => Some(sg.object2common),
        "shader" => Some(sg.shader2common),
        other => svc.0.get_matrix(sg, other),
    }
}
