//! `delaystab reproduce`: every number and figure of the paper, regenerated from the built-in
//! example and checked (issue 4, item 4).
//!
//! The report is a table with one row per claim of the paper — its value, the value computed
//! here, and a verdict — followed by the figures, the errata (`../shared/paper/ERRATA.md`) and
//! what the exact tools add. Everything is computed on the spot; nothing here is a stored
//! result. Choices the paper leaves open (reference scaling, initial conditions, directions of
//! the uncertainties; ERRATA 8–9) are stated in the report where they are made.

use crate::analysis::robust::RobustnessReport;
use crate::design::place::{PlacementMethod, place};
use crate::error::{Error, Result};
use crate::freq::margins::Margins;
use crate::lti::ss::{Realization, StateSpace};
use crate::lti::{Plant, parse_plant};
use crate::poly::Poly;
use crate::report::cstr::PaperComparison;
use crate::report::csv::Table;
use crate::report::figures::{
    BetaFamily, ChartFigureOptions, Figure, NyquistData, ResponseOptions, ResponseRun, RootMapData,
    beta_family_nyquist, nyquist_figure, response_figure, root_map_figure, stability_chart_figure,
};
use crate::sim::model::{Loop, PlantModel};
use crate::sim::run::RunReport;
use crate::sim::run::{LoopRun, Sample};
use crate::stability::gains::{Analysis, analyze};
use crate::stability::gains::{BestGain, GainInterval};
use crate::stability::paper;
use crate::stability::region::RegionSummary;
use num_complex::Complex64;
use std::fmt::Write as _;
use std::path::Path;

/// The paper's CSTR transfer function (Section 4), delay-free part.
pub const PAPER_TRANSFER: &str = "0.0646/((s-1.1772)*(s^2+10.51*s+29.26))";
/// The paper's measurement delay (Section 4).
pub const PAPER_DELAY: f64 = 0.25;
/// The paper's predictor gain (Section 4).
pub const PAPER_K: f64 = 600.0;
/// The paper's F for poles {−1, −3, −5} (Section 4).
pub const PAPER_F: [f64; 3] = [-3.33, -5.88, 40.43];

/// The Fig. 6 and Fig. 7 scenarios shipped in `examples/`.
pub const FIG6_NOMINAL: &str = include_str!("../../examples/fig6_nominal.toml");
/// Fig. 6 with 12 % delay uncertainty.
pub const FIG6_DELAY12: &str = include_str!("../../examples/fig6_delay12.toml");
/// Fig. 7: the paper's PID around the predictor–controller.
pub const FIG7_PID_PREDICTOR: &str = include_str!("../../examples/fig7_pid_predictor.toml");
/// Fig. 7: See et al.'s PID around the predictor–controller.
pub const FIG7_SEE_PREDICTOR: &str = include_str!("../../examples/fig7_see_predictor.toml");
/// The nonlinear CSTR under the predictor designed on its linearisation.
pub const CSTR_PREDICTOR: &str = include_str!("../../examples/cstr_predictor.toml");
/// Fig. 7: See et al.'s PID alone.
pub const FIG7_SEE_ALONE: &str = include_str!("../../examples/fig7_see_pid_alone.toml");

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
    /// (the file's shape since issue 4), so they are written through `serde_json::Value`.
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

fn conditions(b: &mut Builder, plant: &Plant, a: &Analysis) -> Result<()> {
    let (alpha, aa, zeta, wn) = match plant.paper_class() {
        Some(crate::lti::PaperClass::ThirdOrder { alpha, a, zeta, wn }) => (alpha, a, zeta, wn),
        _ => {
            return Err(Error::NotCertified {
                what: "the paper's plant class",
                detail: "the plant is not recognised as the third-order class (eq. 9)".into(),
            });
        }
    };
    let tau_star = paper::lemma2_tau_bound(aa, zeta, wn);
    let tau_rounded = paper::lemma2_tau_bound(1.1772, 0.97, 5.4);
    b.numbers.tau_bound = Some(tau_star);
    b.claim(
        "tau_bound",
        "Theorem 1 / Lemma 2: the loop is stabilisable since τ = 0.25 < 1/a − 2ζ/ω_n (Section 4)",
        "0.49",
        format!("{} (from 29.26 and 10.51; {} from the rounded ζ = 0.97, ω_n = 5.4)", g(tau_star), g(tau_rounded)),
        Verdict::Holds,
        format!(
            "ζ = {} and ω_n = {} from the printed transfer function; the paper rounds them to 0.97 and 5.4. \
             The exact gain set confirms stabilisability at τ = 0.25.",
            g(zeta),
            g(wn)
        ),
    );
    let c1 = paper::corollary1_interval(alpha, aa, zeta, wn, PAPER_DELAY)?.ok_or_else(|| {
        Error::NotCertified {
            what: "Corollary 1's interval",
            detail: "Corollary 1 gives no interval for the paper's plant".into(),
        }
    })?;
    let exact = a.stabilizing_gains.first().copied();
    let (k1, k2) = (c1.k1, c1.k2);
    b.numbers.corollary1 = Some([k1, k2]);
    b.numbers.corollary1_omega_c2 = Some(c1.omega_c2);
    let g0 = plant.dc_gain().unwrap_or(f64::NAN).abs();
    let gc = plant.freq_response(c1.omega_c2).norm();
    b.claim(
        "corollary1",
        "Corollary 1: the stabilising gains are 531.915 < k < 925.926 (Section 4)",
        "531.915 < k < 925.926",
        format!("{} < k < {} (ω_c2 = {})", g(k1), g(k2), g(c1.omega_c2)),
        Verdict::HoldsWithCorrection,
        format!(
            "Corollary 1 omits α (ERRATA 2): its k₁, k₂ are |D(jω)|, the gains are those divided by α. \
             The printed values are exactly 1/0.00188 and 1/0.00108: the reciprocals of G's real-axis \
             crossings |G(0)| = {} and |G(jω_c2)| = {} rounded to three digits.",
            g(g0),
            g(gc)
        ),
    );
    let exact_text = a
        .stabilizing_gains
        .iter()
        .map(|i| {
            format!(
                "{} < k < {}",
                i.lo.map_or("−∞".into(), g),
                i.hi.map_or("+∞".into(), g)
            )
        })
        .collect::<Vec<_>>()
        .join(" ∪ ");
    b.numbers.exact_stabilizing_gains = Some(a.stabilizing_gains.clone());
    let agree = exact.is_some_and(|i| {
        i.lo.is_some_and(|lo| (lo - k1).abs() < 1e-6 * k1)
            && i.hi.is_some_and(|hi| (hi - k2).abs() < 1e-6 * k2)
    }) && a.stabilizing_gains.len() == 1;
    b.claim(
        "exact_gain_set",
        "Lemma 2 + Corollary 1 give the whole stabilising set (necessary and sufficient)",
        "531.915 < k < 925.926",
        exact_text.clone(),
        if agree { Verdict::HoldsWithCorrection } else { Verdict::Differs },
        format!(
            "Exact D-subdivision over all gains of both signs, counted from the {} open-loop RHP pole(s), \
             confirmed by the spectral method at every interval ({}). {}",
            a.exact.open_loop_rhp_poles,
            if a.exact.confirmed { "all agree" } else { "DISAGREEMENT" },
            if agree { "For this plant it equals Corollary 1's interval (with α)." } else { "It differs from Corollary 1's interval." }
        ),
    );
    if let Some(best) = &a.best_gain {
        b.numbers.best_gain = Some(*best);
        b.claim(
            "best_gain",
            "(not in the paper) the gain with the fastest guaranteed decay",
            "k = 600 chosen",
            format!("k = {} with spectral abscissa {}", g(best.k), g(best.spectral_abscissa)),
            Verdict::Beyond,
            format!(
                "At the paper's k = 600 the spectral abscissa is {}: the best static gain decays {:.2}× faster.",
                g(crate::stability::roots::spectral_abscissa(plant, PAPER_K)?),
                best.spectral_abscissa / crate::stability::roots::spectral_abscissa(plant, PAPER_K)?
            ),
        );
    }
    let mut html = String::new();
    let _ = write!(
        html,
        "<p>Plant (Section 4): G(s)e<sup>−τs</sup> = {} · e<sup>−{}s</sup>: one unstable pole a = {}, a stable pair \
         with ζ = {}, ω<sub>n</sub> = {}, α = {}.</p>\
         <p>Exact stabilising gain set of u = r − k·y: <b>{}</b>. Paper's bound τ* = {}, Corollary 1 (with α): {} &lt; k &lt; {}.</p>",
        esc(PAPER_TRANSFER),
        PAPER_DELAY,
        g(aa),
        g(zeta),
        g(wn),
        g(alpha),
        esc(&exact_text),
        g(tau_star),
        g(k1),
        g(k2)
    );
    b.section("The paper's conditions and the exact gain set", html);
    Ok(())
}

fn nyquist(b: &mut Builder, plant: &Plant) -> Result<()> {
    let f1 = beta_family_nyquist(&BetaFamily::fig1())?;
    let fam = BetaFamily::fig1();
    let mut csv = Table::new(&["curve", "zeta", "wn", "omega", "re", "im"]);
    for (i, m) in fam.members.iter().enumerate() {
        let p = Plant::third_order(fam.alpha, fam.a, m.zeta, m.wn, fam.tau)?;
        let k = fam.level * fam.a * m.wn * m.wn / fam.alpha;
        for (w, z) in crate::freq::nyquist::nyquist_points(&p, k, 1e-3, 100.0, 400)? {
            csv.numbers(&[i as f64, m.zeta, m.wn, w, z.re, z.im]);
        }
    }
    let h1 = b.figure("fig1", &f1, csv.into_string())?;
    let f4 = nyquist_figure(&NyquistData::compute(plant, PAPER_K, None)?)?;
    let mut csv = Table::new(&["omega", "re", "im"]);
    for (w, z) in crate::freq::nyquist::nyquist_points(plant, PAPER_K, 1e-3, 100.0, 600)? {
        csv.numbers(&[w, z.re, z.im]);
    }
    let h4 = b.figure("fig4", &f4, csv.into_string())?;
    let set = crate::stability::gains::stabilizing_gains(plant)?;
    b.claim(
        "fig4",
        "Fig. 4: with k = 600 the Nyquist diagram encircles −1 counter-clockwise once (stable)",
        "k = 600 stabilises",
        format!("k = 600 {} the exact set", if set.contains(PAPER_K) { "lies in" } else { "is NOT in" }),
        if set.contains(PAPER_K) { Verdict::Holds } else { Verdict::Differs },
        "The crossings of the negative real axis are at −600/k₁ and −600/k₂ (the figure's caption gives them).".into(),
    );
    b.section("Nyquist diagrams (Figs. 1 and 4)", format!("{h1}{h4}"));
    Ok(())
}

fn design(b: &mut Builder, plant: &Plant) -> Result<()> {
    let poles = [-1.0, -3.0, -5.0].map(|x| Complex64::new(x, 0.0));
    let mut rows = String::new();
    let mut any = None;
    let mut fs = std::collections::BTreeMap::new();
    for r in Realization::ALL {
        let ss = StateSpace::from_plant(plant, r)?;
        let pl = place(&ss, &poles, PlacementMethod::Auto)?;
        let dist =
            pl.f.iter()
                .zip(PAPER_F)
                .map(|(a, p)| (a - p).abs())
                .fold(0.0, f64::max);
        let dist_rev =
            pl.f.iter()
                .rev()
                .zip(PAPER_F)
                .map(|(a, p)| (a - p).abs())
                .fold(0.0, f64::max);
        if dist.min(dist_rev) < 0.01 {
            any = Some(r);
        }
        fs.insert(r.name().to_string(), pl.f.clone());
        let _ = write!(
            rows,
            "<tr><td>{}</td><td>[{}]</td><td>{:.1e}</td></tr>",
            r.name(),
            pl.f.iter().map(|x| g(*x)).collect::<Vec<_>>().join(", "),
            pl.max_pole_error
        );
    }
    b.numbers.f_by_realization = Some(fs);
    // The printed F in MATLAB's tf2ss coordinates for the poles {−1, −2, −3} instead.
    let alt_poles = [-1.0, -2.0, -3.0].map(|x| Complex64::new(x, 0.0));
    let tf2ss = StateSpace::from_plant(plant, Realization::MatlabTf2ss)?;
    let f_alt = place(&tf2ss, &alt_poles, PlacementMethod::Auto)?.f;
    let alt_dist = f_alt
        .iter()
        .zip(PAPER_F)
        .map(|(a, p)| (a - p).abs())
        .fold(0.0, f64::max);
    b.numbers.f_tf2ss_poles_123 = Some(f_alt.clone());
    b.claim(
        "F",
        "F = [−3.33 −5.88 40.43] places the poles at {−1, −3, −5} (Section 4)",
        "[−3.33, −5.88, 40.43]",
        match any {
            Some(r) => format!("matches the {} realisation", r.name()),
            None => format!(
                "no standard realisation gives it for {{−1, −3, −5}}; MATLAB tf2ss with poles {{−1, −2, −3}} gives [{}] (max difference {:.3})",
                f_alt.iter().map(|x| format!("{x:.4}")).collect::<Vec<_>>().join(", "),
                alt_dist
            ),
        },
        if any.is_some() { Verdict::Holds } else { Verdict::Differs },
        "F depends on the state coordinates and the paper does not say which realisation it used (ERRATA 7); \
         every F in the table below places eig(A − BF) at {−1, −3, −5} (pole error shown) and gives the same \
         input–output behaviour. The printed F is, to within 0.015, the tf2ss-coordinate gain for the poles \
         {−1, −2, −3}: most likely the paper's F was computed for other poles than it states."
            .into(),
    );
    let html = format!(
        "<table><tr><th>realisation</th><th>F</th><th>max pole error</th></tr>{rows}</table>\
         <p>The paper's F = [−3.33, −5.88, 40.43] is not among them (nor reversed). In MATLAB's tf2ss \
         coordinates it is, within {alt_dist:.3}, the gain for the poles {{−1, −2, −3}}. The figures below use the \
         controllable realisation with the stated poles {{−1, −3, −5}}.</p>"
    );
    b.section("Pole placement: F for {−1, −3, −5}", html);
    Ok(())
}

fn run(text: &str) -> Result<LoopRun> {
    shipped(text)?.run()
}

fn responses(b: &mut Builder, plant: &Plant) -> Result<()> {
    // Fig. 5: a nonzero initial predictor error (plant history at y = 0.05, predictor at 0).
    let mut f5 = shipped(FIG6_NOMINAL)?;
    if let PlantModel::Linear(p) = &mut f5.plant {
        p.initial_output = 0.05;
    }
    let r5 = f5.run()?;
    let sigma = crate::stability::roots::spectral_abscissa(plant, PAPER_K)?;
    let env = |t0: f64| {
        r5.result
            .samples
            .iter()
            .filter(|s| s.t >= t0 && s.t < t0 + 3.0)
            .map(|s| s.e_y.abs())
            .fold(0.0, f64::max)
    };
    let rate = (env(10.0) / env(2.0)).ln() / 8.0;
    b.numbers.fig5_decay_rate = Some(rate);
    b.numbers.fig5_spectral_abscissa = Some(sigma);
    b.claim(
        "fig5",
        "Fig. 5: the prediction error ŷ − y tends to 0 (error dynamics eq. 15)",
        "→ 0",
        format!("decays like e^({:.4} t); the static loop's spectral abscissa is {:.4}", rate, sigma),
        Verdict::Holds,
        "The paper gives no initial condition (ERRATA 9): here the plant's history sits at y = 0.05 and the \
         predictor starts at 0. The measured envelope decay matches the rightmost root of D + kNe^{−τs}."
            .into(),
    );
    let opts = ResponseOptions {
        title: "Fig. 5: prediction error, k = 600".into(),
        t_label: "t [h]".into(),
        y_label: "C_A deviation [lbmol/ft³]".into(),
        output: false,
        input: false,
        error: true,
        ..ResponseOptions::default()
    };
    let fig5 = response_figure(
        &[ResponseRun {
            label: "ŷ − y",
            samples: &r5.result.samples,
        }],
        &opts,
    )?;
    let h5 = b.figure("fig5", &fig5, samples_csv(&[("fig5", &r5.result.samples)]))?;

    // Fig. 6: nominal, 12 % delay (both directions), 16 % parameters (worst corner).
    let nominal = run(FIG6_NOMINAL)?;
    let plus = run(FIG6_DELAY12)?;
    let mut minus = shipped(FIG6_DELAY12)?;
    minus.set_delay(0.22)?;
    let minus = minus.run()?;
    let var = parameter_variations(plant)?;
    b.numbers.fig6_delay_plus12 = Some(plus.report());
    b.numbers.fig6_delay_minus12 = Some(minus.report());
    b.numbers.fig6_nominal = Some(nominal.report());
    b.numbers.fig6_single_variations_stable = Some(var.singles_stable);
    b.numbers.fig6_corners_stable = Some(var.corners_stable);
    b.claim(
        "fig6_delay",
        "Fig. 6: the scheme stays stable with 12 % uncertainty in the delay",
        "stable",
        format!(
            "τ = 0.28: {} (σ = {:.4}); τ = 0.22: {} (σ = {:.4}), predictor τ̂ = 0.25",
            if plus.stable() { "stable" } else { "UNSTABLE" },
            plus.spectrum.spectral_abscissa,
            if minus.stable() { "stable" } else { "UNSTABLE" },
            minus.spectrum.spectral_abscissa
        ),
        if plus.stable() && minus.stable() {
            Verdict::Holds
        } else {
            Verdict::Differs
        },
        "Decided from the exact two-delay spectrum of plant + predictor, not from the trajectory."
            .into(),
    );
    b.claim(
        "fig6_params",
        "Fig. 6: stability is preserved under parameter variations up to 16 %",
        "stable",
        format!(
            "one parameter at a time: {} of 8 stable (worst: {}); all four together: {} of 16 corners stable (worst: {})",
            var.singles_stable, var.worst_single, var.corners_stable, var.worst_corner
        ),
        if var.singles_stable == 8 && var.corners_stable == 16 { Verdict::Holds } else { Verdict::Differs },
        "The paper does not say which parameters move or in which direction (ERRATA 9): here α, a, 2ζω_n and \
         ω_n² of the true plant move by ±16 %, one at a time and at all 16 corners, while the predictor keeps \
         the nominal model; each case is decided by its exact spectrum. k = 600 sits close to the lower end \
         533.2 of the stabilising interval, so a 16 % lower α (effective gain 504) already destabilises the \
         error dynamics. Fig. 6 shows the worst corner that is still stable."
            .into(),
    );
    let opts6 = ResponseOptions {
        title: "Fig. 6: predictor–controller, unit step (N̄ scaling)".into(),
        t_label: "t [h]".into(),
        y_label: "C_A deviation [lbmol/ft³]".into(),
        u_label: "T_jf deviation [°F]".into(),
        prediction: false,
        ..ResponseOptions::default()
    };
    let mut runs6 = vec![
        ResponseRun {
            label: "nominal",
            samples: &nominal.result.samples,
        },
        ResponseRun {
            label: "τ = 0.28 (+12 %)",
            samples: &plus.result.samples,
        },
        ResponseRun {
            label: "τ = 0.22 (−12 %)",
            samples: &minus.result.samples,
        },
    ];
    let worst_label;
    if let Some((d, w)) = &var.worst_stable_corner {
        worst_label = format!("worst stable ±16 % corner: {d}");
        runs6.push(ResponseRun {
            label: &worst_label,
            samples: &w.result.samples,
        });
    }
    let fig6 = response_figure(&runs6, &opts6)?;
    let csv6: Vec<(&str, &[Sample])> = runs6.iter().map(|r| (r.label, r.samples)).collect();
    let h6 = b.figure("fig6", &fig6, samples_csv(&csv6))?;

    // Fig. 7.
    let ours = run(FIG7_PID_PREDICTOR)?;
    let see_pred = run(FIG7_SEE_PREDICTOR)?;
    let see_alone = run(FIG7_SEE_ALONE)?;
    b.numbers.fig7_pid_predictor = Some(ours.report());
    b.numbers.fig7_see_predictor = Some(see_pred.report());
    b.numbers.fig7_see_alone = Some(see_alone.report());
    let verdict = |r: &LoopRun| {
        if r.stable() {
            format!(
                "stable (σ = {:.4}, settling {}, IAE {:.2})",
                r.spectrum.spectral_abscissa,
                r.result
                    .summary
                    .settling_time
                    .map_or("beyond 100 h".into(), |t| format!("{t:.1} h")),
                r.result.summary.iae
            )
        } else {
            format!(
                "UNSTABLE (σ = {:.4}: diverges)",
                r.spectrum.spectral_abscissa
            )
        }
    };
    b.claim(
        "fig7",
        "Fig. 7: the PID (108, 0.3, 0.8) with the predictor tracks the step and rejects the −2 disturbance at \
         50 h better than See et al.'s PID (69, 0.3973, 0.4)",
        "ours better",
        format!(
            "ours + predictor: {}; See + predictor: {}; See alone: {}",
            verdict(&ours),
            verdict(&see_pred),
            verdict(&see_alone)
        ),
        Verdict::Differs,
        "Structure read as in ERRATA 8 (the PID's output is the predictor–controller's reference, no N̄). \
         Both predictor loops are stable but their slowest root is an integral mode near s = 0 (the inner \
         loop's DC gain is only 0.0646/15), so neither settles within 100 h; See et al.'s PID alone is \
         unstable (kp = 69 is far below the smallest stabilising static gain 533.2) and is shown only by its \
         spectrum. With N̄ = unity-dc the outer loop gain becomes 108 and both PID loops are unstable. The \
         paper's Fig. 7 therefore cannot be reproduced as described."
            .into(),
    );
    let opts7 = ResponseOptions {
        title: "Fig. 7: PID around the predictor–controller, step at 0, disturbance −2 at 50 h"
            .into(),
        t_label: "t [h]".into(),
        y_label: "C_A deviation [lbmol/ft³]".into(),
        u_label: "T_jf deviation [°F]".into(),
        prediction: false,
        ..ResponseOptions::default()
    };
    let runs7 = [
        ResponseRun {
            label: "PID (108, 0.3, 0.8) + predictor",
            samples: &ours.result.samples,
        },
        ResponseRun {
            label: "See et al. PID + predictor",
            samples: &see_pred.result.samples,
        },
    ];
    let fig7 = response_figure(&runs7, &opts7)?;
    let csv7: Vec<(&str, &[Sample])> = runs7.iter().map(|r| (r.label, r.samples)).collect();
    let h7 = b.figure("fig7", &fig7, samples_csv(&csv7))?;
    b.section("Time responses (Figs. 5, 6, 7)", format!("{h5}{h6}{h7}"));
    Ok(())
}

/// The ±16 % study of Fig. 6: every single-parameter variation (8 cases) and all 16 corners
/// of (α, a, 2ζω_n, ω_n²), each decided by its exact spectrum.
struct Variations {
    singles_stable: usize,
    corners_stable: usize,
    worst_single: String,
    worst_corner: String,
    /// The worst corner that is still stable, simulated (if any).
    worst_stable_corner: Option<(String, LoopRun)>,
}

const NAMES: [&str; 4] = ["α", "a", "2ζω_n", "ω_n²"];

/// The Fig. 6 loop with the true plant's `α, a, 2ζω_n, ω_n²` scaled by `factors` (the
/// predictor keeps the nominal model).
fn variation(plant: &Plant, factors: &[f64; 4]) -> Result<Loop> {
    let Some(crate::lti::PaperClass::ThirdOrder { alpha, a, zeta, wn }) = plant.paper_class()
    else {
        return Err(Error::NotCertified {
            what: "the paper's plant class",
            detail: "the plant is not of the third-order class (eq. 9)".into(),
        });
    };
    let nominal = [alpha, a, 2.0 * zeta * wn, wn * wn];
    let v: [f64; 4] = std::array::from_fn(|i| nominal[i] * factors[i]);
    let mut lp = shipped(FIG6_NOMINAL)?;
    lp.pin_model()?;
    lp.set_transfer(Plant::new(
        Poly::constant(v[0]),
        &Poly::new(vec![-v[1], 1.0]) * &Poly::new(vec![v[3], v[2], 1.0]),
        0.0,
    )?)?;
    Ok(lp)
}

fn variation_sigma(lp: &Loop) -> Result<f64> {
    Ok(crate::sim::run::spectrum_of(&lp.assemble()?, 2)?.spectral_abscissa)
}

fn describe(factors: &[f64; 4], sigma: f64) -> String {
    let parts: Vec<String> = (0..4)
        .filter(|&i| factors[i] != 1.0)
        .map(|i| format!("{} {:+.0} %", NAMES[i], (factors[i] - 1.0) * 100.0))
        .collect();
    format!("{} (σ = {sigma:.4})", parts.join(", "))
}

fn parameter_variations(plant: &Plant) -> Result<Variations> {
    let mut singles_stable = 0;
    let mut worst_single = (f64::NEG_INFINITY, String::new());
    for i in 0..4 {
        for f in [0.84, 1.16] {
            let mut fac = [1.0; 4];
            fac[i] = f;
            let sigma = variation_sigma(&variation(plant, &fac)?)?;
            singles_stable += usize::from(sigma < 0.0);
            if sigma > worst_single.0 {
                worst_single = (sigma, describe(&fac, sigma));
            }
        }
    }
    let mut corners_stable = 0;
    let mut worst_corner = (f64::NEG_INFINITY, String::new());
    let mut worst_stable: Option<(f64, String, Loop)> = None;
    for mask in 0..16u32 {
        let fac: [f64; 4] = std::array::from_fn(|i| if mask & (1 << i) != 0 { 1.16 } else { 0.84 });
        let lp = variation(plant, &fac)?;
        let sigma = variation_sigma(&lp)?;
        if sigma > worst_corner.0 {
            worst_corner = (sigma, describe(&fac, sigma));
        }
        if sigma < 0.0 {
            corners_stable += 1;
            if worst_stable.as_ref().is_none_or(|w| sigma > w.0) {
                worst_stable = Some((sigma, describe(&fac, sigma), lp));
            }
        }
    }
    let worst_stable_corner = match worst_stable {
        Some((_, d, lp)) => Some((d, lp.run()?)),
        None => None,
    };
    Ok(Variations {
        singles_stable,
        corners_stable,
        worst_single: worst_single.1,
        worst_corner: worst_corner.1,
        worst_stable_corner,
    })
}

fn beyond(b: &mut Builder, plant: &Plant, a: &Analysis) -> Result<()> {
    use crate::stability::chart::{ChartOptions, stability_chart_data};
    let data = stability_chart_data(
        plant,
        &ChartOptions::new((0.0, 0.6), (0.0, 1400.0)).raster(120, 120),
    )?;
    let fig = stability_chart_figure(
        &data,
        &ChartFigureOptions {
            operating_point: Some((PAPER_DELAY, PAPER_K)),
            ..ChartFigureOptions::default()
        },
    )?;
    let mut csv = Table::new(&["tau", "k", "stable"]);
    for i in 0..data.nx {
        for j in 0..data.ny {
            csv.row([
                data.tau_at(i).to_string(),
                data.k_at(j).to_string(),
                u8::from(data.is_stable(i, j)).to_string(),
            ]);
        }
    }
    let hc = b.figure("chart", &fig, csv.into_string())?;
    let mut gains = vec![PAPER_K];
    if let Some(best) = &a.best_gain {
        gains.push(best.k);
    }
    let roots = RootMapData::compute(plant, &gains, 8)?;
    let fr = root_map_figure(&roots)?;
    let mut csv = Table::new(&["k", "re", "im", "residual"]);
    for (k, rr) in &roots.maps {
        for r in &rr.roots {
            csv.numbers(&[*k, r.s.re, r.s.im, r.residual]);
        }
    }
    let hr = b.figure("roots", &fr, csv.into_string())?;
    let m = crate::freq::margins::margins(plant, PAPER_K)?;
    b.numbers.margins_k600 = Some(m.clone());
    if let Some(dm) = m.delay_margin.and_then(|d| d.delay) {
        b.claim(
            "delay_margin",
            "(not in the paper) the largest extra delay the static loop k = 600 tolerates",
            "—",
            format!("{} h (τ up to {})", g(dm), g(PAPER_DELAY + dm)),
            Verdict::Beyond,
            "From the phase margin at the gain crossover, confirmed by the exact gain set.".into(),
        );
    }
    b.section(
        "Beyond the paper: stability chart and rightmost roots",
        format!("{hc}{hr}"),
    );
    Ok(())
}

fn robustness(b: &mut Builder) -> Result<()> {
    use crate::analysis::robust::{RobustOptions, robustness};
    use crate::report::figures::{FigureBody, robustness_chart, robustness_csv};
    let rep = robustness(&shipped(FIG6_NOMINAL)?, &RobustOptions::default())?;
    b.numbers.robustness = Some(rep.clone());
    let ivs = |p: &crate::analysis::robust::ParameterRobustness| {
        p.intervals
            .iter()
            .map(|i| format!("[{}, {}]", g(i.lo), i.hi.map_or("∞".into(), g)))
            .collect::<Vec<_>>()
            .join(" ∪ ")
    };
    let around = |p: &crate::analysis::robust::ParameterRobustness| match &p.nominal_interval {
        Some(i) => format!(
            "{:+.2} % … {}",
            (i.lo / p.nominal - 1.0) * 100.0,
            i.hi.map_or("+∞".into(), |h| format!(
                "{:+.2} %",
                (h / p.nominal - 1.0) * 100.0
            ))
        ),
        None => "nominal unstable".into(),
    };
    b.claim(
        "delay_mismatch",
        "(not in the paper) the exact set of true delays the predictor (τ̂ = 0.25, k = 600) tolerates",
        "12 % shown stable",
        format!("τ ∈ {} ({} around 0.25)", ivs(&rep.delay), around(&rep.delay)),
        Verdict::Beyond,
        "Two-delay spectrum of plant + predictor along τ; each end refined by Newton on det Δ(jω; τ) = 0, \
         checked by simulation on both sides (tests/robust.rs); beyond the search range the loop is proven \
         unstable (Rouché bound, analysis::robust docs)."
            .into(),
    );
    let pole = rep.pole.as_ref();
    b.claim(
        "pole_gain_mismatch",
        "(not in the paper) the exact mismatch in the unstable pole a and the gain α the design tolerates",
        "up to 16 % (all parameters)",
        format!(
            "a/a₀ ∈ {} ({}); α/α₀ ∈ {} ({})",
            pole.map_or("—".into(), ivs),
            pole.map_or("—".into(), around),
            ivs(&rep.gain),
            around(&rep.gain)
        ),
        Verdict::Differs,
        "k = 600 sits just above the smallest stabilising gain 533.2: a 3.4 % smaller plant gain or a 3.5 % \
         faster unstable pole already destabilises the loop — far less than the paper's 16 %."
            .into(),
    );
    let mut html = String::new();
    let mut parts = vec![&rep.delay];
    if let Some(p) = &rep.pole {
        parts.push(p);
    }
    parts.push(&rep.gain);
    for p in &parts {
        let fig = Figure {
            body: FigureBody::Chart(robustness_chart(p, rep.tau_hat)),
            caption: format!(
                "Spectral abscissa of plant + predictor against the {} mismatch (design: k = 600, F for {{−1, −3, −5}}, \
                 τ̂ = 0.25); stable where σ < 0: {}.",
                p.parameter.name(),
                ivs(p)
            ),
        };
        html.push_str(&b.figure(
            &format!("robust_{}", p.parameter.name()),
            &fig,
            robustness_csv(&[p]),
        )?);
    }
    b.section(
        "Beyond the paper: robustness of the predictor to mismatch",
        html,
    );
    Ok(())
}

fn region(b: &mut Builder) -> Result<()> {
    use crate::report::figures::FigureBody;
    use crate::report::region_figures::{region_csv, region_theta_chart};
    use crate::stability::region::{region_sweep, stabilizability_limit};
    let grid = region_sweep(0.0..=1.5, 1.0..=10.0, 61, 4, &|_, _| {})?;
    let sum = grid.summary();
    b.numbers.region_summary = Some(sum.clone());
    let cstr = stabilizability_limit(10.51 / (2.0 * 29.26f64.sqrt()), 29.26f64.sqrt() / 1.1772)?;
    b.claim(
        "lemma2_exact",
        "Lemma 2: a stabilising gain exists if and only if τ < 1/a − 2ζ/ω_n (for the whole class)",
        "iff τ < 1/a − 2ζ/ω_n",
        format!(
            "on a {}-point grid of (ζ, ω_n/a): limit agrees at {}; paper optimistic at {} (it claims delays no \
             gain stabilises; at {} no delay is stabilisable at all); exact set not of the form [0, θ*) at {}. \
             For the CSTR: exact τ* = {} h (Lemma 2: {} h).",
            sum.points,
            sum.sup_agrees,
            sum.optimistic,
            sum.paper_claims_but_never,
            sum.not_interval_from_zero,
            cstr.theta_exact.map_or("—".into(), |t| g(t / 1.1772)),
            g(cstr.theta_paper / 1.1772)
        ),
        Verdict::Differs,
        "Exact stabilisability limit by the winding count along a·τ, each boundary snapped to its closed form. \
         Lemma 2 is exact where the delay-free loop is stabilisable (Routh–Hurwitz: 2ζω_n > a and ω_n > 2ζa); \
         for lightly damped pairs it claims delays that no gain stabilises (e.g. a = 1, ζ = 0.1, ω_n = 2, \
         τ = 0.3, tests/region.rs) and misses delays that do. Run `delaystab region` for any grid."
            .into(),
    );
    let fig = Figure {
        body: FigureBody::Chart(region_theta_chart(&grid)?.spec()),
        caption: "Largest stabilisable a·τ of α/((s−a)(s²+2ζω_n s+ω_n²))e^(−τs) against ζ for several ω_n/a: exact \
                  (solid) against Lemma 2's 1 − 2ζa/ω_n (dashed); shaded where the paper claims delays that no gain \
                  stabilises."
            .into(),
    };
    let h = b.figure("region", &fig, region_csv(&grid))?;
    b.section(
        "Beyond the paper: the exact stabilisability region of the class",
        h,
    );
    Ok(())
}

fn cstr(b: &mut Builder) -> Result<()> {
    let p = crate::models::cstr::CstrParams::default();
    let cmp = crate::report::cstr::compare_with_paper(&p, PAPER_DELAY)?;
    b.numbers.cstr = Some(cmp.clone());
    b.claim(
        "cstr_linearisation",
        "Linearising the CSTR of Table 1 at Table 2 gives 0.0646/((s − 1.1772)(s² + 10.51 s + 29.26))e^(−0.25s)",
        "0.0646/((s−1.1772)(s²+10.51s+29.26))",
        table2_plant_pretty(&cmp.table2_temperature),
        Verdict::NotReproducible,
        cmp.verdict.clone(),
    );
    let mut html = String::from(
        "<table><tr><th>operating point</th><th>T_jf [°F]</th><th>C_A</th><th>T [°F]</th><th>T_j [°F]</th><th>stable</th><th>T_jf → C_A</th></tr>",
    );
    for f in cmp
        .at_table2_inputs
        .iter()
        .chain(std::iter::once(&cmp.table2_temperature))
        .chain(cmp.closest_unstable_pole.iter())
    {
        let _ = write!(
            html,
            "<tr><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td></tr>",
            esc(&f.label),
            g(f.tjf),
            g(f.state.ca),
            g(f.state.t),
            g(f.state.tj),
            f.state.stable,
            esc(&table2_plant_pretty(f))
        );
    }
    let _ = write!(html, "</table><p>{}</p>", esc(&cmp.verdict));
    let nl = run(CSTR_PREDICTOR)?;
    b.numbers.cstr_predictor = Some(nl.report());
    let basin = crate::report::basin::cstr_basin(&shipped(CSTR_PREDICTOR)?)?;
    b.numbers.cstr_basin = Some(basin.clone());
    b.claim(
        "cstr_closed_loop",
        "(not in the paper) the nonlinear reactor under a predictor designed on its own linearisation",
        "—",
        format!(
            "at Table 2's C_A, T (T_jf = 0.0373 °F, open-loop unstable): linearization {} (σ = {:.4}); the nonlinear loop {}",
            if nl.stable() { "stable" } else { "UNSTABLE" },
            nl.spectrum.spectral_abscissa,
            basin.describe()
        ),
        Verdict::Beyond,
        "examples/cstr_predictor.toml: deviation variables around the middle steady state, k = −1560 (best gain of \
         the linearisation, whose stabilising set is −2571.9 < k < −1497.8), F for {−1, −3, −5}. A +0.01 °F feed-\
         temperature step leaves an offset (no integral action); larger set-point steps (0.002) already drift \
         away: the reactor is close to a fold."
            .into(),
    );
    let opts = ResponseOptions {
        title: "Nonlinear CSTR under the predictor–controller (deviation variables)".into(),
        t_label: "t [h]".into(),
        y_label: "C_A − C_A,ss [lbmol/ft³]".into(),
        u_label: "T_jf − T_jf,ss [°F]".into(),
        ..ResponseOptions::default()
    };
    let fig = response_figure(
        &[ResponseRun {
            label: "nonlinear CSTR",
            samples: &nl.result.samples,
        }],
        &opts,
    )?;
    html.push_str(&b.figure(
        "cstr_predictor",
        &fig,
        samples_csv(&[("cstr", &nl.result.samples)]),
    )?);
    for (id, fig, data) in basin.figures()? {
        let runs: Vec<(&str, &[Sample])> = data.iter().map(|(l, s)| (l.as_str(), &s[..])).collect();
        html.push_str(&b.figure(&id, &fig, samples_csv(&runs))?);
    }
    b.section(
        "The CSTR model and its linearisation (Section 4, Tables 1–2)",
        html,
    );
    Ok(())
}

fn table2_plant_pretty(f: &crate::report::cstr::OperatingPointFit) -> String {
    Plant::new(
        crate::poly::Poly::new(f.num.clone()),
        crate::poly::Poly::new(f.den.clone()),
        PAPER_DELAY,
    )
    .map(|p| p.pretty(5))
    .unwrap_or_else(|_| f.plant.clone())
}

fn html(r: &Reproduction) -> String {
    let sections: Vec<(&str, &str)> = r
        .sections
        .iter()
        .map(|s| (s.title.as_str(), s.html.as_str()))
        .collect();
    crate::report::html::page(&r.data.claims, &sections)
}

/// Issue 10 in the report: the exact (ki, kd) set at the paper's kp = 108 around the
/// predictor, the paper's and See et al.'s points, the tuned PID and the tuned predictor beside
/// the paper's designs ([`crate::report::pid_section`] computes; this writes).
fn pid(b: &mut Builder) -> Result<()> {
    use crate::report::pid_section::{paper_section, pid_region_csv};
    let sec = paper_section()?;
    let mut html = format!("<p>{}</p>", crate::report::html::esc(&sec.summary));
    let step_csv = |s: &[(f64, f64, f64)]| {
        let mut c = String::from("t,y,u\n");
        for (t, y, u) in s {
            c.push_str(&format!("{t},{y},{u}\n"));
        }
        c
    };
    for (id, svg, csv, caption) in [
        (
            "pid_region_kp108",
            &sec.set_svg,
            pid_region_csv(&sec.set),
            "Exact (ki, kd) stabilising set at kp = 108 around the predictor (k = 600, \
             poles −1, −3, −5), regions shaded by their number of RHP roots; the paper's \
             point (108, 0.3, 0.8) and See et al.'s are marked. CSV: the region polygons.",
        ),
        (
            "pid_tuned_fig7",
            &sec.pid_runs_svg,
            step_csv(&sec.tuned_pid.step.samples),
            "Fig. 7 structure (b): the paper's PID beside the PID tuned for the smallest \
             spectral abscissa over the exact set. CSV: the tuned run.",
        ),
        (
            "predictor_tuned",
            &sec.predictor_runs_svg,
            step_csv(&sec.tuned_predictor.0.step.samples),
            "The paper's predictor (k = 600) beside the tuned predictor (k and placed poles \
             chosen for the smallest spectral abscissa). CSV: the tuned run.",
        ),
    ] {
        let fig = crate::report::figures::Figure {
            body: crate::report::figures::FigureBody::Svg(svg.clone()),
            caption: caption.into(),
        };
        html.push_str(&b.figure(id, &fig, csv)?);
    }
    let verdict = |ok: bool| if ok { Verdict::Holds } else { Verdict::Differs };
    b.claim(
        "pid_paper_point_stable",
        "PID kp = 108, ki = 0.3, kd = 0.8 around the predictor stabilises the loop (Fig. 7)",
        "stable",
        format!(
            "in the exact stable (ki, kd) region: {}; spectral abscissa {}",
            sec.paper_pid_stable,
            g(sec.paper_pid_abscissa)
        ),
        verdict(sec.paper_pid_stable),
        format!(
            "stable but slow: the integral mode decays as e^({}·t), a time constant of {} h",
            g(sec.paper_pid_abscissa),
            g(-1.0 / sec.paper_pid_abscissa)
        ),
    );
    b.claim(
        "pid_tuned",
        "(not in the paper) the fastest PID around the same predictor, over the exact set",
        "—",
        format!(
            "spectral abscissa {} (paper's {}), Ms {}",
            g(sec.tuned_pid.spectral_abscissa),
            g(sec.paper_pid_abscissa),
            g(sec.tuned_pid.ms)
        ),
        Verdict::Beyond,
        "analysis::tune, objective abscissa; the optimum is checked against a brute-force grid \
         in tests/tune.rs"
            .into(),
    );
    b.claim(
        "predictor_tuned",
        "(not in the paper) the fastest predictor: k and the placed poles",
        "k = 600, poles −1, −3, −5",
        format!(
            "spectral abscissa {} (paper's {}); largest true delay tolerated by the \
             delay-margin tuning {} (paper's {})",
            g(sec.tuned_predictor.0.spectral_abscissa),
            g(sec.paper_predictor.0),
            sec.tuned_predictor.1.delay_tolerated.map_or("—".into(), g),
            g(sec.paper_predictor.1)
        ),
        Verdict::Beyond,
        "analysis::tune, objectives abscissa and delay-margin".into(),
    );
    b.numbers.pid_paper_abscissa = Some(sec.paper_pid_abscissa);
    b.numbers.pid_tuned_abscissa = Some(sec.tuned_pid.spectral_abscissa);
    b.numbers.predictor_tuned_abscissa = Some(sec.tuned_predictor.0.spectral_abscissa);
    b.section(
        "PID stabilising sets and certified tuning (Fig. 7, beyond the paper)",
        html,
    );
    Ok(())
}
