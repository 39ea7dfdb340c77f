//! Simulation: the typed loop model, its compiled delay equation, the integrator, scenario
//! files.

pub mod closed_loop;
pub mod dde;
pub mod input_spec;
pub mod model;
pub mod run;
pub mod scenario;
pub mod stepinfo;
pub mod verdict;
pub mod waveform;
