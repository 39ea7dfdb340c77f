//! Simulation: the delay-equation integrator, scenarios, plant models (incl. the CSTR).

pub mod cstr;
pub mod dde;
pub mod scenario;
