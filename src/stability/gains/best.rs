//! The best stabilising gain: the smallest spectral abscissa over each interval (see
//! [`super`]).

use super::*;
use crate::error::Param;

/// The best stabilising gain: minimal spectral abscissa (fastest guaranteed decay).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct BestGain {
    /// The gain.
    pub k: f64,
    /// The spectral abscissa at `k` (< 0).
    pub spectral_abscissa: f64,
}

/// Minimises the spectral abscissa over the stabilising set (coarse scan of 16 points per
/// interval, then golden section on the best sample's bracket; unbounded intervals are mapped
/// to a bounded parameter `t ∈ (0, 1)` by `k = lo + c·t/(1 − t)`). `None` if the set is empty.
///
/// # Errors
/// Numerical failure of the spectral method.
///
/// # Example
/// ```
/// use delaystab::{lti::Plant, stability::gains::{best_gain, stabilizing_gains}};
/// let p = Plant::first_order(1.0, 1.0, 0.5).unwrap();
/// let b = best_gain(&p, &stabilizing_gains(&p).unwrap()).unwrap().unwrap();
/// assert!(b.spectral_abscissa < 0.0 && b.k > 1.0);
/// ```
pub fn best_gain(plant: &Plant, set: &GainSet) -> Result<Option<BestGain>> {
    let mut best: Option<BestGain> = None;
    let kscale = set
        .crossings
        .iter()
        .map(|c| c.gain.abs())
        .fold(0.0, f64::max)
        .max(1e-300);
    let kscale = if kscale > 1e-300 { kscale } else { 1.0 };
    for iv in &set.intervals {
        // Parameter map t ∈ (0, 1) → k.
        let map = |t: f64| -> f64 {
            match (iv.lo, iv.hi) {
                (Some(l), Some(h)) => l + (h - l) * t,
                (Some(l), None) => l + l.abs().max(kscale) * t / (1.0 - t),
                (None, Some(h)) => h - h.abs().max(kscale) * (1.0 - t) / t,
                (None, None) => kscale * (t - 0.5) / (t * (1.0 - t)),
            }
        };
        let f = |t: f64| spectral_abscissa(plant, map(t));
        const M: usize = 16;
        let ts: Vec<f64> = (0..M).map(|i| (i as f64 + 0.5) / M as f64).collect();
        let mut vals = Vec::with_capacity(M);
        for &t in &ts {
            vals.push(f(t)?);
        }
        let (ib, _) = vals
            .iter()
            .enumerate()
            .min_by(|a, b| a.1.total_cmp(b.1))
            .ok_or(Error::invalid(Param::GainScan, "no samples"))?;
        let (a, b) = (
            if ib == 0 { 1e-6 } else { ts[ib - 1] },
            if ib + 1 == M { 1.0 - 1e-6 } else { ts[ib + 1] },
        );
        let (tg, vg) = golden_section(f, a, b, 1e-7)?;
        let (t, v) = if vg < vals[ib] {
            (tg, vg)
        } else {
            (ts[ib], vals[ib])
        };
        if v < 0.0 && best.is_none_or(|bg| v < bg.spectral_abscissa) {
            best = Some(BestGain {
                k: map(t),
                spectral_abscissa: v,
            });
        }
    }
    Ok(best)
}
