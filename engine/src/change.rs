//! What one synchronize changed: tests and benchmarks assert on these.

use nodal_nsi::NsiStr;

#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct ChangeReport {
    /// Commands taken from the queue.
    pub commands_applied: usize,
    pub nodes_created: usize,
    pub nodes_deleted: usize,
    /// Nodes given a new handle (instance paths show it in the next snapshot).
    pub nodes_renamed: usize,
    pub connections_changed: usize,
    pub attributes_changed: usize,
    /// Path nodes created or removed (one per instance of a node).
    pub paths_added: usize,
    pub paths_removed: usize,
    /// Path nodes whose world matrix or resolved attributes were recomputed.
    pub paths_recomputed: usize,
    /// Render instances (geometry paths) added, removed, moved, re-attributed.
    pub instances_added: usize,
    pub instances_removed: usize,
    pub instances_moved: usize,
    pub instances_attributes_changed: usize,
    /// Geometries that need a new BLAS (new, or topology changed), sorted handles.
    pub blas_build: Vec<NsiStr>,
    /// Geometries whose points moved with the same topology: refit their BLAS.
    pub blas_refit: Vec<NsiStr>,
    /// Root shaders of the networks to recompile, sorted handles.
    pub shaders_recompile: Vec<NsiStr>,
    pub cameras_changed: bool,
    pub outputs_changed: bool,
    pub globals_changed: bool,
}

impl ChangeReport {
    /// True when the synchronize changed nothing (however many commands it applied).
    pub fn is_empty(&self) -> bool {
        ChangeReport {
            commands_applied: 0,
            ..self.clone()
        } == ChangeReport::default()
    }
}
