//! The controller options of the frequency commands (`margins`, `roots`, `bode`, `locus`,
//! `plot nyquist`): a static gain, a PID or any rational C(s), one of them. The library builds
//! and validates the loop (`design::feedback`); this only reads the flags.

use anyhow::{Result, bail};
use clap::Args;
use delaystab::design::feedback::{Feedback, LoopTransfer};
use delaystab::design::pid::Pid;
use delaystab::lti::Plant;

#[derive(Args, Debug, Clone, Default)]
pub struct LoopArgs {
    /// Static feedback gain k (u = r − k·y).
    #[arg(long, allow_hyphen_values = true)]
    pub gain: Option<f64>,
    /// PID proportional gain (u = r − C(s)y, C = kp + ki/s + kd·s/(1 + T_f s)).
    #[arg(long, allow_hyphen_values = true, conflicts_with_all = ["gain", "controller"])]
    pub kp: Option<f64>,
    /// PID integral gain (default 0).
    #[arg(long, allow_hyphen_values = true, requires = "kp")]
    pub ki: Option<f64>,
    /// PID derivative gain (default 0).
    #[arg(long, allow_hyphen_values = true, requires = "kp")]
    pub kd: Option<f64>,
    /// PID derivative filter divisor N (T_f = kd/(kp·N)); needed on a plant of relative degree 1.
    #[arg(long, requires = "kd")]
    pub filter: Option<f64>,
    /// Any proper rational controller C(s) as an expression, e.g. "2*(s+1)/(0.1*s+1)".
    #[arg(long, value_name = "C(s)", conflicts_with = "gain")]
    pub controller: Option<String>,
}

impl LoopArgs {
    /// The controller the flags name, or `default` (the command's default gain) when none.
    pub fn feedback(&self, default: Option<f64>) -> Result<Feedback> {
        if let Some(kp) = self.kp {
            let mut pid = Pid::new(kp, self.ki.unwrap_or(0.0), self.kd.unwrap_or(0.0))?;
            if let Some(n) = self.filter {
                pid = pid.with_filter(n)?;
            }
            return Ok(Feedback::Pid(pid));
        }
        if let Some(c) = &self.controller {
            let (num, den) = delaystab::lti::parse::parse_controller(c)?;
            return Ok(Feedback::Rational { num, den });
        }
        match self.gain.or(default) {
            Some(k) => Ok(Feedback::Gain(k)),
            None => bail!(delaystab::Error::invalid_input(
                "--gain",
                "give the controller: --gain K, --kp KP [--ki KI] [--kd KD [--filter N]], or \
                 --controller \"C(s)\""
            )),
        }
    }

    /// The loop with `p`: a static gain checked as the command line always did, any other
    /// controller by the library.
    pub fn loop_transfer(
        &self,
        p: &Plant,
        default: Option<f64>,
    ) -> Result<(Feedback, LoopTransfer)> {
        let fb = self.feedback(default)?;
        if let Feedback::Gain(k) = fb {
            crate::cli::check_gain(p, k)?;
        }
        let lt = fb.loop_transfer(p)?;
        Ok((fb, lt))
    }
}

/// How a controller is named in a report's first line.
pub fn describe(fb: &Feedback) -> String {
    match fb {
        Feedback::Gain(k) => format!("the static loop, k = {}", delaystab::poly::fmt_real(*k)),
        Feedback::Pid(p) => {
            let mut s = format!(
                "the PID loop, kp = {}, ki = {}, kd = {}",
                delaystab::poly::fmt_real(p.kp),
                delaystab::poly::fmt_real(p.ki),
                delaystab::poly::fmt_real(p.kd)
            );
            if let Some(n) = p.filter_n {
                s.push_str(&format!(", N = {}", delaystab::poly::fmt_real(n)));
            }
            s
        }
        Feedback::Rational { num, den } => {
            format!("the loop with C(s) = ({num})/({den})")
        }
    }
}

/// The controller as JSON (added to a command's JSON for a loop other than a static gain).
pub fn controller_json(fb: &Feedback) -> serde_json::Value {
    match fb {
        Feedback::Gain(k) => serde_json::json!({"kind": "gain", "k": k}),
        Feedback::Pid(p) => serde_json::json!({
            "kind": "pid", "kp": p.kp, "ki": p.ki, "kd": p.kd, "filter": p.filter_n,
        }),
        Feedback::Rational { num, den } => serde_json::json!({
            "kind": "rational",
            "num": num.coeffs().iter().rev().collect::<Vec<_>>(),
            "den": den.coeffs().iter().rev().collect::<Vec<_>>(),
        }),
    }
}

/// A command's pretty JSON `text`, with a `"controller"` key last for a loop other than a static gain
/// (a static loop's JSON is unchanged).
pub fn with_controller(text: String, fb: &Feedback) -> Result<String> {
    if matches!(fb, Feedback::Gain(_)) {
        return Ok(text);
    }
    let body = text
        .trim_end()
        .strip_suffix('}')
        .unwrap_or(&text)
        .trim_end();
    let c = serde_json::to_string_pretty(&controller_json(fb))?.replace('\n', "\n  ");
    Ok(format!("{body},\n  \"controller\": {c}\n}}"))
}
