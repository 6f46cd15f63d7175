//! Watertight ray–triangle intersection (Woop, Benthin and Wald, "Watertight Ray/Triangle
//! Intersection", JCGT 2013).
//!
//! The ray is made the +z axis of a sheared space; the three edge functions are then 2D
//! cross products of the projected vertices. Two triangles sharing an edge compute that
//! edge's function from the same two projected vertices, in opposite order, so they get
//! exactly opposite values: a ray through the edge is inside at least one of them. Exact
//! zeros are recomputed in f64, where the products of f32 values are exact, so the sign
//! is right there too.

use glam::Vec3A;

/// A ray prepared for the test: the permutation that makes the largest direction
/// component z (swapping x and y when that component is negative, to keep the winding),
/// and the shear.
#[derive(Clone, Copy, Debug)]
pub(crate) struct TriRay {
    pub org: Vec3A,
    k: [usize; 3],
    s: [f32; 3],
}

/// A hit: distance and the weights of vertices 1 and 2 (vertex 0 weighs `1 − u − v`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct TriHit {
    pub t: f32,
    pub u: f32,
    pub v: f32,
}

impl TriRay {
    /// `dir` must be finite and non-zero.
    pub(crate) fn new(org: Vec3A, dir: Vec3A) -> TriRay {
        let kz = dir.abs().max_position();
        let (mut kx, mut ky) = ((kz + 1) % 3, (kz + 2) % 3);
        if dir[kz] < 0.0 {
            std::mem::swap(&mut kx, &mut ky);
        }
        TriRay {
            org,
            k: [kx, ky, kz],
            s: [dir[kx] / dir[kz], dir[ky] / dir[kz], 1.0 / dir[kz]],
        }
    }

    /// The hit with the triangle `v`, if any, with `tmin < t < tmax`. Both faces count.
    #[inline(always)]
    pub(crate) fn intersect(&self, v: &[Vec3A; 3], tmin: f32, tmax: f32) -> Option<TriHit> {
        let [kx, ky, kz] = self.k;
        let [sx, sy, sz] = self.s;
        let a = (v[0] - self.org).to_array();
        let b = (v[1] - self.org).to_array();
        let c = (v[2] - self.org).to_array();
        let (ax, ay) = (a[kx] - sx * a[kz], a[ky] - sy * a[kz]);
        let (bx, by) = (b[kx] - sx * b[kz], b[ky] - sy * b[kz]);
        let (cx, cy) = (c[kx] - sx * c[kz], c[ky] - sy * c[kz]);
        let mut u = cx * by - cy * bx;
        let mut v = ax * cy - ay * cx;
        let mut w = bx * ay - by * ax;
        if u == 0.0 || v == 0.0 || w == 0.0 {
            let cross = |px: f32, py: f32, qx: f32, qy: f32| {
                (px as f64 * qy as f64 - py as f64 * qx as f64) as f32
            };
            u = cross(cx, cy, bx, by);
            v = cross(ax, ay, cx, cy);
            w = cross(bx, by, ax, ay);
        }
        if (u < 0.0 || v < 0.0 || w < 0.0) && (u > 0.0 || v > 0.0 || w > 0.0) {
            return None;
        }
        let det = u + v + w;
        if det == 0.0 {
            return None;
        }
        let t_scaled = u * (sz * a[kz]) + v * (sz * b[kz]) + w * (sz * c[kz]);
        let rcp = 1.0 / det;
        let t = t_scaled * rcp;
        // Written so that NaN (a triangle with a non-finite vertex) is a miss.
        if t > tmin && t < tmax {
            Some(TriHit {
                t,
                u: v * rcp,
                v: w * rcp,
            })
        } else {
            None
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const TRI: [Vec3A; 3] = [
        Vec3A::new(0.0, 0.0, 0.0),
        Vec3A::new(1.0, 0.0, 0.0),
        Vec3A::new(0.0, 1.0, 0.0),
    ];

    #[test]
    fn hits_report_distance_and_barycentrics() {
        let r = TriRay::new(Vec3A::new(0.25, 0.5, 2.0), Vec3A::new(0.0, 0.0, -1.0));
        let h = r.intersect(&TRI, 0.0, f32::INFINITY).unwrap();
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
            r.intersect(&TRI, 0.0, f32::INFINITY),
            Some(TriHit {
                t: 2.0,
                u: 0.25,
                v: 0.5
            })
        );
    }

    #[test]
    fn misses_outside_and_outside_the_interval() {
        let r = TriRay::new(Vec3A::new(0.75, 0.75, 1.0), Vec3A::new(0.0, 0.0, -1.0));
        assert_eq!(r.intersect(&TRI, 0.0, f32::INFINITY), None);
        let r = TriRay::new(Vec3A::new(0.25, 0.25, 1.0), Vec3A::new(0.0, 0.0, -1.0));
        assert_eq!(r.intersect(&TRI, 0.0, 0.5), None);
        assert_eq!(r.intersect(&TRI, 1.5, 9.0), None);
        // Behind the origin.
        let r = TriRay::new(Vec3A::new(0.25, 0.25, 1.0), Vec3A::new(0.0, 0.0, 1.0));
        assert_eq!(r.intersect(&TRI, 0.0, f32::INFINITY), None);
    }

    #[test]
    fn shared_edges_and_vertices_are_never_missed() {
        // Two triangles sharing the diagonal of the unit square, and rays exactly through
        // points of the diagonal and through the shared corners, from skewed directions.
        let other = [TRI[1], Vec3A::new(1.0, 1.0, 0.0), TRI[2]];
        for k in 0..=64 {
            let s = k as f32 / 64.0;
            let p = Vec3A::new(s, 1.0 - s, 0.0);
            for d in [
                Vec3A::new(0.0, 0.0, -1.0),
                Vec3A::new(0.3, -0.2, -1.0),
                Vec3A::new(-1.0, 0.7, -0.1),
                Vec3A::new(0.1, 0.1, 0.9),
            ] {
                let r = TriRay::new(p - d * 3.0, d);
                let hits = [&TRI, &other]
                    .iter()
                    .filter(|t| r.intersect(t, 0.0, f32::INFINITY).is_some())
                    .count();
                assert!(hits >= 1, "ray through {p} along {d} slips through");
            }
        }
    }

    #[test]
    fn degenerate_and_non_finite_triangles_miss() {
        let r = TriRay::new(Vec3A::new(0.5, 0.0, 1.0), Vec3A::new(0.0, 0.0, -1.0));
        let line = [TRI[0], TRI[1], Vec3A::new(2.0, 0.0, 0.0)];
        assert_eq!(r.intersect(&line, 0.0, f32::INFINITY), None);
        let nan = [TRI[0], TRI[1], Vec3A::new(f32::NAN, 0.0, 0.0)];
        assert_eq!(r.intersect(&nan, 0.0, f32::INFINITY), None);
        let inf = [TRI[0], Vec3A::INFINITY, TRI[2]];
        assert_eq!(r.intersect(&inf, 0.0, f32::INFINITY), None);
    }
}
