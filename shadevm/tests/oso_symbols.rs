//! Exact symbols of real oslc 1.14 output: names, kinds, types, values and decoded hints.

use nodal_shadevm::oso::{
    self, ArrayLen, BaseType, Literal, OpRange, OpSpan, OsoFile, ShaderType, StructLayout,
    StructMember, SymKind, Symbol, SymbolId, TypeDesc, Values, Version,
};

fn load(name: &str) -> OsoFile {
    let path = format!("{}/tests/osl/{name}.oso", env!("CARGO_MANIFEST_DIR"));
    oso::load(&path).unwrap_or_else(|e| panic!("{e}"))
}

fn sym<'a>(f: &'a OsoFile, name: &str) -> &'a Symbol {
    let id = f
        .find(name)
        .unwrap_or_else(|| panic!("no symbol {name} in {}", f.name));
    f.symbol(id)
}

fn span(first: u32, last: u32) -> Option<OpSpan> {
    Some(OpSpan { first, last })
}

fn ty(base: BaseType) -> TypeDesc {
    TypeDesc::simple(base)
}

fn strings(v: &[&str]) -> Values {
    Values::String(v.iter().map(|s| s.to_string()).collect())
}

#[test]
fn header_of_a_compiled_file() {
    let f = load("strings");
    assert_eq!(f.version, Version { major: 1, minor: 0 });
    assert_eq!(f.compiled_by.as_deref(), Some("oslc 1.14.7.0"));
    assert_eq!(f.shader_type, ShaderType::Generic);
    assert_eq!(f.name, "strings");
    assert!(f.hints.is_empty());
    assert_eq!(load("texture").shader_type, ShaderType::Surface);
    assert_eq!(load("closures").shader_type, ShaderType::Surface);
}

#[test]
fn strings_with_percent_braces_quotes_and_escapes() {
    let f = load("strings");
    let label = sym(&f, "label");
    assert_eq!(label.kind, SymKind::Param);
    assert_eq!(label.ty, ty(BaseType::String));
    assert_eq!(
        label.values,
        strings(&["50% of {braces} } and \"quotes\"\t\\ done"])
    );
    assert_eq!(label.line, 4);
    let help = label.meta("help").expect("help metadata");
    assert_eq!(help.ty, ty(BaseType::String));
    assert_eq!(help.string(), Some("a } in help, %s and %% too"));
    assert_eq!(
        label.hints[0].text,
        r#"%meta{string,help,"a } in help, %s and %% too"}"#
    );
    assert_eq!((label.read, label.write), (span(0, 8), None));

    assert_eq!(sym(&f, "pct").values, strings(&["%"]));
    let names = sym(&f, "names");
    assert_eq!(names.ty, ty(BaseType::String).array(ArrayLen::Fixed(3)));
    assert_eq!(names.values, strings(&["a,b", "}", "%d{}"]));
    assert_eq!(names.array_len(), 3);
    let result = sym(&f, "result");
    assert_eq!(result.kind, SymKind::OutputParam);
    assert_eq!(result.values, strings(&[""]));
    assert_eq!((result.read, result.write), (None, span(0, 0)));

    assert_eq!(sym(&f, "$const1").const_string(), Some("%s=%d%%"));
    assert_eq!(sym(&f, "$const3").const_string(), Some("value: %g, %s}\n"));
    assert_eq!(sym(&f, "$const12").const_string(), Some("pct is \"%s\"}"));
    assert_eq!(sym(&f, "$const2").values, Values::Int(vec![42]));
    assert_eq!(sym(&f, "$const4").values, Values::Float(vec![1.5]));
    let tmp = sym(&f, "$tmp1");
    assert_eq!(
        (tmp.kind, &tmp.ty, &tmp.values),
        (SymKind::Temp, &ty(BaseType::String), &Values::None)
    );
}

#[test]
fn arrays_sized_unsized_and_empty() {
    let f = load("arrays");
    let w = sym(&f, "weights");
    assert_eq!(w.ty, ty(BaseType::Float).array(ArrayLen::Unsized));
    assert!(w.ty.is_unsized_array());
    assert_eq!(w.values, Values::Float(vec![0.25, 0.5, 0.25]));
    assert_eq!(w.array_len(), 3);
    let pal = sym(&f, "palette");
    assert_eq!(pal.ty.to_string(), "color[2]");
    assert_eq!(
        pal.values,
        Values::Float(vec![1.0, 0.0, 0.0, 0.0, 0.0, 1.0])
    );
    assert_eq!(pal.array_len(), 2);
    let tags = sym(&f, "tags");
    assert_eq!(tags.ty.to_string(), "string[]");
    assert_eq!(tags.values, strings(&["x", "y"]));
    // oslc writes one zero for `int empty[] = {}`.
    let empty = sym(&f, "empty");
    assert_eq!(
        (empty.ty.to_string(), &empty.values),
        ("int[]".to_string(), &Values::Int(vec![0]))
    );
    let local = sym(&f, "local_w");
    assert_eq!(
        (local.kind, local.ty.to_string()),
        (SymKind::Local, "float[3]".to_string())
    );
    assert_eq!(local.values, Values::None);
    assert_eq!(sym(&f, "pal").ty.to_string(), "color[2]");
    assert_eq!(sym(&f, "pick").values, Values::Float(vec![0.0; 3]));
}

#[test]
fn struct_parameters_flatten_to_fields() {
    let f = load("structs");
    let tc = sym(&f, "tc");
    assert_eq!(tc.ty, TypeDesc::structure("vector2"));
    assert_eq!(tc.values, Values::None);
    assert_eq!(
        tc.layout,
        Some(StructLayout {
            name: "vector2".into(),
            fields: vec!["x".into(), "y".into()],
            field_types: Some("ff".into()),
        })
    );
    let tc_id = f.find("tc");
    let x = sym(&f, "tc.x");
    assert_eq!(
        (x.ty.clone(), x.values.clone()),
        (ty(BaseType::Float), Values::Float(vec![0.5]))
    );
    assert_eq!(
        x.member_of,
        Some(StructMember {
            parent: "tc".into(),
            parent_symbol: tc_id,
            field: Some(0),
        })
    );
    assert_eq!(
        sym(&f, "tc.y").member_of.as_ref().and_then(|m| m.field),
        Some(1)
    );

    // A nested struct: its placeholder is itself a field of the outer struct.
    let fr = sym(&f, "fr");
    let layout = fr.layout.as_ref().expect("layout");
    assert_eq!(layout.fields, ["origin", "axis", "label"]);
    assert_eq!(layout.field_types.as_deref(), Some("S1S1s"));
    let origin = sym(&f, "fr.origin");
    assert_eq!(origin.ty, TypeDesc::structure("vector2"));
    assert_eq!(
        origin
            .member_of
            .as_ref()
            .map(|m| (m.parent.as_str(), m.field)),
        Some(("fr", Some(0)))
    );
    assert_eq!(sym(&f, "fr.origin.y").values, Values::Float(vec![2.0]));
    assert_eq!(sym(&f, "fr.label").values, strings(&["frame"]));

    // Output struct params, and locals, whose struct has no placeholder symbol.
    assert_eq!(sym(&f, "res").kind, SymKind::OutputParam);
    assert_eq!(sym(&f, "res.x").kind, SymKind::OutputParam);
    let t = sym(&f, "t.x").member_of.as_ref().expect("member");
    assert_eq!(
        (t.parent.as_str(), t.parent_symbol, t.field),
        ("t", None, Some(0))
    );
    let pts = sym(&f, "pts.y");
    assert_eq!(pts.ty.to_string(), "float[2]");
    assert_eq!(
        pts.member_of.as_ref().map(|m| m.parent.as_str()),
        Some("pts")
    );
}

#[test]
fn initexpr_parameters_and_metadata() {
    let f = load("initexpr");
    let help = f.meta("help").expect("shader help");
    assert_eq!(help.string(), Some("init ops }"));
    assert_eq!(f.meta("range_checking").and_then(|m| m.int()), Some(0));
    assert_eq!(f.hints.len(), 2);

    let uu = sym(&f, "uu");
    assert!(uu.initexpr);
    assert_eq!(uu.values, Values::Float(vec![0.0]));
    assert_eq!(uu.meta("lockgeom").and_then(|m| m.int()), Some(0));
    assert_eq!(uu.meta("label").and_then(|m| m.string()), Some("U}"));
    assert_eq!(uu.init_ops, Some(OpRange::new(0, 1)));
    let nn = sym(&f, "nn");
    assert!(nn.initexpr);
    assert_eq!(nn.ty, ty(BaseType::Vector));
    assert_eq!(nn.init_ops, Some(OpRange::new(1, 2)));
    assert_eq!(sym(&f, "scaled").init_ops, Some(OpRange::new(2, 4)));
    let plain = sym(&f, "plain");
    assert!(!plain.initexpr);
    assert_eq!(
        (plain.values.clone(), plain.init_ops),
        (Values::Float(vec![3.0]), None)
    );

    let names: Vec<&str> = f.sections.iter().map(|s| s.name.as_str()).collect();
    assert_eq!(names, ["uu", "nn", "scaled", "___main___"]);
    assert_eq!(f.sections[3].symbol, None);
    assert_eq!(f.sections[3].line, 31);
    let inits: Vec<(SymbolId, OpRange)> = f.param_init.iter().map(|p| (p.symbol, p.ops)).collect();
    assert_eq!(
        inits,
        [
            (f.find("uu").unwrap(), OpRange::new(0, 1)),
            (f.find("nn").unwrap(), OpRange::new(1, 2)),
            (f.find("scaled").unwrap(), OpRange::new(2, 4)),
        ]
    );
    assert_eq!(f.main, OpRange::new(4, 9));
    assert_eq!(f.main_start(), 4);
    assert_eq!(f.code.len(), 9);
}

#[test]
fn closures_have_no_values() {
    let f = load("closures");
    let out = sym(&f, "layer_out");
    assert_eq!(out.kind, SymKind::OutputParam);
    assert_eq!(out.ty, TypeDesc::closure());
    assert_eq!(out.ty.to_string(), "closure color");
    assert_eq!(out.values, Values::None);
    let ci = sym(&f, "Ci");
    assert_eq!((ci.kind, ci.ty.closure), (SymKind::Global, true));
    assert_eq!(sym(&f, "d").kind, SymKind::Local);
    assert_eq!(
        sym(&f, "$const10").values,
        Values::Float(vec![std::f32::consts::PI])
    );
    assert_eq!(sym(&f, "albedo").values, Values::Float(vec![0.8, 0.7, 0.6]));
}

#[test]
fn matrices_and_triples() {
    let f = load("geom");
    let xf = sym(&f, "xf");
    assert_eq!(xf.ty, ty(BaseType::Matrix));
    assert_eq!(
        xf.values,
        Values::Float(vec![
            1., 0., 0., 0., 0., 2., 0., 0., 0., 0., 3., 0., 4., 5., 6., 1.
        ])
    );
    // `matrix mout = 1` is written as the identity.
    let mut identity = vec![0.0f32; 16];
    for i in 0..4 {
        identity[i * 5] = 1.0;
    }
    assert_eq!(sym(&f, "mout").values, Values::Float(identity));
    for (name, base) in [
        ("p", BaseType::Point),
        ("dir", BaseType::Vector),
        ("nn", BaseType::Normal),
        ("tint", BaseType::Color),
    ] {
        assert_eq!(sym(&f, name).ty, ty(base), "{name}");
        assert_eq!(sym(&f, name).values.len(), 3, "{name}");
    }
    assert_eq!(
        sym(&f, "$const7").values,
        Values::Float(vec![0.1, 0.2, 0.3])
    );
    assert_eq!(sym(&f, "temperature").values, Values::Float(vec![3200.0]));
}

#[test]
fn derivatives_and_numeric_metadata() {
    let f = load("texture");
    let derivs: Vec<&str> = f
        .symbols
        .iter()
        .filter(|s| s.derivs)
        .map(|s| s.name.as_str())
        .collect();
    assert_eq!(derivs, ["scale", "u", "v", "ss", "tt"]);
    let scale = sym(&f, "scale");
    assert_eq!(scale.meta("min").and_then(|m| m.float()), Some(0.0));
    assert_eq!(scale.meta("max").and_then(|m| m.float()), Some(100.0));
    let filename = sym(&f, "filename");
    assert_eq!(
        filename.meta("widget").and_then(|m| m.string()),
        Some("filename")
    );
    assert_eq!(filename.values, strings(&["tex/checker.tx"]));
    assert_eq!(sym(&f, "P").kind, SymKind::Global);
    // Every hint stays, in order, known or not.
    let names: Vec<&str> = scale.hints.iter().map(|h| h.name.as_str()).collect();
    assert_eq!(names, ["meta", "meta", "read", "write", "derivs"]);
}

#[test]
fn params_come_first_in_declaration_order() {
    let f = load("geom");
    let params: Vec<&str> = f.params().map(|(_, s)| s.name.as_str()).collect();
    assert_eq!(
        params,
        [
            "p",
            "dir",
            "nn",
            "tint",
            "xf",
            "temperature",
            "cout",
            "fout",
            "mout"
        ]
    );
    let first_nonparam = f.symbols.iter().position(|s| !s.is_param()).unwrap_or(0);
    assert!(f.symbols[first_nonparam..].iter().all(|s| !s.is_param()));
}

#[test]
fn literal_types_are_the_symbols() {
    // The int constant 2 and the float constant 2 are distinct symbols with distinct values.
    let f = load("initexpr");
    assert_eq!(sym(&f, "$const1").values, Values::Int(vec![2]));
    assert_eq!(sym(&f, "$const2").values, Values::Float(vec![2.0]));
    assert_eq!(Literal::Int(2).describe(), "an int");
}
