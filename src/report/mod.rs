//! The `reproduce` report.

pub mod figures;
