//! OSL closures: the registry of closure declarations, the per-shade arena holding the
//! weighted closure tree that the VM's `closure`/`mul`/`add`/`assign` ops build, OSL's printed
//! form of a closure, and flattening into the lobes a path tracer samples.
//!
//! The model is OSL's (`src/liboslexec/opclosure.cpp`, `src/testrender/shading.cpp`):
//!
//! ```
//! use glam::Vec3;
//! use nodal_shadevm::closure::{ClosureArena, ClosureArg, ClosureRegistry};
//!
//! let reg = ClosureRegistry::standard();
//! let mut arena = ClosureArena::new();
//! let diffuse = reg.lookup("diffuse").unwrap();
//! let d = arena.component(diffuse, Vec3::ONE, &[ClosureArg::Triple(Vec3::Z)], &[]);
//! let ci = arena.mul(d, Vec3::splat(0.5));
//! assert_eq!(arena.describe(ci, &reg), "(0.5, 0.5, 0.5) * diffuse ((0, 0, 1), \"label\", \"\")");
//! let flat = arena.flatten(ci, &reg);
//! assert_eq!(flat.lobes[0].weight, Vec3::splat(0.5));
//! ```
//!
//! * [`registry`]: names, positional layouts, keywords ([`ClosureRegistry::standard`]).
//! * [`arena`]: [`ClosureArena`] and [`ClosureRef`] (NULL, component, mul, add).
//! * [`describe`]: `printf("%s", closure)`.
//! * [`lobe`]: [`LobeKind`] and albedo estimates; [`optics`]: their Fresnel terms.
//! * [`flatten`]: [`Flattened`] (lobes, emission, background, transparency, holdout, AOVs).

pub mod arena;
pub mod describe;
pub mod flatten;
pub mod lobe;
pub mod optics;
pub mod registry;

pub use arena::{ArenaStats, ClosureArena, ClosureArg, ClosureRef, NodeView};
pub use flatten::{FlattenParams, Flattened, UnknownCounts};
pub use lobe::{Distribution, Lobe, LobeKind, MicrofacetMode, ThinFilm};
pub use registry::{ClosureDecl, ClosureId, ClosureKind, ClosureRegistry, ParamType};
