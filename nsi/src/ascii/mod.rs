//! The ASCII NSI stream: an incremental, token-based reader and a writer that round-trips
//! every command bit for bit.
//!
//! Grammar (token-based; whitespace and newlines do not matter; `#` comments to end of line):
//!
//! ```text
//! command := Create STR STR params | Delete STR params | Rename STR STR params
//!          | SetAttribute STR params | SetAttributeAtTime STR NUM params
//!          | DeleteAttribute STR STR | Connect STR STR STR STR params
//!          | Disconnect STR STR STR STR | Evaluate params | RenderControl params
//!          | Begin params | End
//! params  := { STR(name) STR(type) INT(count) values }
//! type    := { flag } base [ '[' INT ']' ]      flag: v per-vertex, f per-face, l linear, i (ignored)
//! values  := '[' { NUM | STR } ']' | NUM | STR
//! ```

mod escape;
mod lexer;
mod number;
mod reader;
mod typespec;
mod writer;

pub use escape::{escape_into, unescape};
pub use reader::{ReadSummary, Reader, read_stream};
pub use typespec::{TypeSpec, format_typespec, parse_typespec};
pub use writer::{Writer, write_commands};
