//! `pid_region` and `tune`: the exact PID stabilising sets and certified tuning,
//! bound as the CLI's `pid-region` / `tune` call them (cli/src/pid_cmd.rs). Numerics live in
//! `delaystab::design::pid_region` and `delaystab::analysis::tune`.

use super::{PyPlant, complex_list, run, to_dict, to_py};
use delaystab::Error;
use delaystab::analysis::tune::{ControllerKind, Objective, TuneOptions};
use delaystab::design::pid_region::{PidLoop, PidRegion, Plane, RegionOptions, Window};
use delaystab::design::predictor::{PredictorController, ReferenceScaling};
use delaystab::lti::{Plant, ss::Realization};
use numpy::{IntoPyArray, PyArray1};
use pyo3::prelude::*;
use pyo3::types::PyDict;

/// Where the PID sits (the CLI's `--structure`, `--gain`, `--poles`, `--model-delay`,
/// `--reference-gain`, `--filter`).
struct LoopSpec {
    structure: String,
    gain: Option<f64>,
    poles: Option<Vec<num_complex::Complex64>>,
    model_delay: Option<f64>,
    reference_gain: String,
    filter: Option<f64>,
}

impl LoopSpec {
    fn predictor(&self, plant: &Plant) -> delaystab::Result<Option<PredictorController>> {
        match self.structure.as_str() {
            "alone" => {
                if self.gain.is_some() || self.poles.is_some() || self.model_delay.is_some() {
                    return Err(Error::invalid_input(
                        "structure",
                        "gain/poles/model_delay need structure=\"around_predictor\"",
                    ));
                }
                Ok(None)
            }
            "around_predictor" | "around-predictor" => {
                let k = self.gain.ok_or_else(|| {
                    Error::invalid_input("gain", "around_predictor needs the predictor gain")
                })?;
                if !k.is_finite() {
                    return Err(Error::invalid_input(
                        "gain",
                        format!("must be a finite number, got {k}"),
                    ));
                }
                let poles = self.poles.as_deref().ok_or_else(|| {
                    Error::invalid_input("poles", "around_predictor needs the poles of F")
                })?;
                let scaling: ReferenceScaling = self.reference_gain.replace('_', "-").parse()?;
                let mut pc = PredictorController::design(
                    plant,
                    Realization::Controllable,
                    k,
                    poles,
                    scaling,
                )?;
                if let Some(t) = self.model_delay {
                    pc = pc.with_model_delay(t)?;
                }
                Ok(Some(pc))
            }
            o => Err(Error::invalid_input(
                "structure",
                format!("`{o}`: expected alone|around_predictor"),
            )),
        }
    }

    fn pid_loop(&self, plant: &Plant) -> delaystab::Result<PidLoop> {
        let mut lp = match self.predictor(plant)? {
            None => PidLoop::alone(plant)?,
            Some(pc) => PidLoop::around_predictor(plant, &pc)?,
        };
        if let Some(n) = self.filter {
            lp = lp.with_filter(n)?;
        }
        Ok(lp)
    }
}

fn poles_arg(poles: Option<&Bound<'_, PyAny>>) -> PyResult<Option<Vec<num_complex::Complex64>>> {
    poles.map(|p| complex_list("poles", p)).transpose()
}

/// The regions of a PID plane (kept to answer `region_at` with the library's geometry).
#[pyclass(name = "PidRegionSet", module = "delaystab", frozen)]
pub struct PyPidRegion {
    inner: PidRegion,
}

#[pymethods]
impl PyPidRegion {
    /// Index (into `regions`) of the region containing the plane point `(x, y)`, or None
    /// outside the window.
    fn region_at(&self, x: f64, y: f64) -> Option<usize> {
        let r = self.inner.region_at(x, y)?;
        self.inner.regions.iter().position(|q| std::ptr::eq(q, r))
    }
}

/// The exact PID stabilising set in the (ki, kd) plane at fixed `kp`, or the (kp, ki) plane
/// at fixed `kd` (the CLI's `pid-region --json`): `(dict, set)`.
#[pyfunction]
#[pyo3(signature = (plant, kp = None, kd = None, structure = "alone", gain = None, poles = None,
    model_delay = None, reference_gain = "none", filter = None, range = None, kp_range = true))]
#[allow(clippy::too_many_arguments)]
pub fn pid_region(
    py: Python<'_>,
    plant: &PyPlant,
    kp: Option<f64>,
    kd: Option<f64>,
    structure: &str,
    gain: Option<f64>,
    poles: Option<&Bound<'_, PyAny>>,
    model_delay: Option<f64>,
    reference_gain: &str,
    filter: Option<f64>,
    range: Option<((f64, f64), (f64, f64))>,
    kp_range: bool,
) -> PyResult<(Py<PyAny>, PyPidRegion)> {
    let spec = LoopSpec {
        structure: structure.to_owned(),
        gain,
        poles: poles_arg(poles)?,
        model_delay,
        reference_gain: reference_gain.to_owned(),
        filter,
    };
    let p = plant.inner.clone();
    let set = run(py, move || {
        let plane = match (kp, kd) {
            (Some(kp), None) => Plane::KiKd { kp },
            (None, Some(kd)) => Plane::KpKi { kd },
            _ => {
                return Err(Error::invalid_input(
                    "kp/kd",
                    "give exactly one of kp or kd",
                ));
            }
        };
        let (name, v) = plane.fixed();
        if !v.is_finite() {
            return Err(Error::invalid_input(name, "must be finite"));
        }
        let lp = spec.pid_loop(&p)?;
        let window = range.map(|(x, y)| Window::new(x, y)).transpose()?;
        let opts = RegionOptions {
            window,
            kp_range,
            ..RegionOptions::default()
        };
        delaystab::design::pid_region::pid_region(&lp, plane, &opts)
    })?;
    Ok((to_dict(py, &set)?, PyPidRegion { inner: set }))
}

/// Tunes a P, PI, PID (alone or around the predictor) or the predictor itself over its exact
/// stabilising set (the CLI's `tune --json`): `(dict, step)` with the certificate's step
/// response as numpy arrays `t, y, u`.
#[pyfunction]
#[pyo3(signature = (plant, controller, objective, ms = 1.4, structure = "alone", gain = None,
    poles = None, model_delay = None, reference_gain = "none", filter = None, step = true))]
#[allow(clippy::too_many_arguments)]
pub fn tune(
    py: Python<'_>,
    plant: &PyPlant,
    controller: &str,
    objective: &str,
    ms: f64,
    structure: &str,
    gain: Option<f64>,
    poles: Option<&Bound<'_, PyAny>>,
    model_delay: Option<f64>,
    reference_gain: &str,
    filter: Option<f64>,
    step: bool,
) -> PyResult<(Py<PyAny>, Py<PyDict>)> {
    let spec = LoopSpec {
        structure: structure.to_owned(),
        gain,
        poles: poles_arg(poles)?,
        model_delay,
        reference_gain: reference_gain.to_owned(),
        filter,
    };
    let controller: ControllerKind = controller.parse().map_err(to_py)?;
    let objective = Objective::parse(&objective.replace('_', "-"), ms).map_err(to_py)?;
    let p = plant.inner.clone();
    let t = run(py, move || {
        let around = spec.predictor(&p)?;
        if around.is_some() && controller == ControllerKind::Predictor {
            return Err(Error::invalid_input(
                "structure",
                "the predictor itself is tuned alone",
            ));
        }
        let opts = TuneOptions {
            filter_n: spec.filter,
            around,
            step,
        };
        delaystab::analysis::tune::tune(&p, controller, objective, &opts)
    })?;
    let s = &t.step.samples;
    let cols = PyDict::new(py);
    let col = |f: fn(&(f64, f64, f64)) -> f64| -> Vec<f64> { s.iter().map(f).collect() };
    let arr = |v: Vec<f64>| -> Bound<'_, PyArray1<f64>> { v.into_pyarray(py) };
    cols.set_item("t", arr(col(|x| x.0)))?;
    cols.set_item("y", arr(col(|x| x.1)))?;
    cols.set_item("u", arr(col(|x| x.2)))?;
    Ok((to_dict(py, &t)?, cols.unbind()))
}

/// Registers this family's functions.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyPidRegion>()?;
    m.add_function(wrap_pyfunction!(pid_region, m)?)?;
    m.add_function(wrap_pyfunction!(tune, m)?)?;
    Ok(())
}
