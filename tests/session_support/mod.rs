//! An engine and a renderer fed NSI text, for the render tests (`render_images`,
//! `render_light`, `render_shading`, `render_incremental`).

#![allow(dead_code)]

use nodal_engine::Engine;
use nodal_nsi::ascii::read_stream;
use nodal_nsi::diagnostic::Collect;
use nodal_nsi::{Diagnostic, Level};
use nodal_render::frame::{FrameReport, Renderer};
use std::sync::Arc;

pub struct Session {
    pub engine: Engine,
    pub renderer: Renderer,
    pub report: Arc<Collect>,
}

impl Default for Session {
    fn default() -> Self {
        Session::new()
    }
}

impl Session {
    pub fn new() -> Session {
        let report = Arc::new(Collect::default());
        Session {
            engine: Engine::new(report.clone()),
            renderer: Renderer::new(),
            report,
        }
    }

    /// A session with `nsi` applied (not yet synchronized).
    pub fn from_nsi(nsi: &str) -> Session {
        let mut s = Session::new();
        s.apply(nsi);
        s
    }

    /// Queues the commands of `nsi`; the next `frame` synchronizes them.
    pub fn apply(&mut self, nsi: &str) {
        read_stream(nsi.as_bytes(), "<test>", &mut self.engine, &*self.report);
    }

    /// Synchronizes and renders every view of the snapshot.
    pub fn frame(&mut self) -> FrameReport {
        self.engine.synchronize();
        let snapshot = self.engine.snapshot();
        self.renderer.render(&snapshot, &*self.report, None)
    }

    /// The warnings and errors reported since the last call.
    pub fn problems(&self) -> Vec<Diagnostic> {
        self.report
            .take()
            .into_iter()
            .filter(|d| d.level >= Level::Warning)
            .collect()
    }
}
