//! The JSON answers of the designer's API: one struct per panel (docs/json.md shapes).

use crate::input::Pole;
use crate::json::{Complex, Interval};
use serde::Serialize;

/// What depends on the plant only: cached by the server, sent once per plant change.
#[derive(Debug, Clone, Serialize)]
pub struct PlantView {
    /// The plant as a re-parseable expression.
    pub expression: String,
    /// Readable form (display only).
    pub pretty: String,
    /// Plant summary (poles, zeros, DC gain, order, delay).
    pub summary: delaystab::stability::gains::PlantSummary,
    /// Some static gain stabilises it (exact).
    pub stabilizable: bool,
    /// The exact stabilising gain set at the plant's delay.
    pub stabilizing_gains: Vec<Interval>,
    /// The D-subdivision verdict was confirmed by the spectral method.
    pub confirmed: bool,
    /// Slider range of the gain.
    pub gain_window: Interval,
    /// Slider range of the delays.
    pub delay_window: Interval,
    /// The (τ, k) stability chart of the plant with its delay varied.
    pub chart: ChartView,
    /// Poles proposed for F: −1, −3, −5, … (one per state).
    pub default_poles: Vec<Pole>,
    /// A gain inside the stabilising set (its midpoint), if any.
    pub suggested_gain: Option<f64>,
    /// The library's best gain (smallest spectral abscissa over the exact set, as
    /// `delaystab analyze`): the page re-seeds k there when a new plant leaves k outside the set.
    pub best_gain: Option<delaystab::stability::gains::BestGain>,
    /// The horizon simulated when none is given.
    pub default_horizon: f64,
}

/// The (τ, k) chart as drawn by the page.
#[derive(Debug, Clone, Serialize)]
pub struct ChartView {
    /// Delay range.
    pub tau_range: Interval,
    /// Gain range.
    pub k_range: Interval,
    /// Columns (along τ).
    pub nx: usize,
    /// Rows (along k).
    pub ny: usize,
    /// Row-major stable cells as a string of `0`/`1` (cell `(i, j)` at `j·nx + i`).
    pub stable: String,
    /// D-subdivision curves, each a polyline of `[τ, k]`.
    pub boundaries: Vec<Vec<[f64; 2]>>,
    /// The paper's delay bound (Lemma 1/2), if the plant is in its class.
    pub paper_tau_bound: Option<f64>,
}

/// The verdict line.
#[derive(Debug, Clone, Serialize)]
pub struct Verdict {
    /// Spectral abscissa < 0.
    pub stable: bool,
    /// Largest real part of the closed loop's characteristic roots.
    pub spectral_abscissa: f64,
    /// Roots with `Re s > 0` among those found.
    pub rhp_roots: usize,
    /// What the verdict is computed from.
    pub basis: &'static str,
}

/// Gain, phase and delay margins of the loop.
#[derive(Debug, Clone, Serialize)]
pub struct MarginsView {
    /// Factors on the loop gain keeping it stable (`null` when unstable).
    pub gain_margin: Option<Interval>,
    /// `20·log10` of the factor interval's ends.
    pub gain_margin_db: Option<Interval>,
    /// Smallest phase margin over the gain crossovers, degrees (static loops only).
    pub phase_margin_deg: Option<f64>,
    /// Its crossover frequency.
    pub omega: Option<f64>,
    /// Extra true delay keeping the loop stable (`"inf"` when any).
    pub delay_margin: Option<serde_json::Value>,
    /// The certified peak sensitivity Ms (static loops; `null` otherwise or when unstable).
    pub ms: Option<f64>,
    /// Which loop the margins are of.
    pub basis: &'static str,
}

/// The Nyquist curve of `k·G(jω)e^(−jωτ)`, drawn by the page as `k` times the unit-gain
/// curve, which depends on the plant and delay alone and is sent only when the page lacks it.
#[derive(Debug, Clone, Serialize)]
pub struct NyquistView {
    /// Which loop: `static` (u = −k·y) or `injection` (the predictor's error loop, τ̂).
    pub basis: &'static str,
    /// The gain k.
    pub k: f64,
    /// The delay in the curve.
    pub delay: f64,
    /// Identifies the unit-gain curve (the page sends it back as `nyquist_key`).
    pub key: String,
    /// `G(jω)e^(−jωτ)` as `[Re, Im]` at log-spaced ω (`null` when the request's
    /// `nyquist_key` is `key`: the page holds it).
    pub unit_points: Option<Vec<[f64; 2]>>,
}

/// A part of the answer the numerical methods could not decide (the page shows the reason in
/// place of a verdict).
#[derive(Debug, Clone, Serialize)]
pub struct Undecided {
    /// `spectrum`, `gain_set` or `agreement` (the gain set and the spectrum disagree).
    pub part: &'static str,
    /// The library's message.
    pub reason: String,
}

impl Undecided {
    pub(crate) fn new(part: &'static str, e: &delaystab::Error) -> Undecided {
        Undecided {
            part,
            reason: e.to_string(),
        }
    }
}

/// The sampled response: a unit reference step at t = 0 and the disturbance at half the horizon.
#[derive(Debug, Clone, Serialize)]
pub struct ResponseView {
    /// Identifies the time grid and the reference (they do not depend on the gains).
    pub grid_key: String,
    /// Time (`null` when the request's `grid_key` is `grid_key`: the page holds it).
    pub t: Option<Vec<f64>>,
    /// Reference (`null` as `t`).
    pub r: Option<Vec<f64>>,
    /// Output.
    pub y: Vec<f64>,
    /// Predictor output ŷ (predictor loops only).
    pub y_hat: Option<Vec<f64>>,
    /// Peak, settling time, IAE, ...
    pub summary: delaystab::sim::run::ResponseSummary,
    /// Time of the disturbance step (`null` without one).
    pub disturbance_at: Option<f64>,
}

/// One slider move's answer: every panel.
#[derive(Debug, Clone, Serialize)]
pub struct Evaluation {
    /// The request's sequence number.
    pub seq: Option<u64>,
    /// The plant as evaluated (the page checks it against its cached view).
    pub expression: String,
    /// Stable or not, from the exact spectrum of exactly the loop simulated; `null` when a
    /// part is undecided (see `undecided`).
    pub verdict: Option<Verdict>,
    /// What the numerical methods could not decide (empty when the verdict stands).
    pub undecided: Vec<Undecided>,
    /// Rightmost roots of the closed loop.
    pub roots: Vec<Complex>,
    /// Nyquist curve (loops with a static gain k only).
    pub nyquist: Option<NyquistView>,
    /// Step and disturbance response (`null` when the integrator failed, e.g. an unstable
    /// loop overflowing before the horizon: see `response_error`).
    pub response: Option<ResponseView>,
    /// Why the response is missing.
    pub response_error: Option<String>,
    /// The true delay τ.
    pub delay: f64,
    /// The exact stabilising set of the gain slider's k (static loop at τ, or the predictor's
    /// injection loop at τ̂); empty for the PID alone.
    pub gain_set: Vec<Interval>,
    /// The delay at which `gain_set` holds.
    pub gain_set_delay: Option<f64>,
    /// The point on the (τ, k) chart.
    pub chart_point: Option<[f64; 2]>,
    /// Predictor: F (`feedback_gain`) and N̄ (`reference_gain`).
    pub feedback_gain: Option<Vec<f64>>,
    /// Predictor: N̄.
    pub reference_gain: Option<f64>,
    /// The (ki, kd) region panel with the current point (PID loops only).
    pub pid_region: Option<crate::pid::PidRegionPanel>,
    /// Server work by part, microseconds.
    pub timings_us: Vec<(String, u64)>,
}

/// The second, slower half of a slider move: the exact range of true delays the design
/// tolerates (a scan of the spectral abscissa with Newton-refined boundaries), and for loops
/// other than the static gain the gain and delay margins from the same kind of scan. The page
/// asks for it after each [`evaluate`] answer, so the panels never wait for it.
#[derive(Debug, Clone, Serialize)]
pub struct Robustness {
    /// The request's sequence number.
    pub seq: Option<u64>,
    /// Stable intervals of the true delay (design fixed).
    pub delay_intervals: Vec<Interval>,
    /// The stable interval containing τ (`null` when unstable at τ).
    pub delay_range: Option<Interval>,
    /// The searched delay range.
    pub delay_scan: Interval,
    /// The loop is provably unstable for every true delay above this.
    pub unstable_beyond: Option<f64>,
    /// Margins from the scans (gain factor on the plant, extra true delay).
    pub margins: MarginsView,
    /// Server work by part, microseconds.
    pub timings_us: Vec<(String, u64)>,
}
