//! Shading in renders: materials per shader network (recompiled only when their network
//! changes), the default material, light sets, AOVs and attribute layers. Scenes are
//! planes under a uniform environment, where the radiance of a diffuse plane facing the
//! sky is exactly its albedo (single bounce; the plane sees nothing but sky), so values are
//! checked against numbers, not against earlier renders.

mod session_support;

use exr::prelude::{FlatSamples, read_all_flat_layers_from_file};
use session_support::Session;
use std::path::{Path, PathBuf};

fn out_path(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("nodal-render-shading-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let p = dir.join(name);
    let _ = std::fs::remove_file(&p);
    p
}

/// Every channel of every layer of an EXR: (layer name, channel name) → pixels.
fn read(path: &Path) -> Vec<(String, String, Vec<f32>, usize)> {
    let img = read_all_flat_layers_from_file(path).unwrap();
    let mut out = Vec::new();
    for l in &img.layer_data {
        let w = l.size.width();
        let lname = l
            .attributes
            .layer_name
            .as_ref()
            .map(|t| t.to_string())
            .unwrap_or_default();
        for c in &l.channel_data.list {
            let v: Vec<f32> = match &c.sample_data {
                FlatSamples::F32(v) => v.clone(),
                FlatSamples::F16(v) => v.iter().map(|h| h.to_f32()).collect(),
                FlatSamples::U32(v) => v.iter().map(|&u| u as f32).collect(),
            };
            out.push((lname.clone(), c.name.to_string(), v, w));
        }
    }
    out
}

fn channel<'a>(img: &'a [(String, String, Vec<f32>, usize)], name: &str) -> &'a [f32] {
    &img.iter()
        .find(|(l, c, _, _)| format!("{l}.{c}").ends_with(name) || c == name)
        .unwrap_or_else(|| {
            panic!(
                "no channel {name} in {:?}",
                img.iter()
                    .map(|(l, c, _, _)| format!("{l}.{c}"))
                    .collect::<Vec<_>>()
            )
        })
        .2
}

/// Mean over the columns `x0..x1` of the rows the planes cover, away from their edges
/// (the pixel filter blends edge pixels with the sky).
fn mean_columns(v: &[f32], w: usize, x0: usize, x1: usize) -> f32 {
    let mut s = 0.0f64;
    let mut n = 0;
    for (i, x) in v.iter().enumerate() {
        if (x0..x1).contains(&(i % w)) && ROWS.contains(&(i / w)) {
            s += f64::from(*x);
            n += 1;
        }
    }
    (s / n as f64) as f32
}

/// Two 1×1 planes side by side at z = −3, facing the camera, each under its own material,
/// in a uniform white dome; an orthographic camera frames x ∈ [−1.5, 1.5].
fn planes(left: &str, right: &str, layers: &str, path: &Path) -> String {
    format!(
        r#"
SetAttribute ".global" "maximumraydepth.diffuse" "int" 1 8
Create "L" "mesh"
SetAttribute "L" "nvertices" "int" 1 4 "P" "point" 4 [ -1.4 -0.5 -3  -0.1 -0.5 -3  -0.1 0.5 -3  -1.4 0.5 -3 ]
  "st" "float[2]" 4 [ 0 0 1 0 1 1 0 1 ]
Connect "L" "" ".root" "objects"
Create "R" "mesh"
SetAttribute "R" "nvertices" "int" 1 4 "P" "point" 4 [ 0.1 -0.5 -3  1.4 -0.5 -3  1.4 0.5 -3  0.1 0.5 -3 ]
Connect "R" "" ".root" "objects"
Create "aL" "attributes"
Connect "aL" "" "L" "geometryattributes"
Create "aR" "attributes"
Connect "aR" "" "R" "geometryattributes"
{left}
{right}
Create "env" "environment"
Connect "env" "" ".root" "objects"
Create "envattr" "attributes"
Connect "envattr" "" "env" "geometryattributes"
Create "sky" "shader"
SetAttribute "sky" "shaderfilename" "string" 1 "environmentlight"
Connect "sky" "" "envattr" "surfaceshader"
Create "cam" "orthographiccamera"
Connect "cam" "" ".root" "objects"
Create "scr" "screen"
SetAttribute "scr" "resolution" "int[2]" 1 [ 24 24 ] "oversampling" "int" 1 256
  "screenwindow" "double[4]" 1 [ -1.5 -1.5 1.5 1.5 ]
Connect "scr" "" "cam" "screens"
Create "drv" "outputdriver"
SetAttribute "drv" "drivername" "string" 1 "exr" "imagefilename" "string" 1 "{}"
{layers}
"#,
        path.display()
    )
}

fn layer(handle: &str, source: &str, variable: &str) -> String {
    format!(
        r#"Create "{handle}" "outputlayer"
SetAttribute "{handle}" "variablename" "string" 1 "{variable}" "variablesource" "string" 1 "{source}" "scalarformat" "string" 1 "float" "layertype" "string" 1 "color" "layername" "string" 1 "{handle}"
Connect "{handle}" "" "scr" "outputlayers"
Connect "drv" "" "{handle}" "outputdrivers""#
    )
}

fn lambert(handle: &str, attrs: &str, kd: f32) -> String {
    format!(
        r#"Create "{handle}" "shader"
SetAttribute "{handle}" "shaderfilename" "string" 1 "lambert" "Kd" "float" 1 {kd}
Connect "{handle}" "" "{attrs}" "surfaceshader""#
    )
}

// Pixels well inside the left plane (x ∈ [−1.4, −0.1], y ∈ [−0.5, 0.5]) and the right
// one, 0.125 units per pixel.
const LEFT: (usize, usize) = (3, 9);
const RIGHT: (usize, usize) = (15, 21);
const ROWS: std::ops::Range<usize> = 9..15;

/// A diffuse plane under a dome of radiance 1 shows its albedo; 6 × 6 pixels × 256
/// samples, cosine-sampled against a uniform sky: the mean is within 1%.
fn assert_albedo(v: &[f32], cols: (usize, usize), albedo: f32) {
    let m = mean_columns(v, 24, cols.0, cols.1);
    assert!(
        (m - albedo).abs() < 0.01 * albedo.max(0.1),
        "mean {m}, albedo {albedo}"
    );
}

#[test]
fn only_the_changed_network_is_recompiled() {
    let path = out_path("recompile.exr");
    let nsi = planes(
        &lambert("matL", "aL", 0.25),
        &lambert("matR", "aR", 0.75),
        &layer("ci", "shader", "Ci"),
        &path,
    );
    let mut s = Session::from_nsi(&nsi);
    let f = s.frame();
    assert!(s.problems().is_empty());
    // Three networks: the two materials and the sky's.
    assert_eq!((f.shaders.compiled, f.shaders.reused), (3, 0));
    let img = read(&path);
    let r = channel(&img, "ci.R");
    assert_albedo(r, LEFT, 0.25);
    assert_albedo(r, RIGHT, 0.75);

    s.apply(r#"SetAttribute "matL" "Kd" "float" 1 0.5"#);
    let f = s.frame();
    assert_eq!((f.shaders.compiled, f.shaders.reused), (1, 2));
    assert_eq!((f.blas_built, f.blas_refit), (0, 0));
    let img = read(&path);
    let r = channel(&img, "ci.R");
    assert_albedo(r, LEFT, 0.5);
    assert_albedo(r, RIGHT, 0.75);

    // Deleting the parameter restores the shader's default (Kd = 0.8).
    s.apply(r#"DeleteAttribute "matR" "Kd""#);
    let f = s.frame();
    assert_eq!((f.shaders.compiled, f.shaders.reused), (1, 2));
    assert_albedo(channel(&read(&path), "ci.R"), RIGHT, 0.8);

    // A frame with no edit compiles nothing.
    let f = s.frame();
    assert_eq!((f.shaders.compiled, f.shaders.reused), (0, 3));
}

#[test]
fn a_broken_network_is_reported_once_and_shades_with_the_default_material() {
    let path = out_path("broken.exr");
    let broken = r#"Create "bad" "shader"
SetAttribute "bad" "shaderfilename" "string" 1 "no/such/shader"
Connect "bad" "" "aL" "surfaceshader""#;
    let nsi = planes(broken, "", &layer("ci", "shader", "Ci"), &path);
    let mut s = Session::from_nsi(&nsi);
    let f = s.frame();
    assert_eq!(f.shaders.failed, 1);
    let problems = s.problems();
    assert_eq!(problems.len(), 1, "{problems:#?}");
    assert!(
        problems[0].message.contains("\"bad\"") && problems[0].message.contains("no/such/shader"),
        "{}",
        problems[0].message
    );
    // The default material (defaultsurface: diffuse 0.8) on both planes.
    let img = read(&path);
    let r = channel(&img, "ci.R");
    assert_albedo(r, LEFT, 0.8);
    assert_albedo(r, RIGHT, 0.8);
    // Reported once, not every frame.
    s.frame();
    assert!(s.problems().is_empty());
}

#[test]
fn aovs_and_attribute_layers() {
    let path = out_path("aov.exr");
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/shading");
    let left = format!(
        r#"Create "aov" "shader"
SetAttribute "aov" "shaderfilename" "string" 1 "{dir}/aovsurface.oso"
Connect "aov" "" "aL" "surfaceshader""#
    );
    let layers = [
        layer("ci", "shader", "Ci"),
        layer("albedo", "shader", "albedo"),
        layer("st", "attribute", "st"),
    ]
    .join("\n");
    let nsi = planes(&left, &lambert("matR", "aR", 0.5), &layers, &path);
    let mut s = Session::from_nsi(&nsi);
    s.frame();
    assert!(s.problems().is_empty());
    let img = read(&path);
    // The AOV is the albedo exactly, at every sample of the left plane; the right one has none.
    for (c, want) in [("R", 0.25), ("G", 0.5), ("B", 0.75)] {
        let v = channel(&img, &format!("albedo.{c}"));
        assert!((mean_columns(v, 24, LEFT.0, LEFT.1) - want).abs() < 1e-5);
        assert_eq!(mean_columns(v, 24, RIGHT.0, RIGHT.1), 0.0);
        assert_albedo(channel(&img, &format!("ci.{c}")), LEFT, want);
    }
    // st across the left plane: s goes 0 → 1 over x ∈ [−1.4, −0.1].
    let st = channel(&img, "st.R");
    for x in LEFT.0..LEFT.1 {
        let px = -1.5 + (x as f32 + 0.5) * 3.0 / 24.0;
        let want = (px + 1.4) / 1.3;
        let got = st[12 * 24 + x];
        assert!((got - want).abs() < 0.02, "x {x}: {got} vs {want}");
    }
}

#[test]
fn light_set_layers_add_up_to_the_full_image() {
    let path = out_path("lightsets.exr");
    // Two directional lights (environments of angle 0) at 0° and 60° from the planes'
    // normal (+Z), of irradiance 1 and 2: a lambert plane of albedo ρ shows ρ·E·cosθ/π.
    let lights = r#"
Create "sunA" "environment"
SetAttribute "sunA" "angle" "double" 1 0
Connect "sunA" "" ".root" "objects"
Create "aA" "attributes"
Connect "aA" "" "sunA" "geometryattributes"
Create "shA" "shader"
SetAttribute "shA" "shaderfilename" "string" 1 "environmentlight" "intensity" "float" 1 1
Connect "shA" "" "aA" "surfaceshader"
Create "tilt" "transform"
SetAttribute "tilt" "transformationmatrix" "doublematrix" 1 [ 1 0 0 0  0 0.5 0.8660254037844386 0  0 -0.8660254037844386 0.5 0  0 0 0 1 ]
Connect "tilt" "" ".root" "objects"
Create "sunB" "environment"
SetAttribute "sunB" "angle" "double" 1 0
Connect "sunB" "" "tilt" "objects"
Create "aB" "attributes"
Connect "aB" "" "sunB" "geometryattributes"
Create "shB" "shader"
SetAttribute "shB" "shaderfilename" "string" 1 "environmentlight" "intensity" "float" 1 2
Connect "shB" "" "aB" "surfaceshader"
"#;
    let layers = [
        layer("ci", "shader", "Ci"),
        layer("onlyA", "shader", "Ci"),
        layer("onlyB", "shader", "Ci"),
        r#"Connect "sunA" "" "onlyA" "lightset"
Connect "tilt" "" "onlyB" "lightset""#
            .to_string(),
    ]
    .join("\n");
    let nsi = planes(
        &lambert("matL", "aL", 0.5),
        &lambert("matR", "aR", 0.5),
        &format!("{lights}\n{layers}"),
        &path,
    )
    .replace(r#"Connect "env" "" ".root" "objects""#, "");
    let mut s = Session::from_nsi(&nsi);
    s.frame();
    assert!(s.problems().is_empty(), "{:#?}", s.problems());
    let img = read(&path);
    let (all, a, b) = (
        channel(&img, "ci.G"),
        channel(&img, "onlyA.G"),
        channel(&img, "onlyB.G"),
    );
    // Each sample credits its light's groups from the same path: the sum is exact.
    for i in 0..all.len() {
        assert!(
            (a[i] + b[i] - all[i]).abs() <= 1e-5 * all[i].max(1.0),
            "pixel {i}"
        );
    }
    let pi = std::f32::consts::PI;
    // One light sampled per shade, each with probability 1/2: the per-pixel means converge
    // to the analytic values; 36 pixels × 256 samples gives well under 2%.
    let (ea, eb) = (0.5 * 1.0 / pi, 0.5 * 2.0 * 0.5 / pi);
    let ma = mean_columns(a, 24, LEFT.0, LEFT.1);
    let mb = mean_columns(b, 24, LEFT.0, LEFT.1);
    assert!((ma - ea).abs() < 0.02 * ea, "A: {ma} vs {ea}");
    assert!((mb - eb).abs() < 0.02 * eb, "B: {mb} vs {eb}");
}

/// Writes a lat-long EXR of `w`×`h` whose rows above `cap` are `bright` and the rest 1.
fn sky_texture(path: &Path, w: usize, h: usize, cap: usize, bright: f32) {
    use exr::prelude::*;
    let v = move |_x: usize, y: usize| if y < cap { bright } else { 1.0 };
    let channels =
        SpecificChannels::rgb(move |p: Vec2<usize>| (v(p.0, p.1), v(p.0, p.1), v(p.0, p.1)));
    Image::from_channels((w, h), channels)
        .write()
        .to_file(path)
        .unwrap();
}

#[test]
fn an_hdr_sky_is_importance_sampled_to_the_analytic_irradiance() {
    // A lat-long sky of radiance 100 in a polar cap of θ0 = 11.25° around +Y (the top 4 of
    // 64 rows) and 1 elsewhere, over a lambert plane (ρ = 0.5) facing +Y, seen from above:
    // Lo = ρ (100 sin²θ0 + cos²θ0). The cap carries 80% of the irradiance from 0.8% of
    // the sky; a uniform dome sample would rarely find it.
    let tex = out_path("sky.exr");
    sky_texture(&tex, 128, 64, 4, 100.0);
    let path = out_path("hdr.exr");
    let nsi = format!(
        r#"
Create "floor" "mesh"
SetAttribute "floor" "nvertices" "int" 1 4 "P" "point" 4 [ -1 0 -1  -1 0 1  1 0 1  1 0 -1 ]
Connect "floor" "" ".root" "objects"
Create "fa" "attributes"
Connect "fa" "" "floor" "geometryattributes"
Create "mat" "shader"
SetAttribute "mat" "shaderfilename" "string" 1 "lambert" "Kd" "float" 1 0.5
Connect "mat" "" "fa" "surfaceshader"
Create "env" "environment"
Connect "env" "" ".root" "objects"
Create "ea" "attributes"
SetAttribute "ea" "visibility.camera" "int" 1 0
Connect "ea" "" "env" "geometryattributes"
Create "sky" "shader"
SetAttribute "sky" "shaderfilename" "string" 1 "environmentlight" "texturename" "string" 1 "{}"
Connect "sky" "" "ea" "surfaceshader"
Create "cx" "transform"
SetAttribute "cx" "transformationmatrix" "doublematrix" 1 [ 1 0 0 0  0 0 -1 0  0 1 0 0  0 3 0 1 ]
Connect "cx" "" ".root" "objects"
Create "cam" "orthographiccamera"
Connect "cam" "" "cx" "objects"
Create "scr" "screen"
SetAttribute "scr" "resolution" "int[2]" 1 [ 8 8 ] "oversampling" "int" 1 64 "screenwindow" "double[4]" 1 [ -0.5 -0.5 0.5 0.5 ]
Connect "scr" "" "cam" "screens"
Create "drv" "outputdriver"
SetAttribute "drv" "drivername" "string" 1 "exr" "imagefilename" "string" 1 "{}"
{}
"#,
        tex.display(),
        path.display(),
        layer("ci", "shader", "Ci")
    );
    let mut s = Session::from_nsi(&nsi);
    s.frame();
    assert!(s.problems().is_empty(), "{:#?}", s.problems());
    let img = read(&path);
    let v = channel(&img, "ci.G");
    let th = 11.25f32.to_radians();
    let want = 0.5 * (100.0 * th.sin().powi(2) + th.cos().powi(2));
    let mean = v.iter().sum::<f32>() / v.len() as f32;
    // 64 pixels × 64 samples, the cap sampled by the map: within 2% (the texture's
    // bilinear rows at the cap's edge shift the exact value by well under 1%).
    assert!((mean - want).abs() < 0.02 * want, "{mean} vs {want}");
    // The per-pixel spread is small too: importance sampling, not luck. Drawing light
    // directions uniformly, 80% of the value would come from 1% of the samples: a relative
    // σ near 8 per sample, 100% per pixel of 64 samples. From the map it is about 8%.
    let var = v.iter().map(|x| (x - mean).powi(2)).sum::<f32>() / v.len() as f32;
    assert!(var.sqrt() < 0.15 * want, "σ {} of {want}", var.sqrt());
}

#[test]
fn regularemission_zero_turns_an_emitter_off() {
    let path = out_path("regular.exr");
    // The library emitter: radiance power / (π · area); the left plane is 1.3 × 1.
    let left = r#"Create "em" "shader"
SetAttribute "em" "shaderfilename" "string" 1 "emitter" "power" "float" 1 4.0841
Connect "em" "" "aL" "surfaceshader""#;
    let nsi = planes(
        left,
        &lambert("matR", "aR", 0.5),
        &layer("ci", "shader", "Ci"),
        &path,
    );
    let mut s = Session::from_nsi(&nsi);
    s.frame();
    let img = read(&path);
    let want = 4.0841 / (std::f32::consts::PI * 1.3);
    let m = mean_columns(channel(&img, "ci.R"), 24, LEFT.0, LEFT.1);
    assert!((m - want).abs() < 1e-3 * want, "{m} vs {want}");
    s.apply(r#"SetAttribute "aL" "regularemission" "int" 1 0"#);
    s.frame();
    let img = read(&path);
    assert_eq!(mean_columns(channel(&img, "ci.R"), 24, LEFT.0, LEFT.1), 0.0);
    assert!(s.problems().is_empty());
}

#[test]
fn shaders_see_camera_spaces_and_connected_nodes_as_spaces() {
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/shading");
    let probe = |space: &str, offset: [f32; 3], connect: bool| {
        let path = out_path(&format!("space-{space}.exr"));
        let mut left = format!(
            r#"Create "sp" "shader"
SetAttribute "sp" "shaderfilename" "string" 1 "{dir}/spaceprobe.oso" "spacename" "string" 1 "{space}" "offset" "vector" 1 [ {} {} {} ]
Connect "sp" "" "aL" "surfaceshader"
Create "probe" "transform"
SetAttribute "probe" "transformationmatrix" "doublematrix" 1 [ 1 0 0 0  0 1 0 0  0 0 1 0  -10 -20 -30 1 ]
Connect "probe" "" ".root" "objects""#,
            offset[0], offset[1], offset[2]
        );
        if connect {
            // A node connected to a string parameter passes its handle: the space.
            left.push_str("\nConnect \"probe\" \"\" \"sp\" \"spacename\"");
        }
        let nsi = planes(
            &left,
            &lambert("matR", "aR", 0.5),
            &layer("ci", "shader", "Ci"),
            &path,
        );
        let mut s = Session::from_nsi(&nsi);
        s.frame();
        let problems = s.problems();
        assert!(problems.is_empty(), "{space}: {problems:#?}");
        read(&path)
    };
    // Pixel (x, 12) of the 24² orthographic view of [−1.5, 1.5]²: world point
    // (−1.5 + (x + 0.5)·0.125, −0.0625, −3).
    let at = |x: usize| (-1.5 + (x as f32 + 0.5) * 0.125, -0.0625f32);
    let close = |got: f32, want: f32, what: &str| {
        // The pixel filter averages a linear ramp symmetrically: exact up to noise-free
        // rounding.
        assert!(
            (got - want).abs() < 2e-3 * want.abs().max(1.0),
            "{what}: {got} vs {want}"
        );
    };
    // The node "probe" (translated by (−10, −20, −30)): common → probe adds (10, 20, 30).
    let img = probe("", [0.0, 0.0, 0.0], true);
    for x in LEFT.0..LEFT.1 {
        let (px, py) = at(x);
        let i = 12 * 24 + x;
        close(channel(&img, "ci.R")[i], px + 10.0, "probe x");
        close(channel(&img, "ci.G")[i], py + 20.0, "probe y");
        close(channel(&img, "ci.B")[i], -3.0 + 30.0, "probe z");
    }
    // Camera space (the camera sits at the origin looking down −Z): the point itself.
    let img = probe("camera", [10.0, 10.0, 10.0], false);
    let i = 12 * 24 + 5;
    close(channel(&img, "ci.R")[i], at(5).0 + 10.0, "camera x");
    close(channel(&img, "ci.B")[i], -3.0 + 10.0, "camera z");
    // Raster space: x in pixels, across the 24-pixel image.
    let img = probe("raster", [0.0, 0.0, 0.0], false);
    close(channel(&img, "ci.R")[i], 5.5, "raster x");
    close(channel(&img, "ci.G")[i], 12.5 - 0.0, "raster y");
}

#[test]
fn visibility_transmission_zero_casts_no_shadow() {
    let path = out_path("transmission.exr");
    // A directional light along the view (+Z) on the left plane, and a quad at z = −2 in
    // front of it, hidden from the camera: it shadows the plane unless it is invisible to
    // transmission (shadow) rays.
    let scene = |occluder_attrs: &str| {
        let extra = format!(
            r#"
SetAttribute ".global" "maximumraydepth.diffuse" "int" 1 0
Create "sun" "environment"
SetAttribute "sun" "angle" "double" 1 0
Connect "sun" "" ".root" "objects"
Create "sa" "attributes"
Connect "sa" "" "sun" "geometryattributes"
Create "sunsh" "shader"
SetAttribute "sunsh" "shaderfilename" "string" 1 "environmentlight"
Connect "sunsh" "" "sa" "surfaceshader"
Create "occ" "mesh"
SetAttribute "occ" "nvertices" "int" 1 4 "P" "point" 4 [ -1.5 -1 -2  0 -1 -2  0 1 -2  -1.5 1 -2 ]
Connect "occ" "" ".root" "objects"
Create "oa" "attributes"
SetAttribute "oa" "visibility.camera" "int" 1 0 {occluder_attrs}
Connect "oa" "" "occ" "geometryattributes"
{}"#,
            layer("ci", "shader", "Ci")
        );
        planes(
            &lambert("matL", "aL", 0.5),
            &lambert("matR", "aR", 0.5),
            &extra,
            &path,
        )
        .replace(r#"Connect "env" "" ".root" "objects""#, "")
    };
    let lit = 0.5 / std::f32::consts::PI;
    // Direct light only (diffuse depth 0): the delta light gives exactly ρE/π or 0.
    for (attrs, want) in [("", 0.0), (r#""visibility.transmission" "int" 1 0"#, lit)] {
        let mut s = Session::from_nsi(&scene(attrs));
        s.frame();
        assert!(s.problems().is_empty(), "{:#?}", s.problems());
        let m = mean_columns(channel(&read(&path), "ci.G"), 24, LEFT.0, LEFT.1);
        assert!((m - want).abs() < 1e-4, "{attrs}: {m} vs {want}");
    }
}

mod no_bad_pixels {
    use super::*;
    use proptest::prelude::*;

    fn any_value() -> impl Strategy<Value = f32> {
        prop_oneof![
            4 => 0.0f32..1.0,
            1 => Just(0.0f32),
            1 => Just(1.0f32),
            1 => Just(-1.0f32),
            1 => Just(1e30f32),
            1 => Just(f32::NAN),
            1 => Just(f32::INFINITY),
        ]
    }

    fn num(x: f32) -> String {
        // NSI streams spell non-finite floats as C does.
        if x.is_nan() {
            "nan".into()
        } else if x.is_infinite() {
            if x > 0.0 { "inf".into() } else { "-inf".into() }
        } else {
            format!("{x}")
        }
    }

    proptest! {
        #![proptest_config(ProptestConfig { cases: 12, ..ProptestConfig::default() })]

        /// Whatever parameters a material gets — out of range, huge, NaN, infinite — no
        /// pixel is NaN or infinite, and nothing panics.
        #[test]
        fn standardsurface_with_any_parameters_gives_finite_pixels(v in proptest::collection::vec(any_value(), 10)) {
            let path = out_path(&format!("fuzz-{}.exr", v.iter().fold(0u32, |h, x| h.rotate_left(5) ^ x.to_bits())));
            let params = [
                "base", "metalness", "specular", "specular_roughness", "specular_IOR", "coat",
                "coat_roughness", "transmission", "emission", "base_color",
            ];
            let attrs: Vec<String> = params
                .iter()
                .zip(&v)
                .map(|(p, x)| {
                    if *p == "base_color" {
                        format!("\"{p}\" \"color\" 1 [ {} {} {} ]", num(*x), num(*x), num(*x))
                    } else {
                        format!("\"{p}\" \"float\" 1 {}", num(*x))
                    }
                })
                .collect();
            let left = format!(
                r#"Create "ss" "shader"
SetAttribute "ss" "shaderfilename" "string" 1 "standardsurface" {}
Connect "ss" "" "aL" "surfaceshader""#,
                attrs.join(" ")
            );
            let nsi = planes(&left, &lambert("matR", "aR", 0.5), &layer("ci", "shader", "Ci"), &path)
                .replace("\"oversampling\" \"int\" 1 256", "\"oversampling\" \"int\" 1 4");
            let mut s = Session::from_nsi(&nsi);
            s.frame();
            let img = read(&path);
            for c in ["ci.R", "ci.G", "ci.B"] {
                prop_assert!(channel(&img, c).iter().all(|x| x.is_finite() && *x >= 0.0));
            }
            // The frame did render: the lambert plane beside it shows its albedo (±20% at
            // 4 samples).
            let right = mean_columns(channel(&img, "ci.G"), 24, RIGHT.0, RIGHT.1);
            prop_assert!((right - 0.5).abs() < 0.1, "right plane {}", right);
        }
    }
}
