//! `nodal inspect`: what the engine made of a scene — every render instance with its world
//! matrix and resolved attributes, the cameras and the output chain.

use super::exit;
use super::scene::load;
use nodal_engine::attributes::Attr;
use nodal_engine::xform::Motion;
use nodal_engine::{AttrView, Engine, ValueView};
use nodal_nsi::{Arg, NsiStr, Values};
use serde_json::{Value, json};
use std::path::PathBuf;

/// Print every instance of a scene with its resolved attributes, and its cameras,
/// screens, output layers and drivers.
///
/// An instance is one path from `.root` to a geometry; for each it prints the path, the
/// geometry, its world matrix (16 numbers, NSI order: translation in 12–14) and every
/// resolved attribute with the handle of the node it came from. Connection-valued
/// attributes (`surfaceshader`, …) show the connected handle. Diagnostics go to standard
/// error. Exit status: 0, or 1 if the scene has errors.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// Stream files to read, in order (`-` for standard input; gzip is detected).
    #[arg(required = true, value_name = "FILE")]
    pub files: Vec<PathBuf>,
    /// Print JSON: {"instances":[{"path":[..],"geometry":..,"type":..,"world":[..],
    /// "attributes":{"NAME":{"value":..,"from":..}}}],"cameras":[..],"screens":[..],
    /// "outputlayers":[..],"outputdrivers":[..]}.
    #[arg(long)]
    pub json: bool,
}

pub fn run(args: &Args) -> u8 {
    let (applied, engine) = load(&args.files);
    if args.json {
        crate::outln!("{}", to_json(&engine));
    } else {
        crate::out!("{}", to_text(&engine));
    }
    if applied.errors > 0 {
        exit::ERRORS
    } else {
        exit::OK
    }
}

fn text(s: &NsiStr) -> Value {
    Value::String(s.lossy().into_owned())
}

fn handles(v: &[NsiStr]) -> Value {
    Value::Array(v.iter().map(text).collect())
}

fn number(x: f64) -> Value {
    serde_json::Number::from_f64(x).map_or_else(|| Value::String(x.to_string()), Value::Number)
}

/// An argument's data: a bare scalar when it holds one value, else a flat array.
fn arg_value(a: &Arg) -> Value {
    let mut items: Vec<Value> = match a.values() {
        Values::F32(v) => v.iter().map(|&x| number(f64::from(x))).collect(),
        Values::F64(v) => v.iter().map(|&x| number(x)).collect(),
        Values::I32(v) => v.iter().map(|&x| json!(x)).collect(),
        Values::I64(v) => v.iter().map(|&x| json!(x)).collect(),
        Values::String(v) => v.iter().map(text).collect(),
        Values::Pointer(v) => v.iter().map(|p| Value::String(format!("{p:?}"))).collect(),
    };
    if items.len() == 1 && !a.is_array() {
        items.remove(0)
    } else {
        Value::Array(items)
    }
}

fn attr_value(a: &Attr) -> Value {
    match a {
        Attr::Static(arg) => arg_value(arg),
        Attr::Samples(s) => json!({
            "samples": s.iter().map(|(t, arg)| json!({"time": number(*t), "value": arg_value(arg)})).collect::<Vec<_>>()
        }),
    }
}

fn value_view(v: &ValueView) -> Value {
    match v {
        ValueView::Attr(a) => attr_value(a),
        ValueView::Connected(h) => text(h),
        ValueView::Default => Value::String("(default)".into()),
    }
}

fn matrix(m: &[f64; 16]) -> Value {
    Value::Array(m.iter().map(|&x| number(x)).collect())
}

fn world(o: &mut serde_json::Map<String, Value>, w: &Motion) {
    o.insert("world".into(), matrix(&w.nsi_array()));
    if let Motion::Samples(s) = w {
        let samples = s
            .iter()
            .map(|(t, m)| json!({"time": number(*t), "matrix": matrix(&m.to_cols_array())}));
        o.insert("world_samples".into(), Value::Array(samples.collect()));
    }
}

fn attributes_json(attrs: &[AttrView]) -> Value {
    let mut map = serde_json::Map::new();
    for a in attrs {
        let mut entry = json!({"value": value_view(&a.value), "from": text(&a.from)});
        if !a.conditional.is_empty() {
            let o: Vec<Value> = a
                .conditional
                .iter()
                .map(|(r, v, f)| json!({"receiver": text(r), "value": value_view(v), "from": text(f)}))
                .collect();
            entry["overrides"] = Value::Array(o);
        }
        map.insert(a.name.lossy().into_owned(), entry);
    }
    Value::Object(map)
}

pub fn to_json(engine: &Engine) -> Value {
    let instances: Vec<Value> = engine
        .instances()
        .iter()
        .map(|i| {
            let mut o = serde_json::Map::new();
            o.insert("path".into(), handles(&i.path));
            if !i.instance_indices.is_empty() {
                o.insert("instance_indices".into(), json!(i.instance_indices));
            }
            o.insert("geometry".into(), text(&i.geometry));
            o.insert("type".into(), Value::String(i.ty.clone()));
            world(&mut o, &i.world);
            o.insert("attributes".into(), attributes_json(&i.attributes));
            Value::Object(o)
        })
        .collect();
    let cameras: Vec<Value> = engine
        .cameras()
        .iter()
        .map(|c| {
            let mut o = serde_json::Map::new();
            o.insert("path".into(), handles(&c.path));
            o.insert("camera".into(), text(&c.camera));
            o.insert("type".into(), Value::String(c.ty.clone()));
            world(&mut o, &c.world);
            o.insert("screens".into(), handles(&c.screens));
            Value::Object(o)
        })
        .collect();
    let outputs = engine.outputs();
    json!({
        "instances": instances,
        "cameras": cameras,
        "screens": outputs.screens.iter().map(|(s, cams)| json!({"screen": text(s), "cameras": handles(cams)})).collect::<Vec<_>>(),
        "outputlayers": outputs.layers.iter().map(|(l, s, d)| json!({"layer": text(l), "screens": handles(s), "drivers": handles(d)})).collect::<Vec<_>>(),
        "outputdrivers": handles(&outputs.drivers),
    })
}

fn join(v: &[NsiStr], sep: &str) -> String {
    v.iter()
        .map(|h| h.lossy().into_owned())
        .collect::<Vec<_>>()
        .join(sep)
}

fn numbers(m: &[f64; 16]) -> String {
    m.chunks(4)
        .map(|r| {
            r.iter()
                .map(|x| x.to_string())
                .collect::<Vec<_>>()
                .join(" ")
        })
        .collect::<Vec<_>>()
        .join("  ")
}

pub fn to_text(engine: &Engine) -> String {
    let mut out = String::new();
    for i in engine.instances() {
        out += &format!(
            "instance {} ({} \"{}\")",
            join(&i.path, " > "),
            i.ty,
            i.geometry
        );
        if !i.instance_indices.is_empty() {
            out += &format!(" elements {:?}", i.instance_indices);
        }
        out += &format!("\n  world {}\n", numbers(&i.world.nsi_array()));
        for a in &i.attributes {
            out += &format!(
                "  {} = {}  (from \"{}\")\n",
                a.name,
                value_view(&a.value),
                a.from
            );
            for (r, v, f) in &a.conditional {
                out += &format!(
                    "    for rays from \"{r}\": {}  (from \"{f}\")\n",
                    value_view(v)
                );
            }
        }
    }
    for c in engine.cameras() {
        out += &format!(
            "camera {} ({} \"{}\") screens [{}]\n  world {}\n",
            join(&c.path, " > "),
            c.ty,
            c.camera,
            join(&c.screens, ", "),
            numbers(&c.world.nsi_array())
        );
    }
    let outputs = engine.outputs();
    for (s, cams) in &outputs.screens {
        out += &format!("screen \"{s}\" cameras [{}]\n", join(cams, ", "));
    }
    for (l, s, d) in &outputs.layers {
        out += &format!(
            "outputlayer \"{l}\" screens [{}] drivers [{}]\n",
            join(s, ", "),
            join(d, ", ")
        );
    }
    for d in &outputs.drivers {
        out += &format!("outputdriver \"{d}\"\n");
    }
    out
}
