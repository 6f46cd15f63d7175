//! `outputlayer.lightset` (spec E.3, G "light layers"): lights connected directly, `set`
//! nodes of lights (their `members`, E.16), sets of sets, and both at once. A layer holds
//! exactly the contributions of its lights: the path tracer credits each contribution to
//! the layers of the light it came from, from the same samples as the beauty, so layers
//! whose light sets partition the lights add up to the beauty pixel for pixel (to f32
//! rounding).

mod scene_support;

use scene_support::{
    camera_at_z5, lambert_quad, reds as layers, render_quietly as render, scratch, shader,
};
use std::path::Path;

/// A layer `name` of `Ci` with the light set `lights` (handles connected to its
/// `lightset`, in that order).
fn layer(name: &str, lights: &[&str]) -> String {
    let mut s = format!(
        r#"
Create "{name}" "outputlayer"
SetAttribute "{name}" "variablename" "string" 1 "Ci" "scalarformat" "string" 1 "float" "layername" "string" 1 "{name}"
Connect "drv" "" "{name}" "outputdrivers"
Connect "{name}" "" "scr" "outputlayers"
"#
    );
    for l in lights {
        s += &format!("Connect \"{l}\" \"\" \"{name}\" \"lightset\"\n");
    }
    s
}

/// Camera over a lambert quad lit by two area lights `L` and `L2` (invisible to the
/// camera) and an environment `sky`; sets `s2` = {L2}, `nest` = {s2}, `mix` = {L, nest}.
fn scene(file: &Path) -> String {
    let mut s = format!(
        r#"
{camera}{quad}Create "em" "shader"
SetAttribute "em" "shaderfilename" "string" 1 "{emitter}" "power" "float" 1 40
Create "la" "attributes"
SetAttribute "la" "visibility.camera" "int" 1 0
Connect "em" "Ci" "la" "surfaceshader"
Create "L" "mesh"
SetAttribute "L" "nvertices" "int" 1 4 "P" "point" 4 [ -1 -1 2  -1 1 2  1 1 2  1 -1 2 ]
Connect "L" "" ".root" "objects"
Connect "la" "" "L" "geometryattributes"
Create "L2" "mesh"
SetAttribute "L2" "nvertices" "int" 1 4 "P" "point" 4 [ 3 -1 2  3 1 2  5 1 2  5 -1 2 ]
Connect "L2" "" ".root" "objects"
Connect "la" "" "L2" "geometryattributes"
Create "sky" "environment"
SetAttribute "sky" "angle" "double" 1 90
Connect "sky" "" ".root" "objects"
Create "skysh" "shader"
SetAttribute "skysh" "shaderfilename" "string" 1 "{env}" "intensity" "float" 1 0.5
Create "skya" "attributes"
Connect "skysh" "Ci" "skya" "surfaceshader"
Connect "skya" "" "sky" "geometryattributes"
Create "s2" "set"
Connect "L2" "" "s2" "members"
Create "nest" "set"
Connect "s2" "" "nest" "members"
Create "mix" "set"
Connect "L" "" "mix" "members"
Connect "nest" "" "mix" "members"
"#,
        quad = lambert_quad(),
        camera = camera_at_z5(file, 24, 16),
        emitter = shader("emitter.oso"),
        env = shader("environmentlight.oso"),
    );
    s += &layer("beauty", &[]);
    s += &layer("direct_L", &["L"]);
    s += &layer("direct_L2", &["L2"]);
    s += &layer("set_L2", &["s2"]);
    s += &layer("nested_L2", &["nest"]);
    s += &layer("direct_sky", &["sky"]);
    // A set and a light connected directly.
    s += &layer("set_and_sky", &["s2", "sky"]);
    // A set holding a light and a set.
    s += &layer("mixed_set", &["mix"]);
    s
}

fn mean(v: &[f64]) -> f64 {
    v.iter().sum::<f64>() / v.len() as f64
}

/// `a` equals the sum of `parts`, pixel for pixel, to f32 rounding.
fn assert_sum(img: &std::collections::BTreeMap<String, Vec<f64>>, a: &str, parts: &[&str]) {
    let get = |n: &str| {
        img.get(n)
            .unwrap_or_else(|| panic!("no layer {n} in {:?}", img.keys()))
    };
    let total = get(a);
    for (i, &t) in total.iter().enumerate() {
        let s: f64 = parts.iter().map(|p| get(p)[i]).sum();
        assert!(
            (t - s).abs() <= 1e-5 * t.abs().max(1e-3),
            "{a} at pixel {i}: {t} but {parts:?} add up to {s}"
        );
    }
}

#[test]
fn light_sets_through_set_nodes_hold_their_members_only() {
    let path = scratch("light_sets", "layers.exr");
    render(&scene(&path));
    let img = layers(&path);
    for (name, v) in &img {
        eprintln!("{name}: mean {:.4}", mean(v));
    }
    // The lights partition the beauty.
    assert_sum(&img, "beauty", &["direct_L", "direct_L2", "direct_sky"]);
    // Every light gives something, so a layer of some of them is less than the beauty.
    for l in ["direct_L", "direct_L2", "direct_sky"] {
        assert!(mean(&img[l]) > 0.01, "{l}: {}", mean(&img[l]));
    }
    // A set is its members, nested sets included; mixed with direct lights.
    assert_sum(&img, "set_L2", &["direct_L2"]);
    assert_sum(&img, "nested_L2", &["direct_L2"]);
    assert_sum(&img, "set_and_sky", &["direct_L2", "direct_sky"]);
    assert_sum(&img, "mixed_set", &["direct_L", "direct_L2"]);
}
