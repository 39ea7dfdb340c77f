//! The mergeable statistics of a shard of a sweep ([`SweepPartial`]).

use super::*;
use crate::error::Param;
use serde::{Deserialize, Serialize};

/// Number of worst samples kept (largest σ).
pub const WORST_KEPT: usize = 10;

/// Sample indices kept per undecided reason (the lowest ones).
pub const UNDECIDED_EXAMPLES: usize = 5;

/// One reason samples could not be decided, with how many and the lowest indices.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct UndecidedReason {
    /// The kind of failure (the error without its sample-specific detail).
    pub reason: String,
    /// Samples undecided for this reason.
    pub count: u64,
    /// The lowest [`UNDECIDED_EXAMPLES`] of their indices, ascending.
    pub indices: Vec<u64>,
    /// The full message of the lowest of them.
    pub example: String,
}

/// Adds one undecided sample to the reasons (kept sorted by reason: a canonical form).
fn tally(reasons: &mut Vec<UndecidedReason>, r: UndecidedReason) {
    match reasons.binary_search_by(|x| x.reason.cmp(&r.reason)) {
        Ok(k) => {
            let x = &mut reasons[k];
            x.count += r.count;
            if r.indices.first() < x.indices.first() {
                x.example = r.example;
            }
            x.indices.extend(r.indices);
            x.indices.sort_unstable();
            x.indices.dedup();
            x.indices.truncate(UNDECIDED_EXAMPLES);
        }
        Err(k) => reasons.insert(k, r),
    }
}

/// A kept worst sample.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
struct Worst {
    index: u64,
    values: Vec<f64>,
    spectral_abscissa: f64,
}

/// The statistics of a set of samples of one sweep, in memory independent of their number:
/// counts, the exact sum, extremes and a quantile sketch ([`QuantileSketch`]) of σ and of the
/// settling time, the [`WORST_KEPT`] samples with the largest σ, and the sample ranges covered.
/// [`SweepPartial::merge`] is associative and commutative and its result depends only on the
/// set of samples, so shards merged in any order give bit for bit the same
/// [`SweepPartial::finish`]. Serialisable (JSON) so a remote worker can return it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SweepPartial {
    /// Samples of the whole sweep (`SweepOptions::samples`).
    pub samples: u64,
    /// The spread.
    pub spread: f64,
    /// The seed.
    pub seed: u64,
    /// Whether stable samples are simulated.
    pub simulate: bool,
    /// The uncertain parameters.
    pub parameters: Vec<SweepParameter>,
    /// σ of the nominal loop.
    pub nominal_spectral_abscissa: f64,
    /// Disjoint half-open index ranges `[lo, hi)` computed, ascending.
    covered: Vec<[u64; 2]>,
    stable: u64,
    unstable: u64,
    undecided: u64,
    unsettled: u64,
    sigma: QuantileSketch,
    settling: QuantileSketch,
    worst: Vec<Worst>,
    /// Why samples were undecided, sorted by reason.
    reasons: Vec<UndecidedReason>,
}

/// Worst first: larger σ, then lower index.
fn worse(a: &Worst, b: &Worst) -> std::cmp::Ordering {
    b.spectral_abscissa
        .total_cmp(&a.spectral_abscissa)
        .then(a.index.cmp(&b.index))
}

fn mismatch(what: &str) -> Error {
    Error::invalid(
        Param::Partial,
        format!("cannot merge shards of different sweeps ({what} differ)"),
    )
}

impl SweepPartial {
    pub(super) fn empty(
        opts: &SweepOptions,
        parameters: Vec<SweepParameter>,
        nominal_spectral_abscissa: f64,
    ) -> Self {
        SweepPartial {
            samples: opts.samples as u64,
            spread: opts.spread,
            seed: opts.seed,
            simulate: opts.simulate,
            parameters,
            nominal_spectral_abscissa,
            covered: Vec::new(),
            stable: 0,
            unstable: 0,
            undecided: 0,
            unsettled: 0,
            sigma: QuantileSketch::default(),
            settling: QuantileSketch::default(),
            worst: Vec::new(),
            reasons: Vec::new(),
        }
    }

    /// Adds one sample (in constant time and memory, apart from the sketch's bins).
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] (`partial`) if its index is already covered.
    pub(super) fn push(&mut self, s: SweepSample) -> Result<()> {
        let i = s.index;
        match self.covered.last_mut() {
            Some(last) if last[1] == i => last[1] = i + 1,
            Some(last) if last[1] > i => {
                let pos = self.covered.partition_point(|r| r[1] <= i);
                if self.covered.get(pos).is_some_and(|r| r[0] <= i) {
                    return Err(Error::invalid(
                        Param::Partial,
                        format!("sample {i} is already in the shard"),
                    ));
                }
                self.covered.insert(pos, [i, i + 1]);
                self.coalesce();
            }
            _ => self.covered.push([i, i + 1]),
        }
        match s.error {
            Some(e) => {
                self.undecided += 1;
                tally(
                    &mut self.reasons,
                    UndecidedReason {
                        reason: s.reason.unwrap_or_else(|| e.clone()),
                        count: 1,
                        indices: vec![i],
                        example: e,
                    },
                );
            }
            None => {
                self.sigma.add(s.spectral_abscissa);
                if !s.stable {
                    self.unstable += 1;
                }
                if s.stable {
                    self.stable += 1;
                    match s.settling_time {
                        Some(t) => self.settling.add(t),
                        None if self.simulate => self.unsettled += 1,
                        None => {}
                    }
                }
                let w = Worst {
                    index: i,
                    values: s.values,
                    spectral_abscissa: s.spectral_abscissa,
                };
                let pos = self
                    .worst
                    .partition_point(|x| worse(x, &w) == std::cmp::Ordering::Less);
                if pos < WORST_KEPT {
                    self.worst.insert(pos, w);
                    self.worst.truncate(WORST_KEPT);
                }
            }
        }
        Ok(())
    }

    /// Joins adjacent ranges of `covered` (sorted, disjoint).
    fn coalesce(&mut self) {
        let mut out: Vec<[u64; 2]> = Vec::with_capacity(self.covered.len());
        for r in self.covered.drain(..) {
            match out.last_mut() {
                Some(last) if last[1] == r[0] => last[1] = r[1],
                _ => out.push(r),
            }
        }
        self.covered = out;
    }

    /// Number of samples this partial holds.
    pub fn len(&self) -> u64 {
        self.covered.iter().map(|[lo, hi]| hi - lo).sum()
    }

    /// Whether it holds no sample.
    pub fn is_empty(&self) -> bool {
        self.covered.is_empty()
    }

    /// The statistics of both shards' samples. Associative and commutative; the result
    /// depends on the union of the samples only.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] (`partial`) if the shards belong to different sweeps
    /// (samples, spread, seed, simulation, parameters or nominal σ differ) or overlap.
    ///
    /// # Example
    /// See [`sweep_shard`].
    pub fn merge(mut self, other: SweepPartial) -> Result<SweepPartial> {
        if self.samples != other.samples {
            return Err(mismatch("sample counts"));
        }
        if self.seed != other.seed {
            return Err(mismatch("seeds"));
        }
        if self.spread.to_bits() != other.spread.to_bits() || self.simulate != other.simulate {
            return Err(mismatch("spreads or simulation settings"));
        }
        if self.parameters != other.parameters
            || self.nominal_spectral_abscissa.to_bits() != other.nominal_spectral_abscissa.to_bits()
        {
            return Err(mismatch("parameters or nominal loops"));
        }
        let mut covered = self.covered;
        covered.extend(other.covered);
        covered.sort_unstable();
        let mut merged: Vec<[u64; 2]> = Vec::with_capacity(covered.len());
        for r in covered {
            match merged.last_mut() {
                Some(last) if r[0] < last[1] => {
                    return Err(Error::invalid(
                        Param::Partial,
                        format!(
                            "shards overlap: samples {}..{} and {}..{}",
                            last[0], last[1], r[0], r[1]
                        ),
                    ));
                }
                Some(last) if r[0] == last[1] => last[1] = r[1],
                _ => merged.push(r),
            }
        }
        self.covered = merged;
        self.stable += other.stable;
        self.unstable += other.unstable;
        self.undecided += other.undecided;
        self.unsettled += other.unsettled;
        self.sigma.merge(other.sigma);
        self.settling.merge(other.settling);
        self.worst.extend(other.worst);
        self.worst.sort_by(worse);
        self.worst.truncate(WORST_KEPT);
        for r in other.reasons {
            tally(&mut self.reasons, r);
        }
        Ok(self)
    }

    /// The report of the sweep.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] (`partial`) unless the merged shards cover every sample
    /// `0..samples` exactly; [`Error::NotCertified`] if no sample was decided.
    ///
    /// # Example
    /// See [`sweep_shard`].
    pub fn finish(self) -> Result<SweepReport> {
        if self.covered != [[0, self.samples]] {
            let have = self.len();
            return Err(Error::invalid(
                Param::Partial,
                format!(
                    "the shards cover {have} of {} samples (ranges {:?}); merge every shard \
                     before finishing",
                    self.samples, self.covered
                ),
            ));
        }
        let spectral_abscissa = self.sigma.quantiles().ok_or_else(|| Error::NotCertified {
            what: "sweep statistics",
            detail: format!(
                "no sample was decided; {}",
                self.reasons
                    .iter()
                    .map(|r| format!("{} × {} (e.g. {})", r.count, r.reason, r.example))
                    .collect::<Vec<_>>()
                    .join("; ")
            ),
        })?;
        let case = |w: &Worst| WorstCase {
            index: w.index,
            parameters: self
                .parameters
                .iter()
                .zip(&w.values)
                .map(|(p, v)| WorstParameter {
                    name: p.name.clone(),
                    value: *v,
                    factor: if p.nominal != 0.0 { v / p.nominal } else { 1.0 },
                })
                .collect(),
            spectral_abscissa: w.spectral_abscissa,
        };
        let worst_cases: Vec<WorstCase> = self.worst.iter().map(case).collect();
        let n = self.samples as f64;
        let mut undecided_reasons = self.reasons;
        undecided_reasons.sort_by(|a, b| b.count.cmp(&a.count).then(a.reason.cmp(&b.reason)));
        Ok(SweepReport {
            samples: self.samples as usize,
            spread: self.spread,
            seed: self.seed,
            nominal_spectral_abscissa: self.nominal_spectral_abscissa,
            stable: self.stable as usize,
            unstable: self.unstable as usize,
            undecided: self.undecided as usize,
            fraction_stable: self.stable as f64 / n,
            fraction_unstable: self.unstable as f64 / n,
            fraction_undecided: self.undecided as f64 / n,
            undecided_reasons,
            spectral_abscissa,
            settling_time: self.settling.quantiles(),
            unsettled: self.unsettled as usize,
            worst_case: worst_cases[0].clone(),
            worst_cases,
            parameters: self.parameters,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Hand-made per-sample results: index i is undecided for reason A when i % 5 == 0,
    /// for reason B when i % 7 == 3 (and not A), unstable when i % 3 == 1 (otherwise), else
    /// stable. The counts are those of the rule, counted here independently.
    fn sample(i: u64) -> SweepSample {
        let (reason, stable) = if i % 5 == 0 {
            (Some("A"), false)
        } else if i % 7 == 3 {
            (Some("B"), false)
        } else {
            (None, i % 3 != 1)
        };
        SweepSample {
            index: i,
            values: vec![i as f64],
            spectral_abscissa: if reason.is_some() {
                f64::NAN
            } else if stable {
                -1.0 - i as f64
            } else {
                0.5 + i as f64
            },
            stable,
            settling_time: None,
            error: reason.map(|r| format!("{r} at sample {i}")),
            reason: reason.map(String::from),
        }
    }

    fn partial(n: u64, range: std::ops::Range<u64>) -> SweepPartial {
        let opts = SweepOptions {
            samples: n as usize,
            simulate: false,
            ..Default::default()
        };
        let mut p = SweepPartial::empty(&opts, Vec::new(), -1.0);
        for i in range {
            p.push(sample(i)).unwrap();
        }
        p
    }

    #[test]
    fn undecided_samples_are_counted_with_reasons_and_merge_exactly() {
        let n = 100;
        let (mut a_n, mut b_n, mut st, mut un) = (0, 0, 0, 0);
        for i in 0..n {
            match (i % 5 == 0, i % 7 == 3, i % 3 == 1) {
                (true, _, _) => a_n += 1,
                (false, true, _) => b_n += 1,
                (false, false, true) => un += 1,
                _ => st += 1,
            }
        }
        let whole = partial(n, 0..n).finish().unwrap();
        assert_eq!(
            (whole.stable, whole.unstable, whole.undecided),
            (st, un, a_n + b_n)
        );
        assert_eq!(whole.stable + whole.unstable + whole.undecided, n as usize);
        assert_eq!(whole.fraction_stable, st as f64 / n as f64);
        assert_eq!(whole.fraction_undecided, (a_n + b_n) as f64 / n as f64);
        let r = &whole.undecided_reasons;
        assert_eq!(r.len(), 2);
        // Most frequent first: A (0, 5, 10, …: 20) before B (3, 17, 38, …).
        assert_eq!((r[0].reason.as_str(), r[0].count), ("A", a_n as u64));
        assert_eq!(r[0].indices, vec![0, 5, 10, 15, 20]);
        assert_eq!(r[0].example, "A at sample 0");
        assert_eq!((r[1].reason.as_str(), r[1].count), ("B", b_n as u64));
        assert_eq!(r[1].indices, vec![3, 17, 24, 31, 38]);
        // Shards merged in any order give the single run bit for bit.
        let parts = [partial(n, 60..100), partial(n, 0..13), partial(n, 13..60)];
        let m1 = parts[0]
            .clone()
            .merge(parts[1].clone())
            .unwrap()
            .merge(parts[2].clone())
            .unwrap();
        let m2 = parts[2]
            .clone()
            .merge(parts[1].clone().merge(parts[0].clone()).unwrap())
            .unwrap();
        assert_eq!(m1, m2);
        assert_eq!(m1.finish().unwrap(), whole);
    }

    #[test]
    fn no_decided_sample_is_an_error_naming_the_reasons() {
        let opts = SweepOptions {
            samples: 1,
            simulate: false,
            ..Default::default()
        };
        let mut p = SweepPartial::empty(&opts, Vec::new(), -1.0);
        p.push(sample(0)).unwrap();
        let e = p.finish().unwrap_err().to_string();
        assert!(e.contains("1 × A"), "{e}");
    }
}
