//! Spectral confirmation of the D-subdivision: a sample gain of each segment is checked with
//! the rightmost roots (see [`super`]).

use super::*;

/// Spectral confirmation: every stable segment and up to `unstable` unstable ones (those next
/// to stable segments first).
pub(super) fn confirm(plant: &Plant, set: &mut GainSet, unstable: usize) {
    let mut picks: Vec<(f64, bool)> = Vec::new();
    let segs = &set.segments;
    for (j, s) in segs.iter().enumerate() {
        if s.rhp_roots == 0 && !s.lower_bound {
            picks.push((s.sample, true));
        }
        let _ = j;
    }
    let mut unst: Vec<(usize, f64)> = segs
        .iter()
        .enumerate()
        .filter(|(_, s)| s.rhp_roots > 0)
        .map(|(j, s)| {
            let near_stable = segs
                .get(j.wrapping_sub(1))
                .is_some_and(|x| x.rhp_roots == 0)
                || segs.get(j + 1).is_some_and(|x| x.rhp_roots == 0);
            (
                j,
                if near_stable {
                    0.0
                } else {
                    1.0 + s.sample.abs()
                },
            )
        })
        .collect();
    unst.sort_by(|a, b| a.1.total_cmp(&b.1));
    for &(j, _) in unst.iter().take(unstable) {
        picks.push((segs[j].sample, false));
    }
    if segs.is_empty() {
        // Symmetric (G(s) = G(−s)) case: check a few gains are not stable.
        for k in [-1.0, 0.0, 1.0] {
            picks.push((k, false));
        }
    }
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
