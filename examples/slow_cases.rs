//! Timings of the differential harness's slow library calls (stabilizing_gains, margins).
//!
//! ```text
//! cargo run --release --example slow_cases
//! ```
//!
//! Prints, for each case, the wall time of one call and its answer (intervals, margins).

use std::time::Instant;

use delaystab::freq::margins::margins;
use delaystab::lti::Plant;
use delaystab::poly::Poly;
use delaystab::stability::gains::stabilizing_gains;

fn plant(num: &[f64], den: &[f64], tau: f64) -> Plant {
    Plant::new(Poly::new(num.to_vec()), Poly::new(den.to_vec()), tau).unwrap()
}

fn main() {
    let only: Option<usize> = std::env::args().nth(1).and_then(|a| a.parse().ok());
    // s²(s³ − 0.32987736 s² + 0.7011398647 s + 0.366589103), ascending.
    let p1 = plant(
        &[-0.05551],
        &[0.0, 0.0, 0.366589103, 0.7011398647, -0.32987736, 1.0],
        3.943e-5,
    );
    let p2 = plant(
        &[-23.633, -31.741, -7.6913, 4.7615, 2.4295, 0.2925],
        &[0.0, 0.0, 0.178349, -0.293102, 1.860556, -2.990932, 1.0],
        110.0,
    );
    let p3 = plant(&[0.6], &[0.0, 1.0], 7721.0);
    let p4 = plant(&[26.66], &[0.0, 1.0], 0.08181);
    let p5 = plant(&[5.423], &[0.05408, -0.5199, 1.0], 1706.0);
    let mut cases: Vec<(&str, &Plant, Option<f64>)> = vec![
        ("gains  scaling-18 tau=3.943e-5", &p1, None),
        ("gains  any_delay-16 tau=110", &p2, None),
    ];
    for k in [0.1232, -0.1232, 1.232, -1.232] {
        cases.push(("margins any_delay-16", &p2, Some(k)));
    }
    cases.push(("margins 0.6/s tau=7721", &p3, Some(1.667e-10)));
    cases.push(("margins 26.66/s tau=0.08181", &p4, Some(3.751e-6)));
    cases.push((
        "margins 5.423/(s2-.52s+.054) tau=1706",
        &p5,
        Some(-2.608e-5),
    ));
    for (i, (name, p, k)) in cases.iter().enumerate() {
        if only.is_some_and(|o| o != i) {
            continue;
        }
        let t = Instant::now();
        let ans = match k {
            None => {
                let g = stabilizing_gains(p).unwrap();
                format!(
                    "intervals {:?} confirmed {} crossings {} search_limit {:.4e} gain_limit {:?} checks {}",
                    g.intervals,
                    g.confirmed,
                    g.crossings.len(),
                    g.search_limit,
                    g.gain_limit,
                    g.confirmations.len()
                )
            }
            Some(k) => {
                let m = margins(p, *k).unwrap();
                format!(
                    "k {k:e} stable {} gm {:?} dm {:?} ms {:?} mt {:?} disk {:?} pm {:?}",
                    m.stable,
                    m.gain_margin,
                    m.delay_margin,
                    m.ms,
                    m.mt,
                    m.disk_margin,
                    m.phase_margins
                )
            }
        };
        println!(
            "[{i}] {name}: {:.3} s\n    {ans}",
            t.elapsed().as_secs_f64()
        );
    }
}
