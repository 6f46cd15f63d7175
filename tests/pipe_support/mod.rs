//! Runs `nodal` with its stdout read as `| head -1` reads it.

use std::io::{BufRead, BufReader, Read};
use std::path::Path;
use std::process::{Command, Stdio};

/// Reads the first line of `nodal ARGS`'s stdout (run in `dir`, with no OSL search path
/// from the environment), closes the pipe as `| head -1` does, and returns that line, the
/// exit status and stderr.
pub fn first_line_then_close(args: &[&str], dir: &Path) -> (String, Option<i32>, String) {
    let mut child = Command::new(env!("CARGO_BIN_EXE_nodal"))
        .args(args)
        .current_dir(dir)
        .env_remove("OSL_SHADER_PATH")
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("run nodal");
    let mut line = String::new();
    let stdout = child.stdout.take().expect("a piped stdout");
    // The reader, and with it the pipe's read end, is dropped after the first line.
    BufReader::new(stdout)
        .read_line(&mut line)
        .expect("read stdout");
    let mut err = String::new();
    child
        .stderr
        .take()
        .expect("a piped stderr")
        .read_to_string(&mut err)
        .expect("read stderr");
    (line, child.wait().expect("wait for nodal").code(), err)
}
