//! Numerical kernels, each implemented once and tested once against closed forms: bracketed
//! scalar roots, golden-section minimisation, the small dense complex LU, the small real
//! eigensolver, Chebyshev nodes, seeded random numbers, named tolerances, 2-D clipping,
//! parameter grids as written (`LO:HI:N`, lists), and the JSON shapes of complex numbers
//! (`{re, im}`) and intervals (`{lo, hi}`).
//!
//! This is the bottom layer: it imports nothing else from the crate but [`crate::error`].

pub mod cheb;
pub mod complex_json;
pub mod eig;
pub mod geom;
pub mod grid;
pub mod interval;
pub mod lu;
pub mod minimize;
pub mod rng;
pub mod root;
pub mod tol;

pub use complex_json::Complex64Json;
pub use geom::clip_segment;
pub use interval::IntervalJson;
pub use lu::ComplexLu;
pub use minimize::golden_section;
pub use root::bracketed_root;
