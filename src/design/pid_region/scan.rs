//! Boundary values of ki along one slab coordinate, and the slab decomposition (module docs
//! of [`super`]).

use super::pid_loop::PidLoop;
use super::{Plane, Window};
use crate::error::{Error, Param, Result};
use num_complex::Complex64;

/// One boundary value of ki at a slab coordinate.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Branch {
    /// The ki value.
    pub q: f64,
    /// Crossing frequency (0 for the `ki = 0` boundary).
    pub omega: f64,
    /// Change of the RHP count as ki increases through `q` (±1, ±2; 0 when degenerate).
    pub delta: i32,
    /// Rank by frequency among all `total` boundaries at this slab coordinate: a boundary's
    /// identity along the slab axis while `total` stays the same (roots of φ in ω cannot pass
    /// each other without being born or dying in pairs).
    pub rank: usize,
    pub total: usize,
}

/// A slab `[pa, pb]` with its boundary values at both edges and the midline.
#[derive(Debug, Clone)]
pub(crate) struct Slab {
    pub pa: f64,
    pub pb: f64,
    pub left: Vec<Branch>,
    pub right: Vec<Branch>,
    pub mid: Vec<Branch>,
}

/// `1/H(jω)` and its derivative in ω on a frequency grid.
struct Grid {
    w: Vec<f64>,
    inv_h: Vec<Complex64>,
    d_inv_h: Vec<Complex64>,
}

pub(crate) struct Scanner<'a> {
    lp: &'a PidLoop,
    plane: Plane,
    ws: f64,
    tau: f64,
    /// Spectral checks that could not be decided (their boundaries keep `delta = 0`).
    pub undecided: std::cell::Cell<usize>,
    /// Frequency points scanned by [`Scanner::slabs`] so far (at most [`MAX_SCAN_POINTS`]).
    scanned: std::cell::Cell<usize>,
}

/// The work limit of one plane's slab decomposition: frequency points evaluated over all its
/// boundary scans (a scan per slab edge and midline tried). A window where boundaries are
/// born or cross at very many slab coordinates, on a fine frequency grid (large gains: a high
/// frequency bound), is refused with [`Error::InvalidParameter`] naming it, within seconds,
/// rather than decomposed for minutes.
pub const MAX_SCAN_POINTS: usize = 20_000_000;

/// Largest doubling steps of the frequency bound search.
const DOUBLINGS: usize = 48;

impl<'a> Scanner<'a> {
    pub fn new(lp: &'a PidLoop, plane: Plane) -> Result<Scanner<'a>> {
        let tau = match lp.structure() {
            super::Structure::Alone => lp.plant().delay(),
            super::Structure::AroundPredictor(pc) => lp.plant().delay().max(pc.model_delay),
        };
        Ok(Scanner {
            lp,
            plane,
            ws: lp.omega_scale(),
            tau,
            undecided: std::cell::Cell::new(0),
            scanned: std::cell::Cell::new(0),
        })
    }

    /// A slab coordinate where a root comes from infinity (not across the axis): kd = 0 in
    /// the (ki, kd) plane with a derivative filter (the filter pole `−N·kp/kd` passes through
    /// ∞). Counts are not carried across it.
    pub fn barrier(&self) -> Option<f64> {
        (matches!(self.plane, Plane::KiKd { .. }) && self.lp.filter_n().is_some()).then_some(0.0)
    }

    fn lines(&self) -> bool {
        matches!(self.plane, Plane::KiKd { .. }) && self.lp.filter_n().is_none()
    }

    /// A frequency beyond which no boundary meets the box `|kp| ≤ kp_max`, `|ki| ≤ ki_max`,
    /// `|kd| ≤ kd_max`: at a boundary `|ki − kd ω²/(1+ω²T_f²)| = ω·|Im(1/H)|` and
    /// `|Re(1/H)| ≤ R(ω) = kp_max + min(N kp_max, kd_max ω/2)` (`kp_max` unfiltered), so once
    /// `ω·√(|1/H|² − R²)` exceeds twice `ki_max + min(kd_max ω², N kp_max ω/2)` at three
    /// successive doublings the search stops (|1/H| grows like ω^r, r ≥ 1, r ≥ 2 when kd ≠ 0
    /// unfiltered), at the first of the three, moved down by bisection to within 5 % of the
    /// last doubling where the test failed.
    pub fn omega_max_for(&self, kp_max: f64, ki_max: f64, kd_max: f64) -> Result<f64> {
        let n = self.lp.filter_n();
        // The filter's share of φ, kd·ω²T_f/(1 + ω²T_f²) = N·kp·x²/(1 + x²) with x = ω|T_f|,
        // is at most N·kp and at most |kd|·ω/2 (0 at kd = 0).
        let re_bound = |w: f64| kp_max + n.map_or(0.0, |n| (n * kp_max).min(0.5 * kd_max * w));
        let ki_max = if ki_max.is_finite() {
            ki_max
        } else {
            1e3 * kp_scale(self.lp)? * self.ws
        };
        let holds = |w: f64| {
            let ih = 1.0 / self.lp.h(Complex64::new(0.0, w)).norm();
            let re = re_bound(w);
            let lhs = w * (ih * ih - re * re).max(0.0).sqrt();
            let kd_term = match n {
                Some(n) => (kd_max * w * w).min(0.5 * n * kp_max * w),
                None => kd_max * w * w,
            };
            lhs > 2.0 * (ki_max + kd_term)
        };
        let mut w = self.ws;
        let (mut run, mut first, mut failed) = (0, w, None);
        for _ in 0..DOUBLINGS {
            if holds(w) {
                if run == 0 {
                    first = w;
                }
                run += 1;
                if run == 3 {
                    let Some(lo) = failed else { return Ok(first) };
                    let (w, _) = crate::num::root::bisect_predicate(
                        |x| Ok::<_, ()>(holds(x)),
                        first,
                        lo,
                        0.05 * lo,
                    )
                    .unwrap_or((first, lo));
                    return Ok(w);
                }
            } else {
                run = 0;
                failed = Some(w);
            }
            w *= 2.0;
        }
        Err(Error::NoConvergence {
            method: "PID boundary frequency bound",
            detail: "no frequency bound for the PID boundary search (is the loop neutral?)".into(),
        })
    }

    /// The frequency grid of the boundary search: from `10⁻⁴ω_s` in steps of 6 % (at most
    /// `π/(12τ)` and `ω_s/2`), starting with ω = 0 when `1/H(0)` is finite: `φ` is
    /// even in ω, so a sign change on `[0, 10⁻⁴ω_s]` is the one root of a boundary that leaves
    /// the corner `(kp, ki) = (−1/H(0), 0)` with `ω → 0` (`kp + 1/H(0) ∝ ω²`, `ki ∝ ω²`).
    fn grid(&self, wmax: f64) -> Grid {
        let mut w = vec![];
        if (1.0 / self.lp.h(Complex64::new(0.0, 0.0))).is_finite() {
            w.push(0.0);
        }
        let mut x = 1e-4 * self.ws;
        let cap = if self.tau > 0.0 {
            std::f64::consts::PI / (12.0 * self.tau)
        } else {
            f64::INFINITY
        };
        let cap = cap.min(0.05 * self.ws.max(1e-3) * 10.0);
        while x < wmax {
            w.push(x);
            x += (0.06 * x).min(cap).max(1e-9 * self.ws);
        }
        w.push(wmax);
        let (inv_h, d_inv_h) = w.iter().map(|&x| self.inv_h(x)).unzip();
        Grid { w, inv_h, d_inv_h }
    }

    /// `1/H(jω)` and `d/dω 1/H(jω) = −j·H'(jω)/H(jω)²`.
    fn inv_h(&self, w: f64) -> (Complex64, Complex64) {
        let s = Complex64::new(0.0, w);
        let ih = 1.0 / self.lp.h(s);
        (ih, -Complex64::i() * self.lp.dh(s) * ih * ih)
    }

    /// `φ(ω) = −Re(1/H(jω)) − kp − kd ω² T_f/(1 + ω²T_f²)`; boundaries at its roots.
    fn phi(kp: f64, kd: f64, tf: f64, w: f64, inv_h: Complex64) -> f64 {
        let wt2 = w * w * tf * tf;
        -inv_h.re - kp - kd * w * w * tf / (1.0 + wt2)
    }

    /// `dφ/dω`.
    fn dphi(kd: f64, tf: f64, w: f64, d_inv_h: Complex64) -> f64 {
        let q = 1.0 + w * w * tf * tf;
        -d_inv_h.re - kd * tf * 2.0 * w / (q * q)
    }

    fn check_gains(&self, kp: f64, kd: f64) -> Result<()> {
        if self.lp.filter_n().is_some() && kd != 0.0 && kp <= 0.0 {
            return Err(Error::invalid(
                crate::error::Param::Kp,
                format!("a derivative filter kd/(N kp) needs kp > 0 (got kp = {kp})"),
            ));
        }
        Ok(())
    }

    fn roots(&self, g: &Grid, kp: f64, kd: f64) -> Vec<f64> {
        let tf = self.lp.filter_time(kp, kd);
        let f = |w: f64| Self::phi(kp, kd, tf, w, 1.0 / self.lp.h(Complex64::new(0.0, w)));
        let vals: Vec<f64> =
            g.w.iter()
                .zip(&g.inv_h)
                .map(|(&w, &ih)| Self::phi(kp, kd, tf, w, ih))
                .collect();
        let slope = |i: usize| Self::dphi(kd, tf, g.w[i], g.d_inv_h[i]);
        let mut out = Vec::new();
        let mut pairs = Vec::new();
        for i in 1..g.w.len() {
            let (fa, fb) = (vals[i - 1], vals[i]);
            if fa == 0.0 {
                // ω = 0 is the ki = 0 boundary ([`Self::zero_branch`]), not a crossing at jω.
                if g.w[i - 1] > 0.0 {
                    out.push(g.w[i - 1]);
                }
            } else if fa * fb < 0.0 {
                out.push(illinois(&f, g.w[i - 1], g.w[i], fa, fb));
            } else if fb != 0.0 {
                pairs.clear();
                let a = (g.w[i - 1], fa, slope(i - 1));
                let b = (g.w[i], fb, slope(i));
                self.split_dip(kp, kd, tf, a, b, 0, &mut pairs);
                for &(a, b, fa, fb) in &pairs {
                    out.push(illinois(&f, a, b, fa, fb));
                }
            }
        }
        out
    }

    /// Sign changes of φ inside a grid step whose ends have the same sign: two roots closer
    /// than the step (a boundary pair born at a fold, e.g. where the growing `|1/H(jω)|`
    /// first reaches the filter's level `kp(1 + N)`). The step is bisected while the tangents
    /// at its ends, both turned towards 0, reach 0 before they cross (for a convex dip, the
    /// tangents bound φ from below, so a dip that stops short of them has no root).
    #[allow(clippy::too_many_arguments)]
    fn split_dip(
        &self,
        kp: f64,
        kd: f64,
        tf: f64,
        a: (f64, f64, f64),
        b: (f64, f64, f64),
        depth: usize,
        out: &mut Vec<(f64, f64, f64, f64)>,
    ) {
        let sg = a.1.signum();
        let (fa, da, fb, db) = (sg * a.1, sg * a.2, sg * b.1, sg * b.2);
        let h = b.0 - a.0;
        // Tangent from a reaches 0 at a + fa/|da| (da < 0); from b at b − fb/db (db > 0).
        let reach = da < 0.0 && db > 0.0 && fa / -da + fb / db <= 2.0 * h;
        if !reach || depth >= 40 || h <= 1e-13 * b.0.abs() {
            return;
        }
        let m = 0.5 * (a.0 + b.0);
        let (ih, dih) = self.inv_h(m);
        let mid = (m, Self::phi(kp, kd, tf, m, ih), Self::dphi(kd, tf, m, dih));
        if !(mid.1.is_finite() && mid.2.is_finite()) {
            return;
        }
        if mid.1 * a.1 < 0.0 {
            out.push((a.0, m, a.1, mid.1));
            out.push((m, b.0, mid.1, b.1));
            return;
        }
        if mid.1 == 0.0 {
            return; // a double root on the grid: a tangency (fold), no crossing
        }
        self.split_dip(kp, kd, tf, a, mid, depth + 1, out);
        self.split_dip(kp, kd, tf, mid, b, depth + 1, out);
    }

    /// The boundary at frequency ω > 0: ki and the crossing direction.
    fn branch(&self, kp: f64, kd: f64, w: f64) -> Branch {
        let s = Complex64::new(0.0, w);
        let h = self.lp.h(s);
        let tf = self.lp.filter_time(kp, kd);
        let ih = 1.0 / h;
        let ki = w * ih.im + kd * w * w / (1.0 + w * w * tf * tf);
        Branch {
            q: ki,
            omega: w,
            delta: 2 * self.direction(kp, ki, kd, s, h),
            rank: 0,
            total: 0,
        }
    }

    /// `sign Re(ds/dki)` at a root `s` on the axis; 0 when degenerate.
    fn direction(&self, kp: f64, ki: f64, kd: f64, s: Complex64, h: Complex64) -> i32 {
        let tf = self.lp.filter_time(kp, kd);
        let one = Complex64::new(1.0, 0.0);
        let c = kp * s * (one + tf * s) + ki * (one + tf * s) + kd * s * s;
        let cp = kp * (one + 2.0 * tf * s) + ki * tf + 2.0 * kd * s;
        let dh = self.lp.dh(s);
        let psi_s = one + 2.0 * tf * s + cp * h + c * dh;
        // ψ'(s) ≈ 0 relative to its terms: a multiple root on the axis (e.g. s = 0 at ki = 0
        // when kp = −1/H(0)); the first-order direction is undefined.
        let terms = 1.0 + (2.0 * tf * s).norm() + (cp * h).norm() + (c * dh).norm();
        if psi_s.norm() <= 1e-9 * terms {
            return 0;
        }
        let ds = -(one + tf * s) * h / psi_s;
        if !(ds.re.is_finite()) || ds.re.abs() <= 1e-10 * ds.norm() {
            0
        } else if ds.re > 0.0 {
            1
        } else {
            -1
        }
    }

    /// The `ki = 0` boundary (root at s = 0).
    fn zero_branch(&self, kp: f64, kd: f64) -> Option<Branch> {
        let h0 = self.lp.h(Complex64::new(0.0, 0.0));
        if !(h0.norm().is_finite() && h0.norm() > 0.0) {
            return None;
        }
        let d = self.direction(kp, 0.0, kd, Complex64::new(0.0, 0.0), h0);
        Some(Branch {
            q: 0.0,
            omega: 0.0,
            delta: d,
            rank: 0,
            total: 0,
        })
    }

    /// Boundaries whose crossing direction is degenerate (`delta = 0`: a multiple root on the
    /// axis, or a tangential crossing) get their count change measured instead: the spectral
    /// count just above minus just below the boundary (boundaries within `10⁻⁹` of each other
    /// are one crossing, the change put on the first), at points no farther than the
    /// neighbouring boundaries. Only the boundaries with ki in `band` are measured. A
    /// measurement the spectral checks cannot decide leaves the change 0 and is counted in
    /// [`Scanner::undecided`].
    pub fn resolve_degenerate(&self, p: f64, br: &mut [Branch], band: (f64, f64)) -> Result<()> {
        let (kp, kd) = self.plane.pk(p);
        let scale = br.iter().fold(kp_scale(self.lp)?, |a, b| a.max(b.q.abs()));
        let tol = 1e-9 * scale;
        let mut i = 0;
        while i < br.len() {
            let mut j = i + 1;
            while j < br.len() && br[j].q - br[j - 1].q <= tol {
                j += 1;
            }
            let in_band = br[i..j].iter().any(|b| b.q >= band.0 && b.q <= band.1);
            if in_band && br[i..j].iter().any(|b| b.delta == 0) {
                let (qa, qb) = (br[i].q, br[j - 1].q);
                let d = 0.05 * scale;
                let below = match i {
                    0 => qa - d,
                    _ => qa - d.min(0.5 * (qa - br[i - 1].q)),
                };
                let above = match br.get(j) {
                    None => qb + d,
                    Some(n) => qb + d.min(0.5 * (n.q - qb)),
                };
                let na = self.lp.spectral_verdict(kp, below, kd)?.rhp_roots();
                let nb = self.lp.spectral_verdict(kp, above, kd)?.rhp_roots();
                for b in &mut br[i..j] {
                    b.delta = 0;
                }
                match (na, nb) {
                    (Some(na), Some(nb)) => br[i].delta = nb as i32 - na as i32,
                    _ => self.undecided.set(self.undecided.get() + 1),
                }
            }
            i = j;
        }
        Ok(())
    }

    fn branches_on(&self, g: &Grid, p: f64) -> Result<Vec<Branch>> {
        let (kp, kd) = self.plane.pk(p);
        self.check_gains(kp, kd)?;
        let n = self.scanned.get() + g.w.len();
        if n > MAX_SCAN_POINTS {
            return Err(Error::invalid(
                Param::PidRangeX,
                format!(
                    "the D-subdivision of this window needs more than MAX_SCAN_POINTS = \
                     {MAX_SCAN_POINTS} frequency points of boundary scans ({} per scan up to \
                     ω = {:.3e}; boundaries born or crossing in it at many slab coordinates): \
                     pass a smaller window",
                    g.w.len(),
                    g.w.last().copied().unwrap_or(0.0)
                ),
            ));
        }
        self.scanned.set(n);
        let mut out: Vec<Branch> = self
            .roots(g, kp, kd)
            .into_iter()
            .map(|w| self.branch(kp, kd, w))
            .collect();
        out.extend(self.zero_branch(kp, kd));
        out.sort_by(|a, b| a.omega.total_cmp(&b.omega));
        let total = out.len();
        for (r, b) in out.iter_mut().enumerate() {
            (b.rank, b.total) = (r, total);
        }
        out.sort_by(|a, b| a.q.total_cmp(&b.q));
        Ok(out)
    }

    /// All boundary values at slab coordinate `p` (frequencies up to `wmax`).
    pub fn branches(&self, p: f64, wmax: f64) -> Result<Vec<Branch>> {
        let g = self.grid(wmax);
        let mut br = self.branches_on(&g, p)?;
        self.resolve_degenerate(p, &mut br, (f64::NEG_INFINITY, f64::INFINITY))?;
        Ok(br)
    }

    /// The slab decomposition of `[p_lo, p_hi]`, on the boundaries whose ki lies in the band
    /// `[q_lo − m, q_hi + m]`, `m = (q_hi − q_lo)/4`, around the window: the others cannot
    /// change a count inside the window without entering the band (where they split a slab
    /// as they enter), so a slab's cells are those of the band and its bottom cell is the
    /// band's lowest.
    pub fn slabs(
        &self,
        p_lo: f64,
        p_hi: f64,
        q_lo: f64,
        q_hi: f64,
        wmax: f64,
        n: usize,
    ) -> Result<Vec<Slab>> {
        let g = self.grid(wmax);
        if self.lines() {
            return self.line_slabs(&g, p_lo, p_hi, q_lo, q_hi);
        }
        let n = n.max(4);
        let mut ps: Vec<f64> = (0..=n)
            .map(|i| p_lo + (p_hi - p_lo) * i as f64 / n as f64)
            .collect();
        if let Some(b) = self.barrier().filter(|b| *b > p_lo && *b < p_hi) {
            ps.push(b);
            ps.sort_by(f64::total_cmp);
            ps.dedup();
        }
        let m = 0.25 * (q_hi - q_lo);
        let band = (q_lo - m, q_hi + m);
        let mut at = Vec::with_capacity(ps.len());
        for &p in &ps {
            at.push(Edge::new(self.branches_on(&g, p)?, band));
        }
        let mut out = Vec::new();
        let tol = 1e-9 * (p_hi - p_lo);
        for i in 0..n {
            self.refine(
                &g,
                band,
                (ps[i], &at[i]),
                (ps[i + 1], &at[i + 1]),
                tol,
                0,
                &mut out,
            )?;
        }
        Ok(out)
    }

    #[allow(clippy::too_many_arguments)]
    fn refine(
        &self,
        g: &Grid,
        band: (f64, f64),
        a: (f64, &Edge),
        b: (f64, &Edge),
        tol: f64,
        depth: usize,
        out: &mut Vec<Slab>,
    ) -> Result<()> {
        let pm = 0.5 * (a.0 + b.0);
        let all = self.branches_on(g, pm)?;
        let mid = Edge::new(all.clone(), band);
        // The same boundaries on the same sides of the band at both edges and the midline
        // (none born or dead, none passed through the band), in the same ki order in it.
        let same_len = a.1.sides == mid.sides && mid.sides == b.1.sides;
        let (oa, om, ob) = (order(&a.1.br), order(&mid.br), order(&b.1.br));
        let same_order = same_len && oa == om && om == ob;
        if same_order || (same_len && b.0 - a.0 <= tol) {
            // Degenerate crossings are measured between the neighbours of the full list.
            let mut all = all;
            self.resolve_degenerate(pm, &mut all, band)?;
            out.push(Slab {
                pa: a.0,
                pb: b.0,
                left: a.1.br.clone(),
                right: b.1.br.clone(),
                mid: in_band(all, band),
            });
            return Ok(());
        }
        if b.0 - a.0 <= tol || depth > 60 {
            return Ok(()); // a gap around a change of the number of boundaries
        }
        self.refine(g, band, a, (pm, &mid), tol, depth + 1, out)?;
        self.refine(g, band, (pm, &mid), b, tol, depth + 1, out)
    }

    /// Straight boundaries (unfiltered, fixed kp): slab edges at every intersection.
    fn line_slabs(
        &self,
        g: &Grid,
        p_lo: f64,
        p_hi: f64,
        q_lo: f64,
        q_hi: f64,
    ) -> Result<Vec<Slab>> {
        let (kp, _) = self.plane.pk(0.0);
        // (a, b, ω): ki = a·kd + b.
        let mut lines: Vec<(f64, f64, f64)> = self
            .roots(g, kp, 0.0)
            .into_iter()
            .map(|w| {
                let ih = 1.0 / self.lp.h(Complex64::new(0.0, w));
                (w * w, w * ih.im, w)
            })
            .collect();
        if self.zero_branch(kp, 0.0).is_some() {
            lines.push((0.0, 0.0, 0.0));
        }
        lines.retain(|&(a, b, _)| {
            let (y0, y1) = (a * p_lo + b, a * p_hi + b);
            y0.max(y1) >= q_lo && y0.min(y1) <= q_hi
        });
        let mut ps = vec![p_lo, p_hi];
        for i in 0..lines.len() {
            for j in i + 1..lines.len() {
                let da = lines[i].0 - lines[j].0;
                if da != 0.0 {
                    let p = (lines[j].1 - lines[i].1) / da;
                    if p > p_lo && p < p_hi {
                        ps.push(p);
                    }
                }
            }
        }
        ps.sort_by(f64::total_cmp);
        let tol = 1e-12 * (p_hi - p_lo);
        ps.dedup_by(|a, b| (*a - *b).abs() <= tol);
        let at = |p: f64| -> Vec<Branch> {
            let mut v: Vec<Branch> = lines
                .iter()
                .map(|&(a, b, w)| {
                    let q = a * p + b;
                    let s = Complex64::new(0.0, w);
                    let d = self.direction(kp, q, p, s, self.lp.h(s));
                    Branch {
                        q,
                        omega: w,
                        delta: if w > 0.0 { 2 * d } else { d },
                        rank: 0,
                        total: 0,
                    }
                })
                .collect();
            v.sort_by(|a, b| a.q.total_cmp(&b.q));
            v
        };
        let mut out = Vec::with_capacity(ps.len());
        for win in ps.windows(2) {
            let (pa, pb) = (win[0], win[1]);
            let pm = 0.5 * (pa + pb);
            let mut mid = at(pm);
            self.resolve_degenerate(pm, &mut mid, (f64::NEG_INFINITY, f64::INFINITY))?;
            out.push(Slab {
                pa,
                pb,
                left: at(pa),
                right: at(pb),
                mid,
            });
        }
        Ok(out)
    }

    /// A first window from the low-frequency boundaries: the intersections of the six lowest
    /// (ki, kd) lines (fixed kp), or the (kp, ki) curve up to its second return to ki = 0
    /// (fixed kd), expanded by 30 %.
    pub fn initial_window(&self) -> Result<Window> {
        let k0 = kp_scale(self.lp)?;
        let g = self.grid(40.0 * self.ws);
        let mut pts: Vec<[f64; 2]> = vec![];
        match self.plane {
            Plane::KiKd { kp } => {
                // Scales of the lowest boundary line ki = ω₁²kd + …: ki ~ kp·ω₁, kd ~ kp/ω₁.
                let w1 = self.roots(&g, kp, 0.0).first().copied().unwrap_or(self.ws);
                let k = if kp != 0.0 { kp.abs() } else { k0 };
                pts.push([10.0 * k * w1, 10.0 * k / w1]);
                pts.push([-10.0 * k * w1, -10.0 * k / w1]);
            }
            Plane::KpKi { kd } => {
                let mut returns = 0;
                let mut last = 0.0_f64;
                for (&w, ih) in g.w.iter().zip(&g.inv_h) {
                    let kp = -ih.re;
                    let ki = w * ih.im + kd * w * w;
                    if last != 0.0 && ki * last < 0.0 {
                        returns += 1;
                    }
                    last = ki;
                    pts.push([kp, ki]);
                    if returns >= 2 {
                        break;
                    }
                }
            }
        }
        let mut x = (f64::INFINITY, f64::NEG_INFINITY);
        let mut y = x;
        for v in &pts {
            if v[0].is_finite() && v[1].is_finite() {
                x = (x.0.min(v[0]), x.1.max(v[0]));
                y = (y.0.min(v[1]), y.1.max(v[1]));
            }
        }
        let fix = |r: (f64, f64), s: f64| {
            if r.1 - r.0 > 1e-12 * s {
                r
            } else {
                (r.0 - s, r.1 + s)
            }
        };
        let mut w = Window {
            x: fix(x, k0),
            y: fix(y, k0),
        }
        .expanded(0.3);
        if self.lp.filter_n().is_some() {
            if let Plane::KpKi { .. } = self.plane {
                w.x.0 = w.x.0.max(1e-6 * k0);
                if w.x.1 <= w.x.0 {
                    w.x.1 = w.x.0 + k0;
                }
            }
        }
        Ok(w)
    }
}

/// The boundaries of a slab edge in the band, and the side of the band of every boundary
/// (−1 below, 0 in, 1 above) in frequency order: a boundary's identity while their number
/// stays the same (roots of φ in ω cannot pass each other without being born or dying in
/// pairs).
struct Edge {
    br: Vec<Branch>,
    sides: Vec<i8>,
}

impl Edge {
    fn new(all: Vec<Branch>, band: (f64, f64)) -> Edge {
        let mut sides = vec![0i8; all.len()];
        for b in &all {
            sides[b.rank] = if b.q < band.0 {
                -1
            } else if b.q > band.1 {
                1
            } else {
                0
            };
        }
        Edge {
            br: in_band(all, band),
            sides,
        }
    }
}

/// The boundaries with ki in `band`.
fn in_band(mut v: Vec<Branch>, band: (f64, f64)) -> Vec<Branch> {
    v.retain(|b| b.q >= band.0 && b.q <= band.1);
    v
}

/// The boundaries' identities ([`Branch::rank`] of [`Branch::total`]) in ki order: two
/// boundaries crossed inside a slab change it.
fn order(v: &[Branch]) -> Vec<(usize, usize)> {
    v.iter().map(|b| (b.rank, b.total)).collect()
}

/// The identities of the boundaries, in frequency order (a slab's boundaries, whatever their
/// order in ki).
pub(crate) fn identities(v: &[Branch]) -> Vec<(usize, usize)> {
    let mut o = order(v);
    o.sort_unstable();
    o
}

/// A gain scale of the loop: `|1/H(0)|` (or `|1/H(jω_s)|` when `H(0)` is 0 or ∞).
pub(crate) fn kp_scale(lp: &PidLoop) -> Result<f64> {
    let ws = lp.omega_scale();
    let a = 1.0 / lp.h(Complex64::new(0.0, 0.0)).norm();
    let k = if a.is_finite() && a > 0.0 {
        a
    } else {
        1.0 / lp.h(Complex64::new(0.0, ws)).norm()
    };
    if k.is_finite() && k > 0.0 {
        Ok(k)
    } else {
        Err(Error::Singular {
            matrix: "the loop transfer C(s)H(s) (zero or undefined)",
            at: None,
        })
    }
}

/// Illinois (modified regula falsi) on a bracket with `fa·fb < 0` (private; to be replaced by
/// the `num` root finder).
fn illinois(f: &dyn Fn(f64) -> f64, mut a: f64, mut b: f64, mut fa: f64, mut fb: f64) -> f64 {
    for _ in 0..100 {
        let c = b - fb * (b - a) / (fb - fa);
        let fc = f(c);
        if fc == 0.0 || !fc.is_finite() {
            return c;
        }
        if fc * fb < 0.0 {
            a = b;
            fa = fb;
        } else {
            fa *= 0.5;
        }
        b = c;
        fb = fc;
        if (b - a).abs() <= 1e-14 * a.abs().max(b.abs()) {
            break;
        }
    }
    b
}
