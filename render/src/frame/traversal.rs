//! Which way a view's camera rays are traced: one at a time (`Scene::intersect_masked`)
//! or interleaved (`Scene::intersect_stream`). Both find the same hits, bit for bit, so
//! only speed is at stake, and which is faster depends on the scene: interleaving hides
//! the waits of rays that each walk a different part of a large scene (measured 1.4–2×
//! faster there), but costs a third more on coherent rays whose nodes are in cache. So
//! the batches of a frame time themselves and take the faster way so far, trying the
//! other one now and then in case the balance moves.

use std::sync::atomic::{AtomicU64, Ordering};

/// Every this many batches, one takes the way that measured slower.
const RETRY: u64 = 64;

/// Timings of one frame's batches, shared by its buckets' threads.
#[derive(Debug, Default)]
pub(crate) struct TraversalChoice {
    batches: AtomicU64,
    /// Per way (0 one at a time, 1 interleaved): nanoseconds and rays traced.
    nanos: [AtomicU64; 2],
    rays: [AtomicU64; 2],
}

impl TraversalChoice {
    /// Whether the next batch is to be interleaved.
    pub(crate) fn stream(&self) -> bool {
        let b = self.batches.fetch_add(1, Ordering::Relaxed);
        match self.faster() {
            // Until both ways have a timing: interleaved first, then one at a time.
            None => self.rays[1].load(Ordering::Relaxed) == 0,
            Some(f) => (b % RETRY == RETRY - 1) != f,
        }
    }

    /// Records that a batch of `rays` took `nanos` the way `stream` says.
    pub(crate) fn record(&self, stream: bool, rays: usize, nanos: u64) {
        let i = usize::from(stream);
        self.nanos[i].fetch_add(nanos, Ordering::Relaxed);
        self.rays[i].fetch_add(rays as u64, Ordering::Relaxed);
    }

    /// Whether interleaving measured faster per ray, once both ways have timings.
    fn faster(&self) -> Option<bool> {
        let per_ray = |i: usize| {
            let rays = self.rays[i].load(Ordering::Relaxed);
            (rays > 0).then(|| self.nanos[i].load(Ordering::Relaxed) as f64 / rays as f64)
        };
        Some(per_ray(1)? < per_ray(0)?)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn run(single_ns: u64, stream_ns: u64, batches: usize) -> (usize, usize) {
        let c = TraversalChoice::default();
        let mut taken = (0, 0);
        for _ in 0..batches {
            if c.stream() {
                taken.1 += 1;
                c.record(true, 256, 256 * stream_ns);
            } else {
                taken.0 += 1;
                c.record(false, 256, 256 * single_ns);
            }
        }
        taken
    }

    #[test]
    fn the_faster_way_takes_most_batches_and_the_other_is_retried() {
        let (single, stream) = run(100, 60, 640);
        assert!(single >= 1 && stream >= 1);
        assert_eq!(single, 1 + 640 / RETRY as usize, "{single} {stream}");
        let (single, stream) = run(60, 100, 640);
        assert_eq!(stream, 1 + 640 / RETRY as usize, "{single} {stream}");
        // Both ways are tried before any is preferred.
        assert_eq!(run(60, 100, 2), (1, 1));
    }
}
