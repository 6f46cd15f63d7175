//! The best-fit plane of a polygon, where its ear clipping happens.

use glam::DVec3;

/// Newell's vector area of a closed loop: its direction is the loop's best-fit normal
/// (right-hand rule over the vertex order), its length twice the area. Robust for concave
/// and slightly non-planar loops. Coordinates are taken relative to the first vertex so
/// that a polygon far from the origin keeps its precision.
pub(super) fn vector_area(loop_: &[DVec3]) -> DVec3 {
    let Some(&o) = loop_.first() else {
        return DVec3::ZERO;
    };
    let mut n = DVec3::ZERO;
    let mut prev = *loop_.last().unwrap_or(&o) - o;
    for &p in loop_ {
        let cur = p - o;
        n += prev.cross(cur);
        prev = cur;
    }
    n
}

/// An orthonormal frame of the plane: 2D coordinates `(u, v)` with `u × v = normal`, so a
/// loop that turns counter-clockwise around the normal has positive 2D area.
pub(super) struct Frame {
    origin: DVec3,
    u: DVec3,
    v: DVec3,
}

impl Frame {
    /// `normal` must be finite and non-zero.
    pub(super) fn new(origin: DVec3, normal: DVec3) -> Frame {
        let n = normal.normalize();
        let u = n.any_orthonormal_vector();
        Frame {
            origin,
            u,
            v: n.cross(u),
        }
    }

    pub(super) fn project(&self, p: DVec3) -> [f64; 2] {
        let d = p - self.origin;
        [d.dot(self.u), d.dot(self.v)]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn vector_area_of_a_ccw_unit_square_is_twice_its_area_along_z() {
        let sq = [
            DVec3::new(5.0, 5.0, 1.0),
            DVec3::new(6.0, 5.0, 1.0),
            DVec3::new(6.0, 6.0, 1.0),
            DVec3::new(5.0, 6.0, 1.0),
        ];
        assert_eq!(vector_area(&sq), DVec3::new(0.0, 0.0, 2.0));
        let f = Frame::new(sq[0], vector_area(&sq));
        let p: Vec<[f64; 2]> = sq.iter().map(|&p| f.project(p)).collect();
        let area2: f64 = (0..4)
            .map(|i| {
                let (a, b) = (p[i], p[(i + 1) % 4]);
                a[0] * b[1] - a[1] * b[0]
            })
            .sum();
        assert!((area2 - 2.0).abs() < 1e-12);
    }
}
