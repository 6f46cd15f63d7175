//! nodal-shadevm: the `.oso` loader, the OSL bytecode VM, closures and shader networks.
//!
//! It depends on neither the engine nor the renderer. The crate is empty until the
//! shading issue lands; see `ARCHITECTURE.md`.

pub mod noise;
pub mod oso;
