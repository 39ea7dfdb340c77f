//! PID stabilising sets and certified tuning.

use super::{Builder, Verdict, g};
use crate::error::Result;

/// PID sets and tuning in the report: the exact (ki, kd) set at the paper's kp = 108 around the
/// predictor, the paper's and See et al.'s points, the tuned PID and the tuned predictor beside
/// the paper's designs ([`crate::report::pid_section`] computes; this writes).
pub(super) fn pid(b: &mut Builder) -> Result<()> {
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
            g(sec.tuned_pid.margins.ms.map_or(f64::NAN, |p| p.value))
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
