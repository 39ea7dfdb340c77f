//! # delaystab
//!
//! Analysis, stabilisation and simulation of unstable linear plants with time delay,
//! `G(s)·e^(−τs)`.
//!
//! The crate implements, and goes beyond, Márquez-Martínez et al., *Stabilization of
//! third-order systems with possible complex conjugate poles and time delay* (see
//! [`stability::paper`] for the paper's closed forms and [`crate::stability`] for the exact
//! answers that replace them).
//!
//! ## A first session
//!
//! ```
//! use delaystab::lti::parse_plant;
//! let plant = parse_plant("0.0646/((s-1.1772)*(s^2+10.51*s+29.26))*exp(-0.25*s)").unwrap();
//! assert_eq!(plant.order(), 3);
//! assert!((plant.delay() - 0.25).abs() < 1e-15);
//! ```
//!
//! ## Layout
//! - [`poly`]: polynomials and quasi-polynomials.
//! - [`lti`]: plants, the expression parser, state-space realisations.
//! - [`freq`]: frequency response, margins.
//! - [`stability`]: the paper's conditions, exact stabilising gain sets, rightmost roots.
//! - [`design`]: pole placement, the predictor–controller, PID.
//! - [`sim`]: the delay-equation integrator, scenarios, the CSTR model.
//! - [`plot`], [`report`]: figures and the `reproduce` report.

pub mod design;
pub mod error;
pub mod freq;
pub mod lti;
pub mod plot;
pub mod poly;
pub mod report;
pub mod sim;
pub mod stability;

pub use error::{Error, Result};
