//! Progressive refinement: how a frame's samples split into passes, and how coarse the
//! first look at a slow frame must be to arrive in about 1/30 s.

/// `(first sample, count)` of each pass: one sample, then doubling (1, 1, 2, 4, …) up to
/// `samples` in all, so that each pass about doubles the image's quality. Without
/// `progressive` one pass takes every sample.
pub fn sample_passes(samples: u32, progressive: bool) -> Vec<(u32, u32)> {
    if !progressive || samples <= 1 {
        return vec![(0, samples.max(1))];
    }
    let mut passes = Vec::new();
    let (mut start, mut count) = (0u32, 1u32);
    while start < samples {
        let n = count.min(samples - start);
        passes.push((start, n));
        start += n;
        if passes.len() > 1 {
            count = count.saturating_mul(2);
        }
    }
    passes
}

/// Seconds one preview update should take (Cycles' viewport aims at the same).
pub const UPDATE_SECONDS: f64 = 1.0 / 30.0;

/// The resolution divider of the preview pass: one sample per `d × d` block of pixels, so
/// that `pixels / d²` samples at `seconds_per_sample` take about [`UPDATE_SECONDS`]
/// (Cycles: `ceil(sqrt(samples × t / t_target))`). 1 means no preview is needed. The long
/// side of the preview keeps at least 64 blocks so it still shows the picture.
pub fn preview_divider(width: u32, height: u32, seconds_per_sample: f64) -> u32 {
    let pixels = f64::from(width) * f64::from(height);
    if !(seconds_per_sample.is_finite() && seconds_per_sample > 0.0) || pixels == 0.0 {
        return 1;
    }
    let d = (pixels * seconds_per_sample / UPDATE_SECONDS).sqrt().ceil();
    let cap = (f64::from(width.max(height)) / 64.0).floor().max(1.0);
    d.clamp(1.0, cap) as u32
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn passes_cover_every_sample_once_and_double() {
        assert_eq!(
            sample_passes(16, true),
            [(0, 1), (1, 1), (2, 2), (4, 4), (8, 8)]
        );
        assert_eq!(sample_passes(5, true), [(0, 1), (1, 1), (2, 2), (4, 1)]);
        assert_eq!(sample_passes(1, true), [(0, 1)]);
        assert_eq!(sample_passes(16, false), [(0, 16)]);
        for n in 1..300 {
            let p = sample_passes(n, true);
            assert_eq!(p.iter().map(|x| x.1).sum::<u32>(), n);
            assert!(p.windows(2).all(|w| w[0].0 + w[0].1 == w[1].0));
        }
    }

    #[test]
    fn divider_aims_at_a_thirtieth_of_a_second() {
        // 1920 × 1080 at 1 µs a sample: 2.07 s for a full pass, 62 × too slow: d = 8.
        assert_eq!(preview_divider(1920, 1080, 1e-6), 8);
        // Fast enough already.
        assert_eq!(preview_divider(256, 256, 1e-8), 1);
        // Never coarser than 64 blocks on the long side.
        assert_eq!(preview_divider(640, 480, 1.0), 10);
        assert_eq!(preview_divider(640, 480, f64::NAN), 1);
        assert_eq!(preview_divider(0, 480, 1e-6), 1);
    }
}
