//! `delaystab designer`: an interactive, exact designer for delayed loops in the browser.
//!
//! [`server::serve`] starts a loopback HTTP server with one embedded page (no network, works
//! offline). The page sends the design as JSON; [`engine`] validates it through the library,
//! computes every panel and returns JSON (docs/json.md); the page only draws.
//!
//! # Example
//! ```
//! use delaystab_designer::{engine, input::*};
//! let d = engine::design(&DesignInput {
//!     plant: PlantInput {
//!         form: PlantForm::Expression,
//!         text: "0.0646/((s-1.1772)*(s^2+10.51*s+29.26))*exp(-0.25*s)".into(),
//!     },
//!     controller: ControllerInput {
//!         kind: ControllerKind::Static,
//!         gain: 600.0,
//!         poles: vec![],
//!         model_delay: None,
//!         pid: None,
//!     },
//!     delay: None,
//!     horizon: None,
//!     disturbance: None,
//!     seq: Some(1),
//!     nyquist_key: None,
//!     grid_key: None,
//! })
//! .unwrap();
//! let e = engine::evaluate(&d, Some(1), &engine::Uncached).unwrap();
//! assert!(e.verdict.unwrap().stable); // 533.2 < 600 < 926.7 (README)
//! ```

mod build;
pub mod engine;
pub mod export;
pub mod input;
pub mod json;
pub mod pid;
pub mod server;
pub mod view;

pub use server::{ServeOptions, serve, spawn};
