//! PID sets and tuning in the report: the CSV and chart of a PID region set,
//! and the paper section's data and figures — the exact (ki, kd) set at the paper's kp = 108
//! around the predictor with the paper's and See et al.'s points, the tuned PID's Fig. 7 run
//! beside the paper's, the tuned predictor beside k = 600 (ERRATA 8: the PID's output is the
//! predictor–controller's reference; the predictor uses `u = v − F x̂`, as the paper).

use std::fmt::Write as _;

use crate::analysis::tune::{
    ControllerKind, Objective, TuneOptions, Tuned, Tuning, step_response, tune,
};
use crate::design::pid_region::{PidLoop, PidRegion, Plane, RegionOptions, Structure, pid_region};
use crate::design::predictor::{PredictorController, ReferenceScaling};
use crate::error::Result;
use crate::lti::{parse_plant, ss::Realization};
use crate::plot::{Annotation, ChartSpec, Marker, Raster, Rgb, Series, Style, chart_svg};
use num_complex::Complex64;

/// `pid_region.csv`: one row per polygon vertex, `region, rhp_roots, stable, x, y`.
pub fn pid_region_csv(set: &PidRegion) -> String {
    let [x, y] = set.plane.axes();
    let mut s = format!("region,rhp_roots,stable,{x},{y}\n");
    for (i, r) in set.regions.iter().enumerate() {
        for v in &r.boundary {
            let _ = writeln!(s, "{i},{},{},{},{}", r.rhp_roots, r.stable, v[0], v[1]);
        }
    }
    s
}

/// The chart of a PID region set: regions shaded by RHP root count (darker = more roots, the
/// stable ones green and labelled), outlines, and marked points.
///
/// # Errors
/// [`crate::Error::InvalidParameter`] for a degenerate window.
pub fn pid_region_chart(
    set: &PidRegion,
    title: &str,
    marks: &[(&str, [f64; 2])],
) -> Result<ChartSpec> {
    let [xn, yn] = set.plane.axes();
    let (fname, fv) = set.plane.fixed();
    let mut spec = ChartSpec::new(
        format!("{title} ({fname} = {fv})"),
        xn.to_string(),
        yn.to_string(),
    );
    let w = set.window;
    spec.x_range = Some(w.x);
    spec.y_range = Some(w.y);
    let max_n = set.regions.iter().map(|r| r.rhp_roots).max().unwrap_or(0);
    let (nx, ny) = (240, 180);
    for n in 0..=max_n {
        let regs: Vec<_> = set.regions.iter().filter(|r| r.rhp_roots == n).collect();
        if regs.is_empty() {
            continue;
        }
        let stable = regs.iter().any(|r| r.stable);
        let raster = Raster::from_fn(
            if stable {
                "stable (0 RHP roots)".to_string()
            } else {
                format!("{n} RHP roots")
            },
            w.x,
            w.y,
            nx,
            ny,
            |x, y| set.region_at(x, y).is_some_and(|r| r.rhp_roots == n),
        )?;
        let color = if stable {
            Rgb(44, 160, 44)
        } else {
            let g = (220.0 - 160.0 * n as f64 / max_n.max(1) as f64) as u8;
            Rgb(g, g, g)
        };
        let mut raster = raster.color(color);
        raster.lighten = if stable { 0.45 } else { 0.2 };
        spec.rasters.push(raster);
    }
    for r in &set.regions {
        let mut pts: Vec<(f64, f64)> = r.boundary.iter().map(|v| (v[0], v[1])).collect();
        if let Some(&p) = pts.first() {
            pts.push(p);
        }
        spec.series.push(Series::new(
            "",
            pts,
            Style::line().color(Rgb(60, 60, 60)).width(1),
        ));
        if r.stable {
            spec.annotations
                .push(Annotation::text((r.sample[0], r.sample[1]), "stable"));
        }
    }
    for (i, (label, p)) in marks.iter().enumerate() {
        spec.annotations.push(
            Annotation::point((p[0], p[1]), *label)
                .styled(Style::markers(Marker::cycle(i + 1)).color(Rgb::palette(i + 3))),
        );
    }
    Ok(spec)
}

/// A step run for the figures.
#[derive(Debug, Clone, PartialEq)]
pub struct Run {
    /// Legend label.
    pub label: String,
    /// `(t, y, u)` samples.
    pub samples: Vec<(f64, f64, f64)>,
    /// Spectral abscissa of the loop.
    pub spectral_abscissa: f64,
}

/// Everything the report shows of the PID sets and tuning.
#[derive(Debug, Clone)]
pub struct PaperSection {
    /// The exact (ki, kd) set at kp = 108 around the paper's predictor (k = 600, {−1, −3, −5}).
    pub set: PidRegion,
    /// The paper's PID (108, 0.3, 0.8) lies in a stable region.
    pub paper_pid_stable: bool,
    /// See et al.'s PID (69, 0.3973, 0.4) in the same position lies in a stable region.
    pub see_pid_stable_at_its_kp: bool,
    /// Spectral abscissa of the paper's PID loop.
    pub paper_pid_abscissa: f64,
    /// The tuned PID around the same predictor (minimum spectral abscissa).
    pub tuned_pid: Tuning,
    /// The paper's predictor: spectral abscissa and largest true delay tolerated (τ̂ = τ).
    pub paper_predictor: (f64, f64),
    /// The tuned predictor (minimum spectral abscissa) and the one maximising the tolerated
    /// delay.
    pub tuned_predictor: (Tuning, Tuning),
    /// SVG of the (ki, kd) set with the paper's and See et al.'s points.
    pub set_svg: String,
    /// SVG: Fig. 7 runs, paper PID beside the tuned PID.
    pub pid_runs_svg: String,
    /// SVG: k = 600 beside the tuned predictor.
    pub predictor_runs_svg: String,
    /// One-paragraph summary with the numbers.
    pub summary: String,
}

/// Computes the section (a few seconds).
///
/// # Errors
/// Errors of the region computation, the tuner and the simulator.
pub fn paper_section() -> Result<PaperSection> {
    let plant = parse_plant("0.0646/((s-1.1772)*(s^2+10.51*s+29.26))*exp(-0.25*s)")?;
    let poles = [-1.0, -3.0, -5.0].map(|p| Complex64::new(p, 0.0));
    let pc = PredictorController::design(
        &plant,
        Realization::Controllable,
        600.0,
        &poles,
        ReferenceScaling::None,
    )?;
    let lp = PidLoop::around_predictor(&plant, &pc)?;
    let set = pid_region(&lp, Plane::KiKd { kp: 108.0 }, &RegionOptions::default())?;
    let paper_pid_stable = set.region_at(0.3, 0.8).is_some_and(|r| r.stable);
    let paper_pid_abscissa = lp.spectral_count(108.0, 0.3, 0.8)?.1;
    let see_pid_stable_at_its_kp = lp.spectral_count(69.0, 0.3973, 0.4)?.1 < 0.0;
    let set_svg = chart_svg(&pid_region_chart(
        &set,
        "Exact (ki, kd) set around the predictor",
        &[
            ("paper PID (108, 0.3, 0.8)", [0.3, 0.8]),
            ("See et al. (kp = 69: 0.3973, 0.4)", [0.3973, 0.4]),
        ],
    )?)?;
    let opts = TuneOptions {
        around: Some(pc.clone()),
        ..TuneOptions::default()
    };
    let tuned_pid = tune(&plant, ControllerKind::Pid, Objective::Abscissa, &opts)?;
    let structure = Structure::AroundPredictor(pc.clone());
    let paper_run = step_response(
        &plant,
        &structure,
        &Tuned::Pid {
            kp: 108.0,
            ki: 0.3,
            kd: 0.8,
        },
        None,
        100.0,
    )?;
    let tuned_run = step_response(&plant, &structure, &tuned_pid.controller, None, 100.0)?;
    let pid_runs_svg = runs_svg(
        "Fig. 7 loop: paper's PID and the tuned PID around the predictor",
        &[
            ("paper PID 108/0.3/0.8", &paper_run),
            ("tuned PID (min abscissa)", &tuned_run),
        ],
    )?;
    let paper_pc = PredictorController::design(
        &plant,
        Realization::Controllable,
        600.0,
        &poles,
        ReferenceScaling::UnityDc,
    )?;
    let ss = crate::lti::ss::StateSpace::from_plant(&plant, Realization::Controllable)?;
    let paper_sa = paper_pc
        .spectrum(&ss, plant.delay(), 2)?
        .rightmost
        .spectral_abscissa;
    let paper_tol = crate::analysis::tune::delay_tolerated(&paper_pc, &plant)?;
    let t_abs = tune(
        &plant,
        ControllerKind::Predictor,
        Objective::Abscissa,
        &TuneOptions::default(),
    )?;
    let t_dm = tune(
        &plant,
        ControllerKind::Predictor,
        Objective::DelayMargin,
        &TuneOptions::default(),
    )?;
    let paper_pred_run = step_response(
        &plant,
        &Structure::Alone,
        &Tuned::Predictor {
            k: 600.0,
            poles: vec![-1.0, -3.0, -5.0],
        },
        None,
        20.0,
    )?;
    let tuned_pred_run = step_response(&plant, &Structure::Alone, &t_abs.controller, None, 20.0)?;
    let predictor_runs_svg = runs_svg(
        "Predictor–controller: k = 600 with {−1, −3, −5} and the tuned design",
        &[
            ("paper k = 600, {−1, −3, −5}", &paper_pred_run),
            ("tuned (min abscissa)", &tuned_pred_run),
        ],
    )?;
    let mut summary = String::new();
    let _ = write!(
        summary,
        "Around the predictor (k = 600, {{−1, −3, −5}}, u = v − F x̂), the paper's PID 108/0.3/0.8 is {} \
         (spectral abscissa {:.5}); the tuned PID {} reaches {:.4}. The paper's predictor has abscissa \
         {:.4} and tolerates true delays up to {:.4} h; the tuned predictor reaches {:.4} (abscissa) \
         and tolerates up to {:.4} h (delay objective).",
        if paper_pid_stable {
            "stable"
        } else {
            "unstable"
        },
        paper_pid_abscissa,
        serde_json::to_string(&tuned_pid.controller).unwrap_or_default(),
        tuned_pid.spectral_abscissa,
        paper_sa,
        paper_tol,
        t_abs.spectral_abscissa,
        t_dm.delay_tolerated.unwrap_or(f64::NAN),
    );
    Ok(PaperSection {
        set,
        paper_pid_stable,
        see_pid_stable_at_its_kp,
        paper_pid_abscissa,
        tuned_pid,
        paper_predictor: (paper_sa, paper_tol),
        tuned_predictor: (t_abs, t_dm),
        set_svg,
        pid_runs_svg,
        predictor_runs_svg,
        summary,
    })
}

fn runs_svg(title: &str, runs: &[(&str, &Vec<(f64, f64, f64)>)]) -> Result<String> {
    let mut spec = ChartSpec::new(title, "t [h]", "y");
    for (i, (label, s)) in runs.iter().enumerate() {
        spec.series.push(Series::new(
            *label,
            s.iter().map(|p| (p.0, p.1)).collect(),
            Style::line().color(Rgb::palette(i)),
        ));
    }
    chart_svg(&spec)
}
