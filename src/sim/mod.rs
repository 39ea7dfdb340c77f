//! Simulation: the delay-equation integrator, scenarios, plant models (incl. the CSTR).

pub mod closed_loop;
pub mod cstr;
pub mod dde;
pub mod scenario;
pub mod sweep;
