//! The table of files a texture system has seen: header facts of the loaded ones, the error
//! of the failed ones. Entries stay until `invalidate`; pixel data lives in the level cache.

use std::collections::HashMap;
use std::path::Path;
use std::sync::atomic::{AtomicU64, Ordering::Relaxed};
use std::sync::{Arc, OnceLock, PoisonError, RwLock};

use super::error::TextureError;
use super::image::{ImageLevel, load_exr};
use super::mip;
use super::wrap::Wrap;

/// What lookups need to know about a file without touching its pixels.
#[derive(Debug)]
pub(crate) struct FileInfo {
    /// Unique for the life of the texture system; keys the file's levels in the cache.
    pub id: u64,
    pub width: usize,
    pub height: usize,
    pub channels: usize,
    pub alpha_channel: Option<usize>,
    #[allow(dead_code)] // kept for diagnostics (Debug) and future channel-by-name lookups
    pub channel_names: Vec<String>,
    pub nlevels: usize,
    pub swrap: Wrap,
    pub twrap: Wrap,
    /// Inclusive `[xmin, ymin, xmax, ymax]` of the data and display windows.
    pub data_window: [i32; 4],
    pub display_window: [i32; 4],
    /// A lat-long environment with +y up (`oiio:updirection`), else +z.
    pub y_up: bool,
    /// Set when a later re-read (after eviction) fails: the file is then treated as missing
    /// from that point on, with this error, instead of re-trying on every lookup.
    pub broken: OnceLock<TextureError>,
}

/// A file's pyramid, when this call just decoded it.
pub(crate) type Pyramid = Vec<Arc<ImageLevel>>;

/// One slot per path; `OnceLock` so that when many threads meet a new file at once, one
/// decodes it and the others wait for that result rather than decoding it again.
type Slot = Arc<OnceLock<Result<Arc<FileInfo>, TextureError>>>;

pub(crate) struct FileTable {
    slots: RwLock<HashMap<String, Slot>>,
    next_id: AtomicU64,
    pub decodes: AtomicU64,
}

impl FileTable {
    pub fn new() -> Self {
        Self {
            slots: RwLock::default(),
            next_id: AtomicU64::new(0),
            decodes: AtomicU64::new(0),
        }
    }

    /// The file's info, loading it on first use. When this call did the load, the decoded
    /// pyramid comes back too, so the caller can use it without a second decode; `publish`
    /// sees it first, before any thread waiting for the same file is released, so that the
    /// waiters find its levels cached instead of decoding the file again.
    pub fn get(
        &self,
        path: &str,
        publish: impl FnOnce(&FileInfo, &Pyramid),
    ) -> (Result<Arc<FileInfo>, TextureError>, Option<Pyramid>) {
        let slot = self.slot(path);
        let mut fresh = None;
        let result = slot
            .get_or_init(|| {
                let (info, pyramid) = self.load(path)?;
                publish(&info, &pyramid);
                fresh = Some(pyramid);
                Ok(Arc::new(info))
            })
            .clone();
        let result = result.and_then(|info| match info.broken.get() {
            Some(e) => Err(e.clone()),
            None => Ok(info),
        });
        (result, fresh)
    }

    fn slot(&self, path: &str) -> Slot {
        if let Some(s) = self
            .slots
            .read()
            .unwrap_or_else(PoisonError::into_inner)
            .get(path)
        {
            return s.clone();
        }
        let mut slots = self.slots.write().unwrap_or_else(PoisonError::into_inner);
        slots.entry(path.to_owned()).or_default().clone()
    }

    fn load(&self, path: &str) -> Result<(FileInfo, Pyramid), TextureError> {
        let loaded = self.decode(path)?;
        let level0 = &loaded.level;
        let info = FileInfo {
            id: self.next_id.fetch_add(1, Relaxed),
            width: level0.width(),
            height: level0.height(),
            channels: level0.channels(),
            alpha_channel: loaded.alpha_channel,
            channel_names: loaded.channel_names,
            nlevels: mip::level_sizes(level0.width(), level0.height()).len(),
            swrap: loaded.swrap,
            twrap: loaded.twrap,
            data_window: loaded.data_window,
            display_window: loaded.display_window,
            y_up: loaded.y_up,
            broken: OnceLock::new(),
        };
        Ok((info, mip::build(loaded.level)))
    }

    fn decode(&self, path: &str) -> Result<super::image::LoadedImage, TextureError> {
        self.decodes.fetch_add(1, Relaxed);
        load_exr(Path::new(path)).map_err(|reason| TextureError::new(path, reason))
    }

    /// Decodes the file again (its levels were evicted). A file that changed shape on disk
    /// since its first load is refused rather than silently mixed with the old header:
    /// `invalidate` it to pick up the new contents.
    pub fn reload(&self, path: &str, info: &FileInfo) -> Result<Pyramid, TextureError> {
        let result = self.decode(path).and_then(|loaded| {
            let l = &loaded.level;
            if (l.width(), l.height(), l.channels()) != (info.width, info.height, info.channels) {
                return Err(TextureError::new(
                    path,
                    "file changed on disk since it was first loaded (invalidate it to reload)",
                ));
            }
            Ok(mip::build(loaded.level))
        });
        if let Err(e) = &result {
            let _ = info.broken.set(e.clone());
        }
        result
    }

    /// Forgets the file; returns its cache id if it had loaded.
    pub fn remove(&self, path: &str) -> Option<u64> {
        let slot = self
            .slots
            .write()
            .unwrap_or_else(PoisonError::into_inner)
            .remove(path)?;
        slot.get().and_then(|r| r.as_ref().ok()).map(|i| i.id)
    }

    pub fn clear(&self) {
        self.slots
            .write()
            .unwrap_or_else(PoisonError::into_inner)
            .clear();
    }

    /// (loaded, failed) file counts.
    pub fn counts(&self) -> (usize, usize) {
        let slots = self.slots.read().unwrap_or_else(PoisonError::into_inner);
        let mut counts = (0, 0);
        for slot in slots.values() {
            match slot.get() {
                Some(Ok(info)) if info.broken.get().is_none() => counts.0 += 1,
                Some(_) => counts.1 += 1,
                None => {}
            }
        }
        counts
    }
}
