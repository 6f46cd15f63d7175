//! BVH build quality: one of the renderer's speed/accuracy dials.

use obvhs::BvhBuildParams;

/// How much time a BVH build spends to make traversal faster.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum BuildQuality {
    /// For interactive edits: obvhs's `very_fast_build` (PLOC with the minimum search
    /// distance and a little reinsertion). About 2.3× faster to build than `High`.
    #[default]
    Fast,
    /// For final renders and the background pass after edits: obvhs's `medium_build`
    /// (wider PLOC search) with four times its reinsertion; traces faster.
    High,
}

impl BuildQuality {
    /// obvhs parameters; leaves hold at most 4 primitives, the width of a triangle
    /// packet, which measured faster than obvhs's default of 8 (see `benches/trace.rs`).
    pub(crate) fn params(self) -> BvhBuildParams {
        let mut p = match self {
            BuildQuality::Fast => BvhBuildParams::very_fast_build(),
            // Four times medium's reinsertion: on the trace bench's 1M triangles, 1.8× the
            // build time (0.46 → 0.81 s on 2 threads) for 2–4% more coherent rays per
            // second, a trade a final frame wins many times over.
            BuildQuality::High => BvhBuildParams {
                reinsertion_batch_ratio: 0.2,
                ..BvhBuildParams::medium_build()
            },
        };
        p.max_prims_per_leaf = 4;
        p
    }
}
