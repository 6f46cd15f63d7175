//! Property: after any sequence of edits, the incrementally maintained scene equals the
//! same scene rebuilt from scratch, the ECS graph is consistent, and a synchronize with no
//! edits changes nothing.

use nodal_engine::Engine;
use nodal_nsi::{Arg, Command, NsiStr, Report, Values};
use proptest::prelude::*;
use std::sync::Arc;

struct Quiet;
impl Report for Quiet {
    fn report(&self, _: nodal_nsi::Diagnostic) {}
}

const NODES: &[(&str, &str)] = &[
    ("t0", "transform"),
    ("t1", "transform"),
    ("t2", "transform"),
    ("m0", "mesh"),
    ("m1", "mesh"),
    ("a0", "attributes"),
    ("a1", "attributes"),
    ("a2", "attributes"),
    ("s0", "set"),
    ("i0", "instances"),
    ("sh0", "shader"),
    ("sh1", "shader"),
    ("c0", "perspectivecamera"),
    (".root", "root"),
];

fn pick(names: &'static [&'static str]) -> impl Strategy<Value = usize> {
    proptest::sample::select(names).prop_map(|n| NODES.iter().position(|(h, _)| *h == n).unwrap())
}

fn handle() -> impl Strategy<Value = usize> {
    0..NODES.len()
}

fn h(i: usize) -> NsiStr {
    NODES[i].0.into()
}

fn matrix(tx: f64, s: f64) -> Arg {
    Arg::double_matrix(
        "transformationmatrix",
        &[[
            s, 0., 0., 0., 0., s, 0., 0., 0., 0., s, 0., tx, 0.5, -tx, 1.,
        ]],
    )
}

fn attr_arg() -> impl Strategy<Value = Arg> {
    prop_oneof![
        (0..2i32).prop_map(|v| Arg::integer("visibility", &[v])),
        (0..2i32).prop_map(|v| Arg::integer("visibility.camera", &[v])),
        (-1..3i32).prop_map(|v| Arg::integer("visibility.priority", &[v])),
        (-1..3i32).prop_map(|v| Arg::integer("visibility.camera.priority", &[v])),
        (0..3u8).prop_map(|v| Arg::triples(
            "Cs",
            nodal_nsi::Type::Color,
            &[[f32::from(v), 0.5, 1.0]]
        )),
        (0..3i32).prop_map(|v| Arg::integer("Cs.priority", &[v])),
        (0..2i32).prop_map(|v| Arg::integer("matte", &[v])),
    ]
}

fn mesh_args(valid: bool, lift: u8) -> Vec<Arg> {
    let z = f32::from(lift);
    let p = Arg::triples(
        "P",
        nodal_nsi::Type::Point,
        &[[0., 0., z], [1., 0., z], [0., 1., z], [1., 1., z]],
    );
    let n = if valid { vec![3, 3] } else { vec![3, 2] };
    vec![
        p,
        Arg::integer("nvertices", &n),
        Arg::integer("P.indices", &[0, 1, 2, 2, 1, 3]),
    ]
}

#[derive(Clone, Debug)]
enum Op {
    Create(usize),
    CreateWrong(usize),
    Delete(usize, bool),
    Rename(usize, usize),
    Matrix(usize, f64, f64),
    MatrixAtTime(usize, f64, f64),
    Attr(usize, Arg),
    DeleteAttr(usize, &'static str),
    /// Valid or not, with its points lifted by the `u8` (a refit when only they change).
    Mesh(usize, bool, u8),
    Instances(Vec<i32>, Vec<i32>),
    Connect(
        usize,
        &'static str,
        usize,
        &'static str,
        i32,
        Option<i32>,
        Option<i32>,
    ),
    Disconnect(Option<usize>, &'static str, Option<usize>, &'static str),
    Sync,
}

fn op() -> impl Strategy<Value = Op> {
    let to_attr = prop_oneof![
        4 => Just("objects"),
        2 => Just("geometryattributes"),
        1 => Just("members"),
        1 => Just("surfaceshader"),
        1 => Just("visibility"),
        1 => Just("sourcemodels"),
        1 => Just("Kd"),
        1 => Just("screens"),
    ];
    prop_oneof![
        3 => handle().prop_map(Op::Create),
        1 => handle().prop_map(Op::CreateWrong),
        1 => (handle(), any::<bool>()).prop_map(|(a, r)| Op::Delete(a, r)),
        1 => (handle(), handle()).prop_map(|(a, b)| Op::Rename(a, b)),
        2 => (handle(), prop_oneof![Just(0.0), Just(1.0), Just(-3.5), Just(1e6)], prop_oneof![Just(1.0), Just(2.0), Just(1e-4)])
            .prop_map(|(a, t, s)| Op::Matrix(a, t, s)),
        1 => (handle(), prop_oneof![Just(0.0), Just(0.5), Just(1.0)], prop_oneof![Just(0.0), Just(2.0)])
            .prop_map(|(a, t, x)| Op::MatrixAtTime(a, t, x)),
        3 => (handle(), attr_arg()).prop_map(|(a, arg)| Op::Attr(a, arg)),
        1 => (handle(), prop_oneof![Just("visibility"), Just("transformationmatrix"), Just("nvertices"), Just("Cs.priority")])
            .prop_map(|(a, n)| Op::DeleteAttr(a, n)),
        2 => (handle(), any::<bool>(), 0..2u8).prop_map(|(a, v, z)| Op::Mesh(a, v, z)),
        1 => (proptest::collection::vec(-1..2i32, 0..4), proptest::collection::vec(0..4i32, 0..2))
            .prop_map(|(mi, dis)| Op::Instances(mi, dis)),
        8 => (pick(&["t0", "t1", "t2", "m0", "m1", "i0", "c0"]), pick(&[".root", "t0", "t1", "t2"]))
            .prop_map(|(a, b)| Op::Connect(a, "", b, "objects", 0, None, None)),
        3 => (pick(&["a0", "a1", "a2"]), pick(&["t0", "t1", "t2", "m0", "m1", "s0", "i0", ".root"]), 0..3i32)
            .prop_map(|(a, b, p)| Op::Connect(a, "", b, "geometryattributes", p, None, None)),
        1 => (pick(&["t0", "t1", "m0", "m1"]), Just(8usize)).prop_map(|(a, b)| Op::Connect(a, "", b, "members", 0, None, None)),
        1 => (pick(&["sh0", "sh1"]), pick(&["a0", "a1", "a2"]), 0..3i32)
            .prop_map(|(a, b, p)| Op::Connect(a, "", b, "surfaceshader", p, None, None)),
        1 => (pick(&["a0", "a1", "a2"]), pick(&["a0", "a1", "a2"]), 0..3i32, 0..2i32)
            .prop_map(|(a, b, p, v)| Op::Connect(a, "", b, "visibility", p, Some(v), None)),
        1 => (pick(&["sh0", "sh1"]), pick(&["sh0", "sh1"])).prop_map(|(a, b)| Op::Connect(a, "out", b, "Kd", 0, None, None)),
        1 => (pick(&["m0", "m1", "t1"]), 0..2i32).prop_map(|(a, i)| Op::Connect(a, "", 9, "sourcemodels", 0, None, Some(i))),
        1 => (handle(), prop_oneof![4 => Just(""), 1 => Just("out")], handle(), to_attr, 0..3i32,
              proptest::option::of(0..2i32), proptest::option::of(0..2i32))
            .prop_map(|(a, fa, b, ta, p, v, i)| Op::Connect(a, fa, b, ta, p, v, i)),
        2 => (proptest::option::weighted(0.8, handle()), prop_oneof![Just(""), Just(".all")],
              proptest::option::weighted(0.8, handle()), prop_oneof![Just("objects"), Just(".all"), Just("geometryattributes")])
            .prop_map(|(a, fa, b, ta)| Op::Disconnect(a, fa, b, ta)),
        2 => Just(Op::Sync),
    ]
}

fn command(op: &Op) -> Option<Command> {
    Some(match op.clone() {
        Op::Create(i) => Command::Create {
            handle: h(i),
            node_type: NODES[i].1.into(),
            args: vec![],
        },
        Op::CreateWrong(i) => Command::Create {
            handle: h(i),
            node_type: "plane".into(),
            args: vec![],
        },
        Op::Delete(i, r) => Command::Delete {
            handle: h(i),
            args: vec![Arg::integer("recursive", &[i32::from(r)])],
        },
        Op::Rename(a, b) => Command::Rename {
            from: h(a),
            to: h(b),
            args: vec![],
        },
        Op::Matrix(i, t, s) => Command::SetAttribute {
            handle: h(i),
            args: vec![matrix(t, s)],
        },
        Op::MatrixAtTime(i, time, x) => Command::SetAttributeAtTime {
            handle: h(i),
            time,
            args: vec![matrix(x, 1.0)],
        },
        Op::Attr(i, a) => Command::SetAttribute {
            handle: h(i),
            args: vec![a],
        },
        Op::DeleteAttr(i, n) => Command::DeleteAttribute {
            handle: h(i),
            name: n.into(),
        },
        Op::Mesh(i, v, z) => Command::SetAttribute {
            handle: h(i),
            args: mesh_args(v, z),
        },
        Op::Instances(mi, dis) => {
            let n = mi.len().max(1);
            let ms: Vec<[f64; 16]> = (0..n)
                .map(|k| {
                    [
                        1., 0., 0., 0., 0., 1., 0., 0., 0., 0., 1., 0., k as f64, 0., 0., 1.,
                    ]
                })
                .collect();
            let mut args = vec![Arg::double_matrix("transformationmatrices", &ms)];
            if !mi.is_empty() {
                args.push(Arg::integer("modelindices", &mi));
            }
            args.push(Arg::integer("disabledinstances", &dis));
            Command::SetAttribute {
                handle: "i0".into(),
                args,
            }
        }
        Op::Connect(a, fa, b, ta, p, v, i) => {
            let mut args = vec![Arg::integer("priority", &[p])];
            if let (Some(v), "visibility") = (v, ta) {
                args.push(Arg::new(
                    "value",
                    nodal_nsi::Type::Integer,
                    Values::I32(vec![v].into()),
                ));
            }
            if let Some(i) = i {
                args.push(Arg::integer("index", &[i]));
            }
            Command::Connect {
                from: h(a),
                from_attr: fa.into(),
                to: h(b),
                to_attr: ta.into(),
                args,
            }
        }
        Op::Disconnect(a, fa, b, ta) => Command::Disconnect {
            from: a.map_or(".all".into(), h),
            from_attr: fa.into(),
            to: b.map_or(".all".into(), h),
            to_attr: ta.into(),
        },
        Op::Sync => return None,
    })
}

fn scratch(e: &mut Engine) -> Engine {
    let mut fresh = Engine::new(Arc::new(Quiet));
    for c in e.dump() {
        nodal_nsi::CommandSink::command(&mut fresh, c, None);
    }
    fresh.synchronize();
    fresh
}

fn check(e: &mut Engine) -> Result<(), TestCaseError> {
    e.check_integrity().map_err(TestCaseError::fail)?;
    let mut fresh = scratch(e);
    fresh.check_integrity().map_err(TestCaseError::fail)?;
    prop_assert_eq!(e.instances(), fresh.instances());
    let cams: Vec<_> = e
        .cameras()
        .into_iter()
        .map(|c| (c.path, c.world.nsi_array().map(f64::to_bits)))
        .collect();
    let fcams: Vec<_> = fresh
        .cameras()
        .into_iter()
        .map(|c| (c.path, c.world.nsi_array().map(f64::to_bits)))
        .collect();
    prop_assert_eq!(cams, fcams);
    prop_assert_eq!(e.path_count(), fresh.path_count());
    let again = e.synchronize();
    prop_assert!(
        again.is_empty(),
        "a synchronize without edits changed {:?}",
        again
    );
    Ok(())
}

/// An engine where most nodes exist, so that edits have something to act on.
fn seeded() -> Engine {
    let mut e = Engine::new(Arc::new(Quiet));
    for i in 0..NODES.len() {
        nodal_nsi::CommandSink::command(&mut e, command(&Op::Create(i)).unwrap(), None);
    }
    for m in [3, 4] {
        nodal_nsi::CommandSink::command(&mut e, command(&Op::Mesh(m, true, 0)).unwrap(), None);
    }
    let root = Command::Connect {
        from: "t0".into(),
        from_attr: "".into(),
        to: ".root".into(),
        to_attr: "objects".into(),
        args: vec![],
    };
    nodal_nsi::CommandSink::command(&mut e, root, None);
    e.synchronize();
    e
}

/// The handles an edit names.
fn touched(c: &Command) -> Vec<NsiStr> {
    match c {
        Command::Create { handle, .. }
        | Command::Delete { handle, .. }
        | Command::SetAttribute { handle, .. }
        | Command::SetAttributeAtTime { handle, .. }
        | Command::DeleteAttribute { handle, .. } => vec![handle.clone()],
        Command::Connect { from, to, .. } | Command::Disconnect { from, to, .. } => {
            vec![from.clone(), to.clone()]
        }
        _ => vec![],
    }
}

/// Everything an edit of `seeds` can reach: along connections from source to destination,
/// and from a set to its members (a set's attributes apply to them).
fn downstream(e: &mut Engine, seeds: &[NsiStr]) -> std::collections::HashSet<NsiStr> {
    let edges: Vec<(NsiStr, NsiStr, NsiStr)> = e
        .dump()
        .into_iter()
        .filter_map(|c| match c {
            Command::Connect {
                from, to, to_attr, ..
            } => Some((from, to, to_attr)),
            _ => None,
        })
        .collect();
    let mut seen: std::collections::HashSet<NsiStr> = seeds.iter().cloned().collect();
    let mut stack: Vec<NsiStr> = seeds.to_vec();
    while let Some(n) = stack.pop() {
        for (f, t, ta) in &edges {
            let next = if *f == n {
                Some(t)
            } else if *t == n && ta == "members" {
                Some(f)
            } else {
                None
            };
            if let Some(x) = next
                && seen.insert(x.clone())
            {
                stack.push(x.clone());
            }
        }
    }
    seen
}

fn instance_map(
    e: &Engine,
) -> std::collections::HashMap<(Vec<NsiStr>, Vec<u32>), nodal_engine::InstanceView> {
    e.instances()
        .into_iter()
        .map(|i| ((i.path.clone(), i.instance_indices.clone()), i))
        .collect()
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 200, ..ProptestConfig::default() })]

    /// Locality: after one edit, every instance that appeared, vanished or changed has on
    /// its path a node the edit can reach (or one that the edit deleted).
    #[test]
    fn an_edit_changes_only_what_it_reaches(setup in proptest::collection::vec(op(), 1..40), edits in proptest::collection::vec(op(), 1..20)) {
        let mut e = seeded();
        for op in &setup {
            if let Some(c) = command(op) {
                nodal_nsi::CommandSink::command(&mut e, c, None);
            }
        }
        e.synchronize();
        for op in &edits {
            let Some(c) = command(op) else { continue };
            let all = touched(&c).iter().any(|h| h == ".all");
            if all || matches!(c, Command::Rename { .. }) || touched(&c).is_empty() {
                // Wildcards and renames touch every handle they name; nothing to check.
                nodal_nsi::CommandSink::command(&mut e, c, None);
                e.synchronize();
                continue;
            }
            let before_handles: std::collections::HashSet<NsiStr> = e.handles().into_iter().collect();
            let mut reach = downstream(&mut e, &touched(&c));
            let before = instance_map(&e);
            nodal_nsi::CommandSink::command(&mut e, c.clone(), None);
            e.synchronize();
            let after_handles: std::collections::HashSet<NsiStr> = e.handles().into_iter().collect();
            let gone: Vec<NsiStr> = before_handles.difference(&after_handles).cloned().collect();
            reach.extend(downstream(&mut e, &touched(&c)));
            reach.extend(gone.iter().cloned());
            let after = instance_map(&e);
            for (key, view) in before.iter().chain(after.iter()) {
                let changed = before.get(key) != after.get(key);
                if changed {
                    prop_assert!(
                        view.path.iter().any(|h| reach.contains(h)),
                        "{c:?} changed instance {:?}, outside what it reaches {reach:?}", view.path
                    );
                }
            }
        }
    }

    /// A snapshot after edits that kept the structure (the last one, patched) equals the
    /// one the engine builds from its path tree. An unconnected new node changes nothing a
    /// snapshot shows but forces the build, so the two are compared in the same engine
    /// (two engines fed the same edits may number their paths differently).
    #[test]
    fn patched_snapshots_equal_built_ones(ops in proptest::collection::vec(op(), 1..60), syncs in any::<u64>()) {
        let shown = |s: &nodal_engine::RenderSnapshot| {
            let mut s = s.clone();
            s.generation = 0;
            format!("{s:?}")
        };
        let mut e = seeded();
        let mut held = Vec::new();
        for (k, op) in ops.iter().enumerate() {
            if let Some(c) = command(op) {
                nodal_nsi::CommandSink::command(&mut e, c, None);
                if syncs >> (k % 64) & 1 == 0 {
                    continue;
                }
            }
            e.synchronize();
            let last = e.snapshot();
            if k % 3 == 0 {
                let probe = Command::Create {
                    handle: format!("probe{k}").as_str().into(),
                    node_type: "transform".into(),
                    args: vec![],
                };
                nodal_nsi::CommandSink::command(&mut e, probe, None);
                e.synchronize();
                prop_assert_eq!(shown(&last), shown(&e.snapshot()));
            }
            // Holding some (as a renderer still reading them would) makes the next
            // snapshot copy them; the others it may reuse in place.
            if k % 2 == 0 {
                held.push(last);
            }
        }
    }

    #[test]
    fn incremental_equals_scratch(ops in proptest::collection::vec(op(), 1..60)) {
        let mut e = seeded();
        for op in &ops {
            match command(op) {
                Some(c) => nodal_nsi::CommandSink::command(&mut e, c, None),
                None => {
                    e.synchronize();
                    check(&mut e)?;
                }
            }
        }
        e.synchronize();
        check(&mut e)?;
    }
}
