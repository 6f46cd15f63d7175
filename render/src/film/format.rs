//! `outputlayer.scalarformat` and the quantised pixel buffers handed to drivers.

use half::f16;

#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum ScalarFormat {
    Int8,
    #[default]
    Uint8,
    Int16,
    Uint16,
    Int32,
    Uint32,
    Half,
    Float,
}

impl ScalarFormat {
    pub const ALL: [ScalarFormat; 8] = [
        ScalarFormat::Int8,
        ScalarFormat::Uint8,
        ScalarFormat::Int16,
        ScalarFormat::Uint16,
        ScalarFormat::Int32,
        ScalarFormat::Uint32,
        ScalarFormat::Half,
        ScalarFormat::Float,
    ];

    pub fn parse(name: &str) -> Option<ScalarFormat> {
        Some(match name {
            "int8" => ScalarFormat::Int8,
            "uint8" => ScalarFormat::Uint8,
            "int16" => ScalarFormat::Int16,
            "uint16" => ScalarFormat::Uint16,
            "int32" => ScalarFormat::Int32,
            "uint32" => ScalarFormat::Uint32,
            "half" => ScalarFormat::Half,
            "float" => ScalarFormat::Float,
            _ => return None,
        })
    }

    pub fn name(self) -> &'static str {
        match self {
            ScalarFormat::Int8 => "int8",
            ScalarFormat::Uint8 => "uint8",
            ScalarFormat::Int16 => "int16",
            ScalarFormat::Uint16 => "uint16",
            ScalarFormat::Int32 => "int32",
            ScalarFormat::Uint32 => "uint32",
            ScalarFormat::Half => "half",
            ScalarFormat::Float => "float",
        }
    }

    pub fn is_integer(self) -> bool {
        !matches!(self, ScalarFormat::Half | ScalarFormat::Float)
    }

    /// The integer that 1.0 maps to (and −1.0 to its negation for signed formats);
    /// `None` for floating-point formats.
    pub fn max_code(self) -> Option<i64> {
        Some(match self {
            ScalarFormat::Int8 => i8::MAX as i64,
            ScalarFormat::Uint8 => u8::MAX as i64,
            ScalarFormat::Int16 => i16::MAX as i64,
            ScalarFormat::Uint16 => u16::MAX as i64,
            ScalarFormat::Int32 => i32::MAX as i64,
            ScalarFormat::Uint32 => u32::MAX as i64,
            ScalarFormat::Half | ScalarFormat::Float => return None,
        })
    }

    pub fn is_signed(self) -> bool {
        matches!(
            self,
            ScalarFormat::Int8 | ScalarFormat::Int16 | ScalarFormat::Int32
        )
    }
}

/// Quantised values of one layer over a rectangle: row-major pixels, the layer's
/// channels interleaved in each pixel.
#[derive(Clone, Debug, PartialEq)]
pub enum PixelData {
    Int8(Vec<i8>),
    Uint8(Vec<u8>),
    Int16(Vec<i16>),
    Uint16(Vec<u16>),
    Int32(Vec<i32>),
    Uint32(Vec<u32>),
    Half(Vec<f16>),
    Float(Vec<f32>),
}

impl PixelData {
    pub fn format(&self) -> ScalarFormat {
        match self {
            PixelData::Int8(_) => ScalarFormat::Int8,
            PixelData::Uint8(_) => ScalarFormat::Uint8,
            PixelData::Int16(_) => ScalarFormat::Int16,
            PixelData::Uint16(_) => ScalarFormat::Uint16,
            PixelData::Int32(_) => ScalarFormat::Int32,
            PixelData::Uint32(_) => ScalarFormat::Uint32,
            PixelData::Half(_) => ScalarFormat::Half,
            PixelData::Float(_) => ScalarFormat::Float,
        }
    }

    pub fn len(&self) -> usize {
        match self {
            PixelData::Int8(v) => v.len(),
            PixelData::Uint8(v) => v.len(),
            PixelData::Int16(v) => v.len(),
            PixelData::Uint16(v) => v.len(),
            PixelData::Int32(v) => v.len(),
            PixelData::Uint32(v) => v.len(),
            PixelData::Half(v) => v.len(),
            PixelData::Float(v) => v.len(),
        }
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Value `i` back on the film's scale: integer codes divided by `max_code`, so
    /// 255u8 and 127i8 read 1.0.
    pub fn normalized(&self, i: usize) -> Option<f64> {
        let unit = |code: i64, f: ScalarFormat| code as f64 / f.max_code().unwrap_or(1) as f64;
        let f = self.format();
        Some(match self {
            PixelData::Int8(v) => unit(*v.get(i)? as i64, f),
            PixelData::Uint8(v) => unit(*v.get(i)? as i64, f),
            PixelData::Int16(v) => unit(*v.get(i)? as i64, f),
            PixelData::Uint16(v) => unit(*v.get(i)? as i64, f),
            PixelData::Int32(v) => unit(*v.get(i)? as i64, f),
            PixelData::Uint32(v) => unit(*v.get(i)? as i64, f),
            PixelData::Half(v) => v.get(i)?.to_f64(),
            PixelData::Float(v) => *v.get(i)? as f64,
        })
    }
}
