//! `shade`: shaded points per second of the OSL VM on a 3-layer network — `fbm.Fout →
//! standardsurface.specular_roughness`, `checker.Cout → standardsurface.base_color`, built
//! with `ShaderGroup::build` from the library masters — single thread, on the primary hits
//! of a real frame, against the cost of intersecting those same primary rays (the closest
//! hit's ids, barycentrics and distance; the surface at the hit, which shading needs, is
//! printed too but counted on neither side), measured in the same run.
//!
//! The scene is `trace`'s displaced grid (1,002,528 triangles, here made through the engine
//! as an NSI mesh with a per-vertex `st`, so the checker reads a real primvar), seen by a
//! 256×256 pinhole camera in 16×16 tile order. Each hit is shaded as the renderer shades a
//! camera hit: globals from the hit (P with screen derivatives from the neighbouring pixel
//! rays, u/v and their derivatives, N = Ng faced toward the ray), the renderer's
//! `HitServices` (primvars by barycentrics), `ShadingContext::execute`, then the closure
//! flattened to lobes. Issue target: shading a point costs at most as much as intersecting
//! its ray (ratio ≤ 1).
//!
//! Run: `cargo bench --bench shade`. Prints the rates and the ratio (best of 5), then
//! criterion's figures.

#[path = "common/shade_network.rs"]
mod shade_network;
#[path = "common/terrain.rs"]
mod terrain;

use criterion::{Criterion, Throughput};
use glam::{DVec3, Vec3};
use nodal_engine::Engine;
use nodal_nsi::{Arg, Command, CommandSink, Diagnostic, Report, Type};
use nodal_render::accel::{ALL_RAYS, Blas, BuildQuality, Hit, Instance, Ray, Scene};
use nodal_render::frame::geometry::{Prepared, prepare};
use nodal_render::shading::{Barycentric, HitServices, ShaderLog, Spaces};
use nodal_shadevm::closure::Flattened;
use nodal_shadevm::noise::Dual2;
use nodal_shadevm::texture::TextureSystem;
use nodal_shadevm::vm::{
    BatchContext, LANES, MessageKind, NoServices, Services, ShaderGlobals, ShaderGroup,
    ShadingContext, ray,
};
use shade_network::network;
use std::sync::Arc;
use std::time::{Duration, Instant};
use terrain::{EYE, camera, points, tile_order, triangles};

const RES: u32 = 256;

struct Quiet;

impl Report for Quiet {
    fn report(&self, _: Diagnostic) {}
}

impl ShaderLog for Quiet {
    fn log(&self, _: MessageKind, _: &str) {}
}

/// `trace`'s displaced grid over [-1, 1]² as an NSI mesh with per-vertex `st` in [0, 1]².
fn terrain() -> Vec<Arg> {
    let p = points();
    let st: Vec<f32> = p
        .iter()
        .flat_map(|q| [0.5 * q[0] + 0.5, 0.5 * q[1] + 0.5])
        .collect();
    let tris = triangles();
    let idx: Vec<i32> = tris.iter().flatten().map(|&i| i as i32).collect();
    vec![
        Arg::triples("P", Type::Point, &p),
        Arg::integer("P.indices", &idx),
        Arg::integer("nvertices", &vec![3; tris.len()]),
        Arg::float("st", &st).array_len(2),
    ]
}

/// The mesh through the engine and the renderer's preparation (triangulation, `st`).
fn prepared() -> Prepared {
    let mut e = Engine::new(Arc::new(Quiet));
    e.command(
        Command::Create {
            handle: "terrain".into(),
            node_type: "mesh".into(),
            args: vec![],
        },
        None,
    );
    e.command(
        Command::SetAttribute {
            handle: "terrain".into(),
            args: terrain(),
        },
        None,
    );
    e.command(
        Command::Connect {
            from: "terrain".into(),
            from_attr: "".into(),
            to: ".root".into(),
            to_attr: "objects".into(),
            args: vec![],
        },
        None,
    );
    e.synchronize();
    let snap = e.snapshot();
    let g = &snap.geometries[0];
    let (p, problems) = prepare(&g.decl, &g.attributes);
    assert!(problems.is_empty(), "{problems:?}");
    let p = p.expect("a mesh");
    assert!(p.st.is_some(), "st is bound");
    p
}

fn scene(p: &Prepared) -> Scene {
    let blas = Blas::from_mesh(&p.positions, &p.mesh, BuildQuality::High);
    let mut s = Scene::new(BuildQuality::High);
    s.set_geometry(0, Some(Arc::new(blas)));
    s.set_instance(
        0,
        Some(Instance {
            geometry: 0,
            transform: glam::DMat4::IDENTITY,
            mask: ALL_RAYS,
        }),
    );
    s.commit();
    s
}

/// `trace`'s camera at RES² pixels, in tile order; with each ray, its right and lower
/// neighbours' directions (for P's screen derivatives).
fn camera_rays() -> Vec<(Ray, DVec3, DVec3)> {
    let dir = camera(RES);
    tile_order(RES)
        .map(|(x, y)| {
            let (x, y) = (x as f64, y as f64);
            (Ray::new(EYE, dir(x, y)), dir(x + 1.0, y), dir(x, y + 1.0))
        })
        .collect()
}

/// One shading point: the globals and the barycentrics the services interpolate at.
struct Point {
    sg: ShaderGlobals,
    bary: Barycentric,
}

/// The globals of a camera hit, as `nodal_render::trace::shade` builds them.
fn point(p: &Prepared, hit: &Hit, r: &Ray, dx: DVec3, dy: DVec3) -> Point {
    let dir = r.dir.normalize();
    let t = p.mesh.triangles[hit.triangle as usize];
    let at = |i: u32| {
        let k = i as usize * 3;
        DVec3::new(
            p.positions[k] as f64,
            p.positions[k + 1] as f64,
            p.positions[k + 2] as f64,
        )
    };
    let (a, b, c) = (at(t[0]), at(t[1]), at(t[2]));
    let (e1, e2) = (b - a, c - a);
    // Where the neighbouring pixels' rays meet the hit's tangent plane.
    let n = hit.ng_world;
    let off = |d: DVec3| {
        let den = n.dot(d);
        if den.abs() < 1e-12 {
            DVec3::ZERO
        } else {
            r.origin + d * (n.dot(hit.p_world - r.origin) / den) - hit.p_world
        }
    };
    let (dpdx, dpdy) = (off(dx), off(dy));
    let (a11, a12, a22) = (e1.dot(e1), e1.dot(e2), e2.dot(e2));
    let det = a11 * a22 - a12 * a12;
    let solve = |dp: DVec3| {
        let (r1, r2) = (e1.dot(dp), e2.dot(dp));
        (
            ((a22 * r1 - a12 * r2) / det) as f32,
            ((a11 * r2 - a12 * r1) / det) as f32,
        )
    };
    let (dudx, dvdx) = solve(dpdx);
    let (dudy, dvdy) = solve(dpdy);
    let mut ng = n.as_vec3();
    let backfacing = ng.dot(dir.as_vec3()) > 0.0;
    if backfacing {
        ng = -ng;
    }
    let pw = hit.p_world.as_vec3();
    let (px, py) = (dpdx.as_vec3(), dpdy.as_vec3());
    Point {
        sg: ShaderGlobals {
            p: Dual2::new(pw, px, py),
            i: Dual2::<Vec3>::constant(dir.as_vec3()),
            n: ng,
            ng,
            u: Dual2::new(hit.u, dudx, dudy),
            v: Dual2::new(hit.v, dvdx, dvdy),
            dpdu: e1.as_vec3(),
            dpdv: e2.as_vec3(),
            ps: Dual2::new(pw, px, py),
            surfacearea: 4.0,
            raytype: ray::CAMERA,
            backfacing,
            object: 0,
            ..ShaderGlobals::default()
        },
        bary: Barycentric {
            triangle: hit.triangle as usize,
            u: hit.u,
            v: hit.v,
            dudx,
            dvdx,
            dudy,
            dvdy,
        },
    }
}

struct Shader<'a> {
    group: &'a ShaderGroup,
    prepared: &'a Prepared,
    textures: Arc<TextureSystem>,
    spaces: Spaces,
    ctx: ShadingContext,
    flat: Flattened,
}

/// The renderer's services at a point.
fn services<'a>(
    prepared: &'a Prepared,
    spaces: &'a Spaces,
    textures: &'a Arc<TextureSystem>,
    pt: &Point,
) -> HitServices<'a> {
    HitServices {
        prepared: Some(prepared),
        bary: pt.bary,
        attributes: None,
        spaces,
        textures,
        log: &Quiet,
    }
}

impl Shader<'_> {
    /// A checksum of the flattened lobes (so nothing is optimised away).
    fn checksum(flat: &Flattened) -> f64 {
        flat.lobes.len() as f64
            + flat
                .lobes
                .iter()
                .map(|l| l.weight.element_sum() as f64)
                .sum::<f64>()
    }

    /// Shades every point one at a time; returns a checksum of the lobes.
    fn shade_all(&mut self, points: &[Point], flatten: bool) -> f64 {
        let mut sum = 0.0f64;
        for pt in points {
            let services = services(self.prepared, &self.spaces, &self.textures, pt);
            self.ctx.execute(self.group, &pt.sg, &services);
            if flatten {
                let root = self.ctx.result_closure(self.group);
                self.ctx
                    .arena()
                    .flatten_into(root, self.group.registry(), &mut self.flat);
                sum += Self::checksum(&self.flat);
            }
        }
        sum
    }

    /// Shades the points [`LANES`] at a time, as the renderer shades camera hits.
    fn shade_batched(&mut self, batch: &mut BatchContext, points: &[Point], flatten: bool) -> f64 {
        let mut sum = 0.0f64;
        let mut sgs = Vec::with_capacity(LANES);
        let mut hits = Vec::with_capacity(LANES);
        for chunk in points.chunks(LANES) {
            hits.clear();
            hits.extend(
                (chunk.iter()).map(|p| services(self.prepared, &self.spaces, &self.textures, p)),
            );
            let mut svc: [&dyn Services; LANES] = [&NoServices; LANES];
            for (to, s) in svc.iter_mut().zip(&hits) {
                *to = s;
            }
            sgs.clear();
            sgs.extend(chunk.iter().map(|p| p.sg.clone()));
            batch.execute(self.group, &sgs, &svc[..chunk.len()]);
            if flatten {
                for l in 0..batch.len() {
                    let root = batch.result_closure(self.group, l);
                    batch
                        .arena(l)
                        .flatten_into(root, self.group.registry(), &mut self.flat);
                    sum += Self::checksum(&self.flat);
                }
            }
        }
        sum
    }
}

fn best_of<T>(runs: usize, mut f: impl FnMut() -> T) -> (Duration, T) {
    let mut best = Duration::MAX;
    let mut out = None;
    for _ in 0..runs {
        let t = Instant::now();
        let r = f();
        best = best.min(t.elapsed());
        out = Some(r);
    }
    (best, out.expect("at least one run"))
}

fn rate(n: usize, d: Duration) -> f64 {
    n as f64 / d.as_secs_f64()
}

struct Setup {
    prepared: Prepared,
    scene: Scene,
    rays: Vec<Ray>,
    /// The rays that hit: one per shading point.
    hit_rays: Vec<Ray>,
    points: Vec<Point>,
    group: ShaderGroup,
}

fn setup() -> Setup {
    let prepared = prepared();
    let scene = scene(&prepared);
    let cam = camera_rays();
    let mut points = Vec::new();
    let mut hit_rays = Vec::new();
    for (r, dx, dy) in &cam {
        if let Some(h) = scene.intersect(r) {
            points.push(point(&prepared, &h.surface(), r, *dx, *dy));
            hit_rays.push(*r);
        }
    }
    Setup {
        hit_rays,
        rays: cam.into_iter().map(|c| c.0).collect(),
        prepared,
        scene,
        points,
        group: network(),
    }
}

fn summary(s: &Setup) {
    let Setup {
        prepared,
        scene,
        rays,
        hit_rays,
        points,
        group,
    } = s;
    // Single thread: the calling thread, no pool.
    let (tf, hits) = best_of(5, || {
        rays.iter().filter(|r| scene.intersect(r).is_some()).count()
    });
    let (ti, _) = best_of(5, || {
        hit_rays
            .iter()
            .filter(|r| scene.intersect(r).is_some())
            .count()
    });
    let (tsurf, _) = best_of(5, || {
        hit_rays
            .iter()
            .filter_map(|r| scene.intersect(r))
            .fold(0, |n, h| {
                std::hint::black_box(h.surface());
                n + 1
            })
    });
    let mut sh = Shader {
        group,
        prepared,
        textures: Arc::new(TextureSystem::new(64 << 20)),
        spaces: Spaces::default(),
        ctx: ShadingContext::new(),
        flat: Flattened::new(),
    };
    let (tx1, _) = best_of(5, || sh.shade_all(points, false));
    let (ts1, check1) = best_of(5, || sh.shade_all(points, true));
    let mut batch = BatchContext::new();
    let (tx, _) = best_of(5, || sh.shade_batched(&mut batch, points, false));
    let (ts, check) = best_of(5, || sh.shade_batched(&mut batch, points, true));
    assert_eq!(
        check, check1,
        "batched shading gives what one point at a time gives"
    );
    let per_ray = ti.as_secs_f64() / hit_rays.len() as f64;
    let per_exec = tx.as_secs_f64() / points.len() as f64;
    let per_point = ts.as_secs_f64() / points.len() as f64;
    let ratio = per_point / per_ray;
    println!(
        "\nshade: fbm → standardsurface.specular_roughness, checker → base_color ({} instructions); \
         {} triangles, {RES}x{RES} primary rays, {} hits ({:.1}%); 1 thread, best of 5",
        group.instruction_count(),
        prepared.mesh.len(),
        hits,
        100.0 * hits as f64 / rays.len() as f64,
    );
    println!("{:<44} {:>14} {:>12}", "", "per second", "per item");
    println!(
        "{:<44} {:>12.2} M {:>9.3} µs",
        "intersect all primary rays (closest hit)",
        rate(rays.len(), tf) / 1e6,
        tf.as_secs_f64() / rays.len() as f64 * 1e6
    );
    println!(
        "{:<44} {:>12.2} M {:>9.3} µs",
        "intersect the primary rays that hit",
        rate(hit_rays.len(), ti) / 1e6,
        per_ray * 1e6
    );
    println!(
        "{:<44} {:>12.2} M {:>9.3} µs",
        "  the same, with the surface at each hit",
        rate(hit_rays.len(), tsurf) / 1e6,
        tsurf.as_secs_f64() / hit_rays.len() as f64 * 1e6
    );
    for (what, t) in [
        ("shade points one at a time: execute only", tx1),
        ("shade points one at a time: + flatten", ts1),
    ] {
        println!(
            "{:<44} {:>12.3} M {:>9.3} µs",
            what,
            rate(points.len(), t) / 1e6,
            t.as_secs_f64() / points.len() as f64 * 1e6
        );
    }
    println!(
        "{:<44} {:>12.3} M {:>9.3} µs",
        "shade points in batches of 8: execute only",
        rate(points.len(), tx) / 1e6,
        per_exec * 1e6
    );
    println!(
        "{:<44} {:>12.3} M {:>9.3} µs",
        "shade points in batches of 8: + flatten",
        rate(points.len(), ts) / 1e6,
        per_point * 1e6
    );
    println!(
        "frame: intersect {:.1} ms, shade the hits {:.1} ms",
        tf.as_secs_f64() * 1e3,
        ts.as_secs_f64() * 1e3
    );
    println!(
        "shade/intersect cost ratio per hit point: {ratio:.1} (execute only {:.1}); target ≤ 1: {}  [mean lobe checksum {:.3}]",
        per_exec / per_ray,
        if ratio <= 1.0 {
            "met".to_string()
        } else {
            format!("missed by {ratio:.1}× (shading must get {ratio:.1}× cheaper)")
        },
        check / points.len() as f64
    );
}

fn benches(c: &mut Criterion, s: &Setup) {
    let mut g = c.benchmark_group("shade");
    g.sample_size(10);
    g.measurement_time(Duration::from_secs(9));
    g.throughput(Throughput::Elements(s.rays.len() as u64));
    g.bench_function("intersect primary 1T", |b| {
        b.iter(|| {
            s.rays
                .iter()
                .filter(|r| s.scene.intersect(r).is_some())
                .count()
        })
    });
    let mut sh = Shader {
        group: &s.group,
        prepared: &s.prepared,
        textures: Arc::new(TextureSystem::new(64 << 20)),
        spaces: Spaces::default(),
        ctx: ShadingContext::new(),
        flat: Flattened::new(),
    };
    g.throughput(Throughput::Elements(s.points.len() as u64));
    g.bench_function("standardsurface+fbm+checker 1T", |b| {
        b.iter(|| sh.shade_all(&s.points, true))
    });
    let mut batch = BatchContext::new();
    g.bench_function("standardsurface+fbm+checker batched 1T", |b| {
        b.iter(|| sh.shade_batched(&mut batch, &s.points, true))
    });
    g.finish();
}

fn main() {
    let s = setup();
    summary(&s);
    // `PROFILE_SHADE=1`: shade in a loop for 10 s for a profiler; `--summary`: no criterion.
    if std::env::var_os("PROFILE_SHADE").is_some() {
        let mut sh = Shader {
            group: &s.group,
            prepared: &s.prepared,
            textures: Arc::new(TextureSystem::new(64 << 20)),
            spaces: Spaces::default(),
            ctx: ShadingContext::new(),
            flat: Flattened::new(),
        };
        let mut batch = BatchContext::new();
        let t = Instant::now();
        while t.elapsed() < Duration::from_secs(10) {
            sh.shade_batched(&mut batch, &s.points, true);
        }
        return;
    }
    if std::env::args().any(|a| a == "--summary") {
        return;
    }
    let mut c = Criterion::default().configure_from_args();
    benches(&mut c, &s);
    c.final_summary();
}
