//! `nodal render`: apply a scene, then render it. This build has no renderer, and says so
//! rather than write an image it did not compute.

use super::exit;
use super::scene::apply;
use std::path::PathBuf;

/// Read NSI stream files into a scene and render it (no renderer in this build yet).
///
/// The scene is read and checked exactly as `nodal check` does. This build cannot render
/// yet: once the scene is applied it says so and exits with status 3, writing no image.
/// Exit status: 1 if the scene has errors, 3 otherwise.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// Stream files to read, in order (`-` for standard input; gzip is detected).
    #[arg(required = true, value_name = "FILE")]
    pub files: Vec<PathBuf>,
}

pub fn run(args: &Args) -> u8 {
    let applied = apply(&args.files);
    println!("{}", applied.summary());
    if applied.errors > 0 {
        return exit::ERRORS;
    }
    eprintln!(
        "nodal render: the scene was applied, but rendering is not available in this build \
         yet (the renderer is still being written); no image was written"
    );
    exit::NO_RENDERER
}
