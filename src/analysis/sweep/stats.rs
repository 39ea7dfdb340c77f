//! Mergeable statistics of a sweep: an exact sum (so the mean does not depend on the order
//! in which shards are merged) and a quantile sketch that is exact for small counts and a
//! fixed log-binned histogram beyond.
//!
//! ## Exact sum
//! Every finite `f64` is `m·2^e` with an integer `m < 2^53` and `−1074 ≤ e ≤ 971`, so a sum of
//! f64 is a binary fixed-point number with bits from `2^−1074` up. [`ExactSum`] holds it in
//! 32-bit limbs (in `i64`, carries propagated lazily), so adding is exact and merging is
//! integer addition: associative and commutative. [`ExactSum::value`] rounds the exact sum
//! once to the f64 within one ulp (a deterministic function of the exact sum).
//!
//! ## Quantile sketch
//! Up to [`EXACT_LIMIT`] values are kept and the quantiles are the exact type-7 ones
//! (Hyndman & Fan 1996). Beyond, values are counted in fixed bins: the bin of `x` is the top
//! 22 bits of its order-preserving 64-bit key (sign, 11 exponent bits, 10 mantissa bits), so
//! each bin spans `[m, m + 2^−10)·2^e` with `1 ≤ m < 2`, and its midpoint is within
//! [`BIN_RELATIVE_ERROR`] `= 2^−11 ≈ 0.049 %` of every value in it (normal numbers). The bins
//! are a function of the multiset of values only (pure bit operations, no logarithm), so the
//! sketch of the union does not depend on how the values were split or merged. A type-7
//! quantile from the bins is the interpolation of the two order statistics' bin midpoints
//! (clamped to the exact min and max), hence within `2^−11·max(|x₍ᵢ₎|, |x₍ᵢ₊₁₎|)` of the exact
//! one. At most `2^22` bins exist, whatever the count.
//!
//! ## References
//! - R. M. Neal, "Fast exact summation using small and large superaccumulators",
//!   arXiv:1505.05571 (2015) (the fixed-point superaccumulator idea).
//! - R. J. Hyndman, Y. Fan, "Sample quantiles in statistical packages", *The American
//!   Statistician* 50(4), 361–365, 1996.

use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// Values kept exactly before the sketch switches to bins.
pub const EXACT_LIMIT: usize = 10_000;

/// Relative error bound of a bin's midpoint: `2^−11`.
pub const BIN_RELATIVE_ERROR: f64 = 1.0 / 2048.0;

const LIMBS: usize = 68; // 68·32 = 2176 bits ≥ 2046 + 53 + carry headroom
const LIMB_BITS: u32 = 32;
const MASK: i64 = (1 << LIMB_BITS) - 1;
const BIN_SHIFT: u32 = 42; // 64 − 22 kept bits

/// An exact sum of finite f64 values (module docs). Serialised as its carry-propagated
/// limbs (least significant first), a canonical form: equal sums serialise equally.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(into = "Vec<i64>", try_from = "Vec<i64>")]
pub struct ExactSum {
    limbs: Vec<i64>,
    pending: u32,
}

impl PartialEq for ExactSum {
    fn eq(&self, other: &Self) -> bool {
        Vec::from(self.clone()) == Vec::from(other.clone())
    }
}

impl From<ExactSum> for Vec<i64> {
    fn from(mut s: ExactSum) -> Vec<i64> {
        s.normalize();
        s.limbs
    }
}

impl TryFrom<Vec<i64>> for ExactSum {
    type Error = String;
    fn try_from(limbs: Vec<i64>) -> std::result::Result<Self, String> {
        let ok = limbs.len() == LIMBS
            && limbs[..LIMBS - 1].iter().all(|l| (0..=MASK).contains(l))
            && limbs[LIMBS - 1].abs() < 1 << 40;
        if ok {
            Ok(ExactSum { limbs, pending: 0 })
        } else {
            Err(format!("an exact sum has {LIMBS} carry-propagated limbs"))
        }
    }
}

impl Default for ExactSum {
    fn default() -> Self {
        ExactSum {
            limbs: vec![0; LIMBS],
            pending: 0,
        }
    }
}

impl ExactSum {
    /// Adds a finite value exactly (non-finite values are ignored: callers keep them out).
    pub fn add(&mut self, x: f64) {
        if !x.is_finite() || x == 0.0 {
            return;
        }
        let bits = x.to_bits();
        let exp = ((bits >> 52) & 0x7FF) as i64;
        let frac = bits & ((1u64 << 52) - 1);
        // x = ±m·2^(off − 1074) with off = the bit position of m's lowest bit.
        let (m, off) = if exp == 0 {
            (frac, 0)
        } else {
            (frac | (1u64 << 52), (exp - 1) as usize)
        };
        let (limb, shift) = (off / LIMB_BITS as usize, off % LIMB_BITS as usize);
        let wide = (m as u128) << shift;
        let sign = if x < 0.0 { -1 } else { 1 };
        for k in 0..3 {
            let chunk = ((wide >> (LIMB_BITS as usize * k)) as i64) & MASK;
            self.limbs[limb + k] += sign * chunk;
        }
        self.pending += 1;
        if self.pending >= 1 << 29 {
            self.normalize();
        }
    }

    /// Adds another exact sum (exact, associative and commutative).
    pub fn merge(&mut self, other: &ExactSum) {
        self.normalize();
        let mut o = other.clone();
        o.normalize();
        for (a, b) in self.limbs.iter_mut().zip(&o.limbs) {
            *a += b;
        }
        self.normalize();
    }

    /// Propagates carries: limbs `0..LIMBS−1` in `[0, 2^32)`, the top one signed.
    fn normalize(&mut self) {
        let mut carry = 0i64;
        for i in 0..LIMBS - 1 {
            let v = self.limbs[i] + carry;
            self.limbs[i] = v & MASK;
            carry = v >> LIMB_BITS; // arithmetic shift: floor division
        }
        self.limbs[LIMBS - 1] += carry;
        self.pending = 0;
    }

    /// The exact sum rounded to an f64 (within one ulp; a function of the exact sum only).
    pub fn value(&self) -> f64 {
        let mut s = self.clone();
        s.normalize();
        let negative = s.limbs[LIMBS - 1] < 0;
        if negative {
            // Two's complement negation of the fixed-point number.
            for l in s.limbs.iter_mut() {
                *l = -*l;
            }
            s.normalize();
        }
        let Some(top) = s.limbs.iter().rposition(|&l| l != 0) else {
            return 0.0;
        };
        let lo = top.saturating_sub(2);
        let mut mant: u128 = 0;
        for i in (lo..=top).rev() {
            mant = (mant << LIMB_BITS) | s.limbs[i] as u128;
        }
        let mut v = mant as f64;
        let mut e = (lo as i64) * LIMB_BITS as i64 - 1074;
        while e > 1000 {
            v *= 2f64.powi(1000);
            e -= 1000;
        }
        while e < -1000 {
            v *= 2f64.powi(-1000);
            e += 1000;
        }
        v *= 2f64.powi(e as i32);
        if negative { -v } else { v }
    }
}

/// A mergeable quantile sketch (module docs): exact values, or bins beyond [`EXACT_LIMIT`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct QuantileSketch {
    count: u64,
    /// Smallest and largest value (None while empty: JSON has no infinities).
    min: Option<f64>,
    max: Option<f64>,
    sum: ExactSum,
    /// The values while `count ≤ EXACT_LIMIT` (unsorted), empty beyond.
    exact: Vec<f64>,
    /// Bin → count, once `count > EXACT_LIMIT`.
    bins: BTreeMap<u64, u64>,
}

impl Default for QuantileSketch {
    fn default() -> Self {
        QuantileSketch {
            count: 0,
            min: None,
            max: None,
            sum: ExactSum::default(),
            exact: Vec::new(),
            bins: BTreeMap::new(),
        }
    }
}

/// The order-preserving key of a finite f64 (negative values: all bits flipped).
fn key(x: f64) -> u64 {
    let b = x.to_bits();
    if b >> 63 == 1 { !b } else { b | (1 << 63) }
}

fn from_key(k: u64) -> f64 {
    if k >> 63 == 1 {
        f64::from_bits(k & !(1 << 63))
    } else {
        f64::from_bits(!k)
    }
}

fn bin_mid(bin: u64) -> f64 {
    let lo = from_key(bin << BIN_SHIFT);
    let hi = from_key(((bin + 1) << BIN_SHIFT) - 1);
    0.5 * lo + 0.5 * hi
}

impl QuantileSketch {
    /// Adds a finite value.
    pub fn add(&mut self, x: f64) {
        self.count += 1;
        self.min = Some(self.min.map_or(x, |m| m.min(x)));
        self.max = Some(self.max.map_or(x, |m| m.max(x)));
        self.sum.add(x);
        if self.bins.is_empty() && self.count as usize <= EXACT_LIMIT {
            self.exact.push(x);
        } else {
            self.to_bins();
            *self.bins.entry(key(x) >> BIN_SHIFT).or_insert(0) += 1;
        }
    }

    fn to_bins(&mut self) {
        for x in std::mem::take(&mut self.exact) {
            *self.bins.entry(key(x) >> BIN_SHIFT).or_insert(0) += 1;
        }
    }

    /// Merges another sketch: the result depends on the union of the values only.
    pub fn merge(&mut self, mut other: QuantileSketch) {
        self.count += other.count;
        let pick = |a: Option<f64>, b: Option<f64>, f: fn(f64, f64) -> f64| match (a, b) {
            (Some(x), Some(y)) => Some(f(x, y)),
            (x, y) => x.or(y),
        };
        self.min = pick(self.min, other.min, f64::min);
        self.max = pick(self.max, other.max, f64::max);
        self.sum.merge(&other.sum);
        if self.count as usize <= EXACT_LIMIT {
            self.exact.append(&mut other.exact);
            self.exact.sort_by(|a, b| a.total_cmp(b));
        } else {
            self.to_bins();
            other.to_bins();
            for (b, c) in other.bins {
                *self.bins.entry(b).or_insert(0) += c;
            }
        }
    }

    /// Number of values.
    pub fn count(&self) -> u64 {
        self.count
    }

    /// Whether the quantiles are exact (count ≤ [`EXACT_LIMIT`]).
    pub fn is_exact(&self) -> bool {
        self.bins.is_empty()
    }

    /// The summary (None without values).
    pub fn quantiles(&self) -> Option<Quantiles> {
        let (Some(min), Some(max)) = (self.min, self.max) else {
            return None;
        };
        let n = self.count;
        let (q5, q50, q95) = if self.is_exact() {
            let mut s = self.exact.clone();
            s.sort_by(|a, b| a.total_cmp(b));
            (type7(&s, 0.05), type7(&s, 0.5), type7(&s, 0.95))
        } else {
            let order = |k: u64| -> f64 {
                if k == 0 {
                    return min;
                }
                if k == n - 1 {
                    return max;
                }
                let mut seen = 0;
                for (&b, &c) in &self.bins {
                    seen += c;
                    if k < seen {
                        return bin_mid(b).clamp(min, max);
                    }
                }
                max
            };
            let q = |p: f64| {
                let h = (n - 1) as f64 * p;
                let i = h.floor() as u64;
                let j = (i + 1).min(n - 1);
                let (a, b) = (order(i), order(j));
                a + (h - i as f64) * (b - a)
            };
            (q(0.05), q(0.5), q(0.95))
        };
        Some(Quantiles {
            count: n,
            min,
            p5: q5,
            p50: q50,
            mean: self.sum.value() / n as f64,
            p95: q95,
            max,
            relative_error: if self.is_exact() {
                0.0
            } else {
                BIN_RELATIVE_ERROR
            },
        })
    }
}

fn type7(s: &[f64], p: f64) -> f64 {
    let h = (s.len() - 1) as f64 * p;
    let i = h.floor() as usize;
    let j = (i + 1).min(s.len() - 1);
    s[i] + (h - i as f64) * (s[j] - s[i])
}

/// Summary of a sweep statistic: count, extremes and mean (exact), quantiles (type 7).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Quantiles {
    /// Number of values.
    pub count: u64,
    /// Minimum (exact).
    pub min: f64,
    /// 5 % quantile.
    pub p5: f64,
    /// Median (JSON `median`, docs/json.md).
    #[serde(rename = "median")]
    pub p50: f64,
    /// Mean (from the exact sum).
    pub mean: f64,
    /// 95 % quantile.
    pub p95: f64,
    /// Maximum (exact).
    pub max: f64,
    /// Bound on the quantiles' error relative to the magnitude of the order statistics they
    /// interpolate: 0 when exact (at most [`EXACT_LIMIT`] values), `2^−11` from the bins.
    pub relative_error: f64,
}

impl Quantiles {
    /// Exact type-7 quantiles of `v` (None if empty or any value is not finite).
    pub fn of(v: &[f64]) -> Option<Quantiles> {
        if v.is_empty() || v.iter().any(|x| !x.is_finite()) {
            return None;
        }
        let mut s = QuantileSketch::default();
        s.exact.reserve(v.len());
        s.count = v.len() as u64;
        for &x in v {
            s.min = Some(s.min.map_or(x, |m| m.min(x)));
            s.max = Some(s.max.map_or(x, |m| m.max(x)));
            s.sum.add(x);
            s.exact.push(x);
        }
        s.quantiles()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Source: exact arithmetic by hand — 1e16 + 1 − 1e16 = 1 (naive f64 summation gives 0),
    /// and 2^−1074 (the smallest subnormal) survives beside 1e300 − 1e300.
    #[test]
    fn exact_sum_cancels_exactly() {
        let mut s = ExactSum::default();
        for x in [1e16, 1.0, -1e16] {
            s.add(x);
        }
        assert_eq!(s.value(), 1.0);
        let mut t = ExactSum::default();
        for x in [1e300, f64::from_bits(1), -1e300] {
            t.add(x);
        }
        assert_eq!(t.value(), f64::from_bits(1));
        let mut u = ExactSum::default();
        u.add(-2.5);
        u.add(-0.25);
        assert_eq!(u.value(), -2.75);
    }

    /// Source: a second algorithm — integer arithmetic on values that are multiples of 2^−20.
    #[test]
    fn exact_sum_matches_integer_sum() {
        let mut rng = super::super::SplitMix64::new(7);
        let mut s = ExactSum::default();
        let mut parts = [ExactSum::default(), ExactSum::default()];
        let mut int: i128 = 0;
        for i in 0..5000 {
            let k = (rng.next_u64() >> 20) as i64 - (1 << 43);
            int += k as i128;
            let x = k as f64 / (1u64 << 20) as f64;
            s.add(x);
            parts[i % 2].add(x);
        }
        let [mut a, b] = parts;
        a.merge(&b);
        let expect = int as f64 / (1u64 << 20) as f64;
        assert_eq!(s.value(), expect);
        assert_eq!(a.value(), expect);
    }

    /// Source: the bin's definition — every value lies within 2^−11 of its bin's midpoint.
    #[test]
    fn bins_bound_the_relative_error() {
        let mut rng = super::super::SplitMix64::new(3);
        for _ in 0..10_000 {
            let x = (rng.next_f64() - 0.5) * 10f64.powi((rng.next_u64() % 40) as i32 - 20);
            if x == 0.0 {
                continue;
            }
            let m = bin_mid(key(x) >> BIN_SHIFT);
            assert!(((m - x) / x).abs() <= BIN_RELATIVE_ERROR, "{x} {m}");
        }
    }

    /// Source: type-7 quantiles of 1..=5 by hand (p5 = 1.2, p95 = 4.8, mean 3).
    #[test]
    fn quantiles_type7() {
        let q = Quantiles::of(&[5.0, 1.0, 3.0, 2.0, 4.0]).unwrap();
        assert_eq!((q.min, q.p50, q.max, q.mean), (1.0, 3.0, 5.0, 3.0));
        assert!((q.p5 - 1.2).abs() < 1e-15 && (q.p95 - 4.8).abs() < 1e-15);
    }

    /// Source: the exact type-7 quantiles of the same values; the binned ones lie within the
    /// stated bound, and splitting the values into shards gives the same sketch.
    #[test]
    fn binned_quantiles_within_bound_and_split_invariant() {
        let mut rng = super::super::SplitMix64::new(11);
        let v: Vec<f64> = (0..3 * EXACT_LIMIT)
            .map(|_| -2.0 + 3.0 * rng.next_f64())
            .collect();
        let mut whole = QuantileSketch::default();
        v.iter().for_each(|&x| whole.add(x));
        let mut parts: Vec<QuantileSketch> = v
            .chunks(7001)
            .map(|c| {
                let mut s = QuantileSketch::default();
                c.iter().for_each(|&x| s.add(x));
                s
            })
            .collect();
        parts.reverse();
        let mut merged = QuantileSketch::default();
        for p in parts {
            merged.merge(p);
        }
        assert_eq!(merged, whole);
        let approx = whole.quantiles().unwrap();
        let exact = Quantiles::of(&v).unwrap();
        assert_eq!((approx.min, approx.max), (exact.min, exact.max));
        assert!((approx.mean - exact.mean).abs() <= 1e-15);
        for (a, e) in [
            (approx.p5, exact.p5),
            (approx.p50, exact.p50),
            (approx.p95, exact.p95),
        ] {
            assert!(
                (a - e).abs() <= BIN_RELATIVE_ERROR * e.abs() * 1.01,
                "{a} {e}"
            );
        }
        assert!(approx.relative_error > 0.0 && exact.relative_error == 0.0);
    }
}
