//! The renderer of one context: keeps BLAS and the TLAS across frames, driven by the
//! engine snapshot's revisions, and renders every view of a snapshot in parallel tiles.

use super::builtin::{Surface, eval};
use super::control::FrameControl;
use super::geometry::{Prepared, prepare};
use super::options::RenderOptions;
use super::params::i32_1;
use super::passes;
use super::sampler::{frame_seed, pixel_sample};
use super::shading::LayerSource;
use super::view::{ViewSetup, setup};
use crate::accel::{Blas, BuildQuality, Instance, Ray, Scene, TlasUpdate};
use crate::camera::CameraRay;
use crate::camera::PixelRect;
use crate::film::{Film, quantize};
use crate::mesh::shading_normal;
use glam::{DMat3, DMat4};
use nodal_engine::resolve::Value;
use nodal_engine::snapshot::{GeometryRecord, InstanceRecord, RenderSnapshot};
use nodal_nsi::{Code, Diagnostic, Level, Report, Values};
use rayon::prelude::*;
use std::collections::{HashMap, HashSet};
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::{Arc, Mutex};

struct GeometrySlot {
    slot: u32,
    revision: u64,
    points_revision: u64,
    topology_revision: u64,
    prepared: Arc<Prepared>,
}

#[derive(Clone)]
struct InstanceInfo {
    /// What it was made from: unchanged `Arc`s (the engine shares them between snapshots)
    /// mean an unchanged instance, which is then not recomputed.
    world: Arc<nodal_engine::xform::Motion>,
    attributes: Arc<nodal_engine::resolve::ResolvedSet>,
    slot: u32,
    transform: DMat4,
    /// Object-to-world for normals: the inverse transpose.
    normal: DMat3,
    /// `nodal_shadevm::vm::ray` bits of the ray types that see it (`visibility.*`), the
    /// scene's instance mask.
    visibility: u32,
    id: u32,
    object_id: u32,
    prepared: Arc<Prepared>,
}

/// What a view's samples read, decided once per view rather than per sample.
#[derive(Clone, Copy)]
struct ViewSampling<'a> {
    camera: &'a crate::camera::Camera,
    layers: &'a [crate::output::OutputLayer],
    kinds: &'a [LayerSource],
    layer_groups: &'a [Option<usize>],
    /// A layer takes the path tracer's `Ci` or an AOV.
    traced: bool,
    /// The camera ray's first hit is read: by a built-in or attribute layer, by the path
    /// tracer (which starts from it), or because nothing is shaded (then the first hit is
    /// all there is).
    first_hit: bool,
    /// A built-in layer reads what the hit's instance record holds (shading normal, `st`,
    /// ids): without one, a hit costs no read of that record (a cache miss per hit among
    /// many instances).
    details: bool,
    /// A built-in layer reads a normal: without one (and without `details`), a hit's
    /// surface is its point alone, with no normal to normalise.
    normals: bool,
    /// How the camera rays' first hits are traced, learnt over the frame's batches.
    traversal: &'a super::traversal::TraversalChoice,
}

/// Samples traced together in a bucket (`Renderer::sample_batch`): enough rays for the
/// interleaved traversal to keep its tracks busy, few enough to stay in cache.
const SAMPLE_BATCH: usize = 256;

/// Materials of fewer instructions are shaded one camera hit at a time (a Lambert of one
/// colour: batching cost 2% more instructions on `cubes.nsi`).
const BATCH_MIN_INSTRUCTIONS: usize = 16;

/// What the path tracer needs of a sample: the scene, the thread's state, the sample's
/// id, and the count of discarded samples.
type SampleShading<'s, 't> = (
    &'s crate::trace::ShadingScene<'s>,
    &'t mut TraceThread,
    SampleId,
    &'s AtomicU64,
);

/// A bucket's buffers for [`Renderer::sample_batch`], reused from batch to batch.
#[derive(Default)]
struct SampleScratch<'s> {
    cameras: Vec<CameraRay>,
    rays: Vec<Ray>,
    hits: Vec<Option<crate::accel::RayHit<'s>>>,
    /// Each sample's first hit with its surface, when something reads it.
    surfaces: Vec<Option<crate::accel::Hit>>,
    /// Camera hits to shade ahead, with their material's address (to gather them by it).
    pending: Vec<(usize, crate::trace::shade::CameraHit)>,
    /// Each sample's first hit, shaded ahead.
    first: Vec<crate::trace::shade::FirstShade>,
    /// One material's hits of `pending`.
    run: Vec<crate::trace::shade::CameraHit>,
}

/// A camera ray as the scene traces it.
fn scene_ray(cr: &CameraRay) -> Ray {
    Ray {
        origin: cr.origin,
        dir: cr.direction,
        tmin: cr.tmin,
        tmax: cr.tmax,
    }
}

/// What a frame's views share for shading.
struct FrameShading<'a> {
    on: bool,
    settings: crate::trace::TraceSettings,
    log: &'a FrameLog,
    discarded: &'a AtomicU64,
}

/// A colour into a layer of `out.len()` components: a scalar layer takes its luminance.
fn put_color(out: &mut [f32], c: glam::Vec3) {
    match out.len() {
        0 => {}
        1 => out[0] = super::shading::lum(c),
        n => {
            for (i, o) in out.iter_mut().enumerate().take(n.min(3)) {
                *o = c[i];
            }
        }
    }
}

/// Per-thread state of the path tracer.
struct TraceThread {
    th: crate::trace::ThreadShading,
    bsdf: crate::bsdf::Bsdf,
}

/// Where a sample comes from: pixel, sample index and frame seed (the path's random stream).
#[derive(Copy, Clone)]
struct SampleId {
    x: i32,
    y: i32,
    index: u32,
    seed: u32,
}

/// Shader messages of a frame, kept once each (a shader's printf runs at every shade; a
/// thousand different lines are plenty) and given to the report after the frame.
type Said = (HashSet<String>, Vec<(Level, Code, String)>);

#[derive(Default)]
struct FrameLog {
    said: Mutex<Said>,
}

impl crate::shading::ShaderLog for FrameLog {
    fn log(&self, kind: nodal_shadevm::vm::MessageKind, text: &str) {
        use nodal_shadevm::vm::MessageKind;
        let Ok(mut said) = self.said.lock() else {
            return;
        };
        if said.0.len() >= 1000 || !said.0.insert(text.to_string()) {
            return;
        }
        let (level, code) = match kind {
            MessageKind::Printf => (Level::Info, Code::RENDER_SETUP),
            MessageKind::Warning => (Level::Warning, Code::RENDER_SETUP),
            MessageKind::Error => (Level::Error, Code::RENDER_FAILED),
        };
        said.1
            .push((level, code, format!("shader: {}", text.trim_end())));
    }
}

impl FrameLog {
    fn flush(&self, report: &dyn Report) {
        if let Ok(mut said) = self.said.lock() {
            for (level, code, m) in said.1.drain(..) {
                report.report(Diagnostic::new(level, code, m));
            }
        }
    }
}

/// What a frame did, for tests, benchmarks and statistics.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct FrameReport {
    pub blas_built: usize,
    pub blas_refit: usize,
    pub tlas: Option<TlasUpdate>,
    pub views_rendered: usize,
    pub camera_rays: u64,
    /// The frame was stopped before it finished.
    pub stopped: bool,
    /// Shader networks compiled for this frame (new or changed) and reused from earlier
    /// frames; zero when no layer shades.
    pub shaders: crate::shading::ShaderStats,
}

/// A context's renderer. It never touches the ECS world: it reads snapshots.
pub struct Renderer {
    scene: Scene,
    geometries: HashMap<u64, GeometrySlot>,
    free_slots: Vec<u32>,
    next_slot: u32,
    instances: Vec<Option<InstanceInfo>>,
    /// Messages already given, so a problem is reported once, not every frame.
    said: HashSet<String>,
    /// Wall time per camera sample of the last frame: sizes the next progressive preview.
    seconds_per_sample: f64,
    pool: Option<(usize, Arc<rayon::ThreadPool>)>,
    shaders: crate::shading::ShaderCache,
    textures: Arc<nodal_shadevm::texture::TextureSystem>,
    /// The path tracer's view of the instances and lights, rebuilt by frames that shade.
    shade_instances: Vec<Option<crate::trace::ShadeInstance>>,
    /// By instance: the query-mask bits of its source group for visibility overrides.
    sources: Vec<u32>,
    lights: crate::trace::LightSet,
    /// Spaces of the nodes connected to shader parameters (the camera's are per view).
    spaces: crate::shading::Spaces,
    /// The snapshot the shading tables were made for.
    shaded_generation: Option<u64>,
    /// A check's renderer ([`Renderer::check`]): geometries get stand-in BLAS of a few
    /// triangles, enough for the TLAS to accept or reject their instances as a render's
    /// would, without building the whole BVH; every shader network is compiled, and a
    /// scene without views is no problem (a check may be of a part of a scene).
    checking: bool,
}

/// What a frame decides before its buckets, the same for a render and a check: options,
/// views (drivers made, none opened), whether a layer shades.
struct FramePlan {
    options: RenderOptions,
    views: Vec<(ViewSetup, bool)>,
    shades: bool,
    settings: crate::trace::TraceSettings,
}

/// Triangles of a check's stand-in BLAS: the first of the mesh's, or all of them when
/// none of those is traceable, so the stand-in is empty exactly when the mesh's BLAS is.
const STAND_IN_TRIANGLES: usize = 16;

impl Default for Renderer {
    fn default() -> Renderer {
        Renderer::new()
    }
}

/// `visibility` values are read loosely, as 3Delight does: a number is visible when not 0,
/// any string is visible.
pub(super) fn truthy(v: &Value) -> bool {
    match v {
        Value::Attr(a) => match a.first().values() {
            Values::I32(x) => x.first().is_none_or(|&x| x != 0),
            Values::I64(x) => x.first().is_none_or(|&x| x != 0),
            Values::F32(x) => x.first().is_none_or(|&x| x != 0.0),
            Values::F64(x) => x.first().is_none_or(|&x| x != 0.0),
            Values::String(_) | Values::Pointer(_) => true,
        },
        Value::Connected(_) | Value::Default => true,
    }
}

fn hash(s: &[u8]) -> u32 {
    s.iter().fold(0x811c_9dc5u32, |h, &b| {
        (h ^ u32::from(b)).wrapping_mul(0x0100_0193)
    })
}

impl Renderer {
    pub fn new() -> Renderer {
        Renderer {
            scene: Scene::new(BuildQuality::Fast),
            geometries: HashMap::new(),
            free_slots: Vec::new(),
            next_slot: 0,
            instances: Vec::new(),
            said: HashSet::new(),
            // Before any measurement: about a million samples a second.
            seconds_per_sample: 1e-6,
            pool: None,
            shaders: crate::shading::ShaderCache::new(),
            textures: Arc::new(nodal_shadevm::texture::TextureSystem::new(250 << 20)),
            shade_instances: Vec::new(),
            sources: Vec::new(),
            lights: crate::trace::LightSet::default(),
            spaces: crate::shading::Spaces::default(),
            shaded_generation: None,
            checking: false,
        }
    }

    fn say(&mut self, report: &dyn Report, level: Level, code: Code, message: String) {
        if self.said.insert(message.clone()) {
            report.report(Diagnostic::new(level, code, message));
        }
    }

    /// Brings BLAS and TLAS up to date with a snapshot: a new or re-topologised geometry
    /// gets a new BLAS, moved points a refit, an edit of other attributes (primvars) no BVH
    /// work; the TLAS follows the instances.
    fn update(
        &mut self,
        snap: &RenderSnapshot,
        quality: BuildQuality,
        report: &dyn Report,
        out: &mut FrameReport,
    ) {
        self.scene.set_quality(quality);
        if let Some(what) = moving(snap) {
            self.say(
                report,
                Level::Warning,
                Code::RENDER_UNSUPPORTED,
                format!(
                    "{what} has several time samples, but motion blur is not rendered yet: \
                     every object is placed at time 0"
                ),
            );
        }
        let mut slots = Vec::with_capacity(snap.geometries.len());
        let mut live = HashSet::new();
        for g in &snap.geometries {
            live.insert(g.key);
            slots.push(self.update_geometry(g, quality, report, out));
        }
        let gone: Vec<u64> = self
            .geometries
            .keys()
            .filter(|k| !live.contains(k))
            .copied()
            .collect();
        for k in gone {
            if let Some(s) = self.geometries.remove(&k) {
                self.scene.set_geometry(s.slot, None);
                self.free_slots.push(s.slot);
            }
        }
        for (i, inst) in snap.instances.iter().enumerate() {
            let old = self.instances.get(i).and_then(Option::as_ref);
            let unchanged = |o: &InstanceInfo, p: &(u32, Arc<Prepared>)| {
                o.slot == p.0
                    && Arc::ptr_eq(&o.prepared, &p.1)
                    && Arc::ptr_eq(&o.world, &inst.world)
                    && Arc::ptr_eq(&o.attributes, &inst.attributes)
                    && o.id == inst.id
            };
            if let (Some(o), Some(p)) = (old, &slots[inst.geometry])
                && unchanged(o, p)
            {
                // Kept as it is, TLAS entry included: after a small edit that is nearly
                // every instance, and cloning each record (three `Arc`s) cost more than
                // the edit.
                continue;
            }
            let info = slots[inst.geometry]
                .as_ref()
                .map(|p| self.instance_info(inst, &snap.geometries[inst.geometry], p));
            let same = match (self.instances.get(i).and_then(Option::as_ref), &info) {
                (Some(a), Some(b)) => {
                    a.slot == b.slot && a.transform == b.transform && a.visibility == b.visibility
                }
                (None, None) => true,
                _ => false,
            };
            if !same {
                let instance = info.as_ref().map(|b| Instance {
                    geometry: b.slot,
                    transform: b.transform,
                    mask: b.visibility,
                });
                self.scene.set_instance(i as u32, instance);
            }
            if i < self.instances.len() {
                self.instances[i] = info;
            } else {
                self.instances.push(info);
            }
        }
        for i in snap.instances.len()..self.instances.len() {
            self.scene.set_instance(i as u32, None);
        }
        self.instances.truncate(snap.instances.len());
        let overrides = super::overrides::overrides(snap);
        self.scene.set_overrides(overrides.masks);
        self.sources = overrides.source;
        let commit = self.scene.commit();
        if commit.rejected > 0 {
            self.say(report, Level::Warning, Code::RENDER_SETUP, format!("{} instance(s) cannot be traced (singular or non-finite matrices, or empty geometry) and are skipped", commit.rejected));
        }
        out.tlas = Some(commit.tlas);
    }

    fn update_geometry(
        &mut self,
        g: &GeometryRecord,
        quality: BuildQuality,
        report: &dyn Report,
        out: &mut FrameReport,
    ) -> Option<(u32, Arc<Prepared>)> {
        if let Some(s) = self.geometries.get(&g.key)
            && s.revision == g.revision
        {
            return Some((s.slot, s.prepared.clone()));
        }
        let (prepared, problems) = prepare(&g.decl, &g.attributes);
        if let Some(Values::String(s)) = g
            .attributes
            .get("subdivision.scheme")
            .map(|a| a.first().values())
            && s.first().is_some_and(|s| !s.is_empty())
        {
            self.say(
                report,
                Level::Warning,
                Code::RENDER_UNSUPPORTED,
                format!(
                    "{} \"{}\": subdivision ({}) is not applied yet; it renders as its polygons",
                    g.ty.name(),
                    g.handle,
                    s[0]
                ),
            );
        }
        for p in problems {
            self.say(
                report,
                Level::Warning,
                Code::INVALID_GEOMETRY,
                format!("{} \"{}\": {p}", g.ty.name(), g.handle),
            );
        }
        let Some(mut prepared) = prepared else {
            // Environments are lights, handled by the shading setup, not traced geometry.
            if g.ty == nodal_engine::NodeType::Environment {
                return None;
            }
            // Once per type: a scene of many particle systems says it once, not per node.
            if self
                .said
                .insert(format!("unsupported geometry type {}", g.ty.name()))
            {
                self.say(
                    report,
                    Level::Warning,
                    Code::RENDER_UNSUPPORTED,
                    format!(
                        "{} \"{}\": this geometry type is not rendered yet (nor is any other {} node)",
                        g.ty.name(),
                        g.handle,
                        g.ty.name()
                    ),
                );
            }
            return None;
        };
        let old = self.geometries.remove(&g.key);
        let slot = match &old {
            Some(s) => s.slot,
            None => self.free_slots.pop().unwrap_or_else(|| {
                self.next_slot += 1;
                self.next_slot - 1
            }),
        };
        match &old {
            Some(s) if s.topology_revision == g.topology_revision => {
                if s.points_revision != g.points_revision {
                    // Same topology: keep the old triangles (a moved concave face must not
                    // change its triangulation under a refit) and refit.
                    prepared.mesh = s.prepared.mesh.clone();
                    let refit = (self.scene.geometry_mut(slot))
                        .filter(|_| !self.checking)
                        .map(|b| b.refit(&prepared.positions));
                    match refit {
                        Some(Ok(_)) => out.blas_refit += 1,
                        _ => {
                            let blas = self.blas(&prepared, quality, out);
                            self.scene.set_geometry(slot, Some(blas));
                        }
                    }
                }
            }
            _ => {
                let blas = self.blas(&prepared, quality, out);
                self.scene.set_geometry(slot, Some(blas));
            }
        }
        let prepared = Arc::new(prepared);
        self.geometries.insert(
            g.key,
            GeometrySlot {
                slot,
                revision: g.revision,
                points_revision: g.points_revision,
                topology_revision: g.topology_revision,
                prepared: prepared.clone(),
            },
        );
        Some((slot, prepared))
    }

    /// The BLAS of a prepared geometry; a check's stand-in one ([`STAND_IN_TRIANGLES`]).
    fn blas(&self, prepared: &Prepared, quality: BuildQuality, out: &mut FrameReport) -> Arc<Blas> {
        let all = &prepared.mesh.triangles;
        if self.checking {
            let few = &all[..all.len().min(STAND_IN_TRIANGLES)];
            let blas = Blas::build(&prepared.positions, few, quality);
            if blas.bounds().is_some() || few.len() == all.len() {
                return Arc::new(blas);
            }
        }
        out.blas_built += 1;
        Arc::new(Blas::build(&prepared.positions, all, quality))
    }

    fn instance_info(
        &self,
        inst: &InstanceRecord,
        g: &GeometryRecord,
        (slot, prepared): &(u32, Arc<Prepared>),
    ) -> InstanceInfo {
        let transform = inst.world.at(0.0);
        let normal = DMat3::from_mat4(transform).inverse().transpose();
        InstanceInfo {
            world: inst.world.clone(),
            attributes: inst.attributes.clone(),
            slot: *slot,
            transform,
            normal,
            visibility: super::shading::visibility_mask(&inst.attributes),
            id: inst.id,
            object_id: hash(g.handle.as_bytes()),
            prepared: prepared.clone(),
        }
    }

    /// The built-ins of a camera ray's hit, from its surface `full` where the caller
    /// needed one; without `details`, those read from the instance record (`n`, `st`,
    /// ids) are left at the geometric normal and zeros, and without `full`, the normals
    /// are zero.
    fn surface(
        &self,
        hit: &crate::accel::RayHit<'_>,
        full: Option<&crate::accel::Hit>,
        camera: &crate::camera::Camera,
        details: bool,
    ) -> Surface {
        let Some(hit) = full else {
            let p = hit.point();
            return Surface {
                z: camera.depth(p),
                p,
                n: glam::DVec3::ZERO,
                ng: glam::DVec3::ZERO,
                p_camera: camera.point_to_camera(p),
                n_camera: glam::DVec3::ZERO,
                ng_camera: glam::DVec3::ZERO,
                st: [0.0; 2],
                uv: [hit.u, hit.v],
                object_id: 0,
                instance_id: 0,
            };
        };
        let info = if details {
            self.instances[hit.instance as usize].as_ref()
        } else {
            None
        };
        let mut n = hit.ng_world;
        let mut st = [0.0f32; 2];
        if let Some(info) = info {
            let p = &info.prepared;
            let tri = hit.triangle as usize;
            if let Some(nv) = p.n.as_ref().and_then(|v| v.view(&p.mesh))
                && let Some(sn) = shading_normal(&nv, &p.mesh, tri, hit.u, hit.v)
            {
                n = (info.normal * sn.as_dvec3()).normalize_or_zero();
            }
            if let Some(sv) = p.st.as_ref().and_then(|v| v.view(&p.mesh)) {
                sv.eval(&p.mesh, tri, hit.u, hit.v, &mut st);
            }
        }
        Surface {
            z: camera.depth(hit.p_world),
            p: hit.p_world,
            n,
            ng: hit.ng_world,
            p_camera: camera.point_to_camera(hit.p_world),
            n_camera: camera.normal_to_camera(n),
            ng_camera: camera.normal_to_camera(hit.ng_world),
            st,
            uv: [hit.u, hit.v],
            object_id: info.map_or(0, |i| i.object_id),
            instance_id: info.map_or(0, |i| i.id),
        }
    }

    /// Compiles the networks that changed, gives every instance its material (the default
    /// one when it has none, or its network is broken), and gathers the lights.
    fn prepare_shading(
        &mut self,
        snap: &RenderSnapshot,
        report: &dyn Report,
        settings: &crate::trace::TraceSettings,
    ) -> crate::shading::ShaderStats {
        // A frame of the same snapshot (another progressive pass, a restart) reuses it all.
        if self.shaded_generation == Some(snap.generation) {
            return crate::shading::ShaderStats {
                reused: snap.networks.len(),
                ..Default::default()
            };
        }
        self.shaded_generation = Some(snap.generation);
        let mut said = Vec::new();
        let stats = self.shaders.update(&snap.networks, &mut |m| said.push(m));
        for m in said {
            self.say(report, Level::Warning, Code::RENDER_SETUP, m);
        }
        if let Some(mb) = super::params::f64_1(&snap.global, "texturememory")
            && mb > 0.0
        {
            self.textures.set_max_bytes((mb * 1048576.0) as usize);
        }
        let default = self.shaders.default_material().clone();
        let material = |key: Option<u64>| -> Arc<nodal_shadevm::vm::ShaderGroup> {
            key.and_then(|k| self.shaders.group(k))
                .cloned()
                .unwrap_or_else(|| default.clone())
        };
        let mut table = Vec::with_capacity(self.instances.len());
        for (i, info) in self.instances.iter().enumerate() {
            table.push(info.as_ref().map(|info| {
                let mut s = super::shading::shade_instance(
                    (&info.prepared, info.transform, info.normal),
                    &snap.instances[i],
                    &material,
                );
                s.source = self.sources.get(i).copied().unwrap_or(0);
                s
            }));
        }
        self.shade_instances = table;
        self.spaces.nodes = snap
            .networks
            .iter()
            .flat_map(|n| &n.handles)
            .filter_map(|h| Some((h.handle.to_string(), h.world.as_ref()?.at(0.0).as_mat4())))
            .collect();
        let shaders = &self.shaders;
        let envs = super::shading::environments(snap, &mut |key| {
            key.and_then(|k| shaders.group(k)).cloned()
        });
        let mut th = crate::trace::ThreadShading::default();
        let empty = crate::trace::LightSet::default();
        let no_groups = crate::trace::LightGroups::default();
        let scene = crate::trace::ShadingScene {
            groups: &no_groups,
            accel: &self.scene,
            instances: &self.shade_instances,
            lights: &empty,
            settings: *settings,
            textures: &self.textures,
            spaces: &self.spaces,
            // Estimating light power runs emitters outside any view (no camera spaces);
            // what they say then is said again, properly, when the frame shades them.
            log: &crate::shading::services::Silent,
        };
        self.lights = crate::trace::LightSet::build(&scene, envs, &mut th);
        stats
    }

    /// Everything a frame does before its buckets, each problem said once: `.global`
    /// options, geometry (BLAS and TLAS), views (drivers made but not opened), shader
    /// networks compiled when a layer shades (always in a check), layers of unknown
    /// variables.
    fn plan(
        &mut self,
        snap: &RenderSnapshot,
        report: &dyn Report,
        out: &mut FrameReport,
    ) -> FramePlan {
        let mut warnings = Vec::new();
        let options = RenderOptions::decode(&snap.global, &mut |w| warnings.push(w));
        for w in warnings {
            self.say(report, Level::Warning, Code::RENDER_SETUP, w);
        }
        self.update(snap, options.bvh_quality, report, out);
        let mut views = Vec::new();
        for v in &snap.views {
            let mut warnings = Vec::new();
            match setup(v, options.bucket_size, &mut |w| warnings.push(w)) {
                Ok(s) => views.push((
                    s,
                    i32_1(&v.screen.attributes, "staticsamplingpattern").unwrap_or(0) != 0,
                )),
                Err(e) => warnings.push(e),
            }
            for w in warnings {
                self.say(report, Level::Warning, Code::RENDER_SETUP, w);
            }
        }
        for s in &snap.unviewed_screens {
            self.say(
                report,
                Level::Warning,
                Code::RENDER_SETUP,
                format!(
                    "screen \"{s}\" has output layers but no camera under .root; it is not rendered"
                ),
            );
        }
        if snap.views.is_empty() && !self.checking {
            self.say(
                report,
                Level::Warning,
                Code::NOTHING_TO_RENDER,
                "the scene has no camera with a screen connected under .root: nothing to render"
                    .into(),
            );
        }
        let shades = views
            .iter()
            .any(|(v, _)| v.layers.iter().any(|l| LayerSource::of(l).shades()));
        let settings = crate::trace::TraceSettings::decode(&snap.global);
        if shades || self.checking {
            out.shaders = self.prepare_shading(snap, report, &settings);
        }
        for (view, _) in &views {
            for l in &view.layers {
                if LayerSource::of(l) == LayerSource::Unknown {
                    self.say(
                        report,
                        Level::Warning,
                        Code::RENDER_UNSUPPORTED,
                        format!(
                            "output layer \"{}\" of {}: unknown built-in variable \"{}\"; \
                             it renders black",
                            l.name, view.name, l.variable_name
                        ),
                    );
                }
            }
        }
        FramePlan {
            options,
            views,
            shades,
            settings,
        }
    }

    /// Checks `snap` as [`Renderer::render`] would render it, without rendering: every
    /// problem a frame's preparation finds (options, geometry, time samples, views and
    /// their output chains, shader networks, light sets) goes to `report` with a render's
    /// text, once each. No output driver is opened, so no file is written, and the BVHs
    /// are stand-ins of a few triangles per geometry (the TLAS over them still rejects
    /// the instances a render would). Unlike a render, it compiles every shader network
    /// even when no layer shades, and a scene without a view (a part of a scene) is not
    /// warned about. What only tracing finds (shaders' messages at shades, non-finite
    /// samples) and what only opening finds (a driver's file that cannot be created, a
    /// film too large to allocate) is not said.
    pub fn check(snap: &RenderSnapshot, report: &dyn Report) -> FrameReport {
        let mut r = Renderer::new();
        r.checking = true;
        let mut out = FrameReport::default();
        let plan = r.plan(snap, report, &mut out);
        let log = FrameLog::default();
        for (view, _) in &plan.views {
            r.light_groups(&view.lightsets, plan.shades, &log);
        }
        log.flush(report);
        out
    }

    /// The light groups of a view's layers (`lightset`s), problems to `log`; none when
    /// nothing shades.
    fn light_groups(
        &self,
        lightsets: &[Vec<String>],
        shades: bool,
        log: &FrameLog,
    ) -> (crate::trace::LightGroups, Vec<Option<usize>>) {
        if !shades {
            return (
                crate::trace::LightGroups::default(),
                vec![None; lightsets.len()],
            );
        }
        super::shading::light_groups(
            lightsets,
            &self.shade_instances,
            &self.lights.envs,
            &mut |w| {
                crate::shading::ShaderLog::log(log, nodal_shadevm::vm::MessageKind::Warning, &w)
            },
        )
    }

    /// Renders every view of `snap` into its drivers. `progress(done, total)` is called as
    /// buckets finish.
    pub fn render(
        &mut self,
        snap: &RenderSnapshot,
        report: &dyn Report,
        progress: Option<&(dyn Fn(u64, u64) + Sync)>,
    ) -> FrameReport {
        self.render_controlled(snap, report, progress, &FrameControl::new())
    }

    /// [`Renderer::render`] that another thread can stop or suspend through `control`
    /// between buckets. A stopped frame still finishes its drivers (unrendered buckets
    /// are left empty) and sets [`FrameReport::stopped`].
    pub fn render_controlled(
        &mut self,
        snap: &RenderSnapshot,
        report: &dyn Report,
        progress: Option<&(dyn Fn(u64, u64) + Sync)>,
        control: &FrameControl,
    ) -> FrameReport {
        let mut out = FrameReport::default();
        let FramePlan {
            options,
            views,
            shades,
            settings,
        } = self.plan(snap, report, &mut out);
        let progress = progress.filter(|_| options.progress);
        // The pool lives across frames: starting threads for every frame of an
        // interactive session would cost more than a small frame.
        let cached = self
            .pool
            .as_ref()
            .filter(|(n, _)| *n == options.threads)
            .map(|(_, p)| p.clone());
        let built = match cached {
            Some(p) => Ok(p),
            None => rayon::ThreadPoolBuilder::new()
                .num_threads(options.threads)
                .build()
                .map(Arc::new),
        };
        let pool = match built {
            Ok(p) => {
                self.pool = Some((options.threads, p.clone()));
                p
            }
            Err(e) => {
                self.say(
                    report,
                    Level::Error,
                    Code::RENDER_FAILED,
                    format!("cannot start {} render threads: {e}", options.threads),
                );
                return out;
            }
        };
        let total: u64 = views
            .iter()
            .map(|(v, _)| {
                let passes = passes::sample_passes(v.screen.oversampling, control.is_progressive());
                (v.screen
                    .buckets(options.bucket_size, options.bucket_order)
                    .len()
                    * passes.len()) as u64
            })
            .sum();
        let log = FrameLog::default();
        let discarded = AtomicU64::new(0);
        let done = AtomicU64::new(0);
        let started = std::time::Instant::now();
        for (view, static_pattern) in views {
            let seed = frame_seed(control.frame().unwrap_or(options.frame), static_pattern);
            if control.is_stopped() {
                break;
            }
            let frame = FrameShading {
                on: shades,
                settings,
                log: &log,
                discarded: &discarded,
            };
            match self.render_view(
                view, seed, &options, &pool, &done, total, progress, control, &frame,
            ) {
                Ok(rays) => {
                    out.views_rendered += 1;
                    out.camera_rays += rays;
                }
                Err(e) => self.say(report, Level::Error, Code::RENDER_FAILED, e),
            }
        }
        log.flush(report);
        let lost = discarded.into_inner();
        if lost > 0 {
            self.say(
                report,
                Level::Warning,
                Code::RENDER_FAILED,
                format!("{lost} sample(s) were not finite and were discarded (rendered black)"),
            );
        }
        out.stopped = control.is_stopped();
        if out.camera_rays > 0 && !out.stopped {
            self.seconds_per_sample = started.elapsed().as_secs_f64() / out.camera_rays as f64;
        }
        out
    }

    /// The camera ray of sample `id` through `raster`, with differentials when a layer
    /// is path traced; its lens position (depth of field) is the sample's own.
    fn camera_ray(view: &ViewSampling<'_>, raster: glam::DVec2, id: SampleId) -> CameraRay {
        let lens = crate::camera::lens_sample(id.x, id.y, id.index, id.seed);
        view.camera
            .generate_ray_with_lens(raster, lens, view.traced)
    }

    /// Traces the camera ray through `raster` and hands each layer's values to `put`
    /// (see [`Renderer::shade_sample`]).
    fn sample(
        &self,
        view: &ViewSampling<'_>,
        raster: glam::DVec2,
        id: SampleId,
        shading: Option<SampleShading<'_, '_>>,
        values: &mut Vec<f32>,
        put: impl FnMut(usize, &[f32]),
    ) {
        let cr = Self::camera_ray(view, raster, id);
        let hit = if view.first_hit {
            (self.scene).intersect_masked(&scene_ray(&cr), nodal_shadevm::vm::ray::CAMERA)
        } else {
            None
        };
        let full = Self::full_surface(view, hit);
        self.shade_sample(view, &cr, hit, full, None, shading, values, put);
    }

    /// The full surface of a first hit, once, for the path tracer and the built-ins that
    /// read more than the point; `None` when nothing reads it.
    fn full_surface(
        view: &ViewSampling<'_>,
        hit: Option<crate::accel::RayHit<'_>>,
    ) -> Option<crate::accel::Hit> {
        let full = view.traced || view.details || view.normals;
        hit.filter(|_| full).map(|h| h.surface())
    }

    /// The samples at `rasters` (with their ids, for the path tracer's random numbers),
    /// their camera rays' first hits traced together (interleaved or one at a time, as
    /// `TraversalChoice` finds faster), each sample's values handed to `put` with its
    /// raster position.
    #[allow(clippy::too_many_arguments)]
    fn sample_batch<'s>(
        &'s self,
        view: &ViewSampling<'_>,
        samples: &[(glam::DVec2, SampleId)],
        shading: Option<(&crate::trace::ShadingScene<'_>, &AtomicU64)>,
        tt: &mut TraceThread,
        scratch: &mut SampleScratch<'s>,
        values: &mut Vec<f32>,
        mut put: impl FnMut(glam::DVec2, usize, &[f32]),
    ) {
        scratch.cameras.clear();
        (scratch.cameras).extend(samples.iter().map(|s| Self::camera_ray(view, s.0, s.1)));
        scratch.hits.clear();
        scratch.hits.resize(samples.len(), None);
        if view.first_hit {
            scratch.rays.clear();
            scratch.rays.extend(scratch.cameras.iter().map(scene_ray));
            let mask = nodal_shadevm::vm::ray::CAMERA;
            let stream = view.traversal.stream();
            let started = std::time::Instant::now();
            if stream {
                (self.scene).intersect_stream(&scratch.rays, mask, &mut scratch.hits);
            } else {
                for (r, h) in scratch.rays.iter().zip(&mut scratch.hits) {
                    *h = self.scene.intersect_masked(r, mask);
                }
            }
            let nanos = started.elapsed().as_nanos() as u64;
            view.traversal.record(stream, samples.len(), nanos);
        }
        scratch.surfaces.clear();
        (scratch.surfaces).extend(scratch.hits.iter().map(|h| Self::full_surface(view, *h)));
        let ahead = match shading {
            Some((sc, _)) if view.traced && sc.settings.batch_shading => {
                Self::shade_ahead(sc, tt, scratch);
                true
            }
            _ => false,
        };
        let SampleScratch {
            cameras,
            hits,
            surfaces,
            first,
            ..
        } = scratch;
        let all = samples
            .iter()
            .zip(cameras.iter())
            .zip(hits.iter())
            .zip(surfaces.iter());
        for (k, (((&(raster, id), cr), hit), surface)) in all.enumerate() {
            let sh = shading.map(|(sc, lost)| (sc, &mut *tt, id, lost));
            let pre = if ahead { first.get_mut(k) } else { None };
            let (hit, surface) = (*hit, *surface);
            self.shade_sample(view, cr, hit, surface, pre, sh, values, |li, v| {
                put(raster, li, v)
            });
        }
    }

    /// Shades the samples' camera hits ahead of their paths, gathered by material into
    /// batches (`ThreadShading::shade_camera_hits`), into `scratch.first`.
    fn shade_ahead(
        sc: &crate::trace::ShadingScene<'_>,
        tt: &mut TraceThread,
        scratch: &mut SampleScratch<'_>,
    ) {
        let n = scratch.cameras.len();
        scratch.first.resize_with(n, Default::default);
        for f in &mut scratch.first {
            f.sp = None;
        }
        scratch.pending.clear();
        for (k, (cr, hit)) in scratch.cameras.iter().zip(&scratch.surfaces).enumerate() {
            let Some(hit) = hit else { continue };
            let Some(inst) = sc
                .instances
                .get(hit.instance as usize)
                .and_then(|i| i.as_ref())
            else {
                continue;
            };
            // A holdout at the camera stops the path before any shading.
            if cr.is_cancelled() || inst.matte {
                continue;
            }
            let material = inst.material_at(hit.triangle);
            // A batch's fixed cost (gathering globals, resetting registers) outweighs what
            // it saves on a group this small: the path shades its hit alone.
            if material.instruction_count() < BATCH_MIN_INSTRUCTIONS {
                continue;
            }
            let group = Arc::as_ptr(material) as usize;
            let dir = cr.direction.normalize_or_zero().as_vec3();
            let diffs = crate::trace::path::camera_diffs(cr, hit);
            scratch.pending.push((group, (k, *hit, dir, diffs)));
        }
        // Stable: each material's hits stay in sample order.
        scratch.pending.sort_by_key(|p| p.0);
        let hits = &mut scratch.run;
        for run in scratch.pending.chunk_by(|a, b| a.0 == b.0) {
            let (_, (_, first_hit, ..)) = &run[0];
            let Some(inst) = sc.instances[first_hit.instance as usize].as_ref() else {
                continue;
            };
            let group = inst.material_at(first_hit.triangle);
            hits.clear();
            hits.extend(run.iter().map(|p| p.1));
            tt.th.shade_camera_hits(sc, group, hits, &mut scratch.first);
        }
    }

    /// Hands each layer's values of a camera ray to `put`: built-ins from its first hit
    /// `hit`, `Ci` and AOVs from the path tracer (when `shading`).
    #[allow(clippy::too_many_arguments)]
    fn shade_sample(
        &self,
        view: &ViewSampling<'_>,
        cr: &CameraRay,
        hit: Option<crate::accel::RayHit<'_>>,
        full: Option<crate::accel::Hit>,
        first_shade: Option<&mut crate::trace::shade::FirstShade>,
        shading: Option<SampleShading<'_, '_>>,
        values: &mut Vec<f32>,
        mut put: impl FnMut(usize, &[f32]),
    ) {
        let ViewSampling {
            camera,
            layers,
            kinds,
            layer_groups,
            traced,
            details,
            ..
        } = *view;
        let surface = hit.map(|h| self.surface(&h, full.as_ref(), camera, details));
        let mut path = None;
        let mut scene = None;
        if let Some((sc, t, id, lost)) = shading {
            scene = Some(sc);
            // A cancelled ray (outside a fisheye's circle) sees nothing, not even
            // the environment.
            if traced && !cr.is_cancelled() {
                let mut rng = crate::trace::rng::Rng::for_sample(id.x, id.y, id.index, id.seed);
                let r = crate::trace::trace_path(
                    sc,
                    &mut t.th,
                    &mut t.bsdf,
                    cr,
                    full,
                    first_shade,
                    &mut rng,
                );
                if r.discarded {
                    lost.fetch_add(1, Ordering::Relaxed);
                }
                path = Some(r);
            }
        }
        for (li, l) in layers.iter().enumerate() {
            let channels = l.channel_count();
            values.resize(channels, 0.0);
            let comps = l.layer_type.components().min(channels);
            let out = &mut values[..comps];
            out.fill(0.0);
            let mut covered = surface.is_some();
            match &kinds[li] {
                LayerSource::Builtin(b) => eval(*b, surface.as_ref(), out),
                LayerSource::Ci | LayerSource::Aov(_) => {
                    if let Some(p) = &path {
                        let c = match &kinds[li] {
                            LayerSource::Ci => match layer_groups[li] {
                                Some(g) => p.groups[g],
                                None => p.radiance,
                            },
                            LayerSource::Aov(name) => p
                                .aovs
                                .iter()
                                .find(|(n, _)| n == name)
                                .map_or(glam::Vec3::ZERO, |a| a.1),
                            _ => unreachable!(),
                        };
                        put_color(out, c);
                        covered = p.alpha > 0.0;
                    }
                }
                LayerSource::Attribute(name) => {
                    if let (Some(h), Some(sc)) = (&hit, scene) {
                        self.attribute_at(sc, h, name, out);
                    }
                }
                LayerSource::Unknown => {}
            }
            if l.with_alpha && channels > comps {
                values[comps] = match (&kinds[li], &path) {
                    (LayerSource::Ci | LayerSource::Aov(_), Some(p)) => p.alpha,
                    _ => {
                        if covered {
                            1.0
                        } else {
                            0.0
                        }
                    }
                };
            }
            put(li, values);
        }
    }

    /// Attribute `name` of what a camera ray hit (a primitive variable interpolated at the
    /// hit, else the instance's resolved attribute), as up to three floats.
    fn attribute_at(
        &self,
        sc: &crate::trace::ShadingScene<'_>,
        h: &crate::accel::RayHit<'_>,
        name: &str,
        out: &mut [f32],
    ) {
        use nodal_shadevm::vm::{AttrDest, Services, ShaderGlobals};
        let Some(inst) = sc
            .instances
            .get(h.instance as usize)
            .and_then(Option::as_ref)
        else {
            return;
        };
        let services = crate::shading::HitServices {
            prepared: Some(&inst.prepared),
            bary: crate::shading::Barycentric {
                triangle: h.triangle() as usize,
                u: h.u,
                v: h.v,
                ..Default::default()
            },
            attributes: Some(&inst.attributes),
            spaces: sc.spaces,
            textures: sc.textures,
            log: sc.log,
        };
        let mut v = [0.0f32; 3];
        let n = out.len().min(3);
        let found = services.get_attribute(
            &ShaderGlobals::default(),
            None,
            name,
            None,
            AttrDest::Float {
                base: nodal_shadevm::oso::BaseType::Color,
                value: &mut v[..n.max(1)],
                dx: None,
                dy: None,
            },
        );
        if found {
            out[..n].copy_from_slice(&v[..n]);
        }
    }

    #[allow(clippy::too_many_arguments)]
    fn render_view(
        &self,
        view: ViewSetup,
        seed: u32,
        options: &RenderOptions,
        pool: &rayon::ThreadPool,
        done: &AtomicU64,
        total: u64,
        progress: Option<&(dyn Fn(u64, u64) + Sync)>,
        control: &FrameControl,
        frame: &FrameShading<'_>,
    ) -> Result<u64, String> {
        let ViewSetup {
            name,
            camera,
            screen,
            layers,
            lightsets,
            drivers,
        } = view;
        let specs = layers.iter().map(|l| l.film_spec()).collect();
        let film =
            Mutex::new(Film::new(screen.data_window(), specs).map_err(|e| format!("{name}: {e}"))?);
        let drivers: Vec<Mutex<super::view::DriverSetup>> =
            drivers.into_iter().map(Mutex::new).collect();
        for d in &drivers {
            let mut d = d
                .lock()
                .map_err(|_| "a driver lock was poisoned".to_string())?;
            let desc = d.desc.clone();
            d.driver
                .open(&desc)
                .map_err(|e| format!("{name}: outputdriver \"{}\": {e}", d.handle))?;
        }
        let kinds: Vec<LayerSource> = layers.iter().map(LayerSource::of).collect();
        let mut spaces = self.spaces.clone();
        spaces.camera = ["camera", "screen", "NDC", "raster"]
            .into_iter()
            .filter_map(|n| Some((n, camera.space_to_world(n)?.as_mat4())))
            .collect();
        let (groups, layer_groups) = self.light_groups(&lightsets, frame.on, frame.log);
        let shading = frame.on.then(|| crate::trace::ShadingScene {
            groups: &groups,
            accel: &self.scene,
            instances: &self.shade_instances,
            lights: &self.lights,
            settings: frame.settings,
            textures: &self.textures,
            spaces: &spaces,
            log: frame.log,
        });
        let traversal = super::traversal::TraversalChoice::default();
        let traced = (kinds.iter()).any(|k| matches!(k, LayerSource::Ci | LayerSource::Aov(_)));
        let sampling = ViewSampling {
            camera: &camera,
            layers: &layers,
            kinds: &kinds,
            layer_groups: &layer_groups,
            traced,
            first_hit: !frame.on
                || traced
                || (kinds.iter())
                    .any(|k| matches!(k, LayerSource::Builtin(_) | LayerSource::Attribute(_))),
            details: (kinds.iter())
                .any(|k| matches!(k, LayerSource::Builtin(b) if b.reads_instance())),
            normals: (kinds.iter())
                .any(|k| matches!(k, LayerSource::Builtin(b) if b.reads_normal())),
            traversal: &traversal,
        };
        let thread = || TraceThread {
            th: crate::trace::ThreadShading::default(),
            bsdf: crate::bsdf::Bsdf::default(),
        };
        let buckets = screen.buckets(options.bucket_size, options.bucket_order);
        let rays = AtomicU64::new(0);
        let errors = Mutex::new(Vec::new());
        let updates = drivers
            .iter()
            .any(|d| d.lock().is_ok_and(|d| d.driver.takes_updates()));
        let write = |rect: PixelRect, data: &[crate::film::PixelData], last: bool| {
            for d in &drivers {
                let Ok(mut d) = d.lock() else { continue };
                if !last && !d.driver.takes_updates() {
                    continue;
                }
                let own: Vec<crate::film::PixelData> =
                    d.layers.iter().map(|&li| data[li].clone()).collect();
                if let Err(e) = d.driver.write(rect, &own)
                    && let Ok(mut errs) = errors.lock()
                {
                    errs.push(format!("{name}: outputdriver \"{}\": {e}", d.handle));
                }
            }
        };
        let quantized =
            |rect: PixelRect, values: &dyn Fn(usize) -> Vec<f32>| -> Vec<crate::film::PixelData> {
                layers
                    .iter()
                    .enumerate()
                    .map(|(li, l)| {
                        quantize(
                            l.format,
                            rect,
                            l.channel_count(),
                            &values(li),
                            l.dither(li as u32),
                        )
                    })
                    .collect()
            };
        let progressive = control.is_progressive();
        // A coarse first look, for the drivers that show updates, when a full-resolution
        // pass would take longer than an update should.
        let window = screen.data_window();
        let divider = if progressive && updates {
            passes::preview_divider(window.width(), window.height(), self.seconds_per_sample)
        } else {
            1
        };
        if divider > 1 {
            pool.install(|| {
                buckets.par_iter().for_each(|&rect| {
                    if !control.proceed() {
                        return;
                    }
                    let mut img: Vec<Vec<f32>> = layers
                        .iter()
                        .map(|l| vec![0.0; rect.area() as usize * l.channel_count()])
                        .collect();
                    let mut values = Vec::new();
                    let mut tt = thread();
                    let d = divider as i32;
                    let mut by = rect.y0.div_euclid(d) * d;
                    while by < rect.y1 {
                        let mut bx = rect.x0.div_euclid(d) * d;
                        while bx < rect.x1 {
                            let c = |v: i32, lo: i32, hi: i32| (v + d / 2).clamp(lo, hi - 1);
                            let raster = glam::DVec2::new(
                                f64::from(c(bx, rect.x0, rect.x1)) + 0.5,
                                f64::from(c(by, rect.y0, rect.y1)) + 0.5,
                            );
                            let id = SampleId {
                                x: bx,
                                y: by,
                                index: 0,
                                seed,
                            };
                            let sh = shading
                                .as_ref()
                                .map(|sc| (sc, &mut tt, id, frame.discarded));
                            self.sample(&sampling, raster, id, sh, &mut values, |li, v| {
                                let ch = v.len();
                                for y in by.max(rect.y0)..(by + d).min(rect.y1) {
                                    for x in bx.max(rect.x0)..(bx + d).min(rect.x1) {
                                        let i = ((y - rect.y0) * rect.width() as i32
                                            + (x - rect.x0))
                                            as usize
                                            * ch;
                                        img[li][i..i + ch].copy_from_slice(v);
                                    }
                                }
                            });
                            rays.fetch_add(1, Ordering::Relaxed);
                            bx += d;
                        }
                        by += d;
                    }
                    write(rect, &quantized(rect, &|li| img[li].clone()), false);
                });
            });
        }
        let passes = passes::sample_passes(screen.oversampling, progressive);
        for (pass, &(first, count)) in passes.iter().enumerate() {
            let last = pass + 1 == passes.len();
            pool.install(|| {
                buckets.par_iter().for_each(|&rect| {
                    if !control.proceed() {
                        return;
                    }
                    let mut tile = match film.lock() {
                        Ok(f) => f.tile(rect),
                        Err(_) => return,
                    };
                    let mut values = Vec::new();
                    let mut tt = thread();
                    let mut scratch = SampleScratch::default();
                    let mut batch = Vec::with_capacity(SAMPLE_BATCH);
                    let mut n = 0u64;
                    let sh = shading.as_ref().map(|sc| (sc, frame.discarded));
                    let samples = (tile.sample_region().pixels()).flat_map(|(x, y)| {
                        (first..first + count).map(move |i| {
                            let id = SampleId {
                                x,
                                y,
                                index: i,
                                seed,
                            };
                            (pixel_sample(x, y, i, seed), id)
                        })
                    });
                    let mut samples = samples.peekable();
                    while samples.peek().is_some() {
                        batch.clear();
                        batch.extend(samples.by_ref().take(SAMPLE_BATCH));
                        self.sample_batch(
                            &sampling,
                            &batch,
                            sh,
                            &mut tt,
                            &mut scratch,
                            &mut values,
                            |raster, li, v| tile.splat(li, raster, v),
                        );
                        n += batch.len() as u64;
                    }
                    rays.fetch_add(n, Ordering::Relaxed);
                    let data = {
                        let Ok(mut f) = film.lock() else { return };
                        f.merge(&tile);
                        (last || updates).then(|| quantized(rect, &|li| f.resolve(li, rect)))
                    };
                    if let Some(data) = data {
                        write(rect, &data, last);
                    }
                    let k = done.fetch_add(1, Ordering::Relaxed) + 1;
                    if let Some(p) = progress {
                        p(k, total);
                    }
                });
            });
            if control.is_stopped() {
                break;
            }
        }
        for d in &drivers {
            let Ok(mut d) = d.lock() else { continue };
            if let Err(e) = d.driver.finish() {
                return Err(format!("{name}: outputdriver \"{}\": {e}", d.handle));
            }
        }
        if let Some(e) = errors.into_inner().ok().and_then(|v| v.into_iter().next()) {
            return Err(e);
        }
        Ok(rays.into_inner())
    }
}

/// What moves in `snap` (a transform with time samples, or a geometry attribute with
/// several), for the warning that motion blur is not rendered: the first found.
fn moving(snap: &RenderSnapshot) -> Option<String> {
    use nodal_engine::attributes::Attr;
    if let Some(i) = snap
        .instances
        .iter()
        .find(|i| matches!(&*i.world, nodal_engine::xform::Motion::Samples(s) if s.len() > 1))
    {
        return Some(format!(
            "the placement of \"{}\"",
            i.path.last().map(|h| h.to_string()).unwrap_or_default()
        ));
    }
    snap.geometries.iter().find_map(|g| {
        g.attributes.0.iter().find_map(|(name, a)| {
            matches!(a, Attr::Samples(s) if s.len() > 1)
                .then(|| format!("attribute \"{name}\" of \"{}\"", g.handle))
        })
    })
}
