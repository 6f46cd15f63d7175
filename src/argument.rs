//! Arguments the way the `nsi` crate 0.10 builds them: one macro per NSI type, taking a
//! name and a Rust value whose shape fits the type (`point_slice!` takes `&[[f32; 3]]`, so
//! a list of points can never be a scalar short).
//!
//! Every macro expands to one function of this module, so a macro is as type-checked as
//! a call. The name is a string, or a typed [`Attribute`] constant such as [`POSITION`],
//! which only fits the macro of its own data shape: `point_slice!(POSITION, ..)` compiles,
//! `f32_slice!(POSITION, ..)` does not. Unlike the `nsi` crate, a name may be any
//! expression (a `String` made at run time, a variable), not only a literal or a constant.
//!
//! All values are copied when the argument is made, as the C API copies them in the call.

use crate::callback::{CallbackPtr, Reference, StableDeref};
use nodal_nsi::{Arg, NsiStr, Pointer, Type, Values};
use std::fmt;
use std::hash::{Hash, Hasher};
use std::marker::PhantomData;

/// The `nsi` crate's name for an argument list. Nodal's arguments own their data, so the
/// two lifetimes only keep signatures written against the `nsi` crate compiling.
pub type ArgSlice<'a, 'b> = [Arg];
/// See [`ArgSlice`].
pub type ArgVec<'a, 'b> = Vec<Arg>;

/// A 2D point.
pub type Point2F32 = [f32; 2];
/// A 3D point.
pub type Point3F32 = [f32; 3];
/// A rational (weighted) point: xyzw.
pub type Point4F32 = [f32; 4];
/// A 2D vector.
pub type Vector2F32 = [f32; 2];
/// A 3D vector.
pub type Vector3F32 = [f32; 3];
/// A 3D normal.
pub type Normal3F32 = [f32; 3];
/// An RGB colour.
pub type Color3F32 = [f32; 3];
/// An RGBA colour.
pub type Color4F32 = [f32; 4];
/// A 3×3 matrix.
pub type Matrix3F32 = [[f32; 3]; 3];
/// A 4×4 matrix (the macros take it flat, as 16 values, row-major).
pub type Matrix4F32 = [[f32; 4]; 4];
/// A 4×4 double matrix (the macros take it flat, as 16 values, row-major).
pub type Matrix4F64 = [[f64; 4]; 4];

/// The typed name of an attribute or call argument: `T` is the data shape it takes.
pub struct Attribute<T: ?Sized> {
    name: &'static str,
    _shape: PhantomData<fn() -> T>,
}

/// A call argument's typed name; the same type as [`Attribute`].
pub type Parameter<T> = Attribute<T>;

impl<T: ?Sized> Attribute<T> {
    pub const fn new(name: &'static str) -> Attribute<T> {
        Attribute {
            name,
            _shape: PhantomData,
        }
    }

    pub const fn name(&self) -> &'static str {
        self.name
    }
}

// By hand: derives would demand `T: Clone` and so on of a shape that is never a value.
impl<T: ?Sized> Clone for Attribute<T> {
    fn clone(&self) -> Self {
        *self
    }
}
impl<T: ?Sized> Copy for Attribute<T> {}
impl<T: ?Sized> PartialEq for Attribute<T> {
    fn eq(&self, other: &Self) -> bool {
        self.name == other.name
    }
}
impl<T: ?Sized> Eq for Attribute<T> {}
impl<T: ?Sized> Hash for Attribute<T> {
    fn hash<H: Hasher>(&self, state: &mut H) {
        self.name.hash(state)
    }
}
impl<T: ?Sized> fmt::Debug for Attribute<T> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("Attribute")
            .field("name", &self.name)
            .finish()
    }
}

/// The perspective camera's field of view in degrees (`fov`).
pub const FIELD_OF_VIEW: Attribute<f32> = Attribute::new("fov");
/// A screen's `[width, height]` in pixels.
pub const RESOLUTION: Attribute<[i32]> = Attribute::new("resolution");
/// A screen's pixel oversampling.
pub const OVERSAMPLING: Attribute<i32> = Attribute::new("oversampling");
/// A transform's matrix (`transformationmatrix`).
pub const MATRIX: Attribute<Matrix4F64> = Attribute::new("transformationmatrix");
/// A shader's file (`shaderfilename`).
pub const FILENAME: Attribute<&'static str> = Attribute::new("shaderfilename");
/// Vertex positions (`P`).
pub const POSITION: Attribute<[Point3F32]> = Attribute::new("P");
/// Rational vertex positions (`Pw`).
pub const WEIGHTED_POSITION: Attribute<[Point4F32]> = Attribute::new("Pw");
/// NURBS control points along u (`nu`).
pub const U_COUNT: Attribute<i32> = Attribute::new("nu");
/// NURBS control points along v (`nv`).
pub const V_COUNT: Attribute<i32> = Attribute::new("nv");
/// NURBS order along u (`uorder`).
pub const U_ORDER: Attribute<i32> = Attribute::new("uorder");
/// NURBS order along v (`vorder`).
pub const V_ORDER: Attribute<i32> = Attribute::new("vorder");
/// NURBS knots along u (`uknot`).
pub const U_KNOT: Attribute<[f32]> = Attribute::new("uknot");
/// NURBS knots along v (`vknot`).
pub const V_KNOT: Attribute<[f32]> = Attribute::new("vknot");
/// Trim loops of a NURBS surface.
pub const TRIM_CURVES_LOOP_COUNT: Attribute<i32> = Attribute::new("trimcurves.nloops");
/// Curves per trim loop.
pub const TRIM_CURVES_CURVE_COUNT: Attribute<[i32]> = Attribute::new("trimcurves.ncurves");
/// Control points per trim curve.
pub const TRIM_CURVES_CV_COUNT: Attribute<[i32]> = Attribute::new("trimcurves.n");
/// Order of each trim curve.
pub const TRIM_CURVES_ORDER: Attribute<[i32]> = Attribute::new("trimcurves.order");
/// Knots of all trim curves.
pub const TRIM_CURVES_KNOT: Attribute<[f32]> = Attribute::new("trimcurves.knot");
/// Parametric start of each trim curve.
pub const TRIM_CURVES_MIN: Attribute<[f32]> = Attribute::new("trimcurves.min");
/// Parametric end of each trim curve.
pub const TRIM_CURVES_MAX: Attribute<[f32]> = Attribute::new("trimcurves.max");
/// u of all trim control points.
pub const TRIM_CURVES_U: Attribute<[f32]> = Attribute::new("trimcurves.u");
/// v of all trim control points.
pub const TRIM_CURVES_V: Attribute<[f32]> = Attribute::new("trimcurves.v");
/// Weights of all trim control points.
pub const TRIM_CURVES_W: Attribute<[f32]> = Attribute::new("trimcurves.w");
/// Per trim loop: 0 keeps the inside, 1 cuts a hole.
pub const TRIM_CURVES_SENSE: Attribute<[i32]> = Attribute::new("trimcurves.sense");
/// Bucket order of `.global`.
pub const BUCKET_ORDER: Attribute<&'static str> = Attribute::new("bucketorder");
/// `streamformat` of `Context::new`.
pub const STREAM_FORMAT: Parameter<&'static str> = Parameter::new("streamformat");
/// `streamfilename` of `Context::new`.
pub const STREAM_FILENAME: Parameter<&'static str> = Parameter::new("streamfilename");
/// `streampathreplacement` of `Context::new`. The `nsi` crate spells the value
/// `streampathreplace`, which the manual does not know; this uses the manual's name.
pub const STREAM_PATH_REPLACEMENT: Parameter<&'static str> =
    Parameter::new("streampathreplacement");
/// `errorhandler` of `Context::new`.
pub const CALLBACK_ERROR: Parameter<&'static str> = Parameter::new("errorhandler");
/// `stoppedcallback` of `NSIRenderControl`.
pub const CALLBACK_STOP: Parameter<&'static str> = Parameter::new("stoppedcallback");

/// What an argument macro accepts as a name for data of shape `T`: any string, or an
/// [`Attribute<T>`] of exactly that shape.
pub trait ArgName<T: ?Sized> {
    fn into_name(self) -> NsiStr;
}

impl<T: ?Sized> ArgName<T> for &str {
    fn into_name(self) -> NsiStr {
        self.into()
    }
}

impl<T: ?Sized> ArgName<T> for String {
    fn into_name(self) -> NsiStr {
        self.into()
    }
}

impl<T: ?Sized> ArgName<T> for &String {
    fn into_name(self) -> NsiStr {
        self.into()
    }
}

impl<T: ?Sized> ArgName<T> for Attribute<T> {
    fn into_name(self) -> NsiStr {
        self.name.into()
    }
}

pub fn f32(name: impl ArgName<f32>, v: f32) -> Arg {
    Arg::float(name.into_name(), &[v])
}
pub fn f32_slice(name: impl ArgName<[f32]>, v: &[f32]) -> Arg {
    Arg::float(name.into_name(), v)
}
pub fn f64(name: impl ArgName<f64>, v: f64) -> Arg {
    Arg::double(name.into_name(), &[v])
}
pub fn f64_slice(name: impl ArgName<[f64]>, v: &[f64]) -> Arg {
    Arg::double(name.into_name(), v)
}
pub fn i32(name: impl ArgName<i32>, v: i32) -> Arg {
    Arg::integer(name.into_name(), &[v])
}
pub fn i32_slice(name: impl ArgName<[i32]>, v: &[i32]) -> Arg {
    Arg::integer(name.into_name(), v)
}
pub fn i64(name: impl ArgName<i64>, v: i64) -> Arg {
    Arg::int64(name.into_name(), &[v])
}
pub fn i64_slice(name: impl ArgName<[i64]>, v: &[i64]) -> Arg {
    Arg::int64(name.into_name(), v)
}
pub fn string(name: impl ArgName<&'static str>, v: impl Into<NsiStr>) -> Arg {
    Arg::string(name.into_name(), &[v.into()])
}
pub fn string_slice<S: Into<NsiStr> + Clone>(name: impl ArgName<[&'static str]>, v: &[S]) -> Arg {
    Arg::string(name.into_name(), v)
}
pub fn color(name: impl ArgName<Color3F32>, v: &[f32; 3]) -> Arg {
    Arg::triples(name.into_name(), Type::Color, &[*v])
}
pub fn color_slice(name: impl ArgName<[Color3F32]>, v: &[[f32; 3]]) -> Arg {
    Arg::triples(name.into_name(), Type::Color, v)
}
pub fn point(name: impl ArgName<Point3F32>, v: &[f32; 3]) -> Arg {
    Arg::triples(name.into_name(), Type::Point, &[*v])
}
pub fn point_slice(name: impl ArgName<[Point3F32]>, v: &[[f32; 3]]) -> Arg {
    Arg::triples(name.into_name(), Type::Point, v)
}
pub fn vector(name: impl ArgName<Vector3F32>, v: &[f32; 3]) -> Arg {
    Arg::triples(name.into_name(), Type::Vector, &[*v])
}
pub fn vector_slice(name: impl ArgName<[Vector3F32]>, v: &[[f32; 3]]) -> Arg {
    Arg::triples(name.into_name(), Type::Vector, v)
}
pub fn normal(name: impl ArgName<Normal3F32>, v: &[f32; 3]) -> Arg {
    Arg::triples(name.into_name(), Type::Normal, &[*v])
}
pub fn normal_slice(name: impl ArgName<[Normal3F32]>, v: &[[f32; 3]]) -> Arg {
    Arg::triples(name.into_name(), Type::Normal, v)
}
pub fn matrix_f32(name: impl ArgName<Matrix4F32>, v: &[f32; 16]) -> Arg {
    Arg::matrix(name.into_name(), &[*v])
}
pub fn matrix_f32_slice(name: impl ArgName<[Matrix4F32]>, v: &[[f32; 16]]) -> Arg {
    Arg::matrix(name.into_name(), v)
}
pub fn matrix_f64(name: impl ArgName<Matrix4F64>, v: &[f64; 16]) -> Arg {
    Arg::double_matrix(name.into_name(), &[*v])
}
pub fn matrix_f64_slice(name: impl ArgName<[Matrix4F64]>, v: &[[f64; 16]]) -> Arg {
    Arg::double_matrix(name.into_name(), v)
}
/// Four floats per point, sent flat as `float` data, as the `nsi` crate does.
pub fn point4_f32_slice(name: impl ArgName<[Point4F32]>, v: &[[f32; 4]]) -> Arg {
    Arg::new(
        name.into_name(),
        Type::Float,
        Values::F32(v.iter().flatten().copied().collect()),
    )
}
pub fn reference<S: StableDeref>(name: impl ArgName<&'static str>, v: S) -> Arg {
    callback(name, Reference::new(v))
}
pub fn reference_stable<T: ?Sized>(name: impl ArgName<&'static str>, v: &T) -> Arg {
    callback(name, Reference::from_stable(v))
}
pub fn reference_slice<T>(name: impl ArgName<&'static str>, v: &[&T]) -> Arg {
    let refs: Vec<Pointer> = v
        .iter()
        .map(|r| Reference::from_stable(*r).to_pointer())
        .collect();
    Arg::pointer(name.into_name(), &refs)
}
pub fn callback(name: impl ArgName<&'static str>, v: impl CallbackPtr) -> Arg {
    Arg::pointer(name.into_name(), &[v.to_pointer()])
}

/// One `float`: `f32!("fov", 35.0)`.
#[macro_export]
macro_rules! f32 {
    ($name:expr, $value:expr $(,)?) => {
        $crate::argument::f32($name, $value)
    };
}
/// A list of `float`s: `f32_slice!("knots", &[0.0, 1.0])`.
#[macro_export]
macro_rules! f32_slice {
    ($name:expr, $value:expr $(,)?) => {
        $crate::argument::f32_slice($name, $value)
    };
}
/// One `double`.
#[macro_export]
macro_rules! f64 {
    ($name:expr, $value:expr $(,)?) => {
        $crate::argument::f64($name, $value)
    };
}
/// A list of `double`s.
#[macro_export]
macro_rules! f64_slice {
    ($name:expr, $value:expr $(,)?) => {
        $crate::argument::f64_slice($name, $value)
    };
}
/// One `int`.
#[macro_export]
macro_rules! i32 {
    ($name:expr, $value:expr $(,)?) => {
        $crate::argument::i32($name, $value)
    };
}
/// A list of `int`s: `i32_slice!("resolution", &[640, 480]).array_len(2)`.
#[macro_export]
macro_rules! i32_slice {
    ($name:expr, $value:expr $(,)?) => {
        $crate::argument::i32_slice($name, $value)
    };
}
/// One `int64`.
#[macro_export]
macro_rules! i64 {
    ($name:expr, $value:expr $(,)?) => {
        $crate::argument::i64($name, $value)
    };
}
/// A list of `int64`s.
#[macro_export]
macro_rules! i64_slice {
    ($name:expr, $value:expr $(,)?) => {
        $crate::argument::i64_slice($name, $value)
    };
}
/// One `string` (`&str`, `String`, bytes).
#[macro_export]
macro_rules! string {
    ($name:expr, $value:expr $(,)?) => {
        $crate::argument::string($name, $value)
    };
}
/// A list of `string`s: `string_slice!("names", &["a", "b"])`.
#[macro_export]
macro_rules! string_slice {
    ($name:expr, $value:expr $(,)?) => {
        $crate::argument::string_slice($name, $value)
    };
}
/// One `color` from `&[f32; 3]`.
#[macro_export]
macro_rules! color {
    ($name:expr, $value:expr $(,)?) => {
        $crate::argument::color($name, $value)
    };
}
/// `color`s from `&[[f32; 3]]`.
#[macro_export]
macro_rules! color_slice {
    ($name:expr, $value:expr $(,)?) => {
        $crate::argument::color_slice($name, $value)
    };
}
/// One `point` from `&[f32; 3]`.
#[macro_export]
macro_rules! point {
    ($name:expr, $value:expr $(,)?) => {
        $crate::argument::point($name, $value)
    };
}
/// `point`s from `&[[f32; 3]]`.
#[macro_export]
macro_rules! point_slice {
    ($name:expr, $value:expr $(,)?) => {
        $crate::argument::point_slice($name, $value)
    };
}
/// One `vector` from `&[f32; 3]`.
#[macro_export]
macro_rules! vector {
    ($name:expr, $value:expr $(,)?) => {
        $crate::argument::vector($name, $value)
    };
}
/// `vector`s from `&[[f32; 3]]`.
#[macro_export]
macro_rules! vector_slice {
    ($name:expr, $value:expr $(,)?) => {
        $crate::argument::vector_slice($name, $value)
    };
}
/// One `normal` from `&[f32; 3]`.
#[macro_export]
macro_rules! normal {
    ($name:expr, $value:expr $(,)?) => {
        $crate::argument::normal($name, $value)
    };
}
/// `normal`s from `&[[f32; 3]]`.
#[macro_export]
macro_rules! normal_slice {
    ($name:expr, $value:expr $(,)?) => {
        $crate::argument::normal_slice($name, $value)
    };
}
/// One `matrix` from `&[f32; 16]`, row-major (translation in the last row).
#[macro_export]
macro_rules! matrix_f32 {
    ($name:expr, $value:expr $(,)?) => {
        $crate::argument::matrix_f32($name, $value)
    };
}
/// `matrix` values from `&[[f32; 16]]`.
#[macro_export]
macro_rules! matrix_f32_slice {
    ($name:expr, $value:expr $(,)?) => {
        $crate::argument::matrix_f32_slice($name, $value)
    };
}
/// One `doublematrix` from `&[f64; 16]`, row-major (translation in the last row).
#[macro_export]
macro_rules! matrix_f64 {
    ($name:expr, $value:expr $(,)?) => {
        $crate::argument::matrix_f64($name, $value)
    };
}
/// `doublematrix` values from `&[[f64; 16]]`.
#[macro_export]
macro_rules! matrix_f64_slice {
    ($name:expr, $value:expr $(,)?) => {
        $crate::argument::matrix_f64_slice($name, $value)
    };
}
/// Rational points from `&[[f32; 4]]`, sent as flat `float`s.
#[macro_export]
macro_rules! point4_f32_slice {
    ($name:expr, $value:expr $(,)?) => {
        $crate::argument::point4_f32_slice($name, $value)
    };
}
/// The address of caller-owned data: `&Box<T>`, `&Arc<T>` or `&Pin<Box<T>>`.
#[macro_export]
macro_rules! reference {
    ($name:expr, $value:expr $(,)?) => {
        $crate::argument::reference($name, $value)
    };
}
/// The address of any caller-owned data.
#[macro_export]
macro_rules! reference_stable {
    ($name:expr, $value:expr $(,)?) => {
        $crate::argument::reference_stable($name, $value)
    };
}
/// The addresses of several caller-owned values, from `&[&T]`.
#[macro_export]
macro_rules! reference_slice {
    ($name:expr, $value:expr $(,)?) => {
        $crate::argument::reference_slice($name, $value)
    };
}
/// A closure: [`ErrorCallback`](crate::ErrorCallback) or
/// [`StatusCallback`](crate::StatusCallback).
#[macro_export]
macro_rules! callback {
    ($name:expr, $value:expr $(,)?) => {
        $crate::argument::callback($name, $value)
    };
}

#[cfg(test)]
mod tests {
    use nodal_nsi::{Flags, Type};
    use std::num::NonZeroUsize;

    #[test]
    fn macros_build_typed_args() {
        let p = crate::point_slice!(super::POSITION, &[[0.0, 1.0, 2.0], [3.0, 4.0, 5.0]]);
        assert_eq!(p.name(), "P");
        assert_eq!(p.ty(), Type::Point);
        assert_eq!(p.count(), 2);
        assert_eq!(p.as_f32(), Some(&[0.0, 1.0, 2.0, 3.0, 4.0, 5.0][..]));

        let r = crate::i32_slice!("resolution", &[640, 480])
            .array_len(NonZeroUsize::new(2).expect("2 is not 0"));
        assert_eq!((r.count(), r.array_length()), (1, 2));
        assert!(r.flags().contains(Flags::IS_ARRAY));
        assert!(r.validate().is_ok());

        let m = crate::matrix_f64!("m", &[1.0; 16]);
        assert_eq!((m.ty(), m.count()), (Type::DoubleMatrix, 1));

        let w = crate::point4_f32_slice!("Pw", &[[1.0, 2.0, 3.0, 1.0]]);
        assert_eq!((w.ty(), w.count()), (Type::Float, 4));

        let name = String::from("run.time");
        let s = crate::string_slice!(&name, &["a", "b"]);
        assert_eq!(s.name(), "run.time");
        assert_eq!(s.count(), 2);
    }
}
