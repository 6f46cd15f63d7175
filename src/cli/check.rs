//! `nodal check`: apply stream files to a scene and report every problem.

use super::exit;
use super::io::StderrReport;
use super::scene::{Applied, load};
use nodal_render::frame::Renderer;
use std::path::PathBuf;

/// Read NSI stream files into a scene and report every diagnostic.
///
/// The files are applied in order to one scene, which is then synchronized and prepared
/// as a render would prepare its frame (geometry, shader networks, cameras, screens,
/// output layers and drivers), without rendering pixels or writing files. So both syntax
/// errors and scene errors are reported, on standard error: those of the streams as
/// `file:line:col: level: message`, those of the scene as a whole (what a render would
/// warn about) as `level: message`, with a render's text. A one-line summary follows on
/// standard output. Exit status: 0 if there was no error, 1 otherwise.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// Stream files to read, in order (`-` for standard input; gzip is detected).
    #[arg(required = true, value_name = "FILE")]
    pub files: Vec<PathBuf>,
}

pub fn run(args: &Args) -> u8 {
    let (applied, mut engine) = load(&args.files);
    // The renderer's problems concern the scene as a whole: no file, line or column.
    let scene = StderrReport::default();
    Renderer::check(&engine.snapshot(), &scene);
    let checked = Applied {
        errors: applied.errors + scene.errors(),
        warnings: applied.warnings + scene.warnings(),
        ..applied
    };
    crate::outln!("{}", checked.summary());
    if checked.errors > 0 {
        exit::ERRORS
    } else {
        exit::OK
    }
}
