//! Closures: the registry of known closures, the per-shade arena that holds the weighted closure tree, and its flattening into lobes. (In progress.)
