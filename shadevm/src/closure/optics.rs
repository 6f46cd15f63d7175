//! Fresnel terms used by the lobe albedo estimates, transcribed in meaning from OSL's
//! `src/testrender/optics.h` so that layering and lobe selection weigh lobes as testrender does.

use glam::Vec3;

/// Dielectric Fresnel reflectance for `cosi` = cos(normal, outgoing) and relative index `eta`.
/// `eta == 0` means "no Fresnel" (returns 1), as OSL's `reflection(N)` = `reflection(N, 0)`
/// relies on. A negative `cosi` is the inside of the surface, where `eta` inverts.
pub fn fresnel_dielectric(cosi: f32, eta: f32) -> f32 {
    if eta == 0.0 {
        return 1.0;
    }
    let eta = if cosi < 0.0 { 1.0 / eta } else { eta };
    let c = cosi.abs();
    let g = eta * eta - 1.0 + c * c;
    if g > 0.0 {
        let g = g.sqrt();
        let a = (g - c) / (g + c);
        let b = (c * (g + c) - 1.0) / (c * (g - c) + 1.0);
        0.5 * a * a * (1.0 + b * b)
    } else {
        1.0 // total internal reflection
    }
}

/// Conductor Fresnel reflectance per channel, for complex index `n + i k`.
pub fn fresnel_conductor(cos_theta: f32, n: Vec3, k: Vec3) -> Vec3 {
    let c = cos_theta.clamp(0.0, 1.0);
    let c2 = c * c;
    let s2 = 1.0 - c2;
    let n2 = n * n;
    let k2 = k * k;
    let t0 = n2 - k2 - Vec3::splat(s2);
    let a2b2 = (t0 * t0 + 4.0 * n2 * k2).map(f32::sqrt);
    let t1 = a2b2 + Vec3::splat(c2);
    let a = (0.5 * (a2b2 + t0)).max(Vec3::ZERO).map(f32::sqrt);
    let t2 = (2.0 * c) * a;
    let rs = (t1 - t2) / (t1 + t2);
    let t3 = c2 * a2b2 + Vec3::splat(s2 * s2);
    let t4 = t2 * s2;
    let rp = rs * (t3 - t4) / (t3 + t4);
    0.5 * (rp + rs)
}

/// Schlick's curve with a free exponent: `lerp(f0, f90, (1 - cos)^exponent)`.
pub fn fresnel_generalized_schlick(cos_theta: f32, f0: Vec3, f90: Vec3, exponent: f32) -> Vec3 {
    let x = (1.0 - cos_theta).clamp(0.0, 1.0);
    let m = x.powf(exponent);
    f0.lerp(f90, m)
}

/// Directional albedo of MaterialX's sheen lobe: the rational fit testrender's `MxSheen` uses
/// (from MaterialX `mx_microfacet_sheen.glsl`), without the albedo factor and unclamped:
/// testrender clamps `albedo * fit` to [0, 1].
pub fn sheen_albedo(cos_theta: f32, roughness: f32) -> f32 {
    // In f64 so the fit's constants can be written as published.
    let nv = f64::from(cos_theta.clamp(0.0, 1.0));
    let r = f64::from(roughness);
    let x = 13.673 - 68.78018 * nv + 799.08825 * r - 905.00061 * nv * r
        + 60.28956 * nv * nv
        + 1086.96473 * r * r;
    let y = 1.0
        + 61.57746 * nv
        + 442.78211 * r
        + 2597.49308 * nv * r
        + 121.81241 * nv * nv
        + 3045.55075 * r * r;
    (x / y) as f32
}
