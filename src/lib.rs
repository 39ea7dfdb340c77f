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
//! A control engineer has a reactor whose concentration measurement arrives 0.25 h late. The
//! paper's linear model of it is `0.0646/((s − 1.1772)(s² + 10.51 s + 29.26))·e^(−0.25s)`:
//! one unstable pole. Write it as on paper:
//!
//! ```
//! use delaystab::lti::parse_plant;
//! let plant = parse_plant("0.0646/((s-1.1772)*(s^2+10.51*s+29.26))*exp(-0.25*s)")?;
//! assert_eq!((plant.order(), plant.unstable_poles()?), (3, 1));
//! # Ok::<(), delaystab::Error>(())
//! ```
//!
//! **Can a static gain stabilise it, and which gains work?** The exact answer (D-subdivision,
//! confirmed by the spectral method) beside the paper's conditions (Lemma 2, Corollary 1):
//!
//! ```
//! # use delaystab::lti::parse_plant;
//! # let plant = parse_plant("0.0646/((s-1.1772)*(s^2+10.51*s+29.26))*exp(-0.25*s)")?;
//! use delaystab::stability::gains::analyze;
//! let a = analyze(&plant)?;
//! let k = a.stabilizing_gains[0];                     // 533.20 < k < 926.70
//! assert!((k.lo.unwrap() - 533.20).abs() < 0.01 && (k.hi.unwrap() - 926.70).abs() < 0.01);
//! assert_eq!(a.paper_condition.satisfied, Some(true)); // τ = 0.25 < τ* = 0.4903
//! let best = a.best_gain.unwrap();                     // fastest guaranteed decay
//! assert!(best.spectral_abscissa < -0.39);
//! # Ok::<(), delaystab::Error>(())
//! ```
//!
//! **What does the closed loop do?** Its rightmost characteristic roots, refined to machine
//! precision, and its margins:
//!
//! ```
//! # use delaystab::lti::parse_plant;
//! # let plant = parse_plant("0.0646/((s-1.1772)*(s^2+10.51*s+29.26))*exp(-0.25*s)")?;
//! use delaystab::stability::roots::{closed_loop_roots, RootsOptions};
//! let r = closed_loop_roots(&plant, 600.0, &RootsOptions::default())?;
//! assert!((r.spectral_abscissa + 0.342920).abs() < 1e-6 && r.roots[0].residual < 1e-12);
//! let m = delaystab::freq::margins::margins(&plant, 600.0)?;
//! assert!(m.delay_margin.unwrap().delay.unwrap() > 0.18);
//! # Ok::<(), delaystab::Error>(())
//! ```
//!
//! **How do I design something better?** The predictor–controller of the paper's Fig. 2, with
//! F placing {−1, −3, −5}, as a typed [`sim::model::Loop`] (here with the true delay 12 %
//! longer than the predictor's); stability is read from the exact spectrum of the loop that is
//! simulated:
//!
//! ```
//! # use delaystab::lti::parse_plant;
//! use delaystab::sim::model::{Input, Loop, Predictor, ReferenceGain, SimOptions};
//! let g = parse_plant("0.0646/((s-1.1772)*(s^2+10.51*s+29.26))*exp(-0.28*s)")?;
//! let predictor = Predictor::new(600.0, &[-1.0, -3.0, -5.0], 0.25) // k, poles of F, τ̂
//!     .with_reference_gain(ReferenceGain::UnityDc);
//! let mut lp = Loop::new(g, predictor)
//!     .with_input(Input::reference(0.0, 1.0))
//!     .with_options(SimOptions::until(20.0).with_output_step(0.1));
//! let run = lp.run()?;
//! assert!(run.stable() && (run.result.samples.last().unwrap().y - 1.0).abs() < 0.05);
//! // A perturbation is a change of a field: 40 % too long a delay is too much.
//! lp.set_delay(0.35)?;
//! assert!(lp.spectrum()?.spectral_abscissa > 0.0);
//! # Ok::<(), delaystab::Error>(())
//! ```
//!
//! The same loop as a scenario file (what `delaystab simulate` reads) resolves into the same
//! value:
//!
//! ```
//! use delaystab::sim::model::Loop;
//! let lp = Loop::from_toml_str(r#"
//! [plant]
//! transfer = "0.0646/((s-1.1772)*(s^2+10.51*s+29.26))"
//! delay = 0.28
//! [controller]
//! type = "predictor"
//! gain = 600.0
//! poles = [-1.0, -3.0, -5.0]
//! model_delay = 0.25
//! reference_gain = "unity-dc"
//! [[input]]
//! kind = "reference"
//! at = 0.0
//! value = 1.0
//! [simulation]
//! t_end = 20.0
//! output_step = 0.1
//! "#)?;
//! assert_eq!((lp.delay(), lp.model_delay()), (0.28, 0.25));
//! # Ok::<(), delaystab::Error>(())
//! ```
//!
//! **How robust is it?** [`analysis::robust`] gives the exact sets of true delays, pole and
//! gain mismatches the design tolerates, [`analysis::sweep`] a Monte Carlo over parameter
//! spreads, and [`stability::region`] the exact stabilisability region of the whole class:
//!
//! ```
//! # use delaystab::sim::model::Loop;
//! use delaystab::analysis::robust::{RobustOptions, delay_robustness};
//! let lp = Loop::from_toml_str(include_str!("../examples/fig6_nominal.toml"))?;
//! let d = delay_robustness(&lp, &RobustOptions { points: 101, ..Default::default() })?;
//! let iv = d.nominal_interval.unwrap();            // τ ∈ [0, 0.3284]: stable
//! assert!(iv.contains(0.28) && !iv.contains(0.34));
//! # Ok::<(), delaystab::Error>(())
//! ```
//!
//! The command line (`delaystab reproduce`) puts all of it, and every claim of the paper, in
//! one report.
//!
//! ## Layout
//! - [`num`]: numerical kernels (bracketed roots, LU, eigenvalues, Chebyshev nodes, clipping).
//! - [`poly`]: polynomials and quasi-polynomials.
//! - [`lti`]: plants, the expression parser, state-space realisations.
//! - [`freq`]: frequency response, margins.
//! - [`stability`]: the paper's conditions, exact stabilising gain sets, rightmost roots.
//! - [`design`]: pole placement, the predictor–controller, PID.
//! - [`models`]: plants with physics of their own (the CSTR).
//! - [`sim`]: the typed closed loop ([`sim::model::Loop`]), its compiled delay equation, the
//!   integrator, scenario files.
//! - [`analysis`]: analyses of closed loops (robustness intervals, Monte Carlo sweeps).
//! - [`plot`], [`report`]: figures, CSV, and the `reproduce` report.
//!
//! ## Limits
//! Inputs whose size or magnitude would take the computation out of double precision, or out
//! of bounded time and memory, are input errors ([`Error::InvalidParameter`], exit status 2 on
//! the command line) whose message names the limit:
//!
//! | limit | value | what it bounds |
//! |---|---|---|
//! | [`lti::MAX_COEFFICIENT`] | 1e100 | coefficients of the monic-normalised plant; 1/it bounds its gain from below |
//! | [`lti::MAX_LOOP_GAIN`] | 1e8 | the dimensionless static loop gain `\|k\|·\|c_m\|·ρ^(m−n)` |
//! | [`stability::gains::MAX_DELAY_SCALE`] | 1e6 | `τ·(1 + ρ)` of the exact gain-set analysis |
//! | [`stability::roots::MAX_ROOTS`] | 64 | certified rightmost roots per request |
//! | [`lti::parse::MAX_DEGREE`], [`lti::parse::MAX_DEPTH`] | 200, 64 | degree and nesting of a plant expression |
//! | [`num::grid::MAX_GRID_NODES`] | 10⁶ | nodes of one `LO:HI:N` grid or list |
//! | [`stability::region::MAX_REGION_POINTS`] | 250 000 | (ζ, ω_n/a) points of one region sweep |
//! | [`stability::locus::MAX_LOCUS_GAINS`] | 100 000 | gains of one root locus |
//! | [`freq::bode::MAX_BODE_POINTS`] | 10⁶ | frequencies of one Bode computation |
//! | [`stability::chart::MAX_RASTER_SIDE`] | 10 000 | cells per side of a stability chart |
//! | [`analysis::robust::MAX_ROBUST_POINTS`] | 100 000 | grid points per robustness parameter |
//! | [`analysis::sweep::MAX_SAMPLES`] | 10⁹ | samples of one sweep (statistics stream in bounded memory; shard beyond) |
//! | [`models::cstr::MAX_CSTR_FACTOR`], [`models::cstr::MAX_CSTR_TEMPERATURE`] | 1e6, 1e4 °F | CSTR parameters against Tables 1–2, temperatures |

pub mod analysis;
pub mod design;
pub mod error;
pub mod freq;
pub mod lti;
pub mod models;
pub mod num;
pub mod plot;
pub mod poly;
pub mod report;
pub mod sim;
pub mod stability;

pub use error::{DesignError, Error, Param, Result};
