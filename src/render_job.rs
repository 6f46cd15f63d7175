//! A render context's scene and its renders in the background: `start` returns at once,
//! `wait` joins, `stop` ends the frame between buckets, `suspend`/`resume` pause it, and an
//! interactive render restarts on the new snapshot when `synchronize` brings edits.

use crate::callback::{RenderStatus, StatusCallback};
use crate::context::{Context, Handler, Inner};
use nodal_engine::{Engine, RenderSnapshot};
use nodal_render::frame::{FrameControl, Renderer};
use std::sync::{Arc, Mutex, Weak};
use std::thread::JoinHandle;

struct Job {
    control: Arc<FrameControl>,
    thread: Option<JoinHandle<()>>,
    snapshot: Arc<RenderSnapshot>,
}

pub(crate) struct Scene {
    pub(crate) engine: Engine,
    renderer: Arc<Mutex<Renderer>>,
    job: Option<Job>,
    /// Set by an interactive `start`, cleared by `stop`: edits restart the render.
    interactive: bool,
    /// Passes of increasing samples; interactive renders always are.
    progressive: bool,
    /// `frame` of the last `start`.
    frame: Option<f64>,
    callback: Option<StatusCallback>,
}

/// Calls the status callback if the context still exists.
pub(crate) fn tell(inner: &Weak<Inner>, callback: &Option<StatusCallback>, status: RenderStatus) {
    if let (Some(cb), Some(inner)) = (callback, inner.upgrade()) {
        cb.call(&Context::from_inner(inner), status);
    }
}

impl Scene {
    pub(crate) fn new(handler: Arc<Handler>) -> Scene {
        Scene {
            engine: Engine::new(handler),
            renderer: Arc::new(Mutex::new(Renderer::new())),
            job: None,
            interactive: false,
            progressive: false,
            frame: None,
            callback: None,
        }
    }

    fn running(&self) -> bool {
        self.job
            .as_ref()
            .is_some_and(|j| j.thread.as_ref().is_some_and(|t| !t.is_finished()))
    }

    /// Starts a frame of the scene as last synchronized, in the background.
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn start(
        &mut self,
        inner: Weak<Inner>,
        handler: Arc<Handler>,
        interactive: bool,
        progressive: bool,
        frame: Option<f64>,
        callback: Option<StatusCallback>,
    ) -> bool {
        if self.running() {
            return false;
        }
        self.frame = frame;
        self.interactive = interactive;
        self.progressive = progressive || interactive;
        if callback.is_some() {
            self.callback = callback;
        }
        self.spawn(inner, handler);
        true
    }

    fn spawn(&mut self, inner: Weak<Inner>, handler: Arc<Handler>) {
        let snapshot = self.engine.snapshot();
        let control = Arc::new(
            FrameControl::new()
                .with_progressive(self.progressive)
                .with_frame(self.frame),
        );
        let (renderer, snap, ctl) = (self.renderer.clone(), snapshot.clone(), control.clone());
        let (callback, interactive) = (self.callback.clone(), self.interactive);
        let thread = std::thread::Builder::new()
            .name("nodal-render".into())
            .spawn(move || {
                let frame = {
                    let mut r = renderer.lock().unwrap_or_else(|e| e.into_inner());
                    r.render_controlled(&snap, &*handler, None, &ctl)
                };
                let status = if frame.stopped || frame.views_rendered == 0 {
                    RenderStatus::Aborted
                } else if interactive {
                    RenderStatus::Synchronized
                } else {
                    RenderStatus::Completed
                };
                tell(&inner, &callback, status);
            });
        self.job = Some(Job {
            control,
            thread: thread.ok(),
            snapshot,
        });
    }

    /// The running frame's thread, for the caller to join outside the context's lock.
    pub(crate) fn take_thread(&mut self) -> Option<JoinHandle<()>> {
        self.job.as_mut().and_then(|j| j.thread.take())
    }

    /// Asks the running frame to end; the caller joins [`Scene::take_thread`].
    pub(crate) fn stop(&mut self) {
        self.interactive = false;
        if let Some(j) = &self.job {
            j.control.stop();
        }
    }

    pub(crate) fn suspend(&self) {
        if let Some(j) = &self.job {
            j.control.suspend();
        }
    }

    pub(crate) fn resume(&self) {
        if let Some(j) = &self.job {
            j.control.resume();
        }
    }

    /// After a synchronize: whether an interactive render must restart because the scene
    /// changed since its frame began. If so the frame is told to stop; the caller joins it
    /// and calls [`Scene::restart`].
    pub(crate) fn needs_restart(&mut self) -> bool {
        if !self.interactive {
            return false;
        }
        let current = self.engine.snapshot();
        let stale = self
            .job
            .as_ref()
            .is_none_or(|j| !Arc::ptr_eq(&j.snapshot, &current));
        if stale && let Some(j) = &self.job {
            j.control.stop();
        }
        stale
    }

    /// Starts the next frame of an interactive render (after the caller has told the
    /// callback, outside the context's lock, that the image is out of date).
    pub(crate) fn restart(&mut self, inner: Weak<Inner>, handler: Arc<Handler>) {
        if self.interactive && !self.running() {
            self.spawn(inner, handler);
        }
    }

    pub(crate) fn callback(&self) -> Option<StatusCallback> {
        self.callback.clone()
    }

    /// Ends any render for good (the context is going away). Never joins from the render
    /// thread itself, which may hold the last reference.
    pub(crate) fn shutdown(&mut self) {
        self.stop();
        if let Some(t) = self.take_thread()
            && t.thread().id() != std::thread::current().id()
        {
            let _ = t.join();
        }
    }
}
