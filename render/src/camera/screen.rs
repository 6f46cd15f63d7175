//! The `screen` node: how a camera's view is rasterised.
//!
//! Conventions (NSI manual §3.15, spec §E.17):
//! - `resolution` is the display window, pixels `0..xres` × `0..yres`, y down.
//! - `screenwindow` (bottom-left, top-right) is the screen-space rectangle that the
//!   display window covers; its default is `[-f, -1]–[f, 1]` with
//!   `f = xres · pixelaspectratio / yres`, so the *vertical* unit span `[-1, 1]` is the
//!   one the perspective `fov` opens up.
//! - `crop` (top-left, bottom-right, NDC in `[0, 1]`, y down) selects the pixels
//!   rendered: pixel x is in when `ceil(xres·left) ≤ x < ceil(xres·right)` (RenderMan's
//!   rule, so adjacent crops tile the image without gaps or overlaps).
//! - `overscan` (left, top, right, bottom) adds pixels outside the display window on
//!   the sides where the crop reaches the frame's edge; the data window is the crop
//!   window grown that way, and the mapping to screen space continues past the window.

use glam::DVec2;

use super::bucket::{BucketOrder, buckets};
use super::rect::{PixelRect, clamp_i32};
use super::warning::Warning;

/// Side length above which a resolution is refused: larger frames cannot fit a film.
pub const MAX_RESOLUTION: u32 = 65_536;
/// Pixel count above which a resolution is refused (16384², about 268 M pixels).
pub const MAX_PIXELS: u64 = 1 << 28;
/// Cap on camera samples per pixel, so a typo cannot schedule years of work.
pub const MAX_OVERSAMPLING: u32 = 1 << 20;
/// Used when `resolution` is missing or unusable (RenderMan's default format).
pub const DEFAULT_RESOLUTION: [u32; 2] = [640, 480];

/// The screen's attributes as they come from the scene, before validation.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ScreenParams {
    pub resolution: Option<[i32; 2]>,
    pub oversampling: Option<i32>,
    /// Top-left and bottom-right, NDC.
    pub crop: Option<[[f32; 2]; 2]>,
    /// Top-left and bottom-right, pixels.
    pub prioritywindow: Option<[[i32; 2]; 2]>,
    /// Bottom-left and top-right, screen space.
    pub screenwindow: Option<[[f64; 2]; 2]>,
    /// Left, top, right, bottom in pixels, stored as two pairs as in NSI.
    pub overscan: Option<[[i32; 2]; 2]>,
    pub pixelaspectratio: Option<f32>,
}

/// Screen-space rectangle covered by the display window.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ScreenWindow {
    pub left: f64,
    pub bottom: f64,
    pub right: f64,
    pub top: f64,
}

/// Extra pixels outside the display window, per side.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Overscan {
    pub left: u32,
    pub top: u32,
    pub right: u32,
    pub bottom: u32,
}

/// A validated screen.
#[derive(Clone, Debug, PartialEq)]
pub struct Screen {
    pub resolution: [u32; 2],
    pub oversampling: u32,
    /// Top-left and bottom-right in NDC, ordered and inside `[0, 1]`.
    pub crop: [[f32; 2]; 2],
    pub screen_window: ScreenWindow,
    pub pixel_aspect_ratio: f64,
    /// Already clipped to the data window; `None` when absent or empty.
    pub priority_window: Option<PixelRect>,
    pub overscan: Overscan,
}

impl Default for Screen {
    fn default() -> Self {
        Screen::decode(&ScreenParams::default()).0
    }
}

impl Screen {
    /// Validates every attribute, replacing bad ones by their defaults with a warning.
    /// Never fails: a screen always yields a renderable frame.
    pub fn decode(p: &ScreenParams) -> (Screen, Vec<Warning>) {
        let mut warnings = Vec::new();
        let resolution = decode_resolution(p.resolution, &mut warnings);
        let oversampling = match p.oversampling {
            None => 1,
            Some(n) if n < 1 => {
                warnings.push(Warning::new(
                    "oversampling",
                    format!("{n} is not positive; using 1"),
                ));
                1
            }
            Some(n) if n as u32 > MAX_OVERSAMPLING => {
                warnings.push(Warning::new(
                    "oversampling",
                    format!("{n} is above the limit; using {MAX_OVERSAMPLING}"),
                ));
                MAX_OVERSAMPLING
            }
            Some(n) => n as u32,
        };
        let pixel_aspect_ratio = match p.pixelaspectratio {
            None => 1.0,
            Some(r) if r.is_finite() && r > 0.0 => r as f64,
            Some(r) => {
                warnings.push(Warning::new(
                    "pixelaspectratio",
                    format!("{r} is not a positive finite number; using 1"),
                ));
                1.0
            }
        };
        let crop = decode_crop(p.crop, resolution, &mut warnings);
        let screen_window = decode_screen_window(
            p.screenwindow,
            resolution,
            pixel_aspect_ratio,
            &mut warnings,
        );
        let overscan = decode_overscan(p.overscan, &mut warnings);
        let mut screen = Screen {
            resolution,
            oversampling,
            crop,
            screen_window,
            pixel_aspect_ratio,
            priority_window: None,
            overscan,
        };
        if screen.data_window().area() > MAX_PIXELS {
            warnings.push(Warning::new(
                "overscan",
                format!("makes the image larger than {MAX_PIXELS} pixels; using none"),
            ));
            screen.overscan = Overscan::default();
        }
        screen.priority_window = p.prioritywindow.and_then(|[[x0, y0], [x1, y1]]| {
            // Corners may come in any order; the window is the pixels between them.
            let r = PixelRect::new(x0.min(x1), y0.min(y1), x0.max(x1), y0.max(y1));
            let clipped = r.intersect(&screen.data_window());
            if clipped.is_empty() {
                warnings.push(Warning::new(
                    "prioritywindow",
                    "covers no rendered pixel; ignored",
                ));
                None
            } else {
                Some(clipped)
            }
        });
        (screen, warnings)
    }

    /// The full frame: pixels `0..xres` × `0..yres`.
    pub fn display_window(&self) -> PixelRect {
        PixelRect::from_size(self.resolution[0], self.resolution[1])
    }

    /// The pixels selected by `crop`, never empty.
    pub fn crop_window(&self) -> PixelRect {
        crop_pixels(self.crop, self.resolution)
    }

    /// The pixels to render and write: the crop window plus overscan on the sides where
    /// the crop touches the frame's edge.
    pub fn data_window(&self) -> PixelRect {
        let c = self.crop_window();
        let d = self.display_window();
        let grow = |edge: i32, frame: i32, by: u32, sign: i64| {
            if edge == frame {
                clamp_i32(edge as i64 + sign * by as i64)
            } else {
                edge
            }
        };
        PixelRect::new(
            grow(c.x0, d.x0, self.overscan.left, -1),
            grow(c.y0, d.y0, self.overscan.top, -1),
            grow(c.x1, d.x1, self.overscan.right, 1),
            grow(c.y1, d.y1, self.overscan.bottom, 1),
        )
    }

    /// The buckets of the data window in `order`, those touching the priority window
    /// first.
    pub fn buckets(&self, size: u32, order: BucketOrder) -> Vec<PixelRect> {
        buckets(self.data_window(), size, order, self.priority_window)
    }

    /// Maps a raster position (pixels, y down, any real value) to screen space.
    pub fn raster_to_screen(&self, raster: DVec2) -> DVec2 {
        let w = self.screen_window;
        DVec2::new(
            w.left + (w.right - w.left) * raster.x / self.resolution[0] as f64,
            w.top - (w.top - w.bottom) * raster.y / self.resolution[1] as f64,
        )
    }

    /// The screen-space change per pixel step in x and in y.
    pub fn screen_per_pixel(&self) -> DVec2 {
        let w = self.screen_window;
        DVec2::new(
            (w.right - w.left) / self.resolution[0] as f64,
            -(w.top - w.bottom) / self.resolution[1] as f64,
        )
    }
}

fn decode_resolution(r: Option<[i32; 2]>, warnings: &mut Vec<Warning>) -> [u32; 2] {
    let Some([x, y]) = r else {
        warnings.push(Warning::new(
            "resolution",
            format!(
                "missing; using {}x{}",
                DEFAULT_RESOLUTION[0], DEFAULT_RESOLUTION[1]
            ),
        ));
        return DEFAULT_RESOLUTION;
    };
    let fits = |v: i32| v >= 1 && v as u32 <= MAX_RESOLUTION;
    if !fits(x) || !fits(y) || x as u64 * y as u64 > MAX_PIXELS {
        warnings.push(Warning::new(
            "resolution",
            format!(
                "{x}x{y} is not a usable size (1 to {MAX_RESOLUTION} per side, at most \
                 {MAX_PIXELS} pixels); using {}x{}",
                DEFAULT_RESOLUTION[0], DEFAULT_RESOLUTION[1]
            ),
        ));
        return DEFAULT_RESOLUTION;
    }
    [x as u32, y as u32]
}

fn decode_crop(
    c: Option<[[f32; 2]; 2]>,
    resolution: [u32; 2],
    warnings: &mut Vec<Warning>,
) -> [[f32; 2]; 2] {
    const FULL: [[f32; 2]; 2] = [[0.0, 0.0], [1.0, 1.0]];
    let Some([[l, t], [r, b]]) = c else {
        return FULL;
    };
    if ![l, t, r, b].iter().all(|v| v.is_finite()) {
        warnings.push(Warning::new(
            "crop",
            "has a non-finite corner; using the full frame",
        ));
        return FULL;
    }
    let clamp = |v: f32| v.clamp(0.0, 1.0);
    let crop = [
        [clamp(l.min(r)), clamp(t.min(b))],
        [clamp(l.max(r)), clamp(t.max(b))],
    ];
    if crop_pixels_raw(crop, resolution).is_empty() {
        warnings.push(Warning::new(
            "crop",
            format!("[{l} {t}] [{r} {b}] selects no pixel; using the full frame"),
        ));
        return FULL;
    }
    crop
}

const CROP_TOLERANCE: f64 = 0.01;

fn crop_pixels_raw(crop: [[f32; 2]; 2], resolution: [u32; 2]) -> PixelRect {
    // NDC comes as f32, so 0.1 is 0.100000001: without the tolerance `ceil` would move
    // an edge meant to be on pixel 4 of 40 to pixel 5. f32's error is below 0.004 px at
    // the largest resolution; a hundredth of a pixel absorbs it. Adjacent crops share
    // edge values, so they still tile the frame exactly.
    let px = |v: f32, n: u32| (n as f64 * v as f64 - CROP_TOLERANCE).ceil() as i32;
    PixelRect::new(
        px(crop[0][0], resolution[0]),
        px(crop[0][1], resolution[1]),
        px(crop[1][0], resolution[0]),
        px(crop[1][1], resolution[1]),
    )
}

fn crop_pixels(crop: [[f32; 2]; 2], resolution: [u32; 2]) -> PixelRect {
    let r = crop_pixels_raw(crop, resolution);
    if r.is_empty() {
        PixelRect::from_size(resolution[0], resolution[1])
    } else {
        r
    }
}

fn decode_screen_window(
    w: Option<[[f64; 2]; 2]>,
    resolution: [u32; 2],
    pixel_aspect_ratio: f64,
    warnings: &mut Vec<Warning>,
) -> ScreenWindow {
    let f = resolution[0] as f64 * pixel_aspect_ratio / resolution[1] as f64;
    let default = ScreenWindow {
        left: -f,
        bottom: -1.0,
        right: f,
        top: 1.0,
    };
    let Some([[left, bottom], [right, top]]) = w else {
        return default;
    };
    let finite = [left, bottom, right, top].iter().all(|v| v.is_finite());
    // Reversed windows are kept: they mirror the image, which is a legitimate request.
    if !finite
        || left == right
        || bottom == top
        || !(right - left).is_finite()
        || !(top - bottom).is_finite()
    {
        warnings.push(Warning::new(
            "screenwindow",
            format!("[{left} {bottom}] [{right} {top}] is degenerate; using [-{f} -1] [{f} 1]"),
        ));
        return default;
    }
    ScreenWindow {
        left,
        bottom,
        right,
        top,
    }
}

fn decode_overscan(o: Option<[[i32; 2]; 2]>, warnings: &mut Vec<Warning>) -> Overscan {
    let Some([[l, t], [r, b]]) = o else {
        return Overscan::default();
    };
    let side = |v: i32, warnings: &mut Vec<Warning>| -> u32 {
        if v < 0 {
            warnings.push(Warning::new(
                "overscan",
                format!("{v} is negative; using 0"),
            ));
            0
        } else if v as u32 > MAX_RESOLUTION {
            warnings.push(Warning::new(
                "overscan",
                format!("{v} is above {MAX_RESOLUTION}; using {MAX_RESOLUTION}"),
            ));
            MAX_RESOLUTION
        } else {
            v as u32
        }
    };
    Overscan {
        left: side(l, warnings),
        top: side(t, warnings),
        right: side(r, warnings),
        bottom: side(b, warnings),
    }
}
