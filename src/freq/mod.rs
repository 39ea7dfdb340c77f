//! Frequency response: Nyquist data and stability margins.

pub mod margins;
pub mod nyquist;
