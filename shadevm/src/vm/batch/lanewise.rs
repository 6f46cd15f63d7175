//! The frequent instructions a batch runs lane by lane straight on its registers: forms
//! whose one-point handler reads only its operands' values and the point's globals, so a
//! lane needs no copy of its registers. Each computes what that handler computes, with
//! the same functions.

use glam::Vec3;

use super::LANES;
use super::soa::{Lanes, SoaRegs, lanes};
use crate::noise::perlin_lanes;
use crate::noise::{Dual2, NoiseKind};
use crate::vm::exec_geom::normalize_d;
use crate::vm::globals::ShaderGlobals;
use crate::vm::inst::{Inst, Tern};
use crate::vm::layout::F;
use crate::vm::math;

#[derive(Clone, Debug)]
pub(crate) enum Each {
    /// A float noise of a point, no partials, no period (the handler's fast path).
    Noise {
        kind: NoiseKind,
        dst: u32,
        p: F,
    },
    Dot {
        dst: u32,
        a: F,
        b: F,
    },
    Normalize {
        dst: u32,
        a: F,
    },
    Ternary {
        f: Tern,
        dst: F,
        a: F,
        b: F,
        c: F,
    },
    Backfacing {
        dst: u32,
    },
}

impl Each {
    /// The lane-wise form of `inst`, if it has one. Its registers are those of `inst`'s
    /// footprint, which the plan checks.
    pub fn of(inst: &Inst) -> Option<Each> {
        Some(match inst {
            Inst::Noise(op)
                if op.dst.n == 1
                    && op.p.n == 3
                    && op.t.is_none()
                    && !op.periodic
                    && !op.dst.has_derivs() =>
            {
                Each::Noise {
                    kind: op.kind?,
                    dst: op.dst.off,
                    p: op.p,
                }
            }
            Inst::Dot { dst, a, b } if !dst.has_derivs() => Each::Dot {
                dst: dst.off,
                a: *a,
                b: *b,
            },
            Inst::Normalize { dst, a } if !dst.has_derivs() => Each::Normalize {
                dst: dst.off,
                a: *a,
            },
            Inst::Ternary { f, dst, a, b, c } if !dst.has_derivs() => Each::Ternary {
                f: *f,
                dst: *dst,
                a: *a,
                b: *b,
                c: *c,
            },
            Inst::Backfacing { dst } => Each::Backfacing { dst: *dst },
            _ => return None,
        })
    }

    /// Runs on lanes `0..sg.len()`; the operation is chosen once for the lanes.
    pub fn run(&self, r: &mut SoaRegs, sg: &[ShaderGlobals]) {
        let n = sg.len();
        let f = &mut r.f;
        match *self {
            Each::Noise { kind, dst, p } => {
                let v: [f32; LANES] = match kind {
                    // Perlin's, the pattern noise, over the lanes at once.
                    NoiseKind::Perlin | NoiseKind::UPerlin => {
                        let c = |k: u32| f[(p.off + k) as usize];
                        let r = perlin_lanes::snoise3(&c(0), &c(1), &c(2));
                        if kind == NoiseKind::Perlin {
                            r
                        } else {
                            // `noise::unsigned`.
                            r.map(|x| (x + 1.0) * 0.5)
                        }
                    }
                    _ => lanes(|l| if l < n { kind.eval(get3(f, p, l)) } else { 0.0 }),
                };
                f[dst as usize] = Lanes(v);
            }
            Each::Dot { dst, a, b } => {
                let v: [f32; LANES] = lanes(|l| get3(f, a, l).dot(get3(f, b, l)));
                f[dst as usize] = Lanes(v);
            }
            Each::Normalize { dst, a } => {
                for l in 0..n {
                    let v = normalize_d(Dual2::<Vec3>::constant(get3(f, a, l))).val;
                    for (k, x) in v.to_array().into_iter().enumerate() {
                        f[dst as usize + k][l] = x;
                    }
                }
            }
            // Value by value in order, as the handler goes.
            Each::Ternary {
                f: op,
                dst,
                a,
                b,
                c,
            } => {
                for k in 0..dst.n {
                    let v: [f32; LANES] = lanes(|l| {
                        math::ternary(op, get(f, a, k, l), get(f, b, k, l), get(f, c, k, l))
                    });
                    f[(dst.off + k) as usize] = Lanes(v);
                }
            }
            Each::Backfacing { dst } => {
                for (l, sg) in sg.iter().enumerate() {
                    r.i[dst as usize][l] = sg.backfacing as i32;
                }
            }
        }
    }
}

/// Value `k` of operand `o` on lane `l` (a one-value operand broadcasts), as `access::get`.
#[inline(always)]
fn get(f: &[Lanes<f32>], o: F, k: u32, l: usize) -> f32 {
    f[(o.off + if o.n == 1 { 0 } else { k }) as usize][l]
}

#[inline(always)]
fn get3(f: &[Lanes<f32>], o: F, l: usize) -> Vec3 {
    Vec3::new(get(f, o, 0, l), get(f, o, 1, l), get(f, o, 2, l))
}
