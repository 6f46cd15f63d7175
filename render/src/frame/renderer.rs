//! The renderer of one context: keeps BLAS and the TLAS across frames, driven by the
//! engine snapshot's revisions, and renders every view of a snapshot in parallel tiles.

use super::builtin::{Builtin, Surface, eval};
use super::control::FrameControl;
use super::geometry::{Prepared, prepare};
use super::options::RenderOptions;
use super::params::i32_1;
use super::passes;
use super::sampler::{frame_seed, pixel_sample};
use super::view::{ViewSetup, setup};
use crate::accel::{Blas, BuildQuality, Instance, Ray, Scene, TlasUpdate};
use crate::camera::PixelRect;
use crate::film::{Film, quantize};
use crate::mesh::shading_normal;
use crate::output::VariableSource;
use glam::{DMat3, DMat4};
use nodal_engine::resolve::{Value, effective};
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
    camera_visible: bool,
    id: u32,
    object_id: u32,
    prepared: Arc<Prepared>,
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
}

impl Default for Renderer {
    fn default() -> Renderer {
        Renderer::new()
    }
}

/// `visibility` values are read loosely, as 3Delight does: a number is visible when not 0,
/// any string is visible.
fn truthy(v: &Value) -> bool {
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
            let info = slots[inst.geometry].as_ref().map(|p| match old {
                Some(o)
                    if o.slot == p.0
                        && Arc::ptr_eq(&o.prepared, &p.1)
                        && Arc::ptr_eq(&o.world, &inst.world)
                        && Arc::ptr_eq(&o.attributes, &inst.attributes)
                        && o.id == inst.id =>
                {
                    o.clone()
                }
                _ => self.instance_info(inst, &snap.geometries[inst.geometry], p),
            });
            let same = match (self.instances.get(i).and_then(Option::as_ref), &info) {
                (Some(a), Some(b)) => a.slot == b.slot && a.transform == b.transform,
                (None, None) => true,
                _ => false,
            };
            if !same {
                let instance = info.as_ref().map(|b| Instance {
                    geometry: b.slot,
                    transform: b.transform,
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
        for p in problems {
            self.say(
                report,
                Level::Warning,
                Code::INVALID_GEOMETRY,
                format!("{} \"{}\": {p}", g.ty.name(), g.handle),
            );
        }
        let Some(mut prepared) = prepared else {
            self.say(
                report,
                Level::Warning,
                Code::RENDER_UNSUPPORTED,
                format!(
                    "{} \"{}\": this geometry type is not rendered yet",
                    g.ty.name(),
                    g.handle
                ),
            );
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
                    let refit = self
                        .scene
                        .geometry_mut(slot)
                        .map(|b| b.refit(&prepared.positions));
                    match refit {
                        Some(Ok(_)) => out.blas_refit += 1,
                        _ => {
                            self.scene.set_geometry(
                                slot,
                                Some(Arc::new(Blas::from_mesh(
                                    &prepared.positions,
                                    &prepared.mesh,
                                    quality,
                                ))),
                            );
                            out.blas_built += 1;
                        }
                    }
                }
            }
            _ => {
                self.scene.set_geometry(
                    slot,
                    Some(Arc::new(Blas::from_mesh(
                        &prepared.positions,
                        &prepared.mesh,
                        quality,
                    ))),
                );
                out.blas_built += 1;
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

    fn instance_info(
        &self,
        inst: &InstanceRecord,
        g: &GeometryRecord,
        (slot, prepared): &(u32, Arc<Prepared>),
    ) -> InstanceInfo {
        let transform = inst.world.at(0.0);
        let normal = DMat3::from_mat4(transform).inverse().transpose();
        let camera_visible =
            effective(&inst.attributes, "visibility.camera", &[]).is_none_or(|w| truthy(&w.value));
        InstanceInfo {
            world: inst.world.clone(),
            attributes: inst.attributes.clone(),
            slot: *slot,
            transform,
            normal,
            camera_visible,
            id: inst.id,
            object_id: hash(g.handle.as_bytes()),
            prepared: prepared.clone(),
        }
    }

    fn surface(&self, hit: &crate::accel::Hit, depth: f64) -> Surface {
        let info = self.instances[hit.instance as usize].as_ref();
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
            z: depth,
            p: hit.p_world,
            n,
            ng: hit.ng_world,
            st,
            uv: [hit.u, hit.v],
            object_id: info.map_or(0, |i| i.object_id),
            instance_id: info.map_or(0, |i| i.id),
        }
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
        let mut warnings = Vec::new();
        let options = RenderOptions::decode(&snap.global, &mut |w| warnings.push(w));
        for w in warnings {
            self.say(report, Level::Warning, Code::RENDER_SETUP, w);
        }
        self.update(snap, options.bvh_quality, report, &mut out);
        let progress = progress.filter(|_| options.progress);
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
        if snap.views.is_empty() {
            self.say(
                report,
                Level::Warning,
                Code::NOTHING_TO_RENDER,
                "the scene has no camera with a screen connected under .root: nothing to render"
                    .into(),
            );
        }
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
        let done = AtomicU64::new(0);
        let started = std::time::Instant::now();
        for (view, static_pattern) in views {
            let seed = frame_seed(control.frame().unwrap_or(options.frame), static_pattern);
            for l in &view.layers {
                if !matches!(l.variable_source, VariableSource::Builtin)
                    || Builtin::parse(&l.variable_name).is_none()
                {
                    let why = match l.variable_source {
                        VariableSource::Builtin => {
                            format!("unknown built-in variable \"{}\"", l.variable_name)
                        }
                        _ => "shading is not available yet".into(),
                    };
                    self.say(
                        report,
                        Level::Warning,
                        Code::RENDER_UNSUPPORTED,
                        format!(
                            "output layer \"{}\" of {}: {why}; it renders black",
                            l.name, view.name
                        ),
                    );
                }
            }
            if control.is_stopped() {
                break;
            }
            match self.render_view(view, seed, &options, &pool, &done, total, progress, control) {
                Ok(rays) => {
                    out.views_rendered += 1;
                    out.camera_rays += rays;
                }
                Err(e) => self.say(report, Level::Error, Code::RENDER_FAILED, e),
            }
        }
        out.stopped = control.is_stopped();
        if out.camera_rays > 0 && !out.stopped {
            self.seconds_per_sample = started.elapsed().as_secs_f64() / out.camera_rays as f64;
        }
        out
    }

    /// Traces the camera ray through `raster` and hands each layer's values to `put`.
    fn sample(
        &self,
        camera: &crate::camera::Camera,
        raster: glam::DVec2,
        layers: &[crate::output::OutputLayer],
        kinds: &[Option<Builtin>],
        values: &mut Vec<f32>,
        mut put: impl FnMut(usize, &[f32]),
    ) {
        let cr = camera.generate_ray(raster);
        let ray = Ray {
            origin: cr.origin,
            dir: cr.direction,
            tmin: cr.tmin,
            tmax: cr.tmax,
        };
        let hit = self.scene.intersect_filtered(&ray, |id| {
            self.instances
                .get(id as usize)
                .and_then(Option::as_ref)
                .is_none_or(|i| i.camera_visible)
        });
        let surface = hit.map(|h| self.surface(&h, camera.depth(h.p_world)));
        for (li, l) in layers.iter().enumerate() {
            let channels = l.channel_count();
            values.resize(channels, 0.0);
            let comps = l.layer_type.components().min(channels);
            match kinds[li] {
                Some(b) => eval(b, surface.as_ref(), &mut values[..comps]),
                None => values[..comps].fill(0.0),
            }
            if l.with_alpha && channels > comps {
                values[comps] = if surface.is_some() { 1.0 } else { 0.0 };
            }
            put(li, values);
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
    ) -> Result<u64, String> {
        let ViewSetup {
            name,
            camera,
            screen,
            layers,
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
                .map_err(|e| format!("{name}: outputdriver \"{}\": {e:?}", d.handle))?;
        }
        let kinds: Vec<Option<Builtin>> = layers
            .iter()
            .map(|l| {
                matches!(l.variable_source, VariableSource::Builtin)
                    .then(|| Builtin::parse(&l.variable_name))
                    .flatten()
            })
            .collect();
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
                    errs.push(format!("{name}: outputdriver \"{}\": {e:?}", d.handle));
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
                            self.sample(&camera, raster, &layers, &kinds, &mut values, |li, v| {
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
                    let mut n = 0u64;
                    for (x, y) in tile.sample_region().pixels() {
                        for i in first..first + count {
                            let raster = pixel_sample(x, y, i, seed);
                            self.sample(&camera, raster, &layers, &kinds, &mut values, |li, v| {
                                tile.splat(li, raster, v)
                            });
                            n += 1;
                        }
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
                return Err(format!("{name}: outputdriver \"{}\": {e:?}", d.handle));
            }
        }
        if let Some(e) = errors.into_inner().ok().and_then(|v| v.into_iter().next()) {
            return Err(e);
        }
        Ok(rays.into_inner())
    }
}
