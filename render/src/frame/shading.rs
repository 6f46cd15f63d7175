//! The per-frame shading setup: which layers need the path tracer, the compiled materials
//! of every instance, the environments and the light set.

use std::sync::Arc;

use glam::{DVec3, Vec3};
use nodal_engine::NodeType;
use nodal_engine::networks::slot_shader;
use nodal_engine::resolve::effective;
use nodal_engine::snapshot::RenderSnapshot;
use nodal_nsi::Values;
use nodal_shadevm::vm::{ShaderGroup, ray};

use super::builtin::Builtin;
use crate::output::{OutputLayer, VariableSource};
use crate::trace::lights::may_emit;
use crate::trace::{EnvLight, FaceParts, Part, ShadeInstance};

/// What an output layer shows.
#[derive(Clone, Debug, PartialEq)]
pub enum LayerSource {
    Builtin(Builtin),
    /// `Ci`: the path-traced radiance.
    Ci,
    /// An `outputvariable` AOV of the first hit.
    Aov(Arc<str>),
    /// An attribute (or primitive variable) of the geometry the camera ray hit.
    Attribute(String),
    /// An unknown built-in: black, reported once.
    Unknown,
}

impl LayerSource {
    pub fn of(l: &OutputLayer) -> LayerSource {
        match l.variable_source {
            VariableSource::Builtin => Builtin::parse(&l.variable_name)
                .map(LayerSource::Builtin)
                .unwrap_or(LayerSource::Unknown),
            VariableSource::Shader if l.variable_name == "Ci" => LayerSource::Ci,
            VariableSource::Shader => LayerSource::Aov(Arc::from(l.variable_name.as_str())),
            VariableSource::Attribute => LayerSource::Attribute(l.variable_name.clone()),
        }
    }

    /// Whether the layer needs shading (materials, lights, the path tracer).
    pub fn shades(&self) -> bool {
        matches!(
            self,
            LayerSource::Ci | LayerSource::Aov(_) | LayerSource::Attribute(_)
        )
    }
}

/// Visible unless the attribute says 0 (`visibility.<ray>`, falling back to `visibility`).
fn visible(attrs: &nodal_engine::resolve::ResolvedSet, name: &str) -> bool {
    visible_from(attrs, name, &[])
}

/// [`visible`] for rays leaving objects that carry `receivers` (visibility overrides).
fn visible_from(
    attrs: &nodal_engine::resolve::ResolvedSet,
    name: &str,
    receivers: &[nodal_engine::Entity],
) -> bool {
    effective(attrs, name, receivers).is_none_or(|w| super::renderer::truthy(&w.value))
}

/// The ray types an instance is visible to.
pub fn visibility_mask(attrs: &nodal_engine::resolve::ResolvedSet) -> u32 {
    visibility_mask_from(attrs, &[])
}

/// [`visibility_mask`] for rays leaving objects that carry `receivers`.
pub fn visibility_mask_from(
    attrs: &nodal_engine::resolve::ResolvedSet,
    receivers: &[nodal_engine::Entity],
) -> u32 {
    let visible = |name: &str| visible_from(attrs, name, receivers);
    let mut m = 0;
    let specular = visible("visibility.specular");
    // 3Delight's `visibility.transmission` is visibility to shadow (transmission) rays.
    let transmission = visible("visibility.transmission");
    for (name, bits) in [
        ("visibility.camera", ray::CAMERA),
        ("visibility.diffuse", ray::DIFFUSE | ray::TRANSMISSION),
        ("visibility.shadow", ray::SHADOW),
        ("visibility.reflection", ray::REFLECTION | ray::GLOSSY),
        ("visibility.refraction", ray::REFRACTION),
    ] {
        let spec_gated = bits & (ray::REFLECTION | ray::REFRACTION) != 0;
        let shadow_gated = bits & ray::SHADOW != 0;
        if visible(name) && (!spec_gated || specular) && (!shadow_gated || transmission) {
            m |= bits;
        }
    }
    m
}

pub fn flag(attrs: &nodal_engine::resolve::ResolvedSet, name: &str) -> bool {
    effective(attrs, name, &[]).is_some_and(|w| match &w.value {
        nodal_engine::resolve::Value::Attr(_) => super::renderer::truthy(&w.value),
        _ => false,
    })
}

/// The environments of a snapshot, with their materials.
pub fn environments(
    snap: &RenderSnapshot,
    material: &mut dyn FnMut(Option<u64>) -> Option<Arc<nodal_shadevm::vm::ShaderGroup>>,
) -> Vec<EnvLight> {
    let mut out = Vec::new();
    for inst in &snap.instances {
        let g = &snap.geometries[inst.geometry];
        if g.ty != NodeType::Environment {
            continue;
        }
        let Some(group) = material(slot_shader(&inst.attributes, "surfaceshader")) else {
            continue;
        };
        let angle = match g.attributes.get("angle").map(|a| a.first().values()) {
            Some(Values::F64(v)) => v.first().copied().unwrap_or(360.0),
            Some(Values::F32(v)) => v.first().map(|&x| f64::from(x)).unwrap_or(360.0),
            Some(Values::I32(v)) => v.first().map(|&x| f64::from(x)).unwrap_or(360.0),
            _ => 360.0,
        }
        .clamp(0.0, 360.0);
        let axis = inst
            .world
            .at(0.0)
            .transform_vector3(DVec3::Z)
            .normalize_or_zero();
        if axis == DVec3::ZERO {
            continue;
        }
        let cos_half = (angle.to_radians() * 0.5).cos() as f32;
        let solid_angle = if angle == 0.0 {
            0.0
        } else {
            std::f32::consts::TAU * (1.0 - cos_half)
        };
        out.push(EnvLight {
            group,
            axis: axis.as_vec3(),
            cos_half: if angle == 0.0 { 1.0 } else { cos_half },
            solid_angle,
            camera_visible: visible(&inst.attributes, "visibility.camera"),
            instance_id: inst.id,
            path: inst.path.clone(),
            map: None,
        });
    }
    out
}

/// Whether a network calls `surfacearea()`.
fn uses_surfacearea(group: &nodal_shadevm::vm::ShaderGroup) -> bool {
    group.layers().iter().any(|l| {
        l.shader
            .code
            .iter()
            .any(|op| op.opcode == nodal_shadevm::oso::Opcode::Surfacearea)
    })
}

/// World-space surface area of the triangles of a mesh under `m` that `keep` keeps.
pub fn world_area(
    p: &super::geometry::Prepared,
    m: glam::DMat4,
    keep: impl Fn(usize) -> bool,
) -> f32 {
    let at = |i: u32| {
        let k = i as usize * 3;
        m.transform_point3(DVec3::new(
            f64::from(p.positions[k]),
            f64::from(p.positions[k + 1]),
            f64::from(p.positions[k + 2]),
        ))
    };
    let mut a = 0.0;
    for (_, t) in p
        .mesh
        .triangles
        .iter()
        .enumerate()
        .filter(|(i, _)| keep(*i))
    {
        let (x, y, z) = (at(t[0]), at(t[1]), at(t[2]));
        a += 0.5 * (y - x).cross(z - x).length();
    }
    a as f32
}

/// Whether an object with `attrs` and `material` emits: `regularemission 0` turns its
/// (non-quantized) emission off.
fn emits(attrs: &nodal_engine::resolve::ResolvedSet, material: &ShaderGroup) -> bool {
    let regular =
        effective(attrs, "regularemission", &[]).is_none_or(|w| super::renderer::truthy(&w.value));
    regular && may_emit(material)
}

/// Builds the path tracer's instance table; `material` gives the network of a
/// `surfaceshader` slot (the default material for none).
pub fn shade_instance(
    info: (&Arc<super::geometry::Prepared>, glam::DMat4, glam::DMat3),
    record: &nodal_engine::snapshot::InstanceRecord,
    material: &dyn Fn(Option<u64>) -> Arc<ShaderGroup>,
) -> ShadeInstance {
    let attrs = &record.attributes;
    let of = |a: &nodal_engine::resolve::ResolvedSet| material(slot_shader(a, "surfaceshader"));
    let material = of(attrs);
    let emissive = emits(attrs, &material);
    let mesh = &info.0.mesh;
    let parts = FaceParts::new(
        &mesh.faces,
        mesh.face_count,
        record.facesets.iter().map(|f| {
            let m = of(&f.attributes);
            let part = Part {
                emissive: emits(&f.attributes, &m),
                material: m,
                attributes: f.attributes.clone(),
                area: 1.0,
            };
            (f.faces.clone(), part)
        }),
    )
    .map(|mut fp| {
        // A faceset's `surfacearea()` is the area of its faces: an emitter's power spreads
        // over them.
        let FaceParts { of_triangle, parts } = &mut fp;
        for (k, part) in parts.iter_mut().enumerate() {
            if uses_surfacearea(&part.material) {
                part.area = world_area(info.0, info.1, |t| usize::from(of_triangle[t]) == k + 1);
            }
        }
        Arc::new(fp)
    });
    let material_ref = material.clone();
    ShadeInstance {
        prepared: info.0.clone(),
        transform: info.1,
        normal: info.2,
        emissive,
        material,
        attributes: attrs.clone(),
        matte: flag(attrs, "matte"),
        // O(triangles): only for materials that ask (emitters normalise power by it).
        area: if uses_surfacearea(&material_ref) {
            world_area(info.0, info.1, |_| true)
        } else {
            1.0
        },
        path: record.path.clone(),
        parts,
        source: 0,
    }
}

/// The light groups of a view: one per distinct non-empty `lightset` among its layers (at
/// most `MAX_GROUPS`; further ones are reported and render all lights), and the group of
/// each layer.
pub fn light_groups(
    lightsets: &[Vec<String>],
    instances: &[Option<ShadeInstance>],
    envs: &[EnvLight],
    warn: &mut dyn FnMut(String),
) -> (crate::trace::LightGroups, Vec<Option<usize>>) {
    use crate::trace::MAX_GROUPS;
    let mut sets: Vec<&Vec<String>> = Vec::new();
    let mut of_layer = Vec::with_capacity(lightsets.len());
    for ls in lightsets {
        if ls.is_empty() {
            of_layer.push(None);
            continue;
        }
        let g = match sets.iter().position(|s| *s == ls) {
            Some(g) => Some(g),
            None if sets.len() < MAX_GROUPS => {
                sets.push(ls);
                Some(sets.len() - 1)
            }
            None => {
                warn(format!(
                    "more than {MAX_GROUPS} different light sets in one view: the others show every light"
                ));
                None
            }
        };
        of_layer.push(g);
    }
    let mask = |path: &[nodal_nsi::NsiStr]| -> u8 {
        let mut m = 0u8;
        for (g, set) in sets.iter().enumerate() {
            if path
                .iter()
                .any(|h| set.iter().any(|s| h.as_bytes() == s.as_bytes()))
            {
                m |= 1 << g;
            }
        }
        m
    };
    let groups = crate::trace::LightGroups {
        instances: instances
            .iter()
            .map(|i| {
                i.as_ref()
                    .map_or(0, |i| if i.emissive { mask(&i.path) } else { 0 })
            })
            .collect(),
        envs: envs.iter().map(|e| mask(&e.path)).collect(),
    };
    (groups, of_layer)
}

pub fn lum(c: Vec3) -> f32 {
    c.dot(Vec3::new(0.2126, 0.7152, 0.0722))
}
