//! Every committed `.oso` (compiled by the real oslc 1.14 from tests/osl/*.osl, plus the
//! hand-written fixtures of tests/oso/) loads, and together they exercise every opcode the VM
//! supports.

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};

use nodal_shadevm::oso::{self, Opcode, SUPPORTED};

fn files(dir: &str) -> Vec<PathBuf> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests")
        .join(dir);
    let mut out: Vec<PathBuf> = std::fs::read_dir(&dir)
        .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
        .map(|e| e.expect("directory entry").path())
        .filter(|p| p.extension().is_some_and(|x| x == "oso"))
        .collect();
    out.sort();
    out
}

#[test]
fn every_compiled_shader_loads() {
    let all = files("osl");
    assert!(all.len() >= 10, "compiled corpus missing: {all:?}");
    for path in &all {
        let f = oso::load(path).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(
            f.compiled_by.as_deref(),
            Some("oslc 1.14.7.0"),
            "{}",
            path.display()
        );
        let stem = path
            .file_stem()
            .and_then(|s| s.to_str())
            .unwrap_or_default();
        assert_eq!(f.name, stem);
        assert!(f.flow.main().is_some());
    }
}

#[test]
fn every_compiled_shader_has_its_source_next_to_it() {
    for path in files("osl") {
        assert!(
            path.with_extension("osl").exists(),
            "{} has no .osl",
            path.display()
        );
    }
}

/// Supported for older or optimised `.oso` files, but oslc 1.14 never emits them (osl-vm.md
/// §2.3): `and`/`or` become short-circuit `if` blocks, `clamp`/`degrees`/`radians` are inlined
/// from stdosl.h, `psnoise` is never chosen, and `nop`/`useparam`/`functioncall_nr` are made
/// only by OSL's runtime optimizer. No compiled shader can use them.
const NEVER_EMITTED: &[Opcode] = &[
    Opcode::And,
    Opcode::Or,
    Opcode::Clamp,
    Opcode::Degrees,
    Opcode::Radians,
    Opcode::Psnoise,
    Opcode::Nop,
    Opcode::Useparam,
    Opcode::FunctioncallNr,
];

#[test]
fn the_corpus_covers_every_supported_opcode() {
    let mut used = BTreeSet::new();
    for path in files("osl") {
        let f = oso::load(&path).unwrap_or_else(|e| panic!("{e}"));
        used.extend(f.code.iter().map(|i| i.opcode));
    }
    for o in NEVER_EMITTED {
        assert!(SUPPORTED.contains(o), "{o:?} should be supported");
        assert!(
            !used.contains(o),
            "{o:?} is emitted after all: drop it from NEVER_EMITTED"
        );
    }
    let missing: Vec<Opcode> = SUPPORTED
        .iter()
        .copied()
        .filter(|o| !used.contains(o) && !NEVER_EMITTED.contains(o))
        .collect();
    assert!(missing.is_empty(), "no test shader uses {missing:?}");
}

#[test]
fn only_the_unsupported_shader_needs_more_than_the_subset() {
    for path in files("osl") {
        let f = oso::load(&path).unwrap_or_else(|e| panic!("{e}"));
        let missing = f.unsupported_opcodes();
        if f.name == "unsupported" {
            assert!(!missing.is_empty(), "{}", f.name);
        } else {
            assert_eq!(f.check_supported(), Ok(()), "{}", f.name);
        }
    }
}
