//! The `exr` driver: every layer of the driver in one OpenEXR file.
//!
//! Layout: one part, tiled, ZIP-compressed. Channels are named `<layer>.<channel>`
//! (`Ci.R`, `Ci.A`, `z.Y`, `N.X`): the multi-layer convention of single-part files,
//! which every EXR reader understands (multi-part files are not read by older ones).
//! The data window is the image's data window, the display window the full
//! resolution. `half` layers are stored as 16-bit floats, `float` layers as 32-bit;
//! integer formats, which EXR cannot store, go in as 32-bit floats holding the
//! quantised code divided by its maximum (so dithering and banding are preserved and
//! 8- and 16-bit codes are exact).
//!
//! Streaming: the EXR tile size is the renderer's bucket size, so a bucket normally
//! completes one file tile, which is compressed at once and handed to a writer thread
//! that appends it to the file (EXR's offset table, written last, lets tiles come in
//! any order). Only tiles still missing pixels are buffered. Each pixel is written
//! once: progressive refinements should go to an interactive driver, and the final
//! pass to this one.

use std::fs::File;
use std::io::BufWriter;
use std::path::PathBuf;
use std::sync::mpsc::{Receiver, SyncSender, sync_channel};
use std::thread::JoinHandle;

use exr::block::chunk::Chunk;
use exr::block::writer::ChunksWriter;
use exr::block::{BlockIndex, UncompressedBlock};
use exr::math::{RoundingMode, Vec2};
use exr::meta::attribute::{
    ChannelDescription, IntegerBounds, LevelMode, LineOrder, SampleType, Text, TileDescription,
};
use exr::meta::header::Header;
use exr::meta::{BlockDescription, Headers};
use exr::prelude::Compression;

use super::driver::{DriverError, ImageDesc, OutputDriver, check_write};
use crate::camera::{MAX_BUCKET_SIZE, MIN_BUCKET_SIZE, PixelRect};
use crate::film::{PixelData, ScalarFormat};

/// Compressed tiles in flight to the writer thread; bounds memory if the disk is slow.
const QUEUE: usize = 16;

pub struct ExrDriver {
    path: PathBuf,
    open: Option<Open>,
}

/// One EXR channel and where its values come from.
struct Channel {
    layer: usize,
    /// Index of the channel within its layer's pixel.
    component: usize,
    /// Of all the layer's channels.
    layer_channels: usize,
    sample: SampleType,
}

struct Block {
    index_in_header: usize,
    index: BlockIndex,
    rect: PixelRect,
    pending: Option<Pending>,
    written: bool,
}

struct Pending {
    data: Vec<u8>,
    covered: Vec<bool>,
    remaining: usize,
}

struct Open {
    image: ImageDesc,
    headers: Headers,
    channels: Vec<Channel>,
    bytes_per_pixel: usize,
    tile: u32,
    blocks_x: usize,
    blocks: Vec<Block>,
    sender: Option<SyncSender<(usize, Chunk)>>,
    writer: Option<JoinHandle<Result<(), String>>>,
}

impl ExrDriver {
    /// Writes to `path` (`imagefilename`), created or truncated on `open`.
    pub fn new(path: impl Into<PathBuf>) -> ExrDriver {
        ExrDriver {
            path: path.into(),
            open: None,
        }
    }
}

fn sample_type(format: ScalarFormat) -> SampleType {
    match format {
        ScalarFormat::Half => SampleType::F16,
        _ => SampleType::F32,
    }
}

fn text(s: &str) -> Result<Text, DriverError> {
    Text::new_or_none(s)
        .ok_or_else(|| DriverError::Invalid(format!("{s:?} is not a Latin-1 EXR name")))
}

impl OutputDriver for ExrDriver {
    fn open(&mut self, image: &ImageDesc) -> Result<(), DriverError> {
        if self.open.is_some() {
            return Err(DriverError::State("open called twice"));
        }
        let dw = image.data_window;
        if dw.is_empty() || image.layers.is_empty() {
            return Err(DriverError::Invalid(
                "no pixels or no layers to write".into(),
            ));
        }
        // (full name, channel) pairs, then sorted: EXR requires alphabetical order.
        let mut named: Vec<(String, Channel)> = Vec::new();
        for (li, layer) in image.layers.iter().enumerate() {
            for (ci, c) in layer.channels.iter().enumerate() {
                let name = if layer.name.is_empty() {
                    c.clone()
                } else {
                    format!("{}.{c}", layer.name)
                };
                named.push((
                    name,
                    Channel {
                        layer: li,
                        component: ci,
                        layer_channels: layer.channels.len(),
                        sample: sample_type(layer.format),
                    },
                ));
            }
        }
        named.sort_by(|a, b| a.0.as_bytes().cmp(b.0.as_bytes()));
        if let Some(w) = named.windows(2).find(|w| w[0].0 == w[1].0) {
            return Err(DriverError::Invalid(format!(
                "channel {:?} appears twice",
                w[0].0
            )));
        }
        let mut descriptions = Vec::with_capacity(named.len());
        for (name, c) in &named {
            // Float data is not perceptually quantised, so no `quantize_linearly` hint.
            descriptions.push(ChannelDescription::new(text(name)?, c.sample, false));
        }
        let channels: Vec<Channel> = named.into_iter().map(|(_, c)| c).collect();
        let tile = image.tile_size.clamp(MIN_BUCKET_SIZE, MAX_BUCKET_SIZE);
        let size = Vec2(dw.width() as usize, dw.height() as usize);
        let mut header = Header::new(Text::from("image"), size, descriptions.into())
            .with_encoding(
                Compression::ZIP16,
                BlockDescription::Tiles(TileDescription {
                    tile_size: Vec2(tile as usize, tile as usize),
                    level_mode: LevelMode::Singular,
                    rounding_mode: RoundingMode::Down,
                }),
                LineOrder::Unspecified,
            )
            .with_position(Vec2(dw.x0, dw.y0))
            .with_display_window(IntegerBounds::new(
                Vec2(0, 0),
                Vec2(image.resolution[0] as usize, image.resolution[1] as usize),
            ));
        // One part needs no part name; leaving it out keeps the file a plain EXR 1.
        header.own_attributes.layer_name = None;
        header.shared_attributes.pixel_aspect = image.pixel_aspect_ratio;
        let bytes_per_pixel = header.channels.bytes_per_pixel;
        let headers: Headers = vec![header].into();

        let blocks_x = dw.width().div_ceil(tile) as usize;
        let mut blocks: Vec<Option<Block>> = (0..blocks_x * dw.height().div_ceil(tile) as usize)
            .map(|_| None)
            .collect();
        for (index_in_header, index) in exr::block::enumerate_ordered_header_block_indices(&headers)
        {
            let (px, py) = (index.pixel_position.x(), index.pixel_position.y());
            let slot = py / tile as usize * blocks_x + px / tile as usize;
            let rect = PixelRect::new(
                dw.x0 + px as i32,
                dw.y0 + py as i32,
                dw.x0 + (px + index.pixel_size.x()) as i32,
                dw.y0 + (py + index.pixel_size.y()) as i32,
            );
            if let Some(b) = blocks.get_mut(slot) {
                *b = Some(Block {
                    index_in_header,
                    index,
                    rect,
                    pending: None,
                    written: false,
                });
            }
        }
        let blocks: Vec<Block> = blocks.into_iter().collect::<Option<_>>().ok_or_else(|| {
            DriverError::Io("the EXR tile layout does not match the data window".into())
        })?;

        let file = File::create(&self.path)
            .map_err(|e| DriverError::Io(format!("{}: {e}", self.path.display())))?;
        let (sender, receiver) = sync_channel(QUEUE);
        let writer_headers = headers.clone();
        let writer = std::thread::Builder::new()
            .name("exr-writer".into())
            .spawn(move || write_file(BufWriter::new(file), writer_headers, receiver))
            .map_err(|e| DriverError::Io(format!("cannot start the EXR writer: {e}")))?;
        self.open = Some(Open {
            image: image.clone(),
            headers,
            channels,
            bytes_per_pixel,
            tile,
            blocks_x,
            blocks,
            sender: Some(sender),
            writer: Some(writer),
        });
        Ok(())
    }

    fn write(&mut self, rect: PixelRect, layers: &[PixelData]) -> Result<(), DriverError> {
        let open = self
            .open
            .as_mut()
            .ok_or(DriverError::State("write before open"))?;
        check_write(&open.image, rect, layers)?;
        let dw = open.image.data_window;
        let t = open.tile as i32;
        let bx0 = ((rect.x0 - dw.x0) / t) as usize;
        let bx1 = ((rect.x1 - 1 - dw.x0) / t) as usize;
        let by0 = ((rect.y0 - dw.y0) / t) as usize;
        let by1 = ((rect.y1 - 1 - dw.y0) / t) as usize;
        // All-or-nothing: refuse before touching any block.
        for by in by0..=by1 {
            for bx in bx0..=bx1 {
                let b = &open.blocks[by * open.blocks_x + bx];
                if b.written {
                    return Err(DriverError::Invalid(format!(
                        "pixels of EXR tile {:?} written after the tile was stored",
                        b.rect
                    )));
                }
            }
        }
        for by in by0..=by1 {
            for bx in bx0..=bx1 {
                let slot = by * open.blocks_x + bx;
                open.fill(slot, rect, layers);
                if open.blocks[slot]
                    .pending
                    .as_ref()
                    .is_some_and(|p| p.remaining == 0)
                {
                    open.send(slot)?;
                }
            }
        }
        Ok(())
    }

    fn finish(&mut self) -> Result<(), DriverError> {
        let mut open = self
            .open
            .take()
            .ok_or(DriverError::State("finish before open"))?;
        let mut result = Ok(());
        for slot in 0..open.blocks.len() {
            if !open.blocks[slot].written
                && let Err(e) = open.send(slot)
            {
                result = Err(e);
                break;
            }
        }
        let joined = open.join();
        result.and(joined)
    }
}

impl Drop for ExrDriver {
    /// An interrupted render still leaves a readable file, with the missing tiles black.
    fn drop(&mut self) {
        if self.open.is_some() {
            let _ = self.finish();
        }
    }
}

impl Open {
    /// Copies the part of `rect` inside block `slot` into the block's buffer.
    fn fill(&mut self, slot: usize, rect: PixelRect, layers: &[PixelData]) {
        let bpp = self.bytes_per_pixel;
        let block = &mut self.blocks[slot];
        let b = block.rect;
        let area = b.area() as usize;
        let pending = block.pending.get_or_insert_with(|| Pending {
            data: vec![0; area * bpp],
            covered: vec![false; area],
            remaining: area,
        });
        let part = rect.intersect(&b);
        let bw = b.width() as usize;
        let rw = rect.width() as usize;
        for y in part.y0..part.y1 {
            let row = (y - b.y0) as usize * bw * bpp;
            let mut channel_offset = 0;
            for c in &self.channels {
                let size = c.sample.bytes_per_sample();
                let data = &layers[c.layer];
                for x in part.x0..part.x1 {
                    let src = ((y - rect.y0) as usize * rw + (x - rect.x0) as usize)
                        * c.layer_channels
                        + c.component;
                    let dst = row + channel_offset + (x - b.x0) as usize * size;
                    let out = &mut pending.data[dst..dst + size];
                    match (c.sample, data) {
                        (SampleType::F16, PixelData::Half(v)) => {
                            out.copy_from_slice(&v[src].to_bits().to_ne_bytes());
                        }
                        (SampleType::F32, PixelData::Float(v)) => {
                            out.copy_from_slice(&v[src].to_ne_bytes());
                        }
                        (SampleType::F32, other) => {
                            let v = other.normalized(src).unwrap_or(0.0) as f32;
                            out.copy_from_slice(&v.to_ne_bytes());
                        }
                        _ => {}
                    }
                }
                channel_offset += bw * size;
            }
            for x in part.x0..part.x1 {
                let i = (y - b.y0) as usize * bw + (x - b.x0) as usize;
                if !pending.covered[i] {
                    pending.covered[i] = true;
                    pending.remaining -= 1;
                }
            }
        }
    }

    /// Compresses block `slot` (zeros where no pixel came) and queues it for the file.
    fn send(&mut self, slot: usize) -> Result<(), DriverError> {
        let bpp = self.bytes_per_pixel;
        let block = &mut self.blocks[slot];
        block.written = true;
        let data = match block.pending.take() {
            Some(p) => p.data,
            None => vec![0; block.rect.area() as usize * bpp],
        };
        let chunk = UncompressedBlock {
            index: block.index,
            data,
        }
        .compress_to_chunk(&self.headers)
        .map_err(|e| DriverError::Io(format!("EXR compression: {e}")))?;
        let index_in_header = block.index_in_header;
        let sender = self
            .sender
            .as_ref()
            .ok_or(DriverError::State("writer closed"))?;
        if sender.send((index_in_header, chunk)).is_err() {
            // The writer stopped early; its error says why.
            return match self.join() {
                Err(e) => Err(e),
                Ok(()) => Err(DriverError::Io("the EXR writer stopped".into())),
            };
        }
        Ok(())
    }

    fn join(&mut self) -> Result<(), DriverError> {
        self.sender = None;
        match self.writer.take() {
            None => Ok(()),
            Some(handle) => match handle.join() {
                Ok(r) => r.map_err(DriverError::Io),
                Err(_) => Err(DriverError::Io("the EXR writer panicked".into())),
            },
        }
    }
}

fn write_file(
    file: BufWriter<File>,
    headers: Headers,
    chunks: Receiver<(usize, Chunk)>,
) -> Result<(), String> {
    exr::block::write(file, headers, true, |_meta, writer| {
        for (index, chunk) in chunks {
            writer.write_chunk(index, chunk)?;
        }
        Ok(())
    })
    .map_err(|e| format!("EXR file: {e}"))
}
