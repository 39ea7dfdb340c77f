//! The CSTR model against the paper's linearisation (Tables 1–2) and the nonlinear loop.

use super::{Builder, CSTR_PREDICTOR, PAPER_DELAY, Verdict, esc, g, run, samples_csv, shipped};
use crate::error::Result;
use crate::lti::Plant;
use crate::report::figures::{ResponseOptions, ResponseRun, response_figure};
use crate::sim::run::Sample;
use std::fmt::Write as _;

pub(super) fn cstr(b: &mut Builder) -> Result<()> {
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
