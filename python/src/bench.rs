//! Timing from inside Rust, for bench/python_peers.py: the same library call the Python
//! binding makes, timed in a Rust loop in the same process and build (no Python in the loop),
//! so the binding's overhead is the difference of two numbers measured side by side.

use super::{PyPlant, run};
use delaystab::stability::roots::{RootsOptions, closed_loop_roots};
use pyo3::prelude::*;
use std::time::Instant;

/// Best time in seconds of `closed_loop_roots(plant, gain, count)` over `repeat` rounds of
/// `inner` calls each, measured in Rust (GIL released).
#[pyfunction]
#[pyo3(signature = (plant, gain, count = 6, repeat = 7, inner = 50))]
pub fn _time_rightmost_roots(
    py: Python<'_>,
    plant: &PyPlant,
    gain: f64,
    count: usize,
    repeat: usize,
    inner: usize,
) -> PyResult<f64> {
    let p = plant.inner.clone();
    let opts = RootsOptions { count, nodes: None };
    run(py, move || {
        closed_loop_roots(&p, gain, &opts)?;
        let mut best = f64::INFINITY;
        for _ in 0..repeat.max(1) {
            let t0 = Instant::now();
            for _ in 0..inner.max(1) {
                std::hint::black_box(closed_loop_roots(&p, gain, &opts)?);
            }
            best = best.min(t0.elapsed().as_secs_f64() / inner.max(1) as f64);
        }
        Ok(best)
    })
}

/// Registers the timing helpers.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(_time_rightmost_roots, m)?)?;
    Ok(())
}
