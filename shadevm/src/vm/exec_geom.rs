//! Vector, matrix, space and derivative instructions.

use glam::{Mat4, Vec3};

use super::access::{D, get, get_m, get3, get3d, getd, put_m, put_plain, put3, put3d, putd};
use super::build::ShaderGroup;
use super::exec::ShadingContext;
use super::globals::{MessageKind, ServicesShim, ShaderGlobals};
use super::inst::{Inst, MatSrc, TripleKind};
use super::layout::F;
use crate::noise::Dual2;

type V = Dual2<Vec3>;

#[inline(always)]
fn dot_d(a: V, b: V) -> D {
    D::new(
        a.val.dot(b.val),
        a.dx.dot(b.val) + a.val.dot(b.dx),
        a.dy.dot(b.val) + a.val.dot(b.dy),
    )
}

#[inline(always)]
fn length_d(a: V) -> D {
    let l = a.val.length();
    if l == 0.0 {
        D::constant(0.0)
    } else {
        D::new(l, a.val.dot(a.dx) / l, a.val.dot(a.dy) / l)
    }
}

#[inline(always)]
/// `p`, a `kind`, transformed by `m` (a normal by its inverse transpose), as `transform`
/// does a value without partials.
pub(crate) fn transform_value(kind: TripleKind, m: Mat4, p: Vec3) -> Vec3 {
    match kind {
        TripleKind::Point => xform_point(m, p),
        TripleKind::Vector => m.transform_vector3(p),
        TripleKind::Normal => inverse(m).transpose().transform_vector3(p),
    }
}

pub(crate) fn normalize_d(a: V) -> V {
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
            // Without partials in the result, the operands' are not read (the value is the
            // same either way).
            Inst::Dot { dst, a, b } if !dst.has_derivs() => {
                f[dst.off as usize] = get3(f, *a).dot(get3(f, *b));
            }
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
            Inst::Length { dst, a } if !dst.has_derivs() => {
                f[dst.off as usize] = length_d(V::constant(get3(f, *a))).val;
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
            Inst::Normalize { dst, a } if !dst.has_derivs() => {
                let v = normalize_d(V::constant(get3(f, *a))).val;
                put3(f, *dst, v);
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
                // OSL's osl_get_from_to_matrix reports an unknown space as transform()
                // and matrix() do, and returns 0 with the identity.
                let m = self.space_matrix(g, sg, svc, a, Some(b));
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
                if !dst.has_derivs() {
                    let v = transform_value(*kind, m, get3(f, *src));
                    put3(f, *dst, v);
                    return;
                }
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
                            let text =
                                format!("Unknown color space transformation \"{fa}\" -> \"{fb}\"");
                            self.say(svc, Some(*op), MessageKind::Error, &text);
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
    pub(crate) fn space_matrix(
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
                let text = format!("Unknown transformation \"{}\"", names.join("\", \""));
                self.say(svc, Some(key), MessageKind::Error, &text);
            }
        }
        m
    }

    fn space_matrix_quiet(
        &mut self,
        g: &ShaderGroup,
        sg: &ShaderGlobals,
        svc: &ServicesShim<'_>,
        from: super::strings::StrId,
        to: Option<super::strings::StrId>,
    ) -> Option<Mat4> {
        let f = self.space_to_common(g, from, sg, svc)?;
        match to {
            None => Some(f),
            Some(t) => {
                let t = self.space_to_common(g, t, sg, svc)?;
                // from → common → to: OSL's F·inverse(T), glam's inverse(T)·F.
                Some(self.space_memo.between(f, t))
            }
        }
    }

    /// [`space_to_common`] of a string register's value; the built-in names by their ids
    /// in the group's table, without comparing text.
    fn space_to_common(
        &self,
        g: &ShaderGroup,
        name: super::strings::StrId,
        sg: &ShaderGlobals,
        svc: &ServicesShim<'_>,
    ) -> Option<Mat4> {
        let s = &g.spaces;
        let is = |id: Option<super::strings::StrId>| id == Some(name);
        if is(s.common) || is(s.world) {
            Some(Mat4::IDENTITY)
        } else if is(s.object) {
            Some(sg.object2common)
        } else if is(s.shader) {
            Some(sg.shader2common)
        } else {
            space_to_common(self.string(g, name), sg, svc)
        }
    }
}

/// The ids of the built-in space names in a group's string table, `None` for those not in
/// it (a string made while shading gets an id of its own only when its text is not in the
/// table, so such a name is compared as text).
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct SpaceIds {
    common: Option<super::strings::StrId>,
    world: Option<super::strings::StrId>,
    object: Option<super::strings::StrId>,
    shader: Option<super::strings::StrId>,
}

impl SpaceIds {
    pub(crate) fn find(t: &super::strings::StringTable) -> SpaceIds {
        SpaceIds {
            common: t.find("common"),
            world: t.find("world"),
            object: t.find("object"),
            shader: t.find("shader"),
        }
    }
}

/// The last `from → to` matrix of a context and the two space matrices it came from (by
/// their bits): consecutive shades of one object ask the same transform, and the inverse
/// is most of its cost.
#[derive(Clone, Debug, Default)]
pub(crate) struct SpaceMemo {
    from: [u32; 16],
    to: [u32; 16],
    m: Mat4,
    filled: bool,
}

impl SpaceMemo {
    /// `inverse(to) · from`, as computed before for the same bits.
    pub(crate) fn between(&mut self, from: Mat4, to: Mat4) -> Mat4 {
        let (f, t) = (bits(&from), bits(&to));
        if self.filled && same(&self.from, &f) && same(&self.to, &t) {
            return self.m;
        }
        self.m = inverse(to) * from;
        (self.from, self.to, self.filled) = (f, t, true);
        self.m
    }
}

fn bits(m: &Mat4) -> [u32; 16] {
    m.to_cols_array().map(f32::to_bits)
}

/// `a == b` as one pass of vector XORs (the array comparison called `memcmp`).
#[inline(always)]
fn same(a: &[u32; 16], b: &[u32; 16]) -> bool {
    a.iter().zip(b).fold(0, |d, (x, y)| d | (x ^ y)) == 0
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::closure::ClosureRegistry;
    use crate::vm::NoServices;

    fn f(off: u32, n: u32, dstride: u32) -> F {
        F { off, n, dstride }
    }

    /// An instruction whose result carries no partials skips its operands' partials: its
    /// value is the one the derivative-carrying form computes, bit for bit.
    #[test]
    fn results_without_partials_equal_the_values_of_those_with() {
        let g = ShaderGroup::single(
            crate::library::get("defaultsurface").expect("a library shader"),
            vec![],
            ClosureRegistry::standard(),
        )
        .expect("the shader builds");
        let sg = ShaderGlobals::default();
        let shim = ServicesShim(&NoServices);
        let mut image: Vec<f32> = (0..96).map(|k| (k as f32 * 0.37).sin() * 3.0).collect();
        // A zero vector with partials at 40 (normalize and length of zero).
        image[40..49].fill(0.0);
        image[42 + 3] = 1.0;
        let srcs = [f(20, 3, 3), f(40, 3, 3), f(29, 1, 1), f(60, 3, 0)];
        let with = |i: &Inst| -> (Inst, u32) {
            let d = |n: u32, s: u32| f(80, n, s);
            match i.clone() {
                Inst::Dot { a, b, .. } => (Inst::Dot { dst: d(1, 1), a, b }, 1),
                Inst::Length { a, .. } => (Inst::Length { dst: d(1, 1), a }, 1),
                Inst::Normalize { a, .. } => (Inst::Normalize { dst: d(3, 3), a }, 3),
                Inst::Transform { kind, m, src, .. } => (
                    Inst::Transform {
                        kind,
                        dst: d(3, 3),
                        m,
                        src,
                    },
                    3,
                ),
                other => unreachable!("{other:?}"),
            }
        };
        let mut cases = Vec::new();
        for a in srcs {
            for b in srcs {
                cases.push(Inst::Dot {
                    dst: f(80, 1, 0),
                    a,
                    b,
                });
            }
            cases.push(Inst::Length {
                dst: f(80, 1, 0),
                a,
            });
            cases.push(Inst::Normalize {
                dst: f(80, 3, 0),
                a,
            });
            for kind in [TripleKind::Point, TripleKind::Vector, TripleKind::Normal] {
                cases.push(Inst::Transform {
                    kind,
                    dst: f(80, 3, 0),
                    m: MatSrc::Reg(0),
                    src: a,
                });
            }
        }
        for plain in cases {
            let (full, n) = with(&plain);
            let run = |i: &Inst| {
                let mut ctx = ShadingContext::new();
                ctx.regs.f = image.clone();
                ctx.geometry(&g, i, &sg, &shim);
                ctx.regs.f[80..80 + n as usize]
                    .iter()
                    .map(|x| x.to_bits())
                    .collect::<Vec<_>>()
            };
            assert_eq!(run(&plain), run(&full), "{plain:?}");
        }
    }

    /// The memo gives what it stands for, on a hit and after a change of either matrix.
    #[test]
    fn space_memo_is_the_inverse_product() {
        let m = |k: f32| {
            Mat4::from_cols_array(&std::array::from_fn(|i| {
                ((i as f32 + k) * 0.71).sin() + if i % 5 == 0 { 2.0 } else { 0.0 }
            }))
        };
        let mut memo = SpaceMemo::default();
        for (a, b) in [(1.0, 2.0), (1.0, 2.0), (3.0, 2.0), (3.0, 4.0), (1.0, 2.0)] {
            let (from, to) = (m(a), m(b));
            let want = (inverse(to) * from).to_cols_array().map(f32::to_bits);
            assert_eq!(
                memo.between(from, to).to_cols_array().map(f32::to_bits),
                want
            );
        }
        // A negative zero is another matrix.
        let mut z = Mat4::IDENTITY.to_cols_array();
        z[1] = -0.0;
        let z = Mat4::from_cols_array(&z);
        let want = (inverse(Mat4::IDENTITY) * z)
            .to_cols_array()
            .map(f32::to_bits);
        memo.between(Mat4::IDENTITY, Mat4::IDENTITY);
        assert_eq!(
            memo.between(z, Mat4::IDENTITY)
                .to_cols_array()
                .map(f32::to_bits),
            want
        );
    }
}
