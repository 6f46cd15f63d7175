//! No input panics the loader: random bytes, generated shaders whose lines come from small
//! pools (so names collide and jump targets cross), and real compiled files with random
//! mutations. Whatever loads also satisfies the invariants the VM relies on (operands and
//! targets in range, every op in exactly one tree node).

use std::path::Path;
use std::sync::OnceLock;

use nodal_shadevm::oso::{self, Block, OsoFile};
use proptest::prelude::*;

fn corpus() -> &'static [Vec<u8>] {
    static FILES: OnceLock<Vec<Vec<u8>>> = OnceLock::new();
    FILES.get_or_init(|| {
        let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests");
        let mut out = Vec::new();
        for dir in ["osl", "oso"] {
            let mut paths: Vec<_> = std::fs::read_dir(root.join(dir))
                .expect("test corpus")
                .map(|e| e.expect("entry").path())
                .filter(|p| p.extension().is_some_and(|x| x == "oso"))
                .collect();
            paths.sort();
            out.extend(paths.iter().map(|p| std::fs::read(p).expect("read")));
        }
        out
    })
}

/// Marks every op covered by `b`'s nodes, failing on an op covered twice.
fn cover(b: &Block, seen: &mut [u8]) {
    for n in &b.nodes {
        let pc = n.pc() as usize;
        seen[pc] += 1;
        for sub in n.blocks() {
            cover(sub, seen);
        }
    }
}

fn check_invariants(f: &OsoFile) {
    let nsyms = f.symbols.len();
    let nops = f.code.len() as u32;
    for ins in &f.code {
        assert!(ins.args.iter().all(|a| a.index() < nsyms));
        assert!(ins.jumps.iter().all(|&t| t <= nops));
        if let Some(a) = &ins.access {
            assert_eq!(a.len(), ins.args.len());
        }
    }
    let mut seen = vec![0u8; f.code.len()];
    for s in &f.flow.sections {
        cover(&s.body, &mut seen);
    }
    for sec in &f.sections {
        for pc in sec.ops.iter() {
            assert_eq!(seen[pc as usize], 1, "op {pc} of section {}", sec.name);
        }
    }
    assert!(f.main.end <= nops);
    let _ = f.unsupported_opcodes();
    let _ = f.check_supported().map_err(|e| e.to_string());
}

fn parse(bytes: &[u8]) {
    match oso::parse(bytes, "fuzz.oso") {
        Ok(f) => check_invariants(&f),
        Err(e) => {
            let lines = bytes.iter().filter(|b| **b == b'\n').count() as u32 + 1;
            assert!(e.line <= lines, "{e} (of {lines} lines)");
            assert!(e.to_string().starts_with("fuzz.oso"), "{e}");
        }
    }
}

#[derive(Clone, Debug)]
enum Mutation {
    Flip(usize, u8),
    Delete(usize, usize),
    Insert(usize, Vec<u8>),
    DuplicateLine(usize),
    SwapLines(usize, usize),
    Truncate(usize),
}

/// Bytes that matter to the grammar, so insertions hit interesting paths.
fn structural_bytes() -> impl Strategy<Value = Vec<u8>> {
    prop::collection::vec(
        prop::sample::select(b"%{}\",\n\t -+.0123456789[]:\\#$_aezxW".to_vec()),
        1..8,
    )
}

fn mutation() -> impl Strategy<Value = Mutation> {
    prop_oneof![
        (any::<usize>(), any::<u8>()).prop_map(|(i, b)| Mutation::Flip(i, b)),
        (any::<usize>(), 1usize..40).prop_map(|(i, n)| Mutation::Delete(i, n)),
        (any::<usize>(), structural_bytes()).prop_map(|(i, b)| Mutation::Insert(i, b)),
        any::<usize>().prop_map(Mutation::DuplicateLine),
        (any::<usize>(), any::<usize>()).prop_map(|(a, b)| Mutation::SwapLines(a, b)),
        any::<usize>().prop_map(Mutation::Truncate),
    ]
}

fn apply(mut bytes: Vec<u8>, m: &Mutation) -> Vec<u8> {
    let len = bytes.len().max(1);
    match m {
        Mutation::Flip(i, b) => {
            if !bytes.is_empty() {
                let i = i % bytes.len();
                bytes[i] = *b;
            }
        }
        Mutation::Delete(i, n) => {
            let i = i % len;
            let end = (i + n).min(bytes.len());
            if i < end {
                bytes.drain(i..end);
            }
        }
        Mutation::Insert(i, ins) => {
            let i = i % (bytes.len() + 1);
            bytes.splice(i..i, ins.iter().copied());
        }
        Mutation::DuplicateLine(i) | Mutation::SwapLines(i, _) => {
            let mut lines: Vec<Vec<u8>> =
                bytes.split(|b| *b == b'\n').map(<[u8]>::to_vec).collect();
            let a = i % lines.len();
            match m {
                Mutation::SwapLines(_, j) => {
                    let b = j % lines.len();
                    lines.swap(a, b);
                }
                _ => {
                    let line = lines[a].clone();
                    lines.insert(a, line);
                }
            }
            bytes = lines.join(&b'\n');
        }
        Mutation::Truncate(i) => bytes.truncate(i % len),
    }
    bytes
}

/// A declaration line from small pools, so that names collide and types vary.
fn decl_line() -> impl Strategy<Value = String> {
    (
        prop::sample::select(vec!["param", "oparam", "local", "temp", "global", "const"]),
        prop::sample::select(vec![
            "int",
            "float",
            "string",
            "color",
            "matrix",
            "closure color",
            "struct s",
            "float[2]",
            "int[]",
            "string[1]",
        ]),
        prop::sample::select(vec!["d", "e", "f", "a"]),
        prop::collection::vec(
            prop::sample::select(vec!["0", "1", "-2", "0.5", "\"s\"", "nan"]),
            0..4,
        ),
        prop::collection::vec(
            prop::sample::select(vec![
                "%read{0,1}",
                "%write{2147483647,-1}",
                "%derivs",
                "%initexpr",
                "%meta{int,lockgeom,0}",
                "%structfields{x,y}",
                "%mystruct{s}",
                "%mystructfield{0}",
                "%struct{\"s\"}",
                "%unknown{1,\"}\"}",
            ]),
            0..3,
        ),
    )
        .prop_map(|(k, t, n, v, h)| format!("{k}\t{t}\t{n}\t{}\t{}\n", v.join(" "), h.join(" ")))
}

/// An instruction line: an opcode (control ops included), arguments, targets and hints.
fn code_line() -> impl Strategy<Value = String> {
    (
        prop::sample::select(vec![
            "assign",
            "add",
            "if",
            "if",
            "if",
            "for",
            "while",
            "dowhile",
            "break",
            "continue",
            "return",
            "functioncall",
            "functioncall_nr",
            "exit",
            "end",
            "sincos",
            "code a",
        ]),
        prop::collection::vec(
            prop::sample::select(vec!["a", "b", "c", "$t", "s.x", "$f"]),
            0..3,
        ),
        prop::collection::vec(0u32..12, 0..5),
        prop::sample::select(vec![
            "",
            "",
            "",
            "",
            "",
            "",
            "",
            "",
            "%line{3}",
            "%filename{\"a.osl\"}",
            "%argderivs{0}",
        ]),
    )
        .prop_map(|(op, args, jumps, hints)| {
            if op.starts_with("code") {
                return format!("{op}\n");
            }
            let jumps: Vec<String> = jumps.iter().map(u32::to_string).collect();
            format!("\t{op}\t{} {} {hints}\n", args.join(" "), jumps.join(" "))
        })
}

/// Declarations every generated shader starts with, so that most code lines resolve and the
/// generator reaches the control-flow checks; random declarations after them may still clash.
const BASE_DECLS: &str = "param\tint\ta\t1\nlocal\tint\tb\nlocal\tfloat\tc\n\
    temp\tint\t$t\nparam\tstruct s\ts\t%structfields{x}\nparam\tfloat\ts.x\t0\t%mystruct{s}\n\
    const\tstring\t$f\t\"f\"\n";

fn shader_file() -> impl Strategy<Value = String> {
    (
        prop::collection::vec(decl_line(), 0..2),
        prop::collection::vec(code_line(), 0..24),
    )
        .prop_map(|(decls, code)| {
            format!(
                "OpenShadingLanguage 1.00\nshader t\n{BASE_DECLS}{}code ___main___\n{}",
                decls.concat(),
                code.concat()
            )
        })
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 512, ..ProptestConfig::default() })]

    #[test]
    fn random_bytes_never_panic(bytes in prop::collection::vec(any::<u8>(), 0..2048)) {
        parse(&bytes);
    }

    #[test]
    fn random_bytes_after_a_valid_header_never_panic(
        bytes in prop::collection::vec(any::<u8>(), 0..2048),
    ) {
        let mut src = b"OpenShadingLanguage 1.00\nshader t\n".to_vec();
        src.extend_from_slice(&bytes);
        parse(&src);
    }

    #[test]
    fn generated_shaders_never_panic(src in shader_file()) {
        parse(src.as_bytes());
    }

    #[test]
    fn mutated_real_files_never_panic(
        which in any::<usize>(),
        mutations in prop::collection::vec(mutation(), 1..6),
    ) {
        let files = corpus();
        let mut bytes = files[which % files.len()].clone();
        for m in &mutations {
            bytes = apply(bytes, m);
        }
        parse(&bytes);
    }
}

#[test]
fn the_unmutated_corpus_satisfies_the_invariants() {
    for bytes in corpus() {
        let f = oso::parse(bytes, "corpus.oso").unwrap_or_else(|e| panic!("{e}"));
        check_invariants(&f);
    }
}
