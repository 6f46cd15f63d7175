//! Light transport: a unidirectional path tracer over the flattened OSL closures.
//!
//! At every vertex a path adds the emission it sees (weighted by multiple importance
//! sampling against the light sampling that could have found the same light), samples one
//! light (next-event estimation, MIS-weighted against BSDF sampling), then samples the
//! BSDF to continue. NSI's `maximumraydepth.*` bound the scattering events of each kind:
//! a vertex reached past a limit still shows emission (it is the BSDF-sampling half of
//! the previous vertex's direct lighting) but scatters no further. Russian roulette after
//! `roulette_depth` bounces divides by its survival probability, so the estimate stays
//! unbiased. Non-finite samples are discarded and counted, never splatted.
//!
//! - [`lights`]: emissive triangles and environments, their sampling and pdfs.
//! - [`envmap`]: importance maps of environments, tabulated from their shaders.
//! - [`shade`]: OSL globals at a hit and running the material.
//! - [`path`]: the path loop.
//! - [`settings`]: `.global` depths, lengths, samples, the indirect clamp.
//! - [`rng`]: per-sample random streams.
//! - [`parts`]: facesets with materials of their own.

pub mod envmap;
pub mod lights;
pub mod parts;
pub mod path;
pub mod rng;
pub mod settings;
pub mod shade;

use std::sync::Arc;

use glam::{DMat3, DMat4};
use nodal_engine::resolve::ResolvedSet;
use nodal_shadevm::texture::TextureSystem;
use nodal_shadevm::vm::ShaderGroup;

use crate::accel::Scene;
use crate::frame::geometry::Prepared;
use crate::shading::ShaderLog;

pub use lights::{EnvLight, LightSet, LightSource};
pub use parts::{FaceParts, Part};
pub use path::{PathResult, trace_path};
pub use settings::TraceSettings;
pub use shade::{PointDiffs, ThreadShading};

/// What the path tracer needs of one instance.
#[derive(Clone)]
pub struct ShadeInstance {
    pub prepared: Arc<Prepared>,
    pub transform: DMat4,
    pub normal: DMat3,
    pub material: Arc<ShaderGroup>,
    pub attributes: Arc<ResolvedSet>,
    /// Camera rays see it as a holdout (`matte`).
    pub matte: bool,
    /// World-space surface area (`surfacearea()`).
    pub area: f32,
    /// Its material can emit and `regularemission` is not 0: it is a light, and its
    /// emission shows to rays that hit it.
    pub emissive: bool,
    /// Handles from `.root` to the geometry, for light sets.
    pub path: Arc<[nodal_nsi::NsiStr]>,
    /// Facesets with shading of their own.
    pub parts: Option<Arc<FaceParts>>,
    /// The query-mask bits of its source group ([`crate::accel::source_bits`]): rays
    /// leaving it see the visibility overrides of the attributes nodes it carries.
    pub source: u32,
}

impl ShadeInstance {
    /// The material of `triangle`: its faceset's, else the instance's.
    pub fn material_at(&self, triangle: u32) -> &Arc<ShaderGroup> {
        self.part(triangle).map_or(&self.material, |p| &p.material)
    }

    /// The attributes `triangle` is shaded with (`getattribute`).
    pub fn attributes_at(&self, triangle: u32) -> &Arc<ResolvedSet> {
        self.part(triangle)
            .map_or(&self.attributes, |p| &p.attributes)
    }

    /// Whether `triangle` is part of a light.
    pub fn emissive_at(&self, triangle: u32) -> bool {
        self.part(triangle).map_or(self.emissive, |p| p.emissive)
    }

    /// `surfacearea()` at `triangle`: its faceset's area, else the instance's.
    pub fn area_at(&self, triangle: u32) -> f32 {
        self.part(triangle).map_or(self.area, |p| p.area)
    }

    /// Whether any of its triangles may emit.
    pub fn any_emissive(&self) -> bool {
        self.emissive || self.parts.as_ref().is_some_and(|p| p.any_emissive())
    }

    fn part(&self, triangle: u32) -> Option<&Part> {
        self.parts.as_ref()?.part(triangle)
    }
}

/// Light groups: the distinct `lightset`s of a view's layers. Bit `g` of a light's mask says
/// it belongs to group `g`; a path credits each contribution to the groups of its light.
pub const MAX_GROUPS: usize = 8;

#[derive(Clone, Debug, Default)]
pub struct LightGroups {
    /// By instance slot.
    pub instances: Vec<u8>,
    /// By environment index.
    pub envs: Vec<u8>,
}

impl LightGroups {
    pub fn mask(&self, source: LightSource) -> u8 {
        match source {
            LightSource::Instance(i) => self.instances.get(i as usize).copied().unwrap_or(0),
            LightSource::Env(i) => self.envs.get(i).copied().unwrap_or(0),
        }
    }
}

/// The scene as the path tracer sees it during one frame.
pub struct ShadingScene<'a> {
    pub groups: &'a LightGroups,
    pub accel: &'a Scene,
    /// By instance slot (the accel's instance ids).
    pub instances: &'a [Option<ShadeInstance>],
    pub lights: &'a LightSet,
    pub settings: TraceSettings,
    pub textures: &'a Arc<TextureSystem>,
    pub spaces: &'a crate::shading::Spaces,
    pub log: &'a dyn ShaderLog,
}
