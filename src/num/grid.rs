//! Parameter grids and intervals as a user writes them: `LO:HI:N` (N evenly spaced nodes, both
//! ends included), one value `X`, or a comma list `X1,X2,…`; an interval as `LO:HI`. One parser
//! for every range flag of the command line and every front end, so that all
//! of them accept the same forms and refuse the same mistakes with the same words.

use crate::error::{Error, Result};

/// Most nodes one grid may have. A grid is materialised as a vector, so `N` beyond this is
/// refused before anything is allocated; callers whose cost grows with the product of several
/// grids cap that product themselves (e.g. [`crate::stability::region::MAX_REGION_POINTS`]).
pub const MAX_GRID_NODES: usize = 1_000_000;

/// The nodes of a one-parameter grid, increasing, finite and distinct.
///
/// # Example
/// ```
/// use delaystab::num::grid::Grid;
/// assert_eq!(Grid::parse("--zeta", "0:1:3").unwrap().nodes(), &[0.0, 0.5, 1.0]);
/// assert_eq!(Grid::parse("--zeta", "0.3:0.3:1").unwrap().nodes(), &[0.3]);
/// assert_eq!(Grid::parse("--zeta", "0.3,0.05,0.1").unwrap().nodes(), &[0.05, 0.1, 0.3]);
/// assert_eq!(Grid::parse("--zeta", "-1:1:3").unwrap().nodes(), &[-1.0, 0.0, 1.0]);
/// assert!(Grid::parse("--zeta", "1:0:5").is_err());
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct Grid {
    nodes: Vec<f64>,
}

/// Parses one finite number of a range or list, naming the flag and the piece.
fn number(name: &str, piece: &str, form: &str) -> Result<f64> {
    let t = piece.trim();
    let x: f64 = t.parse().map_err(|_| {
        Error::invalid_input(
            name,
            if t.is_empty() {
                format!("an empty number (expected {form})")
            } else {
                format!("`{t}` is not a number (expected {form})")
            },
        )
    })?;
    if x.is_finite() {
        Ok(x)
    } else {
        Err(Error::invalid_input(
            name,
            format!("`{t}` is not a finite number (expected {form})"),
        ))
    }
}

impl Grid {
    /// The forms accepted, for messages.
    pub const FORMS: &'static str = "LO:HI:N, one value, or a comma list X1,X2,…";

    /// Parses `LO:HI:N`, `X` or `X1,X2,…`.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] naming `name`: a piece that is not a finite number, N not an
    /// integer ≥ 1 or above [`MAX_GRID_NODES`], LO > HI, LO = HI with N > 1, LO < HI with
    /// N = 1, a list with a repeated value, or any other shape.
    pub fn parse(name: &str, text: &str) -> Result<Grid> {
        let text = text.trim();
        if text.contains(',') {
            if text.contains(':') {
                return Err(Error::invalid_input(
                    name,
                    format!(
                        "`{text}`: a list takes values, not ranges (expected {})",
                        Self::FORMS
                    ),
                ));
            }
            let values = text
                .split(',')
                .map(|p| number(name, p, Self::FORMS))
                .collect::<Result<Vec<f64>>>()?;
            return Grid::list(name, values);
        }
        let parts: Vec<&str> = text.split(':').collect();
        match parts.as_slice() {
            [x] => Ok(Grid {
                nodes: vec![number(name, x, Self::FORMS)?],
            }),
            [lo, hi, n] => {
                let lo = number(name, lo, "LO:HI:N")?;
                let hi = number(name, hi, "LO:HI:N")?;
                let n: usize = n.trim().parse().map_err(|_| {
                    Error::invalid_input(
                        name,
                        format!(
                            "N = `{}` must be an integer from 1 to {MAX_GRID_NODES}",
                            n.trim()
                        ),
                    )
                })?;
                Grid::range(name, lo, hi, n)
            }
            _ => Err(Error::invalid_input(
                name,
                format!("`{text}`: expected {}", Self::FORMS),
            )),
        }
    }

    /// `n` evenly spaced nodes from `lo` to `hi`, both included (`lo = hi` with `n = 1`).
    ///
    /// # Errors
    /// As [`Grid::parse`].
    pub fn range(name: &str, lo: f64, hi: f64, n: usize) -> Result<Grid> {
        if !(lo.is_finite() && hi.is_finite()) {
            return Err(Error::invalid_input(
                name,
                format!("range ends must be finite, got {lo}:{hi}"),
            ));
        }
        if n == 0 {
            return Err(Error::invalid_input(
                name,
                "N must be ≥ 1 (N = 0 gives no node)",
            ));
        }
        if n > MAX_GRID_NODES {
            return Err(Error::invalid_input(
                name,
                format!("N = {n} is above the limit {MAX_GRID_NODES}"),
            ));
        }
        if lo > hi {
            return Err(Error::invalid_input(
                name,
                format!("needs LO ≤ HI, got {lo}:{hi}:{n}"),
            ));
        }
        if n == 1 && lo != hi {
            return Err(Error::invalid_input(
                name,
                format!("N = 1 is one node: write {lo}:{lo}:1 or just {lo}, not {lo}:{hi}:1"),
            ));
        }
        if n > 1 && lo == hi {
            return Err(Error::invalid_input(
                name,
                format!("LO = HI = {lo} is one node: N must be 1, got {n}"),
            ));
        }
        let nodes = (0..n)
            .map(|i| {
                if i + 1 == n {
                    hi
                } else {
                    lo + (hi - lo) * i as f64 / (n - 1).max(1) as f64
                }
            })
            .collect::<Vec<f64>>();
        if nodes.windows(2).any(|w| w[1] <= w[0]) {
            return Err(Error::invalid_input(
                name,
                format!("{lo}:{hi}:{n}: the nodes are closer than double precision resolves"),
            ));
        }
        Ok(Grid { nodes })
    }

    /// A grid of the given values (sorted increasing).
    ///
    /// # Errors
    /// As [`Grid::parse`]: empty, non-finite, repeated, or more than [`MAX_GRID_NODES`] values.
    pub fn list(name: &str, mut values: Vec<f64>) -> Result<Grid> {
        if values.is_empty() {
            return Err(Error::invalid_input(name, "an empty list gives no node"));
        }
        if values.len() > MAX_GRID_NODES {
            return Err(Error::invalid_input(
                name,
                format!(
                    "{} values is above the limit {MAX_GRID_NODES}",
                    values.len()
                ),
            ));
        }
        if let Some(x) = values.iter().find(|x| !x.is_finite()) {
            return Err(Error::invalid_input(
                name,
                format!("{x} is not a finite number"),
            ));
        }
        values.sort_by(f64::total_cmp);
        if let Some(w) = values.windows(2).find(|w| w[0] == w[1]) {
            return Err(Error::invalid_input(
                name,
                format!("the value {} is listed twice", w[0]),
            ));
        }
        Ok(Grid { nodes: values })
    }

    /// The nodes, increasing.
    pub fn nodes(&self) -> &[f64] {
        &self.nodes
    }

    /// The smallest node.
    pub fn lo(&self) -> f64 {
        self.nodes[0]
    }

    /// The largest node.
    pub fn hi(&self) -> f64 {
        self.nodes[self.nodes.len() - 1]
    }

    /// Number of nodes (≥ 1).
    pub fn len(&self) -> usize {
        self.nodes.len()
    }

    /// Always false: a grid has at least one node.
    pub fn is_empty(&self) -> bool {
        false
    }
}

/// A closed interval `[lo, hi]` with `lo < hi`, both finite, written `LO:HI`.
///
/// # Example
/// ```
/// use delaystab::num::grid::Interval;
/// let i = Interval::parse("--factor-range", "-0.5:3").unwrap();
/// assert_eq!((i.lo, i.hi), (-0.5, 3.0));
/// assert!(Interval::parse("--factor-range", "3:3").is_err());
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Interval {
    /// Lower end.
    pub lo: f64,
    /// Upper end.
    pub hi: f64,
}

impl Interval {
    /// Parses `LO:HI`.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] naming `name` when it is not two finite numbers with LO < HI.
    pub fn parse(name: &str, text: &str) -> Result<Interval> {
        let text = text.trim();
        let (lo, hi) = text
            .split_once(':')
            .ok_or_else(|| Error::invalid_input(name, format!("`{text}`: expected LO:HI")))?;
        if hi.contains(':') {
            return Err(Error::invalid_input(
                name,
                format!("`{text}`: expected LO:HI"),
            ));
        }
        Interval::new(name, number(name, lo, "LO:HI")?, number(name, hi, "LO:HI")?)
    }

    /// The interval `[lo, hi]`.
    ///
    /// # Errors
    /// As [`Interval::parse`].
    pub fn new(name: &str, lo: f64, hi: f64) -> Result<Interval> {
        if !(lo.is_finite() && hi.is_finite()) {
            return Err(Error::invalid_input(
                name,
                format!("interval ends must be finite, got {lo}:{hi}"),
            ));
        }
        if lo >= hi {
            return Err(Error::invalid_input(
                name,
                format!("needs LO < HI, got {lo}:{hi}"),
            ));
        }
        Ok(Interval { lo, hi })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn forms_and_refusals() {
        // Closed form: k/(N − 1) spacing.
        let g = Grid::parse("z", "-1:1:5").unwrap();
        assert_eq!(g.nodes(), &[-1.0, -0.5, 0.0, 0.5, 1.0]);
        assert_eq!(Grid::parse("z", "2").unwrap().nodes(), &[2.0]);
        assert_eq!(Grid::parse("z", " 2:2:1 ").unwrap().nodes(), &[2.0]);
        for bad in [
            "1:0:5",
            "0:1:0",
            "0:1:x",
            "nan",
            "0:inf:3",
            "1:1:3",
            "0:1:1",
            "0:1",
            "1,1",
            "0:1:3,4",
            "",
            "1,,2",
            "0:1:2000000",
        ] {
            let e = Grid::parse("--zeta", bad).unwrap_err();
            assert!(e.to_string().contains("--zeta"), "{bad}: {e}");
        }
        assert!(Interval::parse("r", "1:0").is_err());
        assert!(Interval::parse("r", "0:1:2").is_err());
        assert!(Interval::parse("r", "0:nan").is_err());
    }
}
