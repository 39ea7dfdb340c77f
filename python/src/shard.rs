//! Shards of the sweeps for `delaystab.dask`: the library's `sweep_shard` / `SweepPartial`
//! (merge, finish) and `region_rows` / `RegionGrid::concat`, with the partial results passed
//! between processes as JSON text (serde), so the Dask workers and the client exchange plain
//! strings. Scheduling is Dask's; the statistics are the library's.

use super::{PyLoop, run, to_dict};
use delaystab::Error;
use delaystab::analysis::sweep::{SweepOptions, SweepPartial};
use delaystab::stability::region::RegionGrid;
use pyo3::prelude::*;

fn to_text<T: serde::Serialize>(v: &T) -> delaystab::Result<String> {
    serde_json::to_string(v)
        .map_err(|e| Error::invalid_input("partial", format!("cannot serialise: {e}")))
}

fn from_text<T: serde::de::DeserializeOwned>(name: &str, s: &str) -> delaystab::Result<T> {
    serde_json::from_str(s)
        .map_err(|e| Error::invalid_input(name, format!("not a serialised shard: {e}")))
}

/// Statistics of samples `start..end` of the sweep (`samples`, `spread`, `seed`, `simulate`)
/// of a loop, serialised (JSON text) for [`sweep_merge`] / [`sweep_finish`].
#[pyfunction]
#[pyo3(signature = (lp, samples, spread, seed, simulate, start, end, threads = None))]
#[allow(clippy::too_many_arguments)]
pub fn sweep_shard(
    py: Python<'_>,
    lp: &PyLoop,
    samples: usize,
    spread: f64,
    seed: u64,
    simulate: bool,
    start: u64,
    end: u64,
    threads: Option<usize>,
) -> PyResult<String> {
    let l = lp.inner.clone();
    let opts = SweepOptions {
        samples,
        spread,
        seed,
        simulate,
        threads,
        ..SweepOptions::default()
    };
    run(py, move || {
        to_text(&delaystab::analysis::sweep::sweep_shard(
            &l,
            &opts,
            start..end,
        )?)
    })
}

/// Two serialised partials merged (any order gives the same statistics).
#[pyfunction]
pub fn sweep_merge(py: Python<'_>, a: String, b: String) -> PyResult<String> {
    run(py, move || {
        let a: SweepPartial = from_text("a", &a)?;
        let b: SweepPartial = from_text("b", &b)?;
        to_text(&a.merge(b)?)
    })
}

/// The sweep report of a serialised partial covering every sample (the CLI's `sweep --json`).
#[pyfunction]
pub fn sweep_finish(py: Python<'_>, partial: String) -> PyResult<Py<PyAny>> {
    let r = run(py, move || {
        from_text::<SweepPartial>("partial", &partial)?.finish()
    })?;
    to_dict(py, &r)
}

/// Rows `start..end` of the ω_n/a nodes of the region grid, serialised for [`region_concat`].
#[pyfunction]
pub fn region_rows(
    py: Python<'_>,
    zeta: (f64, f64, usize),
    wn_over_a: (f64, f64, usize),
    start: usize,
    end: usize,
) -> PyResult<String> {
    run(py, move || {
        if zeta.2 == 0 || wn_over_a.2 == 0 {
            return Err(Error::invalid_input(
                "grid",
                "needs at least one node per axis",
            ));
        }
        to_text(&delaystab::stability::region::region_rows(
            zeta.0..=zeta.1,
            wn_over_a.0..=wn_over_a.1,
            zeta.2,
            wn_over_a.2,
            start..end,
            &|_, _| {},
        )?)
    })
}

/// Serialised row shards joined in row order (the CLI's `region --json`).
#[pyfunction]
pub fn region_concat(py: Python<'_>, parts: Vec<String>) -> PyResult<Py<PyAny>> {
    let g = run(py, move || {
        let grids = parts
            .iter()
            .map(|p| from_text::<RegionGrid>("parts", p))
            .collect::<delaystab::Result<Vec<_>>>()?;
        RegionGrid::concat(grids)
    })?;
    to_dict(py, &g)
}

/// Registers the shard functions.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(sweep_shard, m)?)?;
    m.add_function(wrap_pyfunction!(sweep_merge, m)?)?;
    m.add_function(wrap_pyfunction!(sweep_finish, m)?)?;
    m.add_function(wrap_pyfunction!(region_rows, m)?)?;
    m.add_function(wrap_pyfunction!(region_concat, m)?)?;
    Ok(())
}
