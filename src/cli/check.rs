//! `nodal check`: apply stream files to a scene and report every problem.

use super::exit;
use super::scene::apply;
use std::path::PathBuf;

/// Read NSI stream files into a scene and report every diagnostic.
///
/// The files are applied in order to one scene, which is then synchronized, so both
/// syntax errors and scene errors are reported (on standard error, as
/// `file:line:col: level: message`). A one-line summary follows on standard output.
/// Exit status: 0 if there was no error, 1 otherwise.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// Stream files to read, in order (`-` for standard input; gzip is detected).
    #[arg(required = true, value_name = "FILE")]
    pub files: Vec<PathBuf>,
}

pub fn run(args: &Args) -> u8 {
    let applied = apply(&args.files);
    crate::outln!("{}", applied.summary());
    if applied.errors > 0 {
        exit::ERRORS
    } else {
        exit::OK
    }
}
