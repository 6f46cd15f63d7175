//! nodal-shadevm: the `.oso` loader, the OSL bytecode VM, closures and shader networks.
//!
//! It depends on neither the engine nor the renderer. See `ARCHITECTURE.md`.

pub mod closure;
pub mod format;
pub mod library;
pub mod noise;
pub mod oso;
pub mod texture;
pub mod vm;
