//! Wrap modes: what a texel index outside `0..size` reads.
//!
//! Semantics follow OpenImageIO's `TextureOpt::Wrap` (texture.h, texturesys.cpp `wrap_*`
//! functions), which is what OSL's `texture(..., "wrap", name)` selects.

/// How texel indices outside the image are mapped back into it.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum Wrap {
    /// Use the file's own `wrapmodes` metadata (written by `maketx`), or else [`Wrap::Black`].
    /// This is OIIO's `WrapDefault`: `ImageCacheFile` starts with `WrapBlack` and only a
    /// `wrapmodes` attribute changes that.
    #[default]
    Default,
    /// Outside texels are zero in every channel (alpha too, not `fill`), as in OIIO.
    Black,
    /// Outside texels repeat the nearest edge texel.
    Clamp,
    /// The image tiles the plane.
    Periodic,
    /// The image tiles the plane, every other copy flipped, so edges meet seamlessly.
    Mirror,
}

impl Wrap {
    /// Parses an OSL/OIIO wrap name. `None` for an unknown name: OIIO's `decode_wrapmode`
    /// silently maps those to `default`, so callers wanting that exact behaviour write
    /// `Wrap::from_name(n).unwrap_or_default()`; returning `None` lets them warn first.
    pub fn from_name(name: &str) -> Option<Self> {
        Some(match name {
            "default" => Self::Default,
            "black" => Self::Black,
            "clamp" => Self::Clamp,
            // OIIO's pow2 and shared-border variants are optimisations/edge conventions of
            // periodic; for a flat (non-tiled-border) image they read the same texels.
            "periodic" | "periodic_pow2" | "periodic_sharedborder" => Self::Periodic,
            "mirror" => Self::Mirror,
            _ => return None,
        })
    }

    /// Replaces [`Wrap::Default`] by the file's own mode.
    pub(crate) fn resolve(self, file_default: Wrap) -> Wrap {
        match self {
            Self::Default => match file_default {
                Self::Default => Self::Black,
                w => w,
            },
            w => w,
        }
    }

    /// Maps texel index `i` into `0..size`, or `None` when the texel is black.
    ///
    /// `i` may be anything an `f64 -> i64` cast yields; `size` is at least 1 (zero-size
    /// images are rejected at load). The arithmetic uses `rem_euclid`, so huge indices from
    /// huge coordinates stay in range without overflow.
    #[inline]
    pub(crate) fn apply(self, i: i64, size: usize) -> Option<usize> {
        let n = size.max(1) as i64;
        if (0..n).contains(&i) {
            return Some(i as usize);
        }
        Some(match self {
            Self::Black | Self::Default => return None,
            Self::Clamp => i.clamp(0, n - 1) as usize,
            Self::Periodic => i.rem_euclid(n) as usize,
            Self::Mirror => {
                // Period 2n: 0..n forwards, n..2n backwards (OIIO `wrap_mirror`).
                let m = i.rem_euclid(2 * n);
                (if m < n { m } else { 2 * n - 1 - m }) as usize
            }
        })
    }
}
