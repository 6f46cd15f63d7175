//! OSL printf/format: C printf semantics applied per component, as OSL does. (In progress.)
