//! Batched shading gives, for every point, exactly what shading that point alone gives:
//! every symbol of every layer bit for bit, the closures, the messages. Over every test and
//! library shader, on globals that send the points of a batch down different branches, and
//! on partial batches.

mod vm_harness;

#[path = "../../benches/common/shade_network.rs"]
mod shade_network;

use glam::Vec3;
use nodal_shadevm::closure::{ClosureRegistry, Flattened};
use nodal_shadevm::noise::Dual2;
use nodal_shadevm::vm::{
    BatchContext, LANES, Services, ShaderGlobals, ShaderGroup, ShadingContext, Value, ray,
};
use vm_harness::*;

/// Globals that vary in everything a shader branches on: position, the view direction
/// (facing and back-facing), u and v, the ray type.
fn globals(count: usize) -> Vec<ShaderGlobals> {
    (0..count)
        .map(|k| {
            let mut sg = grid(
                (k % 7) as u32,
                (k / 7) as u32,
                7,
                1 + count.div_ceil(7) as u32,
            );
            let t = k as f32 * 0.61;
            let dir = Vec3::new(
                t.sin() * 0.7,
                t.cos() * 0.4,
                if k % 3 == 0 { 0.6 } else { -1.0 },
            );
            sg.i = Dual2::<Vec3>::constant(dir.normalize());
            sg.n = Vec3::new(0.3 * t.cos(), 0.2, 1.0).normalize();
            sg.backfacing = k % 5 == 1;
            sg.raytype = if k % 4 == 3 { ray::SHADOW } else { ray::CAMERA };
            sg.surfacearea = 1.0 + k as f32;
            sg
        })
        .collect()
}

/// Every symbol of every layer of a finished shade, floats as bits (NaN equals NaN).
fn state(ctx: &ShadingContext, g: &ShaderGroup) -> Vec<String> {
    let mut out = Vec::new();
    for (l, layer) in g.layers().iter().enumerate() {
        for s in &layer.shader.symbols {
            let v = match ctx.value(g, l, &s.name) {
                Some(Value::Float(f)) => {
                    format!("{:?}", f.iter().map(|x| x.to_bits()).collect::<Vec<_>>())
                }
                Some(v) => format!("{v:?}"),
                None => continue,
            };
            out.push(format!("{}.{} = {v}", layer.name, s.name));
        }
    }
    let mut flat = Flattened::new();
    ctx.arena()
        .flatten_into(ctx.result_closure(g), g.registry(), &mut flat);
    out.push(format!("lobes {:?}", flat.lobes));
    out
}

/// Shades `sgs` one point at a time and in batches of `LANES` (the last one partial), and
/// compares every point's state and the messages.
fn same_both_ways(g: &ShaderGroup, sgs: &[ShaderGlobals], what: &str) {
    let (one_svc, batch_svc) = (TestServices::default(), TestServices::default());
    let mut one = ShadingContext::new();
    let alone: Vec<Vec<String>> = sgs
        .iter()
        .map(|sg| {
            one.execute(g, sg, &one_svc);
            state(&one, g)
        })
        .collect();
    let mut batch = BatchContext::new();
    let lanes: Vec<&dyn Services> = vec![&batch_svc; LANES];
    for (c, chunk) in sgs.chunks(LANES).enumerate() {
        batch.execute(g, chunk, &lanes[..chunk.len()]);
        assert_eq!(batch.len(), chunk.len());
        for l in 0..chunk.len() {
            let root = batch.result_closure(g, l);
            let got = state(batch.lane(l), g);
            assert_eq!(
                got,
                alone[c * LANES + l],
                "{what}: point {} of {}",
                c * LANES + l,
                sgs.len()
            );
            assert_eq!(root, batch.lane(l).result_closure(g), "{what}");
        }
    }
    assert_eq!(batch_svc.out(), one_svc.out(), "{what}: printf text");
    assert_eq!(batch_svc.errors(), one_svc.errors(), "{what}: messages");
}

const TEST_SHADERS: &[&str] = &[
    "arith",
    "arrays",
    "closures",
    "control",
    "geom",
    "initexpr",
    "strings",
    "structs",
    "vm_access",
    "vm_batch",
    "vm_batch_messages",
    "vm_arith",
    "vm_chain",
    "vm_closures",
    "vm_color",
    "vm_derivs",
    "vm_env",
    "vm_expr",
    "vm_flow",
    "vm_math",
    "vm_matrix",
    "vm_noise",
    "vm_ops",
    "vm_query",
    "vm_range",
    "vm_spline",
    "vm_strings",
];

#[test]
fn every_test_shader_batched_equals_one_point() {
    let sgs = globals(3 * LANES + 5);
    let mut batched = Vec::new();
    for name in TEST_SHADERS {
        let g = single(name, vec![]);
        if g.batchable().is_ok() {
            batched.push(*name);
        }
        same_both_ways(&g, &sgs, name);
    }
    // Those with printf or string building run point by point; the others batched.
    assert!(batched.len() >= 9, "batched: {batched:?}");
}

#[test]
fn every_library_shader_batched_equals_one_point() {
    let sgs = globals(2 * LANES + 3);
    let mut batched = 0;
    for &(name, _) in nodal_shadevm::library::SHADERS {
        let shader = nodal_shadevm::library::get(name).expect("a library shader");
        let g = ShaderGroup::single(shader, vec![], ClosureRegistry::standard())
            .unwrap_or_else(|e| panic!("{name}: {e}"));
        batched += usize::from(g.batchable().is_ok());
        same_both_ways(&g, &sgs, name);
    }
    assert!(batched >= 10, "{batched} library shaders batched");
}

#[test]
fn the_bench_network_batched_equals_one_point() {
    let g = shade_network::network();
    assert_eq!(g.batchable(), Ok(()));
    same_both_ways(&g, &globals(5 * LANES), "fbm → standardsurface ← checker");
}

#[test]
fn points_that_part_at_a_branch_finish_alone_with_their_own_results() {
    // vm_batch branches on u, loops a number of times that depends on u, indexes out of
    // range for some v, and picks its closure by the facing: a batch of points along u
    // parts at each of these.
    let g = single("vm_batch", vec![]);
    assert_eq!(g.batchable(), Ok(()));
    let sgs = globals(4 * LANES + 3);
    same_both_ways(&g, &sgs, "vm_batch");
    // The points really differ (so the comparison above covered several paths).
    let mut ctx = ShadingContext::new();
    let svc = TestServices::default();
    let iouts: std::collections::BTreeSet<i32> = sgs
        .iter()
        .map(|sg| {
            ctx.execute(&g, sg, &svc);
            ints(&ctx, &g, 0, "iout")[0]
        })
        .collect();
    assert!(iouts.len() >= 3, "{iouts:?}");
    // A uniform batch (every point the same) never parts.
    same_both_ways(
        &g,
        &vec![sgs[3].clone(); LANES],
        "vm_batch, one point eight times",
    );
}

#[test]
fn a_batch_says_its_points_problems_in_point_order() {
    // Point 0 meets the second index out of range, point 1 the first: one point at a
    // time says point 0's, then point 1's; so must a batch, which runs each instruction
    // for both points before the next.
    let g = single("vm_batch_messages", vec![]);
    assert_eq!(g.batchable(), Ok(()));
    let at = |u: f32, v: f32| {
        let mut sg = grid(0, 0, 2, 2);
        (sg.u.val, sg.v.val) = (u, v);
        sg
    };
    let sgs = [at(0.1, 0.9), at(0.9, 0.1), at(0.95, 0.95), at(0.2, 0.3)];
    same_both_ways(&g, &sgs, "two points, two problems");
    let svc = TestServices::default();
    let mut batch = BatchContext::new();
    batch.execute(&g, &sgs, &vec![&svc as &dyn Services; sgs.len()]);
    let said = svc.errors();
    let (second, first) = (said.find("osl:14"), said.find("osl:13"));
    assert!(
        second.is_some() && first.is_some() && second < first,
        "{said}"
    );
    // Globals no instruction reads still hold each point's values (P here).
    same_both_ways(&g, &globals(2 * LANES + 1), "globals nobody reads");
}

#[test]
fn a_large_array_read_by_a_run_time_index_keeps_its_group_point_by_point() {
    // Lane by lane, an element access copies the whole array in and out for every point:
    // the group is shaded point by point instead (and gives the same results).
    let g = single("vm_batch_bigarray", vec![]);
    let why = g.batchable().expect_err("a 200-float array by index");
    assert!(why.contains("SetF") || why.contains("GetF"), "{why}");
    same_both_ways(&g, &globals(LANES + 3), "vm_batch_bigarray");
}

#[test]
fn groups_with_printf_are_shaded_point_by_point_in_scanline_order() {
    let g = single("vm_flow", vec![]);
    let why = g
        .batchable()
        .expect_err("printf keeps the group point by point");
    assert!(why.contains("Printf"), "{why}");
    same_both_ways(&g, &globals(LANES + 2), "vm_flow");
}

#[test]
fn a_batch_reports_a_problem_once_as_one_context_does() {
    // vm_batch indexes out of range for some points: one context reports the op once, and
    // so does a batch of eight points, not once per point.
    let g = single("vm_batch", vec![]);
    assert_eq!(g.batchable(), Ok(()));
    let svc = TestServices::default();
    let lanes: Vec<&dyn Services> = vec![&svc; LANES];
    let mut batch = BatchContext::new();
    let sgs = globals(3 * LANES);
    for _ in 0..2 {
        for chunk in sgs.chunks(LANES) {
            batch.execute(&g, chunk, &lanes);
        }
    }
    let one = TestServices::default();
    let mut ctx = ShadingContext::new();
    for sg in sgs.iter().chain(&sgs) {
        ctx.execute(&g, sg, &one);
    }
    assert_eq!(
        one.errors().matches("out of range").count(),
        1,
        "{}",
        one.errors()
    );
    assert_eq!(svc.errors(), one.errors());
}

#[test]
fn an_empty_batch_shades_nothing() {
    let g = shade_network::network();
    let mut batch = BatchContext::new();
    batch.execute(&g, &[], &[]);
    assert!(batch.is_empty());
}
