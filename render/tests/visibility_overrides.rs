//! Inter-object visibility overrides (nsi-spec §F.6, the "ghost in the mirror" example):
//! a ghost with `visibility 0` and an override `mirror_attribute → ghost_attributes
//! .visibility`, `value 1`, is hidden from the camera but seen in the mirror. The image
//! with the override holds exactly the mirror's part of the image of a visible ghost; the
//! override's removal hides the ghost everywhere.

mod scene_support;

use scene_support::{camera_at_z5, only_red, render_quietly, scratch, shader};
use std::path::Path;

/// Renders `nsi`, which writes `path`; its red channel.
fn render(nsi: &str, path: &Path) -> Vec<f64> {
    render_quietly(nsi);
    only_red(path)
}

/// The camera at z = 5 looking down −Z over an emitting ghost quad (x, y in [1, 3] at
/// z = 0, facing +Z) and a mirror below it at z = −2; `ghost` is the ghost's visibility,
/// and `over` the extra commands.
fn scene(file: &Path, ghost: i32, over: &str) -> String {
    format!(
        r#"
{camera}Create "lci" "outputlayer"
SetAttribute "lci" "variablename" "string" 1 "Ci" "scalarformat" "string" 1 "float"
Connect "drv" "" "lci" "outputdrivers"
Connect "lci" "" "scr" "outputlayers"
SetAttribute ".global" "maximumraydepth.reflection" "int" 1 2
Create "ghost" "mesh"
SetAttribute "ghost" "nvertices" "int" 1 4 "P" "point" 4 [ 1 1 0  1 3 0  3 3 0  3 1 0 ]
Create "gx" "transform"
Connect "ghost" "" "gx" "objects"
Connect "gx" "" ".root" "objects"
Create "em" "shader"
SetAttribute "em" "shaderfilename" "string" 1 "{emitter}" "power" "float" 1 12.566
Create "ghost_attributes" "attributes"
SetAttribute "ghost_attributes" "visibility" "int" 1 {ghost}
Connect "ghost_attributes" "" "gx" "geometryattributes"
Create "gsh" "attributes"
Connect "em" "Ci" "gsh" "surfaceshader"
Connect "gsh" "" "ghost" "geometryattributes"
Create "mirror" "mesh"
SetAttribute "mirror" "nvertices" "int" 1 4 "P" "point" 4 [ -10 -10 -2  10 -10 -2  10 10 -2  -10 10 -2 ]
Connect "mirror" "" ".root" "objects"
Create "met" "shader"
SetAttribute "met" "shaderfilename" "string" 1 "{metal}" "roughness" "float" 1 0 "Cs" "color" 1 [1 1 1]
Create "mirror_attribute" "attributes"
Connect "met" "Ci" "mirror_attribute" "surfaceshader"
Connect "mirror_attribute" "" "mirror" "geometryattributes"
{over}
"#,
        camera = camera_at_z5(file, 48, 4),
        emitter = shader("emitter.oso"),
        metal = shader("metal.oso"),
    )
}

const OVERRIDE: &str = r#"Connect "mirror_attribute" "" "ghost_attributes" "visibility" "value" "int" 1 [1] "priority" "int" 1 [2]"#;

/// The override with `value 1` on a hidden ghost shows it only in the mirror; with
/// `value 0` on a visible one, only to the camera. The same samples trace the same paths:
/// where one of the two images is black, the other equals the image of a visible ghost
/// (where both show something, the visible ghost hides part of its own reflection).
#[test]
fn the_ghost_is_seen_in_the_mirror_only() {
    let path = |n: &str| scratch("visibility_overrides", &format!("{n}.exr"));
    let seen = render(&scene(&path("visible"), 1, ""), &path("visible"));
    let none = render(&scene(&path("hidden"), 0, ""), &path("hidden"));
    let in_mirror = render(&scene(&path("ghost"), 0, OVERRIDE), &path("ghost"));
    let hide = OVERRIDE.replace("[1]", "[0]");
    let direct = render(&scene(&path("direct"), 1, &hide), &path("direct"));
    let bright = |v: &[f64]| v.iter().filter(|x| **x > 0.5).count();
    assert_eq!(bright(&none), 0, "a hidden ghost shows nowhere");
    assert!(
        bright(&in_mirror) > 20,
        "the ghost in the mirror: {}",
        bright(&in_mirror)
    );
    assert!(
        bright(&direct) > 20,
        "the ghost itself: {}",
        bright(&direct)
    );
    let mut compared = 0;
    for (i, ((&m, &d), &s)) in in_mirror.iter().zip(&direct).zip(&seen).enumerate() {
        if d == 0.0 {
            assert!((m - s).abs() <= 1e-5, "pixel {i}: mirror {m}, visible {s}");
        } else if m == 0.0 {
            assert!((d - s).abs() <= 1e-5, "pixel {i}: direct {d}, visible {s}");
        } else {
            continue;
        }
        compared += 1;
    }
    assert!(
        compared > seen.len() * 9 / 10,
        "{compared} of {}",
        seen.len()
    );
}
