//! `delaystab._native`: the PyO3 extension behind the `delaystab` Python package.
//!
//! Thin by design: every function parses its arguments into library values, calls the
//! library with the GIL released, and hands back either numpy arrays or the library's own
//! serde value as a Python dict (so `.to_dict()` in Python equals the CLI's `--json` for the
//! same call). The Python layer (`python/delaystab/__init__.py`) wraps those dicts into result
//! objects. No numerics live here.

use delaystab::Error;
use delaystab::lti::Plant;
use num_complex::Complex64;
use numpy::{IntoPyArray, PyArray1};
use pyo3::exceptions::{PyArithmeticError, PyOSError, PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use rayon::prelude::*;

mod bench;
mod pid;
mod shard;

pyo3::create_exception!(
    _native,
    ParseError,
    PyValueError,
    "A plant expression or other text could not be parsed; `.position` is the 0-based character offset."
);
pyo3::create_exception!(
    _native,
    InputError,
    PyValueError,
    "An impossible or out-of-range input (the CLI's exit status 2); `.name` names the parameter or key."
);
pyo3::create_exception!(
    _native,
    NumericalError,
    PyArithmeticError,
    "A numerical method failed (no convergence, not certified, singular)."
);
pyo3::create_exception!(
    _native,
    InternalError,
    PyRuntimeError,
    "A bug in delaystab (a Rust panic, caught). Please report it with the call that caused it."
);

/// The keyword argument that sets each library parameter: the package's one map from
/// [`delaystab::Param`] to its names.
fn keyword(p: delaystab::Param) -> Option<&'static str> {
    use delaystab::Param::*;
    Some(match p {
        Gain => "gain",
        NumCoefficients => "num",
        DenCoefficients => "den",
        Zeros => "zeros",
        Poles | StateFeedback => "poles",
        ZpkGain => "gain",
        Delay => "delay",
        PidRangeX | PidRangeY => "range",
        RootsCount => "count",
        RootsNodes => "nodes",
        CrossingPoints => "points",
        FactorRange => "factor_range",
        TauMax => "tau_max",
        Samples => "samples",
        Spread => "spread",
        Threads => "threads",
        Kp => "kp",
        Ki => "ki",
        Kd => "kd",
        FilterN => "filter",
        Limits => "u_min",
        ModelDelay => "model_delay",
        ReferenceGain => "reference_gain",
        Realization => "realization",
        Ms => "ms",
        Objective => "objective",
        Controller => "controller",
        EndTime => "t_end",
        OutputStep => "output_step",
        Rtol => "rtol",
        Atol => "atol",
        Override => "overrides",
        _ => return None,
    })
}

/// Maps the library's typed error onto the package's exceptions.
fn to_py(e: Error) -> PyErr {
    let e = e.renamed(keyword);
    Python::attach(|py| {
        let msg = e.to_string();
        let (err, attrs): (PyErr, Vec<(&str, Py<PyAny>)>) = match &e {
            Error::Parse { position, .. } => (
                ParseError::new_err(msg),
                vec![(
                    "position",
                    position.into_pyobject(py).unwrap().into_any().unbind(),
                )],
            ),
            Error::InvalidInput { name, .. } => (
                InputError::new_err(msg),
                vec![("name", name.into_pyobject(py).unwrap().into_any().unbind())],
            ),
            Error::InvalidParameter { param, .. } => (
                InputError::new_err(msg),
                vec![(
                    "name",
                    param.name().into_pyobject(py).unwrap().into_any().unbind(),
                )],
            ),
            Error::Scenario { key, .. } => (
                InputError::new_err(msg),
                vec![("name", key.into_pyobject(py).unwrap().into_any().unbind())],
            ),
            _ if e.is_input_error() => (InputError::new_err(msg), vec![]),
            Error::Io { .. } => (PyOSError::new_err(msg), vec![]),
            _ => (NumericalError::new_err(msg), vec![]),
        };
        for (k, v) in attrs {
            let _ = err.value(py).setattr(k, v);
        }
        err
    })
}

/// Runs `f` without the GIL, turning a library error into an exception and a panic into
/// [`InternalError`] (never an aborted interpreter).
fn run<T: Send>(py: Python<'_>, f: impl FnOnce() -> delaystab::Result<T> + Send) -> PyResult<T> {
    let out = py.detach(|| std::panic::catch_unwind(std::panic::AssertUnwindSafe(f)));
    match out {
        Ok(r) => r.map_err(to_py),
        Err(p) => {
            let what = p
                .downcast_ref::<String>()
                .cloned()
                .or_else(|| p.downcast_ref::<&str>().map(|s| s.to_string()))
                .unwrap_or_else(|| "unknown panic".into());
            Err(InternalError::new_err(format!(
                "internal error (panic): {what}"
            )))
        }
    }
}

/// A serde value as a Python object (dicts, lists, floats, None), through `json.loads` so the
/// result is exactly the CLI's JSON.
fn to_dict<T: serde::Serialize>(py: Python<'_>, v: &T) -> PyResult<Py<PyAny>> {
    let text = serde_json::to_string(v)
        .map_err(|e| InternalError::new_err(format!("serialising a result: {e}")))?;
    Ok(py.import("json")?.call_method1("loads", (text,))?.unbind())
}

/// The plant `G(s)·e^(−τs)` (G strictly proper, τ ≥ 0).
#[pyclass(name = "Plant", module = "delaystab", frozen)]
#[derive(Clone)]
pub struct PyPlant {
    inner: Plant,
}

fn finite_vec(name: &str, v: &[f64]) -> PyResult<()> {
    if v.iter().all(|x| x.is_finite()) {
        Ok(())
    } else {
        Err(to_py(Error::invalid_input(
            name,
            "coefficients must be finite numbers",
        )))
    }
}

fn complex_list(name: &str, obj: &Bound<'_, PyAny>) -> PyResult<Vec<Complex64>> {
    let mut out = Vec::new();
    for item in obj.try_iter()? {
        let c: Complex64 = item?.extract().map_err(|_| {
            to_py(Error::invalid_input(
                name,
                "expected a sequence of real or complex numbers",
            ))
        })?;
        out.push(c);
    }
    Ok(out)
}

#[pymethods]
impl PyPlant {
    /// `Plant("0.0646/((s-1.1772)*(s^2+10.51*s+29.26))*exp(-0.25*s)")`: the expression syntax of
    /// the CLI (implicit multiplication, `^`, one delay factor `exp(-T*s)`).
    #[new]
    fn new(py: Python<'_>, expr: &str) -> PyResult<Self> {
        let e = expr.to_owned();
        let inner = run(py, move || delaystab::lti::parse_plant(&e))?;
        Ok(PyPlant { inner })
    }

    /// From coefficient vectors, highest power first (as numpy and python-control).
    #[staticmethod]
    #[pyo3(signature = (num, den, delay = 0.0))]
    fn from_coeffs(py: Python<'_>, num: Vec<f64>, den: Vec<f64>, delay: f64) -> PyResult<Self> {
        let (n, d) = (num, den);
        finite_vec("num", &n)?;
        finite_vec("den", &d)?;
        let inner = run(py, move || {
            use delaystab::poly::Poly;
            Plant::new(Poly::from_descending(&n), Poly::from_descending(&d), delay)
        })?;
        Ok(PyPlant { inner })
    }

    /// From zeros, poles and gain: `gain·Π(s − z)/Π(s − p)·e^(−delay·s)`; complex values come in
    /// conjugate pairs.
    #[staticmethod]
    #[pyo3(signature = (zeros, poles, gain, delay = 0.0))]
    fn from_zpk(
        py: Python<'_>,
        zeros: &Bound<'_, PyAny>,
        poles: &Bound<'_, PyAny>,
        gain: f64,
        delay: f64,
    ) -> PyResult<Self> {
        let z = complex_list("zeros", zeros)?;
        let p = complex_list("poles", poles)?;
        let inner = run(py, move || {
            use delaystab::poly::Poly;
            for (name, v) in [("zeros", &z), ("poles", &p)] {
                if v.iter().any(|c| !c.re.is_finite() || !c.im.is_finite()) {
                    return Err(Error::invalid_input(name, "must be finite numbers"));
                }
                let unpaired = v.iter().filter(|c| c.im != 0.0).any(|c| {
                    !v.iter().any(|d| {
                        (d.re - c.re).abs() <= 1e-12 * (1.0 + c.norm())
                            && (d.im + c.im).abs() <= 1e-12 * (1.0 + c.norm())
                    })
                });
                if unpaired {
                    return Err(Error::invalid_input(
                        name,
                        "complex values must come in conjugate pairs",
                    ));
                }
            }
            if !gain.is_finite() || gain == 0.0 {
                return Err(Error::invalid_input(
                    "gain",
                    "must be a finite nonzero number",
                ));
            }
            Plant::new(
                Poly::from_roots(&z).scale(gain),
                Poly::from_roots(&p),
                delay,
            )
        })?;
        Ok(PyPlant { inner })
    }

    /// The paper's first-order form α/(s − a)·e^(−τs), eq. (5).
    #[staticmethod]
    fn first_order(py: Python<'_>, alpha: f64, a: f64, tau: f64) -> PyResult<Self> {
        let inner = run(py, move || Plant::first_order(alpha, a, tau))?;
        Ok(PyPlant { inner })
    }

    /// The paper's third-order form α/((s − a)(s² + 2ζω_n s + ω_n²))·e^(−τs), eq. (9).
    #[staticmethod]
    fn third_order(
        py: Python<'_>,
        alpha: f64,
        a: f64,
        zeta: f64,
        wn: f64,
        tau: f64,
    ) -> PyResult<Self> {
        let inner = run(py, move || Plant::third_order(alpha, a, zeta, wn, tau))?;
        Ok(PyPlant { inner })
    }

    /// The same G with another delay.
    fn with_delay(&self, py: Python<'_>, delay: f64) -> PyResult<Self> {
        let p = self.inner.clone();
        let inner = run(py, move || p.with_delay(delay))?;
        Ok(PyPlant { inner })
    }

    /// The delay τ.
    #[getter]
    fn delay(&self) -> f64 {
        self.inner.delay()
    }

    /// Order of the denominator.
    #[getter]
    fn order(&self) -> usize {
        self.inner.order()
    }

    /// Numerator coefficients, highest power first.
    #[getter]
    fn num<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        descending(self.inner.num()).into_pyarray(py)
    }

    /// Denominator coefficients (monic), highest power first.
    #[getter]
    fn den<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        descending(self.inner.den()).into_pyarray(py)
    }

    /// Open-loop poles (complex numpy array).
    fn poles<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray1<Complex64>>> {
        let p = self.inner.clone();
        Ok(run(py, move || p.poles())?.into_pyarray(py))
    }

    /// Open-loop zeros (complex numpy array).
    fn zeros<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray1<Complex64>>> {
        let p = self.inner.clone();
        Ok(run(py, move || p.zeros())?.into_pyarray(py))
    }

    /// G(s)·e^(−τs) at complex points `s` (a scalar, or any sequence / numpy array → a numpy
    /// array).
    fn __call__(&self, py: Python<'_>, s: &Bound<'_, PyAny>) -> PyResult<Py<PyAny>> {
        let p = &self.inner;
        let f = |z: Complex64| p.g(z) * (-z * p.delay()).exp();
        if let Ok(z) = s.extract::<Complex64>() {
            return Ok(f(z).into_pyobject(py)?.into_any().unbind());
        }
        let v: Vec<Complex64> = complex_list("s", s)?.into_iter().map(f).collect();
        Ok(v.into_pyarray(py).into_any().unbind())
    }

    /// Frequency response G(jω)e^(−jωτ) at real frequencies ω (a sequence or numpy array).
    fn freq_response<'py>(
        &self,
        py: Python<'py>,
        w: Vec<f64>,
    ) -> PyResult<Bound<'py, PyArray1<Complex64>>> {
        let v: Vec<Complex64> = w.iter().map(|&w| self.inner.freq_response(w)).collect();
        Ok(v.into_pyarray(py))
    }

    /// Number of open-loop right-half-plane poles.
    fn unstable_poles(&self, py: Python<'_>) -> PyResult<usize> {
        let p = self.inner.clone();
        run(py, move || p.unstable_poles())
    }

    /// The exact expression (round-trips through `Plant(str(p))`).
    fn __str__(&self) -> String {
        self.inner.to_string()
    }

    fn __repr__(&self) -> String {
        format!("Plant('{}')", self.inner.pretty(6))
    }

    fn __eq__(&self, other: &Self) -> bool {
        self.inner == other.inner
    }
}

fn descending(p: &delaystab::poly::Poly) -> Vec<f64> {
    p.coeffs().iter().rev().copied().collect()
}

/// `analyze(plant)` as a dict (the CLI's `analyze --json`).
#[pyfunction]
fn analyze(py: Python<'_>, plant: &PyPlant) -> PyResult<Py<PyAny>> {
    let p = plant.inner.clone();
    let a = run(py, move || delaystab::stability::gains::analyze(&p))?;
    to_dict(py, &a)
}

/// Batch `analyze`, in parallel on all cores; the same results whatever the thread count.
/// Each item is a dict, or the exception object for a plant that failed.
#[pyfunction]
fn analyze_many(py: Python<'_>, plants: Vec<PyRef<'_, PyPlant>>) -> PyResult<Py<PyList>> {
    let ps: Vec<Plant> = plants.iter().map(|p| p.inner.clone()).collect();
    let results = run(py, move || {
        Ok(ps
            .par_iter()
            .map(delaystab::stability::gains::analyze)
            .collect::<Vec<_>>())
    })?;
    let out = PyList::empty(py);
    for r in results {
        match r {
            Ok(a) => out.append(to_dict(py, &a)?)?,
            Err(e) => out.append(to_py(e).into_value(py))?,
        }
    }
    Ok(out.unbind())
}

/// `stabilizing_gains(plant)` as a dict (the exact gain set with its crossings and the
/// spectral confirmations).
#[pyfunction]
fn stabilizing_gains(py: Python<'_>, plant: &PyPlant) -> PyResult<Py<PyAny>> {
    let p = plant.inner.clone();
    let g = run(py, move || {
        delaystab::stability::gains::stabilizing_gains(&p)
    })?;
    to_dict(py, &g)
}

fn roots_opts(count: usize, nodes: Option<usize>) -> delaystab::stability::roots::RootsOptions {
    delaystab::stability::roots::RootsOptions { count, nodes }
}

/// The library's rightmost roots of one call, kept as native values: the Python `Roots` takes
/// its arrays and σ from the call's tuple and asks for the JSON text only when its dict is first
/// needed (`.to_dict()`, a field such as `conditioning`), so a call pays for no dict.
#[pyclass(name = "RootsValue", module = "delaystab._native", frozen)]
pub struct PyRootsValue {
    inner: delaystab::stability::roots::RightmostRoots,
}

#[pymethods]
impl PyRootsValue {
    /// The result as the CLI's `roots --json` text.
    fn to_json(&self) -> PyResult<String> {
        serde_json::to_string(&self.inner)
            .map_err(|e| InternalError::new_err(format!("serialising a result: {e}")))
    }
}

/// Rightmost roots of the static loop: `(value, roots, residuals, spectral_abscissa)`, the
/// arrays as numpy; `value.to_json()` is the CLI's JSON (built only when asked).
#[pyfunction]
#[pyo3(signature = (plant, gain, count = 6, nodes = None))]
#[allow(clippy::type_complexity)]
fn rightmost_roots<'py>(
    py: Python<'py>,
    plant: &PyPlant,
    gain: f64,
    count: usize,
    nodes: Option<usize>,
) -> PyResult<(
    PyRootsValue,
    Bound<'py, PyArray1<Complex64>>,
    Bound<'py, PyArray1<f64>>,
    f64,
)> {
    let p = plant.inner.clone();
    let r = run(py, move || {
        delaystab::stability::roots::closed_loop_roots_available(
            &p,
            gain,
            &roots_opts(count, nodes),
        )
    })?;
    let s: Vec<Complex64> = r.roots.iter().map(|c| c.s).collect();
    let res: Vec<f64> = r.roots.iter().map(|c| c.residual).collect();
    let sigma = r.spectral_abscissa;
    Ok((
        PyRootsValue { inner: r },
        s.into_pyarray(py),
        res.into_pyarray(py),
        sigma,
    ))
}

/// Batch rightmost roots (one gain per plant), in parallel; each item is `(roots, residuals,
/// spectral_abscissa)` or the exception object.
#[pyfunction]
#[pyo3(signature = (plants, gains, count = 6))]
fn rightmost_roots_many(
    py: Python<'_>,
    plants: Vec<PyRef<'_, PyPlant>>,
    gains: Vec<f64>,
    count: usize,
) -> PyResult<Py<PyList>> {
    if plants.len() != gains.len() {
        return Err(to_py(Error::invalid_input(
            "gains",
            format!("{} gains for {} plants", gains.len(), plants.len()),
        )));
    }
    let ps: Vec<Plant> = plants.iter().map(|p| p.inner.clone()).collect();
    let results = run(py, move || {
        Ok(ps
            .par_iter()
            .zip(gains.par_iter())
            .map(|(p, &k)| {
                delaystab::stability::roots::closed_loop_roots_available(
                    p,
                    k,
                    &roots_opts(count, None),
                )
            })
            .collect::<Vec<_>>())
    })?;
    let out = PyList::empty(py);
    for r in results {
        match r {
            Ok(r) => {
                let s: Vec<Complex64> = r.roots.iter().map(|c| c.s).collect();
                let res: Vec<f64> = r.roots.iter().map(|c| c.residual).collect();
                out.append((
                    s.into_pyarray(py),
                    res.into_pyarray(py),
                    r.spectral_abscissa,
                ))?;
            }
            Err(e) => out.append(to_py(e).into_value(py))?,
        }
    }
    Ok(out.unbind())
}

/// Gain, phase and delay margins of the static loop at gain k (the CLI's `margins --json`).
#[pyfunction]
fn margins(py: Python<'_>, plant: &PyPlant, gain: f64) -> PyResult<Py<PyAny>> {
    let p = plant.inner.clone();
    let m = run(py, move || delaystab::freq::margins::margins(&p, gain))?;
    to_dict(py, &m)
}

/// The predictor–controller design (the CLI's `design --json`).
#[pyfunction]
#[pyo3(signature = (plant, gain, poles, realization = "controllable"))]
fn design(
    py: Python<'_>,
    plant: &PyPlant,
    gain: f64,
    poles: &Bound<'_, PyAny>,
    realization: &str,
) -> PyResult<Py<PyAny>> {
    let p = plant.inner.clone();
    let poles = complex_list("poles", poles)?;
    let r: delaystab::lti::ss::Realization = realization.parse().map_err(to_py)?;
    let d = run(py, move || {
        delaystab::design::summary::design_report(&p, r, gain, &poles)
    })?;
    to_dict(py, &d)
}

/// The nonlinear CSTR: steady states, linearisation, comparison with the paper (the CLI's
/// `cstr --json`). `overrides` maps parameter names to values.
#[pyfunction]
#[pyo3(signature = (overrides = None, state = 0))]
fn cstr(
    py: Python<'_>,
    overrides: Option<&Bound<'_, PyDict>>,
    state: usize,
) -> PyResult<Py<PyAny>> {
    let mut params = delaystab::models::cstr::CstrParams::default();
    if let Some(o) = overrides {
        for (k, v) in o.iter() {
            let k: String = k.extract()?;
            let v: f64 = v
                .extract()
                .map_err(|_| to_py(Error::invalid_input(k.clone(), "expected a number")))?;
            params.set(&k, v).map_err(to_py)?;
        }
    }
    let r = run(py, move || {
        delaystab::report::cstr::cstr_report(&params, state)
    })?;
    to_dict(py, &r)
}

// ---------------------------------------------------------------- closed loops

use delaystab::sim::model::{Controller, Input, Loop, Predictor, ReferenceGain, SimOptions};

/// A closed-loop experiment: plant, controller, inputs, horizon — the typed model behind a
/// scenario file. Build it from TOML (`Loop.from_toml(text)`, `Loop.from_file(path)`) or in code
/// (`Loop.static(plant, k)`, `Loop.predictor(...)`, `Loop.pid(...)`), then add inputs.
#[pyclass(name = "Loop", module = "delaystab", frozen)]
#[derive(Clone)]
pub struct PyLoop {
    inner: Loop,
}

fn pid(
    kp: f64,
    ki: f64,
    kd: f64,
    filter: Option<f64>,
    u_min: Option<f64>,
    u_max: Option<f64>,
) -> delaystab::Result<delaystab::design::pid::Pid> {
    let mut p = delaystab::design::pid::Pid::new(kp, ki, kd)?;
    if let Some(n) = filter {
        p = p.with_filter(n)?;
    }
    if u_min.is_some() || u_max.is_some() {
        p = p.with_limits(u_min.unwrap_or(-f64::MAX), u_max.unwrap_or(f64::MAX))?;
    }
    Ok(p)
}

#[pymethods]
impl PyLoop {
    /// A scenario's TOML text (the format of `delaystab simulate`).
    #[staticmethod]
    fn from_toml(py: Python<'_>, text: &str) -> PyResult<Self> {
        let t = text.to_owned();
        Ok(PyLoop {
            inner: run(py, move || Loop::from_toml_str(&t))?,
        })
    }

    /// A scenario file.
    #[staticmethod]
    fn from_file(py: Python<'_>, path: std::path::PathBuf) -> PyResult<Self> {
        Ok(PyLoop {
            inner: run(py, move || Loop::from_file(&path))?,
        })
    }

    /// The static loop u = r − k·y.
    #[staticmethod]
    #[pyo3(name = "static")]
    fn static_(plant: &PyPlant, k: f64) -> Self {
        PyLoop {
            inner: Loop::new(plant.inner.clone(), Controller::Static { k }),
        }
    }

    /// The predictor–controller of the paper's Fig. 2 (gain k, F placing `poles`, model delay
    /// τ̂), optionally with an outer PID (`outer=(kp, ki, kd)`).
    #[staticmethod]
    #[pyo3(signature = (plant, k, poles, model_delay = None, reference_gain = "unity-dc", model = None, outer = None, realization = "controllable"))]
    #[allow(clippy::too_many_arguments)]
    fn predictor(
        plant: &PyPlant,
        k: f64,
        poles: &Bound<'_, PyAny>,
        model_delay: Option<f64>,
        reference_gain: &str,
        model: Option<&PyPlant>,
        outer: Option<(f64, f64, f64)>,
        realization: &str,
    ) -> PyResult<Self> {
        let poles = complex_list("poles", poles)?;
        let tau_hat = model_delay.unwrap_or(plant.inner.delay());
        let mut pr = Predictor::new(k, &[], tau_hat).with_poles(poles);
        pr = pr.with_reference_gain(match reference_gain {
            "none" => ReferenceGain::None,
            "unity-dc" | "unity_dc" => ReferenceGain::UnityDc,
            other => {
                return Err(to_py(Error::invalid_input(
                    "reference_gain",
                    format!("expected \"none\" or \"unity-dc\", got {other:?}"),
                )));
            }
        });
        pr = pr.with_realization(realization.parse().map_err(to_py)?);
        if let Some(m) = model {
            pr = pr.with_model(m.inner.clone());
        }
        if let Some((kp, ki, kd)) = outer {
            pr = pr.with_outer(pid(kp, ki, kd, None, None, None).map_err(to_py)?);
        }
        Ok(PyLoop {
            inner: Loop::new(plant.inner.clone(), pr),
        })
    }

    /// The PID loop u = PID(r − y) (derivative on the measurement, optional filter N and
    /// output limits with anti-windup).
    #[staticmethod]
    #[pyo3(signature = (plant, kp, ki = 0.0, kd = 0.0, filter = None, u_min = None, u_max = None))]
    fn pid(
        plant: &PyPlant,
        kp: f64,
        ki: f64,
        kd: f64,
        filter: Option<f64>,
        u_min: Option<f64>,
        u_max: Option<f64>,
    ) -> PyResult<Self> {
        let c = pid(kp, ki, kd, filter, u_min, u_max).map_err(to_py)?;
        Ok(PyLoop {
            inner: Loop::new(plant.inner.clone(), Controller::Pid(c)),
        })
    }

    /// A reference step of `value` at time `at` (a new Loop; loops are values).
    fn with_step(&self, at: f64, value: f64) -> Self {
        PyLoop {
            inner: self.inner.clone().with_input(Input::reference(at, value)),
        }
    }

    /// A step disturbance added to the plant input.
    fn with_disturbance(&self, at: f64, value: f64) -> Self {
        PyLoop {
            inner: self.inner.clone().with_input(Input::disturbance(at, value)),
        }
    }

    /// The simulation horizon, output grid and tolerances.
    #[pyo3(signature = (t_end, output_step = 0.01, rtol = 1e-9, atol = 1e-12))]
    fn with_horizon(&self, t_end: f64, output_step: f64, rtol: f64, atol: f64) -> Self {
        let mut o = SimOptions::until(t_end).with_output_step(output_step);
        o.rtol = rtol;
        o.atol = atol;
        PyLoop {
            inner: self.inner.clone().with_options(o),
        }
    }

    /// The same loop with another true delay τ (the predictor keeps its τ̂).
    fn with_delay(&self, py: Python<'_>, delay: f64) -> PyResult<Self> {
        let mut l = self.inner.clone();
        run(py, move || {
            l.set_delay(delay)?;
            Ok(PyLoop { inner: l })
        })
    }

    /// True delay τ.
    #[getter]
    fn delay(&self) -> f64 {
        self.inner.delay()
    }

    fn __repr__(&self) -> String {
        let c = match &self.inner.controller {
            Controller::Static { k } => format!("static k={k}"),
            Controller::Predictor(p) => format!(
                "predictor k={} τ̂={}{}",
                p.k,
                p.model_delay,
                if p.outer.is_some() {
                    " + outer PID"
                } else {
                    ""
                }
            ),
            Controller::Pid(p) => format!("PID kp={} ki={} kd={}", p.kp, p.ki, p.kd),
        };
        format!(
            "Loop({c}, τ={}, {} input(s), t_end={})",
            self.inner.delay(),
            self.inner.inputs.len(),
            self.inner.options.t_end
        )
    }
}

/// Simulates a loop: `(report dict, t, r, y, u, d, y_hat, e_y)` — the dict is the CLI's
/// `simulate --json`, the arrays numpy (y_hat, e_y NaN without a predictor).
#[pyfunction]
#[allow(clippy::type_complexity)]
fn simulate<'py>(py: Python<'py>, lp: &PyLoop) -> PyResult<(Py<PyAny>, Py<PyDict>)> {
    let l = lp.inner.clone();
    let r = run(py, move || l.run())?;
    let rep = to_dict(py, &r.report())?;
    let s = &r.result.samples;
    let cols = PyDict::new(py);
    let col =
        |f: fn(&delaystab::sim::run::Sample) -> f64| -> Vec<f64> { s.iter().map(f).collect() };
    cols.set_item("t", col(|x| x.t).into_pyarray(py))?;
    cols.set_item("r", col(|x| x.r).into_pyarray(py))?;
    cols.set_item("y", col(|x| x.y).into_pyarray(py))?;
    cols.set_item("u", col(|x| x.u).into_pyarray(py))?;
    cols.set_item("d", col(|x| x.d).into_pyarray(py))?;
    cols.set_item("y_hat", col(|x| x.y_hat).into_pyarray(py))?;
    cols.set_item("e_y", col(|x| x.e_y).into_pyarray(py))?;
    Ok((rep, cols.unbind()))
}

/// Exact stable sets of the true delay, the unstable pole and the gain for a loop's design
/// (the CLI's `robust --json`).
#[pyfunction]
#[pyo3(signature = (lp, tau_max = None, points = 401, factor_range = (0.05, 3.0)))]
fn robust(
    py: Python<'_>,
    lp: &PyLoop,
    tau_max: Option<f64>,
    points: usize,
    factor_range: (f64, f64),
) -> PyResult<Py<PyAny>> {
    let l = lp.inner.clone();
    let opts = delaystab::analysis::robust::RobustOptions {
        tau_max,
        points,
        factor_range,
        ..Default::default()
    };
    let r = run(py, move || {
        delaystab::analysis::robust::robustness(&l, &opts)
    })?;
    to_dict(py, &r)
}

/// Monte Carlo over relative spreads of the plant's parameters (the CLI's `sweep --json`).
#[pyfunction]
#[pyo3(signature = (lp, samples = 1000, spread = 0.16, seed = 1, simulate = true, threads = None))]
fn sweep(
    py: Python<'_>,
    lp: &PyLoop,
    samples: usize,
    spread: f64,
    seed: u64,
    simulate: bool,
    threads: Option<usize>,
) -> PyResult<Py<PyAny>> {
    let l = lp.inner.clone();
    let opts = delaystab::analysis::sweep::SweepOptions {
        samples,
        spread,
        seed,
        simulate,
        threads,
        ..Default::default()
    };
    let r = run(py, move || {
        delaystab::analysis::sweep::sweep(&l, &opts, None)
    })?;
    to_dict(py, &r)
}

/// The exact stabilisability region of the paper's class over a (ζ, ω_n/a) grid.
#[pyfunction]
fn region(
    py: Python<'_>,
    zeta: (f64, f64, usize),
    wn_over_a: (f64, f64, usize),
) -> PyResult<Py<PyAny>> {
    let g = run(py, move || {
        if zeta.2 == 0 || wn_over_a.2 == 0 {
            return Err(Error::invalid_input(
                "grid",
                "needs at least one node per axis",
            ));
        }
        delaystab::stability::region::region_sweep(
            zeta.0..=zeta.1,
            wn_over_a.0..=wn_over_a.1,
            zeta.2,
            wn_over_a.2,
            &|_, _| {},
        )
    })?;
    to_dict(py, &g)
}

/// Regenerates the whole paper into `out_dir` (index.html, figures, summary.json); returns the
/// summary.
#[pyfunction]
fn reproduce(py: Python<'_>, out_dir: std::path::PathBuf) -> PyResult<Py<PyAny>> {
    let s = run(py, move || {
        delaystab::report::reproduce::reproduce(&out_dir)
    })?;
    to_dict(py, &s)
}

#[pymodule]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add("ParseError", py.get_type::<ParseError>())?;
    m.add("InputError", py.get_type::<InputError>())?;
    m.add("NumericalError", py.get_type::<NumericalError>())?;
    m.add("InternalError", py.get_type::<InternalError>())?;
    m.add_class::<PyPlant>()?;
    m.add_function(wrap_pyfunction!(analyze, m)?)?;
    m.add_function(wrap_pyfunction!(analyze_many, m)?)?;
    m.add_function(wrap_pyfunction!(stabilizing_gains, m)?)?;
    m.add_class::<PyRootsValue>()?;
    m.add_function(wrap_pyfunction!(rightmost_roots, m)?)?;
    m.add_function(wrap_pyfunction!(rightmost_roots_many, m)?)?;
    m.add_function(wrap_pyfunction!(margins, m)?)?;
    m.add_function(wrap_pyfunction!(design, m)?)?;
    m.add_function(wrap_pyfunction!(cstr, m)?)?;
    m.add_class::<PyLoop>()?;
    m.add_function(wrap_pyfunction!(simulate, m)?)?;
    m.add_function(wrap_pyfunction!(robust, m)?)?;
    m.add_function(wrap_pyfunction!(sweep, m)?)?;
    m.add_function(wrap_pyfunction!(region, m)?)?;
    m.add_function(wrap_pyfunction!(reproduce, m)?)?;
    pid::register(m)?;
    bench::register(m)?;
    shard::register(m)?;
    Ok(())
}
