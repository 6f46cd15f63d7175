//! `nodal inspect`: instances, resolved attributes with their sources, cameras and outputs.

use serde_json::Value;
use std::io::Write;
use std::process::{Command, Stdio};

fn inspect(scene: &str, json: bool) -> (String, String, i32) {
    let mut args = vec!["inspect", "-"];
    if json {
        args.push("--json");
    }
    let mut child = Command::new(env!("CARGO_BIN_EXE_nodal"))
        .args(&args)
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("nodal runs");
    child
        .stdin
        .take()
        .expect("stdin")
        .write_all(scene.as_bytes())
        .expect("write");
    let out = child.wait_with_output().expect("nodal ends");
    (
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
        out.status.code().unwrap_or(-1),
    )
}

const SCENE: &str = r#"
Create "m" "mesh"
SetAttribute "m" "P" "point" 3 [0 0 0 1 0 0 0 1 0] "nvertices" "int" 1 3
Create "left" "transform"
SetAttribute "left" "transformationmatrix" "doublematrix" 1 [1 0 0 0 0 1 0 0 0 0 1 0 -2 0 0 1]
Create "right" "transform"
SetAttribute "right" "transformationmatrix" "doublematrix" 1 [1 0 0 0 0 1 0 0 0 0 1 0 2 0 0 1]
Connect "m" "" "left" "objects"
Connect "m" "" "right" "objects"
Connect "left" "" ".root" "objects"
Connect "right" "" ".root" "objects"
Create "red" "attributes"
SetAttribute "red" "visibility" "int" 1 0
Connect "red" "" "right" "geometryattributes"
Create "lambert" "shader"
SetAttribute "lambert" "shaderfilename" "string" 1 "lambert.oso"
Connect "lambert" "" "red" "surfaceshader"
Create "mirror_attr" "attributes"
Connect "mirror_attr" "" "red" "visibility" "value" "int" 1 [1] "priority" "int" 1 [2]
Create "cam_xf" "transform"
Connect "cam_xf" "" ".root" "objects"
Create "cam" "perspectivecamera"
Connect "cam" "" "cam_xf" "objects"
Create "scr" "screen"
Connect "scr" "" "cam" "screens"
Create "beauty" "outputlayer"
Connect "beauty" "" "scr" "outputlayers"
Create "drv" "outputdriver"
Connect "drv" "" "beauty" "outputdrivers"
"#;

#[test]
fn json_lists_instances_attributes_and_outputs() {
    let (out, err, code) = inspect(SCENE, true);
    assert_eq!(code, 0, "{err}");
    let v: Value = serde_json::from_str(&out).expect("valid JSON");
    let inst = v["instances"].as_array().expect("instances");
    assert_eq!(inst.len(), 2);
    assert_eq!(inst[0]["path"], serde_json::json!([".root", "left", "m"]));
    assert_eq!(inst[0]["geometry"], "m");
    assert_eq!(inst[0]["type"], "mesh");
    assert_eq!(inst[0]["world"][12], -2.0);
    assert_eq!(inst[0]["attributes"], serde_json::json!({}));
    assert_eq!(inst[1]["path"], serde_json::json!([".root", "right", "m"]));
    assert_eq!(inst[1]["world"][12], 2.0);
    let a = &inst[1]["attributes"];
    assert_eq!(
        a["surfaceshader"],
        serde_json::json!({"value": "lambert", "from": "red"})
    );
    assert_eq!(a["visibility"]["value"], 0);
    assert_eq!(a["visibility"]["from"], "red");
    assert_eq!(
        a["visibility"]["overrides"],
        serde_json::json!([{"receiver": "mirror_attr", "value": 1, "from": "red"}])
    );
    assert_eq!(
        v["cameras"][0]["path"],
        serde_json::json!([".root", "cam_xf", "cam"])
    );
    assert_eq!(v["cameras"][0]["screens"], serde_json::json!(["scr"]));
    assert_eq!(
        v["screens"],
        serde_json::json!([{"screen": "scr", "cameras": ["cam"]}])
    );
    assert_eq!(
        v["outputlayers"],
        serde_json::json!([{"layer": "beauty", "screens": ["scr"], "drivers": ["drv"]}])
    );
    assert_eq!(v["outputdrivers"], serde_json::json!(["drv"]));
}

#[test]
fn text_form_and_error_status() {
    let (out, _, code) = inspect(SCENE, false);
    assert_eq!(code, 0);
    assert!(
        out.contains("instance .root > right > m (mesh \"m\")"),
        "{out}"
    );
    assert!(
        out.contains("  surfaceshader = \"lambert\"  (from \"red\")"),
        "{out}"
    );
    assert!(
        out.contains("    for rays from \"mirror_attr\": 1  (from \"red\")"),
        "{out}"
    );
    assert!(
        out.contains("outputlayer \"beauty\" screens [scr] drivers [drv]"),
        "{out}"
    );
    let (_, err, code) = inspect("Connect \"nope\" \"\" \".root\" \"objects\"", false);
    assert_eq!(code, 1);
    assert!(
        err.contains("<stdin>:1:1: error: Connect: there is no node \"nope\""),
        "{err}"
    );
}
