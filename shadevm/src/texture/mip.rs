//! The MIP pyramid: each level half the previous (rounded down, at least 1), down to 1x1.

use std::sync::Arc;

use super::image::ImageLevel;

/// Dimensions of every level of a `width x height` image, level 0 first.
pub(crate) fn level_sizes(width: usize, height: usize) -> Vec<(usize, usize)> {
    let (mut w, mut h) = (width.max(1), height.max(1));
    let mut sizes = vec![(w, h)];
    while w > 1 || h > 1 {
        // Round down as OIIO's maketx does, so a 5-texel row becomes 2, not 3.
        w = (w / 2).max(1);
        h = (h / 2).max(1);
        sizes.push((w, h));
    }
    sizes
}

/// Level 0 and all smaller levels.
pub(crate) fn build(level0: ImageLevel) -> Vec<Arc<ImageLevel>> {
    let sizes = level_sizes(level0.width(), level0.height());
    let mut levels = Vec::with_capacity(sizes.len());
    levels.push(Arc::new(level0));
    for &(w, h) in &sizes[1..] {
        let next = downsample(levels.last().expect("level 0 pushed"), w, h);
        levels.push(Arc::new(next));
    }
    levels
}

/// Box filter to `w x h`. For even sizes this is the plain 2x2 average; for odd sizes each
/// output texel covers `old/new` (between 2 and 3) input texels with fractional weights at
/// its ends, so every input texel contributes its exact area and the mean of the image is
/// preserved at every level (a checkerboard stays exactly grey, the 1x1 level is the
/// average colour). Separable: rows first, then columns.
fn downsample(src: &ImageLevel, w: usize, h: usize) -> ImageLevel {
    let c = src.channels();
    let (sw, sh) = (src.width(), src.height());
    let xw = weights_1d(sw, w);
    let yw = weights_1d(sh, h);

    // Horizontal pass: sh rows of w pixels.
    let mut tmp = vec![0.0f32; sh * w * c];
    for y in 0..sh {
        for (x, taps) in xw.iter().enumerate() {
            let dst = &mut tmp[(y * w + x) * c..(y * w + x + 1) * c];
            for &(sx, wt) in taps {
                for (d, s) in dst.iter_mut().zip(src.texel(sx, y)) {
                    *d += wt * s;
                }
            }
        }
    }
    // Vertical pass.
    let mut out = vec![0.0f32; h * w * c];
    for (y, taps) in yw.iter().enumerate() {
        for &(sy, wt) in taps {
            let row = &tmp[sy * w * c..(sy + 1) * w * c];
            for (d, s) in out[y * w * c..(y + 1) * w * c].iter_mut().zip(row) {
                *d += wt * s;
            }
        }
    }
    ImageLevel::new(w, h, c, out).expect("sizes are consistent by construction")
}

/// For each of `n` output texels over `m` input texels, the (input index, weight) pairs of
/// the interval `[i * m / n, (i + 1) * m / n)`, weights summing to 1.
fn weights_1d(m: usize, n: usize) -> Vec<Vec<(usize, f32)>> {
    let r = m as f64 / n as f64;
    (0..n)
        .map(|i| {
            let (a, b) = (i as f64 * r, (i + 1) as f64 * r);
            let first = a.floor() as usize;
            let last = (b.ceil() as usize).min(m);
            (first..last)
                .filter_map(|j| {
                    let overlap = b.min(j as f64 + 1.0) - a.max(j as f64);
                    (overlap > 0.0).then_some((j, (overlap / r) as f32))
                })
                .collect()
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sizes_round_down_to_one() {
        assert_eq!(level_sizes(5, 3), vec![(5, 3), (2, 1), (1, 1)]);
        assert_eq!(level_sizes(1, 1), vec![(1, 1)]);
        assert_eq!(level_sizes(4, 1), vec![(4, 1), (2, 1), (1, 1)]);
    }

    #[test]
    fn odd_sizes_preserve_the_mean() {
        let data: Vec<f32> = (0..15).map(|i| i as f32).collect();
        let levels = build(ImageLevel::new(5, 3, 1, data).unwrap());
        let last = levels.last().unwrap();
        assert_eq!((last.width(), last.height()), (1, 1));
        assert!((last.data()[0] - 7.0).abs() < 1e-5);
        let l1 = &levels[1];
        let mean: f32 = l1.data().iter().sum::<f32>() / l1.data().len() as f32;
        assert!((mean - 7.0).abs() < 1e-5);
    }
}
