//! Watertight ray–triangle intersection (Woop, Benthin and Wald, "Watertight Ray/Triangle
//! Intersection", JCGT 2013), four triangles at a time.
//!
//! The ray is made the +z axis of a sheared space; the three edge functions are then 2D
//! cross products of the projected vertices. Two triangles sharing an edge compute that
//! edge's function from the same two projected vertices, in opposite order, so they get
//! exactly opposite values: a ray through the edge is inside at least one of them. Exact
//! zeros are recomputed in f64, where the products of f32 values are exact, so the sign
//! is right there too. Each SIMD lane does the paper's scalar arithmetic for its own
//! triangle, operation for operation, so the argument holds lane by lane.

use glam::{BVec4A, Vec3A, Vec4};

/// Up to four triangles of one leaf, stored by vertex and axis: `v[j][a]` holds
/// coordinate `a` of vertex `j` of each triangle, one triangle per lane. Unused lanes
/// hold NaN, which no ray hits.
#[derive(Clone, Copy, Debug)]
#[repr(C, align(16))]
pub(crate) struct Packet {
    v: [[Vec4; 3]; 3],
    /// Each lane's triangle id (`u32::MAX` when unused). A hit reads it here, in the
    /// packet's last cache line that the test has just loaded, instead of from the
    /// BVH's slot order: that was a cache miss per hit on large meshes. 160 bytes still
    /// span three cache lines, as 144 did.
    ids: [u32; 4],
}

impl Default for Packet {
    fn default() -> Packet {
        Packet {
            v: [[Vec4::NAN; 3]; 3],
            ids: [u32::MAX; 4],
        }
    }
}

impl Packet {
    pub(crate) fn set(&mut self, lane: usize, id: u32, tri: [Vec3A; 3]) {
        for (j, p) in tri.iter().enumerate() {
            for a in 0..3 {
                self.v[j][a][lane] = p[a];
            }
        }
        self.ids[lane] = id;
    }

    pub(crate) fn id(&self, lane: usize) -> u32 {
        self.ids[lane]
    }

    pub(crate) fn get(&self, lane: usize) -> [Vec3A; 3] {
        let p = |j: usize| Vec3A::new(self.v[j][0][lane], self.v[j][1][lane], self.v[j][2][lane]);
        [p(0), p(1), p(2)]
    }
}

/// A ray prepared for the test: the permutation that makes the largest direction
/// component z (swapping x and y when that component is negative, to keep the winding),
/// and the shear.
#[derive(Clone, Copy, Debug)]
pub(crate) struct TriRay {
    k: [usize; 3],
    /// The origin's permuted coordinates, each in all lanes.
    org: [Vec4; 3],
    sx: Vec4,
    sy: Vec4,
    sz: Vec4,
}

/// The hits in a packet: lanes hit (bits), and per lane distance and the weights of
/// vertices 1 and 2 (vertex 0 weighs `1 − u − v`).
#[derive(Clone, Copy, Debug)]
pub(crate) struct Hits4 {
    pub mask: u32,
    pub t: [f32; 4],
    pub u: [f32; 4],
    pub v: [f32; 4],
}

/// One hit: distance and barycentrics.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct TriHit {
    pub t: f32,
    pub u: f32,
    pub v: f32,
}

impl Hits4 {
    pub(crate) fn lane(&self, l: usize) -> TriHit {
        TriHit {
            t: self.t[l],
            u: self.u[l],
            v: self.v[l],
        }
    }

    /// The nearest lane hit (the lowest lane among equals).
    #[inline(always)]
    pub(crate) fn nearest(&self) -> Option<usize> {
        let mut best = None;
        let mut m = self.mask;
        while m != 0 {
            let l = m.trailing_zeros() as usize;
            m &= m - 1;
            if best.is_none_or(|b: usize| self.t[l] < self.t[b]) {
                best = Some(l);
            }
        }
        best
    }
}

impl TriRay {
    /// `dir` must be finite and non-zero.
    #[inline]
    pub(crate) fn new(org: Vec3A, dir: Vec3A) -> TriRay {
        let a = dir.abs();
        let kz = if a.x >= a.y && a.x >= a.z {
            0
        } else if a.y >= a.z {
            1
        } else {
            2
        };
        let d = dir.to_array();
        // The other two axes in cyclic order, swapped for a negative dominant component.
        const NEXT: [[usize; 2]; 3] = [[1, 2], [2, 0], [0, 1]];
        let [mut kx, mut ky] = NEXT[kz];
        if d[kz] < 0.0 {
            std::mem::swap(&mut kx, &mut ky);
        }
        let o = org.to_array();
        // One division: the shear need not be the correctly rounded quotient, only the
        // same for every triangle the ray meets, which any per-ray constant is.
        let sz = 1.0 / d[kz];
        TriRay {
            k: [kx, ky, kz],
            org: [o[kx], o[ky], o[kz]].map(Vec4::splat),
            sx: Vec4::splat(d[kx] * sz),
            sy: Vec4::splat(d[ky] * sz),
            sz: Vec4::splat(sz),
        }
    }

    /// [`TriRay::new`] of the same direction from another origin (no division).
    #[inline(always)]
    pub(crate) fn moved(&self, org: Vec3A) -> TriRay {
        let [kx, ky, kz] = self.k;
        let o = org.to_array();
        TriRay {
            org: [o[kx], o[ky], o[kz]].map(Vec4::splat),
            ..*self
        }
    }

    /// The lanes of `p` hit with `tmin < t < tmax`. Both faces count.
    #[inline(always)]
    pub(crate) fn intersect(&self, p: &Packet, tmin: f32, tmax: f32) -> Hits4 {
        let [kx, ky, kz] = self.k;
        // Vertex j relative to the origin, permuted, then sheared: (x, y) and z.
        let shear = |j: usize| {
            let pz = p.v[j][kz] - self.org[2];
            let x = (p.v[j][kx] - self.org[0]) - self.sx * pz;
            let y = (p.v[j][ky] - self.org[1]) - self.sy * pz;
            (x, y, self.sz * pz)
        };
        let (ax, ay, az) = shear(0);
        let (bx, by, bz) = shear(1);
        let (cx, cy, cz) = shear(2);
        let mut u = cx * by - cy * bx;
        let mut v = ax * cy - ay * cx;
        let mut w = bx * ay - by * ax;
        let zero = u.cmpeq(Vec4::ZERO) | v.cmpeq(Vec4::ZERO) | w.cmpeq(Vec4::ZERO);
        if zero.any() {
            // Exact in f64: products of f32 values are, so the sign is right.
            let cross = |px: Vec4, py: Vec4, qx: Vec4, qy: Vec4| {
                let (px, py, qx, qy) = (px.to_array(), py.to_array(), qx.to_array(), qy.to_array());
                Vec4::from_array(std::array::from_fn(|l| {
                    (px[l] as f64 * qy[l] as f64 - py[l] as f64 * qx[l] as f64) as f32
                }))
            };
            u = Vec4::select(zero, cross(cx, cy, bx, by), u);
            v = Vec4::select(zero, cross(ax, ay, cx, cy), v);
            w = Vec4::select(zero, cross(bx, by, ax, ay), w);
        }
        let neg = u.cmplt(Vec4::ZERO) | v.cmplt(Vec4::ZERO) | w.cmplt(Vec4::ZERO);
        let pos = u.cmpgt(Vec4::ZERO) | v.cmpgt(Vec4::ZERO) | w.cmpgt(Vec4::ZERO);
        let det = u + v + w;
        let t_scaled = u * az + v * bz + w * cz;
        let rcp = Vec4::ONE / det;
        let t = t_scaled * rcp;
        // NaN (an unused lane, a non-finite vertex) fails every comparison: a miss.
        let inside = !(neg & pos) & det.cmpne(Vec4::ZERO);
        let hit: BVec4A = inside & t.cmpgt(Vec4::splat(tmin)) & t.cmplt(Vec4::splat(tmax));
        Hits4 {
            mask: hit.bitmask(),
            t: t.to_array(),
            u: (v * rcp).to_array(),
            v: (w * rcp).to_array(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const V: [Vec3A; 3] = [
        Vec3A::new(0.0, 0.0, 0.0),
        Vec3A::new(1.0, 0.0, 0.0),
        Vec3A::new(0.0, 1.0, 0.0),
    ];

    fn packet(tris: &[[Vec3A; 3]]) -> Packet {
        let mut p = Packet::default();
        for (l, t) in tris.iter().enumerate() {
            p.set(l, l as u32, *t);
        }
        p
    }

    fn one(r: &TriRay, tri: [Vec3A; 3], tmin: f32, tmax: f32) -> Option<TriHit> {
        let h = r.intersect(&packet(&[tri]), tmin, tmax);
        h.nearest().map(|l| h.lane(l))
    }

    #[test]
    fn hits_report_distance_and_barycentrics() {
        let r = TriRay::new(Vec3A::new(0.25, 0.5, 2.0), Vec3A::new(0.0, 0.0, -1.0));
        let h = one(&r, V, 0.0, f32::INFINITY).unwrap();
        assert_eq!(
            h,
            TriHit {
                t: 2.0,
                u: 0.25,
                v: 0.5
            }
        );
        // From below, the other face, the same answer.
        let r = TriRay::new(Vec3A::new(0.25, 0.5, -4.0), Vec3A::new(0.0, 0.0, 2.0));
        assert_eq!(
            one(&r, V, 0.0, f32::INFINITY),
            Some(TriHit {
                t: 2.0,
                u: 0.25,
                v: 0.5
            })
        );
    }

    #[test]
    fn the_nearest_lane_wins_and_unused_lanes_miss() {
        let lift = |z: f32| V.map(|p| p + Vec3A::new(0.0, 0.0, z));
        let p = packet(&[lift(0.0), lift(1.0), lift(-1.0)]);
        let r = TriRay::new(Vec3A::new(0.25, 0.25, 3.0), Vec3A::new(0.0, 0.0, -1.0));
        let h = r.intersect(&p, 0.0, f32::INFINITY);
        assert_eq!(h.mask, 0b111);
        assert_eq!(h.nearest(), Some(1));
        assert_eq!(h.lane(1).t, 2.0);
        assert_eq!(r.intersect(&p, 0.0, 2.5).mask, 0b010);
        assert_eq!(p.get(2), lift(-1.0));
        assert!(p.get(3)[0].is_nan());
    }

    #[test]
    fn misses_outside_and_outside_the_interval() {
        let r = TriRay::new(Vec3A::new(0.75, 0.75, 1.0), Vec3A::new(0.0, 0.0, -1.0));
        assert_eq!(one(&r, V, 0.0, f32::INFINITY), None);
        let r = TriRay::new(Vec3A::new(0.25, 0.25, 1.0), Vec3A::new(0.0, 0.0, -1.0));
        assert_eq!(one(&r, V, 0.0, 0.5), None);
        assert_eq!(one(&r, V, 1.5, 9.0), None);
        // Behind the origin.
        let r = TriRay::new(Vec3A::new(0.25, 0.25, 1.0), Vec3A::new(0.0, 0.0, 1.0));
        assert_eq!(one(&r, V, 0.0, f32::INFINITY), None);
    }

    #[test]
    fn shared_edges_and_vertices_are_never_missed() {
        // Two triangles sharing the diagonal of the unit square, and rays exactly through
        // points of the diagonal and through the shared corners, from skewed directions.
        let other = [V[1], Vec3A::new(1.0, 1.0, 0.0), V[2]];
        let p = packet(&[V, other]);
        for k in 0..=64 {
            let s = k as f32 / 64.0;
            let q = Vec3A::new(s, 1.0 - s, 0.0);
            for d in [
                Vec3A::new(0.0, 0.0, -1.0),
                Vec3A::new(0.3, -0.2, -1.0),
                Vec3A::new(-1.0, 0.7, -0.1),
                Vec3A::new(0.1, 0.1, 0.9),
            ] {
                let r = TriRay::new(q - d * 3.0, d);
                assert!(
                    r.intersect(&p, 0.0, f32::INFINITY).mask != 0,
                    "ray through {q} along {d} slips through"
                );
            }
        }
    }

    #[test]
    fn degenerate_and_non_finite_triangles_miss() {
        let r = TriRay::new(Vec3A::new(0.5, 0.0, 1.0), Vec3A::new(0.0, 0.0, -1.0));
        let line = [V[0], V[1], Vec3A::new(2.0, 0.0, 0.0)];
        let nan = [V[0], V[1], Vec3A::new(f32::NAN, 0.0, 0.0)];
        let inf = [V[0], Vec3A::INFINITY, V[2]];
        assert_eq!(
            r.intersect(&packet(&[line, nan, inf]), 0.0, f32::INFINITY)
                .mask,
            0
        );
    }
}
