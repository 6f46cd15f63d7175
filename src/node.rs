//! Node types and reserved handles, with the names and values of the `nsi` crate 0.10
//! (`nsi-trait`), plus the manual's node types that crate lacks.
//!
//! Node types are plain strings: any other type name passes straight through to the engine,
//! which reports the ones it does not know.

use std::fmt;

/// Wildcard for nodes (and attribute names) in `disconnect` (`.all`).
pub const ALL: &str = nodal_nsi::ALL;
/// The scene's root (`.root`): always exists, never created or deleted.
pub const ROOT: &str = nodal_nsi::ROOT;
/// The global settings node (`.global`): always exists, never created or deleted.
pub const GLOBAL: &str = nodal_nsi::GLOBAL;

/// Groups of nodes.
pub const SET: &str = "set";
/// An OSL shader, or one layer of a shader network.
pub const SHADER: &str = "shader";
/// Generic attributes (visibility, shaders, …) for the geometry it connects to.
pub const ATTRIBUTES: &str = "attributes";
/// A transformation placing the objects connected to it.
pub const TRANSFORM: &str = "transform";
/// Instances of other nodes.
pub const INSTANCES: &str = "instances";
/// An infinite plane.
pub const PLANE: &str = "plane";
/// A polygon mesh or subdivision surface.
pub const MESH: &str = "mesh";
/// Attributes for a part of a mesh, curves or particles.
pub const FACE_SET: &str = "faceset";
/// The `nsi` crate 0.8 spelling of [`FACE_SET`].
pub const FACESET: &str = FACE_SET;
/// Linear, b-spline and Catmull-Rom curves.
pub const CURVES: &str = "curves";
/// A collection of particles.
pub const PARTICLES: &str = "particles";
/// Particles read from an OpenVDB points grid.
pub const VDB_PARTICLES: &str = "vdbparticles";
/// A NURBS surface (a draft of the manual).
pub const NURBS: &str = "nurbs";
/// Geometry loaded or generated when needed.
pub const PROCEDURAL: &str = "procedural";
/// A volume read from an OpenVDB file.
pub const VOLUME: &str = "volume";
/// Geometry defining environment lighting.
pub const ENVIRONMENT: &str = "environment";
/// An orthographic camera.
pub const ORTHOGRAPHIC_CAMERA: &str = "orthographiccamera";
/// A perspective camera.
pub const PERSPECTIVE_CAMERA: &str = "perspectivecamera";
/// A fisheye camera.
pub const FISHEYE_CAMERA: &str = "fisheyecamera";
/// A cylindrical camera.
pub const CYLINDRICAL_CAMERA: &str = "cylindricalcamera";
/// A spherical camera.
pub const SPHERICAL_CAMERA: &str = "sphericalcamera";
/// Where rendered pixels go.
pub const OUTPUT_DRIVER: &str = "outputdriver";
/// One layer of output, connected to output drivers.
pub const OUTPUT_LAYER: &str = "outputlayer";
/// How a camera's view is rasterized into output layers.
pub const SCREEN: &str = "screen";

/// The node types of the manual (and the reserved handles), as an enum.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[non_exhaustive]
pub enum NodeType {
    All,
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
    VdbParticles,
    Nurbs,
    Procedural,
    Volume,
    Environment,
    OrthographicCamera,
    PerspectiveCamera,
    FisheyeCamera,
    CylindricalCamera,
    SphericalCamera,
    OutputDriver,
    OutputLayer,
    Screen,
}

impl NodeType {
    pub const ALL_TYPES: [NodeType; 26] = [
        NodeType::All,
        NodeType::Root,
        NodeType::Global,
        NodeType::Set,
        NodeType::Shader,
        NodeType::Attributes,
        NodeType::Transform,
        NodeType::Instances,
        NodeType::Plane,
        NodeType::Mesh,
        NodeType::FaceSet,
        NodeType::Curves,
        NodeType::Particles,
        NodeType::VdbParticles,
        NodeType::Nurbs,
        NodeType::Procedural,
        NodeType::Volume,
        NodeType::Environment,
        NodeType::OrthographicCamera,
        NodeType::PerspectiveCamera,
        NodeType::FisheyeCamera,
        NodeType::CylindricalCamera,
        NodeType::SphericalCamera,
        NodeType::OutputDriver,
        NodeType::OutputLayer,
        NodeType::Screen,
    ];

    /// The name the API takes (a handle for `All`, `Root` and `Global`).
    pub const fn as_str(&self) -> &'static str {
        match self {
            NodeType::All => ALL,
            NodeType::Root => ROOT,
            NodeType::Global => GLOBAL,
            NodeType::Set => SET,
            NodeType::Shader => SHADER,
            NodeType::Attributes => ATTRIBUTES,
            NodeType::Transform => TRANSFORM,
            NodeType::Instances => INSTANCES,
            NodeType::Plane => PLANE,
            NodeType::Mesh => MESH,
            NodeType::FaceSet => FACE_SET,
            NodeType::Curves => CURVES,
            NodeType::Particles => PARTICLES,
            NodeType::VdbParticles => VDB_PARTICLES,
            NodeType::Nurbs => NURBS,
            NodeType::Procedural => PROCEDURAL,
            NodeType::Volume => VOLUME,
            NodeType::Environment => ENVIRONMENT,
            NodeType::OrthographicCamera => ORTHOGRAPHIC_CAMERA,
            NodeType::PerspectiveCamera => PERSPECTIVE_CAMERA,
            NodeType::FisheyeCamera => FISHEYE_CAMERA,
            NodeType::CylindricalCamera => CYLINDRICAL_CAMERA,
            NodeType::SphericalCamera => SPHERICAL_CAMERA,
            NodeType::OutputDriver => OUTPUT_DRIVER,
            NodeType::OutputLayer => OUTPUT_LAYER,
            NodeType::Screen => SCREEN,
        }
    }

    pub fn from_name(name: &str) -> Option<NodeType> {
        NodeType::ALL_TYPES.into_iter().find(|t| t.as_str() == name)
    }
}

impl fmt::Display for NodeType {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.as_str())
    }
}

/// What [`Context::render_control`](crate::Context::render_control) does.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Action {
    /// Start rendering; returns at once.
    Start,
    /// Block until the render is done.
    Wait,
    /// Apply the edits made since the last synchronization.
    Synchronize,
    /// Pause the render.
    Suspend,
    /// Continue a suspended render.
    Resume,
    /// End the render, keeping the scene.
    Stop,
}

impl Action {
    /// The `action` string of `NSIRenderControl`.
    pub const fn as_str(&self) -> &'static str {
        match self {
            Action::Start => "start",
            Action::Wait => "wait",
            Action::Synchronize => "synchronize",
            Action::Suspend => "suspend",
            Action::Resume => "resume",
            Action::Stop => "stop",
        }
    }

    pub fn from_name(name: &str) -> Option<Action> {
        Some(match name {
            "start" => Action::Start,
            "wait" => Action::Wait,
            "synchronize" => Action::Synchronize,
            "suspend" => Action::Suspend,
            "resume" => Action::Resume,
            "stop" => Action::Stop,
            _ => return None,
        })
    }
}

impl fmt::Display for Action {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.as_str())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_round_trip() {
        for t in NodeType::ALL_TYPES {
            assert_eq!(NodeType::from_name(t.as_str()), Some(t));
        }
        for a in [
            Action::Start,
            Action::Wait,
            Action::Synchronize,
            Action::Suspend,
            Action::Resume,
            Action::Stop,
        ] {
            assert_eq!(Action::from_name(a.as_str()), Some(a));
        }
        assert_eq!(NodeType::from_name("cubiccurves"), None);
    }
}
