//! BVH build quality: one of the renderer's speed/accuracy dials.

use obvhs::BvhBuildParams;

/// How much time a BVH build spends to make traversal faster.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum BuildQuality {
    /// For interactive edits: obvhs's `very_fast_build` (PLOC with the minimum search
    /// distance and a little reinsertion). About 2× faster to build than `High`.
    #[default]
    Fast,
    /// For final renders and the background pass after edits: obvhs's `medium_build`
    /// (wider PLOC search, more reinsertion); traces faster.
    High,
}

impl BuildQuality {
    /// obvhs parameters; leaves hold at most 4 primitives, the width of a triangle
    /// packet, which measured faster than obvhs's default of 8 (see `benches/trace.rs`).
    pub(crate) fn params(self) -> BvhBuildParams {
        let mut p = match self {
            BuildQuality::Fast => BvhBuildParams::very_fast_build(),
            BuildQuality::High => BvhBuildParams::medium_build(),
        };
        p.max_prims_per_leaf = 4;
        p
    }
}
