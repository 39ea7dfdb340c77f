//! Linear time-invariant models: plants with delay, the expression parser, state space.

pub mod forms;
pub mod parse;
pub mod plant;
pub mod ss;

pub use parse::parse_plant;
pub use plant::{PaperClass, Plant};
