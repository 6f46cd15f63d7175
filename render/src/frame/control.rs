//! Stopping and pausing a frame from another thread. The render checks between buckets,
//! so a stop or a suspend takes effect within one bucket's time.

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Condvar, Mutex};

#[derive(Default, Debug)]
pub struct FrameControl {
    /// Render in passes of increasing samples (after a coarse preview when the frame is
    /// slow), showing each pass on the drivers that take updates.
    progressive: bool,
    /// `RenderControl` `frame`: the frame number, which seeds the sampling pattern in place
    /// of `.global` `frame`.
    frame: Option<f64>,
    stopped: AtomicBool,
    suspended: Mutex<bool>,
    resumed: Condvar,
}

impl FrameControl {
    pub fn new() -> FrameControl {
        FrameControl::default()
    }

    pub fn with_progressive(mut self, progressive: bool) -> FrameControl {
        self.progressive = progressive;
        self
    }

    pub fn is_progressive(&self) -> bool {
        self.progressive
    }

    pub fn with_frame(mut self, frame: Option<f64>) -> FrameControl {
        self.frame = frame;
        self
    }

    pub fn frame(&self) -> Option<f64> {
        self.frame
    }

    /// Ends the frame at the next bucket; a suspended frame wakes up to end.
    pub fn stop(&self) {
        self.stopped.store(true, Ordering::SeqCst);
        self.resume();
    }

    pub fn is_stopped(&self) -> bool {
        self.stopped.load(Ordering::SeqCst)
    }

    pub fn suspend(&self) {
        *self.suspended.lock().unwrap_or_else(|e| e.into_inner()) = true;
    }

    pub fn resume(&self) {
        *self.suspended.lock().unwrap_or_else(|e| e.into_inner()) = false;
        self.resumed.notify_all();
    }

    pub fn is_suspended(&self) -> bool {
        *self.suspended.lock().unwrap_or_else(|e| e.into_inner())
    }

    /// Called before each bucket: waits while suspended; false when the frame must end.
    pub fn proceed(&self) -> bool {
        let mut s = self.suspended.lock().unwrap_or_else(|e| e.into_inner());
        while *s && !self.is_stopped() {
            s = self.resumed.wait(s).unwrap_or_else(|e| e.into_inner());
        }
        !self.is_stopped()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::sync::Arc;

    #[test]
    fn suspend_blocks_until_resume_and_stop_releases() {
        let c = Arc::new(FrameControl::new());
        assert!(c.proceed());
        c.suspend();
        let waiter = {
            let c = c.clone();
            std::thread::spawn(move || c.proceed())
        };
        std::thread::sleep(std::time::Duration::from_millis(20));
        assert!(!waiter.is_finished(), "a suspended frame waits");
        c.resume();
        assert!(waiter.join().unwrap());
        c.suspend();
        let waiter = {
            let c = c.clone();
            std::thread::spawn(move || c.proceed())
        };
        c.stop();
        assert!(!waiter.join().unwrap(), "stop ends a suspended frame");
        assert!(!c.proceed());
    }
}
