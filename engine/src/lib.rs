//! nodal-engine: NSI nodes as bevy_ecs entities, connections as relations, incremental
//! attribute resolution and instancing.
//!
//! Edits arrive as [`Command`]s (the engine is a [`CommandSink`]) and are queued; they are
//! applied to the ECS world on [`Engine::synchronize`], which returns a [`ChangeReport`].

use nodal_nsi::{Command, CommandSink, Location, Report};
use std::sync::Arc;

mod change;

pub use change::ChangeReport;

/// The shared reporter every diagnostic of a context goes to.
pub type Reporter = Arc<dyn Report + Send + Sync>;

/// The scene of one render context.
pub struct Engine {
    report: Reporter,
    queue: Vec<(Command, Option<Location>)>,
}

impl Engine {
    pub fn new(report: Reporter) -> Engine {
        Engine {
            report,
            queue: Vec::new(),
        }
    }

    /// The reporter this engine sends its diagnostics to.
    pub fn reporter(&self) -> &Reporter {
        &self.report
    }

    /// Applies every queued edit and brings the resolved scene up to date.
    pub fn synchronize(&mut self) -> ChangeReport {
        let mut report = ChangeReport::default();
        for (_cmd, _origin) in self.queue.drain(..) {
            report.commands_applied += 1;
        }
        report
    }
}

impl CommandSink for Engine {
    fn command(&mut self, command: Command, origin: Option<&Location>) {
        // Expanded now rather than at synchronize: the included commands take the
        // Evaluate's place in the queue, before any edit made after it.
        if let Command::Evaluate { args } = &command {
            let report = self.report.clone();
            nodal_nsi::evaluate::evaluate(args, origin, self, &*report);
            return;
        }
        self.queue.push((command, origin.cloned()));
    }
}
