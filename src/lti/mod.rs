//! Linear time-invariant models: plants with delay, the expression parser, state space, and
//! delay equations.

pub mod delay_equation;
pub mod forms;
pub mod parse;
pub mod phase;
pub mod plant;
pub mod ss;

pub use delay_equation::DelayEquation;
pub use parse::parse_plant;
pub use plant::{MAX_COEFFICIENT, MAX_LOOP_GAIN, MAX_ROOT_ERROR, PaperClass, Plant};
