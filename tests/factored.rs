//! Factored plants keep their factors: poles with exact multiplicities, the
//! conditioning warning for expanded polynomials, and the exact gain sets of high-multiplicity
//! plants against an independent computation from the factors written in this file.

use delaystab::lti::{Plant, parse_plant};
use delaystab::poly::Poly;
use delaystab::stability::gains::{GainOptions, GainSet, stabilizing_gains_with};
use num_complex::Complex64;
use std::f64::consts::PI;

/// A plant `gain / Π (s − p)^m · e^(−τs)` with real poles, for the independent computation.
struct Factors {
    gain: f64,
    poles: Vec<(f64, u32)>,
    tau: f64,
}

impl Factors {
    fn expr(&self) -> String {
        let f: Vec<String> = self
            .poles
            .iter()
            .map(|&(p, m)| format!("(s-({p}))^{m}"))
            .collect();
        format!("{}/({})*exp(-{}*s)", self.gain, f.join("*"), self.tau)
    }

    fn plant(&self) -> Plant {
        parse_plant(&self.expr()).unwrap()
    }

    /// `G(jω)e^(−jωτ)` from the factors, in polar form.
    fn loop_value(&self, w: f64) -> Complex64 {
        let (mut r, mut a) = (self.gain.abs(), if self.gain < 0.0 { PI } else { 0.0 });
        for &(p, m) in &self.poles {
            r /= (w * w + p * p).sqrt().powi(m as i32);
            a -= f64::from(m) * w.atan2(-p);
        }
        Complex64::from_polar(r, a - w * self.tau)
    }

    /// The continuous phase of `G(jω)e^(−jωτ)` on ω > 0 (each `arg(jω − p) ∈ (0, π)`).
    fn phase(&self, w: f64) -> f64 {
        let lead = if self.gain < 0.0 { PI } else { 0.0 };
        lead - self
            .poles
            .iter()
            .map(|&(p, m)| f64::from(m) * w.atan2(-p))
            .sum::<f64>()
            - w * self.tau
    }

    /// `|D(jω)|/|gain|`: the crossing gain's modulus, increasing in ω.
    fn gain_modulus(&self, w: f64) -> f64 {
        self.poles
            .iter()
            .map(|&(p, m)| (w * w + p * p).sqrt().powi(m as i32))
            .product::<f64>()
            / self.gain.abs()
    }

    /// Sign of `Re ds/dk` at a crossing `jω` with gain k: `ds/dk = 1/(k(R + τ))`,
    /// `R = Σ m/(s − p)` (no zeros here). Source: Cooke & van den Driessche (1986).
    fn moves_right(&self, w: f64, k: f64) -> bool {
        let s = Complex64::new(0.0, w);
        let r: Complex64 = self
            .poles
            .iter()
            .map(|&(p, m)| f64::from(m) / (s - p))
            .sum();
        (1.0 / (k * (r + self.tau))).re > 0.0
    }

    /// Crossings `(ω, k)` with `|k| < limit`, by a uniform scan of the phase and bisection.
    fn crossings(&self, limit: f64) -> Vec<(f64, f64)> {
        let mut out = Vec::new();
        if self.poles.iter().all(|p| p.0 != 0.0) {
            let d0: f64 = self
                .poles
                .iter()
                .map(|&(p, m)| (-p).powi(m as i32))
                .product();
            let k0 = -d0 / self.gain;
            if k0.abs() < limit {
                out.push((0.0, k0));
            }
        }
        // Ω with |k(Ω)| = limit, by bisection on the increasing modulus.
        let (mut lo, mut hi) = (0.0, 1.0);
        while self.gain_modulus(hi) < limit {
            hi *= 2.0;
        }
        for _ in 0..200 {
            let m = 0.5 * (lo + hi);
            if self.gain_modulus(m) < limit {
                lo = m;
            } else {
                hi = m;
            }
        }
        let omega = hi;
        // |θ′| ≤ τ + Σ m/|p|: steps of 0.2/that change θ by less than π.
        let slope = self.tau
            + self
                .poles
                .iter()
                .map(|&(p, m)| f64::from(m) / p.abs())
                .sum::<f64>();
        let n = ((omega * slope / 0.2).ceil() as usize).max(1000);
        let h = omega / n as f64;
        let mut a = 1e-12 * omega;
        let mut ta = self.phase(a);
        for i in 1..=n {
            let b = i as f64 * h;
            let tb = self.phase(b);
            let (ja, jb) = ((ta / PI).floor(), (tb / PI).floor());
            if ja != jb {
                let level = ja.max(jb) * PI;
                let (mut x, mut y) = (a, b);
                for _ in 0..200 {
                    let m = 0.5 * (x + y);
                    if (self.phase(m) - level).signum() == (ta - level).signum() {
                        x = m;
                    } else {
                        y = m;
                    }
                }
                let w = 0.5 * (x + y);
                let l = self.loop_value(w);
                // The loop is real there: −1/L is the crossing gain.
                assert!(l.im.abs() <= 1e-9 * l.norm(), "{w}: {l}");
                let k = -1.0 / l.re;
                if k.abs() < limit {
                    out.push((w, k));
                }
            }
            (a, ta) = (b, tb);
        }
        out.sort_by(|x, y| x.1.total_cmp(&y.1));
        out
    }

    /// Stabilising intervals within `|k| < limit`: the RHP count is the open-loop one at
    /// k = 0 and changes by ±1 (ω = 0) or ±2 at each crossing, by its direction.
    fn intervals(&self, limit: f64) -> Vec<(f64, f64)> {
        let cr = self.crossings(limit);
        let c0: i64 = self
            .poles
            .iter()
            .filter(|p| p.0 > 0.0)
            .map(|p| i64::from(p.1))
            .sum();
        let moved = |&(w, k): &(f64, f64)| -> i64 {
            let sz = if w == 0.0 { 1 } else { 2 };
            // As k increases through the crossing, roots enter the RHP iff Re ds/dk > 0.
            if self.moves_right(w, k) { sz } else { -sz }
        };
        let mut edges = vec![-limit];
        edges.extend(cr.iter().map(|c| c.1));
        edges.push(limit);
        // Count on each segment, anchored at the segment containing k = 0.
        let zero_seg = cr.iter().filter(|c| c.1 < 0.0).count();
        let mut count = vec![0i64; cr.len() + 1];
        count[zero_seg] = c0;
        for i in zero_seg..cr.len() {
            count[i + 1] = count[i] + moved(&cr[i]);
        }
        for i in (0..zero_seg).rev() {
            count[i] = count[i + 1] - moved(&cr[i]);
        }
        (0..=cr.len())
            .filter(|&i| count[i] == 0)
            .map(|i| (edges[i], edges[i + 1]))
            .collect()
    }
}

fn exact_set(p: &Plant) -> GainSet {
    let opts = GainOptions {
        confirm: false,
        unstable_checks: 0,
    };
    stabilizing_gains_with(p, &opts).unwrap()
}

fn close(a: f64, b: f64, rel: f64) -> bool {
    (a - b).abs() <= rel * a.abs().max(b.abs()) + 1e-12
}

/// Source: closed form — (s − 1)^k has the single pole 1 of multiplicity k.
#[test]
fn powers_of_s_minus_1_have_exact_poles() {
    for k in 1..=20u32 {
        let p = parse_plant(&format!("1/(s-1)^{k}*exp(-0.1*s)")).unwrap();
        let poles = p.poles().unwrap();
        assert_eq!(poles.len(), k as usize);
        assert!(
            poles.iter().all(|z| *z == Complex64::new(1.0, 0.0)),
            "{k}: {poles:?}"
        );
        let g = p.pole_groups().unwrap();
        assert_eq!(g.len(), 1);
        assert_eq!(
            (g[0].re, g[0].im, g[0].multiplicity),
            (1.0, 0.0, k as usize)
        );
        assert_eq!(p.unstable_poles().unwrap(), k as usize);
        let c = p.conditioning().unwrap();
        assert!(
            c.warning.is_none() && c.condition_estimate == 1.0,
            "{k}: {c:?}"
        );
        // The same coefficients without factors: the roots scatter, and the warning says so.
        let e = Plant::new(p.num().clone(), p.den().clone(), 0.1).unwrap();
        let spread = e
            .poles()
            .unwrap()
            .iter()
            .map(|z| (z - 1.0).norm())
            .fold(0.0, f64::max);
        let c = e.conditioning().unwrap();
        if k >= 3 {
            assert!(c.warning.is_some(), "{k}: {c:?}");
            // The estimate accounts for the scatter seen: κ·u ≥ the observed relative error.
            assert!(
                c.relative_error >= spread,
                "{k}: {} < {spread}",
                c.relative_error
            );
        }
    }
}

/// Source: closed form — (s + 1)^8 (s − 2): −1 eight times, 2 once.
#[test]
fn eightfold_stable_pole_and_one_unstable() {
    for text in [
        "1/((s+1)^8*(s-2))",
        "1/((s+1)^4 (s+1)^4 (s-2)) e^(-0.01s)",
        "(s+1)^-8/(s-2)",
    ] {
        let p = parse_plant(text).unwrap();
        let g = p.pole_groups().unwrap();
        assert_eq!(g.len(), 2, "{text}: {g:?}");
        assert_eq!((g[0].re, g[0].multiplicity), (2.0, 1), "{text}");
        assert_eq!((g[1].re, g[1].multiplicity), (-1.0, 8), "{text}");
        assert_eq!(p.unstable_poles().unwrap(), 1);
        // The expanded coefficients are still the product's: (s+1)^8(s−2) at s = 1 is −256.
        assert!((p.den().eval(1.0) + 256.0).abs() < 1e-9);
    }
}

/// Source: closed form in polar coordinates — |G(jω)| = |jω − 1|^−20, arg G = −20·arg(jω − 1).
#[test]
fn frequency_response_from_the_factors() {
    let p = parse_plant("1/(s-1)^20*exp(-0.1*s)").unwrap();
    let f = Factors {
        gain: 1.0,
        poles: vec![(1.0, 20)],
        tau: 0.1,
    };
    for w in [1e-3, 0.1, 1.0, 3.0, 10.0, 100.0] {
        let (a, b) = (p.freq_response(w), f.loop_value(w));
        assert!((a - b).norm() <= 1e-13 * b.norm(), "{w}: {a} vs {b}");
    }
}

/// Source: second computation — the gain sets of factored high-multiplicity plants against
/// crossings found from the factors by a uniform phase scan with bisection, counted with the
/// crossing directions of Cooke & van den Driessche (1986), up to the library's gain limit.
#[test]
fn gain_sets_match_a_computation_from_the_factors() {
    let mut cases: Vec<Factors> = [1u32, 2, 3, 5, 8, 12, 16, 20]
        .iter()
        .map(|&k| Factors {
            gain: 1.0,
            poles: vec![(1.0, k)],
            tau: 0.1,
        })
        .collect();
    for tau in [0.01, 0.1] {
        cases.push(Factors {
            gain: 1.0,
            poles: vec![(-1.0, 8), (2.0, 1)],
            tau,
        });
    }
    cases.push(Factors {
        gain: 1.0,
        poles: vec![(-1.0, 4), (0.2, 1)],
        tau: 0.1,
    });
    cases.push(Factors {
        gain: -2.5,
        poles: vec![(-1.0, 3), (0.5, 1)],
        tau: 0.2,
    });
    let mut nonempty = 0;
    for f in &cases {
        let set = exact_set(&f.plant());
        let limit = set.gain_limit.expect("τ > 0 has a gain limit");
        let mine = f.crossings(limit);
        let lib: Vec<(f64, f64)> = set
            .crossings
            .iter()
            .filter(|c| c.gain.abs() < limit && c.gain != 0.0)
            .map(|c| (c.omega, c.gain))
            .collect();
        // The library stops each side at the crossing after which the count stays positive
        // (module docs of `gains`): its list is, per sign of k, a prefix of ours by |k|.
        for side in [-1.0, 1.0] {
            let pick = |v: &[(f64, f64)]| -> Vec<(f64, f64)> {
                let mut v: Vec<_> = v.iter().copied().filter(|c| c.1 * side > 0.0).collect();
                v.sort_by(|a, b| a.1.abs().total_cmp(&b.1.abs()));
                v
            };
            let (m, l) = (pick(&mine), pick(&lib));
            assert!(l.len() <= m.len(), "{}: {m:?} vs {l:?}", f.expr());
            assert!(!l.is_empty() || f.tau == 0.0, "{}: no crossing", f.expr());
            for (a, b) in m.iter().zip(&l) {
                assert!(close(a.0, b.0, 1e-9), "{}: ω {a:?} vs {b:?}", f.expr());
                assert!(close(a.1, b.1, 1e-8), "{}: k {a:?} vs {b:?}", f.expr());
            }
        }
        let want = f.intervals(limit);
        let got: Vec<(f64, f64)> = set
            .intervals
            .iter()
            .map(|i| (i.lo.unwrap_or(-limit), i.hi.unwrap_or(limit)))
            .collect();
        assert_eq!(want.len(), got.len(), "{}: {want:?} vs {got:?}", f.expr());
        for (a, b) in want.iter().zip(&got) {
            assert!(
                close(a.0, b.0, 1e-8) && close(a.1, b.1, 1e-8),
                "{}",
                f.expr()
            );
        }
        nonempty += usize::from(!want.is_empty());
        assert_eq!(
            set.open_loop_rhp_poles,
            f.poles
                .iter()
                .filter(|p| p.0 > 0.0)
                .map(|p| p.1 as usize)
                .sum::<usize>()
        );
    }
    assert!(nonempty >= 2, "the cases must include stabilisable plants");
}

/// Source: second computation — Wilkinson's condition numbers of W₁₀ = Π(s − i), i = 1..10,
/// evaluated in this test at the exact integer roots, against the library's estimate at the
/// computed roots (Wilkinson 1963, Ch. 2; Gautschi 1973).
#[test]
fn condition_estimate_of_wilkinsons_polynomial() {
    let roots: Vec<f64> = (1..=10).map(f64::from).collect();
    let mut c = vec![1.0f64];
    for &r in &roots {
        let mut n = vec![0.0; c.len() + 1];
        for (i, &ci) in c.iter().enumerate() {
            n[i + 1] += ci;
            n[i] -= r * ci;
        }
        c = n;
    }
    let kappa = roots
        .iter()
        .map(|&r| {
            let sum: f64 = c
                .iter()
                .enumerate()
                .map(|(i, a)| a.abs() * r.powi(i as i32))
                .sum();
            let dp: f64 = roots.iter().filter(|&&q| q != r).map(|q| r - q).product();
            sum / (r * dp.abs())
        })
        .fold(0.0, f64::max);
    let p = Plant::new(Poly::constant(1.0), Poly::new(c), 0.0).unwrap();
    let est = p.conditioning().unwrap();
    assert!(
        close(est.condition_estimate, kappa, 1e-3),
        "{est:?} vs {kappa}"
    );
    // W₁₀: κ ≈ 2.3e6, κ·u ≈ 3e−10 — below the warning threshold; (s − 1)^10 is far worse.
    assert!(kappa > 1e6 && est.warning.is_none(), "{kappa}");
}
