//! The CSTR loop's basin limits in the report: the largest set-point and
//! feed-temperature steps for which the nonlinear loop converges
//! ([`crate::analysis::basin`]), with the runs just below and just above each limit.

use crate::analysis::basin::{BasinLimit, BasinOptions, basin_limit};
use crate::error::Result;
use crate::models::cstr::CstrInput;
use crate::report::figures::{Figure, ResponseOptions, ResponseRun, response_figure};
use crate::sim::model::{Loop, Signal};
use crate::sim::run::Sample;

/// One figure: its id, the figure, and its labelled runs (the CSV beside it).
pub type BasinFigure = (String, Figure, Vec<(String, Vec<Sample>)>);

/// Both limits of the CSTR loop.
#[derive(Debug, Clone, serde::Serialize)]
pub struct CstrBasin {
    /// Set-point step (C_A, lbmol/ft³).
    pub reference: BasinLimit,
    /// Feed-temperature step (T_f, °F).
    pub feed_temperature: BasinLimit,
    /// Horizon of every run.
    pub t_end: f64,
}

/// The limits of `lp` with [`BasinOptions::default`].
///
/// # Errors
/// As [`basin_limit`].
pub fn cstr_basin(lp: &Loop) -> Result<CstrBasin> {
    let opts = BasinOptions::default();
    Ok(CstrBasin {
        reference: basin_limit(lp, Signal::Reference, &opts)?,
        feed_temperature: basin_limit(lp, Signal::Reactor(CstrInput::Tf), &opts)?,
        t_end: opts.t_end,
    })
}

fn bracket(b: &BasinLimit, unit: &str) -> String {
    match b.fails {
        Some(f) => format!("{:.3e} {unit} (fails at {:.3e})", b.converges, f),
        None => format!("≥ {:.3e} {unit} (no failure found)", b.converges),
    }
}

impl CstrBasin {
    /// The claims-row text.
    pub fn describe(&self) -> String {
        format!(
            "converges (within ±2 % over the last quarter of {} h) for set-point steps up to {} and feed-temperature \
             steps up to {}; larger steps leave the basin of the operating point",
            self.t_end,
            bracket(&self.reference, "lbmol/ft³"),
            bracket(&self.feed_temperature, "°F")
        )
    }

    /// The runs just below and just above each limit, one figure per input.
    ///
    /// # Errors
    /// Figure rendering.
    pub fn figures(&self) -> Result<Vec<BasinFigure>> {
        let mut out = Vec::new();
        for (id, b, what) in [
            ("cstr_basin_reference", &self.reference, "set-point step"),
            (
                "cstr_basin_tf",
                &self.feed_temperature,
                "feed-temperature step",
            ),
        ] {
            let below = format!("{what} {:.3e} (converges)", b.converges);
            let above = b.fails.map(|f| format!("{what} {f:.3e} (does not)"));
            let mut runs = vec![ResponseRun {
                label: &below,
                samples: &b.below.result.samples,
            }];
            if let (Some(l), Some(r)) = (&above, &b.above) {
                runs.push(ResponseRun {
                    label: l,
                    samples: &r.result.samples,
                });
            }
            let opts = ResponseOptions {
                title: format!("Nonlinear CSTR: just below and just above the largest {what}"),
                t_label: "t [h]".into(),
                y_label: "C_A − C_A,ss [lbmol/ft³]".into(),
                u_label: "T_jf − T_jf,ss [°F]".into(),
                ..ResponseOptions::default()
            };
            let fig = response_figure(&runs, &opts)?;
            let data = runs
                .iter()
                .map(|r| (r.label.to_string(), r.samples.to_vec()))
                .collect();
            out.push((id.to_string(), fig, data));
        }
        Ok(out)
    }
}
