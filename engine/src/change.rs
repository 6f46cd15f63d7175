//! What one synchronize changed: tests and benchmarks assert on these counts.

#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct ChangeReport {
    /// Commands taken from the queue.
    pub commands_applied: usize,
}
