//! Textures: EXR images as MIP pyramids behind a memory-bounded cache, filtered lookups. (In progress.)
