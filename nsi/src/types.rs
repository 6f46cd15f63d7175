//! NSI parameter types and flags, with the ids of `nsi.h`.

use std::fmt;

/// An NSI data type. The discriminants are the `NSIType_t` ids of `nsi.h`; bit `0x10` is the
/// double-precision modifier. `nsi.h` gives `int64` no id: we use `0x12` (Integer | 0x10),
/// as the `nsi-trait` crate does.
#[derive(Copy, Clone, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
#[repr(i32)]
pub enum Type {
    Float = 1,
    Integer = 2,
    String = 3,
    Color = 4,
    Point = 5,
    Vector = 6,
    Normal = 7,
    Matrix = 8,
    Pointer = 9,
    Double = 17,
    Int64 = 18,
    DoubleMatrix = 24,
}

/// The scalar that a type's components are made of.
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub enum Scalar {
    F32,
    F64,
    I32,
    I64,
    String,
    Pointer,
}

impl Type {
    pub const ALL: [Type; 12] = [
        Type::Float,
        Type::Integer,
        Type::String,
        Type::Color,
        Type::Point,
        Type::Vector,
        Type::Normal,
        Type::Matrix,
        Type::Pointer,
        Type::Double,
        Type::Int64,
        Type::DoubleMatrix,
    ];

    /// The `nsi.h` id.
    pub fn id(self) -> i32 {
        self as i32
    }

    pub fn from_id(id: i32) -> Option<Type> {
        Type::ALL.into_iter().find(|t| t.id() == id)
    }

    /// Scalars per element: 3 for colours, points, vectors and normals, 16 for matrices.
    pub fn components(self) -> usize {
        match self {
            Type::Color | Type::Point | Type::Vector | Type::Normal => 3,
            Type::Matrix | Type::DoubleMatrix => 16,
            _ => 1,
        }
    }

    pub fn scalar(self) -> Scalar {
        match self {
            Type::Float
            | Type::Color
            | Type::Point
            | Type::Vector
            | Type::Normal
            | Type::Matrix => Scalar::F32,
            Type::Double | Type::DoubleMatrix => Scalar::F64,
            Type::Integer => Scalar::I32,
            Type::Int64 => Scalar::I64,
            Type::String => Scalar::String,
            Type::Pointer => Scalar::Pointer,
        }
    }

    /// The spelling in an ASCII stream.
    pub fn stream_name(self) -> &'static str {
        match self {
            Type::Float => "float",
            Type::Integer => "int",
            Type::String => "string",
            Type::Color => "color",
            Type::Point => "point",
            Type::Vector => "vector",
            Type::Normal => "normal",
            Type::Matrix => "matrix",
            Type::Pointer => "pointer",
            Type::Double => "double",
            Type::Int64 => "int64",
            Type::DoubleMatrix => "doublematrix",
        }
    }

    /// Parses a base type name of a stream. Both `int` (what 3Delight writes) and `integer`
    /// (the spelling of the manual's attribute tables) are accepted.
    pub fn from_stream_name(name: &[u8]) -> Option<Type> {
        Some(match name {
            b"float" => Type::Float,
            b"int" | b"integer" => Type::Integer,
            b"string" => Type::String,
            b"color" => Type::Color,
            b"point" => Type::Point,
            b"vector" => Type::Vector,
            b"normal" => Type::Normal,
            b"matrix" => Type::Matrix,
            b"pointer" => Type::Pointer,
            b"double" => Type::Double,
            b"int64" => Type::Int64,
            b"doublematrix" => Type::DoubleMatrix,
            _ => return None,
        })
    }
}

impl fmt::Display for Type {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.stream_name())
    }
}

/// `NSIParam_t.flags`.
#[derive(Copy, Clone, Debug, PartialEq, Eq, Hash, Default)]
pub struct Flags(u32);

impl Flags {
    pub const NONE: Flags = Flags(0);
    /// Each element is a tuple of `arraylength` values (`NSIParamIsArray`).
    pub const IS_ARRAY: Flags = Flags(1);
    /// One value per face (`NSIParamPerFace`).
    pub const PER_FACE: Flags = Flags(2);
    /// One value per vertex (`NSIParamPerVertex`).
    pub const PER_VERTEX: Flags = Flags(4);
    /// Linear instead of the primitive's default interpolation (`NSIParamInterpolateLinear`).
    pub const INTERPOLATE_LINEAR: Flags = Flags(8);

    const KNOWN: u32 = 0xf;

    /// Keeps only the bits NSI defines.
    pub fn from_bits_truncate(bits: u32) -> Flags {
        Flags(bits & Self::KNOWN)
    }

    pub fn bits(self) -> u32 {
        self.0
    }

    pub fn contains(self, other: Flags) -> bool {
        self.0 & other.0 == other.0
    }

    pub fn with(self, other: Flags) -> Flags {
        Flags(self.0 | other.0)
    }

    pub fn without(self, other: Flags) -> Flags {
        Flags(self.0 & !other.0)
    }
}

impl std::ops::BitOr for Flags {
    type Output = Flags;
    fn bitor(self, rhs: Flags) -> Flags {
        self.with(rhs)
    }
}
