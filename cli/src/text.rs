//! Human-readable output of the commands (formatting only).

use anyhow::Result;
use delaystab::lti::Plant;
use delaystab::poly::fmt_real;
use delaystab::sim::run::LoopRun;
use delaystab::sim::stepinfo::FinalValueBasis;
use delaystab::sim::verdict::SpectrumBasis;
use delaystab::stability::gains::{Analysis, GainInterval};
use delaystab::stability::roots::RightmostRoots;
use std::fmt::Write;

/// A number for reading: fixed point with `decimals` decimals when `10⁻⁴ ≤ |x| < 10⁶` (or
/// 0), scientific notation with `decimals` mantissa decimals otherwise (never 48-digit fixed
/// point), `+∞`/`−∞`/`NaN` for the rest.
///
/// # Example
/// `num(1.5e48, 6)` is `"1.500000e48"`, `num(926.697178996, 4)` is `"926.6972"`.
pub fn num(x: f64, decimals: usize) -> String {
    if x.is_nan() {
        "NaN".into()
    } else if x.is_infinite() {
        if x > 0.0 {
            "+∞".into()
        } else {
            "−∞".into()
        }
    } else if x == 0.0 || (1e-4..1e6).contains(&x.abs()) {
        format!("{x:.decimals$}")
    } else {
        format!("{x:.decimals$e}")
    }
}

fn interval(i: &GainInterval) -> String {
    let lo = i.lo.map_or("−∞".to_string(), |x| num(x, 6));
    let hi = i.hi.map_or("+∞".to_string(), |x| num(x, 6));
    format!("{lo} < k < {hi}")
}

fn complex(re: f64, im: f64) -> String {
    if im == 0.0 {
        num(re, 6)
    } else {
        format!(
            "{} {} {}j",
            num(re, 6),
            if im < 0.0 { "−" } else { "+" },
            num(im.abs(), 6)
        )
    }
}

pub fn analysis(out: &mut String, p: &Plant, a: &Analysis) -> Result<()> {
    writeln!(out, "Plant      G(s)·e^(−τs) = {p}")?;
    writeln!(
        out,
        "  order {}, delay τ = {}, open-loop RHP poles: {}",
        a.plant.order,
        fmt_real(a.plant.delay),
        a.plant.unstable_poles
    )?;
    let poles: Vec<String> = a
        .plant
        .distinct_poles
        .iter()
        .map(|z| match z.multiplicity {
            1 => complex(z.re, z.im),
            m => format!("{} (×{m})", complex(z.re, z.im)),
        })
        .collect();
    writeln!(out, "  poles: {}", poles.join(", "))?;
    if !a.plant.zeros.is_empty() {
        let zeros: Vec<String> = a.plant.zeros.iter().map(|z| complex(z.re, z.im)).collect();
        writeln!(out, "  zeros: {}", zeros.join(", "))?;
    }
    if let Some(g) = a.plant.dc_gain {
        writeln!(out, "  DC gain G(0) = {g:.6e}")?;
    }
    writeln!(out)?;
    writeln!(out, "Paper's conditions (Lemma 1 / Lemma 2 + Corollary 1)")?;
    let pc = &a.paper_condition;
    if pc.applies {
        if let Some(tb) = pc.tau_bound {
            writeln!(
                out,
                "  delay bound τ* = {tb:.4}: τ = {} {}",
                a.plant.delay,
                if pc.satisfied == Some(true) {
                    "satisfies it"
                } else {
                    "violates it"
                }
            )?;
        }
        if let Some([k1, k2]) = pc.gain_interval {
            writeln!(
                out,
                "  Corollary 1 interval (with the α scaling, docs/ERRATA.md §2): {} < k < {}",
                num(k1, 4),
                num(k2, 4)
            )?;
        } else if let (true, Some(k1), Some(k2)) = (pc.interval_empty, pc.k1, pc.k2) {
            writeln!(
                out,
                "  Corollary 1 interval (with the α scaling, docs/ERRATA.md §2): empty, k₁ = {} but k₂ = {} (|k₂| ≤ |k₁|; the corollary does not check this)",
                num(k1, 4),
                num(k2, 4)
            )?;
        }
    } else {
        writeln!(
            out,
            "  not applicable: the plant is not in the paper's class (one unstable real pole, two stable poles, constant numerator)"
        )?;
    }
    writeln!(out)?;
    writeln!(
        out,
        "Exact stabilising gain set (D-subdivision, confirmed by the spectral method: {})",
        if a.exact.confirmed { "yes" } else { "NO" }
    )?;
    if a.stabilizing_gains.is_empty() {
        writeln!(out, "  none: no static gain stabilises this plant")?;
    }
    for i in &a.stabilizing_gains {
        writeln!(out, "  {}", interval(i))?;
    }
    if let Some(b) = &a.best_gain {
        writeln!(
            out,
            "  best gain k = {}: spectral abscissa {} (decay e^({}·t))",
            num(b.k, 6),
            num(b.spectral_abscissa, 6),
            num(b.spectral_abscissa, 4)
        )?;
        if a.stabilizing_gains.iter().any(|i| {
            (i.lo.is_none() || i.hi.is_none())
                && i.lo.is_none_or(|l| l < b.k)
                && i.hi.is_none_or(|h| h > b.k)
        }) {
            writeln!(
                out,
                "  (its interval is unbounded: without delay the decay keeps improving with |k|; the gain shown is where the search stopped)"
            )?;
        }
    }
    writeln!(out)?;
    let ag = &a.agreement;
    match ag.existence_agrees {
        Some(true) if ag.note.is_empty() => writeln!(out, "Paper vs exact: agree")?,
        Some(_) | None if !ag.note.is_empty() => writeln!(out, "Paper vs exact: {}", ag.note)?,
        _ => {}
    }
    Ok(())
}

pub fn roots(
    out: &mut String,
    p: &Plant,
    fb: &delaystab::design::feedback::Feedback,
    what: &str,
    r: &RightmostRoots,
) -> Result<()> {
    match fb {
        delaystab::design::feedback::Feedback::Gain(k) => writeln!(
            out,
            "Rightmost roots of D(s) + k·N(s)·e^(−τs), k = {}, plant {p}",
            fmt_real(*k)
        )?,
        _ => writeln!(
            out,
            "Rightmost roots of {what}: D_c(s)·D(s) + N_c(s)·N(s)·e^(−τs) (C = N_c/D_c, \
             nothing cancelled), plant {p}"
        )?,
    }
    writeln!(out, "  {:>22} {:>22} {:>10}", "Re s", "Im s", "residual")?;
    for c in &r.roots {
        let mult = if c.multiplicity > 1 {
            format!(" (×{})", c.multiplicity)
        } else {
            String::new()
        };
        writeln!(
            out,
            "  {:>22.15} {:>22.15} {:>10.1e}{mult}",
            c.s.re, c.s.im, c.residual
        )?;
    }
    writeln!(
        out,
        "spectral abscissa {} ({}), discretisation N = {}",
        num(r.spectral_abscissa, 12),
        if r.spectral_abscissa < 0.0 {
            "stable"
        } else {
            "unstable"
        },
        r.nodes
    )?;
    Ok(())
}

/// `what` names the loop ("the static loop, k = 600", "the PID loop, kp = …").
pub fn margins(
    out: &mut String,
    p: &Plant,
    what: &str,
    fb: &delaystab::design::feedback::Feedback,
    m: &delaystab::freq::margins::Margins,
) -> Result<()> {
    let which = match fb {
        delaystab::design::feedback::Feedback::Gain(k) => {
            format!("the closed loop is unstable at k = {}", fmt_real(*k))
        }
        _ => format!("{what} is unstable"),
    };
    if !m.stable {
        // An unstable loop has no margins: say so first, then show the crossovers as data.
        writeln!(
            out,
            "UNSTABLE: {which} (exact gain set), so it has no gain, phase, delay or disk margin"
        )?;
        writeln!(out, "  plant {p}")?;
        for c in &m.gain_crossovers {
            writeln!(
                out,
                "  gain crossover |L| = 1 at ω = {}: arg L = {}° (data, not a margin)",
                num(c.omega, 6),
                num(c.phase_deg, 4)
            )?;
        }
        return Ok(());
    }
    writeln!(out, "Margins of {what}, plant {p}")?;
    writeln!(out, "  closed loop stable")?;
    if let Some(g) = &m.gain_margin {
        let lo = g.lower_factor.map_or("−∞".into(), |x| num(x, 6));
        let hi = g.upper_factor.map_or("+∞".into(), |x| num(x, 6));
        if matches!(fb, delaystab::design::feedback::Feedback::Gain(_)) {
            writeln!(
                out,
                "  gain margin: factors {lo} < f < {hi} keep it stable (interval {})",
                interval(&g.interval)
            )?;
        } else {
            writeln!(
                out,
                "  gain margin: factors {lo} < f < {hi} on the whole loop gain keep it stable"
            )?;
        }
    }
    for pm in &m.phase_margins {
        writeln!(
            out,
            "  phase margin {}° at ω = {} rad/unit time (extra delay to reach −1: {})",
            num(pm.degrees, 4),
            num(pm.omega, 6),
            num(pm.delay_to_instability, 6)
        )?;
    }
    if let Some(d) = &m.delay_margin {
        match (d.delay, d.omega) {
            (Some(dm), Some(w)) => writeln!(
                out,
                "  delay margin {} (roots reach the axis at ω = {})",
                num(dm, 6),
                num(w, 6)
            )?,
            _ => writeln!(out, "  delay margin: unlimited")?,
        }
    }
    let at = |w: f64| {
        if w.is_finite() {
            format!("ω = {}", num(w, 6))
        } else {
            "ω → ∞".to_string()
        }
    };
    if let (Some(ms), Some(mt)) = (&m.ms, &m.mt) {
        writeln!(
            out,
            "  Ms = max|1/(1+L)| = {} at {}; Mt = max|L/(1+L)| = {} at {}",
            num(ms.value, 6),
            at(ms.omega),
            num(mt.value, 6),
            at(mt.omega)
        )?;
    }
    if let Some(d) = &m.disk_margin {
        writeln!(
            out,
            "  disk margin α = {} at {}: gain × ({}, {}) or phase ±{}°, together",
            num(d.alpha, 6),
            at(d.omega),
            num(d.gain_factors.lo, 6),
            num(d.gain_factors.hi, 6),
            num(d.phase_deg, 4)
        )?;
    }
    Ok(())
}

pub fn simulation(out: &mut String, run: &LoopRun) -> Result<()> {
    let r = run.report();
    let v = &r.verdict;
    let sp = &v.spectrum;
    let word = |stable: bool| if stable { "stable" } else { "UNSTABLE" };
    let tr = &v.trajectory;
    let what = if tr.diverging {
        format!("diverges (max |y| = {:.3e})", tr.max_abs_y)
    } else if tr.converged {
        "converges".to_string()
    } else {
        "does not converge within t_end".to_string()
    };
    let sat = match tr.saturated_fraction {
        Some(f) => format!(", u at a limit {:.0} % of the run", 100.0 * f),
        None => String::new(),
    };
    if !v.agree {
        writeln!(
            out,
            "closed loop: DISAGREEMENT: {} is {} (spectral abscissa {}) but the trajectory {what}{sat}",
            sp.basis.describe(),
            word(sp.stable),
            num(sp.spectral_abscissa, 6)
        )?;
    } else if sp.basis == SpectrumBasis::Exact {
        writeln!(
            out,
            "closed loop: {} (spectral abscissa {}, from the exact spectrum)",
            word(sp.stable),
            num(sp.spectral_abscissa, 6)
        )?;
    } else {
        writeln!(
            out,
            "closed loop: {} (spectral abscissa {}, from {}); the trajectory {what}{sat}",
            word(sp.stable),
            num(sp.spectral_abscissa, 6),
            sp.basis.describe()
        )?;
    }
    if sp.basis != SpectrumBasis::Exact {
        writeln!(out, "trajectory test: {}", tr.test)?;
    }
    if let (Some(f), Some(nbar)) = (&r.f, r.nbar) {
        writeln!(out, "predictor: F = {f:?}, N̄ = {nbar}")?;
    }
    let s = &r.summary;
    if s.events.is_empty() {
        writeln!(
            out,
            "step-response figures: none (they are measured for step inputs only; a ramp, sine \
             or pwl input has no final value and no settling time)"
        )?;
    } else {
        writeln!(
            out,
            "peak y = {} at t = {}",
            num(s.peak, 6),
            num(s.peak_time, 4)
        )?;
        match s.settling_time {
            Some(t) => writeln!(out, "settling time (2 %) = {}", num(t, 4))?,
            None => writeln!(out, "settling time (2 %): not settled within t_end")?,
        }
        match s.steady_state_error {
            Some(e) => writeln!(out, "steady-state error r − y = {e:.6e}")?,
            None => writeln!(out, "steady-state error: not settled within t_end")?,
        }
    }
    for e in &s.events {
        let opt = |x: Option<f64>, unit: &str| {
            x.map_or("—".to_string(), |v| format!("{}{unit}", num(v, 4)))
        };
        writeln!(
            out,
            "  {} at t = {}: final value {:.6e} ({}); {}; rise {}; overshoot {}, undershoot {}; peak {:.6e} at +{:.4}",
            e.event,
            e.at,
            e.final_value,
            match e.final_value_basis {
                FinalValueBasis::Equilibrium => "equilibrium",
                FinalValueBasis::Trajectory => "trajectory estimate",
            },
            e.settling_time
                .map_or("not settled within t_end".to_string(), |t| format!(
                    "settling time {}",
                    num(t, 4)
                )),
            opt(e.rise_time, ""),
            opt(e.overshoot_pct, " %"),
            opt(e.undershoot_pct, " %"),
            e.peak,
            e.peak_time
        )?;
    }
    writeln!(out, "IAE = {}, ISE = {}", num(s.iae, 6), num(s.ise, 6))?;
    writeln!(
        out,
        "integrator: {} steps, {} rejected; {} output rows",
        r.steps, r.rejected_steps, r.rows
    )?;
    Ok(())
}

pub fn reproduce(
    out: &mut String,
    dir: &std::path::Path,
    s: &delaystab::report::reproduce::ReproduceData,
) -> Result<()> {
    writeln!(
        out,
        "The paper, reproduced: {} claims checked",
        s.claims.len()
    )?;
    for c in &s.claims {
        writeln!(
            out,
            "  [{}] {}\n      paper: {}\n      here:  {}",
            serde_json::to_string(&c.verdict)?.trim_matches('"'),
            c.claim,
            c.paper,
            c.computed
        )?;
    }
    writeln!(
        out,
        "wrote {} (open it in a browser), {} figures with CSV data, summary.json",
        dir.join("index.html").display(),
        s.figures.len()
    )?;
    Ok(())
}

pub fn design(
    out: &mut String,
    p: &Plant,
    d: &delaystab::design::summary::DesignReport,
) -> Result<()> {
    writeln!(
        out,
        "Predictor–controller design for {} ({} realisation), k = {}",
        p.pretty(6),
        d.realization,
        fmt_real(d.k)
    )?;
    writeln!(out, "  A = {:?}\n  B = {:?}\n  C = {:?}", d.a, d.b, d.c)?;
    writeln!(
        out,
        "  F = {:?}  (u = N̄·v − F·x̂, N̄ = {})",
        d.f,
        num(d.reference_gain, 6)
    )?;
    let poles: Vec<String> = d
        .closed_loop_poles
        .iter()
        .map(|z| complex(z.re, z.im))
        .collect();
    writeln!(out, "  eig(A − BF) = {}", poles.join(", "))?;
    let e = &d.existence;
    writeln!(
        out,
        "  error dynamics (15): spectral abscissa {}; k in the exact stabilising set: {}",
        num(e.error_spectral_abscissa, 6),
        e.k_in_stabilizing_set
    )?;
    if let (true, Some(tb)) = (e.paper.applies, e.paper.tau_bound) {
        writeln!(
            out,
            "  paper's condition (Theorem 1): τ < {tb:.4}: {}",
            if e.paper.satisfied == Some(true) {
                "holds"
            } else {
                "fails"
            }
        )?;
    }
    writeln!(
        out,
        "  whole scheme (τ̂ = τ): {} (spectral abscissa {})",
        if d.predictor_stable {
            "stable"
        } else {
            "UNSTABLE"
        },
        num(d.spectrum.spectral_abscissa, 6)
    )?;
    Ok(())
}

pub fn cstr(out: &mut String, r: &delaystab::report::cstr::CstrReport) -> Result<()> {
    writeln!(out, "CSTR steady states (by increasing T):")?;
    for (i, s) in r.steady_states.iter().enumerate() {
        let ev: Vec<String> = s.eigenvalues.iter().map(|e| complex(e.re, e.im)).collect();
        writeln!(
            out,
            "  [{i}] C_A = {:.6} lbmol/ft³, T = {:.4} °F, T_j = {:.4} °F, {}; eigenvalues {}",
            s.ca,
            s.t,
            s.tj,
            if s.stable { "stable" } else { "unstable" },
            ev.join(", ")
        )?;
    }
    writeln!(
        out,
        "Linearisation T_jf → C_A at [{}]: {}",
        r.chosen, r.transfer_function
    )?;
    writeln!(
        out,
        "Paper prints: 0.0646/((s − 1.1772)(s² + 10.51s + 29.26))·e^(−0.25s)"
    )?;
    writeln!(out, "{}", r.paper_comparison.verdict)?;
    Ok(())
}

/// `simulate --basin`: the step-size limit of convergence and how it was found.
pub fn basin(
    out: &mut String,
    b: &delaystab::analysis::basin::BasinLimit,
    opts: &delaystab::analysis::basin::BasinOptions,
) -> Result<()> {
    let signal = delaystab::sim::stepinfo::signal_name(b.signal);
    writeln!(
        out,
        "basin limit of a {signal} step at t = 0 (doubling from {}, then bisection to {} %; {} runs of {} time units):",
        num(opts.start, 6),
        num(opts.rel_tol * 100.0, 2),
        b.runs,
        num(opts.t_end, 2)
    )?;
    match b.fails {
        Some(f) => writeln!(
            out,
            "  converges for a step of {}; does not converge for {}",
            num(b.converges, 6),
            num(f, 6)
        )?,
        None => writeln!(
            out,
            "  converges for every step tried, up to {} (no limit found)",
            num(b.converges, 6)
        )?,
    }
    writeln!(
        out,
        "  convergence test: settled (within ±2 % of the final value over the last quarter of the \
         run, small end trend) and not diverging; a longer horizon can only lower the limit"
    )?;
    Ok(())
}
