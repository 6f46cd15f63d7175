//! Lights: NSI has no light nodes — any geometry whose material emits is a light, and
//! `environment` nodes are the infinite sphere (a cone of `angle` degrees around their +Z;
//! 0 is a directional light).
//!
//! Emissive triangles are sampled in proportion to area × the luminance of their emission
//! at the centroid (plus a floor of 5% of the mean, so a triangle whose centroid happens to
//! be dark is still sampled: the estimate stays unbiased). Environments are sampled
//! by their importance maps within their cone. One light source (the triangle set, or one
//! environment) is chosen per sample, uniformly; a sample counts its source's radiance
//! only, and its pdf is that source's, selection included ([`LightSet::triangle_pdf`],
//! [`LightSet::env_pdf`]), which is what MIS weighs a BSDF-sampled hit or escape with.

use std::sync::Arc;

use glam::{DVec3, Vec3};
use nodal_shadevm::oso::Opcode;
use nodal_shadevm::vm::{ShaderGroup, ray};

use super::ShadingScene;
use super::shade::{ThreadShading, triangle_world};

/// Whether a network can emit at all: it has a `closure` op making `emission` or
/// `uniform_edf`. Only such materials make their geometry a light.
pub fn may_emit(group: &ShaderGroup) -> bool {
    group.layers().iter().any(|l| {
        l.shader.code.iter().any(|op| {
            op.opcode == Opcode::Closure
                && op.args.iter().any(|a| {
                    matches!(
                        l.shader.symbol(*a).const_string(),
                        Some("emission" | "uniform_edf")
                    )
                })
        })
    })
}

#[derive(Clone, Debug)]
pub struct LightTriangle {
    pub instance: u32,
    pub triangle: u32,
    pub p0: DVec3,
    pub e1: DVec3,
    pub e2: DVec3,
    pub area: f64,
}

/// An environment light.
#[derive(Clone)]
pub struct EnvLight {
    pub group: Arc<ShaderGroup>,
    /// Unit +Z of the environment's transform: the cone's axis.
    pub axis: Vec3,
    /// cos of the half-angle; 1 for a directional light.
    pub cos_half: f32,
    pub solid_angle: f32,
    pub camera_visible: bool,
    pub instance_id: u32,
    /// Handles from `.root` to the environment, for light sets.
    pub path: std::sync::Arc<[nodal_nsi::NsiStr]>,
    /// Its radiance tabulated for importance sampling (built with the light set).
    pub map: Option<std::sync::Arc<super::envmap::EnvMap>>,
}

impl EnvLight {
    pub fn is_delta(&self) -> bool {
        self.solid_angle == 0.0
    }

    pub fn contains(&self, d: Vec3) -> bool {
        !self.is_delta() && d.dot(self.axis) >= self.cos_half
    }
}

#[derive(Clone, Default)]
pub struct LightSet {
    pub triangles: Vec<LightTriangle>,
    /// Normalised cumulative weights, `triangles.len() + 1` entries from 0 to 1.
    cdf: Vec<f32>,
    /// Per instance slot, the index of its first triangle in `triangles` (or `u32::MAX`).
    first: Vec<u32>,
    pub envs: Vec<EnvLight>,
}

/// Which light a contribution comes from, for light sets.
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub enum LightSource {
    /// An emissive instance (its slot).
    Instance(u32),
    /// An environment (its index in [`LightSet::envs`]).
    Env(usize),
}

/// A sampled light direction for next-event estimation.
pub struct LightSample {
    pub source: LightSource,
    pub wi: Vec3,
    /// The sampled point on a light; `None` for environments.
    pub point: Option<DVec3>,
    /// Distance to the light point (infinite for environments).
    pub dist: f64,
    /// Radiance arriving along `wi` (for a directional light: irradiance), before the
    /// shadow test.
    pub le: Vec3,
    /// Probability density of `wi` in solid angle, selection included; for a delta light,
    /// the selection probability alone.
    pub pdf: f32,
    pub delta: bool,
}

fn lum(c: Vec3) -> f32 {
    c.dot(Vec3::new(0.2126, 0.7152, 0.0722))
}

fn uniform_cone(u: [f32; 2], cos_max: f32) -> Vec3 {
    let cos = 1.0 - u[0] * (1.0 - cos_max);
    let sin = (1.0 - cos * cos).max(0.0).sqrt();
    let phi = std::f32::consts::TAU * u[1];
    Vec3::new(sin * phi.cos(), sin * phi.sin(), cos)
}

fn frame(axis: Vec3) -> (Vec3, Vec3) {
    let sign = 1.0f32.copysign(axis.z);
    let a = -1.0 / (sign + axis.z);
    let b = axis.x * axis.y * a;
    (
        Vec3::new(1.0 + sign * axis.x * axis.x * a, sign * b, -sign * axis.x),
        Vec3::new(b, sign + axis.y * axis.y * a, -axis.y),
    )
}

impl LightSet {
    /// Gathers the emissive triangles of `scene`'s instances (those whose material
    /// [`may_emit`]) and the environments.
    pub fn build(
        scene: &ShadingScene<'_>,
        envs: Vec<EnvLight>,
        th: &mut ThreadShading,
    ) -> LightSet {
        let mut envs = envs;
        for e in &mut envs {
            if !e.is_delta() && e.map.is_none() {
                let (t, b) = frame(e.axis);
                let group = e.group.clone();
                let map = super::envmap::EnvMap::build([t, b, e.axis], e.cos_half, |d| {
                    lum(th.shade_environment(scene, &group, d, ray::SHADOW))
                });
                e.map = Some(std::sync::Arc::new(map));
            }
        }
        let mut set = LightSet {
            envs,
            first: vec![u32::MAX; scene.instances.len()],
            ..LightSet::default()
        };
        let mut weights = Vec::new();
        for (i, inst) in scene.instances.iter().enumerate() {
            let Some(inst) = inst else { continue };
            if !inst.any_emissive() || inst.prepared.mesh.is_empty() {
                continue;
            }
            set.first[i] = set.triangles.len() as u32;
            for t in 0..inst.prepared.mesh.len() as u32 {
                let Some([a, b, c]) = triangle_world(scene, i as u32, t) else {
                    continue;
                };
                let (e1, e2) = (b - a, c - a);
                let area = 0.5 * e1.cross(e2).length();
                let n = e1.cross(e2).normalize_or_zero();
                let centroid = a + (e1 + e2) / 3.0;
                let hit =
                    crate::accel::Hit::synthetic(i as u32, t, 1.0 / 3.0, 1.0 / 3.0, centroid, n);
                // Every triangle of the instance has its slot (`triangle_pdf` indexes them
                // by number); those of a faceset that does not emit weigh nothing.
                let e = if inst.emissive_at(t) {
                    th.shade(
                        scene,
                        inst.material_at(t),
                        &hit,
                        -n.as_vec3(),
                        None,
                        ray::SHADOW,
                        true,
                    );
                    lum(th.light_flat.emission).max(0.0)
                } else {
                    0.0
                };
                set.triangles.push(LightTriangle {
                    instance: i as u32,
                    triangle: t,
                    p0: a,
                    e1,
                    e2,
                    area,
                });
                weights.push((
                    area,
                    if e.is_finite() { e } else { 0.0 },
                    inst.emissive_at(t),
                ));
            }
        }
        let emitting = || weights.iter().filter(|w| w.2);
        let total_area: f64 = emitting().map(|w| w.0).sum();
        let mean = if total_area > 0.0 {
            emitting().map(|w| w.0 * f64::from(w.1)).sum::<f64>() / total_area
        } else {
            0.0
        };
        let mut acc = 0.0f64;
        set.cdf.push(0.0);
        for &(area, e, emits) in &weights {
            // A floor under the estimate, for emission that varies over a triangle; none
            // for the faces of a faceset that does not emit.
            if emits {
                acc += area * (f64::from(e) + 0.05 * mean.max(1e-12));
            }
            set.cdf.push(acc as f32);
        }
        if acc > 0.0 && acc.is_finite() {
            for c in &mut set.cdf {
                *c = (f64::from(*c) / acc) as f32;
            }
        } else {
            set.triangles.clear();
            set.cdf = vec![0.0];
            set.first.fill(u32::MAX);
        }
        set
    }

    /// Light sources a sample chooses among: the triangle set (when there is one) and each
    /// environment.
    fn sources(&self) -> usize {
        usize::from(!self.triangles.is_empty()) + self.envs.len()
    }

    pub fn is_empty(&self) -> bool {
        self.sources() == 0
    }

    fn triangle_probability(&self, i: usize) -> f32 {
        (self.cdf[i + 1] - self.cdf[i]).max(0.0)
    }

    /// The solid-angle pdf with which [`sample`](Self::sample) picks the point `p` of
    /// triangle `triangle` of instance `instance`, seen from `from` (for MIS).
    pub fn triangle_pdf(
        &self,
        instance: u32,
        triangle: u32,
        from: DVec3,
        p: DVec3,
        ng: Vec3,
    ) -> f32 {
        let Some(&first) = self.first.get(instance as usize) else {
            return 0.0;
        };
        if first == u32::MAX {
            return 0.0;
        }
        let i = (first + triangle) as usize;
        let Some(t) = self.triangles.get(i) else {
            return 0.0;
        };
        if t.instance != instance || t.triangle != triangle || t.area <= 0.0 {
            return 0.0;
        }
        let d = p - from;
        let dist2 = d.length_squared();
        let cos = (ng.as_dvec3().dot(d) / dist2.sqrt()).abs();
        if cos <= 1e-8 {
            return 0.0;
        }
        let pa = self.triangle_probability(i) as f64 / t.area;
        (pa * dist2 / cos) as f32 / self.sources() as f32
    }

    /// The solid-angle pdf with which [`sample`](Self::sample) picks environment `index`
    /// and, within it, direction `d` (selection included; 0 outside its cone, and for a
    /// directional light, which no ray hits).
    ///
    /// Each environment is a light of its own: next-event estimation credits a sample of
    /// environment `i` with `i`'s radiance alone, divided by this pdf, so a ray escaping
    /// the scene weighs each environment it sees by its own pdf, never by the sum over the
    /// environments (that sum is the pdf of a sample that counted every environment's
    /// radiance).
    pub fn env_pdf(&self, index: usize, d: Vec3) -> f32 {
        let Some(e) = self.envs.get(index) else {
            return 0.0;
        };
        if !e.contains(d) {
            return 0.0;
        }
        let p = e.map.as_ref().map_or(1.0 / e.solid_angle, |m| m.pdf(d));
        p / self.sources().max(1) as f32
    }

    /// Each environment's radiance along `d`, given to `each(index, radiance)` (a camera ray
    /// only sees visible ones).
    pub fn env_radiance(
        &self,
        scene: &ShadingScene<'_>,
        th: &mut ThreadShading,
        d: Vec3,
        raytype: u32,
        each: &mut dyn FnMut(usize, Vec3),
    ) {
        for (i, e) in self.envs.iter().enumerate() {
            if e.contains(d) && (raytype != ray::CAMERA || e.camera_visible) {
                let le = th.shade_environment(scene, &e.group, d, raytype);
                if le != Vec3::ZERO {
                    each(i, le);
                }
            }
        }
    }

    /// Samples a light for a shading point at `from`.
    pub fn sample(
        &self,
        scene: &ShadingScene<'_>,
        th: &mut ThreadShading,
        from: DVec3,
        u: [f32; 3],
    ) -> Option<LightSample> {
        let n = self.sources();
        if n == 0 {
            return None;
        }
        let pick = ((u[0] * n as f32) as usize).min(n - 1);
        let select = 1.0 / n as f32;
        if !self.triangles.is_empty() && pick == 0 {
            return self.sample_triangle(scene, th, from, [u[1], u[2]], select);
        }
        let index = pick - usize::from(!self.triangles.is_empty());
        let e = &self.envs[index];
        if e.is_delta() {
            let le = th.shade_environment(scene, &e.group, e.axis, ray::SHADOW);
            return Some(LightSample {
                source: LightSource::Env(index),
                point: None,
                wi: e.axis,
                dist: f64::INFINITY,
                le,
                pdf: select,
                delta: true,
            });
        }
        let wi = match &e.map {
            Some(m) => m.sample([u[1], u[2]]).0,
            None => {
                let (t, b) = frame(e.axis);
                let l = uniform_cone([u[1], u[2]], e.cos_half);
                (t * l.x + b * l.y + e.axis * l.z).normalize_or_zero()
            }
        };
        let le = th.shade_environment(scene, &e.group, wi, ray::SHADOW);
        Some(LightSample {
            source: LightSource::Env(index),
            point: None,
            wi,
            dist: f64::INFINITY,
            le,
            pdf: self.env_pdf(index, wi),
            delta: false,
        })
    }

    fn sample_triangle(
        &self,
        scene: &ShadingScene<'_>,
        th: &mut ThreadShading,
        from: DVec3,
        u: [f32; 2],
        select: f32,
    ) -> Option<LightSample> {
        // Reuse the first coordinate: pick the triangle, then rescale within its interval.
        let x = u[0];
        let i = self
            .cdf
            .partition_point(|&c| c <= x)
            .saturating_sub(1)
            .min(self.triangles.len() - 1);
        let (lo, hi) = (self.cdf[i], self.cdf[i + 1]);
        let r = if hi > lo {
            ((x - lo) / (hi - lo)).clamp(0.0, 1.0)
        } else {
            0.5
        };
        let t = &self.triangles[i];
        let (mut a, mut b) = (f64::from(r), f64::from(u[1]));
        if a + b > 1.0 {
            (a, b) = (1.0 - a, 1.0 - b);
        }
        let p = t.p0 + t.e1 * a + t.e2 * b;
        let ng = t.e1.cross(t.e2).normalize_or_zero();
        let d = p - from;
        let dist = d.length();
        if dist.is_nan() || dist <= 0.0 || t.area <= 0.0 {
            return None;
        }
        let wi = (d / dist).as_vec3();
        let cos = ng.dot(d / dist).abs();
        if cos <= 1e-8 {
            return None;
        }
        let inst = scene.instances[t.instance as usize].as_ref()?;
        let hit = crate::accel::Hit::synthetic(t.instance, t.triangle, a as f32, b as f32, p, ng);
        th.shade(
            scene,
            inst.material_at(hit.triangle),
            &hit,
            wi,
            None,
            ray::SHADOW,
            true,
        );
        let pdf =
            (f64::from(self.triangle_probability(i)) / t.area * dist * dist / cos) as f32 * select;
        Some(LightSample {
            source: LightSource::Instance(t.instance),
            point: Some(p),
            wi,
            dist,
            le: th.light_flat.emission,
            pdf,
            delta: false,
        })
    }
}
