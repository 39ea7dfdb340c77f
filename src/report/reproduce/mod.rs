//! `delaystab reproduce`: every number and figure of the paper, regenerated from the built-in
//! example and checked.
//!
//! The report is a table with one row per claim of the paper — its value, the value computed
//! here, and a verdict — followed by the figures, the errata (`../shared/paper/ERRATA.md`) and
//! what the exact tools add. Everything is computed on the spot; nothing here is a stored
//! result. Choices the paper leaves open (reference scaling, initial conditions, directions of
//! the uncertainties; ERRATA 8–9) are stated in the report where they are made.

mod beyond;
mod conditions;
mod pid;
mod reactor;
mod responses;

use crate::analysis::robust::RobustnessReport;
use crate::error::{Error, Result};
use crate::freq::margins::Margins;
use crate::lti::{Plant, parse_plant};
use crate::report::cstr::PaperComparison;
use crate::report::figures::Figure;
use crate::sim::model::Loop;
use crate::sim::run::RunReport;
use crate::sim::run::{LoopRun, Sample};
use crate::stability::gains::analyze;
use crate::stability::gains::{BestGain, GainInterval};
use crate::stability::region::RegionSummary;
use std::path::Path;

use beyond::{beyond, region, robustness};
use conditions::{conditions, design, nyquist};
use pid::pid;
use reactor::cstr;
use responses::responses;

/// The paper's CSTR transfer function (Section 4), delay-free part.
pub const PAPER_TRANSFER: &str = "0.0646/((s-1.1772)*(s^2+10.51*s+29.26))";
/// The paper's measurement delay (Section 4).
pub const PAPER_DELAY: f64 = 0.25;
/// The paper's predictor gain (Section 4).
pub const PAPER_K: f64 = 600.0;
/// The paper's F for poles {−1, −3, −5} (Section 4).
pub const PAPER_F: [f64; 3] = [-3.33, -5.88, 40.43];

/// The Fig. 6 and Fig. 7 scenarios shipped in `examples/`.
pub const FIG6_NOMINAL: &str = include_str!("../../../examples/fig6_nominal.toml");
/// Fig. 6 with 12 % delay uncertainty.
pub const FIG6_DELAY12: &str = include_str!("../../../examples/fig6_delay12.toml");
/// Fig. 7: the paper's PID around the predictor–controller.
pub const FIG7_PID_PREDICTOR: &str = include_str!("../../../examples/fig7_pid_predictor.toml");
/// Fig. 7: See et al.'s PID around the predictor–controller.
pub const FIG7_SEE_PREDICTOR: &str = include_str!("../../../examples/fig7_see_predictor.toml");
/// The nonlinear CSTR under the predictor designed on its linearisation.
pub const CSTR_PREDICTOR: &str = include_str!("../../../examples/cstr_predictor.toml");
/// Fig. 7: See et al.'s PID alone.
pub const FIG7_SEE_ALONE: &str = include_str!("../../../examples/fig7_see_pid_alone.toml");

/// How a claim of the paper fares.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Verdict {
    /// Reproduced within the paper's printed precision.
    Holds,
    /// Reproduced once a known erratum is corrected.
    HoldsWithCorrection,
    /// The exact answer differs; the difference is explained.
    Differs,
    /// Cannot be reproduced from what the paper states; why is explained.
    NotReproducible,
    /// Not in the paper: what the exact tools add.
    Beyond,
}

impl Verdict {
    pub(crate) fn label(self) -> &'static str {
        match self {
            Verdict::Holds => "holds",
            Verdict::HoldsWithCorrection => "holds (with erratum)",
            Verdict::Differs => "differs (explained)",
            Verdict::NotReproducible => "not reproducible",
            Verdict::Beyond => "beyond the paper",
        }
    }
}

/// One row of the claims table.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Claim {
    /// Short identifier (`tau_bound`, `corollary1`, ...).
    pub id: String,
    /// What the paper claims (where).
    pub claim: String,
    /// The paper's value as printed.
    pub paper: String,
    /// The value computed here.
    pub computed: String,
    /// Verdict.
    pub verdict: Verdict,
    /// Explanation of any difference, or how the value was checked.
    pub note: String,
}

/// A figure written by the report.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct FigureFile {
    /// Figure id, e.g. `fig4`.
    pub id: String,
    /// The SVG file name.
    pub svg: String,
    /// The CSV data file name.
    pub csv: String,
    /// Caption.
    pub caption: String,
}

/// What `reproduce` computed, typed: `summary.json` is its serialization.
#[derive(Debug, Clone, serde::Serialize)]
pub struct ReproduceData {
    /// One row per claim.
    pub claims: Vec<Claim>,
    /// The figures.
    pub figures: Vec<FigureFile>,
    /// Key numbers (machine-readable). In `summary.json` every object's keys are sorted
    /// (the file's documented shape), so they are written through `serde_json::Value`.
    #[serde(serialize_with = "sorted_keys")]
    pub numbers: ReproduceNumbers,
}

/// The key numbers of the report, one field per key of `summary.json`'s `numbers` (each
/// `None` only until its section has run; [`compute`] fills them all, `best_gain` when the
/// plant has one).
#[derive(Debug, Clone, Default, serde::Serialize)]
pub struct ReproduceNumbers {
    /// F placing {−1, −3, −5} in each realization (by name).
    #[serde(rename = "F_by_realization", skip_serializing_if = "Option::is_none")]
    pub f_by_realization: Option<std::collections::BTreeMap<String, Vec<f64>>>,
    /// F placing {−1, −2, −3} in MATLAB's `tf2ss` coordinates.
    #[serde(rename = "F_tf2ss_poles_123", skip_serializing_if = "Option::is_none")]
    pub f_tf2ss_poles_123: Option<Vec<f64>>,
    /// The best static gain of the paper's plant.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub best_gain: Option<BestGain>,
    /// Corollary 1's `(k₁, k₂)` (with α).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub corollary1: Option<[f64; 2]>,
    /// Corollary 1's ω_c2.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub corollary1_omega_c2: Option<f64>,
    /// The CSTR model against the paper's printed plant.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub cstr: Option<PaperComparison>,
    /// The nonlinear CSTR under the predictor–controller.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub cstr_predictor: Option<RunReport>,
    /// Basin limits of the nonlinear reactor loop (largest converging steps).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub cstr_basin: Option<crate::report::basin::CstrBasin>,
    /// The exact stabilizing gain set of the paper's plant.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub exact_stabilizing_gains: Option<Vec<GainInterval>>,
    /// Fig. 5: the measured decay rate of the prediction error.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub fig5_decay_rate: Option<f64>,
    /// Fig. 5: the static loop's spectral abscissa.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub fig5_spectral_abscissa: Option<f64>,
    /// Fig. 6: stable ±16 % corners (of 16).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub fig6_corners_stable: Option<usize>,
    /// Fig. 6 with the delay 12 % short.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub fig6_delay_minus12: Option<RunReport>,
    /// Fig. 6 with the delay 12 % long.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub fig6_delay_plus12: Option<RunReport>,
    /// Fig. 6, nominal.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub fig6_nominal: Option<RunReport>,
    /// Fig. 6: stable single ±16 % variations (of 8).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub fig6_single_variations_stable: Option<usize>,
    /// Fig. 7: the predictor with the outer PID.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub fig7_pid_predictor: Option<RunReport>,
    /// Fig. 7: See's PID alone.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub fig7_see_alone: Option<RunReport>,
    /// Fig. 7: See's predictor.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub fig7_see_predictor: Option<RunReport>,
    /// Margins of the static loop at k = 600.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub margins_k600: Option<Margins>,
    /// Lemma 2 against the exact region.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub region_summary: Option<RegionSummary>,
    /// Exact delay, pole and gain mismatch of the Fig. 6 design.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub robustness: Option<RobustnessReport>,
    /// Lemma 2's delay bound `1/a − 2ζ/ω_n`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub tau_bound: Option<f64>,
    /// Spectral abscissa of the paper's PID (108, 0.3, 0.8) around the predictor.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub pid_paper_abscissa: Option<f64>,
    /// Spectral abscissa of the tuned PID around the same predictor.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub pid_tuned_abscissa: Option<f64>,
    /// Spectral abscissa of the tuned predictor.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub predictor_tuned_abscissa: Option<f64>,
}

/// Serializes through `serde_json::Value`, whose objects keep their keys sorted (as
/// `summary.json` always had them); NaN becomes `null`.
fn sorted_keys<T: serde::Serialize, S: serde::Serializer>(
    v: &T,
    s: S,
) -> std::result::Result<S::Ok, S::Error> {
    serde::Serialize::serialize(
        &serde_json::to_value(v).unwrap_or(serde_json::Value::Null),
        s,
    )
}

/// A figure of the report, computed and not yet written: its file names and caption, the
/// figure and its CSV data.
#[derive(Debug, Clone)]
pub struct FigureOutput {
    /// Names and caption (as listed in `summary.json`).
    pub file: FigureFile,
    /// The figure (drawn to SVG by [`render`]).
    pub figure: Figure,
    /// The CSV data file's text.
    pub csv: String,
}

/// A section of `index.html`: its title and HTML body.
#[derive(Debug, Clone)]
pub struct Section {
    /// Title.
    pub title: String,
    /// HTML body (figures referenced by file name).
    pub html: String,
}

/// Everything `reproduce` writes, computed and not yet written ([`compute`] → [`render`]).
#[derive(Debug, Clone)]
pub struct Reproduction {
    /// The typed data (`summary.json`).
    pub data: ReproduceData,
    /// The figures, in order (their files are listed in `data.figures`).
    pub figures: Vec<FigureOutput>,
    /// The report's sections.
    pub sections: Vec<Section>,
}

struct Builder {
    claims: Vec<Claim>,
    figures: Vec<FigureOutput>,
    sections: Vec<Section>,
    numbers: ReproduceNumbers,
}

pub use crate::report::html::esc;

fn g(x: f64) -> String {
    if x == 0.0 || (x.abs() >= 1e-3 && x.abs() < 1e5) {
        let s = format!("{x:.6}");
        let s = s.trim_end_matches('0').trim_end_matches('.').to_string();
        if s == "-0" { "0".into() } else { s }
    } else {
        format!("{x:.4e}")
    }
}

impl Builder {
    fn claim(
        &mut self,
        id: &str,
        claim: &str,
        paper: &str,
        computed: String,
        verdict: Verdict,
        note: String,
    ) {
        self.claims.push(Claim {
            id: id.into(),
            claim: claim.into(),
            paper: paper.into(),
            computed,
            verdict,
            note,
        });
    }

    /// Keeps a figure (SVG + CSV, written by [`render`]) and returns the HTML that shows it.
    fn figure(&mut self, id: &str, fig: &Figure, csv: String) -> Result<String> {
        let svg_name = format!("{id}.svg");
        let csv_name = format!("{id}.csv");
        self.figures.push(FigureOutput {
            file: FigureFile {
                id: id.into(),
                svg: svg_name.clone(),
                csv: csv_name.clone(),
                caption: fig.caption.clone(),
            },
            figure: fig.clone(),
            csv,
        });
        Ok(crate::report::html::figure(
            id,
            &svg_name,
            &csv_name,
            &fig.caption,
        ))
    }

    fn section(&mut self, title: &str, html: String) {
        self.sections.push(Section {
            title: title.into(),
            html,
        });
    }
}

fn samples_csv(runs: &[(&str, &[Sample])]) -> String {
    crate::report::csv::runs(runs)
}

/// One of the shipped scenarios as a loop.
fn shipped(text: &str) -> Result<Loop> {
    Loop::from_toml_str(text)
}

fn paper_plant() -> Result<Plant> {
    parse_plant(PAPER_TRANSFER)?.with_delay(PAPER_DELAY)
}

/// Regenerates the paper into `dir`: `index.html`, one SVG and one CSV per figure, and
/// `summary.json` ([`compute`], then [`render`]).
///
/// # Errors
/// [`Error::Io`] when `dir` cannot be written; numerical failures of any step.
pub fn reproduce(dir: &Path) -> Result<ReproduceData> {
    std::fs::create_dir_all(dir).map_err(|e| Error::io(dir, e))?;
    let r = compute()?;
    render(&r, dir)?;
    Ok(r.data)
}

/// Computes every claim, number and figure of the report (no file is written).
///
/// # Errors
/// Numerical failures of any step.
pub fn compute() -> Result<Reproduction> {
    let mut b = Builder {
        claims: Vec::new(),
        figures: Vec::new(),
        sections: Vec::new(),
        numbers: ReproduceNumbers::default(),
    };
    let plant = paper_plant()?;
    let analysis = analyze(&plant)?;
    conditions(&mut b, &plant, &analysis)?;
    nyquist(&mut b, &plant)?;
    design(&mut b, &plant)?;
    responses(&mut b, &plant)?;
    beyond(&mut b, &plant, &analysis)?;
    robustness(&mut b)?;
    region(&mut b)?;
    cstr(&mut b)?;
    pid(&mut b)?;
    Ok(Reproduction {
        data: ReproduceData {
            claims: b.claims,
            figures: b.figures.iter().map(|f| f.file.clone()).collect(),
            numbers: b.numbers,
        },
        figures: b.figures,
        sections: b.sections,
    })
}

/// Writes a computed report into `dir` (which must exist): each figure's SVG and CSV,
/// `summary.json` and `index.html`.
///
/// # Errors
/// [`Error::Io`] when a file cannot be written; drawing errors of [`crate::plot`].
pub fn render(r: &Reproduction, dir: &Path) -> Result<()> {
    let write = |name: &str, text: &str| {
        let path = dir.join(name);
        std::fs::write(&path, text).map_err(|e| Error::io(&path, e))
    };
    for f in &r.figures {
        write(&f.file.svg, &f.figure.svg()?)?;
        write(&f.file.csv, &f.csv)?;
    }
    let json = serde_json::to_string_pretty(&r.data)
        .map_err(|e| Error::io(dir.join("summary.json"), e.into()))?;
    write("summary.json", &json)?;
    write("index.html", &html(r))
}

fn run(text: &str) -> Result<LoopRun> {
    shipped(text)?.run()
}

fn html(r: &Reproduction) -> String {
    let sections: Vec<(&str, &str)> = r
        .sections
        .iter()
        .map(|s| (s.title.as_str(), s.html.as_str()))
        .collect();
    crate::report::html::page(&r.data.claims, &sections)
}
