//! Nodal: a Nodal Scene Interface renderer.
//!
//! The embedding API mirrors the `nsi` crate 0.10: [`Context`], the argument macros
//! ([`f32!`], [`point_slice!`], …), the node-type constants and the callbacks, so that code
//! written for that crate ports with `use nodal as nsi;`.
pub use nodal_nsi as nsi;
pub mod cli;

pub mod argument;
pub mod callback;
pub mod context;
pub mod node;
pub mod output;
mod render_job;
mod stream;

// The macro helpers stay in `argument`, so that `use nodal::*` brings no functions named
// `f32` or `string` into scope.
pub use argument::{
    ArgName, ArgSlice, ArgVec, Attribute, BUCKET_ORDER, CALLBACK_ERROR, CALLBACK_STOP, Color3F32,
    Color4F32, FIELD_OF_VIEW, FILENAME, MATRIX, Matrix3F32, Matrix4F32, Matrix4F64, Normal3F32,
    OVERSAMPLING, POSITION, Parameter, Point2F32, Point3F32, Point4F32, RESOLUTION,
    STREAM_FILENAME, STREAM_FORMAT, STREAM_PATH_REPLACEMENT, TRIM_CURVES_CURVE_COUNT,
    TRIM_CURVES_CV_COUNT, TRIM_CURVES_KNOT, TRIM_CURVES_LOOP_COUNT, TRIM_CURVES_MAX,
    TRIM_CURVES_MIN, TRIM_CURVES_ORDER, TRIM_CURVES_SENSE, TRIM_CURVES_U, TRIM_CURVES_V,
    TRIM_CURVES_W, U_COUNT, U_KNOT, U_ORDER, V_COUNT, V_KNOT, V_ORDER, Vector2F32, Vector3F32,
    WEIGHTED_POSITION,
};
pub use callback::{
    CallbackPtr, ErrorCallback, Reference, RenderStatus, StableDeref, StatusCallback,
};
pub use context::Context;
pub use nodal_nsi::Arg;
pub use nodal_nsi::arg::ArrayLength;
pub use node::*;
