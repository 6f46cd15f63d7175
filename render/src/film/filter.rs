//! Pixel filters (`outputlayer.filter`, `filterwidth`).

use super::jinc::{JINC_ZERO, jinc};
use crate::camera::Warning;

/// The default `filterwidth` (spec §E.16).
pub const DEFAULT_FILTER_WIDTH: f64 = 3.0;
/// Widest accepted filter: the tile apron, and so the redundant work, grows with it.
pub const MAX_FILTER_WIDTH: f64 = 16.0;

#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum FilterKind {
    /// One pixel wide whatever `filterwidth` says, as NSI specifies.
    Box,
    Triangle,
    /// exp(−2(x/r)²) lowered by its edge value so it reaches 0 at the radius r.
    Gaussian,
    CatmullRom,
    /// Mitchell–Netravali with B = C = 1/3.
    Mitchell,
    #[default]
    BlackmanHarris,
    /// Lanczos-windowed so the truncation at the radius adds no ringing.
    Sinc,
    /// Radial jinc, windowed by a stretched jinc that ends at the radius.
    Bessel,
    /// Per channel minimum of the samples inside the pixel; not a weighted average.
    ZMin,
    /// Per channel maximum of the samples inside the pixel.
    ZMax,
}

impl FilterKind {
    pub fn parse(name: &str) -> Option<FilterKind> {
        Some(match name {
            "box" => FilterKind::Box,
            "triangle" => FilterKind::Triangle,
            "gaussian" => FilterKind::Gaussian,
            "catmull-rom" => FilterKind::CatmullRom,
            "mitchell" => FilterKind::Mitchell,
            "blackman-harris" => FilterKind::BlackmanHarris,
            "sinc" => FilterKind::Sinc,
            "bessel" => FilterKind::Bessel,
            "zmin" => FilterKind::ZMin,
            "zmax" => FilterKind::ZMax,
            _ => return None,
        })
    }

    pub fn name(self) -> &'static str {
        match self {
            FilterKind::Box => "box",
            FilterKind::Triangle => "triangle",
            FilterKind::Gaussian => "gaussian",
            FilterKind::CatmullRom => "catmull-rom",
            FilterKind::Mitchell => "mitchell",
            FilterKind::BlackmanHarris => "blackman-harris",
            FilterKind::Sinc => "sinc",
            FilterKind::Bessel => "bessel",
            FilterKind::ZMin => "zmin",
            FilterKind::ZMax => "zmax",
        }
    }

    pub const ALL: [FilterKind; 10] = [
        FilterKind::Box,
        FilterKind::Triangle,
        FilterKind::Gaussian,
        FilterKind::CatmullRom,
        FilterKind::Mitchell,
        FilterKind::BlackmanHarris,
        FilterKind::Sinc,
        FilterKind::Bessel,
        FilterKind::ZMin,
        FilterKind::ZMax,
    ];

    /// Box and the extremum filters have a fixed one-pixel footprint.
    fn fixed_width(self) -> bool {
        matches!(self, FilterKind::Box | FilterKind::ZMin | FilterKind::ZMax)
    }
}

/// A filter with its footprint. Offsets are from the pixel centre to the sample, in
/// pixels; the support is |offset| < radius on each axis (Bessel: in distance).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Filter {
    kind: FilterKind,
    width: f64,
}

impl Default for Filter {
    fn default() -> Self {
        Filter::new(FilterKind::BlackmanHarris, DEFAULT_FILTER_WIDTH)
    }
}

impl Filter {
    /// `width` is the diameter in pixels; it is ignored (1) for box, zmin and zmax, and
    /// clamped to `1..=MAX_FILTER_WIDTH` otherwise (non-finite: the default).
    pub fn new(kind: FilterKind, width: f64) -> Filter {
        let width = if kind.fixed_width() {
            1.0
        } else if width.is_finite() {
            width.clamp(1.0, MAX_FILTER_WIDTH)
        } else {
            DEFAULT_FILTER_WIDTH
        };
        Filter { kind, width }
    }

    /// From NSI values, with the defaults blackman-harris and 3.
    pub fn decode(name: Option<&str>, width: Option<f64>) -> (Filter, Vec<Warning>) {
        let mut warnings = Vec::new();
        let kind = match name {
            None => FilterKind::default(),
            Some(n) => FilterKind::parse(n).unwrap_or_else(|| {
                warnings.push(Warning::new(
                    "filter",
                    format!("unknown filter {n:?}; using blackman-harris"),
                ));
                FilterKind::default()
            }),
        };
        let width = match width {
            None => DEFAULT_FILTER_WIDTH,
            Some(w) if kind.fixed_width() => w,
            Some(w) if w.is_finite() && (1.0..=MAX_FILTER_WIDTH).contains(&w) => w,
            Some(w) => {
                let used = Filter::new(kind, w).width;
                warnings.push(Warning::new(
                    "filterwidth",
                    format!("{w} is outside 1..{MAX_FILTER_WIDTH} pixels; using {used}"),
                ));
                used
            }
        };
        (Filter::new(kind, width), warnings)
    }

    pub fn kind(&self) -> FilterKind {
        self.kind
    }

    pub fn width(&self) -> f64 {
        self.width
    }

    pub fn radius(&self) -> f64 {
        self.width * 0.5
    }

    /// Box, zmin and zmax: a sample counts, at weight 1, in the one pixel it lies in.
    pub fn is_one_pixel(&self) -> bool {
        self.kind.fixed_width()
    }

    /// Extremum filters keep a per-pixel min or max instead of a weighted sum.
    pub fn is_extremum(&self) -> bool {
        matches!(self.kind, FilterKind::ZMin | FilterKind::ZMax)
    }

    /// Neighbouring pixels whose samples can reach a pixel, per side: a sample in pixel
    /// Q is at least |Q − P| − ½ from P's centre, so it matters when that is < radius.
    pub fn apron(&self) -> u32 {
        (self.radius() - 0.5).ceil().max(0.0) as u32
    }

    pub fn is_separable(&self) -> bool {
        self.kind != FilterKind::Bessel
    }

    /// The 1-D profile of a separable filter; for Bessel, the radial profile.
    pub fn weight_1d(&self, d: f64) -> f64 {
        let r = self.radius();
        match self.kind {
            FilterKind::Box | FilterKind::ZMin | FilterKind::ZMax => {
                // Half-open so a sample on a pixel edge lands in exactly one pixel.
                if (-0.5..0.5).contains(&d) { 1.0 } else { 0.0 }
            }
            _ if d.abs() >= r => 0.0,
            FilterKind::Triangle => 1.0 - d.abs() / r,
            FilterKind::Gaussian => {
                let x = d / r;
                (-2.0 * x * x).exp() - (-2.0f64).exp()
            }
            FilterKind::CatmullRom => mitchell_netravali(2.0 * d.abs() / r, 0.0, 0.5),
            FilterKind::Mitchell => mitchell_netravali(2.0 * d.abs() / r, 1.0 / 3.0, 1.0 / 3.0),
            FilterKind::BlackmanHarris => {
                // cos 2t and cos 3t from cos t (Chebyshev): one cosine per weight, not
                // three — a third of a splat's cost with this default filter.
                let c = (std::f64::consts::TAU * (d + r) / (2.0 * r)).cos();
                let c2 = 2.0 * c * c - 1.0;
                let c3 = (4.0 * c * c - 3.0) * c;
                0.35875 - 0.48829 * c + 0.14128 * c2 - 0.01168 * c3
            }
            FilterKind::Sinc => sinc(d) * sinc(d / r),
            FilterKind::Bessel => jinc(d) * jinc(d * JINC_ZERO / r),
        }
    }

    /// The weight of a sample at offset (dx, dy) from the pixel centre.
    pub fn weight(&self, dx: f64, dy: f64) -> f64 {
        if self.is_separable() {
            self.weight_1d(dx) * self.weight_1d(dy)
        } else {
            let rho = (dx * dx + dy * dy).sqrt();
            if rho >= self.radius() {
                0.0
            } else {
                self.weight_1d(rho)
            }
        }
    }
}

fn sinc(x: f64) -> f64 {
    let px = std::f64::consts::PI * x;
    if px.abs() < 1e-6 { 1.0 } else { px.sin() / px }
}

/// The cubic family of Mitchell and Netravali on t = |x| in 0..2.
fn mitchell_netravali(t: f64, b: f64, c: f64) -> f64 {
    let v = if t < 1.0 {
        (12.0 - 9.0 * b - 6.0 * c) * t * t * t
            + (-18.0 + 12.0 * b + 6.0 * c) * t * t
            + (6.0 - 2.0 * b)
    } else if t < 2.0 {
        (-b - 6.0 * c) * t * t * t
            + (6.0 * b + 30.0 * c) * t * t
            + (-12.0 * b - 48.0 * c) * t
            + (8.0 * b + 24.0 * c)
    } else {
        0.0
    };
    v / 6.0
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn profiles_peak_at_centre_and_vanish_at_radius() {
        for kind in FilterKind::ALL {
            let f = Filter::new(kind, 3.0);
            assert!(f.weight(0.0, 0.0) > 0.0, "{kind:?}");
            let r = f.radius();
            assert_eq!(f.weight_1d(r), 0.0, "{kind:?}");
            assert_eq!(f.weight(r + 0.01, 0.0), 0.0, "{kind:?}");
            // Continuous filters fall to (almost) zero approaching the edge.
            if !f.kind.fixed_width() {
                assert!(
                    f.weight_1d(r * 0.999).abs() < 0.02,
                    "{kind:?} {}",
                    f.weight_1d(r * 0.999)
                );
            }
        }
    }

    #[test]
    fn widths_and_aprons() {
        assert_eq!(Filter::new(FilterKind::Box, 5.0).width(), 1.0);
        assert_eq!(Filter::new(FilterKind::Box, 5.0).apron(), 0);
        assert_eq!(Filter::default().apron(), 1);
        assert_eq!(Filter::new(FilterKind::Gaussian, 4.0).apron(), 2);
        assert_eq!(Filter::new(FilterKind::Gaussian, 2.0).apron(), 1);
        assert_eq!(Filter::new(FilterKind::Gaussian, 1.0).apron(), 0);
        assert_eq!(Filter::new(FilterKind::Sinc, 1e9).width(), MAX_FILTER_WIDTH);
        assert_eq!(
            Filter::new(FilterKind::Sinc, f64::NAN).width(),
            DEFAULT_FILTER_WIDTH
        );
        assert_eq!(Filter::new(FilterKind::Triangle, -2.0).width(), 1.0);
    }

    #[test]
    fn decode_defaults_and_warnings() {
        let (f, w) = Filter::decode(None, None);
        assert_eq!(
            (f.kind(), f.width(), w.len()),
            (FilterKind::BlackmanHarris, 3.0, 0)
        );
        let (f, w) = Filter::decode(Some("lanczos"), Some(2.0));
        assert_eq!(
            (f.kind(), f.width(), w.len()),
            (FilterKind::BlackmanHarris, 2.0, 1)
        );
        let (f, w) = Filter::decode(Some("box"), Some(4.0));
        assert_eq!((f.kind(), f.width(), w.len()), (FilterKind::Box, 1.0, 0));
        let (f, w) = Filter::decode(Some("mitchell"), Some(0.0));
        assert_eq!(
            (f.kind(), f.width(), w[0].attribute),
            (FilterKind::Mitchell, 1.0, "filterwidth")
        );
        for kind in FilterKind::ALL {
            assert_eq!(FilterKind::parse(kind.name()), Some(kind));
        }
    }

    #[test]
    fn catmull_rom_interpolates() {
        let f = Filter::new(FilterKind::CatmullRom, 4.0);
        assert!((f.weight_1d(0.0) - 1.0).abs() < 1e-12);
        assert!(f.weight_1d(1.0).abs() < 1e-12);
        assert!(f.weight_1d(1.5) < 0.0);
    }

    #[test]
    fn blackman_harris_is_the_four_term_window() {
        // The textbook form, three cosines, against the one-cosine evaluation.
        for width in [1.5, 3.0, 6.0] {
            let f = Filter::new(FilterKind::BlackmanHarris, width);
            let r = f.radius();
            for k in 0..=1000 {
                let d = -r + 2.0 * r * k as f64 / 1000.0;
                let t = std::f64::consts::TAU * (d + r) / (2.0 * r);
                let want = if d.abs() >= r {
                    0.0
                } else {
                    0.35875 - 0.48829 * t.cos() + 0.14128 * (2.0 * t).cos()
                        - 0.01168 * (3.0 * t).cos()
                };
                assert!((f.weight_1d(d) - want).abs() < 1e-15, "{width} {d}");
            }
            // Peak 1 at the centre.
            assert!((f.weight_1d(0.0) - 1.0).abs() < 1e-15);
        }
    }
}
