//! Malformed files: each gets one error naming the file, the line and, where it helps, the
//! column, and the class of the problem.

use nodal_shadevm::oso::{self, ErrorKind, OsoError};

/// Line 1 version, 2 shader, 3–5 symbols, 6 `code ___main___`, 7 on: `code`.
fn with_code(code: &str) -> String {
    format!(
        "OpenShadingLanguage 1.00\nshader t\nparam\tfloat\tf\t1\nlocal\tint\ti\n\
         const\tstring\t$s\t\"x\"\ncode ___main___\n{code}"
    )
}

/// Line 1 version, 2 shader, 3 the declaration, 4 `code`, 5 `end`.
fn with_symbol(decl: &str) -> String {
    format!("OpenShadingLanguage 1.00\nshader t\n{decl}\ncode ___main___\n\tend\n")
}

fn err(src: &str) -> OsoError {
    match oso::parse(src.as_bytes(), "bad.oso") {
        Ok(f) => panic!("loaded: {f:?}"),
        Err(e) => e,
    }
}

#[track_caller]
fn expect(src: &str, kind: ErrorKind, at: &str, fragment: &str) {
    let e = err(src);
    let text = e.to_string();
    assert_eq!(e.kind, kind, "{text}");
    assert!(
        text.starts_with(&format!("bad.oso:{at}: ")),
        "want bad.oso:{at}: …, got {text}"
    );
    assert!(text.contains(fragment), "want …{fragment}…, got {text}");
}

#[test]
fn not_an_oso_file() {
    expect(
        "",
        ErrorKind::Syntax,
        "1:1",
        "expected `OpenShadingLanguage <version>`",
    );
    expect(
        "\x7fELF\x02\x01",
        ErrorKind::Syntax,
        "1:1",
        "found byte 0x7f",
    );
    expect(
        "shader t\n",
        ErrorKind::Syntax,
        "1:1",
        "found identifier `shader`",
    );
    expect(
        "OpenShadingLanguage x\n",
        ErrorKind::Syntax,
        "1:21",
        "the file format version",
    );
    expect(
        "OpenShadingLanguage 1.00 2\n",
        ErrorKind::Syntax,
        "1:26",
        "the end of the version line",
    );
}

#[test]
fn bad_shader_line() {
    expect(
        "OpenShadingLanguage 1.00\nmaterial m\n",
        ErrorKind::Syntax,
        "2:1",
        "unknown shader type `material`",
    );
    expect(
        "OpenShadingLanguage 1.00\nshader\n",
        ErrorKind::Syntax,
        "2:7",
        "expected the shader name",
    );
    expect(
        "OpenShadingLanguage 1.00\nshader a b\n",
        ErrorKind::Syntax,
        "2:10",
        "found identifier `b`",
    );
}

#[test]
fn missing_or_misplaced_code() {
    expect(
        "OpenShadingLanguage 1.00\nshader t\n",
        ErrorKind::Section,
        "3:1",
        "no `code` section",
    );
    expect(
        "OpenShadingLanguage 1.00\nshader t\nfloat x\n",
        ErrorKind::Syntax,
        "3:1",
        "expected a symbol declaration or `code`",
    );
    let e = err("OpenShadingLanguage 1.00\nshader t\nparam\tfloat\tf\t1\ncode f\n\tassign f f\n");
    assert_eq!(e.kind, ErrorKind::Section);
    assert_eq!(e.to_string(), "bad.oso: no `code ___main___` section");
    expect(
        &with_code("\tend\nlocal\tfloat\tlate\n"),
        ErrorKind::Syntax,
        "8:1",
        "`local` declaration after the code",
    );
    expect(
        &with_code("\tend\ncode ___main___\n"),
        ErrorKind::Section,
        "8:6",
        "a second `code ___main___`",
    );
    expect(
        &with_code("\tend\ncode nothing\n"),
        ErrorKind::Section,
        "8:6",
        "`nothing` names no parameter",
    );
    expect(
        &with_code("\tend\ncode i\n"),
        ErrorKind::Section,
        "8:6",
        "names a local, not a parameter",
    );
    expect(
        &with_code("\tend\ncode f\n\tassign f f\ncode f\n"),
        ErrorKind::Section,
        "10:6",
        "a second code section for `f`",
    );
    expect(
        &with_code("\tend\ncode\n"),
        ErrorKind::Syntax,
        "8:5",
        "expected the code section name",
    );
}

#[test]
fn unknown_opcodes_and_arguments() {
    expect(
        &with_code("\tassign f f\n\tfrobnicate f\n"),
        ErrorKind::UnknownOpcode,
        "8:2",
        "shader \"t\": instruction \"frobnicate\" is not known",
    );
    expect(
        &with_code("\tassign f g\n"),
        ErrorKind::UnknownSymbol,
        "7:11",
        "unknown argument `g` of `assign`",
    );
    expect(
        &with_code("\t\"assign\" f\n"),
        ErrorKind::Syntax,
        "7:2",
        "expected an opcode, found string",
    );
    expect(
        &with_code("\t3 assign f f\n"),
        ErrorKind::Syntax,
        "7:4",
        "`:` after an instruction label",
    );
}

#[test]
fn malformed_instructions() {
    expect(
        &with_code("\tif i 1 f\n"),
        ErrorKind::Syntax,
        "7:9",
        "arguments come before jump targets",
    );
    expect(
        &with_code("\tif i 1.5 2\n"),
        ErrorKind::Syntax,
        "7:7",
        "found float 1.5",
    );
    expect(
        &with_code("\tif i -1 2\n"),
        ErrorKind::ControlFlow,
        "7:7",
        "jump target -1 of `if` is not an op index",
    );
    expect(
        &with_code("\tassign f f ]\n"),
        ErrorKind::Syntax,
        "7:13",
        "found `]`",
    );
}

#[test]
fn malformed_op_hints() {
    expect(
        &with_code("\tassign f f %argrw{\"wrr\"}\n"),
        ErrorKind::Hint,
        "7:13",
        "%argrw{\"wrr\"} describes 3 arguments, but `assign` has 2",
    );
    expect(
        &with_code("\tassign f f %argrw{\"wx\"}\n"),
        ErrorKind::Hint,
        "7:13",
        "may only hold r, w, W and -",
    );
    expect(
        &with_code("\tassign f f %argrw{wr}\n"),
        ErrorKind::Hint,
        "7:13",
        "expected one string",
    );
    expect(
        &with_code("\tassign f f %argderivs{2}\n"),
        ErrorKind::Hint,
        "7:13",
        "names argument 2, but `assign` has 2",
    );
    expect(
        &with_code("\tassign f f %line{x}\n"),
        ErrorKind::Hint,
        "7:13",
        "expected one integer",
    );
    expect(
        &with_code("\tassign f f %line{-3}\n"),
        ErrorKind::Hint,
        "7:13",
        "is not a line number",
    );
    expect(
        &with_code("\tassign f f %filename{3}\n"),
        ErrorKind::Hint,
        "7:13",
        "expected one string",
    );
    expect(
        &with_code("\tassign f f %line{1 }\n"),
        ErrorKind::Syntax,
        "7:20",
        "malformed hint %line",
    );
    expect(
        &with_code("\tassign f f %s{\"a}\n"),
        ErrorKind::Syntax,
        "7:16",
        "unterminated string",
    );
}

#[test]
fn bad_types() {
    expect(
        &with_symbol("param\tclosure float\tc"),
        ErrorKind::Type,
        "3:15",
        "`closure float` is not a type",
    );
    expect(
        &with_symbol("param\tclosure\tc"),
        ErrorKind::Syntax,
        "3:15",
        "expected `color` after `closure`",
    );
    expect(
        &with_symbol("param\tstruct\t1"),
        ErrorKind::Syntax,
        "3:14",
        "expected the struct name",
    );
    expect(
        &with_symbol("param\tshape\ts"),
        ErrorKind::Syntax,
        "3:7",
        "expected a type after `param`",
    );
    expect(
        &with_symbol("param\tfloat[0]\ta"),
        ErrorKind::Type,
        "3:13",
        "bad array length 0",
    );
    expect(
        &with_symbol("param\tfloat[-2]\ta"),
        ErrorKind::Type,
        "3:13",
        "bad array length -2",
    );
    expect(
        &with_symbol("param\tfloat[99999999]\ta"),
        ErrorKind::Limit,
        "3:13",
        "over the limit",
    );
    expect(
        &with_symbol("param\tfloat[2\ta"),
        ErrorKind::Syntax,
        "3:15",
        "expected `]`",
    );
    expect(
        &with_symbol("param\tfloat[x]\ta"),
        ErrorKind::Syntax,
        "3:13",
        "an array length or `]`",
    );
    expect(
        &with_symbol("param\tfloat\tcolor"),
        ErrorKind::Syntax,
        "3:13",
        "expected the symbol name, found `color`",
    );
    expect(
        &with_symbol("param\tfloat\tf\t0\nparam\tint\tf\t0"),
        ErrorKind::DuplicateSymbol,
        "4:11",
        "symbol `f` is declared twice (first on line 3)",
    );
}

#[test]
fn values_that_do_not_fit() {
    expect(
        &with_symbol("param\tfloat\tf\t\"x\""),
        ErrorKind::Value,
        "3",
        "param `f`: value 1 is a string, which a float cannot hold",
    );
    expect(
        &with_symbol("param\tint\tn\t1.5"),
        ErrorKind::Value,
        "3",
        "value 1 is a float, which a int cannot hold",
    );
    expect(
        &with_symbol("param\tstring\ts\t3"),
        ErrorKind::Value,
        "3",
        "value 1 is an int",
    );
    expect(
        &with_symbol("param\tint\tn\t4294967296"),
        ErrorKind::Value,
        "3",
        "out of the int range",
    );
    expect(
        &with_symbol("param\tcolor\tc\t1 2 3 4"),
        ErrorKind::Value,
        "3",
        "4 values for a color, which holds 3",
    );
    expect(
        &with_symbol("param\tfloat[2]\ta\t1 2 3"),
        ErrorKind::Value,
        "3",
        "3 values for a float[2], which holds 2",
    );
    expect(
        &with_symbol("param\tcolor[]\ta\t1 2 3 4"),
        ErrorKind::Value,
        "3",
        "not a whole number of 3-value elements",
    );
    expect(
        &with_symbol("local\tfloat\tl\t1"),
        ErrorKind::Value,
        "3",
        "local `l`: only parameters and constants have values",
    );
    expect(
        &with_symbol("param\tclosure color\tc\t0"),
        ErrorKind::Value,
        "3",
        "a closure color has no values",
    );
    expect(
        &with_symbol("param\tstruct s\tst\t0"),
        ErrorKind::Value,
        "3",
        "a struct s has no values",
    );
    expect(
        &with_symbol("param\tfloat\tf\tinfinite"),
        ErrorKind::Syntax,
        "3:15",
        "expected a value or a hint",
    );
    expect(
        &with_symbol("param\tfloat\tf\t- 1"),
        ErrorKind::Syntax,
        "3:17",
        "expected a value or a hint, found integer 1",
    );
}

#[test]
fn malformed_symbol_hints() {
    expect(
        &with_symbol("param\tfloat\tf\t0\t%read{1}"),
        ErrorKind::Hint,
        "3:17",
        "%read{1}: expected two integers",
    );
    expect(
        &with_symbol("param\tfloat\tf\t0\t%write{0,-2,3}"),
        ErrorKind::Hint,
        "3:17",
        "expected two integers",
    );
    expect(
        &with_symbol("param\tfloat\tf\t0\t%derivs{1}"),
        ErrorKind::Hint,
        "3:17",
        "%derivs takes no arguments",
    );
    expect(
        &with_symbol("param\tfloat\tf\t0\t%meta{shape,x,1}"),
        ErrorKind::Hint,
        "3:17",
        "unknown metadata type",
    );
    expect(
        &with_symbol("param\tfloat\tf\t0\t%meta{string,x,1}"),
        ErrorKind::Hint,
        "3:17",
        "value 1 is an int",
    );
    expect(
        &with_symbol("param\tfloat\tf\t0\t%meta{int,x}"),
        ErrorKind::Hint,
        "3:17",
        "metadata without a value",
    );
    expect(
        &with_symbol("param\tfloat\tf\t0\t%meta{int}"),
        ErrorKind::Hint,
        "3:17",
        "expected %meta{type,name,value...}",
    );
    expect(
        &with_symbol("param\tfloat\tf\t0\t%structfields{x,y}"),
        ErrorKind::Hint,
        "3:17",
        "struct hints on `f`, which is a float",
    );
    expect(
        &with_symbol("param\tstruct v2\tv\t%struct{\"v3\"}"),
        ErrorKind::Hint,
        "3:19",
        "disagrees with the type `struct v2`",
    );
    expect(
        &with_symbol("param\tstruct v2\tv\t%structfields{x,y} %structnfields{3}"),
        ErrorKind::Hint,
        "3:38",
        "%structnfields{3} disagrees with %structfields",
    );
    expect(
        &with_symbol("param\tfloat\tv.x\t0\t%mystruct{a,b}"),
        ErrorKind::Hint,
        "3:19",
        "expected one name",
    );
    expect(
        &with_symbol("param\tfloat\tv.x\t0\t%mystructfield{-1}"),
        ErrorKind::Hint,
        "3:19",
        "is not a field index",
    );
    expect(
        &with_symbol("param\tfloat\tf\t0\t%read{0,5}"),
        ErrorKind::Hint,
        "3:17",
        "%read{0,5} of `f` is past the last op (1 ops)",
    );
}

#[test]
fn strings_must_end_on_their_line() {
    expect(
        &with_symbol("param\tstring\ts\t\"abc"),
        ErrorKind::Syntax,
        "3:16",
        "unterminated string",
    );
    expect(
        &with_symbol("param\tstring\ts\t\"abc\\\n\""),
        ErrorKind::Syntax,
        "3:16",
        "unterminated string",
    );
}

#[test]
fn unsupported_opcodes_are_named_once_with_shader_and_source_line() {
    let path = format!("{}/tests/osl/unsupported.oso", env!("CARGO_MANIFEST_DIR"));
    let f = oso::load(&path).unwrap_or_else(|e| panic!("{e}"));
    let found: Vec<(String, usize, String, u32)> = f
        .unsupported_opcodes()
        .into_iter()
        .map(|u| {
            (
                u.opcode.to_string(),
                u.uses,
                u.source.to_string(),
                u.first_pc,
            )
        })
        .collect();
    let want = [
        ("dict_find", 1, "unsupported.osl:5", 1),
        ("wavelength_color", 1, "unsupported.osl:6", 3),
        ("regex_match", 2, "unsupported.osl:7", 4),
        ("trace", 1, "unsupported.osl:9", 11),
    ]
    .map(|(o, n, s, pc)| (o.to_string(), n, s.to_string(), pc));
    assert_eq!(found, want);
    let e = f.check_supported().expect_err("unsupported ops");
    assert_eq!(e.kind, ErrorKind::Unsupported);
    assert_eq!(
        e.to_string(),
        format!(
            "{path}:31: shader \"unsupported\" uses 4 opcodes the VM does not support: \
             dict_find (at unsupported.osl:5), wavelength_color (at unsupported.osl:6), \
             regex_match (at unsupported.osl:7, 2 uses), trace (at unsupported.osl:9)"
        )
    );
}

#[test]
fn io_errors_name_the_file() {
    let e = oso::load("/nonexistent/dir/x.oso").expect_err("missing");
    assert_eq!(e.kind, ErrorKind::Io);
    assert!(
        e.to_string()
            .starts_with("/nonexistent/dir/x.oso: cannot read: "),
        "{e}"
    );
}
