//! Exact instructions of real oslc 1.14 output: opcodes, resolved operands, jump targets,
//! per-op hints and source positions.

use std::sync::Arc;

use nodal_shadevm::oso::{self, ArgAccess, Instruction, Opcode, OsoFile, SourceLoc};

fn load(name: &str) -> OsoFile {
    let path = format!("{}/tests/osl/{name}.oso", env!("CARGO_MANIFEST_DIR"));
    oso::load(&path).unwrap_or_else(|e| panic!("{e}"))
}

/// An op as (opcode name, argument names, jumps) for compact comparisons.
fn shape(f: &OsoFile, ins: &Instruction) -> (String, Vec<String>, Vec<u32>) {
    (
        ins.opcode.name().to_string(),
        ins.args.iter().map(|a| f.symbol(*a).name.clone()).collect(),
        ins.jumps.clone(),
    )
}

fn op(name: &str, args: &[&str], jumps: &[u32]) -> (String, Vec<String>, Vec<u32>) {
    (
        name.to_string(),
        args.iter().map(|s| s.to_string()).collect(),
        jumps.to_vec(),
    )
}

fn src(file: &str, line: u32) -> SourceLoc {
    SourceLoc {
        file: Some(Arc::from(file)),
        line,
    }
}

#[test]
fn the_whole_main_section_of_arrays() {
    let f = load("arrays");
    let got: Vec<_> = f.code.iter().map(|i| shape(&f, i)).collect();
    let want = vec![
        op("arraycopy", &["local_w", "weights"], &[]),
        op("aassign", &["local_w", "$const2", "$const1"], &[]),
        op("for", &["$tmp2"], &[4, 6, 8, 10]),
        op("assign", &["___368_i", "$const3"], &[]),
        op("lt", &["$tmp1", "___368_i", "$const4"], &[]),
        op("neq", &["$tmp2", "$tmp1", "$const3"], &[]),
        op("aref", &["$tmp3", "local_w", "___368_i"], &[]),
        op("add", &["sum", "sum", "$tmp3"], &[]),
        op("assign", &["$tmp4", "___368_i"], &[]),
        op("add", &["___368_i", "___368_i", "$const2"], &[]),
        op("arraycopy", &["pal", "palette"], &[]),
        op("aref", &["$tmp5", "palette", "$const2"], &[]),
        op("mul", &["$tmp6", "$tmp5", "sum"], &[]),
        op("aassign", &["pal", "$const3", "$tmp6"], &[]),
        op("aref", &["pick", "pal", "$const3"], &[]),
        op("end", &[], &[]),
    ];
    assert_eq!(got, want);
    let lines: Vec<u32> = f.code.iter().map(|i| i.source.line).collect();
    assert_eq!(
        lines,
        [
            12, 13, 14, 14, 14, 14, 15, 15, 14, 14, 17, 18, 18, 18, 19, 19
        ]
    );
    assert!(
        f.code
            .iter()
            .all(|i| i.source.file.as_deref() == Some("arrays.osl"))
    );
}

#[test]
fn operands_resolve_to_symbol_indices() {
    let f = load("strings");
    let printf = &f.code[1];
    assert_eq!(printf.opcode, Opcode::Printf);
    let ids: Vec<_> = ["$const3", "$const4", "pct"]
        .iter()
        .map(|n| f.find(n).expect("symbol"))
        .collect();
    assert_eq!(printf.args, ids);
    assert_eq!(printf.access, Some(vec![ArgAccess::Read; 3]));
    assert_eq!(printf.source, src("strings.osl", 10));
    assert_eq!(printf.line, 31);
    let format = &f.code[0];
    assert_eq!(
        shape(&f, format),
        op("format", &["result", "$const1", "label", "$const2"], &[])
    );
    assert_eq!(format.access(0), ArgAccess::Write);
    assert!(format.access(1).reads() && !format.access(0).reads());
    let error = &f.code[11];
    assert_eq!(shape(&f, error), op("error", &["$const12", "pct"], &[]));
    assert_eq!((error.source.line, error.line), (15, 51));
    assert_eq!(
        shape(&f, &f.code[8]),
        op("warning", &["$const10", "label"], &[])
    );
}

#[test]
fn texture_options_and_argument_derivatives() {
    let f = load("texture");
    let tex = f
        .code
        .iter()
        .find(|i| i.opcode == Opcode::Texture)
        .expect("texture op");
    assert_eq!(
        shape(&f, tex),
        op(
            "texture",
            &[
                "c", "filename", "ss", "tt", "$const1", "$const2", "$const3", "$const4", "$const5",
                "$const6"
            ],
            &[]
        )
    );
    assert_eq!(tex.arg_derivs, [2, 3]);
    assert!(tex.takes_derivs(2) && tex.takes_derivs(3) && !tex.takes_derivs(1));
    assert_eq!(tex.line, 44);
    let hint_names: Vec<&str> = tex.hints.iter().map(|h| h.name.as_str()).collect();
    assert_eq!(hint_names, ["line", "argrw", "argderivs"]);
    let dx = f
        .code
        .iter()
        .find(|i| i.opcode == Opcode::Dx)
        .expect("Dx op");
    assert_eq!(dx.arg_derivs, [1]);
    let ga = f
        .code
        .iter()
        .find(|i| i.opcode == Opcode::Getattribute)
        .expect("getattribute");
    assert_eq!(
        shape(&f, ga),
        op("getattribute", &["$tmp3", "$const9", "frame"], &[])
    );
    assert_eq!(
        ga.access,
        Some(vec![ArgAccess::Write, ArgAccess::Read, ArgAccess::Write])
    );
    assert_eq!(f.code.last().map(|i| i.opcode), Some(Opcode::End));
}

#[test]
fn inlined_library_code_names_stdosl() {
    let f = load("geom");
    let call = &f.code[18];
    assert_eq!(shape(&f, call), op("functioncall", &["$const10"], &[20]));
    assert_eq!(call.source, src("geom.osl", 22));
    let tn = &f.code[19];
    assert_eq!(
        shape(&f, tn),
        op("transformn", &["tn", "$const11", "$const9", "nn"], &[])
    );
    assert_eq!(tn.source, src("stdosl.h", 261));
    // %filename is written only when it changes; the next op switches back.
    assert_eq!(f.code[20].source, src("geom.osl", 23));
    assert_eq!(
        shape(&f, &f.code[17]),
        op("transformv", &["tv", "$const4", "$const9", "nv"], &[])
    );
    assert_eq!(
        shape(&f, &f.code[23]),
        op("matrix", &["named", "$const4", "$const9"], &[])
    );
    assert_eq!(
        shape(&f, &f.code[5]),
        op(
            "point",
            &["q", "$const4", "$const5", "$const6", "$const6"],
            &[]
        )
    );
}

#[test]
fn closure_ops_with_weights_and_keyword_style_arguments() {
    let f = load("closures");
    let closures: Vec<_> = f
        .code
        .iter()
        .filter(|i| i.opcode == Opcode::Closure)
        .map(|i| shape(&f, i))
        .collect();
    assert_eq!(
        closures,
        [
            op("closure", &["$tmp1", "$const1", "N"], &[]),
            op(
                "closure",
                &[
                    "$tmp2",
                    "$const5",
                    "$const2",
                    "N",
                    "$const6",
                    "roughness",
                    "roughness",
                    "$const3",
                    "$const4"
                ],
                &[]
            ),
            op("closure", &["e", "$const8"], &[]),
        ]
    );
    assert_eq!(
        shape(&f, &f.code[1]),
        op("mul", &["d", "$tmp1", "albedo"], &[])
    );
    assert_eq!(
        shape(&f, &f.code[11]),
        op("add", &["Ci", "layer_out", "$tmp7"], &[])
    );
}

#[test]
fn jump_targets_are_absolute_op_indices() {
    let f = load("control");
    let jumps: Vec<(u32, &str, &[u32])> = f
        .code
        .iter()
        .enumerate()
        .filter(|(_, i)| !i.jumps.is_empty())
        .map(|(pc, i)| (pc as u32, i.opcode.name(), i.jumps.as_slice()))
        .collect();
    assert_eq!(
        jumps,
        [
            (1, "for", &[3, 5, 41, 43][..]),
            (6, "if", &[8, 8][..]),
            (8, "for", &[10, 12, 39, 41][..]),
            (13, "if", &[15, 15][..]),
            (17, "if", &[21, 21][..]),
            (21, "if", &[23, 23][..]),
            (28, "functioncall", &[38][..]),
            (30, "if", &[33, 33][..]),
            (34, "if", &[37, 37][..]),
            (44, "while", &[45, 47, 57, 57][..]),
            (51, "if", &[52, 55][..]),
            (55, "if", &[57, 57][..]),
            (57, "dowhile", &[58, 60, 65, 65][..]),
            (63, "if", &[65, 65][..]),
            (66, "if", &[68, 69][..]),
            (69, "functioncall", &[82][..]),
            (70, "for", &[72, 74, 79, 81][..]),
            (76, "if", &[79, 79][..]),
            (83, "if", &[85, 89][..]),
            (86, "if", &[88, 89][..]),
        ]
    );
    // Ops without arguments still carry their hints.
    assert_eq!(f.code[7].opcode, Opcode::Continue);
    assert_eq!(f.code[7].source.line, 26);
    assert!(f.code[7].args.is_empty() && f.code[7].access.is_none());
}

#[test]
fn init_sections_restate_their_source() {
    let f = load("initexpr");
    let got: Vec<_> = f.code.iter().map(|i| shape(&f, i)).collect();
    assert_eq!(
        got,
        [
            op("assign", &["uu", "u"], &[]),
            op("assign", &["nn", "N"], &[]),
            op("mul", &["$tmp1", "uu", "$const2"], &[]),
            op("add", &["scaled", "$tmp1", "$const4"], &[]),
            op("compref", &["$tmp2", "nn", "$const1"], &[]),
            op("add", &["$tmp3", "uu", "$tmp2"], &[]),
            op("add", &["$tmp4", "$tmp3", "scaled"], &[]),
            op("add", &["out", "$tmp4", "plain"], &[]),
            op("end", &[], &[]),
        ]
    );
    let lines: Vec<u32> = f.code.iter().map(|i| i.source.line).collect();
    assert_eq!(lines, [6, 7, 8, 8, 12, 12, 12, 12, 12]);
}

#[test]
fn opcode_table() {
    assert_eq!(Opcode::ALL.len(), 157);
    for &o in Opcode::ALL {
        assert_eq!(Opcode::from_name(o.name()), Some(o));
    }
    assert_eq!(Opcode::from_name("strtof"), Some(Opcode::Stof));
    assert_eq!(Opcode::from_name("strtoi"), Some(Opcode::Stoi));
    assert_eq!(Opcode::from_name("blahblah"), None);
    assert_eq!(oso::SUPPORTED.len(), 143);
    assert!(Opcode::Gettextureinfo.is_supported() && Opcode::Environment.is_supported());
    assert!(Opcode::Hash.is_supported() && Opcode::Split.is_supported());
    assert!(Opcode::Isconstant.is_supported());
    assert!(Opcode::Printf.is_supported() && Opcode::Error.is_supported());
    assert!(Opcode::Sincos.is_supported() && Opcode::Break.is_supported());
    assert!(Opcode::Spline.is_supported() && Opcode::Splineinverse.is_supported());
    assert!(!Opcode::Trace.is_supported());
    assert_eq!(Opcode::FunctioncallNr.to_string(), "functioncall_nr");
}
