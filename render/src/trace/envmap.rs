//! Importance sampling of environments: the environment's shader is evaluated once per
//! frame on a lat-long grid of directions (in the cone's own frame, so any shader — an HDR
//! texture lookup, a procedural sky — gets a map), and directions are drawn from the
//! piecewise-constant distribution of luminance × solid angle. A floor of 1% of the mean
//! keeps every direction reachable, so the estimate stays unbiased where the grid misses
//! detail.

use glam::Vec3;

/// Cells of the map: 2:1, enough for the sun of a typical HDR sky to stand out.
const WIDTH: usize = 128;
const HEIGHT: usize = 64;

pub struct EnvMap {
    /// The cone's frame: `t`, `b`, `axis`.
    frame: [Vec3; 3],
    /// Cumulative row probabilities (HEIGHT + 1), and per row the cumulative column
    /// probabilities (WIDTH + 1 each).
    rows: Vec<f32>,
    cols: Vec<f32>,
    /// Probability of each cell, row-major.
    cell: Vec<f32>,
    cos_max: f32,
}

fn pick(cdf: &[f32], u: f32) -> (usize, f32) {
    let n = cdf.len() - 1;
    let i = cdf
        .partition_point(|&c| c <= u)
        .saturating_sub(1)
        .min(n - 1);
    let (lo, hi) = (cdf[i], cdf[i + 1]);
    let r = if hi > lo {
        ((u - lo) / (hi - lo)).clamp(0.0, 1.0)
    } else {
        0.5
    };
    (i, r)
}

impl EnvMap {
    /// Tabulates `radiance(direction)` over the cone of `cos_max` around `axis`.
    pub fn build(frame: [Vec3; 3], cos_max: f32, mut radiance: impl FnMut(Vec3) -> f32) -> EnvMap {
        let mut weights = vec![0.0f64; WIDTH * HEIGHT];
        for y in 0..HEIGHT {
            let (c0, c1) = Self::row_cos(y, cos_max);
            let area = (c0 - c1) as f64 * std::f64::consts::TAU / WIDTH as f64;
            for x in 0..WIDTH {
                let d = Self::direction(&frame, x as f32 + 0.5, 0.5 * (c0 + c1), WIDTH);
                let l = radiance(d);
                weights[y * WIDTH + x] = if l.is_finite() {
                    l.max(0.0) as f64 * area
                } else {
                    0.0
                };
            }
        }
        let total_area: f64 = (1.0 - cos_max as f64) * std::f64::consts::TAU;
        let mean = weights.iter().sum::<f64>() / total_area.max(1e-30);
        for y in 0..HEIGHT {
            let (c0, c1) = Self::row_cos(y, cos_max);
            let area = (c0 - c1) as f64 * std::f64::consts::TAU / WIDTH as f64;
            for x in 0..WIDTH {
                weights[y * WIDTH + x] += 0.01 * mean.max(1e-12) * area;
            }
        }
        let total: f64 = weights.iter().sum();
        let cell: Vec<f32> = weights.iter().map(|w| (w / total) as f32).collect();
        let mut rows = vec![0.0f32; HEIGHT + 1];
        let mut cols = vec![0.0f32; HEIGHT * (WIDTH + 1)];
        let mut acc = 0.0f64;
        for y in 0..HEIGHT {
            let row: f64 = weights[y * WIDTH..(y + 1) * WIDTH].iter().sum();
            let mut c = 0.0f64;
            for x in 0..WIDTH {
                c += weights[y * WIDTH + x];
                cols[y * (WIDTH + 1) + x + 1] = (c / row.max(1e-300)) as f32;
            }
            cols[y * (WIDTH + 1) + WIDTH] = 1.0;
            acc += row;
            rows[y + 1] = (acc / total) as f32;
        }
        rows[HEIGHT] = 1.0;
        EnvMap {
            frame,
            rows,
            cols,
            cell,
            cos_max,
        }
    }

    /// cos θ at the top and bottom of row `y` (rows are equal steps of cos θ: equal areas).
    fn row_cos(y: usize, cos_max: f32) -> (f32, f32) {
        let step = (1.0 - cos_max) / HEIGHT as f32;
        (1.0 - step * y as f32, 1.0 - step * (y + 1) as f32)
    }

    fn direction(frame: &[Vec3; 3], x: f32, cos: f32, width: usize) -> Vec3 {
        let phi = std::f32::consts::TAU * x / width as f32;
        let sin = (1.0 - cos * cos).max(0.0).sqrt();
        (frame[0] * (sin * phi.cos()) + frame[1] * (sin * phi.sin()) + frame[2] * cos)
            .normalize_or_zero()
    }

    /// A direction and its pdf in solid angle.
    pub fn sample(&self, u: [f32; 2]) -> (Vec3, f32) {
        let (y, ry) = pick(&self.rows, u[0]);
        let (x, rx) = pick(&self.cols[y * (WIDTH + 1)..(y + 1) * (WIDTH + 1)], u[1]);
        let (c0, c1) = Self::row_cos(y, self.cos_max);
        let cos = c0 + (c1 - c0) * ry;
        let d = Self::direction(&self.frame, x as f32 + rx, cos, WIDTH);
        (d, self.pdf_cell(x, y))
    }

    fn pdf_cell(&self, x: usize, y: usize) -> f32 {
        let (c0, c1) = Self::row_cos(y, self.cos_max);
        let area = (c0 - c1) * std::f32::consts::TAU / WIDTH as f32;
        self.cell[y * WIDTH + x] / area
    }

    /// The pdf with which [`sample`](Self::sample) returns direction `d` (0 outside).
    pub fn pdf(&self, d: Vec3) -> f32 {
        let cos = d.dot(self.frame[2]);
        if cos < self.cos_max {
            return 0.0;
        }
        let step = (1.0 - self.cos_max) / HEIGHT as f32;
        let y = (((1.0 - cos) / step) as usize).min(HEIGHT - 1);
        let phi = d.dot(self.frame[1]).atan2(d.dot(self.frame[0]));
        let phi = if phi < 0.0 {
            phi + std::f32::consts::TAU
        } else {
            phi
        };
        let x = ((phi / std::f32::consts::TAU * WIDTH as f32) as usize).min(WIDTH - 1);
        self.pdf_cell(x, y)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn frame() -> [Vec3; 3] {
        [Vec3::X, Vec3::Y, Vec3::Z]
    }

    #[test]
    fn the_pdf_integrates_to_one_and_matches_sampling() {
        // A sky with a bright spot: the sampled pdf must be what `pdf` says, and the pdf
        // must integrate to 1 over the sphere.
        let spot = Vec3::new(0.3, 0.4, 0.866).normalize();
        let m = EnvMap::build(frame(), -1.0, |d| {
            1.0 + 500.0 * d.dot(spot).max(0.0).powi(64)
        });
        let mut seed = 1u32;
        let mut rnd = || {
            seed ^= seed << 13;
            seed ^= seed >> 17;
            seed ^= seed << 5;
            (seed >> 8) as f32 / 16_777_216.0
        };
        // The integral over an equal-area grid four times finer than the map's cells.
        let (nu, nv) = (WIDTH * 4, HEIGHT * 4);
        let mut integral = 0.0f64;
        for j in 0..nv {
            let z = 1.0 - 2.0 * (j as f32 + 0.5) / nv as f32;
            for i in 0..nu {
                let phi = std::f32::consts::TAU * (i as f32 + 0.5) / nu as f32;
                let s = (1.0 - z * z).sqrt();
                let d = Vec3::new(s * phi.cos(), s * phi.sin(), z);
                integral += f64::from(m.pdf(d));
            }
        }
        integral *= 4.0 * std::f64::consts::PI / (nu * nv) as f64;
        assert!((integral - 1.0).abs() < 1e-3, "{integral}");
        let mut near = 0;
        for _ in 0..10_000 {
            let (d, pdf) = m.sample([rnd(), rnd()]);
            assert!((d.length() - 1.0).abs() < 1e-4);
            assert!(
                (pdf - m.pdf(d)).abs() <= 1e-3 * pdf,
                "{pdf} vs {}",
                m.pdf(d)
            );
            if d.dot(spot) > 0.95 {
                near += 1;
            }
        }
        // The spot holds most of the energy: most samples land near it.
        assert!(near > 5_000, "{near}");
    }

    #[test]
    fn a_cone_map_stays_inside_its_cone() {
        let m = EnvMap::build(frame(), 0.5, |_| 1.0);
        for i in 0..1000 {
            let u = [
                (i as f32 + 0.5) / 1000.0,
                ((i * 7919) % 1000) as f32 / 1000.0,
            ];
            let (d, pdf) = m.sample(u);
            assert!(d.z >= 0.5 - 1e-5);
            // Uniform radiance: the pdf is 1 / solid angle everywhere.
            let want = 1.0 / (std::f32::consts::TAU * 0.5);
            assert!((pdf - want).abs() < 1e-3 * want, "{pdf} vs {want}");
        }
        assert_eq!(m.pdf(Vec3::new(1.0, 0.0, 0.0)), 0.0);
    }
}
