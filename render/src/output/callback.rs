//! The callback driver: hands each finished bucket to Rust closures, shaped like the `nsi`
//! crate's `output` feature (drivers `ferris_f32`, `ferris_u8`, …; attributes
//! `callback.open`, `callback.write`, `callback.finish` on the output driver node), so an
//! embedding application can show the image as it renders.

use super::driver::{DriverError, ImageDesc, OutputDriver};
use crate::camera::PixelRect;
use crate::film::PixelData;
use std::sync::{Arc, Mutex};

pub const FERRIS_F32: &str = "ferris_f32";
pub const FERRIS_U32: &str = "ferris_u32";
pub const FERRIS_I32: &str = "ferris_i32";
pub const FERRIS_U16: &str = "ferris_u16";
pub const FERRIS_I16: &str = "ferris_i16";
pub const FERRIS_U8: &str = "ferris_u8";
pub const FERRIS_I8: &str = "ferris_i8";

/// What a callback answers (`PtDspyError`); `Stop` asks the renderer to stop.
#[repr(u32)]
#[derive(Debug, Copy, Clone, PartialEq, Eq, Hash)]
pub enum Error {
    None = 0,
    NoMemory = 1,
    Unsupported = 2,
    BadParameters = 3,
    NoResource = 4,
    Undefined = 5,
    Stop = 6,
}

/// The channels of one layer in a bucket's pixels.
#[derive(Debug, Default, Clone, Copy, PartialEq, Eq, Hash)]
pub enum LayerDepth {
    #[default]
    OneChannel,
    OneChannelAndAlpha,
    Color,
    ColorAndAlpha,
    Vector,
    VectorAndAlpha,
    FourChannels,
    FourChannelsAndAlpha,
}

impl LayerDepth {
    pub fn channels(&self) -> usize {
        match self {
            LayerDepth::OneChannel => 1,
            LayerDepth::OneChannelAndAlpha => 2,
            LayerDepth::Color | LayerDepth::Vector => 3,
            LayerDepth::ColorAndAlpha | LayerDepth::VectorAndAlpha | LayerDepth::FourChannels => 4,
            LayerDepth::FourChannelsAndAlpha => 5,
        }
    }

    pub fn has_alpha(&self) -> bool {
        matches!(
            self,
            LayerDepth::OneChannelAndAlpha
                | LayerDepth::ColorAndAlpha
                | LayerDepth::VectorAndAlpha
                | LayerDepth::FourChannelsAndAlpha
        )
    }

    fn of(channels: &[String]) -> LayerDepth {
        let alpha = channels.last().is_some_and(|c| c == "A") && channels.len() > 1;
        let base = channels.len() - usize::from(alpha);
        let vector = channels.first().is_some_and(|c| c == "X");
        match (base, alpha, vector) {
            (1, false, _) => LayerDepth::OneChannel,
            (1, true, _) => LayerDepth::OneChannelAndAlpha,
            (3, false, false) => LayerDepth::Color,
            (3, true, false) => LayerDepth::ColorAndAlpha,
            (3, false, true) => LayerDepth::Vector,
            (3, true, true) => LayerDepth::VectorAndAlpha,
            (_, false, _) => LayerDepth::FourChannels,
            (_, true, _) => LayerDepth::FourChannelsAndAlpha,
        }
    }
}

/// One layer of the pixels a callback receives: its name, channels and where they start in
/// each pixel.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Layer {
    name: String,
    depth: LayerDepth,
    offset: usize,
}

impl Layer {
    pub fn name(&self) -> &str {
        &self.name
    }
    pub fn depth(&self) -> LayerDepth {
        self.depth
    }
    pub fn offset(&self) -> usize {
        self.offset
    }
    pub fn channels(&self) -> usize {
        self.depth.channels()
    }
    pub fn has_alpha(&self) -> bool {
        self.depth.has_alpha()
    }
}

/// The layers of every pixel, in order.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct PixelFormat(Vec<Layer>);

impl PixelFormat {
    /// Channels per pixel, all layers together.
    pub fn channels(&self) -> usize {
        self.0.iter().map(Layer::channels).sum()
    }

    fn of(desc: &ImageDesc) -> PixelFormat {
        let mut offset = 0;
        PixelFormat(
            desc.layers
                .iter()
                .map(|l| {
                    let depth = LayerDepth::of(&l.channels);
                    let layer = Layer {
                        name: l.name.clone(),
                        depth,
                        offset,
                    };
                    offset += depth.channels();
                    layer
                })
                .collect(),
        )
    }
}

impl std::ops::Deref for PixelFormat {
    type Target = [Layer];
    fn deref(&self) -> &[Layer] {
        &self.0
    }
}

/// A scalar type of the callback drivers; values arrive in [0, 1] (or [-1, 1]) and are
/// quantised to the type, as `ferris_u8` and its siblings ask of the renderer.
pub trait PixelType: Copy + Default + Send + Sync + 'static {
    fn from_unit(v: f64) -> Self;
}

impl PixelType for f32 {
    fn from_unit(v: f64) -> f32 {
        v as f32
    }
}

macro_rules! integer_pixel {
    ($($t:ty),*) => {$(
        impl PixelType for $t {
            fn from_unit(v: f64) -> $t {
                let max = <$t>::MAX as f64;
                let min = if <$t>::MIN == 0 { 0.0 } else { -max };
                if v.is_nan() { 0 } else { (v * max).round().clamp(min, max) as $t }
            }
        }
    )*};
}
integer_pixel!(u8, i8, u16, i16, u32, i32);

type OpenFn = dyn FnMut(&str, usize, usize, &PixelFormat) -> Error + Send;
type WriteFn<T> = dyn Fn(&str, usize, usize, usize, usize, usize, usize, &PixelFormat, &[T]) -> Error
    + Send
    + Sync;
type FinishFn = dyn FnMut(String, usize, usize, PixelFormat) -> Error + Send;

/// Called once when the image opens: (filename, width, height, pixel format).
#[derive(Clone)]
pub struct OpenCallback(Arc<Mutex<Box<OpenFn>>>);

impl OpenCallback {
    pub fn new<F>(f: F) -> OpenCallback
    where
        F: FnMut(&str, usize, usize, &PixelFormat) -> Error + Send + 'static,
    {
        OpenCallback(Arc::new(Mutex::new(Box::new(f))))
    }
}

/// Called for each finished bucket, possibly from several threads at once: (filename,
/// full width, full height, x min, x max + 1, y min, y max + 1, pixel format, the bucket's
/// pixels, row-major, channels interleaved).
pub struct WriteCallback<T: PixelType>(Arc<WriteFn<T>>);

impl<T: PixelType> Clone for WriteCallback<T> {
    fn clone(&self) -> Self {
        WriteCallback(self.0.clone())
    }
}

impl<T: PixelType> WriteCallback<T> {
    pub fn new<F>(f: F) -> WriteCallback<T>
    where
        F: Fn(&str, usize, usize, usize, usize, usize, usize, &PixelFormat, &[T]) -> Error
            + Send
            + Sync
            + 'static,
    {
        WriteCallback(Arc::new(f))
    }
}

/// Called once when the image is complete: (filename, width, height, pixel format).
#[derive(Clone)]
pub struct FinishCallback(Arc<Mutex<Box<FinishFn>>>);

impl FinishCallback {
    pub fn new<F>(f: F) -> FinishCallback
    where
        F: FnMut(String, usize, usize, PixelFormat) -> Error + Send + 'static,
    {
        FinishCallback(Arc::new(Mutex::new(Box::new(f))))
    }
}

/// A write and finish pair that gathers the buckets and hands the whole image to
/// `on_finish`: (filename, width, height, pixel format, pixels).
pub struct AccumulatingCallbacks<T: PixelType>(std::marker::PhantomData<T>);

impl<T: PixelType> AccumulatingCallbacks<T> {
    // The `nsi` crate's name and shape for this pair, kept so that code ports unchanged.
    #[allow(clippy::new_ret_no_self)]
    pub fn new<F>(mut on_finish: F) -> (WriteCallback<T>, FinishCallback)
    where
        F: FnMut(String, usize, usize, PixelFormat, Vec<T>) -> Error + Send + 'static,
    {
        let image: Arc<Mutex<Vec<T>>> = Arc::default();
        let into = image.clone();
        let write = WriteCallback::new(
            move |_: &str, w, h, x0, x1, y0, y1, format: &PixelFormat, data: &[T]| {
                let c = format.channels();
                let mut img = into.lock().unwrap_or_else(|e| e.into_inner());
                if img.len() != w * h * c {
                    *img = vec![T::default(); w * h * c];
                }
                let row = (x1 - x0) * c;
                for y in y0..y1 {
                    let src = (y - y0) * row;
                    let dst = (y * w + x0) * c;
                    if let (Some(d), Some(s)) =
                        (img.get_mut(dst..dst + row), data.get(src..src + row))
                    {
                        d.copy_from_slice(s);
                    }
                }
                Error::None
            },
        );
        let finish = FinishCallback::new(move |name, w, h, format| {
            let pixels = std::mem::take(&mut *image.lock().unwrap_or_else(|e| e.into_inner()));
            let pixels = if pixels.len() == w * h * format.channels() {
                pixels
            } else {
                vec![T::default(); w * h * format.channels()]
            };
            on_finish(name, w, h, format, pixels)
        });
        (write, finish)
    }
}

/// A driver that calls the closures above.
pub struct CallbackDriver<T: PixelType> {
    name: String,
    open: Option<OpenCallback>,
    write: Option<WriteCallback<T>>,
    finish: Option<FinishCallback>,
    state: Option<(PixelFormat, [u32; 2])>,
}

impl<T: PixelType> CallbackDriver<T> {
    pub fn new(
        name: &str,
        open: Option<OpenCallback>,
        write: Option<WriteCallback<T>>,
        finish: Option<FinishCallback>,
    ) -> Self {
        CallbackDriver {
            name: name.to_owned(),
            open,
            write,
            finish,
            state: None,
        }
    }
}

fn refused(what: &str, e: Error) -> Result<(), DriverError> {
    match e {
        Error::None => Ok(()),
        e => Err(DriverError::Invalid(format!(
            "the {what} callback answered {e:?}"
        ))),
    }
}

impl<T: PixelType> OutputDriver for CallbackDriver<T> {
    fn open(&mut self, image: &ImageDesc) -> Result<(), DriverError> {
        let format = PixelFormat::of(image);
        let [w, h] = image.resolution;
        if let Some(open) = &self.open {
            let mut f = open.0.lock().unwrap_or_else(|e| e.into_inner());
            refused("open", f(&self.name, w as usize, h as usize, &format))?;
        }
        self.state = Some((format, image.resolution));
        Ok(())
    }

    fn write(&mut self, rect: PixelRect, layers: &[PixelData]) -> Result<(), DriverError> {
        let Some((format, [w, h])) = &self.state else {
            return Err(DriverError::State("write before open"));
        };
        let Some(write) = &self.write else {
            return Ok(());
        };
        // Buckets are given in display-window pixels; the data window may start left of
        // or above the display window (overscan): such pixels are left out.
        let (x0, y0) = (rect.x0.max(0), rect.y0.max(0));
        let (x1, y1) = (rect.x1.min(*w as i32), rect.y1.min(*h as i32));
        if x0 >= x1 || y0 >= y1 {
            return Ok(());
        }
        let c = format.channels();
        let mut bucket = Vec::with_capacity(((x1 - x0) * (y1 - y0)) as usize * c);
        for y in y0..y1 {
            for x in x0..x1 {
                let i = ((y - rect.y0) * rect.width() as i32 + (x - rect.x0)) as usize;
                for (layer, data) in format.iter().zip(layers) {
                    for k in 0..layer.channels() {
                        bucket.push(T::from_unit(
                            data.normalized(i * layer.channels() + k).unwrap_or(0.0),
                        ));
                    }
                }
            }
        }
        let e = (write.0)(
            &self.name,
            *w as usize,
            *h as usize,
            x0 as usize,
            x1 as usize,
            y0 as usize,
            y1 as usize,
            format,
            &bucket,
        );
        refused("write", e)
    }

    /// An application shows the image as it refines.
    fn takes_updates(&self) -> bool {
        true
    }

    fn finish(&mut self) -> Result<(), DriverError> {
        let Some((format, [w, h])) = self.state.take() else {
            return Err(DriverError::State("finish before open"));
        };
        if let Some(finish) = &self.finish {
            let mut f = finish.0.lock().unwrap_or_else(|e| e.into_inner());
            refused(
                "finish",
                f(self.name.clone(), w as usize, h as usize, format),
            )?;
        }
        Ok(())
    }
}
