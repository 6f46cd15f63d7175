//! Nodal: a Nodal Scene Interface renderer.
pub use nodal_nsi as nsi;
pub mod cli;
