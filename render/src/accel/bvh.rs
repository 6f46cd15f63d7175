//! A wide BVH, built by collapsing obvhs's PLOC BVH2: each node holds its up to `WIDTH`
//! children's boxes as SIMD lanes, so a ray tests them all at once. The same structure
//! serves the BLAS (primitives = triangles) and the TLAS (primitives = instances).

use super::quality::BuildQuality;
use super::subnormal::{above, below};
use glam::Vec3A;
use obvhs::aabb::Aabb;
use obvhs::bvh2::Bvh2;
use obvhs::bvh2::leaf_collapser::collapse;
use obvhs::bvh2::reinsertion::ReinsertionOptimizer;
use obvhs::ploc::PlocBuilder;

/// A child reference: an inner node's index, or a leaf (`LEAF` set) of up to a unit of
/// slots, starting at a multiple of the unit (`Bvh::unit_shift`: a BLAS's unit is 4 slots,
/// so that each leaf's triangles are one packet; a TLAS's is 1, so its instance slots are
/// dense): its first slot / unit in bits 2..31 and its slot count − 1 in bits 0..2.
pub(crate) const LEAF: u32 = 1 << 31;
/// An unused lane (its box is empty, so no ray reaches it).
pub(crate) const NO_CHILD: u32 = u32::MAX;
/// Padding in `Bvh::order` after a leaf of fewer than 4 slots.
pub(crate) const NO_PRIM: u32 = u32::MAX;
/// Primitives a BVH can hold (leaf references address 2^29 units, and a leaf of one
/// primitive takes a unit): beyond, the rest are left out.
pub(crate) const MAX_PRIMS: usize = 1 << 28;
/// Slots one BLAS leaf holds: the width of a triangle packet (the largest unit).
pub(crate) const LEAF_SIZE: usize = 4;
/// Children per node: 8 is one AVX register per box plane (on CPUs without AVX, two SSE
/// halves), and against 4 it takes a third fewer levels to reach a leaf.
pub(crate) const WIDTH: usize = 8;

/// One f32 per child, aligned for a full-width vector load.
#[derive(Clone, Copy, Debug, PartialEq)]
#[repr(C, align(32))]
pub(crate) struct Lanes(pub [f32; WIDTH]);

impl Lanes {
    pub(crate) const fn splat(x: f32) -> Lanes {
        Lanes([x; WIDTH])
    }

    fn min_element(&self) -> f32 {
        self.0.iter().copied().fold(f32::INFINITY, f32::min)
    }

    fn max_element(&self) -> f32 {
        self.0.iter().copied().fold(f32::NEG_INFINITY, f32::max)
    }
}

fn leaf_ref(first: usize, count: usize, unit_shift: u32) -> u32 {
    LEAF | ((first >> unit_shift) as u32) << 2 | (count as u32 - 1)
}

#[derive(Clone, Copy, Debug)]
#[repr(C, align(64))]
pub(crate) struct Node {
    /// `b[axis][0]` the minima, `b[axis][1]` the maxima; lane `i` is child `i`. Unused
    /// lanes hold an empty (inverted, infinite) box that no ray hits.
    pub b: [[Lanes; 2]; 3],
    pub child: [u32; WIDTH],
}

impl Node {
    const EMPTY: Node = Node {
        b: [[Lanes::splat(f32::INFINITY), Lanes::splat(f32::NEG_INFINITY)]; 3],
        child: [NO_CHILD; WIDTH],
    };

    fn set_lane(&mut self, lane: usize, b: &Aabb) {
        for axis in 0..3 {
            self.b[axis][0].0[lane] = b.min[axis];
            self.b[axis][1].0[lane] = b.max[axis];
        }
    }

    fn bounds(&self) -> Aabb {
        let lo = |a: usize| self.b[a][0].min_element();
        let hi = |a: usize| self.b[a][1].max_element();
        Aabb {
            min: Vec3A::new(lo(0), lo(1), lo(2)),
            max: Vec3A::new(hi(0), hi(1), hi(2)),
        }
    }
}

#[derive(Clone, Debug, Default)]
pub(crate) struct Bvh {
    /// Root first; every child after its parent.
    pub nodes: Vec<Node>,
    /// Leaf slot → primitive id. Leaves own contiguous slot ranges.
    pub order: Vec<u32>,
    /// Stack entries a traversal can need (`WIDTH − 1` per level below the root, plus
    /// one).
    pub stack_size: usize,
    /// log2 of the slots of a leaf unit: leaves hold at most one unit and start at a
    /// multiple of it, padded with `NO_PRIM`.
    pub unit_shift: u32,
}

/// Each node's place in its parent and each leaf's in its node, as `node · WIDTH + lane`
/// (`NO_CHILD` for the root): the way up from a primitive.
#[derive(Clone, Debug, Default)]
pub(crate) struct Links {
    /// Node index → where it hangs.
    node: Vec<u32>,
    /// Leaf (first slot / unit) → where it hangs.
    leaf: Vec<u32>,
}

/// The empty box: neutral for unions, hit by no ray.
pub(crate) fn empty_box() -> Aabb {
    Aabb {
        min: Vec3A::INFINITY,
        max: Vec3A::NEG_INFINITY,
    }
}

/// Widens a box by one ulp on every side (to the smallest normal around 0, see
/// `subnormal`). Primitives then lie strictly inside their leaf
/// boxes, which makes the slab test safe for a ray that runs exactly in the plane of a
/// box face with a zero direction component: its `0 · ∞ = NaN` can then only arise on a
/// plane no primitive touches (see `traverse.rs`).
pub(crate) fn pad(b: Aabb) -> Aabb {
    if b.min.cmple(b.max).all() {
        Aabb {
            min: Vec3A::new(below(b.min.x), below(b.min.y), below(b.min.z)),
            max: Vec3A::new(above(b.max.x), above(b.max.y), above(b.max.z)),
        }
    } else {
        empty_box()
    }
}

impl Bvh {
    /// Builds over `boxes`, where `boxes[i]` bounds primitive `ids[i]`; every box must be
    /// finite and non-empty, with leaves of at most `unit` slots (1, 2 or `LEAF_SIZE`).
    /// Only the first `MAX_PRIMS` are used. Runs in the current rayon pool.
    pub(crate) fn build(boxes: &[Aabb], ids: &[u32], quality: BuildQuality, unit: usize) -> Bvh {
        let n = boxes.len().min(ids.len()).min(MAX_PRIMS);
        let (boxes, ids) = (&boxes[..n], &ids[..n]);
        if boxes.is_empty() {
            return Bvh::default();
        }
        let unit = unit.clamp(1, LEAF_SIZE).next_power_of_two();
        let mut p = quality.params();
        p.max_prims_per_leaf = unit as u32;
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
        let mut bvh = Bvh::from_bvh2(&bvh2, unit.trailing_zeros());
        for slot in &mut bvh.order {
            if *slot != NO_PRIM {
                *slot = ids[*slot as usize];
            }
        }
        bvh
    }

    /// Collapses a BVH2: each node takes its two children, then repeatedly opens the
    /// inner child of largest surface area until it has `WIDTH` (the usual SAH-greedy
    /// collapse). Leaves get their primitives copied to `order` in traversal order, each
    /// leaf at a multiple of the unit. Boxes are left for `refit` to fill.
    fn from_bvh2(b2: &Bvh2, unit_shift: u32) -> Bvh {
        let mut out = Bvh {
            nodes: vec![Node::EMPTY],
            order: Vec::with_capacity(b2.primitive_indices.len() << unit_shift.min(1)),
            stack_size: 1,
            unit_shift,
        };
        let Some(root) = b2.nodes.first() else {
            return Bvh::default();
        };
        let prims = |n: &obvhs::bvh2::node::Bvh2Node| {
            let first = n.first_index as usize;
            b2.primitive_indices
                .get(first..first + n.prim_count as usize)
                .unwrap_or(&[])
        };
        let mut depth = 1usize;
        let mut todo = Vec::new();
        if root.is_leaf() {
            let r = out.leaf(prims(root), 1, &mut depth);
            out.nodes[0].child[0] = r;
        } else {
            todo.push((0u32, 0u32, 1usize));
        }
        while let Some((n2, nw, d)) = todo.pop() {
            depth = depth.max(d);
            let first = b2.nodes[n2 as usize].first_index;
            let mut kids = [0; WIDTH];
            kids[..2].copy_from_slice(&[first, first + 1]);
            let mut len = 2;
            while len < WIDTH {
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
                let r = if c.is_leaf() {
                    out.leaf(prims(c), d + 1, &mut depth)
                } else {
                    let id = out.nodes.len() as u32;
                    out.nodes.push(Node::EMPTY);
                    todo.push((k, id, d + 1));
                    id
                };
                out.nodes[nw as usize].child[lane] = r;
            }
        }
        out.stack_size = (WIDTH - 1) * depth + 1;
        out
    }

    /// (first slot, count) of a leaf reference.
    #[inline(always)]
    pub(crate) fn leaf_range(&self, r: u32) -> (u32, u32) {
        (((r & !LEAF) >> 2) << self.unit_shift, (r & 3) + 1)
    }

    /// A reference to `prims`, appended to `order`: one leaf, or (past a unit, which
    /// our build parameters never produce) a subtree of leaves.
    fn leaf(&mut self, prims: &[u32], d: usize, depth: &mut usize) -> u32 {
        let unit = 1usize << self.unit_shift;
        if prims.len() <= unit {
            let first = self.order.len();
            self.order.extend_from_slice(prims);
            self.order.resize(first + unit, NO_PRIM);
            return leaf_ref(first, prims.len().max(1), self.unit_shift);
        }
        let id = self.nodes.len();
        self.nodes.push(Node::EMPTY);
        *depth = (*depth).max(d + 1);
        for (lane, part) in prims.chunks(prims.len().div_ceil(WIDTH)).enumerate() {
            let r = self.leaf(part, d + 1, depth);
            self.nodes[id].child[lane] = r;
        }
        id as u32
    }

    /// Recomputes every box bottom-up from the boxes of the slots (`slot_box(slot, id)`,
    /// empty for a primitive that must not be hit). Leaf boxes are padded by `pad`.
    pub(crate) fn refit(&mut self, slot_box: impl Fn(usize, u32) -> Aabb) {
        for i in (0..self.nodes.len()).rev() {
            for lane in 0..WIDTH {
                let b = self.child_box(self.nodes[i].child[lane], &slot_box);
                self.nodes[i].set_lane(lane, &b);
            }
        }
    }

    /// The box of a child reference, from its slots' boxes or its node's lanes.
    fn child_box(&self, child: u32, slot_box: &impl Fn(usize, u32) -> Aabb) -> Aabb {
        if child == NO_CHILD {
            empty_box()
        } else if child & LEAF != 0 {
            let (first, count) = self.leaf_range(child);
            let first = first as usize;
            let ids = self.order.get(first..first + count as usize).unwrap_or(&[]);
            let b = (ids.iter().enumerate()).fold(empty_box(), |b, (k, &id)| {
                let s = slot_box(first + k, id);
                Aabb {
                    min: b.min.min(s.min),
                    max: b.max.max(s.max),
                }
            });
            pad(b)
        } else {
            self.nodes[child as usize].bounds()
        }
    }

    /// Where each node and each leaf hangs, for [`Bvh::refit_slots`].
    pub(crate) fn links(&self) -> Links {
        let mut links = Links {
            node: vec![NO_CHILD; self.nodes.len()],
            leaf: vec![NO_CHILD; self.order.len() >> self.unit_shift],
        };
        for (i, n) in self.nodes.iter().enumerate() {
            for (lane, &child) in n.child.iter().enumerate() {
                let at = (i * WIDTH + lane) as u32;
                if child == NO_CHILD {
                    continue;
                }
                if child & LEAF != 0 {
                    links.leaf[self.leaf_range(child).0 as usize >> self.unit_shift] = at;
                } else {
                    links.node[child as usize] = at;
                }
            }
        }
        links
    }

    /// [`Bvh::refit`] after only the primitives in `slots` moved: their leaves' boxes
    /// and those of the nodes above them, a few per slot instead of the whole tree.
    /// `links` must be this tree's.
    pub(crate) fn refit_slots(
        &mut self,
        links: &Links,
        slots: impl IntoIterator<Item = usize>,
        slot_box: impl Fn(usize, u32) -> Aabb,
    ) {
        for slot in slots {
            let Some(&(mut at)) = links.leaf.get(slot >> self.unit_shift) else {
                continue;
            };
            while at != NO_CHILD {
                let (node, lane) = (at as usize / WIDTH, at as usize % WIDTH);
                let b = self.child_box(self.nodes[node].child[lane], &slot_box);
                self.nodes[node].set_lane(lane, &b);
                at = links.node[node];
            }
        }
    }

    /// The root's box (empty for an empty BVH).
    pub(crate) fn bounds(&self) -> Aabb {
        self.nodes.first().map_or_else(empty_box, Node::bounds)
    }
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;

    /// `depth` nested nodes, node i holding a leaf of one unit box (slot 4i) and node
    /// i + 1; its stack needs (WIDTH − 1)·depth + 1 entries.
    pub(crate) fn chain(depth: usize) -> Bvh {
        let mut bvh = Bvh {
            nodes: vec![Node::EMPTY; depth],
            order: Vec::new(),
            stack_size: (WIDTH - 1) * depth + 1,
            unit_shift: 2,
        };
        for i in 0..depth {
            let first = bvh.order.len();
            bvh.order.extend([i as u32, NO_PRIM, NO_PRIM, NO_PRIM]);
            bvh.nodes[i].child[0] = leaf_ref(first, 1, 2);
            if i + 1 < depth {
                bvh.nodes[i].child[1] = (i + 1) as u32;
            }
        }
        bvh.refit(|_, _| Aabb {
            min: Vec3A::ZERO,
            max: Vec3A::ONE,
        });
        bvh
    }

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
    fn check(bvh: &Bvh, n: usize, ids: &[u32]) {
        let mut seen = vec![0u32; bvh.order.len()];
        for (i, node) in bvh.nodes.iter().enumerate() {
            for lane in 0..WIDTH {
                let c = node.child[lane];
                if c == NO_CHILD {
                    continue;
                }
                if c & LEAF != 0 {
                    let (first, count) = bvh.leaf_range(c);
                    for s in first..first + count {
                        seen[s as usize] += 1;
                    }
                } else {
                    assert!(c as usize > i);
                    let inner = bvh.nodes[c as usize].bounds();
                    assert!(
                        inner.min.x >= node.b[0][0].0[lane] && inner.max.x <= node.b[0][1].0[lane]
                    );
                }
            }
        }
        for (s, &id) in seen.iter().zip(&bvh.order) {
            assert_eq!(*s, (id != NO_PRIM) as u32);
        }
        let mut sorted: Vec<u32> = bvh
            .order
            .iter()
            .copied()
            .filter(|&i| i != NO_PRIM)
            .collect();
        sorted.sort_unstable();
        assert_eq!(sorted.len(), n);
        assert_eq!(sorted, ids);
    }

    #[test]
    fn builds_cover_every_primitive_once() {
        for n in [1, 2, 3, 5, 17, 1000] {
            for (q, unit) in [
                (BuildQuality::Fast, LEAF_SIZE),
                (BuildQuality::High, LEAF_SIZE),
                (BuildQuality::Fast, 1),
                (BuildQuality::High, 2),
            ] {
                let boxes = unit_boxes(n);
                let ids: Vec<u32> = (0..n as u32).map(|i| 3 * i + 1).collect();
                let mut bvh = Bvh::build(&boxes, &ids, q, unit);
                assert_eq!(bvh.order.len() % unit, 0);
                if unit == 1 {
                    // Dense: no padding.
                    assert_eq!(bvh.order.len(), n);
                }
                bvh.refit(|_, id| boxes[(id as usize - 1) / 3]);
                check(&bvh, n, &ids);
                let b = bvh.bounds();
                assert!(b.min.x < 0.0 && b.max.x > n as f32 - 0.5);
            }
        }
        assert!(
            Bvh::build(&[], &[], BuildQuality::Fast, LEAF_SIZE)
                .nodes
                .is_empty()
        );
    }

    #[test]
    fn refitting_the_moved_slots_equals_refitting_everything() {
        for (n, unit) in [
            (1, 4),
            (5, 4),
            (300, 4),
            (5000, 4),
            (5, 1),
            (300, 1),
            (5000, 1),
        ] {
            let mut boxes = unit_boxes(n);
            let ids: Vec<u32> = (0..n as u32).collect();
            let mut bvh = Bvh::build(&boxes, &ids, BuildQuality::Fast, unit);
            bvh.refit(|_, id| boxes[id as usize]);
            let links = bvh.links();
            let mut moved = Vec::new();
            for k in (0..n).step_by(7) {
                let d = Vec3A::new(k as f32 * 0.01 - 3.0, 2.0, -(k as f32));
                boxes[k] = Aabb {
                    min: boxes[k].min + d,
                    max: boxes[k].max + d,
                };
                moved.push(k as u32);
            }
            let slots = (bvh.order.iter().enumerate())
                .filter(|(_, id)| moved.contains(id))
                .map(|(s, _)| s);
            let mut partial = bvh.clone();
            partial.refit_slots(&links, slots, |_, id| boxes[id as usize]);
            bvh.refit(|_, id| boxes[id as usize]);
            for (a, b) in partial.nodes.iter().zip(&bvh.nodes) {
                assert_eq!(a.b, b.b, "{n}");
            }
        }
    }

    #[test]
    fn oversized_leaves_become_subtrees() {
        let mut bvh = Bvh {
            nodes: vec![Node::EMPTY],
            order: Vec::new(),
            stack_size: 1,
            unit_shift: 2,
        };
        let mut depth = 1;
        let prims: Vec<u32> = (0..40).collect();
        let r = bvh.leaf(&prims, 1, &mut depth);
        bvh.nodes[0].child[0] = r;
        let boxes = unit_boxes(40);
        bvh.refit(|_, id| boxes[id as usize]);
        check(&bvh, 40, &prims);
        assert_eq!(bvh.leaf_range(leaf_ref(12344, 4, 2)), (12344, 4));
        assert_eq!(bvh.order.len() % LEAF_SIZE, 0);
    }

    #[test]
    fn padding_widens_by_one_ulp_and_keeps_empty_boxes_empty() {
        let b = pad(Aabb {
            min: Vec3A::ZERO,
            max: Vec3A::ONE,
        });
        assert_eq!(b.min.x, -f32::MIN_POSITIVE);
        assert_eq!(b.max.x, 1.0f32.next_up());
        let e = pad(empty_box());
        assert!(e.min.x > e.max.x);
    }
}
