//! VM conformance through `nodal shade`, the way OSL's testsuite runs testshade: the
//! conformance shaders of `shadevm/tests/osl` (the same ones `shadevm/tests/vm_*.rs` run
//! in-process) on a one-point grid, their printf output checked against values worked out
//! by hand — arithmetic and promotion, arrays and index clamping, control flow with
//! parameters set on the command line.

use std::process::Command;

/// Runs `nodal shade ARGS` in the shaders' directory. Its stdout ends with testshade's
/// blank line (printed when no output is named).
fn shade(args: &[&str]) -> (String, String, i32) {
    let out = Command::new(env!("CARGO_BIN_EXE_nodal"))
        .arg("shade")
        .args(args)
        .current_dir(concat!(env!("CARGO_MANIFEST_DIR"), "/shadevm/tests/osl"))
        .output()
        .expect("nodal runs");
    (
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
        out.status.code().unwrap_or(-1),
    )
}

#[test]
fn arithmetic_and_promotion() {
    let (out, err, code) = shade(&["-g", "1", "1", "vm_arith"]);
    assert_eq!((code, err.as_str()), (0, ""));
    // ia = 7, ib = -3: truncating / and %, by zero 0; (7 & 3) | (-3 ^ 1) = -1;
    // (7 << 2) + (-3 >> 1) = 26; ~7 = -8; 7·-3 − 7 = -28; (7 > 2.5) + 2(-3 < 0) + 4 = 7.
    // Floats: 7/2 = 3 (int division), 7/2.0 = 3.5, x/0 = 0, mod(±2.5, 1) = 0.5, fmod by 0
    // = 0, 7 + 2.5·-3 = -0.5, 1/2.5 = 0.4. Triples: 7·(1,2,3)/2 + 2.5 − (1,2,3)/0 and
    // (1,2,3)·(7,2.5,-3) + 1; -3 as %x is unsigned.
    assert_eq!(
        out,
        "int -2 1 -1 0 0 -1 26 -8 -28 7\n\
         float 3 3.5 0 0.5 0.5 0 -0.5 0.4\n\
         color 6 9.5 13 vector 8 6 -8 hex fffffffd\n\n"
    );
}

#[test]
fn arrays_components_and_clamped_indices() {
    let (out, err, code) = shade(&["-g", "1", "1", "vm_access"]);
    assert_eq!(code, 0);
    // c = (0.1, 5, 0.3), a[1] = 10, m[2][0] = 100 in 1..16 row-major, 4 elements.
    assert_eq!(
        out,
        "c 0.1 5 0.3 a 1 10 3 4 m 1 2 3 4 5 6 7 8 100 10 11 12 13 14 15 16 len 4\n\n"
    );
    // Out-of-range indices are reported with the valid range, as testshade prints errors.
    for want in [
        "ERROR: Index [5] out of range [0..3]",
        "ERROR: Index [-5] out of range [0..3]",
    ] {
        assert!(err.contains(want), "{want} not in {err}");
    }
}

#[test]
fn control_flow_follows_parameters_from_the_command_line() {
    // Defaults: nested loops with break/continue give 147; the short-circuit call
    // noisy(3) prints once; exit() is not reached, so "after exit" prints.
    let (out, _, code) = shade(&["-g", "1", "1", "vm_flow"]);
    assert_eq!(code, 0);
    assert_eq!(out, "noisy(3)\nflow 147 8 86 6 40 99\nafter exit\n\n");
    // n = 1, stop = 1: no pairs; (1 > 1 || noisy(2)) calls noisy(2) only; exit() ends the
    // shader before its last printf.
    let (out, _, _) = shade(&[
        "-g", "1", "1", "--param", "stop", "1", "--param", "n", "1", "vm_flow",
    ]);
    assert_eq!(out, "noisy(2)\nflow 0 8 86 2 30 99\n\n");
}
