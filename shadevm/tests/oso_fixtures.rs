//! Hand-written `.oso` files (tests/oso/) for what the oslc available here does not produce:
//! the early-oslc layout, the `--embed-source` trailer, labels, line continuations,
//! infinities, unknown hints, metadata arrays, closure arrays, CRLF line ends.

use std::path::PathBuf;

use nodal_shadevm::oso::{
    self, ArgAccess, ArrayLen, BaseType, ErrorKind, HintArg, Literal, Node, Opcode, OsoFile,
    ShaderType, TypeDesc, Values,
};

fn path(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("tests/oso")
        .join(name)
}

fn load(name: &str) -> OsoFile {
    oso::load(path(name)).unwrap_or_else(|e| panic!("{e}"))
}

fn sym<'a>(f: &'a OsoFile, name: &str) -> &'a oso::Symbol {
    f.symbol(f.find(name).unwrap_or_else(|| panic!("no {name}")))
}

#[test]
fn every_good_fixture_loads() {
    let dir = path("");
    let mut n = 0;
    for e in std::fs::read_dir(&dir).expect("tests/oso") {
        let p = e.expect("entry").path();
        if p.extension().is_some_and(|x| x == "oso") {
            oso::load(&p).unwrap_or_else(|e| panic!("{e}"));
            n += 1;
        }
    }
    assert!(n >= 3);
}

#[test]
fn early_oslc_layout() {
    let f = load("oldstyle.oso");
    assert_eq!(f.compiled_by.as_deref(), Some("oslc 1.3.0"));
    assert_eq!(f.shader_type, ShaderType::Surface);
    assert_eq!(sym(&f, "Kd").values, Values::Float(vec![0.5]));
    assert_eq!(sym(&f, "Cout").values, Values::Float(vec![0.0; 3]));
    let ops: Vec<Opcode> = f.code.iter().map(|i| i.opcode).collect();
    assert_eq!(
        ops,
        [Opcode::Closure, Opcode::Mul, Opcode::Assign, Opcode::End]
    );
    assert_eq!(f.code[2].source.line, 4);
    assert_eq!(f.check_supported(), Ok(()));
}

#[test]
fn embedded_source_is_kept_and_not_parsed() {
    let f = load("embedded.oso");
    assert_eq!(f.code.len(), 2);
    assert_eq!(
        f.embedded_source.as_deref(),
        Some(
            "# 1 \"embedded.osl\"\nshader embedded(output float f = 0) {\n    \
             f = 2; // \"unbalanced } % and a stray quote \"\n}\ncode not_a_section\n\tfrobnicate\n"
        )
    );
    assert_eq!(load("edges.oso").embedded_source, None);
}

#[test]
fn lexical_corners() {
    let f = load("edges.oso");
    assert_eq!(f.shader_type, ShaderType::Light);
    assert_eq!(f.name, "edges");

    // Shader metadata with arrays, and an unknown shader hint kept verbatim.
    let range = f.meta("range").expect("range");
    assert_eq!(
        range.ty,
        TypeDesc::simple(BaseType::Float).array(ArrayLen::Fixed(2))
    );
    assert_eq!(range.values, Values::Float(vec![0.0, 1.5]));
    let choices = f.meta("choices").expect("choices");
    assert_eq!(choices.ty.to_string(), "string[2]");
    assert_eq!(
        choices.values,
        Values::String(vec!["a,b".into(), "}".into()])
    );
    assert_eq!(
        f.meta("help").and_then(|m| m.string()),
        Some("a light; } and %s and \"q\"")
    );
    let custom = &f.hints[3];
    assert_eq!(custom.name, "custom_shader_hint");
    assert_eq!(custom.text, "%custom_shader_hint{x,y[2],z[],\"w\"}");
    assert_eq!(
        custom.args,
        Some(vec![
            HintArg::Ident("x".into()),
            HintArg::Ident("y[2]".into()),
            HintArg::Ident("z[]".into()),
            HintArg::Literal(Literal::Str("w".into())),
        ])
    );

    // Infinities and NaN as %.9g prints them.
    assert_eq!(sym(&f, "huge").values, Values::Float(vec![f32::INFINITY]));
    assert_eq!(
        sym(&f, "tiny").values,
        Values::Float(vec![f32::NEG_INFINITY])
    );
    assert!(
        sym(&f, "odd")
            .values
            .floats()
            .is_some_and(|v| v[0].is_nan())
    );
    // A declaration continued with a backslash.
    let pair = sym(&f, "pair");
    assert_eq!(pair.values, Values::Float(vec![1.0, 0.25]));
    assert_eq!(pair.line, 10);
    // Escapes: named, octal, and an unknown one kept with its backslash.
    let esc = sym(&f, "esc");
    assert_eq!(
        esc.values,
        Values::String(vec!["tab\there\u{41}\\n%%}\\q".into()])
    );
    let names: Vec<&str> = esc.hints.iter().map(|h| h.name.as_str()).collect();
    assert_eq!(names, ["read", "write", "depends", "future_hint"]);
    assert_eq!(esc.hints[3].args, None);
    // Closure arrays and an explicit plus sign.
    let lobes = sym(&f, "lobes");
    assert_eq!(lobes.ty, TypeDesc::closure().array(ArrayLen::Fixed(2)));
    assert_eq!(lobes.ty.to_string(), "closure color[2]");
    assert_eq!(sym(&f, "flags").values, Values::Int(vec![3]));
    assert_eq!(
        sym(&f, "flags").meta("allowconnect").and_then(|m| m.int()),
        Some(0)
    );

    // A label, unknown op hints, `W` and `-` in %argrw, and `end` without a newline.
    assert_eq!(f.code.len(), 4);
    let aref = &f.code[0];
    assert_eq!(aref.label, Some(0));
    assert_eq!(aref.line, 22);
    assert_eq!(aref.hints[3].text, "%opaque{1,2.5,\"}\",-4}");
    assert_eq!(
        f.code[2].access,
        Some(vec![
            ArgAccess::ReadWrite,
            ArgAccess::Neither,
            ArgAccess::Neither
        ])
    );
    assert_eq!(f.code[3].opcode, Opcode::End);
    assert_eq!(f.code[3].line, 25);
    assert_eq!(f.flow.main().map(|m| m.body.nodes.len()), Some(4));
    assert!(matches!(
        f.flow.main().map(|m| &m.body.nodes[0]),
        Some(Node::Op(0))
    ));
}

#[test]
fn crlf_line_ends_load_the_same() {
    let text = std::fs::read_to_string(path("edges.oso")).expect("edges.oso");
    let crlf = text.replace('\n', "\r\n");
    let unix = oso::parse(text.as_bytes(), "edges.oso").unwrap_or_else(|e| panic!("{e}"));
    let dos = oso::parse(crlf.as_bytes(), "edges.oso").unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(format!("{unix:?}"), format!("{dos:?}"));

    let text = std::fs::read_to_string(path("embedded.oso")).expect("embedded.oso");
    let dos = oso::parse(text.replace('\n', "\r\n").as_bytes(), "e.oso")
        .unwrap_or_else(|e| panic!("{e}"));
    assert!(
        dos.embedded_source
            .is_some_and(|s| s.starts_with("# 1 \"embedded.osl\"\r\n"))
    );
}

#[test]
fn an_old_file_with_a_bogus_opcode_names_it() {
    let e = oso::load(path("bad/unknown_opcode.oso")).expect_err("bogus opcode");
    assert_eq!(e.kind, ErrorKind::UnknownOpcode);
    assert_eq!((e.line, e.col), (9, 2));
    assert!(e.file.ends_with("bad/unknown_opcode.oso"), "{e}");
    assert!(
        e.to_string().ends_with(
            "unknown_opcode.oso:9:2: shader \"bogus\": instruction \"frobnicate\" is not known \
             (maybe compiled with a too-new oslc?)"
        ),
        "{e}"
    );
}
