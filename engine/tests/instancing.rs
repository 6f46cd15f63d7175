//! Rule tests of issue 3, part 2: instancing (one render instance per path, instances of
//! instances, f64 world matrices in NSI's row-vector convention, motion samples, the
//! `instances` node, cameras and the output chain) and the change reports of edits.

mod common;

use common::*;
use nodal_engine::xform::Motion;
use nodal_nsi::{Code, Level};

// ---------------------------------------------------------------------------------------
// 4. Instancing

#[test]
fn a_geometry_under_two_transforms_renders_twice() {
    let s = Scene::quiet(&format!(
        "{}{}{}Connect \"m\" \"\" \"t1\" \"objects\"\nConnect \"m\" \"\" \"t2\" \"objects\"\n",
        triangle("m"),
        transform_under("t1", ".root", [1.0, 0.0, 0.0]),
        transform_under("t2", ".root", [0.0, 2.0, 0.0]),
    ));
    let inst = s.engine.instances();
    assert_eq!(inst.len(), 2);
    assert_eq!(strings(&inst[0].path), [".root", "t1", "m"]);
    assert_eq!(strings(&inst[1].path), [".root", "t2", "m"]);
    assert!(inst.iter().all(|i| i.geometry == "m" && i.ty == "mesh"));
    assert_eq!(translation(&inst[0].world), [1.0, 0.0, 0.0]);
    assert_eq!(translation(&inst[1].world), [0.0, 2.0, 0.0]);
}

/// A transform subtree connected under two transforms, three levels deep: 2×2×2 paths,
/// each with the sum of its own translations.
#[test]
fn instances_of_instances_three_levels_deep() {
    let mut src = triangle("m");
    for (h, t) in [("z1", 100.0), ("z2", 200.0)] {
        src += &transform_under(h, ".root", [0.0, 0.0, t]);
    }
    for (h, t) in [("y1", 10.0), ("y2", 20.0)] {
        src += &transform_under(h, "z1", [0.0, t, 0.0]);
        src += &format!("Connect \"{h}\" \"\" \"z2\" \"objects\"\n");
    }
    for (h, t) in [("x1", 1.0), ("x2", 2.0)] {
        src += &transform_under(h, "y1", [t, 0.0, 0.0]);
        src += &format!("Connect \"{h}\" \"\" \"y2\" \"objects\"\n");
        src += &format!("Connect \"m\" \"\" \"{h}\" \"objects\"\n");
    }
    let s = Scene::quiet(&src);
    let inst = s.engine.instances();
    assert_eq!(inst.len(), 8);
    for i in &inst {
        let p = strings(&i.path);
        let num = |h: &str| -> f64 {
            let k: f64 = h[1..].parse().unwrap();
            match &h[..1] {
                "x" => k,
                "y" => k * 10.0,
                _ => k * 100.0,
            }
        };
        assert_eq!(p.len(), 5);
        assert_eq!(p[0], ".root");
        assert_eq!(p[4], "m");
        assert_eq!(
            translation(&i.world),
            [num(&p[3]), num(&p[2]), num(&p[1])],
            "{p:?}"
        );
    }
    let mut all: Vec<Vec<String>> = s.paths();
    all.dedup();
    assert_eq!(all.len(), 8, "distinct paths");
    // Every transform path exists too: 2 + 4 + 8, plus 8 geometry paths and the root.
    assert_eq!(s.engine.path_count(), 1 + 2 + 4 + 8 + 8);

    // Moving a middle transform recomputes its two copies: y1, x1, x2 and the two meshes
    // below each.
    let mut s = s;
    let r = s.sync(&format!(
        "SetAttribute \"y1\" {}",
        translate(0.0, 11.0, 0.0)
    ));
    s.expect_quiet();
    assert_eq!(r.paths_recomputed, 10);
    assert_eq!(r.instances_moved, 4);
    assert!(r.blas_build.is_empty() && r.blas_refit.is_empty());
    assert_eq!(
        translation(&s.instance(&[".root", "z2", "y1", "x2", "m"]).world),
        [2.0, 11.0, 200.0]
    );
}

fn rotation_z(deg: f64) -> [f64; 16] {
    let (s, c) = deg.to_radians().sin_cos();
    // Row vectors: p' = p · M, so the first row is the image of the x axis.
    [c, s, 0., 0., -s, c, 0., 0., 0., 0., 1., 0., 0., 0., 0., 1.]
}

fn matrix_attr(m: &[f64; 16]) -> String {
    let v: Vec<String> = m.iter().map(|x| format!("{x:?}")).collect();
    format!(
        "\"transformationmatrix\" \"doublematrix\" 1 [{}]",
        v.join(" ")
    )
}

/// Row-vector product a · b (NSI convention: apply a, then b).
fn row_mul(a: &[f64; 16], b: &[f64; 16]) -> [f64; 16] {
    let mut r = [0.0; 16];
    for i in 0..4 {
        for j in 0..4 {
            r[i * 4 + j] = (0..4).map(|k| a[i * 4 + k] * b[k * 4 + j]).sum();
        }
    }
    r
}

#[test]
fn world_matrices_compose_child_first_in_row_vector_convention() {
    // Child translates by x = 1, parent rotates 90° about z: the child's origin ends at
    // (0, 1, 0). The other order (rotate, then translate) would give (1, 0, 0).
    let rot90 = [
        0., 1., 0., 0., -1., 0., 0., 0., 0., 0., 1., 0., 0., 0., 0., 1.,
    ];
    let s = Scene::quiet(&format!(
        "{}Create \"parent\" \"transform\"\nSetAttribute \"parent\" {}\nConnect \"parent\" \"\" \".root\" \"objects\"\n{}Connect \"m\" \"\" \"child\" \"objects\"\n",
        triangle("m"),
        matrix_attr(&rot90),
        transform_under("child", "parent", [1.0, 0.0, 0.0]),
    ));
    let w = static_matrix(&s.instance(&[".root", "parent", "child", "m"]).world);
    assert_eq!(
        w,
        [
            0., 1., 0., 0., -1., 0., 0., 0., 0., 0., 1., 0., 0., 1., 0., 1.
        ]
    );

    // A general case, checked against the row-vector product child · parent.
    let child = {
        let mut m = rotation_z(-20.0);
        m[12] = 1.0;
        m[13] = 2.0;
        m[14] = 3.0;
        m
    };
    let parent = {
        let mut m = rotation_z(30.0);
        m[12] = 10.0;
        m[13] = -4.0;
        m
    };
    let s = Scene::quiet(&format!(
        "{}Create \"p\" \"transform\"\nSetAttribute \"p\" {}\nConnect \"p\" \"\" \".root\" \"objects\"\nCreate \"c\" \"transform\"\nSetAttribute \"c\" {}\nConnect \"c\" \"\" \"p\" \"objects\"\nConnect \"m\" \"\" \"c\" \"objects\"\n",
        triangle("m"),
        matrix_attr(&parent),
        matrix_attr(&child),
    ));
    let w = static_matrix(&s.instance(&[".root", "p", "c", "m"]).world);
    let expected = row_mul(&child, &parent);
    for k in 0..16 {
        assert!(
            (w[k] - expected[k]).abs() < 1e-12,
            "{k}: {w:?} vs {expected:?}"
        );
    }
    // The child's origin: (1, 2, 3) rotated 30° about z, then moved by (10, -4, 0).
    let (sn, cs) = 30f64.to_radians().sin_cos();
    let origin = [1.0 * cs - 2.0 * sn + 10.0, 1.0 * sn + 2.0 * cs - 4.0, 3.0];
    for k in 0..3 {
        assert!((w[12 + k] - origin[k]).abs() < 1e-12);
    }
    let swapped = row_mul(&parent, &child);
    let apart: f64 = (12..15).map(|k| (swapped[k] - w[k]).powi(2)).sum();
    assert!(apart.sqrt() > 1.0, "the order matters");
}

#[test]
fn world_matrices_are_f64() {
    // 1e9 + 0.375 is exact in f64 and far from any f32.
    let s = Scene::quiet(&format!(
        "{}{}{}Connect \"m\" \"\" \"b\" \"objects\"\n",
        triangle("m"),
        transform_under("a", ".root", [0.125, 0.0, 0.0]),
        transform_under("b", "a", [1e9 + 0.25, 0.0, 0.0]),
    ));
    let t = translation(&s.instance(&[".root", "a", "b", "m"]).world);
    assert_eq!(t[0], 1_000_000_000.375);
}

#[test]
fn motion_samples_up_the_chain_give_the_union_of_times() {
    let s = Scene::quiet(&format!(
        r#"{}{}
Create "parent" "transform"
Connect "parent" "" "grand" "objects"
SetAttributeAtTime "parent" 0 {}
SetAttributeAtTime "parent" 1 {}
Create "child" "transform"
Connect "child" "" "parent" "objects"
SetAttributeAtTime "child" 0.75 {}
SetAttributeAtTime "child" 0.25 {}
Connect "m" "" "child" "objects"
"#,
        triangle("m"),
        transform_under("grand", ".root", [100.0, 0.0, 0.0]),
        translate(0.0, 0.0, 0.0),
        translate(0.0, 10.0, 0.0),
        translate(3.0, 0.0, 0.0),
        translate(1.0, 0.0, 0.0),
    ));
    let world = s
        .instance(&[".root", "grand", "parent", "child", "m"])
        .world;
    let Motion::Samples(v) = &world else {
        panic!("expected samples: {world:?}");
    };
    let got: Vec<(f64, [f64; 3])> = v
        .iter()
        .map(|(t, m)| (*t, [m.w_axis.x, m.w_axis.y, m.w_axis.z]))
        .collect();
    // The parent moves linearly in y over [0, 1]; the child is clamped to its samples
    // outside [0.25, 0.75]; the grandparent adds a static x = 100.
    assert_eq!(
        got,
        [
            (0.0, [101.0, 0.0, 0.0]),
            (0.25, [101.0, 2.5, 0.0]),
            (0.75, [103.0, 7.5, 0.0]),
            (1.0, [103.0, 10.0, 0.0]),
        ]
    );
}

fn translations(xs: &[f64]) -> String {
    let v: Vec<String> = xs
        .iter()
        .map(|x| format!("1 0 0 0 0 1 0 0 0 0 1 0 {x} 0 0 1"))
        .collect();
    format!(
        "\"transformationmatrices\" \"doublematrix\" {} [{}]",
        xs.len(),
        v.join(" ")
    )
}

#[test]
fn instances_node_expands_models_by_index() {
    let mut s = Scene::quiet(&format!(
        r#"{}{}
Create "inst" "instances"
Connect "inst" "" ".root" "objects"
Connect "ma" "" "inst" "sourcemodels" "index" "int" 1 1
Connect "mb" "" "inst" "sourcemodels" "index" "int" 1 0
SetAttribute "inst" {} "modelindices" "int" 5 [0 1 1 -1 0] "disabledinstances" "int" 1 [4]
"#,
        triangle("ma"),
        triangle("mb"),
        translations(&[0.0, 1.0, 2.0, 3.0, 4.0]),
    ));
    let got: Vec<(Vec<String>, Vec<u32>, f64)> = s
        .engine
        .instances()
        .iter()
        .map(|i| {
            (
                strings(&i.path),
                i.instance_indices.clone(),
                translation(&i.world)[0],
            )
        })
        .collect();
    // modelindices select by the connections' `index`, not their order; -1 hides element 3;
    // element 4 is disabled.
    let path = |m: &str| vec![".root".to_string(), "inst".into(), m.into()];
    assert_eq!(
        got,
        [
            (path("ma"), vec![1], 1.0),
            (path("ma"), vec![2], 2.0),
            (path("mb"), vec![0], 0.0),
        ]
    );
    let r = s.sync("SetAttribute \"inst\" \"disabledinstances\" \"int\" 0 []");
    s.expect_quiet();
    assert_eq!(r.instances_added, 1);
    assert_eq!(r.instances_removed, 0);
    let last = s.engine.instances().pop().unwrap();
    assert_eq!(
        (
            strings(&last.path),
            last.instance_indices,
            translation(&last.world)[0]
        ),
        (path("mb"), vec![4], 4.0)
    );
    let r = s.sync("SetAttribute \"inst\" \"modelindices\" \"int\" 5 [-1 -1 -1 -1 -1]");
    s.expect_quiet();
    assert_eq!(r.instances_removed, 4);
    assert!(s.paths().is_empty());
}

/// An instanced model's own transform is applied first, then the instance matrix, then the
/// transforms above the `instances` node.
#[test]
fn instances_node_composes_model_instance_and_parent() {
    let rot90 = [
        0., 1., 0., 0., -1., 0., 0., 0., 0., 0., 1., 0., 0., 0., 0., 1.,
    ];
    let v: Vec<String> = rot90.iter().map(|x| format!("{x:?}")).collect();
    let s = Scene::quiet(&format!(
        r#"{}{}{}
Create "inst" "instances"
Connect "inst" "" "up" "objects"
Connect "model" "" "inst" "sourcemodels"
Connect "m" "" "model" "objects"
SetAttribute "inst" "transformationmatrices" "doublematrix" 1 [{}]
"#,
        triangle("m"),
        transform_under("up", ".root", [0.0, 0.0, 100.0]),
        "Create \"model\" \"transform\"\nSetAttribute \"model\" ".to_string()
            + &translate(1.0, 0.0, 0.0)
            + "\n",
        v.join(" "),
    ));
    let i = s.instance(&[".root", "up", "inst", "model", "m"]);
    assert_eq!(i.instance_indices, [0]);
    assert_eq!(translation(&i.world), [0.0, 1.0, 100.0]);
}

#[test]
fn instances_node_reports_malformed_lists() {
    let mut s = Scene::new();
    s.sync(&format!(
        r#"{}
Create "inst" "instances"
Connect "inst" "" ".root" "objects"
Connect "m" "" "inst" "sourcemodels" "index" "int" 1 0
SetAttribute "inst" {} "modelindices" "int" 2 [0 7]
"#,
        triangle("m"),
        translations(&[0.0, 1.0, 2.0]),
    ));
    s.expect_all(&[
        (
            Level::Warning,
            Code::INVALID_ATTRIBUTE,
            &["\"inst\"", "\"modelindices\" has 2 values for 3 instances"],
        ),
        (
            Level::Warning,
            Code::INVALID_ATTRIBUTE,
            &["\"inst\"", "1 instance(s) select a model index"],
        ),
    ]);
    // Element 0 (model 0), element 1 selects a missing model, element 2 has no
    // modelindices entry and uses model 0.
    let idx: Vec<Vec<u32>> = s
        .engine
        .instances()
        .into_iter()
        .map(|i| i.instance_indices)
        .collect();
    assert_eq!(idx, [[0], [2]]);
}

#[test]
fn a_camera_under_two_transforms_is_two_views() {
    let s = Scene::quiet(&format!(
        r#"{}{}
Create "cam" "perspectivecamera"
Connect "cam" "" "t1" "objects"
Connect "cam" "" "t2" "objects"
Create "scr" "screen"
Connect "scr" "" "cam" "screens"
"#,
        transform_under("t1", ".root", [1.0, 0.0, 0.0]),
        transform_under("t2", ".root", [2.0, 0.0, 0.0]),
    ));
    let cams = s.engine.cameras();
    assert_eq!(cams.len(), 2);
    assert_eq!(strings(&cams[0].path), [".root", "t1", "cam"]);
    assert_eq!(strings(&cams[1].path), [".root", "t2", "cam"]);
    for (c, x) in cams.iter().zip([1.0, 2.0]) {
        assert_eq!(c.camera, "cam");
        assert_eq!(c.ty, "perspectivecamera");
        assert_eq!(translation(&c.world), [x, 0.0, 0.0]);
        assert_eq!(strings(&c.screens), ["scr"]);
    }
    // Cameras are not render instances.
    assert!(s.engine.instances().is_empty());
}

#[test]
fn outputs_list_the_chain_from_driver_to_camera() {
    let mut s = Scene::quiet(
        r#"
Create "cam" "perspectivecamera"
Connect "cam" "" ".root" "objects"
Create "scr" "screen"
Connect "scr" "" "cam" "screens"
Create "beauty" "outputlayer"
Create "depth" "outputlayer"
Connect "beauty" "" "scr" "outputlayers"
Connect "depth" "" "scr" "outputlayers"
Create "exr" "outputdriver"
Create "disp" "outputdriver"
Connect "exr" "" "beauty" "outputdrivers"
Connect "exr" "" "depth" "outputdrivers"
Connect "disp" "" "beauty" "outputdrivers"
Create "lost" "perspectivecamera"
Create "lostscr" "screen"
Connect "lostscr" "" "lost" "screens"
"#,
    );
    let o = s.engine.outputs();
    let screens: Vec<(String, Vec<String>)> = o
        .screens
        .iter()
        .map(|(h, c)| (h.to_string(), strings(c)))
        .collect();
    assert_eq!(screens, [("scr".to_string(), vec!["cam".to_string()])]);
    let layers: Vec<(String, Vec<String>, Vec<String>)> = o
        .layers
        .iter()
        .map(|(h, sc, d)| (h.to_string(), strings(sc), strings(d)))
        .collect();
    let own = |v: &[&str]| v.iter().map(|x| x.to_string()).collect::<Vec<_>>();
    assert_eq!(
        layers,
        [
            ("beauty".to_string(), own(&["scr"]), own(&["exr", "disp"])),
            ("depth".to_string(), own(&["scr"]), own(&["exr"])),
        ]
    );
    assert_eq!(strings(&o.drivers), ["disp", "exr"]);
    // A camera without a path has no outputs; connecting it brings its chain in.
    let r = s.sync("Connect \"lost\" \"\" \".root\" \"objects\"");
    s.expect_quiet();
    assert!(r.cameras_changed);
    assert_eq!(s.engine.outputs().screens.len(), 2);
}

// ---------------------------------------------------------------------------------------
// 6. Change reports

fn hierarchy() -> Scene {
    // .root ─ A ─ B ─ m1
    //         │   └ C ─ m2
    //         └ m3
    // .root ─ D ─ m4
    Scene::quiet(&format!(
        "{}{}{}{}{}{}{}{}Connect \"m1\" \"\" \"B\" \"objects\"\nConnect \"m2\" \"\" \"C\" \"objects\"\nConnect \"m3\" \"\" \"A\" \"objects\"\nConnect \"m4\" \"\" \"D\" \"objects\"\n",
        triangle("m1"),
        triangle("m2"),
        triangle("m3"),
        triangle("m4"),
        transform_under("A", ".root", [0.0; 3]),
        transform_under("B", "A", [0.0; 3]),
        transform_under("C", "B", [0.0; 3]),
        transform_under("D", ".root", [0.0; 3]),
    ))
}

#[test]
fn a_no_op_synchronize_is_empty() {
    let mut s = hierarchy();
    let r = s.sync("");
    assert!(r.is_empty(), "{r:?}");
    assert_eq!(r, nodal_engine::ChangeReport::default());
    // Twice in a row after an edit.
    s.sync(&format!("SetAttribute \"B\" {}", translate(1.0, 0.0, 0.0)));
    assert!(s.sync("").is_empty());
}

#[test]
fn setting_an_attribute_to_its_current_value_is_empty() {
    let mut s = hierarchy();
    s.sync(&format!(
        "{}Create \"sh\" \"shader\"\nSetAttribute \"sh\" \"roughness\" \"float\" 1 0.5\nConnect \"sh\" \"\" \"a\" \"surfaceshader\"\n",
        attributes_on("a", "m1", "\"Cs\" \"color\" 1 [1 0 0]")
    ));
    s.expect_quiet();
    let r = s.sync(&format!(
        "SetAttribute \"A\" {}\nSetAttribute \"a\" \"Cs\" \"color\" 1 [1 0 0]\nSetAttribute \"sh\" \"roughness\" \"float\" 1 0.5\nSetAttribute \"m1\" \"P\" \"point\" 3 [0 0 0 1 0 0 0 1 0]",
        translate(0.0, 0.0, 0.0)
    ));
    s.expect_quiet();
    assert_eq!(r.commands_applied, 4);
    assert!(r.is_empty(), "{r:?}");
    // The same for a time sample given again.
    let sample = format!("SetAttributeAtTime \"D\" 0.5 {}", translate(0.0, 1.0, 0.0));
    s.sync(&sample);
    let r = s.sync(&sample);
    s.expect_quiet();
    assert!(r.is_empty(), "{r:?}");
}

#[test]
fn moving_a_transform_recomputes_only_its_subtree() {
    let mut s = hierarchy();
    let r = s.sync(&format!("SetAttribute \"B\" {}", translate(1.0, 0.0, 0.0)));
    s.expect_quiet();
    // B, m1, C, m2.
    assert_eq!(r.paths_recomputed, 4);
    assert_eq!(r.instances_moved, 2);
    assert_eq!(r.attributes_changed, 1);
    assert!(r.blas_build.is_empty() && r.blas_refit.is_empty());
    assert!(r.shaders_recompile.is_empty());
    assert_eq!(r.paths_added + r.paths_removed, 0);
    assert_eq!(
        translation(&s.instance(&[".root", "A", "B", "C", "m2"]).world),
        [1.0, 0.0, 0.0]
    );
    assert_eq!(
        translation(&s.instance(&[".root", "A", "m3"]).world),
        [0.0, 0.0, 0.0]
    );
    // Instanced under D as well: both copies of the subtree are recomputed.
    s.sync("Connect \"B\" \"\" \"D\" \"objects\"");
    let r = s.sync(&format!("SetAttribute \"B\" {}", translate(2.0, 0.0, 0.0)));
    assert_eq!(r.paths_recomputed, 8);
    assert_eq!(r.instances_moved, 4);
    assert!(r.blas_build.is_empty() && r.blas_refit.is_empty());
    // Moving a leaf-level transform: C and m2, in both copies.
    let r = s.sync(&format!("SetAttribute \"C\" {}", translate(0.0, 3.0, 0.0)));
    assert_eq!(r.paths_recomputed, 4);
    assert_eq!(r.instances_moved, 2);
}

#[test]
fn editing_points_refits_and_changing_topology_builds() {
    let mut s = hierarchy();
    s.sync("Connect \"m1\" \"\" \"D\" \"objects\"");
    let r = s.sync("SetAttribute \"m1\" \"P\" \"point\" 3 [0 0 1 1 0 1 0 1 1]");
    s.expect_quiet();
    assert_eq!(r.blas_refit, ["m1"], "one refit although m1 has two paths");
    assert!(r.blas_build.is_empty());
    assert_eq!(r.instances_moved + r.instances_attributes_changed, 0);
    assert_eq!(r.paths_recomputed, 0);

    // Same points, other face sizes: a build.
    s.sync(
        "SetAttribute \"m2\" \"P\" \"point\" 7 [0 0 0 1 0 0 0 1 0 2 0 0 3 0 0 3 1 0 2 1 0] \"nvertices\" \"int\" 2 [3 4]",
    );
    let r = s.sync("SetAttribute \"m2\" \"nvertices\" \"int\" 2 [4 3]");
    s.expect_quiet();
    assert_eq!(r.blas_build, ["m2"]);
    assert!(r.blas_refit.is_empty());
    // Changing P and the topology together is a build, not a refit.
    let r = s.sync(
        "SetAttribute \"m3\" \"P\" \"point\" 4 [0 0 0 1 0 0 1 1 0 0 1 0] \"nvertices\" \"int\" 1 4",
    );
    assert_eq!(r.blas_build, ["m3"]);
    assert!(r.blas_refit.is_empty());
}

#[test]
fn a_shader_parameter_change_recompiles_the_network_root_only() {
    let mut s = hierarchy();
    s.sync(&format!(
        r#"{}
Create "surf" "shader"
Create "tex" "shader"
Create "noise" "shader"
Connect "surf" "Ci" "a" "surfaceshader"
Connect "tex" "out" "surf" "color"
Connect "noise" "out" "tex" "uv"
SetAttribute "noise" "scale" "float" 1 1
"#,
        attributes_on("a", "A", "\"matte\" \"int\" 1 0"),
    ));
    s.expect_quiet();
    let r = s.sync("SetAttribute \"noise\" \"scale\" \"float\" 1 2");
    s.expect_quiet();
    assert_eq!(r.shaders_recompile, ["surf"]);
    assert!(r.blas_build.is_empty() && r.blas_refit.is_empty());
    assert_eq!(r.paths_recomputed, 0);
    assert_eq!(r.instances_attributes_changed + r.instances_moved, 0);
    let r = s.sync("SetAttribute \"surf\" \"roughness\" \"float\" 1 0.2");
    assert_eq!(r.shaders_recompile, ["surf"]);
    assert!(r.blas_build.is_empty() && r.blas_refit.is_empty());
}

#[test]
fn an_invalid_mesh_under_two_transforms_is_reported_once() {
    let mut s = hierarchy();
    s.sync("Connect \"m1\" \"\" \"D\" \"objects\"");
    let r = s.sync("SetAttribute \"m1\" \"nvertices\" \"int\" 1 4");
    s.expect_one(Level::Error, Code::INVALID_GEOMETRY, &["mesh \"m1\""]);
    assert!(r.blas_build.is_empty() && r.blas_refit.is_empty());
    assert!(!s.paths().iter().any(|p| p.last().unwrap() == "m1"));
    assert_eq!(s.paths().len(), 3);
    let r = s.sync("SetAttribute \"m1\" \"nvertices\" \"int\" 1 3");
    s.expect_quiet();
    assert_eq!(r.blas_build, ["m1"]);
    assert_eq!(s.paths().len(), 5);
}
