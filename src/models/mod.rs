//! Plant models with physics of their own (above `lti`: they use `num`, `poly`, `lti` only).

pub mod cstr;
