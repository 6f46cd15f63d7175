//! nodal-shadevm: the `.oso` loader, the OSL bytecode VM, closures and shader networks.
//!
//! It depends on neither the engine nor the renderer. So far it holds the `.oso` loader
//! (`oso`) and OSL's noise functions (`noise`); the VM comes next. See `ARCHITECTURE.md`.

pub mod noise;
pub mod oso;
