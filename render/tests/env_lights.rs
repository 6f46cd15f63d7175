//! Environment lights beside each other and beside area lights: the path tracer's estimate
//! must be the sum of what each light gives alone, whatever the number of lights (each
//! escaping BSDF ray sees every environment, MIS-weighted by the pdf with which next-event
//! estimation samples that environment). And `outputlayer.lightset` through `set` nodes.
//!
//! The scenes: a camera at z = 5 looking down −Z (fov 90) at a lambert quad (Kd 0.8) on
//! z = 0, much larger than the view, so every pixel shows the quad. An environment of
//! uniform radiance L over a cone of half-angle θ ≤ 90° around +Z (the quad's normal) gives the
//! quad an outgoing radiance of Kd·L·sin²θ: ∫ L cos ω dω over the cone is π L sin²θ and
//! the lambert BRDF is Kd/π. Pixels are independent estimates (per-sample random
//! streams, fixed seed), so a mean's noise is the pixels' standard error, and every
//! comparison allows 4 standard errors.

mod scene_support;

use scene_support::{camera_at_z5, lambert_quad, red, render_quietly as render, scratch, shader};
use std::path::{Path, PathBuf};

const KD: f64 = 0.8;

fn out_path(name: &str) -> PathBuf {
    scratch("env_lights", name)
}

/// Camera, screen (`res`², `spp` samples a pixel), a beauty layer `Ci` into `file`, and
/// the quad.
fn base(file: &Path, res: u32, spp: u32) -> String {
    format!(
        r#"
{camera}Create "beauty" "outputlayer"
SetAttribute "beauty" "variablename" "string" 1 "Ci" "scalarformat" "string" 1 "float" "layername" "string" 1 "beauty"
Connect "drv" "" "beauty" "outputdrivers"
Connect "beauty" "" "scr" "outputlayers"
{quad}"#,
        quad = lambert_quad(),
        camera = camera_at_z5(file, res, spp),
    )
}

/// An environment of radiance `intensity` over a cone of `angle` degrees around +Z.
fn env(handle: &str, angle: f64, intensity: f64) -> String {
    format!(
        r#"
Create "{handle}" "environment"
SetAttribute "{handle}" "angle" "double" 1 {angle}
Connect "{handle}" "" ".root" "objects"
Create "{handle}_sh" "shader"
SetAttribute "{handle}_sh" "shaderfilename" "string" 1 "{sh}" "intensity" "float" 1 {intensity}
Create "{handle}_a" "attributes"
Connect "{handle}_sh" "Ci" "{handle}_a" "surfaceshader"
Connect "{handle}_a" "" "{handle}" "geometryattributes"
"#,
        sh = shader("environmentlight.oso"),
    )
}

/// A 2 × 2 emitter (invisible to the camera) facing down at height `z`, centred on (x, 0).
fn area_light(handle: &str, x: f64, z: f64, power: f64) -> String {
    let (x0, x1) = (x - 1.0, x + 1.0);
    format!(
        r#"
Create "{handle}" "mesh"
SetAttribute "{handle}" "nvertices" "int" 1 4 "P" "point" 4 [ {x0} -1 {z}  {x0} 1 {z}  {x1} 1 {z}  {x1} -1 {z} ]
Connect "{handle}" "" ".root" "objects"
Create "{handle}_sh" "shader"
SetAttribute "{handle}_sh" "shaderfilename" "string" 1 "{sh}" "power" "float" 1 {power}
Create "{handle}_a" "attributes"
SetAttribute "{handle}_a" "visibility.camera" "int" 1 0
Connect "{handle}_sh" "Ci" "{handle}_a" "surfaceshader"
Connect "{handle}_a" "" "{handle}" "geometryattributes"
"#,
        sh = shader("emitter.oso"),
    )
}

/// Mean and standard error of the mean.
#[derive(Copy, Clone, Debug)]
struct Estimate {
    mean: f64,
    se: f64,
}

fn estimate(v: &[f64]) -> Estimate {
    let n = v.len() as f64;
    let mean = v.iter().sum::<f64>() / n;
    let var = v.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1.0);
    Estimate {
        mean,
        se: (var / n).sqrt(),
    }
}

const RES: u32 = 24;
const SPP: u32 = 64;

/// The quad's pixels under the lights of `lights`.
fn pixels(name: &str, lights: &str) -> Vec<f64> {
    let path = out_path(&format!("{name}.exr"));
    render(&(base(&path, RES, SPP) + lights));
    red(&path, "beauty")
}

/// The quad's mean radiance under the lights of `lights` (a uniform image, whose pixels'
/// spread is noise alone).
fn quad(name: &str, lights: &str) -> Estimate {
    let e = estimate(&pixels(name, lights));
    eprintln!("{name}: {:.4} ± {:.4}", e.mean, e.se);
    e
}

/// Per pixel, `together` less the sum of `parts`: its mean must be 0, and its spread is
/// noise alone (an area light's image is not uniform, so the spread of the images
/// themselves would be no measure of noise).
fn assert_sum(what: &str, together: &[f64], parts: &[&[f64]]) {
    let residual: Vec<f64> = (0..together.len())
        .map(|i| together[i] - parts.iter().map(|p| p[i]).sum::<f64>())
        .collect();
    let r = estimate(&residual);
    let total = estimate(together).mean;
    eprintln!(
        "{what}: {total:.4}, less the parts: {:.5} ± {:.5}",
        r.mean, r.se
    );
    let tol = 4.0 * r.se + 2e-3 * total;
    assert!(
        r.mean.abs() <= tol,
        "{what}: {total:.4} is {:.5} ± {:.5} more than its parts (tolerance {tol:.5})",
        r.mean,
        r.se
    );
}

fn assert_near(what: &str, e: Estimate, expected: f64) {
    // 4 standard errors of the estimate, plus 0.2% for the f32 film and sampler.
    let tol = 4.0 * e.se + 2e-3 * expected.abs();
    assert!(
        (e.mean - expected).abs() <= tol,
        "{what}: {:.4} ± {:.4}, expected {expected:.4} (tolerance {tol:.4})",
        e.mean,
        e.se
    );
}

/// Kd·L·sin²(angle/2): a lambert surface under a uniform cone around its normal (what is
/// below the horizon, past 180°, does not light it).
fn cone(angle: f64, radiance: f64) -> f64 {
    KD * radiance * (angle.min(180.0).to_radians() / 2.0).sin().powi(2)
}

#[test]
fn a_second_environment_adds_its_own_radiance_and_takes_nothing() {
    for angle in [90.0, 360.0] {
        let one = quad(&format!("one_{angle}"), &env("e1", angle, 1.0));
        assert_near(&format!("one environment, {angle}°"), one, cone(angle, 1.0));
        let dark = quad(
            &format!("dark_{angle}"),
            &(env("e1", angle, 1.0) + &env("e2", angle, 0.0)),
        );
        assert_near(
            &format!("beside a black environment, {angle}°"),
            dark,
            cone(angle, 1.0),
        );
        let two = quad(
            &format!("two_{angle}"),
            &(env("e1", angle, 1.0) + &env("e2", angle, 2.0)),
        );
        assert_near(
            &format!("two environments 1 + 2, {angle}°"),
            two,
            cone(angle, 3.0),
        );
    }
    // Three overlapping cones of different sizes: different pdfs over the same
    // directions.
    let mixed = quad(
        "mixed",
        &(env("e1", 90.0, 1.0) + &env("e2", 360.0, 2.0) + &env("e3", 120.0, 0.5)),
    );
    assert_near(
        "cones of 90°, 360° and 120°",
        mixed,
        cone(90.0, 1.0) + cone(360.0, 2.0) + cone(120.0, 0.5),
    );
}

#[test]
fn an_area_light_beside_an_environment_gives_the_sum_of_each_alone() {
    // The light's quad shades the quad from part of the sky, so "the environment alone"
    // keeps the light's geometry, dark: the sum is then exact in expectation.
    let light = |power: f64| area_light("l", 0.0, 2.0, power);
    let power = 40.0 * std::f64::consts::PI;
    let environment = env("e1", 90.0, 1.0);
    let area = pixels("area", &light(power));
    let sky = pixels("sky", &(light(0.0) + &environment));
    let both = pixels("area_sky", &(light(power) + &environment));
    assert_sum("an area light and an environment", &both, &[&area, &sky]);
    // A second, black environment and a second, dark area light change nothing either.
    let more = pixels(
        "area_sky_more",
        &(light(power) + &environment + &env("e2", 360.0, 0.0) + &area_light("l0", 8.0, 2.0, 0.0)),
    );
    assert_sum("beside dark extra lights", &more, &[&area, &sky]);
    // Two area lights and two environments.
    let second = area_light("l2", -3.0, 1.5, power / 2.0);
    let sky2 = env("e2", 360.0, 0.5);
    let area2 = pixels("area2", &(light(0.0) + &second));
    let sky_b = pixels(
        "sky2",
        &(light(0.0) + &area_light("l2", -3.0, 1.5, 0.0) + &sky2),
    );
    let sky_a = pixels(
        "sky1",
        &(light(0.0) + &area_light("l2", -3.0, 1.5, 0.0) + &environment),
    );
    let area1 = pixels("area1", &(light(power) + &area_light("l2", -3.0, 1.5, 0.0)));
    let all = pixels("all", &(light(power) + &second + &environment + &sky2));
    assert_sum(
        "two area lights and two environments",
        &all,
        &[&area1, &area2, &sky_a, &sky_b],
    );
}
