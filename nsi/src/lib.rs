//! nodal-nsi: the Nodal Scene Interface, independent of any renderer.
//!
//! Every input (Rust calls, C calls, ASCII streams, later binary and Lua) becomes one
//! [`Command`] handed to a [`CommandSink`]: the engine, or a stream writer. This crate
//! knows nothing of ECS or pixels.
//!
//! - [`types`]: NSI type ids and parameter flags with the exact `nsi.h` values.
//! - [`arg`]: typed, owned arguments ([`Arg`]) and their size validation.
//! - [`command`]: the twelve calls as data, and the sink trait.
//! - [`diagnostic`]: levels, numeric codes and source locations of every message.
//! - [`ascii`]: the incremental ASCII stream reader and the stream writer.
//! - [`input`]: opening a byte source, with gzip detected by its magic bytes.
//! - [`evaluate`]: the `Evaluate` call: other streams spliced in, with `${VAR}` file names
//!   ([`expand`]) and a guard against streams that include themselves.

pub mod arg;
pub mod ascii;
pub mod command;
pub mod diagnostic;
pub mod evaluate;
pub mod expand;
pub mod input;
pub mod nsi_str;
pub mod types;

pub use arg::{Arg, ArgError, Pointer, Values};
pub use command::{Command, CommandSink};
pub use diagnostic::{Code, Diagnostic, Level, Location, Report};
pub use nsi_str::NsiStr;
pub use types::{Flags, Type};

/// The root node's handle: always exists, never created or deleted.
pub const ROOT: &str = ".root";
/// The global settings node's handle: always exists, never created or deleted.
pub const GLOBAL: &str = ".global";
/// Wildcard for nodes and attribute names (`NSI_ALL_NODES`, `NSI_ALL_ATTRIBUTES`).
pub const ALL: &str = ".all";
