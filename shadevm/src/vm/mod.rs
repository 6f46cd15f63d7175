//! The OSL VM: shader groups built from `.oso` masters and run one point at a time.
//!
//! A [`ShaderGroup`] is built once per shader network ([`ShaderGroup::build`]): every
//! symbol of every layer gets typed register slots (floats with their derivative blocks,
//! ints, interned strings, closures), the structured control flow is lowered to jumps, and
//! each op becomes an instruction specialised by its operand types. The group is immutable
//! and shared; each thread shades with its own [`ShadingContext`], which resets registers
//! from the group's image, runs the entry layer (upstream layers run when a connected
//! parameter is first read, as OSL's lazy layers do) and leaves the closure tree in its
//! arena.
//!
//! ```no_run
//! use std::sync::Arc;
//! use nodal_shadevm::closure::ClosureRegistry;
//! use nodal_shadevm::vm::{NoServices, ShaderGlobals, ShaderGroup, ShadingContext};
//!
//! let master = Arc::new(nodal_shadevm::oso::load("matte.oso")?);
//! let group = ShaderGroup::single(master, vec![], ClosureRegistry::standard())?;
//! let mut ctx = ShadingContext::new();
//! ctx.execute(&group, &ShaderGlobals::default(), &NoServices);
//! let lobes = ctx.arena().flatten(ctx.result_closure(&group), group.registry());
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
//!
//! Handlers work on one point; operands are offsets, so a batched mode (lanes of the same
//! instruction) can reuse the decoded program unchanged.

mod access;
mod batch;
mod build;
mod color;
mod decode_data;
mod decode_math;
mod decode_query;
mod exec;
mod exec_closure;
mod exec_geom;
mod exec_pure;
mod exec_query;
mod fold;
mod globals;
mod inst;
mod layout;
mod lower;
mod math;
mod prune;
mod regview;
mod spline;
mod strings;
mod unchecked;

pub use batch::{BatchContext, LANES};
pub use build::{ConnectionSpec, GroupError, Layer, LayerSpec, ParamValue, ShaderGroup};
pub use color::{blackbody, transform as transform_color};
pub use exec::ShadingContext;
pub use globals::{AttrDest, MessageKind, NoServices, Services, ShaderGlobals, ray};
pub use strings::StrId;

/// A symbol's value after a shade.
#[derive(Clone, Debug, PartialEq)]
pub enum Value {
    Int(Vec<i32>),
    Float(Vec<f32>),
    Str(Vec<String>),
    /// Each closure as OSL's printf `%s` describes it.
    Closure(Vec<String>),
}
