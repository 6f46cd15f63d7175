//! The bad-input corpus: each file in `tests/corpus/bad/` holds one kind of mistake. Each
//! must get its diagnostics (level, code, line, column), must not cost memory, and the
//! valid commands around the mistake must still come out.

use super::*;
use std::path::PathBuf;

const E: Level = Level::Error;
const W: Level = Level::Warning;

struct Case {
    file: &'static str,
    diags: &'static [(Level, i32, u32, u32)],
    /// The commands that must come out, as a clean stream.
    cmds: &'static str,
    /// A word each diagnostic's message must contain, in order.
    words: &'static [&'static str],
}

const CASES: &[Case] = &[
    Case {
        file: "unterminated_string.nsi",
        diags: &[(E, 1001, 2, 36)],
        cmds: r#"Create "a" "mesh" End RenderControl"#,
        words: &["unterminated"],
    },
    Case {
        file: "unknown_command.nsi",
        diags: &[(E, 1002, 2, 1)],
        cmds: r#"Create "a" "mesh" SetAttribute "a" "x" "int" 1 2"#,
        words: &["'Frobnicate'"],
    },
    Case {
        file: "wrong_count.nsi",
        diags: &[(W, 1006, 2, 32), (E, 1005, 3, 38)],
        cmds: r#"Create "m" "mesh" SetAttribute "m" "P" "point" 1 [0 0 0]
            SetAttribute "m" "nholes" "int" 1 0 Connect "m" "" ".root" "objects""#,
        words: &["extra values are ignored", "needs 4 values, but 2"],
    },
    Case {
        file: "unknown_type.nsi",
        diags: &[(E, 1003, 2, 22), (E, 1003, 3, 22)],
        cmds: r#"Create "a" "shader" SetAttribute "a" "k" "float" 1 0.5 SetAttribute "a" End"#,
        words: &["\"quaternion\"", "bad array length"],
    },
    Case {
        file: "huge_count.nsi",
        diags: &[(E, 1005, 2, 41), (E, 1005, 2, 70)],
        cmds: r#"Create "m" "mesh" SetAttribute "m" Connect "m" "" ".root" "objects""#,
        words: &[
            "needs 6000000000 values, but 3",
            "needs 2000000000 values, but 3",
        ],
    },
    Case {
        file: "truncated_array.nsi",
        diags: &[(E, 1009, 3, 4)],
        cmds: r#"Create "m" "mesh""#,
        words: &["missing ']' before the end of the input"],
    },
    Case {
        file: "truncated_string.nsi",
        diags: &[(E, 1001, 2, 33)],
        cmds: r#"Create "m" "mesh""#,
        words: &["unterminated"],
    },
    Case {
        file: "truncated_command.nsi",
        diags: &[(E, 1008, 2, 23)],
        cmds: r#"Create "m" "mesh""#,
        words: &["destination attribute"],
    },
    Case {
        file: "cut_line.nsi",
        diags: &[(E, 1009, 3, 1)],
        cmds: r#"Create "m" "mesh" Connect "m" "" ".root" "objects""#,
        words: &["missing ']' before 'Connect'"],
    },
    Case {
        file: "binary_garbage.nsi",
        diags: &[(E, 1002, 2, 1)],
        cmds: r#"Create "a" "mesh" End"#,
        words: &["unknown command"],
    },
    Case {
        file: "binary_stream.nsi",
        diags: &[(E, 1012, 1, 1)],
        cmds: "",
        words: &["binary NSI stream"],
    },
    Case {
        file: "nested_brackets.nsi",
        diags: &[(E, 1008, 2, 31), (E, 1008, 4, 34)],
        cmds: r#"Create "a" "mesh" SetAttribute "a" "w" "int" 1 [3]"#,
        words: &["do not nest", "do not nest"],
    },
    Case {
        file: "number_for_string.nsi",
        diags: &[
            (E, 1008, 1, 8),
            (E, 1008, 3, 38),
            (E, 1008, 4, 33),
            (E, 1008, 5, 21),
        ],
        cmds: r#"Create "a" "mesh" SetAttribute "a" "k" "int" 1 1 SetAttribute "a" End"#,
        words: &[
            "expected the handle (a quoted string), found '5'",
            "expected a quoted string, found '5'",
            "expected a quoted string, found '5'",
            "expected the attribute name (a quoted string), found '7'",
        ],
    },
    Case {
        file: "negative_count.nsi",
        diags: &[(E, 1004, 2, 28)],
        cmds: r#"Create "a" "mesh" SetAttribute "a" "y" "int" 1 [1]"#,
        words: &["negative count -3"],
    },
    Case {
        file: "bad_int.nsi",
        diags: &[(E, 1007, 2, 33), (E, 1007, 2, 55), (E, 1007, 3, 33)],
        cmds: r#"Create "a" "mesh" SetAttribute "a" "k" "int" 1 [7] SetAttribute "a" End"#,
        words: &["found '2.5'", "found '99999999999'", "found '0x10'"],
    },
];

fn dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/corpus/bad")
}

#[test]
fn every_corpus_file_has_a_case() {
    let mut files: Vec<String> = std::fs::read_dir(dir())
        .unwrap()
        .map(|e| e.unwrap().file_name().into_string().unwrap())
        .collect();
    files.sort();
    let mut cases: Vec<String> = CASES.iter().map(|c| c.file.to_string()).collect();
    cases.sort();
    assert_eq!(files, cases);
}

#[test]
fn bad_inputs_are_reported_and_the_rest_applies() {
    for case in CASES {
        let bytes = std::fs::read(dir().join(case.file)).unwrap();
        let (out, peak) = peak_memory(|| read(&bytes));
        let name = case.file;
        assert_eq!(out.codes(), case.diags, "{name}: {:#?}", out.diags);
        assert_eq!(out.diags.len(), case.words.len(), "{name}");
        for (d, w) in out.diags.iter().zip(case.words) {
            assert!(d.message.contains(w), "{name}: {:?} lacks {w:?}", d.message);
        }
        let expected = read(case.cmds.as_bytes());
        expected.clean();
        assert_eq!(out.cmds, expected.cmds, "{name}");
        // No declared count is allocated: the lexer's buffer and little else.
        assert!(peak < 2 << 20, "{name}: {peak} bytes");
        for seed in 0..5 {
            assert_same(&out, &read_trickle(&bytes, seed));
        }
    }
}
