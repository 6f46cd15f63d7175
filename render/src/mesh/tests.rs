use super::*;
use glam::DVec3;

fn mesh<'a>(positions: &'a [f32], nvertices: &'a [i32]) -> PolygonMesh<'a> {
    PolygonMesh {
        positions,
        nvertices,
        ..PolygonMesh::default()
    }
}

fn point(p: &[f32], i: u32) -> DVec3 {
    let i = i as usize * 3;
    DVec3::new(p[i] as f64, p[i + 1] as f64, p[i + 2] as f64)
}

/// Sum of the triangles' vector areas (twice the area, along the front normal).
fn vector_area(p: &[f32], m: &TriMesh) -> DVec3 {
    m.triangles
        .iter()
        .map(|t| (point(p, t[1]) - point(p, t[0])).cross(point(p, t[2]) - point(p, t[0])))
        .sum()
}

const QUAD: [f32; 12] = [0., 0., 0., 1., 0., 0., 1., 1., 0., 0., 1., 0.];

#[test]
fn a_quad_is_two_triangles_of_face_0_facing_plus_z() {
    let m = triangulate(&mesh(&QUAD, &[4]));
    assert_eq!(m.len(), 2);
    assert_eq!(m.faces, vec![0, 0]);
    assert_eq!(m.dropped, Dropped::default());
    // Without P.indices face-vertex i is point i.
    assert_eq!(m.corners, m.triangles);
    assert_eq!(vector_area(&QUAD, &m), DVec3::new(0.0, 0.0, 2.0));
    for t in &m.triangles {
        assert_eq!(geometric_normal(&QUAD, *t), Some(DVec3::Z));
    }
}

#[test]
fn clockwise_winding_turns_the_front_around() {
    let m = triangulate(&PolygonMesh {
        clockwise: true,
        ..mesh(&QUAD, &[4])
    });
    assert_eq!(m.len(), 2);
    assert_eq!(vector_area(&QUAD, &m), DVec3::new(0.0, 0.0, -2.0));
    for t in &m.triangles {
        assert_eq!(geometric_normal(&QUAD, *t), Some(-DVec3::Z));
    }
}

#[test]
fn n_gons_give_n_minus_2_triangles() {
    // A triangle, a quad, a concave pentagon (an arrow head) and a regular hexagon.
    let mut p: Vec<f32> = vec![0., 0., 0., 1., 0., 0., 0., 1., 0.];
    p.extend_from_slice(&QUAD);
    p.extend_from_slice(&[0., 0., 1., 2., 0., 1., 2., 2., 1., 1., 0.5, 1., 0., 2., 1.]);
    for k in 0..6 {
        let a = std::f32::consts::TAU * k as f32 / 6.0;
        p.extend_from_slice(&[a.cos(), a.sin(), 5.0]);
    }
    let m = triangulate(&mesh(&p, &[3, 4, 5, 6]));
    assert_eq!(m.len(), 1 + 2 + 3 + 4);
    let per_face: Vec<usize> = (0..4)
        .map(|f| m.faces.iter().filter(|&&x| x == f).count())
        .collect();
    assert_eq!(per_face, vec![1, 2, 3, 4]);
    // The pentagon's area is 4 − 1.5 (the notch); the ear clipper must not fill the notch.
    let pentagon: f64 = m
        .triangles
        .iter()
        .zip(&m.faces)
        .filter(|(_, f)| **f == 2)
        .map(|(t, _)| {
            0.5 * (point(&p, t[1]) - point(&p, t[0]))
                .cross(point(&p, t[2]) - point(&p, t[0]))
                .z
        })
        .sum();
    assert!((pentagon - 2.5).abs() < 1e-12, "{pentagon}");
}

#[test]
fn holes_are_cut_out_and_their_vertices_keep_their_face_vertex_index() {
    // A 3×3 square with a 1×1 hole given in the same (counter-clockwise) order.
    let p: [f32; 24] = [
        0., 0., 0., 3., 0., 0., 3., 3., 0., 0., 3., 0., //
        1., 1., 0., 2., 1., 0., 2., 2., 0., 1., 2., 0.,
    ];
    let m = triangulate(&PolygonMesh {
        nholes: Some(&[1]),
        ..mesh(&p, &[4, 4])
    });
    assert_eq!(m.len(), 8);
    assert_eq!(m.face_count, 1);
    assert!(m.faces.iter().all(|&f| f == 0));
    assert_eq!(vector_area(&p, &m), DVec3::new(0.0, 0.0, 16.0));
    let mut used: Vec<u32> = m.corners.iter().flatten().copied().collect();
    used.sort_unstable();
    used.dedup();
    assert_eq!(used, (0..8).collect::<Vec<_>>());
}

#[test]
fn spec_listing_3_1_counts() {
    // nsi-spec §B.5: 3 faces, nholes [1 2 0], 6 loops. Face 0: a square with a square
    // hole (8 triangles); face 1: a square with two holes; face 2: a triangle.
    let mut p: Vec<f32> = Vec::new();
    let mut square = |x: f32, y: f32, s: f32| {
        p.extend_from_slice(&[x, y, 0., x + s, y, 0., x + s, y + s, 0., x, y + s, 0.]);
    };
    square(0.0, 0.0, 3.0);
    square(1.0, 1.0, 1.0);
    square(10.0, 0.0, 5.0);
    square(11.0, 1.0, 1.0);
    square(13.0, 1.0, 1.0);
    p.extend_from_slice(&[20., 0., 0., 21., 0., 0., 20., 1., 0.]);
    let m = triangulate(&PolygonMesh {
        nholes: Some(&[1, 2, 0]),
        ..mesh(&p, &[4, 4, 4, 4, 4, 3])
    });
    assert_eq!(m.dropped, Dropped::default());
    assert_eq!(m.incomplete, 0);
    let count = |f| m.faces.iter().filter(|&&x| x == f).count();
    assert_eq!((count(0), count(1), count(2)), (8, 14, 1));
    assert_eq!(vector_area(&p, &m).z, 2.0 * (8.0 + 23.0 + 0.5));
}

#[test]
fn a_cube_through_p_indices_is_twelve_outward_triangles() {
    let p: [f32; 24] = [
        0., 0., 0., 1., 0., 0., 1., 1., 0., 0., 1., 0., //
        0., 0., 1., 1., 0., 1., 1., 1., 1., 0., 1., 1.,
    ];
    let idx = [
        0, 3, 2, 1, 4, 5, 6, 7, 0, 1, 5, 4, 1, 2, 6, 5, 2, 3, 7, 6, 3, 0, 4, 7,
    ];
    let m = triangulate(&PolygonMesh {
        indices: Some(&idx),
        ..mesh(&p, &[4; 6])
    });
    assert_eq!(m.len(), 12);
    assert_eq!(m.face_vertex_count, 24);
    let centre = DVec3::splat(0.5);
    for (t, c) in m.triangles.iter().zip(&m.corners) {
        // Corner face-vertex indices lead back to the triangle's points.
        assert_eq!(c.map(|fv| idx[fv as usize] as u32), *t);
        let n = geometric_normal(&p, *t).unwrap();
        let mid = (point(&p, t[0]) + point(&p, t[1]) + point(&p, t[2])) / 3.0;
        assert!(n.dot(mid - centre) > 0.0, "inward triangle {t:?}");
    }
}

#[test]
fn degenerate_faces_are_dropped_and_counted_by_cause() {
    let mut p: Vec<f32> = QUAD.to_vec();
    p.extend_from_slice(&[0., 0., 0., 1., 1., 1., 2., 2., 2.]); // 4..7 collinear
    p.extend_from_slice(&[f32::NAN, 0., 0.]); // 7
    p.extend_from_slice(&[0., 0., f32::INFINITY]); // 8
    let idx = [
        0, 1, // too few
        4, 5, 6, // collinear
        0, 1, 7, // NaN
        0, 1, 8, // infinite
        0, 1, 0, 2, // pinched: 0 twice, not as neighbours
        0, 1, 2, 2, // a triangle written as a quad: kept
        3, 3, 3, // one point three times: too few
        0, 1, 99, // outside P
    ];
    let m = triangulate(&PolygonMesh {
        indices: Some(&idx),
        ..mesh(&p, &[2, 3, 3, 3, 4, 4, 3, 3])
    });
    assert_eq!(
        m.dropped,
        Dropped {
            too_few_vertices: 2,
            non_finite: 2,
            repeated_index: 1,
            zero_area: 1,
            malformed: 1,
        }
    );
    assert_eq!(m.dropped.total(), 7);
    assert_eq!(
        m.dropped.to_string(),
        "2 with fewer than 3 distinct vertices, 2 with a non-finite point, 1 using a point \
         twice, 1 of zero area, 1 with counts or indices out of range"
    );
    assert_eq!(m.triangles, vec![[0, 1, 2]]);
    assert_eq!(m.faces, vec![5]);
    assert_eq!(m.corners, vec![[15, 16, 17]]);
}

#[test]
fn counts_past_the_data_drop_the_faces_without_panicking() {
    // nvertices asks for 3 + 4 + 5 face-vertices but P has 4 points.
    let m = triangulate(&mesh(&QUAD, &[3, 4, 5]));
    assert_eq!(m.len(), 1);
    assert_eq!(m.dropped.malformed, 2);
    // Negative counts, and nholes that want more loops than there are.
    let m = triangulate(&mesh(&QUAD, &[-1, 4]));
    assert_eq!((m.len(), m.dropped.malformed), (2, 1));
    let m = triangulate(&PolygonMesh {
        nholes: Some(&[0, 3, -2]),
        ..mesh(&QUAD, &[4])
    });
    assert_eq!((m.len(), m.dropped.malformed), (2, 2));
    let m = triangulate(&PolygonMesh {
        indices: Some(&[0, 1, -5]),
        ..mesh(&QUAD, &[3])
    });
    assert_eq!((m.len(), m.dropped.malformed), (0, 1));
}

#[test]
fn empty_meshes_give_no_triangles() {
    assert!(triangulate(&PolygonMesh::default()).is_empty());
    let m = triangulate(&mesh(&[], &[0, 0]));
    assert!(m.is_empty());
    assert_eq!(m.dropped.too_few_vertices, 2);
    let nan = [f32::NAN; 12];
    let m = triangulate(&mesh(&nan, &[4]));
    assert_eq!((m.len(), m.dropped.non_finite), (0, 1));
}

#[test]
fn a_non_planar_quad_is_split_into_two_triangles_using_its_own_points() {
    let p: [f32; 12] = [0., 0., 0., 1., 0., 0.2, 1., 1., 0., 0., 1., 0.2];
    let m = triangulate(&mesh(&p, &[4]));
    assert_eq!(m.len(), 2);
    let mut pts: Vec<u32> = m.triangles.iter().flatten().copied().collect();
    pts.sort_unstable();
    pts.dedup();
    assert_eq!(pts, vec![0, 1, 2, 3]);
    assert!(vector_area(&p, &m).z > 0.0);
}

#[test]
fn a_polygon_far_from_the_origin_keeps_its_area() {
    let o = 1.0e6f32;
    let p: Vec<f32> = [[0., 0.], [4., 0.], [4., 4.], [2., 1.], [0., 4.]]
        .iter()
        .flat_map(|q| [o + q[0], o + q[1], o])
        .collect();
    let m = triangulate(&mesh(&p, &[5]));
    assert_eq!(m.len(), 3);
    assert_eq!(vector_area(&p, &m).z, 2.0 * 10.0);
}

// ---- primvars ----

/// One triangle and one quad sharing the edge 1–2, through P.indices.
struct Two {
    p: [f32; 15],
    idx: [i32; 7],
}

const TWO: Two = Two {
    p: [0., 0., 0., 1., 0., 0., 1., 1., 0., 2., 0., 0., 2., 1., 0.],
    idx: [0, 1, 2, 1, 3, 4, 2],
};

fn two() -> TriMesh {
    triangulate(&PolygonMesh {
        positions: &TWO.p,
        nvertices: &[3, 4],
        indices: Some(&TWO.idx),
        ..PolygonMesh::default()
    })
}

#[test]
fn primvar_classes_follow_value_counts() {
    let m = two();
    assert_eq!(
        (m.face_count, m.point_count, m.face_vertex_count),
        (2, 5, 7)
    );
    let class = |n: usize| {
        let data = vec![0.0f32; n * 2];
        Primvar::new(&data, 2, None, &m, None).map(|p| p.class())
    };
    assert_eq!(class(1), Ok(PrimvarClass::Constant));
    assert_eq!(class(2), Ok(PrimvarClass::PerFace));
    assert_eq!(class(5), Ok(PrimvarClass::PerVertex));
    assert_eq!(class(7), Ok(PrimvarClass::PerFaceVertex));
    assert_eq!(class(3), Err(PrimvarError::Count { values: 3 }));
    assert_eq!(
        Primvar::new(&[0.0; 5], 2, None, &m, None).map(|p| p.class()),
        Err(PrimvarError::Ragged {
            len: 5,
            components: 2
        })
    );
    assert_eq!(
        Primvar::new(&[0.0; 2], 0, None, &m, None).map(|p| p.class()),
        Err(PrimvarError::NoComponents)
    );
    assert_eq!(
        Primvar::new(&[0.0; 2], 1, Some(&[0, 1]), &m, None).map(|p| p.class()),
        Err(PrimvarError::IndexCount {
            indices: 2,
            face_vertices: 7
        })
    );
}

#[test]
fn flags_settle_colliding_counts() {
    // A tetrahedron: 4 points and 4 faces.
    let p: [f32; 12] = [0., 0., 0., 1., 0., 0., 0., 1., 0., 0., 0., 1.];
    let idx = [0, 2, 1, 0, 1, 3, 1, 2, 3, 2, 0, 3];
    let m = triangulate(&PolygonMesh {
        positions: &p,
        nvertices: &[3; 4],
        indices: Some(&idx),
        ..PolygonMesh::default()
    });
    let data = [10.0f32, 20.0, 30.0, 40.0];
    let by_default = Primvar::new(&data, 1, None, &m, None).unwrap();
    let per_face = Primvar::new(&data, 1, None, &m, Some(PrimvarClass::PerFace)).unwrap();
    assert_eq!(by_default.class(), PrimvarClass::PerVertex);
    let mut out = [0.0];
    // Face 3 is (2, 0, 3): per face it reads 40 everywhere, per vertex point 2's 30 at
    // corner 0.
    assert!(per_face.eval(&m, 3, 0.3, 0.3, &mut out));
    assert_eq!(out, [40.0]);
    assert!(by_default.eval(&m, 3, 0.0, 0.0, &mut out));
    assert_eq!(out, [30.0]);
    assert_eq!(
        Primvar::new(&data[..3], 1, None, &m, Some(PrimvarClass::PerVertex)).map(|p| p.class()),
        Err(PrimvarError::Count { values: 3 })
    );
}

#[test]
fn per_vertex_values_blend_with_barycentrics() {
    let m = two();
    // st = (x, y) of each point.
    let st = [0., 0., 1., 0., 1., 1., 2., 0., 2., 1.];
    let pv = Primvar::new(&st, 2, None, &m, None).unwrap();
    assert_eq!(pv.class(), PrimvarClass::PerVertex);
    let mut out = [0.0; 2];
    // Triangle 0 is the face-0 triangle (0, 1, 2): at (u, v) the point is
    // (1 − u − v)·p0 + u·p1 + v·p2.
    assert_eq!(m.triangles[0], [0, 1, 2]);
    assert!(pv.eval(&m, 0, 0.25, 0.5, &mut out));
    assert_eq!(out, [0.75, 0.5]);
    // On the quad the interpolated st equals the hit position, whatever the split.
    for t in 1..3 {
        let [a, b, c] = m.triangles[t].map(|i| point(&TWO.p, i));
        let (u, v) = (0.2f32, 0.3f32);
        let expect = a * (1.0 - 0.5) + b * 0.2 + c * 0.3;
        assert!(pv.eval(&m, t, u, v, &mut out));
        assert!((out[0] as f64 - expect.x).abs() < 1e-6);
        assert!((out[1] as f64 - expect.y).abs() < 1e-6);
    }
    // Clockwise winding swaps corners 1 and 2, and the values follow.
    let cw = triangulate(&PolygonMesh {
        positions: &TWO.p,
        nvertices: &[3, 4],
        indices: Some(&TWO.idx),
        clockwise: true,
        ..PolygonMesh::default()
    });
    assert_eq!(cw.triangles[0], [0, 2, 1]);
    let pv = Primvar::new(&st, 2, None, &cw, None).unwrap();
    assert!(pv.eval(&cw, 0, 0.25, 0.5, &mut out));
    assert_eq!(out, [0.75, 0.25]);
}

#[test]
fn per_face_constant_face_varying_and_indexed_values() {
    let m = two();
    let mut out = [0.0; 1];
    let per_face = Primvar::new(&[5.0, 7.0], 1, None, &m, None).unwrap();
    let constant = Primvar::new(&[3.5], 1, None, &m, None).unwrap();
    for t in 0..m.len() {
        assert!(per_face.eval(&m, t, 0.1, 0.2, &mut out));
        assert_eq!(out[0], [5.0, 7.0][m.faces[t] as usize]);
        assert!(constant.eval(&m, t, 0.1, 0.2, &mut out));
        assert_eq!(out[0], 3.5);
    }
    // Face-varying: value = 100 + face-vertex index, read at each corner.
    let fvar: Vec<f32> = (0..7).map(|i| 100.0 + i as f32).collect();
    let fv = Primvar::new(&fvar, 1, None, &m, None).unwrap();
    assert_eq!(fv.class(), PrimvarClass::PerFaceVertex);
    // Indexed: 2 values, the triangle's corners use value 0, the quad's value 1.
    let indexed = Primvar::new(&[-1.0, 1.0], 1, Some(&[0, 0, 0, 1, 1, 1, 1]), &m, None).unwrap();
    assert!(indexed.is_indexed());
    for t in 0..m.len() {
        for (k, (u, v)) in [(0.0, 0.0), (1.0, 0.0), (0.0, 1.0)].into_iter().enumerate() {
            assert!(fv.eval(&m, t, u, v, &mut out));
            assert_eq!(out[0], 100.0 + m.corners[t][k] as f32);
        }
        assert!(indexed.eval(&m, t, 0.3, 0.3, &mut out));
        let expect = if m.faces[t] == 0 { -1.0 } else { 1.0 };
        assert!((out[0] - expect).abs() < 1e-6);
    }
    // An index past the values, or a triangle past the mesh, evaluates to nothing.
    let bad = Primvar::new(&[1.0], 1, Some(&[0, 0, 0, 0, 0, 0, 9]), &m, None).unwrap();
    let quad_tri = (0..m.len()).find(|&t| m.corners[t].contains(&6)).unwrap();
    out[0] = 42.0;
    assert!(!bad.eval(&m, quad_tri, 0.3, 0.3, &mut out));
    assert!(!constant.eval(&m, 99, 0.3, 0.3, &mut out));
    assert!(!constant.eval(&m, 0, 0.3, 0.3, &mut []));
    assert_eq!(out[0], 42.0);
}

#[test]
fn smooth_normals_interpolate_and_normalise() {
    let m = two();
    // Per vertex: points 0..2 lean along ±x.
    let n = [-1., 0., 1., 1., 0., 1., 1., 0., 1., 0., 0., 1., 0., 0., 1.];
    let pv = Primvar::new(&n, 3, None, &m, None).unwrap();
    let at_p0 = shading_normal(&pv, &m, 0, 0.0, 0.0).unwrap();
    let s = std::f32::consts::FRAC_1_SQRT_2;
    assert!((at_p0 - glam::Vec3::new(-s, 0.0, s)).length() < 1e-6);
    // Halfway between p0 and p1 the x components cancel.
    let mid = shading_normal(&pv, &m, 0, 0.5, 0.0).unwrap();
    assert!((mid - glam::Vec3::Z).length() < 1e-6);
    // Per face, and indexed through N.indices.
    let pf = Primvar::new(&[0., 0., 2., 0., 3., 0.], 3, None, &m, None).unwrap();
    assert_eq!(shading_normal(&pf, &m, 0, 0.2, 0.2), Some(glam::Vec3::Z));
    assert_eq!(shading_normal(&pf, &m, 1, 0.2, 0.2), Some(glam::Vec3::Y));
    let ix = Primvar::new(&[0., 0., -5.], 3, Some(&[0; 7]), &m, None).unwrap();
    assert_eq!(shading_normal(&ix, &m, 2, 0.5, 0.5), Some(-glam::Vec3::Z));
    // A normal that cancels out, or has the wrong arity, gives no direction.
    let zero = Primvar::new(&[0.0; 3], 3, None, &m, None).unwrap();
    assert_eq!(shading_normal(&zero, &m, 0, 0.2, 0.2), None);
    let st = Primvar::new(&[0.0; 2], 2, None, &m, None).unwrap();
    assert_eq!(shading_normal(&st, &m, 0, 0.2, 0.2), None);
}
