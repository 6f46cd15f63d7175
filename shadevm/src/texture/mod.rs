//! Textures for OSL's `texture()`, `environment()` (lat-long) and `gettextureinfo()`: EXR images
//! with filtered lookups following OpenImageIO's `TextureSystem`, which is what OSL's own
//! renderer services call and what shader writers' expectations are built on.
//!
//! # Conventions and policies (OIIO references in brackets)
//!
//! * **Coordinates**: (s, t) in [0, 1] spans the image; s = 0 is the left edge, t = 0 the
//!   top (the first scanline); texel (i, j) has its centre at ((i + 0.5)/w, (j + 0.5)/h).
//!   [texturesys.cpp `st_to_texel`: `s * width - 0.5`; OIIO's `flip_t` attribute off.]
//! * **Wrap**: [`Wrap::Default`] means the file's `wrapmodes` attribute (written by
//!   `maketx`), else black [`ImageCacheFile` starts at `WrapBlack`; OIIO PR #214]. Black
//!   texels are 0 in every channel, alpha included.
//! * **Channels**: `out[c]` is file channel `firstchannel + c`; channels the file lacks get
//!   `fill`. So a 3-channel lookup of a 1-channel file gives `(Y, fill, fill)`, as OIIO does
//!   by default; [`TextureSystem::set_gray_to_rgb`] turns on OIIO's `gray_to_rgb` attribute
//!   (`(Y, Y, Y)`, and `(Y, Y, Y, A)` for a Y+A file with alpha) [`fill_gray_channels`,
//!   applied only with `firstchannel == 0`].
//! * **Alpha**: the channel right after the requested ones, `firstchannel + out.len()`, else
//!   `fill`: OSL asks OIIO for `nchannels + 1` channels and takes the last as alpha, so an
//!   RGB file's alpha is `fill` (0 by default), not 1 [OSL `optexture.cpp`].
//! * **Missing files**: with `missingcolor` set, `out` gets it, alpha gets `missingalpha`,
//!   and the lookup is `Ok`; otherwise `out` and alpha get `fill` and the error comes back
//!   [`missing_texture`]. A file that fails to load is remembered with its error: one read
//!   attempt, not one per lookup.
//! * **Filtering**: level `log2` of the footprint in texels (longer derivative axis times
//!   `width`, plus `blur`), trilinear between the two nearest levels, `interp` within a
//!   level; isotropic only (no anisotropic probes), which over-blurs oblique views rather
//!   than aliasing. Bicubic is the B-spline OIIO uses; smartbicubic is bicubic when only
//!   level 0 is read, bilinear otherwise.
//! * **Non-finite input** never panics and never makes NaN from finite texels: a NaN or
//!   infinite s or t reads nothing (0 in the file's channels, `fill` beyond, alpha likewise),
//!   NaN derivatives count as 0, infinite ones select the coarsest level (the average).
//! * **Memory**: whole MIP levels are cached, least recently used evicted first, and the
//!   resident total never exceeds `max_bytes`. A level larger than the whole budget is
//!   decoded for the lookup and dropped (correct, but every such lookup re-reads the file:
//!   budget above the largest level you use). Files are not re-checked on disk:
//!   [`TextureSystem::invalidate`] forgets one so the next lookup reloads it.

mod cache;
mod error;
mod files;
mod filter;
mod image;
mod mip;
mod options;
mod wrap;

use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering::Relaxed};

pub use error::TextureError;
pub use image::ImageLevel;
pub use options::{Interp, TextureOpt};
pub use wrap::Wrap;

use cache::LevelCache;
use files::{FileInfo, FileTable, Pyramid};
use filter::Footprint;

/// Most channels (including alpha) one lookup may ask for: the lookup gathers them on the
/// stack. OSL asks for at most 4.
pub const MAX_LOOKUP_CHANNELS: usize = 64;

/// Counters since creation (`hits`/`misses`/`evictions` count level fetches; a trilinear
/// lookup fetches two levels).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct TextureStats {
    pub hits: u64,
    pub misses: u64,
    pub evictions: u64,
    /// Pixel bytes of the levels resident now; never above `max_bytes`.
    pub bytes: usize,
    pub max_bytes: usize,
    /// Times a file was decoded: first loads plus re-reads after eviction.
    pub decodes: u64,
    pub files_loaded: usize,
    pub files_failed: usize,
}

/// Where [`TextureSystem::texture_info`] writes its answer: the destination's type decides
/// which answers fit (OIIO's `datatype`).
pub enum InfoDest<'a> {
    Int(&'a mut [i32]),
    Float(&'a mut [f32]),
    Str(&'a mut String),
}

/// Filtered texture lookups over a shared, memory-bounded cache. `Send + Sync`: one instance
/// serves every render thread through `&self`.
pub struct TextureSystem {
    files: FileTable,
    cache: LevelCache,
    gray_to_rgb: AtomicBool,
}

impl TextureSystem {
    /// A texture system holding at most `max_bytes` of pixel data.
    pub fn new(max_bytes: usize) -> Self {
        Self {
            files: FileTable::new(),
            cache: LevelCache::new(max_bytes),
            gray_to_rgb: AtomicBool::new(false),
        }
    }

    /// Changes the budget, evicting at once if it shrank.
    pub fn set_max_bytes(&self, max_bytes: usize) {
        self.cache.set_max_bytes(max_bytes);
    }

    /// OIIO's `gray_to_rgb` attribute (default off): replicate a 1-channel file's channel
    /// into green and blue of colour lookups.
    pub fn set_gray_to_rgb(&self, on: bool) {
        self.gray_to_rgb.store(on, Relaxed);
    }

    pub fn stats(&self) -> TextureStats {
        let (files_loaded, files_failed) = self.files.counts();
        TextureStats {
            hits: self.cache.hits.load(Relaxed),
            misses: self.cache.misses.load(Relaxed),
            evictions: self.cache.evictions.load(Relaxed),
            bytes: self.cache.bytes(),
            max_bytes: self.cache.max_bytes(),
            decodes: self.files.decodes.load(Relaxed),
            files_loaded,
            files_failed,
        }
    }

    /// Forgets one file (its pixels and any remembered error); the next lookup reloads it.
    pub fn invalidate(&self, path: &str) {
        if let Some(id) = self.files.remove(path) {
            self.cache.remove_file(id);
        }
    }

    /// Forgets every file.
    pub fn invalidate_all(&self) {
        self.files.clear();
        self.cache.clear();
    }

    /// Level 0 of a file at full resolution, for building importance-sampling tables (e.g. of
    /// a lat-long environment). Goes through the cache like any lookup.
    pub fn image(&self, path: &str) -> Result<Arc<ImageLevel>, TextureError> {
        let (info, mut fresh) = self
            .files
            .get(path, |info, pyramid| self.publish(info, pyramid));
        let info = info?;
        self.level(path, &info, 0, &mut fresh)
    }

    /// One filtered lookup at (s, t) with screen-space derivatives; see the module docs for
    /// every convention. `out.len()` channels are written (1 or 3 from OSL, any number up to
    /// [`MAX_LOOKUP_CHANNELS`] including alpha), and `alpha` if given. On error, `out` and
    /// `alpha` still hold defined values (`fill`).
    #[allow(clippy::too_many_arguments)] // mirrors OIIO's `texture()`, which OSL maps onto
    pub fn texture(
        &self,
        path: &str,
        opt: &TextureOpt,
        s: f32,
        t: f32,
        dsdx: f32,
        dtdx: f32,
        dsdy: f32,
        dtdy: f32,
        out: &mut [f32],
        alpha: Option<&mut f32>,
    ) -> Result<(), TextureError> {
        let nout = out.len();
        let n = nout + usize::from(alpha.is_some());
        if n > MAX_LOOKUP_CHANNELS {
            fill_out(out, alpha, opt.fill, opt.fill);
            return Err(TextureError::new(
                path,
                format!("{n} channels requested, at most {MAX_LOOKUP_CHANNELS} supported"),
            ));
        }
        let (info, mut fresh) = self
            .files
            .get(path, |info, pyramid| self.publish(info, pyramid));
        let info = match info {
            Ok(info) => info,
            Err(e) => return missing(opt, out, alpha, e),
        };

        let mut buf = [0.0f32; MAX_LOOKUP_CHANNELS];
        let first = opt.firstchannel as usize;
        let actual = info.channels.saturating_sub(first).min(n);
        buf[actual..n].fill(opt.fill);

        if actual > 0 && s.is_finite() && t.is_finite() {
            let footprint = Footprint {
                dsdx,
                dtdx,
                dsdy,
                dtdy,
                width: opt.width,
                blur: opt.blur,
            };
            let blend = footprint.levels(info.width, info.height, info.nlevels);
            let interp = match (opt.interp, blend.second) {
                (Interp::SmartBicubic, None) if blend.first == 0 => Interp::Bicubic,
                (i, _) => i,
            };
            let swrap = opt.swrap.resolve(info.swrap);
            let twrap = opt.twrap.resolve(info.twrap);
            let (w0, w1) = match blend.second {
                Some((_, w)) => (1.0 - w, w),
                None => (1.0, 0.0),
            };
            let reads = [(blend.first, w0)]
                .into_iter()
                .chain(blend.second.map(|(l, _)| (l, w1)));
            for (l, weight) in reads {
                let level = match self.level(path, &info, l, &mut fresh) {
                    Ok(level) => level,
                    Err(e) => return missing(opt, out, alpha, e),
                };
                // The level's own channel count bounds the read, whatever the header said.
                let actual = actual.min(level.channels().saturating_sub(first));
                let dst = &mut buf[..actual];
                filter::accumulate(&level, s, t, swrap, twrap, interp, first, dst, weight);
            }
        }

        if self.gray_to_rgb.load(Relaxed) && actual < n && first == 0 {
            gray_to_rgb(&info, &mut buf[..n]);
        }
        out.copy_from_slice(&buf[..nout]);
        if let Some(a) = alpha {
            *a = buf[nout];
        }
        Ok(())
    }

    /// OIIO's `environment()` on a lat-long map (every file is read as one): direction `r`
    /// (not necessarily unit) with its screen-space derivatives. The direction maps to
    /// (s, t) as OIIO's `vector_to_latlong`: z up, `s = atan2(y, x)/2π + ½`,
    /// `t = ½ − atan2(z, hypot(x, y))/π`; with the file's `oiio:updirection` "y",
    /// `s = atan2(−x, z)/2π + ½`, `t = ½ − atan2(y, hypot(z, −x))/π`; NaN becomes 0. s wraps
    /// periodically and t clamps, whatever `opt` says. The filter is OIIO's angular one:
    /// each axis the angle between `r` and `r + dr`, at least 1e-8, times `width` plus
    /// `blur` (radians), a radian being height/π texels; then, as [`Self::texture`],
    /// isotropic on the longer axis (OIIO probes anisotropically along it) with the same
    /// level blend and interpolation. Channels, alpha, fill and missing files as `texture`.
    #[allow(clippy::too_many_arguments)] // mirrors OIIO's `environment()`
    pub fn environment(
        &self,
        path: &str,
        opt: &TextureOpt,
        r: glam::Vec3,
        drdx: glam::Vec3,
        drdy: glam::Vec3,
        out: &mut [f32],
        alpha: Option<&mut f32>,
    ) -> Result<(), TextureError> {
        let y_up = match self
            .files
            .get(path, |info, pyramid| self.publish(info, pyramid))
        {
            (Ok(info), _) => info.y_up,
            (Err(_), _) => false, // `texture` reports it, or uses missingcolor
        };
        // Imath's normalize leaves a zero vector alone.
        let unit = |v: glam::Vec3| {
            let l = v.length();
            if l == 0.0 { v } else { v / l }
        };
        let (ru, rx, ry) = (unit(r), unit(r + drdx), unit(r + drdy));
        let safe_acos = |c: f32| {
            if c >= 1.0 {
                0.0
            } else if c <= -1.0 {
                std::f32::consts::PI
            } else {
                c.acos()
            }
        };
        // std::max(a, b) keeps a NaN first operand.
        let at_least = |a: f32| if a < 1e-8 { 1e-8 } else { a };
        let xfilt = at_least(safe_acos(ru.dot(rx))) * opt.width + opt.blur;
        let yfilt = at_least(safe_acos(ru.dot(ry))) * opt.width + opt.blur;
        let major = if xfilt >= yfilt { xfilt } else { yfilt };
        let (s, t) = latlong(ru, y_up);
        let o = TextureOpt {
            swrap: Wrap::Periodic,
            twrap: Wrap::Clamp,
            width: 1.0,
            blur: 0.0,
            ..*opt
        };
        // A t-extent of major/π is height·major/π level-0 texels.
        let dt = major / std::f32::consts::PI;
        self.texture(path, &o, s, t, 0.0, dt, 0.0, 0.0, out, alpha)
    }

    /// OIIO's `get_texture_info` for OSL's `gettextureinfo`: `Ok(true)` when `name` is
    /// known and `dest` has its type, having written the answer; `Ok(false)` (nothing
    /// written, no error) otherwise. A file that is missing or cannot be read answers
    /// "exists" with 0 and every other name with its error. The names:
    ///
    /// * `exists` (int): 1 when the file loads;
    /// * `resolution` (int[2] width, height; int[3] adds depth 1), `channels` (int),
    ///   `subimages` (int, 1: one layer is read);
    /// * `type` and `textureformat` (string): "Plain Texture";
    /// * `datawindow` and `displaywindow` (int[4] `xmin, ymin, xmax, ymax`; int[6] with z
    ///   0, 0 between);
    /// * `averagecolor` (floats: the mean of channel c for each of the destination's values,
    ///   0 past the file's channels), `averagealpha` (float, files with an alpha channel):
    ///   the coarsest MIP level's texel, which is the image mean.
    pub fn texture_info(
        &self,
        path: &str,
        name: &str,
        dest: InfoDest<'_>,
    ) -> Result<bool, TextureError> {
        let (info, mut fresh) = self
            .files
            .get(path, |info, pyramid| self.publish(info, pyramid));
        let info = match info {
            Ok(info) => info,
            Err(e) => {
                return match (name, dest) {
                    ("exists", InfoDest::Int([v])) => {
                        *v = 0;
                        Ok(true)
                    }
                    _ => Err(e),
                };
            }
        };
        let window = |w: [i32; 4], d: &mut [i32]| match d.len() {
            4 => {
                d.copy_from_slice(&w);
                true
            }
            6 => {
                d.copy_from_slice(&[w[0], w[1], 0, w[2], w[3], 0]);
                true
            }
            _ => false,
        };
        Ok(match (name, dest) {
            ("exists", InfoDest::Int([v])) => {
                *v = 1;
                true
            }
            ("resolution", InfoDest::Int(d)) if d.len() == 2 || d.len() == 3 => {
                d[0] = info.width as i32;
                d[1] = info.height as i32;
                if d.len() == 3 {
                    d[2] = 1;
                }
                true
            }
            ("channels", InfoDest::Int([v])) => {
                *v = info.channels as i32;
                true
            }
            ("subimages", InfoDest::Int([v])) => {
                *v = 1;
                true
            }
            ("type" | "textureformat", InfoDest::Str(s)) => {
                *s = "Plain Texture".to_string();
                true
            }
            ("datawindow", InfoDest::Int(d)) => window(info.data_window, d),
            ("displaywindow", InfoDest::Int(d)) => window(info.display_window, d),
            ("averagecolor", InfoDest::Float(d)) => {
                let top = self.level(path, &info, info.nlevels - 1, &mut fresh)?;
                let mean = top.texel(0, 0);
                for (c, v) in d.iter_mut().enumerate() {
                    *v = mean.get(c).copied().unwrap_or(0.0);
                }
                true
            }
            ("averagealpha", InfoDest::Float([v])) => match info.alpha_channel {
                Some(a) => {
                    let top = self.level(path, &info, info.nlevels - 1, &mut fresh)?;
                    *v = top.texel(0, 0)[a];
                    true
                }
                None => false,
            },
            _ => false,
        })
    }

    /// Caches the levels of a file just decoded, as far as they fit without evicting.
    fn publish(&self, info: &FileInfo, pyramid: &Pyramid) {
        for (i, level) in pyramid.iter().enumerate() {
            self.cache.insert((info.id, i), level.clone(), false);
        }
    }

    /// Level `l` of a file: from the cache, else from the pyramid this lookup already
    /// decoded, else by decoding the file again.
    fn level(
        &self,
        path: &str,
        info: &FileInfo,
        l: usize,
        fresh: &mut Option<Pyramid>,
    ) -> Result<Arc<ImageLevel>, TextureError> {
        if let Some(level) = self.cache.get((info.id, l)) {
            return Ok(level);
        }
        let pyramid = match fresh {
            Some(p) => p,
            None => fresh.insert(self.files.reload(path, info)?),
        };
        let l = l.min(pyramid.len() - 1); // mip::build always yields level 0
        let wanted = pyramid[l].clone();
        self.cache.insert((info.id, l), wanted.clone(), true);
        // The decode made every level; keep the others if they fit without evicting, since
        // the neighbouring level is likely the next one a trilinear lookup needs.
        for (i, level) in pyramid.iter().enumerate() {
            if i != l {
                self.cache.insert((info.id, i), level.clone(), false);
            }
        }
        Ok(wanted)
    }
}

/// OIIO's `vector_to_latlong`.
pub fn latlong(r: glam::Vec3, y_up: bool) -> (f32, f32) {
    use std::f32::consts::PI;
    let (s, t) = if y_up {
        (
            (-r.x).atan2(r.z) / (2.0 * PI) + 0.5,
            0.5 - r.y.atan2(r.z.hypot(-r.x)) / PI,
        )
    } else {
        (
            r.y.atan2(r.x) / (2.0 * PI) + 0.5,
            0.5 - r.z.atan2(r.x.hypot(r.y)) / PI,
        )
    };
    (
        if s.is_nan() { 0.0 } else { s },
        if t.is_nan() { 0.0 } else { t },
    )
}

/// OIIO's `fill_gray_channels`, on the lookup's channels (colour then alpha).
fn gray_to_rgb(info: &FileInfo, buf: &mut [f32]) {
    let n = buf.len();
    if info.channels == 1 && n >= 3 {
        buf[1] = buf[0];
        buf[2] = buf[0];
    } else if info.channels == 2 && n == 4 && info.alpha_channel == Some(1) {
        let a = buf[1];
        buf[1] = buf[0];
        buf[2] = buf[0];
        buf[3] = a;
    }
}

fn missing(
    opt: &TextureOpt,
    out: &mut [f32],
    alpha: Option<&mut f32>,
    e: TextureError,
) -> Result<(), TextureError> {
    match opt.missingcolor {
        Some(mc) => {
            for (c, o) in out.iter_mut().enumerate() {
                *o = mc[c.min(3)];
            }
            if let Some(a) = alpha {
                *a = opt.missingalpha;
            }
            Ok(())
        }
        None => {
            fill_out(out, alpha, opt.fill, opt.fill);
            Err(e)
        }
    }
}

fn fill_out(out: &mut [f32], alpha: Option<&mut f32>, v: f32, a: f32) {
    out.fill(v);
    if let Some(alpha) = alpha {
        *alpha = a;
    }
}
