//! The path loop of one camera sample.

use std::sync::Arc;

use glam::{DVec3, Vec3};
use nodal_shadevm::vm::ray;

use super::rng::Rng;
use super::settings::Strategy;
use super::shade::{FirstShade, PointDiffs, ThreadShading};
use super::{LightSource, MAX_GROUPS, ShadingScene};
use crate::accel::{Hit, Ray};
use crate::bsdf::{Bsdf, RayDepth, SampleKind};
use crate::camera::CameraRay;

/// What one camera sample brings back.
#[derive(Clone, Debug, Default)]
pub struct PathResult {
    /// Radiance along the camera ray (`Ci`).
    pub radiance: Vec3,
    pub alpha: f32,
    /// `outputvariable` AOVs of the first hit, weighted.
    pub aovs: Vec<(Arc<str>, Vec3)>,
    /// The sample came out non-finite and was replaced by black.
    pub discarded: bool,
    /// Radiance from the lights of each light group (see `LightGroups`).
    pub groups: [Vec3; MAX_GROUPS],
}

/// Adds a contribution to the radiance and to the groups of its light.
fn credit(radiance: &mut Vec3, groups: &mut [Vec3; MAX_GROUPS], mask: u8, c: Vec3) {
    *radiance += c;
    if mask != 0 {
        for (g, v) in groups.iter_mut().enumerate() {
            if mask & (1 << g) != 0 {
                *v += c;
            }
        }
    }
}

/// No path scatters more often than this, whatever the depth limits say.
const MAX_BOUNCES: u32 = 1024;

/// Power heuristic (β = 2) for `n_a` samples of pdf `a` against `n_b` of pdf `b`.
fn power(a: f32, n_a: f32, b: f32, n_b: f32) -> f32 {
    let (x, y) = (a * n_a, b * n_b);
    let (x2, y2) = (x * x, y * y);
    if x2 + y2 > 0.0 && (x2 + y2).is_finite() {
        x2 / (x2 + y2)
    } else if y <= 0.0 {
        1.0
    } else {
        0.0
    }
}

/// The weight of a sample of strategy `a` (light when `light`), given the strategy set.
fn weight(strategy: Strategy, light: bool, a: f32, n_a: f32, b: f32, n_b: f32) -> f32 {
    match (strategy, light) {
        (Strategy::Mis, _) => power(a, n_a, b, n_b),
        (Strategy::Light, true) | (Strategy::Bsdf, false) => 1.0,
        (Strategy::Light, false) | (Strategy::Bsdf, true) => 0.0,
    }
}

fn lum(c: Vec3) -> f32 {
    c.dot(Vec3::new(0.2126, 0.7152, 0.0722))
}

/// Clamps an indirect contribution's luminance (`clamp.indirect`; ≤ 0 is off).
fn clamped(c: Vec3, limit: f32, indirect: bool) -> Vec3 {
    if !indirect || limit <= 0.0 {
        return c;
    }
    let l = lum(c);
    if l > limit { c * (limit / l) } else { c }
}

fn ray_bits(kind: SampleKind) -> u32 {
    match kind {
        SampleKind::Diffuse | SampleKind::DiffuseTransmission => ray::DIFFUSE,
        SampleKind::Glossy => ray::GLOSSY | ray::REFLECTION,
        SampleKind::Reflection => ray::REFLECTION,
        SampleKind::GlossyTransmission | SampleKind::Refraction => ray::REFRACTION,
    }
}

/// The shadow ray of a light sample: from the spawned origin (off the surface toward the
/// light) to just short of the light point. The margin covers the f32 error of hitting
/// the light's own triangle: 32 ulps of its coordinates plus 10⁻⁵ of the distance.
fn shadow_ray(hit: &Hit, ls: &super::lights::LightSample) -> Ray {
    let o = hit.spawn_origin(ls.wi.as_dvec3());
    match ls.point {
        Some(p) => {
            let d = p - o;
            let len = d.length();
            let margin = len * 1e-5 + p.abs().max_element() * 4e-6;
            Ray {
                origin: o,
                dir: d / len.max(f64::MIN_POSITIVE),
                tmin: 0.0,
                tmax: (len - margin).max(0.0),
            }
        }
        None => Ray {
            origin: o,
            dir: ls.wi.as_dvec3(),
            tmin: 0.0,
            tmax: f64::INFINITY,
        },
    }
}

/// Where the camera ray's neighbours meet the hit's tangent plane.
pub(crate) fn camera_diffs(cr: &CameraRay, hit: &Hit) -> Option<PointDiffs> {
    let n = hit.ng_world;
    let p = hit.p_world;
    let at = |o: DVec3, d: DVec3| -> Option<DVec3> {
        let den = n.dot(d);
        if den.abs() < 1e-12 {
            return None;
        }
        let t = n.dot(p - o) / den;
        t.is_finite().then(|| o + d * t - p)
    };
    Some(PointDiffs {
        dpdx: at(cr.origin + cr.dx.origin, cr.direction + cr.dx.direction)?,
        dpdy: at(cr.origin + cr.dy.origin, cr.direction + cr.dy.direction)?,
    })
}

/// Traces the path of camera ray `cr`, whose closest hit for camera rays the caller has
/// traced already (`first_hit`: the surface of what `Scene::intersect_masked` of the ray
/// with `ray::CAMERA` returns), so that a camera ray is traced once for every layer, and
/// can be traced with others (`Scene::intersect_stream`).
///
/// `first_shade`: the first hit already shaded (`ThreadShading::shade_camera_hits`), when
/// it was.
pub fn trace_path(
    scene: &ShadingScene<'_>,
    th: &mut ThreadShading,
    bsdf: &mut Bsdf,
    cr: &CameraRay,
    first_hit: Option<Hit>,
    mut first_shade: Option<&mut FirstShade>,
    rng: &mut Rng,
) -> PathResult {
    let s = &scene.settings;
    let mut out = PathResult::default();
    let mut r = Ray {
        origin: cr.origin,
        dir: cr.direction,
        tmin: cr.tmin,
        tmax: cr.tmax,
    };
    let mut raytype = ray::CAMERA;
    // The source group of the surface the ray leaves (visibility overrides); the camera
    // has none.
    let mut source = 0u32;
    let mut throughput = Vec3::ONE;
    let mut radiance = Vec3::ZERO;
    let mut groups = [Vec3::ZERO; MAX_GROUPS];
    // The pdf of the sampling that produced the current ray; `None` after a delta or the
    // camera (its emission is then counted in full).
    let mut prev_pdf: Option<f32> = None;
    // Light samples taken at the vertex `prev_pdf` belongs to (MIS counts them).
    let mut prev_lights = 1.0f32;
    let mut prev_point = cr.origin;
    let (mut diffuse, mut reflection, mut refraction) = (0u32, 0u32, 0u32);
    let mut bounces = 0u32;
    let mut passes = 0u32;
    // Until the camera ray stops at a surface it does not pass through.
    let mut first = true;
    let mut camera_hit = Some(first_hit);
    loop {
        let from_camera = camera_hit.is_some();
        let hit = match camera_hit.take() {
            Some(h) => h,
            None => scene
                .accel
                .intersect_masked(&r, raytype | source)
                .map(|h| h.surface()),
        };
        let dir = r.dir.normalize_or_zero().as_vec3();
        let Some(hit) = hit else {
            // The ray sees every environment whose cone holds it; each is a light of its
            // own for next-event estimation, so each is weighed by its own pdf.
            let bsdf_counts = prev_pdf.is_none() || s.strategy != Strategy::Light;
            if bsdf_counts {
                let (rad, grp) = (&mut radiance, &mut groups);
                let lights = scene.lights;
                lights.env_radiance(scene, th, dir, raytype, &mut |i, le| {
                    let w = prev_pdf.map_or(1.0, |p| {
                        weight(
                            s.strategy,
                            false,
                            p,
                            1.0,
                            lights.env_pdf(i, dir),
                            prev_lights,
                        )
                    });
                    if w > 0.0 {
                        let c = clamped(throughput * le * w, s.clamp_indirect, bounces > 0);
                        credit(rad, grp, scene.groups.mask(LightSource::Env(i)), c);
                    }
                });
            }
            break;
        };
        let Some(inst) = scene.instances[hit.instance as usize].as_ref() else {
            break;
        };
        if first && inst.matte {
            // A holdout: it cuts the alpha and shows nothing.
            break;
        }
        let pre = if from_camera {
            first_shade.take().and_then(|f| Some((f.sp?, &mut f.flat)))
        } else {
            None
        };
        let sp = match pre {
            Some((sp, flat)) => {
                std::mem::swap(&mut th.flat, flat);
                sp
            }
            None => {
                let diffs = if first { camera_diffs(cr, &hit) } else { None };
                th.shade(
                    scene,
                    inst.material_at(hit.triangle),
                    &hit,
                    dir,
                    diffs,
                    raytype,
                    false,
                )
            }
        };
        let flat = &th.flat;
        if inst.emissive_at(hit.triangle) && flat.emission != Vec3::ZERO {
            let w = prev_pdf.map_or(1.0, |p| {
                let pl = scene.lights.triangle_pdf(
                    hit.instance,
                    hit.triangle,
                    prev_point,
                    hit.p_world,
                    sp.ng,
                );
                weight(s.strategy, false, p, 1.0, pl, prev_lights)
            });
            let c = clamped(
                throughput * flat.emission * w,
                s.clamp_indirect,
                bounces > 0,
            );
            let mask = scene.groups.mask(LightSource::Instance(hit.instance));
            credit(&mut radiance, &mut groups, mask, c);
        }
        // Transparency passes the ray on unchanged, chosen stochastically.
        let t = flat.transparency.clamp(Vec3::ZERO, Vec3::ONE);
        let pass = (t.x + t.y + t.z) / 3.0;
        if pass > 0.0 {
            if rng.uniform() < pass {
                throughput *= t / pass;
                passes += 1;
                if passes > 64 {
                    break;
                }
                r = hit.spawn_ray(r.dir);
                continue;
            }
            throughput /= 1.0 - pass;
        }
        if first {
            // Coverage: an estimate of 1 − Π(transparency) over the surfaces passed, less
            // what a holdout closure takes.
            let holdout = (flat.holdout.x + flat.holdout.y + flat.holdout.z) / 3.0;
            out.alpha = 1.0 - holdout.clamp(0.0, 1.0);
            out.aovs = flat.aovs.clone();
            first = false;
        }
        if diffuse > s.depths.diffuse
            || reflection > s.depths.reflection
            || refraction > s.depths.refraction
        {
            break;
        }
        let wo = -dir;
        bsdf.rebuild(&th.flat.lobes, sp.ng, wo, sp.backfacing);
        if bsdf.is_empty() {
            break;
        }
        // Next-event estimation.
        let n_light = if bounces == 0 {
            s.shading_samples.max(1)
        } else {
            1
        };
        if !scene.lights.is_empty() && s.strategy != Strategy::Bsdf {
            let scale = throughput / n_light as f32;
            for _ in 0..n_light {
                let Some(ls) = scene.lights.sample(scene, th, hit.p_world, rng.next3()) else {
                    continue;
                };
                if ls.le == Vec3::ZERO || ls.pdf.is_nan() || ls.pdf <= 0.0 {
                    continue;
                }
                let (f, pb) = bsdf.eval(wo, ls.wi);
                if f == Vec3::ZERO {
                    continue;
                }
                let shadow = shadow_ray(&hit, &ls);
                if scene
                    .accel
                    .occluded_masked(&shadow, ray::SHADOW | inst.source)
                {
                    continue;
                }
                let w = if ls.delta {
                    1.0
                } else {
                    weight(s.strategy, true, ls.pdf, n_light as f32, pb, 1.0)
                };
                let c = clamped(
                    scale * f * ls.le * (w / ls.pdf),
                    s.clamp_indirect,
                    bounces > 0,
                );
                credit(&mut radiance, &mut groups, scene.groups.mask(ls.source), c);
            }
        }
        // Continue by BSDF sampling.
        let Some(bs) = bsdf.sample(wo, rng.next3()) else {
            break;
        };
        if bs.weight.max_element().is_nan() || bs.weight.max_element() <= 0.0 {
            break;
        }
        throughput *= bs.weight;
        let length = match bs.kind.depth() {
            RayDepth::Diffuse => {
                diffuse += 1;
                s.lengths.diffuse
            }
            RayDepth::Reflection => {
                reflection += 1;
                if s.lengths.reflection >= 0.0 {
                    s.lengths.reflection
                } else {
                    s.lengths.specular
                }
            }
            RayDepth::Refraction => {
                refraction += 1;
                if s.lengths.refraction >= 0.0 {
                    s.lengths.refraction
                } else {
                    s.lengths.specular
                }
            }
        };
        raytype = ray_bits(bs.kind);
        source = inst.source;
        // Light sampling at the next vertex is weighed against this sample's pdf, which
        // counts the camera vertex's extra light samples.
        prev_pdf = (!bs.delta).then_some(bs.pdf);
        prev_lights = n_light as f32;
        prev_point = hit.p_world;
        bounces += 1;
        // Roulette ends every path with probability; this bounds it outright.
        if bounces > MAX_BOUNCES {
            break;
        }
        if bounces > s.roulette_depth {
            let q = throughput.max_element().min(0.95);
            if q.is_nan() || q <= 0.0 || rng.uniform() >= q {
                break;
            }
            throughput /= q;
        }
        r = hit.spawn_ray(bs.wi.as_dvec3());
        if length > 0.0 {
            r.tmax = length;
        }
    }
    if radiance.is_finite() && groups.iter().all(|g| g.is_finite()) {
        out.radiance = radiance.max(Vec3::ZERO);
        out.groups = groups.map(|g| g.max(Vec3::ZERO));
    } else {
        out.discarded = true;
    }
    out
}
