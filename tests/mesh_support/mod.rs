//! Polygon meshes for the image tests (`tests/render_images.rs`, `tests/render_light.rs`):
//! NSI's `nvertices` / `P` / `P.indices` layout and a few shapes with known geometry.

#![allow(dead_code)]

use glam::{DMat4, DVec3};

/// Polygons as NSI takes them (`P.indices` into `points`).
#[derive(Clone, Debug, Default)]
pub struct Mesh {
    pub nvertices: Vec<i32>,
    pub points: Vec<DVec3>,
    pub indices: Vec<i32>,
}

impl Mesh {
    /// Polygons given by their corners, each counter-clockwise seen from its front.
    pub fn polygons(faces: &[Vec<DVec3>]) -> Mesh {
        let mut m = Mesh::default();
        for f in faces {
            m.nvertices.push(f.len() as i32);
            for p in f {
                m.indices.push(m.points.len() as i32);
                m.points.push(*p);
            }
        }
        m
    }

    /// The rectangle [x0, x1] × [y0, y1] in the plane z, counter-clockwise seen from +z.
    pub fn rect([x0, y0]: [f64; 2], [x1, y1]: [f64; 2], z: f64) -> Mesh {
        Mesh::polygons(&[vec![
            DVec3::new(x0, y0, z),
            DVec3::new(x1, y0, z),
            DVec3::new(x1, y1, z),
            DVec3::new(x0, y1, z),
        ]])
    }

    /// A fan of `n` triangles: the regular n-gon of circumradius `r` about (0, 0, z),
    /// counter-clockwise seen from +z (reversed when `down`).
    pub fn disk(r: f64, z: f64, n: usize, down: bool) -> Mesh {
        let mut m = Mesh {
            points: vec![DVec3::new(0.0, 0.0, z)],
            ..Mesh::default()
        };
        for j in 0..n {
            let phi = std::f64::consts::TAU * j as f64 / n as f64;
            m.points.push(DVec3::new(r * phi.cos(), r * phi.sin(), z));
        }
        for j in 0..n {
            let (a, b) = (1 + j as i32, 1 + ((j + 1) % n) as i32);
            m.nvertices.push(3);
            if down {
                m.indices.extend([0, b, a]);
            } else {
                m.indices.extend([0, a, b]);
            }
        }
        m
    }

    /// The corners of the fan of [`Mesh::disk`] in order (for Lambert's polygon formula).
    pub fn disk_outline(r: f64, z: f64, n: usize) -> Vec<DVec3> {
        (0..n)
            .map(|j| {
                let phi = std::f64::consts::TAU * j as f64 / n as f64;
                DVec3::new(r * phi.cos(), r * phi.sin(), z)
            })
            .collect()
    }

    /// The box [lo, hi], its six faces counter-clockwise seen from outside (from inside
    /// when `inward`).
    pub fn cuboid(lo: DVec3, hi: DVec3, inward: bool) -> Mesh {
        let c = |x: bool, y: bool, z: bool| {
            DVec3::new(
                if x { hi.x } else { lo.x },
                if y { hi.y } else { lo.y },
                if z { hi.z } else { lo.z },
            )
        };
        let (f, t) = (false, true);
        let mut faces = vec![
            vec![c(f, f, f), c(f, t, f), c(t, t, f), c(t, f, f)], // −z
            vec![c(f, f, t), c(t, f, t), c(t, t, t), c(f, t, t)], // +z
            vec![c(f, f, f), c(t, f, f), c(t, f, t), c(f, f, t)], // −y
            vec![c(f, t, f), c(f, t, t), c(t, t, t), c(t, t, f)], // +y
            vec![c(f, f, f), c(f, f, t), c(f, t, t), c(f, t, f)], // −x
            vec![c(t, f, f), c(t, t, f), c(t, t, t), c(t, f, t)], // +x
        ];
        if inward {
            for face in &mut faces {
                face.reverse();
            }
        }
        Mesh::polygons(&faces)
    }

    /// The same mesh with every point through `m`.
    pub fn transformed(mut self, m: DMat4) -> Mesh {
        for p in &mut self.points {
            *p = m.transform_point3(*p);
        }
        self
    }

    /// A UV sphere of radius `r` about the origin, poles on ±z, every vertex on the
    /// sphere: `lon` segments around, `lat` bands from pole to pole (fans at the poles).
    /// Faces are counter-clockwise seen from outside.
    pub fn uv_sphere(r: f64, lon: usize, lat: usize) -> Mesh {
        use std::f64::consts::{PI, TAU};
        let mut points = vec![DVec3::new(0.0, 0.0, r)];
        for k in 1..lat {
            let theta = PI * k as f64 / lat as f64;
            for j in 0..lon {
                let phi = TAU * j as f64 / lon as f64;
                points.push(
                    r * DVec3::new(
                        theta.sin() * phi.cos(),
                        theta.sin() * phi.sin(),
                        theta.cos(),
                    ),
                );
            }
        }
        points.push(DVec3::new(0.0, 0.0, -r));
        let south = (points.len() - 1) as i32;
        let ring = |k: usize, j: usize| (1 + (k - 1) * lon + j % lon) as i32;
        let (mut nvertices, mut indices) = (Vec::new(), Vec::new());
        for j in 0..lon {
            nvertices.push(3);
            indices.extend([0, ring(1, j), ring(1, j + 1)]);
        }
        for k in 1..lat - 1 {
            for j in 0..lon {
                nvertices.push(4);
                indices.extend([
                    ring(k, j),
                    ring(k + 1, j),
                    ring(k + 1, j + 1),
                    ring(k, j + 1),
                ]);
            }
        }
        for j in 0..lon {
            nvertices.push(3);
            indices.extend([south, ring(lat - 1, j + 1), ring(lat - 1, j)]);
        }
        Mesh {
            nvertices,
            points,
            indices,
        }
    }

    /// Total area of the faces (fan-triangulated; exact for planar convex faces).
    pub fn area(&self) -> f64 {
        let mut at = 0;
        let mut a = 0.0;
        for &n in &self.nvertices {
            let p = |i: usize| self.points[self.indices[at + i] as usize];
            for i in 1..n as usize - 1 {
                a += 0.5 * (p(i) - p(0)).cross(p(i + 1) - p(0)).length();
            }
            at += n as usize;
        }
        a
    }

    /// The smallest distance from the origin to the plane of a face: the inscribed ball
    /// of a convex mesh about the origin.
    pub fn inradius(&self) -> f64 {
        let mut at = 0;
        let mut r = f64::INFINITY;
        for &n in &self.nvertices {
            let p = |i: usize| self.points[self.indices[at + i] as usize];
            let normal = (p(1) - p(0)).cross(p(2) - p(0)).normalize();
            r = r.min(normal.dot(p(0)).abs());
            at += n as usize;
        }
        r
    }
}
