//! Pruning an upstream layer to what its connected outputs need.
//!
//! A pattern layer often computes more outputs than the network uses (`fbm` makes a float
//! and a colour; a material may read only the float). Before lowering such a layer, the
//! ops are marked live backwards from the symbols that matter — the connected outputs,
//! everything control flow reads, and what side-effect ops (`printf`, `warning`, `error`,
//! writes to globals) touch — through every op's `%argrw` reads, to a fixpoint (loops
//! feed values backwards). Ops whose written symbols are all dead are not lowered. Control
//! flow itself is always kept, so the structure of the code never changes.
//!
//! After a first lowering, what it decided at build time prunes further: an op folded to a
//! known value needs nothing at run time, so what it reads is not made live (it is kept,
//! emitting nothing, so the second lowering knows the same values). A closure multiplied by
//! a known zero weight is how most dead code in a material shows up. The arm an `if` on a
//! known condition does not take is not lowered at all, and reads nothing either.

use std::collections::HashSet;

use crate::oso::{Opcode, OsoFile, SymKind};

/// What a lowering decided at build time (see `fold`), by op and symbol index.
#[derive(Debug, Default)]
pub struct Folded {
    /// Ops that emitted no code: their result is known.
    pub ops: HashSet<u32>,
    /// Temporaries and locals with a known value.
    pub syms: HashSet<u32>,
    /// Ops in the arms that conditions known at build time do not take: they never run.
    pub skipped: HashSet<u32>,
}

fn side_effect(op: Opcode) -> bool {
    matches!(
        op,
        Opcode::Printf | Opcode::Warning | Opcode::Error | Opcode::Fprintf | Opcode::Setmessage
    ) || op.is_control()
        || matches!(op, Opcode::Exit | Opcode::End)
}

/// Which ops of `file` must run for the symbols in `needed` (by symbol index), given what a
/// lowering of it folded, if it was lowered.
pub fn live_ops(file: &OsoFile, needed: &[u32], folded: Option<&Folded>) -> Vec<bool> {
    let no_fold = Folded::default();
    let folded = folded.unwrap_or(&no_fold);
    let mut live_sym = vec![false; file.symbols.len()];
    for &s in needed {
        if let Some(x) = live_sym.get_mut(s as usize) {
            *x = true;
        }
    }
    for (i, s) in file.symbols.iter().enumerate() {
        // Writes to globals (P, N, Ci…) are seen by later layers and the renderer.
        if s.kind == SymKind::Global {
            live_sym[i] = true;
        }
    }
    let mut live = vec![false; file.code.len()];
    loop {
        let mut changed = false;
        for (pc, ins) in file.code.iter().enumerate() {
            let pc32 = pc as u32;
            if folded.skipped.contains(&pc32) {
                continue;
            }
            let keep = live[pc]
                || folded.ops.contains(&pc32)
                || side_effect(ins.opcode)
                || ins
                    .args
                    .iter()
                    .enumerate()
                    .any(|(i, a)| ins.access(i).writes() && live_sym[a.index()]);
            if !keep {
                continue;
            }
            if !live[pc] {
                live[pc] = true;
                changed = true;
            }
            if folded.ops.contains(&pc32) {
                continue;
            }
            for (i, a) in ins.args.iter().enumerate() {
                if ins.access(i).reads() && !live_sym[a.index()] && !folded.syms.contains(&a.0) {
                    live_sym[a.index()] = true;
                    changed = true;
                }
            }
        }
        if !changed {
            return live;
        }
    }
}
