//! The `reproduce` report.
