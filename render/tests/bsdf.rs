//! BSDF evaluation and sampling (`nodal_render::bsdf`): every check is numeric.
//!
//! Monte Carlo tolerances are set from the sample counts (standard errors noted next to
//! each); the RNG is a fixed-seed PCG32, so the results are deterministic.

use std::f32::consts::PI;

use glam::Vec3;
use nodal_render::bsdf::{Bsdf, BsdfSample, SampleKind};
use nodal_shadevm::closure::optics::fresnel_dielectric;
use nodal_shadevm::closure::{Distribution, Lobe, LobeKind, MicrofacetMode, ThinFilm};
use proptest::prelude::*;

/// PCG32 (O'Neill), XSH-RR output.
struct Pcg(u64);

impl Pcg {
    fn new(seed: u64) -> Pcg {
        let mut p = Pcg(seed
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407));
        p.next_u32();
        p
    }
    fn next_u32(&mut self) -> u32 {
        let old = self.0;
        self.0 = old
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        let xorshifted = (((old >> 18) ^ old) >> 27) as u32;
        let rot = (old >> 59) as u32;
        xorshifted.rotate_right(rot)
    }
    /// Uniform in [0, 1).
    fn f(&mut self) -> f32 {
        (self.next_u32() >> 8) as f32 * (1.0 / 16_777_216.0)
    }
    fn u3(&mut self) -> [f32; 3] {
        [self.f(), self.f(), self.f()]
    }
    fn sphere(&mut self) -> Vec3 {
        let z = 1.0 - 2.0 * self.f();
        let r = (1.0 - z * z).max(0.0).sqrt();
        let phi = 2.0 * PI * self.f();
        Vec3::new(r * phi.cos(), r * phi.sin(), z)
    }
}

const N: Vec3 = Vec3::Z;

/// A view at polar angle `deg` from +z, slightly off the xz plane so that anisotropic lobes
/// are not seen along a symmetry axis.
fn view(deg: f32) -> Vec3 {
    let t = deg.to_radians();
    let phi = 0.3f32;
    Vec3::new(t.sin() * phi.cos(), t.sin() * phi.sin(), t.cos()).normalize()
}

fn lobe(kind: LobeKind) -> Lobe {
    Lobe {
        weight: Vec3::ONE,
        kind,
    }
}

fn mf(distribution: Distribution, ax: f32, ay: f32, eta: f32, mode: MicrofacetMode) -> LobeKind {
    LobeKind::Microfacet {
        distribution,
        n: N,
        u: Vec3::X,
        alpha_x: ax,
        alpha_y: ay,
        eta,
        mode,
    }
}

fn mx_dielectric(alpha: f32, ior: f32, r: Vec3, t: Vec3) -> LobeKind {
    LobeKind::Dielectric {
        distribution: Distribution::Ggx,
        n: N,
        u: Vec3::X,
        reflection_tint: r,
        transmission_tint: t,
        alpha_x: alpha,
        alpha_y: alpha,
        ior,
        thin_film: ThinFilm::default(),
    }
}

/// Every non-delta lobe type with moderate parameters (sharp enough to be tested, broad
/// enough for uniform-sphere integration to converge).
fn smooth_lobes() -> Vec<(&'static str, LobeKind)> {
    use Distribution::{Beckmann, Ggx};
    use MicrofacetMode::{Both, Reflect, Refract};
    vec![
        ("diffuse", LobeKind::Diffuse { n: N }),
        ("translucent", LobeKind::Translucent { n: N }),
        (
            "oren_nayar",
            LobeKind::OrenNayar {
                n: N,
                sigma: 0.5,
                energy_compensation: false,
            },
        ),
        (
            "oren_nayar_fon",
            LobeKind::OrenNayar {
                n: N,
                sigma: 0.7,
                energy_compensation: true,
            },
        ),
        (
            "burley",
            LobeKind::Burley {
                n: N,
                roughness: 0.6,
            },
        ),
        (
            "phong",
            LobeKind::Phong {
                n: N,
                exponent: 20.0,
            },
        ),
        (
            "ward",
            LobeKind::Ward {
                n: N,
                t: Vec3::X,
                ax: 0.3,
                ay: 0.5,
            },
        ),
        (
            "sheen",
            LobeKind::Sheen {
                n: N,
                roughness: 0.3,
            },
        ),
        ("ggx_reflect_eta0", mf(Ggx, 0.3, 0.3, 0.0, Reflect)),
        ("ggx_aniso_reflect", mf(Ggx, 0.25, 0.5, 1.5, Reflect)),
        (
            "beckmann_aniso_reflect",
            mf(Beckmann, 0.35, 0.25, 0.0, Reflect),
        ),
        ("ggx_refract", mf(Ggx, 0.4, 0.4, 1.5, Refract)),
        ("ggx_both", mf(Ggx, 0.35, 0.35, 1.5, Both)),
        ("ggx_both_inside", mf(Ggx, 0.4, 0.3, 1.0 / 1.5, Both)),
        ("beckmann_both", mf(Beckmann, 0.4, 0.4, 1.33, Both)),
        (
            "mx_dielectric",
            mx_dielectric(0.3, 1.5, Vec3::ONE, Vec3::new(1.0, 0.8, 0.6)),
        ),
        (
            "mx_conductor",
            LobeKind::Conductor {
                distribution: Ggx,
                n: N,
                u: Vec3::X,
                alpha_x: 0.3,
                alpha_y: 0.45,
                ior: Vec3::new(0.18, 0.42, 1.37),
                extinction: Vec3::new(3.42, 2.35, 1.77),
                thin_film: ThinFilm::default(),
            },
        ),
        (
            "mx_schlick",
            LobeKind::GeneralizedSchlick {
                distribution: Beckmann,
                n: N,
                u: Vec3::X,
                reflection_tint: Vec3::ONE,
                transmission_tint: Vec3::ONE,
                alpha_x: 0.4,
                alpha_y: 0.4,
                f0: Vec3::splat(0.04),
                f90: Vec3::ONE,
                exponent: 5.0,
                thin_film: ThinFilm::default(),
            },
        ),
    ]
}

const ANGLES: [f32; 4] = [0.0, 35.0, 70.0, 88.0];

fn single(kind: LobeKind, wo: Vec3) -> Bsdf {
    Bsdf::new(&[lobe(kind)], N, wo)
}

/// ∫ pdf dω by uniform sphere sampling, with its standard error: from `n` directions,
/// doubled (up to 16×) until the standard error is below 0.4%, as peaked lobes at grazing
/// views need more.
fn integrate_pdf(b: &Bsdf, wo: Vec3, n: usize, rng: &mut Pcg) -> (f64, f64) {
    let (mut s, mut s2, mut count) = (0.0f64, 0.0f64, 0usize);
    let mut batch = n;
    loop {
        for _ in 0..batch {
            let wi = rng.sphere();
            let p = f64::from(b.eval(wo, wi).1) * 4.0 * std::f64::consts::PI;
            s += p;
            s2 += p * p;
        }
        count += batch;
        let mean = s / count as f64;
        let var = (s2 / count as f64 - mean * mean).max(0.0);
        let se = (var / count as f64).sqrt();
        if se < 0.004 || count >= 16 * n {
            return (mean, se);
        }
        batch = count;
    }
}

/// The fraction of `sample` calls that return a direction.
fn success_rate(b: &Bsdf, wo: Vec3, n: usize, rng: &mut Pcg) -> f64 {
    (0..n).filter(|_| b.sample(wo, rng.u3()).is_some()).count() as f64 / n as f64
}

#[test]
fn pdf_integrates_to_the_sampling_success_rate() {
    // 1M uniform directions: the measured standard error is asserted below 0.5% so that
    // the ±2% bound is at least 4σ. The success rate (200k draws) has σ ≤ 0.11%.
    let mut rng = Pcg::new(1);
    for (name, kind) in smooth_lobes() {
        for deg in ANGLES {
            let wo = view(deg);
            let b = single(kind, wo);
            let (integral, se) = integrate_pdf(&b, wo, 1_000_000, &mut rng);
            let rate = success_rate(&b, wo, 200_000, &mut rng);
            assert!(se < 0.005, "{name} at {deg}°: standard error {se}");
            assert!(
                (integral - rate).abs() < 0.02 * rate.max(0.05),
                "{name} at {deg}°: ∫pdf = {integral} ± {se}, success rate {rate}"
            );
            // Cosine-sampled and uniform lobes never lose a sample, and at normal incidence
            // no sampled lobe leaves its hemisphere: there the pdf integrates to 1.
            let lossless = matches!(
                kind,
                LobeKind::Diffuse { .. }
                    | LobeKind::Translucent { .. }
                    | LobeKind::OrenNayar { .. }
                    | LobeKind::Burley { .. }
                    | LobeKind::Sheen { .. }
            );
            if lossless {
                assert!(rate > 0.999, "{name} at {deg}°: success rate {rate}");
                assert!(
                    (integral - 1.0).abs() < 0.02,
                    "{name} at {deg}°: ∫pdf = {integral}"
                );
            }
        }
    }
}

#[test]
fn sample_weight_and_pdf_match_eval() {
    let mut rng = Pcg::new(2);
    for (name, kind) in smooth_lobes() {
        for deg in ANGLES {
            let wo = view(deg);
            let b = single(kind, wo);
            let mut got = 0;
            for _ in 0..20_000 {
                let Some(s) = b.sample(wo, rng.u3()) else {
                    continue;
                };
                got += 1;
                assert!(!s.delta, "{name}: delta sample from a rough lobe");
                assert!(
                    (s.wi.length() - 1.0).abs() < 1e-4,
                    "{name}: |wi| = {}",
                    s.wi.length()
                );
                let (f, pdf) = b.eval(wo, s.wi);
                assert!(
                    pdf > 0.0,
                    "{name} at {deg}°: sampled a zero-pdf direction {:?}",
                    s.wi
                );
                assert!(
                    (s.pdf - pdf).abs() <= 1e-4 * pdf,
                    "{name} at {deg}°: pdf {} vs eval {}",
                    s.pdf,
                    pdf
                );
                let expect = f / pdf;
                assert!(
                    (s.weight - expect).abs().max_element()
                        <= 1e-4 * expect.max_element().max(1e-6),
                    "{name} at {deg}°: weight {} vs f/pdf {}",
                    s.weight,
                    expect
                );
                let kind_ok = match s.kind {
                    SampleKind::Diffuse | SampleKind::Glossy => s.wi.z > 0.0,
                    SampleKind::DiffuseTransmission | SampleKind::GlossyTransmission => {
                        s.wi.z < 0.0
                    }
                    SampleKind::Reflection | SampleKind::Refraction => false,
                };
                assert!(kind_ok, "{name}: kind {:?} for wi {:?}", s.kind, s.wi);
            }
            // Only the 88° microfacet views lose many samples, and never all of them.
            assert!(got > 2_000, "{name} at {deg}°: {got} samples of 20000");
        }
    }
}

/// Pearson's χ² of `sample`'s directions against `eval`'s pdf on a (cos θ, φ) grid over the
/// whole sphere, conditioned on `sample` succeeding (the pdf's total mass is the success
/// rate, checked by `pdf_integrates_to_the_sampling_success_rate`; here the shape is tested,
/// and a peaked lobe's quadrature error in the total cannot masquerade as lost samples).
/// Returns (χ², degrees of freedom).
fn chi_square(b: &Bsdf, wo: Vec3, samples: usize, rng: &mut Pcg) -> (f64, usize) {
    const NT: usize = 20;
    const NP: usize = 24;
    // Sub-cells per bin for the quadrature: many along cos θ, where lobes around the poles
    // (normal incidence, refraction of a normal view) vary fastest.
    const SUB_Z: usize = 40;
    const SUB_P: usize = 10;
    let mut observed = vec![0.0f64; NT * NP];
    for _ in 0..samples {
        if let Some(s) = b.sample(wo, rng.u3()) {
            let t = (((s.wi.z + 1.0) * 0.5 * NT as f32) as usize).min(NT - 1);
            let phi = s.wi.y.atan2(s.wi.x).rem_euclid(2.0 * PI);
            let p = ((phi / (2.0 * PI) * NP as f32) as usize).min(NP - 1);
            observed[t * NP + p] += 1.0;
        }
    }
    // Expected counts: midpoint rule on SUB_Z×SUB_P cells per bin (the (cos θ, φ) measure is
    // the solid angle, so each cell weighs dcos·dφ).
    let mut expected = vec![0.0f64; NT * NP];
    let (dz, dphi) = (
        2.0 / (NT * SUB_Z) as f64,
        2.0 * std::f64::consts::PI / (NP * SUB_P) as f64,
    );
    for t in 0..NT * SUB_Z {
        let z = -1.0 + (t as f64 + 0.5) * dz;
        let r = (1.0 - z * z).max(0.0).sqrt();
        for p in 0..NP * SUB_P {
            let phi = (p as f64 + 0.5) * dphi;
            let wi = Vec3::new((r * phi.cos()) as f32, (r * phi.sin()) as f32, z as f32);
            let pdf = f64::from(b.eval(wo, wi).1);
            expected[(t / SUB_Z) * NP + p / SUB_P] += pdf * dz * dphi;
        }
    }
    let successes: f64 = observed.iter().sum();
    let mass: f64 = expected.iter().sum();
    assert!(mass > 0.0 && successes > 0.0);
    for e in &mut expected {
        *e *= successes / mass;
    }
    // Pool the bins with fewer than 5 expected counts.
    let (mut chi2, mut dof) = (0.0, 0usize);
    let (mut pool_o, mut pool_e) = (0.0, 0.0);
    for (o, e) in observed.iter().zip(&expected) {
        if *e < 5.0 {
            pool_o += o;
            pool_e += e;
        } else {
            chi2 += (o - e) * (o - e) / e;
            dof += 1;
        }
    }
    if pool_e >= 5.0 {
        chi2 += (pool_o - pool_e) * (pool_o - pool_e) / pool_e;
        dof += 1;
    } else {
        assert!(
            pool_o < 20.0,
            "{pool_o} samples where the pdf expects {pool_e}"
        );
    }
    (chi2, dof.saturating_sub(1))
}

#[test]
fn sampled_directions_follow_the_pdf() {
    // χ² with k degrees of freedom has mean k and deviation √(2k); k + 6√(2k) is beyond
    // p = 1e-6 for the k (≈ 100..480) met here, so a pass is not luck and a failure is a
    // real mismatch (a wrong pdf shifts χ² by thousands at 200k samples).
    let mut rng = Pcg::new(3);
    for (name, kind) in smooth_lobes() {
        for deg in [0.0, 45.0, 80.0] {
            let wo = view(deg);
            let b = single(kind, wo);
            let (chi2, dof) = chi_square(&b, wo, 200_000, &mut rng);
            let limit = dof as f64 + 6.0 * (2.0 * dof as f64).sqrt();
            assert!(dof > 10, "{name} at {deg}°: only {dof} bins");
            assert!(
                chi2 < limit,
                "{name} at {deg}°: χ² = {chi2:.1} with {dof} dof"
            );
        }
    }
}

/// Mean sample weight per channel (lost samples count 0) and its standard error.
fn albedo(b: &Bsdf, wo: Vec3, n: usize, rng: &mut Pcg) -> (Vec3, f32) {
    let (mut s, mut s2) = (glam::DVec3::ZERO, 0.0f64);
    for _ in 0..n {
        if let Some(x) = b.sample(wo, rng.u3()) {
            let w = x.weight.as_dvec3();
            s += w;
            s2 += w.max_element() * w.max_element();
        }
    }
    let mean = s / n as f64;
    let var = (s2 / n as f64 - mean.max_element().powi(2)).max(0.0);
    (mean.as_vec3(), (var / n as f64).sqrt() as f32)
}

#[test]
fn white_furnace_never_gains_energy() {
    // 100k samples per view; the bound is 1 + 4σ + 0.5% (the last for the sheen fit and
    // the Beckmann Λ approximation). Views from 0° to 89°.
    let mut rng = Pcg::new(4);
    for (name, kind) in smooth_lobes() {
        if name == "burley" {
            continue; // see white_furnace_burley_gains_what_its_model_gains
        }
        for deg in [0.0, 15.0, 30.0, 45.0, 60.0, 75.0, 85.0, 89.0] {
            let wo = view(deg);
            let (a, se) = albedo(&single(kind, wo), wo, 100_000, &mut rng);
            assert!(
                a.max_element() <= 1.005 + 4.0 * se,
                "{name} at {deg}°: albedo {a} ± {se}"
            );
            assert!(a.min_element() >= 0.0);
        }
    }
}

#[test]
fn white_furnace_burley_gains_what_its_model_gains() {
    // Burley's diffuse (as MaterialX and testrender define it) is not energy conserving: its
    // retro-reflective F90 = 0.5 + 2·r·cos²θd exceeds 1. Measured albedo (200k samples,
    // σ ≤ 0.0013), views 0° / 60° / 80° / 89°:
    //   roughness 0:   0.976 / 0.961 / 0.788 / 0.529
    //   roughness 0.5: 1.006 / 1.008 / 1.025 / 1.010
    //   roughness 1:   1.036 / 1.057 / 1.277 / 1.522
    // It is kept as specified (shaders are tuned against it); this pins the behaviour.
    let table = [
        (0.0f32, [0.976f32, 0.961, 0.788, 0.529]),
        (0.5, [1.006, 1.008, 1.025, 1.010]),
        (1.0, [1.036, 1.057, 1.277, 1.522]),
    ];
    let mut rng = Pcg::new(15);
    for (r, values) in table {
        for (deg, measured) in [0.0f32, 60.0, 80.0, 89.0].into_iter().zip(values) {
            let wo = view(deg);
            let kind = LobeKind::Burley { n: N, roughness: r };
            let (a, se) = albedo(&single(kind, wo), wo, 200_000, &mut rng);
            assert!(
                (a.x - measured).abs() < 0.005 + 4.0 * se,
                "r {r} at {deg}°: {}",
                a.x
            );
        }
    }
}

#[test]
fn white_furnace_lambert_is_exactly_one() {
    let mut rng = Pcg::new(5);
    for kind in [LobeKind::Diffuse { n: N }, LobeKind::Translucent { n: N }] {
        for deg in [0.0, 40.0, 80.0, 89.9] {
            let wo = view(deg);
            let (a, _) = albedo(&single(kind, wo), wo, 20_000, &mut rng);
            assert!(
                (a - Vec3::ONE).abs().max_element() < 0.01,
                "{kind:?} at {deg}°: {a}"
            );
        }
    }
    // Fujii/Portsmouth's compensated Oren–Nayar is built to keep all of it, too (its
    // analytic albedo fit is accurate to well under 1%; 200k samples give σ ≈ 0.1%).
    for sigma in [0.2, 0.6, 1.0] {
        for deg in [0.0, 40.0, 80.0] {
            let wo = view(deg);
            let kind = LobeKind::OrenNayar {
                n: N,
                sigma,
                energy_compensation: true,
            };
            let (a, se) = albedo(&single(kind, wo), wo, 200_000, &mut rng);
            assert!(
                (a.x - 1.0).abs() < 0.01 + 4.0 * se,
                "FON σ={sigma} at {deg}°: {a}"
            );
        }
    }
}

#[test]
fn white_furnace_ggx_without_fresnel_loses_only_single_scattering_energy() {
    // GGX with eta 0 (F = 1) keeps all the energy of single scattering: what it loses is
    // masking/shadowing and the reflections GGX's long tail sends below the horizon (at
    // normal incidence a fraction α²/(1+α²) of the visible normals is steeper than 45°).
    // Measured albedo (1M samples, σ ≤ 0.0004), views 0° / 60° / 80°:
    //   alpha 0.2: 0.948 / 0.896 / 0.862
    //   alpha 0.5: 0.688 / 0.698 / 0.805
    //   alpha 1.0: 0.307 / 0.451 / 0.668
    // Asserted to ±0.01 (> 15σ at the 400k samples used here). Independently of the
    // sampler, the normal-incidence value must lie below the fraction of visible normals
    // within 45°, 1/(1+α²), since shadowing only removes more.
    let expect: [(f32, [(f32, f32); 3]); 3] = [
        (0.2, [(0.0, 0.948), (60.0, 0.896), (80.0, 0.862)]),
        (0.5, [(0.0, 0.688), (60.0, 0.698), (80.0, 0.805)]),
        (1.0, [(0.0, 0.307), (60.0, 0.451), (80.0, 0.668)]),
    ];
    let mut rng = Pcg::new(6);
    for (alpha, views) in expect {
        for (deg, measured) in views {
            let wo = view(deg);
            let kind = mf(
                Distribution::Ggx,
                alpha,
                alpha,
                0.0,
                MicrofacetMode::Reflect,
            );
            let (a, se) = albedo(&single(kind, wo), wo, 400_000, &mut rng);
            println!(
                "GGX eta 0, alpha {alpha}, view {deg}°: albedo {:.4} ± {se:.4}",
                a.x
            );
            assert!(
                (a.x - measured).abs() < 0.01,
                "alpha {alpha} at {deg}°: {}",
                a.x
            );
            if deg == 0.0 {
                assert!(a.x < 1.0 / (1.0 + alpha * alpha));
            }
        }
    }
}

#[test]
fn reflection_lobes_are_reciprocal() {
    let mut rng = Pcg::new(7);
    for (name, kind) in smooth_lobes() {
        let reflective = !matches!(
            kind,
            LobeKind::Translucent { .. }
                | LobeKind::Microfacet {
                    mode: MicrofacetMode::Refract | MicrofacetMode::Both,
                    ..
                }
                | LobeKind::Dielectric { .. }
                | LobeKind::GeneralizedSchlick { .. }
        );
        if !reflective {
            continue;
        }
        let mut checked = 0;
        for _ in 0..2_000 {
            let (a, b) = (rng.sphere(), rng.sphere());
            let (a, b) = (
                Vec3::new(a.x, a.y, a.z.abs()),
                Vec3::new(b.x, b.y, b.z.abs()),
            );
            if a.z < 0.01 || b.z < 0.01 {
                continue;
            }
            // eval returns f·cos θi; divide it out.
            let fab = single(kind, a).eval(a, b).0 / b.z;
            let fba = single(kind, b).eval(b, a).0 / a.z;
            let scale = fab.max_element().max(fba.max_element());
            if scale > 0.0 {
                checked += 1;
            }
            assert!(
                (fab - fba).abs().max_element() <= 1e-3 * scale + 1e-7,
                "{name}: f({a},{b}) = {fab} but f({b},{a}) = {fba}"
            );
        }
        assert!(checked > 200, "{name}: only {checked} nonzero pairs");
    }
}

fn glass(eta: f32) -> Vec<Lobe> {
    vec![
        lobe(LobeKind::Reflection { n: N, eta }),
        lobe(LobeKind::Refraction { n: N, eta }),
    ]
}

/// Frequency of reflected samples (delta samples going up) out of `n`.
fn reflect_frequency(b: &Bsdf, wo: Vec3, n: usize, rng: &mut Pcg) -> f64 {
    let mut refl = 0usize;
    for _ in 0..n {
        let s = b
            .sample(wo, rng.u3())
            .expect("a smooth dielectric always scatters");
        assert!(s.delta);
        assert!(
            (s.weight - Vec3::ONE).abs().max_element() < 1e-5,
            "weight {}",
            s.weight
        );
        if s.wi.z > 0.0 {
            assert_eq!(s.kind, SampleKind::Reflection);
            refl += 1;
        } else {
            assert_eq!(s.kind, SampleKind::Refraction);
        }
    }
    refl as f64 / n as f64
}

#[test]
fn dielectric_reflects_the_fresnel_fraction_at_normal_incidence() {
    // 4M draws: σ of the frequency ≈ √(p(1−p)/n) = 0.245% of p for p = 0.04, so ±1%
    // relative is 4σ.
    let mut rng = Pcg::new(8);
    for ior in [1.5f32, 2.4] {
        let expect = f64::from(((ior - 1.0) / (ior + 1.0)).powi(2));
        let sets = [
            glass(ior),
            vec![lobe(mf(
                Distribution::Ggx,
                0.0,
                0.0,
                ior,
                MicrofacetMode::Both,
            ))],
            vec![lobe(mx_dielectric(0.0, ior, Vec3::ONE, Vec3::ONE))],
        ];
        for lobes in sets {
            let b = Bsdf::new(&lobes, N, N);
            let freq = reflect_frequency(&b, N, 4_000_000, &mut rng);
            assert!(
                (freq - expect).abs() < 0.01 * expect,
                "ior {ior}: reflected {freq}, Fresnel {expect} ({:?})",
                lobes[0].kind.name()
            );
        }
    }
}

#[test]
fn total_internal_reflection_from_inside() {
    // Inside glass (eta = 1/1.5) the critical angle is asin(1/1.5) = 41.8°.
    let mut rng = Pcg::new(9);
    for deg in [45.0, 60.0, 80.0, 89.0] {
        let wo = view(deg);
        // A refraction lobe alone has nothing to transmit.
        let refr = Bsdf::new(
            &[lobe(LobeKind::Refraction {
                n: N,
                eta: 1.0 / 1.5,
            })],
            N,
            wo,
        );
        assert!(refr.is_empty());
        assert!(refr.sample(wo, rng.u3()).is_none());
        // Glass and both-mode smooth microfacets reflect all of it; so does a MaterialX
        // dielectric hit from the back.
        let sets = [
            Bsdf::new(&glass(1.0 / 1.5), N, wo),
            Bsdf::new(
                &[lobe(mf(
                    Distribution::Beckmann,
                    0.0,
                    0.0,
                    1.0 / 1.5,
                    MicrofacetMode::Both,
                ))],
                N,
                wo,
            ),
            Bsdf::with_backfacing(
                &[lobe(mx_dielectric(0.0, 1.5, Vec3::ONE, Vec3::ONE))],
                N,
                wo,
                true,
            ),
        ];
        for b in sets {
            for _ in 0..1000 {
                let s = b.sample(wo, rng.u3()).unwrap();
                assert_eq!(s.kind, SampleKind::Reflection);
                assert!((s.weight - Vec3::ONE).abs().max_element() < 1e-5);
                let mirror = Vec3::new(-wo.x, -wo.y, wo.z);
                assert!((s.wi - mirror).length() < 1e-5);
            }
        }
    }
    // Below the critical angle light does get out.
    let wo = view(30.0);
    let b = Bsdf::new(&glass(1.0 / 1.5), N, wo);
    let freq = reflect_frequency(&b, wo, 100_000, &mut rng);
    let f = f64::from(fresnel_dielectric(wo.z, 1.0 / 1.5));
    assert!((freq - f).abs() < 0.005, "{freq} vs {f}");
}

/// The lobes on a slab face, given its outward normal and whether the hit is from inside,
/// and whether to build the Bsdf as backfacing.
type Faces = dyn Fn(Vec3, bool) -> (Vec<Lobe>, bool);

/// Traces one photon through a slab between z = 0 and z = −1 whose faces carry `lobes_at`
/// (called with the outward normal and whether the hit is from inside). Returns +1 for an
/// exit through the top, −1 through the bottom, with the accumulated weight.
fn slab_walk(lobes_at: &Faces, mut dir: Vec3, rng: &mut Pcg) -> Option<(i32, Vec3)> {
    let mut inside = false;
    let mut top = true; // the face being hit
    let mut weight = Vec3::ONE;
    for _ in 0..10_000 {
        let outward = if top { Vec3::Z } else { -Vec3::Z };
        let ng = if inside { -outward } else { outward };
        let (lobes, backfacing) = lobes_at(outward, inside);
        let wo = -dir;
        let b = Bsdf::with_backfacing(&lobes, ng, wo, backfacing);
        let s = b.sample(wo, rng.u3())?;
        weight *= s.weight;
        dir = s.wi;
        if s.kind.is_transmission() {
            if inside {
                return Some((if top { 1 } else { -1 }, weight));
            }
            inside = true;
        }
        // Inside, the next hit is the other face if we move towards it.
        if inside {
            top = dir.z > 0.0;
        } else {
            return Some((1, weight));
        }
    }
    None
}

#[test]
fn glass_slab_conserves_energy() {
    // Smooth glass: every sample has weight 1, so R + T = 1 exactly, and R matches the
    // incoherent slab sum 2F/(1+F) (the same F at both faces by symmetry). 200k photons:
    // σ(R) ≤ 0.11%.
    let mut rng = Pcg::new(10);
    let osl_glass = |n: Vec3, inside: bool| {
        let eta = if inside { 1.0 / 1.5 } else { 1.5 };
        (
            vec![
                lobe(LobeKind::Reflection { n, eta }),
                lobe(LobeKind::Refraction { n, eta }),
            ],
            false,
        )
    };
    let mx_glass = |n: Vec3, inside: bool| {
        let mut k = mx_dielectric(0.0, 1.5, Vec3::ONE, Vec3::ONE);
        if let LobeKind::Dielectric { n: ln, .. } = &mut k {
            *ln = n;
        }
        (vec![lobe(k)], inside)
    };
    let models: [&Faces; 2] = [&osl_glass, &mx_glass];
    for model in models {
        for deg in [0.0f32, 50.0, 80.0] {
            let wo = view(deg);
            let n = 200_000;
            let (mut r, mut t) = (0.0f64, 0.0f64);
            for _ in 0..n {
                let (side, w) = slab_walk(model, -wo, &mut rng).expect("photon lost");
                assert!((w - Vec3::ONE).abs().max_element() < 1e-4, "weight {w}");
                if side > 0 {
                    r += 1.0;
                } else {
                    t += 1.0;
                }
            }
            let (r, t) = (r / n as f64, t / n as f64);
            assert!((r + t - 1.0).abs() < 1e-12);
            let f = f64::from(fresnel_dielectric(wo.z, 1.5));
            let expect = 2.0 * f / (1.0 + f);
            assert!(
                (r - expect).abs() < 0.005,
                "{deg}°: R = {r}, expected {expect}"
            );
        }
    }
}

#[test]
fn rough_glass_slab_only_loses_to_single_scattering() {
    // Rough interfaces lose energy to masking but never create it: R + T ≤ 1, and with
    // alpha 0.2 most of it survives (measured ≈ 0.96–0.97 at normal incidence).
    let mut rng = Pcg::new(11);
    let rough = |n: Vec3, inside: bool| {
        let eta = if inside { 1.0 / 1.5 } else { 1.5 };
        let mut k = mf(Distribution::Ggx, 0.2, 0.2, eta, MicrofacetMode::Both);
        if let LobeKind::Microfacet { n: ln, .. } = &mut k {
            *ln = n;
        }
        (vec![lobe(k)], false)
    };
    let n = 100_000;
    let mut total = 0.0f64;
    for _ in 0..n {
        if let Some((_, w)) = slab_walk(&rough, -view(0.0), &mut rng) {
            total += f64::from(w.x);
        }
    }
    let e = total / n as f64;
    assert!(e < 1.01 && e > 0.9, "rough slab R + T = {e}");
}

#[test]
fn lobe_selection_follows_weight_times_albedo() {
    let wo = view(30.0);
    let lobes = [
        Lobe {
            weight: Vec3::new(0.2, 0.3, 0.1),
            kind: LobeKind::Diffuse { n: N },
        },
        Lobe {
            weight: Vec3::splat(0.5),
            kind: LobeKind::Translucent { n: N * 3.0 },
        },
        Lobe {
            weight: Vec3::ONE,
            kind: LobeKind::Reflection { n: N, eta: 1.5 },
        },
    ];
    let b = Bsdf::new(&lobes, N, wo);
    let scores: Vec<f32> = lobes
        .iter()
        .map(|l| l.expected(wo.z).element_sum())
        .collect();
    let total: f32 = scores.iter().sum();
    let probs = b.selection_probabilities();
    for (p, s) in probs.iter().zip(&scores) {
        assert!((p - s / total).abs() < 1e-5, "{probs:?} vs {scores:?}");
    }
    // Empirically: 1M draws, σ ≤ 0.05%; 0.25% is 5σ.
    let mut rng = Pcg::new(12);
    let mut counts = [0usize; 3];
    let n = 1_000_000;
    for _ in 0..n {
        let s = b.sample(wo, rng.u3()).unwrap();
        counts[match s.kind {
            SampleKind::Diffuse => 0,
            SampleKind::DiffuseTransmission => 1,
            SampleKind::Reflection => 2,
            k => panic!("{k:?}"),
        }] += 1;
    }
    for (c, p) in counts.iter().zip(&probs) {
        assert!(
            (*c as f32 / n as f32 - p).abs() < 0.0025,
            "{counts:?} vs {probs:?}"
        );
    }
}

#[test]
fn mixture_eval_is_the_sum_of_single_lobe_evals() {
    let mut rng = Pcg::new(13);
    let all = smooth_lobes();
    let lobes: Vec<Lobe> = all
        .iter()
        .enumerate()
        .map(|(i, (_, k))| Lobe {
            weight: Vec3::new(0.1 + 0.05 * i as f32, 0.2, 0.05 * (i % 3) as f32 + 0.01),
            kind: *k,
        })
        .collect();
    for _ in 0..300 {
        let wo = {
            let v = rng.sphere();
            Vec3::new(v.x, v.y, v.z.abs().max(0.01)).normalize()
        };
        let wi = rng.sphere();
        let b = Bsdf::new(&lobes, N, wo);
        let probs = b.selection_probabilities();
        let (f, pdf) = b.eval(wo, wi);
        let (mut fs, mut ps) = (Vec3::ZERO, 0.0);
        for (l, p) in lobes.iter().zip(&probs) {
            let (f1, p1) = Bsdf::new(&[*l], N, wo).eval(wo, wi);
            // A single unit-weight lobe is selected with probability 1: its eval is f·w.
            fs += f1;
            ps += p * p1;
        }
        assert!(
            (f - fs).abs().max_element() <= 1e-4 * fs.max_element() + 1e-7,
            "{f} vs {fs}"
        );
        assert!((pdf - ps).abs() <= 1e-4 * ps + 1e-7, "{pdf} vs {ps}");
    }
}

#[test]
fn degenerate_inputs_are_handled() {
    let mut rng = Pcg::new(14);
    // Zero-length and NaN normals fall back to ng; a normal opposite to ng is turned over.
    for n in [Vec3::ZERO, Vec3::NAN, -N, N * 1e-30, N * 1e30] {
        let b = Bsdf::new(&[lobe(LobeKind::Diffuse { n })], N, view(20.0));
        let (f, pdf) = b.eval(view(20.0), view(50.0));
        let cos = view(50.0).z;
        assert!((pdf - cos / PI).abs() < 1e-5, "{n}: pdf {pdf}");
        assert!((f.x - cos / PI).abs() < 1e-5, "{n}: f {f}");
    }
    // wo exactly along the normal, degenerate tangents, alpha 0 and 1, eta 0/1/huge.
    let kinds = [
        mf(Distribution::Ggx, 0.3, 0.6, 1.5, MicrofacetMode::Both),
        mf(Distribution::Ggx, 1.0, 1.0, 1.0, MicrofacetMode::Both),
        mf(Distribution::Ggx, 0.0, 0.5, 1.0, MicrofacetMode::Refract),
        mf(Distribution::Beckmann, 1.0, 0.0, 1e30, MicrofacetMode::Both),
        mf(Distribution::Ggx, 0.3, 0.3, 0.0, MicrofacetMode::Both),
        LobeKind::Microfacet {
            distribution: Distribution::Ggx,
            n: N,
            u: N,
            alpha_x: 0.2,
            alpha_y: 0.7,
            eta: 1.5,
            mode: MicrofacetMode::Reflect,
        },
        LobeKind::Ward {
            n: N,
            t: Vec3::ZERO,
            ax: 0.2,
            ay: 0.4,
        },
    ];
    for kind in kinds {
        for wo in [N, view(89.999), view(90.0)] {
            let b = single(kind, wo);
            for _ in 0..2_000 {
                if let Some(s) = b.sample(wo, rng.u3()) {
                    check_sample(&s);
                }
                let (f, pdf) = b.eval(wo, rng.sphere());
                assert!(f.is_finite() && f.min_element() >= 0.0 && pdf.is_finite() && pdf >= 0.0);
            }
        }
    }
    // eta exactly 1: a smooth or rough "interface" that does not bend passes light straight
    // through with weight 1 (no Fresnel reflection at all).
    for alpha in [0.0, 0.4] {
        let wo = view(40.0);
        let b = single(
            mf(Distribution::Ggx, alpha, alpha, 1.0, MicrofacetMode::Both),
            wo,
        );
        for _ in 0..100 {
            let s = b.sample(wo, rng.u3()).unwrap();
            assert!(s.delta && s.kind == SampleKind::Refraction);
            assert!((s.wi + wo).length() < 1e-6);
            assert!((s.weight - Vec3::ONE).abs().max_element() < 1e-5);
        }
    }
    // Empty and black inputs.
    assert!(Bsdf::new(&[], N, N).is_empty());
    let black = Lobe {
        weight: Vec3::ZERO,
        kind: LobeKind::Diffuse { n: N },
    };
    assert!(Bsdf::new(&[black], N, N).is_empty());
}

fn check_sample(s: &BsdfSample) {
    assert!(
        s.wi.is_finite() && (s.wi.length() - 1.0).abs() < 1e-3,
        "wi {:?}",
        s.wi
    );
    assert!(
        s.weight.is_finite() && s.weight.min_element() >= 0.0,
        "weight {:?}",
        s.weight
    );
    assert!(s.pdf.is_finite() && s.pdf > 0.0, "pdf {}", s.pdf);
}

fn arb_f32() -> impl Strategy<Value = f32> {
    prop_oneof![
        Just(0.0f32),
        Just(1.0),
        Just(-1.0),
        Just(1e-9),
        Just(1e30),
        Just(f32::NAN),
        Just(f32::INFINITY),
        -2.0f32..4.0,
        0.0f32..1.0,
    ]
}

fn arb_vec() -> impl Strategy<Value = Vec3> {
    prop_oneof![
        Just(Vec3::ZERO),
        Just(Vec3::Z),
        Just(-Vec3::Z),
        Just(Vec3::X),
        (-1.0f32..1.0, -1.0f32..1.0, -1.0f32..1.0).prop_map(|(x, y, z)| Vec3::new(x, y, z)),
    ]
}

fn arb_dir() -> impl Strategy<Value = Vec3> {
    prop_oneof![
        Just(Vec3::Z),
        Just(Vec3::X),
        Just(Vec3::new(1.0, 0.0, 1e-7).normalize()),
        (-1.0f32..1.0, -1.0f32..1.0, -1.0f32..1.0)
            .prop_filter("non-zero", |(x, y, z)| x * x + y * y + z * z > 1e-6)
            .prop_map(|(x, y, z)| Vec3::new(x, y, z).normalize()),
    ]
}

fn arb_dist() -> impl Strategy<Value = Distribution> {
    prop_oneof![Just(Distribution::Ggx), Just(Distribution::Beckmann)]
}

fn arb_mode() -> impl Strategy<Value = MicrofacetMode> {
    prop_oneof![
        Just(MicrofacetMode::Reflect),
        Just(MicrofacetMode::Refract),
        Just(MicrofacetMode::Both)
    ]
}

fn arb_kind() -> impl Strategy<Value = LobeKind> {
    prop_oneof![
        arb_vec().prop_map(|n| LobeKind::Diffuse { n }),
        arb_vec().prop_map(|n| LobeKind::Translucent { n }),
        (arb_vec(), arb_f32(), any::<bool>()).prop_map(|(n, sigma, energy_compensation)| {
            LobeKind::OrenNayar {
                n,
                sigma,
                energy_compensation,
            }
        }),
        (arb_vec(), arb_f32()).prop_map(|(n, roughness)| LobeKind::Burley { n, roughness }),
        (arb_vec(), arb_f32()).prop_map(|(n, e)| LobeKind::Phong {
            n,
            exponent: e * 100.0
        }),
        (arb_vec(), arb_vec(), arb_f32(), arb_f32()).prop_map(|(n, t, ax, ay)| LobeKind::Ward {
            n,
            t,
            ax,
            ay
        }),
        (arb_vec(), arb_f32()).prop_map(|(n, eta)| LobeKind::Reflection { n, eta }),
        (arb_vec(), arb_f32()).prop_map(|(n, eta)| LobeKind::Refraction { n, eta }),
        (
            arb_dist(),
            arb_vec(),
            arb_vec(),
            arb_f32(),
            arb_f32(),
            arb_f32(),
            arb_mode()
        )
            .prop_map(|(distribution, n, u, alpha_x, alpha_y, eta, mode)| {
                LobeKind::Microfacet {
                    distribution,
                    n,
                    u,
                    alpha_x,
                    alpha_y,
                    eta,
                    mode,
                }
            }),
        (
            arb_dist(),
            arb_vec(),
            arb_vec(),
            arb_vec(),
            arb_f32(),
            arb_f32(),
            arb_f32()
        )
            .prop_map(|(distribution, n, u, tint, alpha_x, alpha_y, ior)| {
                LobeKind::Dielectric {
                    distribution,
                    n,
                    u,
                    reflection_tint: tint.abs(),
                    transmission_tint: Vec3::new(tint.y, tint.z, tint.x),
                    alpha_x,
                    alpha_y,
                    ior,
                    thin_film: ThinFilm::default(),
                }
            }),
        (
            arb_dist(),
            arb_vec(),
            arb_f32(),
            arb_f32(),
            arb_vec(),
            arb_vec()
        )
            .prop_map(|(distribution, n, alpha_x, alpha_y, ior, extinction)| {
                LobeKind::Conductor {
                    distribution,
                    n,
                    u: Vec3::X,
                    alpha_x,
                    alpha_y,
                    ior: ior * 3.0,
                    extinction: extinction * 4.0,
                    thin_film: ThinFilm::default(),
                }
            }),
        (
            arb_dist(),
            arb_vec(),
            arb_vec(),
            arb_f32(),
            arb_f32(),
            arb_f32()
        )
            .prop_map(|(distribution, n, tint, alpha_x, f0, exponent)| {
                LobeKind::GeneralizedSchlick {
                    distribution,
                    n,
                    u: Vec3::Y,
                    reflection_tint: tint.abs(),
                    transmission_tint: tint,
                    alpha_x,
                    alpha_y: alpha_x * 0.5,
                    f0: Vec3::splat(f0),
                    f90: Vec3::ONE,
                    exponent: exponent * 5.0,
                    thin_film: ThinFilm::default(),
                }
            }),
        (arb_vec(), arb_f32()).prop_map(|(n, roughness)| LobeKind::Sheen { n, roughness }),
    ]
}

fn arb_lobe() -> impl Strategy<Value = Lobe> {
    (arb_vec(), arb_kind()).prop_map(|(w, kind)| Lobe {
        weight: w.abs() * 2.0,
        kind,
    })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(3000))]

    #[test]
    fn never_nan_inf_or_negative(
        lobes in proptest::collection::vec(arb_lobe(), 1..4),
        ng in arb_dir(),
        wo in arb_dir(),
        wi in arb_dir(),
        u in (0.0f32..1.0, 0.0f32..1.0, 0.0f32..1.0),
        backfacing in any::<bool>(),
    ) {
        // The caller guarantees ng faces wo; the Bsdf flips a wrong one, so both are tried.
        let b = Bsdf::with_backfacing(&lobes, ng, wo, backfacing);
        let (f, pdf) = b.eval(wo, wi);
        prop_assert!(f.is_finite() && f.min_element() >= 0.0, "f = {f}");
        prop_assert!(pdf.is_finite() && pdf >= 0.0, "pdf = {pdf}");
        for uu in [[u.0, u.1, u.2], [0.0, 0.0, 0.0], [0.99999994, 0.99999994, 0.99999994]] {
            if let Some(s) = b.sample(wo, uu) {
                prop_assert!(s.wi.is_finite() && (s.wi.length() - 1.0).abs() < 1e-3, "wi {:?}", s.wi);
                prop_assert!(s.weight.is_finite() && s.weight.min_element() >= 0.0, "weight {:?}", s.weight);
                prop_assert!(s.pdf.is_finite() && s.pdf > 0.0, "pdf {}", s.pdf);
            }
        }
    }
}
