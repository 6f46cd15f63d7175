//! The shader library (`shaders/`): every compiled `.oso` there loads, runs on the VM's opcode
//! subset (or needs exactly the opcodes documented below), has its `.osl` beside it, documents
//! itself with `help` metadata, is up to date with its source, and the key shaders keep their
//! documented interface.
//!
//! Shaders are found by listing the directory, so a new shader is covered without editing
//! this file.
//!
//! Up to date: `shaders/build.sh` writes `# source: NAME.osl fnv1a64 HASH` into each `.oso`, the
//! 64-bit FNV-1a hash of the `.osl` bytes it compiled; the test recomputes the hash. It also
//! checks oslc's own source echoes (`# NAME.osl:LINE` followed by `#     TEXT`) against the
//! lines of the `.osl`.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use nodal_shadevm::oso::{self, BaseType, Opcode, OsoFile, ShaderType, SymKind, Values};

/// The closures the library may use (the renderer's registry for it).
const CLOSURES: &[&str] = &[
    "emission",
    "background",
    "diffuse",
    "oren_nayar",
    "translucent",
    "reflection",
    "refraction",
    "transparent",
    "microfacet",
    "holdout",
    "debug",
    "outputvariable",
];

fn dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("shaders")
}

fn files_with(ext: &str) -> Vec<PathBuf> {
    let mut out: Vec<PathBuf> = std::fs::read_dir(dir())
        .expect("shaders/")
        .map(|e| e.expect("entry").path())
        .filter(|p| p.extension().is_some_and(|x| x == ext))
        .collect();
    out.sort();
    out
}

fn stem(p: &Path) -> String {
    p.file_stem().unwrap().to_string_lossy().into_owned()
}

/// Every `.oso` of the library, loaded, by shader file stem.
fn library() -> BTreeMap<String, OsoFile> {
    files_with("oso")
        .iter()
        .map(|p| (stem(p), oso::load(p).unwrap_or_else(|e| panic!("{e}"))))
        .collect()
}

fn shader(name: &str) -> OsoFile {
    oso::load(dir().join(format!("{name}.oso"))).unwrap_or_else(|e| panic!("{e}"))
}

fn fnv1a64(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325, |h, b| {
        (h ^ u64::from(*b)).wrapping_mul(0x0000_0100_0000_01b3)
    })
}

/// The names of the closures a shader creates (the string after `closure dst [weight]`).
fn closure_names(f: &OsoFile) -> Vec<String> {
    let mut names: Vec<String> = f
        .code
        .iter()
        .filter(|i| i.opcode == Opcode::Closure)
        .map(|i| {
            i.args[1..]
                .iter()
                .find_map(|a| f.symbol(*a).const_string())
                .unwrap_or_else(|| panic!("{}: closure op without a name", f.name))
                .to_string()
        })
        .collect();
    names.sort();
    names.dedup();
    names
}

fn writes_ci(f: &OsoFile) -> bool {
    f.find("Ci").is_some_and(|id| f.symbol(id).write.is_some())
}

/// (type, name, default) of each parameter, in order; defaults as floats, ints or strings.
fn signature(f: &OsoFile) -> Vec<(String, String, Values)> {
    f.params()
        .map(|(_, p)| {
            let out = if p.is_output() { "output " } else { "" };
            (format!("{out}{}", p.ty), p.name.clone(), p.values.clone())
        })
        .collect()
}

fn float(ty: &str, name: &str, v: &[f32]) -> (String, String, Values) {
    (ty.into(), name.into(), Values::Float(v.to_vec()))
}

#[test]
fn the_library_is_all_there() {
    let names: Vec<String> = library().into_keys().collect();
    for expected in [
        "attributereader_color",
        "attributereader_float",
        "checker",
        "defaultsurface",
        "emitter",
        "environmentlight",
        "fbm",
        "glass",
        "hdrlight",
        "lambert",
        "metal",
        "plastic",
        "spotlight",
        "standardsurface",
        "texture",
        "uvcoord",
    ] {
        assert!(names.iter().any(|n| n == expected), "no {expected}.oso");
    }
}

#[test]
fn every_oso_has_its_osl_and_every_osl_its_oso() {
    let osl: Vec<String> = files_with("osl").iter().map(|p| stem(p)).collect();
    let oso: Vec<String> = files_with("oso").iter().map(|p| stem(p)).collect();
    assert_eq!(osl, oso);
    assert!(!oso.is_empty());
}

#[test]
fn every_shader_is_named_after_its_file_and_compiled_by_oslc_1_14() {
    for (file, f) in library() {
        assert_eq!(f.name, file, "{file}.oso");
        let by = f.compiled_by.as_deref().unwrap_or("");
        assert!(
            by.starts_with("oslc 1.14."),
            "{file}.oso compiled by {by:?}"
        );
    }
}

#[test]
fn every_shader_runs_on_the_vm() {
    for (file, f) in &library() {
        f.check_supported()
            .unwrap_or_else(|e| panic!("{file}.oso: {e}"));
    }
}

#[test]
fn every_shader_and_parameter_has_help() {
    for (file, f) in library() {
        let help = f.meta("help").and_then(|m| m.string()).unwrap_or("");
        assert!(!help.trim().is_empty(), "{file}: shader without help");
        let mut n = 0;
        for (_, p) in f.params() {
            let help = p.meta("help").and_then(|m| m.string()).unwrap_or("");
            assert!(
                !help.trim().is_empty(),
                "{file}: parameter {} without help",
                p.name
            );
            n += 1;
        }
        assert!(n > 0, "{file}: no parameters");
    }
}

#[test]
fn every_oso_is_up_to_date_with_its_osl() {
    for path in files_with("oso") {
        let file = stem(&path);
        let text = std::fs::read_to_string(&path).unwrap();
        let src_name = format!("{file}.osl");
        let osl = std::fs::read(dir().join(&src_name)).unwrap();
        let want = format!("# source: {src_name} fnv1a64 {:016x}", fnv1a64(&osl));
        let have = text.lines().find(|l| l.starts_with("# source: "));
        assert_eq!(
            have,
            Some(want.as_str()),
            "{file}.oso is stale: run shadevm/shaders/build.sh"
        );

        // oslc's source echoes must quote the current .osl.
        let osl = String::from_utf8(osl).unwrap();
        let osl_lines: Vec<&str> = osl.lines().collect();
        let prefix = format!("# {src_name}:");
        let lines: Vec<&str> = text.lines().collect();
        let mut echoes = 0;
        for (i, l) in lines.iter().enumerate() {
            let Some(n) = l.strip_prefix(&prefix) else {
                continue;
            };
            let n: usize = n.trim().parse().unwrap();
            let quoted = lines[i + 1].strip_prefix('#').unwrap().trim();
            let actual = osl_lines.get(n - 1).map(|s| s.trim()).unwrap_or("");
            assert_eq!(quoted, actual, "{file}.oso quotes {src_name}:{n}; rebuild");
            echoes += 1;
        }
        assert!(echoes > 0, "{file}.oso has no source echoes");
    }
}

#[test]
fn shaders_use_only_the_registered_closures() {
    for (file, f) in library() {
        for name in closure_names(&f) {
            assert!(CLOSURES.contains(&name.as_str()), "{file}: closure {name}");
        }
    }
}

#[test]
fn materials_and_lights_write_ci_and_patterns_have_outputs() {
    let lights = ["emitter", "spotlight", "environmentlight", "hdrlight"];
    for (file, f) in library() {
        let outputs = f.params().filter(|(_, p)| p.is_output()).count();
        if f.shader_type == ShaderType::Surface || file == "hdrlight" {
            assert!(writes_ci(&f), "{file}: does not write Ci");
        } else {
            assert_eq!(f.shader_type, ShaderType::Generic, "{file}");
            assert!(outputs > 0, "{file}: a pattern without outputs");
            assert!(!writes_ci(&f), "{file}: a pattern writing Ci");
        }
        let emits = closure_names(&f).iter().any(|c| c == "emission");
        assert_eq!(
            emits,
            lights.contains(&file.as_str()) || file == "standardsurface",
            "{file}: emission"
        );
    }
}

#[test]
fn emitter_is_the_manuals() {
    let f = shader("emitter");
    assert_eq!(f.shader_type, ShaderType::Surface);
    assert_eq!(
        f.meta("help").and_then(|m| m.string()),
        Some("Lambertian emitter material")
    );
    assert_eq!(
        signature(&f),
        [
            float("float", "power", &[1.0]),
            float("color", "Cs", &[1.0; 3]),
        ]
    );
    assert_eq!(closure_names(&f), ["emission"]);
    let ops: Vec<Opcode> = f.code.iter().map(|i| i.opcode).collect();
    assert!(ops.contains(&Opcode::Surfacearea));
}

#[test]
fn spotlight_keeps_the_manuals_parameters() {
    let f = shader("spotlight");
    assert_eq!(f.shader_type, ShaderType::Surface);
    assert_eq!(
        signature(&f),
        [
            float("color", "i_color", &[1.0; 3]),
            float("float", "intenstity", &[1.0]),
            float("float", "coneAngle", &[40.0]),
            float("float", "dropoff", &[0.0]),
            float("float", "penumbraAngle", &[0.0]),
        ]
    );
    assert_eq!(closure_names(&f), ["emission"]);
    let ops: Vec<Opcode> = f.code.iter().map(|i| i.opcode).collect();
    for op in [
        Opcode::Smoothstep,
        Opcode::Pow,
        Opcode::Surfacearea,
        Opcode::Cos,
    ] {
        assert!(ops.contains(&op), "no {op}");
    }
}

#[test]
fn standardsurface_interface() {
    let f = shader("standardsurface");
    assert_eq!(f.shader_type, ShaderType::Surface);
    assert_eq!(
        signature(&f),
        [
            float("float", "base", &[0.8]),
            float("color", "base_color", &[1.0; 3]),
            float("float", "metalness", &[0.0]),
            float("float", "specular", &[1.0]),
            float("color", "specular_color", &[1.0; 3]),
            float("float", "specular_roughness", &[0.2]),
            float("float", "specular_IOR", &[1.5]),
            float("float", "coat", &[0.0]),
            float("color", "coat_color", &[1.0; 3]),
            float("float", "coat_roughness", &[0.1]),
            float("float", "transmission", &[0.0]),
            float("color", "transmission_color", &[1.0; 3]),
            float("float", "emission", &[0.0]),
            float("color", "emission_color", &[1.0; 3]),
            float("color", "opacity", &[1.0; 3]),
        ]
    );
    assert_eq!(
        closure_names(&f),
        [
            "diffuse",
            "emission",
            "microfacet",
            "reflection",
            "refraction",
            "transparent"
        ]
    );
    // Every input is a plain input, so pattern outputs can drive any of them.
    assert!(f.params().all(|(_, p)| p.kind == SymKind::Param));
}

#[test]
fn environment_lights_read_only_i() {
    for name in ["environmentlight", "hdrlight"] {
        let f = shader(name);
        for global in ["P", "N", "Ng", "u", "v", "dPdu", "dPdv"] {
            if let Some(id) = f.find(global) {
                let s = f.symbol(id);
                assert!(
                    s.kind != SymKind::Global || s.read.is_none(),
                    "{name} reads {global}"
                );
            }
        }
        assert!(f.find("I").is_some(), "{name} does not use I");
    }
    let f = shader("environmentlight");
    assert_eq!(
        signature(&f),
        [
            float("color", "i_color", &[1.0; 3]),
            float("float", "intensity", &[1.0]),
            (
                "string".into(),
                "texturename".into(),
                Values::String(vec![String::new()])
            ),
        ]
    );
    // The lookup is a colour lookup (the manual's hdrlight does a float one).
    let tex = f.code.iter().find(|i| i.opcode == Opcode::Texture).unwrap();
    assert_eq!(f.symbol(tex.args[0]).ty.base, BaseType::Color);
    let h = shader("hdrlight");
    let tex = h.code.iter().find(|i| i.opcode == Opcode::Texture).unwrap();
    assert_eq!(h.symbol(tex.args[0]).ty.base, BaseType::Float);
}

#[test]
fn defaultsurface_is_a_grey_diffuse_of_both_faces() {
    let f = shader("defaultsurface");
    assert_eq!(f.shader_type, ShaderType::Surface);
    assert_eq!(signature(&f), [float("color", "albedo", &[0.8; 3])]);
    assert_eq!(closure_names(&f), ["diffuse"]);
    // Both faces: the normal goes through faceforward().
    assert!(f.code.iter().any(|i| i.opcode == Opcode::Functioncall
        && f.symbol(i.args[0]).const_string() == Some("faceforward")));
}

#[test]
fn pattern_coordinates_default_to_st() {
    for name in ["checker", "texture"] {
        let f = shader(name);
        let uvw = f.symbol(f.find("uvw").unwrap());
        assert!(uvw.initexpr, "{name}.uvw has no init expression");
        let ops = uvw.init_ops.expect("init ops");
        assert!(
            ops.iter()
                .any(|pc| f.code[pc as usize].opcode == Opcode::Getattribute),
            "{name}.uvw does not read st"
        );
    }
}

#[test]
fn every_library_shader_is_compiled_into_the_crate_and_parses() {
    let dir = format!("{}/shaders", env!("CARGO_MANIFEST_DIR"));
    let mut on_disk: Vec<String> = std::fs::read_dir(&dir)
        .unwrap()
        .filter_map(|e| {
            let p = e.unwrap().path();
            (p.extension()? == "oso").then(|| p.file_stem().unwrap().to_string_lossy().into_owned())
        })
        .collect();
    on_disk.sort();
    let embedded: Vec<String> = nodal_shadevm::library::SHADERS
        .iter()
        .map(|(n, _)| n.to_string())
        .collect();
    assert_eq!(embedded, on_disk);
    for name in &on_disk {
        let f =
            nodal_shadevm::library::get(name).unwrap_or_else(|| panic!("{name} does not parse"));
        assert_eq!(&f.name, name);
        assert!(nodal_shadevm::library::get(&format!("{name}.oso")).is_some());
    }
    assert!(nodal_shadevm::library::get(nodal_shadevm::library::DEFAULT_SURFACE).is_some());
    assert!(nodal_shadevm::library::get("nosuchshader").is_none());
}
