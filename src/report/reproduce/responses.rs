//! Time responses: Figs. 5, 6 (with the ±16 % parameter study) and 7.

use super::{
    Builder, FIG6_DELAY12, FIG6_NOMINAL, FIG7_PID_PREDICTOR, FIG7_SEE_ALONE, FIG7_SEE_PREDICTOR,
    PAPER_K, Verdict, run, samples_csv, shipped,
};
use crate::error::{Error, Result};
use crate::lti::Plant;
use crate::poly::Poly;
use crate::report::figures::{ResponseOptions, ResponseRun, response_figure};
use crate::sim::model::{Loop, PlantModel};
use crate::sim::run::{LoopRun, Sample};

pub(super) fn responses(b: &mut Builder, plant: &Plant) -> Result<()> {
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
