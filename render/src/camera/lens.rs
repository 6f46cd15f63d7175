//! Depth of field: a perspective camera's thin lens (spec §E.20 `depthoffield.*`).
//!
//! The model: a camera ray of the pinhole camera through screen point `s` meets the
//! focal plane (depth `focaldistance`) at `F`; with depth of field the ray instead
//! starts at a point `L` of the aperture, in the plane z = 0 of camera space, and goes
//! through `F`. Points at the focal distance therefore stay where the pinhole camera
//! puts them; a point at depth `z` spreads into the aperture's shape, whose radius in
//! screen units (the perspective `fov` unit) is
//!
//! `R · |1/focaldistance − 1/z| / tan(fov/2)`
//!
//! — the thin-lens circle of confusion of a lens of focal length `focallength` and
//! aperture radius `R` whose film is scaled to the `fov` (the film distance cancels).
//! `R = focallength / (2 · fstop)`: the f-number is the focal length over the
//! aperture's diameter, both in scene units as the manual defines them.
//!
//! Lens positions come from [`lens_sample`]: a second low-discrepancy sequence beside
//! the pixel positions, a function of (pixel, sample index, seed) only like them, so
//! images stay the same for any thread count or bucket order.

use glam::DVec2;

use super::warning::Warning;

/// The fewest sides a polygonal aperture has (spec: "the minimum number of sides is 3")
/// and its default.
pub const MIN_APERTURE_SIDES: u32 = 3;
pub const DEFAULT_APERTURE_SIDES: u32 = 5;
/// More sides than this are a circle for every purpose.
pub const MAX_APERTURE_SIDES: u32 = 1024;

/// The `depthoffield.*` attributes of a perspective camera, before validation.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct DepthOfFieldParams {
    pub enable: Option<i32>,
    pub fstop: Option<f64>,
    pub focallength: Option<f64>,
    pub focaldistance: Option<f64>,
    pub aperture_enable: Option<i32>,
    pub aperture_sides: Option<i32>,
    /// Degrees ([S] float, [B] double: both are read).
    pub aperture_angle: Option<f64>,
    /// [B]: the horizontal focal length over the vertical one (`focallength`), for
    /// anamorphic lenses; default 1.
    pub focallengthratio: Option<f64>,
}

/// The aperture's shape.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Aperture {
    Circle,
    /// A regular polygon inscribed in the aperture's circle, its first corner straight
    /// up (+Y) turned counter-clockwise by `angle_degrees` in the image plane.
    Polygon {
        sides: u32,
        angle_degrees: f64,
    },
}

/// A validated thin lens.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DepthOfField {
    /// Camera-space depth of the plane in focus (> 0).
    pub focal_distance: f64,
    /// Aperture radius in scene units (> 0): `focallength / (2 · fstop)`, vertically.
    pub radius: f64,
    /// The aperture's width over its height (> 0): `focallengthratio`. An anamorphic lens's
    /// horizontal focal length is this many times its vertical one, and at one f-number so
    /// is its aperture, so the blur is an ellipse this many times wider than tall.
    pub squeeze: f64,
    pub aperture: Aperture,
}

impl DepthOfField {
    /// `None` when depth of field is off, or cannot be on (then with warnings).
    pub fn decode(p: &DepthOfFieldParams) -> (Option<DepthOfField>, Vec<Warning>) {
        let mut warnings = Vec::new();
        if p.enable.unwrap_or(0) == 0 {
            return (None, warnings);
        }
        let positive = |name: &'static str, v: Option<f64>, warnings: &mut Vec<Warning>| match v {
            Some(x) if x.is_finite() && x > 0.0 => Some(x),
            Some(x) => {
                warnings.push(Warning::new(
                    name,
                    format!("{x} is not a positive number; depth of field is off"),
                ));
                None
            }
            None => {
                warnings.push(Warning::new(
                    name,
                    "missing while depthoffield.enable is on; depth of field is off",
                ));
                None
            }
        };
        let fstop = positive("depthoffield.fstop", p.fstop, &mut warnings);
        let focallength = positive("depthoffield.focallength", p.focallength, &mut warnings);
        let focal_distance = positive("depthoffield.focaldistance", p.focaldistance, &mut warnings);
        let (Some(fstop), Some(focallength), Some(focal_distance)) =
            (fstop, focallength, focal_distance)
        else {
            return (None, warnings);
        };
        let radius = focallength / (2.0 * fstop);
        if !(radius.is_finite() && radius > 0.0) {
            warnings.push(Warning::new(
                "depthoffield.fstop",
                format!(
                    "focallength {focallength} / (2 · fstop {fstop}) is no usable aperture; \
                     depth of field is off"
                ),
            ));
            return (None, warnings);
        }
        let squeeze = match p.focallengthratio {
            None => 1.0,
            Some(r) if r.is_finite() && r > 0.0 => r,
            Some(r) => {
                warnings.push(Warning::new(
                    "depthoffield.focallengthratio",
                    format!("{r} is not a positive number; using 1"),
                ));
                1.0
            }
        };
        let aperture = if p.aperture_enable.unwrap_or(0) != 0 {
            let sides = match p.aperture_sides {
                None => DEFAULT_APERTURE_SIDES,
                Some(n) if n >= MIN_APERTURE_SIDES as i32 => (n as u32).min(MAX_APERTURE_SIDES),
                Some(n) => {
                    warnings.push(Warning::new(
                        "depthoffield.aperture.sides",
                        format!("{n} is below the minimum of {MIN_APERTURE_SIDES}; using 3"),
                    ));
                    MIN_APERTURE_SIDES
                }
            };
            let angle_degrees = match p.aperture_angle {
                None => 0.0,
                Some(a) if a.is_finite() => a,
                Some(a) => {
                    warnings.push(Warning::new(
                        "depthoffield.aperture.angle",
                        format!("{a} is not finite; using 0"),
                    ));
                    0.0
                }
            };
            Aperture::Polygon {
                sides,
                angle_degrees,
            }
        } else {
            Aperture::Circle
        };
        (
            Some(DepthOfField {
                focal_distance,
                radius,
                squeeze,
                aperture,
            }),
            warnings,
        )
    }

    /// The camera-space lens position (x, y; z = 0) of a lens sample `u` in `[0, 1)²`,
    /// uniform over the aperture's area.
    pub fn lens_point(&self, u: DVec2) -> DVec2 {
        self.radius * DVec2::new(self.squeeze, 1.0) * self.aperture.unit_point(u)
    }
}

impl Aperture {
    /// `u` in `[0, 1)²` → a point of the unit-radius aperture, area-uniform and keeping
    /// `u`'s stratification (concentric map for the circle, one triangle per side with
    /// a radial square root for polygons).
    pub fn unit_point(&self, u: DVec2) -> DVec2 {
        match *self {
            Aperture::Circle => concentric_disk(u),
            Aperture::Polygon {
                sides,
                angle_degrees,
            } => {
                let n = f64::from(sides);
                let t = u.x * n;
                let k = (t.floor()).clamp(0.0, n - 1.0);
                let along = t - k;
                let r = u.y.sqrt();
                let a0 = std::f64::consts::FRAC_PI_2 + angle_degrees.to_radians();
                let step = std::f64::consts::TAU / n;
                let corner = |i: f64| {
                    let (s, c) = (a0 + step * i).sin_cos();
                    DVec2::new(c, s)
                };
                r * ((1.0 - along) * corner(k) + along * corner(k + 1.0))
            }
        }
    }
}

/// Shirley and Chiu's concentric square-to-disk map.
fn concentric_disk(u: DVec2) -> DVec2 {
    let a = 2.0 * u - DVec2::ONE;
    if a.x == 0.0 && a.y == 0.0 {
        return DVec2::ZERO;
    }
    let (r, phi) = if a.x.abs() > a.y.abs() {
        (a.x, std::f64::consts::FRAC_PI_4 * (a.y / a.x))
    } else {
        (
            a.y,
            std::f64::consts::FRAC_PI_2 - std::f64::consts::FRAC_PI_4 * (a.x / a.y),
        )
    };
    let (s, c) = phi.sin_cos();
    DVec2::new(r * c, r * s)
}

fn mix(mut x: u32) -> u32 {
    x ^= x >> 16;
    x = x.wrapping_mul(0x21f0_aaad);
    x ^= x >> 15;
    x = x.wrapping_mul(0xd35a_2d97);
    x ^= x >> 15;
    x
}

/// The first and fourth generators of the R4 Kronecker sequence (1/g and 1/g⁴ for g the
/// root of x⁵ = x + 1): of its pairs, the one whose 2-D points fill a pixel's strata as
/// evenly as R2 does (256 samples, 16 × 16 cells: at least 204 cells filled over random
/// rotations, as R2; 1/g³, 1/g⁴ fill 178). Their field is not the pixel sequence's (R2,
/// the plastic number's), so 1, the pixel pair and these are rationally independent:
/// the 4-D (pixel, lens) sequence is equidistributed, not the pixel sequence shifted.
const B1: f64 = 0.856_674_883_854_502_9;
const B2: f64 = 0.538_597_257_223_610_1;

/// Lens sample `i` of pixel (x, y) in `[0, 1)²`: a low-discrepancy sequence in `i` with
/// a per-pixel rotation of its own (hashed apart from the pixel positions' rotation).
pub fn lens_sample(x: i32, y: i32, i: u32, seed: u32) -> DVec2 {
    let h = mix(mix(mix(x as u32 ^ 0x6a09_e667) ^ y as u32 ^ 0xbb67_ae85) ^ seed);
    let h2 = mix(h ^ 0x3c6e_f372);
    let (rx, ry) = (
        f64::from(h) / 4_294_967_296.0,
        f64::from(h2) / 4_294_967_296.0,
    );
    let fract = |t: f64| t - t.floor();
    DVec2::new(fract(rx + B1 * f64::from(i)), fract(ry + B2 * f64::from(i)))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn decode(ratio: Option<f64>) -> (Option<DepthOfField>, Vec<Warning>) {
        DepthOfField::decode(&DepthOfFieldParams {
            enable: Some(1),
            fstop: Some(2.0),
            focallength: Some(1.0),
            focaldistance: Some(3.0),
            focallengthratio: ratio,
            ..Default::default()
        })
    }

    #[test]
    fn focal_length_ratio_widens_the_aperture() {
        // R = 1 / (2 · 2) = 0.25 tall; a ratio of 2 makes it 0.5 wide.
        let (d, w) = decode(Some(2.0));
        assert!(w.is_empty(), "{w:?}");
        let d = d.unwrap();
        let (mut wide, mut tall) = (0.0f64, 0.0f64);
        for i in 0..4096u32 {
            let p = d.lens_point(lens_sample(1, 2, i, 0));
            // Inside the ellipse (x / 0.5)² + (y / 0.25)² ≤ 1.
            assert!(
                (p.x / 0.5).powi(2) + (p.y / 0.25).powi(2) <= 1.0 + 1e-12,
                "{p}"
            );
            (wide, tall) = (wide.max(p.x.abs()), tall.max(p.y.abs()));
        }
        assert!(wide > 0.49 && tall > 0.245 && tall <= 0.25, "{wide} {tall}");
        // The default and a bad value are a round lens; the bad one is said.
        assert_eq!(decode(None).0.unwrap().squeeze, 1.0);
        for bad in [0.0, -1.0, f64::NAN, f64::INFINITY] {
            let (d, w) = decode(Some(bad));
            assert_eq!(d.unwrap().squeeze, 1.0);
            assert_eq!(w.len(), 1);
            assert_eq!(w[0].attribute, "depthoffield.focallengthratio");
        }
    }

    #[test]
    fn polygon_points_stay_inside_and_circle_points_in_the_disk() {
        let poly = Aperture::Polygon {
            sides: 5,
            angle_degrees: 17.0,
        };
        for i in 0..4096u32 {
            let u = lens_sample(3, 4, i, 1);
            assert!((0.0..1.0).contains(&u.x) && (0.0..1.0).contains(&u.y));
            assert!(Aperture::Circle.unit_point(u).length() <= 1.0 + 1e-12);
            let p = poly.unit_point(u);
            // Inside every edge of the pentagon: distance to the centre along each
            // edge normal below the apothem cos(π/5).
            let a0 = std::f64::consts::FRAC_PI_2 + 17f64.to_radians();
            for k in 0..5 {
                let mid = a0 + std::f64::consts::TAU / 5.0 * (k as f64 + 0.5);
                let n = DVec2::new(mid.cos(), mid.sin());
                assert!(p.dot(n) <= (std::f64::consts::PI / 5.0).cos() + 1e-12);
            }
        }
    }
}
