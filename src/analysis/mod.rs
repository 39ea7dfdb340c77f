//! Analyses of closed loops (above `sim`): exact robustness intervals and Monte Carlo sweeps
//! of a [`crate::sim::model::Loop`].

pub mod basin;
pub mod robust;
pub mod sweep;
