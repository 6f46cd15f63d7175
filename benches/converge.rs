//! `converge`: accuracy against time of the path tracer. Two fixed scenes built in code —
//! a Cornell-like box lit by an area light with a diffuse sphere, and the same box with a
//! glossy metal sphere and a smooth glass sphere (`standardsurface`) — rendered at 64×64
//! into `Ci` at 1, 4, 16, 64 and 256 samples per pixel, each compared with a converged
//! reference rendered in the same run (4096 spp as two independent 2048 spp halves with
//! other sampling seeds, so the reference's own noise is known and the test images are not
//! correlated with it). Then, at a fixed spp, one dial at a time away from the baseline:
//! BVH quality (fast/high), `maximumraydepth.diffuse` (1, 4, 16) and `clamp.indirect`
//! (off, 10, 1): the bias each adds and the time it saves.
//!
//! Baseline (what the reference and the spp sweep use): `bvh.quality` high, diffuse,
//! reflection and refraction depth 16, no clamp, `nodal.sampling` mis, 1 shading sample,
//! box filter of width 1 (pixels independent).
//!
//! Times: wall and process CPU time (`/proc/self/stat`, 10 ms ticks, both threads summed)
//! of the timed frame. Efficiency and "CPU vs baseline" use CPU time, which other
//! processes on the machine do not inflate the way they inflate wall time.
//!
//! Each row renders in a fresh engine and renderer: a first 1 spp frame builds the BVHs and
//! compiles the shaders (its time is the "setup" figure), then the timed frame is the same
//! scene at the row's spp, so the time is the frame's light transport alone.
//!
//! Columns: RMSE over pixels and RGB of `Ci` against the reference, also relative to the
//! reference's mean; "RMSE·√CPU-s" (constant for an unbiased estimator as spp grows, until
//! the reference's own noise shows; lower is a better use of time); "Δ baseline" = RMSE
//! against the baseline frame of the same spp and seed (the same camera samples), which
//! isolates what a dial changes (its bias, plus the noise it adds or removes); "energy" =
//! mean of the image over mean of the reference − 1; "CPU vs baseline" the time a dial
//! saves (negative) or costs.
//!
//! `CONVERGE_PPM=DIR` also writes every image as an 8-bit PPM into DIR.
//!
//! Run: `cargo bench --bench converge` (about 4 minutes on 2 cores; `cargo bench --bench
//! converge -- glass` runs only the scenes whose name contains "glass"). Prints one
//! Markdown table per scene; no criterion groups (the measure is the table).

mod common;

use common::{Quiet, connect, create, set, translate};
use exr::prelude::{FlatSamples, read_all_flat_layers_from_file};
use glam::DVec3;
use nodal_engine::Engine;
use nodal_nsi::{Arg, Command, CommandSink, Type};
use nodal_render::frame::Renderer;
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::time::{Duration, Instant};

const RES: u32 = 64;
const SWEEP: [u32; 5] = [1, 4, 16, 64, 256];
/// The reference: two halves of this many spp each.
const REF_HALF: u32 = 2048;
/// The spp of the dial rows.
const DIAL_SPP: u32 = 64;

#[derive(Clone, Copy, PartialEq)]
enum Kind {
    /// Lambert box, a diffuse sphere.
    Diffuse,
    /// Lambert box, a glossy metal sphere and a glass sphere (standardsurface).
    GlossyGlass,
}

impl Kind {
    fn name(self) -> &'static str {
        match self {
            Kind::Diffuse => "diffuse box + diffuse sphere",
            Kind::GlossyGlass => "diffuse box + glossy metal sphere + glass sphere",
        }
    }
}

/// The dials of one render.
#[derive(Clone, Copy)]
struct Dials {
    spp: u32,
    high_bvh: bool,
    diffuse_depth: i32,
    /// ≤ 0: off.
    clamp: f32,
    /// `.global` `frame`: the sampling seed.
    frame: i32,
}

const BASELINE: Dials = Dials {
    spp: 1,
    high_bvh: true,
    diffuse_depth: 16,
    clamp: 0.0,
    frame: 0,
};

fn global(d: &Dials) -> Command {
    set(
        ".global",
        vec![
            Arg::integer("numberofthreads", &[0]),
            Arg::string("bvh.quality", &[if d.high_bvh { "high" } else { "fast" }]),
            Arg::integer("maximumraydepth.diffuse", &[d.diffuse_depth]),
            Arg::integer("maximumraydepth.reflection", &[16]),
            Arg::integer("maximumraydepth.refraction", &[16]),
            Arg::float("clamp.indirect", &[d.clamp]),
            Arg::integer("frame", &[d.frame]),
            Arg::string("nodal.sampling", &["mis"]),
        ],
    )
}

fn screen(spp: u32) -> Command {
    set(
        "scr",
        vec![
            Arg::integer("resolution", &[RES as i32, RES as i32]).array_len(2),
            Arg::integer("oversampling", &[spp as i32]),
        ],
    )
}

/// A mesh of polygons under `.root`, shaded by `shader` (already created).
fn mesh(c: &mut Vec<Command>, h: &str, polys: &[Vec<DVec3>], normals: Option<&[DVec3]>) {
    let mut p = Vec::new();
    let mut nv = Vec::new();
    for f in polys {
        nv.push(f.len() as i32);
        p.extend(f.iter().map(|v| v.as_vec3().to_array()));
    }
    c.push(create(h, "mesh"));
    let mut args = vec![
        Arg::triples("P", Type::Point, &p),
        Arg::integer("nvertices", &nv),
    ];
    if let Some(n) = normals {
        let n: Vec<[f32; 3]> = n.iter().map(|v| v.as_vec3().to_array()).collect();
        args.push(Arg::triples("N", Type::Normal, &n));
    }
    c.push(set(h, args));
    c.push(connect(h, ".root", "objects"));
}

/// A UV sphere as face-vertex polygons (triangles at the poles, quads between) with
/// per-face-vertex normals: `lon` segments around, `lat` bands.
fn sphere(c: &mut Vec<Command>, h: &str, centre: DVec3, r: f64, lon: usize, lat: usize) {
    use std::f64::consts::{PI, TAU};
    let dir = |k: usize, j: usize| {
        let (t, p) = (PI * k as f64 / lat as f64, TAU * j as f64 / lon as f64);
        DVec3::new(t.sin() * p.cos(), t.cos(), t.sin() * p.sin())
    };
    let mut polys = Vec::new();
    let mut normals = Vec::new();
    for k in 0..lat {
        for j in 0..lon {
            // Counter-clockwise seen from outside.
            let mut f = vec![dir(k, j), dir(k, j + 1), dir(k + 1, j + 1), dir(k + 1, j)];
            if k == 0 {
                f.remove(0);
            } else if k == lat - 1 {
                f.remove(3);
            }
            normals.extend(f.iter().copied());
            polys.push(f.into_iter().map(|d| centre + d * r).collect());
        }
    }
    mesh(c, h, &polys, Some(&normals));
}

fn shader(c: &mut Vec<Command>, h: &str, file: &str, params: Vec<Arg>, objects: &[&str]) {
    c.push(create(h, "shader"));
    let mut args = vec![Arg::string("shaderfilename", &[file])];
    args.extend(params);
    c.push(set(h, args));
    let a = format!("{h}_attr");
    c.push(create(&a, "attributes"));
    c.push(connect(h, &a, "surfaceshader"));
    for o in objects {
        c.push(connect(&a, o, "geometryattributes"));
    }
}

fn color(name: &str, c: [f32; 3]) -> Arg {
    Arg::triples(name, Type::Color, &[c])
}

fn quad(a: [f64; 3], b: [f64; 3], c: [f64; 3], d: [f64; 3]) -> Vec<DVec3> {
    [a, b, c, d].map(DVec3::from_array).to_vec()
}

/// The box [-1, 1] × [0, 2] × [-1, 1], open towards +z where the camera is, its walls
/// facing inward; a 0.5 × 0.5 light under the ceiling.
fn scene(kind: Kind, exr: &Path) -> Vec<Command> {
    let mut c = Vec::new();
    c.push(global(&BASELINE));
    let floor = quad([-1., 0., -1.], [-1., 0., 1.], [1., 0., 1.], [1., 0., -1.]);
    let ceiling = quad([-1., 2., -1.], [1., 2., -1.], [1., 2., 1.], [-1., 2., 1.]);
    let back = quad([-1., 0., -1.], [1., 0., -1.], [1., 2., -1.], [-1., 2., -1.]);
    let left = quad([-1., 0., -1.], [-1., 2., -1.], [-1., 2., 1.], [-1., 0., 1.]);
    let right = quad([1., 0., -1.], [1., 0., 1.], [1., 2., 1.], [1., 2., -1.]);
    mesh(&mut c, "white_walls", &[floor, ceiling, back], None);
    mesh(&mut c, "left", &[left], None);
    mesh(&mut c, "right", &[right], None);
    let light = quad(
        [-0.25, 1.99, -0.25],
        [0.25, 1.99, -0.25],
        [0.25, 1.99, 0.25],
        [-0.25, 1.99, 0.25],
    );
    mesh(&mut c, "light", &[light], None);
    let lambert = |col: [f32; 3]| vec![color("Cs", col), Arg::float("Kd", &[1.0])];
    shader(
        &mut c,
        "white",
        "lambert",
        lambert([0.75; 3]),
        &["white_walls"],
    );
    shader(
        &mut c,
        "red",
        "lambert",
        lambert([0.75, 0.1, 0.1]),
        &["left"],
    );
    shader(
        &mut c,
        "green",
        "lambert",
        lambert([0.1, 0.6, 0.1]),
        &["right"],
    );
    // Radiance power / (π · area) = 15.
    let power = 15.0 * std::f32::consts::PI * 0.25;
    shader(
        &mut c,
        "lamp",
        "emitter",
        vec![Arg::float("power", &[power])],
        &["light"],
    );
    match kind {
        Kind::Diffuse => {
            sphere(&mut c, "ball", DVec3::new(-0.3, 0.5, -0.3), 0.5, 96, 48);
            shader(&mut c, "ball_mat", "lambert", lambert([0.75; 3]), &["ball"]);
        }
        Kind::GlossyGlass => {
            sphere(&mut c, "metal", DVec3::new(-0.45, 0.4, -0.4), 0.4, 96, 48);
            sphere(&mut c, "glass", DVec3::new(0.45, 0.4, 0.2), 0.4, 96, 48);
            shader(
                &mut c,
                "metal_mat",
                "standardsurface",
                vec![
                    Arg::float("metalness", &[1.0]),
                    Arg::float("base", &[1.0]),
                    color("base_color", [0.95, 0.75, 0.4]),
                    Arg::float("specular_roughness", &[0.3]),
                ],
                &["metal"],
            );
            shader(
                &mut c,
                "glass_mat",
                "standardsurface",
                vec![
                    Arg::float("transmission", &[1.0]),
                    Arg::float("specular_roughness", &[0.0]),
                    Arg::float("specular_IOR", &[1.5]),
                ],
                &["glass"],
            );
        }
    }
    c.push(create("cam_xf", "transform"));
    c.push(set("cam_xf", vec![translate(0.0, 1.0, 3.3)]));
    c.push(connect("cam_xf", ".root", "objects"));
    c.push(create("cam", "perspectivecamera"));
    c.push(set("cam", vec![Arg::float("fov", &[38.0])]));
    c.push(connect("cam", "cam_xf", "objects"));
    c.push(create("scr", "screen"));
    c.push(screen(1));
    c.push(connect("scr", "cam", "screens"));
    c.push(create("ci", "outputlayer"));
    c.push(set(
        "ci",
        vec![
            Arg::string("variablename", &["Ci"]),
            Arg::string("variablesource", &["shader"]),
            Arg::string("layertype", &["color"]),
            Arg::string("scalarformat", &["float"]),
            Arg::string("filter", &["box"]),
            Arg::double("filterwidth", &[1.0]),
        ],
    ));
    c.push(connect("ci", "scr", "outputlayers"));
    c.push(create("drv", "outputdriver"));
    c.push(set(
        "drv",
        vec![
            Arg::string("drivername", &["exr"]),
            Arg::string("imagefilename", &[exr.display().to_string().as_str()]),
        ],
    ));
    c.push(connect("drv", "ci", "outputdrivers"));
    c
}

/// RGB of every pixel, row by row.
type Image = Vec<[f32; 3]>;

fn read_image(path: &Path) -> Image {
    let image =
        read_all_flat_layers_from_file(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let part = &image.layer_data[0];
    let chan = |suffix: &str| -> Vec<f32> {
        let c = part
            .channel_data
            .list
            .iter()
            .find(|c| c.name.to_string().ends_with(suffix))
            .unwrap_or_else(|| panic!("no channel *{suffix} in {}", path.display()));
        match &c.sample_data {
            FlatSamples::F32(v) => v.clone(),
            FlatSamples::F16(v) => v.iter().map(|h| h.to_f32()).collect(),
            FlatSamples::U32(v) => v.iter().map(|&x| x as f32).collect(),
        }
    };
    let (r, g, b) = (chan("R"), chan("G"), chan("B"));
    (0..r.len()).map(|i| [r[i], g[i], b[i]]).collect()
}

struct Frame {
    image: Image,
    time: Duration,
    /// Process CPU time (user + system, all threads) of the timed frame.
    cpu: Duration,
    setup: Duration,
}

/// User + system CPU time of this process so far (`/proc/self/stat`, clock ticks of
/// 10 ms): unlike wall time it does not grow when other processes share the cores.
fn cpu_time() -> Duration {
    let stat = std::fs::read_to_string("/proc/self/stat").unwrap_or_default();
    // Fields after the parenthesised command name; utime and stime are fields 14 and 15.
    let rest = stat.rsplit_once(')').map_or("", |(_, r)| r);
    let f: Vec<u64> = rest
        .split_whitespace()
        .skip(11)
        .take(2)
        .filter_map(|x| x.parse().ok())
        .collect();
    Duration::from_millis(f.iter().sum::<u64>() * 10)
}

/// Renders `kind` with `dials` in a fresh engine and renderer (see the module docs).
fn render(kind: Kind, d: &Dials, exr: &Path) -> Frame {
    let mut engine = Engine::new(Arc::new(Quiet));
    let mut renderer = Renderer::new();
    for cmd in scene(kind, exr) {
        engine.command(cmd, None);
    }
    engine.command(global(d), None);
    let t = Instant::now();
    engine.synchronize();
    renderer.render(&engine.snapshot(), &Quiet, None);
    let setup = t.elapsed();
    engine.command(screen(d.spp), None);
    engine.synchronize();
    let snap = engine.snapshot();
    let (t, c) = (Instant::now(), cpu_time());
    let report = renderer.render(&snap, &Quiet, None);
    let (time, cpu) = (t.elapsed(), cpu_time() - c);
    assert_eq!(report.views_rendered, 1, "{report:?}");
    Frame {
        image: read_image(exr),
        time,
        cpu,
        setup,
    }
}

fn rmse(a: &Image, b: &Image) -> f64 {
    let s: f64 = a
        .iter()
        .zip(b)
        .flat_map(|(x, y)| (0..3).map(move |c| (x[c] as f64 - y[c] as f64).powi(2)))
        .sum();
    (s / (a.len() * 3) as f64).sqrt()
}

fn mean(a: &Image) -> f64 {
    a.iter()
        .flat_map(|p| p.iter())
        .map(|&x| x as f64)
        .sum::<f64>()
        / (a.len() * 3) as f64
}

/// Writes `img` as an 8-bit binary PPM (clamped, gamma 2.2) when `CONVERGE_PPM` names a
/// directory: a look at what the scenes are.
fn dump(img: &Image, name: &str) {
    let Some(dir) = std::env::var_os("CONVERGE_PPM") else {
        return;
    };
    let mut out = format!("P6 {RES} {RES} 255\n").into_bytes();
    for p in img {
        out.extend(p.map(|x| (x.clamp(0.0, 1.0).powf(1.0 / 2.2) * 255.0 + 0.5) as u8));
    }
    let path = Path::new(&dir).join(format!("{name}.ppm"));
    if let Err(e) = std::fs::write(&path, out) {
        eprintln!("{}: {e}", path.display());
    }
}

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("nodal-converge-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("scratch directory");
    dir.join(name)
}

fn table(kind: Kind) {
    let exr = scratch("frame.exr");
    // The reference: two independent halves (other seeds than the test frames).
    let half = |frame| {
        render(
            kind,
            &Dials {
                spp: REF_HALF,
                frame,
                ..BASELINE
            },
            &exr,
        )
    };
    let (a, b) = (half(1001), half(1002));
    let reference: Image = a
        .image
        .iter()
        .zip(&b.image)
        .map(|(x, y)| [0, 1, 2].map(|c| 0.5 * (x[c] + y[c])))
        .collect();
    // The mean of two halves has half the variance of one: its RMSE is rmse(a, b) / 2.
    let ref_noise = rmse(&a.image, &b.image) / 2.0;
    let ref_mean = mean(&reference);
    let tag = match kind {
        Kind::Diffuse => "diffuse",
        Kind::GlossyGlass => "glossy_glass",
    };
    dump(&reference, &format!("{tag}_reference"));
    let non_finite = reference
        .iter()
        .flatten()
        .filter(|x| !x.is_finite())
        .count();

    println!("\n### converge: {} ({RES}×{RES})\n", kind.name());
    println!(
        "Reference: {} spp ({} + {} with other seeds) in {:.1} s wall; its own RMSE ≈ {:.5} \
         (mean radiance {:.4}; {} non-finite values). Setup (BVH build + shader \
         compile + a 1 spp frame) {:.0} ms.\n",
        2 * REF_HALF,
        REF_HALF,
        REF_HALF,
        (a.time + b.time).as_secs_f64(),
        ref_noise,
        ref_mean,
        non_finite,
        a.setup.as_secs_f64() * 1e3,
    );
    println!(
        "| setting | spp | wall ms | CPU ms | RMSE | rel. RMSE | RMSE·√CPU-s | Δ baseline | energy | CPU vs baseline |"
    );
    println!("|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|");
    let row = |label: &str, f: &Frame, spp: u32, base: Option<(&Image, Duration)>| {
        let e = rmse(&f.image, &reference);
        let cpu = f.cpu.as_secs_f64();
        let (delta, saved) = match base {
            Some((img, t)) => (
                format!("{:.5}", rmse(&f.image, img)),
                format!("{:+.0}%", 100.0 * (cpu / t.as_secs_f64() - 1.0)),
            ),
            None => ("—".into(), "—".into()),
        };
        println!(
            "| {label} | {spp} | {:.0} | {:.0} | {e:.5} | {:.2}% | {:.5} | {delta} | {:+.2}% | {saved} |",
            f.time.as_secs_f64() * 1e3,
            cpu * 1e3,
            100.0 * e / ref_mean,
            e * cpu.sqrt(),
            100.0 * (mean(&f.image) / ref_mean - 1.0),
        );
    };
    let mut base = None;
    for spp in SWEEP {
        let f = render(kind, &Dials { spp, ..BASELINE }, &exr);
        row("baseline", &f, spp, None);
        dump(&f.image, &format!("{tag}_{spp}spp"));
        if spp == DIAL_SPP {
            base = Some(f);
        }
    }
    let base = base.expect("DIAL_SPP is in the sweep");
    let dials = [
        (
            "bvh.quality fast",
            Dials {
                high_bvh: false,
                ..BASELINE
            },
        ),
        ("bvh.quality high (baseline)", BASELINE),
        (
            "maximumraydepth.diffuse 1",
            Dials {
                diffuse_depth: 1,
                ..BASELINE
            },
        ),
        (
            "maximumraydepth.diffuse 4",
            Dials {
                diffuse_depth: 4,
                ..BASELINE
            },
        ),
        ("maximumraydepth.diffuse 16 (baseline)", BASELINE),
        ("clamp.indirect off (baseline)", BASELINE),
        (
            "clamp.indirect 10",
            Dials {
                clamp: 10.0,
                ..BASELINE
            },
        ),
        (
            "clamp.indirect 1",
            Dials {
                clamp: 1.0,
                ..BASELINE
            },
        ),
    ];
    let frames: Vec<Frame> = dials
        .iter()
        .map(|(_, d)| {
            render(
                kind,
                &Dials {
                    spp: DIAL_SPP,
                    ..*d
                },
                &exr,
            )
        })
        .collect();
    // The baseline's CPU time: the least of its renders at this spp (repeats are noise).
    let base_cpu = dials
        .iter()
        .zip(&frames)
        .filter(|((l, _), _)| l.ends_with("(baseline)"))
        .map(|(_, f)| f.cpu)
        .chain([base.cpu])
        .min()
        .unwrap_or(base.cpu);
    for (k, ((label, _), f)) in dials.iter().zip(&frames).enumerate() {
        row(label, f, DIAL_SPP, Some((&base.image, base_cpu)));
        dump(&f.image, &format!("{tag}_dial{k}"));
    }
    println!(
        "\nΔ baseline: RMSE against the baseline frame of the same spp and seed (the same \
         camera samples), so it isolates what the dial changes. Rows marked (baseline) repeat \
         the baseline: their spread is the timing noise."
    );
    let _ = std::fs::remove_file(&exr);
}

fn main() {
    // `cargo bench` passes `--bench`; any other filter argument picks scenes by name.
    let filter: Vec<String> = std::env::args()
        .skip(1)
        .filter(|a| !a.starts_with('-'))
        .collect();
    let t = Instant::now();
    for kind in [Kind::Diffuse, Kind::GlossyGlass] {
        if filter.is_empty() || filter.iter().any(|f| kind.name().contains(f.as_str())) {
            table(kind);
        }
    }
    println!("\nconverge: total {:.0} s", t.elapsed().as_secs_f64());
}
