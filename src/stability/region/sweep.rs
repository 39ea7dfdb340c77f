//! Sweeps of the stabilisability limit over a grid of the paper's class (see [`super`]).

use super::*;
use crate::num::grid::Grid;

/// Most (ζ, w) points one sweep (or one row shard, [`region_rows`]) may compute: each point is
/// one exact stabilisability limit, about 0.2 ms on one core (BENCHMARKS.md, ≈ 4 700
/// plants/s/core), so the limit is about half a minute on two cores and some 50 MB of points.
/// A larger grid is refused as an input error naming this limit (split it into row shards).
pub const MAX_REGION_POINTS: usize = 250_000;

/// The grid of an inclusive range (`n` nodes, ends included; one node `lo` for n = 1, the
/// library's long-standing reading of `lo..=hi` with one node).
fn range_grid(name: &str, r: &std::ops::RangeInclusive<f64>, n: usize) -> Result<Grid> {
    let (lo, hi) = (*r.start(), *r.end());
    if n == 1 && lo.is_finite() && lo <= hi {
        return Grid::range(name, lo, lo, 1);
    }
    Grid::range(name, lo, hi, n)
}

/// The most optimistic or conservative point of a sweep.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Extreme {
    /// `θ_paper − θ_exact` there.
    pub difference: f64,
    /// ζ.
    pub zeta: f64,
    /// `ω_n/a`.
    pub w: f64,
}

/// Where and by how much Lemma 2 differs from the exact region over a sweep.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct RegionSummary {
    /// Number of points.
    pub points: usize,
    /// Points where the sup agrees with `max(1 − 2ζ/w, 0)` to 1e-12.
    pub sup_agrees: usize,
    /// Points where the paper's sup is larger (it claims delays no gain stabilises).
    pub optimistic: usize,
    /// Points where the exact sup is larger.
    pub conservative: usize,
    /// Points where the paper claims some θ but none is stabilisable.
    pub paper_claims_but_never: usize,
    /// Points whose exact set is not one interval `[0, θ*)`.
    pub not_interval_from_zero: usize,
    /// Points whose θ sets disagree somewhere (symmetric difference > 1e-12).
    pub any_disagreement: usize,
    /// Largest `θ_paper − θ_exact`.
    pub max_optimistic: Option<Extreme>,
    /// Most negative `θ_paper − θ_exact`.
    pub max_conservative: Option<Extreme>,
    /// Largest length of the θ set where they disagree.
    pub max_disagreement: Option<Extreme>,
    /// Points by mechanism at the limit, in [`LimitMechanism`] order (JSON: an object
    /// `{mechanism: count}`).
    #[serde(serialize_with = "ser_by_mechanism")]
    pub by_mechanism: Vec<(LimitMechanism, usize)>,
}

fn ser_by_mechanism<S: serde::Serializer>(
    v: &[(LimitMechanism, usize)],
    s: S,
) -> std::result::Result<S::Ok, S::Error> {
    s.collect_map(v.iter().map(|(m, n)| (m.name(), n)))
}

/// A (ζ, w) grid of [`RegionPoint`]s, `points[iw * zeta.len() + iz]`.
///
/// JSON (`region --json`): `{"zeta", "w", "points", "summary", "seconds", "threads"}` with
/// the [`RegionSummary`] of the grid; it deserialises from the same object (`summary` is
/// recomputed), so row shards travel as JSON.
#[derive(Debug, Clone, PartialEq, serde::Deserialize)]
pub struct RegionGrid {
    /// ζ nodes.
    pub zeta: Vec<f64>,
    /// `ω_n/a` nodes.
    pub w: Vec<f64>,
    /// The points, w-major.
    pub points: Vec<RegionPoint>,
    /// Wall-clock time of the sweep in seconds.
    pub seconds: f64,
    /// Worker threads used.
    pub threads: usize,
}

impl serde::Serialize for RegionGrid {
    fn serialize<S: serde::Serializer>(&self, s: S) -> std::result::Result<S::Ok, S::Error> {
        use serde::ser::SerializeStruct;
        let mut st = s.serialize_struct("RegionGrid", 6)?;
        st.serialize_field("zeta", &self.zeta)?;
        st.serialize_field("w", &self.w)?;
        st.serialize_field("points", &self.points)?;
        st.serialize_field("summary", &self.summary())?;
        st.serialize_field("seconds", &self.seconds)?;
        st.serialize_field("threads", &self.threads)?;
        st.end()
    }
}

impl RegionGrid {
    /// The point at `(iz, iw)`.
    pub fn point(&self, iz: usize, iw: usize) -> Option<&RegionPoint> {
        if iz < self.zeta.len() {
            self.points.get(iw * self.zeta.len() + iz)
        } else {
            None
        }
    }

    /// Where and by how much Lemma 2 differs.
    pub fn summary(&self) -> RegionSummary {
        let tol = 1e-12;
        let mut s = RegionSummary {
            points: self.points.len(),
            sup_agrees: 0,
            optimistic: 0,
            conservative: 0,
            paper_claims_but_never: 0,
            not_interval_from_zero: 0,
            any_disagreement: 0,
            max_optimistic: None,
            max_conservative: None,
            max_disagreement: None,
            by_mechanism: Vec::new(),
        };
        let all = [
            LimitMechanism::InterlacingAtZero,
            LimitMechanism::FiniteFrequency,
            LimitMechanism::GainCoincidence,
            LimitMechanism::Tangency,
            LimitMechanism::NeverStabilizable,
        ];
        let mut counts = [0usize; 5];
        for p in &self.points {
            let e = Extreme {
                difference: p.difference,
                zeta: p.zeta,
                w: p.w,
            };
            if p.difference > tol {
                s.optimistic += 1;
                if s.max_optimistic.is_none_or(|m| p.difference > m.difference) {
                    s.max_optimistic = Some(e);
                }
            } else if p.difference < -tol {
                s.conservative += 1;
                if s.max_conservative
                    .is_none_or(|m| p.difference < m.difference)
                {
                    s.max_conservative = Some(e);
                }
            } else {
                s.sup_agrees += 1;
            }
            if p.theta_exact.is_none() && p.theta_paper > 0.0 {
                s.paper_claims_but_never += 1;
            }
            if !p.is_interval_from_zero && p.theta_exact.is_some() {
                s.not_interval_from_zero += 1;
            }
            if p.disagreement > tol {
                s.any_disagreement += 1;
                if s.max_disagreement
                    .is_none_or(|m| p.disagreement > m.difference)
                {
                    s.max_disagreement = Some(Extreme {
                        difference: p.disagreement,
                        ..e
                    });
                }
            }
            if let Some(i) = all.iter().position(|m| *m == p.mechanism) {
                counts[i] += 1;
            }
        }
        s.by_mechanism = all.into_iter().zip(counts).collect();
        s
    }
}

/// Exact limits over a (ζ, w) grid (inclusive ranges, `nz × nw` nodes), in parallel (rayon):
/// [`region_rows`] over every row. `progress(done, total)` is called as points finish (from
/// worker threads); pass `&|_, _| {}` for none. Deterministic: each point is computed
/// independently of the scheduling. [`region_sweep_grid`] takes any node lists.
///
/// # Errors
/// [`Error::InvalidParameter`] for an empty or non-finite range (LO < HI unless N = 1),
/// N = 0, ζ < 0, w ≤ 0 or more than [`MAX_REGION_POINTS`] points; [`Error::NoConvergence`]
/// from a point.
///
/// # Example
/// ```
/// use delaystab::stability::region::region_sweep;
/// let g = region_sweep(0.5..=1.5, 3.0..=6.0, 3, 2, &|_, _| {}).unwrap();
/// assert_eq!(g.points.len(), 6);
/// assert!(g.summary().points == 6);
/// ```
pub fn region_sweep(
    zeta: std::ops::RangeInclusive<f64>,
    w: std::ops::RangeInclusive<f64>,
    nz: usize,
    nw: usize,
    progress: &(dyn Fn(usize, usize) + Sync),
) -> Result<RegionGrid> {
    region_rows(zeta, w, nz, nw, 0..nw, progress)
}

/// Rows `rows` (w nodes `rows.start..rows.end` of the `nw`) of the grid of [`region_sweep`]:
/// the same nodes and points as those rows of the whole grid, so row shards computed anywhere
/// and joined in row order by [`RegionGrid::concat`] equal the whole grid (apart from
/// `seconds` and `threads`).
///
/// # Errors
/// As [`region_sweep`], and [`Error::InvalidParameter`] (`rows`) for rows outside `0..nw`.
///
/// # Example
/// ```
/// use delaystab::stability::region::{region_rows, region_sweep, RegionGrid};
/// let a = region_rows(0.5..=1.5, 3.0..=6.0, 3, 3, 0..1, &|_, _| {})?;
/// let b = region_rows(0.5..=1.5, 3.0..=6.0, 3, 3, 1..3, &|_, _| {})?;
/// let whole = region_sweep(0.5..=1.5, 3.0..=6.0, 3, 3, &|_, _| {})?;
/// assert_eq!(RegionGrid::concat(vec![a, b])?.points, whole.points);
/// # Ok::<(), delaystab::Error>(())
/// ```
pub fn region_rows(
    zeta: std::ops::RangeInclusive<f64>,
    w: std::ops::RangeInclusive<f64>,
    nz: usize,
    nw: usize,
    rows: std::ops::Range<usize>,
    progress: &(dyn Fn(usize, usize) + Sync),
) -> Result<RegionGrid> {
    let zs = range_grid("zeta", &zeta, nz)?;
    let ws = range_grid("wn_over_a", &w, nw)?;
    region_grid_rows(&zs, &ws, rows, progress)
}

/// [`region_sweep`] over any grids of ζ and `w = ω_n/a` ([`Grid`]: ranges or lists).
///
/// # Errors
/// [`Error::InvalidParameter`] for ζ < 0, w ≤ 0 or more than [`MAX_REGION_POINTS`] points
/// (named in the message); [`Error::NoConvergence`] from a point.
///
/// # Example
/// ```
/// use delaystab::num::grid::Grid;
/// use delaystab::stability::region::region_sweep_grid;
/// let z = Grid::parse("zeta", "0.05,0.1,0.3").unwrap();
/// let w = Grid::parse("wn_over_a", "4").unwrap();
/// let g = region_sweep_grid(&z, &w, &|_, _| {}).unwrap();
/// assert_eq!(g.zeta, vec![0.05, 0.1, 0.3]);
/// ```
pub fn region_sweep_grid(
    zeta: &Grid,
    w: &Grid,
    progress: &(dyn Fn(usize, usize) + Sync),
) -> Result<RegionGrid> {
    region_grid_rows(zeta, w, 0..w.len(), progress)
}

/// Rows `rows` of the grid `zeta × w` ([`region_rows`] for any [`Grid`]s).
///
/// # Errors
/// As [`region_sweep_grid`], and [`Error::InvalidParameter`] (`rows`) for rows outside the
/// w grid; the [`MAX_REGION_POINTS`] limit applies to the points computed (`nz × rows`).
pub fn region_grid_rows(
    zeta: &Grid,
    w: &Grid,
    rows: std::ops::Range<usize>,
    progress: &(dyn Fn(usize, usize) + Sync),
) -> Result<RegionGrid> {
    if zeta.lo() < 0.0 {
        return Err(Error::invalid(
            "zeta",
            format!("damping must be ≥ 0, got ζ = {}", zeta.lo()),
        ));
    }
    if w.lo() <= 0.0 {
        return Err(Error::invalid(
            "wn_over_a",
            format!("ω_n/a must be > 0, got {}", w.lo()),
        ));
    }
    let nw = w.len();
    if rows.start > rows.end || rows.end > nw {
        return Err(Error::invalid(
            "rows",
            format!("rows {}..{} are not inside 0..{nw}", rows.start, rows.end),
        ));
    }
    let nz = zeta.len();
    let total = nz.saturating_mul(rows.len());
    if total > MAX_REGION_POINTS {
        return Err(Error::invalid(
            "zeta × wn_over_a",
            format!(
                "{nz} × {} = {total} points is above the limit \
                 MAX_REGION_POINTS = {MAX_REGION_POINTS}",
                rows.len()
            ),
        ));
    }
    let zs = zeta.nodes().to_vec();
    let ws = w.nodes()[rows].to_vec();
    let done = AtomicUsize::new(0);
    let t0 = Instant::now();
    let points: Result<Vec<RegionPoint>> = (0..total)
        .into_par_iter()
        .map(|i| {
            let p = stabilizability_limit(zs[i % nz], ws[i / nz]);
            let d = done.fetch_add(1, Ordering::Relaxed) + 1;
            progress(d, total);
            p
        })
        .collect();
    Ok(RegionGrid {
        zeta: zs,
        w: ws,
        points: points?,
        seconds: t0.elapsed().as_secs_f64(),
        threads: rayon::current_num_threads(),
    })
}

impl RegionGrid {
    /// Row shards joined in row order (the w nodes and points concatenated; `seconds` summed,
    /// `threads` the largest).
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] (`rows`) for no part, or parts with different ζ nodes.
    ///
    /// # Example
    /// See [`region_rows`].
    pub fn concat(parts: Vec<RegionGrid>) -> Result<RegionGrid> {
        let mut it = parts.into_iter();
        let mut g = it
            .next()
            .ok_or_else(|| Error::invalid("rows", "no row shard to join"))?;
        for p in it {
            if p.zeta != g.zeta {
                return Err(Error::invalid(
                    "rows",
                    "row shards of different ζ grids cannot be joined",
                ));
            }
            g.w.extend(p.w);
            g.points.extend(p.points);
            g.seconds += p.seconds;
            g.threads = g.threads.max(p.threads);
        }
        Ok(g)
    }
}
