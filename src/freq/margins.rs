//! Stability margins of the static loop `k·G(s)e^(−τs)` at a chosen gain.
//!
//! - **Gain margin**: the interval of factors `f` for which `k·f` stays in the exact
//!   stabilising set ([`crate::stability::gains::stabilizing_gains`]); with several intervals
//!   or negative gains a single "dB" number would be misleading, so both ends are reported.
//! - **Phase margins**: at every gain crossover `|kG(jω)| = 1` (the positive roots of the
//!   even polynomial `k²|N(jω)|² − |D(jω)|²`), `PM = arg(kG(jω)e^(−jωτ)) + 180°` wrapped to
//!   `(−180°, 180°]`.
//! - **Delay margin**: an extra delay Δ rotates the loop clockwise by `ωΔ`; the loop first
//!   reaches −1 at a crossover, so `Δ = min_c φ_c/ω_c` with `φ_c = arg L(jω_c) + π` reduced to
//!   `[0, 2π)` (the 2π wrap: the rotation needed is always taken clockwise and less than one
//!   turn). Starting from a stable loop, the first axis crossing as the delay grows can only
//!   move roots into the right half-plane, so Δ is the largest extra delay keeping stability.
//!   Without crossovers `|kG| < 1` for all ω > 0 and the loop is stable for every extra delay.
//! - **Sensitivity peaks and disk margin** ([`crate::freq::sensitivity`]): Ms, Mt and the
//!   balanced disk margin, exact with the delay and certified.
//!
//! **An unstable loop has no margins.** When the closed loop is unstable at `k`, `stable` is
//! false and every margin is absent: `gain_margin`, `delay_margin`, `ms`, `mt` and
//! `disk_margin` are `None` (JSON `null`) and `phase_margins` is empty — a "phase margin" of
//! −17° or an "extra delay to reach −1" of an already unstable loop reads like a margin and is
//! not one. The gain crossovers and the loop's phase there are still reported, as data, in
//! `gain_crossovers`.
//!
//! ## References
//! - K. Gu, V. L. Kharitonov, J. Chen, *Stability of Time-Delay Systems*, Birkhäuser, 2003,
//!   §2.2 (delay margin of single-delay systems).
//! - K. J. Åström, R. M. Murray, *Feedback Systems*, 2nd ed., Princeton, 2021, §10.3.

use crate::error::Param;
use crate::error::{Error, Result};
use crate::freq::sensitivity::{DiskMargin, Peak, disk_margin, sensitivity_peaks};
use crate::lti::Plant;
use crate::poly::Poly;
use crate::stability::gains::{GainInterval, stabilizing_gains};
use std::f64::consts::PI;

/// Gain factors `f` with `k·f` stabilising: `lower < f < upper` (`None` = unbounded).
///
/// JSON (docs/json.md): `{"factors": {lo, hi}, "db": {lo, hi}, "interval": {lo, hi}}`, an
/// unbounded end as `"-inf"`/`"inf"` (a factor range reaching 0 or below is `"-inf"` dB).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GainMargin {
    /// Lower factor (`None`: −∞).
    pub lower_factor: Option<f64>,
    /// Upper factor (`None`: +∞).
    pub upper_factor: Option<f64>,
    /// `20·log10(upper_factor)` when finite and positive.
    pub upper_db: Option<f64>,
    /// `20·log10(lower_factor)` when finite and positive.
    pub lower_db: Option<f64>,
    /// The stabilising interval containing `k`.
    pub interval: GainInterval,
}

impl serde::Serialize for GainMargin {
    fn serialize<S: serde::Serializer>(&self, s: S) -> std::result::Result<S::Ok, S::Error> {
        use serde::ser::SerializeStruct;
        let mut st = s.serialize_struct("GainMargin", 3)?;
        st.serialize_field(
            "factors",
            &factor_interval(self.lower_factor, self.upper_factor),
        )?;
        st.serialize_field("db", &db_interval(self.lower_factor, self.upper_factor))?;
        st.serialize_field("interval", &self.interval)?;
        st.end()
    }
}

/// Factors `(lower, upper)` as an interval, `None` as the infinite end.
pub(crate) fn factor_interval(lo: Option<f64>, hi: Option<f64>) -> crate::num::IntervalJson {
    crate::num::IntervalJson {
        lo: lo.unwrap_or(f64::NEG_INFINITY),
        hi: hi.unwrap_or(f64::INFINITY),
    }
}

/// Factors `(lower, upper)` in dB: `20·log10 f`, a non-positive or unbounded lower end
/// `−∞` dB, an unbounded upper end `+∞` dB.
pub(crate) fn db_interval(lo: Option<f64>, hi: Option<f64>) -> crate::num::IntervalJson {
    let db = |f: f64| {
        if f > 0.0 {
            20.0 * f.log10()
        } else {
            f64::NEG_INFINITY
        }
    };
    crate::num::IntervalJson {
        lo: lo.map_or(f64::NEG_INFINITY, db),
        hi: hi.map_or(f64::INFINITY, db),
    }
}

/// Phase margin at one gain crossover.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct PhaseMargin {
    /// Crossover frequency (`|kG(jω)| = 1`).
    pub omega: f64,
    /// Phase margin in degrees, in `(−180, 180]` (JSON `phase_margin_deg`).
    #[serde(rename = "phase_margin_deg")]
    pub degrees: f64,
    /// Extra delay that brings this crossover onto −1: `φ/ω`, `φ ∈ [0, 2π)`.
    pub delay_to_instability: f64,
}

/// The delay margin and where it occurs.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct DelayMargin {
    /// Largest extra delay keeping the loop stable (`None`: any extra delay; JSON `"inf"`).
    #[serde(serialize_with = "crate::num::interval::serialize_upper_end")]
    pub delay: Option<f64>,
    /// Frequency of the roots reaching the axis (`None` with `delay`).
    pub omega: Option<f64>,
}

/// A gain crossover `|L(jω)| = 1` and the loop's phase there (data, also for unstable loops).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct GainCrossover {
    /// Crossover frequency.
    pub omega: f64,
    /// `arg L(jω)` in degrees, in `(−180, 180]`.
    pub phase_deg: f64,
}

/// All margins at gain `k` (none when the loop is unstable: module docs).
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Margins {
    /// The loop is stable at `k` (exact gain set). When false, no margin is reported.
    pub stable: bool,
    /// The gain.
    pub k: f64,
    /// Gain margin (`None` when unstable or `k = 0`).
    pub gain_margin: Option<GainMargin>,
    /// Phase margins at every gain crossover, by increasing frequency (empty when unstable).
    pub phase_margins: Vec<PhaseMargin>,
    /// Delay margin (`None` when unstable).
    pub delay_margin: Option<DelayMargin>,
    /// `Ms = sup |1/(1 + L)|`, certified (`None` when unstable).
    pub ms: Option<Peak>,
    /// `Mt = sup |L/(1 + L)|`, certified (`None` when unstable).
    pub mt: Option<Peak>,
    /// Balanced disk margin with its gain and phase ranges (`None` when unstable).
    pub disk_margin: Option<DiskMargin>,
    /// Every gain crossover with the loop's phase, stable or not (data, not margins).
    pub gain_crossovers: Vec<GainCrossover>,
}

/// Gain crossovers `|kG(jω)| = 1`, ω > 0, ascending.
///
/// # Errors
/// Numerical failure of the polynomial root finder.
pub fn gain_crossovers(plant: &Plant, k: f64) -> Result<Vec<f64>> {
    let (ne, no) = plant.num().jw_parts();
    let (de, do_) = plant.den().jw_parts();
    let n2 = &(&ne * &ne) + &(&no * &no);
    let d2 = &(&de * &de) + &(&do_ * &do_);
    let q = &n2.scale(k * k) - &d2;
    if q.is_zero() {
        return Ok(vec![]);
    }
    // q is even in ω: q(ω) = r(ω²).
    let r = Poly::new(q.coeffs().iter().step_by(2).copied().collect());
    if r.degree() == 0 {
        return Ok(vec![]);
    }
    let mut ws: Vec<f64> = Vec::new();
    for x in r.real_roots()? {
        if x <= 0.0 {
            continue;
        }
        // Polish ω on ln|kG(jω)| = 0 by Newton with a numerical derivative.
        let mut w = x.sqrt();
        let f = |w: f64| {
            (k * plant.g(num_complex::Complex64::new(0.0, w)))
                .norm()
                .ln()
        };
        for _ in 0..4 {
            let h = 1e-6 * w;
            let d = (f(w + h) - f(w - h)) / (2.0 * h);
            let step = f(w) / d;
            if !step.is_finite() {
                break;
            }
            w -= step;
        }
        if w.is_finite() && w > 0.0 {
            ws.push(w);
        }
    }
    ws.sort_by(f64::total_cmp);
    ws.dedup_by(|a, b| (*a - *b).abs() <= 1e-9 * b.abs());
    Ok(ws)
}

/// Gain, phase and delay margins at gain `k`.
///
/// # Errors
/// [`Error::InvalidParameter`] for a non-finite `k`; errors of the gain-set computation.
///
/// # Example
/// ```
/// use delaystab::{freq::margins::margins, lti::Plant};
/// // 1/(s − 1)e^(−0.2 s) at k = 2: ω_c = √3, DM = atan(√3)/√3 − 0.2.
/// let m = margins(&Plant::first_order(1.0, 1.0, 0.2).unwrap(), 2.0).unwrap();
/// let w = 3f64.sqrt();
/// let dm = m.delay_margin.unwrap().delay.unwrap();
/// assert!((dm - ((w.atan()) / w - 0.2)).abs() < 1e-9);
/// ```
pub fn margins(plant: &Plant, k: f64) -> Result<Margins> {
    if !k.is_finite() {
        return Err(Error::invalid(
            Param::Gain,
            format!("gain must be finite, got {k}"),
        ));
    }
    plant.check_loop_gain(k)?;
    let set = stabilizing_gains(plant)?;
    let interval = set.interval_containing(k);
    let stable = interval.is_some();
    let gain_margin = match interval {
        Some(iv) if k != 0.0 => {
            let (a, b) = (iv.lo.map(|l| l / k), iv.hi.map(|h| h / k));
            let (lower, upper) = if k > 0.0 { (a, b) } else { (b, a) };
            let db = |f: Option<f64>| f.filter(|&x| x > 0.0).map(|x| 20.0 * x.log10());
            Some(GainMargin {
                lower_factor: lower,
                upper_factor: upper,
                upper_db: db(upper),
                lower_db: db(lower),
                interval: iv,
            })
        }
        _ => None,
    };
    let mut phase_margins = Vec::new();
    let mut crossovers = Vec::new();
    for w in gain_crossovers(plant, k)? {
        let l = plant.freq_response(w) * k;
        let phi = (l.arg() + PI).rem_euclid(2.0 * PI);
        let pm = if phi > PI { phi - 2.0 * PI } else { phi };
        crossovers.push(GainCrossover {
            omega: w,
            phase_deg: l.arg().to_degrees(),
        });
        if stable {
            phase_margins.push(PhaseMargin {
                omega: w,
                degrees: pm.to_degrees(),
                delay_to_instability: phi / w,
            });
        }
    }
    let delay_margin = stable.then(|| {
        match phase_margins
            .iter()
            .min_by(|a, b| a.delay_to_instability.total_cmp(&b.delay_to_instability))
        {
            Some(p) => DelayMargin {
                delay: Some(p.delay_to_instability),
                omega: Some(p.omega),
            },
            None => DelayMargin {
                delay: None,
                omega: None,
            },
        }
    });
    let (ms, mt, disk) = if stable {
        let peaks = sensitivity_peaks(plant, k)?;
        (Some(peaks.ms), Some(peaks.mt), Some(disk_margin(plant, k)?))
    } else {
        (None, None, None)
    };
    Ok(Margins {
        stable,
        k,
        gain_margin,
        phase_margins,
        delay_margin,
        ms,
        mt,
        disk_margin: disk,
        gain_crossovers: crossovers,
    })
}
