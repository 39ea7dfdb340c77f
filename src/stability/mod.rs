//! Stability: the paper's closed-form conditions, exact stabilising gain sets (D-subdivision),
//! and rightmost characteristic roots (spectral discretisation + Newton).

pub mod chart;
pub mod gains;
pub mod locus;
pub mod paper;
pub mod region;
pub mod roots;
