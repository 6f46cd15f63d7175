//! Half-open pixel rectangles in image coordinates.
//!
//! Image coordinates put pixel (0, 0) at the top-left of the display window (the full
//! `resolution`), x to the right, y down. Overscan makes coordinates negative or larger
//! than the resolution, so the corners are signed.

/// Pixels `x0..x1` × `y0..y1` (upper bounds excluded).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub struct PixelRect {
    pub x0: i32,
    pub y0: i32,
    pub x1: i32,
    pub y1: i32,
}

impl PixelRect {
    pub const fn new(x0: i32, y0: i32, x1: i32, y1: i32) -> Self {
        Self { x0, y0, x1, y1 }
    }

    /// The rectangle `0..width` × `0..height`.
    pub fn from_size(width: u32, height: u32) -> Self {
        Self::new(0, 0, clamp_i32(width as i64), clamp_i32(height as i64))
    }

    pub fn width(&self) -> u32 {
        (self.x1 as i64 - self.x0 as i64).max(0) as u32
    }

    pub fn height(&self) -> u32 {
        (self.y1 as i64 - self.y0 as i64).max(0) as u32
    }

    /// Pixel count; `u64` because two `u32` sides can overflow `u32`.
    pub fn area(&self) -> u64 {
        self.width() as u64 * self.height() as u64
    }

    pub fn is_empty(&self) -> bool {
        self.x1 <= self.x0 || self.y1 <= self.y0
    }

    pub fn contains(&self, x: i32, y: i32) -> bool {
        x >= self.x0 && x < self.x1 && y >= self.y0 && y < self.y1
    }

    /// Whether `other` lies entirely inside `self` (an empty `other` always does).
    pub fn contains_rect(&self, other: &PixelRect) -> bool {
        other.is_empty()
            || (other.x0 >= self.x0
                && other.y0 >= self.y0
                && other.x1 <= self.x1
                && other.y1 <= self.y1)
    }

    /// The common part; empty rectangles come back normalised to zero size so that
    /// `is_empty` and `area` agree.
    pub fn intersect(&self, other: &PixelRect) -> PixelRect {
        let r = PixelRect::new(
            self.x0.max(other.x0),
            self.y0.max(other.y0),
            self.x1.min(other.x1),
            self.y1.min(other.y1),
        );
        if r.is_empty() {
            PixelRect::new(r.x0, r.y0, r.x0, r.y0)
        } else {
            r
        }
    }

    pub fn intersects(&self, other: &PixelRect) -> bool {
        !self.intersect(other).is_empty()
    }

    /// Grown by `n` pixels on every side, saturating at the `i32` range.
    pub fn expand(&self, n: u32) -> PixelRect {
        let n = n as i64;
        PixelRect::new(
            clamp_i32(self.x0 as i64 - n),
            clamp_i32(self.y0 as i64 - n),
            clamp_i32(self.x1 as i64 + n),
            clamp_i32(self.y1 as i64 + n),
        )
    }

    /// Row-major offset of pixel (x, y) inside the rectangle, if it is inside.
    pub fn index_of(&self, x: i32, y: i32) -> Option<usize> {
        if !self.contains(x, y) {
            return None;
        }
        let dx = (x as i64 - self.x0 as i64) as usize;
        let dy = (y as i64 - self.y0 as i64) as usize;
        Some(dy * self.width() as usize + dx)
    }

    /// Pixels in row-major order.
    pub fn pixels(&self) -> impl Iterator<Item = (i32, i32)> + use<> {
        let r = *self;
        (r.y0..r.y1.max(r.y0)).flat_map(move |y| (r.x0..r.x1.max(r.x0)).map(move |x| (x, y)))
    }
}

pub(crate) fn clamp_i32(v: i64) -> i32 {
    v.clamp(i32::MIN as i64, i32::MAX as i64) as i32
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn intersect_and_expand() {
        let a = PixelRect::new(0, 0, 10, 8);
        let b = PixelRect::new(5, -3, 20, 4);
        assert_eq!(a.intersect(&b), PixelRect::new(5, 0, 10, 4));
        assert!(a.intersect(&PixelRect::new(20, 20, 30, 30)).is_empty());
        assert_eq!(a.intersect(&PixelRect::new(20, 20, 30, 30)).area(), 0);
        assert_eq!(a.expand(2), PixelRect::new(-2, -2, 12, 10));
        assert_eq!(
            PixelRect::new(i32::MIN, 0, i32::MAX, 1).expand(5).width(),
            u32::MAX
        );
        assert_eq!(a.index_of(3, 2), Some(23));
        assert_eq!(a.index_of(10, 2), None);
        assert_eq!(a.pixels().count(), 80);
        assert_eq!(PixelRect::new(3, 3, 1, 1).pixels().count(), 0);
    }
}
