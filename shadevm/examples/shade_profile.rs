//! The shade bench's network (fbm → standardsurface.specular_roughness, checker →
//! base_color, `build_pruned` from the library masters) shaded on a synthetic grid of
//! points, single thread, for instruction counts without the bench's scene build:
//!
//!     cargo build --release -p nodal-shadevm --example shade_profile
//!     valgrind --tool=callgrind target/release/examples/shade_profile 2000
//!
//! Prints the instruction count, the time per point and a checksum of the flattened lobes.
//! The argument is the number of points (default 40000); `--batch` shades them
//! [`LANES`] at a time with a `BatchContext`.

#[path = "../../benches/common/shade_network.rs"]
mod shade_network;

use glam::Vec3;
use nodal_shadevm::closure::Flattened;
use nodal_shadevm::noise::Dual2;
use nodal_shadevm::vm::{AttrDest, BatchContext, LANES, ShaderGlobals, ShadingContext, ray};
use shade_network::network;
use std::time::Instant;

/// Answers `st` (float[2], with partials) from the point's (u, v).
struct StServices;

impl nodal_shadevm::vm::Services for StServices {
    fn get_attribute(
        &self,
        sg: &ShaderGlobals,
        _object: Option<&str>,
        name: &str,
        _index: Option<usize>,
        dest: AttrDest<'_>,
    ) -> bool {
        if name != "st" {
            return false;
        }
        let AttrDest::Float { value, dx, dy, .. } = dest else {
            return false;
        };
        if value.len() != 2 {
            return false;
        }
        value[0] = sg.u.val;
        value[1] = sg.v.val;
        if let Some(dx) = dx {
            dx[0] = sg.u.dx;
            dx[1] = sg.v.dx;
        }
        if let Some(dy) = dy {
            dy[0] = sg.u.dy;
            dy[1] = sg.v.dy;
        }
        true
    }
}

/// A wavy surface over [-1, 1]² seen from above, `n`×`n` points.
fn points(n: usize) -> Vec<ShaderGlobals> {
    let h = 2.0 / n as f32;
    let mut out = Vec::with_capacity(n * n);
    for y in 0..n {
        for x in 0..n {
            let (u, v) = ((x as f32 + 0.5) / n as f32, (y as f32 + 0.5) / n as f32);
            let (px, py) = (2.0 * u - 1.0, 2.0 * v - 1.0);
            let z = 0.1 * (3.0 * px).sin() * (2.0 * py).cos();
            let p = Vec3::new(px, py, z);
            let eye = Vec3::new(0.3, -0.2, 3.0);
            let dir = (p - eye).normalize();
            let ng = Vec3::new(
                -0.3 * (3.0 * px).cos() * (2.0 * py).cos(),
                0.2 * (3.0 * px).sin() * (2.0 * py).sin(),
                1.0,
            )
            .normalize();
            let (dpdx, dpdy) = (Vec3::new(h, 0.0, 0.0), Vec3::new(0.0, h, 0.0));
            out.push(ShaderGlobals {
                p: Dual2::new(p, dpdx, dpdy),
                i: Dual2::<Vec3>::constant(dir),
                n: ng,
                ng,
                u: Dual2::new(u, 0.5 * h, 0.0),
                v: Dual2::new(v, 0.0, 0.5 * h),
                dpdu: Vec3::new(2.0, 0.0, 0.0),
                dpdv: Vec3::new(0.0, 2.0, 0.0),
                ps: Dual2::new(p, dpdx, dpdy),
                surfacearea: 4.0,
                raytype: ray::CAMERA,
                ..ShaderGlobals::default()
            });
        }
    }
    out
}

fn main() {
    let count: usize = std::env::args()
        .nth(1)
        .map(|a| a.parse().expect("a number of points"))
        .unwrap_or(40000);
    let side = (count as f64).sqrt().ceil() as usize;
    let pts = points(side);
    let group = network();
    let mut ctx = ShadingContext::new();
    let mut batch = BatchContext::new();
    let batched = std::env::args().any(|a| a == "--batch");
    let mut flat = Flattened::new();
    let mut best = std::time::Duration::MAX;
    let mut sum = 0.0f64;
    for _ in 0..5 {
        sum = 0.0;
        let t = Instant::now();
        let mut checksum = |flat: &Flattened| {
            sum += flat.lobes.len() as f64
                + flat
                    .lobes
                    .iter()
                    .map(|l| l.weight.element_sum() as f64)
                    .sum::<f64>();
        };
        if batched {
            let svc: [&dyn nodal_shadevm::vm::Services; LANES] = [&StServices; LANES];
            for sgs in pts.chunks(LANES) {
                batch.execute(&group, sgs, &svc);
                for l in 0..batch.len() {
                    let root = batch.result_closure(&group, l);
                    batch
                        .arena(l)
                        .flatten_into(root, group.registry(), &mut flat);
                    checksum(&flat);
                }
            }
        } else {
            for sg in &pts {
                ctx.execute(&group, sg, &StServices);
                let root = ctx.result_closure(&group);
                ctx.arena().flatten_into(root, group.registry(), &mut flat);
                checksum(&flat);
            }
        }
        best = best.min(t.elapsed());
    }
    let el = best;
    println!(
        "{} instructions, {} points, {:.3} µs/point, mean lobe checksum {:.6}",
        group.instruction_count(),
        pts.len(),
        el.as_secs_f64() * 1e6 / pts.len() as f64,
        sum / pts.len() as f64
    );
}
