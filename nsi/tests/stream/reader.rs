//! The reader's rules, one test per rule, with assertions on values and on diagnostics.

use super::*;
use nodal_nsi::{Arg, Flags, NsiStr, Type, Values};

const E: Level = Level::Error;
const W: Level = Level::Warning;

fn s(v: &str) -> NsiStr {
    NsiStr::from(v)
}

fn set(handle: &str, args: Vec<Arg>) -> Command {
    Command::SetAttribute {
        handle: s(handle),
        args,
    }
}

fn create(handle: &str, ty: &str) -> Command {
    Command::Create {
        handle: s(handle),
        node_type: s(ty),
        args: vec![],
    }
}

/// The only argument of the only command.
fn only_arg(out: &Out) -> &Arg {
    assert_eq!(out.cmds.len(), 1, "{:#?}", out.diags);
    let args = out.cmds[0].args();
    assert_eq!(args.len(), 1, "{:#?}", out.diags);
    &args[0]
}

fn arg_of(text: &str) -> Arg {
    let out = read(format!("SetAttribute \"h\" {text}").as_bytes());
    out.clean();
    only_arg(&out).clone()
}

#[test]
fn a_whole_scene_on_one_line() {
    let out = read(
        br#"Begin "type" "string" 1 "render" Create "m" "mesh" SetAttribute "m" "P" "point" 1 [0 1 2] "nvertices" "int" 1 3 Connect "m" "" ".root" "objects" SetAttributeAtTime "t" 0.5 "x" "double" 1 2 DeleteAttribute "m" "P" Disconnect "m" "" ".root" "objects" Rename "m" "n" Delete "n" "recursive" "int" 1 1 Evaluate "filename" "string" 1 "a.nsi" RenderControl "action" "string" 1 "start" End"#,
    );
    out.clean();
    let kws: Vec<&str> = out.cmds.iter().map(Command::keyword).collect();
    assert_eq!(
        kws,
        [
            "Begin",
            "Create",
            "SetAttribute",
            "Connect",
            "SetAttributeAtTime",
            "DeleteAttribute",
            "Disconnect",
            "Rename",
            "Delete",
            "Evaluate",
            "RenderControl",
            "End"
        ]
    );
    assert_eq!(
        out.cmds[2],
        set(
            "m",
            vec![
                Arg::triples("P", Type::Point, &[[0.0, 1.0, 2.0]]),
                Arg::integer("nvertices", &[3]),
            ]
        )
    );
    // Every command starts on line 1; the columns are those of the keywords.
    assert!(out.at.iter().all(|&(line, _)| line == 1));
    assert_eq!(out.at[0], (1, 1));
    assert_eq!(out.at[1], (1, 34));
}

#[test]
fn line_breaks_do_not_matter() {
    let out = read(b"SetAttribute\n\"m\"\n\"P\"\n\"point\"\n1\n[\n0\n1\n2\n]\n\n\tEnd");
    out.clean();
    assert_eq!(
        out.cmds,
        [
            set(
                "m",
                vec![Arg::triples("P", Type::Point, &[[0.0, 1.0, 2.0]])]
            ),
            Command::End
        ]
    );
    assert_eq!(out.at, [(1, 1), (12, 2)]);
}

#[test]
fn comments() {
    let text = b"# a comment\n## another\nCreate \"a\" \"mesh\" # after a command\n\
        SetAttribute \"a\" \"v\" \"int\" 3 [1 # inside a list\n 2 #] not the end\n 3]#no space\n\
        SetAttribute \"a\" \"s\" \"string\" 1 \"# not a comment\"\n\
        # a comment at the end of the file, without a newline";
    let out = read(text);
    out.clean();
    assert_eq!(
        out.cmds,
        [
            create("a", "mesh"),
            set("a", vec![Arg::integer("v", &[1, 2, 3])]),
            set("a", vec![Arg::string("s", &["# not a comment"])]),
        ]
    );
    assert_eq!(out.at, [(3, 1), (4, 1), (7, 1)]);
    // A comment right after a token ends it; lines inside comments are counted.
    let out = read(b"End# c\n# c\n  Foo");
    assert_eq!(out.cmds, [Command::End]);
    assert_eq!(out.codes(), [(E, 1002, 3, 3)]);
    // A file that is only a comment.
    let out = read(b"#");
    out.clean();
    assert!(out.cmds.is_empty());
}

#[test]
fn every_command() {
    let out = read(
        br#"
Begin "type" "string" 1 "apistream" "streamfilename" "string" 1 "stdout"
End
Create "h" "transform"
Create "h2" "shader" "future" "int" 1 0
Delete "h"
Delete "h" "recursive" "int" 1 1
Rename "a" "b"
SetAttribute "h"
SetAttribute "h" "a" "float" 1 1.5 "b" "string" 1 "x"
SetAttributeAtTime "h" -0.25 "m" "doublematrix" 1 [1 0 0 0 0 1 0 0 0 0 1 0 0 0 0 1]
DeleteAttribute "h" "a"
Connect "a" "outColor" "b" "Cs"
Connect "a" "" "b" "geometryattributes" "value" "int" 1 [1] "priority" "int" 1 [2]
Disconnect ".all" "" ".root" "objects"
Evaluate "type" "string" 1 "apistream" "filename" "string" 1 "x.nsi"
RenderControl "action" "string" 1 "start"
"#,
    );
    out.clean();
    let ident: [f64; 16] = [
        1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0,
    ];
    let expected = vec![
        Command::Begin {
            args: vec![
                Arg::string("type", &["apistream"]),
                Arg::string("streamfilename", &["stdout"]),
            ],
        },
        Command::End,
        create("h", "transform"),
        Command::Create {
            handle: s("h2"),
            node_type: s("shader"),
            args: vec![Arg::integer("future", &[0])],
        },
        Command::Delete {
            handle: s("h"),
            args: vec![],
        },
        Command::Delete {
            handle: s("h"),
            args: vec![Arg::integer("recursive", &[1])],
        },
        Command::Rename {
            from: s("a"),
            to: s("b"),
            args: vec![],
        },
        set("h", vec![]),
        set("h", vec![Arg::float("a", &[1.5]), Arg::string("b", &["x"])]),
        Command::SetAttributeAtTime {
            handle: s("h"),
            time: -0.25,
            args: vec![Arg::double_matrix("m", &[ident])],
        },
        Command::DeleteAttribute {
            handle: s("h"),
            name: s("a"),
        },
        Command::Connect {
            from: s("a"),
            from_attr: s("outColor"),
            to: s("b"),
            to_attr: s("Cs"),
            args: vec![],
        },
        Command::Connect {
            from: s("a"),
            from_attr: s(""),
            to: s("b"),
            to_attr: s("geometryattributes"),
            args: vec![Arg::integer("value", &[1]), Arg::integer("priority", &[2])],
        },
        Command::Disconnect {
            from: s(".all"),
            from_attr: s(""),
            to: s(".root"),
            to_attr: s("objects"),
        },
        Command::Evaluate {
            args: vec![
                Arg::string("type", &["apistream"]),
                Arg::string("filename", &["x.nsi"]),
            ],
        },
        Command::RenderControl {
            args: vec![Arg::string("action", &["start"])],
        },
    ];
    assert_eq!(out.cmds, expected);
    let lines: Vec<u32> = out.at.iter().map(|a| a.0).collect();
    assert_eq!(lines, (2..=17).collect::<Vec<u32>>());
}

#[test]
fn every_type_name() {
    let a = arg_of(r#""x" "int" 2 [-3 2147483647]"#);
    assert_eq!(a, Arg::integer("x", &[-3, i32::MAX]));
    // `integer`, the manual's spelling, reads as `int`.
    assert_eq!(arg_of(r#""x" "integer" 2 [-3 2147483647]"#), a);
    assert_eq!(
        arg_of(r#""x" "float" 2 [0.1 -2e3]"#),
        Arg::float("x", &[0.1, -2000.0])
    );
    // A double keeps its precision: 0.1 is not rounded through f32.
    let a = arg_of(r#""x" "double" 2 [0.1 1e300]"#);
    assert_eq!(a.as_f64(), Some(&[0.1, 1e300][..]));
    assert_eq!(a.ty(), Type::Double);
    assert_eq!(
        arg_of(r#""x" "int64" 3 [-9223372036854775808 9223372036854775807 0]"#),
        Arg::int64("x", &[i64::MIN, i64::MAX, 0])
    );
    assert_eq!(
        arg_of(r#""x" "string" 2 ["a" ""]"#),
        Arg::string("x", &["a", ""])
    );
    for (name, ty) in [
        ("color", Type::Color),
        ("point", Type::Point),
        ("vector", Type::Vector),
        ("normal", Type::Normal),
    ] {
        assert_eq!(
            arg_of(&format!(r#""x" "{name}" 2 [1 2 3 4 5 6]"#)),
            Arg::triples("x", ty, &[[1.0, 2.0, 3.0], [4.0, 5.0, 6.0]])
        );
    }
    let m: Vec<String> = (0..16).map(|i| i.to_string()).collect();
    let m = m.join(" ");
    let mut mf = [0f32; 16];
    let mut md = [0f64; 16];
    for i in 0..16 {
        mf[i] = i as f32;
        md[i] = i as f64;
    }
    assert_eq!(
        arg_of(&format!(r#""x" "matrix" 1 [{m}]"#)),
        Arg::matrix("x", &[mf])
    );
    assert_eq!(
        arg_of(&format!(r#""x" "doublematrix" 1 [{m}]"#)),
        Arg::double_matrix("x", &[md])
    );
}

#[test]
fn array_suffixes() {
    let a = arg_of(r#""userdata" "color[2]" 1 [1 0 1 2 3 4]"#);
    assert_eq!(
        a,
        Arg::triples("userdata", Type::Color, &[[1.0, 0.0, 1.0], [2.0, 3.0, 4.0]]).array_len(2)
    );
    assert!(a.is_array());
    assert_eq!((a.count(), a.array_length()), (1, 2));
    assert_eq!(a.flags(), Flags::IS_ARRAY);
    // `int[1]` is an array of one, not a single int.
    let a = arg_of(r#""foo" "int[1]" 1 [42]"#);
    assert!(a.is_array());
    assert_ne!(a, arg_of(r#""foo" "int" 1 42"#));
    let a = arg_of(r#""r" "integer[2]" 2 [1 2 3 4]"#);
    assert_eq!(a, Arg::integer("r", &[1, 2, 3, 4]).array_len(2));
    assert_eq!(a.count(), 2);
    let a = arg_of(r#""s" "string[3]" 1 ["a" "b" "c"]"#);
    assert_eq!(a, Arg::string("s", &["a", "b", "c"]).array_len(3));
    let a = arg_of(r#""d" "double[2]" 2 [1 2 3 4]"#);
    assert_eq!(a, Arg::double("d", &[1.0, 2.0, 3.0, 4.0]).array_len(2));
    let a = arg_of(r#""b" "point[2]" 1 [0 0 0 1 1 1]"#);
    assert_eq!(a.values().len(), 6);
    // Array length 0 is refused: an error on the type string, the parameter is dropped.
    let out = read(br#"SetAttribute "h" "x" "int[0]" 1 [] "y" "int" 1 7"#);
    assert_eq!(out.codes(), [(E, 1003, 1, 22)]);
    assert_eq!(out.cmds, [set("h", vec![Arg::integer("y", &[7])])]);
}

#[test]
fn pointer_is_rejected_in_streams() {
    let out = read(
        b"Create \"h\" \"x\"\nSetAttribute \"h\" \"cb\" \"pointer\" 1 [0] \"y\" \"int\" 1 7\nEnd",
    );
    assert_eq!(out.codes(), [(E, 1010, 2, 23)]);
    assert!(out.message(Code::POINTER_IN_STREAM).contains("\"cb\""));
    assert!(out.message(Code::POINTER_IN_STREAM).contains("pointer"));
    // The other parameter and the commands around it still apply.
    assert_eq!(
        out.cmds,
        [
            create("h", "x"),
            set("h", vec![Arg::integer("y", &[7])]),
            Command::End
        ]
    );
    // Also as an array type, with the value bare.
    let out = read(br#"SetAttribute "h" "cb" "v pointer[2]" 1 0 End"#);
    assert_eq!(out.codes(), [(E, 1010, 1, 23)]);
    assert_eq!(out.cmds, [set("h", vec![]), Command::End]);
}

#[test]
fn flag_prefixes() {
    let cases: [(&str, Flags); 9] = [
        ("point", Flags::NONE),
        ("v point", Flags::PER_VERTEX),
        ("f point", Flags::PER_FACE),
        ("l point", Flags::INTERPOLATE_LINEAR),
        // `i` (the old "indirect") is read as nothing, as 3Delight does.
        ("i point", Flags::NONE),
        ("v l point", Flags::PER_VERTEX | Flags::INTERPOLATE_LINEAR),
        ("f l point", Flags::PER_FACE | Flags::INTERPOLATE_LINEAR),
        (
            "vfl point",
            Flags::PER_VERTEX | Flags::PER_FACE | Flags::INTERPOLATE_LINEAR,
        ),
        ("i v point", Flags::PER_VERTEX),
    ];
    for (spec, flags) in cases {
        let a = arg_of(&format!(r#""P" "{spec}" 1 [1 2 3]"#));
        assert_eq!(a.flags(), flags, "{spec}");
        assert_eq!(a.ty(), Type::Point);
        assert_eq!(a.as_f32(), Some(&[1.0, 2.0, 3.0][..]));
    }
    let a = arg_of(r#""P" "v l float[2]" 1 [1 2]"#);
    assert_eq!(
        a.flags(),
        Flags::PER_VERTEX | Flags::INTERPOLATE_LINEAR | Flags::IS_ARRAY
    );
    assert_eq!(a.array_length(), 2);
    // An unknown flag letter makes the type unknown.
    let out = read(br#"SetAttribute "h" "P" "x point" 1 [1 2 3] "q" "int" 1 1"#);
    assert_eq!(out.codes(), [(E, 1003, 1, 22)]);
    assert!(out.message(Code::UNKNOWN_TYPE).contains("x point"));
    assert_eq!(out.cmds, [set("h", vec![Arg::integer("q", &[1])])]);
}

#[test]
fn bracketed_or_bare_single_values() {
    for (bare, bracketed) in [
        (r#""x" "int" 1 5"#, r#""x" "int" 1 [5]"#),
        (r#""x" "float" 1 -0.5"#, r#""x" "float" 1 [ -0.5 ]"#),
        (r#""x" "double" 1 1e-300"#, r#""x" "double" 1 [1e-300]"#),
        (r#""x" "int64" 1 -7"#, r#""x" "int64" 1 [-7]"#),
        (
            r#""x" "string" 1 "catmull-clark""#,
            r#""x" "string" 1 ["catmull-clark"]"#,
        ),
    ] {
        assert_eq!(arg_of(bare), arg_of(bracketed), "{bare}");
    }
    assert_eq!(arg_of(r#""x" "int" 1 5"#), Arg::integer("x", &[5]));
    // Bare values of a multi-component type are read up to the declared size.
    assert_eq!(
        arg_of(r#""P" "point" 1 1 2 3"#),
        Arg::triples("P", Type::Point, &[[1.0, 2.0, 3.0]])
    );
}

#[test]
fn numbers() {
    let a = arg_of(r#""x" "float" 9 [1 -1 +2 .5 5. 1e3 1E-3 -0 0]"#);
    let v = a.as_f32().unwrap();
    assert_eq!(&v[..7], &[1.0, -1.0, 2.0, 0.5, 5.0, 1000.0, 0.001]);
    assert_eq!(v[7].to_bits(), (-0.0f32).to_bits());
    assert_eq!(v[8].to_bits(), 0);
    let a = arg_of(r#""x" "int" 4 [-2147483648 2147483647 +3 0007]"#);
    assert_eq!(a.as_i32(), Some(&[i32::MIN, i32::MAX, 3, 7][..]));
    // Leading zeros do not count against the width of a 64-bit integer.
    let a = arg_of(r#""x" "int64" 1 [000000000000000000000000001]"#);
    assert_eq!(a.as_i64(), Some(&[1i64][..]));
    // The time of SetAttributeAtTime is a double.
    let out = read(br#"SetAttributeAtTime "h" 0.1 "x" "int" 1 1"#);
    out.clean();
    let Command::SetAttributeAtTime { time, .. } = out.cmds[0] else {
        panic!("{:?}", out.cmds)
    };
    assert_eq!(time, 0.1f64);
}

#[test]
fn nan_and_infinity_spellings() {
    // What the writer (ryu) prints, and what C's printf prints (3Delight).
    for (text, bits) in [
        ("NaN", f32::NAN.to_bits()),
        ("nan", f32::NAN.to_bits()),
        ("-nan", (-f32::NAN).to_bits()),
        ("-NaN", (-f32::NAN).to_bits()),
        ("inf", f32::INFINITY.to_bits()),
        ("-inf", f32::NEG_INFINITY.to_bits()),
        ("+inf", f32::INFINITY.to_bits()),
        ("Infinity", f32::INFINITY.to_bits()),
        ("-infinity", f32::NEG_INFINITY.to_bits()),
    ] {
        let a = arg_of(&format!(r#""x" "float" 1 {text}"#));
        assert_eq!(a.as_f32().unwrap()[0].to_bits(), bits, "{text}");
        let a = arg_of(&format!(r#""x" "double" 1 [{text}]"#));
        let d = a.as_f64().unwrap()[0];
        assert_eq!(
            d.is_nan(),
            text.to_ascii_lowercase().contains("nan"),
            "{text}"
        );
        assert_eq!(d.is_sign_negative(), text.starts_with('-'), "{text}");
    }
    let out = read(br#"SetAttributeAtTime "h" -inf "x" "int" 1 1"#);
    out.clean();
    assert!(
        matches!(out.cmds[0], Command::SetAttributeAtTime { time, .. } if time == f64::NEG_INFINITY)
    );
}

#[test]
fn bad_numbers() {
    // An int that does not fit, a float in an int list, a word: each drops its parameter
    // with an error on the offending token; the rest of the command applies.
    for (values, col) in [
        ("[1 2147483648 3]", 33),
        ("[1 2.5 3]", 33),
        ("[1 x 3]", 33),
        ("[1 2 3e]", 35),
    ] {
        let text = format!(r#"SetAttribute "h" "v" "int" 3 {values} "w" "int" 1 9"#);
        let out = read(text.as_bytes());
        assert_eq!(out.codes(), [(E, 1007, 1, col)], "{text}");
        assert_eq!(
            out.cmds,
            [set("h", vec![Arg::integer("w", &[9])])],
            "{text}"
        );
    }
    // One error per parameter, even with several bad values.
    let out = read(br#"SetAttribute "h" "v" "float" 3 [a b c]"#);
    assert_eq!(out.codes(), [(E, 1007, 1, 33)]);
    assert!(out.message(Code::BAD_NUMBER).contains("'a'"));
    // A bad bare value.
    let out = read(b"SetAttribute \"h\" \"v\" \"int\" 1 1.5\nEnd");
    assert_eq!(out.codes(), [(E, 1007, 1, 30)]);
    assert_eq!(out.cmds, [set("h", vec![]), Command::End]);
    // A bad time drops the command.
    let out = read(b"SetAttributeAtTime \"h\" soon \"x\" \"int\" 1 1\nEnd");
    assert_eq!(out.codes(), [(E, 1007, 1, 24)]);
    assert_eq!(out.cmds, [Command::End]);
}

#[test]
fn string_escapes() {
    let a = arg_of(r#""s" "string" 1 "q\"b\\n\nt\tz""#);
    assert_eq!(a.as_strings().unwrap()[0].as_bytes(), b"q\"b\\n\nt\tz");
    // Octal escapes of 1, 2 and 3 digits; a fourth digit is a plain character.
    let a = arg_of(r#""s" "string" 1 "\1|\12|\101|\1014|\0|\377|\7""#);
    assert_eq!(
        a.as_strings().unwrap()[0].as_bytes(),
        b"\x01|\x0a|A|A4|\x00|\xff|\x07"
    );
    // A raw newline is kept.
    let a = arg_of("\"s\" \"string\" 1 \"a\nb\"");
    assert_eq!(a.as_strings().unwrap()[0].as_bytes(), b"a\nb");
    // An unknown escape keeps the byte and warns at the string; so does a backslash
    // before a newline (there is no line continuation).
    let out = read(b"SetAttribute \"h\" \"s\" \"string\" 2 [\"a\\qb\"\n\"c\\\nd\"]");
    assert_eq!(out.codes(), [(W, 1011, 1, 34), (W, 1011, 2, 1)]);
    assert_eq!(
        out.cmds,
        [set("h", vec![Arg::string("s", &["aqb", "c\nd"])])]
    );
    // Escapes work in handles and names too.
    let out = read(br#"Create "a\"b" "t\101""#);
    out.clean();
    assert_eq!(out.cmds, [create("a\"b", "tA")]);
}

#[test]
fn strings_spanning_lines_keep_positions() {
    let out = read(b"SetAttribute \"h\" \"s\" \"string\" 1 \"one\ntwo\nthree\" Foo");
    assert_eq!(out.codes(), [(E, 1002, 3, 8)]);
}

#[test]
fn non_utf8_strings_are_kept() {
    let out = read(b"Create \"\xff\xfe\" \"m\xe9sh\"\nSetAttribute \"\xff\xfe\" \"n\x80\" \"string\" 2 [\"\xc3\x28\" \"ok\"]");
    out.clean();
    assert_eq!(
        out.cmds,
        [
            Command::Create {
                handle: NsiStr::new(b"\xff\xfe"),
                node_type: NsiStr::new(b"m\xe9sh"),
                args: vec![]
            },
            Command::SetAttribute {
                handle: NsiStr::new(b"\xff\xfe"),
                args: vec![Arg::new(
                    NsiStr::new(b"n\x80"),
                    Type::String,
                    Values::String(vec![NsiStr::new(b"\xc3\x28"), s("ok")].into())
                )]
            }
        ]
    );
}

#[test]
fn declared_count_wins_over_extra_values() {
    // The 3Delight rule: one point is kept, the other values are dropped with a warning.
    let out = read(b"SetAttribute \"h\" \"P\" \"point\" 1 [1 2 3 4 5 6] \"w\" \"int\" 1 2");
    assert_eq!(out.codes(), [(W, 1006, 1, 32)]);
    assert!(out.message(Code::EXTRA_VALUES).contains("6 values"));
    assert_eq!(
        out.cmds,
        [set(
            "h",
            vec![
                Arg::triples("P", Type::Point, &[[1.0, 2.0, 3.0]]),
                Arg::integer("w", &[2])
            ]
        )]
    );
    // The same for strings, and for a count of zero.
    let out = read(br#"SetAttribute "h" "s" "string" 1 ["a" "b"] "e" "int" 0 [4 5]"#);
    assert_eq!(out.codes(), [(W, 1006, 1, 33), (W, 1006, 1, 55)]);
    assert_eq!(
        out.cmds,
        [set(
            "h",
            vec![
                Arg::string("s", &["a"]),
                Arg::new("e", Type::Integer, Values::I32(vec![].into()))
            ]
        )]
    );
}

#[test]
fn count_zero() {
    let a = arg_of(r#""e" "float" 0 []"#);
    assert_eq!((a.count(), a.values().len()), (0, 0));
    // A bare value after a count of zero is an extra value: dropped with a warning.
    for v in ["7", "\"x\""] {
        let ty = if v == "7" { "int" } else { "string" };
        let text = format!(r#"SetAttribute "h" "e" "{ty}" 0 {v} "w" "int" 1 2"#);
        let out = read(text.as_bytes());
        assert_eq!(out.codes().len(), 1, "{text}");
        assert_eq!(out.codes()[0].1, 1006, "{text}");
        let args = out.cmds[0].args();
        assert_eq!(args.len(), 2, "{text}");
        assert_eq!((args[0].count(), args[0].values().len()), (0, 0));
        assert_eq!(args[1], Arg::integer("w", &[2]));
    }
}

#[test]
fn fewer_values_than_declared_is_an_error() {
    let out = read(
        b"Create \"h\" \"mesh\"\nSetAttribute \"h\"\n  \"P\" \"point\" 2 [1 2 3 4 5]\n  \"w\" \"int\" 1 2\nEnd",
    );
    assert_eq!(out.codes(), [(E, 1005, 3, 17)]);
    let m = out.message(Code::MISSING_VALUES);
    assert!(
        m.contains("\"P\"") && m.contains("6") && m.contains("5"),
        "{m}"
    );
    assert_eq!(
        out.cmds,
        [
            create("h", "mesh"),
            set("h", vec![Arg::integer("w", &[2])]),
            Command::End
        ]
    );
}

#[test]
fn negative_and_bad_counts() {
    let out =
        read(b"SetAttribute \"h\" \"a\" \"int\" -1 [1] \"b\" \"int\" x [1] \"c\" \"int\" 1 1");
    assert_eq!(out.codes(), [(E, 1004, 1, 28), (E, 1007, 1, 45)]);
    assert_eq!(out.cmds, [set("h", vec![Arg::integer("c", &[1])])]);
    // A count that does not fit in memory is refused without allocating.
    let out = read(br#"SetAttribute "h" "m" "doublematrix" 9223372036854775807 [1] "c" "int" 1 1"#);
    assert_eq!(out.codes(), [(E, 1004, 1, 37)]);
    assert_eq!(out.cmds, [set("h", vec![Arg::integer("c", &[1])])]);
}

#[test]
fn errors_resynchronise_at_the_next_command() {
    let out = read(
        b"Create \"a\" \"mesh\"\n\
          Create \"b\" 5 \"x\" \"int\" 1 [1 2]\n\
          SetAttribute \"a\" \"x\" \"int\" 1 1\n\
          Connect \"a\" \"\" \"b\"\n\
          [1 2] \"stray\" 3\n\
          End",
    );
    // The truncated Connect is reported at the token found instead of its last handle.
    assert_eq!(out.codes(), [(E, 1008, 2, 12), (E, 1008, 5, 1)]);
    assert!(out.diags[0].message.contains("node type"));
    assert!(out.diags[1].message.contains("destination attribute"));
    assert!(out.diags[1].message.contains("found '['"));
    assert_eq!(
        out.cmds,
        [
            create("a", "mesh"),
            set("a", vec![Arg::integer("x", &[1])]),
            Command::End
        ]
    );
    assert_eq!(out.at, [(1, 1), (3, 1), (6, 1)]);
}

#[test]
fn diagnostics_display_source_line_and_column() {
    let out = read(b"\n  Nope");
    assert_eq!(out.codes(), [(E, 1002, 2, 3)]);
    let d = &out.diags[0];
    assert_eq!(d.to_string(), "t.nsi:2:3: error: unknown command 'Nope'");
    assert_eq!(d.located_message(), "t.nsi:2:3: unknown command 'Nope'");
}

/// A stream with tokens of every kind, errors and warnings included.
fn sample_stream() -> Vec<u8> {
    br#"# sample
Begin "type" "string" 1 "render"
Create "m" "mesh" SetAttribute "m" "P" "v point" 2 [0 0 0 1.5e-3 -2 3e30]
  "s" "string[2]" 1 ["a\"b\\c\n\t\101" "\377raw"] # comment [ ] "
  "n" "int" 1 [1 2] "bad" "quaternion" 1 [0] "ptr" "pointer" 1 0
SetAttributeAtTime "t" 0.25 "transformationmatrix" "doublematrix" 1 [1 0 0 0 0 1 0 0 0 0 1 0 0.1 0.2 0.3 1]
Nope 1 2 3 Connect "m" "" ".root" "objects" "value" "int" 1 [1] "priority" "int" 1 2
Disconnect ".all" "" ".root" "objects" Delete "m" "recursive" "int" 1 1 Rename "a" "b"
DeleteAttribute "m" "P" Evaluate "filename" "string" 1 "x.nsi" RenderControl "action" "string" 1 "start"
SetAttribute "m" "w" "float" 3 [nan -inf 1e-45] "q" "int64" 1 -9223372036854775808 End
"#
    .to_vec()
}

#[test]
fn trickled_reads_match_whole_reads() {
    let text = sample_stream();
    let whole = read(&text);
    assert_eq!(whole.cmds.len(), 13);
    assert_eq!(whole.codes().len(), 4);
    for seed in 0..50 {
        assert_same(&whole, &read_trickle(&text, seed));
    }
}

#[test]
fn tokens_straddling_the_lexer_buffer() {
    // The lexer reads 256 KiB at a time: shift a stream across that boundary byte by byte
    // so that each of its tokens straddles it once.
    const CHUNK: usize = 1 << 18;
    let tail = sample_stream();
    let reference = read(&tail);
    for shift in 0..tail.len() + 2 {
        // A comment pads the stream; its newline is the last byte before `tail`.
        let pad = CHUNK.saturating_sub(shift).max(2);
        let mut text = vec![b'#'; pad - 1];
        text.push(b'\n');
        text.extend_from_slice(&tail);
        let out = read(&text);
        assert_eq!(out.cmds.len(), reference.cmds.len(), "shift {shift}");
        assert!(bit_eq_all(&out.cmds, &reference.cmds), "shift {shift}");
        // Positions move down one line and nothing else changes.
        let moved: Vec<(Level, i32, u32, u32)> = reference
            .codes()
            .into_iter()
            .map(|(l, c, line, col)| (l, c, line + 1, col))
            .collect();
        assert_eq!(out.codes(), moved, "shift {shift}");
        assert_eq!(out.max_buffer, CHUNK, "shift {shift}");
    }
}

#[test]
fn streams_bigger_than_the_buffer_trickled() {
    // 300 KiB of commands, a string longer than the buffer in the middle.
    let mut text = Vec::new();
    for i in 0..2000 {
        text.extend_from_slice(
            format!(
                "SetAttribute \"n{i}\" \"P\" \"point\" 1 [{i} -{i}.5 1e{}]\n",
                i % 30
            )
            .as_bytes(),
        );
    }
    let big: Vec<u8> = (0..300_000u32)
        .map(|i| b"ab\\\"c\n"[(i % 6) as usize])
        .collect();
    text.extend_from_slice(b"SetAttribute \"big\" \"s\" \"string\" 1 \"");
    text.extend_from_slice(&big);
    text.extend_from_slice(b"\" Foo\n");
    for i in 0..2000 {
        text.extend_from_slice(format!("Create \"c{i}\" \"mesh\"\n").as_bytes());
    }
    assert!(text.len() > 1 << 18);
    let whole = read(&text);
    assert_eq!(whole.cmds.len(), 4001);
    let s = whole.cmds[2000].args()[0].as_strings().unwrap()[0].clone();
    assert_eq!(s.len(), 250_000);
    assert!(s.as_bytes().starts_with(b"ab\"c\nab\"c\n"));
    // The error after the long string is on the right line.
    assert_eq!(whole.codes(), [(E, 1002, 2001 + 50_000, 3)]);
    // The buffer grew to hold the one long token, and only for it.
    assert_eq!(whole.max_buffer, 1 << 19);
    for seed in 0..3 {
        assert_same(&whole, &read_trickle(&text, seed));
    }
}

/// A lazily generated stream of `blocks` repetitions of `block`, counting what was read.
struct Generated {
    block: Vec<u8>,
    blocks: u64,
    at: usize,
    produced: std::rc::Rc<std::cell::Cell<u64>>,
}

impl Read for Generated {
    fn read(&mut self, buf: &mut [u8]) -> io::Result<usize> {
        let mut n = 0;
        while n < buf.len() && self.blocks > 0 {
            let k = (buf.len() - n).min(self.block.len() - self.at);
            buf[n..n + k].copy_from_slice(&self.block[self.at..self.at + k]);
            n += k;
            self.at += k;
            if self.at == self.block.len() {
                self.at = 0;
                self.blocks -= 1;
            }
        }
        self.produced.set(self.produced.get() + n as u64);
        Ok(n)
    }
}

#[test]
fn a_huge_stream_is_read_in_bounded_memory() {
    // 256 MiB of commands, generated as they are read, never held anywhere whole. The
    // lexer buffer must stay at its initial 256 KiB, and commands must come out while
    // the source is still far from exhausted.
    let mut block = Vec::new();
    block.extend_from_slice(b"SetAttribute \"mesh\" \"P\" \"point\" 200 [");
    for i in 0..600 {
        block.extend_from_slice([&b" 0.5"[..], b" -1", b" 2e-3"][i % 3]);
    }
    block.extend_from_slice(b"]\n  \"s\" \"string\" 1 \"");
    block.extend(std::iter::repeat_n(b'x', 3000));
    block.extend_from_slice(b"\" # ");
    block.extend(std::iter::repeat_n(b'-', 2000));
    block.push(b'\n');
    assert!(block.len() < 8192);
    block.resize(8192, b' ');
    let blocks = (256 << 20) / block.len() as u64;
    let produced = std::rc::Rc::new(std::cell::Cell::new(0));
    let src = Generated {
        block,
        blocks,
        at: 0,
        produced: produced.clone(),
    };
    let report = Collect::default();
    let mut read_before_first = 0;
    let (n, peak) = peak_memory(|| {
        let mut reader = Reader::new(src, SOURCE, &report);
        let mut n = 0u64;
        while let Some((c, _)) = reader.next_command() {
            if n == 0 {
                read_before_first = produced.get();
                assert_eq!(c.args().len(), 2);
                assert_eq!(c.args()[0].as_f32().unwrap()[..3], [0.5, -1.0, 2e-3]);
                assert_eq!(c.args()[1].as_strings().unwrap()[0].len(), 3000);
            }
            n += 1;
            assert_eq!(reader.buffer_capacity(), 1 << 18);
        }
        n
    });
    assert!(report.take().is_empty());
    // Everything the reader held at once: its buffers and one command.
    assert!(peak < 1 << 20, "{peak} bytes");
    assert_eq!(n, blocks);
    assert_eq!(produced.get(), blocks * 8192);
    assert!(read_before_first <= 1 << 19, "{read_before_first}");
}

fn gzip(data: &[u8]) -> Vec<u8> {
    use flate2::{Compression, write::GzEncoder};
    use std::io::Write;
    let mut e = GzEncoder::new(Vec::new(), Compression::default());
    e.write_all(data).unwrap();
    e.finish().unwrap()
}

#[test]
fn gzip_is_detected_by_its_magic_bytes() {
    let text = sample_stream();
    let plain = read(&text);
    // The source name is irrelevant: only the first bytes decide.
    let gz = gzip(&text);
    assert_same(&plain, &read(&gz));
    // Even when the source hands out one byte at a time.
    for seed in 0..10 {
        assert_same(&plain, &read_trickle(&gz, seed));
    }
}

#[test]
fn file_names_do_not_decide_the_encoding() {
    let text = b"Create \"a\" \"mesh\"\n";
    for (bytes, name) in [(gzip(text), "scene.nsi"), (text.to_vec(), "scene.nsi.gz")] {
        let report = Collect::default();
        let mut sink: Vec<Command> = Vec::new();
        let summary = nodal_nsi::ascii::read_stream(&bytes[..], name, &mut sink, &report);
        assert!(report.take().is_empty(), "{name}");
        assert_eq!(summary.commands, 1);
        assert_eq!(sink, [create("a", "mesh")]);
    }
}

#[test]
fn concatenated_gzip_members() {
    let a = b"Create \"a\" \"mesh\"\nSetAttribute \"a\" \"s\" \"string\" 1 \"spl";
    let b = b"it\"\nEnd\n";
    let mut gz = gzip(a);
    gz.extend_from_slice(&gzip(b));
    gz.extend_from_slice(&gzip(b""));
    let out = read(&gz);
    out.clean();
    assert_eq!(
        out.cmds,
        [
            create("a", "mesh"),
            set("a", vec![Arg::string("s", &["split"])]),
            Command::End
        ]
    );
    assert_same(&out, &read_trickle(&gz, 7));
}

#[test]
fn truncated_gzip_reports_an_io_error_and_keeps_what_came_before() {
    let mut text = Vec::new();
    for i in 0..5000 {
        text.extend_from_slice(format!("Create \"n{i}\" \"transform\"\n").as_bytes());
    }
    let gz = gzip(&text);
    let cut = &gz[..gz.len() / 2];
    let out = read(cut);
    for seed in 0..3 {
        assert_same(&out, &read_trickle(cut, seed));
    }
    let codes = out.codes();
    assert_eq!(
        codes.last().map(|c| (c.0, c.1)),
        Some((E, 4001)),
        "{codes:?}"
    );
    assert!(out.cmds.len() > 1000, "{}", out.cmds.len());
    for (i, c) in out.cmds.iter().enumerate() {
        if i + 1 < out.cmds.len() {
            assert_eq!(*c, create(&format!("n{i}"), "transform"));
        }
    }
}

#[test]
fn binary_streams_are_unsupported() {
    let mut bin = vec![0xcc, 0x00, 0x96];
    bin.extend_from_slice(b"Create\xa6\x00");
    let out = read(&bin);
    assert!(out.cmds.is_empty());
    assert_eq!(out.codes(), [(E, 1012, 1, 1)]);
    assert!(out.message(Code::UNSUPPORTED_FORMAT).contains("binary"));
    // Gzip-compressed binary too.
    let out = read(&gzip(&bin));
    assert!(out.cmds.is_empty());
    assert_eq!(out.codes(), [(E, 1012, 1, 1)]);
    // 0xcc anywhere else is just a bad byte of an ASCII stream.
    let out = read(b"End \xcc\x00 End");
    assert_eq!(out.cmds, [Command::End, Command::End]);
    assert_eq!(out.codes(), [(E, 1002, 1, 5)]);
}

#[test]
fn an_empty_stream_has_no_commands() {
    for text in [&b""[..], b"   \n\t\r\n", b"\x1f"] {
        let out = read(text);
        assert!(out.cmds.is_empty());
        if text.len() == 1 {
            assert_eq!(out.codes(), [(E, 1002, 1, 1)]);
        } else {
            out.clean();
        }
    }
}

/// A source that fails after `ok` bytes.
struct Failing<'a> {
    data: &'a [u8],
}

impl Read for Failing<'_> {
    fn read(&mut self, buf: &mut [u8]) -> io::Result<usize> {
        if self.data.is_empty() {
            return Err(io::Error::other("disk on fire"));
        }
        let n = buf.len().min(self.data.len());
        buf[..n].copy_from_slice(&self.data[..n]);
        self.data = &self.data[n..];
        Ok(n)
    }
}

#[test]
fn read_errors_are_reported_with_their_position() {
    let out = read_from(Failing {
        data: b"Create \"a\" \"mesh\"\nEnd\n",
    });
    assert_eq!(out.cmds, [create("a", "mesh"), Command::End]);
    assert_eq!(out.codes(), [(E, 4001, 3, 1)]);
    assert!(out.message(Code::IO).contains("disk on fire"));
}

/// A UTF-8 byte order mark before the first command (as Windows editors save files) is
/// not part of the stream, plain, gzipped or read a few bytes at a time; a lone one is
/// an empty stream.
#[test]
fn a_byte_order_mark_is_skipped() {
    let text = b"\xef\xbb\xbfCreate \"a\" \"mesh\"\n";
    let want = [create("a", "mesh")];
    for seed in 0..8 {
        let out = read_trickle(text, seed);
        out.clean();
        assert!(bit_eq_all(&out.cmds, &want), "{:?}", out.cmds);
        assert_eq!(out.at, [(1, 1)]);
    }
    let mut gz = flate2::write::GzEncoder::new(Vec::new(), flate2::Compression::fast());
    std::io::Write::write_all(&mut gz, text).expect("gzip");
    let out = read(&gz.finish().expect("gzip"));
    out.clean();
    assert!(bit_eq_all(&out.cmds, &want), "{:?}", out.cmds);
    let out = read(b"\xef\xbb\xbf");
    out.clean();
    assert!(out.cmds.is_empty());
}

#[test]
fn decimals_beyond_the_range_warn() {
    // A float's 1e40 and a double's 1e400 read as infinity, said once per parameter at the
    // parameter's values; the values and the rest of the command are kept.
    for (text, col) in [
        (r#""x" "float" 3 [1 1e40 -2e39] "y" "int" 1 4"#, 32),
        (r#""x" "float" 1 1e40 "y" "int" 1 4"#, 32),
        (r#""x" "double" 2 [1e400 2] "y" "int" 1 4"#, 33),
    ] {
        let out = read(format!("SetAttribute \"h\" {text}").as_bytes());
        assert_eq!(out.codes(), [(W, 1007, 1, col)], "{text}");
        let msg = out.message(Code::BAD_NUMBER);
        assert!(msg.contains("\"x\"") && msg.contains("infinity"), "{msg}");
        let Command::SetAttribute { args, .. } = &out.cmds[0] else {
            panic!("{:?}", out.cmds);
        };
        assert_eq!(args.len(), 2, "{text}");
        let inf = match args[0].as_f32() {
            Some(v) => v.iter().filter(|x| x.is_infinite()).count(),
            None => args[0]
                .as_f64()
                .unwrap()
                .iter()
                .filter(|x| x.is_infinite())
                .count(),
        };
        assert_eq!(inf, if text.contains("-2e39") { 2 } else { 1 }, "{text}");
    }
    // Two overflowing values in one list: one warning that counts them.
    let out = read(br#"SetAttribute "h" "x" "float" 2 [1e40 -2e39]"#);
    assert!(out.message(Code::BAD_NUMBER).contains("2 value(s)"));
    // In range, and infinities written as such: nothing to say.
    for text in [
        r#""x" "float" 2 [3.4e38 1e-50]"#,
        r#""x" "float" 2 [inf -Infinity]"#,
        r#""x" "double" 1 1e300"#,
    ] {
        arg_of(text);
    }
}
