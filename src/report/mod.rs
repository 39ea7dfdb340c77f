//! The `reproduce` report and the figure builders it uses.

pub mod figures;
pub mod pid_section;
pub mod region_figures;
pub mod reproduce;
