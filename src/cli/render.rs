//! `nodal render`: apply a scene and render every output it defines.

use super::exit;
use super::io::{StderrReport, open_input, plural};
use indicatif::{ProgressBar, ProgressStyle};
use nodal_engine::Engine;
use nodal_nsi::ascii::read_stream;
use nodal_nsi::evaluate::NsidirSink;
use nodal_nsi::{Command, CommandSink, Location, arg::find};
use nodal_render::frame::Renderer;
use std::path::PathBuf;
use std::sync::Arc;

/// Read NSI stream files into a scene and render every output it defines.
///
/// The files are applied in order. Each `RenderControl "action" "start"` in the streams
/// renders a frame of the scene as it is at that point (edits after it go into the next
/// frame); with no `start` at all, the scene is rendered once at the end. Every view (a
/// camera path with a screen) writes its output layers to its drivers (`exr`, `null`).
/// `.global` `"statistics.progress" "int" 1 1` shows a progress bar on standard error.
/// Exit status: 0, or 1 if the scene or the render reported an error.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// Stream files to read, in order (`-` for standard input; gzip is detected).
    #[arg(required = true, value_name = "FILE")]
    pub files: Vec<PathBuf>,
}

/// Applies commands to the engine and renders a frame at each `start`.
struct Frames {
    engine: Engine,
    renderer: Renderer,
    report: Arc<StderrReport>,
    frames: usize,
}

impl Frames {
    fn render(&mut self) {
        self.engine.synchronize();
        let snapshot = self.engine.snapshot();
        let bar = ProgressBar::new(0);
        bar.set_style(
            ProgressStyle::with_template("{prefix} [{bar:40}] {percent:>3}% {elapsed}")
                .unwrap_or_else(|_| ProgressStyle::default_bar())
                .progress_chars("=> "),
        );
        bar.set_prefix(format!("frame {}", self.frames + 1));
        let progress = |done: u64, total: u64| {
            bar.set_length(total);
            bar.set_position(done);
        };
        let frame = self
            .renderer
            .render(&snapshot, &*self.report, Some(&progress));
        bar.finish_and_clear();
        self.frames += 1;
        crate::errln!(
            "frame {}: {} rendered, {} camera rays",
            self.frames,
            plural(frame.views_rendered, "view", "views"),
            frame.camera_rays
        );
    }
}

impl CommandSink for Frames {
    fn command(&mut self, command: Command, origin: Option<&Location>) {
        let start = matches!(&command, Command::RenderControl { args }
            if find(args, "action").and_then(|a| a.as_strings()).is_some_and(|s| s.first().is_some_and(|a| a == "start")));
        self.engine.command(command, origin);
        if start {
            self.render();
        }
    }
}

pub fn run(args: &Args) -> u8 {
    let report = Arc::new(StderrReport::default());
    let mut frames = Frames {
        engine: Engine::new(report.clone()),
        renderer: Renderer::new(),
        report: report.clone(),
        frames: 0,
    };
    let mut commands = 0;
    for path in &args.files {
        match open_input(path) {
            Ok((src, name)) => {
                let mut sink = NsidirSink::new(&name, &mut frames);
                commands += read_stream(src, &name, &mut sink, &*report).commands;
            }
            Err(e) => report.file_error(&path.display().to_string(), format!("cannot open: {e}")),
        }
    }
    if frames.frames == 0 {
        frames.render();
    }
    crate::outln!(
        "{}, {}: {}, {}; {}",
        plural(args.files.len(), "file", "files"),
        plural(commands, "command", "commands"),
        plural(report.errors(), "error", "errors"),
        plural(report.warnings(), "warning", "warnings"),
        plural(frames.frames, "frame", "frames"),
    );
    if report.errors() > 0 {
        exit::ERRORS
    } else {
        exit::OK
    }
}
