//! Ear clipping of one polygon with holes in 2D, after mapbox's earcut (v2.2): holes are
//! bridged into the outer ring (Eberly's method), ears are cut with a z-order hash for big
//! rings, and rings the plain pass cannot finish go through point filtering, the cure of
//! local self-intersections and splitting along a valid diagonal.
//!
//! Differences from earcut.js, each for robustness: the passes run from a work list, not by
//! recursion (no stack overflow on huge rings); every loop draws on a work budget, so a
//! hostile ring cannot hang the renderer (the face is then reported incomplete); the hash
//! box covers the holes too, so a hole outside its face cannot corrupt the z-order.

const NIL: u32 = u32::MAX;

/// Work allowed for one face: generous for any sane polygon (earcut is near-linear with the
/// hash), bounded for a degenerate or self-intersecting one.
fn budget_for(n: usize) -> u64 {
    let n = n as u64;
    let log = 64 - n.leading_zeros() as u64;
    50_000_000 + 64 * n * log
}

#[derive(Clone, Copy)]
struct Node {
    /// Index of the vertex in the face's point list.
    i: u32,
    x: f64,
    y: f64,
    prev: u32,
    next: u32,
    z: u32,
    prev_z: u32,
    next_z: u32,
    /// A single-point hole: never filtered away.
    steiner: bool,
}

/// Reusable state; one per thread.
#[derive(Default)]
pub(super) struct Earcut {
    n: Vec<Node>,
    queue: Vec<u32>,
    work: Vec<(u32, u8)>,
    budget: u64,
    exhausted: bool,
    incomplete: bool,
    min_x: f64,
    min_y: f64,
    /// 0 when the ring is small enough to test ears by a plain scan.
    inv_size: f64,
}

/// Result of one face: triangles were appended either way.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum Outcome {
    Complete,
    /// Part of the ring could not be cut into ears (self-intersecting input) or the work
    /// budget ran out.
    Incomplete,
}

impl Earcut {
    /// Triangulates the ring `pts[..holes[0]]` with holes `pts[holes[k]..holes[k+1]]`.
    /// The outer ring may have either orientation; triangles are appended to `out` as
    /// indices into `pts`, counter-clockwise (positive area).
    pub(super) fn run(
        &mut self,
        pts: &[[f64; 2]],
        holes: &[usize],
        out: &mut Vec<[u32; 3]>,
    ) -> Outcome {
        self.n.clear();
        self.budget = budget_for(pts.len());
        self.exhausted = false;
        self.incomplete = false;
        self.inv_size = 0.0;
        let outer_end = holes.first().copied().unwrap_or(pts.len()).min(pts.len());
        let mut outer = self.linked_list(pts, 0, outer_end, true);
        if outer == NIL || self.next(outer) == self.prev(outer) {
            return Outcome::Complete;
        }
        if !holes.is_empty() {
            outer = self.eliminate_holes(pts, holes, outer);
        }
        if pts.len() > 80 {
            let (mut x0, mut y0) = (f64::INFINITY, f64::INFINITY);
            let (mut x1, mut y1) = (f64::NEG_INFINITY, f64::NEG_INFINITY);
            for p in pts {
                x0 = x0.min(p[0]);
                y0 = y0.min(p[1]);
                x1 = x1.max(p[0]);
                y1 = y1.max(p[1]);
            }
            let size = (x1 - x0).max(y1 - y0);
            if size > 0.0 && size.is_finite() {
                self.min_x = x0;
                self.min_y = y0;
                self.inv_size = 32767.0 / size;
            }
        }
        self.earcut_linked(outer, out);
        if self.exhausted || self.incomplete {
            Outcome::Incomplete
        } else {
            Outcome::Complete
        }
    }

    fn spend(&mut self, steps: u64) -> bool {
        if self.budget < steps {
            self.budget = 0;
            self.exhausted = true;
            return false;
        }
        self.budget -= steps;
        true
    }

    #[inline]
    fn next(&self, p: u32) -> u32 {
        self.n[p as usize].next
    }
    #[inline]
    fn prev(&self, p: u32) -> u32 {
        self.n[p as usize].prev
    }
    #[inline]
    fn node(&self, p: u32) -> &Node {
        &self.n[p as usize]
    }

    /// A circular doubly linked list of `pts[start..end]` in the requested orientation
    /// (`ccw`: counter-clockwise, for the outer ring; holes go clockwise).
    fn linked_list(&mut self, pts: &[[f64; 2]], start: usize, end: usize, ccw: bool) -> u32 {
        let mut last = NIL;
        if start >= end {
            return NIL;
        }
        if ccw == (signed_area(&pts[start..end]) > 0.0) {
            for (i, p) in pts.iter().enumerate().take(end).skip(start) {
                last = self.insert_node(i as u32, *p, last);
            }
        } else {
            for i in (start..end).rev() {
                last = self.insert_node(i as u32, pts[i], last);
            }
        }
        if last != NIL && self.equals(last, self.next(last)) {
            self.remove_node(last);
            last = self.next(last);
        }
        last
    }

    /// Removes duplicate and collinear points between `start` and `end`.
    fn filter_points(&mut self, start: u32, end: u32) -> u32 {
        if start == NIL {
            return start;
        }
        let mut end = if end == NIL { start } else { end };
        let mut p = start;
        loop {
            if !self.spend(1) {
                return end;
            }
            let mut again = false;
            let (pp, pn) = (self.prev(p), self.next(p));
            if !self.node(p).steiner && (self.equals(p, pn) || self.area(pp, p, pn) == 0.0) {
                self.remove_node(p);
                p = pp;
                end = pp;
                if p == self.next(p) {
                    break;
                }
                again = true;
            } else {
                p = pn;
            }
            if !again && p == end {
                break;
            }
        }
        end
    }

    fn earcut_linked(&mut self, start: u32, out: &mut Vec<[u32; 3]>) {
        self.work.clear();
        self.work.push((start, 0));
        while let Some((mut ear, pass)) = self.work.pop() {
            if ear == NIL || self.exhausted {
                continue;
            }
            if pass == 0 && self.inv_size != 0.0 {
                self.index_curve(ear);
            }
            let mut stop = ear;
            while self.prev(ear) != self.next(ear) {
                if !self.spend(1) {
                    return;
                }
                let (prev, next) = (self.prev(ear), self.next(ear));
                let is_ear = if self.inv_size != 0.0 {
                    self.is_ear_hashed(ear)
                } else {
                    self.is_ear(ear)
                };
                if self.exhausted {
                    return;
                }
                if is_ear {
                    out.push([self.node(prev).i, self.node(ear).i, self.node(next).i]);
                    self.remove_node(ear);
                    // Skipping the next vertex gives fewer slivers.
                    ear = self.next(next);
                    stop = ear;
                    continue;
                }
                ear = next;
                if ear == stop {
                    match pass {
                        0 => {
                            let f = self.filter_points(ear, NIL);
                            self.work.push((f, 1));
                        }
                        1 => {
                            let f = self.filter_points(ear, NIL);
                            let c = self.cure_local_intersections(f, out);
                            self.work.push((c, 2));
                        }
                        _ => self.split_earcut(ear),
                    }
                    break;
                }
            }
        }
    }

    fn tri_bbox(&self, a: u32, b: u32, c: u32) -> (f64, f64, f64, f64) {
        let (a, b, c) = (self.node(a), self.node(b), self.node(c));
        (
            a.x.min(b.x).min(c.x),
            a.y.min(b.y).min(c.y),
            a.x.max(b.x).max(c.x),
            a.y.max(b.y).max(c.y),
        )
    }

    /// Whether point `p` (a ring vertex) blocks the ear `a b c`: inside it and reflex.
    #[inline]
    fn blocks(&self, p: u32, a: u32, b: u32, c: u32, bb: (f64, f64, f64, f64)) -> bool {
        let q = self.node(p);
        q.x >= bb.0
            && q.x <= bb.2
            && q.y >= bb.1
            && q.y <= bb.3
            && point_in_triangle(self.node(a), self.node(b), self.node(c), q.x, q.y)
            && self.area(q.prev, p, q.next) >= 0.0
    }

    fn is_ear(&mut self, ear: u32) -> bool {
        let (a, b, c) = (self.prev(ear), ear, self.next(ear));
        if self.area(a, b, c) >= 0.0 {
            return false; // reflex
        }
        let bb = self.tri_bbox(a, b, c);
        let mut p = self.next(c);
        while p != a {
            if !self.spend(1) {
                return false;
            }
            if self.blocks(p, a, b, c, bb) {
                return false;
            }
            p = self.next(p);
        }
        true
    }

    fn is_ear_hashed(&mut self, ear: u32) -> bool {
        let (a, b, c) = (self.prev(ear), ear, self.next(ear));
        if self.area(a, b, c) >= 0.0 {
            return false;
        }
        let bb = self.tri_bbox(a, b, c);
        let min_z = self.z_order(bb.0, bb.1);
        let max_z = self.z_order(bb.2, bb.3);
        let mut p = self.node(ear).prev_z;
        let mut n = self.node(ear).next_z;
        while p != NIL && self.node(p).z >= min_z && n != NIL && self.node(n).z <= max_z {
            if !self.spend(2) {
                return false;
            }
            if p != a && p != c && self.blocks(p, a, b, c, bb) {
                return false;
            }
            p = self.node(p).prev_z;
            if n != a && n != c && self.blocks(n, a, b, c, bb) {
                return false;
            }
            n = self.node(n).next_z;
        }
        while p != NIL && self.node(p).z >= min_z {
            if !self.spend(1) {
                return false;
            }
            if p != a && p != c && self.blocks(p, a, b, c, bb) {
                return false;
            }
            p = self.node(p).prev_z;
        }
        while n != NIL && self.node(n).z <= max_z {
            if !self.spend(1) {
                return false;
            }
            if n != a && n != c && self.blocks(n, a, b, c, bb) {
                return false;
            }
            n = self.node(n).next_z;
        }
        true
    }

    fn cure_local_intersections(&mut self, start: u32, out: &mut Vec<[u32; 3]>) -> u32 {
        if start == NIL {
            return NIL;
        }
        let mut start = start;
        let mut p = start;
        loop {
            if !self.spend(1) {
                return p;
            }
            let a = self.prev(p);
            let pn = self.next(p);
            let b = self.next(pn);
            // A ring of three or fewer nodes has nothing left to cure.
            if b == a || b == p {
                break;
            }
            if !self.equals(a, b)
                && self.intersects(a, p, pn, b)
                && self.locally_inside(a, b)
                && self.locally_inside(b, a)
            {
                out.push([self.node(a).i, self.node(p).i, self.node(b).i]);
                self.remove_node(p);
                self.remove_node(pn);
                p = b;
                start = b;
            }
            p = self.next(p);
            if p == start {
                break;
            }
        }
        self.filter_points(p, NIL)
    }

    /// Splits the ring along a valid diagonal and queues both halves.
    fn split_earcut(&mut self, start: u32) {
        let mut a = start;
        loop {
            let mut b = self.next(self.next(a));
            while b != self.prev(a) {
                if !self.spend(1) {
                    return;
                }
                if self.node(a).i != self.node(b).i && self.is_valid_diagonal(a, b) {
                    let c = self.split_polygon(a, b);
                    let a2 = self.filter_points(a, self.next(a));
                    let c2 = self.filter_points(c, self.next(c));
                    self.work.push((a2, 0));
                    self.work.push((c2, 0));
                    return;
                }
                if self.exhausted {
                    return;
                }
                b = self.next(b);
            }
            a = self.next(a);
            if a == start {
                break;
            }
        }
        self.incomplete = true;
    }

    fn eliminate_holes(&mut self, pts: &[[f64; 2]], holes: &[usize], mut outer: u32) -> u32 {
        self.queue.clear();
        for (k, &start) in holes.iter().enumerate() {
            let end = holes
                .get(k + 1)
                .copied()
                .unwrap_or(pts.len())
                .min(pts.len());
            let list = self.linked_list(pts, start.min(end), end, false);
            if list == NIL {
                continue;
            }
            if list == self.next(list) {
                self.n[list as usize].steiner = true;
            }
            let leftmost = self.leftmost(list);
            self.queue.push(leftmost);
        }
        let mut queue = std::mem::take(&mut self.queue);
        queue.sort_by(|&a, &b| {
            let (a, b) = (self.node(a), self.node(b));
            a.x.total_cmp(&b.x).then(a.y.total_cmp(&b.y))
        });
        for &hole in &queue {
            if self.exhausted {
                break;
            }
            outer = self.eliminate_hole(hole, outer);
        }
        self.queue = queue;
        outer
    }

    fn eliminate_hole(&mut self, hole: u32, outer: u32) -> u32 {
        let bridge = self.find_hole_bridge(hole, outer);
        if bridge == NIL {
            self.incomplete = true;
            return outer;
        }
        let bridge_reverse = self.split_polygon(bridge, hole);
        self.filter_points(bridge_reverse, self.next(bridge_reverse));
        self.filter_points(bridge, self.next(bridge))
    }

    /// Eberly's bridge: the outer vertex seen from the hole's leftmost point along −x.
    fn find_hole_bridge(&mut self, hole: u32, outer: u32) -> u32 {
        let (hx, hy) = (self.node(hole).x, self.node(hole).y);
        let mut p = outer;
        let mut qx = f64::NEG_INFINITY;
        let mut m = NIL;
        loop {
            if !self.spend(1) {
                return NIL;
            }
            let (pp, pn) = (self.node(p), self.node(self.next(p)));
            if hy <= pp.y && hy >= pn.y && pn.y != pp.y {
                let x = pp.x + (hy - pp.y) * (pn.x - pp.x) / (pn.y - pp.y);
                if x <= hx && x > qx {
                    qx = x;
                    m = if pp.x < pn.x { p } else { self.next(p) };
                    if x == hx {
                        // The hole touches the outer segment.
                        return m;
                    }
                }
            }
            p = self.next(p);
            if p == outer {
                break;
            }
        }
        if m == NIL {
            return NIL;
        }
        let stop = m;
        let (mx, my) = (self.node(m).x, self.node(m).y);
        let mut tan_min = f64::INFINITY;
        p = m;
        loop {
            if !self.spend(1) {
                return NIL;
            }
            let (px, py) = (self.node(p).x, self.node(p).y);
            let (ax, cx) = if hy < my { (hx, qx) } else { (qx, hx) };
            if hx >= px
                && px >= mx
                && hx != px
                && point_in_triangle_xy(ax, hy, mx, my, cx, hy, px, py)
            {
                let tan = (hy - py).abs() / (hx - px);
                let mnode = self.node(m);
                if self.locally_inside(p, hole)
                    && (tan < tan_min
                        || (tan == tan_min
                            && (px > mnode.x
                                || (px == mnode.x && self.sector_contains_sector(m, p)))))
                {
                    m = p;
                    tan_min = tan;
                }
            }
            p = self.next(p);
            if p == stop {
                break;
            }
        }
        m
    }

    fn sector_contains_sector(&self, m: u32, p: u32) -> bool {
        self.area(self.prev(m), m, self.prev(p)) < 0.0
            && self.area(self.next(p), m, self.next(m)) < 0.0
    }

    fn z_order(&self, x: f64, y: f64) -> u32 {
        let spread = |v: f64| {
            let mut v = (v * self.inv_size) as u32 & 0x7fff;
            v = (v | (v << 8)) & 0x00FF_00FF;
            v = (v | (v << 4)) & 0x0F0F_0F0F;
            v = (v | (v << 2)) & 0x3333_3333;
            (v | (v << 1)) & 0x5555_5555
        };
        spread(x - self.min_x) | (spread(y - self.min_y) << 1)
    }

    fn index_curve(&mut self, start: u32) {
        let mut p = start;
        loop {
            let node = self.n[p as usize];
            let z = if node.z == 0 {
                self.z_order(node.x, node.y)
            } else {
                node.z
            };
            let n = &mut self.n[p as usize];
            n.z = z;
            n.prev_z = n.prev;
            n.next_z = n.next;
            p = n.next;
            if p == start {
                break;
            }
        }
        let pz = self.node(p).prev_z;
        self.n[pz as usize].next_z = NIL;
        self.n[p as usize].prev_z = NIL;
        self.sort_linked(p);
    }

    /// Simon Tatham's merge sort of the z-links.
    fn sort_linked(&mut self, mut list: u32) {
        let mut in_size = 1usize;
        loop {
            let mut p = list;
            list = NIL;
            let mut tail = NIL;
            let mut merges = 0;
            while p != NIL {
                merges += 1;
                let mut q = p;
                let mut p_size = 0;
                for _ in 0..in_size {
                    p_size += 1;
                    q = self.node(q).next_z;
                    if q == NIL {
                        break;
                    }
                }
                let mut q_size = in_size;
                while p_size > 0 || (q_size > 0 && q != NIL) {
                    let e;
                    if p_size != 0 && (q_size == 0 || q == NIL || self.node(p).z <= self.node(q).z)
                    {
                        e = p;
                        p = self.node(p).next_z;
                        p_size -= 1;
                    } else {
                        e = q;
                        q = self.node(q).next_z;
                        q_size -= 1;
                    }
                    if tail != NIL {
                        self.n[tail as usize].next_z = e;
                    } else {
                        list = e;
                    }
                    self.n[e as usize].prev_z = tail;
                    tail = e;
                }
                p = q;
            }
            if tail != NIL {
                self.n[tail as usize].next_z = NIL;
            }
            in_size *= 2;
            if merges <= 1 {
                break;
            }
        }
    }

    fn leftmost(&self, start: u32) -> u32 {
        let mut p = start;
        let mut left = start;
        loop {
            let (a, b) = (self.node(p), self.node(left));
            if a.x < b.x || (a.x == b.x && a.y < b.y) {
                left = p;
            }
            p = self.next(p);
            if p == start {
                break;
            }
        }
        left
    }

    fn is_valid_diagonal(&mut self, a: u32, b: u32) -> bool {
        let (an, ap) = (self.next(a), self.prev(a));
        let (bn, bp) = (self.next(b), self.prev(b));
        if self.node(an).i == self.node(b).i || self.node(ap).i == self.node(b).i {
            return false;
        }
        if self.intersects_polygon(a, b) {
            return false;
        }
        (self.locally_inside(a, b)
            && self.locally_inside(b, a)
            && self.middle_inside(a, b)
            && (self.area(ap, a, bp) != 0.0 || self.area(a, bp, b) != 0.0))
            || (self.equals(a, b) && self.area(ap, a, an) > 0.0 && self.area(bp, b, bn) > 0.0)
    }

    /// Twice the signed area of `p q r`, negative for a left (counter-clockwise) turn.
    #[inline]
    fn area(&self, p: u32, q: u32, r: u32) -> f64 {
        let (p, q, r) = (self.node(p), self.node(q), self.node(r));
        (q.y - p.y) * (r.x - q.x) - (q.x - p.x) * (r.y - q.y)
    }

    #[inline]
    fn equals(&self, a: u32, b: u32) -> bool {
        let (a, b) = (self.node(a), self.node(b));
        a.x == b.x && a.y == b.y
    }

    fn intersects(&self, p1: u32, q1: u32, p2: u32, q2: u32) -> bool {
        let o1 = sign(self.area(p1, q1, p2));
        let o2 = sign(self.area(p1, q1, q2));
        let o3 = sign(self.area(p2, q2, p1));
        let o4 = sign(self.area(p2, q2, q1));
        (o1 != o2 && o3 != o4)
            || (o1 == 0 && self.on_segment(p1, p2, q1))
            || (o2 == 0 && self.on_segment(p1, q2, q1))
            || (o3 == 0 && self.on_segment(p2, p1, q2))
            || (o4 == 0 && self.on_segment(p2, q1, q2))
    }

    /// For collinear `p q r`: whether `q` lies on the segment `p r`.
    fn on_segment(&self, p: u32, q: u32, r: u32) -> bool {
        let (p, q, r) = (self.node(p), self.node(q), self.node(r));
        q.x <= p.x.max(r.x) && q.x >= p.x.min(r.x) && q.y <= p.y.max(r.y) && q.y >= p.y.min(r.y)
    }

    fn intersects_polygon(&mut self, a: u32, b: u32) -> bool {
        let (ai, bi) = (self.node(a).i, self.node(b).i);
        let mut p = a;
        loop {
            if !self.spend(1) {
                return true;
            }
            let pn = self.next(p);
            let (pi, pni) = (self.node(p).i, self.node(pn).i);
            if pi != ai && pni != ai && pi != bi && pni != bi && self.intersects(p, pn, a, b) {
                return true;
            }
            p = pn;
            if p == a {
                return false;
            }
        }
    }

    fn locally_inside(&self, a: u32, b: u32) -> bool {
        let (ap, an) = (self.prev(a), self.next(a));
        if self.area(ap, a, an) < 0.0 {
            self.area(a, b, an) >= 0.0 && self.area(a, ap, b) >= 0.0
        } else {
            self.area(a, b, ap) < 0.0 || self.area(a, an, b) < 0.0
        }
    }

    fn middle_inside(&mut self, a: u32, b: u32) -> bool {
        let (na, nb) = (self.node(a), self.node(b));
        let (px, py) = ((na.x + nb.x) / 2.0, (na.y + nb.y) / 2.0);
        let mut inside = false;
        let mut p = a;
        loop {
            if !self.spend(1) {
                return false;
            }
            let (q, qn) = (self.node(p), self.node(self.next(p)));
            if ((q.y > py) != (qn.y > py))
                && qn.y != q.y
                && px < (qn.x - q.x) * (py - q.y) / (qn.y - q.y) + q.x
            {
                inside = !inside;
            }
            p = self.next(p);
            if p == a {
                return inside;
            }
        }
    }

    /// Links `a` and `b` by a bridge: splits one ring in two, or merges a hole into the
    /// outer ring. Returns the copy of `b`.
    fn split_polygon(&mut self, a: u32, b: u32) -> u32 {
        let (na, nb) = (*self.node(a), *self.node(b));
        let a2 = self.push(na.i, na.x, na.y);
        let b2 = self.push(nb.i, nb.x, nb.y);
        let an = na.next;
        let bp = nb.prev;
        self.n[a as usize].next = b;
        self.n[b as usize].prev = a;
        self.n[a2 as usize].next = an;
        self.n[an as usize].prev = a2;
        self.n[b2 as usize].next = a2;
        self.n[a2 as usize].prev = b2;
        self.n[bp as usize].next = b2;
        self.n[b2 as usize].prev = bp;
        b2
    }

    fn push(&mut self, i: u32, x: f64, y: f64) -> u32 {
        let id = self.n.len() as u32;
        self.n.push(Node {
            i,
            x,
            y,
            prev: id,
            next: id,
            z: 0,
            prev_z: NIL,
            next_z: NIL,
            steiner: false,
        });
        id
    }

    fn insert_node(&mut self, i: u32, p: [f64; 2], last: u32) -> u32 {
        let id = self.push(i, p[0], p[1]);
        if last != NIL {
            let ln = self.next(last);
            self.n[id as usize].next = ln;
            self.n[id as usize].prev = last;
            self.n[ln as usize].prev = id;
            self.n[last as usize].next = id;
        }
        id
    }

    fn remove_node(&mut self, p: u32) {
        let node = self.n[p as usize];
        self.n[node.next as usize].prev = node.prev;
        self.n[node.prev as usize].next = node.next;
        if node.prev_z != NIL {
            self.n[node.prev_z as usize].next_z = node.next_z;
        }
        if node.next_z != NIL {
            self.n[node.next_z as usize].prev_z = node.prev_z;
        }
    }
}

fn sign(v: f64) -> i8 {
    if v > 0.0 {
        1
    } else if v < 0.0 {
        -1
    } else {
        0
    }
}

/// Twice the area of a ring, positive when counter-clockwise.
fn signed_area(pts: &[[f64; 2]]) -> f64 {
    let mut sum = 0.0;
    let mut j = pts.len() - 1;
    for i in 0..pts.len() {
        sum += (pts[j][0] - pts[i][0]) * (pts[i][1] + pts[j][1]);
        j = i;
    }
    sum
}

fn point_in_triangle(a: &Node, b: &Node, c: &Node, px: f64, py: f64) -> bool {
    point_in_triangle_xy(a.x, a.y, b.x, b.y, c.x, c.y, px, py)
}

#[allow(clippy::too_many_arguments)]
fn point_in_triangle_xy(
    ax: f64,
    ay: f64,
    bx: f64,
    by: f64,
    cx: f64,
    cy: f64,
    px: f64,
    py: f64,
) -> bool {
    (cx - px) * (ay - py) >= (ax - px) * (cy - py)
        && (ax - px) * (by - py) >= (bx - px) * (ay - py)
        && (bx - px) * (cy - py) >= (cx - px) * (by - py)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn area2(pts: &[[f64; 2]], t: [u32; 3]) -> f64 {
        let [a, b, c] = t.map(|i| pts[i as usize]);
        (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0])
    }

    #[test]
    fn square_gives_two_ccw_triangles() {
        let pts = [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]];
        let mut out = Vec::new();
        assert_eq!(
            Earcut::default().run(&pts, &[], &mut out),
            Outcome::Complete
        );
        assert_eq!(out.len(), 2);
        let total: f64 = out.iter().map(|&t| area2(&pts, t)).sum();
        assert!(out.iter().all(|&t| area2(&pts, t) > 0.0));
        assert_eq!(total, 2.0);
    }

    #[test]
    fn clockwise_ring_still_gives_ccw_triangles() {
        let pts = [[0.0, 0.0], [0.0, 1.0], [1.0, 1.0], [1.0, 0.0]];
        let mut out = Vec::new();
        Earcut::default().run(&pts, &[], &mut out);
        assert_eq!(out.len(), 2);
        assert!(out.iter().all(|&t| area2(&pts, t) > 0.0));
    }

    #[test]
    fn square_with_square_hole_gives_eight_triangles() {
        let pts = [
            [0.0, 0.0],
            [3.0, 0.0],
            [3.0, 3.0],
            [0.0, 3.0],
            [1.0, 1.0],
            [2.0, 1.0],
            [2.0, 2.0],
            [1.0, 2.0],
        ];
        let mut out = Vec::new();
        assert_eq!(
            Earcut::default().run(&pts, &[4], &mut out),
            Outcome::Complete
        );
        assert_eq!(out.len(), 8);
        let total: f64 = out.iter().map(|&t| area2(&pts, t)).sum();
        assert_eq!(total, 2.0 * 8.0);
    }

    #[test]
    fn bowtie_terminates() {
        let pts = [[0.0, 0.0], [1.0, 1.0], [1.0, 0.0], [0.0, 1.0]];
        let mut out = Vec::new();
        Earcut::default().run(&pts, &[], &mut out);
        assert!(out.len() <= 2);
    }

    #[test]
    fn big_concave_comb_uses_the_hash_and_covers_the_area() {
        // A comb: 200 teeth of width 1 and height 10 on a base of height 1.
        let teeth = 200;
        let mut pts = vec![[0.0, 0.0], [2.0 * teeth as f64, 0.0]];
        for k in (0..teeth).rev() {
            let x = 2.0 * k as f64;
            pts.push([x + 2.0, 1.0]);
            pts.push([x + 1.5, 10.0]);
            pts.push([x + 1.0, 10.0]);
            pts.push([x + 0.5, 1.0]);
        }
        let expected = 2.0 * signed_area(&pts).abs() / 2.0;
        let mut out = Vec::new();
        assert_eq!(
            Earcut::default().run(&pts, &[], &mut out),
            Outcome::Complete
        );
        let total: f64 = out.iter().map(|&t| area2(&pts, t)).sum();
        assert!(
            (total - expected).abs() < 1e-9 * expected,
            "{total} vs {expected}"
        );
        assert!(out.iter().all(|&t| area2(&pts, t) > 0.0));
    }
}
