//! How a batch runs each instruction of a group, decided once per group: on all lanes at
//! once, lane by lane with a footprint, or — when some instruction can be neither — not at
//! all (the group is shaded one point at a time).

use super::footprint::{Footprint, Resets};
use super::lanewise::Each;
use super::soa::{SoaRegs, is_native};
use crate::vm::build::{GLOBALS_LEN, ShaderGroup};
use crate::vm::inst::{Inst, MatSrc};

/// How one instruction runs in a batch.
#[derive(Clone, Debug)]
pub(crate) enum Step {
    /// On every lane at once (`soa::run`), or control flow the batch loop runs itself.
    Native,
    /// Lane by lane, straight on the batch's registers.
    Each(Each),
    /// A closure instruction, lane by lane into each lane's arena.
    Closure,
    /// A transform between named spaces, no partials: each lane's matrix from its
    /// context (its memo of the last one), the point straight from the registers.
    Transform,
    /// Lane by lane through the one-point handler.
    Lane(Footprint),
}

/// A group's batch plan: its register image on every lane, and a step per instruction.
#[derive(Clone, Debug)]
pub(crate) struct Plan {
    /// Unique among the plans of a process: which image a batch's registers hold.
    pub id: u64,
    pub image: SoaRegs,
    /// Every register an instruction may write, with its image value: what a shade must
    /// reset (the others keep the image's values from shade to shade).
    pub resets: Resets,
    /// The offsets in the globals' block of the globals an instruction touches: what a
    /// shade writes of each point's globals.
    pub globals: Box<[usize]>,
    /// One per instruction of the group's code.
    pub code: Box<[Step]>,
    /// One per connection's copy.
    pub conns: Box<[Step]>,
}

fn is_control(inst: &Inst) -> bool {
    matches!(
        inst,
        Inst::Jump(_)
            | Inst::JumpIfZero { .. }
            | Inst::BranchCmpI { .. }
            | Inst::BranchCmpF1 { .. }
            | Inst::IBinaryJump { .. }
            | Inst::Exit
            | Inst::UseParam { .. }
    )
}

impl Plan {
    /// The plan of `g`, or the first instruction a batch cannot run.
    pub fn new(g: &ShaderGroup) -> Result<Plan, String> {
        let step = |inst: &Inst| {
            if is_native(inst) || is_control(inst) {
                return Ok(Step::Native);
            }
            match Footprint::of(inst) {
                Some(f) if f.within(&g.init) => Ok(match (inst, Each::of(inst)) {
                    (_, Some(e)) => Step::Each(e),
                    (Inst::Closure(_) | Inst::ClMul { .. } | Inst::ClAdd { .. }, _) => {
                        Step::Closure
                    }
                    (
                        Inst::Transform {
                            dst,
                            m: MatSrc::Spaces { .. },
                            ..
                        },
                        _,
                    ) if !dst.has_derivs() => Step::Transform,
                    _ => Step::Lane(f),
                }),
                _ => Err(format!("{inst:?}")),
            }
        };
        let code: Box<[Step]> = g.code.iter().map(step).collect::<Result<_, _>>()?;
        let conns: Box<[Step]> = g
            .conns
            .iter()
            .map(|c| match c.copy {
                // A connection's copy is run as a step, never as control flow.
                ref i if is_control(i) => Err(format!("{i:?}")),
                ref i => step(i),
            })
            .collect::<Result<_, _>>()?;
        let (mut written, mut touched) = (Footprint::default(), Footprint::default());
        let all = g.code.iter().zip(code.iter());
        for (inst, step) in all.chain(g.conns.iter().map(|c| &c.copy).zip(conns.iter())) {
            match step {
                Step::Native => {
                    let w = Footprint::written(inst);
                    touched.merge(&w);
                    touched.merge(&Footprint::read_native(inst));
                    written.merge(&w);
                }
                // What they write is within what they touch.
                Step::Each(_) | Step::Closure | Step::Transform | Step::Lane(_) => {
                    let f = Footprint::of(inst).unwrap_or_default();
                    touched.merge(&f);
                    written.merge(&f);
                }
            }
        }
        written.dedup();
        touched.dedup();
        let block = g.globals.block as usize;
        let globals = (touched.floats().iter())
            .map(|&k| k as usize)
            .filter(|k| (block..block + GLOBALS_LEN).contains(k))
            .map(|k| k - block)
            .collect();
        let Some(resets) = written.resets(&g.init) else {
            return Err("a write outside the group's registers".into());
        };
        static NEXT: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(1);
        Ok(Plan {
            id: NEXT.fetch_add(1, std::sync::atomic::Ordering::Relaxed),
            image: SoaRegs::broadcast(&g.init),
            resets,
            globals,
            code,
            conns,
        })
    }
}

impl ShaderGroup {
    /// The group's batch plan, made on first use; `None` when it shades one point at a
    /// time.
    pub(crate) fn batch_plan(&self) -> Option<&Plan> {
        self.batch.get_or_init(|| Plan::new(self).ok()).as_ref()
    }

    /// Whether [`BatchContext`](super::BatchContext) shades this group many points per
    /// dispatch (else it runs them one by one): `Err` names the first instruction that
    /// keeps it from doing so.
    pub fn batchable(&self) -> Result<(), String> {
        Plan::new(self).map(|_| ())
    }
}
