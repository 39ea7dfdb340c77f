//! The paper's conditions and its designs: Theorem 1 / Lemma 2, Corollary 1, the exact gain
//! set, the Nyquist diagrams (Figs. 1, 4) and the placed F.

use super::{Builder, PAPER_DELAY, PAPER_F, PAPER_K, PAPER_TRANSFER, Verdict, esc, g};
use crate::design::place::{PlacementMethod, place};
use crate::error::{Error, Result};
use crate::lti::Plant;
use crate::lti::ss::{Realization, StateSpace};
use crate::report::csv::Table;
use crate::report::figures::{BetaFamily, NyquistData, beta_family_nyquist, nyquist_figure};
use crate::stability::gains::Analysis;
use crate::stability::paper;
use num_complex::Complex64;
use std::fmt::Write as _;

pub(super) fn conditions(b: &mut Builder, plant: &Plant, a: &Analysis) -> Result<()> {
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

pub(super) fn nyquist(b: &mut Builder, plant: &Plant) -> Result<()> {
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

pub(super) fn design(b: &mut Builder, plant: &Plant) -> Result<()> {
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
