//! Batched shading: one group run over up to [`LANES`] points per call.
//!
//! The interpreter's cost per point is mostly its dispatch and register traffic, not the
//! arithmetic. A batch dispatches each instruction once for all its points, with the
//! registers lane-interleaved so the register-only instructions become vector operations
//! (`soa`). Instructions with services, closures or strings run lane by lane through the
//! one-point handlers, on each lane's own registers (`footprint` says which to copy in and
//! out), so every opcode means exactly what it means for one point.
//!
//! Control flow is uniform or falls back: while every point takes the same branch, the batch
//! runs together; at the first branch where they part, each point's registers are copied
//! out and each finishes the shade on its own with the one-point interpreter. Groups with an
//! instruction that has no batch form (see `plan`) are shaded point by point. Either way, a
//! point's results equal [`ShadingContext::execute`]'s, bit for bit.

mod footprint;
mod lanewise;
mod plan;
mod soa;

pub(crate) use plan::Plan;

use std::collections::HashSet;

use super::Services;
use super::build::{GLOBALS_LEN, ShaderGroup};
use super::exec::{ShadingContext, result_closure, write_globals};
use super::exec_closure::build;
use super::exec_geom::transform_value;
use super::globals::{ServicesShim, ShaderGlobals};
use super::inst::Inst;
use super::inst::MatSrc;
use super::regview::RegView;
use crate::closure::{ClosureArena, ClosureRef};
use glam::Mat4;
use plan::Step;
use soa::{Li, SoaRegs};

/// Points per batch.
pub const LANES: usize = 8;

/// Per-thread state for batched shading; reuse it from batch to batch.
pub struct BatchContext {
    soa: SoaRegs,
    /// One context per lane: its closure arena, strings and scratch, and registers for the
    /// instructions run lane by lane and for finishing alone.
    lanes: Vec<ShadingContext>,
    ran: Vec<bool>,
    /// The plan whose image `soa` holds (0: none).
    loaded: u64,
    /// Each lane's globals, written whole (every value of the block), then gathered.
    blocks: Box<[[f32; GLOBALS_LEN]; LANES]>,
    /// Where the globals' block starts in the registers of the group last shaded.
    block: usize,
    /// The once-per-op problems the batch has reported, for the group `group`.
    reported: HashSet<u32>,
    group: usize,
    n: usize,
    /// Whether the results are in the lanes' own registers (the points went their own ways,
    /// or the group is shaded point by point) rather than in `soa`.
    in_lanes: bool,
}

/// The points of a batch parted at a branch; each has finished the layer on its own.
struct Diverged;

/// What one batch shades.
struct Run<'a> {
    g: &'a ShaderGroup,
    plan: &'a Plan,
    sg: &'a [ShaderGlobals],
    svc: &'a [&'a dyn Services],
}

impl Default for BatchContext {
    fn default() -> Self {
        Self::new()
    }
}

impl BatchContext {
    pub fn new() -> Self {
        BatchContext {
            soa: SoaRegs::default(),
            lanes: (0..LANES)
                .map(|_| {
                    let mut lane = ShadingContext::new();
                    lane.deferred = Some(Vec::new());
                    lane
                })
                .collect(),
            ran: Vec::new(),
            loaded: 0,
            blocks: Box::new([[0.0; GLOBALS_LEN]; LANES]),
            block: 0,
            reported: HashSet::new(),
            group: 0,
            n: 0,
            in_lanes: true,
        }
    }

    /// Shades `sg.len()` points (at most [`LANES`]; `svc` holds each point's services) as
    /// [`ShadingContext::execute`] shades one. Read each point's results with
    /// [`result_closure`](Self::result_closure), [`arena`](Self::arena) and
    /// [`lane`](Self::lane).
    pub fn execute(&mut self, g: &ShaderGroup, sg: &[ShaderGlobals], svc: &[&dyn Services]) {
        let n = sg.len().min(svc.len()).min(LANES);
        self.n = n;
        self.in_lanes = true;
        if n == 0 {
            return;
        }
        // The batch's once-per-op reports, as one context's: for the group it shades.
        let id = g as *const ShaderGroup as usize;
        if id != self.group {
            self.reported.clear();
            self.group = id;
        }
        // Each lane's reports are its point's (which problems this point meets first);
        // `say` applies the batch's across the points, in point order.
        for lane in &mut self.lanes[..n] {
            lane.reported.clear();
        }
        self.block = g.globals.block as usize;
        let Some(plan) = g.batch_plan() else {
            for l in 0..n {
                self.lanes[l].execute(g, &sg[l], svc[l]);
            }
            self.say(&svc[..n]);
            return;
        };
        for lane in &mut self.lanes[..n] {
            lane.begin(g);
            let r = &lane.regs;
            if (r.f.len(), r.i.len(), r.s.len(), r.c.len())
                != (
                    g.init.f.len(),
                    g.init.i.len(),
                    g.init.s.len(),
                    g.init.c.len(),
                )
            {
                lane.regs.reset_from(&g.init);
            }
        }
        if self.loaded == plan.id {
            // SAFETY: the plan took `resets` from the group's image, which `soa`
            // is a copy of.
            unsafe { plan.resets.apply(&mut self.soa) };
        } else {
            self.soa.reset_from(&plan.image);
            self.loaded = plan.id;
        }
        // Each point's block, then each global the group touches as one register of all
        // lanes (lanes past `n` repeat the last point).
        let blocks = &mut self.blocks;
        for (l, b) in blocks.iter_mut().enumerate() {
            write_globals(b, &sg[l.min(n - 1)]);
        }
        let block = &mut self.soa.f[g.globals.block as usize..][..GLOBALS_LEN];
        for &k in plan.globals.iter() {
            block[k] = soa::Lanes(soa::lanes(|l| blocks[l][k]));
        }
        self.ran.clear();
        self.ran.resize(g.layers.len(), false);
        self.in_lanes = false;
        let run = Run {
            g,
            plan,
            sg: &sg[..n],
            svc: &svc[..n],
        };
        let layers = g.eager.iter().map(|&l| l as usize);
        for layer in layers.chain(g.layers.len().checked_sub(1)) {
            if self.in_lanes {
                for l in 0..n {
                    self.lanes[l].run_layer(g, layer, &sg[l], &ServicesShim(svc[l]));
                }
            } else if self.run_layer(&run, layer).is_err() {
                self.in_lanes = true;
            }
        }
        self.say(&svc[..n]);
    }

    /// The lanes' messages, point by point as one context would have said them, each
    /// once-per-op problem once for the batch (the first point's that met it).
    fn say(&mut self, svc: &[&dyn Services]) {
        for (lane, svc) in self.lanes.iter_mut().zip(svc) {
            let Some(kept) = &mut lane.deferred else {
                continue;
            };
            for (key, kind, text) in kept.drain(..) {
                if key.is_none_or(|k| self.reported.insert(k)) {
                    svc.message(kind, &text);
                }
            }
        }
    }

    /// Lane `l`'s registers, whole, into its own context: the batch's registers and all
    /// its globals (the batch holds only those its group touches).
    fn settle(&mut self, l: usize) {
        let x = &mut self.lanes[l];
        self.soa.store_lane(l, &mut x.regs);
        if let Some(block) = x.regs.f.get_mut(self.block..self.block + GLOBALS_LEN) {
            block.copy_from_slice(&self.blocks[l]);
        }
    }

    /// Points in the last batch.
    pub fn len(&self) -> usize {
        self.n
    }

    pub fn is_empty(&self) -> bool {
        self.n == 0
    }

    /// The closure point `lane` produced (see [`ShadingContext::result_closure`]); it lives
    /// in [`arena(lane)`](Self::arena).
    pub fn result_closure(&self, g: &ShaderGroup, lane: usize) -> ClosureRef {
        assert!(lane < self.n, "point {lane} of a batch of {}", self.n);
        if self.in_lanes {
            self.lanes[lane].result_closure(g)
        } else {
            result_closure(g, |k| self.soa.c[k as usize][lane])
        }
    }

    /// The closure arena of point `lane`.
    pub fn arena(&self, lane: usize) -> &ClosureArena {
        assert!(lane < self.n, "point {lane} of a batch of {}", self.n);
        self.lanes[lane].arena()
    }

    /// Point `lane`'s whole shade as a one-point context (for its symbols' values).
    pub fn lane(&mut self, lane: usize) -> &ShadingContext {
        assert!(lane < self.n, "point {lane} of a batch of {}", self.n);
        if !self.in_lanes {
            self.settle(lane);
        }
        &self.lanes[lane]
    }

    fn run_layer(&mut self, run: &Run<'_>, layer: usize) -> Result<(), Diverged> {
        if self.ran[layer] {
            return Ok(());
        }
        self.ran[layer] = true;
        self.run_from(run, layer, 0)
    }

    /// The batch form of `ShadingContext::run_from`.
    fn run_from(&mut self, run: &Run<'_>, layer: usize, start: usize) -> Result<(), Diverged> {
        let g = run.g;
        let range = g.layers[layer].code.clone();
        let (s, e) = (range.start as usize, range.end as usize);
        let (code, steps) = (&g.code[s..e], &run.plan.code[s..e]);
        let mut pc = start;
        while let Some(inst) = code.get(pc) {
            let at = pc;
            pc += 1;
            // SAFETY (the `unsafe` blocks): `soa` is a copy of the plan's image of `g`, and
            // the group's builder checked every instruction with `unchecked::in_bounds`
            // against that image's sizes.
            soa::native_match!(&mut self.soa, inst, {
                Inst::Jump(t) => pc = t as usize,
                Inst::JumpIfZero { cond, target } => {
                    let c = unsafe { self.soa.ia(cond) };
                    match self.agree(&c) {
                        Some(true) => {}
                        Some(false) => pc = target as usize,
                        None => {
                            let next = |l: usize| if c[l] == 0 { target as usize } else { pc };
                            return Err(self.diverge(run, layer, next));
                        }
                    }
                }
                Inst::BranchCmpI {
                    op,
                    dst,
                    a,
                    b,
                    target,
                } => {
                    let v = unsafe { self.soa.cmp_i(op, a, b) };
                    pc = self.branch(run, layer, dst, v, pc, target as usize)?;
                }
                Inst::BranchCmpF1 {
                    op,
                    dst,
                    a,
                    b,
                    target,
                } => {
                    let v = unsafe { self.soa.cmp_f(op, a, b) };
                    pc = self.branch(run, layer, dst, v, pc, target as usize)?;
                }
                Inst::IBinaryJump {
                    f,
                    dst,
                    a,
                    b,
                    target,
                } => {
                    unsafe { self.soa.set_ia(dst, self.soa.int_op(f, a, b)) };
                    pc = target as usize;
                }
                Inst::Exit => return Ok(()),
                Inst::UseParam { conn } => {
                    let c = &g.conns[conn as usize];
                    if self.run_layer(run, c.src_layer as usize).is_err() {
                        // Every point finished the source layer on its own: each does the
                        // copy and the rest of this layer on its own too.
                        for l in 0..self.n {
                            let (x, svc) = (&mut self.lanes[l], ServicesShim(run.svc[l]));
                            x.step(g, &c.copy, &run.sg[l], &svc);
                            x.run_from(g, layer, pc, &run.sg[l], &svc);
                        }
                        return Err(Diverged);
                    }
                    self.step(run, &c.copy, &run.plan.conns[conn as usize]);
                }
                Inst::CopyF1s { ref pairs, skip } => {
                    unsafe { soa::copy_pairs(&mut self.soa.f, pairs) };
                    pc += skip as usize;
                }
                Inst::CopyCs { ref pairs, skip } => {
                    unsafe { soa::copy_pairs(&mut self.soa.c, pairs) };
                    pc += skip as usize;
                }
                _ => self.step(run, inst, &steps[at]),
            })
        }
        Ok(())
    }

    /// A fused compare-and-branch: `v` into `dst`, then on to the next instruction but one
    /// (all true) or `target` (all false), or apart.
    fn branch(
        &mut self,
        run: &Run<'_>,
        layer: usize,
        dst: u32,
        v: Li,
        pc: usize,
        target: usize,
    ) -> Result<usize, Diverged> {
        // SAFETY: as in `run_from`.
        unsafe { self.soa.set_ia(dst, v) };
        match self.agree(&v) {
            Some(true) => Ok(pc + 1),
            Some(false) => Ok(target),
            None => Err(self.diverge(run, layer, |l| if v[l] != 0 { pc + 1 } else { target })),
        }
    }

    /// `Some(true)` when every point's `v` is non-zero, `Some(false)` when every one is
    /// zero, `None` when they differ.
    fn agree(&self, v: &Li) -> Option<bool> {
        let set = v[..self.n].iter().filter(|&&x| x != 0).count();
        match set {
            0 => Some(false),
            s if s == self.n => Some(true),
            _ => None,
        }
    }

    /// Each point goes on alone from its own `next` instruction of `layer`, with its own
    /// registers and the layers run so far.
    fn diverge(&mut self, run: &Run<'_>, layer: usize, next: impl Fn(usize) -> usize) -> Diverged {
        self.in_lanes = true;
        for l in 0..self.n {
            self.settle(l);
            let x = &mut self.lanes[l];
            x.ran.clone_from(&self.ran);
            x.run_from(run.g, layer, next(l), &run.sg[l], &ServicesShim(run.svc[l]));
        }
        Diverged
    }

    fn step(&mut self, run: &Run<'_>, inst: &Inst, step: &Step) {
        match step {
            // SAFETY: as in `run_from`.
            Step::Native => unsafe { soa::run(&mut self.soa, inst) },
            Step::Each(e) => e.run(&mut self.soa, run.sg),
            Step::Closure => {
                for (l, x) in self.lanes[..self.n].iter_mut().enumerate() {
                    let r = soa::Lane {
                        soa: &self.soa,
                        lane: l,
                    };
                    let (dst, c) = build(&mut x.arena, &x.strings, &mut x.scratch, run.g, inst, &r);
                    self.soa.c[dst as usize][l] = c;
                }
            }
            Step::Transform => {
                let Inst::Transform {
                    kind,
                    dst,
                    m: MatSrc::Spaces { from, to },
                    src,
                } = *inst
                else {
                    unreachable!("{inst:?} is not a transform between spaces")
                };
                for l in 0..self.n {
                    let (a, b) = (self.soa.s[from as usize][l], self.soa.s[to as usize][l]);
                    let svc = ServicesShim(run.svc[l]);
                    let m = self.lanes[l].space_matrix(run.g, &run.sg[l], &svc, a, Some(b));
                    let r = soa::Lane {
                        soa: &self.soa,
                        lane: l,
                    };
                    let v = transform_value(kind, m.unwrap_or(Mat4::IDENTITY), r.get3(src));
                    for (k, x) in v.to_array().into_iter().enumerate() {
                        self.soa.f[dst.off as usize + k][l] = x;
                    }
                }
            }
            Step::Lane(fp) => {
                for l in 0..self.n {
                    let soa = &mut self.soa;
                    let x = &mut self.lanes[l];
                    // SAFETY: the plan checked the footprint against the group's image;
                    // `soa` is a copy of it and `execute` gave each lane's registers its
                    // sizes.
                    unsafe { fp.load(soa, l, &mut x.regs) };
                    x.step(run.g, inst, &run.sg[l], &ServicesShim(run.svc[l]));
                    unsafe { fp.store(&x.regs, l, soa) };
                }
            }
        }
    }
}
