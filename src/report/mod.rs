//! The `reproduce` report and the figure builders it uses.

pub mod basin;
pub mod cstr;
pub mod csv;
pub mod errata;
pub mod figures;
pub mod html;
pub mod pid_section;
pub mod region_figures;
pub mod reproduce;
