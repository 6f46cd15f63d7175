//! Colour spaces for `transformc` and colour constructors with a space name, and
//! `blackbody`. OSL's built-in spaces ("rgb", "hsv", "hsl", "YIQ", "XYZ", "xyY") plus the
//! names MaterialX and OCIO configs commonly use for sRGB, Rec.709 and ACEScg; the working
//! space ("rgb") is linear Rec.709.

use glam::{Mat3, Vec3};

const RGB_TO_XYZ: Mat3 = Mat3::from_cols(
    Vec3::new(0.412_456_4, 0.212_672_9, 0.019_333_9),
    Vec3::new(0.357_576_1, 0.715_152_2, 0.119_192),
    Vec3::new(0.180_437_5, 0.072_175, 0.950_304_1),
);

const RGB_TO_YIQ: Mat3 = Mat3::from_cols(
    Vec3::new(0.299, 0.596, 0.212),
    Vec3::new(0.587, -0.275, -0.523),
    Vec3::new(0.114, -0.321, 0.311),
);

/// ACEScg (AP1, D60) to linear Rec.709 (D65), with the Bradford adaptation the ACES
/// reference uses.
const ACESCG_TO_RGB: Mat3 = Mat3::from_cols(
    Vec3::new(1.705_051, -0.130_256, -0.024_003),
    Vec3::new(-0.621_792, 1.140_804, -0.128_969),
    Vec3::new(-0.083_259, -0.010_548, 1.152_972),
);

fn srgb_to_linear(c: f32) -> f32 {
    if c <= 0.04045 {
        c / 12.92
    } else {
        ((c + 0.055) / 1.055).powf(2.4)
    }
}

fn linear_to_srgb(c: f32) -> f32 {
    if c <= 0.003_130_8 {
        c * 12.92
    } else {
        1.055 * c.max(0.0).powf(1.0 / 2.4) - 0.055
    }
}

fn hsv_to_rgb(c: Vec3) -> Vec3 {
    let (h, s, v) = (c.x, c.y, c.z);
    if s == 0.0 {
        return Vec3::splat(v);
    }
    let h = 6.0 * (h - h.floor());
    let i = h.floor();
    let f = h - i;
    let (p, q, t) = (v * (1.0 - s), v * (1.0 - s * f), v * (1.0 - s * (1.0 - f)));
    match i as i32 {
        0 => Vec3::new(v, t, p),
        1 => Vec3::new(q, v, p),
        2 => Vec3::new(p, v, t),
        3 => Vec3::new(p, q, v),
        4 => Vec3::new(t, p, v),
        _ => Vec3::new(v, p, q),
    }
}

fn rgb_to_hsv(c: Vec3) -> Vec3 {
    let (mx, mn) = (c.max_element(), c.min_element());
    let d = mx - mn;
    let v = mx;
    let s = if mx != 0.0 { d / mx } else { 0.0 };
    if s == 0.0 {
        return Vec3::new(0.0, 0.0, v);
    }
    let h = if c.x == mx {
        (c.y - c.z) / d
    } else if c.y == mx {
        2.0 + (c.z - c.x) / d
    } else {
        4.0 + (c.x - c.y) / d
    } / 6.0;
    Vec3::new(if h < 0.0 { h + 1.0 } else { h }, s, v)
}

fn hsl_to_rgb(c: Vec3) -> Vec3 {
    let (h, s, l) = (c.x, c.y, c.z);
    let v = if l <= 0.5 {
        l * (1.0 + s)
    } else {
        l * (1.0 - s) + s
    };
    if v <= 0.0 {
        return Vec3::ZERO;
    }
    let min = 2.0 * l - v;
    let sv = (v - min) / v;
    hsv_to_rgb(Vec3::new(h, sv, v))
}

fn rgb_to_hsl(c: Vec3) -> Vec3 {
    let (mx, mn) = (c.max_element(), c.min_element());
    let l = 0.5 * (mx + mn);
    let d = mx - mn;
    if d == 0.0 {
        return Vec3::new(0.0, 0.0, l);
    }
    let s = if l < 0.5 {
        d / (mx + mn)
    } else {
        d / (2.0 - mx - mn)
    };
    Vec3::new(rgb_to_hsv(c).x, s, l)
}

fn xyy_to_xyz(c: Vec3) -> Vec3 {
    if c.y == 0.0 {
        return Vec3::ZERO;
    }
    Vec3::new(c.x * c.z / c.y, c.z, (1.0 - c.x - c.y) * c.z / c.y)
}

fn xyz_to_xyy(c: Vec3) -> Vec3 {
    let s = c.x + c.y + c.z;
    if s == 0.0 {
        return Vec3::ZERO;
    }
    Vec3::new(c.x / s, c.y / s, c.y)
}

fn to_rgb(space: &str, c: Vec3) -> Option<Vec3> {
    Some(match space {
        "rgb" | "RGB" | "linear" | "scene_linear" | "lin_rec709" | "lin_srgb" | "Linear" => c,
        "hsv" => hsv_to_rgb(c),
        "hsl" => hsl_to_rgb(c),
        "YIQ" => RGB_TO_YIQ.inverse() * c,
        "XYZ" => RGB_TO_XYZ.inverse() * c,
        "xyY" => RGB_TO_XYZ.inverse() * xyy_to_xyz(c),
        "sRGB" | "srgb" | "srgb_texture" | "srgb_rec709" => c.to_array().map(srgb_to_linear).into(),
        "g22_rec709" => c.to_array().map(|x| x.max(0.0).powf(2.2)).into(),
        "g18_rec709" => c.to_array().map(|x| x.max(0.0).powf(1.8)).into(),
        "acescg" | "ACEScg" | "lin_ap1" => ACESCG_TO_RGB * c,
        _ => return None,
    })
}

fn from_rgb(space: &str, c: Vec3) -> Option<Vec3> {
    Some(match space {
        "rgb" | "RGB" | "linear" | "scene_linear" | "lin_rec709" | "lin_srgb" | "Linear" => c,
        "hsv" => rgb_to_hsv(c),
        "hsl" => rgb_to_hsl(c),
        "YIQ" => RGB_TO_YIQ * c,
        "XYZ" => RGB_TO_XYZ * c,
        "xyY" => xyz_to_xyy(RGB_TO_XYZ * c),
        "sRGB" | "srgb" | "srgb_texture" | "srgb_rec709" => c.to_array().map(linear_to_srgb).into(),
        "g22_rec709" => c.to_array().map(|x| x.max(0.0).powf(1.0 / 2.2)).into(),
        "g18_rec709" => c.to_array().map(|x| x.max(0.0).powf(1.0 / 1.8)).into(),
        "acescg" | "ACEScg" | "lin_ap1" => ACESCG_TO_RGB.inverse() * c,
        _ => return None,
    })
}

/// `c` converted from space `from` to space `to`; `None` when either is unknown.
pub fn transform(from: &str, to: &str, c: Vec3) -> Option<Vec3> {
    if from == to {
        return Some(c);
    }
    from_rgb(to, to_rgb(from, c)?)
}

/// The CIE 1931 2° colour matching functions, by the multi-lobe fit of Wyman, Sloan and
/// Shirley (JCGT 2013); wavelength in nm.
fn cie_xyz(l: f32) -> Vec3 {
    let g = |x: f32, mu: f32, s1: f32, s2: f32| {
        let t = (x - mu) / if x < mu { s1 } else { s2 };
        (-0.5 * t * t).exp()
    };
    Vec3::new(
        1.056 * g(l, 599.8, 37.9, 31.0) + 0.362 * g(l, 442.0, 16.0, 26.7)
            - 0.065 * g(l, 501.1, 20.4, 26.2),
        0.821 * g(l, 568.8, 46.9, 40.5) + 0.286 * g(l, 530.9, 16.3, 31.1),
        1.217 * g(l, 437.0, 11.8, 36.0) + 0.681 * g(l, 459.0, 26.0, 13.8),
    )
}

/// The colour of a blackbody at `kelvin`: Planck's spectral radiance integrated against
/// the CIE observer (380–780 nm, 5 nm steps) into XYZ, then linear Rec.709, negative
/// components clamped to 0. As OSL specifies, the result is an absolute emission (W/m²
/// per steradian of each channel's band), so it is large; non-positive temperatures give 0.
pub fn blackbody(kelvin: f32) -> Vec3 {
    if kelvin.is_nan() || kelvin <= 0.0 || !kelvin.is_finite() {
        return Vec3::ZERO;
    }
    const C1: f64 = 3.741_771_852e-16; // 2πhc² [W m²]
    const C2: f64 = 1.438_776_877e-2; // hc/k [m K]
    let t = kelvin as f64;
    let mut xyz = glam::DVec3::ZERO;
    let mut l = 380.0f64;
    while l <= 780.0 {
        let m = l * 1e-9;
        let b = C1 / (m.powi(5) * ((C2 / (m * t)).exp() - 1.0)) / std::f64::consts::PI;
        xyz += cie_xyz(l as f32).as_dvec3() * (b * 5e-9);
        l += 5.0;
    }
    let rgb = RGB_TO_XYZ.inverse().as_dmat3() * xyz;
    rgb.max(glam::DVec3::ZERO).as_vec3()
}
