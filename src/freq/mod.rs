//! Frequency response: Bode and Nyquist data, stability margins, sensitivity peaks and disk
//! margins.

pub mod bode;
pub mod margins;
pub mod nyquist;
pub mod sensitivity;
