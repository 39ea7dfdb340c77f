//! Frequency-domain certificates of a PID loop `L(jω) = C(jω)·H(jω)`, delay included (no Padé):
//! maximum sensitivity, gain-margin interval, phase and delay margins. Private primitives of
//! the tuner (candidates for `freq/` after review).
//!
//! ## References
//! - K. J. Åström, T. Hägglund, *Advanced PID Control*, ISA, 2006, §4.2 (Ms), §7.3 (MIGO).
//! - S. Skogestad, I. Postlethwaite, *Multivariable Feedback Control*, 2nd ed., Wiley 2005,
//!   §2.4 (gain, phase and delay margins).

use crate::design::pid_region::PidLoop;
use num_complex::Complex64;

/// Margins of a loop.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct LoopMargins {
    /// Factors `(lower, upper)` on the whole loop gain keeping it stable: the nearest
    /// negative-real-axis crossings of `L(jω)` below and above 1 (`None` = none). JSON as
    /// `margins`' `gain_margin`: `{"factors": {lo, hi}, "db": {lo, hi}}`, `None` as the
    /// infinite end.
    #[serde(serialize_with = "ser_gain_margin")]
    pub gain_margin: (Option<f64>, Option<f64>),
    /// Smallest phase margin over the gain crossovers, degrees (`None`: no crossover).
    pub phase_margin_deg: Option<f64>,
    /// Gain-crossover frequency of the smallest phase margin (JSON `omega`, as in `margins`).
    #[serde(rename = "omega")]
    pub crossover: Option<f64>,
    /// Delay margin: the smallest extra delay making the loop unstable, `min φᵢ/ωᵢ` over the
    /// crossovers (`φᵢ ∈ [0, 2π)`; `None`: no crossover, infinite; JSON `"inf"`).
    #[serde(serialize_with = "crate::num::interval::serialize_upper_end")]
    pub delay_margin: Option<f64>,
}

fn ser_gain_margin<S: serde::Serializer>(
    g: &(Option<f64>, Option<f64>),
    s: S,
) -> Result<S::Ok, S::Error> {
    use crate::freq::margins::{db_interval, factor_interval};
    use serde::ser::SerializeStruct;
    let mut st = s.serialize_struct("GainMargin", 2)?;
    st.serialize_field("factors", &factor_interval(g.0, g.1))?;
    st.serialize_field("db", &db_interval(g.0, g.1))?;
    st.end()
}

/// `C(jω)` of the loop's controller.
pub(crate) fn controller(lp: &PidLoop, kp: f64, ki: f64, kd: f64, s: Complex64) -> Complex64 {
    let tf = lp.filter_time(kp, kd);
    kp + ki / s + kd * s / (1.0 + tf * s)
}

/// Log-linear frequency grid `[10⁻³ω_s, ω_hi]`, steps resolving a phase of `ωτ` by π/24.
fn grid(ws: f64, tau: f64, w_hi: f64) -> Vec<f64> {
    let mut w = vec![];
    let mut x = 1e-3 * ws;
    let cap = if tau > 0.0 {
        std::f64::consts::PI / (24.0 * tau)
    } else {
        f64::INFINITY
    };
    while x < w_hi {
        w.push(x);
        x += (0.02 * x).min(cap);
    }
    w
}

fn loop_at(lp: &PidLoop, g: (f64, f64, f64), w: f64) -> Complex64 {
    let s = Complex64::new(0.0, w);
    controller(lp, g.0, g.1, g.2, s) * lp.h(s)
}

/// `Ms = max_ω 1/|1 + L(jω)|` on the grid, refined by golden section around the largest
/// sample (the loop must be stable for Ms to mean anything).
pub(crate) fn max_sensitivity(lp: &PidLoop, kp: f64, ki: f64, kd: f64) -> f64 {
    let ws = lp_scale(lp);
    let g = (kp, ki, kd);
    let ws_grid = grid(ws, lp.plant().delay(), 200.0 * ws);
    let f = |w: f64| 1.0 / (1.0 + loop_at(lp, g, w)).norm();
    let mut best = (0.0, 0usize);
    let vals: Vec<f64> = ws_grid.iter().map(|&w| f(w)).collect();
    for (i, &v) in vals.iter().enumerate() {
        if v > best.0 {
            best = (v, i);
        }
    }
    let i = best.1;
    let (mut a, mut b) = (
        ws_grid[i.saturating_sub(1)],
        ws_grid[(i + 1).min(ws_grid.len() - 1)],
    );
    let r = 0.5 * (5f64.sqrt() - 1.0);
    for _ in 0..40 {
        let c = b - r * (b - a);
        let d = a + r * (b - a);
        if f(c) > f(d) {
            b = d;
        } else {
            a = c;
        }
    }
    best.0.max(f(0.5 * (a + b)))
}

fn lp_scale(lp: &PidLoop) -> f64 {
    let mut w: f64 = 1e-2;
    for p in lp.plant().poles().unwrap_or_default() {
        w = w.max(p.norm());
    }
    if lp.plant().delay() > 0.0 {
        w = w.max(1.0 / lp.plant().delay());
    }
    w
}

/// Gain-margin interval, phase margin and delay margin (exact crossings of the delayed loop
/// on a fine grid, refined by bisection).
pub(crate) fn margins(lp: &PidLoop, kp: f64, ki: f64, kd: f64) -> LoopMargins {
    let ws = lp_scale(lp);
    let g = (kp, ki, kd);
    let w = grid(ws, lp.plant().delay(), 200.0 * ws);
    let l: Vec<Complex64> = w.iter().map(|&x| loop_at(lp, g, x)).collect();
    let bisect = |mut a: f64, mut b: f64, f: &dyn Fn(f64) -> f64| {
        let fa0 = f(a);
        for _ in 0..60 {
            let m = 0.5 * (a + b);
            if (f(m) > 0.0) == (fa0 > 0.0) {
                a = m;
            } else {
                b = m;
            }
        }
        0.5 * (a + b)
    };
    // Gain crossovers |L| = 1.
    let mag = |x: f64| loop_at(lp, g, x).norm() - 1.0;
    let mut pm: Option<(f64, f64)> = None;
    let mut dm: Option<f64> = None;
    for i in 1..w.len() {
        if (l[i - 1].norm() - 1.0) * (l[i].norm() - 1.0) < 0.0 {
            let wc = bisect(w[i - 1], w[i], &mag);
            let lc = loop_at(lp, g, wc);
            // Phase margin φ = arg L + π in (−π, π]; delay to instability φ mod 2π / ω.
            let phi = (lc.arg() + std::f64::consts::PI).rem_euclid(2.0 * std::f64::consts::PI);
            let deg = if phi > std::f64::consts::PI {
                (phi - 2.0 * std::f64::consts::PI).to_degrees()
            } else {
                phi.to_degrees()
            };
            if pm.is_none_or(|(d, _)| deg.abs() < d.abs()) {
                pm = Some((deg, wc));
            }
            let d = phi / wc;
            dm = Some(dm.map_or(d, |x: f64| x.min(d)));
        }
    }
    // Negative-real-axis crossings: Im L = 0 with Re L < 0; factor 1/|L|.
    let im = |x: f64| loop_at(lp, g, x).im;
    let (mut lo, mut hi): (Option<f64>, Option<f64>) = (None, None);
    for i in 1..w.len() {
        if l[i - 1].im * l[i].im < 0.0 {
            let wp = bisect(w[i - 1], w[i], &im);
            let lp_ = loop_at(lp, g, wp);
            if lp_.re < 0.0 {
                let f = 1.0 / lp_.norm();
                if f < 1.0 {
                    lo = Some(lo.map_or(f, |x: f64| x.max(f)));
                } else {
                    hi = Some(hi.map_or(f, |x: f64| x.min(f)));
                }
            }
        }
    }
    // ω = 0 without integral action: L(0) real.
    if ki == 0.0 {
        let l0 = lp.h(Complex64::new(0.0, 0.0)) * kp;
        if l0.re < 0.0 && l0.norm() > 0.0 {
            let f = 1.0 / l0.norm();
            if f < 1.0 {
                lo = Some(lo.map_or(f, |x: f64| x.max(f)));
            } else {
                hi = Some(hi.map_or(f, |x: f64| x.min(f)));
            }
        }
    }
    LoopMargins {
        gain_margin: (lo, hi),
        phase_margin_deg: pm.map(|p| p.0),
        crossover: pm.map(|p| p.1),
        delay_margin: dm,
    }
}
