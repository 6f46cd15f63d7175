//! One face (an outer loop and its holes) into triangles.

use super::earcut::{Earcut, Outcome};
use super::plane::{Frame, vector_area};
use glam::DVec3;

/// A face-vertex: the point it uses and its position in the flattened loops (the index
/// into `P.indices` and into face-varying primvars).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) struct Corner {
    pub point: u32,
    pub fv: u32,
}

/// Why a face gave no triangles.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum Reject {
    TooFew,
    NonFinite,
    Repeated,
    ZeroArea,
}

/// Triangles of one face, appended to the mesh's arrays.
pub(super) struct Sink<'a> {
    pub triangles: &'a mut Vec<[u32; 3]>,
    pub corners: &'a mut Vec<[u32; 3]>,
    pub faces: &'a mut Vec<u32>,
}

/// Below this ratio of area to squared extent a face counts as having no area: slivers
/// thinner than that are below what f32 positions resolve anyway.
const ZERO_AREA: f64 = 1e-14;

/// Buffers reused from face to face.
#[derive(Default)]
pub(super) struct Face {
    corners: Vec<Corner>,
    loop_starts: Vec<usize>,
    pts3: Vec<DVec3>,
    pts2: Vec<[f64; 2]>,
    holes: Vec<usize>,
    tris: Vec<[u32; 3]>,
    sorted: Vec<u32>,
    earcut: Earcut,
}

impl Face {
    pub(super) fn clear(&mut self) {
        self.corners.clear();
        self.loop_starts.clear();
    }

    pub(super) fn begin_loop(&mut self) {
        self.loop_starts.push(self.corners.len());
    }

    pub(super) fn push(&mut self, c: Corner) {
        self.corners.push(c);
    }

    /// Ends the current loop: a point repeated by its neighbour is an edge of zero length,
    /// not a new vertex, so it is merged; a hole left with fewer than 3 vertices has no
    /// area and is forgotten.
    pub(super) fn end_loop(&mut self) {
        let start = *self.loop_starts.last().unwrap_or(&0);
        let mut w = start;
        for r in start..self.corners.len() {
            if w == start || self.corners[w - 1].point != self.corners[r].point {
                self.corners[w] = self.corners[r];
                w += 1;
            }
        }
        while w - start > 1 && self.corners[w - 1].point == self.corners[start].point {
            w -= 1;
        }
        self.corners.truncate(w);
        if self.loop_starts.len() > 1 && w - start < 3 {
            self.corners.truncate(start);
            self.loop_starts.pop();
        }
    }

    /// Triangulates the loops given since `clear`, reading points from `positions` (xyz
    /// triples, already checked to hold every point). Returns whether the ear clipper
    /// covered the whole face.
    pub(super) fn triangulate(
        &mut self,
        face: u32,
        positions: &[f32],
        clockwise: bool,
        sink: &mut Sink<'_>,
    ) -> Result<bool, Reject> {
        let outer_len = self
            .loop_starts
            .get(1)
            .copied()
            .unwrap_or(self.corners.len());
        if outer_len < 3 {
            return Err(Reject::TooFew);
        }
        self.sorted.clear();
        self.sorted.extend(self.corners.iter().map(|c| c.point));
        self.sorted.sort_unstable();
        if self.sorted.windows(2).any(|w| w[0] == w[1]) {
            return Err(Reject::Repeated);
        }
        self.pts3.clear();
        for c in &self.corners {
            let i = c.point as usize * 3;
            let p = DVec3::new(
                positions[i] as f64,
                positions[i + 1] as f64,
                positions[i + 2] as f64,
            );
            if !p.is_finite() {
                return Err(Reject::NonFinite);
            }
            self.pts3.push(p);
        }
        let outer = &self.pts3[..outer_len];
        let normal = vector_area(outer);
        let extent = outer
            .iter()
            .map(|&p| (p - outer[0]).abs().max_element())
            .fold(0.0, f64::max);
        let len = normal.length();
        if len.is_nan() || len <= ZERO_AREA * extent * extent {
            return Err(Reject::ZeroArea);
        }
        let before = sink.triangles.len();
        let complete = if self.corners.len() == 3 {
            self.tris.clear();
            self.tris.push([0, 1, 2]);
            true
        } else {
            let frame = Frame::new(outer[0], normal);
            self.pts2.clear();
            self.pts2
                .extend(self.pts3.iter().map(|&p| frame.project(p)));
            self.holes.clear();
            self.holes.extend_from_slice(&self.loop_starts[1..]);
            self.tris.clear();
            let outcome = self.earcut.run(&self.pts2, &self.holes, &mut self.tris);
            let pts = &self.pts2;
            // Ears are counter-clockwise by construction; anything else would lie outside
            // the face (only self-intersecting input gets there).
            self.tris.retain(|t| area2(pts, *t) > 0.0);
            outcome == Outcome::Complete
        };
        for t in &self.tris {
            let [a, b, c] = t.map(|i| self.corners[i as usize]);
            // Emitted counter-clockwise seen from the front: the polygon's own order unless
            // its front is the clockwise side.
            let (b, c) = if clockwise { (c, b) } else { (b, c) };
            sink.triangles.push([a.point, b.point, c.point]);
            sink.corners.push([a.fv, b.fv, c.fv]);
            sink.faces.push(face);
        }
        if sink.triangles.len() == before {
            return Err(Reject::ZeroArea);
        }
        Ok(complete)
    }
}

fn area2(pts: &[[f64; 2]], t: [u32; 3]) -> f64 {
    let [a, b, c] = t.map(|i| pts[i as usize]);
    (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0])
}
