//! Initial history `φ` and the stored solution: a ring buffer of dense-output segments.

/// Boxed history function: `phi(t, out)` writes `x(t)` for `t ≤ t0`.
pub type HistoryFn = Box<dyn Fn(f64, &mut [f64]) + Send + Sync>;

/// Initial history `x(t) = φ(t)`, `t ≤ t0`. The initial state is `φ(t0)`.
pub enum History {
    /// `φ(t) = c` for all `t ≤ t0`.
    Constant(Vec<f64>),
    /// `φ(t)` given by a function writing into its output slice.
    Function(HistoryFn),
}

impl History {
    pub(super) fn eval(&self, t: f64, out: &mut [f64]) {
        match self {
            History::Constant(c) => out.copy_from_slice(c),
            History::Function(f) => f(t, out),
        }
    }
}

impl std::fmt::Debug for History {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            History::Constant(c) => f.debug_tuple("Constant").field(c).finish(),
            History::Function(_) => f.write_str("Function(..)"),
        }
    }
}

/// Evaluates components `r` of one interleaved coefficient block (`r1..r5` per component) at
/// `θ`: `r1 + θ(r2 + (1−θ)(r3 + θ(r4 + (1−θ) r5)))`.
#[inline]
pub(super) fn eval_block(block: &[f64], th: f64, r: std::ops::Range<usize>, out: &mut [f64]) {
    let th1 = 1.0 - th;
    let c = &block[5 * r.start..5 * r.end];
    for (o, q) in out.iter_mut().zip(c.chunks_exact(5)) {
        *o = q[0] + th * (q[1] + th1 * (q[2] + th * (q[3] + th1 * q[4])));
    }
}

/// Ring buffer of dense-output segments `[t_start, t_start + h]`: 5 coefficients per component,
/// interleaved (`r1..r5` of component `i` at `[5i, 5i + 5)` of the segment's block), so a
/// lookup of a few components touches one contiguous run of memory.
pub(super) struct Segments {
    n: usize,
    start: Vec<f64>,
    h: Vec<f64>,
    inv_h: Vec<f64>,
    coef: Vec<f64>,
    head: usize,
    pub(super) len: usize,
}

impl Segments {
    pub(super) fn new(n: usize, cap: usize) -> Self {
        let cap = cap.max(4);
        Segments {
            n,
            start: vec![0.0; cap],
            h: vec![0.0; cap],
            inv_h: vec![0.0; cap],
            coef: vec![0.0; cap * 5 * n],
            head: 0,
            len: 0,
        }
    }

    fn cap(&self) -> usize {
        self.start.len()
    }

    fn slot(&self, i: usize) -> usize {
        let p = self.head + i;
        if p >= self.cap() { p - self.cap() } else { p }
    }

    pub(super) fn start_of(&self, i: usize) -> f64 {
        self.start[self.slot(i)]
    }

    pub(super) fn end_of(&self, i: usize) -> f64 {
        let s = self.slot(i);
        self.start[s] + self.h[s]
    }

    /// Doubles the capacity, linearising the ring (rare: amortised O(1)).
    fn grow(&mut self) {
        let (cap, w) = (self.cap(), 5 * self.n);
        let mut start = vec![0.0; 2 * cap];
        let mut h = vec![0.0; 2 * cap];
        let mut inv_h = vec![0.0; 2 * cap];
        let mut coef = vec![0.0; 2 * cap * w];
        for i in 0..self.len {
            let s = self.slot(i);
            start[i] = self.start[s];
            h[i] = self.h[s];
            inv_h[i] = self.inv_h[s];
            coef[i * w..(i + 1) * w].copy_from_slice(&self.coef[s * w..(s + 1) * w]);
        }
        self.start = start;
        self.h = h;
        self.inv_h = inv_h;
        self.coef = coef;
        self.head = 0;
    }

    /// Appends a segment; returns the mutable coefficient block to fill (interleaved layout).
    pub(super) fn push(&mut self, t: f64, h: f64) -> &mut [f64] {
        if self.len == self.cap() {
            self.grow();
        }
        let s = self.slot(self.len);
        self.len += 1;
        self.start[s] = t;
        self.h[s] = h;
        self.inv_h[s] = 1.0 / h;
        let w = 5 * self.n;
        &mut self.coef[s * w..(s + 1) * w]
    }

    pub(super) fn pop_front(&mut self) {
        if self.len > 0 {
            self.head = self.slot(1);
            self.len -= 1;
        }
    }

    /// Evaluates segment `i` (logical index) at time `s` (`out` has length `n`).
    #[inline]
    pub(super) fn eval(&self, i: usize, s: f64, out: &mut [f64]) {
        self.eval_range(i, s, 0..self.n, out);
    }

    /// Evaluates components `r` of segment `i` at time `s` into `out` (length `r.len()`);
    /// `s` past the segment's end extrapolates its polynomial.
    #[inline]
    pub(super) fn eval_range(&self, i: usize, s: f64, r: std::ops::Range<usize>, out: &mut [f64]) {
        let k = self.slot(i);
        let th = (s - self.start[k]) * self.inv_h[k];
        let base = k * 5 * self.n;
        eval_block(&self.coef[base..base + 5 * self.n], th, r, out);
    }

    /// Index of the segment containing `s`, searched from `cursor` (moved there).
    #[inline]
    pub(super) fn locate(&self, cursor: &mut usize, s: f64) -> usize {
        let mut c = (*cursor).min(self.len - 1);
        // Fast path: still inside the cursor's segment (the common case, steps ≪ τ).
        let k = self.slot(c);
        if s >= self.start[k] && s <= self.start[k] + self.h[k] {
            return c;
        }
        while c > 0 && s < self.start_of(c) {
            c -= 1;
        }
        while c + 1 < self.len && s > self.end_of(c) {
            c += 1;
        }
        *cursor = c;
        c
    }

    /// Index of the segment containing `s` by binary search.
    pub(super) fn search(&self, s: f64) -> usize {
        let (mut lo, mut hi) = (0, self.len);
        while lo < hi {
            let mid = (lo + hi) / 2;
            if self.end_of(mid) < s {
                lo = mid + 1
            } else {
                hi = mid
            }
        }
        lo.min(self.len - 1)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Source: ring-buffer invariants: FIFO order survives growth and wrap-around.
    #[test]
    fn segment_ring_grows_and_wraps() {
        let mut r = Segments::new(1, 4);
        for i in 0..3 {
            r.push(i as f64, 1.0).fill(i as f64);
        }
        r.pop_front();
        r.pop_front();
        for i in 3..20 {
            r.push(i as f64, 1.0).fill(i as f64);
        }
        assert_eq!(r.len, 18);
        let mut out = [0.0];
        for i in 0..r.len {
            assert_eq!(r.start_of(i), (i + 2) as f64);
            r.eval(i, r.start_of(i), &mut out);
            assert_eq!(out[0], (i + 2) as f64);
        }
        let mut cur = 0;
        assert_eq!(r.locate(&mut cur, 10.5), 8);
        assert_eq!(r.search(10.5), 8);
        assert_eq!(r.locate(&mut cur, 2.1), 0);
    }

    /// Source: a second algorithm: the cursor walk `locate` agrees with the binary search for
    /// queries in any order (at a shared endpoint either neighbour is right: both contain it),
    /// and `eval_range` with the matching components of `eval`.
    #[test]
    fn cursor_locate_matches_binary_search() {
        let mut r = Segments::new(2, 4);
        for i in 0..30 {
            let c = r.push(i as f64 * 0.5, 0.5);
            c.copy_from_slice(&[1.0, 2.0, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8]);
        }
        let mut cur = 0;
        for q in [
            0.1, 0.2, 3.3, 3.4, 14.9, 0.0, 7.25, 7.0, 14.5, 2.6, 2.7, 2.75,
        ] {
            let (i, j) = (r.locate(&mut cur, q), r.search(q));
            assert!(
                i == j || (i == j + 1 && r.start_of(i) == q),
                "q = {q}: {i} vs {j}"
            );
            assert!(r.start_of(i) <= q && q <= r.end_of(i), "q = {q}");
            let (mut full, mut part) = ([0.0; 2], [0.0; 1]);
            r.eval(cur, q, &mut full);
            r.eval_range(cur, q, 1..2, &mut part);
            assert_eq!(full[1], part[0]);
        }
    }
}
