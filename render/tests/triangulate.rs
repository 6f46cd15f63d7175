//! Property tests of polygon triangulation: random concave (star-shaped) polygons and
//! squares with holes, tilted in 3D, must be covered exactly by triangles that stay inside.

use glam::{DQuat, DVec2, DVec3};
use nodal_render::mesh::{PolygonMesh, triangulate};
use proptest::prelude::*;

/// A star-shaped ring around `centre`: sorted angles with a minimum gap, random radii.
/// Star-shaped means simple; random radii make it concave.
fn star(centre: DVec2, radius: f64, gaps: &[f64], radii: &[f64], phase: f64) -> Vec<DVec2> {
    let total: f64 = gaps.iter().sum();
    let mut a = phase;
    gaps.iter()
        .zip(radii)
        .map(|(g, r)| {
            a += g / total * std::f64::consts::TAU;
            centre + DVec2::from_angle(a) * (r * radius)
        })
        .collect()
}

fn signed_area(ring: &[DVec2]) -> f64 {
    (0..ring.len())
        .map(|i| ring[i].perp_dot(ring[(i + 1) % ring.len()]))
        .sum::<f64>()
        / 2.0
}

/// Whether `p` is inside (even-odd) the rings, or within `tol` of one of their edges.
fn inside(rings: &[Vec<DVec2>], p: DVec2, tol: f64) -> bool {
    let mut odd = false;
    for ring in rings {
        for i in 0..ring.len() {
            let (a, b) = (ring[i], ring[(i + 1) % ring.len()]);
            let t = ((p - a).dot(b - a) / (b - a).length_squared()).clamp(0.0, 1.0);
            if (a + (b - a) * t - p).length() < tol {
                return true;
            }
            if (a.y > p.y) != (b.y > p.y) && p.x < a.x + (p.y - a.y) / (b.y - a.y) * (b.x - a.x) {
                odd = !odd;
            }
        }
    }
    odd
}

/// A ring must not have nearly collinear neighbours: a sliver there could flip between
/// the f32 positions the triangulator sees and the f64 rings the test checks against.
fn well_shaped(ring: &[DVec2]) -> bool {
    let n = ring.len();
    (0..n).all(|i| {
        let (a, b, c) = (ring[(i + n - 1) % n], ring[i], ring[(i + 1) % n]);
        let (u, v) = (b - a, c - b);
        u.perp_dot(v).abs() > 1e-3 * u.length() * v.length()
    })
}

#[derive(Debug)]
struct Placement {
    rotation: DQuat,
    offset: DVec3,
    scale: f64,
}

impl Placement {
    fn to_3d(&self, p: DVec2) -> [f32; 3] {
        let q = self.rotation * DVec3::new(p.x, p.y, 0.0) * self.scale + self.offset;
        q.as_vec3().to_array()
    }

    /// Back into the polygon's plane, from the f32 positions the triangulator saw.
    fn to_2d(&self, p: &[f32]) -> DVec2 {
        let q = DVec3::new(p[0] as f64, p[1] as f64, p[2] as f64);
        let q = self.rotation.inverse() * ((q - self.offset) / self.scale);
        DVec2::new(q.x, q.y)
    }
}

fn placement() -> impl Strategy<Value = Placement> {
    (
        prop::array::uniform3(-1.0f64..1.0),
        0.0f64..std::f64::consts::TAU,
        prop::array::uniform3(-10.0f64..10.0),
        prop::sample::select(vec![1e-3, 1.0, 1e3]),
    )
        .prop_map(|(axis, angle, off, scale)| {
            let axis = DVec3::from(axis);
            let rotation = if axis.length() > 1e-3 {
                DQuat::from_axis_angle(axis.normalize(), angle)
            } else {
                DQuat::IDENTITY
            };
            Placement {
                rotation,
                offset: DVec3::from(off) * scale,
                scale,
            }
        })
}

/// Triangulates the face `rings` (outer first) placed in 3D, and checks the result against
/// the rings: the triangles' areas add up to the face's area, each triangle faces the
/// front, and each centroid lies inside the face.
fn check_face(
    rings: &[Vec<DVec2>],
    place: &Placement,
    clockwise: bool,
    shuffle: u64,
) -> Result<(), TestCaseError> {
    let mut positions = Vec::new();
    for ring in rings {
        for &p in ring {
            positions.extend_from_slice(&place.to_3d(p));
        }
    }
    let n = positions.len() / 3;
    // Points stored in a scrambled order, reached through P.indices.
    let mut order: Vec<usize> = (0..n).collect();
    let mut s = shuffle | 1;
    for i in (1..n).rev() {
        s ^= s << 13;
        s ^= s >> 7;
        s ^= s << 17;
        order.swap(i, (s % (i as u64 + 1)) as usize);
    }
    let mut stored = vec![0.0f32; positions.len()];
    let mut indices = vec![0i32; n];
    for (fv, &slot) in order.iter().enumerate() {
        stored[slot * 3..slot * 3 + 3].copy_from_slice(&positions[fv * 3..fv * 3 + 3]);
        indices[fv] = slot as i32;
    }
    let nvertices: Vec<i32> = rings.iter().map(|r| r.len() as i32).collect();
    let nholes = [rings.len() as i32 - 1];
    let m = triangulate(&PolygonMesh {
        positions: &stored,
        nvertices: &nvertices,
        nholes: Some(&nholes),
        indices: Some(&indices),
        clockwise,
    });
    prop_assert_eq!(m.dropped.total(), 0);
    prop_assert_eq!(m.incomplete, 0);
    let holes: usize = rings.len() - 1;
    prop_assert_eq!(m.len(), n + 2 * holes - 2, "triangle count");

    // The rings as the triangulator saw them: from the f32 positions, back in the plane.
    let seen: Vec<DVec2> = (0..n)
        .map(|fv| place.to_2d(&stored[indices[fv] as usize * 3..][..3]))
        .collect();
    let mut seen_rings = Vec::new();
    let mut k = 0;
    for r in rings {
        seen_rings.push(seen[k..k + r.len()].to_vec());
        k += r.len();
    }
    let outer = signed_area(&seen_rings[0]);
    let hole_area: f64 = seen_rings[1..].iter().map(|r| signed_area(r).abs()).sum();
    let area = outer.abs() - hole_area;
    // Front-facing triangles turn like the outer ring, or against it when clockwise.
    let front = outer.signum() * if clockwise { -1.0 } else { 1.0 };
    let scale = seen_rings[0]
        .iter()
        .map(|p| p.abs().max_element())
        .fold(0.0, f64::max);
    let mut sum = 0.0;
    for (t, c) in m.triangles.iter().zip(&m.corners) {
        // Corner face-vertices lead to the triangle's points.
        prop_assert_eq!(c.map(|fv| indices[fv as usize] as u32), *t);
        let [a, b, cc] = c.map(|fv| seen[fv as usize]);
        let tri = (b - a).perp_dot(cc - a) / 2.0 * front;
        prop_assert!(tri > 0.0, "triangle {:?} faces the back ({})", t, tri);
        sum += tri;
        let centroid = (a + b + cc) / 3.0;
        prop_assert!(
            inside(&seen_rings, centroid, 1e-9 * scale),
            "centroid {:?} of {:?} is outside the face",
            centroid,
            c
        );
    }
    prop_assert!(
        (sum - area).abs() <= 1e-9 * area.abs().max(scale * scale),
        "triangles cover {} of the face's {}",
        sum,
        area
    );
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    #[test]
    fn star_shaped_polygons_are_covered_exactly(
        gaps in prop::collection::vec(0.2f64..1.0, 3..48),
        radii in prop::collection::vec(0.15f64..1.0, 48),
        phase in 0.0f64..6.3,
        reverse in any::<bool>(),
        clockwise in any::<bool>(),
        shuffle in any::<u64>(),
        place in placement(),
    ) {
        let mut ring = star(DVec2::ZERO, 1.0, &gaps, &radii, phase);
        prop_assume!(well_shaped(&ring));
        if reverse {
            ring.reverse();
        }
        check_face(&[ring], &place, clockwise, shuffle)?;
    }

    #[test]
    fn squares_with_holes_are_covered_exactly(
        cells in prop::collection::vec(any::<bool>(), 9),
        gaps in prop::collection::vec(prop::collection::vec(0.2f64..1.0, 3..10), 9),
        radii in prop::collection::vec(0.3f64..1.0, 10),
        reverse in prop::collection::vec(any::<bool>(), 10),
        clockwise in any::<bool>(),
        shuffle in any::<u64>(),
        place in placement(),
    ) {
        let mut rings = vec![vec![
            DVec2::new(0.0, 0.0),
            DVec2::new(3.0, 0.0),
            DVec2::new(3.0, 3.0),
            DVec2::new(0.0, 3.0),
        ]];
        if reverse[9] {
            rings[0].reverse();
        }
        for (c, used) in cells.iter().enumerate() {
            if !used {
                continue;
            }
            let centre = DVec2::new((c % 3) as f64 + 0.5, (c / 3) as f64 + 0.5);
            let mut hole = star(centre, 0.45, &gaps[c], &radii, c as f64);
            if !well_shaped(&hole) {
                continue;
            }
            // Holes come in either orientation.
            if reverse[c] {
                hole.reverse();
            }
            rings.push(hole);
        }
        check_face(&rings, &place, clockwise, shuffle)?;
    }
}

#[test]
fn a_twenty_thousand_vertex_star_is_covered_exactly() {
    // Big enough for the z-order hash; concave everywhere.
    let n = 20_000;
    let ring: Vec<DVec2> = (0..n)
        .map(|i| {
            let a = std::f64::consts::TAU * i as f64 / n as f64;
            DVec2::from_angle(a) * if i % 2 == 0 { 1.0 } else { 0.7 }
        })
        .collect();
    let place = Placement {
        rotation: DQuat::from_rotation_x(0.3),
        offset: DVec3::new(5.0, -2.0, 1.0),
        scale: 10.0,
    };
    check_face(&[ring], &place, false, 7).unwrap();
}

#[test]
fn a_random_tangle_of_points_terminates_without_panicking() {
    // 3000 points in random order as one face: it crosses itself everywhere, so the
    // clipper can only cover part of it; it must stop, and keep only front-facing
    // triangles.
    let mut s = 0x2545_F491_4F6C_DD1Du64;
    let mut next = || {
        s ^= s << 13;
        s ^= s >> 7;
        s ^= s << 17;
        (s >> 11) as f32 / (1u64 << 53) as f32
    };
    let positions: Vec<f32> = (0..3000).flat_map(|_| [next(), next(), 0.0]).collect();
    let m = triangulate(&PolygonMesh {
        positions: &positions,
        nvertices: &[3000],
        ..PolygonMesh::default()
    });
    assert_eq!(m.dropped.total(), 0);
    assert!(m.len() <= 2998);
    let p = |i: u32| {
        let i = i as usize * 3;
        DVec2::new(positions[i] as f64, positions[i + 1] as f64)
    };
    // Front-facing means turning like the whole ring (its Newell normal).
    let ring: f64 = (0..3000u32).map(|i| p(i).perp_dot(p((i + 1) % 3000))).sum();
    for t in &m.triangles {
        let area = (p(t[1]) - p(t[0])).perp_dot(p(t[2]) - p(t[0]));
        assert!(area * ring > 0.0, "triangle {t:?} faces the back");
    }
}
