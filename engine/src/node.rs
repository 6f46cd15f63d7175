//! Nodes: one entity per NSI node, found by handle.

use bevy_ecs::prelude::*;
use nodal_nsi::NsiStr;
use std::collections::HashMap;

/// The node types of the NSI book (and the seed's `cubiccurves`). Anything else is
/// `Unknown`: accepted with a warning, stored, and ignored by the renderer.
#[derive(Clone, Debug, PartialEq, Eq, Hash)]
pub enum NodeType {
    Root,
    Global,
    Set,
    Shader,
    Attributes,
    Transform,
    Instances,
    Plane,
    Mesh,
    FaceSet,
    Curves,
    Particles,
    Procedural,
    Volume,
    VdbParticles,
    Nurbs,
    TNurcc,
    Environment,
    OutputDriver,
    OutputLayer,
    Screen,
    PerspectiveCamera,
    OrthographicCamera,
    FisheyeCamera,
    CylindricalCamera,
    SphericalCamera,
    Unknown(NsiStr),
}

impl NodeType {
    pub fn from_name(name: &[u8]) -> NodeType {
        match name {
            b"root" => NodeType::Root,
            b"global" => NodeType::Global,
            b"set" => NodeType::Set,
            b"shader" => NodeType::Shader,
            b"attributes" => NodeType::Attributes,
            b"transform" => NodeType::Transform,
            b"instances" => NodeType::Instances,
            b"plane" => NodeType::Plane,
            b"mesh" => NodeType::Mesh,
            b"faceset" => NodeType::FaceSet,
            b"curves" | b"cubiccurves" => NodeType::Curves,
            b"particles" => NodeType::Particles,
            b"procedural" => NodeType::Procedural,
            b"volume" => NodeType::Volume,
            b"vdbparticles" => NodeType::VdbParticles,
            b"nurbs" => NodeType::Nurbs,
            b"t-nurcc" => NodeType::TNurcc,
            b"environment" => NodeType::Environment,
            b"outputdriver" => NodeType::OutputDriver,
            b"outputlayer" => NodeType::OutputLayer,
            b"screen" => NodeType::Screen,
            b"perspectivecamera" => NodeType::PerspectiveCamera,
            b"orthographiccamera" => NodeType::OrthographicCamera,
            b"fisheyecamera" => NodeType::FisheyeCamera,
            b"cylindricalcamera" => NodeType::CylindricalCamera,
            b"sphericalcamera" => NodeType::SphericalCamera,
            other => NodeType::Unknown(NsiStr::new(other)),
        }
    }

    pub fn name(&self) -> String {
        match self {
            NodeType::Root => "root",
            NodeType::Global => "global",
            NodeType::Set => "set",
            NodeType::Shader => "shader",
            NodeType::Attributes => "attributes",
            NodeType::Transform => "transform",
            NodeType::Instances => "instances",
            NodeType::Plane => "plane",
            NodeType::Mesh => "mesh",
            NodeType::FaceSet => "faceset",
            NodeType::Curves => "curves",
            NodeType::Particles => "particles",
            NodeType::Procedural => "procedural",
            NodeType::Volume => "volume",
            NodeType::VdbParticles => "vdbparticles",
            NodeType::Nurbs => "nurbs",
            NodeType::TNurcc => "t-nurcc",
            NodeType::Environment => "environment",
            NodeType::OutputDriver => "outputdriver",
            NodeType::OutputLayer => "outputlayer",
            NodeType::Screen => "screen",
            NodeType::PerspectiveCamera => "perspectivecamera",
            NodeType::OrthographicCamera => "orthographiccamera",
            NodeType::FisheyeCamera => "fisheyecamera",
            NodeType::CylindricalCamera => "cylindricalcamera",
            NodeType::SphericalCamera => "sphericalcamera",
            NodeType::Unknown(n) => return n.lossy().into_owned(),
        }
        .to_string()
    }

    /// Geometry: a leaf of the scene hierarchy that renders (lights are geometry too).
    pub fn is_geometry(&self) -> bool {
        matches!(
            self,
            NodeType::Plane
                | NodeType::Mesh
                | NodeType::Curves
                | NodeType::Particles
                | NodeType::Procedural
                | NodeType::Volume
                | NodeType::VdbParticles
                | NodeType::Nurbs
                | NodeType::TNurcc
                | NodeType::Environment
        )
    }

    pub fn is_camera(&self) -> bool {
        matches!(
            self,
            NodeType::PerspectiveCamera
                | NodeType::OrthographicCamera
                | NodeType::FisheyeCamera
                | NodeType::CylindricalCamera
                | NodeType::SphericalCamera
        )
    }

    /// Nodes that carry a `transformationmatrix` and `objects` children.
    pub fn is_transform(&self) -> bool {
        matches!(self, NodeType::Transform | NodeType::Root)
    }
}

/// Every node entity has one.
#[derive(Component, Clone, Debug)]
pub struct Node {
    pub handle: NsiStr,
    pub ty: NodeType,
}

/// Handle → entity.
#[derive(Resource, Default)]
pub struct Handles(pub HashMap<NsiStr, Entity>);
