//! Typed, owned NSI arguments (`NSIParam_t` with its data copied in).

use crate::nsi_str::NsiStr;
use crate::types::{Flags, Scalar, Type};
use std::any::Any;
use std::fmt;
use std::sync::Arc;

/// An opaque value passed as `pointer` data: Rust callbacks, or raw C pointers later.
/// Two pointers are equal when they share the same allocation.
#[derive(Clone)]
pub struct Pointer(Arc<dyn Any + Send + Sync>);

impl Pointer {
    pub fn new<T: Any + Send + Sync>(value: T) -> Pointer {
        Pointer(Arc::new(value))
    }

    pub fn from_arc(value: Arc<dyn Any + Send + Sync>) -> Pointer {
        Pointer(value)
    }

    pub fn downcast_ref<T: Any>(&self) -> Option<&T> {
        self.0.downcast_ref()
    }
}

impl PartialEq for Pointer {
    fn eq(&self, other: &Pointer) -> bool {
        Arc::ptr_eq(&self.0, &other.0)
    }
}

impl fmt::Debug for Pointer {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "Pointer({:p})", Arc::as_ptr(&self.0))
    }
}

/// The flat scalar data of an argument: `count × arraylength × components` scalars.
/// Big arrays are shared (`Arc`) so that the engine keeps them without copying.
#[derive(Clone, Debug, PartialEq)]
pub enum Values {
    F32(Arc<[f32]>),
    F64(Arc<[f64]>),
    I32(Arc<[i32]>),
    I64(Arc<[i64]>),
    String(Arc<[NsiStr]>),
    Pointer(Arc<[Pointer]>),
}

impl Values {
    pub fn len(&self) -> usize {
        match self {
            Values::F32(v) => v.len(),
            Values::F64(v) => v.len(),
            Values::I32(v) => v.len(),
            Values::I64(v) => v.len(),
            Values::String(v) => v.len(),
            Values::Pointer(v) => v.len(),
        }
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    pub fn scalar(&self) -> Scalar {
        match self {
            Values::F32(_) => Scalar::F32,
            Values::F64(_) => Scalar::F64,
            Values::I32(_) => Scalar::I32,
            Values::I64(_) => Scalar::I64,
            Values::String(_) => Scalar::String,
            Values::Pointer(_) => Scalar::Pointer,
        }
    }

    /// Bitwise equality: unlike `==`, NaN equals a NaN with the same bits, and 0.0 differs
    /// from -0.0. This is the identity a stream round trip must preserve.
    pub fn bit_eq(&self, other: &Values) -> bool {
        match (self, other) {
            (Values::F32(a), Values::F32(b)) => {
                a.len() == b.len()
                    && a.iter()
                        .zip(b.iter())
                        .all(|(x, y)| x.to_bits() == y.to_bits())
            }
            (Values::F64(a), Values::F64(b)) => {
                a.len() == b.len()
                    && a.iter()
                        .zip(b.iter())
                        .all(|(x, y)| x.to_bits() == y.to_bits())
            }
            _ => self == other,
        }
    }
}

/// Why an argument's shape is invalid.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum ArgError {
    /// The data's scalar kind does not fit the declared type.
    WrongScalar {
        name: String,
        ty: Type,
        found: &'static str,
    },
    /// The number of scalars is not `count × arraylength × components`.
    WrongLength {
        name: String,
        expected: usize,
        found: usize,
        layout: String,
    },
    /// `IsArray` with an array length of zero.
    ZeroArrayLength { name: String },
    /// `count × arraylength × components` overflows.
    TooLarge { name: String },
}

impl fmt::Display for ArgError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ArgError::WrongScalar { name, ty, found } => {
                write!(
                    f,
                    "argument \"{name}\": {ty} data expected, got {found} data"
                )
            }
            ArgError::WrongLength {
                name,
                expected,
                found,
                layout,
            } => write!(
                f,
                "argument \"{name}\": {layout} needs {expected} values, got {found}"
            ),
            ArgError::ZeroArrayLength { name } => {
                write!(f, "argument \"{name}\": array length 0 is not allowed")
            }
            ArgError::TooLarge { name } => {
                write!(f, "argument \"{name}\": declared size overflows")
            }
        }
    }
}

impl std::error::Error for ArgError {}

fn scalar_name(s: Scalar) -> &'static str {
    match s {
        Scalar::F32 => "float",
        Scalar::F64 => "double",
        Scalar::I32 => "int",
        Scalar::I64 => "int64",
        Scalar::String => "string",
        Scalar::Pointer => "pointer",
    }
}

/// One named, typed argument. `count` is the number of items; with `IsArray` an item is a
/// tuple of `array_length` elements, and each element has `ty.components()` scalars.
#[derive(Clone, Debug, PartialEq)]
pub struct Arg {
    name: NsiStr,
    ty: Type,
    array_length: usize,
    flags: Flags,
    count: usize,
    values: Values,
}

impl Arg {
    /// An argument whose count is derived from the data (one item per element).
    /// A length that is not a whole number of elements is caught by [`Arg::validate`].
    pub fn new(name: impl Into<NsiStr>, ty: Type, values: Values) -> Arg {
        let count = values.len() / ty.components();
        Arg {
            name: name.into(),
            ty,
            array_length: 1,
            flags: Flags::NONE,
            count,
            values,
        }
    }

    /// An argument with an explicit layout, as a C call or a stream declares it. Returns an
    /// error when the data does not hold exactly `count × arraylength × components` scalars.
    pub fn with_layout(
        name: impl Into<NsiStr>,
        ty: Type,
        count: usize,
        array_length: Option<usize>,
        flags: Flags,
        values: Values,
    ) -> Result<Arg, ArgError> {
        let (array_length, flags) = match array_length {
            Some(n) => (n, flags.with(Flags::IS_ARRAY)),
            None => (1, flags.without(Flags::IS_ARRAY)),
        };
        let arg = Arg {
            name: name.into(),
            ty,
            array_length,
            flags,
            count,
            values,
        };
        arg.validate()?;
        Ok(arg)
    }

    /// Makes each item a tuple of `n` elements (sets `IsArray`); the count is recomputed.
    /// `n` is a `usize` or, as the `nsi` crate 0.10 takes it, a `NonZeroUsize`.
    pub fn array_len(mut self, n: impl ArrayLength) -> Arg {
        let n = n.get();
        self.array_length = n;
        self.flags = self.flags.with(Flags::IS_ARRAY);
        self.count = self
            .values
            .len()
            .checked_div(n * self.ty.components())
            .unwrap_or(0);
        self
    }

    pub fn per_face(mut self) -> Arg {
        self.flags = self.flags.with(Flags::PER_FACE);
        self
    }

    pub fn per_vertex(mut self) -> Arg {
        self.flags = self.flags.with(Flags::PER_VERTEX);
        self
    }

    pub fn linear_interpolation(mut self) -> Arg {
        self.flags = self.flags.with(Flags::INTERPOLATE_LINEAR);
        self
    }

    pub fn name(&self) -> &NsiStr {
        &self.name
    }

    pub fn ty(&self) -> Type {
        self.ty
    }

    /// Elements per item: the array length with `IsArray`, else 1.
    pub fn array_length(&self) -> usize {
        self.array_length
    }

    pub fn is_array(&self) -> bool {
        self.flags.contains(Flags::IS_ARRAY)
    }

    pub fn flags(&self) -> Flags {
        self.flags
    }

    pub fn count(&self) -> usize {
        self.count
    }

    pub fn values(&self) -> &Values {
        &self.values
    }

    pub fn into_values(self) -> Values {
        self.values
    }

    /// Scalars per item: `arraylength × components`.
    pub fn item_size(&self) -> usize {
        self.array_length * self.ty.components()
    }

    /// A description of the layout for messages, e.g. `4 × point[2]`.
    pub fn layout(&self) -> String {
        layout_text(
            self.ty,
            self.count,
            self.is_array().then_some(self.array_length),
        )
    }

    /// Checks that the data kind fits the type and the data length fits the layout.
    pub fn validate(&self) -> Result<(), ArgError> {
        let name = || self.name.lossy().into_owned();
        if self.values.scalar() != self.ty.scalar() {
            return Err(ArgError::WrongScalar {
                name: name(),
                ty: self.ty,
                found: scalar_name(self.values.scalar()),
            });
        }
        if self.is_array() && self.array_length == 0 {
            return Err(ArgError::ZeroArrayLength { name: name() });
        }
        let expected = expected_len(self.ty, self.count, self.array_length)
            .ok_or_else(|| ArgError::TooLarge { name: name() })?;
        if expected != self.values.len() {
            return Err(ArgError::WrongLength {
                name: name(),
                expected,
                found: self.values.len(),
                layout: self.layout(),
            });
        }
        Ok(())
    }

    /// Bitwise equality of everything, NaN payloads included.
    pub fn bit_eq(&self, other: &Arg) -> bool {
        self.name == other.name
            && self.ty == other.ty
            && self.array_length == other.array_length
            && self.flags == other.flags
            && self.count == other.count
            && self.values.bit_eq(&other.values)
    }

    pub fn as_f32(&self) -> Option<&[f32]> {
        match &self.values {
            Values::F32(v) => Some(v),
            _ => None,
        }
    }

    pub fn as_f64(&self) -> Option<&[f64]> {
        match &self.values {
            Values::F64(v) => Some(v),
            _ => None,
        }
    }

    pub fn as_i32(&self) -> Option<&[i32]> {
        match &self.values {
            Values::I32(v) => Some(v),
            _ => None,
        }
    }

    pub fn as_i64(&self) -> Option<&[i64]> {
        match &self.values {
            Values::I64(v) => Some(v),
            _ => None,
        }
    }

    pub fn as_strings(&self) -> Option<&[NsiStr]> {
        match &self.values {
            Values::String(v) => Some(v),
            _ => None,
        }
    }

    pub fn as_pointers(&self) -> Option<&[Pointer]> {
        match &self.values {
            Values::Pointer(v) => Some(v),
            _ => None,
        }
    }
}

/// An array length for [`Arg::array_len`]: `usize` (a literal like `2` still infers as
/// `usize`, this being the only integer type here) or `NonZeroUsize`.
pub trait ArrayLength {
    fn get(self) -> usize;
}

impl ArrayLength for usize {
    fn get(self) -> usize {
        self
    }
}

impl ArrayLength for std::num::NonZeroUsize {
    fn get(self) -> usize {
        std::num::NonZeroUsize::get(self)
    }
}

/// `count × arraylength × components`, or `None` on overflow.
pub fn expected_len(ty: Type, count: usize, array_length: usize) -> Option<usize> {
    count
        .checked_mul(array_length)?
        .checked_mul(ty.components())
}

pub(crate) fn layout_text(ty: Type, count: usize, array_length: Option<usize>) -> String {
    match array_length {
        Some(n) => format!("{count} × {ty}[{n}]"),
        None => format!("{count} × {ty}"),
    }
}

/// Typed constructors, used by the embedding API's argument macros.
impl Arg {
    pub fn float(name: impl Into<NsiStr>, v: &[f32]) -> Arg {
        Arg::new(name, Type::Float, Values::F32(v.into()))
    }
    pub fn double(name: impl Into<NsiStr>, v: &[f64]) -> Arg {
        Arg::new(name, Type::Double, Values::F64(v.into()))
    }
    pub fn integer(name: impl Into<NsiStr>, v: &[i32]) -> Arg {
        Arg::new(name, Type::Integer, Values::I32(v.into()))
    }
    pub fn int64(name: impl Into<NsiStr>, v: &[i64]) -> Arg {
        Arg::new(name, Type::Int64, Values::I64(v.into()))
    }
    pub fn string<S: Into<NsiStr> + Clone>(name: impl Into<NsiStr>, v: &[S]) -> Arg {
        let v: Vec<NsiStr> = v.iter().cloned().map(Into::into).collect();
        Arg::new(name, Type::String, Values::String(v.into()))
    }
    /// Three-component data (color, point, vector, normal) from tuples.
    pub fn triples(name: impl Into<NsiStr>, ty: Type, v: &[[f32; 3]]) -> Arg {
        Arg::new(name, ty, Values::F32(v.iter().flatten().copied().collect()))
    }
    pub fn matrix(name: impl Into<NsiStr>, v: &[[f32; 16]]) -> Arg {
        Arg::new(
            name,
            Type::Matrix,
            Values::F32(v.iter().flatten().copied().collect()),
        )
    }
    pub fn double_matrix(name: impl Into<NsiStr>, v: &[[f64; 16]]) -> Arg {
        Arg::new(
            name,
            Type::DoubleMatrix,
            Values::F64(v.iter().flatten().copied().collect()),
        )
    }
    pub fn pointer(name: impl Into<NsiStr>, v: &[Pointer]) -> Arg {
        Arg::new(name, Type::Pointer, Values::Pointer(v.into()))
    }
}

/// Finds an argument by name; when a name repeats, the last one wins (as `nsi.h` callers
/// such as the `nsi` crate rely on).
pub fn find<'a>(args: &'a [Arg], name: &str) -> Option<&'a Arg> {
    args.iter().rev().find(|a| a.name() == name)
}
