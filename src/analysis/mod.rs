//! Analyses of closed loops (above `sim`): exact robustness intervals, Monte Carlo sweeps
//! of a [`crate::sim::model::Loop`], and tuning over exact stabilising sets.

pub mod basin;
pub mod robust;
pub mod sweep;
pub mod tune;
