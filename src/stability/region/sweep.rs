//! Sweeps of the stabilisability limit over a grid of the paper's class (see [`super`]).

use super::*;
use crate::error::Param;
use crate::num::grid::Grid;

/// Most (ζ, w) points one sweep (or one row shard, [`region_rows`]) may compute: each point is
/// one exact stabilisability limit, about 0.2 ms on one core (BENCHMARKS.md, ≈ 4 700
/// plants/s/core), so the limit is about half a minute on two cores and some 50 MB of points.
/// A larger grid is refused as an input error naming this limit (split it into row shards).
pub const MAX_REGION_POINTS: usize = 250_000;

/// The grid of an inclusive range (`n` nodes, ends included; one node `lo` for n = 1, the
/// library's long-standing reading of `lo..=hi` with one node).
fn range_grid(param: Param, r: &std::ops::RangeInclusive<f64>, n: usize) -> Result<Grid> {
    let (lo, hi) = (*r.start(), *r.end());
    let hi = if n == 1 && lo.is_finite() && lo <= hi {
        lo
    } else {
        hi
    };
    Grid::range(param.name(), lo, hi, n).map_err(|e| match e {
        Error::InvalidInput { reason, .. } => Error::invalid(param, reason),
        e => e,
    })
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

/// A grid point whose limit could not be computed: reported and counted, never dropped.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct UndecidedRegionPoint {
    /// Damping ratio ζ.
    pub zeta: f64,
    /// `w = ω_n/a`.
    pub w: f64,
    /// Its place in the grid, w-major (`iw·nz + iz`).
    pub index: usize,
    /// The kind of failure (the error without its detail).
    pub reason: String,
    /// The full message.
    pub error: String,
}

/// Where and by how much Lemma 2 differs from the exact region over a sweep.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct RegionSummary {
    /// Number of grid points, decided or not (the counts below are over the decided ones).
    pub points: usize,
    /// Points whose limit could not be computed (listed in [`RegionGrid::undecided`]).
    pub undecided: usize,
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
/// JSON (`region --json`): `{"zeta", "w", "points", "undecided", "summary", "seconds",
/// "threads"}` with the [`RegionSummary`] of the grid; it deserialises from the same object
/// (`summary` is recomputed; `undecided` may be absent), so row shards travel as JSON.
#[derive(Debug, Clone, PartialEq, serde::Deserialize)]
pub struct RegionGrid {
    /// ζ nodes.
    pub zeta: Vec<f64>,
    /// `ω_n/a` nodes.
    pub w: Vec<f64>,
    /// The decided points, w-major; an undecided one is in `undecided` instead (find a
    /// point by its place with [`RegionGrid::point`]).
    pub points: Vec<RegionPoint>,
    /// The points whose limit could not be computed, ascending in place.
    #[serde(default)]
    pub undecided: Vec<UndecidedRegionPoint>,
    /// Wall-clock time of the sweep in seconds.
    pub seconds: f64,
    /// Worker threads used.
    pub threads: usize,
}

impl serde::Serialize for RegionGrid {
    fn serialize<S: serde::Serializer>(&self, s: S) -> std::result::Result<S::Ok, S::Error> {
        use serde::ser::SerializeStruct;
        let mut st = s.serialize_struct("RegionGrid", 7)?;
        st.serialize_field("zeta", &self.zeta)?;
        st.serialize_field("w", &self.w)?;
        st.serialize_field("points", &self.points)?;
        st.serialize_field("undecided", &self.undecided)?;
        st.serialize_field("summary", &self.summary())?;
        st.serialize_field("seconds", &self.seconds)?;
        st.serialize_field("threads", &self.threads)?;
        st.end()
    }
}

impl RegionGrid {
    /// The point at `(iz, iw)` (`None` outside the grid or where undecided).
    pub fn point(&self, iz: usize, iw: usize) -> Option<&RegionPoint> {
        if iz >= self.zeta.len() || iw >= self.w.len() {
            return None;
        }
        let at = iw * self.zeta.len() + iz;
        let before = self.undecided.partition_point(|u| u.index < at);
        if self.undecided.get(before).is_some_and(|u| u.index == at) {
            return None;
        }
        self.points.get(at - before)
    }

    /// Where and by how much Lemma 2 differs.
    pub fn summary(&self) -> RegionSummary {
        let tol = 1e-12;
        let mut s = RegionSummary {
            points: self.points.len() + self.undecided.len(),
            undecided: self.undecided.len(),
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
/// N = 0, ζ < 0, w ≤ 0, more than [`MAX_REGION_POINTS`] points or a point beyond
/// [`MAX_THETA_BOUNDARIES`]. A point whose limit fails otherwise is not an error of the sweep:
/// it is listed in [`RegionGrid::undecided`] and counted in the summary.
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
    let zs = range_grid(Param::Zeta, &zeta, nz)?;
    let ws = range_grid(Param::RegionWnOverA, &w, nw)?;
    region_grid_rows(&zs, &ws, rows, progress)
}

/// [`region_sweep`] over any grids of ζ and `w = ω_n/a` ([`Grid`]: ranges or lists).
///
/// # Errors
/// [`Error::InvalidParameter`] for ζ < 0, w ≤ 0, more than [`MAX_REGION_POINTS`] points
/// (named in the message) or a point beyond [`MAX_THETA_BOUNDARIES`]; a point that fails
/// otherwise is undecided, as in [`region_sweep`].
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
            Param::Zeta,
            format!("damping must be ≥ 0, got ζ = {}", zeta.lo()),
        ));
    }
    if w.lo() <= 0.0 {
        return Err(Error::invalid(
            Param::RegionWnOverA,
            format!("ω_n/a must be > 0, got {}", w.lo()),
        ));
    }
    let nw = w.len();
    if rows.start > rows.end || rows.end > nw {
        return Err(Error::invalid(
            Param::RegionRows,
            format!("rows {}..{} are not inside 0..{nw}", rows.start, rows.end),
        ));
    }
    let nz = zeta.len();
    let total = nz.saturating_mul(rows.len());
    if total > MAX_REGION_POINTS {
        return Err(Error::invalid(
            Param::RegionGrid,
            format!(
                "{nz} × {} = {total} points is above the limit \
                 {MAX_REGION_POINTS}",
                rows.len()
            ),
        ));
    }
    let zs = zeta.nodes().to_vec();
    let ws = w.nodes()[rows].to_vec();
    // The documented size limit of one point is an input error of the whole grid.
    for &wv in &ws {
        if wv / PI + 8.0 > MAX_THETA_BOUNDARIES as f64 {
            for &z in &zs {
                let n = UnstableClass::new(&[StableFactor::Pair { zeta: z, w: wv }])?
                    .finite_frequency_count();
                if n > MAX_THETA_BOUNDARIES {
                    return Err(Error::invalid(
                        Param::RegionWnOverA,
                        format!("at ζ = {z}, ω_n/a = {wv}: {}", too_many_boundaries_text(n)),
                    ));
                }
            }
        }
    }
    let t0 = Instant::now();
    let (points, undecided) = collect_points(&zs, &ws, stabilizability_limit, progress);
    Ok(RegionGrid {
        zeta: zs,
        w: ws,
        points,
        undecided,
        seconds: t0.elapsed().as_secs_f64(),
        threads: rayon::current_num_threads(),
    })
}

/// `limit` at every point of `zs × ws` (w-major), in parallel: the decided points in order,
/// and each failing one as an [`UndecidedRegionPoint`] with its place and reason.
pub(super) fn collect_points(
    zs: &[f64],
    ws: &[f64],
    limit: impl Fn(f64, f64) -> Result<RegionPoint> + Sync,
    progress: &(dyn Fn(usize, usize) + Sync),
) -> (Vec<RegionPoint>, Vec<UndecidedRegionPoint>) {
    let nz = zs.len();
    let total = nz * ws.len();
    let done = AtomicUsize::new(0);
    let all: Vec<Result<RegionPoint>> = (0..total)
        .into_par_iter()
        .map(|i| {
            let p = limit(zs[i % nz], ws[i / nz]);
            let d = done.fetch_add(1, Ordering::Relaxed) + 1;
            progress(d, total);
            p
        })
        .collect();
    let mut points = Vec::with_capacity(total);
    let mut undecided = Vec::new();
    for (i, p) in all.into_iter().enumerate() {
        match p {
            Ok(p) => points.push(p),
            Err(e) => undecided.push(UndecidedRegionPoint {
                zeta: zs[i % nz],
                w: ws[i / nz],
                index: i,
                reason: e.kind(),
                error: e.to_string(),
            }),
        }
    }
    (points, undecided)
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
            .ok_or_else(|| Error::invalid(Param::RegionRows, "no row shard to join"))?;
        for p in it {
            if p.zeta != g.zeta {
                return Err(Error::invalid(
                    Param::RegionRows,
                    "row shards of different ζ grids cannot be joined",
                ));
            }
            let offset = g.zeta.len() * g.w.len();
            g.w.extend(p.w);
            g.points.extend(p.points);
            g.undecided
                .extend(p.undecided.into_iter().map(|u| UndecidedRegionPoint {
                    index: u.index + offset,
                    ..u
                }));
            g.seconds += p.seconds;
            g.threads = g.threads.max(p.threads);
        }
        Ok(g)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A point that fails is undecided: listed with its place and reason, counted, skipped by
    /// `point`, and the other points are those of the real limit. Source: the injected
    /// failure (no valid input of eq. 9 is known to fail; the closure stands in for one) and
    /// `stabilizability_limit` itself for the decided points.
    #[test]
    fn a_failing_point_is_undecided_not_an_error_of_the_grid() {
        let (zs, ws) = (vec![0.1, 0.5, 1.0], vec![2.0, 4.0]);
        let limit = |z: f64, w: f64| {
            if z == 0.5 && w == 4.0 {
                Err(Error::NoConvergence {
                    method: "region crossing search",
                    detail: "injected".into(),
                })
            } else {
                stabilizability_limit(z, w)
            }
        };
        let (points, undecided) = collect_points(&zs, &ws, limit, &|_, _| {});
        assert_eq!(points.len(), 5);
        assert_eq!(undecided.len(), 1);
        let u = &undecided[0];
        assert_eq!((u.zeta, u.w, u.index), (0.5, 4.0, 4));
        assert!(u.error.contains("injected") && !u.reason.contains("injected"));
        let g = RegionGrid {
            zeta: zs.clone(),
            w: ws.clone(),
            points,
            undecided,
            seconds: 0.0,
            threads: 1,
        };
        for (iw, &w) in ws.iter().enumerate() {
            for (iz, &z) in zs.iter().enumerate() {
                match g.point(iz, iw) {
                    Some(p) => assert_eq!(p, &stabilizability_limit(z, w).unwrap()),
                    None => assert_eq!((iz, iw), (1, 1)),
                }
            }
        }
        let s = g.summary();
        assert_eq!((s.points, s.undecided), (6, 1));
        assert_eq!(s.sup_agrees + s.optimistic + s.conservative, 5);
        assert_eq!(s.by_mechanism.iter().map(|m| m.1).sum::<usize>(), 5);
        // Row shards keep the place of an undecided point in the joined grid.
        let row = |r: usize| RegionGrid {
            zeta: zs.clone(),
            w: vec![ws[r]],
            points: (0..3).filter_map(|iz| g.point(iz, r).cloned()).collect(),
            undecided: g
                .undecided
                .iter()
                .filter(|u| u.index / 3 == r)
                .map(|u| UndecidedRegionPoint {
                    index: u.index % 3,
                    ..u.clone()
                })
                .collect(),
            seconds: 0.0,
            threads: 1,
        };
        let joined = RegionGrid::concat(vec![row(0), row(1)]).unwrap();
        assert_eq!(joined.undecided, g.undecided);
        assert_eq!(joined.points, g.points);
        // JSON keeps them (and an older JSON without the field still reads).
        let v = serde_json::to_value(&g).unwrap();
        assert_eq!(v["undecided"][0]["index"], 4);
        assert_eq!(v["summary"]["undecided"], 1);
        let mut old = v.clone();
        old.as_object_mut().unwrap().remove("undecided");
        let back: RegionGrid = serde_json::from_value(old).unwrap();
        assert!(back.undecided.is_empty());
    }
}
