//! Analyses of closed loops: tuning over exact stabilising sets.

pub mod tune;
