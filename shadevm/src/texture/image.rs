//! One image resolution level in memory, and loading level 0 from an EXR file.

use std::path::Path;

use super::wrap::Wrap;

/// One resolution level: `width * height` pixels of `channels` interleaved `f32`s, row-major,
/// top row (the first scanline, t = 0) first. Immutable once built, shared through `Arc` so a
/// lookup can keep reading a level the cache has meanwhile evicted.
#[derive(Clone, Debug, PartialEq)]
pub struct ImageLevel {
    width: usize,
    height: usize,
    channels: usize,
    data: Vec<f32>,
}

impl ImageLevel {
    /// `None` unless all dimensions are non-zero and `data` holds exactly
    /// `width * height * channels` values: the filters index without further checks.
    pub fn new(width: usize, height: usize, channels: usize, data: Vec<f32>) -> Option<Self> {
        let len = width.checked_mul(height)?.checked_mul(channels)?;
        (width > 0 && height > 0 && channels > 0 && data.len() == len).then_some(Self {
            width,
            height,
            channels,
            data,
        })
    }

    pub fn width(&self) -> usize {
        self.width
    }

    pub fn height(&self) -> usize {
        self.height
    }

    pub fn channels(&self) -> usize {
        self.channels
    }

    /// All values, `((y * width + x) * channels + c)`.
    pub fn data(&self) -> &[f32] {
        &self.data
    }

    /// The channels of pixel `(x, y)`; `x < width`, `y < height`.
    #[inline]
    pub fn texel(&self, x: usize, y: usize) -> &[f32] {
        let i = (y * self.width + x) * self.channels;
        &self.data[i..i + self.channels]
    }

    /// What this level counts against the cache budget: its pixel data. (The few words of
    /// header are noise next to any real texture and are not counted.)
    pub fn bytes(&self) -> usize {
        self.data.len() * std::mem::size_of::<f32>()
    }
}

/// Level 0 of a file plus what lookups need from its header.
pub(crate) struct LoadedImage {
    pub level: ImageLevel,
    /// Channel names in the order lookups see them (see [`channel_order`]).
    pub channel_names: Vec<String>,
    pub alpha_channel: Option<usize>,
    /// From the `wrapmodes` attribute, else [`Wrap::Default`] (which resolves to black).
    pub swrap: Wrap,
    pub twrap: Wrap,
    /// The data and display windows, inclusive pixel bounds `[xmin, ymin, xmax, ymax]`.
    pub data_window: [i32; 4],
    pub display_window: [i32; 4],
    /// OIIO's `oiio:updirection` attribute is "y" (a lat-long map with +y up, as maketx
    /// writes OpenEXR environments), else z is up.
    pub y_up: bool,
}

/// Inclusive bounds `[xmin, ymin, xmax, ymax]` of a window at `(x, y)` of `w × h` pixels.
fn bounds(x: i32, y: i32, w: usize, h: usize) -> [i32; 4] {
    [x, y, x + w as i32 - 1, y + h as i32 - 1]
}

/// Reads the first valid layer of an EXR at its largest resolution, all channels as `f32`
/// (half widened, uint converted by value, not normalised: EXR uint channels hold ids and
/// counts, not intensities).
///
/// The data window is the image; the display window is ignored (no overscan remapping, which
/// OIIO does only for textures that declare it). Channels subsampled in x or y are refused.
pub(crate) fn load_exr(path: &Path) -> Result<LoadedImage, String> {
    use exr::prelude::*;

    // exr can panic on some malformed inputs; a texture must never take the renderer down,
    // so a panic becomes a load error. `non_parallel`: lookups run on rayon workers and exr's
    // parallel mode builds a fresh thread pool per read, which multiplies threads when many
    // workers miss at once.
    let read = std::panic::catch_unwind(|| {
        read()
            .no_deep_data()
            .largest_resolution_level()
            .all_channels()
            .first_valid_layer()
            .all_attributes()
            .non_parallel()
            .from_file(path)
    });
    let image = match read {
        Ok(Ok(image)) => image,
        Ok(Err(e)) => return Err(format!("cannot read EXR: {e}")),
        Err(_) => return Err("cannot read EXR: the decoder panicked (malformed file?)".into()),
    };
    let layer = &image.layer_data;
    let (width, height) = (layer.size.x(), layer.size.y());
    let list = &layer.channel_data.list;
    if width == 0 || height == 0 {
        return Err(format!("image has zero size ({width}x{height})"));
    }
    if list.is_empty() {
        return Err("image has no channels".into());
    }
    let pixels = width
        .checked_mul(height)
        .ok_or_else(|| "image dimensions overflow".to_string())?;

    let names: Vec<String> = list.iter().map(|c| c.name.to_string()).collect();
    let order = channel_order(&names);
    let nch = order.len();
    let mut data = vec![0.0f32; pixels * nch];
    for (dst, &src) in order.iter().enumerate() {
        let samples = &list[src].sample_data;
        if samples.len() != pixels {
            return Err(format!(
                "channel {} is subsampled, which textures do not support",
                names[src]
            ));
        }
        let put = |data: &mut [f32], i: usize, v: f32| data[i * nch + dst] = v;
        match samples {
            FlatSamples::F16(v) => v
                .iter()
                .enumerate()
                .for_each(|(i, x)| put(&mut data, i, x.to_f32())),
            FlatSamples::F32(v) => v
                .iter()
                .enumerate()
                .for_each(|(i, &x)| put(&mut data, i, x)),
            FlatSamples::U32(v) => v
                .iter()
                .enumerate()
                .for_each(|(i, &x)| put(&mut data, i, x as f32)),
        }
    }
    let channel_names: Vec<String> = order.iter().map(|&i| names[i].clone()).collect();
    let alpha_channel = channel_names
        .iter()
        .position(|n| n.eq_ignore_ascii_case("A"));

    // The standard EXR `wrapmodes` attribute, which exr parses into its own field.
    let (swrap, twrap) = match &layer.attributes.wrap_mode_name {
        Some(t) => parse_wrapmodes(&t.to_string()),
        None => (Wrap::Default, Wrap::Default),
    };

    let level = ImageLevel::new(width, height, nch, data)
        .ok_or_else(|| "inconsistent image buffer".to_string())?;
    let origin = layer.attributes.layer_position;
    let up = Text::from("oiio:updirection");
    let y_up = [&layer.attributes.other, &image.attributes.other]
        .iter()
        .find_map(|m| m.get(&up))
        .is_some_and(|v| matches!(v, AttributeValue::Text(t) if t == "y"));
    let display = &image.attributes.display_window;
    Ok(LoadedImage {
        level,
        channel_names,
        alpha_channel,
        swrap,
        twrap,
        data_window: bounds(origin.x(), origin.y(), width, height),
        display_window: bounds(
            display.position.x(),
            display.position.y(),
            display.size.x(),
            display.size.y(),
        ),
        y_up,
    })
}

/// OIIO's `parse_wrapmodes`: `"s,t"` or one name for both; unknown names mean default.
fn parse_wrapmodes(text: &str) -> (Wrap, Wrap) {
    let mut it = text
        .split(',')
        .map(|n| Wrap::from_name(n.trim()).unwrap_or_default());
    let s = it.next().unwrap_or_default();
    let t = it.next().unwrap_or(s);
    (s, t)
}

/// The order lookups index channels in: R, G, B, A first (OIIO's OpenEXR reader does the
/// same, so `firstchannel` and "3 channels = colour" mean what shader writers expect), a
/// lone luminance `Y` standing in for R, then everything else in the file's (alphabetical)
/// order. Only unprefixed names count: `diffuse.R` is an ordinary channel, because which of
/// several layers is "the colour" is not ours to guess.
fn channel_order(names: &[String]) -> Vec<usize> {
    let has_rgb = names
        .iter()
        .any(|n| ["R", "G", "B"].iter().any(|c| n.eq_ignore_ascii_case(c)));
    let rank = |n: &str| -> u8 {
        match n.to_ascii_uppercase().as_str() {
            "R" => 0,
            "G" => 1,
            "B" => 2,
            "Y" if !has_rgb => 0,
            "A" => 3,
            _ => 4,
        }
    };
    let mut order: Vec<usize> = (0..names.len()).collect();
    order.sort_by_key(|&i| rank(&names[i])); // stable: ties keep file order
    order
}
