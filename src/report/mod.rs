//! The `reproduce` report and the figure builders it uses.

pub mod figures;
pub mod region_figures;
pub mod reproduce;
