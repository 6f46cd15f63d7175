//! Buckets (tiles) covering the data window, in `.global` `bucketorder`.
//!
//! The grid is anchored at the data window's top-left corner so that every bucket but
//! those on the right and bottom edges is full size; output drivers rely on this to map
//! one bucket to one file tile.

use super::rect::{PixelRect, clamp_i32};
use super::warning::Warning;

/// Smallest and largest bucket side accepted; outside that range the tile list would
/// be huge or the parallelism nil.
pub const MIN_BUCKET_SIZE: u32 = 4;
pub const MAX_BUCKET_SIZE: u32 = 1024;
pub const DEFAULT_BUCKET_SIZE: u32 = 32;

/// `.global` `bucketorder`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum BucketOrder {
    /// Rows top to bottom, each left to right.
    #[default]
    Horizontal,
    /// Columns left to right, each top to bottom.
    Vertical,
    /// Rows top to bottom, alternately left to right and right to left.
    Zigzag,
    /// Clockwise from the centre bucket (right, down, left, up, with growing arms).
    Spiral,
    /// By distance from the centre of the data window, nearest first.
    Circle,
}

impl BucketOrder {
    pub fn parse(name: &str) -> Option<BucketOrder> {
        Some(match name {
            "horizontal" => BucketOrder::Horizontal,
            "vertical" => BucketOrder::Vertical,
            "zigzag" => BucketOrder::Zigzag,
            "spiral" => BucketOrder::Spiral,
            "circle" => BucketOrder::Circle,
            _ => return None,
        })
    }

    /// `parse` with the NSI default (`horizontal`) for a missing or unknown name.
    pub fn decode(name: Option<&str>) -> (BucketOrder, Option<Warning>) {
        match name {
            None => (BucketOrder::Horizontal, None),
            Some(n) => match BucketOrder::parse(n) {
                Some(o) => (o, None),
                None => (
                    BucketOrder::Horizontal,
                    Some(Warning::new(
                        "bucketorder",
                        format!(
                            "unknown order {n:?} (horizontal, vertical, zigzag, spiral, \
                             circle); using horizontal"
                        ),
                    )),
                ),
            },
        }
    }

    pub fn name(self) -> &'static str {
        match self {
            BucketOrder::Horizontal => "horizontal",
            BucketOrder::Vertical => "vertical",
            BucketOrder::Zigzag => "zigzag",
            BucketOrder::Spiral => "spiral",
            BucketOrder::Circle => "circle",
        }
    }
}

/// The buckets covering `window`, each visited once: those touching `priority` first,
/// then the others, both groups in `order`. `size` is clamped to
/// [`MIN_BUCKET_SIZE`]..=[`MAX_BUCKET_SIZE`].
pub fn buckets(
    window: PixelRect,
    size: u32,
    order: BucketOrder,
    priority: Option<PixelRect>,
) -> Vec<PixelRect> {
    if window.is_empty() {
        return Vec::new();
    }
    let size = size.clamp(MIN_BUCKET_SIZE, MAX_BUCKET_SIZE);
    let nx = window.width().div_ceil(size) as usize;
    let ny = window.height().div_ceil(size) as usize;
    let rect = |(i, j): (usize, usize)| {
        let x0 = window.x0 as i64 + (i as i64) * size as i64;
        let y0 = window.y0 as i64 + (j as i64) * size as i64;
        PixelRect::new(
            clamp_i32(x0),
            clamp_i32(y0),
            clamp_i32((x0 + size as i64).min(window.x1 as i64)),
            clamp_i32((y0 + size as i64).min(window.y1 as i64)),
        )
    };
    let cells = grid_order(nx, ny, order);
    let (mut first, mut rest): (Vec<PixelRect>, Vec<PixelRect>) = (Vec::new(), Vec::new());
    for cell in cells {
        let r = rect(cell);
        match priority {
            Some(p) if r.intersects(&p) => first.push(r),
            _ => rest.push(r),
        }
    }
    first.append(&mut rest);
    first
}

/// Grid cells `(column, row)` of an `nx` × `ny` grid in the given order.
fn grid_order(nx: usize, ny: usize, order: BucketOrder) -> Vec<(usize, usize)> {
    let mut cells = Vec::with_capacity(nx * ny);
    match order {
        BucketOrder::Horizontal => {
            for j in 0..ny {
                cells.extend((0..nx).map(|i| (i, j)));
            }
        }
        BucketOrder::Vertical => {
            for i in 0..nx {
                cells.extend((0..ny).map(|j| (i, j)));
            }
        }
        BucketOrder::Zigzag => {
            for j in 0..ny {
                if j % 2 == 0 {
                    cells.extend((0..nx).map(|i| (i, j)));
                } else {
                    cells.extend((0..nx).rev().map(|i| (i, j)));
                }
            }
        }
        BucketOrder::Spiral => spiral(nx, ny, &mut cells),
        BucketOrder::Circle => {
            for j in 0..ny {
                cells.extend((0..nx).map(|i| (i, j)));
            }
            // Doubled coordinates keep the centre of an even grid on an integer, so the
            // distances are exact and ties fall back to row-major order (stable sort).
            let (cx, cy) = ((nx as i64) - 1, (ny as i64) - 1);
            cells.sort_by_key(|&(i, j)| {
                let dx = 2 * i as i64 - cx;
                let dy = 2 * j as i64 - cy;
                dx * dx + dy * dy
            });
        }
    }
    cells
}

/// Clockwise square spiral from the centre cell; cells off the grid are skipped, and
/// the walk stops once every grid cell has been seen.
fn spiral(nx: usize, ny: usize, cells: &mut Vec<(usize, usize)>) {
    let total = nx * ny;
    let (mut x, mut y) = (((nx - 1) / 2) as i64, ((ny - 1) / 2) as i64);
    let push = |x: i64, y: i64, cells: &mut Vec<(usize, usize)>| {
        if x >= 0 && y >= 0 && (x as usize) < nx && (y as usize) < ny {
            cells.push((x as usize, y as usize));
        }
    };
    push(x, y, cells);
    // Right, down, left, up is clockwise on screen, where y grows downwards.
    const DIRS: [(i64, i64); 4] = [(1, 0), (0, 1), (-1, 0), (0, -1)];
    let mut arm = 1;
    let mut dir = 0;
    while cells.len() < total {
        for _ in 0..2 {
            let (dx, dy) = DIRS[dir];
            for _ in 0..arm {
                x += dx;
                y += dy;
                push(x, y, cells);
            }
            dir = (dir + 1) % 4;
        }
        arm += 1;
    }
}
