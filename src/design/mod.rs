//! Controller design: pole placement, the predictor–controller of the paper's Fig. 2, PID.

pub mod feedback;
pub mod pid;
pub mod pid_region;
pub mod place;
pub mod predictor;
pub mod summary;
