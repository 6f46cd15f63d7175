//! Noise, closures, messages, strings, attributes and textures.

use std::sync::Arc;

use glam::Vec3;

use super::access::{D, get, get3, getd, put_plain, putd};
use super::build::ShaderGroup;
use super::exec::ShadingContext;
use super::globals::{AttrDest, MessageKind, ServicesShim, ShaderGlobals, ray};
use super::inst::{
    EnvironmentOp, Inst, Message, NoiseOp, TexOption, TextureInfoOp, TextureOp, Val,
};
use super::layout::{F, Regs};
use crate::format::FormatArg;
use crate::noise::{Dual2, NameSource, NoiseKind};
use crate::texture::{Interp, TextureOpt, Wrap};

impl ShadingContext {
    pub(crate) fn query(
        &mut self,
        g: &ShaderGroup,
        inst: &Inst,
        sg: &ShaderGlobals,
        svc: &ServicesShim<'_>,
    ) {
        match inst {
            Inst::Printf(p) => {
                let fmt = self.string(g, self.regs.s[p.fmt as usize]).to_string();
                let text = self.format(g, &fmt, &p.args);
                let text = match text {
                    Ok(t) => t,
                    Err(e) => {
                        let text = format!("format \"{fmt}\": {e}");
                        self.say(svc, None, MessageKind::Error, &text);
                        return;
                    }
                };
                match p.kind {
                    Message::Printf => self.say(svc, None, MessageKind::Printf, &text),
                    // OSL prefixes what shaders report (its printf code generation).
                    Message::Warning => {
                        let text = format!("Shader warning [{}]: {text}", p.shader);
                        self.say(svc, None, MessageKind::Warning, &text);
                    }
                    Message::Error => {
                        let text = format!("Shader error [{}]: {text}", p.shader);
                        self.say(svc, None, MessageKind::Error, &text);
                    }
                    Message::Format(dst) => {
                        let id = self.intern(g, &text);
                        self.regs.s[dst as usize] = id;
                    }
                }
            }
            Inst::Concat { dst, parts } => {
                let mut s = String::new();
                for p in parts.iter() {
                    s.push_str(self.string(g, self.regs.s[*p as usize]));
                }
                let id = self.intern(g, &s);
                self.regs.s[*dst as usize] = id;
            }
            Inst::Strlen { dst, s } => {
                self.regs.i[*dst as usize] = self.string(g, self.regs.s[*s as usize]).len() as i32;
            }
            Inst::StartsWith { dst, s, sub, ends } => {
                let (a, b) = (
                    self.string(g, self.regs.s[*s as usize]),
                    self.string(g, self.regs.s[*sub as usize]),
                );
                let v = if *ends {
                    a.ends_with(b)
                } else {
                    a.starts_with(b)
                };
                self.regs.i[*dst as usize] = v as i32;
            }
            Inst::Substr { dst, s, start, len } => {
                let text = self.string(g, self.regs.s[*s as usize]).as_bytes().to_vec();
                let n = text.len() as i64;
                let mut b = self.regs.i[*start as usize] as i64;
                if b < 0 {
                    b += n;
                }
                let b = b.clamp(0, n);
                let e = (b + (self.regs.i[*len as usize] as i64).max(0)).min(n);
                let piece = String::from_utf8_lossy(&text[b as usize..e as usize]).into_owned();
                let id = self.intern(g, &piece);
                self.regs.s[*dst as usize] = id;
            }
            Inst::Stoi { dst, s } => {
                self.regs.i[*dst as usize] = atoi(self.string(g, self.regs.s[*s as usize]));
            }
            Inst::Stof { dst, s } => {
                let v = atof(self.string(g, self.regs.s[*s as usize]));
                put_plain(&mut self.regs.f, *dst, 0, v);
            }
            Inst::Getchar { dst, s, idx } => {
                let t = self.string(g, self.regs.s[*s as usize]).as_bytes();
                let i = self.regs.i[*idx as usize];
                let c = if i >= 0 {
                    t.get(i as usize).copied().unwrap_or(0)
                } else {
                    0
                };
                self.regs.i[*dst as usize] = c as i32;
            }
            Inst::HashI { dst, src } => {
                self.regs.i[*dst as usize] = crate::noise::hash_int(self.regs.i[*src as usize]);
            }
            Inst::HashF { dst, a, b } => {
                let f = &self.regs.f;
                let h = match (a.n, b) {
                    (3, None) => crate::noise::hash(get3(f, *a)),
                    (3, Some(b)) => crate::noise::hash((get3(f, *a), get(f, *b, 0))),
                    (_, None) => crate::noise::hash(get(f, *a, 0)),
                    (_, Some(b)) => crate::noise::hash((get(f, *a, 0), get(f, *b, 0))),
                };
                self.regs.i[*dst as usize] = h;
            }
            Inst::Split {
                dst,
                s,
                results,
                len,
                sep,
                maxsplit,
            } => {
                let text = self.string(g, self.regs.s[*s as usize]).to_string();
                let sep = sep.map_or(String::new(), |p| {
                    self.string(g, self.regs.s[p as usize]).to_string()
                });
                let max = maxsplit.map_or(*len as i32, |m| self.regs.i[m as usize]);
                let max = max.clamp(0, *len as i32) as usize;
                let pieces = split(&text, &sep, max);
                let n = pieces.len().min(max);
                for (k, piece) in pieces.iter().take(n).enumerate() {
                    let id = self.intern(g, piece);
                    self.regs.s[*results as usize + k] = id;
                }
                self.regs.i[*dst as usize] = n as i32;
            }
            Inst::RayType { dst, name } => {
                let bits = ray::bits(self.string(g, self.regs.s[*name as usize]));
                self.regs.i[*dst as usize] = (sg.raytype & bits != 0) as i32;
            }
            Inst::Backfacing { dst } => self.regs.i[*dst as usize] = sg.backfacing as i32,
            Inst::IsConnected { dst, value } => self.regs.i[*dst as usize] = *value,
            Inst::GetAttribute(op) => self.getattribute(g, op, sg, svc),
            Inst::Spline(op) => {
                let name = self.string(g, self.regs.s[op.basis as usize]);
                let basis = super::spline::basis(name);
                spline(&mut self.regs, basis, op);
            }
            Inst::TextureInfo(op) => self.texture_info(g, op, svc),
            Inst::Texture(op) => self.texture(g, op, svc),
            Inst::Environment(op) => self.environment(g, op, svc),
            other => unreachable!("instruction {other:?} has no handler"),
        }
    }

    /// printf-family formatting: every value flat, closures described as OSL prints them.
    fn format(
        &self,
        g: &ShaderGroup,
        fmt: &str,
        args: &[Val],
    ) -> Result<String, crate::format::FormatError> {
        let mut owned: Vec<Vec<String>> = Vec::new();
        for v in args {
            match v {
                Val::S { off, n } => owned.push(
                    (0..*n)
                        .map(|k| self.string(g, self.regs.s[(off + k) as usize]).to_string())
                        .collect(),
                ),
                Val::C { off, n } => owned.push(
                    (0..*n)
                        .map(|k| {
                            self.arena
                                .describe(self.regs.c[(off + k) as usize], &g.registry)
                        })
                        .collect(),
                ),
                _ => owned.push(Vec::new()),
            }
        }
        let refs: Vec<Vec<&str>> = owned
            .iter()
            .map(|v| v.iter().map(String::as_str).collect())
            .collect();
        let fa: Vec<FormatArg<'_>> = args
            .iter()
            .zip(&refs)
            .map(|(v, r)| match v {
                Val::F { f, .. } => {
                    FormatArg::Float(&self.regs.f[f.off as usize..(f.off + f.n) as usize])
                }
                Val::I { off, n } => {
                    FormatArg::Int(&self.regs.i[*off as usize..(off + n) as usize])
                }
                Val::S { .. } | Val::C { .. } => FormatArg::Str(r),
            })
            .collect();
        crate::format::format(fmt, &fa)
    }

    pub(crate) fn noise(&mut self, g: &ShaderGroup, op: &NoiseOp, svc: &ServicesShim<'_>) {
        let kind = match op.kind {
            Some(k) => k,
            None => {
                let name = self
                    .string(g, self.regs.s[op.name.expect("a runtime name") as usize])
                    .to_string();
                match NoiseKind::resolve(&name, op.periodic, NameSource::Runtime) {
                    Ok(k) => k,
                    Err(e) => {
                        self.say(svc, None, MessageKind::Error, &e.to_string());
                        for k in 0..op.dst.n {
                            put_plain(&mut self.regs.f, op.dst, k, 0.0);
                        }
                        return;
                    }
                }
            }
        };
        let f = &mut self.regs.f;
        // A float noise of a point without derivatives (a pattern's octaves), straight to the
        // kernel: the general path below is generic over domains, periods and results.
        if op.dst.n == 1 && op.p.n == 3 && op.t.is_none() && !op.periodic && !op.dst.has_derivs() {
            f[op.dst.off as usize] = kind.eval(get3(f, op.p));
            return;
        }
        let derivs = op.dst.has_derivs();
        let vector = op.dst.n == 3;
        let per = |o: Option<F>| o.map(|o| (get(f, o, 0), get3(f, o)));
        let (pp, pt) = (per(op.pp), op.pt.map(|o| get(f, o, 0)));
        let out: [D; 3] = match (op.p.n == 3, op.t) {
            (false, None) => {
                let period = pp.map(|p| p.0).unwrap_or(0.0);
                if derivs {
                    eval_d(kind, getd(f, op.p, 0), period, op.periodic, vector)
                } else {
                    eval_f(kind, get(f, op.p, 0), period, op.periodic, vector)
                }
            }
            (false, Some(t)) => {
                let period = (pp.map(|p| p.0).unwrap_or(0.0), pt.unwrap_or(0.0));
                if derivs {
                    eval_d(
                        kind,
                        (getd(f, op.p, 0), getd(f, t, 0)),
                        period,
                        op.periodic,
                        vector,
                    )
                } else {
                    eval_f(
                        kind,
                        (get(f, op.p, 0), get(f, t, 0)),
                        period,
                        op.periodic,
                        vector,
                    )
                }
            }
            (true, None) => {
                let period = pp.map(|p| p.1).unwrap_or(Vec3::ZERO);
                if derivs {
                    eval_d(
                        kind,
                        super::access::get3d(f, op.p),
                        period,
                        op.periodic,
                        vector,
                    )
                } else {
                    eval_f(kind, get3(f, op.p), period, op.periodic, vector)
                }
            }
            (true, Some(t)) => {
                let period = (pp.map(|p| p.1).unwrap_or(Vec3::ZERO), pt.unwrap_or(0.0));
                if derivs {
                    eval_d(
                        kind,
                        (super::access::get3d(f, op.p), getd(f, t, 0)),
                        period,
                        op.periodic,
                        vector,
                    )
                } else {
                    eval_f(
                        kind,
                        (get3(f, op.p), get(f, t, 0)),
                        period,
                        op.periodic,
                        vector,
                    )
                }
            }
        };
        for k in 0..op.dst.n {
            putd(f, op.dst, k, out[k as usize]);
        }
    }

    fn getattribute(
        &mut self,
        g: &ShaderGroup,
        op: &super::inst::GetAttr,
        sg: &ShaderGlobals,
        svc: &ServicesShim<'_>,
    ) {
        // The names borrow the string fields alone, so the registers and the scratch stay
        // writable: no copy of either per call (this runs every shade of a textured material).
        let strings = &self.strings;
        let name = strings.resolve(&g.strings, self.regs.s[op.name as usize]);
        let object = op
            .object
            .map(|o| strings.resolve(&g.strings, self.regs.s[o as usize]))
            .filter(|o| !o.is_empty());
        let index = match op.index {
            Some(i) => {
                let i = self.regs.i[i as usize];
                if i < 0 {
                    self.regs.i[op.result as usize] = 0;
                    return;
                }
                Some(i as usize)
            }
            None => None,
        };
        let found = match op.dst {
            Val::I { off, n } => {
                let (o, n) = (off as usize, n as usize);
                match standard_int(name) {
                    Some(v) if object.is_none() && n == 1 => {
                        self.regs.i[o] = v;
                        true
                    }
                    _ => svc.0.get_attribute(
                        sg,
                        object,
                        name,
                        index,
                        AttrDest::Int(&mut self.regs.i[o..o + n]),
                    ),
                }
            }
            Val::F { f, base } => {
                let n = f.n as usize;
                let buf = &mut self.scratch.floats;
                buf.clear();
                buf.resize(3 * n, 0.0);
                let (value, rest) = buf.split_at_mut(n);
                let (dx, dy) = rest.split_at_mut(n);
                let ok = if f.has_derivs() {
                    svc.0.get_attribute(
                        sg,
                        object,
                        name,
                        index,
                        AttrDest::Float {
                            base,
                            value,
                            dx: Some(dx),
                            dy: Some(dy),
                        },
                    )
                } else {
                    svc.0.get_attribute(
                        sg,
                        object,
                        name,
                        index,
                        AttrDest::Float {
                            base,
                            value,
                            dx: None,
                            dy: None,
                        },
                    )
                };
                if ok {
                    for k in 0..f.n {
                        let i = k as usize;
                        let (v, x, y) = (
                            self.scratch.floats[i],
                            self.scratch.floats[n + i],
                            self.scratch.floats[2 * n + i],
                        );
                        putd(&mut self.regs.f, f, k, Dual2::new(v, x, y));
                    }
                }
                ok
            }
            Val::S { off, n } => {
                let layer = g.layers.last();
                let std = match name {
                    "shader:shadername" => layer.map(|l| l.shader.name.clone()),
                    "shader:layername" => layer.map(|l| l.name.clone()),
                    "shader:groupname" => Some(String::new()),
                    _ => None,
                };
                let mut got: Vec<Arc<str>> = Vec::new();
                let ok = match std {
                    Some(s) if object.is_none() => {
                        got.push(Arc::from(s));
                        true
                    }
                    _ => svc
                        .0
                        .get_attribute(sg, object, name, index, AttrDest::Str(&mut got)),
                };
                if ok {
                    for (k, s) in got.iter().take(n as usize).enumerate() {
                        let id = self.intern(g, s);
                        self.regs.s[off as usize + k] = id;
                    }
                }
                ok
            }
            Val::C { .. } => false,
        };
        self.regs.i[op.result as usize] = found as i32;
    }

    /// The options of a lookup as the texture system takes them, and the alpha output.
    fn tex_opt(&self, g: &ShaderGroup, options: &[TexOption]) -> (TextureOpt, Option<F>) {
        let f = &self.regs.f;
        let mut opt = TextureOpt::default();
        let mut alpha_out: Option<F> = None;
        for o in options.iter() {
            let sval = |v: &Val| match v {
                Val::S { off, .. } => Some(self.string(g, self.regs.s[*off as usize]).to_string()),
                _ => None,
            };
            let fval = |v: &Val| match v {
                Val::F { f: o, .. } => get(f, *o, 0),
                Val::I { off, .. } => self.regs.i[*off as usize] as f32,
                _ => 0.0,
            };
            match &*o.name {
                "wrap" | "swrap" | "twrap" => {
                    let w = sval(&o.value)
                        .and_then(|s| Wrap::from_name(&s))
                        .unwrap_or_default();
                    if &*o.name != "twrap" {
                        opt.swrap = w;
                    }
                    if &*o.name != "swrap" {
                        opt.twrap = w;
                    }
                }
                "interp" => {
                    opt.interp = sval(&o.value)
                        .and_then(|s| Interp::from_name(&s))
                        .unwrap_or_default()
                }
                "blur" | "sblur" | "tblur" => opt.blur = fval(&o.value),
                "width" | "swidth" | "twidth" => opt.width = fval(&o.value),
                "firstchannel" => opt.firstchannel = fval(&o.value).max(0.0) as u32,
                "missingcolor" => {
                    if let Val::F { f: m, .. } = o.value {
                        let c = triple(f, m);
                        opt.missingcolor = Some([c.x, c.y, c.z, 1.0]);
                    }
                }
                "missingalpha" => opt.missingalpha = fval(&o.value),
                "fill" => opt.fill = fval(&o.value),
                "alpha" => {
                    if let Val::F { f: a, .. } = o.value {
                        alpha_out = Some(a);
                    }
                }
                _ => {}
            }
        }
        if let Some(c) = opt.missingcolor.as_mut() {
            c[3] = opt.missingalpha;
        }
        (opt, alpha_out)
    }

    fn texture(&mut self, g: &ShaderGroup, op: &TextureOp, svc: &ServicesShim<'_>) {
        let (opt, alpha_out) = self.tex_opt(g, &op.options);
        let f = &self.regs.f;
        let file = self.string(g, self.regs.s[op.file as usize]).to_string();
        let (s, t) = (getd(f, op.s, 0), getd(f, op.t, 0));
        let (dsdx, dtdx, dsdy, dtdy) = match op.derivs {
            Some(d) => (
                get(f, d[0], 0),
                get(f, d[1], 0),
                get(f, d[2], 0),
                get(f, d[3], 0),
            ),
            None => (s.dx, t.dx, s.dy, t.dy),
        };
        self.lookup(
            svc,
            (op.op, op.dst, alpha_out),
            &file,
            &opt,
            |ts, out, alpha| {
                ts.texture(
                    &file, &opt, s.val, t.val, dsdx, dtdx, dsdy, dtdy, out, alpha,
                )
            },
        );
    }
}

impl ShadingContext {
    /// `environment()`: the direction's derivatives from the operand unless given; the
    /// result carries no derivatives (OSL zeroes them: OIIO's are in s, t).
    fn environment(&mut self, g: &ShaderGroup, op: &EnvironmentOp, svc: &ServicesShim<'_>) {
        let (opt, alpha_out) = self.tex_opt(g, &op.options);
        let f = &self.regs.f;
        let file = self.string(g, self.regs.s[op.file as usize]).to_string();
        let r = super::access::get3d(f, op.r);
        let (drdx, drdy) = match op.derivs {
            Some([x, y]) => (get3(f, x), get3(f, y)),
            None => (r.dx, r.dy),
        };
        self.lookup(
            svc,
            (op.op, op.dst, alpha_out),
            &file,
            &opt,
            |ts, out, alpha| ts.environment(&file, &opt, r.val, drdx, drdy, out, alpha),
        );
    }
}

impl ShadingContext {
    /// Runs a texture lookup with the texture system (without one, `missingcolor` or an
    /// error), then stores its result: the error said once per op, the colour over
    /// `dst`'s components (the last repeated), the alpha where asked.
    fn lookup(
        &mut self,
        svc: &ServicesShim<'_>,
        (op, dst, alpha_out): (u32, F, Option<F>),
        file: &str,
        opt: &TextureOpt,
        run: impl FnOnce(
            &crate::texture::TextureSystem,
            &mut [f32],
            Option<&mut f32>,
        ) -> Result<(), crate::texture::TextureError>,
    ) {
        let mut out = [0.0f32; 3];
        let n = dst.n.min(3) as usize;
        let mut alpha = 0.0f32;
        let alpha_ref = alpha_out.map(|_| &mut alpha);
        let result = match svc.0.textures() {
            Some(ts) => run(ts, &mut out[..n], alpha_ref),
            None => no_texture_system(file, opt, &mut out[..n], alpha_ref),
        };
        if let Err(e) = result
            && self.reported.insert(op)
        {
            self.say(svc, Some(op), MessageKind::Error, &e.to_string());
        }
        let last = n.saturating_sub(1);
        for k in 0..dst.n {
            put_plain(&mut self.regs.f, dst, k, out[(k as usize).min(last)]);
        }
        if let Some(a) = alpha_out {
            put_plain(&mut self.regs.f, a, 0, alpha);
        }
    }
}

/// A lookup without a texture system: `missingcolor` if set, else `fill` and an error.
fn no_texture_system(
    file: &str,
    opt: &TextureOpt,
    out: &mut [f32],
    alpha: Option<&mut f32>,
) -> Result<(), crate::texture::TextureError> {
    let n = out.len();
    if let Some(m) = opt.missingcolor {
        out.copy_from_slice(&m[..n]);
        if let Some(a) = alpha {
            *a = opt.missingalpha;
        }
        Ok(())
    } else {
        out.fill(opt.fill);
        Err(crate::texture::TextureError {
            path: file.to_string(),
            reason: "no texture system".into(),
        })
    }
}

impl ShadingContext {
    fn texture_info(&mut self, g: &ShaderGroup, op: &TextureInfoOp, svc: &ServicesShim<'_>) {
        use crate::texture::InfoDest;
        let file = self.string(g, self.regs.s[op.file as usize]).to_string();
        let name = self.string(g, self.regs.s[op.name as usize]).to_string();
        let Some(ts) = svc.0.textures() else {
            self.regs.i[op.result as usize] = 0;
            return;
        };
        let mut text = String::new();
        let answer = match op.dest {
            Val::I { off, n } => {
                let d = &mut self.regs.i[off as usize..(off + n) as usize];
                ts.texture_info(&file, &name, InfoDest::Int(d))
            }
            Val::F { f, .. } => {
                let d = &mut self.regs.f[f.off as usize..(f.off + f.n) as usize];
                let r = ts.texture_info(&file, &name, InfoDest::Float(d));
                if matches!(r, Ok(true)) && f.dstride != 0 {
                    for k in 0..f.n {
                        let v = get(&self.regs.f, f, k);
                        put_plain(&mut self.regs.f, f, k, v);
                    }
                }
                r
            }
            Val::S { n: 1, .. } => ts.texture_info(&file, &name, InfoDest::Str(&mut text)),
            _ => Ok(false),
        };
        let ok = match answer {
            Ok(ok) => ok,
            Err(e) => {
                if self.reported.insert(op.op) {
                    let text = format!(
                        "[RendererServices::get_texture_info] Invalid image file \"{}\": {}",
                        e.path, e.reason
                    );
                    self.say(svc, Some(op.op), MessageKind::Error, &text);
                }
                false
            }
        };
        if ok && let Val::S { off, .. } = op.dest {
            let id = self.intern(g, &text);
            self.regs.s[off as usize] = id;
        }
        self.regs.i[op.result as usize] = ok as i32;
    }
}

/// A float or triple operand as a colour weight.
#[inline(always)]
fn triple(f: &[f32], o: F) -> Vec3 {
    if o.n >= 3 {
        get3(f, o)
    } else {
        Vec3::splat(get(f, o, 0))
    }
}

fn standard_int(name: &str) -> Option<i32> {
    match name {
        // OSL 1.14.7 as the int OSL_VERSION.
        "osl:version" => Some(11407),
        _ => None,
    }
}

/// C `atoi`: optional whitespace and sign, then digits; 0 when there are none.
fn atoi(s: &str) -> i32 {
    let t = s.trim_start();
    let (neg, digits) = match t.as_bytes().first() {
        Some(b'-') => (true, &t[1..]),
        Some(b'+') => (false, &t[1..]),
        _ => (false, t),
    };
    let mut v: i64 = 0;
    for b in digits.bytes().take_while(u8::is_ascii_digit) {
        v = (v * 10 + (b - b'0') as i64).min(i64::from(i32::MAX) + 1);
    }
    let v = if neg { -v } else { v };
    v.clamp(i32::MIN as i64, i32::MAX as i64) as i32
}

/// C `atof` on the longest prefix that is a number; 0 when none is.
fn atof(s: &str) -> f32 {
    let t = s.trim_start();
    let mut end = 0;
    for i in (1..=t.len()).rev() {
        if t.is_char_boundary(i) && t[..i].parse::<f32>().is_ok() {
            end = i;
            break;
        }
    }
    t[..end].parse().unwrap_or(0.0)
}

fn eval_f<Dm: crate::noise::Domain<Value = f32>>(
    kind: NoiseKind,
    p: Dm,
    period: Dm::Period,
    periodic: bool,
    vector: bool,
) -> [D; 3] {
    let c = D::constant;
    if vector {
        let v: Vec3 = if periodic {
            kind.eval_periodic_vector(p, period).unwrap_or(Vec3::ZERO)
        } else {
            kind.eval_vector(p)
        };
        [c(v.x), c(v.y), c(v.z)]
    } else {
        let v = if periodic {
            kind.eval_periodic(p, period).unwrap_or(0.0)
        } else {
            kind.eval(p)
        };
        [c(v), c(0.0), c(0.0)]
    }
}

fn eval_d<Dm: crate::noise::Domain<Value = D>>(
    kind: NoiseKind,
    p: Dm,
    period: Dm::Period,
    periodic: bool,
    vector: bool,
) -> [D; 3] {
    if vector {
        let v: Dual2<Vec3> = if periodic {
            kind.eval_periodic_vector(p, period)
                .unwrap_or(Dual2::<Vec3>::constant(Vec3::ZERO))
        } else {
            kind.eval_vector(p)
        };
        [v.component(0), v.component(1), v.component(2)]
    } else {
        let v = if periodic {
            kind.eval_periodic(p, period).unwrap_or(D::constant(0.0))
        } else {
            kind.eval(p)
        };
        [v, D::constant(0.0), D::constant(0.0)]
    }
}

/// OIIO's `Strutil::splits(str, sep, maxsplit)`: at most `maxsplit` pieces (0: none
/// split off, the whole string), the last holding the rest; an empty `sep` splits at runs of
/// whitespace, dropping empty pieces, else every `sep` cuts (empty pieces kept).
fn split<'a>(s: &'a str, sep: &str, maxsplit: usize) -> Vec<&'a str> {
    let mut left = maxsplit as i64;
    let mut out = Vec::new();
    let b = s.as_bytes();
    if sep.is_empty() {
        let space = |c: u8| matches!(c, b' ' | b'\t' | b'\n' | b'\r' | b'\x0b' | b'\x0c');
        let (mut i, mut j, n) = (0, 0, b.len());
        while i < n {
            while i < n && space(b[i]) {
                i += 1;
            }
            j = i;
            while i < n && !space(b[i]) {
                i += 1;
            }
            if j < i {
                left -= 1;
                if left <= 0 {
                    break;
                }
                out.push(&s[j..i]);
                while i < n && space(b[i]) {
                    i += 1;
                }
                j = i;
            }
        }
        if j < n {
            out.push(&s[j..]);
        }
        return out;
    }
    let (mut i, mut j, n) = (0, 0, sep.len());
    while i + n <= b.len() {
        if &b[i..i + n] == sep.as_bytes() {
            left -= 1;
            if left <= 0 {
                break;
            }
            out.push(&s[j..i]);
            i += n;
            j = i;
        } else {
            i += 1;
        }
    }
    out.push(&s[j..]);
    out
}

/// Runs a `spline` / `splineinverse`. OSL reads outside the array for a knot count above
/// its length or below 4; here the count is clamped to the length, and with fewer than 4
/// knots the result is 0.
fn spline(regs: &mut Regs, basis: &super::spline::Basis, op: &super::inst::SplineOp) {
    use super::spline::{evaluate, inverse};
    let f = &mut regs.f;
    let count = op.count.map_or(op.len as i32, |c| regs.i[c as usize]);
    let count = count.min(op.len as i32);
    let (k, c) = (op.knots, op.comps);
    if count < 4 {
        for i in 0..op.dst.n {
            put_plain(f, op.dst, i, 0.0);
        }
        return;
    }
    let count = count as usize;
    if op.inverse {
        let knots = &f[k.off as usize..k.off as usize + count];
        let r = if op.duals {
            inverse(basis, getd(f, op.x, 0), knots, count)
        } else {
            D::constant(inverse(basis, get(f, op.x, 0), knots, count))
        };
        putd(f, op.dst, 0, r);
        return;
    }
    for j in 0..c {
        let at = |i: usize| i as u32 * c + j;
        let r = if op.duals {
            let knot = |i: usize| getd(f, k, at(i));
            evaluate(basis, getd(f, op.x, 0), count, knot)
        } else {
            let knot = |i: usize| get(f, k, at(i));
            D::constant(evaluate(basis, get(f, op.x, 0), count, knot))
        };
        putd(f, op.dst, j, r);
    }
}
