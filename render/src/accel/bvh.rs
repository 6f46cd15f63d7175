//! A 4-wide BVH, built by collapsing obvhs's PLOC BVH2: each node holds its up to four
//! children's boxes as SIMD lanes, so a ray tests all four at once. The same structure
//! serves the BLAS (primitives = triangles) and the TLAS (primitives = instances).

use super::quality::BuildQuality;
use glam::{Vec3A, Vec4};
use obvhs::aabb::Aabb;
use obvhs::bvh2::Bvh2;
use obvhs::bvh2::leaf_collapser::collapse;
use obvhs::bvh2::reinsertion::ReinsertionOptimizer;
use obvhs::ploc::PlocBuilder;

/// Marks an unused lane.
pub(crate) const NO_CHILD: u32 = u32::MAX;

#[derive(Clone, Copy, Debug)]
#[repr(C, align(64))]
pub(crate) struct Node4 {
    /// min x, max x, min y, max y, min z, max z; lane `i` is child `i`. Unused lanes hold
    /// an empty (inverted, infinite) box that no ray hits.
    pub b: [Vec4; 6],
    /// Inner child: its node index. Leaf: its first slot in `Bvh4::order`.
    pub child: [u32; 4],
    /// 0 for an inner child or an unused lane, else the number of slots in the leaf.
    pub count: [u32; 4],
}

impl Node4 {
    const EMPTY: Node4 = Node4 {
        b: [
            Vec4::INFINITY,
            Vec4::NEG_INFINITY,
            Vec4::INFINITY,
            Vec4::NEG_INFINITY,
            Vec4::INFINITY,
            Vec4::NEG_INFINITY,
        ],
        child: [NO_CHILD; 4],
        count: [0; 4],
    };

    fn set_lane(&mut self, lane: usize, b: &Aabb) {
        self.b[0][lane] = b.min.x;
        self.b[1][lane] = b.max.x;
        self.b[2][lane] = b.min.y;
        self.b[3][lane] = b.max.y;
        self.b[4][lane] = b.min.z;
        self.b[5][lane] = b.max.z;
    }

    fn bounds(&self) -> Aabb {
        Aabb {
            min: Vec3A::new(
                self.b[0].min_element(),
                self.b[2].min_element(),
                self.b[4].min_element(),
            ),
            max: Vec3A::new(
                self.b[1].max_element(),
                self.b[3].max_element(),
                self.b[5].max_element(),
            ),
        }
    }
}

#[derive(Clone, Debug, Default)]
pub(crate) struct Bvh4 {
    /// Root first; every child after its parent.
    pub nodes: Vec<Node4>,
    /// Leaf slot → primitive id. Leaves own contiguous slot ranges.
    pub order: Vec<u32>,
    /// Stack entries a traversal can need (3 per level below the root, plus one).
    pub stack_size: usize,
}

/// The empty box: neutral for unions, hit by no ray.
pub(crate) fn empty_box() -> Aabb {
    Aabb {
        min: Vec3A::INFINITY,
        max: Vec3A::NEG_INFINITY,
    }
}

/// Widens a box by one ulp on every side. Primitives then lie strictly inside their leaf
/// boxes, which makes the slab test safe for a ray that runs exactly in the plane of a
/// box face with a zero direction component: its `0 · ∞ = NaN` can then only arise on a
/// plane no primitive touches (see `traverse.rs`).
pub(crate) fn pad(b: Aabb) -> Aabb {
    if b.min.cmple(b.max).all() {
        Aabb {
            min: Vec3A::new(
                b.min.x.next_down(),
                b.min.y.next_down(),
                b.min.z.next_down(),
            ),
            max: Vec3A::new(b.max.x.next_up(), b.max.y.next_up(), b.max.z.next_up()),
        }
    } else {
        empty_box()
    }
}

impl Bvh4 {
    /// Builds over `boxes`, where `boxes[i]` bounds primitive `ids[i]`; every box must be
    /// finite and non-empty. Runs in the current rayon pool.
    pub(crate) fn build(boxes: &[Aabb], ids: &[u32], quality: BuildQuality) -> Bvh4 {
        if boxes.is_empty() {
            return Bvh4::default();
        }
        let p = quality.params();
        // obvhs leaves index `primitive_indices`, which equals the ids given only when
        // these are 0..n: build over positions in `boxes`, then map to `ids`.
        let mut bvh2 = PlocBuilder::with_capacity(boxes.len()).build(
            p.ploc_search_distance,
            boxes,
            (0..boxes.len() as u32).collect(),
            p.sort_precision,
            p.search_depth_threshold,
        );
        let mut reinsertion = ReinsertionOptimizer::default();
        reinsertion.run(&mut bvh2, p.reinsertion_batch_ratio, None);
        collapse(&mut bvh2, p.max_prims_per_leaf, p.collapse_traversal_cost);
        reinsertion.run(
            &mut bvh2,
            p.reinsertion_batch_ratio * p.post_collapse_reinsertion_batch_ratio_multiplier,
            None,
        );
        let mut bvh = Bvh4::from_bvh2(&bvh2);
        for slot in &mut bvh.order {
            *slot = ids[*slot as usize];
        }
        bvh
    }

    /// Collapses a BVH2: each node takes its two children, then repeatedly opens the
    /// inner child of largest surface area until it has four (the usual SAH-greedy
    /// collapse). Boxes are left for `refit` to fill.
    fn from_bvh2(b2: &Bvh2) -> Bvh4 {
        let mut out = Bvh4 {
            nodes: vec![Node4::EMPTY],
            order: b2.primitive_indices.clone(),
            stack_size: 1,
        };
        let Some(root) = b2.nodes.first() else {
            return Bvh4::default();
        };
        if root.is_leaf() {
            out.nodes[0].child[0] = root.first_index;
            out.nodes[0].count[0] = root.prim_count;
            return out;
        }
        let mut depth = 0usize;
        let mut todo = vec![(0u32, 0u32, 1usize)];
        while let Some((n2, n4, d)) = todo.pop() {
            depth = depth.max(d);
            let first = b2.nodes[n2 as usize].first_index;
            let mut kids = [first, first + 1, 0, 0];
            let mut len = 2;
            while len < 4 {
                let widest = (0..len)
                    .filter(|&k| !b2.nodes[kids[k] as usize].is_leaf())
                    .max_by(|&a, &b| {
                        let area = |k: usize| b2.nodes[kids[k] as usize].aabb().half_area();
                        area(a).total_cmp(&area(b))
                    });
                let Some(k) = widest else { break };
                let f = b2.nodes[kids[k] as usize].first_index;
                kids[k] = f;
                kids[len] = f + 1;
                len += 1;
            }
            for (lane, &k) in kids.iter().enumerate().take(len) {
                let c = &b2.nodes[k as usize];
                if c.is_leaf() {
                    out.nodes[n4 as usize].child[lane] = c.first_index;
                    out.nodes[n4 as usize].count[lane] = c.prim_count;
                } else {
                    let id = out.nodes.len() as u32;
                    out.nodes.push(Node4::EMPTY);
                    out.nodes[n4 as usize].child[lane] = id;
                    todo.push((k, id, d + 1));
                }
            }
        }
        out.stack_size = 3 * depth + 1;
        out
    }

    /// Recomputes every box bottom-up from the boxes of the slots (`slot_box(slot, id)`,
    /// empty for a primitive that must not be hit). Leaf boxes are padded by `pad`.
    pub(crate) fn refit(&mut self, slot_box: impl Fn(usize, u32) -> Aabb) {
        let order = &self.order;
        for i in (0..self.nodes.len()).rev() {
            for lane in 0..4 {
                let (child, count) = (self.nodes[i].child[lane], self.nodes[i].count[lane]);
                let b = if count > 0 {
                    let first = child as usize;
                    let mut b = empty_box();
                    let ids = order.get(first..first + count as usize).unwrap_or(&[]);
                    for (k, &id) in ids.iter().enumerate() {
                        let s = slot_box(first + k, id);
                        b = Aabb {
                            min: b.min.min(s.min),
                            max: b.max.max(s.max),
                        };
                    }
                    pad(b)
                } else if child != NO_CHILD {
                    self.nodes[child as usize].bounds()
                } else {
                    empty_box()
                };
                self.nodes[i].set_lane(lane, &b);
            }
        }
    }

    /// The root's box (empty for an empty BVH).
    pub(crate) fn bounds(&self) -> Aabb {
        self.nodes.first().map_or_else(empty_box, Node4::bounds)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn unit_boxes(n: usize) -> Vec<Aabb> {
        (0..n)
            .map(|i| {
                let p = Vec3A::new(i as f32, (i * 7 % 13) as f32, (i * 3 % 5) as f32);
                Aabb {
                    min: p,
                    max: p + 0.5,
                }
            })
            .collect()
    }

    /// Every slot is reached exactly once, every child after its parent, and each box
    /// holds its children.
    fn check(bvh: &Bvh4, n: usize) {
        let mut seen = vec![0u32; bvh.order.len()];
        for (i, node) in bvh.nodes.iter().enumerate() {
            for lane in 0..4 {
                let (c, k) = (node.child[lane], node.count[lane]);
                if k > 0 {
                    for s in c..c + k {
                        seen[s as usize] += 1;
                    }
                } else if c != NO_CHILD {
                    assert!(c as usize > i);
                    let inner = bvh.nodes[c as usize].bounds();
                    assert!(inner.min.x >= node.b[0][lane] && inner.max.x <= node.b[1][lane]);
                }
            }
        }
        assert!(seen.iter().all(|&s| s == 1));
        let mut ids = bvh.order.clone();
        ids.sort_unstable();
        assert_eq!(ids, (0..n as u32).map(|i| 3 * i + 1).collect::<Vec<_>>());
    }

    #[test]
    fn builds_cover_every_primitive_once() {
        for n in [1, 2, 3, 5, 17, 1000] {
            for q in [BuildQuality::Fast, BuildQuality::High] {
                let boxes = unit_boxes(n);
                let ids: Vec<u32> = (0..n as u32).map(|i| 3 * i + 1).collect();
                let mut bvh = Bvh4::build(&boxes, &ids, q);
                bvh.refit(|_, id| boxes[(id as usize - 1) / 3]);
                check(&bvh, n);
                let b = bvh.bounds();
                assert!(b.min.x < 0.0 && b.max.x > n as f32 - 0.5);
            }
        }
        assert!(Bvh4::build(&[], &[], BuildQuality::Fast).nodes.is_empty());
    }

    #[test]
    fn padding_widens_by_one_ulp_and_keeps_empty_boxes_empty() {
        let b = pad(Aabb {
            min: Vec3A::ZERO,
            max: Vec3A::ONE,
        });
        assert!(b.min.x < 0.0 && b.min.x > -1e-40);
        assert_eq!(b.max.x, 1.0f32.next_up());
        let e = pad(empty_box());
        assert!(e.min.x > e.max.x);
    }
}
