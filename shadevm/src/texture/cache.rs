//! The memory-bounded store of MIP levels, least-recently-used first out.
//!
//! Granularity is one whole MIP level of one file. The `exr` crate decodes whole images, so
//! a finer unit (tiles) would not make a miss any cheaper: every miss re-decodes the file
//! anyway. Levels are shared as `Arc`s, so eviction never pulls data from under a lookup
//! in flight; `bytes` counts what the cache holds, not what in-flight lookups still hold.

use std::collections::HashMap;
use std::sync::atomic::{AtomicU64, AtomicUsize, Ordering::Relaxed};
use std::sync::{Arc, PoisonError, RwLock};

use super::image::ImageLevel;

/// (file id, level index). File ids are never reused, so an invalidated file's stale levels
/// can never be mistaken for its reloaded ones.
pub(crate) type LevelKey = (u64, usize);

struct Entry {
    level: Arc<ImageLevel>,
    /// Clock value of the last access; written under the read lock, hence atomic.
    last_used: AtomicU64,
}

#[derive(Default)]
struct Inner {
    map: HashMap<LevelKey, Entry>,
    bytes: usize,
}

pub(crate) struct LevelCache {
    // An RwLock so that hits, the common case on many threads, only share-lock.
    inner: RwLock<Inner>,
    max_bytes: AtomicUsize,
    clock: AtomicU64,
    pub hits: AtomicU64,
    pub misses: AtomicU64,
    pub evictions: AtomicU64,
}

impl LevelCache {
    pub fn new(max_bytes: usize) -> Self {
        Self {
            inner: RwLock::default(),
            max_bytes: AtomicUsize::new(max_bytes),
            clock: AtomicU64::new(0),
            hits: AtomicU64::new(0),
            misses: AtomicU64::new(0),
            evictions: AtomicU64::new(0),
        }
    }

    // Nothing in this module panics while holding the lock, so a poisoned lock can only
    // come from a panic elsewhere unwinding through: the map is still consistent.
    fn read(&self) -> std::sync::RwLockReadGuard<'_, Inner> {
        self.inner.read().unwrap_or_else(PoisonError::into_inner)
    }

    fn write(&self) -> std::sync::RwLockWriteGuard<'_, Inner> {
        self.inner.write().unwrap_or_else(PoisonError::into_inner)
    }

    pub fn max_bytes(&self) -> usize {
        self.max_bytes.load(Relaxed)
    }

    pub fn bytes(&self) -> usize {
        self.read().bytes
    }

    /// The level if resident, marking it most recently used. Counts a hit or a miss.
    pub fn get(&self, key: LevelKey) -> Option<Arc<ImageLevel>> {
        let found = self.read().map.get(&key).map(|e| {
            e.last_used.store(self.clock.fetch_add(1, Relaxed), Relaxed);
            e.level.clone()
        });
        let counter = if found.is_some() {
            &self.hits
        } else {
            &self.misses
        };
        counter.fetch_add(1, Relaxed);
        found
    }

    /// Makes `level` resident. With `evict`, least recently used levels make room for it;
    /// without, it goes in only if it fits in the free space (used for the levels a decode
    /// produced besides the one asked for: worth keeping, not worth evicting anything for).
    /// A level larger than the whole budget is never resident: the caller uses it once and
    /// drops it. An already-resident key is left as is.
    pub fn insert(&self, key: LevelKey, level: Arc<ImageLevel>, evict: bool) {
        let size = level.bytes();
        let mut inner = self.write();
        let max = self.max_bytes();
        if inner.map.contains_key(&key) || size > max {
            return;
        }
        if inner.bytes + size > max {
            if !evict {
                return;
            }
            self.evict_to(&mut inner, max - size);
        }
        inner.bytes += size;
        let last_used = AtomicU64::new(self.clock.fetch_add(1, Relaxed));
        inner.map.insert(key, Entry { level, last_used });
    }

    /// Evicts least recently used levels until at most `target` bytes remain.
    fn evict_to(&self, inner: &mut Inner, target: usize) {
        while inner.bytes > target {
            // A linear scan: resident levels number in the hundreds at most, and eviction
            // is already paired with a file decode, which costs far more.
            let Some(key) = inner
                .map
                .iter()
                .min_by_key(|(_, e)| e.last_used.load(Relaxed))
                .map(|(k, _)| *k)
            else {
                break;
            };
            if let Some(e) = inner.map.remove(&key) {
                inner.bytes -= e.level.bytes();
                self.evictions.fetch_add(1, Relaxed);
            }
        }
    }

    pub fn set_max_bytes(&self, max: usize) {
        let mut inner = self.write();
        self.max_bytes.store(max, Relaxed);
        self.evict_to(&mut inner, max);
    }

    /// Drops every level of one file (not counted as evictions: nothing was pushed out).
    pub fn remove_file(&self, id: u64) {
        let mut inner = self.write();
        let mut freed = 0;
        inner.map.retain(|&(file, _), e| {
            let keep = file != id;
            if !keep {
                freed += e.level.bytes();
            }
            keep
        });
        inner.bytes -= freed;
    }

    pub fn clear(&self) {
        let mut inner = self.write();
        inner.map.clear();
        inner.bytes = 0;
    }
}
