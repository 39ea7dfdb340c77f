//! Seeded random problems: plants of order 1–8 written as factors, delays across the plant's
//! time scale, gains across and around the answer. The coefficients are multiplied out here,
//! not by the library, so a case is a plain list of numbers.

use delaystab::num::rng::SplitMix64;

/// A plant `α·Π(zeros)/Π(poles)·e^(−τs)` in factors, with its multiplied-out coefficients.
#[derive(Debug, Clone)]
pub struct Case {
    /// Ascending numerator coefficients.
    pub num: Vec<f64>,
    /// Ascending denominator coefficients, monic.
    pub den: Vec<f64>,
    /// Delay.
    pub tau: f64,
    /// The plant as the CLI parses it (factors, then `exp(-τ*s)`).
    pub expr: String,
    /// Largest pole or zero modulus (the plant's frequency scale ρ, 1/ρ its time scale).
    pub rho: f64,
}

/// `p · (s − r)` on ascending coefficients.
fn times_linear(p: &[f64], r: f64) -> Vec<f64> {
    let mut q = vec![0.0; p.len() + 1];
    for (i, c) in p.iter().enumerate() {
        q[i + 1] += c;
        q[i] -= r * c;
    }
    q
}

/// `p · (s² + b s + c)` on ascending coefficients.
fn times_quadratic(p: &[f64], b: f64, c: f64) -> Vec<f64> {
    let mut q = vec![0.0; p.len() + 2];
    for (i, x) in p.iter().enumerate() {
        q[i + 2] += x;
        q[i + 1] += b * x;
        q[i] += c * x;
    }
    q
}

/// A factor list and its product.
#[derive(Default)]
struct Factors {
    coeffs: Vec<f64>,
    text: Vec<String>,
    rho: f64,
}

impl Factors {
    fn new() -> Self {
        Factors {
            coeffs: vec![1.0],
            text: Vec::new(),
            rho: 0.0,
        }
    }
    fn real(&mut self, r: f64) {
        self.coeffs = times_linear(&self.coeffs, r);
        self.text.push(if r == 0.0 {
            "s".into()
        } else if r > 0.0 {
            format!("(s-{r})")
        } else {
            format!("(s+{})", -r)
        });
        self.rho = self.rho.max(r.abs());
    }
    /// The pair with damping ζ and natural frequency ω_n: s² + 2ζω_n s + ω_n².
    fn pair(&mut self, zeta: f64, wn: f64) {
        let (b, c) = (2.0 * zeta * wn, wn * wn);
        self.coeffs = times_quadratic(&self.coeffs, b, c);
        let bt = if b >= 0.0 {
            format!("+{b}*s")
        } else {
            format!("-{}*s", -b)
        };
        self.text.push(format!("(s^2{bt}+{c})"));
        self.rho = self.rho.max(wn);
    }
    fn degree(&self) -> usize {
        self.coeffs.len() - 1
    }
    fn product(&self) -> String {
        if self.text.is_empty() {
            "1".into()
        } else {
            self.text.join("*")
        }
    }
}

/// Uniform in `[lo, hi)`.
pub fn uniform(r: &mut SplitMix64, lo: f64, hi: f64) -> f64 {
    lo + (hi - lo) * r.next_f64()
}

/// `10^u`, u uniform in `[lo, hi)`.
pub fn log_uniform(r: &mut SplitMix64, lo: f64, hi: f64) -> f64 {
    10f64.powf(uniform(r, lo, hi))
}

/// Rounded to 4 significant digits (cases stay short to type and to read).
fn round4(x: f64) -> f64 {
    if x == 0.0 {
        return 0.0;
    }
    let e = x.abs().log10().floor() as i32 - 3;
    let m = 10f64.powi(-e);
    (x * m).round() / m
}

/// A random plant of order `1..=max_order` with a delay `τ = τ_rel/ρ`,
/// `τ_rel = 10^U(τ_lo, τ_hi)` (0 when `τ_lo` is −∞).
pub fn plant(r: &mut SplitMix64, max_order: usize, tau_rel: f64) -> Case {
    let n = 1 + (r.next_u64() as usize) % max_order;
    let mut den = Factors::new();
    while den.degree() < n {
        let left = n - den.degree();
        let u = r.next_f64();
        if left >= 2 && u < 0.4 {
            // Complex pair: lightly damped, well damped or unstable.
            let zeta = match r.next_u64() % 4 {
                0 => round4(log_uniform(r, -3.0, -1.0)),
                1 => round4(uniform(r, 0.1, 0.95)),
                2 => -round4(uniform(r, 0.02, 0.6)),
                _ => round4(uniform(r, -0.1, 0.1)),
            };
            den.pair(zeta, round4(log_uniform(r, -0.5, 0.7)));
        } else if left >= 2 && u < 0.5 && !den.text.is_empty() {
            // A repeated real pole.
            let p = round4(uniform(r, -3.0, 3.0));
            den.real(p);
            den.real(p);
        } else if u < 0.55 {
            den.real(0.0);
        } else {
            let sign = if r.next_f64() < 0.5 { 1.0 } else { -1.0 };
            den.real(sign * round4(log_uniform(r, -1.0, 0.6)));
        }
    }
    // Zeros: none mostly; minimum or non-minimum phase.
    let m = match r.next_u64() % 4 {
        0 | 1 => 0,
        _ => (r.next_u64() as usize) % n,
    };
    let mut num = Factors::new();
    while num.degree() < m {
        let sign = if r.next_f64() < 0.6 { -1.0 } else { 1.0 };
        num.real(sign * round4(log_uniform(r, -1.0, 0.6)));
    }
    let alpha = round4(log_uniform(r, -1.5, 1.5)) * if r.next_f64() < 0.85 { 1.0 } else { -1.0 };
    let rho = den.rho.max(num.rho).max(0.1);
    let tau = round4(tau_rel / rho);
    let num_c: Vec<f64> = num.coeffs.iter().map(|c| alpha * c).collect();
    let zeros = if m == 0 {
        String::new()
    } else {
        format!("*{}", num.product())
    };
    let expr = format!("{alpha}{zeros}/({})*exp(-{tau}*s)", den.product());
    Case {
        num: num_c,
        den: den.coeffs,
        tau,
        expr,
        rho,
    }
}
