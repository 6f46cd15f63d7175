//! nodal-engine
