//! `.global` settings of a frame.

use super::params::{f64_1, i32_1, string};
use crate::accel::BuildQuality;
use crate::camera::BucketOrder;
use nodal_engine::attributes::Attributes;

#[derive(Clone, Debug)]
pub struct RenderOptions {
    /// Worker threads: `numberofthreads` 0 = all cores, n > 0 = n, n < 0 = all but |n|.
    pub threads: usize,
    pub bucket_order: BucketOrder,
    pub bucket_size: u32,
    /// `bvh.quality`: `fast` (interactive edits) or `high` (final frames).
    pub bvh_quality: BuildQuality,
    /// `statistics.progress`.
    pub progress: bool,
    /// `frame`: seeds the sampling pattern.
    pub frame: f64,
}

impl RenderOptions {
    /// Reads `.global`; problems go to `warn`.
    pub fn decode(global: &Attributes, warn: &mut dyn FnMut(String)) -> RenderOptions {
        let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
        let threads = match i32_1(global, "numberofthreads").unwrap_or(0) {
            0 => cores,
            n if n > 0 => n as usize,
            n => cores.saturating_sub(n.unsigned_abs() as usize).max(1),
        };
        let (bucket_order, w) = BucketOrder::decode(string(global, "bucketorder").as_deref());
        if let Some(w) = w {
            warn(format!(".global: {w}"));
        }
        let bvh_quality = match string(global, "bvh.quality").as_deref() {
            None | Some("fast") => BuildQuality::Fast,
            Some("high") => BuildQuality::High,
            Some(other) => {
                warn(format!(
                    ".global: unknown \"bvh.quality\" \"{other}\" (fast, high); using fast"
                ));
                BuildQuality::Fast
            }
        };
        RenderOptions {
            threads,
            bucket_order,
            bucket_size: crate::camera::DEFAULT_BUCKET_SIZE,
            bvh_quality,
            progress: i32_1(global, "statistics.progress").unwrap_or(0) != 0,
            frame: f64_1(global, "frame").unwrap_or(0.0),
        }
    }
}
