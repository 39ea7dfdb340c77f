//! Spectral confirmation of the D-subdivision: gains inside the range that matters are checked
//! with the rightmost roots (see [`super`]).
//!
//! The checks are placed where a wrong verdict would show: the midpoint of every stabilising
//! interval; just outside each end of it (inside the unstable neighbours, 5 % of the end's
//! magnitude away); the unstable segments nearest `k = 0`, next to their end of smallest
//! `|k|` (the low-frequency crossings); and, for τ > 0, inside the delay-free stabilising set
//! (Routh–Hurwitz region of `D + kN`, the τ → 0 limit), where a small delay leaves the loop
//! stable. A midpoint of a segment reaching out to the far crossings (`|k| ~ 1/τⁿ⁻ᵐ`) alone
//! proves nothing about the gains a controller would use.

use super::*;

/// Beyond `FAR·‖D‖₁/‖N‖₁` no further unstable segment is checked.
const FAR: f64 = 1e12;

/// The D-subdivision verdict at `k`: `Some(true)` stable, `Some(false)` unstable, `None` on a
/// boundary or where the count is only a lower bound of zero.
fn predicted(set: &GainSet, k: f64) -> Option<bool> {
    let s = set.segments.iter().find(|s| s.interval.contains(k))?;
    if s.rhp_roots > 0 {
        Some(false)
    } else if s.lower_bound {
        None
    } else {
        Some(true)
    }
}

/// A point of `iv` next to its end `end` (5 % of `max(|end|, kref)` inside, at most a quarter
/// of the width).
fn near_end(iv: &GainInterval, end: f64, kref: f64) -> f64 {
    let mut d = 0.05 * end.abs().max(kref);
    if let (Some(l), Some(h)) = (iv.lo, iv.hi) {
        d = d.min(0.25 * (h - l));
    }
    if iv.lo == Some(end) { end + d } else { end - d }
}

/// Spectral confirmation: every stable segment, the unstable neighbours of stable segments,
/// up to `unstable` further unstable segments (lowest `|k|` first, `|k| ≤ FAR·kref`) and, for τ > 0, the
/// delay-free stabilising set.
pub(super) fn confirm(plant: &Plant, set: &mut GainSet, unstable: usize) {
    let kref = gain_scale(plant);
    let segs = &set.segments;
    let stable = |s: &GainSegment| s.rhp_roots == 0 && !s.lower_bound;
    let mut picks: Vec<(f64, bool)> = Vec::new();
    for s in segs.iter().filter(|s| stable(s)) {
        picks.push((s.sample, true));
    }
    // Unstable segments: (priority, check point).
    let mut unst: Vec<(f64, f64)> = Vec::new();
    for (j, s) in segs.iter().enumerate() {
        if s.rhp_roots == 0 {
            continue;
        }
        let left_stable = j > 0 && stable(&segs[j - 1]);
        let right_stable = segs.get(j + 1).is_some_and(stable);
        if left_stable {
            picks.push((
                near_end(&s.interval, s.interval.lo.unwrap_or(0.0), kref),
                false,
            ));
        }
        if right_stable {
            picks.push((
                near_end(&s.interval, s.interval.hi.unwrap_or(0.0), kref),
                false,
            ));
        }
        if !left_stable && !right_stable {
            let end = match (s.interval.lo, s.interval.hi) {
                (Some(l), Some(h)) => Some(if l.abs() <= h.abs() { l } else { h }),
                (Some(l), None) => Some(l),
                (None, Some(h)) => Some(h),
                (None, None) => None,
            };
            let k = end.map_or(s.sample, |e| near_end(&s.interval, e, kref));
            // Far out (|k| ≫ the plant's gain scale: the crossings of ω ~ 1/τ) the rightmost
            // roots are not computable in double precision and prove nothing about usable gains.
            if k.abs() <= FAR * kref {
                unst.push((k.abs(), k));
            }
        }
    }
    unst.sort_by(|a, b| a.0.total_cmp(&b.0));
    picks.extend(unst.iter().take(unstable).map(|&(_, k)| (k, false)));
    // The τ → 0 limit: gains of the delay-free stabilising set.
    if plant.delay() > 0.0 && !segs.is_empty() {
        let free = plant.with_delay(0.0).and_then(|p| d_subdivision(&p));
        if let Ok(free) = free {
            for s in free.segments.iter().filter(|s| stable(s)) {
                if let Some(v) = predicted(set, s.sample) {
                    picks.push((s.sample, v));
                }
            }
        }
    }
    if segs.is_empty() {
        // Symmetric (G(s) = G(−s)) case: check a few gains are not stable.
        for k in [-1.0, 0.0, 1.0] {
            picks.push((k * kref, false));
        }
    }
    picks.sort_by(|a, b| a.0.total_cmp(&b.0));
    picks.dedup_by(|a, b| a.0 == b.0);
    let mut all = !picks.is_empty();
    set.confirmations = picks
        .into_iter()
        .map(|(k, stable)| {
            let a = spectral_abscissa(plant, k).unwrap_or(f64::NAN);
            let agrees = if stable {
                a < 0.0
            } else {
                a > 0.0 || (segs.is_empty() && a > -1e-8)
            };
            all &= agrees;
            Confirmation {
                k,
                predicted_stable: stable,
                spectral_abscissa: a,
                agrees,
            }
        })
        .collect();
    set.confirmed = all;
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Source: Routh–Hurwitz on D + kN of the paper's CSTR, 533.20 < k < 2972.97 at τ = 0 (a
    /// τ = 10⁻⁴ delay moves the ends by < 3). A verdict that merges the stabilising interval
    /// into its unstable neighbour (the boundaries at 533 and 2970 lost) must not be confirmed:
    /// the checks next to the low-frequency crossings and in the delay-free set expose it.
    #[test]
    fn a_lost_interval_is_not_confirmed() {
        let wn = 29.26f64.sqrt();
        let p = Plant::third_order(0.0646, 1.1772, 10.51 / (2.0 * wn), wn, 1e-4).unwrap();
        let mut set = d_subdivision(&p).unwrap();
        let j = set
            .segments
            .iter()
            .position(|s| s.rhp_roots == 0 && !s.lower_bound)
            .unwrap();
        let (a, b) = (set.segments[j], set.segments[j + 1]);
        assert!(a.interval.lo.unwrap() > 533.0 && a.interval.hi.unwrap() < 2973.0);
        let merged = GainInterval {
            lo: a.interval.lo,
            hi: b.interval.hi,
        };
        set.segments.splice(
            j..=j + 1,
            [GainSegment {
                interval: merged,
                rhp_roots: 2,
                lower_bound: false,
                sample: merged.interior_point(1.0),
            }],
        );
        set.intervals.clear();
        confirm(&p, &mut set, 3);
        assert!(!set.confirmed);
        assert!(
            set.confirmations
                .iter()
                .any(|c| !c.agrees && c.k > 533.2 && c.k < 2970.0)
        );
    }
}
