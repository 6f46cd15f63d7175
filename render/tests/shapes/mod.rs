//! Test geometry for the acceleration tests: closed meshes, grids, soups; transforms.
#![allow(dead_code)]

use glam::{DMat4, DQuat, DVec3, Vec3};

/// A mesh as positions (xyz triples) and triangles.
#[derive(Clone, Debug, Default)]
pub struct Mesh {
    pub positions: Vec<f32>,
    pub triangles: Vec<[u32; 3]>,
}

impl Mesh {
    pub fn point(&self, i: u32) -> DVec3 {
        let i = i as usize * 3;
        DVec3::new(
            self.positions[i] as f64,
            self.positions[i + 1] as f64,
            self.positions[i + 2] as f64,
        )
    }

    pub fn corners(&self, t: usize) -> [DVec3; 3] {
        self.triangles[t].map(|i| self.point(i))
    }

    /// Unique edges, as point pairs (a < b).
    pub fn edges(&self) -> Vec<(u32, u32)> {
        let mut e: Vec<(u32, u32)> = self
            .triangles
            .iter()
            .flat_map(|t| [(t[0], t[1]), (t[1], t[2]), (t[2], t[0])])
            .map(|(a, b)| (a.min(b), a.max(b)))
            .collect();
        e.sort_unstable();
        e.dedup();
        e
    }
}

/// The cube [-1, 1]³, 8 shared points, 12 outward triangles.
pub fn cube() -> Mesh {
    let mut positions = Vec::new();
    for k in 0..8 {
        positions.extend_from_slice(&[
            if k & 1 == 0 { -1.0 } else { 1.0 },
            if k & 2 == 0 { -1.0 } else { 1.0 },
            if k & 4 == 0 { -1.0 } else { 1.0 },
        ]);
    }
    let quads = [
        [0, 2, 3, 1],
        [4, 5, 7, 6],
        [0, 1, 5, 4],
        [2, 6, 7, 3],
        [0, 4, 6, 2],
        [1, 3, 7, 5],
    ];
    let triangles = quads
        .iter()
        .flat_map(|q| [[q[0], q[1], q[2]], [q[0], q[2], q[3]]])
        .collect();
    Mesh {
        positions,
        triangles,
    }
}

/// An icosphere of radius 1: the icosahedron with each triangle split in 4, `levels` times,
/// points shared (a closed mesh).
pub fn icosphere(levels: u32) -> Mesh {
    let t = (1.0 + 5f64.sqrt()) / 2.0;
    let mut pts: Vec<DVec3> = [
        (-1.0, t, 0.0),
        (1.0, t, 0.0),
        (-1.0, -t, 0.0),
        (1.0, -t, 0.0),
        (0.0, -1.0, t),
        (0.0, 1.0, t),
        (0.0, -1.0, -t),
        (0.0, 1.0, -t),
        (t, 0.0, -1.0),
        (t, 0.0, 1.0),
        (-t, 0.0, -1.0),
        (-t, 0.0, 1.0),
    ]
    .iter()
    .map(|&(x, y, z)| DVec3::new(x, y, z).normalize())
    .collect();
    let mut tris: Vec<[u32; 3]> = vec![
        [0, 11, 5],
        [0, 5, 1],
        [0, 1, 7],
        [0, 7, 10],
        [0, 10, 11],
        [1, 5, 9],
        [5, 11, 4],
        [11, 10, 2],
        [10, 7, 6],
        [7, 1, 8],
        [3, 9, 4],
        [3, 4, 2],
        [3, 2, 6],
        [3, 6, 8],
        [3, 8, 9],
        [4, 9, 5],
        [2, 4, 11],
        [6, 2, 10],
        [8, 6, 7],
        [9, 8, 1],
    ];
    for _ in 0..levels {
        let mut mid = std::collections::HashMap::new();
        let mut next = Vec::new();
        let mut m = |a: u32, b: u32, pts: &mut Vec<DVec3>| {
            *mid.entry((a.min(b), a.max(b))).or_insert_with(|| {
                pts.push(((pts[a as usize] + pts[b as usize]) / 2.0).normalize());
                pts.len() as u32 - 1
            })
        };
        for [a, b, c] in tris {
            let (ab, bc, ca) = (m(a, b, &mut pts), m(b, c, &mut pts), m(c, a, &mut pts));
            next.extend_from_slice(&[[a, ab, ca], [b, bc, ab], [c, ca, bc], [ab, bc, ca]]);
        }
        tris = next;
    }
    Mesh {
        positions: pts.iter().flat_map(|p| p.as_vec3().to_array()).collect(),
        triangles: tris,
    }
}

/// An n×n grid of quads over [0, 1]² at height `z(x, y)`.
pub fn grid(n: u32, z: impl Fn(f32, f32) -> f32) -> Mesh {
    let mut positions = Vec::new();
    for j in 0..=n {
        for i in 0..=n {
            let (x, y) = (i as f32 / n as f32, j as f32 / n as f32);
            positions.extend_from_slice(&[x, y, z(x, y)]);
        }
    }
    let mut triangles = Vec::new();
    let id = |i: u32, j: u32| j * (n + 1) + i;
    for j in 0..n {
        for i in 0..n {
            triangles.push([id(i, j), id(i + 1, j), id(i + 1, j + 1)]);
            triangles.push([id(i, j), id(i + 1, j + 1), id(i, j + 1)]);
        }
    }
    Mesh {
        positions,
        triangles,
    }
}

/// A mesh from random floats: `pts` points in [-1, 1]³ (3 floats each, in [0, 1)) and
/// triangles from index triples.
pub fn soup(coords: &[f32], picks: &[[u32; 3]]) -> Mesh {
    let n = (coords.len() / 3) as u32;
    Mesh {
        positions: coords.iter().map(|c| c * 2.0 - 1.0).collect(),
        triangles: picks.iter().map(|t| t.map(|i| i % n.max(1))).collect(),
    }
}

/// A world matrix: translate · rotate · scale, scales per axis.
pub fn trs(translation: DVec3, rotation: DQuat, scale: DVec3) -> DMat4 {
    DMat4::from_scale_rotation_translation(scale, rotation, translation)
}

pub fn random_rotation(a: [f64; 3], angle: f64) -> DQuat {
    let axis = DVec3::from(a);
    if axis.length() < 1e-6 {
        DQuat::IDENTITY
    } else {
        DQuat::from_axis_angle(axis.normalize(), angle)
    }
}

pub fn vec3(p: DVec3) -> Vec3 {
    p.as_vec3()
}
