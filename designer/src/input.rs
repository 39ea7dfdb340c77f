//! What the page sends: a plant and a design, deserialised strictly (`deny_unknown_fields`)
//! and bounded by the caps below before any library call.

use serde::Deserialize;

/// Longest plant text accepted (characters).
pub const MAX_PLANT_TEXT: usize = 400;
/// Highest plant order accepted (denominator degree).
pub const MAX_ORDER: usize = 8;
/// Longest simulated horizon, in multiples of the plant's time scale (see `engine`).
pub const MAX_HORIZON: f64 = 10_000.0;
/// Largest absolute value of any parameter (gains, poles, delays).
pub const MAX_MAGNITUDE: f64 = 1e9;

/// How the plant text is read: as an expression or one of the paper's parametric forms
/// (exactly as the CLI's `PLANT`, `--first-order` and `--third-order`).
#[derive(Debug, Clone, Copy, Deserialize, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum PlantForm {
    /// `0.0646/((s-1.1772)*(s^2+10.51*s+29.26))*exp(-0.25*s)`.
    Expression,
    /// `ALPHA,A,TAU`: α/(s−a)·e^(−τs), the paper's eq. (5).
    FirstOrder,
    /// `ALPHA,A,ZETA,WN,TAU`: the paper's eq. (9).
    ThirdOrder,
}

/// The plant field.
#[derive(Debug, Clone, Deserialize, PartialEq, serde::Serialize)]
#[serde(deny_unknown_fields)]
pub struct PlantInput {
    /// How `text` is read.
    pub form: PlantForm,
    /// The text as typed.
    pub text: String,
}

/// The controller structures of the picker.
#[derive(Debug, Clone, Copy, Deserialize, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum ControllerKind {
    /// u = r − k·y.
    Static,
    /// The predictor–controller of the paper's Fig. 2 (k, poles of F, τ̂).
    Predictor,
    /// u = PID(r − y).
    Pid,
    /// The PID as the outer loop of the predictor–controller.
    PidPredictor,
}

impl ControllerKind {
    /// Has the predictor (k, poles, τ̂).
    pub fn has_predictor(self) -> bool {
        matches!(
            self,
            ControllerKind::Predictor | ControllerKind::PidPredictor
        )
    }
    /// Has a PID (kp, ki, kd).
    pub fn has_pid(self) -> bool {
        matches!(self, ControllerKind::Pid | ControllerKind::PidPredictor)
    }
}

/// A closed-loop pole `re + j·im` placed by F; a complex pole needs its conjugate in the list.
#[derive(Debug, Clone, Copy, Deserialize, PartialEq, serde::Serialize)]
#[serde(deny_unknown_fields)]
pub struct Pole {
    /// Real part.
    pub re: f64,
    /// Imaginary part.
    #[serde(default)]
    pub im: f64,
}

/// Parallel PID gains `kp + ki/s + kd·s`.
#[derive(Debug, Clone, Copy, Deserialize, PartialEq, serde::Serialize)]
#[serde(deny_unknown_fields)]
pub struct PidGains {
    /// Proportional gain.
    pub kp: f64,
    /// Integral gain.
    #[serde(default)]
    pub ki: f64,
    /// Derivative gain.
    #[serde(default)]
    pub kd: f64,
}

/// The controller picker and its parameters.
#[derive(Debug, Clone, Deserialize, PartialEq, serde::Serialize)]
#[serde(deny_unknown_fields)]
pub struct ControllerInput {
    /// Which structure.
    pub kind: ControllerKind,
    /// Static gain k, or the predictor's injection gain k (ignored by the PID alone).
    #[serde(default)]
    pub gain: f64,
    /// Predictor: the poles placed by F (as many as the plant's order).
    #[serde(default)]
    pub poles: Vec<Pole>,
    /// Predictor: the model delay τ̂ (default: the plant's delay).
    #[serde(default)]
    pub model_delay: Option<f64>,
    /// PID gains (PID alone, PID around the predictor).
    #[serde(default)]
    pub pid: Option<PidGains>,
}

/// One evaluation request: the whole design.
#[derive(Debug, Clone, Deserialize, PartialEq, serde::Serialize)]
#[serde(deny_unknown_fields)]
pub struct DesignInput {
    /// The plant field (its delay is the nominal one).
    pub plant: PlantInput,
    /// The controller.
    pub controller: ControllerInput,
    /// The true delay τ of the simulated plant (default: the plant's own).
    #[serde(default)]
    pub delay: Option<f64>,
    /// Simulated horizon (default: automatic from the plant's time scale).
    #[serde(default)]
    pub horizon: Option<f64>,
    /// Size of the disturbance step added to the plant input at half the horizon.
    #[serde(default)]
    pub disturbance: Option<f64>,
    /// The page's sequence number, echoed back so that stale answers can be dropped.
    #[serde(default)]
    pub seq: Option<u64>,
    /// The key of the unit-gain Nyquist curve the page already holds
    /// ([`crate::engine::NyquistView::key`]): the answer then omits the curve's points.
    #[serde(default)]
    pub nyquist_key: Option<String>,
    /// The key of the response's time grid and reference the page already holds
    /// ([`crate::engine::ResponseView::grid_key`]): the answer then omits them.
    #[serde(default)]
    pub grid_key: Option<String>,
}
