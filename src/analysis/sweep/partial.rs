//! The mergeable statistics of a shard of a sweep ([`SweepPartial`]).

use super::*;
use serde::{Deserialize, Serialize};

/// Number of worst samples kept (largest σ).
pub const WORST_KEPT: usize = 10;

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
    failed: u64,
    unsettled: u64,
    sigma: QuantileSketch,
    settling: QuantileSketch,
    worst: Vec<Worst>,
    /// The failure of the lowest failed index.
    first_error: Option<(u64, String)>,
}

/// Worst first: larger σ, then lower index.
fn worse(a: &Worst, b: &Worst) -> std::cmp::Ordering {
    b.spectral_abscissa
        .total_cmp(&a.spectral_abscissa)
        .then(a.index.cmp(&b.index))
}

fn mismatch(what: &str) -> Error {
    Error::invalid(
        "partial",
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
            failed: 0,
            unsettled: 0,
            sigma: QuantileSketch::default(),
            settling: QuantileSketch::default(),
            worst: Vec::new(),
            first_error: None,
        }
    }

    /// Adds one sample (its index must not be covered yet).
    pub(super) fn push(&mut self, s: SweepSample) -> Result<()> {
        let mut one = SweepPartial {
            covered: vec![[s.index, s.index + 1]],
            ..SweepPartial::empty_like(self)
        };
        match s.error {
            Some(e) => {
                one.failed = 1;
                one.first_error = Some((s.index, e));
            }
            None => {
                one.sigma.add(s.spectral_abscissa);
                if s.stable {
                    one.stable = 1;
                    match s.settling_time {
                        Some(t) => one.settling.add(t),
                        None if self.simulate => one.unsettled = 1,
                        None => {}
                    }
                }
                one.worst.push(Worst {
                    index: s.index,
                    values: s.values,
                    spectral_abscissa: s.spectral_abscissa,
                });
            }
        }
        let me = std::mem::replace(self, SweepPartial::empty_like(self));
        *self = me.merge(one)?;
        Ok(())
    }

    fn empty_like(p: &SweepPartial) -> Self {
        SweepPartial {
            samples: p.samples,
            spread: p.spread,
            seed: p.seed,
            simulate: p.simulate,
            parameters: p.parameters.clone(),
            nominal_spectral_abscissa: p.nominal_spectral_abscissa,
            covered: Vec::new(),
            stable: 0,
            failed: 0,
            unsettled: 0,
            sigma: QuantileSketch::default(),
            settling: QuantileSketch::default(),
            worst: Vec::new(),
            first_error: None,
        }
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
                        "partial",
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
        self.failed += other.failed;
        self.unsettled += other.unsettled;
        self.sigma.merge(other.sigma);
        self.settling.merge(other.settling);
        self.worst.extend(other.worst);
        self.worst.sort_by(worse);
        self.worst.truncate(WORST_KEPT);
        self.first_error = match (self.first_error, other.first_error) {
            (Some(a), Some(b)) => Some(if a.0 <= b.0 { a } else { b }),
            (a, b) => a.or(b),
        };
        Ok(self)
    }

    /// The report of the sweep.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] (`partial`) unless the merged shards cover every sample
    /// `0..samples` exactly; [`Error::NotCertified`] if every sample failed.
    ///
    /// # Example
    /// See [`sweep_shard`].
    pub fn finish(self) -> Result<SweepReport> {
        if self.covered != [[0, self.samples]] {
            let have = self.len();
            return Err(Error::invalid(
                "partial",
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
                "every sample failed; first: {}",
                self.first_error.map(|e| e.1).unwrap_or_default()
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
        let ok = self.samples - self.failed;
        Ok(SweepReport {
            samples: self.samples as usize,
            spread: self.spread,
            seed: self.seed,
            nominal_spectral_abscissa: self.nominal_spectral_abscissa,
            stable: self.stable as usize,
            fraction_stable: self.stable as f64 / ok as f64,
            spectral_abscissa,
            settling_time: self.settling.quantiles(),
            unsettled: self.unsettled as usize,
            failed: self.failed as usize,
            worst_case: worst_cases[0].clone(),
            worst_cases,
            parameters: self.parameters,
        })
    }
}
