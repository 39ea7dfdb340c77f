//! Beyond the paper: stability chart, rightmost roots, robustness to mismatch and the exact
//! stabilisability region of the class.

use super::{Builder, FIG6_NOMINAL, PAPER_DELAY, PAPER_K, Verdict, g, shipped};
use crate::error::Result;
use crate::lti::Plant;
use crate::report::csv::Table;
use crate::report::figures::{
    ChartFigureOptions, Figure, RootMapData, root_map_figure, stability_chart_figure,
};
use crate::stability::gains::Analysis;

pub(super) fn beyond(b: &mut Builder, plant: &Plant, a: &Analysis) -> Result<()> {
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

pub(super) fn robustness(b: &mut Builder) -> Result<()> {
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

pub(super) fn region(b: &mut Builder) -> Result<()> {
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
